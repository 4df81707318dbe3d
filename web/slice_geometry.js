// Where a slice pane's pixels lie in the patient, from the header the server sends with each
// slice (apps/serve/slice_renderer.h): pixel (c, r) of the slice image sits at world
// origin + right*c*pixel_mm + down*r*pixel_mm (LPS mm). Pure functions, no DOM.
export const add = (a, b) => a.map((x, i) => x + b[i]);
export const sub = (a, b) => a.map((x, i) => x - b[i]);
export const scale = (a, s) => a.map((x) => x * s);
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const distance = (a, b) => Math.hypot(...sub(a, b));

// Each plane's normal axis in LPS (what its position measures) and its colour (3D Slicer's
// red axial, green coronal, yellow sagittal, also used for its outline in the 3D view).
export const PLANES = {
  axial: { axis: [0, 0, 1], index: 2, color: '#e44' },
  coronal: { axis: [0, 1, 0], index: 1, color: '#4c4' },
  sagittal: { axis: [1, 0, 0], index: 0, color: '#ec3' },
};

// The patient direction a world vector points to most: L/R (x), P/A (y), S/I (z) in LPS.
export function letterOf(v) {
  const i = [0, 1, 2].reduce((best, k) => (Math.abs(v[k]) > Math.abs(v[best]) ? k : best), 0);
  return v[i] >= 0 ? 'LPS'[i] : 'RAI'[i];
}

// The letters on a pane's edges: {left, right, top, bottom}, from the image axes.
export function edgeLetters(header) {
  return { right: letterOf(header.right), left: letterOf(scale(header.right, -1)),
    bottom: letterOf(header.down), top: letterOf(scale(header.down, -1)) };
}

// Slice pixel (continuous: 0 is the first pixel's centre) <-> world.
export function worldOf(header, c, r) {
  return add(header.origin, add(scale(header.right, c * header.pixel_mm), scale(header.down, r * header.pixel_mm)));
}
export function pixelOf(header, p) {
  const q = sub(p, header.origin);
  return [dot(q, header.right) / header.pixel_mm, dot(q, header.down) / header.pixel_mm];
}

// How a slice image is fitted into a pane of w x h CSS pixels (aspect kept, centred, a small
// margin): screen = offset + (pixel + 0.5) * k.
export function fitImage(header, w, h) {
  const k = Math.min(w / header.width, h / header.height) * 0.98;
  return { k, x: (w - header.width * k) / 2, y: (h - header.height * k) / 2 };
}
export const screenOf = (fit, [c, r]) => [fit.x + (c + 0.5) * fit.k, fit.y + (r + 0.5) * fit.k];
export const imagePixelAt = (fit, x, y) => [(x - fit.x) / fit.k - 0.5, (y - fit.y) / fit.k - 0.5];

// The longest of 1, 2, 5 x 10^n mm that fits in `maxMm`.
export function niceLength(maxMm) {
  if (!(maxMm > 0)) return 0;
  const p = 10 ** Math.floor(Math.log10(maxMm));
  return [5, 2, 1].map((m) => m * p).find((l) => l <= maxMm);
}

// The position one voxel plane away (`steps` = +-1) from `position`, on the planes the header
// reports (position_range, step_mm), clamped to the volume.
export function steppedPosition(header, position, steps) {
  const [lo, hi] = header.position_range, step = header.step_mm;
  const count = Math.round((hi - lo) / step) + 1;
  const k = Math.max(0, Math.min(count - 1, Math.round((position - lo) / step) + steps));
  return lo + k * step;
}

// The world centre of the voxel nearest the volume's centre (scan info: dims, spacing, origin,
// direction columns), so the panes open on voxel planes.
export function centreVoxelWorld(scan) {
  const ijk = scan.dims.map((n) => Math.floor((n - 1) / 2));
  let p = [...scan.origin];
  for (let a = 0; a < 3; ++a) p = add(p, scale(scan.direction[a], ijk[a] * scan.spacing[a]));
  return p;
}
