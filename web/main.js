// Formica's page: wires the DOM to the wasm handle. All the model, the drawing
// and the share format live in Rust; this file only routes input and output,
// and the page's own state lives in state.js, changed through its transitions.

import init, { Formica, Tool, presets, defaultParams, paramChoices, paramHelp, lastPanic, registerLesson, setLanguage } from './pkg/formica_wasm.js';
import { Driver } from './input.js';
import { KeyCursor, ARROWS } from './keycursor.js';
import { buildParams } from './params.js';
import { scriptEditor, withExampleLaw } from './script_editor.js';
import { shapeEditor } from './shape_editor.js';
import { showInspection } from './inspector.js';
import { download, fitPlots, Recorder } from './plots.js';
import { DEFAULT_OVERLAYS, parseOverlays, overlayNames } from './overlays.js';
import { startLesson } from './lesson.js';
import { t, named, number, precise, language, applyTo } from './i18n.js';
import { describeFormation } from './describe.js';
import { saveLessonStep, registerLessonFiles } from './authoring.js';
import { ClassView, classAddress, typedCode } from './class_view.js';
import { FAR_BEHIND } from './class.js';
import { Surface, RENDERERS } from './surface.js';
import { Stepper } from './stepper.js';
import {
  page, moduleLoaded, adoptRun, dropRuns, beginCompare, endCompare, play, pause, changeSpeed, frameBegins,
  stepsThisFrame, viewsMoved, viewsBuilt, openedLink, leftLink, showOverlays, panelBuilt, panelSynced, goodKept,
  recoveryBegins, recoveryEnds, remeasure, measured, stepTimed, drawTimed, readoutsShown, fingers, hasFinger,
  fingerAt, fingerUp, beginPinch, pinchMoved, beginPan, panMoved, beginDrive, beginPaint, noticeTimed,
} from './state.js';

const $ = (id) => document.getElementById(id);
const canvas = $('world');
const ctx = canvas.getContext('2d');
const query = new URLSearchParams(location.search);
// The page in its language (i18n.js) before anything else shows.
applyTo(document);
const embed = query.get('embed') === '1';
if (embed) document.body.classList.add('embed');

// The page's tools: radio values to the module's Tool enum (Pan is the page's own).
const TOOLS = {
  drive: Tool.Drive, obstacle: Tool.Obstacle, erase: Tool.Erase, leader: Tool.Leader,
  robot: Tool.Robot, differential: Tool.Differential, remove: Tool.Remove, inspect: Tool.Inspect,
};
const RESTARTS = new Set(['leader', 'robot', 'differential', 'remove']);
// Sections an embed may show (`controls=run,plots`); an embed shows the run controls alone by default.
const SECTIONS = ['run', 'controls', 'tools', 'overlays', 'share', 'params', 'plots', 'inspector', 'view', 'compare', 'class'];
// The tables of the parameters that the Controller group shows, not the Parameters panel.
const CONTROL_TABLES = ['controller', 'safety', 'comms'];

const canvasB = $('world-b');
const ctxB = canvasB.getContext('2d');
// Each world's surface: WebGL2 for a big swarm (or when asked), the 2D canvas otherwise.
const surfaceA = new Surface(canvas, $('world-gl'));
const surfaceB = new Surface(canvasB, $('world-b-gl'));
/** What draws the worlds: 'auto', 'webgl' or 'canvas' (the `renderer` link parameter, the Overlays menu). */
let renderer = RENDERERS.includes(query.get('renderer')) ? query.get('renderer') : 'auto';
for (const s of [surfaceA, surfaceB]) s.onFail = (why) => notice(t('status.glFallback', { why }));
/** Where the run steps: in a worker for a big swarm (or when asked), on the page otherwise (the `step` link parameter, the Overlays menu). */
const stepper = new Stepper(query.get('step') ?? 'auto', (why) => notice(t('status.workerFallback', { why })));
/** Calls `f` on the main run and, while comparing, on the second. */
const both = (f) => { f(page.sim); if (page.other) f(page.other); };
const fpsText = () => (page.fps === null ? '…' : page.fps < 10 ? number(page.fps, 1) : String(Math.round(page.fps)));

function showError(e) {
  const text = e instanceof Error ? e.message : String(e);
  $('error-text').textContent = text;
  $('error').hidden = false;
  if (e instanceof WebAssembly.RuntimeError || broken(page.sim)) recover(e);
}

/** Whether a handle is dead: after a trap every call on it throws. */
function broken(h) {
  if (!h) return false;
  try { h.steps(); return false; } catch { return true; }
}

// The last good state of the run — its link and step — taken every second
// (less often on a large world) while it runs: a trap in the module (a Rust panic, which is a bug) leaves
// the handle unusable, and the page rebuilds the run from here instead of dying.
function keepGood(now) {
  if (now - page.lastGoodAt < page.goodEvery) return;
  const t0 = performance.now();
  let good = null;
  try { good = { link: page.sim.shareLink(), steps: page.sim.steps(), label: $('figure').textContent }; } catch { /* keep the older one */ }
  goodKept(now, good, performance.now() - t0);
}
function recover(e) {
  if (page.recovering || !page.lastGood) return;
  recoveryBegins();
  const good = page.lastGood;
  // The panic's own words, when the module kept them; the trap says only "unreachable".
  let why = e.message;
  try { why = lastPanic() ?? why; } catch { /* the module is beyond asking */ }
  try {
    dropRuns();
    const fresh = Formica.fromLink(good.link);
    fresh.step(good.steps);
    adopt(fresh, good.label);
    $('error-text').textContent = t('error.rebuilt', { why, step: good.steps });
    $('error').hidden = false;
    announce(t('status.rebuiltSaid'));
  } catch (again) {
    $('error-text').textContent = t('error.lost', { why, again: again.message ?? again });
  } finally {
    recoveryEnds();
  }
}

/** Says what just happened in the live region screen readers announce. */
function announce(text) { $('status').textContent = text; }
$('error-close').onclick = () => { $('error').hidden = true; };

/** Typed-array views over the handle's state, rebuilt when memory grows or the arrays move. */
function stateViews() {
  const layout = page.sim.layout();
  const buffer = page.wasm.memory.buffer;
  const { views } = page;
  if (views && views.buffer === buffer && views.layout.every((x, i) => x === layout[i]) && views.layout.length === layout.length) return views;
  const names = Formica.layoutNames();
  const out = { buffer, layout: Array.from(layout) };
  names.forEach((name, i) => {
    const [ptr, len] = [layout[2 * i], layout[2 * i + 1]];
    out[name] = i < 8 ? new Float32Array(buffer, ptr, len) : new Uint32Array(buffer, ptr, len);
  });
  viewsBuilt(out);
  return out;
}

/** Canvas pixels of a pointer event (the canvas is scaled by CSS and the device ratio). */
function canvasPx(event) {
  const r = canvas.getBoundingClientRect();
  return [(event.clientX - r.left) * canvas.width / r.width, (event.clientY - r.top) * canvas.height / r.height];
}
function toWorld(event) {
  const [px, py] = canvasPx(event);
  return Array.from(page.sim.toWorld(px, py));
}
// The arrow keys drive the leader, except on the focused world while
// another tool is chosen: there they move that tool's keyboard cursor.
const driver = new Driver(toWorld, (e) => !(e.target === canvas && toolName() !== 'drive'));
const keyCursor = new KeyCursor();

/**
 * In an embed, the height the plots get (CSS pixels) so that they share the
 * frame with the world: a third of it, within what their panels need.
 * Elsewhere, their own height.
 */
function embedPlotsHeight() {
  return embed ? Math.min(380, Math.max(240, window.innerHeight / 3)) : Infinity;
}

/**
 * The height the world may take: the window less the header — in an
 * embed, less every other part it shows (they stack under the world), so
 * that a frame of 900 × 900 shows the world, its controls and its plots
 * without scrolling.
 */
function worldRoom() {
  if (document.body.classList.contains('class-student')) return window.innerHeight - (canvas.getBoundingClientRect().top + window.scrollY) - 12;
  if (!embed) return window.innerHeight - 110;
  const shown = (el) => el.offsetParent !== null || el.getClientRects().length > 0;
  let others = 0;
  for (const section of document.querySelectorAll('#panel > section')) if (shown(section)) others += section.offsetHeight + 8;
  const plots = $('plots-box');
  // The plots' box: its title row and padding, and the height drawPlots gives its canvas.
  if (shown(plots)) others += plots.offsetHeight - $('plots').offsetHeight + embedPlotsHeight() + 10;
  return Math.max(240, window.innerHeight - 16 - others);
}

/** Sizes the canvas to the world's aspect, as large as the stage and the window allow. */
function fitCanvas() {
  const ratio = page.sim.worldHeight() / page.sim.worldWidth();
  const room = worldRoom();
  // On a phone the stage box dissolves into the column (display: contents): then the column's width counts.
  const avail = $('stage').clientWidth || document.querySelector('main').clientWidth - 16;
  // Comparing: two worlds side by side on a wide screen, one above the other on a narrow one.
  const side = page.other && avail >= 700;
  const cssWidth = Math.max(240, Math.min(side ? (avail - 12) / 2 : avail, room / ratio));
  // A student's world is one big touch area: the whole screen under the
  // class bar, the world fitted inside it.
  const shape = document.body.classList.contains('class-student') ? Math.max(240, room) / Math.max(240, avail) : ratio;
  const width = Math.min(2000, Math.round((shape === ratio ? cssWidth : avail) * (window.devicePixelRatio || 1)));
  for (const c of [canvas, canvasB]) {
    c.style.width = `${shape === ratio ? cssWidth : avail}px`;
    c.width = width;
    c.height = Math.round(width * shape);
  }
}

/** Shows what the scenario is about (its world file's opening comment), or nothing. */
function showAbout(text) {
  const paragraphs = (text ?? '').split('\n\n').filter(Boolean).map((words) => {
    const p = document.createElement('p');
    p.textContent = words;
    return p;
  });
  $('about-text').replaceChildren(...paragraphs);
  $('about').hidden = paragraphs.length === 0;
}

/**
 * Makes `handle` the page's run, shown under `label` and explained by
 * `about` ('' for a world of the user's own; left out, the same world as
 * before: a rebuilt or compared run); a comparison in progress ends.
 */
function adopt(handle, label, about) {
  // The comparison ends first: closing it refits the canvas to the old run's world.
  stopCompare();
  adoptRun(handle);
  fitCanvas();
  rebuildParams();
  $('figure').textContent = label ?? '';
  if (about !== undefined) showAbout(about);
  $('error').hidden = true;
  render();
  keepGood(performance.now());
}

// The Controller group's two editors of their own (script_editor.js,
// shape_editor.js), made again with the panel; the loop tells them what the
// run does (a law that failed, the robot count).
const makeLawEditor = scriptEditor((text) => Formica.checkLaw(text));
const makeShapeEditor = shapeEditor(() => page.sim);
let lawEditor = null;
let shapeView = null;
// The lesson being played (`?lesson=`), if one is (lesson.js).
let lesson = null;
// The class this page is in (class_view.js), or null.
let room = null;

/** The page in a class: the room's runs become the page's, and its drive the room's. */
function classView() {
  return new ClassView({
    open: (link, label) => {
      adopt(Formica.fromLink(link), label, '');
      showPresetMenu(CUSTOM);
      return page.sim;
    },
    sim: () => page.sim,
    notice,
    showError,
    refit: () => { fitCanvas(); render(); },
    resetPanel: () => syncPanel(true),
  });
}
$('class-start').onclick = () => {
  if (room?.active()) return;
  try {
    // The room starts from the world as it is now, with nothing recorded:
    // the teacher's drive so far is not the class's.
    page.sim.startOver();
    pause();
    room = classView();
    room.create(page.sim.shareLink());
  } catch (e) { showError(e); }
};
$('class-join').onclick = () => {
  const typed = typedCode($('class-code-input').value);
  if (typed.why) showError(typed.why); else location.assign(classAddress(typed.code, 'student'));
};
$('class-code-input').addEventListener('keydown', (e) => { if (e.key === 'Enter') $('class-join').click(); });

function rebuildParams() {
  const current = page.sim.params();
  const controls = Object.fromEntries(CONTROL_TABLES.map((table) => [table, $('controls')]));
  const editors = {
    'controller.source': (ctx) => { lawEditor = makeLawEditor(ctx); return lawEditor; },
    'controller.shape': (ctx) => { shapeView = makeShapeEditor(ctx); return shapeView; },
  };
  const refresh = buildParams($('params'), current, page.choices, () => page.sim.params(), (asked) => {
    // Choosing the script law without a law to run runs the example law.
    const params = withExampleLaw(asked);
    // In a class the room applies every change, at a step it stamps.
    if (room?.active()) { room.client.params(params); return; }
    page.sim.setParams(params);
    if (page.other) {
      // The second run takes every edit but keeps its own tracking mode,
      // controller and safety filter.
      const theirs = page.other.params();
      const mine = JSON.parse(JSON.stringify(params));
      mine.tracking.mode = theirs.tracking.mode;
      mine.controller.kind = theirs.controller.kind;
      mine.safety.filter = theirs.safety.filter;
      page.other.setParams(mine);
    }
    leftLink(); // the run is no longer the link's
    remeasure();
    syncPanel();
  }, { elsewhere: controls, editors, help: page.help });
  panelBuilt(refresh, current);
  showPresetMenu($('preset').value);
  lesson?.lock();
}

/**
 * Shows the core's parameters in the panel if they changed (an edit, a
 * replay). `reset`: after a reset, every field shows the core and every
 * refused value is dropped — even when the core itself did not change,
 * since what it refused was never in force.
 */
function syncPanel(reset = false) {
  const now = page.sim.params();
  const text = JSON.stringify(now);
  if (text === page.panelShows && !reset) return;
  panelSynced(now, text);
  page.refreshPanel(now, reset);
}

// The preset a page without `?preset=` (or with an unknown one) opens.
const DEFAULT_PRESET = 'test11';
// The scenario menu's entry for a world that is no preset: an upload or a link.
const CUSTOM = 'custom';

/** A preset's menu title in the page's language (the core's English for a preset the catalogue lacks). */
const presetTitle = (p) => t(`preset.${p.name}`, {}, p.title);
/** A preset's figure: the thesis' numbering as it is, or the catalogue's "beyond the thesis". */
const presetFigure = (p) => (p.figure === 'beyond the thesis' ? t('preset.beyond') : p.figure);

/** Shows `name` in the scenario menu; only a preset has parameters to reset to. */
function showPresetMenu(name) {
  $('preset').value = name;
  $('preset-params').disabled = name === CUSTOM;
}

function loadPreset(name) {
  let p = presets().find((q) => q.name === name);
  const unknown = !p;
  if (unknown) p = presets().find((q) => q.name === DEFAULT_PRESET);
  try {
    adopt(Formica.fromPreset(p.name), `${presetFigure(p)} · ${presetTitle(p)}`, p.about);
    showPresetMenu(p.name);
  } catch (e) { showError(e); }
  if (unknown) showError(t('preset.unknown', { name, title: presetTitle(p) }));
}

/**
 * Stops the play loop when the run has stopped stepping — a control law that
 * failed on a robot, or a step over a bound — and says why; the script
 * editor shows a law's failure at its line. True when it has stopped.
 */
function stopIfHalted() {
  const halt = page.sim.halted();
  lawEditor?.showHalt(halt);
  if (!halt) return false;
  pause();
  const where = halt.line != null ? `${t('halt.line', { line: halt.line })}${halt.column != null ? t('halt.column', { column: halt.column }) : ''}` : '';
  // The law's own message is the core's, in English.
  notice(halt.robot != null
    ? t('halt.robot', { n: halt.robot + 1, where, why: halt.message })
    : t('halt.run', { why: halt.message }));
  return true;
}

function readouts() {
  syncPanel();
  lesson?.refresh();
  lawEditor?.showHalt(page.sim.halted());
  shapeView?.tick();
  $('r-time').textContent = `${number(page.sim.time(), 2)} s`;
  $('r-step').textContent = String(page.sim.steps());
  measuredReadouts();
  $('r-track').textContent = String(page.sim.trackingCount());
  $('r-safety').textContent = safetyText(page.sim);
  $('comms-note').hidden = !$('show-comms').checked || page.sim.heardLines(1).length > 0;
  $('r-hash').textContent = page.sim.hash();
  room?.showClock();
  $('r-world').textContent = page.sim.worldHash();
  $('replay-note').hidden = !page.sim.replayingDrive();
  $('resume-route').hidden = !(page.sim.hasRoute() && !page.sim.onRoute());
  $('play').textContent = page.playing ? t('run.pause') : t('run.play');
  $('zoom-level').textContent = `×${number(page.sim.zoom(), page.sim.zoom() < 10 ? 1 : 0)}`;
  if (page.other) {
    const says = (h) => t('compare.run', { mode: named('choice', h.trackingMode()), goal: h.inGoal(), tracking: h.trackingCount(), controls: controlsOf(h) });
    $('label-a').textContent = `A: ${says(page.sim)}`;
    $('label-b').textContent = `B: ${says(page.other)} · ${number(page.other.time(), 1)} s`;
  }
  try { showInspection($('inspector'), page.sim.inspection()); } catch (e) { showError(e); }
  drawPlots();
}

/** A run's controller and safety filter, as the compare labels name them. */
function controlsOf(h) {
  const p = h.params();
  return p.safety.filter === 'none' ? named('choice', p.controller.kind) : `${named('choice', p.controller.kind)} + ${named('choice', p.safety.filter)}`;
}

/**
 * The safety filter's readout: off, or the robot-steps whose force it changed
 * and those whose constraints it could not all meet, with the minimum
 * separation beside them (what the filter is for).
 */
function safetyText(h) {
  const filter = h.params().safety.filter;
  if (filter === 'none') return t('safety.off');
  const [interventions, infeasible] = h.safetyCounts();
  return t('safety.counts', { filter: named('choice', filter), interventions, infeasible, sep: $('r-sep').dataset.value ?? '—' });
}

// The comms overlay, drawn over the core's picture: a thin line from each
// robot to every neighbour it heard in the last step, to where it heard it.
// A swarm draws at most COMMS_CAP lines (robot by robot from the first); with
// a robot inspected, only its own lines and its neighbours'.
const COMMS_CAP = 4000;
const COMMS_ALPHA = 0.7;
function drawComms(h, context) {
  const lines = h.heardLines(COMMS_CAP);
  if (!lines.length) return;
  // The camera is affine: three points give it.
  const [ox, oy] = h.toCanvas(0, 0);
  const [ax, ay] = h.toCanvas(1, 0);
  const [bx, by] = h.toCanvas(0, 1);
  const at = (x, y) => [ox + (ax - ox) * x + (bx - ox) * y, oy + (ay - oy) * x + (by - oy) * y];
  context.save();
  context.strokeStyle = getComputedStyle(document.documentElement).getPropertyValue('--comms').trim() || '#eb6e00';
  // Thin and see-through: the lines lie over the bodies and the links.
  context.globalAlpha = COMMS_ALPHA;
  context.lineWidth = 1.25;
  context.beginPath();
  for (let k = 0; k < lines.length; k += 4) {
    const [x0, y0] = at(lines[k], lines[k + 1]);
    const [x1, y1] = at(lines[k + 2], lines[k + 3]);
    context.moveTo(x0, y0);
    context.lineTo(x1, y1);
  }
  context.stroke();
  context.restore();
}

// The energy and the minimum separation cost several steps each on a swarm
// (its pairs in reach, the bump's quadrature): beyond SCALE_BODIES they are
// worked out at most once a second, and say which step they are of when the
// run has moved on since. The handle keeps them per state, so a paused page
// works nothing out again.
const SCALE_BODIES = 1000;
const SCALE_READOUT_MS = 1000;
function measuredReadouts() {
  const now = performance.now();
  const step = page.sim.steps();
  const fromWorker = stepper.tookLast(page.sim) ? stepper.measures : null;
  if (fromWorker) {
    // The worker worked them out on its copy (see advanceInWorker).
    if (fromWorker.step !== page.measuredStep) {
      measured(now, fromWorker.step);
      $('r-energy').dataset.value = precise(fromWorker.energy, 5);
      $('r-sep').dataset.value = Number.isFinite(fromWorker.separation) ? `${number(fromWorker.separation, 2)} m` : '—';
    }
  } else if (stateViews().center.length / 2 <= SCALE_BODIES || now - page.measuredAt >= SCALE_READOUT_MS) {
    measured(now, step);
    $('r-energy').dataset.value = precise(page.sim.energy(), 5);
    const sep = page.sim.minSeparation();
    $('r-sep').dataset.value = Number.isFinite(sep) ? `${number(sep, 2)} m` : '—';
  }
  const of = page.measuredStep === step ? '' : t('readout.atStep', { step: page.measuredStep });
  $('r-energy').textContent = $('r-energy').dataset.value + of;
  $('r-sep').textContent = $('r-sep').dataset.value + of;
}

// The plots' titles and legends in the page's language (the core draws them).
const PLOT_WORDS = Object.fromEntries(['energy', 'total', 'kinetic', 'potential', 'largest', 'mean', 'smallest', 'distance', 'distance_per_robot', 'separation', 'tracking', 'time', 'waiting']
  .map((w) => [w, t(`plot.${w}`)]).concat([['robot', t('plot.robot', { n: '{n}' })], ['inspected', t('plot.inspected', { n: '{n}' })],
    // The axes' numbers take the language's decimal mark.
    ['decimal', number(1.5, 1).replace(/\d/g, '')]]));

/** The live plots, when their panel shows. */
function drawPlots() {
  const plots = $('plots');
  if (plots.offsetParent === null) return;
  fitPlots(plots, embedPlotsHeight());
  try { page.sim.drawPlots(plots, PLOT_WORDS); } catch (e) { showError(e); }
}

function render(now) {
  const t0 = performance.now();
  try {
    surfaceA.draw(page.sim, page.overlays, renderer);
    if (page.other) surfaceB.draw(page.other, page.overlays, renderer);
    if ($('show-comms').checked) { drawComms(page.sim, ctx); if (page.other) drawComms(page.other, ctxB); }
    room?.ring(ctx, stateViews());
  } catch (e) { showError(e); }
  drawTimed(performance.now() - t0);
  // Readouts and the overlay four times a second: they are for reading, and
  // a swarm's minimum separation is not free either.
  if (now === undefined || now - page.shownAt > 250) {
    readoutsShown(now);
    readouts();
    $('perf').textContent = t('readout.perf', { step: number(page.stepMs, 2), draw: number(page.drawMs, 1), fps: fpsText() })
      + (surfaceA.drawn === 'webgl' ? (surfaceA.software ? ' · WebGL2 (software)' : ' · WebGL2') : '')
      + (stepper.tookLast(page.sim) ? ` · ${t('readout.inWorker')}` : '');
  }
}

/** Pauses at the end of a replayed recording and says whether it came out as recorded. */
function replayFinished(end) {
  pause();
  // The run ends where the recording does: no step is taken to settle it.
  stepper.left = null;
  announce(verdict(end, page.sim.hash(), page.sim.worldHash(), page.linkCheck));
  readouts();
}

/** What a replay that ended at step `end` says about itself against the link's hashes. */
function verdict(end, hash, world, check) {
  if (!check || check.end !== end) return t('replay.done', { end, hash, world });
  const trajectory = hash === check.hash;
  const says = (what, mine, theirs) => t(mine === theirs ? 'replay.matches' : 'replay.differs', { what: t(`replay.${what}`), mine, theirs });
  if (check.world === null) {
    return t('replay.noWorld', { end, trajectory: says('trajectory', hash, check.hash), world });
  }
  if (trajectory && world === check.world) {
    return t('replay.same', { end, hash, world });
  }
  return t('replay.notSame', { end, trajectory: says('trajectory', hash, check.hash), world: says('world', world, check.world) });
}

function frame(now) {
  requestAnimationFrame(frame);
  if (!page.sim) return;
  try { advance(now); } catch (e) { pause(); showError(e); }
}

/** One frame's work: drive, step as the clock allows, draw. */
function advance(now) {
  if (room?.active()) { followRoom(now); return; }
  // Simulated time owed is capped a frame; the frame rate is counted uncapped.
  const elapsed = frameBegins(now);
  const marker = driver.target ?? keyCursor.at;
  if (marker) page.sim.setDragTarget(marker[0], marker[1]); else page.sim.clearDragTarget();
  if (page.playing && stepsInWorker()) {
    advanceInWorker(now, elapsed);
    render(now);
  } else if (page.playing) {
    driveThisFrame((name, ...args) => both((h) => h[name](...args)));
    // A replay stops exactly where its recording ends.
    const end = page.sim.replayEnd();
    const n = stepsThisFrame(elapsed, page.sim.dt(), end > 0 ? end - page.sim.steps() : Infinity);
    if (n > 0) {
      const t0 = performance.now();
      try {
        both((h) => h.step(n));
      } catch (e) {
        pause();
        showError(e);
        return;
      }
      stepTimed((performance.now() - t0) / n);
      afterSteps(now, end);
    }
    render(now);
  } else {
    if (stepper.tookLast(page.sim)) settle();
    // Paused: nothing moves, so nothing is redrawn but the readouts.
    if (now - page.shownAt > 250) render(now);
  }
}

/**
 * Drives the leader as the pointer, keys or pad ask this frame, through
 * `input(method, ...arguments)`, which applies it to the run (and records it).
 */
function driveThisFrame(input) {
  const v = stateViews();
  const cmd = driver.command([v.center[0], v.center[1]], page.leaderSpeed);
  // Any input during a replay takes the drive over: the recorded drive is
  // cut here (recorded strokes and parameter changes still come).
  if (cmd && page.sim.replayingDrive()) {
    input('takeOver');
    leftLink();
    announce(t('status.tookOver'));
  }
  if (page.sim.replayingDrive()) return;
  if (cmd) {
    const wasOnRoute = page.sim.onRoute();
    input('drive', cmd[0], cmd[1]);
    driver.active = true;
    if (wasOnRoute && !page.sim.onRoute()) leftRoute();
  } else if (driver.active) { input('drive', 0, 0); driver.active = false; }
}

/**
 * What follows steps, taken here or by the worker: the end of a replay
 * (`end`, the step it ends at as known before the steps), a halt, a kept
 * good state.
 */
function afterSteps(now, end) {
  if (end > 0 && page.sim.steps() >= end) replayFinished(end);
  stopIfHalted();
  keepGood(now);
}

/**
 * Whether this frame's steps go to the step worker. Not while the page
 * reads what only a step it took itself leaves (the inspector's forces, who
 * heard whom), nor with a second run or a lesson beside it.
 */
function stepsInWorker() {
  return stepper.wanted(page.sim.robotCount()) && !page.other && !lesson
    && page.sim.selected() < 0 && !$('show-comms').checked;
}

/** Simulated seconds owed while the worker stepped the last batch. */
let owedInWorker = 0;

/**
 * One frame with the worker: the batch it finished is taken on, and the
 * next is asked for with the drive this frame records. Input and drawing
 * go on while a batch is stepped.
 */
function advanceInWorker(now, elapsed) {
  owedInWorker += elapsed;
  const ended = page.sim.replayEnd();
  const back = stepper.takeBack(page.sim);
  if (back) {
    stepTimed(back.msPerStep);
    afterSteps(now, ended);
  }
  if (!page.playing || stepper.busy || !stepper.seed(page.sim, language())) return;
  const inputs = [];
  driveThisFrame((name, ...args) => { page.sim[name](...args); inputs.push([name, ...args]); });
  const end = page.sim.replayEnd();
  const n = stepsThisFrame(owedInWorker, page.sim.dt(), end > 0 ? end - page.sim.steps() : Infinity);
  owedInWorker = 0;
  // The energy and separation of the state reached, as often as the page
  // would work them out itself.
  const measure = page.sim.robotCount() < SCALE_BODIES || !stepper.measures || now - stepper.measures.at >= SCALE_READOUT_MS;
  // Inputs recorded at this step go with the batch, even a batch of none.
  if (n > 0 || inputs.length) stepper.ask(page.sim, inputs, n, measure);
}

/**
 * Paused after steps the worker took: the page takes one step itself, so
 * what only a step leaves (the inspector's forces, who heard whom) is there
 * to read — except at a halt (and at a replay's end, see replayFinished),
 * where no step is taken.
 */
function settle() {
  stepper.left = null;
  stepper.drop();
  if (page.sim.halted()) return;
  try { page.sim.step(1); } catch (e) { showError(e); }
  render();
}

/**
 * One frame in a class: the page's drive goes to the room (never to the run
 * itself: the room stamps it with the step every client applies it at), and
 * the run steps as far as the room has confirmed.
 */
function followRoom(now) {
  frameBegins(now);
  const marker = driver.target ?? keyCursor.at;
  if (marker) page.sim.setDragTarget(marker[0], marker[1]); else page.sim.clearDragTarget();
  const own = room.client.ownBody();
  if (own !== null && room.client.drives()) {
    const v = stateViews();
    room.client.drive(driver.command([v.center[2 * own], v.center[2 * own + 1]], page.leaderSpeed), now);
  }
  const t0 = performance.now();
  const n = room.client.catchUp();
  if (n > 0) {
    stepTimed((performance.now() - t0) / n);
    // A run that halts (a law that failed, a bound) halts on every page alike: say why.
    stopIfHalted();
  }
  // Far behind the room (a join, a reload), the frame's time goes to
  // catching up: the world is drawn four times a second until then.
  if (room.client.behind() <= FAR_BEHIND || now - page.shownAt > 250) render(now);
}

/** True, with a notice, when the page is in a class: the room runs the world, not this page. */
function classLocked() {
  if (!room?.active()) return false;
  notice(t('class.locked'));
  return true;
}

// Pointer: drive, paint, inspect or pan, by tool; two fingers pinch to zoom
// and pan; the wheel zooms about the pointer. Pointer Events cover mouse,
// touch and pen.
const toolName = () => document.querySelector('input[name=tool]:checked').value;
const brush = () => Number($('brush').value);
function paintAt(e) {
  const [x, y] = toWorld(e);
  paintAtWorld(x, y);
}
/** Uses the chosen painting or placing tool at world point (x, y). */
function paintAtWorld(x, y) {
  const name = toolName();
  if (room?.active()) {
    if (name === 'obstacle' || name === 'erase') room.client.paint(x, y, brush(), name === 'obstacle');
    else notice(t('class.paintOnly'));
    return;
  }
  try {
    both((h) => h.paint(TOOLS[name], x, y, brush()));
    viewsMoved();
    remeasure();
    if (RESTARTS.has(name)) {
      pause();
      notice(t('status.restarted'));
    }
  } catch (err) { showError(err); }
}
function notice(text) {
  $('notice').textContent = text;
  $('notice').hidden = false;
  announce(text);
  noticeTimed(setTimeout(() => { $('notice').hidden = true; }, 6000));
}
function select(e) {
  const [x, y] = toWorld(e);
  selectAtWorld(x, y);
}
/** Selects the robot at world point (x, y) for the inspector, and says which. */
function selectAtWorld(x, y) {
  const i = page.sim.selectAt(x, y);
  announceSelection(i);
}
function announceSelection(i) {
  announce(i >= 0 ? t('status.selected', { n: i + 1 }) : t('status.unselected'));
  readouts();
}

// The canvas tools from the keyboard (keycursor.js): on the focused world,
// with a tool other than Drive, the arrow keys move a cursor (Shift: farther)
// and Enter uses the tool there; the Pan tool's arrows pan; [ and ] step the
// inspector through the robots with any tool; Escape hides the cursor.
const PAN_KEY_PX = 40;
/** A tool's name as its radio button says it, in the page's language. */
const toolLabel = (name) => document.querySelector(`input[name=tool][value=${name}]`)?.closest('label')?.textContent.trim() ?? name;
canvas.addEventListener('keydown', (e) => {
  const name = toolName();
  if (e.key === '[' || e.key === ']') {
    e.preventDefault();
    const n = page.sim.robotCount();
    if (n === 0) return;
    const now = page.sim.selected();
    const next = now < 0 ? (e.key === ']' ? 0 : n - 1) : (now + (e.key === ']' ? 1 : n - 1)) % n;
    page.sim.select(next);
    announceSelection(page.sim.selected());
    render();
    return;
  }
  if (name === 'drive') return;
  const dir = ARROWS[e.code];
  if (dir && !e.altKey && !e.ctrlKey && !e.metaKey) {
    e.preventDefault();
    if (name === 'pan') {
      both((h) => h.panBy(-dir[0] * PAN_KEY_PX, dir[1] * PAN_KEY_PX));
    } else {
      const first = keyCursor.at === null;
      const v = stateViews();
      const [x, y] = keyCursor.move(dir, e.shiftKey, [v.center[0], v.center[1]], page.sim.worldWidth(), page.sim.worldHeight());
      if (first) announce(t('keys.cursor', { x: number(x, 1), y: number(y, 1), tool: toolLabel(name) }));
      page.sim.setDragTarget(x, y);
    }
    render();
    return;
  }
  if (e.key === 'Enter' && keyCursor.at && name !== 'pan') {
    e.preventDefault();
    const [x, y] = keyCursor.at;
    if (name === 'inspect') selectAtWorld(x, y);
    else {
      paintAtWorld(x, y);
      announce(t('keys.used', { x: number(x, 1), y: number(y, 1), tool: toolLabel(name) }));
    }
    render();
    return;
  }
  if (e.key === 'Escape' && keyCursor.at) { keyCursor.hide(); render(); }
});
canvas.addEventListener('blur', () => { keyCursor.hide(); });
for (const radio of document.querySelectorAll('input[name=tool]')) radio.addEventListener('change', () => keyCursor.hide());

canvas.addEventListener('pointerdown', (e) => {
  canvas.focus();
  canvas.setPointerCapture(e.pointerId);
  fingerAt(e.pointerId, canvasPx(e));
  if (fingers() === 2) {
    // A second finger: pinch and pan, nothing else.
    driver.release();
    beginPinch();
    return;
  }
  if (fingers() > 2) return;
  const name = toolName();
  if (name === 'pan' || e.button === 1 || e.shiftKey) { beginPan(canvasPx(e)); e.preventDefault(); return; }
  if (name === 'inspect') { select(e); render(); return; }
  if (name === 'drive') { driver.dragTo(e); beginDrive(); return; }
  beginPaint();
  paintAt(e);
  render();
});
canvas.addEventListener('pointermove', (e) => {
  if (!hasFinger(e.pointerId)) return;
  fingerAt(e.pointerId, canvasPx(e));
  if (page.pinch && fingers() === 2) {
    const [pinch, now] = pinchMoved();
    if (pinch.distance > 0) both((h) => h.zoomAt(now.mid[0], now.mid[1], now.distance / pinch.distance));
    both((h) => h.panBy(now.mid[0] - pinch.mid[0], now.mid[1] - pinch.mid[1]));
    render();
    return;
  }
  if (page.panning) {
    const p = canvasPx(e);
    const last = panMoved(p);
    both((h) => h.panBy(p[0] - last[0], p[1] - last[1]));
    render();
    return;
  }
  const name = toolName();
  if (name === 'drive') { if (driver.target) { driver.dragTo(e); stepper.inputHandled(); } return; }
  if (page.painting && (name === 'obstacle' || name === 'erase')) { paintAt(e); render(); }
});
const up = (e) => {
  if (fingerUp(e.pointerId) === 0) driver.release();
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

// Files: upload by picker or drag-and-drop; download the world as PNG. A
// dropped .md is a lesson file (with its translations, if dropped with it).
async function loadFile(file, all = [file]) {
  if (classLocked()) return;
  if (file.name.toLowerCase().endsWith('.md')) { openLessonFiles(all); return; }
  try {
    // A new world starts from the thesis defaults, as a bare bitmap does in `formica run`.
    adopt(Formica.fromBitmap(new Uint8Array(await file.arrayBuffer())), file.name, '');
    showPresetMenu(CUSTOM);
    announce(t('status.loaded', { file: file.name }));
  } catch (e) { showError(`${file.name}: ${e.message ?? e}`); }
}
$('upload-button').onclick = () => $('upload').click();
$('upload').onchange = (e) => { if (e.target.files[0]) loadFile(e.target.files[0]); e.target.value = ''; };
canvas.addEventListener('dragover', (e) => e.preventDefault());
canvas.addEventListener('drop', (e) => { e.preventDefault(); const f = e.dataTransfer.files[0]; if (f) loadFile(f, e.dataTransfer.files); });
$('download').onclick = () => {
  try {
    download(new Blob([page.sim.worldPng()], { type: 'image/png' }), `${page.sim.name() || 'world'}.png`);
  } catch (e) { showError(e); }
};

// Run control.
/** Plays or pauses, and says so. */
function setPlaying(on) {
  if (room?.active()) {
    // The teacher's Play and Pause are the room's; nobody else's are anything.
    if (room.client.role === 'teacher') room.client.setPaused(!room.client.paused);
    return;
  }
  if (on) play(); else pause();
  announce(on ? t('status.playing') : t('status.paused'));
  readouts();
}
$('play').onclick = () => setPlaying(!page.playing);
$('fullscreen').onclick = () => {
  if (document.fullscreenElement) document.exitFullscreen();
  else $('stage').requestFullscreen?.().catch((e) => notice(t('status.fullscreen', { why: e.message ?? e })));
};
document.addEventListener('fullscreenchange', () => { fitCanvas(); render(); });
$('describe').onclick = () => {
  $('description').textContent = describeFormation(page.sim, stateViews().center);
};
window.addEventListener('keydown', (e) => {
  const typing = e.target instanceof Element && e.target.closest('input, select, textarea, button, [data-own-keys]');
  if (e.code === 'Space' && !typing) { e.preventDefault(); setPlaying(!page.playing); }
});
$('step').onclick = () => {
  if (classLocked()) return;
  pause();
  try { both((h) => h.step(1)); stopIfHalted(); } catch (e) { showError(e); }
  render();
};
// Two ways back to step 0. Replay from the start: the start world and
// parameters with the whole recording armed (the drive, strokes and parameter
// changes come back at their times). Start over: the world as it is now,
// every stroke in it, under the parameters in force, with nothing recorded.
$('reset').onclick = () => {
  if (classLocked()) return;
  try { both((h) => h.rewind()); } catch (e) { showError(e); }
  viewsMoved();
  remeasure();
  syncPanel(true);
  render();
  announce(page.sim.replaying() ? t('status.rewound') : t('status.rewoundBare'));
};
$('start-over').onclick = () => {
  if (classLocked()) return;
  try { both((h) => h.startOver()); } catch (e) { showError(e); }
  leftLink(); // the run is no longer the link's
  viewsMoved();
  remeasure();
  syncPanel(true);
  render();
  announce(t('status.startedOver'));
};
/** A drive just took the leader off its scripted route: say so, and how to go back. */
function leftRoute() {
  notice(t('status.leftRoute'));
  $('resume-route').hidden = false;
}
$('resume-route').onclick = () => {
  if (classLocked()) return;
  try {
    // Resuming is a drive of its own: during a replay it takes the drive over.
    if (page.sim.replayingDrive()) { both((h) => h.takeOver()); leftLink(); }
    both((h) => { if (h.hasRoute()) h.resumeRoute(); });
    // No stop command is owed to a drag that ended before.
    driver.active = false;
    readouts();
    announce(t('status.resumed'));
  } catch (e) { showError(e); }
};
$('speed').onchange = (e) => { changeSpeed(Number(e.target.value)); };
$('brush').oninput = () => { $('brush-size').textContent = `${number(brush(), 1)} m`; };
/** Shows `bits` in the overlay checkboxes and draws with them. */
function setOverlays(bits) {
  showOverlays(bits);
  for (const box of document.querySelectorAll('[data-overlay]')) box.checked = (bits & Number(box.dataset.overlay)) !== 0;
  render();
}
for (const box of document.querySelectorAll('[data-overlay]')) {
  box.onchange = () => {
    setOverlays([...document.querySelectorAll('[data-overlay]')].reduce((s, b) => s | (b.checked ? Number(b.dataset.overlay) : 0), 0));
  };
}

$('stepper').value = stepper.choice;
$('stepper').onchange = () => { stepper.choice = $('stepper').value; };
$('renderer').value = renderer;
$('renderer').onchange = () => { renderer = $('renderer').value; render(); };
// The comms overlay is the page's own (drawComms draws it over the core's picture).
$('show-comms').onchange = () => { render(); readouts(); };

// Plots: CSV and PNG of the history; WebM of the world.
$('plots-csv').onclick = () => download(new Blob([page.sim.historyCsv()], { type: 'text/csv' }), `${page.sim.name() || 'run'}-history.csv`);
$('plots-png').onclick = () => { drawPlots(); $('plots').toBlob((b) => download(b, `${page.sim.name() || 'run'}-plots.png`), 'image/png'); };
const recorder = new Recorder(canvas);
$('record').disabled = !Recorder.supported();
$('record').onclick = async () => {
  try {
    if (!recorder.recording) {
      recorder.start();
      $('record').textContent = t('plots.stop');
      announce(t('status.recording'));
    } else {
      const blob = await recorder.stop();
      $('record').textContent = t('plots.record');
      download(blob, `${page.sim.name() || 'world'}.webm`);
      announce(t('status.recorded', { kb: Math.round(blob.size / 1024) }));
    }
  } catch (e) { showError(e); }
};
$('preset-params').onclick = () => {
  try {
    if (room?.active()) { room.client.params(Formica.presetParams($('preset').value)); return; }
    page.sim.setParams(Formica.presetParams($('preset').value));
    leftLink();
    remeasure();
    syncPanel(true);
    announce(t('status.presetParams'));
  } catch (e) { showError(e); }
};
$('defaults').onclick = () => {
  if (room?.active()) { room.client.params(defaultParams()); return; }
  try { page.sim.setParams(defaultParams()); remeasure(); rebuildParams(); $('error').hidden = true; announce(t('status.defaults')); } catch (e) { showError(e); }
};
$('preset').onchange = (e) => {
  if (e.target.value === CUSTOM || classLocked()) return;
  pause();
  history.replaceState(null, '', `?preset=${e.target.value}${embed ? '&embed=1' : ''}`);
  loadPreset(e.target.value);
};

// Share: the whole scenario and the drive so far, in the URL fragment.
$('copy-link').onclick = async () => {
  // The hash lets whoever opens the link check that the replay came out the same.
  // It carries what is shown: the overlays and the inspected robot.
  const inspected = page.sim.selected() >= 0 ? `&i=${page.sim.selected() + 1}` : '';
  const compared = page.other ? `&cmp=${page.other.trackingMode()}&cmpc=${page.other.params().controller.kind}&cmpf=${page.other.params().safety.filter}` : '';
  // The hashes say how the link's replay must end, so they are given only
  // when the link ends here (mid-replay it records inputs further on).
  const checks = page.sim.atRecordingEnd() ? `&h=${page.sim.hash()}&w=${page.sim.worldHash()}` : '';
  // A checkpoint: the link opens where the run is now, replayed to here.
  const at = $('link-at').checked && page.sim.steps() > 0 ? `&at=${page.sim.steps()}` : '';
  const url = `${location.origin}${location.pathname}${embed ? '?embed=1' : ''}#s=${page.sim.shareLink()}${checks}&o=${overlayNames(page.overlays)}${inspected}${compared}${at}`;
  $('link').value = url;
  history.replaceState(null, '', url);
  try {
    await navigator.clipboard.writeText(url);
    announce(t('share.copied'));
  } catch {
    $('link').select();
    announce(t('share.ready'));
  }
};

// A checkpoint (`&at=N` in a link): the run replayed to step N on opening,
// a chunk of steps a task so that the page stays alive and shows it going.
const AT_MOST_STEPS = 10_000_000;
const FAST_FORWARD_CHUNK = 500;
function checkpointStep(text, problems) {
  const n = Number(text);
  if (!Number.isInteger(n) || n < 0 || n > AT_MOST_STEPS) {
    problems.push(t('checkpoint.bad', { text, max: AT_MOST_STEPS }));
    return null;
  }
  return n;
}
async function fastForward(target) {
  pause();
  notice(t('checkpoint.going', { n: target }));
  while (page.sim.steps() < target) {
    const from = page.sim.steps();
    try { both((h) => h.step(Math.min(FAST_FORWARD_CHUNK, target - from))); } catch (e) { showError(e); return; }
    if (page.sim.steps() === from) break; // a halted run steps no further
    render();
    await new Promise((ok) => { setTimeout(ok, 0); });
  }
  stopIfHalted();
  viewsMoved();
  remeasure();
  render();
  notice(t('checkpoint.there', { n: page.sim.steps(), time: number(page.sim.time(), 1) }));
}

// Compare: the run so far restarted twice from its start — as it was, and
// under another tracking mode — stepped and driven together.
function startCompare(mode, kind = '', filter = '') {
  if (classLocked()) return;
  const link = page.sim.shareLink();
  const mine = page.sim.params();
  // An empty controller or filter: the first run's.
  const b = Formica.compareVariant(link, mode, kind || mine.controller.kind, filter || mine.safety.filter);
  const a = Formica.fromLink(link);
  const label = $('figure').textContent;
  adopt(a, label);
  beginCompare(b);
  $('compare-box').hidden = false;
  $('label-a').hidden = false;
  $('compare').textContent = t('compare.stop');
  fitCanvas();
  readouts();
  render();
  announce(t('compare.started', { a: `${named('choice', page.sim.trackingMode())} · ${controlsOf(page.sim)}`, b: `${named('choice', mode)} · ${controlsOf(b)}` }));
}
function stopCompare() {
  if (!page.other) return;
  endCompare();
  $('compare-box').hidden = true;
  $('label-a').hidden = true;
  $('compare').textContent = t('compare.start');
  fitCanvas();
}
$('compare').onclick = () => {
  try {
    if (page.other) { stopCompare(); render(); announce(t('compare.closed')); } else startCompare($('compare-mode').value, $('compare-controller').value, $('compare-filter').value);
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

/** Shows only the sections in `names` (every one for `null`): a lesson's step. */
function showSections(names) {
  for (const name of SECTIONS) {
    for (const el of document.querySelectorAll(`[data-section=${name}]`)) el.classList.toggle('off', names !== null && !names.includes(name));
  }
}

/** Opens the lesson `id` (built in, or registered), at `&step=` (from 1). */
function openLesson(id) {
  if (classLocked()) return;
  const step = Number.parseInt(query.get('step') ?? '1', 10);
  try {
    lesson = startLesson($('lesson'), id, Number.isInteger(step) ? step - 1 : 0, language(), {
      adopt, setOverlays, showSections, announce,
      select: (i) => { page.sim.select(i); render(); },
      pause: () => { if (page.playing) setPlaying(false); },
      sim: () => page.sim,
      link: () => page.sim.shareLink(),
    });
    showPresetMenu(CUSTOM);
  } catch (e) { showError(t('error.lesson', { why: e.message ?? e })); }
}

/** Registers a teacher's lesson file (and its translations) and plays it from its first step. */
async function openLessonFiles(files) {
  try {
    const id = await registerLessonFiles(files);
    query.delete('step');
    openLesson(id);
  } catch (e) { showError(t('error.lessonFile', { why: e.message ?? e })); }
}
$('open-lesson').onclick = () => $('open-lesson-file').click();
$('open-lesson-file').onchange = (e) => { if (e.target.files.length) openLessonFiles([...e.target.files]); e.target.value = ''; };
$('save-lesson').onclick = () => {
  try {
    saveLessonStep({
      // A lesson names the sections it shows; a class is no lesson's section.
      sim: () => page.sim, overlays: () => page.overlays, sections: SECTIONS.filter((name) => name !== 'class'), inLesson: () => lesson !== null,
      announce, showError,
    });
  } catch (e) { showError(e); }
};

/**
 * The lesson the page itself carries — the one file `formica lesson --html`
 * writes: the id of a built-in lesson, or a teacher's lesson registered from
 * its text. `null` for the served page.
 */
function carriedLesson() {
  const block = document.getElementById('formica-lesson');
  if (!block) return null;
  const carried = JSON.parse(block.textContent);
  return carried.text ? registerLesson(carried.text, carried.translations ?? {}) : carried.id;
}

/**
 * What the module is loaded from: its bytes when the page carries them as
 * base64 (the offline file, opened from file:, where nothing can be
 * fetched), else the glue's own address beside it.
 */
function moduleSource() {
  const block = document.getElementById('formica-wasm');
  if (!block) return undefined;
  const text = atob(block.textContent.trim());
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  return { module_or_path: bytes };
}

/** Robot `n` (1-based, as links and the panel count) selected, if it exists. */
function inspectRobot(n, problems) {
  const i = Number(n) - 1;
  if (!Number.isInteger(i) || i < 0) { problems.push(t('ignored.notRobot', { n })); return; }
  page.sim.select(i);
  if (page.sim.selected() !== i) problems.push(t('ignored.noRobot', { n }));
}

async function boot() {
  const wasm = await init(moduleSource());
  // The module's own messages (a link, a parameter, a paint refused) in the page's language.
  setLanguage(language());
  moduleLoaded(wasm, paramChoices(), paramHelp(language()));
  for (const m of page.choices['tracking.mode'] ?? []) $('compare-mode').add(new Option(named('choice', m), m));
  $('compare-mode').value = 'navigation';
  for (const k of page.choices['controller.kind'] ?? []) $('compare-controller').add(new Option(named('choice', k), k));
  for (const f of page.choices['safety.filter'] ?? []) $('compare-filter').add(new Option(named('choice', f), f));
  for (const p of presets()) $('preset').add(new Option(`${presetTitle(p)} (${presetFigure(p)})`, p.name));
  $('preset').add(new Option(t('preset.custom'), CUSTOM));
  const fragment = new URLSearchParams(location.hash.slice(1));
  const hash = fragment.get('s') ?? '';
  loadPreset(query.get('preset') ?? DEFAULT_PRESET);
  if (hash) {
    try {
      adopt(Formica.fromLink(hash), t('replay.sharedLabel'), '');
      showPresetMenu(CUSTOM);
      const h = fragment.get('h');
      const w = fragment.get('w');
      const hex = (x) => Boolean(x) && /^[0-9a-f]{16}$/.test(x);
      if (hex(h)) openedLink(Object.freeze({ hash: h, world: hex(w) ? w : null, end: page.sim.replayEnd() }));
    } catch (e) { showError(t('error.link', { why: e.message ?? e })); }
  }
  // What to show: the link's own choice, then the page address's, else the
  // defaults. What cannot be shown is said, and the rest of the page works:
  // overlay names that are no overlay, and sentences on everything else.
  let unknownOverlays = [];
  const problems = [];
  const cmp = fragment.get('cmp') ?? query.get('compare');
  if (cmp !== null) {
    const kind = fragment.get('cmpc') ?? '';
    const filter = fragment.get('cmpf') ?? '';
    try {
      startCompare(cmp, kind, filter);
      $('compare-mode').value = cmp;
      $('compare-controller').value = kind;
      $('compare-filter').value = filter;
    } catch (e) { problems.push(t('ignored.compare', { why: e.message ?? e })); }
  }
  const atText = hash ? fragment.get('at') : null;
  const at = atText === null ? null : checkpointStep(atText, problems);
  const shownOverlays = fragment.get('o') ?? query.get('overlays');
  if (shownOverlays === null) setOverlays(DEFAULT_OVERLAYS);
  else {
    const asked = parseOverlays(shownOverlays);
    unknownOverlays = asked.unknown;
    setOverlays(asked.bits);
  }
  const inspect = fragment.get('i') ?? query.get('inspect');
  if (inspect !== null) inspectRobot(inspect, problems);
  if (embed) problems.push(...embedControls().map((c) => t('ignored.section', { name: c })));
  if (unknownOverlays.length) problems.unshift(t('ignored.overlay', { names: unknownOverlays.map((n) => `“${n}”`).join(', ') }));
  if (problems.length) notice(t('ignored.all', { problems: problems.join('; ') }));
  // An embed's world shares the frame with the sections it shows, known only now.
  if (embed) { fitCanvas(); render(); }
  if (at !== null && at > 0) fastForward(at);
  let lessonId = query.get('lesson');
  if (lessonId === null) {
    try { lessonId = carriedLesson(); } catch (e) { showError(t('error.carriedLesson', { why: e.message ?? e })); }
  }
  if (lessonId !== null) openLesson(lessonId);
  const classCode = query.get('class');
  if (classCode !== null) {
    const typed = typedCode(classCode);
    const role = ['teacher', 'observer'].includes(query.get('role')) ? query.get('role') : 'student';
    if (typed.why) showError(typed.why);
    else { room = classView(); room.join(typed.code, role, query.get('name')); }
  }
  window.addEventListener('resize', () => { fitCanvas(); render(); });
  // The panel widens while the script editor shows (style.css): the world refits.
  let stageWidth = $('stage').clientWidth;
  new ResizeObserver(() => {
    if ($('stage').clientWidth === stageWidth) return;
    stageWidth = $('stage').clientWidth;
    fitCanvas();
    render();
  }).observe($('stage'));
  requestAnimationFrame(frame);
  if (query.get('autoplay') === '1') {
    // A system that asks for reduced motion gets a still page until Play.
    if (matchMedia('(prefers-reduced-motion: reduce)').matches) notice(t('status.reducedMotion'));
    else setPlaying(true);
  }
  readouts();
  // For tests and the curious: the handle and its typed-array views.
  window.formica = {
    get sim() { return page.sim; }, views: stateViews, get playing() { return page.playing; }, set playing(p) { if (p) play(); else pause(); },
    get overlays() { return page.overlays; }, get other() { return page.other; },
    get lastGood() { return page.lastGood; }, get lesson() { return lesson; }, plotWords: PLOT_WORDS,
    get room() { return room?.client ?? null; },
    // What drew the last frame ('webgl' or 'canvas'), and a redraw now (the draw benchmark's).
    get drawnWith() { return surfaceA.drawn; }, redraw: () => render(),
    // Where the last steps were taken, and drags handled while the worker stepped.
    get steppedIn() { return stepper.tookLast(page.sim) ? 'worker' : 'page'; }, get dragsDuringSteps() { return stepper.inputsDuringSteps; },
  };
}

boot().catch(showError);
