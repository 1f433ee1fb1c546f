// End-to-end tests of every lesson as a student plays it: for each lesson
// of lessons/, steps opened by their address, the change the step asks for
// made in the page's own parameter form, Play at ×8, and at least two of the
// lesson's challenges seen done live — the same changes tests/tests/lessons.rs
// shows the core meets them with. (The U trap's own test, in lessons.mjs,
// also shows a challenge refusing to be done until the right change.) Run
// by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { open, setField, core, PATIENCE } from './harness.mjs';

// lesson → [step (from 1), changes as key=value, challenges it then meets].
const PLAYS = {
  potentials: [[1, [], ['rest']], [2, ['potential.vehicle.xi=0.3'], ['quick']]],
  energy: [[1, [], ['kept', 'close-call']], [2, ['robot.kappa=0.5'], ['calm', 'fastest']]],
  hierarchy: [[1, [], ['graze']], [2, ['robot.kappa=3'], ['no-touch']]],
  differential: [[1, [], ['together']], [2, ['robot.hp_alpha=0.1'], ['spin-out']]],
  controllers: [[2, ['safety.filter=cbf'], ['safe', 'light-touch']]],
  tracklog: [[1, [], ['trigger', 'back-again']], [2, ['tracking.mode=v3'], ['out-clean']]],
};

/** Plays step `step` of `lesson` after `changes`, and waits for each of `challenges` to show as done. */
async function play(lesson, step, changes, challenges) {
  const page = await open(`/?lesson=${lesson}&step=${step}`);
  await page.waitForFunction(() => document.querySelectorAll('[id^=challenge-]').length > 0, null, PATIENCE);
  for (const change of changes) {
    const [key, value] = change.split('=');
    assert.equal(await page.isDisabled(`[data-key="${key}"]`), false, `${lesson} step ${step}: ${key} is not locked`);
    await setField(page, key, value);
    const now = key.split('.').reduce((o, k) => o?.[k], await core(page));
    assert.equal(String(now), value, `${lesson} step ${step}: the core has ${key} = ${value}`);
  }
  await page.selectOption('#speed', '8');
  await page.click('#play');
  for (const id of challenges) {
    await page.waitForFunction((id) => document.getElementById(`challenge-${id}`)?.dataset.met === 'true', id, PATIENCE);
  }
  assert.deepEqual(page.errors, [], `${lesson} step ${step}: no error on the page`);
}

export default Object.fromEntries(Object.entries(PLAYS).map(([lesson, plays]) => [
  `the ${lesson} lesson: a student meets ${plays.flatMap((p) => p[2]).join(', ')}`,
  async () => {
    for (const [step, changes, challenges] of plays) await play(lesson, step, changes, challenges);
    assert.ok(plays.flatMap((p) => p[2]).length >= 2, 'two challenges or more');
  },
]));
