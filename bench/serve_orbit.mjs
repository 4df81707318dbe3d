// Benchmark (not a test) of dasray serve's interaction: a scripted 5-second left-drag orbit in
// headless Chromium against a real head CT at a 512x512 view, on localhost.
//
//   node bench/serve_orbit.mjs [--scan FILE] [--dasray build/release/dasray] [--seconds 5] [--mode das]
//
// Reports input-to-paint latency (p50/p95) of frames shown while dragging, frames/s while
// dragging (mean, and p10 of the per-frame rate 1000/interval), the still frame's latency after
// pointer-up, and the quality of moving frames: the page keeps a few moving frames as painted
// (upscaled by the canvas) and PSNR (RGB) and SSIM (luma, 8x8 blocks) are computed against the
// still frame of the same camera. Needs `npm ci` in tests/e2e (playwright-core) and chromium.
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { endSession, startSession } from './serve_session.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const scan = arg('--scan', ['/usr/share/invesalius/samples/Cranium.inv3',
  '/usr/share/doc/invesalius-examples/examples/Cranium.inv3'].find(existsSync));
const dasray = arg('--dasray', path.join(here, '..', 'build', 'release', 'dasray'));
const seconds = Number(arg('--seconds', 5));
const mode = arg('--mode', 'das');
if (!scan) throw new Error('no scan: pass --scan FILE (Debian invesalius-examples has Cranium.inv3)');
const session = await startSession(dasray, [scan]);
const { url, browser } = session;
const page = await browser.newPage({ viewport: { width: 512, height: 512 } });
await page.goto(`${url}#mode=${mode}&layout=3d`);
const stillAfter = (s) => page.waitForFunction((x) => window.dasray.painted.seq > x && !window.dasray.painted.moving, s,
  { timeout: 120000 });
console.error(`serving ${url}; waiting for the first still frame`);
await stillAfter(0);
await page.waitForTimeout(500);
console.error('orbiting');

const pct = (v, p) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor(p * s.length))] : NaN; };
const startFrames = await page.evaluate(() => window.dasray.frames.length);
await page.mouse.move(300, 256);  // right of the panel
await page.mouse.down();
const t0 = Date.now();
let x = 300, step = 0;
while (Date.now() - t0 < seconds * 1000) {
  x += 3;  // ~180 px/s at 60 Hz events: a steady orbit of ~72 degrees/s
  await page.mouse.move(x, 256 + 20 * Math.sin(step / 40));
  if (step % 60 === 30) await page.evaluate(() => { window.dasray.captureNext = true; });
  step += 1;
  await page.waitForTimeout(16);
}
console.error('pointer up');
const upSeq = await page.evaluate(() => window.dasray.seq);
await page.mouse.up();
await stillAfter(upSeq);
const result = await page.evaluate((start) => window.dasray.frames.slice(start), startFrames);
const moving = result.filter((f) => f.moving);
const still = result.filter((f) => !f.moving).at(-1);
const intervals = moving.slice(1).map((f, i) => f.at - moving[i].at);
const rates = intervals.map((d) => 1000 / d);

console.error('comparing moving frames with stills');
// Moving frames vs the still frame of the same camera.
const quality = await page.evaluate(async () => {
  const out = [];
  const psnr = (a, b) => {
    let se = 0, n = 0;
    for (let i = 0; i < a.length; i += 4) for (let c = 0; c < 3; ++c) { const d = a[i + c] - b[i + c]; se += d * d; n += 1; }
    return se === 0 ? Infinity : 10 * Math.log10((255 * 255) / (se / n));
  };
  const ssim = (a, b, w, h) => {
    const L = (d, i) => 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
    const c1 = (0.01 * 255) ** 2, c2 = (0.03 * 255) ** 2;
    let sum = 0, n = 0;
    for (let by = 0; by + 8 <= h; by += 8) for (let bx = 0; bx + 8 <= w; bx += 8) {
      let ma = 0, mb = 0, va = 0, vb = 0, cov = 0;
      for (let y = by; y < by + 8; ++y) for (let x = bx; x < bx + 8; ++x) { const i = (y * w + x) * 4; ma += L(a, i); mb += L(b, i); }
      ma /= 64; mb /= 64;
      for (let y = by; y < by + 8; ++y) for (let x = bx; x < bx + 8; ++x) {
        const i = (y * w + x) * 4, da = L(a, i) - ma, db = L(b, i) - mb;
        va += da * da; vb += db * db; cov += da * db;
      }
      va /= 63; vb /= 63; cov /= 63;
      sum += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
      n += 1;
    }
    return sum / n;
  };
  const canvas = document.getElementById('view');
  for (const cap of window.dasray.captures) {
    const before = window.dasray.seq;
    window.dasray.show(cap.state);
    while (!(window.dasray.painted.seq > before && !window.dasray.painted.moving)) await new Promise((r) => setTimeout(r, 20));
    const ref = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    out.push({ psnr: psnr(cap.pixels.data, ref.data), ssim: ssim(cap.pixels.data, ref.data, ref.width, ref.height) });
  }
  return out;
});

const f1 = (v) => v.toFixed(1);
const report = {
  scan: path.basename(scan), mode, view: '512x512', seconds,
  moving_frames: moving.length,
  moving_resolution: [...new Set(moving.map((f) => `${f.width}x${f.height}`))],
  latency_ms: { p50: pct(moving.map((f) => f.latency), 0.5), p95: pct(moving.map((f) => f.latency), 0.95) },
  fps_dragging: { mean: moving.length / seconds, p10: pct(rates, 0.1) },
  moving_render_ms_p50: pct(moving.map((f) => f.render_ms), 0.5),
  still_after_pointer_up_ms: still ? still.latency : null,
  still_render_ms: still ? still.render_ms : null,
  quality_vs_still: quality.map((q) => ({ psnr_db: Number(f1(q.psnr)), ssim: Number(q.ssim.toFixed(4)) })),
};
console.log(JSON.stringify(report, null, 2));
await endSession(session);
