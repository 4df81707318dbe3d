// The viewer's sampling controls end to end (issue 13), in Debian's chromium against `dasray
// serve` on the asymmetric phantom (phantom_files.mjs):
//  - the pre-integration toggle, the bounded DAS rule (with its tolerance) and the cubic filter,
//    each set through its control, give the picture `dasray render` gives with --preintegrate,
//    --das-rule bounded --das-tolerance, --filter cubic, pixel for pixel;
//  - each is kept in the URL and comes back on a reload;
//  - cubic with the bounded rule is refused with the library's message;
//  - the bounded rule's bounds and the cubic coefficients are built by the first frame that
//    needs them and kept (/api/info's parts_built stays 1 after a second frame); the first and
//    second frame's server times are printed.
// Screenshots under --out as sampling-*.png.
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { args, check, failed, finish } from './lib.mjs';
import { startPhantomSession } from './phantom_session.mjs';
import { differingPixels } from './page_pixels.mjs';

const opt = args();
const { dir, files, server, browser } = await startPhantomSession(opt, 'sampling', (files) => [files.scan]);
let code = 1;

// The header of the next still 3D frame after `after` (seq), once it is painted.
async function stillAfter(page, after) {
  await page.waitForFunction((after) => {
    const d = window.dasray, h = d.header;
    return h && !h.moving && h.seq > after && d.painted.seq === h.seq && d.still && d.still.seq === h.seq;
  }, after, { timeout: 60000 });
  return page.evaluate(() => window.dasray.header);
}

const seqNow = (page) => page.evaluate(() => window.dasray.seq);
let page;
const partsBuilt = () => page.evaluate(async () => (await (await fetch('/api/info')).json()).scan.parts_built);

// The viewer's still 3D frame against `dasray render` of the same view with `flags`.
async function matchesCli(page, h, name, flags) {
  const cli = path.join(dir, `cli-${name}.png`);
  execFileSync(opt.dasray, ['render', files.scan, '--preset', 'ct-bone', '--mode', 'das', '--fit', 'box',
    '--size', `${h.canvas_width}x${h.canvas_height}`, '--azimuth', '0', '--elevation', '0', ...flags, '-o', cli], { stdio: 'pipe' });
  const diff = await differingPixels(page, '3d', cli);
  check(diff === 0, `${name} in the viewer equals 'dasray render ${flags.join(' ')}' (${diff} pixels differ)`);
  await page.screenshot({ path: path.join(opt.out, `sampling-${name}.png`) });
}

// A second still frame of another view and back; the server's times of the first and second.
async function secondFrame(page, h) {
  let before = await seqNow(page);
  await page.evaluate(() => { const s = structuredClone(window.dasray.state); s.az = 30; window.dasray.show(s); });
  const other = await stillAfter(page, before);
  before = await seqNow(page);
  await page.evaluate(() => { const s = structuredClone(window.dasray.state); s.az = 0; window.dasray.show(s); });
  const back = await stillAfter(page, before);
  const t = (x) => `preprocess ${x.stats.preprocess_ms.toFixed(1)} ms of ${x.stats.render_ms.toFixed(1)} ms`;
  console.log(`  first frame: ${t(h)}; second (az 30): ${t(other)}; third (az 0): ${t(back)}`);
  return back;
}

try {
  page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('pageerror', (e) => console.log(`page error: ${e.message}`));
  await page.goto(`${server.url}#layout=3d&az=0&el=0&mode=das&preset=ct-bone`);
  let h = await stillAfter(page, 0);
  await page.click('details:has(#preintegrate) > summary');
  let built = await partsBuilt();
  check(built.das_bounds === 0 && built.bspline_coefficients === 0, `nothing bounded or cubic built yet: ${JSON.stringify(built)}`);

  // Pre-integration.
  let before = await seqNow(page);
  await page.check('#preintegrate');
  h = await stillAfter(page, before);
  await matchesCli(page, h, 'preintegrate', ['--preintegrate']);
  check(page.url().includes('pi=1'), 'pre-integration is in the URL');
  before = await seqNow(page);
  await page.uncheck('#preintegrate');
  h = await stillAfter(page, before);

  // The bounded rule with a tolerance.
  before = await seqNow(page);
  await page.selectOption('#das-rule', 'bounded');
  const firstBounded = await stillAfter(page, before);
  before = firstBounded.seq;
  await page.fill('#das-tolerance', '0.004');
  await page.dispatchEvent('#das-tolerance', 'change');
  h = await stillAfter(page, before);
  await matchesCli(page, h, 'bounded', ['--das-rule', 'bounded', '--das-tolerance', '0.004']);
  check(page.url().includes('rule=bounded') && page.url().includes('tol=0.004'), 'the rule and its tolerance are in the URL');
  check((await partsBuilt()).das_bounds === 1, 'the bounded frame built the bounds');
  await secondFrame(page, firstBounded);
  check((await partsBuilt()).das_bounds === 1, 'later bounded frames keep them (built once)');

  // Cubic with the bounded rule: the library's refusal.
  await page.selectOption('#filter', 'cubic');
  await page.waitForFunction(() => window.dasray.errors.length > 0, null, { timeout: 30000 });
  const refused = await page.textContent('#message');
  check(refused.includes('--filter cubic: not with --das-rule bounded'), `cubic with the bounded rule is refused: '${refused}'`);
  // Cubic with the paper's rule.
  before = await seqNow(page);
  await page.selectOption('#das-rule', 'paper');
  h = await stillAfter(page, before);
  await matchesCli(page, h, 'cubic', ['--filter', 'cubic']);
  check(page.url().includes('filter=cubic'), 'the filter is in the URL');
  check((await partsBuilt()).bspline_coefficients === 1, 'the cubic frame built the coefficients');
  await secondFrame(page, h);
  built = await partsBuilt();
  check(built.bspline_coefficients === 1 && built.bspline_macrocells === 1, `later cubic frames keep them: ${JSON.stringify(built)}`);

  // A reload restores the controls from the URL.
  before = await seqNow(page);
  await page.check('#preintegrate');
  await stillAfter(page, before);
  await page.reload();
  await stillAfter(page, 0);
  const controls = await page.evaluate(() => [document.getElementById('preintegrate').checked,
    document.getElementById('das-rule').value, document.getElementById('das-tolerance').value, document.getElementById('filter').value]);
  check(controls[0] === true && controls[1] === 'paper' && Number(controls[2]) === 0.004 && controls[3] === 'cubic',
    `a reload restores the controls: ${JSON.stringify(controls)}`);
  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`error: ${e.stack || e}`);
}
await finish(browser, server, code);
