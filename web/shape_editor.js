// The rigidity law's shape editor in the Controller group, shown while the
// robots run the rigidity law (`controller.kind` = rigidity): the leader at
// the origin of its frame and one slot per follower, drawn in SVG with ahead
// (x) up and left (y) to the left, a scale bar in metres and the rigid
// graph's edges — the distances the law holds. A menu of the named shapes
// fills the slots in; a slot dragged (mouse, touch, pen) or moved with the
// arrow keys becomes the shape as a list of slots, applied to the running
// simulation. What a name resolves to, the graph and every refusal come from
// the core (the handle's `shapeSlots`, model::control::shape).

import { t, mark } from './i18n.js';

const SVG = 'http://www.w3.org/2000/svg';
// The drawing's size in its own units, about its size in CSS pixels in the
// panel: the frame above, a strip below for the compass and the scale bar.
const W = 300;
const H = 250;
const STRIP = 26;
// Room kept between the shape and the drawing's edge, in drawing units.
const PAD = 22;
// Beyond this many robots the slots are drawn but not handles: one a robot
// would be too many tab stops and too small to grab.
const MAX_HANDLES = 60;
// A dragged slot lands on this grid, metres; arrow keys step ARROW_M, with Shift FINE_M.
const SNAP_M = 0.1;
const ARROW_M = 0.5;
const FINE_M = 0.1;
const NAMES = ['wedge', 'line', 'column', 'circle', 'grid'];
// Drawing units per metre: the largest of these × a power of ten that fits,
// so the scale bar and the grid read in round numbers.
const NICE = [1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 8];

/** An SVG element of `tag` with these attributes. */
function svg(tag, attrs = {}) {
  const el = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  return el;
}

/** An HTML element of `tag` with `className` and, optionally, text. */
function make(tag, className, text) {
  const el = document.createElement(tag);
  if (className) el.className = className;
  if (text !== undefined) el.textContent = text;
  return el;
}

// Rounded to the grid, and to a micrometre so that no binary fraction shows.
const round = (v, q) => Number((Math.round(v / q) * q).toFixed(6));
/** Metres as the labels show them: to the centimetre, no "-0". */
const metres = (v) => `${mark((Math.abs(v) < 0.005 ? 0 : v).toFixed(2).replace(/\.?0+$/, ''))} m`;

/** The largest nice scale at most `s` (drawing units per metre). */
function niceScale(s) {
  const p = 10 ** Math.floor(Math.log10(s));
  return p * NICE.filter((n) => n * p <= s).at(-1);
}

/** A scale bar's length in metres: 1, 2 or 5 × a power of ten, 40–100 units long at scale `s`. */
function barLength(s) {
  const target = 60 / s;
  const p = 10 ** Math.floor(Math.log10(target));
  return [1, 2, 5, 10].map((n) => n * p).find((m) => m * s >= 40) ?? 10 * p;
}

/** Where a robot's slot is, in words: "3 m behind and 1.5 m left of the leader". */
function described([x, y]) {
  const along = Math.abs(x) < 0.005 ? '' : t(x > 0 ? 'shape.isAhead' : 'shape.isBehind', { d: metres(Math.abs(x)) });
  const side = Math.abs(y) < 0.005 ? '' : t(y > 0 ? 'shape.isLeft' : 'shape.isRight', { d: metres(Math.abs(y)) });
  const both = [along, side].filter(Boolean).join(t('shape.and'));
  return both ? t('shape.ofLeader', { where: both }) : t('shape.onLeader');
}

/**
 * The editor factory params.js calls for `controller.shape`. `sim()` is the
 * page's handle now (its `shapeSlots`, `robotCount`). Returns `{ element,
 * show, tick }`; main.js calls `tick()` with the readouts, so the slots follow
 * the robot count when bodies are placed or removed.
 */
export function shapeEditor(sim) {
  return ({ key, value, params, commit }) => {
    const root = make('div', 'shape-editor');
    root.hidden = params.controller.kind !== 'rigidity';
    root.dataset.editor = 'shape';
    const id = key.replaceAll('.', '-');

    const menuLabel = make('label', 'shape-menu');
    const menu = document.createElement('select');
    menu.id = `${id}-name`;
    menu.add(new Option(t('shape.own'), ''));
    for (const n of NAMES) menu.add(new Option(t(`shape.${n}`), n));
    menuLabel.append(make('span', '', t('shape.name')), menu);

    const hint = make('p', 'muted shape-hint');
    hint.id = `${id}-hint`;
    hint.textContent = t('shape.hint', { arrow: mark(String(ARROW_M)), fine: mark(String(FINE_M)) });

    const drawing = svg('svg', {
      viewBox: `0 0 ${W} ${H + STRIP}`, class: 'shape-view', role: 'group', 'data-own-keys': '',
      'aria-label': t('shape.view'),
      'aria-describedby': hint.id,
    });
    const grid = svg('g', { class: 'shape-grid' });
    const edgesLayer = svg('g', { class: 'shape-edges' });
    const slotsLayer = svg('g', { class: 'shape-slots' });
    const leader = svg('g', { class: 'shape-leader' });
    leader.append(svg('circle', { r: 8 }), svg('path', { d: 'M0,-5 L4,3 L-4,3 Z', class: 'shape-heading' }));
    // Which way is which, in the strip below the frame.
    const compass = svg('g', { class: 'shape-compass', transform: `translate(10 ${H + 18})` });
    compass.append(
      svg('path', { d: 'M4,0 V-11 M1,-8 L4,-12 L7,-8 M98,-5 H86 M89,-8 L85,-5 L89,-2', class: 'shape-arrows' }),
      Object.assign(svg('text', { x: 11, y: 0 }), { textContent: t('shape.ahead') }),
      Object.assign(svg('text', { x: 102, y: 0 }), { textContent: t('shape.left') }),
    );
    const strip = svg('path', { d: `M0,${H} H${W}`, class: 'shape-strip' });
    const bar = svg('g', { class: 'shape-bar' });
    const barLine = svg('path', {});
    const barText = svg('text', { 'text-anchor': 'end' });
    bar.append(barLine, barText);
    const leaderText = Object.assign(svg('text', { class: 'shape-leader-name', x: 12, y: 4 }), { textContent: t('shape.leader') });
    drawing.append(grid, edgesLayer, leader, leaderText, slotsLayer, strip, compass, bar);

    const note = make('p', 'muted shape-note');
    note.hidden = true;
    const error = make('p', 'field-error shape-error');
    error.id = `${id}-error`;
    error.hidden = true;
    error.setAttribute('aria-live', 'polite');

    // The advanced way in: the value as text, a name or a JSON list of [x, y].
    const advanced = make('details', 'folded shape-json');
    const json = document.createElement('input');
    json.type = 'text';
    json.name = key;
    json.dataset.key = key;
    json.setAttribute('aria-describedby', error.id);
    const jsonLabel = make('label', '');
    jsonLabel.append(make('span', '', 'controller.shape'), json);
    advanced.append(make('summary', '', t('shape.asText')), jsonLabel);

    root.append(menuLabel, drawing, error, note, hint, advanced);

    let shape = value;      // the core's shape (a name or a list)
    let slots = [];         // [x, y] per robot, as drawn
    let edges = [];         // [a, b, metres], vertex 0 the leader, k + 1 robot k
    let robots = -1;        // the robot count the slots were resolved for
    let refused = null;     // the core's refusal of what is drawn, or null
    let bad = -1;           // the slot a refused move moved
    let view = null;        // { cx, cy, s }: the leader frame's point at the centre, units per metre
    let drag = null;        // { index, pointer, grab: [dx, dy], moved }
    let pendingKey = false; // an arrow key moved a slot; its release applies it
    let handles = [];

    /** Drawing units of a point of the leader's frame (x up, y left). */
    const toView = ([x, y]) => [W / 2 - (y - view.cy) * view.s, H / 2 - (x - view.cx) * view.s];
    /** The leader frame's point under a pointer event. */
    function fromEvent(e) {
      const m = drawing.getScreenCTM();
      if (!m) return null;
      const p = new DOMPoint(e.clientX, e.clientY).matrixTransform(m.inverse());
      return [view.cx - (p.y - H / 2) / view.s, view.cy - (p.x - W / 2) / view.s];
    }

    /** A view that shows every slot and the leader; the old one is kept while it still does, so small moves never rescale it. */
    function fit(force) {
      const pts = [[0, 0], ...slots];
      const xs = pts.map((p) => p[0]);
      const ys = pts.map((p) => p[1]);
      const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
      if (view && !force) {
        const inside = pts.every((p) => {
          const [u, v] = toView(p);
          return u >= PAD / 2 && u <= W - PAD / 2 && v >= PAD / 2 && v <= H - PAD / 2;
        });
        const used = Math.max((x1 - x0) * view.s / (H - 2 * PAD), (y1 - y0) * view.s / (W - 2 * PAD));
        if (inside && used > 0.4) return;
      }
      const s = niceScale(Math.min((W - 2 * PAD) / Math.max(y1 - y0, 1), (H - 2 * PAD) / Math.max(x1 - x0, 1)));
      view = { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, s };
    }

    function drawGrid() {
      const step = barLength(view.s);
      const lines = [];
      // Grid lines through the leader every bar length: x rows across, y columns down.
      const [xa, xb] = [view.cx - H / 2 / view.s, view.cx + H / 2 / view.s];
      for (let x = Math.ceil(xa / step) * step; x <= xb; x += step) {
        const v = toView([x, 0])[1];
        lines.push(`M0,${v.toFixed(1)} H${W}`);
      }
      const [ya, yb] = [view.cy - W / 2 / view.s, view.cy + W / 2 / view.s];
      for (let y = Math.ceil(ya / step) * step; y <= yb; y += step) {
        const u = toView([0, y])[0];
        lines.push(`M${u.toFixed(1)},0 V${H}`);
      }
      grid.replaceChildren(svg('path', { d: lines.join(' ') }));
      const px = step * view.s;
      barLine.setAttribute('d', `M${W - 12 - px},${H + 13} v-5 v5 h${px} v-5`);
      barText.setAttribute('x', String(W - 18 - px - 4));
      barText.setAttribute('y', String(H + 17));
      barText.textContent = metres(step);
      bar.dataset.metres = String(step);
    }

    function drawEdges() {
      const at = (v) => (v === 0 ? [0, 0] : slots[v - 1]);
      const paths = { leader: [], robots: [] };
      for (const [a, b] of edges) {
        if (!at(a) || !at(b)) continue;
        const [u0, v0] = toView(at(a));
        const [u1, v1] = toView(at(b));
        paths[a === 0 || b === 0 ? 'leader' : 'robots'].push(`M${u0.toFixed(1)},${v0.toFixed(1)} L${u1.toFixed(1)},${v1.toFixed(1)}`);
      }
      edgesLayer.replaceChildren(
        svg('path', { d: paths.robots.join(' ') || 'M0,0', class: 'shape-edge' }),
        svg('path', { d: paths.leader.join(' ') || 'M0,0', class: 'shape-edge to-leader' }),
      );
    }

    /** One handle a slot (made again only when the count changes, so a focused slot keeps its focus). */
    function makeHandles() {
      const focused = handles.indexOf(document.activeElement?.closest?.('.shape-slot'));
      slotsLayer.replaceChildren();
      handles = [];
      const interactive = slots.length <= MAX_HANDLES;
      note.hidden = interactive;
      note.textContent = interactive ? '' : t('shape.tooMany', { n: slots.length });
      for (let i = 0; i < slots.length; i++) {
        const g = svg('g', { class: 'shape-slot', 'data-index': i });
        if (interactive) {
          g.setAttribute('tabindex', '0');
          g.setAttribute('role', 'button');
          g.setAttribute('aria-roledescription', 'slot');
          g.append(svg('circle', { r: 15, class: 'hit' }), svg('circle', { r: 9, class: 'dot' }),
            Object.assign(svg('text', { y: 3.5, 'text-anchor': 'middle' }), { textContent: String(i + 1) }));
          listen(g, i);
        } else {
          g.append(svg('circle', { r: 2.5, class: 'dot' }));
        }
        slotsLayer.append(g);
        handles.push(g);
      }
      if (focused >= 0 && handles[focused]) handles[focused].focus({ preventScroll: true });
    }

    /**
     * The dots' radius in drawing units: at most 9, less when slots are
     * drawn closer than two of those apart, so none hides another; the
     * numbers go when there is no room for them.
     */
    function dotRadius() {
      let least = Infinity;
      const pts = [[0, 0], ...slots];
      if (pts.length > 400) return 2.5;
      for (let i = 0; i < pts.length; i++) {
        for (let j = i + 1; j < pts.length; j++) least = Math.min(least, Math.hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]));
      }
      return Math.max(4, Math.min(9, 0.45 * least * view.s));
    }

    function drawSlots() {
      if (handles.length !== slots.length) makeHandles();
      const r = dotRadius();
      slotsLayer.classList.toggle('small', r < 7);
      for (const dot of slotsLayer.querySelectorAll('.dot')) dot.setAttribute('r', String(r));
      slots.forEach((p, i) => {
        const g = handles[i];
        const [u, v] = toView(p);
        g.setAttribute('transform', `translate(${u.toFixed(1)} ${v.toFixed(1)})`);
        g.dataset.x = String(p[0]);
        g.dataset.y = String(p[1]);
        g.classList.toggle('invalid', i === bad);
        if (g.hasAttribute('role')) g.setAttribute('aria-label', t('shape.slot', { n: i + 1, where: described(p) }));
      });
    }

    function draw(force = false) {
      fit(force);
      drawGrid();
      drawEdges();
      drawSlots();
      const [u, v] = toView([0, 0]);
      leader.setAttribute('transform', `translate(${u.toFixed(1)} ${v.toFixed(1)})`);
      leaderText.setAttribute('transform', `translate(${u.toFixed(1)} ${v.toFixed(1)})`);
    }

    /** Says the core's refusal beside the drawing (null clears it); `slot` is the slot a refused move moved. */
    function say(why, slot = -1) {
      refused = why;
      bad = why ? slot : -1;
      error.textContent = why ?? '';
      error.hidden = !why;
      json.classList.toggle('invalid', Boolean(why));
      json.setAttribute('aria-invalid', why ? 'true' : 'false');
    }

    /** The slots and graph of `s` (a name or a list) for this run's robots, from the core: null, or why it cannot build them. */
    function resolve(s) {
      try {
        const got = sim().shapeSlots(s);
        slots = got.slots;
        edges = got.edges;
        robots = sim().robotCount();
        return null;
      } catch (e) {
        return (e.message ?? String(e)).replace(/^key `([^`]*)`: /, '$1 ');
      }
    }

    /**
     * Shows `s`, the shape in force: the menu, the text and the slots it
     * resolves to. It resolves unless the law is not in force (a list left
     * from other robots): then that is said, and nothing blocks an edit.
     */
    function showShape(s, force) {
      shape = s;
      menu.value = typeof s === 'string' && NAMES.includes(s) ? s : '';
      json.value = typeof s === 'string' ? s : JSON.stringify(s);
      // Hidden, it resolves nothing: a swarm's shape costs a graph of 10 000 robots.
      if (root.hidden) { robots = -1; return; }
      const why = resolve(s);
      error.textContent = why ?? '';
      error.hidden = !why;
      if (!why) draw(force);
    }

    /** Applies `s` to the running simulation; a refusal is said and what is drawn kept, so it can be moved on from. */
    function apply(s, slot = -1) {
      const why = commit(s);
      if (why) { say(why, slot); drawSlots(); return false; }
      say(null);
      showShape(s, false);
      return true;
    }

    /** The slots drawn now as the shape: a list of [x, y], one per robot. */
    const asList = () => slots.map(([x, y]) => [x, y]);

    /** Moves slot `i` to `p` in the drawing (applied on release). */
    function moveTo(i, p) {
      slots[i] = p;
      drawEdges();
      drawSlots();
    }

    function listen(g, i) {
      g.addEventListener('pointerdown', (e) => {
        if (e.button !== 0 && e.pointerType === 'mouse') return;
        const at = fromEvent(e);
        if (!at) return;
        e.preventDefault();
        g.setPointerCapture(e.pointerId);
        g.focus({ preventScroll: true });
        drag = { index: i, pointer: e.pointerId, grab: [slots[i][0] - at[0], slots[i][1] - at[1]], moved: false, from: slots[i] };
        root.classList.add('dragging');
      });
      g.addEventListener('pointermove', (e) => {
        if (!drag || drag.pointer !== e.pointerId) return;
        const at = fromEvent(e);
        if (!at) return;
        const p = [round(at[0] + drag.grab[0], SNAP_M), round(at[1] + drag.grab[1], SNAP_M)];
        if (p[0] === slots[i][0] && p[1] === slots[i][1]) return;
        drag.moved = true;
        moveTo(i, p);
      });
      const end = (e, keep) => {
        if (!drag || drag.pointer !== e.pointerId) return;
        const { moved, from } = drag;
        drag = null;
        root.classList.remove('dragging');
        if (!keep) { moveTo(i, from); return; }
        if (moved) apply(asList(), i);
      };
      g.addEventListener('pointerup', (e) => end(e, true));
      g.addEventListener('pointercancel', (e) => end(e, false));
      g.addEventListener('keydown', (e) => {
        const step = e.shiftKey ? FINE_M : ARROW_M;
        const by = { ArrowUp: [step, 0], ArrowDown: [-step, 0], ArrowLeft: [0, step], ArrowRight: [0, -step] }[e.key];
        if (!by) return;
        e.preventDefault();
        const [x, y] = slots[i];
        moveTo(i, [round(x + by[0], 1e-6), round(y + by[1], 1e-6)]);
        pendingKey = true;
      });
      const settle = () => {
        if (!pendingKey) return;
        pendingKey = false;
        apply(asList(), i);
      };
      // A held key moves the slot in steps; letting go applies it once.
      g.addEventListener('keyup', (e) => { if (e.key.startsWith('Arrow')) settle(); });
      g.addEventListener('blur', settle);
    }

    menu.onchange = () => { if (menu.value) apply(menu.value); else apply(asList()); };
    json.onchange = () => {
      const text = json.value.trim();
      let s;
      try { s = JSON.parse(text); } catch { s = text; }
      apply(s);
    };

    showShape(value, true);
    return {
      element: root,
      /** Shows the shape in force unless a refused edit is on show, or a slot is in the user's hands; `clear` drops those. */
      show(now, params, clear = false) {
        const shown = !root.hidden;
        root.hidden = params.controller.kind !== 'rigidity';
        if (clear) say(null);
        if (!clear && shown && (refused || drag || pendingKey)) return;
        // The spacing or d0 may have changed what a name resolves to: always resolve again.
        showShape(now, !shown || JSON.stringify(now) !== JSON.stringify(shape));
      },
      /** Resolves the shape again when the robot count changed (bodies placed or removed). */
      tick() {
        if (root.hidden || drag || pendingKey || refused) return;
        if (sim().robotCount() !== robots) showShape(shape, true);
      },
    };
  };
}
