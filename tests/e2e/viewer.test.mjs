// End to end in a real browser: Debian's chromium driven by playwright-core opens the page
// served by `dasray serve --phantom shepp-logan`, and checks that the canvas shows the volume,
// that dragging, a preset change and a window/level change each change the image, that a
// transfer-function edit (dragging a point of the opacity curve up) changes it, that a
// resize re-renders at the new size, that "save PNG" downloads the still frame, and that the
// view survives a reload through the URL. Screenshots of each step go to --out.
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { args, check, failed, need, needChromium, startServer, stopServer } from './lib.mjs';

const opt = args();
needChromium(opt.chromium);
const playwright = await need('playwright-core');
const chromium = playwright.chromium ?? playwright.default.chromium;

const server = await startServer(opt.dasray, ['--phantom', 'shepp-logan', '--phantom-size', '128']);
const browser = await chromium.launch({
  executablePath: opt.chromium, headless: true,
  args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--no-first-run'],
});
let code = 1;
try {
  const page = await browser.newPage({ viewport: { width: 640, height: 480 }, acceptDownloads: true });
  page.on('pageerror', (e) => check(false, `page error: ${e.message}`));
  await page.goto(`${server.url}#layout=3d`);  // the 3D view alone (the slice panes: mpr.test.mjs)

  // Resolves with the canvas once a still frame newer than `after` is painted.
  const stillAfter = async (after) => {
    await page.waitForFunction((s) => window.dasray.painted.seq > s && !window.dasray.painted.moving, after,
      { timeout: 60000 });
    return page.evaluate(() => window.dasray.painted.seq);
  };
  // A 32x32 grey thumbnail of the canvas, to compare images.
  const thumb = () => page.evaluate(() => {
    const c = document.getElementById('view'), t = document.createElement('canvas');
    t.width = t.height = 32;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0, 32, 32);
    const d = g.getImageData(0, 0, 32, 32).data, out = [];
    for (let i = 0; i < d.length; i += 4) out.push((d[i] + d[i + 1] + d[i + 2]) / 3);
    return out;
  });
  const diff = (a, b) => a.reduce((s, x, i) => s + Math.abs(x - b[i]), 0) / a.length;
  const shot = (name) => page.screenshot({ path: path.join(opt.out, `viewer-${name}.png`) });

  let seq = await stillAfter(0);
  const first = await thumb();
  const lit = first.filter((v) => v > 10).length / first.length;
  check(lit > 0.05, `the first still frame shows the volume (${(lit * 100).toFixed(0)}% of the canvas lit)`);
  await shot('1-loaded');

  // The first frame was the boot script's image (/api/first.jpg, seq 0, before the page asked
  // for anything), and it is the picture the page's own first request gets: a page whose URL
  // names the default view (az=0: no first image) sends its state's moving view message for the
  // same canvas on a socket of its own, and receives the same JPEG. (Not that page's first
  // painted frame: on a slow server its own reduced frame is cancelled by the still.)
  const sha = async (bytes) => [...new Uint8Array(await crypto.subtle.digest('SHA-256', bytes))].map((b) => b.toString(16)).join('');
  const pushed = await page.evaluate(async () => {
    const f = window.dasray.first, url = window.dasray.firstImage;
    const bytes = url ? new Uint8Array(await (await fetch(url)).arrayBuffer()) : new Uint8Array();
    return { seq: f.seq, size: `${f.width}x${f.height}`, bytes: [...bytes], left: Boolean(document.getElementById('first-frame')) };
  });
  check(!pushed.left, 'the first image is gone from the page once drawn into the 3D canvas');
  writeFileSync(path.join(opt.out, 'viewer-0-first-image.jpg'), Buffer.from(pushed.bytes));  // look at it
  const canvas = await page.evaluate(() => [window.dasray.header.canvas_width, window.dasray.header.canvas_height]);
  const asking = await browser.newPage({ viewport: { width: 640, height: 480 } });
  await asking.goto(`${server.url}#layout=3d&az=0`);
  await asking.waitForFunction(() => window.dasray.first, null, { timeout: 60000 });
  const asked = await asking.evaluate(async ([w, h]) => {
    const { viewMessage } = await import('/view_state.js');
    const ws = new WebSocket(`ws://${location.host}/ws`);
    ws.binaryType = 'arraybuffer';
    await new Promise((resolve) => { ws.onopen = resolve; });
    const frame = new Promise((resolve) => { ws.onmessage = (e) => { if (typeof e.data !== 'string') resolve(e.data); }; });
    ws.send(JSON.stringify(viewMessage(window.dasray.state, 1, true, w, h)));
    const m = await frame;
    ws.close();
    const n = new DataView(m).getUint32(0, true), header = JSON.parse(new TextDecoder().decode(new Uint8Array(m, 4, n)));
    return { seq: header.seq, size: `${header.width}x${header.height}`, bytes: [...new Uint8Array(m, 4 + n)] };
  }, canvas);
  await asking.close();
  const [pushedSha, askedSha] = [await sha(new Uint8Array(pushed.bytes)), await sha(new Uint8Array(asked.bytes))];
  check(pushed.seq === 0 && asked.seq === 1 && pushed.size === asked.size && pushedSha === askedSha,
    `the first image (seq ${pushed.seq}, ${pushed.size}) is the page's own first request's frame (seq ${asked.seq}, ${asked.size}, same bytes: ${pushedSha === askedSha})`);

  // The still came from the boot script's request (early_requests.js, seq 1), adopted; a boot
  // still altered on its way out (another size than the pane's) is answered, dropped, and asked
  // again at the pane's size.
  const earlyStill = await page.evaluate(() => ({ adopted: window.dasray.early.adopted,
    still: window.dasray.frames.find((f) => !f.moving).seq }));
  check(earlyStill.adopted.includes('still') && earlyStill.still === 1,
    `the first still is the boot's early request (seq ${earlyStill.still}; adopted: ${earlyStill.adopted.join(' ')})`);
  const altered = await browser.newPage({ viewport: { width: 640, height: 480 } });
  await altered.addInitScript(() => {
    const send = WebSocket.prototype.send;
    WebSocket.prototype.send = function (data) {
      const m = typeof data === 'string' && data.startsWith('{"type":"view"') ? JSON.parse(data) : null;
      return send.call(this, m && m.seq === 1 ? JSON.stringify({ ...m, width: m.width - 2 }) : data);
    };
  });
  await altered.goto(server.url);
  await altered.waitForFunction(() => window.dasray.frames.some((f) => !f.moving && f.seq !== 1) || window.dasray.painted.seq === 1,
    null, { timeout: 60000 });
  const alt = await altered.evaluate(() => ({ rejected: Boolean(window.dasray.early.stillRejected), painted: window.dasray.painted.seq,
    shown: window.dasray.frames.map((f) => f.seq), size: [window.dasray.header.canvas_width, document.getElementById('view').clientWidth] }));
  await altered.close();
  check(alt.rejected && !alt.shown.includes(1) && alt.size[0] === alt.size[1],
    `an altered early still is not shown (rejected ${alt.rejected}, frames ${alt.shown.join(',')}); the still is the pane's width (${alt.size.join(' = ')})`);

  // Left-drag orbits.
  await page.mouse.move(320, 240);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) {
    await page.mouse.move(320 + i * 12, 240 + i * 3);
    await page.waitForTimeout(30);
  }
  // Hold the button until a moving frame has been painted.
  await page.waitForFunction(() => window.dasray.frames.some((f) => f.moving), null, { timeout: 30000 }).catch(() => {});
  await page.mouse.up();
  seq = await stillAfter(seq);
  const orbited = await thumb();
  check(diff(first, orbited) > 0.5, `dragging changed the view (mean |diff| ${diff(first, orbited).toFixed(1)})`);
  const sawMoving = await page.evaluate(() => window.dasray.frames.some((f) => f.moving));
  check(sawMoving, 'reduced-resolution moving frames were shown while dragging');
  const az = await page.evaluate(() => window.dasray.state.az);
  check(Math.abs(az) > 10, `the azimuth followed the drag (${az.toFixed(1)} degrees)`);
  await shot('2-orbited');

  // Preset menu, grouped.
  const groups = await page.evaluate(() => [...document.querySelectorAll('#preset optgroup')].map((g) =>
    `${g.label}:${[...g.children].map((o) => o.value).join(',')}`));
  check(groups[0].startsWith('CT:ct-bone') && groups.some((g) => g.startsWith('MR:mr-')) &&
    groups.at(-1) === 'edit:custom', `the preset menu is grouped (${groups.join(' | ')})`);
  await page.selectOption('#preset', 'ct-soft');
  seq = await stillAfter(seq);
  const soft = await thumb();
  check(diff(orbited, soft) > 0.5, `changing the preset changed the image (${diff(orbited, soft).toFixed(1)})`);
  await shot('3-preset-ct-soft');

  // Window/level fields.
  await page.fill('#window', '300');
  await page.fill('#level', '0');
  await page.dispatchEvent('#level', 'change');
  await page.waitForFunction(() => window.dasray.state.level === 0, null, { timeout: 10000 });
  seq = await stillAfter(await page.evaluate(() => window.dasray.seq) - 1);
  const windowed = await thumb();
  check(diff(soft, windowed) > 0.5, `changing window/level changed the image (${diff(soft, windowed).toFixed(1)})`);
  const hash = await page.evaluate(() => location.hash);
  check(/wl=300,0/.test(hash) && /preset=ct-soft/.test(hash), `the view state is in the URL (${hash})`);
  await shot('4-window-level');

  // Transfer-function editor: drag the lowest point of the opacity curve up. It sits below the
  // air's value, so the air gains opacity and the whole picture changes.
  await page.click('#tf-toggle');
  await page.waitForSelector('#tf-canvas', { state: 'visible' });
  const before = await page.evaluate(() => window.dasray.tfEditor.points.map((p) => [...p]));
  check(before.length >= 2, `the editor starts from the preset's ${before.length} points`);
  const at = await page.evaluate(() => window.dasray.tfEditor.pointPosition(0));
  const seqBeforeTf = await page.evaluate(() => window.dasray.seq);
  await page.mouse.move(at.x, at.y - 2);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) {
    await page.mouse.move(at.x, at.y - 2 - i * 3);
    await page.waitForTimeout(30);
  }
  await page.waitForFunction((s) => window.dasray.frames.some((f) => f.moving && f.seq > s), seqBeforeTf,
    { timeout: 30000 }).catch(() => {});
  await page.mouse.up();
  seq = await stillAfter(seq);
  const edited = await page.evaluate(() => window.dasray.tfEditor.points.map((p) => [...p]));
  check(edited.length === before.length && edited[0][4] > 0.1 && Math.abs(edited[0][0] - before[0][0]) < 10,
    `the dragged point rose to opacity ${edited[0][4].toFixed(3)} at about the same value (${before[0][0].toFixed(1)} → ${edited[0][0].toFixed(1)})`);
  const tfMoving = await page.evaluate((s) => window.dasray.frames.some((f) => f.moving && f.seq > s), seqBeforeTf);
  check(tfMoving, 'moving frames were shown while the point was dragged');
  const tfImage = await thumb();
  check(diff(windowed, tfImage) > 0.5, `editing the transfer function changed the image (${diff(windowed, tfImage).toFixed(1)})`);
  const tfHash = await page.evaluate(() => location.hash);
  check(/tf=[^&]+;/.test(tfHash) && (await page.inputValue('#preset')) === 'custom',
    `the edited tf is in the URL and the preset menu says custom (${tfHash.match(/tf=[^&]*/)?.[0]})`);
  await shot('5-tf-edited');

  // Add a point on empty space, delete it with a right-click; the wheel zooms the opacity axis.
  const box = await page.locator('#tf-canvas').boundingBox();
  const count = () => page.evaluate(() => window.dasray.tfEditor.points.length);
  await page.mouse.click(box.x + box.width * 0.9, box.y + box.height * 0.9);
  const added = await count();
  const addedAt = await page.evaluate(() => {
    const e = window.dasray.tfEditor, i = e.points.findIndex((p) => p[0] > 700);
    return i >= 0 ? { i, ...e.pointPosition(i) } : null;
  });
  check(added === edited.length + 1 && addedAt, `a click on empty space added a point (${added} points)`);
  if (addedAt) await page.mouse.click(addedAt.x, addedAt.y, { button: 'right' });
  check((await count()) === edited.length, 'a right-click on the point deleted it');
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -100);
  const zoom = await page.evaluate(() => window.dasray.tfEditor.zoom);
  check(zoom === 4 && (await page.inputValue('#tf-zoom')) === '4', `the wheel zoomed the opacity axis to ${zoom}x`);
  seq = await stillAfter(await page.evaluate(() => window.dasray.seq) - 1);

  // Shift-drag slides the whole curve along the value axis (Slicer's "shift"); a point's colour
  // can be picked.
  const unshifted = await page.evaluate(() => window.dasray.tfEditor.points.map((p) => p[0]));
  await page.keyboard.down('Shift');
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.5);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5, { steps: 5 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  const shifted = await page.evaluate(() => window.dasray.state.tf.map((p) => p[0]));
  const deltas = shifted.map((v, i) => v - unshifted[i]);
  check(deltas.length === unshifted.length && deltas[0] > 1 && deltas.every((d) => Math.abs(d - deltas[0]) < 1e-6),
    `shift-drag slid every point by the same ${deltas[0]?.toFixed(1)} along the value axis`);
  await page.evaluate(() => window.dasray.tfEditor.pickColor(0, '#ff0000'));
  const picked = await page.evaluate(() => window.dasray.state.tf[0].slice(1, 4));
  check(picked[0] === 1 && picked[1] === 0 && picked[2] === 0, `the colour picker set point 0 to ${picked}`);
  seq = await stillAfter(await page.evaluate(() => window.dasray.seq) - 1);

  // Resize: the next still frame has the new canvas size.
  await page.setViewportSize({ width: 800, height: 560 });
  await page.waitForFunction(() => window.dasray.painted.width === 800 && !window.dasray.painted.moving, null,
    { timeout: 60000 }).catch(() => {});
  seq = await page.evaluate(() => window.dasray.painted.seq);
  const size = await page.evaluate(() => [window.dasray.painted.width, window.dasray.painted.height]);
  check(size[0] === 800 && size[1] === 560, `after a resize the still frame is 800x560 (got ${size.join('x')})`);
  await shot('6-resized');

  // Save PNG: the exact still frame.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
  const saved = path.join(opt.out, 'viewer-saved.png');
  await download.saveAs(saved);
  const png = readFileSync(saved);
  const isPng = png.subarray(1, 4).toString() === 'PNG';
  check(isPng && png.readUInt32BE(16) === 800 && png.readUInt32BE(20) === 560,
    `save PNG wrote an 800x560 PNG (${png.length} bytes)`);

  // Reload: the URL brings the same view back.
  await page.reload();
  await stillAfter(0);
  const state = await page.evaluate(() => window.dasray.state);
  check(Math.abs(state.az - az) < 0.1 && state.preset === 'ct-soft' && state.window === 300,
    'reloading the URL restores camera, preset and window');
  check(state.tf && state.tf.length === edited.length && Math.abs(state.tf[0][4] - edited[0][4]) < 1e-3,
    'reloading the URL restores the edited transfer function');
  await shot('7-reloaded');

  // Choosing a preset again drops the edit: the editor shows that preset's points.
  await page.selectOption('#preset', 'ct-bone');
  await page.waitForFunction(() => window.dasray.state.tf === null, null, { timeout: 10000 }).catch(() => {});
  const reset = await page.evaluate(() => ({ tf: window.dasray.state.tf, n: window.dasray.tfEditor.points.length,
    first: window.dasray.tfEditor.points[0][0] }));
  check(reset.tf === null && reset.n === 4 && reset.first === 150,
    `choosing ct-bone resets the editor to its ${reset.n} points (first at ${reset.first})`);
  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
} finally {
  await browser.close();
  const exit = await stopServer(server);
  check(exit === 0, `the server exits cleanly on SIGTERM (code ${exit})`);
  if (exit !== 0) code = 1;
}
process.exit(code);
