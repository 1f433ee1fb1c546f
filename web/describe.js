// The formation in words, for a screen reader or anyone who cannot see the
// canvas: asked for with a button (never read out by itself, since the
// state changes every frame), and put in a polite live region.

const WORDS = {
  en: {
    bodies: (n) => `${n} ${n === 1 ? 'robot' : 'robots'} and the leader`,
    tracking: (k) => (k === 0 ? 'none follows the track log' : `${k} ${k === 1 ? 'follows' : 'follow'} the track log`),
    nearest: (d) => `the nearest two bodies are ${d} m apart`,
    leader: (x, y) => `the leader is at ${x} m east, ${y} m north`,
    spread: (d) => `the robots are on average ${d} m from it`,
    goal: (k, n) => `${k} of ${n} in the goal`,
    time: (t) => `at ${t} s`,
  },
  pt: {
    bodies: (n) => `${n} ${n === 1 ? 'robô' : 'robôs'} e o líder`,
    tracking: (k) => (k === 0 ? 'nenhum segue o registo do rasto' : `${k} ${k === 1 ? 'segue' : 'seguem'} o registo do rasto`),
    nearest: (d) => `os dois corpos mais próximos estão a ${d} m`,
    leader: (x, y) => `o líder está a ${x} m para leste e ${y} m para norte`,
    spread: (d) => `os robôs estão em média a ${d} m dele`,
    goal: (k, n) => `${k} de ${n} no objetivo`,
    time: (t) => `aos ${t} s`,
  },
};

/** A number as the language writes it, to `digits` decimals. */
const number = (x, digits, lang) => x.toLocaleString(lang === 'pt' ? 'pt-PT' : 'en-GB', { minimumFractionDigits: digits, maximumFractionDigits: digits });

/**
 * One sentence describing the run `sim` now, its body centres `center`
 * (x, y pairs in metres, the leader first), in `lang` (`en` or `pt`).
 */
export function describeFormation(sim, center, lang = 'en') {
  const say = WORDS[lang] ?? WORDS.en;
  const n = center.length / 2 - 1;
  const [lx, ly] = [center[0], center[1]];
  let sum = 0;
  for (let i = 2; i < center.length; i += 2) sum += Math.hypot(center[i] - lx, center[i + 1] - ly);
  const parts = [say.bodies(n), say.tracking(sim.trackingCount())];
  const nearest = sim.minSeparation();
  if (Number.isFinite(nearest)) parts.push(say.nearest(number(nearest, 1, lang)));
  parts.push(say.leader(number(lx, 1, lang), number(ly, 1, lang)));
  if (n > 0) parts.push(say.spread(number(sum / n, 1, lang)));
  if (sim.params().goal) parts.push(say.goal(sim.inGoal(), n));
  const text = `${parts.join(', ')} (${say.time(number(sim.time(), 1, lang))}).`;
  return text.charAt(0).toUpperCase() + text.slice(1);
}
