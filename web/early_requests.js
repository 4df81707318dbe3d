// The page's first requests (the 3D still and the three slice panes at the crosshair), built
// here for both their senders: index.html's boot script sends them on its socket while the
// other modules load, and app.js, taking the socket over, adopts each one that is exactly the
// message it would send itself (its answer is then the pane's first picture) and ignores the
// answer of any other (a URL or window the boot read differently, a scan that changed).
import { parseHash, setServerInfo, sliceEncoding, sliceMessage, viewMessage } from './view_state.js';
import { PLANES, centreVoxelWorld, dot } from './slice_geometry.js';

// Their sequence numbers; the page numbers its own requests after them (the boot's first image
// is frame 0).
export const EARLY_SEQ = { still: 1, axial: 2, coronal: 3, sagittal: 4 };
export const LAST_EARLY_SEQ = 4;

// The state a page opens in: the URL's, on the server's defaults; a label map draws its
// surfaces in the fixed mode (a URL without a mode opens in it); the crosshair at the centre
// voxel unless the URL names one.
export function startState(info, hash) {
  setServerInfo(info);
  const s = parseHash(hash);
  if (info.scan && info.scan.labels && !new URLSearchParams(hash.slice(1)).has('mode')) s.mode = 'fixed';
  if (info.scan && !s.cross) s.cross = centreVoxelWorld(info.scan);
  return s;
}

export const slicePosition = (state, plane) => dot(state.cross, PLANES[plane].axis);

// A slice pane's request for its plane at the crosshair.
export const sliceRequest = (state, seq, plane, encoding) =>
  sliceMessage(state, seq, plane, slicePosition(state, plane), encoding);

// The boot's requests for the page at `location` on the server /api/info describes, with a 3D
// pane of `size` device pixels (null: none, a 1-up slice layout): {still, axial, coronal, sagittal}.
export function earlyRequests(info, location, size) {
  if (!info.scan) return {};
  const state = startState(info, location.hash), out = {};
  if (size) out.still = viewMessage(state, EARLY_SEQ.still, false, size[0], size[1]);
  const encoding = sliceEncoding(location.hostname, location.hash);
  for (const plane of Object.keys(PLANES)) out[plane] = sliceRequest(state, EARLY_SEQ[plane], plane, encoding);
  return out;
}

// Whether the boot's request `asked` is the message `mine` the page would send now.
export const sameRequest = (asked, mine) => Boolean(asked && mine) && JSON.stringify(asked) === JSON.stringify(mine);
