// End-to-end tests of embed mode: the canvas fills the frame, with the run
// controls alone; overlays it does not know are named as overlays.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, shots } from './harness.mjs';

export default {
  async 'embed mode shows the canvas and minimal controls'() {
    const page = await open('/?embed=1&preset=test11');
    assert.ok(await page.isVisible('#world'));
    assert.ok(await page.isVisible('#play'));
    assert.ok(!(await page.isVisible('.params')), 'no parameter panel');
    assert.ok(!(await page.isVisible('header')), 'no header');
    const box = await page.locator('#world').boundingBox();
    assert.ok(box.width > 1000 || box.height > 700, `the world fills the frame: ${box.width}×${box.height}`);
    await page.screenshot({ path: join(shots, 'embed.png') });
  },

  async 'every overlay name an embed does not know is named as one, spaces and all'() {
    // Names were once told from sentences by a space in them: "track log"
    // was listed as a sentence of its own, and "constructor" was no name at all.
    const page = await open('/?embed=1&preset=test1&overlays=links,track%20log,constructor&inspect=99');
    const text = await page.textContent('#notice');
    assert.match(text, /^Ignored: unknown overlay “track log”, “constructor”; there is no robot 99 to inspect\.$/, text);
    assert.equal(await page.evaluate(() => window.formica.overlays), 1, 'the overlay it knows applies');
    assert.deepEqual(page.errors, []);
  },
};
