// End-to-end tests of embed mode: the canvas fills the frame, with the run
// controls alone.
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
};
