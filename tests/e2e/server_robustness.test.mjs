// dasray serve under abuse, over the network: malformed messages, absurd sizes, unknown
// presets, path traversal in the file picker, the token on a non-loopback bind (127.0.0.2),
// a client that disconnects mid-frame, four clients at once and a flood of camera events.
// After each, the server must still answer; at the end it must exit cleanly on SIGTERM.
// Then the Host/Origin checks (issue 14): a foreign page's WebSocket or API call is 403, a
// DNS-rebinding Host is 403, --allow-host admits a named host, a client without Origin passes.
import http from 'node:http';
import { mkdirSync, mkdtempSync, readFileSync, symlinkSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { args, check, failed, need, startServer, stopServer } from './lib.mjs';

const opt = args();
const wsModule = await need('ws');
const WebSocket = wsModule.WebSocket ?? wsModule.default;

const base = mkdtempSync(path.join(os.tmpdir(), 'dasray-serve-'));
mkdirSync(path.join(base, 'root'));
writeFileSync(path.join(base, 'secret.nii'), 'not for clients');
symlinkSync(path.join(base, 'secret.nii'), path.join(base, 'root', 'escape.nii'));

const small = { width: 64, height: 64, camera: { azimuth: 10 } };

// A client: open(), send(obj), next() -> the next message ({text} or {header, bytes}).
function client(url, wsOptions = {}) {
  const ws = new WebSocket(url.replace(/^http/, 'ws').replace(/\/(\?|$)/, '/ws$1'), wsOptions);
  const inbox = [], waiters = [];
  ws.on('message', (data, binary) => {
    let m;
    if (binary) {
      const n = data.readUInt32LE(0);
      m = { header: JSON.parse(data.subarray(4, 4 + n).toString()), bytes: data.length - 4 - n };
    } else {
      m = { text: JSON.parse(data.toString()) };
    }
    const w = waiters.shift();
    if (w) w(m); else inbox.push(m);
  });
  return {
    ws,
    open: () => new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); }),
    send: (o) => ws.send(typeof o === 'string' ? o : JSON.stringify(o)),
    next: (ms = 60000) => new Promise((resolve, reject) => {
      if (inbox.length) return resolve(inbox.shift());
      const t = setTimeout(() => reject(new Error('no message in time')), ms);
      waiters.push((m) => { clearTimeout(t); resolve(m); });
    }),
  };
}

// The next frame (skipping text messages), or throws.
async function frame(c) {
  for (;;) {
    const m = await c.next();
    if (m.header) return m.header;
  }
}

async function responsive(url, what) {
  const c = client(url);
  await c.open();
  c.send({ type: 'view', seq: 1, ...small });
  const f = await frame(c);
  check(f.seq === 1 && f.format === 'png', `still responsive ${what}`);
  c.ws.close();
}

const rss = (pid) => Number(readFileSync(`/proc/${pid}/status`, 'utf8').match(/VmRSS:\s+(\d+)/)[1]) / 1024;

const server = await startServer(opt.dasray, ['--phantom', 'sphere', '--phantom-size', '64', '--root', path.join(base, 'root')]);
let code = 1;
try {
  const url = server.url;
  const c = client(url);
  await c.open();

  for (const [bad, expect] of [
    ['{not json', 'malformed JSON'],
    ['[1,2,3]', 'object'],
    [{ type: 'teleport' }, 'unknown message type'],
    [{ type: 'view', seq: 2, preset: 'ct-unicorn' }, "unknown preset 'ct-unicorn'"],
    [{ type: 'view', seq: 3, mode: 'xray' }, 'unknown mode'],
    [{ type: 'view', seq: 4, camera: { zoom: -1 } }, "'zoom'"],
    [{ type: 'open', path: '../secret.nii' }, 'outside --root'],
    [{ type: 'open', path: '/etc/passwd' }, 'absolute'],
    [{ type: 'open', path: 'escape.nii' }, 'outside --root'],
  ]) {
    c.send(bad);
    const m = await c.next();
    check(m.text && m.text.type === 'error' && m.text.message.includes(expect),
      `refused ${JSON.stringify(bad).slice(0, 60)}: ${m.text ? m.text.message : 'a frame'}`);
  }
  c.send('x'.repeat(300 * 1024));  // over the message limit: the server drops this client
  await new Promise((r) => setTimeout(r, 200));
  await responsive(url, 'after malformed messages and an oversized one');

  const c2 = client(url);
  await c2.open();
  c2.send({ type: 'view', seq: 5, width: 1e9, height: -50, camera: { azimuth: 0 } });
  const clamped = await frame(c2);
  check(clamped.canvas_width === 2048 && clamped.canvas_height === 16, `absurd sizes are clamped (${clamped.canvas_width}x${clamped.canvas_height})`);

  // HTTP: traversal through /api/open, listing only inside root, unknown pages.
  for (const p of ['..%2Fsecret.nii', '%2Fetc%2Fpasswd', 'escape.nii']) {
    const r = await fetch(`${url}api/open?path=${p}`);
    const body = await r.json();
    check(r.status === 400 && /refused/.test(body.error), `GET /api/open?path=${p} -> ${r.status} ${body.error}`);
  }
  const listing = await (await fetch(`${url}api/scans`)).json();
  check(Array.isArray(listing.scans) && !JSON.stringify(listing).includes('secret'), 'the file picker lists nothing outside --root');
  check((await fetch(`${url}nope`)).status === 404, 'unknown pages are 404');

  // Disconnect mid-frame: ask for a big still frame and drop the connection at once.
  for (let i = 0; i < 3; ++i) {
    const d = client(url);
    await d.open();
    d.send({ type: 'view', seq: 1, width: 1024, height: 1024 });
    d.ws.terminate();
  }
  await responsive(url, 'after three clients disconnected mid-frame');

  // Four clients at once, each gets its own frames.
  const four = [0, 1, 2, 3].map(() => client(url));
  await Promise.all(four.map((x) => x.open()));
  four.forEach((x, i) => x.send({ type: 'view', seq: 10 + i, ...small, camera: { azimuth: 30 * i } }));
  const got = await Promise.all(four.map(frame));
  check(got.every((f, i) => f.seq === 10 + i), `four clients each got their frame (${got.map((f) => f.seq).join(', ')})`);
  four.forEach((x) => x.ws.close());

  // A flood of camera events: memory stays bounded and the last request is answered.
  const before = rss(server.proc.pid);
  const f = client(url);
  await f.open();
  for (let i = 1; i <= 3000; ++i) f.send({ type: 'view', seq: i, moving: true, width: 256, height: 256, camera: { azimuth: i } });
  f.send({ type: 'view', seq: 3001, width: 256, height: 256 });
  let last;
  do last = await frame(f); while (last.seq !== 3001);
  const after = rss(server.proc.pid);
  check(after - before < 150, `3000 queued camera events: the last one was answered, RSS ${before.toFixed(0)} -> ${after.toFixed(0)} MB`);
  f.ws.close();
  code = failed() ? 1 : 0;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
}
const exit = await stopServer(server);
check(exit === 0, `the server exits cleanly on SIGTERM (code ${exit})`);
if (exit !== 0) code = 1;

// The token on a non-loopback bind.
try {
  const guarded = await startServer(opt.dasray, ['--phantom', 'sphere', '--phantom-size', '32', '--host', '127.0.0.2']);
  const withToken = new URL(guarded.url);
  const token = withToken.searchParams.get('token');
  check(/^[0-9a-f]{32}$/.test(token || ''), `127.0.0.2 printed a URL with a token (${guarded.url})`);
  const bare = `${withToken.origin}/`;
  check((await fetch(bare)).status === 403, 'the page without the token is 403');
  check((await fetch(`${bare}api/info?token=${'0'.repeat(32)}`)).status === 403, 'a wrong token is 403');
  check((await fetch(`${bare}api/info?token=${token}`)).status === 200, 'the right token is 200');
  check((await fetch(`${bare}api/first.jpg?size=64x48`)).status === 403, 'the first image without the token is 403');
  check((await fetch(`${bare}api/first.jpg?size=64x48&token=${token}`)).status === 200, 'the first image with the token is 200');
  const refused = client(bare);
  const upgrade = await refused.open().then(() => 'open', (e) => e.message);
  check(upgrade !== 'open', `the WebSocket upgrade without the token is refused (${upgrade})`);
  const allowed = client(guarded.url);
  await allowed.open();
  allowed.send({ type: 'view', seq: 1, ...small });
  check((await frame(allowed)).seq === 1, 'the WebSocket with the token gets frames');
  allowed.ws.close();
  const exit2 = await stopServer(guarded);
  check(exit2 === 0, `the 127.0.0.2 server exits cleanly (code ${exit2})`);
} catch (e) {
  console.log(`FAIL ${e.stack}`);
  code = 1;
}

// GET `url` with exactly these extra headers (node:http lets Host and Origin be set); the
// status code, or the error.
function rawGet(url, headers) {
  return new Promise((resolve) => {
    const u = new URL(url);
    const req = http.request({ host: u.hostname, port: u.port, path: u.pathname + u.search, headers }, (res) => {
      res.resume();
      resolve(res.statusCode);
    });
    req.on('error', (e) => resolve(e.message));
    req.end();
  });
}
const upgradeHeaders = { Connection: 'Upgrade', Upgrade: 'websocket', 'Sec-WebSocket-Version': '13',
  'Sec-WebSocket-Key': 'dGhlIHNhbXBsZSBub25jZQ==' };

// Host and Origin on loopback.
try {
  const s = await startServer(opt.dasray, ['--phantom', 'sphere', '--phantom-size', '32', '--allow-host', 'viewer.test']);
  const u = new URL(s.url);
  const own = u.origin;  // http://127.0.0.1:PORT
  const ws = `${own}/ws`;
  check(await rawGet(ws, { ...upgradeHeaders, Origin: 'http://evil.example' }) === 403, 'foreign Origin on /ws -> 403');
  check(await rawGet(`${own}/api/info`, { Origin: 'http://evil.example' }) === 403, 'foreign Origin on /api/info -> 403');
  check(await rawGet(`${own}/api/info`, { Host: `evil.example:${u.port}` }) === 403, 'rebinding Host on /api/info -> 403');
  check(await rawGet(ws, { ...upgradeHeaders, Host: `evil.example:${u.port}`, Origin: `http://evil.example:${u.port}` }) === 403,
    'rebinding Host (with its own Origin) on /ws -> 403');
  check(await rawGet(`${own}/api/info`, { Host: `localhost:${u.port}` }) === 200, 'Host localhost:PORT -> 200');
  check(await rawGet(`${own}/api/info`, { Host: `viewer.test:${u.port}` }) === 200, '--allow-host viewer.test admits Host viewer.test');
  check(await rawGet(`${own}/api/info`, { Host: `viewer.test:${u.port}`, Origin: `http://viewer.test:${u.port}` }) === 200,
    '--allow-host viewer.test admits its own Origin');
  check(/refused .*evil\.example/.test(s.stderr()), 'each refusal is logged in one line');

  const foreign = client(s.url, { origin: 'http://evil.example' });
  const refused = await foreign.open().then(() => 'open', (e) => e.message);
  check(refused.includes('403'), `a WebSocket with a foreign Origin is refused (${refused})`);
  for (const [what, o] of [['no Origin', {}], ['its own Origin', { origin: own }]]) {
    const c = client(s.url, o);
    await c.open();
    c.send({ type: 'view', seq: 7, ...small });
    check((await frame(c)).seq === 7, `a WebSocket with ${what} gets frames`);
    c.ws.close();
  }
  // The first picture as an image (/api/first.jpg, the page's boot script): behind the same
  // Host and Origin checks, a JPEG of the asked canvas's reduced frame, kept from other sites.
  const first = await fetch(`${own}/api/first.jpg?size=64x48`);
  const jpeg = new Uint8Array(await first.arrayBuffer());
  // A baseline JPEG's size is in its SOF0 segment (FF C0, length, precision, height, width).
  const sof = jpeg.findIndex((b, i) => b === 0xff && jpeg[i + 1] === 0xc0);
  const [jh, jw] = sof > 0 ? [(jpeg[sof + 5] << 8) | jpeg[sof + 6], (jpeg[sof + 7] << 8) | jpeg[sof + 8]] : [0, 0];
  check(first.status === 200 && first.headers.get('content-type') === 'image/jpeg' && jw === 32 && jh === 24 &&
    first.headers.get('cross-origin-resource-policy') === 'same-origin' && /render;dur=/.test(first.headers.get('server-timing')),
    `/api/first.jpg?size=64x48 is the 32x24 reduced frame, same-origin only (${first.status}, ${jw}x${jh}, ${first.headers.get('server-timing')})`);
  check(await rawGet(`${own}/api/first.jpg?size=64x48`, { Origin: 'http://evil.example' }) === 403,
    'a foreign Origin asking for the first image -> 403');
  check(await rawGet(`${own}/api/first.jpg?size=64x48`, { Host: `evil.example:${u.port}` }) === 403,
    'a rebinding Host asking for the first image -> 403');
  check(await rawGet(`${own}/api/first.jpg?size=64`, {}) === 400, 'a malformed size for the first image -> 400');
  // An <img> of another site's page sends no Origin; its Fetch Metadata gives it away.
  check(await rawGet(`${own}/api/first.jpg?size=64x48`, { 'Sec-Fetch-Site': 'cross-site', 'Sec-Fetch-Mode': 'no-cors' }) === 403,
    'another site\'s <img> of the first image (Sec-Fetch-Site cross-site, no Origin) -> 403');
  check(await rawGet(`${own}/api/first.jpg?size=64x48`, { 'Sec-Fetch-Site': 'same-origin', 'Sec-Fetch-Mode': 'no-cors' }) === 200,
    'the page\'s own <img> of the first image (Sec-Fetch-Site same-origin) -> 200');
  check(await rawGet(`${own}/`, { 'Sec-Fetch-Site': 'cross-site', 'Sec-Fetch-Mode': 'navigate' }) === 200,
    'a link from another site to the viewer (a navigation) opens it');
  check(await stopServer(s) === 0, 'the Host/Origin server exits cleanly');
} catch (e) {
  console.log(`FAIL ${e.stack}`);
  code = 1;
}
process.exit(failed() ? 1 : code);
