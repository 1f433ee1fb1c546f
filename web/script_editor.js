// The script law's editor in the Controller group, shown while the robots
// run a law written in Rhai (`controller.kind` = script): the law's text in a
// monospace box with line numbers, applied to the running simulation by its
// button or Ctrl/Cmd+Enter; a law the core refuses, or one that fails while
// running, is said beside it with its line and column, and that line marked.
// The core compiles and runs the law (core/src/model/control/script.rs); this
// file only edits text and shows what the core says about it.

import { t } from './i18n.js';

/** Spaces a Tab inserts: the example's indent. */
const INDENT = '    ';
// Rows of text the box shows before it scrolls (it can be dragged taller).
const ROWS = 16;

/**
 * The law a new script starts from: the example of worlds/laws/follow.rhai
 * cut short — a spring to the leader, damping, room kept from neighbours and
 * the thesis' push off obstacles — with what the law is given in comments.
 */
export const EXAMPLE_LAW = `// A control law. Every step each robot calls
// control() with what it knows and asks its
// motors for the force [fx, fy] it returns, in N.
//   me          this robot: position, velocity,
//               radius, repulsion, ...
//   neighbours  the robots it heard
//   leader      the point it follows
fn control(me, neighbours, leader) {
    let k = 1.0;   // N/m: spring to the leader
    let d0 = 3.0;  // m: distance kept from it
    let c = 2.0;   // N s/m: damping

    // Pulled to d0 from the leader, and moving
    // as the leader moves.
    let dx = leader.position[0] - me.position[0];
    let dy = leader.position[1] - me.position[1];
    let d = hypot(dx, dy);
    let fx = c * (leader.velocity[0] - me.velocity[0]);
    let fy = c * (leader.velocity[1] - me.velocity[1]);
    if d > 0.0 {
        fx += k * (d - d0) * dx / d;
        fy += k * (d - d0) * dy / d;
    }

    // Pushed off neighbours closer than 1 m.
    for n in neighbours {
        let ex = me.position[0] - n.position[0];
        let ey = me.position[1] - n.position[1];
        let e = hypot(ex, ey);
        let gap = e - me.radius - n.radius;
        if e > 0.0 && gap < 1.0 {
            let s = 6.0 * (1.0 - max(gap, 0.0)) / e;
            fx += s * ex;
            fy += s * ey;
        }
    }

    // And off the obstacles the sensors see.
    [fx + me.repulsion[0], fy + me.repulsion[1]]
}
`;

/**
 * `params` with the example law as its text when they ask for a script law
 * and hold none: choosing "script" in the menu then runs a law at once,
 * which the editor shows, rather than being refused for want of one.
 */
export function withExampleLaw(params) {
  const c = params.controller;
  if (c.kind !== 'script' || c.source != null || c.script != null) return params;
  return { ...params, controller: { ...c, source: EXAMPLE_LAW } };
}

/** Where a 1-based line and column fall in `text`, as a string offset (columns count characters). */
function offsetOf(text, line, column) {
  let start = 0;
  for (let l = 1; l < line; l++) {
    const next = text.indexOf('\n', start);
    if (next < 0) return text.length;
    start = next + 1;
  }
  const end = text.indexOf('\n', start) < 0 ? text.length : text.indexOf('\n', start);
  // Code points, not UTF-16 units: the core counts characters.
  const chars = Array.from(text.slice(start, end)).slice(0, Math.max(0, (column ?? 1) - 1));
  return start + chars.join('').length;
}

/** An element of `tag` with `className` and, optionally, text. */
function make(tag, className, text) {
  const el = document.createElement(tag);
  if (className) el.className = className;
  if (text !== undefined) el.textContent = text;
  return el;
}

/**
 * The editor factory params.js calls for `controller.source`.
 * `checkLaw(text)` is the core's compiler: null, or `{ message, line, column }`.
 * Returns `{ element, show, showHalt }`; main.js calls `showHalt(halt)` with
 * the run's halt (or null) whenever it looks.
 */
export function scriptEditor(checkLaw) {
  return ({ key, value, params, commit }) => {
    const root = make('div', 'law-editor');
    root.hidden = params.controller.kind !== 'script';
    root.dataset.editor = 'script';
    const id = key.replaceAll('.', '-');

    const label = make('label', 'law-label');
    label.htmlFor = `${id}-text`;
    label.append(t('law.label'), make('code', '', 'fn control(me, neighbours, leader)'), t('law.returns'));

    // The numbers sit in a layer of their own, out of the flow, so the box
    // is as tall as the text area whatever the count; it scrolls with the text.
    const gutter = make('div', 'law-gutter');
    gutter.setAttribute('aria-hidden', 'true');
    const numbers = make('div', 'law-numbers');
    gutter.append(numbers);
    const mark = make('div', 'law-mark');
    mark.hidden = true;
    const text = document.createElement('textarea');
    text.id = `${id}-text`;
    text.name = key;
    text.dataset.key = key;
    text.rows = ROWS;
    text.wrap = 'off';
    text.spellcheck = false;
    text.autocapitalize = 'off';
    text.autocomplete = 'off';
    text.className = 'law-text';
    const area = make('div', 'law-area');
    area.append(mark, text);
    const box = make('div', 'law-box');
    box.append(gutter, area);

    const hint = make('p', 'muted law-hint');
    hint.id = `${id}-hint`;
    hint.append(t('law.hintTab'), make('kbd', '', 'Esc'), t('law.hintThen'), make('kbd', '', 'Tab'), t('law.hintLeaves'),
      make('kbd', '', 'Ctrl'), '+', make('kbd', '', 'Enter'), ' (', make('kbd', '', '⌘'), '+', make('kbd', '', 'Enter'), t('law.hintApplies'));

    const applyButton = make('button', 'law-apply', t('law.apply'));
    applyButton.type = 'button';
    const exampleButton = make('button', '', t('law.example'));
    exampleButton.type = 'button';
    exampleButton.title = t('law.exampleTitle');
    const state = make('span', 'law-state muted');
    const actions = make('div', 'law-actions');
    actions.append(applyButton, exampleButton, state);

    // Beside the box: the core's refusal, or the failure of the running law.
    const error = make('p', 'field-error law-error');
    error.id = `${id}-error`;
    error.hidden = true;
    error.setAttribute('aria-live', 'polite');
    text.setAttribute('aria-describedby', `${error.id} ${hint.id}`);

    root.append(label, box, error, actions, hint);

    let applied = value ?? null; // the text the core runs
    let problem = null;          // { halt, message, line, column } shown now
    let lines = 0;
    let escaped = false;         // Esc was the last key: the next Tab leaves the box

    // What the box holds untouched: the core's text, or the example while there is none.
    const baseline = () => applied ?? EXAMPLE_LAW;
    const edited = () => text.value !== baseline();
    const lineHeight = () => parseFloat(getComputedStyle(text).lineHeight) || 18;
    const padTop = () => parseFloat(getComputedStyle(text).paddingTop) || 0;

    /** The gutter's numbers for the text's lines, the bad one marked; the band behind that line. */
    function paintGutter() {
      const count = text.value.split('\n').length;
      if (count !== lines) {
        lines = count;
        numbers.replaceChildren(...Array.from({ length: count }, (_, i) => make('span', '', String(i + 1))));
      }
      const bad = problem?.line ?? 0;
      for (const [i, n] of [...numbers.children].entries()) n.classList.toggle('bad', i + 1 === bad);
      mark.hidden = !bad || bad > count;
      if (!mark.hidden) {
        // CSSOM, not a style attribute: the page's policy allows no inline styles.
        mark.style.top = `${padTop() + (bad - 1) * lineHeight() - text.scrollTop}px`;
        mark.style.height = `${lineHeight()}px`;
      }
      gutter.scrollTop = text.scrollTop;
    }

    function showState() {
      state.textContent = problem?.halt ? t('law.stopped')
        : edited() ? t('law.edited') : t('law.running');
      root.classList.toggle('edited', edited());
    }

    /** Says `p` beside the box ({ message, line, column, robot?, halt }), or clears it (null). */
    function say(p) {
      problem = p;
      text.classList.toggle('invalid', Boolean(p));
      text.setAttribute('aria-invalid', p ? 'true' : 'false');
      if (p) {
        const who = p.robot != null ? t('law.robot', { n: p.robot + 1 }) : '';
        const where = p.line != null ? `${t('law.line', { line: p.line })}${p.column != null ? t('halt.column', { column: p.column }) : ''}: ` : '';
        // The message is the Rhai compiler's or the core's, in English.
        error.textContent = `${p.halt ? t('law.failed') : ''}${who}${where}${p.message}`;
      }
      error.hidden = !p;
      paintGutter();
      showState();
    }

    /** Puts the caret at the problem's place and scrolls its line into view; `focus` moves the focus there too. */
    function caretTo(p, focus) {
      if (p.line == null) return;
      const at = offsetOf(text.value, p.line, p.column);
      if (focus) text.focus({ preventScroll: true });
      text.setSelectionRange(at, at);
      const top = padTop() + (p.line - 1) * lineHeight();
      if (top < text.scrollTop || top + lineHeight() > text.scrollTop + text.clientHeight) {
        text.scrollTop = Math.max(0, top - text.clientHeight / 3);
      }
      paintGutter();
    }

    /** Hands the text to the core: checked first, so a refusal names its place; the old law runs on meanwhile. */
    function apply() {
      const source = text.value;
      const refused = checkLaw(source);
      if (refused) {
        say({ ...refused, robot: null, halt: false });
        caretTo(refused, true);
        return;
      }
      const why = commit(source);
      if (why) { say({ message: why, line: null, column: null, robot: null, halt: false }); return; }
      applied = source;
      say(null);
    }

    /** Replaces the selection with `insert` (through the editing commands, so Undo undoes it). */
    function type(insert) {
      if (!document.execCommand('insertText', false, insert)) text.setRangeText(insert, text.selectionStart, text.selectionEnd, 'end');
    }

    /** Removes up to one indent from the start of the caret's line. */
    function outdent() {
      const start = text.value.lastIndexOf('\n', text.selectionStart - 1) + 1;
      const lead = /^ {1,4}/.exec(text.value.slice(start))?.[0].length ?? 0;
      if (!lead) return;
      const caret = text.selectionStart;
      text.setSelectionRange(start, start + lead);
      type('');
      const back = Math.max(start, caret - lead);
      text.setSelectionRange(back, back);
    }

    text.addEventListener('keydown', (e) => {
      if (e.key === 'Escape') { escaped = true; return; }
      const leave = escaped;
      if (e.key !== 'Shift') escaped = false;
      if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) { e.preventDefault(); apply(); return; }
      if (e.key === 'Tab' && !e.ctrlKey && !e.altKey && !e.metaKey) {
        if (leave) return; // Esc, then Tab: the focus moves on as usual
        e.preventDefault();
        if (e.shiftKey) outdent(); else type(INDENT);
        return;
      }
      if (e.key === 'Enter' && !e.shiftKey && !e.altKey && !e.isComposing) {
        // A new line keeps the indent of the one it breaks.
        e.preventDefault();
        const start = text.value.lastIndexOf('\n', text.selectionStart - 1) + 1;
        type(`\n${/^[ \t]*/.exec(text.value.slice(start))[0]}`);
      }
    });
    text.addEventListener('input', () => { paintGutter(); showState(); });
    text.addEventListener('scroll', paintGutter);
    applyButton.onclick = apply;
    exampleButton.onclick = () => {
      text.focus();
      text.select();
      type(EXAMPLE_LAW);
      text.setSelectionRange(0, 0);
      text.scrollTop = 0;
    };

    const editor = {
      element: root,
      /** Shows the core's text unless the user has edits of their own (or a refusal) in the box; `clear` drops them. */
      show(now, params, clear = false) {
        root.hidden = params.controller.kind !== 'script';
        // Judged against the text the core ran until now: an edit applied
        // this moment is the user's own until the core has it.
        const keep = edited() || (problem && !problem.halt);
        applied = now ?? null;
        if (clear || !keep) text.value = baseline();
        if (clear && problem) say(null);
        paintGutter();
        showState();
      },
      /** The run's halt (from the handle's `halted()`), or null: a law's failure is shown and its line marked. */
      showHalt(halt) {
        const law = halt && halt.robot != null ? halt : null;
        if (law) {
          if (problem?.halt && problem.message === law.message && problem.line === law.line && problem.robot === law.robot) return;
          say({ ...law, halt: true });
          caretTo(law, false);
        } else if (problem?.halt) {
          say(null);
        }
      },
    };
    text.value = baseline();
    paintGutter();
    showState();
    return editor;
  };
}
