// The parameter panel, built from the parameter object the core hands out:
// one field per key, so the page, the TOML files and the share links can never
// disagree. Every change sends the whole object back for the core to validate.

/** Builds the form for `params` into `form`; `onChange(params)` gets every edit. */
export function buildParams(form, params, choices, onChange) {
  form.replaceChildren();
  const read = () => JSON.parse(JSON.stringify(params));
  const set = (path, value) => {
    let o = params;
    for (const k of path.slice(0, -1)) o = o[k];
    o[path.at(-1)] = value;
  };
  const field = (path, value, parent) => {
    const key = path.join('.');
    const label = document.createElement('label');
    label.textContent = path.at(-1);
    let input;
    if (choices[key]) {
      input = document.createElement('select');
      for (const c of choices[key]) input.add(new Option(c, c, false, c === value));
      input.onchange = () => { set(path, input.value); onChange(read(), input); };
    } else if (typeof value === 'boolean') {
      input = document.createElement('input');
      input.type = 'checkbox';
      input.checked = value;
      input.onchange = () => { set(path, input.checked); onChange(read(), input); };
    } else if (typeof value === 'number') {
      input = document.createElement('input');
      input.type = 'number';
      input.step = 'any';
      input.value = String(value);
      input.onchange = () => {
        const x = Number(input.value);
        if (input.value.trim() === '' || !Number.isFinite(x)) { input.classList.add('invalid'); return; }
        set(path, x);
        onChange(read(), input);
      };
    } else {
      // Strings, lists and optional tables: JSON text, checked by the core.
      input = document.createElement('input');
      input.type = 'text';
      input.value = typeof value === 'string' ? value : JSON.stringify(value);
      input.onchange = () => {
        let x;
        if (typeof value === 'string') { x = input.value; } else {
          try { x = JSON.parse(input.value); } catch { input.classList.add('invalid'); return; }
        }
        set(path, x);
        onChange(read(), input);
      };
    }
    input.name = key;
    input.dataset.key = key;
    label.append(input);
    parent.append(label);
  };
  const walk = (obj, path, parent) => {
    for (const [k, v] of Object.entries(obj)) {
      const p = [...path, k];
      // The bitmap's file name means nothing here: the world is on the canvas.
      if (p.join('.') === 'world') continue;
      if (v && typeof v === 'object' && !Array.isArray(v) && !choices[p.join('.')]) {
        const set = document.createElement('fieldset');
        const legend = document.createElement('legend');
        legend.textContent = p.join('.');
        set.append(legend);
        walk(v, p, set);
        parent.append(set);
      } else {
        field(p, v, parent);
      }
    }
  };
  walk(params, [], form);
}
