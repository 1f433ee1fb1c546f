// End-to-end tests of the lesson player (lesson.js): a lesson opened by its
// address, played as a student plays it — Play, a parameter changed in the
// panel — with its challenges done live only after the right change; the
// step's locks and sections; Reset this step; the words in Portuguese; the
// progress kept and exported; a lesson that does not exist. Run by e2e.mjs
// over harness.mjs.

import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { open, setField, core, shots, PATIENCE } from './harness.mjs';

/** Whether the challenge `id` shows as done. */
const met = (page, id) => page.evaluate((id) => document.getElementById(`challenge-${id}`).dataset.met === 'true', id);

/** Plays at ×8, the way a student in a hurry would. */
async function playFast(page) {
  await page.selectOption('#speed', '8');
  await page.click('#play');
}

export default {
  async 'a lesson challenge is done only after the right change, and its step resets exactly'() {
    const page = await open('/?lesson=u-trap&step=2');
    assert.equal(await page.textContent('#lesson-step'), 'Step 2 of 3');
    assert.equal((await core(page)).tracking.mode, 'off', 'the step starts with its settings');
    // The step shows run, overlays, params and plots; not the Controller group.
    assert.equal(await page.isVisible('[data-section=controls]'), false);
    assert.equal(await page.isVisible('[data-section=params]'), true);
    assert.equal(await page.isDisabled('[data-key="goal.radius"]'), true, 'the goal is locked');
    assert.equal(await page.isDisabled('[data-key="tracking.mode"]'), false);
    // Without a change nobody gets out: past 40 s, still not done.
    await playFast(page);
    await page.waitForFunction(() => window.formica.sim.time() > 40, null, PATIENCE);
    assert.equal(await met(page, 'out'), false);
    assert.equal(await met(page, 'cleanly'), false);
    // Reset this step: back to its start, every challenge open again.
    await page.click('#lesson-reset');
    assert.equal(await page.evaluate(() => window.formica.sim.time()), 0);
    assert.equal(await page.evaluate(() => window.formica.playing), false, 'a reset pauses');
    // The right change, at the step's start, then Play.
    await setField(page, 'tracking.mode', 'v3');
    assert.equal((await core(page)).tracking.mode, 'v3');
    await playFast(page);
    await page.waitForFunction(() => document.getElementById('challenge-out').dataset.met === 'true', null, PATIENCE);
    await page.waitForFunction(() => document.getElementById('challenge-cleanly').dataset.met === 'true', null, PATIENCE);
    const state = await page.textContent('#challenge-out .challenge-state');
    assert.match(state, /^Done · done at 2\d\.\d s$/, state);
    assert.equal(await page.isVisible('#challenge-out .challenge-done'), true, 'what it shows, once done');
    await page.screenshot({ path: join(shots, 'lesson-done.png') });
    // Kept in this browser with the run's link, and exported as a file.
    const kept = await page.evaluate(() => JSON.parse(localStorage.getItem('formica-lesson-progress')));
    assert.ok(kept['u-trap'].out.link.length > 20, JSON.stringify(kept));
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#lesson-export')]);
    const file = JSON.parse(await readFile(await download.path(), 'utf8'));
    assert.equal(file.lesson, 'u-trap');
    assert.deepEqual(Object.keys(file.challenges).sort(), ['cleanly', 'out']);
    assert.deepEqual(page.errors, []);
  },

  async 'a lesson steps through its steps with their locks, and reads in Portuguese'() {
    const page = await open('/?lesson=u-trap');
    assert.equal(await page.textContent('#lesson-step'), 'Step 1 of 3');
    assert.equal(await page.isDisabled('[data-key="tracking.mode"]'), true, 'step 1 locks the mode');
    await page.click('#lesson-next');
    assert.equal(await page.textContent('#lesson-step'), 'Step 2 of 3');
    assert.equal(await page.isDisabled('[data-key="tracking.mode"]'), false, 'step 2 does not');
    await page.click('#lesson-next');
    assert.equal((await core(page)).tracking.mode, 'v2', 'step 3 starts under Version II');
    assert.equal(await page.evaluate(() => window.formica.sim.selected()), 0, 'and inspects its robot');
    assert.equal(await page.isDisabled('#lesson-next'), true);
    const pt = await open('/?lesson=u-trap&lang=pt');
    assert.equal(await pt.getAttribute('html', 'lang'), 'pt');
    assert.match(await pt.textContent('#lesson h2'), /^A armadilha em U/);
    assert.equal(await pt.textContent('#lesson-step'), 'Passo 1 de 3');
    assert.match(await pt.textContent('#challenge-stuck h4'), /Ninguém sai/);
  },

  async 'a lesson that does not exist is said, and the page runs on'() {
    const page = await open('/?lesson=no-such-lesson');
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error'), /no lesson `no-such-lesson`: there are potentials, .*u-trap/);
    assert.equal(await page.isHidden('#lesson'), true);
    await page.evaluate(() => window.formica.sim.step(5));
    assert.equal(await page.evaluate(() => window.formica.sim.steps()), 5);
  },
};
