// Accessibility: audits by axe-core (@axe-core/playwright) against WCAG 2.2
// A and AA — the page, an embed and a lesson, on a desktop and on a 390 × 844
// phone, with no serious or critical violation — and what an audit cannot
// see: a lesson done from the keyboard alone, with a visible focus; the
// formation described in words on demand; reduced motion respected. Run by
// e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import AxeBuilder from '@axe-core/playwright';
import { open, phone, core, PATIENCE } from './harness.mjs';

const TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa'];

// The addresses audited: the page as it opens, an embed with its usual
// controls, and a lesson at a step with its challenges.
const PLACES = ['/', '/?embed=1&controls=run,overlays,inspector,plots', '/?lesson=u-trap&step=2'];

/** The serious and critical violations on `page`, each with where it is. */
export async function violations(page) {
  const report = await new AxeBuilder({ page }).withTags(TAGS).analyze();
  return report.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id} (${v.impact}): ${v.help} — ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join('; ')}`);
}

export default {
  async 'axe finds no serious or critical violation on the page, an embed and a lesson, desktop'() {
    for (const place of PLACES) {
      const page = await open(place);
      assert.deepEqual(await violations(page), [], place);
    }
    // The premise: the audit does find what it looks for — a button with no
    // name, and grey text too faint to read.
    const page = await open('/');
    await page.evaluate(() => {
      document.getElementById('panel').prepend(document.createElement('button'));
      const faint = Object.assign(document.createElement('p'), { textContent: 'faint words' });
      faint.style.color = '#bbbbbb';
      document.getElementById('panel').prepend(faint);
    });
    const found = (await violations(page)).join('\n');
    assert.match(found, /button-name/, found);
    assert.match(found, /color-contrast/, found);
  },

  async 'axe finds no serious or critical violation on the page, an embed and a lesson, phone'() {
    for (const place of PLACES) {
      const page = await phone(place);
      assert.deepEqual(await violations(page), [], place);
    }
  },

  async 'a lesson is done from the keyboard alone, with a visible focus'() {
    const page = await open('/?lesson=u-trap&step=2');
    await tabTo(page, '#lesson-reset');
    assert.notEqual(await page.evaluate(() => getComputedStyle(document.activeElement).outlineStyle), 'none', 'the focus shows');
    await page.keyboard.press('Enter');
    await tabTo(page, '[data-key="tracking.mode"]');
    for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowDown'); // off → v1 → v2 → v3
    assert.equal((await core(page)).tracking.mode, 'v3');
    await tabTo(page, '#speed');
    for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowDown'); // ×1 → ×2 → ×4 → ×8
    await tabTo(page, '#play');
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('challenge-out').dataset.met === 'true', null, PATIENCE);
    await tabTo(page, '#challenge-out summary');
    await page.keyboard.press('Enter');
    assert.equal(await page.evaluate(() => document.querySelector('#challenge-out details').open), true, 'the hint opens from the keyboard');
  },

  async 'the formation is described in words on demand, in the lesson’s language'() {
    const page = await open('/?preset=test11');
    assert.equal(await page.textContent('#description'), '', 'never by itself');
    assert.equal(await page.getAttribute('#description', 'aria-live'), 'polite');
    await page.click('#describe');
    const text = await page.textContent('#description');
    assert.match(text, /^4 robots and the leader, none follows the track log, the nearest two bodies are \d+\.\d m apart, the leader is at \d+\.\d m east, \d+\.\d m north, the robots are on average \d+\.\d m from it, 0 of 4 in the goal \(at 0\.0 s\)\.$/, text);
    const pt = await open('/?lesson=u-trap&lang=pt');
    await pt.click('#describe');
    assert.match(await pt.textContent('#description'), /^4 robôs e o líder, .* a \d+,\d m/, 'Portuguese, with its decimal comma');
  },

  async 'a system asking for reduced motion keeps an autoplay page still until Play'() {
    const still = await open('/?preset=test11&autoplay=1', undefined, { reducedMotion: 'reduce' });
    await still.waitForSelector('#notice:not([hidden])');
    assert.match(await still.textContent('#notice'), /reduced motion/);
    assert.equal(await still.evaluate(() => window.formica.playing), false);
    const moving = await open('/?preset=test11&autoplay=1');
    await moving.waitForFunction(() => window.formica.sim.steps() > 0, null, PATIENCE);
  },
};

/** Presses Tab until the focus is on `selector` (at most `most` times). */
async function tabTo(page, selector, most = 400) {
  for (let i = 0; i < most; i++) {
    if (await page.evaluate((s) => document.activeElement?.matches(s) ?? false, selector)) return;
    await page.keyboard.press('Tab');
  }
  throw new Error(`Tab never reached ${selector}`);
}
