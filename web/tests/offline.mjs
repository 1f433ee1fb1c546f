// End-to-end tests of the offline lesson, `formica lesson ID --html OUT`:
// the one file it writes, opened from file:// in Chromium with the network
// off and every request that is no file:, data: or blob: one aborted and
// counted, is played as a student plays it — the step's parameter changed in
// the panel, Play — to a challenge done. A built-in lesson, and a teacher's
// own lesson file with its Portuguese beside it. Run by e2e.mjs over
// harness.mjs (whose binary writes the files).

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { context, formica, root, setField, core, PATIENCE, shots } from './harness.mjs';

/** A teacher's lesson on the U trap's world: one step, the escape, and its challenge. */
const TEACHERS = `+++
title = "My U trap"
scenario = "${join(root, 'worlds/test11.toml')}"

[[step]]
id = "mine"
controls = ["run", "params"]
set = { tracking = { mode = "off" } }
lock = ["goal.radius"]

[[step.challenge]]
id = "out"
require = ["reached_goal >= 4", "tracking.mode != off"]
+++

# About {#info}
A lesson of my own.

# Get them out {#mine}
Change the tracking mode.

## All four out {#out}
Bring the four robots to the goal.
`;
const TEACHERS_PT = `+++
title = "A minha armadilha"
+++

# Sobre {#info}
Uma lição minha.

# Tire-os {#mine}
Mude o modo.

## Os quatro fora {#out}
Leve os quatro ao objetivo.
`;

/**
 * Writes `lesson` (an id or a file) as one page and opens it from file://
 * (`query` after it) offline. `attempted` lists every request that was no
 * file:, data: or blob: one; `errors` every error the page logged.
 */
async function offline(lesson, query = '') {
  const dir = mkdtempSync(join(tmpdir(), 'formica-offline-'));
  const out = join(dir, 'lesson.html');
  execFileSync(formica, ['lesson', lesson, '--html', out, '--web', join(root, 'web')]);
  const ctx = await context({ viewport: { width: 1400, height: 900 } });
  await ctx.setOffline(true);
  const attempted = [];
  await ctx.route('**', (route) => {
    const url = route.request().url();
    if (/^(file|data|blob):/.test(url)) return route.continue();
    attempted.push(url);
    return route.abort();
  });
  const page = await ctx.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) attempted.push(r.url()); });
  await page.goto(pathToFileURL(out).href + query);
  await page.waitForFunction(() => window.formica && window.formica.sim && window.formica.lesson);
  return { page, errors, attempted };
}

/** Tracking mode v3 set in the panel at the step's start, then Play at ×8, until the challenge `id` is done. */
async function escape(page, id) {
  await setField(page, 'tracking.mode', 'v3');
  assert.equal((await core(page)).tracking.mode, 'v3');
  await page.selectOption('#speed', '8');
  await page.click('#play');
  await page.waitForFunction((id) => document.getElementById(`challenge-${id}`).dataset.met === 'true', id, PATIENCE);
  assert.match(await page.textContent(`#challenge-${id} .challenge-state`), /^Done · done at \d+\.\d s$/);
}

export default {
  async 'a built-in lesson written as one file plays from file:// with the network off'() {
    const { page, errors, attempted } = await offline('u-trap');
    assert.equal(await page.textContent('#lesson-step'), 'Step 1 of 3');
    await page.click('#lesson-next');
    assert.equal(await page.textContent('#lesson-step'), 'Step 2 of 3');
    assert.equal(await page.isDisabled('[data-key="goal.radius"]'), true, 'the step locks the goal');
    await escape(page, 'out');
    await page.screenshot({ path: join(shots, 'offline-lesson.png') });
    assert.deepEqual(attempted, [], 'nothing was fetched from a network');
    assert.deepEqual(errors, []);
  },

  async 'a teacher\'s lesson file written as one file plays offline, in Portuguese too'() {
    const dir = mkdtempSync(join(tmpdir(), 'formica-teacher-'));
    writeFileSync(join(dir, 'my-lesson.md'), TEACHERS);
    writeFileSync(join(dir, 'my-lesson.pt.md'), TEACHERS_PT);
    const { page, errors, attempted } = await offline(join(dir, 'my-lesson.md'));
    assert.equal(await page.textContent('#lesson h2'), 'My U trap');
    assert.equal(await page.isVisible('[data-section=controls]'), false, 'the step shows its sections only');
    await escape(page, 'out');
    assert.deepEqual(attempted, []);
    assert.deepEqual(errors, []);
    const pt = await offline(join(dir, 'my-lesson.md'), '?lang=pt');
    assert.equal(await pt.page.textContent('#lesson h2'), 'A minha armadilha');
    assert.deepEqual(pt.errors, []);
  },
};
