// The gradient-opacity curve under the TF editor (Slicer's "Gradient opacity"): a sample's
// opacity is multiplied by this piecewise-linear function of its gradient magnitude (data
// units per mm; constant beyond the end points), so uniform regions (low gradient) can be made
// transparent and only boundaries drawn. Drag a point, click empty space to add one, right- or
// double-click to delete one. Points are [magnitude, opacity] as the view request's
// "gradient_opacity" (apps/serve/protocol.h).

const RADIUS = 4, HIT = 8;
const clamp = (x, lo, hi) => Math.max(lo, Math.min(hi, x));

// Opacity factor at `m`: linear between points, constant beyond the ends, 1 with no points.
export function gradientFactor(points, m) {
  if (!points.length) return 1;
  if (m <= points[0][0]) return points[0][1];
  for (let i = 1; i < points.length; ++i)
    if (m <= points[i][0]) {
      const [m0, o0] = points[i - 1], [m1, o1] = points[i];
      return m1 > m0 ? o0 + ((m - m0) / (m1 - m0)) * (o1 - o0) : o1;
    }
  return points.at(-1)[1];
}

// onChange(points, moving) on each edit; moving while a point is dragged.
export function createGradientEditor(canvas, onChange) {
  const g = canvas.getContext('2d');
  let points = [], maxMagnitude = 1000, drag = null;

  const sizeCanvas = () => {
    const dpr = window.devicePixelRatio || 1, w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    return dpr;
  };
  const toX = (m) => (m / maxMagnitude) * canvas.clientWidth;
  const toY = (o) => (1 - o) * (canvas.clientHeight - 2 * RADIUS) + RADIUS;
  const fromX = (x) => clamp((x / canvas.clientWidth) * maxMagnitude, 0, maxMagnitude);
  const fromY = (y) => clamp(1 - (y - RADIUS) / (canvas.clientHeight - 2 * RADIUS), 0, 1);
  const hit = (x, y) => points.findIndex(([m, o]) => Math.hypot(toX(m) - x, toY(o) - y) <= HIT);

  function draw() {
    if (!canvas.clientWidth) return;
    const dpr = sizeCanvas();
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const w = canvas.clientWidth, h = canvas.clientHeight;
    g.fillStyle = '#111';
    g.fillRect(0, 0, w, h);
    g.strokeStyle = '#fc6';
    g.lineWidth = 1.5;
    g.beginPath();
    for (let x = 0; x <= w; x += 2) {
      const y = toY(gradientFactor(points, fromX(x)));
      x ? g.lineTo(x, y) : g.moveTo(x, y);
    }
    g.stroke();
    g.fillStyle = '#fc6';
    for (const [m, o] of points) {
      g.beginPath();
      g.arc(toX(m), toY(o), RADIUS, 0, 2 * Math.PI);
      g.fill();
    }
    g.fillStyle = '#999';
    g.font = '10px system-ui, sans-serif';
    g.fillText(`|∇| 0 … ${Math.round(maxMagnitude)} per mm${points.length ? '' : ' (off: factor 1)'}`, 4, h - 3);
  }

  const emit = (moving) => { draw(); onChange(points.map((p) => [...p]), moving); };
  const local = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };

  // Drawn again when it gets a size (the TF panel opens hidden).
  new ResizeObserver(() => draw()).observe(canvas);
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    const [x, y] = local(e), i = hit(x, y);
    if (e.button === 2) {
      if (i >= 0) { points.splice(i, 1); emit(false); }
      return;
    }
    if (i >= 0) drag = { i };
    else {
      points.push([fromX(x), fromY(y)]);
      points.sort((a, b) => a[0] - b[0]);
      drag = { i: points.findIndex(([m, o]) => m === fromX(x) && o === fromY(y)) };
      emit(true);
    }
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const [x, y] = local(e);
    const lo = drag.i > 0 ? points[drag.i - 1][0] : 0, hi = drag.i < points.length - 1 ? points[drag.i + 1][0] : maxMagnitude;
    points[drag.i] = [clamp(fromX(x), lo, hi), fromY(y)];
    emit(true);
  });
  const end = () => { if (drag) { drag = null; emit(false); } };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('dblclick', (e) => {
    const [x, y] = local(e), i = hit(x, y);
    if (i >= 0) { points.splice(i, 1); emit(false); }
  });

  return {
    // Shows `pts` on a magnitude axis of [0, max] (at least as long as the last point).
    set(pts, max) {
      points = (pts || []).map((p) => [...p]);
      maxMagnitude = Math.max(max || 1, ...points.map((p) => p[0] * 1.05), 1);
      draw();
    },
    get points() { return points.map((p) => [...p]); },
    get maxMagnitude() { return maxMagnitude; },
    // Canvas CSS position of a point (tests press it).
    at: (m, o) => [toX(m), toY(o)],
    draw,
  };
}
