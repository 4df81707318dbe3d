// One slice pane (axial, coronal or sagittal): asks the server for its plane at the crosshair
// (one request in flight, the newest wish sent when it lands), paints the PNG fitted to the
// pane at devicePixelRatio, draws the overlays, and turns input into crosshair, slice, window/
// level and measurement changes:
//   click or shift-drag: move the crosshair (tool "cross"; shift-drag with any tool)
//   wheel, up/down arrows: one slice;  right- or alt-drag: window/level (all slice panes)
//   tool "distance": two clicks;  tool "roi": press at the centre, drag the radius
// The slices around the current one are fetched in the background once the pane has the
// pointer or the focus (slice_cache.js): a step onto one of them paints in the input's handler.
import { PLANES, edgeLetters, fitImage, imagePixelAt, screenOf, pixelOf, steppedPosition, worldOf } from './slice_geometry.js';
import { drawCrosshair, drawInfo, drawLetters, drawMeasurement, drawRoi, drawScaleBar } from './slice_overlay.js';
import { sliceEncoding, sliceMessage } from './view_state.js';
import { createSliceCache, planeIndex, planePosition } from './slice_cache.js';
import { slicePosition, sliceRequest } from './early_requests.js';

// Slices kept each side of the current one: 6 x 2 x 256 KB at 512x512 per pane, enough ahead
// for a scroll of a notch per frame (a prefetch round trip is ~10 ms).
const CACHE_RADIUS = 6;
// Prefetches are numbered from here, apart from the page's requests (the page's sequence
// numbers stay those of what it asked for; the server takes any seq up to 9e15).
const PREFETCH_SEQ = 4e15;
let prefetchSeq = PREFETCH_SEQ;

// Calls back with the time after the next frame's paint: the rendering steps run after the
// animation-frame callbacks, and a message posted from one is handled after them. (What the
// latency is honestly measured to: a canvas drawn in a handler shows with the next frame.)
function afterNextPaint(callback) {
  requestAnimationFrame(() => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => callback(performance.now());
    channel.port2.postMessage(null);
  });
}

// The raw pixels of a slice (grey or RGB) as RGBA, written a pixel (32 bits) at a time: the
// page's share of a scroll step. Into `reuse` when it has the slice's size (the pane's last
// one: no 1 MB to allocate and clear per step at 512x512).
const littleEndian = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;
function rawImage(header, bytes, reuse) {
  const n = header.width * header.height;
  const out = reuse instanceof ImageData && reuse.width === header.width && reuse.height === header.height
    ? reuse : new ImageData(header.width, header.height);
  const px = new Uint32Array(out.data.buffer);
  if (header.channels === 1 && littleEndian) {
    for (let i = 0; i < n; ++i) px[i] = 0xff000000 | (bytes[i] * 0x010101);
  } else if (header.channels === 1) {
    for (let i = 0; i < n; ++i) px[i] = (bytes[i] * 0x01010100) | 0xff;
  } else {
    const d = out.data;
    for (let i = 0, j = 0; i < n; ++i, j += 3) {
      d[4 * i] = bytes[j];
      d[4 * i + 1] = bytes[j + 1];
      d[4 * i + 2] = bytes[j + 2];
      d[4 * i + 3] = 255;
    }
  }
  return out;
}

// app: { state, send(message) -> seq, changed(what, moving), message(text) }
export function createSlicePane(plane, el, app) {
  const canvas = el.querySelector('canvas');
  const g = canvas.getContext('2d');
  // The lines and text go on a canvas of their own over the slice: a crosshair moved by another
  // pane (every scroll step there) redraws them, not the slice under them.
  const overlay = document.createElement('canvas');
  overlay.className = 'slice-overlay';
  overlay.setAttribute('aria-hidden', 'true');
  el.append(overlay);
  const og = overlay.getContext('2d');
  let drawnSlice = null;  // what the slice canvas shows: [painted seq, width, height]
  const pane = { plane, header: null, image: null, source: null, painted: -1, frames: [], roi: null,
    inFlight: null, wanted: false, cache: createSliceCache(CACHE_RADIUS), prefetching: null, interested: false };
  let towards = 1;  // the last step's direction: its side is fetched first
  let drag = null;
  let rawCanvas = null;
  const encoding = sliceEncoding(location.hostname, location.hash);  // as the page was opened
  pane.encoding = encoding;

  const position = () => slicePosition(app.state, plane);
  const fit = () => fitImage(pane.header, canvas.clientWidth, canvas.clientHeight);

  // The cache's validity: every request field but seq and position, and the scan shown.
  const requestKey = () => JSON.stringify([sliceMessage(app.state, 0, plane, 0, encoding), pane.header && pane.header.scan_id]);

  pane.request = () => {
    if (!app.state.cross) return;
    if (showCached()) return;
    if (pane.inFlight) { pane.wanted = true; return; }
    pane.wanted = false;
    const seq = app.nextSeq();
    pane.inFlight = { seq, at: performance.now(), inputAt: pane.pendingInput ?? performance.now(),
      handledAt: pane.pendingHandled ?? performance.now() };
    pane.pendingInput = pane.pendingHandled = null;
    app.send(sliceRequest(app.state, seq, plane, encoding));
  };

  // The boot script's request for this pane (early_requests.js), adopted as the one in flight.
  pane.adoptEarly = (seq) => {
    pane.inFlight = { seq, at: 0, inputAt: 0, handledAt: 0, early: true };
    pane.wanted = false;
  };
  // Whether a slice is the one the state asks for: the plane's position, encoding, slab and
  // (when the state names one) window.
  const showsState = (h) => {
    const s = app.state;
    return Math.abs(h.position_mm - position()) <= 1e-9 * Math.max(1, Math.abs(position())) && h.format === encoding &&
      h.slab_mm === s.slab && h.slab_mode === s.slabMode && (!s.sw || (h.window === s.sw[0] && h.level === s.sw[1]));
  };

  // Paints the current position's slice from the cache, when it is there (then nothing is asked).
  const showCached = () => {
    if (!pane.header) return false;
    pane.cache.validFor(requestKey());
    const k = planeIndex(pane.header, position());
    const hit = k === null ? null : pane.cache.get(k);
    if (!hit) return false;
    const asked = { inputAt: pane.pendingInput ?? performance.now(), handledAt: pane.pendingHandled ?? performance.now() };
    pane.pendingInput = pane.pendingHandled = null;
    pane.wanted = false;
    // A number of its own, newer than any reply in flight (those are older positions now).
    show(hit.header, hit.bytes, app.nextSeq(), asked, null, true);
    return true;
  };

  // One neighbour at a time, only while nothing of the pane's own is in flight: the server keeps
  // one waiting request per pane (latest wins), and a prefetch must never replace a real one.
  // A real request sent meanwhile may replace the prefetch: its reply ends the prefetch.
  const prefetchSoon = () => setTimeout(prefetch, 0);
  const prefetch = () => {
    if (!pane.interested || !pane.header || pane.inFlight || pane.prefetching || !app.state.cross) return;
    const key = requestKey();
    pane.cache.validFor(key);
    const centre = planeIndex(pane.header, position()) ?? Math.round((position() - pane.header.position_range[0]) / pane.header.step_mm);
    const count = Math.round((pane.header.position_range[1] - pane.header.position_range[0]) / pane.header.step_mm) + 1;
    const k = pane.cache.next(centre, count, towards);
    if (k === null) return;
    const seq = ++prefetchSeq;
    pane.prefetching = { seq, k, key, scan: pane.header.scan_id };
    app.send(sliceMessage(app.state, seq, plane, planePosition(pane.header, k), encoding));
  };
  pane.prefetchSoon = () => { pane.interested = true; prefetchSoon(); };
  // For the tests: whether the slice `steps` planes away is in the cache (for the fields now).
  pane.cachedAt = (steps) => {
    if (!pane.header) return false;
    pane.cache.validFor(requestKey());
    const k = planeIndex(pane.header, steppedPosition(pane.header, position(), steps));
    return k !== null && Boolean(pane.cache.get(k));
  };

  pane.landed = (seq) => {
    if (pane.prefetching && pane.prefetching.seq === seq) pane.prefetching = null;  // an error's answer
    if (!pane.inFlight || pane.inFlight.seq !== seq) return;
    pane.inFlight = null;
    if (pane.wanted) pane.request();
  };

  // bytes: the PNG, or the raw pixels (header.channels per pixel).
  // arrivedAt: when the socket handed the message over (the benchmark splits the time there).
  pane.onSlice = async (header, bytes, arrivedAt = performance.now()) => {
    const p = pane.prefetching;
    if (header.seq >= PREFETCH_SEQ) {
      if (!p || header.seq !== p.seq) return;
      pane.prefetching = null;
      if (header.scan_id === p.scan) pane.cache.put(p.key, p.k, header, bytes);
      prefetchSoon();
      return;
    }
    pane.prefetching = null;  // a real request's reply: sent after the prefetch, it may have replaced it
    const sent = pane.inFlight && pane.inFlight.seq === header.seq ? pane.inFlight : null;
    if (sent && sent.early && !showsState(header)) {  // the boot's request, answered otherwise than asked
      pane.earlyRejected = true;
      pane.inFlight = null;
      pane.request();
      return;
    }
    await show(header, bytes, header.seq, sent, arrivedAt, false);
    pane.landed(header.seq);
    prefetchSoon();
  };

  // Puts a slice on the pane unless a newer one is there: `seq` orders them, `asked` is the
  // request's timing (or null), `cached`: from the cache, in the input's handler.
  const show = async (header, bytes, seq, asked, arrivedAt, cached) => {
    const t0 = performance.now();
    // Raw pixels go straight into a canvas of the slice's size (putImageData, ~1 ms at 512x512);
    // a PNG is decoded by the browser.
    let image, source;
    if (header.format === 'raw') {
      // One canvas (and pixel buffer) per pane, reused while the slice size stays (a new one
      // per step costs more than the copy). Only a newer slice is put in, so the one shown is
      // never overwritten by an older one.
      if (seq <= pane.painted) return;
      image = rawImage(header, bytes, pane.image);
      if (!rawCanvas || rawCanvas.width !== header.width || rawCanvas.height !== header.height)
        rawCanvas = new OffscreenCanvas(header.width, header.height);
      rawCanvas.getContext('2d').putImageData(image, 0, 0);
      source = rawCanvas;
    } else {
      image = new Blob([bytes], { type: 'image/png' });
      source = await createImageBitmap(image);
    }
    if (seq <= pane.painted) {
      if (source.close) source.close();
      return;
    }
    if (pane.source && pane.source.close && pane.source !== source) pane.source.close();
    Object.assign(pane, { header, image, source, painted: seq });
    const t1 = performance.now();
    pane.draw();
    const now = performance.now();
    const frame = { seq, at: now, cached, latency: asked ? now - asked.inputAt : null,
      round_trip: asked && !cached ? now - asked.at : null, handler_delay: asked ? asked.handledAt - asked.inputAt : null,
      arrive_ms: asked && !cached ? arrivedAt - asked.at : null, after_arrive_ms: cached ? null : now - arrivedAt,
      render_ms: cached ? null : header.render_ms, encode_ms: cached ? null : header.encode_ms,
      queue_ms: cached ? null : header.queue_ms, decode_ms: t1 - t0, draw_ms: now - t1, position: header.position_mm,
      index: header.index, next_paint_latency: null };
    if (asked) afterNextPaint((t) => { frame.next_paint_latency = t - asked.inputAt; });
    pane.frames.push(frame);
    if (pane.frames.length > 2000) pane.frames.shift();
    app.sliceShown(pane);
  };

  pane.draw = () => {
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    // Before its first slice the pane's black background shows (style.css): no canvas to
    // allocate and fill while the page's first frame waits.
    if (!w || !h || !pane.header) return;
    const [cw, ch] = [Math.round(w * dpr), Math.round(h * dpr)];
    for (const c of [canvas, overlay])
      if (c.width !== cw || c.height !== ch) [c.width, c.height] = [cw, ch];
    const shows = `${pane.painted} ${cw} ${ch}`;
    if (drawnSlice !== shows) {
      g.setTransform(dpr, 0, 0, dpr, 0, 0);
      drawSliceInto(g, w, h);
      drawnSlice = shows;
    }
    og.setTransform(1, 0, 0, 1, 0, 0);
    og.clearRect(0, 0, cw, ch);
    og.setTransform(dpr, 0, 0, dpr, 0, 0);
    drawOverlaysInto(og, w, h);
  };

  // The slice fitted into w x h CSS pixels of `g` (its context already scaled).
  const drawSliceInto = (g, w, h) => {
    g.fillStyle = '#000';
    g.fillRect(0, 0, w, h);
    if (!pane.header) return;
    const f = fitImage(pane.header, w, h);
    g.imageSmoothingEnabled = true;
    g.imageSmoothingQuality = 'high';
    g.drawImage(pane.source, f.x, f.y, pane.header.width * f.k, pane.header.height * f.k);
  };

  // The letters, text, scale bar, crosshair and measurements over it.
  const drawOverlaysInto = (g, w, h) => {
    if (!pane.header) return;
    const f = fitImage(pane.header, w, h), s = app.state;
    if (s.cross) drawCrosshair(g, f, pane.header, plane, s.cross, w, h);
    if (s.meas && s.meas.plane === plane) drawMeasurement(g, f, pane.header, s.meas);
    if (s.roi && s.roi.plane === plane) drawRoi(g, f, pane.header, s.roi, pane.roi);
    drawLetters(g, pane.header, w, h);
    drawInfo(g, plane, pane.header, w, h);
    drawScaleBar(g, f, pane.header, w, h);
  };

  // The pane into `g` (w x h CSS pixels, the context already scaled), with `overlays` or not:
  // "save layout" at 1x or 2x.
  pane.drawInto = (g, w, h, overlays) => {
    drawSliceInto(g, w, h);
    if (overlays) drawOverlaysInto(g, w, h);
  };

  // The world point under a pointer event, on this pane's plane; `snap`: at a pixel centre.
  const worldAt = (e, snap) => {
    const r = canvas.getBoundingClientRect();
    let [c, row] = imagePixelAt(fit(), e.clientX - r.left, e.clientY - r.top);
    if (snap) [c, row] = [Math.round(c), Math.round(row)];
    return worldOf(pane.header, c, row);
  };
  // For the tests: the page coordinates of a world point in this pane.
  pane.pageOf = (p) => {
    const r = canvas.getBoundingClientRect(), [x, y] = screenOf(fit(), pixelOf(pane.header, p));
    return { x: r.left + x, y: r.top + y };
  };

  pane.letters = () => edgeLetters(pane.header);
  // For the tests: the slice's pixels as the server sent them (RGBA ImageData).
  pane.pixels = async () => {
    if (pane.image instanceof ImageData) return pane.image;
    const bmp = await createImageBitmap(pane.image, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    const c = new OffscreenCanvas(bmp.width, bmp.height), g = c.getContext('2d');
    g.drawImage(bmp, 0, 0);
    return g.getImageData(0, 0, bmp.width, bmp.height);
  };

  // `pendingInput`: when the oldest input not yet asked for happened (input-to-paint latency).
  pane.step = (steps, inputAt = performance.now()) => {
    if (!pane.header || !app.state.cross) return;
    pane.pendingInput ??= inputAt;
    pane.pendingHandled ??= performance.now();
    // The crosshair's own coordinate set to the plane's position (not moved by the difference:
    // the position is then exactly the plane's, as the cache's neighbours were asked at).
    const cross = [...app.state.cross];
    cross[PLANES[plane].index] = steppedPosition(pane.header, position(), steps);
    app.state.cross = cross;
    towards = Math.sign(steps) || towards;
    pane.interested = true;
    app.changed('step', true, plane);
  };

  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    if (!pane.header) return;
    e.preventDefault();
    canvas.focus();
    canvas.setPointerCapture(e.pointerId);
    const s = app.state;
    if (e.button === 2 || (e.button === 0 && e.altKey)) {
      drag = { kind: 'wl', x: e.clientX, y: e.clientY, wl: [pane.header.window, pane.header.level] };
    } else if (e.button === 0 && (e.shiftKey || s.tool === 'cross')) {
      drag = { kind: 'cross' };
      s.cross = worldAt(e, true);
      app.changed('cross', true, plane);
    } else if (e.button === 0 && s.tool === 'distance') {
      const p = worldAt(e, false);
      s.meas = s.meas && s.meas.plane === plane && !s.meas.b ? { ...s.meas, b: p } : { plane, a: p, b: null };
      app.changed('meas', false);
    } else if (e.button === 0 && s.tool === 'roi') {
      drag = { kind: 'roi' };
      s.roi = { plane, c: worldAt(e, false), r: 0 };
      pane.roi = null;
      pane.draw();
    }
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const s = app.state;
    if (drag.kind === 'wl') {
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y, k = drag.wl[0] / Math.max(1, canvas.clientWidth);
      Object.assign(drag, { x: e.clientX, y: e.clientY });
      drag.wl = [Math.max(1, drag.wl[0] + dx * k * 2), drag.wl[1] - dy * k * 2];
      s.sw = [...drag.wl];
      app.changed('sw', true);
    } else if (drag.kind === 'cross') {
      s.cross = worldAt(e, true);
      app.changed('cross', true, plane);
    } else if (drag.kind === 'roi') {
      const p = worldAt(e, false);
      s.roi.r = Math.hypot(...p.map((x, i) => x - s.roi.c[i]));
      pane.draw();
    }
  });
  const endDrag = () => {
    if (!drag) return;
    const kind = drag.kind;
    drag = null;
    if (kind === 'roi') app.changed('roi', false);
    else app.changed(kind, false, plane);
  };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    pane.step(e.deltaY < 0 ? 1 : -1, e.timeStamp || performance.now());
  }, { passive: false });
  canvas.addEventListener('keydown', (e) => {
    const steps = { ArrowUp: 1, ArrowDown: -1, PageUp: 10, PageDown: -10 }[e.key];
    if (!steps) return;
    e.preventDefault();
    pane.step(steps, e.timeStamp || performance.now());
  });
  // The pane the pointer is over (or that has the keys) gets its neighbours fetched.
  canvas.addEventListener('pointerenter', pane.prefetchSoon);
  canvas.addEventListener('focus', pane.prefetchSoon);
  new ResizeObserver(() => pane.draw()).observe(canvas);
  return pane;
}
