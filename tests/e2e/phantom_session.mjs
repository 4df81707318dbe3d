// The start the phantom viewer tests share: Debian's chromium found (else a visible skip), the
// asymmetric phantom (phantom_files.mjs) written under OUT/NAME-data, `dasray serve` started on
// it with the test's own arguments, and the browser launched.
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { launchChromium, need, needChromium, startServer } from './lib.mjs';
import { writePhantom } from './phantom_files.mjs';

// serveArgs(files, dir) -> the arguments after `dasray serve`.
export async function startPhantomSession(opt, name, serveArgs) {
  needChromium(opt.chromium);
  const playwright = await need('playwright-core');
  const chromium = playwright.chromium ?? playwright.default.chromium;
  const dir = path.join(opt.out, `${name}-data`);
  mkdirSync(dir, { recursive: true });
  const files = writePhantom(dir);
  const server = await startServer(opt.dasray, serveArgs(files, dir));
  const browser = await launchChromium(chromium, opt.chromium);
  return { dir, files, server, browser };
}
