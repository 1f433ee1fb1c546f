// End-to-end tests of a class (`formica serve --class`): a teacher's page
// opens a room, three students join it (one on a 390 × 844 touch phone) and
// drive, and every page must show the same trajectory hash at the same step;
// a student who reloads gets the same seat and the same hash back. Run by
// e2e.mjs over harness.mjs, whose server runs with --class.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, phone, context, base, shots, PATIENCE } from './harness.mjs';
import { violations } from './axe.mjs';

/** What the class bar of `page` shows, and what its client knows. */
const shown = (page) => page.evaluate(() => {
  const room = window.formica.room;
  return {
    step: Number(document.getElementById('class-step').textContent),
    hash: document.getElementById('class-hash').textContent,
    state: room?.state,
    seat: room?.seat,
    target: room?.target,
    behind: room?.behind(),
    reports: [...(room?.reports ?? [])],
  };
});

/** A student's page on a desktop window, joined to room `code` under `name`. */
async function student(code, name) {
  // Small windows: four pages draw at once on the test machine.
  const ctx = await context({ viewport: { width: 640, height: 480 } });
  const page = await ctx.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(e.message));
  await page.goto(`${base}/?class=${code}&name=${name}`);
  await seated(page);
  return page;
}

/** Waits until `page` is connected to its room with a seat and caught up. */
const seated = (page) => page.waitForFunction(() => {
  const room = window.formica?.room;
  return room?.state === 'connected' && room.seat !== null && room.welcomed && room.behind() < 30;
}, null, PATIENCE);

/** Drags on the world of a desktop `page` from its middle by (dx, dy) of its size, holding for a while of the room's clock. */
async function mouseDrive(page, dx, dy) {
  const box = await page.locator('#world').boundingBox();
  const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + dx * box.width, y + dy * box.height, { steps: 8 });
  await heldFor(page, 60);
  await page.mouse.up();
}

/** Waits while the room's clock runs `steps` more steps on `page`. */
async function heldFor(page, steps) {
  const from = await page.evaluate(() => window.formica.sim.steps());
  await page.waitForFunction((to) => window.formica.sim.steps() >= to, from + steps, PATIENCE);
}

/** Waits until the room has seen an input of every seat in `seats`, on `page`. */
const inputsSeen = (page, seats) => page.waitForFunction((seats) => seats.every((s) => (window.formica.room.applied.get(s) ?? 0) > 0), seats, PATIENCE);

/**
 * The teacher pauses the room; once every page has stepped to the room's
 * last confirmed step, each must show the same step and hash, and every
 * hash report two pages both kept must agree. Returns the common step.
 */
async function pausedAndEqual(teacher, pages, label) {
  await teacher.click('#class-pause');
  await teacher.waitForFunction(() => window.formica.room.paused, null, PATIENCE);
  // Every page learns of the pause and reaches the same last step; a page
  // that has not caught up yet is waited for, not judged.
  await Promise.all(pages.map((p) => p.waitForFunction(() => {
    const room = window.formica.room;
    return room.paused && room.behind() === 0 && Number(document.getElementById('class-step').textContent) === window.formica.sim.steps();
  }, null, PATIENCE)));
  const views = await Promise.all(pages.map(shown));
  const steps = new Set(views.map((v) => v.step));
  assert.equal(steps.size, 1, `${label}: every page at one step: ${views.map((v) => v.step)}`);
  const hashes = new Set(views.map((v) => v.hash));
  assert.equal(hashes.size, 1, `${label}: one trajectory hash at step ${views[0].step}: ${[...hashes]}`);
  assert.match(views[0].hash, /^[0-9a-f]{16}$/);
  // The hash at every report step two pages have both passed.
  let compared = 0;
  const teacherReports = new Map(views[0].reports);
  for (const v of views.slice(1)) {
    for (const [step, hash] of v.reports) {
      if (!teacherReports.has(step)) continue;
      assert.equal(hash, teacherReports.get(step), `${label}: the hash at step ${step}`);
      compared++;
    }
  }
  assert.ok(compared >= pages.length - 1, `${label}: report steps compared: ${compared}`);
  await teacher.click('#class-pause');
  await teacher.waitForFunction(() => !window.formica.room.paused, null, PATIENCE);
  return views[0].step;
}

export default {
  async 'class: a teacher and three students (one on a phone) drive one room and every page shows the same hash at the same step'() {
    const teacher = await open('/?preset=test6', undefined, { viewport: { width: 1100, height: 800 } });
    await teacher.click('#class-start');
    await teacher.waitForFunction(() => window.formica.room?.state === 'connected', null, PATIENCE);
    const code = await teacher.evaluate(() => window.formica.room.code);
    assert.match(code, /^[0-9A-HJKMNP-TV-Z]{8}$/, 'a room code of 8 Crockford letters');
    assert.match(teacher.url(), new RegExp(`class=${code}&role=teacher`), 'the address names the room: a reload teaches it again');
    assert.equal(await teacher.locator('#class-code').textContent(), `${code.slice(0, 4)}-${code.slice(4)}`);
    // The QR code is the server's, and draws.
    await teacher.waitForFunction(() => document.getElementById('class-qr').naturalWidth > 0, null, PATIENCE);
    assert.equal(await teacher.locator('#class-join-link').inputValue(), `${base}/?class=${code}`);

    const ana = await student(code, 'Ana');
    const rui = await student(code, 'Rui');
    const mia = await phone(`/?class=${code}&name=Mia`);
    await seated(mia);
    const students = [ana, rui, mia];
    const seats = await Promise.all(students.map(async (p) => (await shown(p)).seat));
    assert.deepEqual([...new Set(seats)].length, 3, `three seats: ${seats}`);
    // Seat 0 is the leader, the others a group's head: each student drives its own.
    const targets = await Promise.all(students.map(async (p) => (await shown(p)).target));
    assert.deepEqual(targets[0], { kind: 'leader' });
    assert.ok(targets.slice(1).every((t) => t.kind === 'robot'), JSON.stringify(targets));
    assert.match(await mia.locator('#class-you').textContent(), new RegExp(`robot ${targets[2].robot + 1}`));

    // The phone's world is one big touch area: the screen's width, most of its height, and nothing overflows.
    const layout = await mia.evaluate(() => {
      const r = document.getElementById('world').getBoundingClientRect();
      return { width: r.width, height: r.height, bottom: r.bottom, page: document.documentElement.scrollWidth, panel: document.getElementById('panel').offsetParent };
    });
    assert.ok(layout.width >= 360 && layout.height >= 500, `the touch area: ${layout.width} × ${layout.height}`);
    assert.ok(layout.bottom <= 844 && layout.page <= 390, `on the first screen: ${JSON.stringify(layout)}`);
    assert.equal(layout.panel, null, "a student's page shows no panel");

    // Each student drives: two with the mouse, the phone with a finger.
    await mouseDrive(ana, 0.3, -0.2);
    await mouseDrive(rui, -0.3, 0.2);
    const box = await mia.locator('#world').boundingBox();
    const touch = (type, points) => mia.cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
    const [cx, cy] = [box.x + box.width / 2, box.y + box.height / 2];
    await touch('touchStart', [[cx, cy]]);
    for (let i = 1; i <= 8; i++) await touch('touchMove', [[cx + i * 12, cy - i * 20]]);
    await heldFor(mia, 60);
    await touch('touchEnd', []);
    // Every page applied every student's inputs, at the steps the room stamped.
    for (const p of [teacher, ...students]) await inputsSeen(p, seats);

    const pages = [teacher, ...students];
    const first = await pausedAndEqual(teacher, pages, 'after the drives');
    assert.ok(first > 0);

    // The teacher sees the three students here and in step.
    await teacher.waitForFunction((seats) => seats.every((s) => {
      const row = document.querySelector(`#class-seats tr[data-seat="${s}"]`);
      return row && row.cells[3].textContent === 'yes' && row.cells[5].textContent === 'yes';
    }), seats, PATIENCE);
    // Both faces of a class pass the same audit as the page.
    assert.deepEqual(await violations(teacher), [], "the teacher's page");
    assert.deepEqual(await violations(mia), [], "the student's phone");
    await teacher.screenshot({ path: join(shots, 'class-teacher.png') });
    await mia.screenshot({ path: join(shots, 'class-phone.png') });

    // The phone reloads mid-run: the same seat, then the same hash as the room.
    const before = await shown(mia);
    await mia.reload();
    await mia.waitForFunction(() => window.formica?.sim, null, PATIENCE);
    await seated(mia);
    const after = await shown(mia);
    assert.equal(after.seat, before.seat, 'the reloaded phone has its seat back');
    assert.deepEqual(after.target, before.target);
    await mouseDrive(ana, -0.2, -0.2);
    const second = await pausedAndEqual(teacher, pages, 'after the reload');
    assert.ok(second > first);
    for (const p of pages) assert.deepEqual(p.errors ?? [], [], 'no uncaught error');
  },

  async 'class: a code that is no code is said, a student cannot act as the teacher, and the teacher ends the class'() {
    const lost = await open('/?class=12-34');
    await lost.waitForSelector('#error:not([hidden])');
    assert.match(await lost.locator('#error-text').textContent(), /“12-34” is no room code/);
    // A code of the right shape that names no room: the server says so.
    const nowhere = await open('/?class=ZZZZ-ZZZZ');
    await nowhere.waitForSelector('#error:not([hidden])');
    assert.match(await nowhere.locator('#error-text').textContent(), /no room ZZZZZZZZ/);
    const teacher = await open('/?preset=test1');
    await teacher.click('#class-start');
    await teacher.waitForFunction(() => window.formica.room?.state === 'connected', null, PATIENCE);
    const code = await teacher.evaluate(() => window.formica.room.code);
    const ana = await student(code, 'Ana');
    // A page's own request to pause the room (as if the student had the teacher's button) is refused.
    await ana.evaluate(() => window.formica.room.setPaused(true));
    await ana.waitForSelector('#notice:not([hidden])');
    assert.match(await ana.locator('#notice').textContent(), /refused/);
    assert.equal(await teacher.evaluate(() => window.formica.room.paused), false, 'the room still runs');
    // A student's page offers nothing that changes the world by itself.
    assert.equal(await ana.evaluate(() => document.getElementById('panel').offsetParent), null);
    // The teacher ends the class: the student's page says so and stays closed.
    await teacher.click('#class-end');
    await ana.waitForFunction(() => window.formica.room.state === 'closed', null, PATIENCE);
    assert.match(await ana.locator('#error-text').textContent(), /the teacher ended the class/);
    assert.equal(await ana.locator('#class-conn').textContent(), 'not in the room');
    assert.equal(await teacher.locator('#class-before').isVisible(), true, "the teacher's page offers a new class");
  },
};
