// The clinical layout end to end (issue 19), in Debian's chromium against `dasray serve` on an
// asymmetric phantom (phantom_files.mjs) with a label map:
//  - the page opens in 2x2 (3D + axial + coronal + sagittal); each slice pane's PNG is, pixel
//    for pixel, what `dasray slice` writes for the same plane, position and window (thin, a MIP
//    slab, and with the labels);
//  - the orientation letters on every edge and the markers' sides agree (radiological);
//  - a click on a known voxel in the axial pane moves coronal and sagittal to its planes; the
//    wheel steps one slice;
//  - a distance between two points 50 mm apart reads 50.0 +- 0.5 mm and is kept in the URL; a
//    circle ROI on the uniform block reads 100 exactly;
//  - the label overlay sits on the labelled voxels and hiding a label removes it (slices, 3D);
//  - the layout at 1280x800 and 1920x1080, devicePixelRatio 1 and 2, and the 1-up layouts
//    (screenshots under --out as mpr-*.png).
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { args, check, failed, finish } from './lib.mjs';
import { startPhantomSession } from './phantom_session.mjs';
import { BOXES, worldOfVoxel } from './phantom_files.mjs';
import { differingPixels } from './page_pixels.mjs';

const opt = args();
const { dir, files, server, browser } = await startPhantomSession(opt, 'mpr', (files) => [files.scan, '--labels', files.labels]);
const PLANES = ['axial', 'coronal', 'sagittal'];
let code = 1;

// Waits until every slice pane has painted a slice newer than `after` (seq) and, with `where`,
// satisfying it: where(plane, header) -> bool.
async function slicesAfter(page, after = 0, where = null) {
  await page.waitForFunction(({ after, where }) => {
    const f = where ? new Function('plane', 'h', `return (${where})(plane, h);`) : null;
    return ['axial', 'coronal', 'sagittal'].every((p) => {
      const pane = window.dasray.panes[p];
      return pane.header && pane.painted > after && (!f || f(p, pane.header));
    });
  }, { after, where: where ? where.toString() : null }, { timeout: 60000 });
  return page.evaluate(() => window.dasray.seq);
}

function cliSlice(header, plane, extra = []) {
  const out = path.join(dir, `cli-${plane}-${extra.length ? 'x' : 'thin'}.png`);
  execFileSync(opt.dasray, ['slice', files.scan, '--plane', plane, '--position', String(header.position_mm),
    '--window', String(header.window), '--level', String(header.level), ...extra, '-o', out], { stdio: 'pipe' });
  return out;
}

const headers = (page) => page.evaluate(() => Object.fromEntries(
  Object.entries(window.dasray.panes).map(([p, pane]) => [p, pane.header])));

// The mean colour of a pane's PNG over a world box's voxels in its plane: [r, g, b].
function paneColourAt(page, plane, box) {
  return page.evaluate(async ({ plane, lo, hi }) => {
    const pane = window.dasray.panes[plane], h = pane.header;
    const d = (await pane.pixels()).data, sum = [0, 0, 0];
    let n = 0;
    for (let r = 0; r < h.height; ++r)
      for (let col = 0; col < h.width; ++col) {
        const p = [0, 1, 2].map((a) => h.origin[a] + h.right[a] * col * h.pixel_mm + h.down[a] * r * h.pixel_mm);
        // strictly inside (half a voxel in), so outlines at the edge are left out
        if (!p.every((v, a) => v > lo[a] + 0.5 && v < hi[a] - 0.5)) continue;
        for (let k = 0; k < 3; ++k) sum[k] += d[(r * h.width + col) * 4 + k];
        n += 1;
      }
    return n ? sum.map((s) => s / n) : null;
  }, { plane, lo: worldOfVoxel(box.lo), hi: worldOfVoxel(box.hi) });
}

try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const page = await context.newPage();
  page.on('pageerror', (e) => check(false, `page error: ${e.message}`));
  await page.goto(server.url);
  let seq = await slicesAfter(page);
  // The panes' first slices come from the boot script's requests (early_requests.js, sent before
  // app.js ran): adopted, still shown, and each what dasray slice (with the labels) writes.
  const early = await page.evaluate(() => ({ ...window.dasray.early,
    first: Object.fromEntries(Object.entries(window.dasray.panes).map(([p, pane]) => [p, [pane.frames[0].seq, pane.painted]])) }));
  const earlyHeaders = await headers(page);
  for (const [k, plane] of PLANES.entries()) {
    const [first, painted] = early.first[plane];
    const n = first === painted ? await differingPixels(page, plane, cliSlice(earlyHeaders[plane], plane, ['--labels', files.labels])) : -1;
    check(early.adopted.includes(plane) && first === k + 2 && n === 0,
      `${plane}: the boot's early slice (seq ${first}, adopted: ${early.adopted.join(' ')}) is the pane's first and equals dasray slice --labels (${n} pixels differ)`);
  }
  const layout = await page.evaluate(() => window.dasray.state.layout);
  const visible = await page.evaluate(() => [...document.querySelectorAll('#layout .pane')]
    .filter((p) => p.offsetWidth > 0).map((p) => `${p.dataset.pane} ${p.offsetWidth}x${p.offsetHeight}`));
  check(layout === '2x2' && visible.length === 4, `the page opens in the 2x2 layout (${visible.join(', ')})`);
  await page.waitForFunction(() => window.dasray.painted.seq > 0 && !window.dasray.painted.moving, null, { timeout: 60000 });
  await page.screenshot({ path: path.join(opt.out, 'mpr-1-opened.png') });

  // Labels off for the plain pixel comparison; the centre voxel's planes cross all markers.
  await page.uncheck('#labels-show');
  seq = await slicesAfter(page, seq, (p, h) => !h.labels);
  let hs = await headers(page);
  for (const plane of PLANES) {
    const n = await differingPixels(page, plane, cliSlice(hs[plane], plane));
    check(n === 0, `${plane}: the pane's slice equals dasray slice at ${hs[plane].position_mm} mm, W ${hs[plane].window} L ${hs[plane].level} (${n} pixels differ)`);
  }

  // The same pixels when they travel as PNG (a page on another machine).
  const pngPage = await context.newPage();
  await pngPage.goto(`${server.url}#senc=png&lbl=0`);
  await slicesAfter(pngPage);
  const pngHeaders = await headers(pngPage);
  const pngDiff = await differingPixels(pngPage, 'sagittal', cliSlice(pngHeaders.sagittal, 'sagittal'));
  check(pngHeaders.sagittal.format === 'png' && hs.sagittal.format === 'raw' && pngDiff === 0,
    `sent as PNG (a remote page) the sagittal slice is the same (${pngDiff} pixels differ; local pages get ${hs.sagittal.format})`);
  await pngPage.close();

  // An early answer that is not what the page asks for is not shown: the boot's axial request
  // altered on its way out (3 mm off the crosshair) is answered, dropped, and asked again.
  const altered = await context.newPage();
  await altered.addInitScript(() => {
    const send = WebSocket.prototype.send;
    WebSocket.prototype.send = function (data) {
      const m = typeof data === 'string' && data.startsWith('{"type":"slice"') ? JSON.parse(data) : null;
      return send.call(this, m && m.seq === 2 ? JSON.stringify({ ...m, position: m.position + 3 }) : data);
    };
  });
  await altered.goto(`${server.url}#lbl=0`);
  await slicesAfter(altered);
  // (the altered answer shown fails at once, not by a timeout)
  await altered.waitForFunction(() => window.dasray.panes.axial.painted > 4 || window.dasray.panes.axial.frames.some((f) => f.seq === 2),
    null, { timeout: 60000 });
  const alt = await altered.evaluate(() => {
    const pane = window.dasray.panes.axial;
    return { shown: pane.frames.map((f) => f.seq), rejected: Boolean(pane.earlyRejected), h: pane.header, z: window.dasray.state.cross[2] };
  });
  const altDiff = await differingPixels(altered, 'axial', cliSlice(alt.h, 'axial'));
  check(alt.rejected && !alt.shown.includes(2) && alt.h.position_mm === alt.z && altDiff === 0,
    `an altered early axial answer is not shown (rejected ${alt.rejected}, shown seqs ${alt.shown.join(',')}); the pane shows the crosshair's plane ${alt.h.position_mm} mm (${altDiff} pixels differ from dasray slice)`);
  await altered.close();

  // Orientation letters, and the markers on the sides they name.
  const letters = await page.evaluate(() => Object.fromEntries(
    ['axial', 'coronal', 'sagittal'].map((p) => [p, window.dasray.panes[p].letters()])));
  const want = { axial: 'RLAP', coronal: 'RLSI', sagittal: 'APSI' };
  for (const plane of PLANES) {
    const l = letters[plane], got = `${l.left}${l.right}${l.top}${l.bottom}`;
    check(got === want[plane], `${plane}: letters left/right/top/bottom ${got} (expected ${want[plane]})`);
  }
  const side = async (plane, box) => page.evaluate(({ plane, lo, hi }) => {
    const h = window.dasray.panes[plane].header, mid = lo.map((v, a) => (v + hi[a]) / 2);
    const q = mid.map((v, a) => v - h.origin[a]);
    const c = (q[0] * h.right[0] + q[1] * h.right[1] + q[2] * h.right[2]) / h.pixel_mm / h.width;
    const r = (q[0] * h.down[0] + q[1] * h.down[1] + q[2] * h.down[2]) / h.pixel_mm / h.height;
    return { x: c, y: r };
  }, { plane, lo: worldOfVoxel(box.lo), hi: worldOfVoxel(box.hi) });
  const bright = async (plane, box, value) => {
    const c = await paneColourAt(page, plane, box), h = hs[plane];
    const grey = Math.max(0, Math.min(255, Math.round(((value - (h.level - h.window / 2)) / h.window) * 255)));
    return c && Math.abs(c[0] - grey) < 1.5;
  };
  const left = await side('axial', BOXES.left), leftC = await side('coronal', BOXES.left);
  check(left.x > 0.6 && leftC.x > 0.6 && await bright('axial', BOXES.left, 1000) && await bright('coronal', BOXES.left, 1000),
    `the left marker shows on the image right (the L edge) in axial (${left.x.toFixed(2)}) and coronal (${leftC.x.toFixed(2)})`);
  const post = await side('axial', BOXES.posterior), postS = await side('sagittal', BOXES.posterior);
  check(post.y > 0.6 && postS.x > 0.6 && await bright('sagittal', BOXES.posterior, 700),
    `the posterior marker shows at the bottom of axial (${post.y.toFixed(2)}) and the right of sagittal (${postS.x.toFixed(2)})`);
  const sup = await side('coronal', BOXES.superior), supS = await side('sagittal', BOXES.superior);
  check(sup.y < 0.4 && supS.y < 0.4 && await bright('coronal', BOXES.superior, 500),
    `the superior marker shows at the top of coronal (${sup.y.toFixed(2)}) and sagittal (${supS.y.toFixed(2)})`);

  // Crosshair: click the left marker's voxel (83, 40, axial's k) in the axial pane.
  const k = hs.axial.index, target = worldOfVoxel([83, 40, k]);
  const at = await page.evaluate((p) => window.dasray.panes.axial.pageOf(p), target);
  await page.mouse.click(at.x, at.y);
  // The clicked pane keeps its plane; the other two follow.
  await page.waitForFunction((t) => Math.abs(window.dasray.panes.coronal.header.position_mm - t[1]) < 1e-6 &&
    Math.abs(window.dasray.panes.sagittal.header.position_mm - t[0]) < 1e-6, target, { timeout: 30000 }).catch(() => {});
  hs = await headers(page);
  check(Math.abs(hs.coronal.position_mm - target[1]) < 1e-6 && hs.coronal.index === 40 &&
    Math.abs(hs.sagittal.position_mm - target[0]) < 1e-6 && hs.sagittal.index === 83 && hs.axial.index === k,
    `a click on voxel (83, 40, ${k}) in axial moved coronal to P ${hs.coronal.position_mm} (index ${hs.coronal.index}) and sagittal to L ${hs.sagittal.position_mm} (index ${hs.sagittal.index})`);
  const sagMarker = await bright('sagittal', BOXES.left, 1000);
  check(sagMarker, 'the sagittal pane now cuts the left marker');
  await page.screenshot({ path: path.join(opt.out, 'mpr-2-crosshair.png') });

  // The wheel steps one slice.
  const before = hs.axial.index;
  const axialBox = await page.locator('.pane[data-pane="axial"] canvas.slice').boundingBox();
  await page.mouse.move(axialBox.x + axialBox.width / 2, axialBox.y + axialBox.height / 2);
  await page.mouse.wheel(0, -100);
  await page.waitForFunction((i) => window.dasray.panes.axial.header.index === i + 1, before, { timeout: 30000 }).catch(() => {});
  await page.keyboard.press('ArrowDown');
  await page.keyboard.press('ArrowDown');
  await page.waitForFunction((i) => window.dasray.panes.axial.header.index === i - 1, before, { timeout: 30000 }).catch(() => {});
  const after = await page.evaluate(() => window.dasray.panes.axial.header);
  check(after.index === before - 1 && Math.abs(after.position_mm - (hs.axial.position_mm - 1)) < 1e-6,
    `wheel up then two down arrows: axial index ${before} -> ${after.index}, ${after.position_mm} mm`);
  await page.keyboard.press('ArrowUp');
  await page.waitForFunction((i) => window.dasray.panes.axial.header.index === i, before, { timeout: 30000 }).catch(() => {});

  // The axial pane (pointer over it, keys on it) has its neighbours fetched (slice_cache.js): a
  // step onto one paints from the cache in the key's handler, and shows the server's slice for
  // that position (what dasray slice writes). A new slice window empties the cache: the next
  // step shows the new window's pixels, not a kept slice of the old window.
  await page.waitForFunction(() => window.dasray.panes.axial.cachedAt(1) && window.dasray.panes.axial.cachedAt(-1),
    null, { timeout: 30000 }).catch(() => {});
  const stepped = async (input) => {
    const n = await page.evaluate(() => window.dasray.panes.axial.frames.length);
    await input();
    await page.waitForFunction((k) => window.dasray.panes.axial.frames.length > k, n, { timeout: 30000 });
    return page.evaluate(() => ({ f: window.dasray.panes.axial.frames.at(-1), h: window.dasray.panes.axial.header }));
  };
  const hit = await stepped(() => page.keyboard.press('ArrowUp'));
  const hitDiff = await differingPixels(page, 'axial', cliSlice(hit.h, 'axial'));
  check(hit.f.cached && hit.h.index === before + 1 && hitDiff === 0,
    `a step onto a prefetched slice paints from the cache (${hit.f.cached}, index ${hit.h.index}), the server's pixels (${hitDiff} differ)`);
  const oldWl = [hit.h.window, hit.h.level], newW = Math.round(hit.h.window / 2);
  const setWl = async ([w, l]) => {
    await page.fill('#slice-window', String(w));
    await page.fill('#slice-level', String(l));
    await page.dispatchEvent('#slice-window', 'change');
    seq = await slicesAfter(page, seq, `(p, h) => h.window === ${w}`);
  };
  await setWl([newW, oldWl[1]]);
  const after1 = await stepped(() => page.mouse.wheel(0, 100));
  const newDiff = await differingPixels(page, 'axial', cliSlice(after1.h, 'axial'));
  check(after1.h.window === newW && after1.h.index === before && newDiff === 0,
    `after a new slice window (W ${newW}) a step shows that window's slice (W ${after1.h.window}, index ${after1.h.index}, ${newDiff} pixels differ from dasray slice)`);
  await setWl(oldWl);

  // Slab MIP 10 mm: equals dasray slice --slab 10 --slab-mode mip.
  await page.fill('#slab', '10');
  await page.dispatchEvent('#slab', 'change');
  seq = await slicesAfter(page, seq, (p, h) => h.slab_mm === 10);
  hs = await headers(page);
  const mipDiff = await differingPixels(page, 'coronal', cliSlice(hs.coronal, 'coronal', ['--slab', '10', '--slab-mode', 'mip']));
  check(mipDiff === 0 && hs.coronal.slab_planes === 11, `coronal 10 mm MIP slab equals dasray slice --slab 10 (${hs.coronal.slab_planes} planes, ${mipDiff} pixels differ)`);
  await page.screenshot({ path: path.join(opt.out, 'mpr-3-slab-mip.png') });
  await page.fill('#slab', '0');
  await page.dispatchEvent('#slab', 'change');
  seq = await slicesAfter(page, seq, (p, h) => h.slab_mm === 0);

  // Distance: voxel (25, 15) to (55, 55) in the axial plane: 30 and 40 mm apart, 50 mm.
  await page.selectOption('#tool', 'distance');
  const a = worldOfVoxel([25, 15, before]), b = worldOfVoxel([55, 55, before]);
  for (const p of [a, b]) {
    const s = await page.evaluate((q) => window.dasray.panes.axial.pageOf(q), p);
    await page.mouse.click(s.x, s.y);
  }
  const meas = await page.evaluate(() => window.dasray.state.meas);
  const length = meas && meas.b ? Math.hypot(...meas.a.map((v, i) => v - meas.b[i])) : NaN;
  const hash = await page.evaluate(() => location.hash);
  check(Math.abs(length - 50) <= 0.5 && /meas=axial:/.test(hash),
    `a distance between points 50 mm apart reads ${length.toFixed(2)} mm and is in the URL (${hash.match(/meas=[^&]*/)?.[0]})`);

  // Circle ROI on the uniform block: centre voxel (30, 20), radius 6 mm.
  await page.selectOption('#tool', 'roi');
  const c0 = await page.evaluate((q) => window.dasray.panes.axial.pageOf(q), worldOfVoxel([30, 20, before]));
  const c1 = await page.evaluate((q) => window.dasray.panes.axial.pageOf(q), worldOfVoxel([36, 20, before]));
  await page.mouse.move(c0.x, c0.y);
  await page.mouse.down();
  await page.mouse.move(c1.x, c1.y, { steps: 4 });
  await page.mouse.up();
  await page.waitForFunction(() => window.dasray.roi, null, { timeout: 30000 }).catch(() => {});
  const roi = await page.evaluate(() => window.dasray.roi);
  check(roi && roi.count > 90 && roi.mean === 100 && roi.sd === 0 && roi.min === 100 && roi.max === 100,
    `an ROI on the uniform block reads mean ${roi?.mean} SD ${roi?.sd} min ${roi?.min} max ${roi?.max} over ${roi?.count} pixels`);
  await page.screenshot({ path: path.join(opt.out, 'mpr-4-measurements.png') });

  // Labels: back on; the axial pane equals dasray slice --labels; label 1 (red) sits on the left marker.
  await page.check('#labels-show');
  seq = await slicesAfter(page, seq, (p, h) => h.labels);
  hs = await headers(page);
  const labelDiff = await differingPixels(page, 'axial', cliSlice(hs.axial, 'axial', ['--labels', files.labels]));
  check(labelDiff === 0, `axial with labels equals dasray slice --labels (${labelDiff} pixels differ)`);
  const onMarker = await paneColourAt(page, 'axial', BOXES.left);
  check(onMarker && onMarker[0] > onMarker[1] + 40, `label 1 tints the left marker red in axial (${onMarker?.map(Math.round)})`);
  const frame3d = async () => page.evaluate(() => {
    const c = document.getElementById('view'), g = c.getContext('2d'), d = g.getImageData(0, 0, c.width, c.height).data;
    let red = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 120 && d[i] > d[i + 1] * 2 && d[i] > d[i + 2] * 2) red += 1;
    return red;
  });
  await page.waitForFunction(() => window.dasray.header && window.dasray.header.labels && !window.dasray.painted.moving, null,
    { timeout: 60000 }).catch(() => {});
  const redShown = await frame3d();
  await page.screenshot({ path: path.join(opt.out, 'mpr-5-labels.png') });
  await page.uncheck('.label-row[data-label="1"] input[type=checkbox]');
  seq = await slicesAfter(page, seq, (p, h) => h.labels);
  const hiddenMarker = await paneColourAt(page, 'axial', BOXES.left);
  check(hiddenMarker && Math.abs(hiddenMarker[0] - hiddenMarker[1]) < 1,
    `hiding label 1 removes it from the slice (${hiddenMarker?.map(Math.round)})`);
  const s3 = await page.evaluate(() => window.dasray.seq);
  await page.waitForFunction((s) => window.dasray.painted.seq > s - 4 && !window.dasray.painted.moving &&
    window.dasray.frames.at(-1).seq >= s - 4, s3, { timeout: 60000 }).catch(() => {});
  await page.waitForTimeout(500);
  const redHidden = await frame3d();
  check(redShown > 50 && redHidden < redShown / 10, `the red label surface in 3D: ${redShown} red pixels shown, ${redHidden} hidden`);
  await page.check('.label-row[data-label="1"] input[type=checkbox]');

  // The 3D pane from the six views: the left marker lies where the server's camera projects it
  // (the frame's projection), lit there, on the side the orientation marker's L arrow points to.
  await page.uncheck('#labels-show');
  for (const view of ['anterior', 'posterior', 'left', 'right', 'superior', 'inferior']) {
    await page.click(`#views button[data-view="${view}"]`);
    // The still frame of this view: its camera looks along -toEye of the page's orbit frame.
    await page.waitForFunction(() => {
      const d = window.dasray, h = d.header, b = d.cameraBasis(d.state.az, d.state.el);
      return h && !d.painted.moving && !h.labels &&
        h.projection.forward.every((f, i) => Math.abs(f + b.toEye[i]) < 1e-6);
    }, null, { timeout: 90000 }).catch(() => {});
    const r = await page.evaluate(async ({ lo, hi }) => {
      const { project } = await import('./plane_outlines.js');
      const h = window.dasray.header, s = window.dasray.state, c = document.getElementById('view');
      const mid = lo.map((v, a) => (v + hi[a]) / 2), p = project(h.projection, mid);
      const basis = window.dasray.cameraBasis(s.az, s.el);
      const g = c.getContext('2d'), d = g.getImageData(Math.round(p[0]) - 1, Math.round(p[1]) - 1, 3, 3).data;
      let lit = 0;
      for (let i = 0; i < d.length; i += 4) lit = Math.max(lit, d[i] + d[i + 1] + d[i + 2]);
      return { x: p[0] / c.width, y: p[1] / c.height, lit, lRight: basis.right[0], lUp: basis.up[0] };
    }, { lo: worldOfVoxel(BOXES.left.lo), hi: worldOfVoxel(BOXES.left.hi) });
    const sideOk = (Math.abs(r.lRight) < 0.5 || Math.sign(r.x - 0.5) === Math.sign(r.lRight)) &&
      (Math.abs(r.lUp) < 0.5 || Math.sign(0.5 - r.y) === Math.sign(r.lUp));
    const facing = view === 'left';  // from the left the marker faces the camera; otherwise it may be hidden
    check(sideOk && (!facing || r.lit > 60), `3D ${view} view: the left marker projects to (${r.x.toFixed(2)}, ${r.y.toFixed(2)}), on the side of the marker's L arrow (${r.lRight.toFixed(2)} right, ${r.lUp.toFixed(2)} up)${facing ? `, lit ${r.lit}` : ''}`);
  }
  await page.click('#views button[data-view="anterior"]');
  await page.check('#labels-show');

  // "save layout" at 2x: the whole 2x2 layout at twice the CSS size, overlays burned in.
  await page.selectOption('#save-scale', '2');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-layout')]);
  const saved = path.join(opt.out, 'mpr-saved-layout@2x.png');
  await download.saveAs(saved);
  const png = readFileSync(saved);
  check(png.subarray(1, 4).toString() === 'PNG' && png.readUInt32BE(16) === 2560 && png.readUInt32BE(20) === 1600,
    `save layout at 2x wrote a ${png.readUInt32BE(16)}x${png.readUInt32BE(20)} PNG of the 1280x800 layout`);
  await context.close();

  // Layouts: 1280x800 and 1920x1080 at devicePixelRatio 1 and 2, and the 1-up layouts.
  for (const [w, h] of [[1280, 800], [1920, 1080]]) {
    for (const dpr of [1, 2]) {
      const ctx = await browser.newContext({ viewport: { width: w, height: h }, deviceScaleFactor: dpr });
      const p = await ctx.newPage();
      await p.goto(`${server.url}#planes=1`);
      await slicesAfter(p);
      await p.waitForFunction(() => window.dasray.painted.seq > 0 && !window.dasray.painted.moving, null, { timeout: 90000 });
      const sizes = await p.evaluate(() => [...document.querySelectorAll('#layout canvas.slice, #view')].map((c) =>
        [c.width, c.height, Math.round(c.clientWidth * devicePixelRatio), Math.round(c.clientHeight * devicePixelRatio)]));
      const sharp = sizes.every(([cw, ch, ew, eh]) => Math.abs(cw - Math.min(ew, 2048)) <= 1 && Math.abs(ch - Math.min(eh, 2048)) <= 1);
      check(sharp, `${w}x${h} @${dpr}x: every pane renders at devicePixelRatio (${sizes.map((s) => `${s[0]}x${s[1]}`).join(', ')})`);
      await p.screenshot({ path: path.join(opt.out, `mpr-layout-${w}x${h}@${dpr}x.png`) });
      if (w === 1280 && dpr === 1) {
        for (const one of ['3d', 'axial', 'coronal', 'sagittal']) {
          await p.click(`#layouts [data-layout="${one}"]`);
          await p.waitForTimeout(300);
          const shown = await p.evaluate(() => [...document.querySelectorAll('#layout .pane')].filter((e) => e.offsetWidth > 0)
            .map((e) => [e.dataset.pane, e.offsetWidth, e.offsetHeight]));
          check(shown.length === 1 && shown[0][0] === one && shown[0][1] === w && shown[0][2] === h &&
            (await p.evaluate(() => location.hash)).includes(`layout=${one}`),
            `the 1-up ${one} layout fills the window and is in the URL (${JSON.stringify(shown)})`);
          // A slice pane redraws its last slice at the new size; the 3D view renders anew.
          if (one === '3d') await p.waitForFunction(() => !window.dasray.painted.moving && window.dasray.painted.width === 1280, null, { timeout: 60000 }).catch(() => {});
          await p.screenshot({ path: path.join(opt.out, `mpr-1up-${one}.png`) });
        }
      }
      await ctx.close();
    }
  }
  // Orientation: flipping i in the patient frame puts the left marker on the patient's right,
  // the image left of the axial pane (the server re-prepares the scan).
  const op = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await op.goto(`${server.url}#lbl=0`);
  await slicesAfter(op);
  const scanBefore = await op.evaluate(() => window.dasray.panes.axial.header.scan_id);
  await op.click('details:has([data-flip]) > summary');
  await op.click('[data-flip="x"]');
  await op.waitForFunction(() => document.getElementById('orient-now').textContent === 'now RPS', null, { timeout: 60000 }).catch(() => {});
  // The re-prepared scan has a new id: every pane shows it (not a count of requests: those may
  // have left before the text changed, and sat a 60 s timeout out).
  await slicesAfter(op, 0, `(p, h) => h.scan_id !== ${scanBefore}`).catch(() => {});
  await op.waitForTimeout(500);
  const flipped = await op.evaluate(() => ({ info: document.getElementById('orient-now').textContent,
    letters: window.dasray.panes.axial.letters() }));
  const leftAfter = await op.evaluate(async () => {
    // Where the bright marker is now: the mean column of the white pixels in the axial slice.
    const pane = window.dasray.panes.axial, d = (await pane.pixels()).data, w = pane.header.width;
    let sum = 0, n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 250) { sum += (i / 4) % w; n += 1; }
    return n ? sum / n / w : NaN;
  });
  check(flipped.info === 'now RPS' && leftAfter < 0.4 && flipped.letters.right === 'L',
    `flip i: the scan is ${flipped.info}, the marker moved to the image left (${leftAfter.toFixed(2)}), the right edge still reads ${flipped.letters.right}`);
  await op.screenshot({ path: path.join(opt.out, 'mpr-6-flipped.png') });
  await op.close();
  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
}
await finish(browser, server, code);
