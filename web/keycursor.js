// The canvas tools from the keyboard: a cursor over the world that the
// arrow keys move, for every tool a pointer would otherwise be needed for
// (paint, erase, place, remove, inspect). Pure state: main.js turns its keys
// into moves and uses the tool where it points.

import { KEYS } from './input.js';

/** Metres a press of an arrow key moves the cursor; with Shift, `BIG_STEP_M`. */
export const STEP_M = 0.5;
export const BIG_STEP_M = 2;

/** The keys that move the cursor: the ones that drive the leader. */
export const ARROWS = KEYS;

export class KeyCursor {
  constructor() { this.at = null; }

  /**
   * Moves the cursor one press along `dir` (from `start` when it has none
   * yet: it appears there), kept inside a world `width` × `height` metres.
   */
  move(dir, big, start, width, height) {
    const step = big ? BIG_STEP_M : STEP_M;
    const [x, y] = this.at ?? start;
    const inside = (v, hi) => Math.min(Math.max(v, 0), hi);
    this.at = this.at
      ? [inside(x + dir[0] * step, width), inside(y + dir[1] * step, height)]
      : [inside(x, width), inside(y, height)];
    return this.at;
  }

  /** Takes the cursor away (Escape, the Drive tool, the world losing focus). */
  hide() { this.at = null; }
}
