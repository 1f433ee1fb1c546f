// End-to-end tests of share links: a copied link replays in a fresh page and
// natively with the same hash, a replay stops at the end of its recording
// with a verdict on the hash, and a corrupt link is an error on a page that
// still runs.
// Run by e2e.mjs over harness.mjs.

import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, waitForSteps, bodies, driveLeader, PATIENCE, shots, formica, base } from './harness.mjs';

export default {
  async 'a copied link opens in a fresh page with the same world, parameters and hash'() {
    const page = await open('/?preset=test8');
    await page.fill('input[data-key="potential.vehicle.xi"]', '0.07');
    await page.dispatchEvent('input[data-key="potential.vehicle.xi"]', 'change');
    const leaderStart = (await bodies(page))[0];
    await page.click('#play');
    await driveLeader(page, 'ArrowUp', 1);
    // Some steps after the key is let go, so the link records a stop too.
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 40);
    await page.click('#play');
    const a = await page.evaluate(() => ({ hash: window.formica.sim.hash(), steps: window.formica.sim.steps(), params: window.formica.sim.params(), png: Array.from(window.formica.sim.worldPng()) }));
    a.leaderStart = leaderStart;
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    assert.match(link, /#s=[A-Za-z0-9_-]+&h=[0-9a-f]{16}(&|$)/);
    const watch = await open(link.replace(base, ''));
    await watch.click('#play');
    await watch.waitForSelector('#replay-note:not([hidden])');
    // Waits for the replay to carry the leader up, however slowly the page steps.
    await watch.waitForFunction((y) => window.formica.views().center[1] > y + 0.3, a.leaderStart[1], PATIENCE).catch(() => {});
    const moved = await bodies(watch);
    assert.ok(moved[0][1] > a.leaderStart[1] + 0.3, `Play replays the recorded drive: y ${a.leaderStart[1]} → ${moved[0][1]}`);
    const fresh = await open(link.replace(base, ''));
    assert.match(await fresh.textContent('#figure'), /shared link/);
    await fresh.evaluate((n) => window.formica.sim.step(n), a.steps);
    const b = await fresh.evaluate(() => ({ hash: window.formica.sim.hash(), params: window.formica.sim.params(), png: Array.from(window.formica.sim.worldPng()) }));
    assert.equal(b.hash, a.hash, 'the replayed drive gives the same trajectory');
    assert.deepEqual(b.params, a.params);
    assert.deepEqual(b.png, a.png);
    await fresh.screenshot({ path: join(shots, 'shared.png') });
    const native = execFileSync(formica, ['run', '--url', link]).toString();
    assert.ok(native.includes(a.hash), `formica run --url prints ${a.hash}: ${native}`);
  },

  async 'a replay stops at the end of its recording and says whether the hash matches'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    await driveLeader(page, 'ArrowRight', 0.5);
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 20);
    await page.click('#play');
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const steps = await page.evaluate(() => window.formica.sim.steps());
    assert.match(link, /&h=[0-9a-f]{16}(&|$)/, link);
    for (const [url, says] of [[link, /match the link's/], [link.replace(/&h=[0-9a-f]{16}/, '&h=0123456789abcdef'), /differs from the link/]]) {
      const fresh = await open(url.slice(url.indexOf('/', 8)));
      await fresh.click('#play');
      await fresh.waitForFunction(() => !window.formica.playing, null, PATIENCE);
      assert.equal(await fresh.evaluate(() => window.formica.sim.steps()), steps, 'stopped at the end of the recording');
      assert.match(await fresh.textContent('#status'), says);
    }
  },

  async 'a corrupt link shows the error and the page still runs'() {
    const page = await open('/#s=AQ-this-is-not-a-scenario');
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error'), /link cannot be opened/);
    await page.screenshot({ path: join(shots, 'corrupt-link.png') });
    await page.click('#play');
    await waitForSteps(page, 10); // still running
  },
};
