// Accessibility audits by axe-core (@axe-core/playwright) against WCAG 2.2
// A and AA: the page, an embed and a lesson, on a desktop and on a 390 × 844
// phone, with no serious or critical violation. Run by e2e.mjs over
// harness.mjs.

import assert from 'node:assert/strict';
import AxeBuilder from '@axe-core/playwright';
import { open, phone } from './harness.mjs';

const TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa'];

// The addresses audited: the page as it opens, an embed with its usual
// controls, and a lesson at a step with its challenges.
const PLACES = ['/', '/?embed=1&controls=run,overlays,inspector,plots', '/?lesson=u-trap&step=2'];

/** The serious and critical violations on `page`, each with where it is. */
async function violations(page) {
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
};
