// End-to-end tests of the Controller group's two editors and its folded
// tables: the script law's editor (a refusal said beside it at its line, the
// old law running on; a fixed law applied; a law that fails while running
// halting the run at its line without hanging the page; a link carrying the
// edited text), the rigidity law's shape editor (the named shapes' slots as
// the core resolves them, a slot dragged with the mouse or a finger or moved
// with the arrow keys becoming the shape and the formation following it, a
// refused shape said beside it), and the nested tables folded yet reachable.
// Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { join } from 'node:path';
import { open, phone, core, waitForSteps, bodies, shots, PATIENCE } from './harness.mjs';

const LAW = 'textarea[data-key="controller.source"]';

/** A law with a syntax error on line 3 (an operand missing after `*`). */
const BROKEN = [
  'fn control(me, neighbours, leader) {',
  '    let k = 2.0;',
  '    let dx = k * ;',
  '    [dx, 0.0]',
  '}',
].join('\n');

/** A law that runs: a spring of 0.5 N/m to the leader and the thesis' repulsion. */
const FIXED = [
  'fn control(me, neighbours, leader) {',
  '    let k = 0.5;',
  '    let dx = leader.position[0] - me.position[0];',
  '    let dy = leader.position[1] - me.position[1];',
  '    [k * dx + me.repulsion[0], k * dy + me.repulsion[1]]',
  '}',
].join('\n');

/** A law that never returns: `loop {}` on line 4 runs into the operations limit. */
const ENDLESS = [
  'fn control(me, neighbours, leader) {',
  '    let x = 0;',
  '    x += 1;',
  '    loop {}',
  '}',
].join('\n');

/** What the script editor shows: its text, the error beside it, the marked gutter lines, where the caret is. */
const lawState = (page) => page.evaluate((sel) => {
  const text = document.querySelector(sel);
  const editor = text.closest('.law-editor');
  const error = editor.querySelector('.law-error');
  const before = text.value.slice(0, text.selectionStart);
  return {
    visible: !editor.hidden && editor.offsetParent !== null,
    value: text.value,
    error: error.hidden ? '' : error.textContent,
    marked: [...editor.querySelectorAll('.law-gutter .bad')].map((n) => Number(n.textContent)),
    numbers: editor.querySelectorAll('.law-gutter span').length,
    caretLine: before.split('\n').length,
    focused: document.activeElement === text,
    invalid: text.getAttribute('aria-invalid') === 'true',
  };
}, LAW);

/** Replaces the script editor's text as typing would. */
async function typeLaw(page, text) {
  await page.fill(LAW, text);
}

/** The share link the page makes now, as the path a fresh page opens. */
async function linkNow(page) {
  await page.click('#copy-link');
  const link = await page.inputValue('#link');
  return link.slice(link.indexOf('/', 8));
}

/** Chooses the script law in the Controller group's menu, as a person would. */
const chooseKind = (page, kind) => page.selectOption('[data-key="controller.kind"]', kind);

/** The shape editor's slots as drawn: [x, y] metres in the leader's frame, from each handle. */
const drawnSlots = (page) => page.$$eval('.shape-editor .shape-slot', (gs) => gs.map((g) => [Number(g.dataset.x), Number(g.dataset.y)]));

/** The shape editor's scale: metres per CSS pixel, read off its scale bar (its label in metres over its drawn length). */
const metresPerPixel = (page) => page.evaluate(() => {
  const bar = document.querySelector('.shape-editor .shape-bar');
  return Number(bar.dataset.metres) / bar.querySelector('path').getBoundingClientRect().width;
});

/** The centre of slot `i`'s handle on the page, in CSS pixels. */
const slotCentre = (page, i) => page.evaluate((i) => {
  const r = document.querySelector(`.shape-editor .shape-slot[data-index="${i}"] .dot`).getBoundingClientRect();
  return [r.left + r.width / 2, r.top + r.height / 2];
}, i);

/**
 * The largest gap between the distances robot `i` (0-based) keeps to the
 * leader and every other robot now, and the distances between its slot and
 * theirs in `slots` (the leader at the origin).
 */
async function shapeError(page, slots, i) {
  const b = await bodies(page); // leader first, then the robots in order
  const at = [[0, 0], ...slots];
  let worst = 0;
  for (let j = 0; j < b.length; j++) {
    if (j === i + 1) continue;
    const want = Math.hypot(at[i + 1][0] - at[j][0], at[i + 1][1] - at[j][1]);
    const got = Math.hypot(b[i + 1][0] - b[j][0], b[i + 1][1] - b[j][1]);
    worst = Math.max(worst, Math.abs(got - want));
  }
  return worst;
}

export default {
  async 'the script editor shows a refused law beside it at its line while the old law runs on, and applies a fixed one'() {
    const page = await open('/?preset=test5');
    assert.ok(!(await lawState(page)).visible, 'no script editor under the potential law');
    await chooseKind(page, 'script');
    // Choosing the script law runs the example law at once, shown in the editor.
    const example = (await core(page)).controller.source;
    assert.equal((await core(page)).controller.kind, 'script');
    assert.ok(/fn control\(me, neighbours, leader\)/.test(example ?? ''), 'the example law is in force');
    let law = await lawState(page);
    assert.ok(law.visible && law.value === example && law.error === '', JSON.stringify(law));
    assert.equal(law.numbers, example.split('\n').length, 'a number a line');
    assert.equal(await page.locator('.law-editor [data-key="controller.source"]').count(), 1, 'the editor holds the key');
    assert.match(await page.textContent('.law-hint'), /Esc.*Tab.*leaves/, 'the way out of the box is said');
    assert.equal(await page.getAttribute(LAW, 'id'), await page.getAttribute('.law-editor label.law-label', 'for'), 'labelled');

    await page.click('#play');
    await waitForSteps(page, 20);
    await typeLaw(page, BROKEN);
    await page.click('.law-apply');
    law = await lawState(page);
    assert.match(law.error, /line 3, column \d+/, `the error names its line and column: ${law.error}`);
    assert.deepEqual(law.marked, [3], 'the gutter marks line 3');
    assert.ok(law.focused && law.caretLine === 3 && law.invalid, `the caret is on line 3: ${JSON.stringify(law)}`);
    assert.equal(law.value, BROKEN, 'the text stays for fixing');
    assert.equal((await core(page)).controller.source, example, 'the old law stays in force');
    assert.ok(await page.isHidden('#error'), 'said beside the editor, not in the page-wide box');
    const steps = await page.evaluate(() => window.formica.sim.steps());
    await waitForSteps(page, steps + 20); // and the run goes on under it
    await page.locator('.law-editor').screenshot({ path: join(shots, 'script-editor-refused.png') });

    // Fixed, and applied from the keyboard.
    await typeLaw(page, FIXED);
    await page.focus(LAW);
    await page.keyboard.press('Control+Enter');
    assert.equal((await core(page)).controller.source, FIXED, 'the core runs the text');
    law = await lawState(page);
    assert.ok(law.error === '' && law.marked.length === 0 && !law.invalid, JSON.stringify(law));
    const now = await page.evaluate(() => window.formica.sim.steps());
    await waitForSteps(page, now + 20);
    assert.deepEqual(page.errors, []);
  },

  async 'in the script editor Tab indents, Esc then Tab leaves, and Enter keeps the indent'() {
    const page = await open('/?preset=test1');
    await chooseKind(page, 'script');
    await typeLaw(page, 'fn control(me, neighbours, leader) {');
    await page.focus(LAW);
    await page.keyboard.press('End');
    await page.keyboard.press('Enter');
    await page.keyboard.press('Tab');
    await page.keyboard.type('[0.0, 0.0]');
    await page.keyboard.press('Enter');
    await page.keyboard.type('x');
    assert.equal(await page.inputValue(LAW), 'fn control(me, neighbours, leader) {\n    [0.0, 0.0]\n    x', 'Tab put four spaces, Enter kept them');
    assert.ok((await lawState(page)).focused, 'Tab stayed in the box');
    await page.keyboard.press('Shift+Tab');
    assert.equal(await page.inputValue(LAW), 'fn control(me, neighbours, leader) {\n    [0.0, 0.0]\nx', 'Shift+Tab takes the indent back');
    await page.keyboard.press('Escape');
    await page.keyboard.press('Tab');
    assert.ok(!(await lawState(page)).focused, 'Esc then Tab moved the focus on');
    assert.equal(await page.inputValue(LAW), 'fn control(me, neighbours, leader) {\n    [0.0, 0.0]\nx', 'and typed nothing');
  },

  async 'a law that fails while running halts the run and shows its robot and line beside the editor'() {
    const page = await open('/?preset=test5');
    await chooseKind(page, 'script');
    await page.click('#play');
    await waitForSteps(page, 10);
    await typeLaw(page, ENDLESS);
    await page.click('.law-apply');
    assert.equal((await core(page)).controller.source, ENDLESS, 'it compiles, so it is applied');
    // The play loop stops at the step the law failed in.
    await page.waitForFunction(() => !window.formica.playing && window.formica.sim.halted() !== null, null, PATIENCE);
    const halt = await page.evaluate(() => window.formica.sim.halted());
    assert.equal(halt.robot, 0, JSON.stringify(halt));
    assert.equal(halt.line, 4, JSON.stringify(halt));
    assert.match(halt.message, /operations/);
    await page.waitForFunction(() => !document.querySelector('.law-error').hidden, null, PATIENCE);
    const law = await lawState(page);
    assert.ok(law.error.includes(`robot 1: line 4, column ${halt.column}: ${halt.message}`), law.error);
    assert.deepEqual(law.marked, [4], 'the gutter marks line 4');
    assert.match(await page.textContent('#notice'), /robot 1 at line 4/, 'the page says why it stopped');
    // The page does not hang: frames are still drawn, and Play stops again at once.
    const stopped = await page.evaluate(() => window.formica.sim.steps());
    await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
    await page.click('#play');
    await page.waitForFunction(() => !window.formica.playing, null, PATIENCE);
    assert.equal(await page.evaluate(() => window.formica.sim.steps()), stopped, 'a halted run takes no step');
    await page.locator('.law-editor').screenshot({ path: join(shots, 'script-editor-halted.png') });
    // Fixing the law clears the halt, and the run goes on.
    await typeLaw(page, FIXED);
    await page.click('.law-apply');
    assert.equal(await page.evaluate(() => window.formica.sim.halted()), null);
    assert.equal((await lawState(page)).error, '');
    await page.click('#play');
    await waitForSteps(page, stopped + 10);
    assert.deepEqual(page.errors, []);
  },

  async 'a link made after editing the law opens with the edited law in the editor'() {
    const page = await open('/?preset=test5');
    await chooseKind(page, 'script');
    await typeLaw(page, FIXED);
    await page.click('.law-apply');
    await page.evaluate(() => window.formica.sim.step(10));
    const fresh = await open(await linkNow(page));
    await fresh.evaluate(() => window.formica.sim.step(10));
    assert.equal((await core(fresh)).controller.kind, 'script');
    assert.equal((await core(fresh)).controller.source, FIXED, 'the link carries the text');
    await fresh.waitForFunction(([sel, text]) => document.querySelector(sel).value === text, [LAW, FIXED], PATIENCE);
    assert.ok((await lawState(fresh)).visible, 'and the editor shows it');
    assert.equal(await fresh.evaluate(() => window.formica.sim.hash()), await page.evaluate(() => window.formica.sim.hash()), 'the same run');
  },

  async 'the shape editor draws one slot per follower where the core puts each named shape'() {
    const page = await open('/?preset=test5');
    assert.ok(await page.isHidden('.shape-editor'), 'no shape editor under the potential law');
    await chooseKind(page, 'rigidity');
    assert.ok(await page.isVisible('.shape-editor svg'));
    const robots = await page.evaluate(() => window.formica.sim.robotCount());
    assert.equal(robots, 22);
    for (const name of ['wedge', 'line', 'column', 'circle', 'grid']) {
      await page.selectOption('.shape-editor select', name);
      assert.equal((await core(page)).controller.shape, name, `${name} applied`);
      const want = await page.evaluate((name) => window.formica.sim.shapeSlots(name).slots, name);
      const drawn = await drawnSlots(page);
      assert.equal(drawn.length, robots, `${name}: one slot a follower`);
      drawn.forEach(([x, y], k) => assert.ok(Math.abs(x - want[k][0]) < 1e-9 && Math.abs(y - want[k][1]) < 1e-9, `${name} slot ${k + 1}: ${[x, y]} vs ${want[k]}`));
      assert.equal(await page.inputValue('.shape-editor [data-key="controller.shape"]'), name, 'the text says it too');
    }
    // Labelled for the keyboard and screen readers, with the scale in metres.
    assert.match(await page.getAttribute('.shape-slot[data-index="0"]', 'aria-label'), /^Robot 1's slot: .* m .*of the leader$/);
    assert.match(await page.textContent('.shape-editor .shape-bar'), /^\d+(\.\d+)? m$/);
    assert.match(await page.textContent('.shape-editor .shape-compass'), /x: ahead.*y: left/);
    await page.locator('.shape-editor').screenshot({ path: join(shots, 'shape-editor-grid.png') });
    assert.deepEqual(page.errors, []);
  },

  async 'dragging a slot with the mouse moves it in the core, and the formation follows'() {
    const page = await open('/?preset=test1');
    await chooseKind(page, 'rigidity');
    await page.selectOption('.shape-editor select', 'wedge');
    // The robots settle into the wedge first.
    await page.evaluate(() => window.formica.sim.step(2500));
    const before = await drawnSlots(page);
    const last = before.length - 1;
    const settled = await shapeError(page, before, last);
    assert.ok(settled < 0.25, `settled into the wedge: ${settled} m off`);

    const perPx = await metresPerPixel(page);
    const [cx, cy] = await slotCentre(page, last);
    const [dx, dy] = [45, 30]; // right and down on the screen: to the right of and behind the leader
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + dx / 2, cy + dy / 2, { steps: 4 });
    await page.mouse.move(cx + dx, cy + dy, { steps: 4 });
    await page.mouse.up();
    const shape = (await core(page)).controller.shape;
    assert.ok(Array.isArray(shape) && shape.length === before.length, `a slot list: ${JSON.stringify(shape)}`);
    // Ahead (x) is up and left (y) is left: down is −x, right is −y.
    const want = [before[last][0] - dy * perPx, before[last][1] - dx * perPx];
    const moved = shape[last];
    const slack = 0.1 + 2 * perPx; // the 0.1 m grid it lands on, and a pixel or two
    assert.ok(Math.abs(moved[0] - want[0]) < slack && Math.abs(moved[1] - want[1]) < slack,
      `slot ${last + 1} went to ${moved}, dragged to ${want} (${perPx.toFixed(3)} m a pixel)`);
    shape.slice(0, last).forEach((p, k) => assert.deepEqual(p, before[k], `slot ${k + 1} stays`));
    assert.equal(await page.$eval('.shape-editor select', (s) => s.value), '', 'the menu says the slots are the user\'s own');
    assert.deepEqual(await drawnSlots(page), shape, 'the drawing shows the core\'s slots');

    // The formation takes the new shape: the moved robot's distances to the
    // leader and every other robot approach those between the slots.
    const off = await shapeError(page, shape, last);
    assert.ok(off > 1, `right after the drag it is ${off} m off the new shape`);
    await page.evaluate(() => window.formica.sim.step(600));
    const later = await shapeError(page, shape, last);
    assert.ok(later < Math.min(off / 4, 0.25), `after 600 steps ${later} m off (from ${off} m)`);
    await page.locator('.shape-editor').screenshot({ path: join(shots, 'shape-editor-dragged.png') });
    assert.deepEqual(page.errors, []);
  },

  async 'the arrow keys move a focused slot, and a refused shape is said beside the editor'() {
    const page = await open('/?preset=test1');
    await chooseKind(page, 'rigidity');
    await page.selectOption('.shape-editor select', 'column');
    const start = await drawnSlots(page);
    assert.deepEqual(start[0], [-5, 0], 'the first robot 5 m behind the leader');
    // Playing, so that an arrow key that reached the page would drive the leader.
    await page.click('#play');
    await waitForSteps(page, 5);
    await page.focus('.shape-slot[data-index="0"]');
    const leader = await page.evaluate(() => Array.from(window.formica.views().center.slice(0, 2)));
    await page.keyboard.press('ArrowUp');
    assert.deepEqual((await core(page)).controller.shape[0], [-4.5, 0], 'up is ahead, 0.5 m');
    await page.keyboard.press('Shift+ArrowLeft');
    assert.deepEqual((await core(page)).controller.shape[0], [-4.5, 0.1], 'left is +y, 0.1 m with Shift');
    await page.keyboard.press('ArrowRight');
    assert.deepEqual((await core(page)).controller.shape[0], [-4.5, -0.4]);
    const now = await page.evaluate(() => Array.from(window.formica.views().center.slice(0, 2)));
    assert.ok(Math.hypot(now[0] - leader[0], now[1] - leader[1]) < 1e-3, `the arrow keys did not drive the leader: ${leader} → ${now}`);
    assert.match(await page.evaluate(() => document.activeElement.getAttribute('aria-label')), /Robot 1's slot: 4\.5 m behind and 0\.4 m right of the leader/);
    // Onto the slot of robot 2, 10 m behind: refused, said beside the editor, the slot marked.
    for (let k = 0; k < 4; k++) await page.keyboard.press('Shift+ArrowLeft');
    assert.deepEqual((await core(page)).controller.shape[0], [-4.5, 0]);
    for (let k = 0; k < 11; k++) await page.keyboard.press('ArrowDown');
    const error = await page.textContent('.shape-editor .shape-error');
    assert.match(error, /controller\.shape.*slot 2 is at \[-10, 0\], where slot 1 is|slot 1 is at \[-10, 0\], where/, error);
    assert.ok(await page.isVisible('.shape-editor .shape-error'));
    assert.ok(await page.$eval('.shape-slot[data-index="0"]', (g) => g.classList.contains('invalid')), 'the slot is marked');
    assert.deepEqual((await core(page)).controller.shape[0], [-9.5, 0], 'the shape in force is the last one accepted');
    // Moved on from, it applies and the error goes.
    await page.keyboard.press('ArrowRight');
    assert.deepEqual((await core(page)).controller.shape[0], [-10, -0.5]);
    assert.ok(await page.isHidden('.shape-editor .shape-error'));
    // A list of the wrong length, as text: the core's words beside the editor.
    await page.click('.shape-editor .shape-json summary');
    await page.fill('.shape-editor [data-key="controller.shape"]', '[[-2, 1], [-2, -1]]');
    await page.dispatchEvent('.shape-editor [data-key="controller.shape"]', 'change');
    assert.match(await page.textContent('.shape-editor .shape-error'), /controller\.shape has 2 slots for 5 robots/);
    assert.equal((await core(page)).controller.shape.length, 5, 'refused: nothing changed');
    assert.deepEqual(page.errors, []);
  },

  async 'on a phone the editors fit the screen and a finger drags a slot'() {
    const page = await phone('/?preset=test1');
    await page.selectOption('[data-key="controller.kind"]', 'rigidity');
    await page.locator('.shape-editor').scrollIntoViewIfNeeded();
    const fits = (sel) => page.$eval(sel, (el) => { const r = el.getBoundingClientRect(); return [r.left, r.right]; });
    const [l, r] = await fits('.shape-editor svg');
    assert.ok(l >= 0 && r <= 390, `the shape fits the screen: ${l}–${r}`);
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth) <= 390, 'nothing overflows');
    const before = (await drawnSlots(page))[0];
    const perPx = await metresPerPixel(page);
    const [x, y] = await slotCentre(page, 0);
    const touch = (type, points) => page.cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([px, py], id) => ({ x: px, y: py, id })) });
    await touch('touchStart', [[x, y]]);
    for (let k = 1; k <= 6; k++) await touch('touchMove', [[x, y - 5 * k]]);
    await touch('touchEnd', []);
    const moved = (await core(page)).controller.shape[0];
    assert.ok(Math.abs(moved[0] - (before[0] + 30 * perPx)) < 0.1 + 2 * perPx && Math.abs(moved[1] - before[1]) < 0.1 + 2 * perPx,
      `a finger moved slot 1 from ${before} to ${moved}, 30 px up (${perPx.toFixed(3)} m a pixel)`);
    await page.locator('.shape-editor').screenshot({ path: join(shots, 'phone-shape-editor.png') });
    await page.selectOption('[data-key="controller.kind"]', 'script');
    await page.locator('.law-editor').scrollIntoViewIfNeeded();
    const [a, b] = await fits('.law-editor .law-box');
    assert.ok(a >= 0 && b <= 390, `the script editor fits the screen: ${a}–${b}`);
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth) <= 390, 'nothing overflows');
    assert.ok(await page.$eval(LAW, (t) => parseFloat(getComputedStyle(t).fontSize)) >= 16, 'no zoom into the text on focus');
    await page.locator('.law-editor').screenshot({ path: join(shots, 'phone-script-editor.png') });
  },

  async 'the controller group folds its nested tables, and their fields are reachable and labelled'() {
    const page = await open('/?preset=test5');
    await page.locator('section[aria-label=Controller]').screenshot({ path: join(shots, 'controller-group.png') });
    for (const table of ['controller.flocking', 'controller.rigidity']) {
      const box = `#controls details[data-table="${table}"]`;
      assert.equal(await page.$eval(box, (d) => d.open), false, `${table} folded`);
      assert.match(await page.textContent(`${box} > summary`), new RegExp(`^${table.replace('.', '\\.')} · \\d+ settings$`));
      const keys = await page.$$eval(`${box} [data-key]`, (els) => els.map((e) => e.dataset.key));
      assert.ok(keys.length >= 2, `${table}: ${keys}`);
      for (const key of keys) assert.ok(await page.isHidden(`[data-key="${key}"]`), `${key} hidden while folded`);
    }
    // The keyboard opens a fold (its summary is a button) and reaches its fields.
    await page.focus('#controls details[data-table="controller.rigidity"] > summary');
    await page.keyboard.press('Enter');
    assert.equal(await page.$eval('#controls details[data-table="controller.rigidity"]', (d) => d.open), true);
    await page.keyboard.press('Tab');
    assert.equal(await page.evaluate(() => document.activeElement.dataset.key), 'controller.rigidity.gain');
    await page.keyboard.press('Control+a');
    await page.keyboard.type('3');
    await page.keyboard.press('Tab');
    assert.equal((await core(page)).controller.rigidity.gain, 3, 'applied');
    const label = await page.$eval('[data-key="controller.rigidity.damping"]', (el) => el.closest('label').textContent.trim());
    assert.ok(label.startsWith('damping'), label);
    await page.click('#controls details[data-table="controller.flocking"] > summary');
    await page.fill('[data-key="controller.flocking.c1_gamma"]', '1.5');
    await page.dispatchEvent('[data-key="controller.flocking.c1_gamma"]', 'change');
    assert.equal((await core(page)).controller.flocking.c1_gamma, 1.5);
  },
};
