// End-to-end tests of driving the leader: a mouse drag that the followers
// follow, the arrow keys, a gamepad stick, Space to play and pause, and taking
// the drive over from the replay a reset arms.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, bodies, driveLeader, toPage, mean, PATIENCE, shots } from './harness.mjs';

export default {
  async 'dragging the leader moves it, and the followers after it'() {
    const page = await open('/?preset=test1');
    await page.selectOption('#speed', '4');
    const before = await bodies(page);
    const from = await toPage(page, before[0]);
    const to = await toPage(page, [before[0][0] + 8, before[0][1]]);
    await page.mouse.move(from[0], from[1]);
    await page.mouse.down();
    await page.mouse.move(to[0], to[1], { steps: 10 });
    // Held until the leader has gone 5 m and the followers 3 m on average, however slowly the page steps.
    await page.waitForFunction((before) => {
      const c = window.formica.views().center;
      let dx = 0;
      for (let i = 2; i < c.length; i += 2) dx += c[i] - before[i / 2][0];
      return c[0] - before[0][0] > 5 && dx / (c.length / 2 - 1) > 3;
    }, before, PATIENCE);
    await page.mouse.up();
    const after = await bodies(page);
    assert.ok(after[0][0] - before[0][0] > 5, `leader moved right: ${before[0][0]} → ${after[0][0]}`);
    const dx = mean(after.slice(1).map((p, i) => p[0] - before[i + 1][0]));
    assert.ok(dx > 3, `followers moved after it by ${dx} m`);
    await page.screenshot({ path: join(shots, 'drag.png') });
  },

  async 'arrow keys and a gamepad drive the leader'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    const x0 = (await bodies(page))[0][0];
    await driveLeader(page, 'ArrowRight', 1);
    const x1 = (await bodies(page))[0][0];
    assert.ok(x1 - x0 > 0.8, `keys: ${x0} → ${x1}`);
    // A gamepad whose stick points left.
    // Space pauses and plays.
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => window.formica.playing), false, 'Space paused');
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => window.formica.playing), true, 'Space plays');
    const pad = await open('/?preset=test1', () => {
      navigator.getGamepads = () => [{ axes: [-0.9, 0], buttons: [], connected: true }];
    });
    await pad.click('#play');
    const g0 = (await bodies(pad))[0][0];
    await pad.waitForFunction((g0) => window.formica.views().center[0] < g0 - 0.8, g0, PATIENCE);
    const g1 = (await bodies(pad))[0][0];
    assert.ok(g0 - g1 > 0.8, `gamepad: ${g0} → ${g1}`);
  },

  async 'after a reset the user can take over the replayed drive'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    await driveLeader(page, 'ArrowUp', 0.5);
    await page.click('#reset');
    // Reset keeps the run playing: the recorded drive replays at once.
    assert.ok(await page.evaluate(() => window.formica.playing), 'still playing after reset');
    assert.ok(await page.evaluate(() => window.formica.sim.replaying()), 'the drive replays');
    const y0 = (await bodies(page))[0][1];
    await driveLeader(page, 'ArrowDown', 0.5);
    assert.equal(await page.evaluate(() => window.formica.sim.replaying()), false, 'the recording is cut');
    const y1 = (await bodies(page))[0][1];
    assert.ok(y1 < y0 - 0.3, `the leader follows the key: ${y0} → ${y1}`);
  },
};
