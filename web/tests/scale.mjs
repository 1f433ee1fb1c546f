// End-to-end tests of the page at scale and at rest: the 10 000-robot swarm
// with its leader dragged through it, a world over the robot limit refused,
// a paused page that does not redraw every frame, and five hundred robots
// whose links do not drown the world.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, countColour, waitForSteps, bodies, PATIENCE, shots } from './harness.mjs';

export default {
  async 'the swarm preset runs 10 000 robots with the leader dragged through it'() {
    const page = await open('/?preset=swarm');
    assert.equal((await bodies(page)).length, 10001);
    await page.click('#play');
    // Drag the leader east, as a person would.
    const box = await page.locator('#world').boundingBox();
    const [lx, ly] = (await bodies(page))[0];
    const w = await page.evaluate(() => window.formica.sim.worldWidth());
    const px = (x) => box.x + (x / w) * box.width;
    const py = (y) => box.y + box.height - (y / (w * box.height / box.width)) * box.height;
    await page.mouse.move(px(lx), py(ly));
    await page.mouse.down();
    await page.mouse.move(px(lx + 30), py(ly), { steps: 10 });
    await page.waitForFunction((lx) => window.formica.views().center[0] > lx + 1, lx, PATIENCE);
    await waitForSteps(page, 20); // it runs
    // The frame rate shows once a second of frames has been counted.
    await page.waitForFunction(() => /[\d.]+ fps/.test(document.getElementById('perf').textContent), null, PATIENCE);
    await page.mouse.up();
    const [lx1] = (await bodies(page))[0];
    assert.ok(lx1 - lx > 1, `the leader was dragged east: ${lx} → ${lx1}`);
    const perf = await page.textContent('#perf');
    const m = perf.match(/step ([\d.]+) ms · draw ([\d.]+) ms · ([\d.]+) fps/);
    assert.ok(m, `the overlay shows step time and frame rate: ${perf}`);
    assert.ok(Number(m[1]) > 0 && Number(m[3]) > 0, perf);
    await page.screenshot({ path: join(shots, 'swarm.png') });
    assert.ok(await countColour(page, [20, 170, 40]) > 20000, 'the swarm is drawn');
  },

  async 'a world over the robot limit is refused naming the limit and the page runs on'() {
    const page = await open('/?preset=test1');
    // 1100 × 1000 pixels, a robot every second pixel both ways: 275 000 robots.
    const [b64, count] = await page.evaluate(() => {
      const c = document.createElement('canvas');
      c.width = 1100; c.height = 1000;
      const g = c.getContext('2d');
      g.fillStyle = '#fff'; g.fillRect(0, 0, 1100, 1000);
      g.fillStyle = '#ff0000'; g.fillRect(2, 2, 1, 1);
      g.fillStyle = '#00ff00';
      let n = 0; // off the bitmap's edge, which counts as obstacle
      for (let y = 6; y < 996; y += 2) for (let x = 4; x < 1096; x += 2) { g.fillRect(x, y, 1, 1); n++; }
      return [c.toDataURL('image/png').split(',')[1], n];
    });
    assert.ok(count > 250000, `${count} robots`);
    await page.setInputFiles('#upload', { name: 'crowd.png', mimeType: 'image/png', buffer: Buffer.from(b64, 'base64') });
    await page.waitForSelector('#error:not([hidden])');
    const text = await page.textContent('#error');
    // Counting stops at one over the limit, so the error names the limit.
    assert.match(text, /more robots than the limit of 250000 \(MAX_ROBOTS\)/, text);
    assert.equal((await bodies(page)).length, 6, 'the old world stays');
    await page.click('#play');
    await waitForSteps(page, 5); // still running
  },

  async 'a paused page does not redraw every frame'() {
    const page = await open('/?preset=test1');
    const draws = await page.evaluate(async () => {
      const sim = window.formica.sim;
      let n = 0;
      const draw = sim.draw.bind(sim);
      sim.draw = (...a) => { n++; return draw(...a); };
      // A fixed second on purpose: what is measured is an upper bound on the
      // draws in a window of time, not progress, and a slow machine only
      // draws fewer.
      await new Promise((ok) => setTimeout(ok, 1000));
      return n;
    });
    assert.ok(draws <= 6, `${draws} draws in a paused second`);
  },

  async 'five hundred robots do not drown the world in link lines'() {
    const page = await open('/?preset=test1');
    const b64 = await page.evaluate(() => {
      const c = document.createElement('canvas');
      c.width = 400; c.height = 300;
      const g = c.getContext('2d');
      g.fillStyle = '#fff'; g.fillRect(0, 0, 400, 300);
      g.fillStyle = '#ff0000'; g.fillRect(200, 150, 1, 1);
      g.fillStyle = '#00ff00';
      let n = 0;
      for (let y = 40; y < 260 && n < 500; y += 8) for (let x = 40; x < 360 && n < 500; x += 8) { if (Math.abs(x - 200) + Math.abs(y - 150) > 6) { g.fillRect(x, y, 1, 1); n++; } }
      return c.toDataURL('image/png').split(',')[1];
    });
    await page.setInputFiles('#upload', { name: 'crowd.png', mimeType: 'image/png', buffer: Buffer.from(b64, 'base64') });
    await page.waitForFunction(() => window.formica.views().center.length === 2 * 501);
    assert.ok(await page.isChecked('input[data-overlay="1"]'), 'links on');
    const area = await page.evaluate(() => { const c = document.getElementById('world'); return c.width * c.height; });
    const blue = await countColour(page, [30, 60, 220], 60);
    assert.ok(blue < 0.02 * area, `link blue covers ${(100 * blue / area).toFixed(1)} % of the world`);
  },
};
