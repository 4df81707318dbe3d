// dasray serve's page: sends the view over a WebSocket, paints the frames the server renders,
// and turns mouse input into camera, window/level and parameter changes. While the user drags,
// requests are "moving" (the server renders at reduced resolution, JPEG); on release a still
// request follows at once (full resolution, lossless PNG). One request is in flight at a time
// and input is coalesced into the next, so a slow frame never queues up stale ones.
import { LAYOUTS, VIEWS, defaultState, parseHash, setServerInfo, toHash, viewMessage } from './view_state.js';
import { cameraBasis, drawOrientation } from './orientation.js';
import { createTfEditor, remapPoints, setTfPointLimit } from './tf_editor.js';
import { PLANES, centreVoxelWorld } from './slice_geometry.js';
import { createSlicePane } from './slice_pane.js';
import { drawPlaneOutlines } from './plane_outlines.js';
import { fillLabelPanel } from './labels_panel.js';
import { createGradientEditor } from './gradient_editor.js';
import { HANDLE_PX, clipFacingCamera, clipPolygon, clipCentre, dragClip, dragFace, drawHandles, fullCrop, handleAt,
  rotateClip, roundedCrop } from './handles3d.js';
import { project } from './plane_outlines.js';
import { EARLY_SEQ, LAST_EARLY_SEQ, sameRequest, sliceRequest, startState } from './early_requests.js';

performance.mark('dasray-app');  // bench/serve_first_picture.mjs: when the modules run

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const ctx2d = canvas.getContext('2d');
const token = new URLSearchParams(location.search).get('token');
const withToken = (path) => (token ? `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}` : path);

let state = null;          // parseHash(location.hash) once /api/info gave the defaults
let info = null;           // /api/info
let socket = null;
let seq = LAST_EARLY_SEQ;  // the page's own requests are numbered after the boot's (early_requests.js)
const ignoredEarly = new Set();  // the seqs of the boot's requests not adopted: their answers are dropped
let inFlight = null;       // {seq, moving, sentAt, inputAt}
let wanted = null;         // {moving, inputAt}: a request to send when the one in flight lands
let lastStill = null;      // {blob, seq} of the last lossless frame, for "save PNG"
const latencies = [];      // input-to-paint, ms, recent frames
const paints = [];         // paint times, for fps
let lastHeader = null;
let stillSize = null;      // the canvas size of the last still frame asked for

// Exposed for the browser tests and the benchmark.
// captureNext: the next moving frame painted is kept (pixels + the state it shows), so the
// benchmark can compare it with the still frame of the same camera; show(s) renders state s.
const probe = { painted: { seq: -1, moving: false, at: 0, width: 0, height: 0 }, frames: [], errors: [],
  captureNext: false, captures: [],
  show(s) { state = structuredClone(s); request(false); },
  get state() { return state; }, get seq() { return seq; }, get header() { return lastHeader; },
  get still() { return lastStill; },
  cameraBasis };
window.dasray = probe;

// The slice panes share the socket, the sequence numbers and the state with the 3D view.
const sliceApp = {
  get state() { return state; },
  nextSeq: () => ++seq,
  send: (m) => { if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(m)); },
  changed: (what, moving, plane) => sliceChanged(what, moving, plane),
  sliceShown: (pane) => sliceShown(pane),
};
const panes = {};
for (const plane of Object.keys(PLANES))
  panes[plane] = createSlicePane(plane, document.querySelector(`.pane[data-pane="${plane}"]`), sliceApp);
probe.panes = panes;

// Editing the transfer function makes it custom: while a point is dragged the requests are
// moving (progressive), and its release sends the still one.
const tfEditor = createTfEditor($('tf-canvas'), $('tf-zoom'), (points, moving) => {
  state.tf = points.map((p) => [...p]);
  syncControls();
  request(moving);
}, $('tf-color'));
probe.tfEditor = tfEditor;

// The gradient-opacity curve: null in the state means the preset's own; an edit makes it explicit.
const goEditor = createGradientEditor($('go-canvas'), (points, moving) => {
  state.go = points;
  request(moving);
});
probe.goEditor = goEditor;

function message(text) { $('message').textContent = text || ''; }

// ---- connection ---------------------------------------------------------------------------
// The first socket and /api/info were opened by index.html's boot script while the modules
// loaded (window.dasrayBoot), and, when the page's URL names no view, the boot script loaded the
// first picture as an image (a reduced frame of the default view, /api/first.jpg) that the
// browser painted in the 3D pane; later sockets (a reconnect) are opened here.
const boot = window.dasrayBoot || null;

function connect(first = null) {
  const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${withToken('/ws')}`;
  socket = first ? first.socket : new WebSocket(url);
  socket.binaryType = 'arraybuffer';
  // The boot's requests adopted below (adoptEarly) are in flight on its socket (or answered):
  // its open asks only for what they do not cover.
  let early = first ? { still: false, panes: new Set() } : null;
  const opened = async () => {
    // bench/serve_first_picture.mjs reads the marks (the boot script marks its socket's open)
    if (!performance.getEntriesByName('dasray-socket-open').length) performance.mark('dasray-socket-open');
    await infoLoaded;  // the socket opens while /api/info loads: the requests need its state
    const adopted = early || { still: false, panes: new Set() };
    early = null;
    for (const p of Object.values(panes)) if (!adopted.panes.has(p.plane)) p.inFlight = null;
    if (!adopted.still && (!inFlight || !inFlight.firstImage)) askFirst();
    for (const p of Object.values(panes)) if (!adopted.panes.has(p.plane)) p.request();
  };
  socket.onopen = opened;
  socket.onclose = () => {
    if (inFlight && inFlight.firstImage) inFlight = null;
    message('disconnected; retrying…');
    setTimeout(connect, 1000);
  };
  const receive = (e) => (typeof e.data === 'string' ? onText(JSON.parse(e.data)) : onFrame(e.data, performance.now(), e.bitmap));
  socket.onmessage = receive;
  if (!first) return;
  // The boot script's socket, taken over once /api/info gave the state: what it asked is
  // adopted or ignored, what it kept is handled here, in order.
  first.taken = true;
  adoptEarly(first, early);
  if (first.image) adoptFirstImage(first, early.still);
  for (const e of first.queue.splice(0)) receive(e);
  if (socket.readyState === WebSocket.OPEN) opened();
  else if (socket.readyState !== WebSocket.CONNECTING) socket.onclose();
}

// The boot's requests (early_requests.js) that are exactly what the page would ask now are its
// requests in flight; the answers of the others are dropped (a window whose 3D pane is not the
// size the boot assumed, a URL it read otherwise).
function adoptEarly(first, early) {
  const size = canvasSize();
  const mine = { still: canvas.clientWidth ? viewMessage(state, EARLY_SEQ.still, false, size.width, size.height) : null };
  for (const p of Object.values(panes)) mine[p.plane] = state.cross ? sliceRequest(state, EARLY_SEQ[p.plane], p.plane, p.encoding) : null;
  probe.early = { adopted: [], ignored: [] };  // for the tests
  for (const [kind, asked] of Object.entries(first.asked || {})) {
    if (!sameRequest(asked, mine[kind])) {
      ignoredEarly.add(asked.seq);
      probe.early.ignored.push(kind);
      continue;
    }
    probe.early.adopted.push(kind);
    if (kind === 'still') {
      inFlight = { seq: asked.seq, moving: false, sentAt: 0, inputAt: 0, state: structuredClone(state), early: true };
      stillSize = size;
      early.still = true;
    } else {
      panes[kind].adoptEarly(asked.seq);
      early.panes.add(kind);
    }
  }
}

// Whether the first image (the server's defaults) is the picture of the state the URL gave.
function firstImageShowsState() {
  const shown = (s) => JSON.stringify(viewMessage(s, 0, true, 0, 0));
  return shown(state) === shown(parseHash(''));
}

// The first picture of a connection: after the boot's first image, the still frame; else a
// reduced frame at once, then the still (requestFirst).
function askFirst() {
  inFlight = null;
  if (probe.painted.seq === 0) request(false);
  else requestFirst();
}

// The boot's first image is the request in flight (a still asked meanwhile waits: the image is
// the sooner picture), unless the boot's still was adopted (`stillAsked`). Once it decoded, it is
// drawn into the 3D canvas as a frame of seq 0 (unless the still came first) and removed, and
// the still is asked if it was not; when it failed (a label map, no scan), the page asks.
function adoptFirstImage(first, stillAsked) {
  const image = first.image;
  if (!firstImageShowsState()) return image.remove();
  if (!stillAsked) inFlight = { seq: 0, moving: true, sentAt: 0, inputAt: 0, state: structuredClone(state), firstImage: true };
  const adopt = () => {
    if (probe.painted.seq >= 0 || (!stillAsked && (!inFlight || !inFlight.firstImage))) return;
    const timing = performance.getEntriesByName(image.currentSrc)[0];
    const render = timing && (timing.serverTiming || []).find((t) => t.name === 'render');
    const header = { seq: 0, moving: true, format: 'jpeg', width: image.naturalWidth, height: image.naturalHeight,
      canvas_width: first.size[0], canvas_height: first.size[1], scan_id: info.scan && info.scan.id,
      stats: { render_ms: render ? render.duration : null } };
    paint(image, header);
    shown(header, stillAsked ? null : inFlight, first.paintedAt ?? performance.now(), null);
    probe.firstImage = image.currentSrc;  // for the tests
  };
  // Loaded already (the usual case): drawn now, before an answer kept meanwhile (the still)
  // is painted over it, so the frames list it first as the screen showed it.
  if (image.complete && image.naturalWidth) adopt();
  image.decode().then(adopt, () => {}).finally(() => {
    image.remove();
    if (stillAsked || !inFlight || !inFlight.firstImage) return;
    inFlight = null;
    wanted = null;
    if (socket.readyState === WebSocket.OPEN) askFirst();  // else the socket's open event asks
  });
}

function onText(m) {
  if (m.type === 'error' && ignoredEarly.has(m.seq)) return;
  if (m.type === 'error') {
    probe.errors.push(m);
    message(m.message);
    roiAsked = false;
    if (inFlight && m.seq === inFlight.seq) landed();
    for (const p of Object.values(panes)) p.landed(m.seq);
  } else if (m.type === 'roi') {
    roiAsked = false;
    const p = panes[m.plane];
    p.roi = m;
    probe.roi = m;
    p.draw();
  } else if (m.type === 'pick') {
    probe.pick = m;
    if (!m.hit) return message('no surface under the pointer');
    state.cross = m.point;
    const how = m.rule === 'first hit' ? `T ${m.isovalue.toFixed(1)}` : m.rule;
    message(`crosshair on the picture at ${m.point.map((x) => x.toFixed(1)).join(', ')} mm (${how})`);
    sliceChanged('cross', false);
  } else if (m.type === 'opening') {
    message(`loading ${m.path}…`);
  }
}

// `decoded`: the picture's bitmap when the boot script decoded it already (a promise).
async function onFrame(buffer, arrivedAt, decoded = null) {
  const view = new DataView(buffer);
  const n = view.getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  if (ignoredEarly.has(header.seq)) return;
  if (header.type === 'slice') return panes[header.plane].onSlice(header, new Uint8Array(buffer, 4 + n), arrivedAt);
  const request = inFlight && inFlight.seq === header.seq ? inFlight : null;
  if (request && request.early && (header.canvas_width !== stillSize.width || header.canvas_height !== stillSize.height)) {
    probe.early.stillRejected = true;  // the boot's still, answered for another size than asked: asked again
    wanted = null;
    return send(false, performance.now());
  }
  const blob = new Blob([new Uint8Array(buffer, 4 + n)], { type: header.format === 'png' ? 'image/png' : 'image/jpeg' });
  if (info && info.scan && header.scan_id !== info.scan.id) loadInfo();
  const bitmap = await (decoded || Promise.reject()).catch(() => createImageBitmap(blob));
  // A still frame is never replaced by an older moving one that decoded later.
  if (header.seq >= probe.painted.seq) {
    paint(bitmap, header);
    shown(header, request, performance.now(), blob);
  }
  bitmap.close();
  if (request) landed();
}

// The bookkeeping of a frame painted at `now` (here or by the boot script): the probe, the
// stats overlay, the 3D overlay.
function shown(header, request, now, blob) {
  if (header.moving && probe.captureNext && request) {
    probe.captureNext = false;
    probe.captures.push({ state: request.state, pixels: ctx2d.getImageData(0, 0, canvas.width, canvas.height) });
  }
  if (request) latencies.push(now - request.inputAt);
  if (latencies.length > 60) latencies.shift();
  paints.push(now);
  while (paints.length && now - paints[0] > 1000) paints.shift();
  probe.painted = { seq: header.seq, moving: header.moving, at: now, width: header.width, height: header.height };
  probe.frames.push({ seq: header.seq, moving: header.moving, latency: request ? now - request.inputAt : null,
    at: now, width: header.width, height: header.height, render_ms: header.stats.render_ms, firstImage: header.seq === 0 });
  if (probe.frames.length > 5000) probe.frames.shift();
  probe.first ??= { seq: header.seq, width: header.width, height: header.height, blob };  // for the tests
  if (!header.moving) lastStill = { blob, seq: header.seq };
  lastHeader = header;
  showStats();
  drawOutlines();
}

function paint(bitmap, header) {
  if (canvas.width !== header.canvas_width || canvas.height !== header.canvas_height) {
    canvas.width = header.canvas_width;
    canvas.height = header.canvas_height;
  }
  ctx2d.imageSmoothingEnabled = true;
  ctx2d.imageSmoothingQuality = 'high';
  ctx2d.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
}

// The first picture of a connection: a reduced (moving) frame at once, then the full still one
// when it lands (asked together, the still one would cancel it on the server).
function requestFirst() {
  request(true);
  if (inFlight && inFlight.moving) wanted = { moving: false, inputAt: inFlight.inputAt };
}

function landed() {
  inFlight = null;
  if (wanted) { const w = wanted; wanted = null; send(w.moving, w.inputAt); }
}

// Asks for a frame of the current state. While one is in flight the newest wish waits (a still
// wish wins over a moving one and is sent at once: the server cancels the moving render).
function request(moving, inputAt = performance.now()) {
  if (!socket || socket.readyState !== WebSocket.OPEN) return;
  if (!canvas.clientWidth) return;  // the 3D pane is hidden (a 1-up slice layout)
  if (inFlight && (moving || !inFlight.moving || inFlight.firstImage)) {
    wanted = { moving: moving && (!wanted || wanted.moving), inputAt: wanted ? wanted.inputAt : inputAt };
    return;
  }
  if (!moving) wanted = null;  // the still frame supersedes any moving wish
  send(moving, inputAt);
}

function send(moving, inputAt) {
  const { width, height } = canvasSize();
  seq += 1;
  inFlight = { seq, moving, sentAt: performance.now(), inputAt, state: structuredClone(state) };
  if (!moving) stillSize = { width, height };
  socket.send(JSON.stringify(viewMessage(state, seq, moving, width, height)));
  if (!moving) saveHash();
  drawOrientation($('orientation'), state.az, state.el);
}

function saveHash() { history.replaceState(null, '', toHash(state)); }

// The canvas in device pixels, so the picture is sharp at any devicePixelRatio.
function canvasSize() {
  const dpr = window.devicePixelRatio || 1;
  return { width: Math.max(16, Math.round(canvas.clientWidth * dpr)),
    height: Math.max(16, Math.round(canvas.clientHeight * dpr)) };
}

// ---- slice panes ----------------------------------------------------------------------------
function requestSlices(except) {
  for (const p of Object.values(panes)) if (p.plane !== except) p.request();
}

// What follows a slice put on its pane (from the server or the pane's cache).
function sliceShown(pane) {
  const header = pane.header;
  // The ROI reads the slice it is drawn on: ask again when that slice moved (or on load).
  if (state.roi && state.roi.plane === header.plane && (!pane.roi || pane.roi.position_mm !== header.position_mm) &&
      !roiAsked) sendRoi();
  if (!state.sw) syncSliceControls();  // the SW/SL fields show the server's default window
  drawOutlines();
}

function redrawSlices() { for (const p of Object.values(panes)) p.draw(); }

// Over the 3D view: the slice planes and the crosshair point (when "planes in 3D" is on), the
// crop box's handles and the clip plane (while they are edited).
function drawOutlines() {
  if (!lastHeader) return;  // nothing drawn over the view yet
  const overlay = $('view-overlay');
  drawPlaneOutlines(overlay, state && state.planes ? lastHeader : null, Object.values(panes));
  if (!state || !lastHeader || !lastHeader.projection || !info || !info.scan) return;
  const g = overlay.getContext('2d'), dpr = window.devicePixelRatio || 1;
  const sx = overlay.width / lastHeader.canvas_width, sy = overlay.height / lastHeader.canvas_height;
  drawHandles(g, lastHeader.projection, info.scan, state, sx, sy, dpr);
  const c = state.planes && state.cross && project(lastHeader.projection, state.cross);
  if (c) {
    g.strokeStyle = '#ff0';
    g.lineWidth = 2 * dpr;
    g.beginPath();
    g.arc(c[0] * sx, c[1] * sy, 5 * dpr, 0, 2 * Math.PI);
    g.stroke();
  }
}

// The 3D canvas pixel (of the last frame) under a pointer event.
function framePixel(e) {
  const r = canvas.getBoundingClientRect(), h = lastHeader;
  return [(e.clientX - r.left) * (h.canvas_width / r.width), (e.clientY - r.top) * (h.canvas_height / r.height)];
}

// Asks the server which surface point pixel (x, y) of the current view shows (the reply moves
// the crosshair, onText).
function sendPick(x, y) {
  const { width, height } = canvasSize();
  const px = Math.max(0, Math.min(width - 1, Math.floor(x))), py = Math.max(0, Math.min(height - 1, Math.floor(y)));
  sliceApp.send({ ...viewMessage(state, ++seq, false, width, height), type: 'pick', x: px, y: py });
}

let roiAsked = false;  // an roi request is in flight
function sendRoi() {
  const r = state.roi, p = r && panes[r.plane];
  if (!p || !p.header) return;
  roiAsked = true;
  sliceApp.send({ type: 'roi', seq: ++seq, plane: r.plane, position: p.header.position_mm, centre: r.c, radius: r.r,
    slab: state.slab, slab_mode: state.slabMode });
}

// What a slice pane changed: the crosshair moves the other panes (and redraws its own lines),
// a step moves its own pane, the slice window or slab redraws all three.
function sliceChanged(what, moving, plane) {
  if (what === 'cross') requestSlices(plane);
  if (what === 'step') panes[plane].request();
  if (what === 'sw' || what === 'slab' || what === 'labels') requestSlices();
  if (what === 'roi') sendRoi();
  if (what === 'labels') request(false);
  redrawSoon();
  clearTimeout(hashTimer);
  if (!moving) saveHash();
  else hashTimer = setTimeout(saveHash, 300);  // a scroll or drag has no "up" here: save when it pauses
}
let hashTimer = 0;

// The panes' crosshair lines, the 3D overlay and the fields, redrawn once before the next
// paint, after the request is on its way: a scroll step's slice (and the next input) need not
// wait behind three canvases redrawn for each event. A pane whose slice is in flight redraws
// when it lands.
let redrawPending = false;
function redrawSoon() {
  if (redrawPending) return;
  redrawPending = true;
  requestAnimationFrame(() => {
    redrawPending = false;
    for (const p of Object.values(panes)) if (!p.inFlight) p.draw();
    drawOutlines();
    syncSliceControls();
  });
}

function syncSliceControls() {
  $('slab').value = state.slab;
  $('slab-mode').value = state.slabMode;
  $('tool').value = state.tool;
  $('planes').checked = state.planes;
  const h = Object.values(panes).find((p) => p.header)?.header;
  const sw = state.sw || (h ? [h.window, h.level] : null);
  if (sw) { $('slice-window').value = Number(sw[0].toFixed(1)); $('slice-level').value = Number(sw[1].toFixed(1)); }
  for (const b of document.querySelectorAll('#layouts button')) b.classList.toggle('active', b.dataset.layout === state.layout);
}

function applyLayout() {
  $('layout').className = state.layout === '2x2' ? 'l-2x2' : 'l-1';
  for (const el of document.querySelectorAll('#layout .pane')) el.classList.toggle('active', el.dataset.pane === state.layout);
  syncSliceControls();
}

function setLayout(layout) {
  state.layout = LAYOUTS.includes(layout) ? layout : '2x2';
  applyLayout();
  saveHash();
}

// ---- stats overlay ------------------------------------------------------------------------
function percentile(values, p) {
  if (!values.length) return NaN;
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(p * s.length))];
}

function showStats() {
  const h = lastHeader, s = h.stats;
  const f = (x) => (Number.isFinite(x) ? x.toFixed(1) : '–');
  $('stats').textContent =
    `${h.moving ? 'moving' : 'still'} ${h.format} ${h.width}×${h.height} of ${h.canvas_width}×${h.canvas_height}\n` +
    `fps ${paints.length}   latency ${f(latencies.at(-1))} ms (p50 ${f(percentile(latencies, 0.5))}, p95 ${f(percentile(latencies, 0.95))})\n` +
    `render ${f(s.render_ms)} = prep ${f(s.preprocess_ms)} + sampling ${f(s.sampling_ms)} + drawing ${f(s.drawing_ms)}\n` +
    `encode ${f(s.encode_ms)}  queue ${f(s.queue_ms)}  samples/ray ${f(s.samples_per_ray)}  T ${f(s.isovalue)}`;
}

// ---- mouse --------------------------------------------------------------------------------
let drag = null;  // {kind, x, y, start state}
let wheelTimer = 0;

function dragKind(e) {
  if (e.button === 1 || (e.button === 0 && e.shiftKey)) return 'pan';
  if (e.button === 2 || (e.button === 0 && e.ctrlKey)) return 'zoom';
  if (e.button === 0 && e.altKey) return 'windowlevel';
  return e.button === 0 ? 'orbit' : null;
}

function effectiveWindowLevel() {
  if (state.window != null && state.level != null) return [state.window, state.level];
  const p = presetInfo();
  if (p) return [p.hi - p.lo, (p.hi + p.lo) / 2];
  const sc = info && info.scan;
  return sc ? [sc.value_max - sc.value_min, (sc.value_max + sc.value_min) / 2] : [1000, 0];
}

canvas.addEventListener('contextmenu', (e) => e.preventDefault());
canvas.addEventListener('pointerdown', (e) => {
  // A crop or clip handle under the pointer takes the drag before the camera does.
  const grab = e.button === 0 && lastHeader && lastHeader.projection && info && info.scan &&
    handleAt(lastHeader.projection, info.scan, state, ...framePixel(e), HANDLE_PX * (lastHeader.canvas_width / canvas.clientWidth) * 1.5);
  // Shift on the clip plane's handle turns the plane instead of moving it.
  const kind = grab ? (grab.kind === 'clip' && e.shiftKey ? 'clip-turn' : grab.kind) : dragKind(e);
  if (!kind) return;
  e.preventDefault();
  canvas.setPointerCapture(e.pointerId);
  drag = { kind, x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, wl: effectiveWindowLevel(),
    pick: e.button === 0 && (e.ctrlKey || e.metaKey) && !grab, key: grab && grab.key, pivot: grab && grab.centre,
    crop: [...(state.crop || fullCrop(info.scan))] };
});
canvas.addEventListener('pointermove', (e) => {
  if (!drag) return;
  if (drag.pick) {  // a ctrl/cmd-click until it moves: then it is the zoom drag
    if (Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0) < 4) return;
    drag.pick = false;
  }
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  const h = Math.max(1, canvas.clientHeight);
  if (drag.kind === 'orbit') {
    state.az -= dx * 0.4;
    state.el = Math.max(-90, Math.min(90, state.el + dy * 0.4));
  } else if (drag.kind === 'pan') {
    state.pan = [state.pan[0] - (dx / (h / 2)) / state.zoom, state.pan[1] + (dy / (h / 2)) / state.zoom];
  } else if (drag.kind === 'zoom') {
    state.zoom = Math.max(info.limits.zoom_min, Math.min(info.limits.zoom_max, state.zoom * Math.exp(-dy * 0.01)));
  } else if (drag.kind === 'windowlevel') {
    const [w, l] = drag.wl, k = w / Math.max(1, canvas.clientWidth);
    drag.wl = [Math.max(1, w + dx * k * 2), l - dy * k * 2];
    setWindowLevel(...drag.wl);
    syncControls();
  } else if (drag.kind === 'clip-turn') {
    state.clip = rotateClip(state.clip, drag.pivot, lastHeader.projection, dx, dy, 0.5);
    syncControls();
    drawOutlines();
  } else if (drag.kind === 'crop' || drag.kind === 'clip') {
    const f = lastHeader.canvas_width / canvas.clientWidth, pr = lastHeader.projection;
    if (drag.kind === 'crop') {
      drag.crop = dragFace(info.scan, drag.crop, drag.key, pr, dx * f, dy * f);
      state.crop = roundedCrop(drag.crop);
    } else {
      const centre = clipCentre(clipPolygon(info.scan, state.clip));
      if (centre) state.clip = dragClip(state.clip, centre, pr, dx * f, dy * f, mmPerFramePixel());
    }
    syncControls();
    drawOutlines();
  }
  request(true, e.timeStamp || performance.now());
});
const endDrag = (e) => {
  if (!drag) return;
  const click = drag.pick && Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0) < 4;
  drag = null;
  if (click && lastHeader) return sendPick(...framePixel(e));
  request(false);
};
canvas.addEventListener('pointerup', endDrag);
canvas.addEventListener('pointercancel', endDrag);
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  state.zoom = Math.max(info.limits.zoom_min, Math.min(info.limits.zoom_max, state.zoom * Math.exp(-e.deltaY * 0.0015)));
  request(true, e.timeStamp || performance.now());
  clearTimeout(wheelTimer);
  wheelTimer = setTimeout(() => request(false), 120);  // a wheel has no "up": settle when it pauses
}, { passive: false });
canvas.addEventListener('dblclick', () => resetCamera());
for (const p of Object.values(panes)) {
  document.querySelector(`.pane[data-pane="${p.plane}"] canvas`).addEventListener('dblclick', () =>
    setLayout(state.layout === p.plane ? '2x2' : p.plane));
}

function resetCamera() {
  Object.assign(state, { az: 0, el: 0, zoom: 1, pan: [0, 0], oc: null });
  request(false);
}

// About how many mm one pixel of the 3D frame spans at the volume's centre depth (the clip
// plane's drag when it faces the eye).
function mmPerFramePixel() {
  const sc = info.scan, h = lastHeader.canvas_height;
  const size = Math.hypot(...sc.dims.map((n, a) => n * sc.spacing[a]));
  return size / (h * Math.max(0.05, state.zoom));
}

// ---- controls -----------------------------------------------------------------------------
function presetInfo() {
  if (!info) return null;
  const name = state.preset || (info.scan && info.scan.default_preset);
  return info.presets.find((p) => p.name === name) || null;
}

// The editor's points: the custom tf, else the preset's points at the current window/level
// (what the server renders), else the grey ramp of the 'window' preset (make_window).
function syncEditor(options) {
  if (!info || !info.scan) return;
  const p = presetInfo(), [w, l] = effectiveWindowLevel();
  const points = state.tf ||
    (p ? remapPoints(p.points, p.lo, p.hi, l - w / 2, l + w / 2) : [[l - w / 2, 0, 0, 0, 0], [l + w / 2, 1, 1, 1, 0.08]]);
  tfEditor.set(points, info.scan.histogram, options);
  const sc = info.scan;
  goEditor.set(state.go ?? (p && p.gradient_opacity) ?? [],
    (sc.value_max - sc.value_min) / Math.min(...sc.spacing) / 8);
}

// A custom tf moves with the window, as a preset does on the server.
function setWindowLevel(w, l) {
  if (state.tf) {
    const [w0, l0] = effectiveWindowLevel();
    state.tf = remapPoints(state.tf, l0 - w0 / 2, l0 + w0 / 2, l - w / 2, l + w / 2);
  }
  state.window = w;
  state.level = l;
  syncEditor({ keepZoom: true });
}

function fillSelect(select, values, current) {
  select.replaceChildren(...values.map((v) => new Option(v.label ?? v, v.value ?? v)));
  select.value = current;
}

// The preset menu grouped as a clinician looks for them: CT, MR, the imported clinical set
// (Slicer's, by its own groups), then the grey ramps and the editable ones.
const PRESET_GROUPS = ['CT', 'MR', 'clinical CT', 'clinical MR', 'clinical other', 'grey', 'edit'];
function fillPresets(select, presets, current) {
  const group = (p) => p.group ||
    (/^ct-/i.test(p.name) ? 'CT' : /^mr-/i.test(p.name) ? 'MR' : /^gray|^window$/.test(p.name) ? 'grey' : 'edit');
  select.replaceChildren(...PRESET_GROUPS.map((label) => {
    const g = document.createElement('optgroup');
    g.label = label;
    g.append(...presets.filter((p) => group(p) === label).map((p) => new Option(p.name, p.name)));
    return g;
  }).filter((g) => g.children.length));
  select.value = current;
}

function syncControls() {
  $('preset').value = state.tf ? 'custom' : state.preset || (info && info.scan ? info.scan.default_preset : '');
  $('mode').value = state.mode;
  const [w, l] = effectiveWindowLevel();
  $('window').value = Number(w.toFixed(1));
  $('level').value = Number(l.toFixed(1));
  $('iso').value = state.iso ?? '';
  $('d1').value = state.d1;
  $('d2').value = state.d2;
  $('distance').value = state.distance;
  $('preintegrate').checked = state.preintegrate;
  $('das-rule').value = state.dasRule;
  $('das-tolerance').value = state.tolerance;
  $('filter').value = state.filter ?? '';
  $('crop').value = state.crop ? state.crop.join(',') : '';
  $('clip').value = state.clip ? state.clip.map((x) => Number(x.toFixed(3))).join(',') : '';
  $('edit-crop').checked = state.editCrop;
  $('edit-clip').checked = state.editClip;
  syncSliceControls();
}

function parseList(text, n) {
  if (!text.trim()) return null;
  const v = text.split(',').map(Number);
  if (v.length !== n || !v.every(Number.isFinite)) throw new Error(`expected ${n} comma-separated numbers`);
  return v;
}

function onControl(apply) {
  return () => {
    try {
      apply();
      message('');
      request(false);
    } catch (err) {
      message(err.message);
    }
  };
}

function bindControls() {
  for (const b of document.querySelectorAll('#views button[data-view]')) {
    b.addEventListener('click', () => {
      [state.az, state.el] = VIEWS[b.dataset.view];
      state.pan = [0, 0];
      request(false);
    });
  }
  $('reset').addEventListener('click', resetCamera);
  $('preset').addEventListener('change', onControl(() => {
    if ($('preset').value === 'custom') {  // start editing from what is shown
      state.tf = tfEditor.points.map((p) => [...p]);
      $('tf-panel').hidden = false;
      return;
    }
    state.preset = $('preset').value;
    state.tf = null;
    state.go = null;  // the preset's own gradient opacity
    state.window = state.level = null;  // each preset starts at its own window
    // A clinical MIP or X-ray preset is a projection: switch to its blend mode (and back to the
    // server's default for a composite one after a projection).
    const p = presetInfo(), projection = (m) => m === 'mip' || m === 'aip';
    if (p && p.mode && projection(p.mode)) state.mode = p.mode;
    else if (projection(state.mode)) state.mode = defaultState().mode;
    syncControls();
    syncEditor();
  }));
  $('tf-toggle').addEventListener('click', () => { $('tf-panel').hidden = !$('tf-panel').hidden; });
  $('mode').addEventListener('change', onControl(() => { state.mode = $('mode').value; }));
  const wl = onControl(() => {
    const w = Number($('window').value), l = Number($('level').value);
    if (!(w > 0) || !Number.isFinite(l)) throw new Error('window must be > 0 and level a number');
    setWindowLevel(w, l);
  });
  $('window').addEventListener('change', wl);
  $('level').addEventListener('change', wl);
  $('iso').addEventListener('change', onControl(() => {
    state.iso = $('iso').value === '' ? null : Number($('iso').value);
  }));
  $('d1').addEventListener('change', onControl(() => { state.d1 = Number($('d1').value); }));
  $('d2').addEventListener('change', onControl(() => { state.d2 = Number($('d2').value); }));
  $('distance').addEventListener('change', onControl(() => { state.distance = $('distance').value; }));
  $('preintegrate').addEventListener('change', onControl(() => { state.preintegrate = $('preintegrate').checked; }));
  $('das-rule').addEventListener('change', onControl(() => { state.dasRule = $('das-rule').value; }));
  $('das-tolerance').addEventListener('change', onControl(() => { state.tolerance = Number($('das-tolerance').value); }));
  $('filter').addEventListener('change', onControl(() => { state.filter = $('filter').value || null; }));
  $('crop').addEventListener('change', onControl(() => { state.crop = parseList($('crop').value, 6); }));
  $('clip').addEventListener('change', onControl(() => { state.clip = parseList($('clip').value, 4); }));
  $('save').addEventListener('click', savePng);
  $('save-layout').addEventListener('click', () => saveLayout(Number($('save-scale').value), $('save-overlays').checked));
  $('link').addEventListener('click', async () => {
    history.replaceState(null, '', toHash(state));
    try {
      await navigator.clipboard.writeText(location.href);
      message('link copied');
    } catch {
      message(location.href);  // no clipboard permission: show it to copy by hand
    }
  });
  const openFile = async (path, as) => {
    if (!path) return;
    const r = await fetch(withToken(`/api/open?path=${encodeURIComponent(path)}&as=${as}`));
    const body = await r.json();
    if (!r.ok) return message(body.error);
    message(`loading ${path}${as === 'labels' ? ' as labels' : ''}…`);
    waitForScan(as === 'labels');
  };
  $('scan').addEventListener('change', () => openFile($('scan').value, 'scan'));
  $('labels-file').addEventListener('change', () => openFile($('labels-file').value, 'labels'));
  $('orbit-centre').addEventListener('click', () => {
    if (!state.cross) return;
    state.oc = [...state.cross];
    state.pan = [0, 0];
    request(false);
  });
  $('edit-crop').addEventListener('change', () => { state.editCrop = $('edit-crop').checked; drawOutlines(); });
  $('edit-clip').addEventListener('change', () => {
    state.editClip = $('edit-clip').checked;
    if (state.editClip && !state.clip) return clipFacingView();
    drawOutlines();
  });
  $('clip-face').addEventListener('click', clipFacingView);
  $('crop-clear').addEventListener('click', () => { state.crop = null; syncControls(); drawOutlines(); request(false); });
  $('clip-clear').addEventListener('click', () => { state.clip = null; syncControls(); drawOutlines(); request(false); });
  $('go-reset').addEventListener('click', () => { state.go = null; syncEditor({ keepZoom: true }); request(false); });
  $('go-off').addEventListener('click', () => { state.go = []; syncEditor({ keepZoom: true }); request(false); });
  // Its first notice comes with the page's first layout, when the still of that size may be on
  // its way already (the first image's follow-up): a still is asked only for a new size.
  new ResizeObserver(() => {
    const { width, height } = canvasSize();
    if (!stillSize || stillSize.width !== width || stillSize.height !== height) request(false);
    drawOutlines();
  }).observe(canvas);
  window.addEventListener('hashchange', () => {
    state = stateFromHash();
    if (!state.cross && info && info.scan) state.cross = centreVoxelWorld(info.scan);
    applyLayout();
    syncControls();
    syncEditor();
    request(false);
    requestSlices();
  });
  for (const b of document.querySelectorAll('#layouts button')) b.addEventListener('click', () => setLayout(b.dataset.layout));
  $('slab').addEventListener('change', () => {
    const v = Number($('slab').value);
    if (!(v >= 0)) return message('slab thickness must be >= 0 mm');
    state.slab = v;
    sliceChanged('slab', false);
    sliceChanged('roi', false);
  });
  $('slab-mode').addEventListener('change', () => { state.slabMode = $('slab-mode').value; sliceChanged('slab', false); });
  $('tool').addEventListener('change', () => { state.tool = $('tool').value; saveHash(); });
  $('planes').addEventListener('change', () => { state.planes = $('planes').checked; drawOutlines(); saveHash(); });
  $('clear-meas').addEventListener('click', () => { state.meas = state.roi = null; sliceChanged('meas', false); });
  const sliceWl = () => {
    const w = Number($('slice-window').value), l = Number($('slice-level').value);
    if (!(w > 0) || !Number.isFinite(l)) return message('slice window must be > 0 and level a number');
    state.sw = [w, l];
    sliceChanged('sw', false);
  };
  $('slice-window').addEventListener('change', sliceWl);
  // Orientation: the server re-prepares the scan with the new axes (like opening another scan).
  const orient = (m) => {
    if (!socket || socket.readyState !== WebSocket.OPEN) return;
    socket.send(JSON.stringify({ type: 'orient', ...m }));
    waitForScan();
  };
  $('orient-code').addEventListener('change', () => { if ($('orient-code').value) orient({ code: $('orient-code').value }); });
  for (const b of document.querySelectorAll('[data-flip]')) b.addEventListener('click', () => orient({ flips: [b.dataset.flip] }));
  $('slice-level').addEventListener('change', sliceWl);
}

// A clip plane through the crosshair facing the camera of the last frame, edited in 3D.
function clipFacingView() {
  if (!lastHeader || !lastHeader.projection || !state.cross) return;
  state.clip = clipFacingCamera(lastHeader.projection, state.cross).map((x) => Number(x.toFixed(4)));
  state.editClip = true;
  syncControls();
  drawOutlines();
  request(false);
}

function download(blob, suffix) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `dasray-${(info && info.scan ? info.scan.name : 'view').replace(/[^\w.-]+/g, '_')}${suffix}.png`;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// The state the URL names (early_requests.js: a label map opens in the fixed mode, the crosshair
// at the centre voxel unless the URL names one).
function stateFromHash() {
  return info ? startState(info, location.hash) : parseHash(location.hash);
}

function savePng() {
  if (!lastStill) return message('no still frame yet');
  download(lastStill.blob, '');
}

// The visible panes as one picture at `scale` pixels per CSS pixel: the slice panes redrawn at
// that scale (sharp at 2x), the 3D view as rendered with its plane outlines and orientation
// marker; the letters, scale bars and measurements burned in when `overlays`.
async function saveLayout(scale, overlays) {
  const root = $('layout').getBoundingClientRect();
  const out = new OffscreenCanvas(Math.round(root.width * scale), Math.round(root.height * scale));
  const g = out.getContext('2d');
  g.fillStyle = '#333';
  g.fillRect(0, 0, out.width, out.height);
  for (const el of document.querySelectorAll('#layout .pane')) {
    const r = el.getBoundingClientRect();
    if (!r.width) continue;
    const x = (r.left - root.left) * scale, y = (r.top - root.top) * scale;
    const pane = panes[el.dataset.pane];
    if (pane) {
      g.setTransform(scale, 0, 0, scale, x, y);
      pane.drawInto(g, r.width, r.height, overlays);
    } else {
      g.setTransform(1, 0, 0, 1, 0, 0);
      g.drawImage(canvas, x, y, r.width * scale, r.height * scale);
      if (overlays) {
        g.drawImage($('view-overlay'), x, y, r.width * scale, r.height * scale);
        const o = $('orientation'), or = o.getBoundingClientRect();
        g.drawImage(o, x + (or.left - r.left) * scale, y + (or.top - r.top) * scale, or.width * scale, or.height * scale);
      }
    }
  }
  const blob = await out.convertToBlob({ type: 'image/png' });
  probe.savedLayout = { width: out.width, height: out.height, bytes: blob.size };
  download(blob, `-layout@${scale}x`);
}

// `asked`: the answer's promise when it was asked already (the boot script's).
async function loadInfo(asked = null) {
  info = await (asked || fetch(withToken('/api/info')).then((r) => r.json()));
  performance.mark('dasray-info');
  if (!state) {  // the first answer: the defaults and limits come from the server
    setServerInfo(info);
    setTfPointLimit(info.limits.max_tf_points);
    for (const id of ['d1', 'd2']) Object.assign($(id), { min: info.limits.d_min, max: info.limits.d_max });
    Object.assign($('das-tolerance'), { min: info.limits.das_tolerance_min, max: info.limits.das_tolerance_max });
    state = stateFromHash();
    drawOrientation($('orientation'), state.az, state.el);
    applyLayout();
  }
  if (info.scan && !state.cross) state.cross = centreVoxelWorld(info.scan);
  fillLabelPanel($('labels-section'), info.scan && info.scan.labels, state, () => sliceChanged('labels', false));
  fillPresets($('preset'), info.presets.concat([{ name: 'window' }, { name: 'custom' }]), state.preset);
  fillSelect($('mode'), info.modes, state.mode);
  fillSelect($('distance'), info.distances, state.distance);
  fillSelect($('das-rule'), info.das_rules, state.dasRule);
  fillSelect($('filter'), [{ label: "preset's", value: '' }, ...info.filters], state.filter ?? '');
  $('scan').parentElement.hidden = !info.file_picker;
  $('labels-file-row').hidden = !info.file_picker || !info.scan;
  if (info.file_picker) {
    const s = await (await fetch(withToken('/api/scans'))).json();
    const entries = (s.scans || []).map((e) => ({ label: e.path, value: e.path }));
    fillSelect($('scan'), [{ label: info.scan ? `(${info.scan.name})` : '(pick a scan)', value: '' }, ...entries], '');
    const now = info.scan && info.scan.labels ? `(${info.scan.labels.name})` : '(none)';
    fillSelect($('labels-file'), [{ label: now, value: '' }, ...entries], '');
  }
  if (info.load_error) message(info.load_error);
  if (info.scan) $('orient-now').textContent = `now ${info.scan.orientation}`;
  syncControls();
  syncEditor();
  performance.mark('dasray-info-shown');
  return info;
}

// Waits for the scan the loader is preparing; `keepView` (a label map added to this scan) keeps
// the camera, crosshair and settings, a new scan starts from the defaults.
async function waitForScan(keepView = false) {
  const before = info && info.scan ? info.scan.id : 0;
  for (let i = 0; i < 600; ++i) {
    await new Promise((r) => setTimeout(r, 250));
    const now = await loadInfo();
    if (now.load_error) return;
    if (now.scan && now.scan.id !== before && !now.loading) {
      message('');
      if (keepView && now.scan.labels) state.mode = 'fixed';  // label surfaces draw in the fixed mode
      else {
        Object.assign(state, defaultState(), { mode: state.mode, layout: state.layout });
        state.cross = centreVoxelWorld(now.scan);
      }
      fillLabelPanel($('labels-section'), now.scan.labels, state, () => sliceChanged('labels', false));
      syncControls();
      syncEditor();
      requestSlices();
      return request(false);
    }
  }
}

// The page's two first steps at once: /api/info (the state and controls) and the socket.
bindControls();
const infoLoaded = loadInfo(boot && boot.info);
if (boot) infoLoaded.then(() => connect(boot));
else connect();
