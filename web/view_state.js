// All view state, and its round trip through the URL hash so a view can be shared or reloaded.
// #az=..&el=..&zoom=..&pan=x,y&mode=das&preset=ct-bone&wl=W,L&iso=T&d1=..&d2=..&dist=none
//  &crop=x0,x1,y0,y1,z0,z1&clip=nx,ny,nz,d&tf=v,r,g,b,a;v,r,g,b,a...

// The standard views ({name: [azimuth, elevation]}) and the server's view defaults (mode, d1,
// d2, distance), both from /api/info: the page asks the server rather than copying the library.
export const VIEWS = {};
const serverDefaults = {};

export function setServerInfo(info) {
  for (const v of info.views) VIEWS[v.name] = [v.azimuth, v.elevation];
  Object.assign(serverDefaults, info.defaults);
}

export function defaultState() {
  const d = serverDefaults;
  return { az: 0, el: 0, zoom: 1, pan: [0, 0], mode: d.mode, preset: '', window: null, level: null,
    iso: null, d1: d.d1, d2: d.d2, distance: d.distance, crop: null, clip: null, tf: null };
}

const numbers = (text, n) => {
  const v = text.split(',').map(Number);
  return v.length === n && v.every(Number.isFinite) ? v : null;
};

export function parseHash(hash) {
  const s = defaultState();
  const q = new URLSearchParams(hash.replace(/^#/, ''));
  const num = (key, field) => { if (q.has(key) && Number.isFinite(Number(q.get(key)))) s[field] = Number(q.get(key)); };
  num('az', 'az'); num('el', 'el'); num('zoom', 'zoom'); num('iso', 'iso'); num('d1', 'd1'); num('d2', 'd2');
  if (q.has('pan')) s.pan = numbers(q.get('pan'), 2) || s.pan;
  if (q.has('mode')) s.mode = q.get('mode');
  if (q.has('preset')) s.preset = q.get('preset');
  if (q.has('dist')) s.distance = q.get('dist');
  if (q.has('wl')) { const wl = numbers(q.get('wl'), 2); if (wl) [s.window, s.level] = wl; }
  if (q.has('crop')) s.crop = numbers(q.get('crop'), 6);
  if (q.has('clip')) s.clip = numbers(q.get('clip'), 4);
  if (q.has('tf')) {
    const pts = q.get('tf').split(';').map((p) => numbers(p, 5));
    s.tf = pts.length >= 1 && pts.every(Boolean) ? pts : null;
  }
  s.el = Math.max(-90, Math.min(90, s.el));
  return s;
}

const r = (x, d = 2) => Number(x.toFixed(d));

export function toHash(s) {
  const q = new URLSearchParams();
  q.set('az', r(s.az, 1)); q.set('el', r(s.el, 1)); q.set('zoom', r(s.zoom, 3));
  if (s.pan[0] || s.pan[1]) q.set('pan', s.pan.map((x) => r(x, 3)).join(','));
  q.set('mode', s.mode);
  const d = serverDefaults;
  if (s.preset) q.set('preset', s.preset);
  if (s.window != null && s.level != null) q.set('wl', [r(s.window, 1), r(s.level, 1)].join(','));
  if (s.iso != null) q.set('iso', s.iso);
  if (s.d1 !== d.d1) q.set('d1', s.d1);
  if (s.d2 !== d.d2) q.set('d2', s.d2);
  if (s.distance !== d.distance) q.set('dist', s.distance);
  if (s.crop) q.set('crop', s.crop.join(','));
  if (s.clip) q.set('clip', s.clip.join(','));
  if (s.tf) q.set('tf', s.tf.map((p) => p.map((x) => r(x, 4)).join(',')).join(';'));
  return '#' + q.toString().replaceAll('%2C', ',').replaceAll('%3B', ';');
}

// The message the server renders (apps/serve/protocol.h).
export function viewMessage(s, seq, moving, width, height) {
  return { type: 'view', seq, moving, width, height,
    camera: { azimuth: s.az, elevation: s.el, zoom: s.zoom, pan: s.pan },
    mode: s.mode, preset: s.preset || null, window: s.window, level: s.level, iso: s.iso,
    d1: s.d1, d2: s.d2, distance: s.distance, crop: s.crop, clip: s.clip, tf: s.tf };
}
