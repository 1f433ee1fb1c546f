// End-to-end tests of what a teacher meets first (issue 23, point 8): each
// fixed defect of the page as a teacher or a student found it, pinned so it
// stays fixed. Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { open, phone, PATIENCE } from './harness.mjs';

export default {
  async 'an embed that shows the inspector shows its facts'() {
    const page = await open('/?embed=1&controls=run,inspector&preset=test11&inspect=1');
    await page.evaluate(() => window.formica.sim.step(20));
    await page.waitForFunction(() => document.querySelectorAll('#inspect-facts dt').length > 0, null, PATIENCE);
    assert.equal(await page.isVisible('#inspect-facts'), true, 'the facts show');
    assert.equal(await page.isVisible('.run .readouts'), false, 'the run readouts stay hidden in an embed');
  },

  async 'a phone shows the hint for fingers, a desktop the one for keys and the wheel'() {
    const hand = await phone('/?preset=test11');
    assert.equal(await hand.isVisible('.hint-touch'), true, 'the phone has its hint');
    assert.match(await hand.textContent('.hint-touch'), /two fingers zoom and pan/);
    assert.equal(await hand.isVisible('.hint-desktop'), false);
    const desk = await open('/?preset=test11');
    assert.equal(await desk.isVisible('.hint-desktop'), true);
    assert.equal(await desk.isVisible('.hint-touch'), false);
  },

  async 'the world goes full screen for a class and back'() {
    const page = await open('/?preset=test11');
    await page.click('#fullscreen');
    await page.waitForFunction(() => document.fullscreenElement?.id === 'stage', null, PATIENCE);
    await page.evaluate(() => window.formica.sim.step(3));
    await page.click('#fullscreen');
    await page.waitForFunction(() => document.fullscreenElement === null, null, PATIENCE);
  },
};
