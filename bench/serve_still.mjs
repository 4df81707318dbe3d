// Benchmark (not a test) of the viewer's still 3D frame on the server's side, without a browser:
// a bare WebSocket client over TCP (Nagle off) sends the page's view message (moving: false) and
// times it from the write to the frame's last byte, split by the frame header's own stages
// (queue, preprocess, sampling, drawing, encode) and what is left (header, copy, the send).
// Sizes are the 3D canvas in device pixels: the 1-up layout at 1280×800 and the 2×2 layout's
// pane (639×399), each at devicePixelRatio 1 and 2.
//
//   node bench/serve_still.mjs HOST:PORT [--frames 7] [--sizes 1280x800,2560x1600,639x399,1278x798]
//                              [--mode das] [--save DIR]
//
// Start the server first (`dasray serve SCAN --port PORT`). --save writes each size's last still
// PNG (to compare with `dasray render` of the same view: azimuth/elevation as printed).
import crypto from 'node:crypto';
import fs from 'node:fs';
import net from 'node:net';

const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const [host, port] = (argv[0] || '').split(':');
if (!port) throw new Error('usage: node bench/serve_still.mjs HOST:PORT [--frames N] [--sizes WxH,...] [--mode M] [--save DIR]');
const frames = Number(arg('--frames', 7)), mode = arg('--mode', 'das'), save = arg('--save', null);
const sizes = arg('--sizes', '1280x800,2560x1600,639x399,1278x798').split(',').map((s) => s.split('x').map(Number));

const sock = net.connect(Number(port), host);
sock.setNoDelay(true);
sock.write(`GET /ws HTTP/1.1\r\nHost: ${host}:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
  `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString('base64')}\r\nSec-WebSocket-Version: 13\r\n\r\n`);

function textFrame(text) {  // a client's text frame (masked, as RFC 6455 requires)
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
    if (header.type !== 'frame') return;  // e.g. the hello message
    resolve({ ms: Number(process.hrtime.bigint() - t0) / 1e6, header, image: m.subarray(4 + n) });
  };
  sock.write(textFrame(JSON.stringify(request)));
});

const median = (v) => { const s = [...v].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
const f = (x) => Number(x.toFixed(1));

async function run() {
  let seq = 0;
  const out = [];
  for (const [width, height] of sizes) {
    const rows = [];
    for (let i = 0; i < frames; ++i) {
      // A slightly different view each time, as after a drag (nothing is cached per view).
      const camera = { azimuth: 30 + i, elevation: 15, zoom: 1 };
      const { ms, header, image } = await ask({ type: 'view', seq: ++seq, moving: false, width, height, camera, mode });
      const s = header.stats;
      rows.push({ trip: ms, queue: s.queue_ms, preprocess: s.preprocess_ms, sampling: s.sampling_ms,
        drawing: s.drawing_ms, render: s.render_ms, encode: s.encode_ms,
        rest: ms - s.queue_ms - s.render_ms - s.encode_ms, kb: image.length / 1024, threads: s.threads });
      if (save && i === frames - 1) fs.writeFileSync(`${save}/still_${width}x${height}_az${camera.azimuth}.${header.format}`, image);
      await new Promise((r) => setTimeout(r, 20));
    }
    const m = {};
    for (const k of Object.keys(rows[0])) m[k] = f(median(rows.map((r) => r[k])));
    out.push({ size: `${width}x${height}`, ...m, first: Object.fromEntries(Object.entries(rows[0]).map(([k, x]) => [k, f(x)])) });
  }
  console.log(JSON.stringify({ mode, frames, load: fs.readFileSync('/proc/loadavg', 'utf8').split(' ')[0], medians_ms: out }));
  process.exit(0);
}
