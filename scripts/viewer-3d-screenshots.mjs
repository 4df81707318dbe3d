// Screenshots of the viewer's 3D tools on the real head CT (issue 19), in headless Chromium
// (written to --out, never committed):
//   head-3d-pick.png         2x2 after a ctrl-click on the skull over the left orbit (ct-bone, DAS):
//                            the crosshair where the ray's opacity reaches 0.5, on the frontal
//                            bone's surface, the slice panes there, planes in 3D
//   head-3d-pick-soft.png    the same click in the soft-tissue preset's composite (DAS): the
//                            crosshair where the ray's opacity reaches 0.5, in the skin over the bone
//   head-crop-handles.png    3D with the crop handles, the +x (patient's left) face dragged to
//                            the midline: the skull opened on the left
//   head-clip-plane.png      a clip plane through the crosshair facing the camera, from the left
//   head-clip-turned.png     that plane shift-dragged 60 px right and 30 px down (turned 30 and 15
//                            degrees about the view's axes through its handle)
//   head-gradient-opacity.png the TF editor with a gradient-opacity curve (uniform tissue faded)
//   head-clinical-preset.png Slicer's CT-Muscle preset from the imported clinical set
//
//   node scripts/viewer-3d-screenshots.mjs [--scan ../shared/data/ct_head_invesalius_0051/ct0051.nhdr]
//        [--out DIR] [--size 1600x1000]
// Needs `npm ci` in tests/e2e and the built CLI. Prints where the pick landed.
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { endSession, startSession } from '../bench/serve_session.mjs';
import { screenshotOptions } from './screenshot_options.mjs';

const { scan, dasray, out, width: w, height: h } = screenshotOptions();
mkdirSync(out, { recursive: true });
const session = await startSession(dasray, [scan]);
const page = await session.browser.newPage({ viewport: { width: w, height: h } });

// World points (LPS mm) on the head CT (ct0051.nhdr: x = 0.957 i, y = -0.957 j, z = 1.5 k).
const voxel = (i, j, k) => [0.9570312 * i, -0.9570312 * j, 1.5 * k];
const aboveLeftOrbit = voxel(155, 200, 58);

async function open(hash) {
  await page.goto(`${session.url}#${hash}`);
  await page.reload();
  await page.waitForFunction(() => window.dasray.header && !window.dasray.header.moving && window.dasray.header.projection,
    null, { timeout: 180000 });
  await page.waitForTimeout(500);
}
const still = (after) => page.waitForFunction((a) => { const d = window.dasray; return d.header && !d.header.moving &&
  d.header.seq > a && d.painted.seq === d.header.seq; }, after, { timeout: 180000 });
const cssOf = (p) => page.evaluate(async (p) => {
  const { project } = await import('/plane_outlines.js');
  const hd = window.dasray.header, q = project(hd.projection, p), r = document.getElementById('view').getBoundingClientRect();
  return [r.left + q[0] * r.width / hd.canvas_width, r.top + q[1] * r.height / hd.canvas_height];
}, p);
const shot = async (name) => { await page.waitForTimeout(600); await page.screenshot({ path: path.join(out, `${name}.png`) }); };

// 1. The pick.
await open('az=0&el=0&planes=1&preset=ct-bone&sw=400,40');
const at = await cssOf(aboveLeftOrbit);
await page.keyboard.down('Control');
await page.mouse.click(...at);
await page.keyboard.up('Control');
await page.waitForFunction(() => window.dasray.pick, null, { timeout: 60000 });
await page.waitForFunction((p) => ['axial', 'coronal', 'sagittal'].every((x) => window.dasray.panes[x].inFlight === null), null,
  { timeout: 60000 });
console.log('pick', JSON.stringify(await page.evaluate(() => ({ pick: window.dasray.pick,
  panes: Object.fromEntries(Object.entries(window.dasray.panes).map(([p, x]) => [p, [x.header.position_mm, x.header.index]])) }))));
await shot('head-3d-pick');
await open('az=0&el=0&planes=1&preset=ct-soft&mode=das&sw=400,40');
await page.evaluate(() => { window.dasray.pick = null; });
await page.keyboard.down('Control');
await page.mouse.click(...(await cssOf(aboveLeftOrbit)));
await page.keyboard.up('Control');
await page.waitForFunction(() => window.dasray.pick, null, { timeout: 60000 });
await page.waitForFunction(() => ['axial', 'coronal', 'sagittal'].every((x) => window.dasray.panes[x].inFlight === null), null,
  { timeout: 60000 });
console.log('soft pick', JSON.stringify(await page.evaluate(() => window.dasray.pick)));
await shot('head-3d-pick-soft');

// 2. Crop handles: drag the +x face to the middle.
await open('layout=3d&az=20&el=10&preset=ct-bone');
await page.evaluate(() => { document.getElementById('crop-clip').open = true; });
await page.check('#edit-crop');
const handle = await page.evaluate(async () => {
  const { faceHandles, fullCrop } = await import('/handles3d.js');
  const { project } = await import('/plane_outlines.js');
  const scan = (await (await fetch('/api/info')).json()).scan, hd = window.dasray.header;
  const f = faceHandles(scan, fullCrop(scan)).find((x) => x.key === 1);
  const mid = [...f.world]; mid[0] -= scan.spacing[0] * (scan.dims[0] / 2);
  const r = document.getElementById('view').getBoundingClientRect(), k = r.width / hd.canvas_width;
  const a = project(hd.projection, f.world), b = project(hd.projection, mid);
  return [[r.left + a[0] * k, r.top + a[1] * k], [r.left + b[0] * k, r.top + b[1] * k]];
});
let seq = await page.evaluate(() => window.dasray.seq);
await page.mouse.move(...handle[0]);
await page.mouse.down();
await page.mouse.move(...handle[1], { steps: 10 });
await page.mouse.up();
await still(seq);
console.log('crop', await page.inputValue('#crop'));
await shot('head-crop-handles');

// 3. Clip plane facing the camera, from the patient's left.
await open(`layout=3d&az=90&el=0&preset=ct-bone&cross=${voxel(128, 128, 54).join(',')}`);
await page.evaluate(() => { document.getElementById('crop-clip').open = true; });
seq = await page.evaluate(() => window.dasray.seq);
await page.click('#clip-face');
await still(seq);
console.log('clip', await page.inputValue('#clip'));
await shot('head-clip-plane');
await page.check('#edit-clip');
const grip = await cssOf(await page.evaluate(async () => {
  const { clipCentre, clipPolygon } = await import('/handles3d.js');
  return clipCentre(clipPolygon((await (await fetch('/api/info')).json()).scan, window.dasray.state.clip));
}));
seq = await page.evaluate(() => window.dasray.seq);
await page.keyboard.down('Shift');
await page.mouse.move(...grip);
await page.mouse.down();
await page.mouse.move(grip[0] + 60, grip[1] + 30, { steps: 10 });
await page.mouse.up();
await page.keyboard.up('Shift');
await still(seq);
console.log('turned clip', await page.inputValue('#clip'));
await shot('head-clip-turned');

// 4. Gradient opacity: soft tissue preset, uniform regions faded.
await open('layout=2x2&az=30&el=10&preset=ct-soft&go=0,0;60,1');
await page.click('#tf-toggle');
await shot('head-gradient-opacity');

// 5. A clinical preset.
await open('layout=2x2&az=30&el=10&preset=CT-Muscle&mode=das');
await shot('head-clinical-preset');
await endSession(session);
