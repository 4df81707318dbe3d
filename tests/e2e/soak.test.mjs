// Soak (issue 14, ctest label `soak`): one `dasray serve` on loopback, a real scan (Cranium.inv3
// from Debian's invesalius-examples when installed, else the Shepp-Logan phantom), for
// --seconds (default 60). Six clients orbit it continuously (moving frames, a still one every
// 20th request); two abusers keep sending malformed and oversized messages, asking for big
// frames and vanishing mid-frame, and cutting their own frames off half-way. Checks: every
// orbiting client keeps getting frames (none starves), the server's RSS at the end is within
// 10 % of its RSS after the first 10 s, and a fresh client is answered at the end. Prints
// p50/p95 frame latency per client.
import { existsSync, readFileSync } from 'node:fs';
import net from 'node:net';
import { args, check, failed, need, startServer, stopServer } from './lib.mjs';

const opt = args();
const argv = process.argv.slice(2);
const secondsAt = argv.indexOf('--seconds');
const seconds = secondsAt >= 0 ? Number(argv[secondsAt + 1]) : 60;
const wsModule = await need('ws');
const WebSocket = wsModule.WebSocket ?? wsModule.default;

const cranium = '/usr/share/doc/invesalius-examples/examples/Cranium.inv3';
const scanArgs = existsSync(cranium) ? [cranium] : ['--phantom', 'shepp-logan', '--phantom-size', '128'];
if (!existsSync(cranium)) console.log(`note: ${cranium} not installed (invesalius-examples): soaking the phantom instead`);

const rssMb = (pid) => Number(readFileSync(`/proc/${pid}/status`, 'utf8').match(/VmRSS:\s+(\d+)/)[1]) / 1024;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const wsUrl = (url) => url.replace(/^http/, 'ws').replace(/\/(\?|$)/, '/ws$1');
const quantile = (xs, q) => {
  if (!xs.length) return NaN;
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};

// An orbiting client: sends a view, waits for its frame (or an error), sends the next.
function orbiter(url, index, until) {
  return new Promise((resolve) => {
    const ws = new WebSocket(wsUrl(url));
    const stats = { index, frames: 0, errors: 0, latencies: [], longestGapMs: 0, lastFrame: 0, closed: false };
    let seq = 0, sentAt = 0;
    const sendNext = () => {
      if (Date.now() >= until) { ws.close(); return; }
      seq += 1;
      const still = seq % 20 === 0;
      sentAt = performance.now();
      ws.send(JSON.stringify({ type: 'view', seq, moving: !still, width: 384, height: 384,
        camera: { azimuth: index * 60 + seq * 3, elevation: 15 * Math.sin(seq / 10) } }));
    };
    ws.on('open', () => { stats.lastFrame = performance.now(); sendNext(); });
    ws.on('message', (data, binary) => {
      if (!binary) {  // an error text: count it and go on
        stats.errors += 1;
        return sendNext();
      }
      const header = JSON.parse(data.subarray(4, 4 + data.readUInt32LE(0)).toString());
      if (header.seq !== seq) return;  // an older frame replaced in flight
      const now = performance.now();
      stats.frames += 1;
      stats.latencies.push(now - sentAt);
      stats.longestGapMs = Math.max(stats.longestGapMs, now - stats.lastFrame);
      stats.lastFrame = now;
      sendNext();
    });
    ws.on('error', () => {});
    ws.on('close', () => { stats.closed = true; resolve(stats); });
  });
}

// An abuser: a round of bad behaviour per connection, over and over, until `until`.
async function abuser(url, index, until) {
  let rounds = 0;
  const u = new URL(url);
  while (Date.now() < until) {
    rounds += 1;
    await new Promise((resolve) => {
      const ws = new WebSocket(wsUrl(url));
      setTimeout(() => { ws.terminate(); resolve(); }, 10000);  // never hang the soak
      ws.on('error', resolve);
      ws.on('close', resolve);
      ws.on('open', () => {
        for (const bad of ['{not json', '[1,2]', '{"type":"view","seq":"x"}', '{"type":"view","camera":{"zoom":-1}}',
          '{"type":"open","path":"../../etc/passwd"}', '{"type":"teleport"}', Buffer.from([0, 255, 1, 2])])
          ws.send(bad);
        ws.send(JSON.stringify({ type: 'view', seq: 1, width: 2048, height: 2048 }));
        if ((rounds + index) % 2) {
          setTimeout(() => ws.terminate(), 5 + (rounds % 20));  // vanish while that frame renders
        } else {
          ws.send('x'.repeat(300 * 1024));  // over the message limit: the server drops us
        }
      });
    });
    // A frame cut off half-way: the handshake, then half of a masked text frame, then gone.
    await new Promise((resolve) => {
      setTimeout(resolve, 10000);
      const s = net.connect(Number(u.port), u.hostname, () => {
        s.write(`GET /ws HTTP/1.1\r\nHost: ${u.host}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n` +
          'Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n');
        s.once('data', () => {
          // FIN+text, masked, 126 -> 16-bit length 1000, mask key, then only 10 bytes of payload.
          s.write(Buffer.from([0x81, 0xfe, 0x03, 0xe8, 1, 2, 3, 4, ...Buffer.alloc(10, 0x41)]));
          setTimeout(() => { s.destroy(); resolve(); }, 20);
        });
      });
      s.on('error', resolve);
    });
    await sleep(20);
  }
  return rounds;
}

const server = await startServer(opt.dasray, scanArgs);
let ok = false;
try {
  console.log(`soak: ${scanArgs.join(' ')}, ${seconds} s, 6 orbiting clients + 2 abusers`);
  const until = Date.now() + seconds * 1000;
  const orbiters = [0, 1, 2, 3, 4, 5].map((i) => orbiter(server.url, i, until));
  const abusers = [0, 1].map((i) => abuser(server.url, i, until));
  await sleep(Math.min(10, seconds / 3) * 1000);
  const rssEarly = rssMb(server.proc.pid);
  const stats = await Promise.all(orbiters);
  const rounds = await Promise.all(abusers);
  await sleep(500);
  const rssEnd = rssMb(server.proc.pid);

  const mean = stats.reduce((s, x) => s + x.frames, 0) / stats.length;
  for (const s of stats) {
    console.log(`client ${s.index}: ${s.frames} frames, p50 ${quantile(s.latencies, 0.5).toFixed(0)} ms, ` +
      `p95 ${quantile(s.latencies, 0.95).toFixed(0)} ms, longest gap ${s.longestGapMs.toFixed(0)} ms, ${s.errors} errors`);
  }
  console.log(`abusers: ${rounds.join(' and ')} rounds`);
  // Round-robin serving: no client may fall far behind the others or wait a third of the run.
  check(stats.every((s) => s.frames >= Math.max(3, 0.25 * mean)),
    `no orbiting client starves (frames ${stats.map((s) => s.frames).join(', ')}; mean ${mean.toFixed(1)})`);
  check(stats.every((s) => s.longestGapMs < Math.max(20000, seconds * 1000 / 2)),
    `no client waits long (longest gaps ${stats.map((s) => s.longestGapMs.toFixed(0)).join(', ')} ms)`);
  check(stats.every((s) => s.errors === 0), 'well-formed clients got no errors');
  check(rounds.every((r) => r >= 2), `the abusers ran (${rounds.join(', ')} rounds)`);
  const growth = (rssEnd - rssEarly) / rssEarly;
  check(growth <= 0.10, `RSS after the run within 10 % of RSS after the first 10 s (${rssEarly.toFixed(0)} -> ${rssEnd.toFixed(0)} MB, ${(growth * 100).toFixed(1)} %)`);

  const fresh = await orbiter(server.url, 99, Date.now() + 3000);
  check(fresh.frames >= 1, `a fresh client is answered at the end (${fresh.frames} frames, p50 ${quantile(fresh.latencies, 0.5).toFixed(0)} ms)`);
  ok = true;
} catch (e) {
  console.log(`FAIL ${e.stack}`);
}
const exit = await stopServer(server, 30000);
check(exit === 0, `the server exits cleanly on SIGTERM (code ${exit})`);
process.exit(ok && !failed() ? 0 : 1);
