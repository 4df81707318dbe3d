// The 3D pane's clinical tools end to end (issue 19), in Debian's chromium against `dasray serve`
// on the asymmetric phantom (phantom_files.mjs), served with --root so the file picker works:
//  - ctrl-click on the left marker's face from the patient's left puts the crosshair on the
//    surface point the das-iso crossing gives analytically, and the slice panes follow; in the
//    DAS composite the same click picks inside the face (opacity 0.5); a click on empty space
//    says so;
//  - "centre" makes the camera orbit the crosshair: it stays at the image centre from any side;
//  - dragging the crop box's +x face handle moves that face by the pixels' worth of voxels and
//    cuts the marker away; the clip plane's handle moves the plane along its normal (facing the
//    eye: by vertical motion; seen side-on: by its screen image); shift-dragging it turns the
//    plane about the view's axes through the handle, kept in the URL;
//  - a gradient-opacity curve of 0 makes the view empty, of 1 gives the picture without one;
//  - the clinical presets are in the menu, grouped; CT-Bone's picture equals `dasray render
//    --preset CT-Bone`'s, CT-MIP switches to MIP;
//  - a label map opened through the file picker shows on the slices as `dasray slice --labels`.
// Screenshots under --out as clinical3d-*.png.
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { args, check, failed, finish } from './lib.mjs';
import { startPhantomSession } from './phantom_session.mjs';
import { differingPixels } from './page_pixels.mjs';

const opt = args();
const { dir, files, server, browser } = await startPhantomSession(opt, 'clinical3d', (files, dir) => [files.scan, '--root', dir]);
let code = 1;

// The header of the next still 3D frame after `after` (seq), once it is painted.
async function stillAfter(page, after) {
  await page.waitForFunction((after) => {
    const d = window.dasray, h = d.header;
    return h && !h.moving && h.seq > after && h.projection && d.painted.seq === h.seq && d.still && d.still.seq === h.seq;
  }, after, { timeout: 60000 });
  return page.evaluate(() => window.dasray.header);
}

// A world point's canvas pixel in the last frame, and its CSS position on the page.
const projectWorld = (page, p) => page.evaluate(async (p) => {
  const { project } = await import('/plane_outlines.js');
  const h = window.dasray.header, q = project(h.projection, p);
  const r = document.getElementById('view').getBoundingClientRect();
  return { px: q, css: [r.left + q[0] * (r.width / h.canvas_width), r.top + q[1] * (r.height / h.canvas_height)],
    perCss: h.canvas_width / r.width };
}, p);

// The clip plane's handle: the centre of the polygon where the plane cuts the volume (world mm).
const clipHandle = (page) => page.evaluate(async () => {
  const { clipCentre, clipPolygon } = await import('/handles3d.js');
  const scan = (await (await fetch('/api/info')).json()).scan;
  return clipCentre(clipPolygon(scan, window.dasray.state.clip));
});

// Mean brightness of the 3D canvas in a (2r+1)^2 pixel square around canvas pixel (x, y).
const brightnessAt = (page, [x, y], r = 3) => page.evaluate(({ x, y, r }) => {
  const c = document.getElementById('view'), d = c.getContext('2d').getImageData(Math.round(x) - r, Math.round(y) - r, 2 * r + 1, 2 * r + 1).data;
  let s = 0;
  for (let i = 0; i < d.length; i += 4) s += (d[i] + d[i + 1] + d[i + 2]) / 3;
  return s / (d.length / 4);
}, { x, y, r });

// Shows the current state with `change` applied; returns the sequence number before it, so
// stillAfter() waits for a frame sent after it (one in flight, or a wish waiting behind it,
// would otherwise pass for it).
const show = (page, change) => page.evaluate((change) => {
  const s = structuredClone(window.dasray.state), before = window.dasray.seq;
  Object.assign(s, change);
  window.dasray.show(s);
  return before;
}, change);

async function drag(page, from, to, steps = 8) {
  await page.mouse.move(...from);
  await page.mouse.down();
  await page.mouse.move(...to, { steps });
  await page.mouse.up();
}

try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('pageerror', (e) => console.log(`page error: ${e.message}`));
  // The left marker (index x 78..88, value 1000, all else 0 around it) seen from the patient's
  // left: with T = 300 its face is where the trilinear value crosses 300 between voxels 88
  // (1000) and 89 (0), index 88.7, world x = -48 + 88.7 = 40.7; its centre is y = z = 0.
  await page.goto(`${server.url}#layout=3d&az=90&el=0&iso=300&mode=das-iso`);
  let h = await stillAfter(page, 0);
  const face = [40.7, 0, 0];
  let at = await projectWorld(page, face);
  await page.keyboard.down('Control');
  await page.mouse.click(...at.css);
  await page.keyboard.up('Control');
  await page.waitForFunction(() => window.dasray.pick, null, { timeout: 30000 });
  const pick = await page.evaluate(() => window.dasray.pick);
  check(pick.hit && Math.abs(pick.point[0] - 40.7) < 0.02 && Math.abs(pick.point[1]) < 1 && Math.abs(pick.point[2]) < 1,
    `ctrl-click on the marker's face picks (${pick.point && pick.point.map((x) => x.toFixed(3))}), the face at x = 40.7 mm (T ${pick.isovalue})`);
  const cross = await page.evaluate(() => window.dasray.state.cross);
  check(cross.every((x, i) => x === pick.point[i]), 'the crosshair moved to the picked point');
  // The slice panes follow (each at the crosshair's coordinate, on its nearest voxel plane).
  await page.waitForFunction((c) => ['axial', 'coronal', 'sagittal'].every((p) => {
    const hd = window.dasray.panes[p].header, axis = { axial: 2, coronal: 1, sagittal: 0 }[p];
    return hd && Math.abs(hd.position_mm - c[axis]) <= 0.5 + 1e-6;
  }), cross, { timeout: 30000 }).then(() => check(true, 'the three slice panes moved to the picked point'),
    () => check(false, 'the three slice panes moved to the picked point'));
  const sag = await page.evaluate(() => window.dasray.panes.sagittal.header);
  check(sag.index === 89 || sag.index === 88, `sagittal pane at index ${sag.index} (the face lies between 88 and 89)`);
  // In the DAS composite the pick is where the ray's opacity reaches 0.5 (or its largest
  // contribution), on the same pixel's ray: just inside the face, not on it.
  await page.evaluate(() => { window.dasray.pick = null; });
  let before0 = await show(page, { mode: 'das' });
  await stillAfter(page, before0);
  await page.keyboard.down('Control');
  await page.mouse.click(...at.css);
  await page.keyboard.up('Control');
  await page.waitForFunction(() => window.dasray.pick, null, { timeout: 30000 });
  const inside = await page.evaluate(() => window.dasray.pick);
  check(inside.hit && ['opacity 0.5', 'max contribution'].includes(inside.rule) && inside.point[0] < 40.7 &&
    inside.point[0] > 40.7 - 10 && Math.abs(inside.point[1] - pick.point[1]) < 0.05,
    `in the DAS composite the pick (${inside.rule}) is inside the marker on the same ray: x = ${inside.point && inside.point[0].toFixed(3)}`);
  check((await page.textContent('#message')).includes(inside.rule), 'and the page names the rule');
  await page.evaluate(() => { window.dasray.pick = null; });
  before0 = await show(page, { cross: pick.point });  // the rest runs in the DAS composite
  await stillAfter(page, before0);
  // A ctrl-click on empty space (the image corner) finds nothing.
  await page.evaluate(() => { window.dasray.pick = null; });
  const r = await page.evaluate(() => { const b = document.getElementById('view').getBoundingClientRect(); return [b.right - 300, b.top + 5]; });
  await page.keyboard.down('Control');
  await page.mouse.click(...r);
  await page.keyboard.up('Control');
  await page.waitForFunction(() => window.dasray.pick, null, { timeout: 30000 });
  check(!(await page.evaluate(() => window.dasray.pick.hit)), 'a ctrl-click on empty space hits nothing');
  check((await page.textContent('#message')).includes('no surface'), 'and the page says so');
  check((await page.evaluate(() => window.dasray.state.cross)).every((x, i) => x === cross[i]), 'the crosshair stays');

  // Centre on the crosshair: from other sides, the crosshair stays at the image centre.
  await page.click('#orbit-centre');
  for (const az of [30, -40, 150]) {
    const before = await show(page, { az, el: 15 });
    h = await stillAfter(page, before);
    at = await projectWorld(page, cross);
    const off = Math.hypot(at.px[0] - h.canvas_width / 2, at.px[1] - h.canvas_height / 2);
    check(off < 1.5, `orbiting the crosshair (azimuth ${az}): it projects ${off.toFixed(2)} px from the image centre`);
  }
  check(page.url().includes('oc='), 'the orbit centre is in the URL');
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-pick-orbit.png') });

  // Crop handles, from the front (the patient's left, +x, on the image right).
  let before = await show(page, { az: 0, el: 0, oc: null, iso: null });
  h = await stillAfter(page, before);
  const marker = [35, 0, 0];  // the left marker's centre, world
  at = await projectWorld(page, marker);
  const bright = await brightnessAt(page, at.px);
  await page.evaluate(() => { document.getElementById('crop-clip').open = true; });
  await page.check('#edit-crop');
  const handle = await page.evaluate(async () => {
    const { faceHandles, fullCrop } = await import('/handles3d.js');
    const { project } = await import('/plane_outlines.js');
    const d = window.dasray, s = d.state, h = d.header;
    const scan = await (await fetch('/api/info')).json();
    const f = faceHandles(scan.scan, fullCrop(scan.scan)).find((x) => x.key === 1);
    const p = project(h.projection, f.world), q = project(h.projection, [f.world[0] - 1, f.world[1], f.world[2]]);
    const r = document.getElementById('view').getBoundingClientRect(), k = r.width / h.canvas_width;
    return { css: [r.left + p[0] * k, r.top + p[1] * k], cssPerVoxel: (p[0] - q[0]) * k, crop: s.crop };
  });
  const voxels = 30;
  await drag(page, handle.css, [handle.css[0] - voxels * handle.cssPerVoxel, handle.css[1]]);
  const crop = await page.evaluate(() => window.dasray.state.crop);
  check(crop && Math.abs(crop[1] - (95 - voxels)) <= 1 && crop[0] === 0 && crop[5] === 63,
    `dragging the +x face's handle ${voxels} voxels' worth moves x1 to ${crop && crop[1]} (expected ${95 - voxels} +- 1)`);
  h = await stillAfter(page, h.seq);
  const cropped = await brightnessAt(page, at.px);
  check(bright > 60 && cropped < bright / 4, `the marker is cut away (brightness ${bright.toFixed(0)} -> ${cropped.toFixed(0)})`);
  check((await page.inputValue('#crop')) === crop.join(','), 'the crop field shows the dragged box');
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-crop-handles.png') });
  await page.click('#crop-clear');
  await page.uncheck('#edit-crop');

  // The clip plane: through the crosshair facing the eye, then dragged away from it.
  before = await show(page, { cross: [35, 0, 0] });
  h = await stillAfter(page, before);
  await page.click('#clip-face');
  const clip0 = await page.evaluate(() => window.dasray.state.clip);
  check(Math.abs(clip0[1] + 1) < 1e-6 && Math.abs(clip0[3]) < 1e-6, `"clip ⟂ view" from the front: normal towards the eye, through the crosshair (${clip0})`);
  h = await stillAfter(page, h.seq);
  let c = await clipHandle(page);
  let cAt = await projectWorld(page, c);
  await drag(page, cAt.css, [cAt.css[0], cAt.css[1] - 100]);
  const clip1 = await page.evaluate(() => window.dasray.state.clip);
  check(clip1[3] < -5, `dragging the plane's handle up moves it away from the eye: d ${clip0[3]} -> ${clip1[3].toFixed(2)} mm`);
  h = await stillAfter(page, h.seq);
  check((await brightnessAt(page, at.px)) < bright / 4, 'the marker, in front of the plane, is clipped away');
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-clip-plane.png') });
  // Seen side-on (from the patient's left), the normal (anterior) points to the image left: a
  // drag of N px to the right moves the plane N / (px per mm) mm posteriorly.
  before = await show(page, { az: 90 });
  h = await stillAfter(page, before);
  c = await clipHandle(page);
  cAt = await projectWorld(page, c);
  const cAt1 = await projectWorld(page, [c[0], c[1] - 1, c[2]]);
  const cssPerMm = Math.hypot(cAt1.css[0] - cAt.css[0], cAt1.css[1] - cAt.css[1]);
  await drag(page, cAt.css, [cAt.css[0] + 60, cAt.css[1]]);
  const clip2 = await page.evaluate(() => window.dasray.state.clip);
  const expected = clip1[3] - 60 / cssPerMm;
  check(Math.abs(clip2[3] - expected) < 0.05 * Math.abs(60 / cssPerMm),
    `side-on, a 60 px drag moves the plane ${(clip1[3] - clip2[3]).toFixed(2)} mm (expected ${(60 / cssPerMm).toFixed(2)})`);
  // Shift-drag on the handle turns the plane about the view's up axis (superior) through the
  // handle's point, half a degree a pixel: 60 px right turns the anterior normal 30 degrees
  // towards the eye (+x, the patient's left); the turned plane is in the URL.
  h = await stillAfter(page, h.seq);
  c = await clipHandle(page);
  cAt = await projectWorld(page, c);
  const stillBytes = () => page.evaluate(() => window.dasray.still.blob.arrayBuffer().then((b) => [...new Uint8Array(b)].join()));
  const movedPicture = await stillBytes();
  await page.keyboard.down('Shift');
  await drag(page, cAt.css, [cAt.css[0] + 60, cAt.css[1]]);
  await page.keyboard.up('Shift');
  const clip3 = await page.evaluate(() => window.dasray.state.clip);
  const n3 = clip3.slice(0, 3), turn = Math.acos(Math.max(-1, Math.min(1, -n3[1] / Math.hypot(...n3)))) * 180 / Math.PI;
  check(Math.abs(turn - 30) < 0.5 && n3[0] > 0 && Math.abs(n3[2]) < 1e-6 && Math.abs(Math.hypot(...n3) - 1) < 1e-9,
    `shift-drag turns the plane 30 degrees about the view's up axis towards the eye: normal ${n3.map((x) => x.toFixed(3))} (${turn.toFixed(2)} degrees)`);
  check(Math.abs(n3[0] * c[0] + n3[1] * c[1] + n3[2] * c[2] - clip3[3]) < 1e-6, 'the turned plane still passes through the handle');
  check(page.url().includes(`clip=${clip3.join(',')}`), 'the turned plane is in the URL');
  h = await stillAfter(page, h.seq);
  check((await stillBytes()) !== movedPicture, 'the picture shows the turned cut');
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-clip-turned.png') });
  // A drag down turns the side facing the eye down, about the view's right axis: 40 px, 20 degrees.
  const pr3 = await page.evaluate(() => window.dasray.header.projection);
  const dotv = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  c = await clipHandle(page);  // the turned plane's handle has moved with its polygon
  cAt = await projectWorld(page, c);
  await page.keyboard.down('Shift');
  await drag(page, cAt.css, [cAt.css[0], cAt.css[1] + 40]);
  await page.keyboard.up('Shift');
  const n4 = (await page.evaluate(() => window.dasray.state.clip)).slice(0, 3);
  const b3 = -dotv(n3, pr3.forward), u3 = dotv(n3, pr3.up), s20 = Math.sin(Math.PI / 9), c20 = Math.cos(Math.PI / 9);
  check(Math.abs(dotv(n4, pr3.up) - (u3 * c20 - b3 * s20)) < 1e-6 && Math.abs(dotv(n4, pr3.right) - dotv(n3, pr3.right)) < 1e-6,
    `a 40 px shift-drag down turns the normal 20 degrees about the view's right axis: up component ${dotv(n4, pr3.up).toFixed(3)}`);
  await page.click('#clip-clear');
  await page.uncheck('#edit-clip');

  // Gradient opacity: one point at opacity 0 empties the picture; dragged to 1 it is the
  // picture without a curve.
  before = await show(page, { az: 0 });
  h = await stillAfter(page, before);
  const plain = await page.evaluate(() => window.dasray.still.blob.arrayBuffer().then((b) => [...new Uint8Array(b)]));
  const maxBright = () => page.evaluate(() => {
    const c = document.getElementById('view'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let m = 0;
    for (let i = 0; i < d.length; i += 4) m = Math.max(m, d[i], d[i + 1], d[i + 2]);
    return m;
  });
  const lit = await maxBright();
  await page.click('#tf-toggle');
  const go = await page.evaluate(() => {
    const r = document.getElementById('go-canvas').getBoundingClientRect();
    return { x: r.left + r.width / 2, bottom: r.bottom - 4, top: r.top + 2 };
  });
  await page.mouse.click(go.x, go.bottom);
  const goPoints = await page.evaluate(() => window.dasray.state.go);
  check(goPoints && goPoints.length === 1 && goPoints[0][1] === 0, `a click in the curve adds a point at opacity 0 (${JSON.stringify(goPoints)})`);
  h = await stillAfter(page, h.seq);
  const empty = await maxBright();
  check(lit > 100 && empty <= 2, `gradient opacity 0 everywhere: the view goes empty (max ${lit} -> ${empty})`);
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-gradient-zero.png') });
  await drag(page, [go.x, go.bottom], [go.x, go.top - 20]);
  check((await page.evaluate(() => window.dasray.state.go[0][1])) === 1, 'dragged to the top: opacity 1');
  h = await stillAfter(page, h.seq);
  const one = await page.evaluate(() => window.dasray.still.blob.arrayBuffer().then((b) => [...new Uint8Array(b)]));
  check(one.length === plain.length && one.every((x, i) => x === plain[i]), 'a constant 1 renders the picture without a curve, byte for byte');
  check(page.url().includes('go='), 'the curve is in the URL');
  await page.click('#go-reset');

  // The clinical presets, grouped.
  const groups = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#preset optgroup')]
    .map((g) => [g.label, [...g.children].map((o) => o.value)])));
  check((groups['clinical CT'] || []).length === 10 && (groups['clinical MR'] || []).length === 4 &&
    (groups['clinical other'] || []).includes('X-ray'), `the clinical presets in their groups: ${JSON.stringify(groups)}`);
  await page.selectOption('#preset', 'CT-MIP');
  check((await page.evaluate(() => window.dasray.state.mode)) === 'mip', 'CT-MIP switches to MIP');
  await page.selectOption('#preset', 'CT-Bone');
  check((await page.evaluate(() => window.dasray.state.mode)) === 'das', 'CT-Bone returns to the DAS default');
  // The still of the last request sent, not CT-MIP's, which can land after CT-Bone is picked
  // (seen once at load 10). CT-Bone's still waits behind CT-MIP's if that is in flight and is
  // sent as CT-MIP's lands, in the same task, so "the still is the newest request's" holds
  // only for CT-Bone's.
  await page.waitForFunction(() => {
    const d = window.dasray, h = d.header;
    return h && !h.moving && h.seq === d.seq && d.painted.seq === h.seq && d.still && d.still.seq === h.seq;
  }, null, { timeout: 60000 });
  h = await page.evaluate(() => window.dasray.header);
  const cli = path.join(dir, 'cli-ct-bone.png');
  execFileSync(opt.dasray, ['render', files.scan, '--preset', 'CT-Bone', '--mode', 'das', '--fit', 'box',
    '--size', `${h.canvas_width}x${h.canvas_height}`, '--azimuth', '0', '--elevation', '0', '-o', cli], { stdio: 'pipe' });
  const presetDiff = await differingPixels(page, '3d', cli);
  check(presetDiff === 0, `CT-Bone in the viewer equals 'dasray render --preset CT-Bone' (${presetDiff} pixels differ)`);
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-ct-bone.png') });
  check((await page.evaluate(() => window.dasray.errors.length)) === 0, 'no message was refused');

  // A label map through the file picker.
  check(await page.isVisible('#labels-file'), 'the file picker offers a label map');
  const seq0 = await page.evaluate(() => window.dasray.seq);
  await page.selectOption('#labels-file', 'labels.nhdr');
  await page.waitForFunction((after) => ['axial', 'coronal', 'sagittal'].every((p) => {
    const hd = window.dasray.panes[p].header;
    return hd && hd.labels && window.dasray.panes[p].painted > after;
  }), seq0, { timeout: 60000 });
  const ax = await page.evaluate(() => window.dasray.panes.axial.header);
  const cliLabels = path.join(dir, 'cli-axial-labels.png');
  execFileSync(opt.dasray, ['slice', files.scan, '--plane', 'axial', '--position', String(ax.position_mm),
    '--window', String(ax.window), '--level', String(ax.level), '--labels', files.labels, '-o', cliLabels], { stdio: 'pipe' });
  const labelDiff = await differingPixels(page, 'axial', cliLabels);
  check(labelDiff === 0, `the label map opened in the page shows as 'dasray slice --labels' (${labelDiff} pixels differ)`);
  check(!(await page.isHidden('#labels-section')), 'the label list appears');
  await page.screenshot({ path: path.join(opt.out, 'clinical3d-labels-picker.png') });

  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
  code = 1;
}
await finish(browser, server, code);
