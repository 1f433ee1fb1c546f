// End-to-end tests of keyboard and screen-reader use: Copy link answers,
// Upload is a real button in the tab order that Enter opens, and the run
// state is announced in a polite live region.
// Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { open } from './harness.mjs';

export default {
  async 'copy link answers, upload is a keyboard button, and the run state is announced'() {
    const page = await open('/?preset=test1');
    await page.click('#copy-link');
    assert.match(await page.textContent('#status'), /[Ll]ink/);
    assert.equal(await page.getAttribute('#status', 'aria-live'), 'polite');
    await page.click('#play');
    assert.match(await page.textContent('#status'), /[Pp]laying/);
    // Upload is a real button: reachable by Tab, and Enter on it opens the
    // file input (observed on the input itself: headless Chromium's file
    // chooser event is not reliable enough to wait for).
    await page.evaluate(() => {
      window.uploadOpened = 0;
      const input = document.getElementById('upload');
      input.click = () => { window.uploadOpened++; };
    });
    await page.focus('#upload-button');
    assert.equal(await page.evaluate(() => document.activeElement.id), 'upload-button');
    assert.ok(await page.evaluate(() => document.getElementById('upload-button').tabIndex >= 0), 'in the tab order');
    await page.keyboard.press('Enter');
    assert.equal(await page.evaluate(() => window.uploadOpened), 1, 'Enter on the upload button opens the file picker');
  },
};
