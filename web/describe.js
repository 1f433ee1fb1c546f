// The formation in words, for a screen reader or anyone who cannot see the
// canvas: asked for with a button (never read out by itself, since the
// state changes every frame), and put in a polite live region.

import { t, tn, number } from './i18n.js';

/**
 * One sentence describing the run `sim` now, its body centres `center`
 * (x, y pairs in metres, the leader first), in the page's language.
 */
export function describeFormation(sim, center) {
  const n = center.length / 2 - 1;
  const [lx, ly] = [center[0], center[1]];
  let sum = 0;
  for (let i = 2; i < center.length; i += 2) sum += Math.hypot(center[i] - lx, center[i + 1] - ly);
  const tracking = sim.trackingCount();
  const parts = [tn('describe.bodies', n), tracking === 0 ? t('describe.noneTracking') : tn('describe.tracking', tracking)];
  const nearest = sim.minSeparation();
  if (Number.isFinite(nearest)) parts.push(t('describe.nearest', { d: number(nearest, 1) }));
  parts.push(t('describe.leader', { x: number(lx, 1), y: number(ly, 1) }));
  if (n > 0) parts.push(t('describe.spread', { d: number(sum / n, 1) }));
  if (sim.params().goal) parts.push(t('describe.goal', { k: sim.inGoal(), n }));
  const text = `${parts.join(', ')} (${t('describe.time', { t: number(sim.time(), 1) })}).`;
  return text.charAt(0).toUpperCase() + text.slice(1);
}
