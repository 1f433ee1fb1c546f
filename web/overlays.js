// The overlays by the names that links and embeds use (`overlays=links,potential`):
// names to the module's Overlay bits and back, and the set drawn by default.

import { Overlay } from './pkg/formica_wasm.js';

const OVERLAYS = {
  links: Overlay.Links, rays: Overlay.Rays, repulsion: Overlay.Repulsion, trails: Overlay.Trails,
  tracklog: Overlay.TrackLog, potential: Overlay.Potential, forces: Overlay.Forces, scale: Overlay.ScaleBar,
};

export const DEFAULT_OVERLAYS = Overlay.Links | Overlay.Trails | Overlay.ScaleBar;

/**
 * The overlay bits of a comma list of names, and the names in it that are no
 * overlay: the caller reports those and draws the rest, so one typo does not
 * blank a whole embed. A name is kept as typed (trimmed, lower case), spaces
 * and all, so the report shows what was asked for.
 */
export function parseOverlays(text) {
  let bits = 0;
  const unknown = [];
  for (const name of text.split(',').map((n) => n.trim().toLowerCase()).filter(Boolean)) {
    if (Object.hasOwn(OVERLAYS, name)) bits |= OVERLAYS[name]; else unknown.push(name);
  }
  return { bits, unknown };
}

/** The comma list of the overlays in `bits`, as a link carries it. */
export const overlayNames = (bits) => Object.entries(OVERLAYS).filter(([, b]) => bits & b).map(([n]) => n).join(',');
