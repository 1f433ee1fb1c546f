// End-to-end tests of the editing tools: the obstacle brush, the eraser,
// placing a robot, and removing the leader refused in the page's own words.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, countColour, waitForColour, bodies, toPage, PATIENCE, shots } from './harness.mjs';

export default {
  async 'painting adds an obstacle, the eraser removes it'() {
    const page = await open('/?preset=test1');
    const black0 = await countColour(page, [0, 0, 0], 20);
    await page.check('input[name=tool][value=obstacle]');
    await page.fill('#brush', '2');
    const p = await toPage(page, [5, 25]);
    await page.mouse.move(p[0], p[1]);
    await page.mouse.down();
    await page.mouse.move(p[0] + 60, p[1], { steps: 6 });
    await page.mouse.up();
    await waitForColour(page, [0, 0, 0], black0 + 500, 20);
    const black1 = await countColour(page, [0, 0, 0], 20);
    assert.ok(black1 > black0 + 500, `obstacle pixels ${black0} → ${black1}`);
    await page.screenshot({ path: join(shots, 'paint.png') });
    await page.check('input[name=tool][value=erase]');
    await page.fill('#brush', '4');
    await page.mouse.click(p[0] + 30, p[1]);
    await page.waitForFunction(([black1]) => {
      const c = document.getElementById('world');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] < 20 && d[i + 1] < 20 && d[i + 2] < 20) n++;
      return n < black1;
    }, [black1], PATIENCE);
    assert.ok(await countColour(page, [0, 0, 0], 20) < black1, 'erased');
    // A robot placed with the robot tool joins the world.
    await page.check('input[name=tool][value=robot]');
    const q = await toPage(page, [25, 22]);
    await page.mouse.click(q[0], q[1]);
    assert.equal((await bodies(page)).length, 7);
  },

  async 'removing the leader says to move it, in the words of the page, and the world stays'() {
    const page = await open('/?preset=test1');
    await page.check('input[name=tool][value=remove]');
    const box = await page.locator('#world').boundingBox();
    const [lx, ly] = (await bodies(page))[0];
    const [w, h] = await page.evaluate(() => [window.formica.sim.worldWidth(), window.formica.sim.worldHeight()]);
    await page.mouse.click(box.x + (lx / w) * box.width, box.y + (1 - ly / h) * box.height);
    const text = await page.textContent('#error');
    assert.match(text, /leader tool/i, text);
    assert.doesNotMatch(text, /red pixel/, text);
    assert.equal((await bodies(page)).length, 6, 'nothing removed');
  },
};
