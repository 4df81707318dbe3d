// Benchmark (not a test) of the viewer's slice panes: wheel scrolling through the axial pane of
// the 2x2 layout in headless Chromium, on localhost, for a scan with 512x512 axial slices.
//
//   node bench/serve_scroll.mjs [--scan FILE] [--dasray build/release/dasray] [--steps 40]
//        [--seconds 4] [--slab 0] [--viewport 1280x800] [--input wheel|key]
//
// --input key steps with the up/down arrows (the pane focused) instead of the wheel: Chrome
// dispatches a key at once, a wheel event with the next animation frame.
// Two runs: single steps (one wheel notch, wait for its slice to be painted, repeat) give the
// input-to-paint latency of one slice step; continuous scrolling (a notch every 16 ms) gives
// the slices painted per second and their latency while input keeps coming. Also reports the
// server's reslice+window ("render_ms") and PNG encode times. "input_to_paint" ends when the
// slice is drawn into the pane's canvas, "input_to_next_frame" after the next frame's paint
// (the rendering steps that show it); "from_cache": steps painted from the pane's cache of its
// neighbours (slice_cache.js) in the input's handler, without a round trip. Default scan: the shared 512x512
// MR series (../shared/data/dicom_mr_brain_tcia_vsseg). Needs `npm ci` in tests/e2e.
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { endSession, startSession } from './serve_session.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const scan = arg('--scan', path.join(here, '..', '..', 'shared', 'data', 'dicom_mr_brain_tcia_vsseg'));
const dasray = arg('--dasray', path.join(here, '..', 'build', 'release', 'dasray'));
const steps = Number(arg('--steps', 40));
const seconds = Number(arg('--seconds', 4));
const slab = Number(arg('--slab', 0));
const input = arg('--input', 'wheel');
const [vw, vh] = arg('--viewport', '1280x800').split('x').map(Number);
if (!existsSync(scan)) throw new Error(`no scan at ${scan}: pass --scan FILE`);
const session = await startSession(dasray, [scan]);
const { url, browser } = session;
const page = await browser.newPage({ viewport: { width: vw, height: vh } });
await page.goto(`${url}#slab=${slab}`);
await page.waitForFunction(() => ['axial', 'coronal', 'sagittal'].every((p) => window.dasray.panes[p].header),
  null, { timeout: 120000 });
await page.waitForFunction(() => window.dasray.painted.seq > 0 && !window.dasray.painted.moving, null, { timeout: 120000 });
await page.waitForTimeout(500);
const axial = await page.evaluate(() => window.dasray.panes.axial.header);
console.error(`axial slices ${axial.width}x${axial.height}, ${axial.index_count} planes; scrolling`);
const box = await page.locator('.pane[data-pane="axial"] canvas.slice').boundingBox();
await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
if (input === 'key') await page.focus('.pane[data-pane="axial"] canvas.slice');
// One slice towards the higher index (dir < 0, as the wheel's up) or the lower.
const step = (d) => (input === 'key' ? page.keyboard.press(d < 0 ? 'ArrowUp' : 'ArrowDown') : page.mouse.wheel(0, d * 100));
const pct = (v, p) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor(p * s.length))] : NaN; };
const framesSince = (n) => page.evaluate((k) => window.dasray.panes.axial.frames.slice(k), n);
const frameCount = () => page.evaluate(() => window.dasray.panes.axial.frames.length);

// Single steps: up through the volume and back (the wheel direction flips at the ends).
let start = await frameCount(), dir = -1;
for (let i = 0; i < steps; ++i) {
  const { index, index_count: n } = await page.evaluate(() => window.dasray.panes.axial.header);
  if (index + (dir < 0 ? 1 : -1) < 0 || index + (dir < 0 ? 1 : -1) >= n) dir = -dir;
  const before = await frameCount();
  await step(dir);
  await page.waitForFunction((b) => window.dasray.panes.axial.frames.length > b, before, { timeout: 30000 });
}
const single = (await framesSince(start)).filter((f) => f.latency != null);

// Continuous: a notch every 16 ms for `seconds`.
start = await frameCount();
const t0 = Date.now();
let k = 0;
while (Date.now() - t0 < seconds * 1000) {
  const { index, index_count: n } = await page.evaluate(() => window.dasray.panes.axial.header);
  if (index <= 1) dir = 1; else if (index >= n - 2) dir = -1;
  await step(-dir);
  await page.waitForTimeout(16);
  k += 1;
}
await page.waitForTimeout(300);
const cont = (await framesSince(start)).filter((f) => f.latency != null);
const span = cont.length > 1 ? (cont.at(-1).at - cont[0].at) / 1000 : NaN;
const f1 = (x) => Number(x.toFixed(1));
// Fields an older page does not report are left out (null).
const stats = (v) => { v = v.filter((x) => x != null); return v.length ? { p50: f1(pct(v, 0.5)), p95: f1(pct(v, 0.95)) } : null; };
const report = {
  scan: path.basename(scan), input, slice: `${axial.width}x${axial.height}`, slab_mm: slab, viewport: `${vw}x${vh}`,
  single_step: { steps: single.length, from_cache: single.filter((f) => f.cached).length,
    input_to_paint_ms: stats(single.map((f) => f.latency)),
    input_to_next_frame_ms: stats(single.map((f) => f.next_paint_latency)),
    send_to_paint_ms: stats(single.map((f) => f.round_trip)),
    input_to_handler_ms: stats(single.map((f) => f.handler_delay)), send_to_arrival_ms: stats(single.map((f) => f.arrive_ms)),
    arrival_to_paint_ms: stats(single.map((f) => f.after_arrive_ms)), server_queue_ms: stats(single.map((f) => f.queue_ms)),
    page_decode_ms: stats(single.map((f) => f.decode_ms)), page_draw_ms: stats(single.map((f) => f.draw_ms)),
    server_reslice_ms: stats(single.map((f) => f.render_ms)), server_png_ms: stats(single.map((f) => f.encode_ms)) },
  continuous: { wheel_events: k, slices_painted: cont.length, slices_per_s: f1(cont.length / span),
    from_cache: cont.filter((f) => f.cached).length, input_to_paint_ms: stats(cont.map((f) => f.latency)),
    input_to_next_frame_ms: stats(cont.map((f) => f.next_paint_latency)) },
};
console.log(JSON.stringify(report, null, 2));
await endSession(session);
