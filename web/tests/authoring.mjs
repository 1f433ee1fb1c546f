// End-to-end tests of authoring in the page (authoring.js): the page as a
// teacher left it — a wall painted, a parameter changed and locked, an
// overlay on, a robot inspected — saved as a lesson file ("Save as lesson
// step"), that file passed by `formica lesson check`, and opened back in a
// fresh page ("Open lesson file"), where its step starts from the same world
// (world hash) and parameters. Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { open, formica, setField, core, toPage, PATIENCE } from './harness.mjs';

export default {
  async 'a step saved as a lesson file checks, and opens on the same world and parameters'() {
    const page = await open('/?preset=test11');
    // A wall painted, a parameter changed, the track log shown, robot 2 inspected.
    await page.check('input[name=tool][value=obstacle]');
    const p = await toPage(page, [10, 5]);
    await page.mouse.move(p[0], p[1]);
    await page.mouse.down();
    await page.mouse.move(p[0] + 40, p[1], { steps: 4 });
    await page.mouse.up();
    await setField(page, 'potential.leader.xi', '2.5');
    await page.check('[data-overlay="16"]');
    await page.evaluate(() => window.formica.sim.select(1));
    const world = await page.evaluate(() => window.formica.sim.worldHash());
    const params = await core(page);
    const overlays = await page.evaluate(() => window.formica.overlays);
    await page.click('#save-lesson');
    await page.waitForSelector('#save-lesson-dialog[open]');
    await page.check('#save-lesson-dialog input[value="potential.leader.xi"]');
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-lesson-ok')]);
    assert.equal(download.suggestedFilename(), 'lesson.md');
    const file = join(mkdtempSync(join(tmpdir(), 'formica-authoring-')), 'lesson.md');
    copyFileSync(await download.path(), file);
    const text = readFileSync(file, 'utf8');
    assert.match(text, /^link = "/m);
    assert.match(text, /^lock = \["potential\.leader\.xi"\]$/m);
    assert.match(text, /^potential\.leader\.xi = 2\.5$/m);
    // `formica lesson check` reads it (execFileSync throws on a non-zero exit).
    const said = execFileSync(formica, ['lesson', 'check', file], { encoding: 'utf8' });
    assert.match(said, /1 step, 1 challenge/);
    // Opened back in a fresh page: the step starts from the same world and parameters.
    const back = await open('/');
    await back.setInputFiles('#open-lesson-file', file);
    await back.waitForFunction(() => document.getElementById('lesson-step')?.textContent === 'Step 1 of 1', null, PATIENCE);
    assert.equal(await back.evaluate(() => window.formica.sim.worldHash()), world);
    await back.waitForFunction((w) => document.getElementById('r-world').textContent === w, world, PATIENCE);
    assert.deepEqual(await core(back), params);
    assert.equal(await back.isDisabled('[data-key="potential.leader.xi"]'), true, 'locked as ticked');
    assert.equal(await back.evaluate(() => window.formica.overlays), overlays);
    assert.equal(await back.evaluate(() => window.formica.sim.selected()), 1);
    assert.deepEqual(page.errors, []);
    assert.deepEqual(back.errors, []);
  },
};
