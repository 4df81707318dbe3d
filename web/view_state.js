// All view state, and its round trip through the URL hash so a view can be shared or reloaded.
// #az=..&el=..&zoom=..&pan=x,y&mode=das&preset=ct-bone&wl=W,L&iso=T&d1=..&d2=..&dist=none
//  &crop=x0,x1,y0,y1,z0,z1&clip=nx,ny,nz,d&tf=v,r,g,b,a;v,r,g,b,a...
//  &oc=x,y,z (orbit about this world point)&go=m,o;m,o... (gradient opacity; go=none: off)
//  &pi=1 (pre-integration)&rule=paper|bounded&tol=t (the bounded rule's tolerance)&filter=trilinear|nearest|cubic
// and the slice panes': &layout=2x2|3d|axial|coronal|sagittal&cross=x,y,z (LPS mm)&sw=W,L
//  &slab=mm&slabmode=mip|minip|mean&tool=cross|distance|roi&planes=1
//  &meas=PLANE:x,y,z,x,y,z&roi=PLANE:x,y,z,radius&lbl=0&lfill=A&lstyle=K:rrggbb:opacity:visible;...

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
    iso: null, d1: d.d1, d2: d.d2, distance: d.distance,
    preintegrate: d.preintegrate, dasRule: d.das_rule, tolerance: d.das_tolerance, filter: null, crop: null, clip: null, tf: null,
    layout: '2x2', cross: null, sw: null, slab: 0, slabMode: 'mip', tool: 'cross', planes: false,
    meas: null, roi: null, labels: { show: true, fill: 0.4, styles: {} },
    oc: null, go: null, editCrop: false, editClip: false };
}

export const LAYOUTS = ['2x2', '3d', 'axial', 'coronal', 'sagittal'];
const SLICE_PLANES = ['axial', 'coronal', 'sagittal'];

const hex = (c) => c.map((x) => Math.round(x * 255).toString(16).padStart(2, '0')).join('');
const unhex = (h) => (/^[0-9a-f]{6}$/i.test(h) ? [0, 2, 4].map((i) => parseInt(h.slice(i, i + 2), 16) / 255) : null);

// "PLANE:n,n,..." with `n` numbers, or null.
function planeNumbers(text, n) {
  const [plane, rest] = text.split(':');
  const v = rest ? numbers(rest, n) : null;
  return SLICE_PLANES.includes(plane) && v ? { plane, v } : null;
}

function parseSliceState(q, s) {
  if (q.has('layout') && LAYOUTS.includes(q.get('layout'))) s.layout = q.get('layout');
  if (q.has('cross')) s.cross = numbers(q.get('cross'), 3);
  if (q.has('sw')) { const sw = numbers(q.get('sw'), 2); if (sw && sw[0] > 0) s.sw = sw; }
  if (q.has('slab') && Number(q.get('slab')) >= 0) s.slab = Number(q.get('slab'));
  if (['mip', 'minip', 'mean'].includes(q.get('slabmode'))) s.slabMode = q.get('slabmode');
  if (['cross', 'distance', 'roi'].includes(q.get('tool'))) s.tool = q.get('tool');
  s.planes = q.get('planes') === '1';
  const m = q.has('meas') ? planeNumbers(q.get('meas'), 6) : null;
  if (m) s.meas = { plane: m.plane, a: m.v.slice(0, 3), b: m.v.slice(3) };
  const roi = q.has('roi') ? planeNumbers(q.get('roi'), 4) : null;
  if (roi && roi.v[3] >= 0) s.roi = { plane: roi.plane, c: roi.v.slice(0, 3), r: roi.v[3] };
  if (q.get('lbl') === '0') s.labels.show = false;
  if (q.has('lfill') && Number(q.get('lfill')) >= 0 && Number(q.get('lfill')) <= 1) s.labels.fill = Number(q.get('lfill'));
  for (const item of (q.get('lstyle') || '').split(';').filter(Boolean)) {
    const [k, color, opacity, visible] = item.split(':');
    const rgb = unhex(color || ''), a = Number(opacity);
    if (Number.isInteger(Number(k)) && Number(k) > 0 && rgb && a >= 0 && a <= 1)
      s.labels.styles[k] = { color: rgb, opacity: a, visible: visible !== '0' };
  }
}

function sliceStateToHash(s, q) {
  if (s.layout !== '2x2') q.set('layout', s.layout);
  if (s.cross) q.set('cross', s.cross.map((x) => r(x, 3)).join(','));
  if (s.sw) q.set('sw', [r(s.sw[0], 1), r(s.sw[1], 1)].join(','));
  if (s.slab) q.set('slab', r(s.slab, 2));
  if (s.slabMode !== 'mip') q.set('slabmode', s.slabMode);
  if (s.tool !== 'cross') q.set('tool', s.tool);
  if (s.planes) q.set('planes', '1');
  if (s.meas && s.meas.b) q.set('meas', `${s.meas.plane}:${[...s.meas.a, ...s.meas.b].map((x) => r(x, 3)).join(',')}`);
  if (s.roi) q.set('roi', `${s.roi.plane}:${[...s.roi.c, s.roi.r].map((x) => r(x, 3)).join(',')}`);
  if (!s.labels.show) q.set('lbl', '0');
  if (s.labels.fill !== 0.4) q.set('lfill', r(s.labels.fill, 2));
  const styles = Object.entries(s.labels.styles)
    .map(([k, st]) => `${k}:${hex(st.color)}:${r(st.opacity, 2)}:${st.visible ? 1 : 0}`);
  if (styles.length) q.set('lstyle', styles.join(';'));
}

// The "labels" field of view and slice messages (apps/serve/slice_protocol.h).
export function labelsMessage(s) {
  return { show: s.labels.show, opacity: s.labels.fill,
    styles: Object.entries(s.labels.styles).map(([k, st]) => ({ label: Number(k), color: st.color,
      opacity: st.opacity, visible: st.visible })) };
}

// A page served from this machine takes the slices' pixels unencoded (no PNG to encode and
// decode: ~20 ms of a scroll step on a 512x512 slice), a remote one PNG; #senc=png|raw overrides.
export function sliceEncoding(hostname, hash) {
  const asked = new URLSearchParams(hash.replace(/^#/, '')).get('senc');
  if (asked === 'png' || asked === 'raw') return asked;
  return ['127.0.0.1', 'localhost', '[::1]'].includes(hostname) ? 'raw' : 'png';
}

// A slice pane's request: its plane at the crosshair (position = the crosshair's coordinate
// along the plane's axis), the slice window, the slab.
export function sliceMessage(s, seq, plane, position, encoding = 'png') {
  return { type: 'slice', seq, plane, position, window: s.sw ? s.sw[0] : null, level: s.sw ? s.sw[1] : null,
    slab: s.slab, slab_mode: s.slabMode, labels: labelsMessage(s), encoding };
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
  if (q.has('pi')) s.preintegrate = q.get('pi') === '1';
  if (q.has('rule')) s.dasRule = q.get('rule');
  num('tol', 'tolerance');
  if (q.has('filter')) s.filter = q.get('filter');
  if (q.has('wl')) { const wl = numbers(q.get('wl'), 2); if (wl) [s.window, s.level] = wl; }
  if (q.has('crop')) s.crop = numbers(q.get('crop'), 6);
  if (q.has('clip')) s.clip = numbers(q.get('clip'), 4);
  if (q.has('tf')) {
    const pts = q.get('tf').split(';').map((p) => numbers(p, 5));
    s.tf = pts.length >= 1 && pts.every(Boolean) ? pts : null;
  }
  if (q.has('oc')) s.oc = numbers(q.get('oc'), 3);
  if (q.get('go') === 'none') s.go = [];
  else if (q.has('go')) {
    const pts = q.get('go').split(';').map((p) => numbers(p, 2));
    s.go = pts.every((p) => p && p[0] >= 0 && p[1] >= 0 && p[1] <= 1) ? pts : null;
  }
  s.el = Math.max(-90, Math.min(90, s.el));
  parseSliceState(q, s);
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
  if (s.preintegrate !== d.preintegrate) q.set('pi', s.preintegrate ? '1' : '0');
  if (s.dasRule !== d.das_rule) q.set('rule', s.dasRule);
  if (s.tolerance !== d.das_tolerance) q.set('tol', s.tolerance);
  if (s.filter) q.set('filter', s.filter);
  if (s.crop) q.set('crop', s.crop.join(','));
  if (s.clip) q.set('clip', s.clip.join(','));
  if (s.tf) q.set('tf', s.tf.map((p) => p.map((x) => r(x, 4)).join(',')).join(';'));
  if (s.oc) q.set('oc', s.oc.map((x) => r(x, 3)).join(','));
  if (s.go) q.set('go', s.go.length ? s.go.map((p) => [r(p[0], 2), r(p[1], 4)].join(',')).join(';') : 'none');
  sliceStateToHash(s, q);
  return '#' + q.toString().replaceAll('%2C', ',').replaceAll('%3B', ';').replaceAll('%3A', ':');
}

// The message the server renders (apps/serve/protocol.h).
export function viewMessage(s, seq, moving, width, height) {
  return { type: 'view', seq, moving, width, height,
    camera: { azimuth: s.az, elevation: s.el, zoom: s.zoom, pan: s.pan, centre: s.oc },
    mode: s.mode, preset: s.preset || null, window: s.window, level: s.level, iso: s.iso,
    d1: s.d1, d2: s.d2, distance: s.distance,
    preintegrate: s.preintegrate, das_rule: s.dasRule, das_tolerance: s.tolerance, filter: s.filter, crop: s.crop, clip: s.clip, tf: s.tf, gradient_opacity: s.go,
    labels: labelsMessage(s) };
}
