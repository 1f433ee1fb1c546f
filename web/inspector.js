// The inspector's side panel: the selected robot's force terms with their
// colours (the arrows on the world use the same), its sensor readings and
// the clearance test of eq. 3.5 — numbers from the core, shown as text.

import { t, named, number, mark } from './i18n.js';

const fmt = (v, digits = 3) => (Number.isFinite(v) ? number(v, digits) : '—');

/** Fills `box` from the core's inspection object (or clears it for null). */
export function showInspection(box, info) {
  if (!info) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  const rows = info.terms.map((term) => {
    const tr = document.createElement('tr');
    const swatch = document.createElement('i');
    swatch.className = 'swatch';
    swatch.style.background = term.colour;
    const name = document.createElement('td');
    name.append(swatch, named('term', term.name));
    const cells = [name, ...[term.magnitude, term.x, term.y].map((v) => {
      const td = document.createElement('td');
      td.textContent = fmt(v);
      return td;
    })];
    tr.append(...cells);
    return tr;
  });
  box.querySelector('#inspect-terms').replaceChildren(...rows);
  const facts = [
    [t('inspector.robot'), t('inspector.robotIs', { n: info.robot + 1, kind: named('choice', info.kind) })],
    [t('inspector.follows'), info.tracking ? t('inspector.followsLog') : t('inspector.followsLeader')],
    [t('inspector.distance'), `${fmt(info.leaderDistance, 2)} m`],
    [t('inspector.speed'), `${fmt(info.speed, 2)} m/s`],
    [t('inspector.links'), `${info.links}${info.droppedLinks ? t('inspector.dropped', { n: info.droppedLinks }) : ''}`],
    [t('inspector.total'), info.clamped ? t('inspector.clamped', { f: fmt(info.fMax, 2) }) : t('inspector.within', { f: fmt(info.fMax, 2) })],
    [t('inspector.clearance'), info.repulsionFelt
      ? t('inspector.cone', { angle: fmt(info.coneHalfAngleDeg, 0), xi: mark(String(info.xiMax)), where: info.leaderClear ? t('inspector.inside') : t('inspector.outside') })
      : t('inspector.noRepulsion')],
    [t('inspector.arrows'), t('inspector.arrowScale', { px: fmt(info.arrowPx, 0), n: mark(String(info.arrowNewtons)) })],
    [t('inspector.readings'), info.readings.map(([d, hit]) => (hit ? `${fmt(d, 2)} m` : '–')).join(' · ')],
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
