// End-to-end tests of worlds as files: upload by the picker or a drop,
// download as PNG (which `formica run` reads back), refused files that leave
// the world as it was, and an upload's fresh bitmap defaults.
// Run by e2e.mjs over harness.mjs.

import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, bodies, core, shots, root, formica } from './harness.mjs';

export default {
  async 'upload and download of the world as PNG'() {
    const page = await open('/?preset=test1');
    await page.setInputFiles('#upload', join(root, 'worlds/field.png'));
    await page.waitForFunction(() => window.formica.views().center.length === 10);
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download')]);
    const saved = join(shots, 'downloaded-world.png');
    await download.saveAs(saved);
    assert.deepEqual([...readFileSync(saved).subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47], 'a PNG');
    const out = execFileSync(formica, ['run', saved, '--steps', '20']).toString();
    assert.match(out, /4 robots/, `formica run accepts the download: ${out}`);
    // Dropping a file on the world loads it too.
    const png = readFileSync(join(root, 'worlds/u-trap.png')).toString('base64');
    await page.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const data = new DataTransfer();
      data.items.add(new File([bytes], 'u-trap.png', { type: 'image/png' }));
      document.getElementById('world').dispatchEvent(new DragEvent('drop', { dataTransfer: data, bubbles: true, cancelable: true }));
    }, png);
    await page.waitForFunction(() => window.formica.views().center.length === 10 && window.formica.sim.worldWidth() === 80);
    // A world without a leader is refused with a message, and the world stays.
    await page.evaluate(async () => {
      const c = document.createElement('canvas');
      c.width = 60; c.height = 40;
      const g = c.getContext('2d');
      g.fillStyle = '#fff'; g.fillRect(0, 0, 60, 40);
      g.fillStyle = '#00ff00'; g.fillRect(10, 10, 1, 1);
      const blob = await new Promise((done) => c.toBlob(done, 'image/png'));
      const data = new DataTransfer();
      data.items.add(new File([blob], 'no-leader.png', { type: 'image/png' }));
      document.getElementById('world').dispatchEvent(new DragEvent('drop', { dataTransfer: data, bubbles: true, cancelable: true }));
    });
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error'), /no-leader\.png: no leader/);
    assert.equal(await page.evaluate(() => window.formica.sim.worldWidth()), 80, 'the U trap stays');
    await page.click('#error-close');
    // A broken upload is an error on the page, and the world stays.
    writeFileSync(join(shots, 'broken.png'), 'not an image');
    await page.setInputFiles('#upload', join(shots, 'broken.png'));
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error'), /broken\.png/);
    assert.equal((await bodies(page)).length, 5);
  },

  async 'an upload starts from bitmap defaults and the menu says custom'() {
    const page = await open('/?preset=test11');
    await page.setInputFiles('#upload', join(root, 'worlds/field.png'));
    await page.waitForFunction(() => window.formica.views().center.length === 10);
    const p = await core(page);
    assert.deepEqual(p.leader.path, [], 'no waypoints inherited from Test 11');
    assert.equal(p.tracking.mode, 'off');
    assert.equal(await page.inputValue('#preset'), 'custom');
    const hier = await open('/?preset=test6');
    await hier.setInputFiles('#upload', join(root, 'worlds/field.png'));
    await hier.waitForFunction(() => window.formica.views().center.length === 10);
    assert.ok(await hier.isHidden('#error'), await hier.textContent('#error'));
    assert.equal((await core(hier)).hierarchy, null, 'no hierarchy inherited from Test 6');
  },
};
