// Benchmark (not a test) of the server's share of a slice step, without a browser: a bare
// WebSocket client over TCP (Nagle off) asks `dasray serve` for axial slices one voxel plane
// apart, one at a time, and times each round trip from the request's write to the last byte of
// the slice. Set beside bench/serve_scroll.mjs's send-to-arrival time, what is left is the
// browser's (its network service, IPC and main thread).
//
//   node bench/serve_slice_roundtrip.mjs HOST:PORT [--steps 60] [--encoding raw|png]
//
// Start the server first (`dasray serve SCAN --port PORT`; a loopback bind needs no token).
import { connectBareWebSocket } from './bare_websocket.mjs';

const argv = process.argv.slice(2);
const arg = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const [host, port] = (argv[0] || '').split(':');
if (!port) throw new Error('usage: node bench/serve_slice_roundtrip.mjs HOST:PORT [--steps N] [--encoding raw|png]');
const steps = Number(arg('--steps', 60)), encoding = arg('--encoding', 'raw');

const ask = connectBareWebSocket(host, port, () => run());
const slice = (header) => header.type === 'slice';

async function run() {
  const first = (await ask({ type: 'slice', seq: 1, plane: 'axial', encoding }, slice)).header;
  const [lo] = first.position_range, count = first.index_count;
  const trips = [], server = [];
  for (let i = 0; i < steps; ++i) {
    const position = lo + (i % count) * first.step_mm;
    const { ms, header } = await ask({ type: 'slice', seq: i + 2, plane: 'axial', position, encoding }, slice);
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
