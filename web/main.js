// Formica's page: wires the DOM to the wasm handle. All the model, the drawing
// and the share format live in Rust; this file only routes input and output.

import init, { Formica, presets, defaultParams, paramChoices } from './pkg/formica_wasm.js';
import { Driver } from './input.js';
import { buildParams } from './params.js';

const $ = (id) => document.getElementById(id);
const canvas = $('world');
const ctx = canvas.getContext('2d');
const query = new URLSearchParams(location.search);
const embed = query.get('embed') === '1';
if (embed) document.body.classList.add('embed');

let wasm;            // the module's exports (for memory)
let sim = null;      // the Formica handle
let playing = false;
let speed = 1;
let carry = 0;       // simulated seconds owed to the clock
let lastTime = null;
let overlays = 1 | 8;
let views = null;    // typed arrays over wasm memory
let choices = {};
let leaderSpeed = 1; // m/s, the [leader] speed in force
// Measured cost of the loop, smoothed: ms per simulation step, ms per draw, frames per second.
const perf = { stepMs: 0, drawMs: 0, fps: 60, shown: 0 };
// A frame spends at most this long stepping; beyond, the run goes slower than
// real time instead of freezing the page (a swarm's step is not free).
const STEP_BUDGET_MS = 10;
const smooth = (old, now) => (old === 0 ? now : 0.9 * old + 0.1 * now);

function showError(e) {
  const text = e instanceof Error ? e.message : String(e);
  $('error-text').textContent = text;
  $('error').hidden = false;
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

function toWorld(event) {
  const r = canvas.getBoundingClientRect();
  const x = (event.clientX - r.left) / r.width * sim.worldWidth();
  const y = (1 - (event.clientY - r.top) / r.height) * sim.worldHeight();
  return [x, y];
}
const driver = new Driver(toWorld);

/** Sizes the canvas to the world's aspect, as large as the stage and the window allow. */
function fitCanvas() {
  const ratio = sim.worldHeight() / sim.worldWidth();
  const room = embed ? window.innerHeight - 60 : window.innerHeight - 110;
  const cssWidth = Math.max(240, Math.min($('stage').clientWidth, room / ratio));
  canvas.style.width = `${cssWidth}px`;
  const width = Math.min(2000, Math.round(cssWidth * (window.devicePixelRatio || 1)));
  canvas.width = width;
  canvas.height = Math.round(width * ratio);
}

function adopt(handle, label) {
  if (sim && sim !== handle) sim.free();
  sim = handle;
  views = null;
  carry = 0;
  fitCanvas();
  rebuildParams();
  $('figure').textContent = label ?? '';
  $('error').hidden = true;
  render();
}

// A link's own trajectory hash (`&h=` in its fragment) and the step its
// recording ends at: the replay is checked against them when it gets there.
let linkCheck = null; // { hash, end }

let refreshPanel = () => {};
let panelShows = '';  // the parameters the panel shows, as JSON text

function rebuildParams() {
  const current = sim.params();
  leaderSpeed = current.leader.speed;
  panelShows = JSON.stringify(current);
  refreshPanel = buildParams($('params'), current, choices, () => sim.params(), (params) => {
    sim.setParams(params);
    linkCheck = null; // the run is no longer the link's
    syncPanel();
  });
  $('preset-params').disabled = $('preset').value === 'custom';
}

/** Shows the core's parameters in the panel if they changed (an edit, a replay, a reset). */
function syncPanel() {
  const now = sim.params();
  const text = JSON.stringify(now);
  if (text === panelShows) return;
  panelShows = text;
  leaderSpeed = now.leader.speed;
  refreshPanel(now);
}

const DEFAULT_PRESET = 'test11';

function loadPreset(name) {
  let p = presets().find(([n]) => n === name);
  const unknown = !p;
  if (unknown) p = presets().find(([n]) => n === DEFAULT_PRESET);
  try {
    adopt(Formica.fromPreset(p[0]), `${p[2]} · ${p[1]}`);
    $('preset').value = p[0];
    $('preset-params').disabled = false;
  } catch (e) { showError(e); }
  if (unknown) showError(`There is no preset called “${name}”; showing ${p[1]} instead.`);
}

function readouts() {
  syncPanel();
  $('r-time').textContent = `${sim.time().toFixed(2)} s`;
  $('r-step').textContent = String(sim.steps());
  $('r-energy').textContent = sim.energy().toPrecision(5);
  const sep = sim.minSeparation();
  $('r-sep').textContent = Number.isFinite(sep) ? `${sep.toFixed(2)} m` : '—';
  $('r-track').textContent = String(sim.trackingCount());
  $('r-hash').textContent = sim.hash();
  $('replay-note').hidden = !sim.replaying();
  $('play').textContent = playing ? '❚❚ Pause' : '▶ Play';
}

function render(now) {
  const t0 = performance.now();
  try { sim.draw(ctx, overlays); } catch (e) { showError(e); }
  perf.drawMs = smooth(perf.drawMs, performance.now() - t0);
  // Readouts and the overlay four times a second: they are for reading, and
  // a swarm's minimum separation is not free either.
  if (now === undefined || now - perf.shown > 250) {
    perf.shown = now ?? 0;
    readouts();
    $('perf').textContent = `step ${perf.stepMs.toFixed(2)} ms · draw ${perf.drawMs.toFixed(1)} ms · ${Math.round(perf.fps)} fps`;
  }
}

/** Pauses at the end of a replayed recording and says whether it came out as recorded. */
function replayFinished(end) {
  playing = false;
  const hash = sim.hash();
  let text = `Replay finished at step ${end}; trajectory hash ${hash}.`;
  if (linkCheck && linkCheck.end === end) {
    text = hash === linkCheck.hash
      ? `Replay finished at step ${end}: the trajectory hash ${hash} matches the link's.`
      : `Replay finished at step ${end}: the trajectory hash ${hash} differs from the link's ${linkCheck.hash}.`;
  }
  announce(text);
  readouts();
}

function frame(now) {
  requestAnimationFrame(frame);
  if (!sim) return;
  const elapsed = lastTime === null ? 0 : Math.min(0.1, (now - lastTime) / 1000);
  if (elapsed > 0) perf.fps = smooth(perf.fps, 1 / elapsed);
  lastTime = now;
  if (playing) {
    const v = stateViews();
    const cmd = driver.command([v.center[0], v.center[1]], leaderSpeed);
    // Any input during a replay takes the drive over: the recording is cut here.
    if (cmd && sim.replaying()) {
      sim.takeOver();
      linkCheck = null;
      announce('You took over the drive; the rest of the recording is dropped.');
    }
    if (!sim.replaying()) {
      if (cmd) { sim.drive(cmd[0], cmd[1]); driver.active = true; } else if (driver.active) { sim.drive(0, 0); driver.active = false; }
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
      sim.step(n);
      perf.stepMs = smooth(perf.stepMs, (performance.now() - t0) / n);
      if (end > 0 && sim.steps() >= end) replayFinished(end);
    }
    render(now);
  } else if (now - perf.shown > 250) {
    // Paused: nothing moves, so nothing is redrawn but the readouts.
    render(now);
  }
}

// Pointer: drive or paint, by tool. Pointer Events cover mouse, touch and pen.
let painting = false;
const tool = () => document.querySelector('input[name=tool]:checked').value;
const brush = () => Number($('brush').value);
function paintAt(e) {
  const [x, y] = toWorld(e);
  try { sim.paint(tool(), x, y, brush()); views = null; } catch (err) { showError(err); }
}
canvas.addEventListener('pointerdown', (e) => {
  canvas.focus();
  canvas.setPointerCapture(e.pointerId);
  if (tool() === 'drive') { driver.dragTo(e); if (!playing) { playing = true; } return; }
  painting = true;
  paintAt(e);
  render();
});
canvas.addEventListener('pointermove', (e) => {
  if (tool() === 'drive') { if (driver.target) driver.dragTo(e); return; }
  if (painting && (tool() === 'obstacle' || tool() === 'erase')) { paintAt(e); render(); }
});
const up = () => { driver.release(); painting = false; };
canvas.addEventListener('pointerup', up);
canvas.addEventListener('pointercancel', up);

// Files: upload by picker or drag-and-drop; download the world as PNG.
async function loadFile(file) {
  try {
    // A new world starts from the thesis defaults, as a bare bitmap does in `formica run`.
    adopt(Formica.fromBitmap(new Uint8Array(await file.arrayBuffer())), file.name);
    $('preset').value = 'custom';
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
    const blob = new Blob([sim.worldPng()], { type: 'image/png' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `${sim.name() || 'world'}.png`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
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
$('step').onclick = () => { playing = false; sim.step(1); render(); };
$('reset').onclick = () => { sim.rewind(); views = null; render(); };
$('speed').onchange = (e) => { speed = Number(e.target.value); };
$('brush').oninput = () => { $('brush-size').textContent = `${brush().toFixed(1)} m`; };
for (const box of document.querySelectorAll('[data-overlay]')) {
  box.onchange = () => {
    overlays = [...document.querySelectorAll('[data-overlay]')].reduce((s, b) => s | (b.checked ? Number(b.dataset.overlay) : 0), 0);
    render();
  };
}
$('preset-params').onclick = () => {
  try {
    sim.setParams(Formica.presetParams($('preset').value));
    linkCheck = null;
    syncPanel();
    announce('The preset\'s parameters are back in force.');
  } catch (e) { showError(e); }
};
$('defaults').onclick = () => {
  try { sim.setParams(defaultParams()); rebuildParams(); $('error').hidden = true; announce('Thesis defaults in force.'); } catch (e) { showError(e); }
};
$('preset').onchange = (e) => {
  if (e.target.value === 'custom') return;
  playing = false; history.replaceState(null, '', `?preset=${e.target.value}${embed ? '&embed=1' : ''}`); loadPreset(e.target.value); };

// Share: the whole scenario and the drive so far, in the URL fragment.
$('copy-link').onclick = async () => {
  // The hash lets whoever opens the link check that the replay came out the same.
  const url = `${location.origin}${location.pathname}${embed ? '?embed=1' : ''}#s=${sim.shareLink()}&h=${sim.hash()}`;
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

async function boot() {
  wasm = await init();
  choices = paramChoices();
  for (const [name, title, figure] of presets()) $('preset').add(new Option(`${title} (${figure})`, name));
  $('preset').add(new Option('Custom world (an upload or a link)', 'custom'));
  const fragment = new URLSearchParams(location.hash.slice(1));
  const hash = fragment.get('s') ?? '';
  loadPreset(query.get('preset') ?? 'test11');
  if (hash) {
    try {
      adopt(Formica.fromLink(hash), 'shared link: press Play to replay the recorded drive');
      $('preset').value = 'custom';
      $('preset-params').disabled = true;
      const h = fragment.get('h');
      if (h && /^[0-9a-f]{16}$/.test(h)) linkCheck = { hash: h, end: sim.replayEnd() };
    } catch (e) { showError(`This link cannot be opened: ${e.message ?? e}`); }
  }
  window.addEventListener('resize', () => { fitCanvas(); render(); });
  requestAnimationFrame(frame);
  // For tests and the curious: the handle and its typed-array views.
  window.formica = { get sim() { return sim; }, views: stateViews, get playing() { return playing; }, set playing(p) { playing = p; } };
}

boot().catch(showError);
