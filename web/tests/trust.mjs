// End-to-end tests that the page tells the truth about its state (issue 20):
// a painted world survives both resets and a share link, and the replay's
// verdict covers the world as well as the trajectory; every reset shows the
// core's parameters with no stale errors; Replay from the start and Start
// over do what they say; leaving a preset's route is said and can be undone;
// the speed overlay counts real frames and is not read out. Run by e2e.mjs
// over harness.mjs.

import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, shots, formica, countColour, bodies, toPage, setField, fieldState, core, PATIENCE } from './harness.mjs';

const black = (page) => countColour(page, [0, 0, 0], 20);

/** Drags the obstacle brush (2 m) from `from` to `to`, world metres, as a person paints. */
async function stroke(page, from, to) {
  await page.check('input[name=tool][value=obstacle]');
  await page.fill('#brush', '2');
  const a = await toPage(page, from);
  const b = await toPage(page, to);
  await page.mouse.move(a[0], a[1]);
  await page.mouse.down();
  await page.mouse.move(b[0], b[1], { steps: 8 });
  await page.mouse.up();
  await page.check('input[name=tool][value=drive]');
}

/** Plays until the run has passed step `n`, then pauses. */
async function playPast(page, n) {
  if (!(await page.evaluate(() => window.formica.playing))) await page.click('#play');
  await page.waitForFunction((n) => window.formica.sim.steps() > n, n, PATIENCE);
  await page.click('#play');
}

const steps = (page) => page.evaluate(() => window.formica.sim.steps());
const worldHash = (page) => page.evaluate(() => window.formica.sim.worldHash());
const near = (a, b, what) => assert.ok(Math.abs(a - b) <= Math.max(40, 0.02 * b), `${what}: ${a} black pixels, expected about ${b}`);

// Field free of robots and obstacles in Test 8's 80 × 50 m field.
const TOP = [[20, 44], [30, 44]];
const BOTTOM = [[50, 5], [60, 5]];

export default {
  async 'a painted stroke survives Replay from the start and Start over'() {
    const page = await open('/?preset=test8');
    const start = await black(page);
    // Paused at step 0: the stroke is part of the start.
    await stroke(page, ...TOP);
    const one = await black(page);
    assert.ok(one > start + 300, `the stroke shows: ${start} → ${one}`);
    const oneHash = await worldHash(page);
    await page.click('#reset');
    near(await black(page), one, 'after Replay from the start, the stroke painted at step 0 is still there');
    assert.equal(await worldHash(page), oneHash);
    // Running: the second stroke is a recorded input of its step.
    await playPast(page, 40);
    await stroke(page, ...BOTTOM);
    const paintedAt = await steps(page);
    const two = await black(page);
    assert.ok(two > one + 300, `the second stroke shows: ${one} → ${two}`);
    const twoHash = await worldHash(page);
    await playPast(page, paintedAt + 20);
    await page.click('#reset');
    assert.equal(await steps(page), 0);
    assert.match(await page.textContent('#status'), /recording/i);
    near(await black(page), one, 'at step 0 the world is the start, the first stroke in it');
    // The recording brings the second stroke back at its step, on the canvas too.
    await playPast(page, paintedAt + 5);
    near(await black(page), two, `replayed past step ${paintedAt}, the second stroke is drawn again`);
    assert.equal(await worldHash(page), twoHash);
    await page.screenshot({ path: join(shots, 'trust-replayed-strokes.png') });
    // Start over: the world as it is now, both strokes, nothing to replay.
    await page.click('#start-over');
    assert.equal(await steps(page), 0);
    assert.equal(await page.evaluate(() => window.formica.sim.replaying()), false);
    near(await black(page), two, 'after Start over both strokes are the start world');
    assert.equal(await worldHash(page), twoHash);
    assert.match(await page.textContent('#status'), /[Ss]tarted over/);
    await page.click('#reset');
    near(await black(page), two, 'and Replay from the start keeps them');
    assert.deepEqual(page.errors, []);
  },

  async 'a painted world survives a share link, and the verdict covers the world'() {
    const page = await open('/?preset=test8');
    await stroke(page, ...TOP);
    const first = await black(page);
    await playPast(page, 40);
    await stroke(page, ...BOTTOM);
    await playPast(page, (await steps(page)) + 30);
    const made = await page.evaluate(() => ({ hash: window.formica.sim.hash(), world: window.formica.sim.worldHash(), steps: window.formica.sim.steps() }));
    const drawn = await black(page);
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    assert.match(link, new RegExp(`&h=${made.hash}&w=${made.world}(&|$)`), link);
    assert.match(await page.textContent('#r-world'), new RegExp(made.world));
    const path = (url) => url.slice(url.indexOf('/', 8));

    const fresh = await open(path(link));
    near(await black(fresh), first, 'the stroke of step 0 is in the world the link opens with');
    await fresh.click('#play');
    await fresh.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    assert.equal(await steps(fresh), made.steps, 'the replay stops at the end of the recording');
    near(await black(fresh), drawn, 'both strokes are drawn at the end of the replay');
    assert.equal(await worldHash(fresh), made.world);
    const verdict = await fresh.textContent('#status');
    assert.match(verdict, new RegExp(`trajectory hash ${made.hash} and the world hash ${made.world} match the link's`), verdict);
    await fresh.screenshot({ path: join(shots, 'trust-link-replayed.png') });

    // A link whose world came out otherwise cannot say that it matches.
    const otherWorld = link.replace(/&w=[0-9a-f]{16}/, '&w=0123456789abcdef');
    const doubt = await open(path(otherWorld));
    await doubt.click('#play');
    await doubt.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    const said = await doubt.textContent('#status');
    assert.match(said, /world hash [0-9a-f]{16} differs from the link's 0123456789abcdef/, said);
    assert.doesNotMatch(said, /match the link's/, said);
    // A link from before world hashes opens and says what it could not check.
    const old = await open(path(link.replace(/&w=[0-9a-f]{16}/, '')));
    await old.click('#play');
    await old.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    assert.match(await old.textContent('#status'), /trajectory hash [0-9a-f]{16} matches the link's; the link carries no world hash/);

    // Natively: the same world and the same trajectory.
    const native = execFileSync(formica, ['run', '--url', link]).toString();
    assert.ok(native.includes(`trajectory hash ${made.hash}`), native);
    assert.ok(native.includes(`world hash ${made.world}`), native);
    assert.match(native, /both match the link's/, native);
    assert.deepEqual([...page.errors, ...fresh.errors, ...doubt.errors, ...old.errors], []);
  },

  async 'after any reset every field shows the core and no error is left'() {
    const page = await open('/?preset=test8');
    const bad = [['potential.vehicle.d0', '-2'], ['robot.radius', '-1'], ['dt', '5'], ['obstacles.sensor_angles_deg', '[10, 20']];
    for (const reset of ['#preset-params', '#defaults', '#reset', '#start-over']) {
      for (const [key, value] of bad) {
        await setField(page, key, value);
        const state = await fieldState(page, key);
        assert.ok(state.invalid && state.error, `${key} = ${value} is refused: ${JSON.stringify(state)}`);
      }
      await page.click(reset);
      const now = await core(page);
      for (const [key] of bad) {
        const state = await fieldState(page, key);
        const value = key.split('.').reduce((o, k) => o[k], now);
        const shown = typeof value === 'number' ? String(value) : JSON.stringify(value);
        assert.equal(state.value, shown, `after ${reset}, ${key} shows the core's value`);
        assert.ok(!state.invalid && state.error === '', `after ${reset}, ${key} has no error: ${JSON.stringify(state)}`);
      }
    }
    await page.screenshot({ path: join(shots, 'trust-fields-after-reset.png') });
  },

  async 'Replay from the start re-arms the recording; Start over keeps the world and parameters and drops it'() {
    const page = await open('/?preset=test8');
    const leaderStart = (await bodies(page))[0];
    await page.click('#play');
    await page.waitForFunction(() => window.formica.sim.time() >= 2.5, null, PATIENCE);
    await page.click('#play');
    await setField(page, 'potential.vehicle.d0', '4');
    const changedAt = await page.evaluate(() => window.formica.sim.time());
    await page.click('#play');
    await page.waitForFunction((t) => window.formica.sim.time() > t + 1, changedAt, PATIENCE);
    await page.click('#play');

    await page.click('#reset');
    assert.equal((await core(page)).potential.vehicle.d0, 6, 'the replay starts from the preset');
    assert.equal((await fieldState(page, 'potential.vehicle.d0')).value, '6');
    assert.match(await page.textContent('#status'), /recording/i);
    await page.click('#play');
    await page.waitForFunction((t) => window.formica.sim.time() > t + 0.2, changedAt, PATIENCE);
    await page.click('#play');
    assert.equal((await core(page)).potential.vehicle.d0, 4, 'the recorded change comes back at its time');
    await page.waitForFunction(() => document.querySelector('[data-key="potential.vehicle.d0"]').value === '4', null, PATIENCE);

    await page.click('#start-over');
    assert.equal(await steps(page), 0);
    assert.equal(await page.evaluate(() => window.formica.sim.replaying()), false, 'nothing to replay');
    assert.equal((await core(page)).potential.vehicle.d0, 4, 'the parameters in force stay');
    assert.equal((await fieldState(page, 'potential.vehicle.d0')).value, '4');
    assert.deepEqual((await bodies(page))[0], leaderStart, 'the bodies are back at their start');
    assert.match(await page.textContent('#status'), /[Ss]tarted over/);
    await page.click('#play');
    await page.waitForFunction((t) => window.formica.sim.time() > t + 0.5, changedAt, PATIENCE);
    await page.click('#play');
    assert.equal((await core(page)).potential.vehicle.d0, 4, 'no recorded change reverts it');
    // A link of the new start begins with d0 = 4.
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const fresh = await open(link.slice(link.indexOf('/', 8)));
    assert.equal((await core(fresh)).potential.vehicle.d0, 4);
    assert.deepEqual([...page.errors, ...fresh.errors], []);
  },

  async 'dragging the leader off its route says so, and Resume route takes it back'() {
    const page = await open('/?preset=test8');
    assert.ok(await page.isHidden('#resume-route'), 'no resume button while on the route');
    await playPast(page, 30);
    const [lx, ly] = (await bodies(page))[0];
    const from = await toPage(page, [lx, ly]);
    const to = await toPage(page, [lx, ly + 8]);
    await page.mouse.move(from[0], from[1]);
    await page.mouse.down();
    await page.mouse.move(to[0], to[1], { steps: 6 });
    await page.waitForFunction((y) => window.formica.views().center[1] > y + 1, ly, PATIENCE);
    await page.mouse.up();
    await page.waitForSelector('#resume-route:not([hidden])', PATIENCE);
    assert.match(await page.textContent('#notice'), /left its route/);
    assert.equal(await page.evaluate(() => window.formica.sim.onRoute()), false);
    await page.screenshot({ path: join(shots, 'trust-off-route.png') });
    await page.click('#resume-route');
    assert.equal(await page.evaluate(() => window.formica.sim.onRoute()), true);
    assert.match(await page.textContent('#status'), /resumes its route/);
    assert.ok(await page.isHidden('#resume-route'));
    // Back on the route the leader heads down to it again (the route runs along y ≈ 25).
    const y1 = (await bodies(page))[0][1];
    if (!(await page.evaluate(() => window.formica.playing))) await page.click('#play');
    await page.waitForFunction((y) => window.formica.views().center[1] < y - 1, y1, PATIENCE);
    await page.click('#play');
    // The resumption is part of the recording: a link replays it, natively too.
    const made = await page.evaluate(() => ({ hash: window.formica.sim.hash(), world: window.formica.sim.worldHash() }));
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const native = execFileSync(formica, ['run', '--url', link]).toString();
    assert.ok(native.includes(`trajectory hash ${made.hash}`), native);
    const fresh = await open(link.slice(link.indexOf('/', 8)));
    await fresh.click('#play');
    await fresh.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    assert.match(await fresh.textContent('#status'), /match the link's/);
    assert.deepEqual([...page.errors, ...fresh.errors], []);
  },

  async 'the speed overlay counts real frames and is not read out'() {
    const page = await open('/?preset=test1');
    // Every draw made to take 300 ms: about three frames a second.
    await page.evaluate(() => {
      const sim = window.formica.sim;
      const draw = sim.draw.bind(sim);
      window.slowDraws = 0;
      sim.draw = (...a) => {
        const t = performance.now();
        while (performance.now() - t < 300) { /* a slow frame */ }
        window.slowDraws++;
        return draw(...a);
      };
    });
    await page.click('#play');
    await page.waitForFunction(() => window.slowDraws >= 12, null, PATIENCE);
    const text = await page.textContent('#perf');
    const fps = Number(text.match(/([\d.]+) fps/)?.[1]);
    assert.ok(fps > 0 && fps <= 4, `about 3 frames a second shown as ${fps}: ${text}`);
    await page.click('#play');
    // Neither the overlay nor the run labels is a live region: they change four times a second.
    const live = await page.evaluate(() => {
      const roles = ['status', 'log', 'alert', 'marquee', 'timer'];
      const found = [];
      for (const id of ['perf', 'label-a', 'label-b']) {
        for (let el = document.getElementById(id); el; el = el.parentElement) {
          const said = el.getAttribute('aria-live');
          if ((said && said !== 'off') || roles.includes(el.getAttribute('role')) || (el.tagName === 'OUTPUT' && said !== 'off')) found.push(`${id}: ${el.tagName} ${said ?? ''}`);
        }
      }
      return found;
    });
    assert.deepEqual(live, []);
  },
};
