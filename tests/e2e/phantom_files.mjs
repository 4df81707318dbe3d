// An asymmetric test scan for the slice panes, written as NRRD (raw int16 + .nhdr) in LPS with
// 1 mm voxels and an origin away from 0 (so world and index coordinates differ), and a label
// map on the same grid. What lies where (voxel index boxes, inclusive):
//   uniform block 100:  x 20..40, y 10..30, z 10..50   (the patient's right, anterior: the ROI)
//   left marker  1000:  x 78..88, y 36..44, z 28..36   (patient's left: +x in LPS)
//   posterior    700:   x 44..52, y 68..76, z 28..36   (+y)
//   superior     500:   x 44..52, y 36..44, z 54..60   (+z)
// The centre voxel (47, 39, 31) lies in all three markers' planes. Labels: 1 = the left
// marker, 2 = the uniform block.
import { writeFileSync } from 'node:fs';
import path from 'node:path';

export const DIMS = [96, 80, 64];
export const ORIGIN = [-48, -40, -32];
export const BOXES = {
  block: { value: 100, lo: [20, 10, 10], hi: [40, 30, 50], label: 2 },
  left: { value: 1000, lo: [78, 36, 28], hi: [88, 44, 36], label: 1 },
  posterior: { value: 700, lo: [44, 68, 28], hi: [52, 76, 36] },
  superior: { value: 500, lo: [44, 36, 54], hi: [52, 44, 60] },
};
export const worldOfVoxel = (ijk) => ijk.map((v, a) => ORIGIN[a] + v);

function write(dir, name, valueAt) {
  const [nx, ny, nz] = DIMS, data = Buffer.alloc(nx * ny * nz * 2);
  for (let z = 0; z < nz; ++z)
    for (let y = 0; y < ny; ++y)
      for (let x = 0; x < nx; ++x) data.writeInt16LE(valueAt([x, y, z]), 2 * (x + nx * (y + ny * z)));
  writeFileSync(path.join(dir, `${name}.raw`), data);
  writeFileSync(path.join(dir, `${name}.nhdr`), ['NRRD0004', 'type: int16', 'dimension: 3',
    'space: left-posterior-superior', `sizes: ${DIMS.join(' ')}`, 'space directions: (1,0,0) (0,1,0) (0,0,1)',
    `space origin: (${ORIGIN.join(',')})`, 'encoding: raw', 'endian: little', `data file: ${name}.raw`, ''].join('\n'));
  return path.join(dir, `${name}.nhdr`);
}

const inside = (b, p) => p.every((v, a) => v >= b.lo[a] && v <= b.hi[a]);

// Writes phantom.nhdr and labels.nhdr into `dir`; returns their paths.
export function writePhantom(dir) {
  const scan = write(dir, 'phantom', (p) => Object.values(BOXES).find((b) => inside(b, p))?.value ?? 0);
  const labels = write(dir, 'labels', (p) => Object.values(BOXES).find((b) => b.label && inside(b, p))?.label ?? 0);
  return { scan, labels };
}
