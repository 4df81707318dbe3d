// What a slice pane draws over the slice image (CSS pixels; the caller scales the context for
// devicePixelRatio): the orientation letters on the four edges, the slice's position, index,
// slab and window, a scale bar in mm, the crosshair lines of the other two planes, the distance
// measurement and the circle ROI with its statistics.
import { PLANES, dot, edgeLetters, distance, niceLength, pixelOf, screenOf } from './slice_geometry.js';

const FONT = '13px system-ui, sans-serif';

function label(g, text, x, y, align = 'left', baseline = 'top', color = '#ddd') {
  g.font = FONT;
  g.textAlign = align;
  g.textBaseline = baseline;
  g.lineWidth = 3;
  g.strokeStyle = 'rgba(0,0,0,0.8)';
  g.strokeText(text, x, y);
  g.fillStyle = color;
  g.fillText(text, x, y);
}

export function drawLetters(g, header, w, h) {
  const l = edgeLetters(header);
  g.font = 'bold 15px system-ui, sans-serif';
  label(g, l.left, 6, h / 2, 'left', 'middle', '#fc6');
  label(g, l.right, w - 6, h / 2, 'right', 'middle', '#fc6');
  label(g, l.top, w / 2, 6, 'center', 'top', '#fc6');
  label(g, l.bottom, w / 2, h - 6, 'center', 'bottom', '#fc6');
}

export function drawInfo(g, plane, header, w, h) {
  const axisLetter = { axial: 'S', coronal: 'P', sagittal: 'L' }[plane];
  label(g, `${plane}  ${axisLetter} ${header.position_mm.toFixed(1)} mm  index ${header.index}/${header.index_count - 1}`,
    8, 8, 'left', 'top', PLANES[plane].color);
  if (header.slab_mm > 0)
    label(g, `${header.slab_mode.toUpperCase()} slab ${header.slab_mm} mm (${header.slab_planes} planes)`, 8, 26, 'left', 'top',
      PLANES[plane].color);
  label(g, `W ${Math.round(header.window)}  L ${Math.round(header.level)}`, 8, h - 8, 'left', 'bottom');
}

// A bar of a round length (mm) at most a quarter of the pane wide, bottom right.
export function drawScaleBar(g, fit, header, w, h) {
  const mmPerCss = header.pixel_mm / fit.k;
  const mm = niceLength((w / 4) * mmPerCss);
  if (!mm) return;
  const len = mm / mmPerCss, x1 = w - 14, x0 = x1 - len, y = h - 26;
  g.strokeStyle = 'rgba(0,0,0,0.8)';
  g.lineWidth = 4;
  g.beginPath(); g.moveTo(x0, y); g.lineTo(x1, y); g.stroke();
  g.strokeStyle = '#fff';
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(x0, y - 4); g.lineTo(x0, y); g.lineTo(x1, y); g.lineTo(x1, y - 4); g.stroke();
  label(g, `${mm} mm`, (x0 + x1) / 2, y + 3, 'center', 'top');
}

// The other planes through the crosshair: a line along the image axis each one contains.
export function drawCrosshair(g, fit, header, plane, cross, w, h) {
  const [sx, sy] = screenOf(fit, pixelOf(header, cross));
  for (const [name, p] of Object.entries(PLANES)) {
    if (name === plane) continue;
    const vertical = Math.abs(dot(p.axis, header.right)) > Math.abs(dot(p.axis, header.down));
    g.strokeStyle = p.color;
    g.lineWidth = 1;
    g.setLineDash([6, 4]);
    g.beginPath();
    if (vertical) { g.moveTo(sx, 0); g.lineTo(sx, sy - 10); g.moveTo(sx, sy + 10); g.lineTo(sx, h); }
    else { g.moveTo(0, sy); g.lineTo(sx - 10, sy); g.moveTo(sx + 10, sy); g.lineTo(w, sy); }
    g.stroke();
  }
  g.setLineDash([]);
}

export function drawMeasurement(g, fit, header, meas) {
  const a = screenOf(fit, pixelOf(header, meas.a));
  const b = meas.b ? screenOf(fit, pixelOf(header, meas.b)) : a;
  g.strokeStyle = '#5ef';
  g.fillStyle = '#5ef';
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(...a); g.lineTo(...b); g.stroke();
  for (const p of [a, b]) { g.beginPath(); g.arc(p[0], p[1], 3, 0, 2 * Math.PI); g.fill(); }
  if (meas.b) label(g, `${distance(meas.a, meas.b).toFixed(1)} mm`, b[0] + 8, b[1] + 4, 'left', 'top', '#5ef');
}

export function drawRoi(g, fit, header, roi, stats) {
  const c = screenOf(fit, pixelOf(header, roi.c));
  const r = (roi.r / header.pixel_mm) * fit.k;
  g.strokeStyle = '#f7f';
  g.lineWidth = 2;
  g.beginPath(); g.arc(c[0], c[1], Math.max(1, r), 0, 2 * Math.PI); g.stroke();
  if (!stats) return;
  const u = stats.units ? ` ${stats.units}` : '';
  const f = (x) => (Math.abs(x) >= 100 ? x.toFixed(0) : x.toFixed(2));
  const lines = [`mean ${f(stats.mean)}${u}  SD ${f(stats.sd)}`, `min ${f(stats.min)}  max ${f(stats.max)}`,
    `${stats.count} px, ${stats.area_mm2.toFixed(0)} mm²`];
  lines.forEach((t, i) => label(g, t, c[0] + r + 6, c[1] - r + i * 16, 'left', 'top', '#f7f'));
}
