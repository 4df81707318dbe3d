// The slices around a pane's current one, asked for in the background (OHIF and Slicer keep the
// neighbours of the shown slice the same way), so that a scroll step paints from here at once
// instead of waiting a round trip to the server. Entries are the server's own replies (header
// and pixels), by plane index (planeIndex: from the low end of the position range, whichever way
// the volume's own index runs); they hold only for the request fields they were asked with
// (window, slab, labels, encoding) and the scan they came from: any change of those empties
// the cache. Pure bookkeeping, no DOM and no socket.

// A plane's index for a position exactly on one of its voxel planes (as a step or a prefetch
// asks), or null for a position between two (a click can put the crosshair there).
export function planeIndex(header, position) {
  const [lo] = header.position_range, step = header.step_mm;
  const k = Math.round((position - lo) / step);
  return Math.abs(lo + k * step - position) <= 1e-9 * Math.max(1, Math.abs(position)) ? k : null;
}
export const planePosition = (header, k) => header.position_range[0] + k * header.step_mm;

// `radius`: how many slices each side are kept and fetched.
export function createSliceCache(radius) {
  const entries = new Map();  // plane index -> { header, bytes }
  let key = null;
  return {
    radius,
    get size() { return entries.size; },
    // `requestKey`: the request's fields other than seq and position, with the scan's id.
    validFor(requestKey) {
      if (requestKey !== key) entries.clear();
      key = requestKey;
    },
    get key() { return key; },
    get: (k) => entries.get(k) || null,
    put(requestKey, k, header, bytes) {
      if (requestKey === key) entries.set(k, { header, bytes });
    },
    // The next index to fetch around `centre` (nearest first, `towards` (+1/-1) first on a tie),
    // or null when all of [centre - radius, centre + radius] within [0, count) are here; drops
    // the entries farther away.
    next(centre, count, towards = 1) {
      for (const k of entries.keys()) if (Math.abs(k - centre) > radius + 1) entries.delete(k);
      for (let d = 1; d <= radius; ++d)
        for (const k of [centre + d * towards, centre - d * towards])
          if (k >= 0 && k < count && !entries.has(k)) return k;
      return null;
    },
  };
}
