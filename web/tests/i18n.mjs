// End-to-end tests of the page's languages (i18n.js): `?lang=pt` shows the
// whole page in Portuguese — no visible text, title or aria-label left as its
// English where the Portuguese differs — with `<html lang>` set and the
// readouts' decimal comma; a lesson in Portuguese throughout; a browser whose
// language is Portuguese gets Portuguese without asking, and `?lang=en`
// English; each scenario's explanation and the core's refusals (a link, a
// parameter, a painted world) in Portuguese too, plots' numbers with a comma.
// The static checks of the catalogue (catalogue.mjs) run with them.
// Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { open, setField, fieldState, root, PATIENCE } from './harness.mjs';
import catalogue from './catalogue.mjs';

/**
 * What the page shows in English where its language has other words: every
 * visible text node, and every title and aria-label, equal to an English
 * catalogue text whose Portuguese differs. The Parameters' key names (the
 * scenario file's own names, `robot`, `radius`) are no words to translate.
 */
const english = (page) => page.evaluate(async () => {
  const { CATALOGUES } = await import('/i18n.js');
  const { en, pt } = CATALOGUES;
  const squash = (s) => s.replace(/\s+/g, ' ').trim();
  const words = new Set(Object.keys(en).filter((k) => squash(en[k]) !== squash(pt[k]) && /\p{L}{2}/u.test(en[k])).map((k) => squash(en[k])));
  const keyName = (e) => e.closest('#params, #controls') && e.matches('legend, summary, label > span:first-child, summary > *');
  const found = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let node = walker.nextNode(); node; node = walker.nextNode()) {
    const e = node.parentElement;
    const text = squash(node.textContent);
    if (!text || !e.checkVisibility() || keyName(e)) continue;
    if (words.has(text)) found.push(`text “${text}” in <${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''}>`);
  }
  for (const e of document.querySelectorAll('[title], [aria-label]')) {
    for (const a of ['title', 'aria-label']) {
      const value = e.getAttribute(a);
      if (value && words.has(squash(value))) found.push(`${a} “${value}” of <${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''}>`);
    }
  }
  for (const o of document.querySelectorAll('option')) if (words.has(squash(o.textContent))) found.push(`option “${o.textContent}”`);
  return found;
});

export default {
  ...catalogue,

  async 'i18n: ?lang=pt shows the whole page in Portuguese, with the decimal comma'() {
    const page = await open('/?lang=pt');
    assert.equal(await page.getAttribute('html', 'lang'), 'pt');
    assert.equal(await page.title(), 'Formica — formações de robôs mantidas por campos de potencial');
    assert.equal(await page.textContent('#play'), '▶ Reproduzir');
    // A robot inspected and the script law's editor shown: their words too.
    await page.evaluate(() => { window.formica.sim.select(0); });
    await page.click('#step');
    await page.waitForFunction(() => /^\d+,\d+ s$/.test(document.getElementById('r-time').textContent));
    assert.match(await page.textContent('#r-energy'), /^[\d.e+-]*,\d+|^—$/, 'energy with a comma');
    assert.match(await page.textContent('#zoom-level'), /^×\d+(,\d)?$/);
    await page.evaluate(() => { const b = document.getElementById('brush'); b.value = '1.5'; b.dispatchEvent(new Event('input')); });
    assert.equal(await page.textContent('#brush-size'), '1,5 m');
    await page.waitForSelector('#inspector:not([hidden])');
    assert.match(await page.textContent('#inspect-facts'), /distância ao líder\d+,\d\d m/);
    await page.click('#describe');
    assert.match(await page.textContent('#description'), /robôs e o líder/);
    assert.deepEqual(await english(page), [], 'English left on the Portuguese page');
    // Every menu name the core hands out has its Portuguese, and every preset its title.
    const missing = await page.evaluate(async () => {
      const { CATALOGUES: { pt } } = await import('/i18n.js');
      const { presets, paramChoices } = await import('/pkg/formica_wasm.js');
      const names = Object.values(paramChoices()).flat().map((c) => `choice.${c}`);
      return [...names, ...presets().map((p) => `preset.${p.name}`)].filter((k) => !Object.hasOwn(pt, k));
    });
    assert.deepEqual(missing, [], 'keys the core names that Portuguese lacks');
    // The parameters' help comes from the core in Portuguese, its units' words too.
    assert.equal(await page.textContent('#help-robot-radius'), 'Raio R do corpo redondo de cada robô.');
    const units = await page.evaluate(async () => {
      const { paramHelp } = await import('/pkg/formica_wasm.js');
      const [en, pt] = [paramHelp('en'), paramHelp('pt')];
      return { keys: Object.keys(en).length === Object.keys(pt).length, same: Object.keys(en).filter((k) => en[k].text === pt[k]?.text), burst: pt['comms.burst'].unit };
    });
    assert.deepEqual(units, { keys: true, same: [], burst: 'passos' });
    assert.deepEqual(page.errors, []);
  },

  async 'i18n: a lesson in Portuguese is Portuguese throughout'() {
    const page = await open('/?lesson=u-trap&lang=pt');
    assert.equal(await page.getAttribute('html', 'lang'), 'pt');
    assert.equal(await page.textContent('#lesson-step'), 'Passo 1 de 3');
    assert.match(await page.textContent('#lesson h2'), /^A armadilha em U/);
    for (let step = 1; step <= 3; step++) {
      assert.deepEqual(await english(page), [], `English left on step ${step} of the Portuguese lesson`);
      if (step < 3) await page.click('#lesson-next');
    }
    assert.deepEqual(page.errors, []);
  },

  async 'i18n: every scenario explains itself in Portuguese, and the core refuses in Portuguese'() {
    const page = await open('/?lang=pt&preset=test11');
    // Every preset's explanation, in each language the module is set to.
    const abouts = await page.evaluate(async () => {
      const { presets, setLanguage } = await import('/pkg/formica_wasm.js');
      setLanguage('en');
      const en = presets().map((p) => [p.name, p.about]);
      setLanguage('pt');
      const pt = Object.fromEntries(presets().map((p) => [p.name, p.about]));
      return en.map(([name, text]) => ({ name, en: text, pt: pt[name] }));
    });
    assert.ok(abouts.length >= 20, `${abouts.length} presets`);
    for (const { name, en, pt } of abouts) {
      assert.ok(pt.length > 40 && pt !== en, `${name}: ${pt}`);
      assert.doesNotMatch(pt, /\b(the|with|and|robots)\b/, `${name} reads as English: ${pt}`);
    }
    await page.click('#about summary');
    const shown = (await page.textContent('#about-text')).replace(/\s+/g, ' ').trim();
    assert.equal(shown, abouts.find((a) => a.name === 'test11').pt.replace(/\s+/g, ' '));
    // A parameter out of its domain, refused beside its field.
    await setField(page, 'robot.radius', '-1');
    const radius = await fieldState(page, 'robot.radius');
    assert.match(radius.error, /robot\.radius.*tem de ser um número finito acima de 0, mas é -1/, radius.error);
    assert.deepEqual(page.errors, []);
    // A link whose parameters or world the core refuses.
    const bad = (name) => readFileSync(join(root, 'tests/hostile/bad', name), 'utf8').trim();
    for (const [link, says] of [
      ['mpp-1e305.link', /meters_per_pixel.*tem de estar em/],
      ['name-newline.link', /caracteres de controlo/],
      ['v3-sight-5000.link', /linha de vista.*MAX_SIGHT_CELLS/],
      ['not-base64.link', /não é texto base64url válido/],
    ]) {
      const refused = await open(`/?lang=pt#s=${bad(link)}`);
      await refused.waitForSelector('#error:not([hidden])', PATIENCE);
      const text = await refused.textContent('#error-text');
      assert.match(text, says, `${link}: ${text}`);
      assert.doesNotMatch(text, /\b(must|got|the|cannot|invalid)\b/, `${link} in English: ${text}`);
    }
    // Removing the leader with the robots' eraser: the world needs its leader.
    const removed = await page.evaluate(async () => {
      const { Tool } = await import('/pkg/formica_wasm.js');
      const [x, y] = window.formica.views().center;
      try { window.formica.sim.paint(Tool.Remove, x, y, 0.3); return 'removed'; } catch (e) { return e.message; }
    });
    assert.match(removed, /^O mundo precisa do seu líder/, removed);
  },

  async 'i18n: the plot axes take the decimal comma'() {
    const page = await open('/?lang=pt&preset=test1');
    await page.evaluate(() => window.formica.sim.step(200));
    // The words the page hands the core's plots carry the language's mark,
    // and the mark is what the axes are drawn with: the same plots with a
    // point differ, and drawn twice alike do not.
    const drawn = await page.evaluate(() => {
      const { sim, plotWords } = window.formica;
      const canvas = document.createElement('canvas');
      [canvas.width, canvas.height] = [480, 640];
      const pixels = (words) => {
        sim.drawPlots(canvas, words);
        return Array.from(canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data).join();
      };
      const comma = pixels(plotWords);
      return { mark: plotWords.decimal, again: pixels(plotWords) === comma, point: pixels({ ...plotWords, decimal: '.' }) === comma };
    });
    assert.deepEqual(drawn, { mark: ',', again: true, point: false });
  },

  async 'i18n: a Portuguese browser gets Portuguese, and ?lang=en English'() {
    const pt = await open('/', undefined, { locale: 'pt-PT' });
    assert.equal(await pt.getAttribute('html', 'lang'), 'pt');
    assert.equal(await pt.textContent('#step'), 'Passo');
    assert.equal(await pt.getAttribute('#zoom-in', 'aria-label'), 'Ampliar');
    const en = await open('/?lang=en', undefined, { locale: 'pt-PT' });
    assert.equal(await en.getAttribute('html', 'lang'), 'en');
    assert.equal(await en.textContent('#step'), 'Step');
    assert.equal(await en.textContent('#r-safety'), 'off');
    const plain = await open('/');
    assert.equal(await plain.getAttribute('html', 'lang'), 'en', 'the harness browser speaks English');
  },
};
