// The screenshots issue 19's "Done when" asks for, of `dasray serve` on the real head CT in
// headless Chromium (written to --out, never committed):
//   head-2x2-crosshair.png  2x2 layout, crosshair on the left eye's globe, plane outlines in 3D
//   head-slab-mip.png       a 20 mm MIP slab in all three panes, bone window
//   head-labels.png         the bone + lesion label map (scripts/label-pictures.py's) over the
//                           slices and as surfaces in 3D, crosshair on the lesion
//   head-measure.png        a distance between the two globes and a circle ROI in the brain
//
//   node scripts/viewer-screenshots.mjs --labels DIR/head-labels.nrrd --label-colors DIR/head-labels.txt
//        [--scan ../shared/data/ct_head_invesalius_0051/ct0051.nhdr] [--out DIR] [--size 1600x1000] [--dpr 1]
// Needs `npm ci` in tests/e2e and the built CLI.
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { endSession, startSession } from '../bench/serve_session.mjs';
import { arg, screenshotOptions } from './screenshot_options.mjs';

const { scan, dasray, out, width: w, height: h } = screenshotOptions();
const dpr = Number(arg('--dpr', 1));
const labels = arg('--labels', null), colors = arg('--label-colors', null);
mkdirSync(out, { recursive: true });
const session = await startSession(dasray, [scan, ...(labels ? ['--labels', labels] : []),
  ...(colors ? ['--label-colors', colors] : [])]);
const { url, browser } = session;

// World points (LPS mm) on the head CT (ct0051.nhdr: x = 0.957 i, y = -0.957 j, z = 1.5 k).
const voxel = (i, j, k) => [0.9570312 * i, -0.9570312 * j, 1.5 * k];
const leftGlobe = voxel(155, 185, 45), rightGlobe = voxel(101, 185, 45), lesion = voxel(155, 100, 72);
const brain = voxel(128, 112, 45);
const f = (p) => p.map((x) => x.toFixed(2)).join(',');
const shots = [
  ['head-2x2-crosshair', `cross=${f(leftGlobe)}&planes=1&lbl=0&sw=400,40`],
  ['head-slab-mip', `cross=${f(leftGlobe)}&slab=20&slabmode=mip&sw=2000,500&lbl=0`],
  // A faint TF so the lesion's surface shows through the head in 3D.
  ['head-labels', `cross=${f(lesion)}&mode=fixed&sw=80,40&az=35&el=15&tf=-200,0,0,0,0;300,0.9,0.8,0.7,0.004;1500,1,1,1,0.01`],
  ['head-measure', `cross=${f(leftGlobe)}&lbl=0&sw=400,40&meas=axial:${f(leftGlobe)},${f(rightGlobe)}&roi=axial:${f(brain)},8`],
];
const page = await browser.newPage({ viewport: { width: w, height: h }, deviceScaleFactor: dpr });
for (const [name, hash] of shots) {
  await page.goto(`${url}#${hash}`);
  await page.reload();  // a new hash on the same page is a hashchange: reload so each shot starts fresh
  await page.waitForFunction(() => ['axial', 'coronal', 'sagittal'].every((p) => window.dasray.panes[p].header) &&
    window.dasray.painted.seq > 0 && !window.dasray.painted.moving, null, { timeout: 180000 });
  if (hash.includes('roi=')) await page.waitForFunction(() => window.dasray.roi, null, { timeout: 30000 }).catch(() => {});
  await page.waitForTimeout(800);
  await page.screenshot({ path: path.join(out, `${name}.png`) });
  const report = await page.evaluate(() => ({ roi: window.dasray.roi || null,
    panes: Object.fromEntries(Object.entries(window.dasray.panes).map(([p, x]) => [p, x.header && {
      position_mm: x.header.position_mm, index: x.header.index, slab_planes: x.header.slab_planes }])) }));
  console.log(name, JSON.stringify(report));
}
await endSession(session);
