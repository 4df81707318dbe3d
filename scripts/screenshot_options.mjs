// The command line the viewer screenshot scripts share: --scan (default the shared head CT),
// --dasray (the Release build), --out, --size WxH, and arg() for a script's own options.
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);

export const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };

export function screenshotOptions() {
  const [width, height] = arg('--size', '1600x1000').split('x').map(Number);
  return {
    scan: arg('--scan', path.join(here, '..', '..', 'shared', 'data', 'ct_head_invesalius_0051', 'ct0051.nhdr')),
    dasray: arg('--dasray', path.join(here, '..', 'build', 'release', 'dasray')),
    out: arg('--out', path.join(here, '..', 'build', 'viewer-screenshots')),
    width,
    height,
  };
}
