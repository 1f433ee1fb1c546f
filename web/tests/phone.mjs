// End-to-end tests of the page on a 390 px phone: nothing overflows, and
// Play sits under the world as a touch target that a tap plays.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { phone, waitForSteps, shots } from './harness.mjs';

export default {
  async 'on a 390 px phone nothing overflows and Play is under the world'() {
    const page = await phone('/?preset=test11');
    const m = await page.evaluate(() => {
      const play = document.getElementById('play').getBoundingClientRect();
      const world = document.getElementById('world').getBoundingClientRect();
      return { width: document.documentElement.scrollWidth, play: [play.top, play.bottom, play.height], world: [world.left, world.right, world.bottom] };
    });
    assert.ok(m.width <= 390, `page ${m.width} px wide`);
    assert.ok(m.world[0] >= 0 && m.world[1] <= 390, `world inside the screen: ${m.world}`);
    assert.ok(m.play[0] > m.world[2] && m.play[1] <= 844, `Play under the world, on the first screen: ${m.play}`);
    assert.ok(m.play[2] >= 44, `Play is a 44 px touch target: ${m.play[2]}`);
    await page.tap('#play');
    await waitForSteps(page, 5); // a tap plays
    await page.screenshot({ path: join(shots, 'phone.png') });
  },
};
