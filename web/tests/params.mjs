// End-to-end tests of the parameter panel as a view of the core: edits apply
// live, a refused value is explained beside its own field and blocks no
// other, keys with a few names are menus, the panel follows replays and
// resets, and the preset's and the thesis's parameters come back on request.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, setField, fieldState, core, PATIENCE, root } from './harness.mjs';

export default {
  async 'parameters apply live and bad values are refused'() {
    const page = await open('/?preset=test8');
    await page.fill('input[data-key="robot.kappa"]', '3.5');
    await page.dispatchEvent('input[data-key="robot.kappa"]', 'change');
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.kappa), 3.5);
    await page.fill('input[data-key="robot.radius"]', '-1');
    await page.dispatchEvent('input[data-key="robot.radius"]', 'change');
    // The reason sits next to the field, not in the page-wide error box.
    assert.match(await page.textContent('#error-robot-radius'), /robot\.radius/);
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.radius), 0.25, 'unchanged');
    await page.click('#defaults');
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.kappa), 2);
  },

  async 'keys with a few names are menus of those names'() {
    const page = await open('/?preset=test1');
    for (const [key, names] of [['potential.kind', ['spring', 'constant', 'log']], ['robot.kind', ['holonomic', 'differential']], ['tracking.mode', ['off', 'v1', 'v2', 'v3', 'navigation']]]) {
      const options = await page.evaluate((key) => {
        const el = document.querySelector(`[data-key="${key}"]`);
        return el.tagName === 'SELECT' ? [...el.options].map((o) => o.value) : el.tagName;
      }, key);
      assert.deepEqual(options, names, key);
    }
  },

  async 'a bad value blocks no other edit and says what is wrong next to its field'() {
    const page = await open('/?preset=test1');
    await setField(page, 'robot.radius', '-1');
    let radius = await fieldState(page, 'robot.radius');
    assert.ok(radius.invalid && /radius/.test(radius.error) && /above 0/.test(radius.error), JSON.stringify(radius));
    await setField(page, 'robot.kappa', '3');
    assert.equal((await core(page)).robot.kappa, 3, 'κ applied despite the bad radius');
    assert.equal((await fieldState(page, 'robot.kappa')).invalid, false);
    await setField(page, 'robot.radius', '0.3');
    radius = await fieldState(page, 'robot.radius');
    assert.ok(!radius.invalid && radius.error === '', JSON.stringify(radius));
    assert.equal((await core(page)).robot.radius, 0.3);
    await setField(page, 'robot.kappa', 'abc');
    assert.match((await fieldState(page, 'robot.kappa')).error, /not a number/);
    await setField(page, 'robot.kappa', '1e400');
    assert.match((await fieldState(page, 'robot.kappa')).error, /too large/);
    assert.equal((await core(page)).robot.kappa, 3, 'a refused value changes nothing');
    await setField(page, 'tracking.log_len', '2.5');
    const len = await fieldState(page, 'tracking.log_len');
    assert.ok(/whole number/.test(len.error) && !/line \d|column/.test(len.error), len.error);
  },

  async 'the panel shows what the core has, through replays and resets'() {
    const page = await open('/?preset=test1');
    await page.evaluate(() => window.formica.sim.step(30));
    await setField(page, 'robot.kappa', '7');
    await page.evaluate(() => window.formica.sim.step(30));
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const fresh = await open(link.slice(link.indexOf('/', 8)));
    assert.equal((await fieldState(fresh, 'robot.kappa')).value, '2', 'the link starts at κ = 2');
    await fresh.evaluate(() => window.formica.sim.step(45));
    assert.equal((await core(fresh)).robot.kappa, 7);
    // The panel follows the core at its next readout.
    await fresh.waitForFunction(() => document.querySelector('[data-key="robot.kappa"]').value === '7', null, PATIENCE);
    await setField(fresh, 'robot.v_max', '5');
    assert.equal((await core(fresh)).robot.kappa, 7, 'another edit keeps the replayed κ');
    await fresh.click('#reset');
    assert.equal((await core(fresh)).robot.kappa, 2);
    assert.equal((await fieldState(fresh, 'robot.kappa')).value, '2', 'reset shows the start');
  },

  async 'reset to this preset brings back the preset, thesis defaults the thesis'() {
    const page = await open('/?preset=test11');
    await setField(page, 'potential.leader.xi', '0.3');
    assert.equal((await core(page)).potential.leader.xi, 0.3);
    await page.click('#preset-params');
    assert.equal((await core(page)).potential.leader.xi, 0.1, 'Test 11 has ξ = 0.1');
    assert.equal((await fieldState(page, 'potential.leader.xi')).value, '0.1');
    await page.click('#defaults');
    assert.equal((await core(page)).potential.leader.xi, 0.05, 'the thesis default');
    await page.setInputFiles('#upload', join(root, 'worlds/field.png'));
    await page.waitForFunction(() => window.formica.views().center.length === 10);
    assert.ok(await page.isDisabled('#preset-params'), 'no preset behind an upload');
  },
};
