// The inspector's side panel: the selected robot's force terms with their
// colours (the arrows on the world use the same), its sensor readings and
// the clearance test of eq. 3.5 — numbers from the core, shown as text.

const fmt = (v, digits = 3) => (Number.isFinite(v) ? v.toFixed(digits) : '—');

/** Fills `box` from the core's inspection object (or clears it for null). */
export function showInspection(box, info) {
  if (!info) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  const rows = info.terms.map((t) => {
    const tr = document.createElement('tr');
    const swatch = document.createElement('i');
    swatch.className = 'swatch';
    swatch.style.background = t.colour;
    const name = document.createElement('td');
    name.append(swatch, t.name);
    const cells = [name, ...[t.magnitude, t.x, t.y].map((v) => {
      const td = document.createElement('td');
      td.textContent = fmt(v);
      return td;
    })];
    tr.append(...cells);
    return tr;
  });
  box.querySelector('#inspect-terms').replaceChildren(...rows);
  const facts = [
    ['robot', `#${info.robot + 1} (${info.kind})`],
    ['follows', info.tracking ? 'a point on the leader\'s track log' : 'the leader itself'],
    ['distance to the leader', `${fmt(info.leaderDistance, 2)} m`],
    ['speed', `${fmt(info.speed, 2)} m/s`],
    ['vehicle links pulling', `${info.links}${info.droppedLinks ? `, ${info.droppedLinks} dropped for lack of clearance` : ''}`],
    ['total force', info.clamped ? `above f_max = ${fmt(info.fMax, 2)} N: clamped` : `within f_max = ${fmt(info.fMax, 2)} N`],
    ['clearance (eq. 3.5)', info.repulsionFelt
      ? `cone ±${fmt(info.coneHalfAngleDeg, 0)}° around the repulsion (ξ_max1 = ${info.xiMax}); the leader is ${info.leaderClear ? 'inside: “clear”, whatever lies between' : 'outside: not clear'}`
      : 'no repulsion felt: every direction counts as clear'],
    ['arrow scale', `${fmt(info.arrowPx, 0)} px = ${info.arrowNewtons} N`],
    ['sensor readings', info.readings.map(([d, hit]) => (hit ? `${fmt(d, 2)} m` : '–')).join(' · ')],
  ];
  const dl = box.querySelector('#inspect-facts');
  dl.replaceChildren(...facts.flatMap(([k, v]) => {
    const dt = document.createElement('dt');
    dt.textContent = k;
    const dd = document.createElement('dd');
    dd.textContent = v;
    return [dt, dd];
  }));
}
