// The orientation marker: the patient's axes as the camera sees them (the same orbit frame as
// src/camera/camera.cpp: azimuth about superior, 0 = anterior view, LPS world).
const sub = (a, b) => a.map((x, i) => x - b[i]);
const scale = (a, s) => a.map((x) => x * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => scale(a, 1 / Math.hypot(...a));

export function cameraBasis(azDeg, elDeg) {
  const up = [0, 0, 1], front = [0, -1, 0], side = cross(up, front);
  const az = (azDeg * Math.PI) / 180, el = (elDeg * Math.PI) / 180;
  const horizontal = sub(scale(front, Math.cos(az)), scale(side, -Math.sin(az)));
  const toEye = sub(scale(horizontal, Math.cos(el)), scale(up, -Math.sin(el)));
  const camUp = norm(sub(scale(up, Math.cos(el)), scale(horizontal, Math.sin(el))));
  const right = norm(cross(scale(toEye, -1), camUp));
  return { right, up: camUp, toEye };
}

const AXES = [
  { v: [1, 0, 0], label: 'L', color: '#e66' }, { v: [-1, 0, 0], label: 'R', color: '#844' },
  { v: [0, 1, 0], label: 'P', color: '#6e6' }, { v: [0, -1, 0], label: 'A', color: '#484' },
  { v: [0, 0, 1], label: 'S', color: '#69f' }, { v: [0, 0, -1], label: 'I', color: '#448' },
];

export function drawOrientation(canvas, azDeg, elDeg) {
  const g = canvas.getContext('2d');
  const { right, up, toEye } = cameraBasis(azDeg, elDeg);
  const c = canvas.width / 2, len = canvas.width * 0.36;
  g.clearRect(0, 0, canvas.width, canvas.height);
  // Far axes first, so the near ones draw over them.
  const sorted = [...AXES].sort((a, b) => dot(a.v, toEye) - dot(b.v, toEye));
  g.font = 'bold 12px sans-serif';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  for (const a of sorted) {
    const x = c + dot(a.v, right) * len, y = c - dot(a.v, up) * len;
    g.strokeStyle = g.fillStyle = a.color;
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(c, c); g.lineTo(x, y); g.stroke();
    g.fillText(a.label, c + (x - c) * 1.22, c + (y - c) * 1.22);
  }
}
