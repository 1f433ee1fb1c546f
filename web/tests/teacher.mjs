// End-to-end tests of what a teacher meets first (issue 23, point 8): each
// fixed defect of the page as a teacher or a student found it, pinned so it
// stays fixed. Run by e2e.mjs over harness.mjs.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { open, phone, setField, bodies, root, PATIENCE } from './harness.mjs';

/** The opening comment of a world file, its lines joined: what the file says the scenario is. */
function opening(name) {
  const lines = readFileSync(join(root, 'worlds', `${name}.toml`), 'utf8').split('\n');
  const comment = [];
  for (const line of lines) {
    if (!line.startsWith('#')) break;
    comment.push(line.replace(/^#\s*/, ''));
  }
  return comment.join(' ').trim();
}

/**
 * Records every text drawn on the canvas `id` (the words, their font) into
 * `window.drawnTexts[id]`: what plotters and the renderer write, read back.
 */
function recordTexts() {
  window.drawnTexts = {};
  const fill = CanvasRenderingContext2D.prototype.fillText;
  CanvasRenderingContext2D.prototype.fillText = function (text, ...rest) {
    const id = this.canvas.id || '?';
    (window.drawnTexts[id] ??= []).push({ text: String(text), font: this.font });
    if (window.drawnTexts[id].length > 4000) window.drawnTexts[id].splice(0, 2000);
    return fill.call(this, text, ...rest);
  };
}

/** The texts drawn on canvas `id` since the last call (which forgets them). */
const drawnSince = (page, id) => page.evaluate((id) => {
  const texts = window.drawnTexts[id] ?? [];
  window.drawnTexts[id] = [];
  return texts;
}, id);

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

  async 'each scenario says what it is, from its world file'() {
    const page = await open('/?preset=test11');
    assert.equal(await page.isVisible('#about'), true, 'the explanation is offered');
    assert.equal(await page.isVisible('#about-text'), false, 'folded until asked for');
    await page.click('#about summary');
    const said = (await page.textContent('#about-text')).replace(/\s+/g, ' ').trim();
    assert.equal(said, opening('test11'), 'the whole opening comment of worlds/test11.toml');
    assert.match(said, /U trap/);
    // Another scenario, another explanation.
    await page.selectOption('#preset', 'bottle-1');
    await page.waitForFunction(() => /cycle/.test(document.getElementById('about-text').textContent), null, PATIENCE);
    assert.equal((await page.textContent('#about-text')).replace(/\s+/g, ' ').trim(), opening('bottle-1'));
    // A world of one's own has no file to explain it.
    await page.setInputFiles('#upload', join(root, 'worlds', 'free-5.png'));
    await page.waitForFunction(() => document.getElementById('about').hidden, null, PATIENCE);
  },

  async 'the legend shows the goal, the track log, the field scale and what the plots plot'() {
    const page = await open('/?preset=test11');
    const look = await page.evaluate(() => {
      const css = (sel) => { const el = document.querySelector(sel); return el && { shown: el.offsetParent !== null, style: getComputedStyle(el) }; };
      const goal = css('.legend [data-colour=goal]');
      const log = css('.legend [data-colour=track-log]');
      const ramp = css('.legend [data-colour=field-0]');
      return {
        goal: goal && { shown: goal.shown, border: goal.style.borderTopColor, dash: goal.style.borderTopStyle },
        log: log && { shown: log.shown, image: log.style.backgroundImage },
        ramp: ramp && { shown: ramp.shown, image: ramp.style.backgroundImage },
        words: document.querySelector('.legend').textContent,
      };
    });
    // The renderer's colours (core style.rs): the goal's green at 80 %, the log's red, viridis' ends.
    assert.deepEqual(look.goal, { shown: true, border: 'rgba(20, 170, 40, 0.8)', dash: 'dashed' });
    assert.ok(look.log.shown && look.log.image.includes('rgba(220, 20, 20, 0.9'), look.log.image);
    assert.ok(look.ramp.shown && look.ramp.image.startsWith('linear-gradient'), look.ramp.image);
    assert.ok(look.ramp.image.includes('rgb(68, 1, 84)') && look.ramp.image.includes('rgb(253, 231, 37)'), look.ramp.image);
    assert.match(look.words, /goal/);
    assert.match(look.words, /potential field: low → high/);
    assert.match(look.words, /time in seconds/);
    assert.match(look.words, /one line per robot/);
  },

  async 'the plots wait for data, then show a time axis and name each robot\'s line'() {
    const page = await open('/?preset=test11', recordTexts);
    // Step 0: no time has passed, so no axes of "0.0 0.0 0.0" — words instead.
    await page.waitForFunction(() => (window.drawnTexts.plots ?? []).some((t) => t.text.startsWith('no data yet')), null, PATIENCE);
    const empty = await drawnSince(page, 'plots');
    assert.ok(!empty.some((t) => /^-?\d+(\.\d+)?$/.test(t.text)), `no tick labels at step 0: ${empty.map((t) => t.text)}`);
    await page.evaluate(() => window.formica.sim.step(300));
    await page.waitForFunction(() => (window.drawnTexts.plots ?? []).some((t) => t.text === 'time, s'), null, PATIENCE);
    const texts = (await drawnSince(page, 'plots')).map((t) => t.text);
    assert.equal(texts.filter((t) => t === 'time, s').length % 4, 0, 'every panel has its time axis');
    const robots = (await bodies(page)).length - 1;
    for (let i = 1; i <= robots; i++) assert.ok(texts.includes(`robot ${i}`), `robot ${i}'s line is named: ${texts}`);
    // The flat "robots tracking the log" (none yet) has a span its ticks tell apart.
    const ticks = new Set(texts.filter((t) => /^-?\d+(\.\d+)?$/.test(t)));
    assert.ok(ticks.size >= 8, `distinct tick labels: ${[...ticks]}`);
    // The inspected robot's line is bold and says so.
    await page.evaluate(() => window.formica.sim.select(1));
    await page.waitForFunction(() => (window.drawnTexts.plots ?? []).some((t) => t.text === 'robot 2 (inspected)'), null, PATIENCE);
    // 45 robots: too many to name; the inspected one still is.
    const crowd = await open('/?preset=test1-45&inspect=3', recordTexts);
    await crowd.evaluate(() => window.formica.sim.step(50));
    await crowd.waitForFunction(() => (window.drawnTexts.plots ?? []).some((t) => t.text === 'robot 3 (inspected)'), null, PATIENCE);
    const many = (await drawnSince(crowd, 'plots')).map((t) => t.text);
    assert.ok(many.includes('distance to the leader, m (a line per robot)'), many.join(' | '));
    assert.ok(!many.includes('robot 1'), 'the others are not named one by one');
  },

  async 'the inspector\'s arrows are readable and reach past the body when zoomed'() {
    const page = await open('/?preset=test11&inspect=1');
    await page.evaluate(() => window.formica.sim.step(150));
    await page.waitForFunction(() => window.formica.sim.inspection()?.arrowPx > 0, null, PATIENCE);
    const longest = (i) => Math.max(...i.terms.map((t) => t.magnitude)) * i.arrowPx / i.arrowNewtons;
    const at1 = await page.evaluate(() => window.formica.sim.inspection());
    // Forces of a few newtons against f_max = 40 N were 3-10 px; now the longest is 28-70 px.
    assert.ok(longest(at1) >= 28 && longest(at1) <= at1.arrowPx + 1e-9, `longest arrow ${longest(at1)} px`);
    assert.ok([1, 2, 5].includes(at1.arrowNewtons / 10 ** Math.floor(Math.log10(at1.arrowNewtons))), `a round scale: ${at1.arrowNewtons} N`);
    await page.waitForFunction(() => [...document.querySelectorAll('#inspect-facts dt')].some((dt) => dt.textContent === 'arrow scale'), null, PATIENCE);
    // Zoomed ×8 on the robot: its disc is large; the longest arrow still reaches past it.
    // ?inspect= counts from 1: robot 1, the first after the leader.
    const robot = (await bodies(page))[1];
    const zoomed = await page.evaluate(([x, y]) => {
      const s = window.formica.sim;
      const [px, py] = s.toCanvas(x, y);
      for (let k = 0; k < 3; k++) s.zoomAt(px, py, 2);
      const [ex] = s.toCanvas(x + s.params().robot.radius, y);
      return { radiusPx: ex - s.toCanvas(x, y)[0] };
    }, robot);
    await page.waitForFunction((r) => window.formica.sim.inspection().arrowPx > 2.5 * r, zoomed.radiusPx, PATIENCE);
    const at8 = await page.evaluate(() => window.formica.sim.inspection());
    assert.ok(longest(at8) > zoomed.radiusPx + 10, `longest ${longest(at8)} px beyond a ${zoomed.radiusPx} px disc`);
  },

  async 'a 900 × 900 embed shows its world, run controls and plots without scrolling'() {
    for (const controls of ['run,plots', 'plots', 'run,overlays,plots']) {
      const page = await open(`/?embed=1&controls=${controls}&preset=test11&inspect=1`, undefined, { viewport: { width: 900, height: 900 } });
      await page.evaluate(() => window.formica.sim.step(100));
      await page.waitForFunction(() => document.getElementById('plots').height > 0, null, PATIENCE);
      const m = await page.evaluate(() => ({
        scroll: document.documentElement.scrollHeight,
        plots: document.getElementById('plots-box').getBoundingClientRect().bottom,
        world: document.getElementById('world').getBoundingClientRect().height,
        play: document.getElementById('play').getBoundingClientRect().bottom,
      }));
      assert.ok(m.scroll <= 900 + 1, `${controls}: the page is ${m.scroll} px tall`);
      assert.ok(m.plots <= 900 && m.play <= 900, `${controls}: plots end at ${m.plots}, Play at ${m.play}`);
      assert.ok(m.world >= 240, `${controls}: the world keeps ${m.world} px`);
    }
  },

  async 'on a phone the plots follow the run controls and the scale bar reads at 12 px'() {
    const page = await phone('/?preset=test11');
    await page.addInitScript(recordTexts);
    await page.reload();
    await page.waitForFunction(() => window.formica?.sim, null, PATIENCE);
    const m = await page.evaluate(() => {
      const box = (sel) => document.querySelector(sel).getBoundingClientRect();
      return { run: box('#panel .run').bottom, plots: box('#plots-box').top, params: box('#panel .params').top, zoom: box('#zoom-in').width };
    });
    assert.ok(m.plots > m.run && m.plots - m.run < 40, `plots right after the run controls: run ends ${m.run}, plots start ${m.plots}`);
    assert.ok(m.params > m.plots, 'the parameters come after the plots');
    assert.ok(m.zoom >= 44, `zoom buttons ${m.zoom} px wide`);
    await page.waitForFunction(() => (window.drawnTexts.world ?? []).some((t) => / c?m$/.test(t.text)), null, PATIENCE);
    const { font, ratio } = await page.evaluate(() => {
      const c = document.getElementById('world');
      return { font: window.drawnTexts.world.findLast((t) => / c?m$/.test(t.text)).font, ratio: c.width / c.clientWidth };
    });
    const px = Number(font.match(/(\d+(\.\d+)?)px/)[1]);
    assert.ok(px / ratio >= 11.5, `the scale bar's words are ${px} canvas px, ${(px / ratio).toFixed(1)} CSS px`);
  },

  async 'every canvas tool works from the keyboard'() {
    const page = await open('/?preset=test11');
    const state = () => page.evaluate(() => ({
      world: document.getElementById('r-world').textContent,
      robots: window.formica.sim.robotCount(),
      leader: [...window.formica.views().center.slice(0, 2)],
      selected: window.formica.sim.selected(),
      origin: [...window.formica.sim.toCanvas(0, 0)],
    }));
    const before = await state();
    // The tool is chosen from the keyboard: the radio group's arrows.
    await page.focus('input[name=tool][value=drive]');
    await page.keyboard.press('ArrowRight');
    assert.equal(await page.inputValue('input[name=tool]:checked'), 'obstacle');
    await page.focus('#world');
    for (let k = 0; k < 3; k++) await page.keyboard.press('ArrowUp');
    await page.keyboard.press('Shift+ArrowRight');
    await page.keyboard.press('Enter');
    await page.waitForFunction((w) => document.getElementById('r-world').textContent !== w, before.world, PATIENCE);
    const painted = await state();
    assert.deepEqual(painted.leader, before.leader, 'the arrows moved the cursor, not the leader');
    assert.match(await page.textContent("#status"), /obstacle tool used at/i);
    // Place a robot.
    await page.check('input[name=tool][value=robot]');
    await page.focus('#world');
    for (let k = 0; k < 6; k++) await page.keyboard.press('Shift+ArrowDown');
    await page.keyboard.press('Enter');
    await page.waitForFunction((n) => window.formica.sim.robotCount() === n + 1, before.robots, PATIENCE);
    // [ and ] step the inspector through the robots, round the end.
    await page.keyboard.press(']');
    assert.equal((await state()).selected, 0);
    await page.keyboard.press(']');
    assert.equal((await state()).selected, 1);
    await page.keyboard.press('[');
    await page.keyboard.press('[');
    assert.equal((await state()).selected, before.robots, 'from the first back to the last');
    assert.equal(await page.isVisible('#inspector'), true);
    // The Pan tool's arrows pan the view (zoomed in: the whole world does not pan).
    await page.click('#zoom-in');
    await page.click('#zoom-in');
    const zoomed = await state();
    await page.check('input[name=tool][value=pan]');
    await page.focus('#world');
    await page.keyboard.press('ArrowLeft');
    const panned = await state();
    assert.ok(panned.origin[0] > zoomed.origin[0], `the view panned: ${zoomed.origin} → ${panned.origin}`);
    // Back to Drive: the arrows drive the leader again.
    await page.check('input[name=tool][value=drive]');
    await page.focus('#world');
    await page.evaluate(() => { window.formica.playing = true; });
    await page.keyboard.down('ArrowRight');
    try {
      await page.waitForFunction((x) => window.formica.views().center[0] > x + 0.5, before.leader[0], PATIENCE);
    } finally { await page.keyboard.up('ArrowRight'); }
    // A robot placed at step 0 once broke the plots' per-robot history (an
    // internal error the page recovered from): none now.
    assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
    assert.deepEqual(page.errors, []);
  },

  async 'a link can be a checkpoint that opens at its moment'() {
    const page = await open('/?preset=test11');
    await page.evaluate(() => window.formica.sim.step(700));
    const saved = await page.evaluate(() => ({ hash: window.formica.sim.hash(), steps: window.formica.sim.steps() }));
    await page.check('#link-at');
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    assert.match(link, /&at=700(&|$)/);
    const again = await open(link.slice(link.indexOf('/', 8)));
    await again.waitForFunction((n) => window.formica.sim.steps() === n, saved.steps, PATIENCE);
    assert.equal(await again.evaluate(() => window.formica.sim.hash()), saved.hash, 'the very state it was saved at');
    await again.waitForFunction(() => /At step 700/.test(document.getElementById('notice').textContent), null, PATIENCE);
    assert.equal(await again.evaluate(() => window.formica.playing), false, 'paused there, for the teacher to go on');
    // Without the box ticked, the link opens at step 0 as before.
    await page.uncheck('#link-at');
    await page.click('#copy-link');
    assert.doesNotMatch(await page.inputValue('#link'), /&at=/);
    // A checkpoint that is no step number is said, and the link still opens.
    const bad = await open(`${link.slice(link.indexOf('/', 8)).replace('&at=700', '&at=seven')}`);
    await bad.waitForFunction(() => /at=seven is not a step number/.test(document.getElementById('notice').textContent), null, PATIENCE);
    assert.equal(await bad.evaluate(() => window.formica.sim.steps()), 0);
  },

  async 'a lesson on a phone and in an embed: its words under the world, nothing overflows'() {
    for (const path of ['/?lesson=u-trap', '/?lesson=u-trap&embed=1']) {
      const page = await phone(path);
      await page.waitForFunction(() => document.querySelector('#lesson h2, #lesson h3') !== null, null, PATIENCE);
      const m = await page.evaluate(() => {
        const box = (sel) => document.querySelector(sel)?.getBoundingClientRect();
        return {
          width: document.documentElement.scrollWidth,
          world: box('#world'), lesson: box('#lesson'), run: box('#panel .run'),
        };
      });
      assert.ok(m.width <= 390, `${path}: page ${m.width} px wide`);
      assert.ok(m.lesson.top >= m.world.bottom, `${path}: the words under the world (${m.lesson.top} ≥ ${m.world.bottom})`);
      assert.ok(m.lesson.left >= 0 && m.lesson.right <= 390, `${path}: the words inside the screen`);
      assert.ok(m.run.top < m.lesson.top, `${path}: Play before the long words`);
    }
  },
};
