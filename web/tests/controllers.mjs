// End-to-end tests of the Controller group and what hangs on it: the
// controller, safety-filter and comms keys where a teacher finds them,
// labelled, applied live and carried by a share link; a controller that cannot be built
// refused beside its menu while the page runs on; the safety filter's
// readout; the comms overlay; and the compare view across controllers and
// filters. Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { join } from 'node:path';
import { open, setField, fieldState, core, waitForSteps, shots, PATIENCE } from './harness.mjs';

/**
 * Pixels of the world canvas of the comms overlay's hue: `--comms` of the
 * palette (core/src/observe/render/style.rs, #eb6e00, hue 28°), which main.js
 * draws thin and see-through, so its pixels are blends of it. No other
 * colour of the palette has a hue within 10° of it (red 0°, yellow 48°).
 */
const commsPixels = (page) => page.evaluate(() => {
  const c = document.getElementById('world');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) {
    const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
    const max = Math.max(r, g, b);
    const min = Math.min(r, g, b);
    if (max !== r || max - min < 60) continue; // grey, or not of the red side
    const hue = 60 * ((g - b) / (max - min));
    if (hue > 18 && hue < 38) n++;
  }
  return n;
});

/** The menu's options of the field of `key`, or its tag when it is no menu. */
const options = (page, key) => page.evaluate((key) => {
  const el = document.querySelector(`[data-key="${key}"]`);
  return el.tagName === 'SELECT' ? [...el.options].map((o) => o.value) : el.tagName;
}, key);

/** The share link the page makes now, as the path a fresh page opens. */
async function linkNow(page) {
  await page.click('#copy-link');
  const link = await page.inputValue('#link');
  return link.slice(link.indexOf('/', 8));
}

export default {
  async 'the controller group holds the control keys, labelled and applied live, and a link carries them'() {
    const page = await open('/?preset=test5');
    assert.deepEqual(await options(page, 'controller.kind'), ['potential', 'flocking', 'rigidity', 'script']);
    assert.deepEqual(await options(page, 'safety.filter'), ['none', 'cbf', 'orca']);
    for (const key of ['controller.kind', 'safety.filter', 'comms.range_m', 'comms.loss', 'comms.burst', 'comms.latency_steps']) {
      const where = await page.evaluate((key) => {
        const el = document.querySelector(`[data-key="${key}"]`);
        return { group: el.closest('section').getAttribute('aria-label'), label: el.closest('label')?.textContent.trim() ?? '' };
      }, key);
      assert.equal(where.group, 'Controller', `${key} sits in the Controller group`);
      assert.ok(where.label.startsWith(key.split('.').at(-1)), `${key} is labelled: “${where.label}”`);
    }
    assert.equal(await page.locator('#params [data-key="safety.filter"]').count(), 0, 'not in the Parameters panel twice');
    await setField(page, 'safety.filter', 'cbf');
    await setField(page, 'comms.latency_steps', '2');
    assert.equal((await core(page)).safety.filter, 'cbf');
    assert.equal((await core(page)).comms.latency_steps, 2);
    await setField(page, 'comms.loss', '2');
    const loss = await fieldState(page, 'comms.loss');
    assert.ok(loss.invalid && /comms\.loss/.test(loss.error) && /\[0, 1\]/.test(loss.error), JSON.stringify(loss));
    assert.equal((await core(page)).comms.loss, 0, 'a refused value changes nothing');
    await page.evaluate(() => window.formica.sim.step(5));
    const fresh = await open(await linkNow(page));
    await fresh.evaluate(() => window.formica.sim.step(5));
    const back = await core(fresh);
    assert.equal(back.safety.filter, 'cbf', 'the link carries the filter');
    assert.equal(back.comms.latency_steps, 2, 'the link carries the latency');
    assert.equal((await fieldState(fresh, 'safety.filter')).value, 'cbf', 'and the menu shows it');
  },

  async 'a controller that cannot be built is refused beside its menu and the page runs on'() {
    const page = await open('/?preset=test5');
    // The rigidity law with a shape of one slot for 22 robots. (A script law
    // with no text to run is no longer refused: the page gives it the
    // example law, editors.mjs.)
    await setField(page, 'controller.shape', '[[-3, 0]]');
    assert.deepEqual((await core(page)).controller.shape, [[-3, 0]], 'a shape the potential law does not use');
    await setField(page, 'controller.kind', 'rigidity');
    const kind = await fieldState(page, 'controller.kind');
    assert.ok(kind.invalid && /controller\.shape/.test(kind.error) && /1 slots for 22 robots/.test(kind.error), JSON.stringify(kind));
    assert.equal((await core(page)).controller.kind, 'potential', 'the law in force stays');
    assert.ok(await page.isHidden('#error'), 'said beside the menu, not in the page-wide box');
    await page.click('#play');
    await waitForSteps(page, 20);
    assert.deepEqual(page.errors, []);
  },

  async 'a safety filter counts its interventions on Test 5'() {
    const page = await open('/?preset=test5');
    assert.equal(await page.textContent('#r-safety'), 'off');
    await setField(page, 'safety.filter', 'cbf');
    await page.click('#play');
    await page.waitForFunction(() => {
      const m = /cbf: (\d+) interventions · (\d+) infeasible · min separation \d/.exec(document.getElementById('r-safety').textContent);
      return m && Number(m[1]) > 0;
    }, null, PATIENCE);
    assert.ok((await page.evaluate(() => window.formica.sim.safetyCounts()))[0] > 0);
  },

  async 'the comms overlay draws who hears whom'() {
    const page = await open('/?preset=test5');
    // Under the thesis kernel with ideal comms nobody listens; a radio range makes them.
    await setField(page, 'comms.range_m', '6');
    await page.evaluate(() => window.formica.sim.step(3));
    const pairs = await page.evaluate(() => window.formica.sim.heardLines(100000).length / 4);
    assert.ok(pairs > 0, 'someone heard someone');
    const before = await commsPixels(page);
    await page.check('#show-comms');
    // Ticking the box redraws at once (main.js), so the frame is there to read.
    const after = await commsPixels(page);
    assert.ok(after > before + 500, `the overlay's pixels: ${before} without it, ${after} with it`);
    await page.locator('#world').screenshot({ path: join(shots, 'comms-overlay.png') });
    // The inspected robot: its lines and its neighbours', fewer than everyone's.
    await page.evaluate(() => window.formica.sim.select(0));
    const mine = await page.evaluate(() => window.formica.sim.heardLines(100000).length / 4);
    assert.ok(mine > 0 && mine <= pairs, `${mine} of ${pairs}`);
    assert.equal(await page.evaluate(() => { window.formica.sim.select(-1); return window.formica.sim.heardLines(7).length; }), 28, 'the cap holds');
    assert.deepEqual(page.errors, []);
  },

  async 'the compare view runs two controller and filter variants side by side'() {
    const page = await open('/?preset=test5');
    await setField(page, 'safety.filter', 'orca');
    await page.selectOption('#compare-mode', 'off');
    await page.selectOption('#compare-filter', 'cbf');
    assert.equal(await page.getAttribute('#compare-filter', 'aria-label'), 'Safety filter of the second run');
    await page.click('#compare');
    await page.waitForFunction(() => window.formica.other && !document.getElementById('compare-box').hidden);
    const [a, b] = await page.evaluate(() => [window.formica.sim.params(), window.formica.other.params()]);
    assert.equal(a.safety.filter, 'orca');
    assert.equal(b.safety.filter, 'cbf');
    assert.equal(b.controller.kind, a.controller.kind);
    // An edit reaches both runs, each keeping its own filter.
    await setField(page, 'robot.kappa', '3');
    const [a2, b2] = await page.evaluate(() => [window.formica.sim.params(), window.formica.other.params()]);
    assert.deepEqual([a2.robot.kappa, b2.robot.kappa, a2.safety.filter, b2.safety.filter], [3, 3, 'orca', 'cbf']);
    await page.click('#play');
    await page.waitForFunction(() => window.formica.sim.steps() > 20 && window.formica.other.steps() > 20, null, PATIENCE);
    await page.waitForFunction(() => /cbf/.test(document.getElementById('label-b').textContent)
      && /orca/.test(document.getElementById('label-a').textContent), null, PATIENCE);
    // The link reopens the comparison with the second run's filter.
    const fresh = await open(await linkNow(page));
    await fresh.waitForFunction(() => window.formica.other);
    assert.equal(await fresh.evaluate(() => window.formica.other.params().safety.filter), 'cbf');
    assert.deepEqual(page.errors, []);
    assert.deepEqual(fresh.errors, []);
  },
};
