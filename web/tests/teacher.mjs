// End-to-end tests of what a teacher meets first (issue 23, point 8): each
// fixed defect of the page as a teacher or a student found it, pinned so it
// stays fixed. Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { open, phone, setField, PATIENCE } from './harness.mjs';

export default {
  async 'every parameter field shows its unit and has a sentence of help'() {
    const page = await open('/?preset=test8');
    const fields = await page.evaluate(async () => {
      // The same module the page runs, already started: its help is the core's.
      const { paramHelp } = await import('/pkg/formica_wasm.js');
      const help = paramHelp();
      return [...document.querySelectorAll('#params [data-key], #controls [data-key]')].map((input) => {
        const key = input.dataset.key;
        const ids = (input.getAttribute('aria-describedby') ?? '').split(/\s+/).filter(Boolean);
        const described = ids.map((id) => document.getElementById(id));
        return {
          key,
          unit: help[key]?.unit ?? null,
          text: help[key]?.text ?? null,
          label: input.closest('label')?.textContent.trim() ?? '',
          missing: ids.filter((id, i) => !described[i]),
          help: described.filter((el) => el?.classList.contains('field-help')).map((el) => el.textContent.trim()),
        };
      });
    });
    assert.ok(fields.length > 50, `the panel and the Controller group hold ${fields.length} fields`);
    assert.ok(fields.some((f) => f.key.startsWith('comms.')), 'the Controller group is walked too');
    for (const f of fields) {
      assert.ok(f.text, `${f.key} has help in the core`);
      assert.deepEqual(f.missing, [], `${f.key}: every id it is described by exists`);
      assert.deepEqual(f.help, [f.text], `${f.key} is described by its sentence`);
      const name = f.key.split('.').at(-1);
      if (f.unit) assert.ok(f.label.startsWith(`${name} (${f.unit})`), `${f.key} shows its unit: “${f.label}”`);
      else assert.ok(!f.label.startsWith(`${name} (`), `${f.key} shows no unit: “${f.label}”`);
    }
    const radius = fields.find((f) => f.key === 'robot.radius');
    assert.equal(radius.unit, 'm');
    assert.ok(radius.label.startsWith('radius (m)'), radius.label);
    assert.match(radius.help[0], /^[A-Z].*\.$/, 'a sentence');
    assert.match(radius.help[0], /\bradius\b/i, 'about the radius');
    // The sentence is out of the way until the field has focus, then shown.
    assert.equal(await page.isVisible('#help-robot-radius'), false, 'hidden while another field has focus');
    await page.focus('input[data-key="robot.radius"]');
    assert.equal(await page.isVisible('#help-robot-radius'), true, 'shown while the field has focus');
    // Reporting an error keeps the sentence among the input's descriptions.
    await setField(page, 'robot.radius', '-1');
    assert.deepEqual(
      await page.getAttribute('input[data-key="robot.radius"]', 'aria-describedby'),
      'error-robot-radius help-robot-radius',
    );
  },

  async 'an embed that shows the inspector shows its facts'() {
    const page = await open('/?embed=1&controls=run,inspector&preset=test11&inspect=1');
    await page.evaluate(() => window.formica.sim.step(20));
    await page.waitForFunction(() => document.querySelectorAll('#inspect-facts dt').length > 0, null, PATIENCE);
    assert.equal(await page.isVisible('#inspect-facts'), true, 'the facts show');
    assert.equal(await page.isVisible('.run .readouts'), false, 'the run readouts stay hidden in an embed');
  },

  async 'a phone shows the hint for fingers, a desktop the one for keys and the wheel'() {
    const hand = await phone('/?preset=test11');
    assert.equal(await hand.isVisible('.hint-touch'), true, 'the phone has its hint');
    assert.match(await hand.textContent('.hint-touch'), /two fingers zoom and pan/);
    assert.equal(await hand.isVisible('.hint-desktop'), false);
    const desk = await open('/?preset=test11');
    assert.equal(await desk.isVisible('.hint-desktop'), true);
    assert.equal(await desk.isVisible('.hint-touch'), false);
  },

  async 'the world goes full screen for a class and back'() {
    const page = await open('/?preset=test11');
    await page.click('#fullscreen');
    await page.waitForFunction(() => document.fullscreenElement?.id === 'stage', null, PATIENCE);
    await page.evaluate(() => window.formica.sim.step(3));
    await page.click('#fullscreen');
    await page.waitForFunction(() => document.fullscreenElement === null, null, PATIENCE);
  },
};
