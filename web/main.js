// Formica's page: wires the DOM to the wasm handle. All the model, the drawing
// and the share format live in Rust; this file only routes input and output.

import init, { Formica, Tool, presets, defaultParams, paramChoices, lastPanic } from './pkg/formica_wasm.js';
import { Driver } from './input.js';
import { buildParams } from './params.js';
import { showInspection } from './inspector.js';
import { download, fitPlots, Recorder } from './plots.js';
import { DEFAULT_OVERLAYS, parseOverlays, overlayNames } from './overlays.js';

const $ = (id) => document.getElementById(id);
const canvas = $('world');
const ctx = canvas.getContext('2d');
const query = new URLSearchParams(location.search);
const embed = query.get('embed') === '1';
if (embed) document.body.classList.add('embed');

// The page's tools: radio values to the module's Tool enum (Pan is the page's own).
const TOOLS = {
  drive: Tool.Drive, obstacle: Tool.Obstacle, erase: Tool.Erase, leader: Tool.Leader,
  robot: Tool.Robot, differential: Tool.Differential, remove: Tool.Remove, inspect: Tool.Inspect,
};
const RESTARTS = new Set(['leader', 'robot', 'differential', 'remove']);
// Sections an embed may show (`controls=run,plots`); an embed shows the run controls alone by default.
const SECTIONS = ['run', 'tools', 'overlays', 'share', 'params', 'plots', 'inspector', 'view', 'compare'];

let wasm;            // the module's exports (for memory)
let sim = null;      // the Formica handle
let other = null;    // the compare view's second run (same world and drive, another tracking mode)
const canvasB = $('world-b');
const ctxB = canvasB.getContext('2d');
/** Calls `f` on the main run and, while comparing, on the second. */
const both = (f) => { f(sim); if (other) f(other); };
let playing = false;
let speed = 1;
let carry = 0;       // simulated seconds owed to the clock
let lastTime = null;
let overlays = DEFAULT_OVERLAYS;
let views = null;    // typed arrays over wasm memory
let choices = {};
let leaderSpeed = 1; // m/s, the [leader] speed in force
// Measured cost of the loop: ms per simulation step and per draw (smoothed),
// and frames per second — frames counted over at least a second of the
// clock, so a slow frame counts for what it took (no cap, no mean of rates).
const perf = { stepMs: 0, drawMs: 0, fps: null, shown: 0, frames: 0, since: null };
const FPS_WINDOW_MS = 1000;
/** Counts the frame at `now` and closes the window once it spans a second. */
function countFrame(now) {
  if (perf.since === null) { perf.since = now; return; }
  perf.frames++;
  if (now - perf.since >= FPS_WINDOW_MS) {
    perf.fps = (1000 * perf.frames) / (now - perf.since);
    perf.frames = 0;
    perf.since = now;
  }
}
const fpsText = () => (perf.fps === null ? '…' : perf.fps < 10 ? perf.fps.toFixed(1) : String(Math.round(perf.fps)));
// A frame spends at most this long stepping; beyond, the run goes slower than
// real time instead of freezing the page (a swarm's step is not free).
const STEP_BUDGET_MS = 10;
const smooth = (old, now) => (old === 0 ? now : 0.9 * old + 0.1 * now);

function showError(e) {
  const text = e instanceof Error ? e.message : String(e);
  $('error-text').textContent = text;
  $('error').hidden = false;
  if (e instanceof WebAssembly.RuntimeError || broken(sim)) recover(e);
}

/** Whether a handle is dead: after a trap every call on it throws. */
function broken(h) {
  if (!h) return false;
  try { h.steps(); return false; } catch { return true; }
}

// The last good state of the run — its link and step — taken every second
// (less often on a large world) while it runs: a trap in the module (a Rust panic, which is a bug) leaves
// the handle unusable, and the page rebuilds the run from here instead of dying.
let lastGood = null; // { link, steps, label }
let lastGoodAt = -Infinity;
let goodEvery = 1000; // ms between saves: at least a second, 50 × what a save costs, at most ten seconds
function keepGood(now) {
  if (now - lastGoodAt < goodEvery) return;
  lastGoodAt = now;
  const t0 = performance.now();
  try { lastGood = { link: sim.shareLink(), steps: sim.steps(), label: $('figure').textContent }; } catch { /* keep the older one */ }
  // A link deflates the whole map: on a large world that is not free, so it is taken less often.
  goodEvery = Math.min(10000, Math.max(1000, 50 * (performance.now() - t0)));
}
let recovering = false;
function recover(e) {
  if (recovering || !lastGood) return;
  recovering = true;
  playing = false;
  const good = lastGood;
  // The panic's own words, when the module kept them; the trap says only "unreachable".
  let why = e.message;
  try { why = lastPanic() ?? why; } catch { /* the module is beyond asking */ }
  try {
    other = null; // its handle may be as broken as the main one
    sim = null;
    const fresh = Formica.fromLink(good.link);
    fresh.step(good.steps);
    adopt(fresh, good.label);
    $('error-text').textContent = `Formica hit an internal error (${why}); the run was rebuilt from step ${good.steps}, a moment before it. Please report it.`;
    $('error').hidden = false;
    announce('The simulation was rebuilt after an internal error.');
  } catch (again) {
    $('error-text').textContent = `Formica hit an internal error (${why}) and could not rebuild the run (${again.message ?? again}): reload the page.`;
  } finally {
    recovering = false;
  }
}

/** Says what just happened in the live region screen readers announce. */
function announce(text) { $('status').textContent = text; }
$('error-close').onclick = () => { $('error').hidden = true; };

/** Typed-array views over the handle's state, rebuilt when memory grows or the arrays move. */
function stateViews() {
  const layout = sim.layout();
  const buffer = wasm.memory.buffer;
  if (views && views.buffer === buffer && views.layout.every((x, i) => x === layout[i]) && views.layout.length === layout.length) return views;
  const names = Formica.layoutNames();
  const out = { buffer, layout: Array.from(layout) };
  names.forEach((name, i) => {
    const [ptr, len] = [layout[2 * i], layout[2 * i + 1]];
    out[name] = i < 8 ? new Float32Array(buffer, ptr, len) : new Uint32Array(buffer, ptr, len);
  });
  views = out;
  return views;
}

/** Canvas pixels of a pointer event (the canvas is scaled by CSS and the device ratio). */
function canvasPx(event) {
  const r = canvas.getBoundingClientRect();
  return [(event.clientX - r.left) * canvas.width / r.width, (event.clientY - r.top) * canvas.height / r.height];
}
function toWorld(event) {
  const [px, py] = canvasPx(event);
  return Array.from(sim.toWorld(px, py));
}
const driver = new Driver(toWorld);

/** Sizes the canvas to the world's aspect, as large as the stage and the window allow. */
function fitCanvas() {
  const ratio = sim.worldHeight() / sim.worldWidth();
  const room = embed ? window.innerHeight - 60 : window.innerHeight - 110;
  // On a phone the stage box dissolves into the column (display: contents): then the column's width counts.
  const avail = $('stage').clientWidth || document.querySelector('main').clientWidth - 16;
  // Comparing: two worlds side by side on a wide screen, one above the other on a narrow one.
  const side = other && avail >= 700;
  const cssWidth = Math.max(240, Math.min(side ? (avail - 12) / 2 : avail, room / ratio));
  const width = Math.min(2000, Math.round(cssWidth * (window.devicePixelRatio || 1)));
  for (const c of [canvas, canvasB]) {
    c.style.width = `${cssWidth}px`;
    c.width = width;
    c.height = Math.round(width * ratio);
  }
}

function adopt(handle, label) {
  if (sim && sim !== handle) { try { sim.free(); } catch { /* a broken handle is dropped anyway */ } }
  stopCompare();
  sim = handle;
  views = null;
  carry = 0;
  remeasure();
  fitCanvas();
  rebuildParams();
  $('figure').textContent = label ?? '';
  $('error').hidden = true;
  render();
  lastGoodAt = -Infinity;
  keepGood(performance.now());
}

// A link's own trajectory and world hashes (`&h=`, `&w=` in its fragment) and
// the step its recording ends at: the replay is checked against them when it
// gets there. Links from before world hashes carry `&h=` alone.
let linkCheck = null; // { hash, world (null: not in the link), end }

let refreshPanel = () => {};
let panelShows = '';  // the parameters the panel shows, as JSON text

function rebuildParams() {
  const current = sim.params();
  leaderSpeed = current.leader.speed;
  panelShows = JSON.stringify(current);
  refreshPanel = buildParams($('params'), current, choices, () => sim.params(), (params) => {
    sim.setParams(params);
    if (other) {
      // The second run takes every edit but keeps its own tracking mode.
      const mine = JSON.parse(JSON.stringify(params));
      mine.tracking.mode = other.trackingMode();
      other.setParams(mine);
    }
    linkCheck = null; // the run is no longer the link's
    remeasure();
    syncPanel();
  });
  $('preset-params').disabled = $('preset').value === CUSTOM;
}

/**
 * Shows the core's parameters in the panel if they changed (an edit, a
 * replay). `reset`: after a reset, every field shows the core and every
 * refused value is dropped — even when the core itself did not change,
 * since what it refused was never in force.
 */
function syncPanel(reset = false) {
  const now = sim.params();
  const text = JSON.stringify(now);
  if (text === panelShows && !reset) return;
  panelShows = text;
  leaderSpeed = now.leader.speed;
  refreshPanel(now, reset);
}

// The preset a page without `?preset=` (or with an unknown one) opens.
const DEFAULT_PRESET = 'test11';
// The scenario menu's entry for a world that is no preset: an upload or a link.
const CUSTOM = 'custom';

function loadPreset(name) {
  let p = presets().find((q) => q.name === name);
  const unknown = !p;
  if (unknown) p = presets().find((q) => q.name === DEFAULT_PRESET);
  try {
    adopt(Formica.fromPreset(p.name), `${p.figure} · ${p.title}`);
    $('preset').value = p.name;
    $('preset-params').disabled = false;
  } catch (e) { showError(e); }
  if (unknown) showError(`There is no preset called “${name}”; showing ${p.title} instead.`);
}

function readouts() {
  syncPanel();
  $('r-time').textContent = `${sim.time().toFixed(2)} s`;
  $('r-step').textContent = String(sim.steps());
  measuredReadouts();
  $('r-track').textContent = String(sim.trackingCount());
  $('r-hash').textContent = sim.hash();
  $('r-world').textContent = sim.worldHash();
  $('replay-note').hidden = !sim.replayingDrive();
  $('resume-route').hidden = !(sim.hasRoute() && !sim.onRoute());
  $('play').textContent = playing ? '❚❚ Pause' : '▶ Play';
  $('zoom-level').textContent = `×${sim.zoom().toFixed(sim.zoom() < 10 ? 1 : 0)}`;
  if (other) {
    const says = (h) => `${h.trackingMode()} · ${h.inGoal()} in the goal · ${h.trackingCount()} tracking`;
    $('label-a').textContent = `A: ${says(sim)}`;
    $('label-b').textContent = `B: ${says(other)} · ${other.time().toFixed(1)} s`;
  }
  try { showInspection($('inspector'), sim.inspection()); } catch (e) { showError(e); }
  drawPlots();
}

// The energy and the minimum separation cost several steps each on a swarm
// (its pairs in reach, the bump's quadrature): beyond SCALE_BODIES they are
// worked out at most once a second, and say which step they are of when the
// run has moved on since. The handle keeps them per state, so a paused page
// works nothing out again.
const SCALE_BODIES = 1000;
const SCALE_READOUT_MS = 1000;
let measured = { at: -Infinity, step: -1 };
/** The next readout works out the energy and separation afresh. */
const remeasure = () => { measured = { at: -Infinity, step: -1 }; };
function measuredReadouts() {
  const t = performance.now();
  const step = sim.steps();
  if (stateViews().center.length / 2 <= SCALE_BODIES || t - measured.at >= SCALE_READOUT_MS) {
    measured = { at: t, step };
    $('r-energy').dataset.value = sim.energy().toPrecision(5);
    const sep = sim.minSeparation();
    $('r-sep').dataset.value = Number.isFinite(sep) ? `${sep.toFixed(2)} m` : '—';
  }
  const of = measured.step === step ? '' : ` (at step ${measured.step})`;
  $('r-energy').textContent = $('r-energy').dataset.value + of;
  $('r-sep').textContent = $('r-sep').dataset.value + of;
}

/** The live plots, when their panel shows. */
function drawPlots() {
  const plots = $('plots');
  if (plots.offsetParent === null) return;
  fitPlots(plots);
  try { sim.drawPlots(plots); } catch (e) { showError(e); }
}

function render(now) {
  const t0 = performance.now();
  try { sim.draw(ctx, overlays); if (other) other.draw(ctxB, overlays); } catch (e) { showError(e); }
  perf.drawMs = smooth(perf.drawMs, performance.now() - t0);
  // Readouts and the overlay four times a second: they are for reading, and
  // a swarm's minimum separation is not free either.
  if (now === undefined || now - perf.shown > 250) {
    perf.shown = now ?? 0;
    readouts();
    $('perf').textContent = `step ${perf.stepMs.toFixed(2)} ms · draw ${perf.drawMs.toFixed(1)} ms · ${fpsText()} fps`;
  }
}

/** Pauses at the end of a replayed recording and says whether it came out as recorded. */
function replayFinished(end) {
  playing = false;
  announce(verdict(end, sim.hash(), sim.worldHash(), linkCheck));
  readouts();
}

/** What a replay that ended at step `end` says about itself against the link's hashes. */
function verdict(end, hash, world, check) {
  if (!check || check.end !== end) return `Replay finished at step ${end}; trajectory hash ${hash}, world hash ${world}.`;
  const trajectory = hash === check.hash;
  const says = (what, mine, theirs) => (mine === theirs ? `the ${what} hash ${mine} matches the link's` : `the ${what} hash ${mine} differs from the link's ${theirs}`);
  if (check.world === null) {
    return `Replay finished at step ${end}: ${says('trajectory', hash, check.hash)}; the link carries no world hash, so its world (${world} now) was not checked.`;
  }
  if (trajectory && world === check.world) {
    return `Replay finished at step ${end}: the trajectory hash ${hash} and the world hash ${world} match the link's.`;
  }
  return `Replay finished at step ${end}, not as the link recorded it: ${says('trajectory', hash, check.hash)}, and ${says('world', world, check.world)}.`;
}

function frame(now) {
  requestAnimationFrame(frame);
  if (!sim) return;
  try { advance(now); } catch (e) { playing = false; showError(e); }
}

/** One frame's work: drive, step as the clock allows, draw. */
function advance(now) {
  // Simulated time owed is capped at 0.1 s a frame (a slow frame runs the
  // model slower than real time); the frame rate is counted uncapped.
  const elapsed = lastTime === null ? 0 : Math.min(0.1, (now - lastTime) / 1000);
  countFrame(now);
  lastTime = now;
  if (driver.target) sim.setDragTarget(driver.target[0], driver.target[1]); else sim.clearDragTarget();
  if (playing) {
    const v = stateViews();
    const cmd = driver.command([v.center[0], v.center[1]], leaderSpeed);
    // Any input during a replay takes the drive over: the recorded drive is
    // cut here (recorded strokes and parameter changes still come).
    if (cmd && sim.replayingDrive()) {
      both((h) => h.takeOver());
      linkCheck = null;
      announce('You took over the drive; the rest of the recorded drive is dropped (recorded strokes and parameter changes still come at their times).');
    }
    if (!sim.replayingDrive()) {
      if (cmd) {
        const wasOnRoute = sim.onRoute();
        both((h) => h.drive(cmd[0], cmd[1]));
        driver.active = true;
        if (wasOnRoute && !sim.onRoute()) leftRoute();
      } else if (driver.active) { both((h) => h.drive(0, 0)); driver.active = false; }
    }
    carry += elapsed * speed;
    const dt = sim.dt();
    const affordable = Math.max(1, Math.floor(STEP_BUDGET_MS / Math.max(perf.stepMs, 0.001)));
    let n = Math.min(800, Math.floor(carry / dt));
    // A replay stops exactly where its recording ends.
    const end = sim.replayEnd();
    if (end > 0) n = Math.min(n, end - sim.steps());
    if (n > affordable) { n = affordable; carry = 0; } else { carry -= n * dt; }
    if (n > 0) {
      const t0 = performance.now();
      try {
        both((h) => h.step(n));
      } catch (e) {
        playing = false;
        showError(e);
        return;
      }
      perf.stepMs = smooth(perf.stepMs, (performance.now() - t0) / n);
      if (end > 0 && sim.steps() >= end) replayFinished(end);
      keepGood(now);
    }
    render(now);
  } else if (now - perf.shown > 250) {
    // Paused: nothing moves, so nothing is redrawn but the readouts.
    render(now);
  }
}

// Pointer: drive, paint, inspect or pan, by tool; two fingers pinch to zoom
// and pan; the wheel zooms about the pointer. Pointer Events cover mouse,
// touch and pen.
let painting = false;
let panning = null;          // the last canvas point of a pan drag
const pointers = new Map();  // active pointers: id → canvas point
let pinch = null;            // { distance, mid } of the last two-finger frame
let dragStartedPlay = false; // whether the current drag set the run playing
const toolName = () => document.querySelector('input[name=tool]:checked').value;
const brush = () => Number($('brush').value);
function paintAt(e) {
  const [x, y] = toWorld(e);
  const name = toolName();
  try {
    both((h) => h.paint(TOOLS[name], x, y, brush()));
    views = null;
    remeasure();
    if (RESTARTS.has(name)) {
      playing = false;
      notice('Placing or removing a body restarted the run from the edited world (step 0).');
    }
  } catch (err) { showError(err); }
}
function notice(text) {
  $('notice').textContent = text;
  $('notice').hidden = false;
  announce(text);
  clearTimeout(notice.timer);
  notice.timer = setTimeout(() => { $('notice').hidden = true; }, 6000);
}
function select(e) {
  const [x, y] = toWorld(e);
  const i = sim.selectAt(x, y);
  announce(i >= 0 ? `Robot ${i + 1} selected: its forces are drawn on the world and listed in the inspector.` : 'No robot there: selection cleared.');
  readouts();
}
const twoFingers = () => {
  const [a, b] = [...pointers.values()];
  return { distance: Math.hypot(a[0] - b[0], a[1] - b[1]), mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
};
canvas.addEventListener('pointerdown', (e) => {
  canvas.focus();
  canvas.setPointerCapture(e.pointerId);
  pointers.set(e.pointerId, canvasPx(e));
  if (pointers.size === 2) {
    // A second finger: pinch and pan, nothing else.
    driver.release(); painting = false; panning = null;
    if (dragStartedPlay) { playing = false; dragStartedPlay = false; }
    pinch = twoFingers();
    return;
  }
  if (pointers.size > 2) return;
  const name = toolName();
  if (name === 'pan' || e.button === 1 || e.shiftKey) { panning = canvasPx(e); e.preventDefault(); return; }
  if (name === 'inspect') { select(e); render(); return; }
  if (name === 'drive') { driver.dragTo(e); dragStartedPlay = !playing; playing = true; return; }
  painting = true;
  paintAt(e);
  render();
});
canvas.addEventListener('pointermove', (e) => {
  if (!pointers.has(e.pointerId)) return;
  pointers.set(e.pointerId, canvasPx(e));
  if (pinch && pointers.size === 2) {
    const now = twoFingers();
    if (pinch.distance > 0) both((h) => h.zoomAt(now.mid[0], now.mid[1], now.distance / pinch.distance));
    both((h) => h.panBy(now.mid[0] - pinch.mid[0], now.mid[1] - pinch.mid[1]));
    pinch = now;
    render();
    return;
  }
  if (panning) {
    const p = canvasPx(e);
    both((h) => h.panBy(p[0] - panning[0], p[1] - panning[1]));
    panning = p;
    render();
    return;
  }
  const name = toolName();
  if (name === 'drive') { if (driver.target) driver.dragTo(e); return; }
  if (painting && (name === 'obstacle' || name === 'erase')) { paintAt(e); render(); }
});
const up = (e) => {
  pointers.delete(e.pointerId);
  if (pointers.size < 2) pinch = null;
  if (pointers.size === 0) { driver.release(); painting = false; panning = null; }
};
canvas.addEventListener('pointerup', up);
canvas.addEventListener('pointercancel', up);
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  const [px, py] = canvasPx(e);
  both((h) => h.zoomAt(px, py, Math.exp(-e.deltaY * 0.0015)));
  render();
}, { passive: false });
canvas.addEventListener('contextmenu', (e) => { if (toolName() === 'pan') e.preventDefault(); });
const zoomCentre = (factor) => { both((h) => h.zoomAt(canvas.width / 2, canvas.height / 2, factor)); render(); };
$('zoom-in').onclick = () => zoomCentre(1.5);
$('zoom-out').onclick = () => zoomCentre(1 / 1.5);
$('zoom-fit').onclick = () => { both((h) => h.resetView()); render(); };

// Files: upload by picker or drag-and-drop; download the world as PNG.
async function loadFile(file) {
  try {
    // A new world starts from the thesis defaults, as a bare bitmap does in `formica run`.
    adopt(Formica.fromBitmap(new Uint8Array(await file.arrayBuffer())), file.name);
    $('preset').value = CUSTOM;
    $('preset-params').disabled = true;
    announce(`Loaded ${file.name} with the thesis defaults.`);
  } catch (e) { showError(`${file.name}: ${e.message ?? e}`); }
}
$('upload-button').onclick = () => $('upload').click();
$('upload').onchange = (e) => { if (e.target.files[0]) loadFile(e.target.files[0]); e.target.value = ''; };
canvas.addEventListener('dragover', (e) => e.preventDefault());
canvas.addEventListener('drop', (e) => { e.preventDefault(); const f = e.dataTransfer.files[0]; if (f) loadFile(f); });
$('download').onclick = () => {
  try {
    download(new Blob([sim.worldPng()], { type: 'image/png' }), `${sim.name() || 'world'}.png`);
  } catch (e) { showError(e); }
};

// Run control.
function setPlaying(on) {
  playing = on;
  announce(playing ? 'Playing.' : 'Paused.');
  readouts();
}
$('play').onclick = () => setPlaying(!playing);
window.addEventListener('keydown', (e) => {
  const typing = e.target instanceof HTMLElement && e.target.closest('input, select, textarea, button');
  if (e.code === 'Space' && !typing) { e.preventDefault(); setPlaying(!playing); }
});
$('step').onclick = () => {
  playing = false;
  try { both((h) => h.step(1)); } catch (e) { showError(e); }
  render();
};
// Two ways back to step 0. Replay from the start: the start world and
// parameters with the whole recording armed (the drive, strokes and parameter
// changes come back at their times). Start over: the world as it is now,
// every stroke in it, under the parameters in force, with nothing recorded.
$('reset').onclick = () => {
  try { both((h) => h.rewind()); } catch (e) { showError(e); }
  views = null;
  remeasure();
  syncPanel(true);
  render();
  announce(sim.replaying()
    ? 'Back to step 0 with the recording armed: the drive, strokes and parameter changes replay at their times; a drag, a key or the stick takes over the drive.'
    : 'Back to step 0; there is no recording to replay.');
};
$('start-over').onclick = () => {
  try { both((h) => h.startOver()); } catch (e) { showError(e); }
  linkCheck = null; // the run is no longer the link's
  views = null;
  remeasure();
  syncPanel(true);
  render();
  announce('Started over at step 0 in the world as it is now, under the parameters in force, with nothing recorded.');
};
/** A drive just took the leader off its scripted route: say so, and how to go back. */
function leftRoute() {
  notice('The leader left its route and follows you now; Resume route takes it back to where it left the route.');
  $('resume-route').hidden = false;
}
$('resume-route').onclick = () => {
  try {
    // Resuming is a drive of its own: during a replay it takes the drive over.
    if (sim.replayingDrive()) { both((h) => h.takeOver()); linkCheck = null; }
    both((h) => { if (h.hasRoute()) h.resumeRoute(); });
    // No stop command is owed to a drag that ended before.
    driver.active = false;
    readouts();
    announce('The leader resumes its route, heading for the waypoint it was heading for when it left it.');
  } catch (e) { showError(e); }
};
$('speed').onchange = (e) => { speed = Number(e.target.value); };
$('brush').oninput = () => { $('brush-size').textContent = `${brush().toFixed(1)} m`; };
/** Shows `bits` in the overlay checkboxes and draws with them. */
function setOverlays(bits) {
  overlays = bits;
  for (const box of document.querySelectorAll('[data-overlay]')) box.checked = (bits & Number(box.dataset.overlay)) !== 0;
  render();
}
for (const box of document.querySelectorAll('[data-overlay]')) {
  box.onchange = () => {
    setOverlays([...document.querySelectorAll('[data-overlay]')].reduce((s, b) => s | (b.checked ? Number(b.dataset.overlay) : 0), 0));
  };
}

// Plots: CSV and PNG of the history; WebM of the world.
$('plots-csv').onclick = () => download(new Blob([sim.historyCsv()], { type: 'text/csv' }), `${sim.name() || 'run'}-history.csv`);
$('plots-png').onclick = () => { drawPlots(); $('plots').toBlob((b) => download(b, `${sim.name() || 'run'}-plots.png`), 'image/png'); };
const recorder = new Recorder(canvas);
$('record').disabled = !Recorder.supported();
$('record').onclick = async () => {
  try {
    if (!recorder.recording) {
      recorder.start();
      $('record').textContent = '■ Stop recording';
      announce('Recording the world as WebM.');
    } else {
      const blob = await recorder.stop();
      $('record').textContent = '● Record WebM';
      download(blob, `${sim.name() || 'world'}.webm`);
      announce(`Recording saved (${Math.round(blob.size / 1024)} KB).`);
    }
  } catch (e) { showError(e); }
};
$('preset-params').onclick = () => {
  try {
    sim.setParams(Formica.presetParams($('preset').value));
    linkCheck = null;
    remeasure();
    syncPanel(true);
    announce('The preset\'s parameters are back in force.');
  } catch (e) { showError(e); }
};
$('defaults').onclick = () => {
  try { sim.setParams(defaultParams()); remeasure(); rebuildParams(); $('error').hidden = true; announce('Thesis defaults in force.'); } catch (e) { showError(e); }
};
$('preset').onchange = (e) => {
  if (e.target.value === CUSTOM) return;
  playing = false; history.replaceState(null, '', `?preset=${e.target.value}${embed ? '&embed=1' : ''}`); loadPreset(e.target.value); };

// Share: the whole scenario and the drive so far, in the URL fragment.
$('copy-link').onclick = async () => {
  // The hash lets whoever opens the link check that the replay came out the same.
  // It carries what is shown: the overlays and the inspected robot.
  const inspected = sim.selected() >= 0 ? `&i=${sim.selected() + 1}` : '';
  const compared = other ? `&cmp=${other.trackingMode()}` : '';
  // The hashes say how the link's replay must end, so they are given only
  // when the link ends here (mid-replay it records inputs further on).
  const checks = sim.atRecordingEnd() ? `&h=${sim.hash()}&w=${sim.worldHash()}` : '';
  const url = `${location.origin}${location.pathname}${embed ? '?embed=1' : ''}#s=${sim.shareLink()}${checks}&o=${overlayNames(overlays)}${inspected}${compared}`;
  $('link').value = url;
  history.replaceState(null, '', url);
  try {
    await navigator.clipboard.writeText(url);
    announce('Link copied to the clipboard.');
  } catch {
    $('link').select();
    announce('Link ready in the box below: copy it from there.');
  }
};

// Compare: the run so far restarted twice from its start — as it was, and
// under another tracking mode — stepped and driven together.
function startCompare(mode) {
  const link = sim.shareLink();
  const b = Formica.compareFrom(link, mode);
  const a = Formica.fromLink(link);
  const label = $('figure').textContent;
  adopt(a, label);
  other = b;
  linkCheck = null;
  $('compare-box').hidden = false;
  $('label-a').hidden = false;
  $('compare').textContent = 'Stop comparing';
  fitCanvas();
  readouts();
  render();
  announce(`Comparing from the start: A under ${sim.trackingMode()}, B under ${mode}. Play replays the drive so far in both; then both follow you.`);
}
function stopCompare() {
  if (!other) return;
  other.free();
  other = null;
  $('compare-box').hidden = true;
  $('label-a').hidden = true;
  $('compare').textContent = 'Compare side by side';
  fitCanvas();
}
$('compare').onclick = () => {
  try {
    if (other) { stopCompare(); render(); announce('Comparison closed.'); } else startCompare($('compare-mode').value);
  } catch (e) { showError(e); }
};

/** Shows only the sections an embed asks for (`controls=`). */
function embedControls() {
  const asked = (query.get('controls') ?? 'run').split(',').map((c) => c.trim()).filter(Boolean);
  const unknown = asked.filter((c) => c !== 'none' && !SECTIONS.includes(c));
  for (const name of SECTIONS) {
    for (const el of document.querySelectorAll(`[data-section=${name}]`)) el.classList.toggle('off', !asked.includes(name));
  }
  return unknown;
}

/** Robot `n` (1-based, as links and the panel count) selected, if it exists. */
function inspectRobot(n, problems) {
  const i = Number(n) - 1;
  if (!Number.isInteger(i) || i < 0) { problems.push(`inspect=${n} is not a robot number`); return; }
  sim.select(i);
  if (sim.selected() !== i) problems.push(`there is no robot ${n} to inspect`);
}

async function boot() {
  wasm = await init();
  choices = paramChoices();
  for (const m of choices['tracking.mode'] ?? []) $('compare-mode').add(new Option(m, m));
  $('compare-mode').value = 'navigation';
  for (const p of presets()) $('preset').add(new Option(`${p.title} (${p.figure})`, p.name));
  $('preset').add(new Option('Custom world (an upload or a link)', CUSTOM));
  const fragment = new URLSearchParams(location.hash.slice(1));
  const hash = fragment.get('s') ?? '';
  loadPreset(query.get('preset') ?? DEFAULT_PRESET);
  if (hash) {
    try {
      adopt(Formica.fromLink(hash), 'shared link: press Play to replay the recorded drive');
      $('preset').value = CUSTOM;
      $('preset-params').disabled = true;
      const h = fragment.get('h');
      const w = fragment.get('w');
      const hex = (x) => Boolean(x) && /^[0-9a-f]{16}$/.test(x);
      if (hex(h)) linkCheck = { hash: h, world: hex(w) ? w : null, end: sim.replayEnd() };
    } catch (e) { showError(`This link cannot be opened: ${e.message ?? e}`); }
  }
  // What to show: the link's own choice, then the page address's, else the
  // defaults. What cannot be shown is said, and the rest of the page works:
  // overlay names that are no overlay, and sentences on everything else.
  let unknownOverlays = [];
  const problems = [];
  const cmp = fragment.get('cmp') ?? query.get('compare');
  if (cmp !== null) {
    try { startCompare(cmp); $('compare-mode').value = cmp; } catch (e) { problems.push(`compare: ${e.message ?? e}`); }
  }
  const shownOverlays = fragment.get('o') ?? query.get('overlays');
  if (shownOverlays === null) setOverlays(DEFAULT_OVERLAYS);
  else {
    const asked = parseOverlays(shownOverlays);
    unknownOverlays = asked.unknown;
    setOverlays(asked.bits);
  }
  const inspect = fragment.get('i') ?? query.get('inspect');
  if (inspect !== null) inspectRobot(inspect, problems);
  if (embed) problems.push(...embedControls().map((c) => `controls=${c} is not a section`));
  if (unknownOverlays.length) problems.unshift(`unknown overlay ${unknownOverlays.map((n) => `“${n}”`).join(', ')}`);
  if (problems.length) notice(`Ignored: ${problems.join('; ')}.`);
  window.addEventListener('resize', () => { fitCanvas(); render(); });
  requestAnimationFrame(frame);
  if (query.get('autoplay') === '1') setPlaying(true);
  readouts();
  // For tests and the curious: the handle and its typed-array views.
  window.formica = {
    get sim() { return sim; }, views: stateViews, get playing() { return playing; }, set playing(p) { playing = p; },
    get overlays() { return overlays; }, get other() { return other; },
    get lastGood() { return lastGood; },
  };
}

boot().catch(showError);
