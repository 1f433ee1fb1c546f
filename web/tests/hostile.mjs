// End-to-end tests of the page against untrusted input: the Content-Security-
// Policy, a scenario name that is markup, corrupt, oversized and over-limit
// links, a bitmap over the limit, and a panic in the module — each shows an
// error (or literal text) and the page keeps running. Run by e2e.mjs over
// harness.mjs.

import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, root, shots, PATIENCE } from './harness.mjs';

/** Records CSP violations and dialogs from the first script on. */
const watch = () => {
  window.cspViolations = [];
  document.addEventListener('securitypolicyviolation', (e) => window.cspViolations.push(`${e.violatedDirective} ${e.blockedURI} ${e.sourceFile}:${e.lineNumber} ${e.sample}`));
};
/** The page still runs: playing advances the steps. */
async function stillRuns(page) {
  const before = await page.evaluate(() => window.formica.sim.steps());
  await page.evaluate(() => { window.formica.playing = true; });
  await page.waitForFunction((b) => window.formica.sim.steps() > b + 10, before, PATIENCE);
  await page.evaluate(() => { window.formica.playing = false; });
}
const hostile = (name) => readFileSync(join(root, 'tests/hostile/bad', name), 'utf8').trim();

export default {
  async 'the page ships a content security policy and breaks none of it'() {
    const page = await open('/?preset=test11', watch);
    const response = await page.goto(page.url());
    const header = response.headers()['content-security-policy'] ?? '';
    for (const rule of ["default-src 'self'", "script-src 'self' 'wasm-unsafe-eval'", "object-src 'none'", "base-uri 'none'"]) {
      assert.ok(header.includes(rule), `header has ${rule}: ${header}`);
    }
    const meta = await page.getAttribute('meta[http-equiv=Content-Security-Policy]', 'content');
    // The header adds frame-ancestors, which a <meta> cannot carry: any site
    // may frame the page (embedding in teaching material).
    assert.equal(`${meta}; frame-ancestors *`, header, 'the <meta> and the header say the same');
    await page.waitForFunction(() => window.formica && window.formica.sim);
    await stillRuns(page);
    // The plots measure their text with styled spans: draw them once, so the
    // CSP check below covers what plotters does too.
    await page.evaluate(() => window.formica.sim.drawPlots(document.getElementById('plots')));
    assert.deepEqual(await page.evaluate(() => window.cspViolations), []);
    assert.deepEqual(page.errors, []);
  },

  async 'a scenario named with markup shows the markup as text'() {
    const name = '<img src=x onerror=alert(1)>';
    const maker = await open('/?preset=test8');
    const link = await maker.evaluate((name) => {
      const p = window.formica.sim.params();
      p.name = name;
      window.formica.sim.setParams(p);
      return window.formica.sim.shareLink();
    }, name);
    const page = await open(`/#s=${link}`, watch);
    let dialogs = 0;
    page.on('dialog', (d) => { dialogs++; d.dismiss(); });
    await stillRuns(page); // the renaming is a recorded input: replaying applies it
    assert.equal(await page.evaluate(() => window.formica.sim.params().name), name);
    // The panel shows it at its next readout.
    await page.waitForFunction((name) => document.querySelector('[name=name]').value === name, name, PATIENCE);
    assert.equal(await page.inputValue('[name=name]'), name, 'the panel shows the name literally');
    // The page's own images (the class's QR codes) have ids; the name made none.
    assert.equal(await page.locator('img:not([id])').count(), 0, 'no element was made of it');
    assert.equal(dialogs, 0);
    assert.deepEqual(await page.evaluate(() => window.cspViolations), []);
  },

  async 'corrupt and over-limit links show an error and the page runs'() {
    // A link over MAX_LINK_BYTES is longer than Chromium lets a page address
    // be, so it never reaches the page; handed to the module, it is refused
    // by its length and the handle in use keeps running.
    const first = await open('/?preset=test11', watch);
    const said = await first.evaluate(async () => {
      const m = await import('/pkg/formica_wasm.js');
      try { m.Formica.fromLink('A'.repeat(2 * 1024 * 1024 + 1)); return 'opened'; } catch (e) { return e.message; }
    });
    assert.match(said, /MAX_LINK_BYTES/, said);
    await stillRuns(first);
    const cases = [
      ['#s=AAAAthis-is-not-a-link', /cannot be opened/],
      [`#s=${hostile('robots-over-limit.link')}`, /MAX_ROBOTS/],
      [`#s=${hostile('steps-2e62.link')}`, /MAX_STEPS/],
      [`#s=${hostile('deflate-bomb.link')}`, /MAX_LINK_BODY_BYTES/],
      [`#s=${hostile('event-changes-radius.link')}`, /robot\.radius/],
      // Derived sizes that once stalled or aborted the module (issue 20, item 1).
      [`#s=${hostile('v3-margin-1000.link')}`, /tracking\.v3_margin/],
      [`#s=${hostile('v3-margin-1e300.link')}`, /tracking\.v3_margin/],
      [`#s=${hostile('v3-grown-radius.link')}`, /MAX_GROWN_RADIUS_PX/],
      [`#s=${hostile('radius-1e300-navigation.link')}`, /robot\.radius \/ meters_per_pixel.*MAX_GROWN_RADIUS_PX/],
      [`#s=${hostile('mpp-1e-300-navigation.link')}`, /meters_per_pixel/],
      [`#s=${hostile('mpp-1e305.link')}`, /meters_per_pixel/],
      [`#s=${hostile('v3-sight-5000.link')}`, /tracking\.break_links.*MAX_SIGHT_CELLS/],
      [`#s=${hostile('name-newline.link')}`, /control characters/],
    ];
    for (const [fragment, says] of cases) {
      const page = await open(`/${fragment}`, watch);
      await page.waitForSelector('#error:not([hidden])');
      const text = await page.textContent('#error-text');
      assert.match(text, says, `${fragment.slice(0, 40)}…: ${text}`);
      assert.doesNotMatch(text, /unreachable|RuntimeError/, text);
      await stillRuns(page);
      assert.deepEqual(page.errors, [], fragment.slice(0, 40));
    }
  },

  async 'a bitmap over the limit is refused and the world stays'() {
    const page = await open('/?preset=test8', watch);
    const robots = await page.evaluate(() => window.formica.views().center.length);
    await page.setInputFiles('#upload', join(root, 'tests/hostile/bad/side-over-limit.png'));
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error-text'), /MAX_SIDE/);
    assert.equal(await page.evaluate(() => window.formica.views().center.length), robots);
    await stillRuns(page);
  },

  async 'a panic in the module is shown and the run is rebuilt from its last good state'() {
    const page = await open('/?preset=test11', watch);
    await stillRuns(page);
    // The page keeps a good state a second apart (longer when a save is costly, at most ten).
    await page.evaluate(() => { window.formica.playing = true; });
    await page.waitForFunction(() => window.formica.lastGood?.steps > 0, null, PATIENCE);
    await page.evaluate(() => { window.formica.playing = false; });
    const good = await page.evaluate(() => window.formica.lastGood.steps);
    assert.ok(good > 0, `a good state was kept at step ${good}`);
    const thrown = await page.evaluate(() => {
      try { window.formica.sim.panicForTest(); return 'nothing'; } catch (e) { return e.constructor.name; }
    });
    assert.equal(thrown, 'RuntimeError', 'a panic traps');
    // The next frame meets the dead handle; the page rebuilds the run.
    await page.evaluate(() => { window.formica.playing = true; });
    await page.waitForSelector('#error:not([hidden])');
    await page.waitForFunction(() => /rebuilt from step/.test(document.getElementById('error-text').textContent));
    // The panic's own message, not the trap's "unreachable" or a handle's "recursive use".
    assert.match(await page.textContent('#error-text'), /a panic on purpose, to test the page's recovery/);
    const steps = await page.evaluate(() => window.formica.sim.steps());
    assert.ok(steps >= good, `rebuilt at step ${steps} ≥ ${good}`);
    await stillRuns(page);
    await page.screenshot({ path: join(shots, 'recovered.png') });
  },
};
