// The page's state in one place, changed only through the named transitions
// below: the run (its handles, clock and views), what is drawn, the panel's
// copy of the parameters, the last good state, the loop's measured cost and
// the pointer gestures. main.js reads it through `page` and does the DOM work
// around each transition; none of the state lives anywhere else.

import { DEFAULT_OVERLAYS } from './overlays.js';

// A frame spends at most this long stepping; beyond, the run goes slower than
// real time instead of freezing the page (a swarm's step is not free).
const STEP_BUDGET_MS = 10;
// Simulated time owed is capped at 0.1 s a frame, and a frame steps at most
// this many times: a slow frame runs the model slower than real time.
const MAX_FRAME_S = 0.1;
const MAX_FRAME_STEPS = 800;
// Frames are counted over at least a second of the clock, so a slow frame
// counts for what it took (no cap, no mean of rates).
const FPS_WINDOW_MS = 1000;

const s = {
  // The run.
  wasm: null,          // the module's exports (for its memory)
  sim: null,           // the Formica handle
  other: null,         // the compare view's second run (same world and drive, another tracking mode)
  playing: false,
  speed: 1,            // simulated seconds per second of the clock
  carry: 0,            // simulated seconds owed to the clock
  lastTime: null,      // the clock at the last frame
  views: null,         // typed arrays over wasm memory, until it grows or the arrays move
  // A link's own trajectory and world hashes (`&h=`, `&w=` in its fragment)
  // and the step its recording ends at: the replay is checked against them
  // when it gets there. Links from before world hashes carry `&h=` alone.
  linkCheck: null,     // { hash, world (null: not in the link), end }
  // What is drawn.
  overlays: DEFAULT_OVERLAYS,
  // The parameter panel.
  choices: {},         // the keys with a few names, and the names
  help: {},            // each key's unit and sentence of help
  leaderSpeed: 1,      // m/s, the [leader] speed in force (keys and the stick drive at it)
  refreshPanel: () => {},
  panelShows: '',      // the parameters the panel shows, as JSON text
  // The last good state of the run, to rebuild it from after a trap.
  lastGood: null,      // { link, steps, label }
  lastGoodAt: -Infinity,
  goodEvery: 1000,     // ms between saves: at least a second, 50 × what a save costs, at most ten seconds
  recovering: false,
  // The energy and separation readouts: when and of which step they were worked out.
  measuredAt: -Infinity,
  measuredStep: -1,
  // The loop's measured cost: ms per simulation step and per draw (smoothed),
  // and frames per second.
  stepMs: 0,
  drawMs: 0,
  fps: null,
  shownAt: 0,          // the clock when the readouts were last shown
  frames: 0,           // frames counted since `since`
  since: null,
  // Pointer gestures.
  painting: false,
  panning: null,       // the last canvas point of a pan drag
  pinch: null,         // { distance, mid } of the last two-finger frame
  dragStartedPlay: false, // whether the current drag set the run playing
  noticeTimer: null,   // hides the notice
};
const pointers = new Map(); // active pointers: id → canvas point

/** The page's state, read only: assigning to it throws, so every change goes through a transition. */
export const page = Object.freeze(Object.defineProperties({}, Object.fromEntries(
  Object.keys(s).map((key) => [key, { get: () => s[key], enumerable: true }]),
)));

const smooth = (old, now) => (old === 0 ? now : 0.9 * old + 0.1 * now);

// The run.

/** The module is loaded: its exports and the panel's menus of names. */
export function moduleLoaded(wasm, choices, help) { s.wasm = wasm; s.choices = choices; s.help = help; }

/** A new run replaces the old (freed), from a clean clock and fresh measurements. */
export function adoptRun(handle) {
  if (s.sim && s.sim !== handle) { try { s.sim.free(); } catch { /* a broken handle is dropped anyway */ } }
  s.sim = handle;
  s.views = null;
  s.carry = 0;
  remeasure();
  s.lastGoodAt = -Infinity; // the new run's first good state is taken at once
}

/** After a trap: both handles are dropped unfreed, since they may be as broken as each other. */
export function dropRuns() { s.other = null; s.sim = null; }

/** The compare view's second run starts beside the main one; the pair is no longer the link's. */
export function beginCompare(handle) { s.other = handle; s.linkCheck = null; }

/** The compare view's second run ends. */
export function endCompare() { s.other.free(); s.other = null; }

export function play() { s.playing = true; }
export function pause() { s.playing = false; }
export function changeSpeed(speed) { s.speed = speed; }

/** A frame begins at `now`: counts it and returns the simulated seconds it may cover. */
export function frameBegins(now) {
  const elapsed = s.lastTime === null ? 0 : Math.min(MAX_FRAME_S, (now - s.lastTime) / 1000);
  countFrame(now);
  s.lastTime = now;
  return elapsed;
}

/** Counts the frame at `now` and closes the window once it spans a second. */
function countFrame(now) {
  if (s.since === null) { s.since = now; return; }
  s.frames++;
  if (now - s.since >= FPS_WINDOW_MS) {
    s.fps = (1000 * s.frames) / (now - s.since);
    s.frames = 0;
    s.since = now;
  }
}

/**
 * How many steps of `dt` this frame takes for the `elapsed` clock seconds it
 * covers, at most `left` (where a replay ends): as many as the time owed
 * allows and the step budget affords. Time owed beyond the budget is forgiven.
 */
export function stepsThisFrame(elapsed, dt, left) {
  s.carry += elapsed * s.speed;
  const affordable = Math.max(1, Math.floor(STEP_BUDGET_MS / Math.max(s.stepMs, 0.001)));
  const n = Math.min(MAX_FRAME_STEPS, Math.floor(s.carry / dt), left);
  if (n > affordable) { s.carry = 0; return affordable; }
  s.carry -= n * dt;
  return n;
}

/** The handle's arrays moved (an edit, a reset): the views are built again at the next read. */
export function viewsMoved() { s.views = null; }
export function viewsBuilt(views) { s.views = views; }

/** A link was opened: its replay is checked against `check` when it ends. */
export function openedLink(check) { s.linkCheck = check; }
/** The run is no longer the link's (an edit, a take-over, a start over): nothing is checked. */
export function leftLink() { s.linkCheck = null; }

// What is drawn.

export function showOverlays(bits) { s.overlays = bits; }

// The parameter panel.

/** The panel was built for `params`, and `refresh` shows later ones in it. */
export function panelBuilt(refresh, params) {
  s.refreshPanel = refresh;
  panelSynced(params, JSON.stringify(params));
}

/** The panel shows `params` (as JSON `text`) now. */
export function panelSynced(params, text) {
  s.panelShows = text;
  s.leaderSpeed = params.leader.speed;
}

// The last good state.

/** A good state was taken at `now` (or `good` is null: it could not be, and the older one stays); it cost `costMs`. */
export function goodKept(now, good, costMs) {
  s.lastGoodAt = now;
  if (good) s.lastGood = Object.freeze(good);
  // A link deflates the whole map: on a large world that is not free, so it is taken less often.
  s.goodEvery = Math.min(10000, Math.max(1000, 50 * costMs));
}

export function recoveryBegins() { s.recovering = true; s.playing = false; }
export function recoveryEnds() { s.recovering = false; }

// Measurements.

/** The next readout works out the energy and separation afresh. */
export function remeasure() { s.measuredAt = -Infinity; s.measuredStep = -1; }
/** The energy and separation of `step` were worked out at `now`. */
export function measured(now, step) { s.measuredAt = now; s.measuredStep = step; }

export function stepTimed(msPerStep) { s.stepMs = smooth(s.stepMs, msPerStep); }
export function drawTimed(ms) { s.drawMs = smooth(s.drawMs, ms); }
/** The readouts were shown at `now` (undefined: outside the loop). */
export function readoutsShown(now) { s.shownAt = now ?? 0; }

// Pointer gestures.

export const fingers = () => pointers.size;
export const hasFinger = (id) => pointers.has(id);

/** The distance between the two fingers down and their midpoint. */
function twoFingers() {
  const [a, b] = [...pointers.values()];
  return { distance: Math.hypot(a[0] - b[0], a[1] - b[1]), mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
}

/** A pointer went down or moved to canvas point `p`. */
export function fingerAt(id, p) { pointers.set(id, p); }

/**
 * A pointer went up: a pinch ends with its second finger, and the last
 * finger ends any paint or pan. Returns how many pointers are still down.
 */
export function fingerUp(id) {
  pointers.delete(id);
  if (pointers.size < 2) s.pinch = null;
  if (pointers.size === 0) { s.painting = false; s.panning = null; }
  return pointers.size;
}

/** A second finger came down: it pinches and pans, and nothing else goes on (a drag's own play included). */
export function beginPinch() {
  s.painting = false;
  s.panning = null;
  if (s.dragStartedPlay) { s.playing = false; s.dragStartedPlay = false; }
  s.pinch = twoFingers();
}

/** The two fingers moved: returns their last frame and this one. */
export function pinchMoved() {
  const before = s.pinch;
  s.pinch = twoFingers();
  return [before, s.pinch];
}

export function beginPan(p) { s.panning = p; }
/** A pan drag moved to `p`: returns the last point. */
export function panMoved(p) {
  const before = s.panning;
  s.panning = p;
  return before;
}

/** A drag of the leader began: it plays the run, and remembers whether it set it playing. */
export function beginDrive() { s.dragStartedPlay = !s.playing; s.playing = true; }

export function beginPaint() { s.painting = true; }

/** The notice shows until `timer` hides it; the previous timer is cancelled. */
export function noticeTimed(timer) {
  clearTimeout(s.noticeTimer);
  s.noticeTimer = timer;
}
