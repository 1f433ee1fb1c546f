// End-to-end tests of the presets: one loads and draws its robots, the menu
// loads another, an unknown name opens the default with a notice, and the
// 45-robot formation of Fig. 5.2 runs and draws; a preset chosen while
// comparing closes the comparison and opens.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, countColour, waitForColour, waitForSteps, bodies, shots } from './harness.mjs';

export default {
  async 'a preset loads and draws its robots'() {
    const page = await open('/?preset=test8');
    await waitForColour(page, [20, 170, 40], 50);
    assert.ok(await countColour(page, [20, 170, 40]) > 50, 'green robots on the canvas');
    assert.ok(await countColour(page, [220, 20, 20]) > 10, 'a red leader on the canvas');
    assert.ok(await countColour(page, [0, 0, 0], 20) > 1000, 'black obstacles on the canvas');
    assert.equal((await bodies(page)).length, 5);
    assert.match(await page.textContent('#figure'), /Fig\. 5\.11/);
    await page.screenshot({ path: join(shots, 'preset.png') });
    // Choosing from the menu loads that preset.
    await page.selectOption('#preset', 'test6');
    await page.waitForFunction(() => window.formica.views().center.length === 2 * 29);
    assert.match(await page.textContent('#figure'), /Fig\. 5\.7/);
    assert.deepEqual(page.errors, []);
  },

  async 'the 45-robot formation of Fig. 5.2 runs and draws'() {
    const page = await open('/?preset=test1-45');
    await page.click('#play');
    // Issue 20: a fixed 1.5 s here once saw fewer than 50 steps on a loaded machine.
    await waitForSteps(page, 50); // it runs
    assert.equal((await bodies(page)).length, 46);
    await waitForColour(page, [20, 170, 40], 45 * 20);
    assert.ok(await countColour(page, [20, 170, 40]) > 45 * 20, 'every robot drawn');
    await page.screenshot({ path: join(shots, 'formation-45.png') });
  },

  async 'an unknown preset opens the default one with a notice'() {
    for (const path of ['/?preset=nope', '/?embed=1&preset=nope']) {
      const page = await open(path);
      assert.match(await page.textContent('#error'), /nope/, path);
      await page.click('#play');
      await waitForSteps(page, 3); // the page runs
      await page.click('#play');
      await page.click('#step');
    }
  },

  async 'a preset chosen while comparing closes the comparison and opens'() {
    // The comparison once closed after the old run was freed, and refitting
    // the canvas to that run's world trapped: the page rebuilt the old run.
    const page = await open('/?preset=bottle-1');
    await page.click('#compare');
    await page.waitForFunction(() => window.formica.other !== null);
    await page.selectOption('#preset', 'test1');
    await page.waitForFunction(() => window.formica.views().center.length === 2 * 6);
    assert.match(await page.textContent('#figure'), /Fig\. 5\.1\b/);
    assert.equal(await page.evaluate(() => window.formica.other), null, 'the comparison closed');
    assert.ok(await page.isHidden('#world-b'));
    assert.ok(await page.isHidden('#error'), await page.textContent('#error'));
    assert.deepEqual(page.errors, []);
  },
};
