// The transfer-function editor: the volume's histogram (log counts, grey) under the
// piecewise-linear opacity curve, its points filled with their colour. Drag a point to move it
// (value and opacity), click empty space to add one (colour interpolated from its neighbours),
// right- or double-click a point to delete it (two always stay), shift-drag anywhere to slide the
// whole curve along the value axis (3D Slicer's "shift"), alt-click a point to pick its colour
// (`colorInput`, an <input type=color>). The opacity axis zooms
// (full height = 1/zoom) because per-voxel opacities are small and the detail is near 0.
// Points are [value, r, g, b, opacity] as in the view request's "tf" (data units, [0, 1]).

export const ZOOMS = [1, 4, 16, 64];
const RADIUS = 5;       // px, a point's disc
const HIT = 8;          // px, how near a click must be to grab a point
// How many points the server accepts (/api/info limits.max_tf_points; setTfPointLimit).
let maxPoints = Infinity;
export function setTfPointLimit(n) { maxPoints = n; }

// A preset's points moved to a window/level, as the server does (protocol.cpp remap_to_window).
export function remapPoints(points, fromLo, fromHi, toLo, toHi) {
  const scale = fromHi > fromLo ? (toHi - toLo) / (fromHi - fromLo) : 1;
  return points.map(([v, ...rest]) => [toLo + (v - fromLo) * scale, ...rest]);
}

// Colour and opacity at `value`: linear between points, constant beyond the ends.
export function evaluate(points, value) {
  if (value <= points[0][0]) return points[0].slice(1);
  for (let i = 1; i < points.length; ++i) {
    const [v1] = points[i], [v0] = points[i - 1];
    if (value <= v1) {
      const t = v1 > v0 ? (value - v0) / (v1 - v0) : 1;
      return points[i].slice(1).map((c, k) => points[i - 1][k + 1] + t * (c - points[i - 1][k + 1]));
    }
  }
  return points.at(-1).slice(1);
}

const clamp = (x, lo, hi) => Math.max(lo, Math.min(hi, x));
const css = ([r, g, b], a = 1) => `rgba(${Math.round(r * 255)},${Math.round(g * 255)},${Math.round(b * 255)},${a})`;

// onChange(points, moving): called on every edit; moving is true while a point is dragged,
// and a final onChange(points, false) follows on release.
export function createTfEditor(canvas, zoomSelect, onChange, colorInput = null) {
  const g = canvas.getContext('2d');
  let points = [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]];
  let histogram = null;   // {lo, hi, counts}
  let domain = [0, 1];    // the value range the x axis shows
  let zoom = 1;
  let dragging = -1;      // index of the point being dragged
  let moved = false;
  let shifting = null;    // {x, values}: a shift-drag's start and the points' values then
  let picking = -1;       // the point whose colour the colour input edits

  const top = () => 1 / zoom;
  const xOf = (v) => ((v - domain[0]) / (domain[1] - domain[0])) * canvas.width;
  const yOf = (a) => canvas.height - (Math.min(a, top()) / top()) * canvas.height;
  const valueAt = (x) => domain[0] + (x / canvas.width) * (domain[1] - domain[0]);
  const opacityAt = (y) => clamp(((canvas.height - y) / canvas.height) * top(), 0, 1);

  function fitDomain() {
    const vs = points.map((p) => p[0]);
    let lo = Math.min(...vs), hi = Math.max(...vs);
    if (histogram) { lo = Math.min(lo, histogram.lo); hi = Math.max(hi, histogram.hi); }
    if (!(hi > lo)) hi = lo + 1;
    domain = [lo, hi];
  }

  function setZoom(z) {
    zoom = z;
    zoomSelect.value = String(z);
    draw();
  }

  // The smallest zoom that still shows the highest point, so a preset's small opacities fill the panel.
  function fitZoom() {
    const most = Math.max(...points.map((p) => p[4]));
    setZoom(ZOOMS.filter((z) => 1 / z >= most).at(-1) ?? 1);
  }

  function draw() {
    const w = canvas.width, h = canvas.height;
    g.clearRect(0, 0, w, h);
    g.fillStyle = 'rgba(0,0,0,0.5)';
    g.fillRect(0, 0, w, h);
    if (histogram) {
      const n = histogram.counts.length, most = Math.log1p(Math.max(1, ...histogram.counts));
      const x0 = xOf(histogram.lo), bin = (xOf(histogram.hi) - x0) / n;
      g.fillStyle = '#666';
      histogram.counts.forEach((c, i) => {
        const bh = (Math.log1p(c) / most) * h;
        g.fillRect(x0 + i * bin, h - bh, Math.max(1, bin), bh);
      });
    }
    // Area under the curve in the points' colours, then the curve and the points.
    const xs = points.map((p) => xOf(p[0]));
    const gradient = g.createLinearGradient(0, 0, w, 0);
    points.forEach((p, i) => gradient.addColorStop(clamp(xs[i] / w, 0, 1), css(p.slice(1, 4), 0.45)));
    g.beginPath();
    g.moveTo(0, h);
    g.lineTo(0, yOf(points[0][4]));
    points.forEach((p, i) => g.lineTo(xs[i], yOf(p[4])));
    g.lineTo(w, yOf(points.at(-1)[4]));
    g.lineTo(w, h);
    g.closePath();
    g.fillStyle = gradient;
    g.fill();
    g.beginPath();
    points.forEach((p, i) => (i ? g.lineTo(xs[i], yOf(p[4])) : g.moveTo(xs[i], yOf(p[4]))));
    g.strokeStyle = '#eee';
    g.lineWidth = 1.5;
    g.stroke();
    points.forEach((p, i) => {
      g.beginPath();
      g.arc(xs[i], yOf(p[4]), RADIUS, 0, 2 * Math.PI);
      g.fillStyle = css(p.slice(1, 4));
      g.fill();
      g.strokeStyle = i === dragging ? '#fc3' : p[4] > top() ? '#f66' : '#000';  // red: above the zoomed axis
      g.lineWidth = i === dragging ? 2 : 1;
      g.stroke();
    });
    g.fillStyle = '#ccc';
    g.font = '10px system-ui, sans-serif';
    g.textBaseline = 'top';
    g.fillText(`opacity ${Number(top().toPrecision(3))}`, 3, 2);
    g.textBaseline = 'bottom';
    g.fillText(Number(domain[0].toPrecision(4)), 3, h - 1);
    g.textAlign = 'right';
    g.fillText(Number(domain[1].toPrecision(4)), w - 3, h - 1);
    g.textAlign = 'left';
  }

  function pointAt(x, y) {
    let best = -1, bestD = HIT;
    points.forEach((p, i) => {
      const d = Math.hypot(xOf(p[0]) - x, yOf(p[4]) - y);
      if (d <= bestD) { best = i; bestD = d; }
    });
    return best;
  }

  const local = (e) => {
    const r = canvas.getBoundingClientRect();
    return [(e.clientX - r.left) * (canvas.width / r.width), (e.clientY - r.top) * (canvas.height / r.height)];
  };

  function remove(i) {
    if (i < 0 || points.length <= 2) return;
    points.splice(i, 1);
    draw();
    onChange(points, false);
  }

  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    const [x, y] = local(e);
    let i = pointAt(x, y);
    if (e.button === 2) return remove(i);
    if (e.button !== 0) return;
    if (e.shiftKey) {
      shifting = { x, values: points.map((p) => p[0]) };
      canvas.setPointerCapture(e.pointerId);
      return;
    }
    if (e.altKey && i >= 0 && colorInput) {
      picking = i;
      colorInput.value = '#' + points[i].slice(1, 4).map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('');
      colorInput.click();
      return;
    }
    if (i < 0) {
      if (points.length >= maxPoints) return;
      const value = valueAt(x);
      const [r, gr, b] = evaluate(points, value);
      i = points.findIndex((p) => p[0] > value);
      if (i < 0) i = points.length;
      points.splice(i, 0, [value, r, gr, b, opacityAt(y)]);
      moved = true;  // adding is an edit even without a drag
    } else {
      moved = false;
    }
    dragging = i;
    canvas.setPointerCapture(e.pointerId);
    draw();
    if (moved) onChange(points, true);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (shifting) {
      const dv = valueAt(local(e)[0]) - valueAt(shifting.x);
      points.forEach((p, k) => { p[0] = shifting.values[k] + dv; });
      draw();
      onChange(points, true);
      return;
    }
    if (dragging < 0) return;
    const [x, y] = local(e);
    // A point stays between its neighbours, so the curve remains a function of the value.
    const lo = dragging > 0 ? points[dragging - 1][0] : domain[0];
    const hi = dragging < points.length - 1 ? points[dragging + 1][0] : domain[1];
    const p = points[dragging];
    p[0] = clamp(valueAt(x), lo, hi);
    p[4] = opacityAt(y);
    moved = true;
    draw();
    onChange(points, true);
  });
  const release = () => {
    if (shifting) {
      shifting = null;
      onChange(points, false);
      return;
    }
    if (dragging < 0) return;
    dragging = -1;
    draw();
    if (moved) onChange(points, false);
  };
  canvas.addEventListener('pointerup', release);
  canvas.addEventListener('pointercancel', release);
  canvas.addEventListener('dblclick', (e) => { const [x, y] = local(e); remove(pointAt(x, y)); });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const k = clamp(ZOOMS.indexOf(zoom) + (e.deltaY < 0 ? 1 : -1), 0, ZOOMS.length - 1);
    setZoom(ZOOMS[k]);
  }, { passive: false });
  if (colorInput) {
    colorInput.addEventListener('input', () => {
      if (picking < 0 || picking >= points.length) return;
      const h = colorInput.value;
      points[picking].splice(1, 3, ...[1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16) / 255));
      draw();
      onChange(points, false);
    });
  }
  zoomSelect.replaceChildren(...ZOOMS.map((z) => new Option(`${z}×`, String(z))));
  zoomSelect.addEventListener('change', () => setZoom(Number(zoomSelect.value)));

  return {
    // New points (copied) and, when given, the histogram; refits the axes unless `keepZoom`.
    set(newPoints, hist = histogram, { keepZoom = false } = {}) {
      if (dragging >= 0) return;  // never yank a point from under the pointer
      points = newPoints.map((p) => [...p]).sort((a, b) => a[0] - b[0]);
      histogram = hist;
      fitDomain();
      if (keepZoom) draw(); else fitZoom();
    },
    get points() { return points; },
    // For the browser tests: what alt-clicking point i and choosing colour `hex` does.
    pickColor(i, hex) {
      picking = i;
      colorInput.value = hex;
      colorInput.dispatchEvent(new Event('input'));
    },
    get zoom() { return zoom; },
    // Page coordinates of point i, for the browser tests.
    pointPosition(i) {
      const r = canvas.getBoundingClientRect();
      return { x: r.left + (xOf(points[i][0]) * r.width) / canvas.width,
        y: r.top + (yOf(points[i][4]) * r.height) / canvas.height };
    },
  };
}
