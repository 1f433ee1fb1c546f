// End-to-end tests of the step worker: a run it steps — driven, painted
// on and retuned while it runs — is the run a fresh page and `formica run`
// replay from its link; the leader is dragged while the worker takes slow
// steps, the drag handled in the middle of them; and a worker that cannot
// load leaves the page stepping, with a notice saying why.
// Run by e2e.mjs over harness.mjs.

import { execFileSync } from 'node:child_process';
import assert from 'node:assert/strict';
import { open, waitForSteps, driveLeader, toPage, setField, core, PATIENCE, formica, base } from './harness.mjs';

const steppedIn = (page) => page.evaluate(() => window.formica.steppedIn);
const leader = (page) => page.evaluate(() => [...window.formica.views().center.slice(0, 2)]);

export default {
  async 'a run stepped in the worker is the run its link replays, on a page and natively'() {
    // Test 8: the leader has a body, so the stroke painted beside it pushes it.
    const page = await open('/?preset=test8&step=worker');
    await page.click('#play');
    await page.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await driveLeader(page, 'ArrowUp', 1);
    // A stroke while the worker steps: the page's run takes it, and the
    // worker is sent the run again.
    await page.check('input[name=tool][value=obstacle]');
    const [x, y] = await leader(page);
    const at = await toPage(page, [x + 1.2, y]);
    await page.mouse.click(at[0], at[1]);
    const painted = await page.evaluate(() => window.formica.sim.worldHash());
    await page.check('input[name=tool][value=drive]');
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 20);
    // And a parameter changed while it steps: recorded at the page's step.
    await page.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await setField(page, 'potential.vehicle.xi', '0.07');
    assert.equal((await core(page)).potential.vehicle.xi, 0.07);
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 40);
    await page.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await page.click('#play');
    // Paused, the page takes one step of its own (the inspector's account).
    await page.waitForFunction(() => window.formica.steppedIn === 'page', null, PATIENCE);
    const a = await page.evaluate(() => ({ hash: window.formica.sim.hash(), steps: window.formica.sim.steps(), world: window.formica.sim.worldHash() }));
    assert.equal(a.world, painted, 'the stroke is in the world');
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const fresh = await open(`${link.replace(base, '')}`);
    await fresh.evaluate((n) => window.formica.sim.step(n), a.steps);
    const b = await fresh.evaluate(() => ({ hash: window.formica.sim.hash(), world: window.formica.sim.worldHash() }));
    assert.deepEqual(b, { hash: a.hash, world: a.world }, 'the page stepping the link itself has the bits of the worker');
    const native = execFileSync(formica, ['run', '--url', link]).toString();
    assert.ok(native.includes(a.hash), `formica run --url prints ${a.hash}: ${native}`);
    // Replayed in the worker, the link stops at its end with its own hashes.
    const [address, fragment] = link.replace(base, '').split('#');
    const watch = await open(`${address}${address.includes('?') ? '&' : '?'}step=worker#${fragment}`);
    await watch.click('#play');
    await watch.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await watch.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    assert.equal(await watch.evaluate(() => window.formica.sim.steps()), a.steps, 'stopped at the end of the recording');
    assert.match(await watch.textContent('#status'), /match the link's/);
    assert.deepEqual([...page.errors, ...watch.errors], []);
  },

  async 'the leader is dragged while the worker takes a slow step'() {
    // The Swarm's 10 000 robots under the script law: a step takes a
    // good part of a second here, far longer than a frame.
    const page = await open('/?preset=swarm&step=worker');
    await page.selectOption('[data-key="controller.kind"]', 'script');
    await page.waitForFunction(() => window.formica.sim.params().controller.kind === 'script', null, PATIENCE);
    await page.click('#play');
    await page.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await page.waitForFunction(() => /steps in a worker/.test(document.getElementById('perf').textContent), null, PATIENCE);
    const from = await leader(page);
    const [px, py] = await toPage(page, from);
    await page.mouse.move(px, py);
    await page.mouse.down();
    try {
      // Moves on until the page has handled some in the middle of a step,
      // and the leader has followed the drag.
      for (let i = 1; i <= 300; i++) {
        await page.mouse.move(px + Math.min(2 * i, 150), py);
        const done = await page.evaluate((x0) => window.formica.dragsDuringSteps >= 5 && window.formica.views().center[0] > x0 + 0.5, from[0]);
        if (done) break;
      }
      await page.waitForFunction((x0) => window.formica.views().center[0] > x0 + 0.5, from[0], PATIENCE);
    } finally {
      await page.mouse.up();
    }
    const drags = await page.evaluate(() => window.formica.dragsDuringSteps);
    assert.ok(drags >= 5, `${drags} drag moves were handled while the worker was in the middle of a step`);
    assert.equal(await steppedIn(page), 'worker');
    assert.deepEqual(page.errors, []);
  },

  async 'auto steps a 100 000-robot swarm in the worker and a small world on the page'() {
    const big = await open('/?preset=swarm-100k');
    await big.click('#play');
    await big.waitForFunction(() => window.formica.steppedIn === 'worker', null, PATIENCE);
    await waitForSteps(big, 3);
    const small = await open('/?preset=test8');
    await small.click('#play');
    await waitForSteps(small, 30);
    assert.equal(await steppedIn(small), 'page');
    assert.deepEqual([...big.errors, ...small.errors], []);
  },

  async 'a step worker that cannot load leaves the page stepping and says why'() {
    const ctxPage = await open('/?preset=test8&step=worker', undefined, {});
    await ctxPage.route('**/step_worker.js', (route) => route.fulfill({ status: 404, body: 'gone' }));
    await ctxPage.click('#play');
    await ctxPage.waitForSelector('#notice:not([hidden])');
    assert.match(await ctxPage.textContent('#notice'), /step worker cannot run here/);
    const steps = await ctxPage.evaluate(() => window.formica.sim.steps());
    await waitForSteps(ctxPage, steps + 20);
    assert.equal(await steppedIn(ctxPage), 'page');
    assert.deepEqual(ctxPage.errors, []);
  },
};
