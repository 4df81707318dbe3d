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
import fs from 'node:fs';

import { connectBareWebSocket } from './bare_websocket.mjs';

const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const [host, port] = (argv[0] || '').split(':');
if (!port) throw new Error('usage: node bench/serve_still.mjs HOST:PORT [--frames N] [--sizes WxH,...] [--mode M] [--save DIR]');
const frames = Number(arg('--frames', 7)), mode = arg('--mode', 'das'), save = arg('--save', null);
const sizes = arg('--sizes', '1280x800,2560x1600,639x399,1278x798').split(',').map((s) => s.split('x').map(Number));

const ask = connectBareWebSocket(host, port, () => run());
const frame = (header) => header.type === 'frame';  // not e.g. a pick's answer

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
      const { ms, header, body: image } = await ask({ type: 'view', seq: ++seq, moving: false, width, height, camera, mode }, frame);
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
