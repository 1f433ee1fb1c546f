// The parameter panel: a view of the core's configuration, one field per key,
// built from the parameter object the core hands out — so the page, the TOML
// files and the share links can never disagree. An edit changes one key of the
// core's current parameters (never a copy kept here), and a refused value is
// explained next to its own field; every other field keeps working. A key may
// have an editor of its own instead of a field (the script law's text, the
// rigidity law's shape), given the same way to commit an edit.

import { t, named } from './i18n.js';

const pathOf = (key) => key.split('.');

/** The value at dotted `key` of `obj`. */
const get = (obj, key) => pathOf(key).reduce((o, k) => (o == null ? o : o[k]), obj);

/** A copy of `obj` with dotted `key` set to `value`. */
function with_(obj, key, value) {
  const copy = JSON.parse(JSON.stringify(obj));
  const path = pathOf(key);
  let o = copy;
  for (const k of path.slice(0, -1)) o = o[k];
  o[path.at(-1)] = value;
  return copy;
}

/** The text a field shows for a value. */
const shown = (value) => (typeof value === 'string' ? value : typeof value === 'number' ? String(value) : JSON.stringify(value));

/** The core's refusal in words: it names the key first ("key `robot.radius`: …"). */
const inWords = (e) => (e.message ?? String(e)).replace(/^key `([^`]*)`: /, '$1 ');

/**
 * Builds the form for `params` into `form`. `current()` returns the core's
 * parameters now; `apply(params)` hands it a whole new set and throws the
 * core's error when it refuses them. Returns `refresh(params, clear)`, which
 * shows new core parameters in every field the user is not in the middle of
 * fixing — or, with `clear`, in every field, with every error cleared.
 *
 * `elsewhere` maps a top-level table's name to the element its fieldset goes
 * in instead of `form` (the page's Controller group holds `controller`,
 * `safety` and `comms`); the tables nested in those are folded into a
 * `<details>`, closed, so the group stays short. `editors` maps a key to a
 * function that makes its editor instead of a field: it is called with
 * `{ key, value, params, commit }` (`params` all of them, now), where `commit(value)` applies the key's new value
 * and returns null, or the core's refusal in words; it returns `{ element,
 * show(value, params, clear) }`, and `show` is called on every refresh.
 * `help` maps a key to `{ unit, text }` (the core's `paramHelp()`): the unit
 * follows the field's name, and the sentence describes the input.
 */
export function buildParams(form, params, choices, current, apply, { elsewhere = {}, editors = {}, help = {} } = {}) {
  form.replaceChildren();
  for (const place of Object.values(elsewhere)) place.replaceChildren();
  const fields = new Map(); // key → { input, note, kind }
  const custom = new Map(); // key → an editor of its own

  const report = (key, message) => {
    const { input, note } = fields.get(key);
    input.classList.toggle('invalid', Boolean(message));
    input.setAttribute('aria-invalid', message ? 'true' : 'false');
    note.textContent = message ?? '';
    note.hidden = !message;
  };

  // Reads a field's text as the value its key takes, or says why it cannot.
  const parse = (kind, input) => {
    if (kind === 'boolean') return { value: input.checked };
    if (kind === 'choice' || kind === 'string') return { value: input.value };
    const text = input.value.trim();
    if (kind === 'number') {
      const x = Number(text);
      if (text === '' || Number.isNaN(x)) return { error: t('params.notNumber', { text: input.value }) };
      if (!Number.isFinite(x)) return { error: t('params.tooLarge', { text: input.value }) };
      return { value: x };
    }
    try { return { value: JSON.parse(text) }; } catch { return { error: t('params.notJson') }; }
  };

  /** Applies `value` to `key`: null, or why the core refused it. */
  const commit = (key, value) => {
    try {
      apply(with_(current(), key, value));
      return null;
    } catch (e) {
      return inWords(e);
    }
  };

  const edit = (key, kind, input) => {
    const parsed = parse(kind, input);
    if (parsed.error) { report(key, `${key} ${parsed.error}`); return; }
    report(key, commit(key, parsed.value));
  };

  /** The sentence of help of `key` as an element to describe an input by, or null. */
  const helpLine = (key) => {
    const text = help[key]?.text;
    if (!text) return null;
    const line = document.createElement('span');
    line.className = 'field-help';
    line.id = `help-${key.replaceAll('.', '-')}`;
    line.textContent = text;
    return line;
  };

  const field = (key, value, parent) => {
    const label = document.createElement('label');
    const name = document.createElement('span');
    name.textContent = pathOf(key).at(-1);
    const about = help[key];
    if (about?.unit) {
      const unit = document.createElement('span');
      unit.className = 'unit';
      unit.textContent = ` (${about.unit})`;
      name.append(unit);
    }
    let input;
    let kind;
    if (choices[key]) {
      kind = 'choice';
      input = document.createElement('select');
      for (const c of choices[key]) input.add(new Option(named('choice', c), c, false, c === value));
    } else if (typeof value === 'boolean') {
      kind = 'boolean';
      input = document.createElement('input');
      input.type = 'checkbox';
      input.checked = value;
    } else if (typeof value === 'number') {
      kind = 'number';
      // Text, not type=number: a number input turns what it cannot read into
      // '' and would hide whether the user typed letters or 1e400.
      input = document.createElement('input');
      input.type = 'text';
      input.inputMode = 'decimal';
      input.value = String(value);
    } else {
      // Strings, lists and optional tables: text, checked by the core.
      kind = typeof value === 'string' ? 'string' : 'json';
      input = document.createElement('input');
      input.type = 'text';
      input.value = shown(value);
    }
    input.name = key;
    input.dataset.key = key;
    input.onchange = () => edit(key, kind, input);
    const note = document.createElement('span');
    note.className = 'field-error';
    note.id = `error-${key.replaceAll('.', '-')}`;
    note.hidden = true;
    label.append(name, input, note);
    parent.append(label);
    // The sentence of help sits after the label, not in it, so it describes
    // the input without becoming part of its name; the stylesheet shows it
    // only while the field has focus (sixty sentences would double the
    // panel's length), and the label's title shows it to a pointer.
    const described = [note.id];
    const line = helpLine(key);
    if (line) {
      label.title = line.textContent;
      parent.append(line);
      described.push(line.id);
    }
    input.setAttribute('aria-describedby', described.join(' '));
    fields.set(key, { input, note, kind });
  };

  // A table nested in one of the tables placed elsewhere: folded, closed, its
  // name and how many settings it holds on the summary (a <details> keeps
  // every field in the tab order once opened, and its summary is a button).
  const folded = (key, count) => {
    const box = document.createElement('details');
    box.className = 'folded';
    box.dataset.table = key;
    const summary = document.createElement('summary');
    const more = document.createElement('span');
    more.className = 'muted';
    more.textContent = t('params.settings', { n: count });
    summary.append(key, more);
    box.append(summary);
    return box;
  };

  const walk = (obj, path, parent, placed) => {
    for (const [k, v] of Object.entries(obj)) {
      const key = [...path, k].join('.');
      // The bitmap's file name means nothing here: the world is on the canvas.
      if (key === 'world') continue;
      if (editors[key]) {
        const editor = editors[key]({ key, value: v, params, commit: (value) => commit(key, value) });
        parent.append(editor.element);
        custom.set(key, editor);
        // An editor is no one-line field: its sentence heads it, always shown,
        // and describes its inputs of the key after their own descriptions.
        const line = helpLine(key);
        if (line) {
          line.classList.add('shown');
          editor.element.prepend(line);
          for (const input of editor.element.querySelectorAll(`[data-key="${key}"]`)) {
            const own = input.getAttribute('aria-describedby');
            input.setAttribute('aria-describedby', own ? `${own} ${line.id}` : line.id);
          }
        }
      } else if (v && typeof v === 'object' && !Array.isArray(v) && !choices[key]) {
        // A top-level table may have its own place on the page (the Controller group).
        const own = path.length === 0 && elsewhere[k];
        let set;
        if (placed && path.length > 0) {
          set = folded(key, Object.keys(v).length);
        } else {
          set = document.createElement('fieldset');
          const legend = document.createElement('legend');
          legend.textContent = key;
          set.append(legend);
        }
        walk(v, [...path, k], set, placed || Boolean(own));
        (own || parent).append(set);
      } else {
        field(key, v, parent);
      }
    }
  };
  walk(params, [], form, false);

  // `clear` (after a reset) shows the core's value in every field and drops
  // every refused value and its note: the reset decided what is in force.
  return (now, clear = false) => {
    for (const [key, { input, kind }] of fields) {
      // Otherwise a field being typed in, or holding a refused value, stays as it is.
      if (!clear && (document.activeElement === input || input.classList.contains('invalid'))) continue;
      if (clear) report(key, null);
      const value = get(now, key);
      if (kind === 'boolean') input.checked = Boolean(value);
      else input.value = shown(value);
    }
    for (const [key, editor] of custom) editor.show(get(now, key), now, clear);
  };
}
