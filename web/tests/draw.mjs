// End-to-end tests of what the world canvas draws: the overlays (rays,
// links, the track log, repulsion) switched on and off, and differential
// robots with their wheel axis and holonomic point.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, countColour, waitForColour, bodies, shots } from './harness.mjs';

export default {
  async 'overlays switch rays, links and the track log on and off'() {
    const page = await open('/?preset=test11');
    await page.evaluate(() => window.formica.sim.step(300)); // 3 s: the robots are inside the U, their rays on its walls
    await page.uncheck('input[data-overlay="2"]');
    const blue = await countColour(page, [30, 60, 220], 60);
    const rays = async () => [await countColour(page, [255, 120, 0], 50), await countColour(page, [202, 202, 202], 12)];
    const [hit0, miss0] = await rays();
    await page.check('input[data-overlay="2"]');
    const [hit1, miss1] = await rays();
    assert.ok(hit1 > hit0 + 5, `rays that see a wall are drawn orange: ${hit0} → ${hit1}`);
    assert.ok(miss1 > miss0 + 200, `rays that see nothing are drawn grey: ${miss0} → ${miss1}`);
    await page.uncheck('input[data-overlay="1"]');
    const blueOff = await countColour(page, [30, 60, 220], 60);
    assert.ok(blueOff < blue / 2, `links off: blue ${blue} → ${blueOff}`);
    // Run on until some robot is pushed off a wall, then show the repulsion.
    await page.evaluate(() => {
      const pushed = () => { const r = window.formica.views().repulsion; for (let i = 2; i < r.length; i += 2) if (Math.hypot(r[i], r[i + 1]) > 1) return true; return false; };
      for (let k = 0; k < 200 && !pushed(); k++) window.formica.sim.step(10);
    });
    await page.check('input[data-overlay="16"]');
    await page.check('input[data-overlay="4"]');
    await page.screenshot({ path: join(shots, 'overlays.png') });
    assert.ok(await countColour(page, [200, 0, 200], 50) > 5, 'repulsion vectors are drawn');
  },

  async 'differential robots are drawn with their wheel axis and holonomic point'() {
    const page = await open('/?preset=test12');
    await page.evaluate(() => window.formica.sim.step(300));
    // Three small robots in an 80 m world: a few pixels each (drawn by the paused page's next readout frame).
    await waitForColour(page, [30, 60, 220], 5);
    await waitForColour(page, [235, 190, 0], 2);
    const blue = await countColour(page, [30, 60, 220], 40);
    const yellow = await countColour(page, [235, 190, 0], 40);
    assert.ok(blue >= 6, `blue bodies: ${blue} pixels`);
    assert.ok(yellow >= 3, `yellow holonomic points: ${yellow} pixels`);
    await page.screenshot({ path: join(shots, 'differential.png') });
  },
};
