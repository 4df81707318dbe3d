// Benchmark (not a test) of the viewer's first picture: how long after the page starts loading
// (the navigation's time origin) its 3D pane shows a frame, the full-resolution still, and the
// three slice panes, on a fresh page each time (headless chromium, the 2x2 layout).
//
//   node bench/serve_first_picture.mjs [--scan FILE] [--dasray build/release/dasray] [--loads 5]
//        [--viewport 1280x800] [--layout 2x2|3d]
//
// Default scan: the native Cranium (Debian invesalius-examples' Cranium.inv3, else the shared
// ../shared/data/ct_head_invesalius_0051/ct0051.nhdr). The
// server is started once (its load and preparation are not counted: they happen before the
// page is opened). Needs `npm ci` in tests/e2e.
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { endSession, startSession } from './serve_session.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const scan = arg('--scan', ['/usr/share/invesalius/samples/Cranium.inv3', '/usr/share/doc/invesalius-examples/examples/Cranium.inv3',
  path.join(here, '..', '..', 'shared', 'data', 'ct_head_invesalius_0051', 'ct0051.nhdr')].find(existsSync));
const dasray = arg('--dasray', path.join(here, '..', 'build', 'release', 'dasray'));
const loads = Number(arg('--loads', 5));
const layout = arg('--layout', '2x2');
const [vw, vh] = arg('--viewport', '1280x800').split('x').map(Number);
if (!scan || !existsSync(scan)) throw new Error(`no scan at ${scan}: pass --scan FILE`);
const session = await startSession(dasray, [scan]);
process.on('exit', () => session.server.kill('SIGTERM'));  // also when a load fails
const rows = [];
for (let i = 0; i < loads; ++i) {
  const page = await session.browser.newPage({ viewport: { width: vw, height: vh } });
  // Polled over a bare CDP session: Playwright's waitForFunction compiles its injected script
  // (~100 ms of the renderer's main thread) in the page while it loads, which delayed the picture.
  const cdp = await page.context().newCDPSession(page);
  const ask = async (expression) => (await cdp.send('Runtime.evaluate', { expression, returnByValue: true })).result.value;
  await page.goto(`${session.url}#layout=${layout}`, { waitUntil: 'commit' });
  const done = `Boolean(window.dasray && window.dasray.frames.some((f) => !f.moving) &&
    ['axial', 'coronal', 'sagittal'].every((p) => window.dasray.panes[p].frames.length))`;
  for (const t0 = Date.now(); !(await ask(done).catch(() => false)); await new Promise((r) => setTimeout(r, 25)))
    if (Date.now() - t0 > 120000) throw new Error('no first picture in 120 s');
  rows.push(await ask(`(() => {
    const f = window.dasray.frames, first = f[0], still = f.find((x) => !x.moving);
    // A frame drawn before the page's first paint (the boot script's, while the stylesheet
    // loads) is on screen at that paint, not before.
    const fp = performance.getEntriesByType('paint').find((e) => e.name === 'first-paint');
    const onScreen = (at) => Math.max(at, fp ? fp.startTime : 0);
    return { first_frame_ms: onScreen(first.at), first_frame: first.width + 'x' + first.height + (first.moving ? ' moving' : '') +
        (first.firstImage ? ' first image' : ''),
      first_render_ms: first.render_ms, still_ms: onScreen(still.at), still_render_ms: still.render_ms,
      slices_ms: Math.max(...['axial', 'coronal', 'sagittal'].map((p) => window.dasray.panes[p].frames[0].at)),
      first_paint_ms: fp ? fp.startTime : null,
      // Where the time before the first request goes: the page's files, /api/info.
      resources: Object.fromEntries(performance.getEntriesByType('resource').map((r) => [r.name.split('/').pop(),
        [Number(r.startTime.toFixed(1)), Number(r.responseEnd.toFixed(1))]])),
      dom_content_loaded_ms: performance.getEntriesByType('navigation')[0].domContentLoadedEventEnd,
      marks: Object.fromEntries(performance.getEntriesByType('mark').map((m) => [m.name, Number(m.startTime.toFixed(1))])) };
  })()`));
  if (!rows.at(-1)) throw new Error('the page did not answer the report');
  await page.close();
}
const med = (k) => { const v = rows.map((r) => r[k]).sort((a, b) => a - b); return Number(v[v.length >> 1].toFixed(1)); };
console.log(JSON.stringify({ scan: path.basename(scan), viewport: `${vw}x${vh}`, layout, loads,
  median: { first_frame_ms: med('first_frame_ms'), first_render_ms: med('first_render_ms'), still_ms: med('still_ms'),
    still_render_ms: med('still_render_ms'), slices_ms: med('slices_ms'), dom_content_loaded_ms: med('dom_content_loaded_ms') },
  first_frame: rows[0].first_frame, rows }, null, 2));
await endSession(session);
