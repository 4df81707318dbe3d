// Benchmark (not a test) of the server's share of a slice step, without a browser: a bare
// WebSocket client over TCP (Nagle off) asks `dasray serve` for axial slices one voxel plane
// apart, one at a time, and times each round trip from the request's write to the last byte of
// the slice. Set beside bench/serve_scroll.mjs's send-to-arrival time, what is left is the
// browser's (its network service, IPC and main thread).
//
//   node bench/serve_slice_roundtrip.mjs HOST:PORT [--steps 60] [--encoding raw|png]
//
// Start the server first (`dasray serve SCAN --port PORT`; a loopback bind needs no token).
import crypto from 'node:crypto';
import net from 'node:net';

const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const [host, port] = (argv[0] || '').split(':');
if (!port) throw new Error('usage: node bench/serve_slice_roundtrip.mjs HOST:PORT [--steps N] [--encoding raw|png]');
const steps = Number(arg('--steps', 60)), encoding = arg('--encoding', 'raw');

const sock = net.connect(Number(port), host);
sock.setNoDelay(true);
sock.write(`GET /ws HTTP/1.1\r\nHost: ${host}:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
  `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString('base64')}\r\nSec-WebSocket-Version: 13\r\n\r\n`);

// A client's text frame (masked, as RFC 6455 requires).
function textFrame(text) {
  const payload = Buffer.from(text), mask = crypto.randomBytes(4);
  const head = payload.length < 126 ? Buffer.from([0x81, 0x80 | payload.length])
    : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 255]);
  return Buffer.concat([head, mask, Buffer.from(payload.map((b, i) => b ^ mask[i & 3]))]);
}

let buffer = Buffer.alloc(0), upgraded = false, onMessage = null, message = [];
sock.on('data', (data) => {
  buffer = Buffer.concat([buffer, data]);
  if (!upgraded) {
    const end = buffer.indexOf('\r\n\r\n');
    if (end < 0) return;
    upgraded = true;
    buffer = buffer.subarray(end + 4);
    run();
  }
  for (;;) {  // server frames: unmasked; a message may come in fragments
    if (buffer.length < 2) return;
    let length = buffer[1] & 127, offset = 2;
    if (length === 126) [length, offset] = [buffer.readUInt16BE(2), 4];
    else if (length === 127) [length, offset] = [Number(buffer.readBigUInt64BE(2)), 10];
    if (buffer.length < offset + length) return;
    const fin = buffer[0] & 0x80;
    message.push(buffer.subarray(offset, offset + length));
    buffer = buffer.subarray(offset + length);
    if (fin && onMessage) { const m = Buffer.concat(message); message = []; onMessage(m); }
  }
});

const ask = (request) => new Promise((resolve) => {
  const t0 = process.hrtime.bigint();
  onMessage = (m) => {
    const n = m.readUInt32LE(0), header = JSON.parse(m.subarray(4, 4 + n).toString());
    resolve({ ms: Number(process.hrtime.bigint() - t0) / 1e6, header });
  };
  sock.write(textFrame(JSON.stringify(request)));
});

async function run() {
  const first = (await ask({ type: 'slice', seq: 1, plane: 'axial', encoding })).header;
  const [lo] = first.position_range, count = first.index_count;
  const trips = [], server = [];
  for (let i = 0; i < steps; ++i) {
    const position = lo + (i % count) * first.step_mm;
    const { ms, header } = await ask({ type: 'slice', seq: i + 2, plane: 'axial', position, encoding });
    trips.push(ms);
    server.push(header.queue_ms + header.render_ms + header.encode_ms);
    await new Promise((r) => setTimeout(r, 30));  // one step at a time, as a user scrolls
  }
  const pct = (v, p) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(p * v.length))];
  const f = (x) => Number(x.toFixed(1));
  console.log(JSON.stringify({ slice: `${first.width}x${first.height}`, encoding, steps,
    round_trip_ms: { p50: f(pct(trips, 0.5)), p95: f(pct(trips, 0.95)) },
    server_ms: { p50: f(pct(server, 0.5)), p95: f(pct(server, 0.95)) } }, null, 2));
  process.exit(0);
}
