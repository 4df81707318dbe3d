// The page asks, it does not copy: a server started with non-default view defaults
// (`dasray serve --mode mip --d1 0.5 --distance step --das-rule bounded --das-tolerance 0.01
// --preintegrate`) opens the page in that mode with those
// steps, shows them in its controls, leaves them out of the URL (they are the defaults), and
// turns the view buttons the server lists; /api/info carries the library's names and limits.
import { args, check, failed, finish, launchChromium, need, needChromium, startServer } from './lib.mjs';

const opt = args();
needChromium(opt.chromium);
const playwright = await need('playwright-core');
const chromium = playwright.chromium ?? playwright.default.chromium;

const server = await startServer(opt.dasray,
  ['--phantom', 'shepp-logan', '--phantom-size', '64', '--mode', 'mip', '--d1', '0.5', '--distance', 'step',
    '--das-rule', 'bounded', '--das-tolerance', '0.01', '--preintegrate']);
const browser = await launchChromium(chromium, opt.chromium);
let code = 1;
try {
  const info = await (await fetch(new URL('/api/info', server.url))).json();
  check(info.defaults.mode === 'mip' && info.defaults.d1 === 0.5 && info.defaults.distance === 'step',
    `/api/info sends the server's defaults (${JSON.stringify(info.defaults)})`);
  check(info.modes.includes('mip') && info.modes.includes('aip') && info.limits.max_tf_points > 0 &&
    info.views.some((v) => v.name === 'left'), '/api/info sends the mode names, limits and views');

  const page = await browser.newPage({ viewport: { width: 480, height: 360 } });
  page.on('pageerror', (e) => check(false, `page error: ${e.message}`));
  await page.goto(server.url);
  await page.waitForFunction(() => window.dasray.painted.seq > 0 && !window.dasray.painted.moving, null,
    { timeout: 60000 });
  const shown = await page.evaluate(() => ({ state: window.dasray.state, mode: document.getElementById('mode').value,
    d1: document.getElementById('d1').value, dist: document.getElementById('distance').value, hash: location.hash,
    rule: document.getElementById('das-rule').value, tol: document.getElementById('das-tolerance').value,
    pi: document.getElementById('preintegrate').checked }));
  check(shown.state.mode === 'mip' && shown.mode === 'mip', `the page starts in the server's mode (${shown.mode})`);
  check(shown.state.d1 === 0.5 && Number(shown.d1) === 0.5 && shown.dist === 'step',
    `the page shows the server's D1 and distance (${shown.d1}, ${shown.dist})`);
  check(shown.state.dasRule === 'bounded' && shown.rule === 'bounded' && Number(shown.tol) === 0.01 && shown.pi,
    `the page shows the server's DAS rule, tolerance and pre-integration (${shown.rule}, ${shown.tol}, ${shown.pi})`);
  check(!shown.hash.includes('d1=') && !shown.hash.includes('dist=') && !shown.hash.includes('rule=') &&
    !shown.hash.includes('tol=') && !shown.hash.includes('pi='),
    `the URL leaves the server's defaults out (${shown.hash})`);

  await page.click('#views button[data-view="left"]');
  await page.waitForFunction(() => window.dasray.state.az === 90, null, { timeout: 10000 }).catch(() => {});
  const az = await page.evaluate(() => window.dasray.state.az);
  check(az === 90, `the L button turns to the server's left view (azimuth ${az})`);
  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
}
await finish(browser, server, code);
