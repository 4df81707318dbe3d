// Crop and clip edited in the 3D pane: the crop box drawn as a wireframe with a handle on each
// face (drag one to move that face), and the clip plane drawn where it cuts the volume with a
// handle at its centre (drag it to move the plane along its normal, shift-drag it to turn the
// plane about the view's axes through that point). Geometry only: the page
// (app.js) hit-tests, drags and sends the view message's "crop" ([x0,x1,y0,y1,z0,z1], voxel
// indices inclusive, render.h CropBox) and "clip" ([nx,ny,nz,d]: the renderer keeps n . p <= d).
import { project } from './plane_outlines.js';
import { add, dot, scale, sub } from './slice_geometry.js';

export const HANDLE_PX = 7;  // CSS px, a handle's radius (and how near a press must be)

// Index (continuous, voxel centres at integers) -> world (LPS mm), from the scan info.
export function worldOfIndex(scan, ijk) {
  let p = [...scan.origin];
  for (let a = 0; a < 3; ++a) p = add(p, scale(scan.direction[a], ijk[a] * scan.spacing[a]));
  return p;
}

export const fullCrop = (scan) => [0, scan.dims[0] - 1, 0, scan.dims[1] - 1, 0, scan.dims[2] - 1];

// The crop box's index-space extent: each voxel's half-width included, as the renderer cuts.
const extent = (crop) => [0, 1, 2].map((a) => [crop[2 * a] - 0.5, crop[2 * a + 1] + 0.5]);

// The six face handles: {key: index into crop (2a = the low face, 2a+1 the high one), axis, world}.
export function faceHandles(scan, crop) {
  const e = extent(crop), mid = e.map(([lo, hi]) => (lo + hi) / 2);
  const out = [];
  for (let a = 0; a < 3; ++a)
    for (let side = 0; side < 2; ++side) {
      const ijk = [...mid];
      ijk[a] = e[a][side];
      out.push({ key: 2 * a + side, axis: a, world: worldOfIndex(scan, ijk) });
    }
  return out;
}

// The box's 12 edges as world point pairs.
export function boxEdges(scan, crop) {
  const e = extent(crop), corner = (i) => worldOfIndex(scan, [e[0][i & 1], e[1][(i >> 1) & 1], e[2][(i >> 2) & 1]]);
  const edges = [];
  for (let i = 0; i < 8; ++i)
    for (const bit of [1, 2, 4]) if (!(i & bit)) edges.push([corner(i), corner(i | bit)]);
  return edges;
}

// Moves crop face `key` by a pointer move of (dx, dy) canvas pixels: the face follows the
// pointer's motion along the screen image of its axis (one voxel per that many pixels), kept
// inside the volume and on its own side of the opposite face. Returns the new crop.
export function dragFace(scan, crop, key, pr, dx, dy) {
  const a = key >> 1, h = faceHandles(scan, crop).find((f) => f.key === key);
  const p0 = project(pr, h.world), p1 = project(pr, add(h.world, scale(scan.direction[a], scan.spacing[a])));
  if (!p0 || !p1) return crop;
  const v = sub(p1, p0), len2 = v[0] * v[0] + v[1] * v[1];
  if (len2 < 0.04) return crop;  // the axis points at the eye: dragging cannot say which way
  const steps = (dx * v[0] + dy * v[1]) / len2;
  const out = [...crop];
  const n = scan.dims[a] - 1, value = crop[key] + steps;
  out[key] = key & 1 ? Math.min(n, Math.max(crop[key - 1], value)) : Math.max(0, Math.min(crop[key + 1], value));
  return out;
}

// The crop sent to the server: whole voxels (the box keeps voxel centres x0..x1).
export const roundedCrop = (crop) => crop.map(Math.round);

// The clip plane through world point `p` facing the eye (normal towards the camera: the near
// side is cut away and the inside shows), from the frame's projection.
export function clipFacingCamera(pr, p) {
  const n = scale(pr.forward, -1);
  return [...n, dot(n, p)];
}

// The polygon where the plane cuts the volume's box (world points, in order around it), or [].
export function clipPolygon(scan, clip) {
  const n = clip.slice(0, 3), d = clip[3], pts = [];
  for (const [p, q] of boxEdges(scan, fullCrop(scan))) {
    const fp = dot(n, p) - d, fq = dot(n, q) - d;
    if ((fp < 0) !== (fq < 0)) pts.push(add(p, scale(sub(q, p), fp / (fp - fq))));
  }
  if (pts.length < 3) return [];
  const c = scale(pts.reduce(add), 1 / pts.length);
  // Order by angle in the plane: two axes perpendicular to n.
  const u0 = Math.abs(n[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const u = cross(n, u0), w = cross(n, u);
  return pts.map((p) => ({ p, t: Math.atan2(dot(sub(p, c), w), dot(sub(p, c), u)) }))
    .sort((x, y) => x.t - y.t).map((x) => x.p);
}

export const clipCentre = (poly) => (poly.length ? scale(poly.reduce(add), 1 / poly.length) : null);

// Moves the plane along its normal by a pointer move of (dx, dy) canvas pixels: along the
// normal's screen image when it has one, else (the plane faces the eye) 1 mm per `mmPerPx`
// pixels of vertical motion, up = away from the eye.
export function dragClip(clip, centre, pr, dx, dy, mmPerPx) {
  const n = clip.slice(0, 3), len = Math.hypot(...n), unit = scale(n, 1 / len);
  const p0 = project(pr, centre), p1 = project(pr, add(centre, unit));
  let mm;
  const v = p0 && p1 ? sub(p1, p0) : [0, 0], len2 = v[0] * v[0] + v[1] * v[1];
  if (len2 * mmPerPx * mmPerPx > 0.04) mm = (dx * v[0] + dy * v[1]) / len2;
  else mm = (dot(unit, pr.forward) < 0 ? dy : -dy) * mmPerPx;
  return [...clip.slice(0, 3), clip[3] + mm * len];
}

// Turns the plane about the view's axes through `pivot` (the handle's point, which stays on
// the plane) by a pointer move of (dx, dy) CSS pixels, `degPerPx` degrees a pixel: a move to
// the right turns the side facing the eye towards the image right (about the view's up axis),
// a move down turns it down (about the view's right axis), as a trackball turns what it holds.
// The normal keeps its length; returns the new plane.
export function rotateClip(clip, pivot, pr, dx, dy, degPerPx) {
  const n = clip.slice(0, 3), back = scale(pr.forward, -1);
  let r = dot(n, pr.right), u = dot(n, pr.up), b = dot(n, back);
  const rest = sub(n, add(add(scale(pr.right, r), scale(pr.up, u)), scale(back, b)));
  const th = (dx * degPerPx * Math.PI) / 180, ph = (dy * degPerPx * Math.PI) / 180;
  [r, b] = [r * Math.cos(th) + b * Math.sin(th), b * Math.cos(th) - r * Math.sin(th)];
  [u, b] = [u * Math.cos(ph) - b * Math.sin(ph), b * Math.cos(ph) + u * Math.sin(ph)];
  const m = add(add(add(scale(pr.right, r), scale(pr.up, u)), scale(back, b)), rest);
  return [...m, dot(m, pivot)];
}

// Draws the crop box and its handles (editing crop) and the clip plane (editing clip) on the
// overlay's context `g`, whose pixels are `sx`, `sy` times the frame's.
export function drawHandles(g, pr, scan, state, sx, sy, dpr) {
  const at = (p) => { const q = project(pr, p); return q ? [q[0] * sx, q[1] * sy] : null; };
  if (state.editCrop) {
    const crop = state.crop || fullCrop(scan);
    g.strokeStyle = 'rgba(120, 200, 255, 0.9)';
    g.lineWidth = 1.5 * dpr;
    g.beginPath();
    for (const [p, q] of boxEdges(scan, crop)) {
      const a = at(p), b = at(q);
      if (a && b) { g.moveTo(...a); g.lineTo(...b); }
    }
    g.stroke();
    for (const f of faceHandles(scan, crop)) {
      const c = at(f.world);
      if (!c) continue;
      g.fillStyle = ['#e66', '#6c6', '#69f'][f.axis];
      g.beginPath();
      g.arc(c[0], c[1], HANDLE_PX * dpr, 0, 2 * Math.PI);
      g.fill();
      g.strokeStyle = '#fff';
      g.stroke();
    }
  }
  if (state.editClip && state.clip) {
    const poly = clipPolygon(scan, state.clip).map(at);
    if (poly.length && poly.every(Boolean)) {
      g.fillStyle = 'rgba(255, 200, 60, 0.15)';
      g.strokeStyle = 'rgba(255, 200, 60, 0.9)';
      g.lineWidth = 1.5 * dpr;
      g.beginPath();
      poly.forEach((p, i) => (i ? g.lineTo(...p) : g.moveTo(...p)));
      g.closePath();
      g.fill();
      g.stroke();
      const c = at(clipCentre(clipPolygon(scan, state.clip)));
      g.fillStyle = '#fc3';
      g.beginPath();
      g.arc(c[0], c[1], HANDLE_PX * dpr, 0, 2 * Math.PI);
      g.fill();
    }
  }
}

// Which handle a press at canvas pixel (x, y) (the frame's pixels) grabs: {kind: 'crop', key} or
// {kind: 'clip'}, or null.
export function handleAt(pr, scan, state, x, y, radiusPx) {
  const near = (p) => { const q = p && project(pr, p); return q && Math.hypot(q[0] - x, q[1] - y) <= radiusPx; };
  if (state.editClip && state.clip) {
    const c = clipCentre(clipPolygon(scan, state.clip));
    if (near(c)) return { kind: 'clip', centre: c };
  }
  if (state.editCrop)
    for (const f of faceHandles(scan, state.crop || fullCrop(scan))) if (near(f.world)) return { kind: 'crop', key: f.key };
  return null;
}
