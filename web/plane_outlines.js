// The three slice planes' outlines over the 3D view (the panel's "planes in 3D" toggle): each
// slice's image rectangle (world corners from its header) projected with the camera the server
// rendered the frame with (the frame header's "projection", apps/serve/frame_renderer.cpp).
import { PLANES, dot, sub, worldOf } from './slice_geometry.js';

// World point -> canvas pixel of the frame, or null behind the eye.
export function project(pr, p) {
  const v = sub(p, pr.eye);
  let a = dot(v, pr.right), b = dot(v, pr.up);
  if (!pr.ortho) {
    const z = dot(v, pr.forward);
    if (!(z > 1e-6)) return null;
    a /= z;
    b /= z;
  }
  return [(a - pr.a0) / pr.da + 0.5, (b - pr.b0) / pr.db + 0.5];
}

export function drawPlaneOutlines(overlay, frameHeader, panes) {
  const dpr = window.devicePixelRatio || 1, w = overlay.clientWidth, h = overlay.clientHeight;
  if (overlay.width !== Math.round(w * dpr) || overlay.height !== Math.round(h * dpr)) {
    overlay.width = Math.round(w * dpr);
    overlay.height = Math.round(h * dpr);
  }
  const g = overlay.getContext('2d');
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.clearRect(0, 0, overlay.width, overlay.height);
  if (!frameHeader || !frameHeader.projection) return;
  const sx = overlay.width / frameHeader.canvas_width, sy = overlay.height / frameHeader.canvas_height;
  for (const pane of panes) {
    const s = pane.header;
    if (!s) continue;
    const corners = [[-0.5, -0.5], [s.width - 0.5, -0.5], [s.width - 0.5, s.height - 0.5], [-0.5, s.height - 0.5]]
      .map(([c, r]) => project(frameHeader.projection, worldOf(s, c, r)));
    if (corners.some((c) => !c)) continue;
    g.strokeStyle = PLANES[pane.plane].color;
    g.lineWidth = 2 * dpr;
    g.beginPath();
    corners.forEach(([x, y], i) => (i ? g.lineTo(x * sx, y * sy) : g.moveTo(x * sx, y * sy)));
    g.closePath();
    g.stroke();
  }
}
