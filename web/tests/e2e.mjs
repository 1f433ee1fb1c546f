// End-to-end tests of the page in Debian's headless Chromium, driven by
// playwright-core: the page is served by `formica serve` on localhost and used
// as a person would — presets, dragging, keys, a gamepad, painting, files,
// parameters, share links (replayed in a fresh page and natively), embed mode
// and the error path. Screenshots land in out/e2e/.
//
// node e2e.mjs [path/to/formica] — the binary defaults to target/release/formica;
// E2E_ONLY=word runs only the tests whose names contain the word (a|b: either).

import { chromium } from 'playwright-core';
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';
import { teachingTests } from './teaching.mjs';
import { hostileTests } from './hostile.mjs';
import { trustTests } from './trust.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const shots = join(root, 'out/e2e');
mkdirSync(shots, { recursive: true });
const port = 8000 + Math.floor(Math.random() * 900) + 50;
const base = `http://127.0.0.1:${port}`;

const server = spawn(formica, ['serve', join(root, 'web'), '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok, fail) => {
  server.stdout.once('data', ok);
  server.once('exit', (code) => fail(new Error(`formica serve exited with ${code}`)));
});

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'],
});

// Every page of a test is closed after it, so no page animates behind the next test.
const contexts = [];

/** A fresh page at `path`, with the handle ready. */
async function open(path, init) {
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
  // Every wait of the page's (a selector, a condition) gets the same generous deadline.
  context.setDefaultTimeout(PATIENCE.timeout);
  contexts.push(context);
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  if (init) await page.addInitScript(init);
  await page.goto(base + path);
  await page.waitForFunction(() => window.formica && window.formica.sim);
  page.errors = errors;
  return page;
}

/** Pixels of the world canvas that are close to `rgb`. */
async function countColour(page, rgb, tolerance = 40) {
  return page.evaluate(([rgb, tol]) => {
    const c = document.getElementById('world');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - rgb[0]) < tol && Math.abs(d[i + 1] - rgb[1]) < tol && Math.abs(d[i + 2] - rgb[2]) < tol) n++;
    }
    return n;
  }, [rgb, tolerance]);
}

// How long a test waits for what it needs — a step count reached, a frame
// drawn — before it gives up: generous, since a loaded machine steps slowly.
// A test waits for a condition, never for a fixed time, and judges no timing.
const PATIENCE = { timeout: 60000 };

/** Waits until the world canvas has more than `atLeast` pixels close to `rgb` (a frame drawn). */
async function waitForColour(page, rgb, atLeast, tolerance = 40) {
  await page.waitForFunction(([rgb, tol, atLeast]) => {
    const c = document.getElementById('world');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - rgb[0]) < tol && Math.abs(d[i + 1] - rgb[1]) < tol && Math.abs(d[i + 2] - rgb[2]) < tol) n++;
    }
    return n > atLeast;
  }, [rgb, tolerance, atLeast], PATIENCE);
}

/** Waits until the run has passed step `n`. */
const waitForSteps = (page, n) => page.waitForFunction((n) => window.formica.sim.steps() > n, n, PATIENCE);

/** Body centres [[x, y], …] in metres, leader first, from the typed-array views. */
const bodies = (page) => page.evaluate(() => {
  const c = window.formica.views().center;
  const out = [];
  for (let i = 0; i < c.length; i += 2) out.push([c[i], c[i + 1]]);
  return out;
});

const KEY_AXES = { ArrowRight: [0, 1], ArrowLeft: [0, -1], ArrowUp: [1, 1], ArrowDown: [1, -1] };

/**
 * Holds an arrow key until the leader has gone `metres` its way, then lets go.
 * A drive measured in metres, not milliseconds: under load the page steps
 * slower, and a fixed hold would drive it less far.
 */
async function driveLeader(page, key, metres) {
  const [axis, sign] = KEY_AXES[key];
  const from = await page.evaluate((a) => window.formica.views().center[a], axis);
  await page.keyboard.down(key);
  try {
    await page.waitForFunction(([a, s, f, m]) => s * (window.formica.views().center[a] - f) > m, [axis, sign, from, metres], PATIENCE);
  } finally {
    await page.keyboard.up(key);
  }
}

/** Page coordinates of world point (x, y) metres, through the page's camera. */
const toPage = (page, [x, y]) => page.evaluate(([x, y]) => {
  const c = document.getElementById('world');
  const r = c.getBoundingClientRect();
  const [px, py] = window.formica.sim.toCanvas(x, y);
  return [r.left + px * r.width / c.width, r.top + py * r.height / c.height];
}, [x, y]);

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;

const tests = {
  async 'a preset loads and draws its robots'() {
    const page = await open('/?preset=test8');
    await waitForColour(page, [20, 170, 40], 50);
    assert.ok(await countColour(page, [20, 170, 40]) > 50, 'green robots on the canvas');
    assert.ok(await countColour(page, [220, 20, 20]) > 10, 'a red leader on the canvas');
    assert.ok(await countColour(page, [0, 0, 0], 20) > 1000, 'black obstacles on the canvas');
    assert.equal((await bodies(page)).length, 5);
    assert.match(await page.textContent('#figure'), /Fig\. 5\.11/);
    await page.screenshot({ path: join(shots, 'preset.png') });
    // Choosing from the menu loads that preset.
    await page.selectOption('#preset', 'test6');
    await page.waitForFunction(() => window.formica.views().center.length === 2 * 29);
    assert.match(await page.textContent('#figure'), /Fig\. 5\.7/);
    assert.deepEqual(page.errors, []);
  },

  async 'dragging the leader moves it, and the followers after it'() {
    const page = await open('/?preset=test1');
    await page.selectOption('#speed', '4');
    const before = await bodies(page);
    const from = await toPage(page, before[0]);
    const to = await toPage(page, [before[0][0] + 8, before[0][1]]);
    await page.mouse.move(from[0], from[1]);
    await page.mouse.down();
    await page.mouse.move(to[0], to[1], { steps: 10 });
    // Held until the leader has gone 5 m and the followers 3 m on average, however slowly the page steps.
    await page.waitForFunction((before) => {
      const c = window.formica.views().center;
      let dx = 0;
      for (let i = 2; i < c.length; i += 2) dx += c[i] - before[i / 2][0];
      return c[0] - before[0][0] > 5 && dx / (c.length / 2 - 1) > 3;
    }, before, PATIENCE);
    await page.mouse.up();
    const after = await bodies(page);
    assert.ok(after[0][0] - before[0][0] > 5, `leader moved right: ${before[0][0]} → ${after[0][0]}`);
    const dx = mean(after.slice(1).map((p, i) => p[0] - before[i + 1][0]));
    assert.ok(dx > 3, `followers moved after it by ${dx} m`);
    await page.screenshot({ path: join(shots, 'drag.png') });
  },

  async 'arrow keys and a gamepad drive the leader'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    const x0 = (await bodies(page))[0][0];
    await driveLeader(page, 'ArrowRight', 1);
    const x1 = (await bodies(page))[0][0];
    assert.ok(x1 - x0 > 0.8, `keys: ${x0} → ${x1}`);
    // A gamepad whose stick points left.
    // Space pauses and plays.
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => window.formica.playing), false, 'Space paused');
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => window.formica.playing), true, 'Space plays');
    const pad = await open('/?preset=test1', () => {
      navigator.getGamepads = () => [{ axes: [-0.9, 0], buttons: [], connected: true }];
    });
    await pad.click('#play');
    const g0 = (await bodies(pad))[0][0];
    await pad.waitForFunction((g0) => window.formica.views().center[0] < g0 - 0.8, g0, PATIENCE);
    const g1 = (await bodies(pad))[0][0];
    assert.ok(g0 - g1 > 0.8, `gamepad: ${g0} → ${g1}`);
  },

  async 'overlays switch rays, links and the track log on and off'() {
    const page = await open('/?preset=test11');
    await page.evaluate(() => window.formica.sim.step(300)); // 3 s: the robots are inside the U, their rays on its walls
    await page.uncheck('input[data-overlay="2"]');
    const blue = await countColour(page, [30, 60, 220], 60);
    const rays = async () => [await countColour(page, [255, 120, 0], 50), await countColour(page, [202, 202, 202], 12)];
    const [hit0, miss0] = await rays();
    await page.check('input[data-overlay="2"]');
    const [hit1, miss1] = await rays();
    assert.ok(hit1 > hit0 + 5, `rays that see a wall are drawn orange: ${hit0} → ${hit1}`);
    assert.ok(miss1 > miss0 + 200, `rays that see nothing are drawn grey: ${miss0} → ${miss1}`);
    await page.uncheck('input[data-overlay="1"]');
    const blueOff = await countColour(page, [30, 60, 220], 60);
    assert.ok(blueOff < blue / 2, `links off: blue ${blue} → ${blueOff}`);
    // Run on until some robot is pushed off a wall, then show the repulsion.
    await page.evaluate(() => {
      const pushed = () => { const r = window.formica.views().repulsion; for (let i = 2; i < r.length; i += 2) if (Math.hypot(r[i], r[i + 1]) > 1) return true; return false; };
      for (let k = 0; k < 200 && !pushed(); k++) window.formica.sim.step(10);
    });
    await page.check('input[data-overlay="16"]');
    await page.check('input[data-overlay="4"]');
    await page.screenshot({ path: join(shots, 'overlays.png') });
    assert.ok(await countColour(page, [200, 0, 200], 50) > 5, 'repulsion vectors are drawn');
  },

  async 'differential robots are drawn with their wheel axis and holonomic point'() {
    const page = await open('/?preset=test12');
    await page.evaluate(() => window.formica.sim.step(300));
    // Three small robots in an 80 m world: a few pixels each (drawn by the paused page's next readout frame).
    await waitForColour(page, [30, 60, 220], 5);
    await waitForColour(page, [235, 190, 0], 2);
    const blue = await countColour(page, [30, 60, 220], 40);
    const yellow = await countColour(page, [235, 190, 0], 40);
    assert.ok(blue >= 6, `blue bodies: ${blue} pixels`);
    assert.ok(yellow >= 3, `yellow holonomic points: ${yellow} pixels`);
    await page.screenshot({ path: join(shots, 'differential.png') });
  },

  async 'painting adds an obstacle, the eraser removes it'() {
    const page = await open('/?preset=test1');
    const black0 = await countColour(page, [0, 0, 0], 20);
    await page.check('input[name=tool][value=obstacle]');
    await page.fill('#brush', '2');
    const p = await toPage(page, [5, 25]);
    await page.mouse.move(p[0], p[1]);
    await page.mouse.down();
    await page.mouse.move(p[0] + 60, p[1], { steps: 6 });
    await page.mouse.up();
    await waitForColour(page, [0, 0, 0], black0 + 500, 20);
    const black1 = await countColour(page, [0, 0, 0], 20);
    assert.ok(black1 > black0 + 500, `obstacle pixels ${black0} → ${black1}`);
    await page.screenshot({ path: join(shots, 'paint.png') });
    await page.check('input[name=tool][value=erase]');
    await page.fill('#brush', '4');
    await page.mouse.click(p[0] + 30, p[1]);
    await page.waitForFunction(([black1]) => {
      const c = document.getElementById('world');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] < 20 && d[i + 1] < 20 && d[i + 2] < 20) n++;
      return n < black1;
    }, [black1], PATIENCE);
    assert.ok(await countColour(page, [0, 0, 0], 20) < black1, 'erased');
    // A robot placed with the robot tool joins the world.
    await page.check('input[name=tool][value=robot]');
    const q = await toPage(page, [25, 22]);
    await page.mouse.click(q[0], q[1]);
    assert.equal((await bodies(page)).length, 7);
  },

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

  async 'parameters apply live and bad values are refused'() {
    const page = await open('/?preset=test8');
    await page.fill('input[data-key="robot.kappa"]', '3.5');
    await page.dispatchEvent('input[data-key="robot.kappa"]', 'change');
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.kappa), 3.5);
    await page.fill('input[data-key="robot.radius"]', '-1');
    await page.dispatchEvent('input[data-key="robot.radius"]', 'change');
    // The reason sits next to the field, not in the page-wide error box.
    assert.match(await page.textContent('#error-robot-radius'), /robot\.radius/);
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.radius), 0.25, 'unchanged');
    await page.click('#defaults');
    assert.equal(await page.evaluate(() => window.formica.sim.params().robot.kappa), 2);
  },

  async 'a copied link opens in a fresh page with the same world, parameters and hash'() {
    const page = await open('/?preset=test8');
    await page.fill('input[data-key="potential.vehicle.xi"]', '0.07');
    await page.dispatchEvent('input[data-key="potential.vehicle.xi"]', 'change');
    const leaderStart = (await bodies(page))[0];
    await page.click('#play');
    await driveLeader(page, 'ArrowUp', 1);
    // Some steps after the key is let go, so the link records a stop too.
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 40);
    await page.click('#play');
    const a = await page.evaluate(() => ({ hash: window.formica.sim.hash(), steps: window.formica.sim.steps(), params: window.formica.sim.params(), png: Array.from(window.formica.sim.worldPng()) }));
    a.leaderStart = leaderStart;
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    assert.match(link, /#s=[A-Za-z0-9_-]+&h=[0-9a-f]{16}(&|$)/);
    const watch = await open(link.replace(base, ''));
    await watch.click('#play');
    await watch.waitForSelector('#replay-note:not([hidden])');
    // Waits for the replay to carry the leader up, however slowly the page steps.
    await watch.waitForFunction((y) => window.formica.views().center[1] > y + 0.3, a.leaderStart[1], PATIENCE).catch(() => {});
    const moved = await bodies(watch);
    assert.ok(moved[0][1] > a.leaderStart[1] + 0.3, `Play replays the recorded drive: y ${a.leaderStart[1]} → ${moved[0][1]}`);
    const fresh = await open(link.replace(base, ''));
    assert.match(await fresh.textContent('#figure'), /shared link/);
    await fresh.evaluate((n) => window.formica.sim.step(n), a.steps);
    const b = await fresh.evaluate(() => ({ hash: window.formica.sim.hash(), params: window.formica.sim.params(), png: Array.from(window.formica.sim.worldPng()) }));
    assert.equal(b.hash, a.hash, 'the replayed drive gives the same trajectory');
    assert.deepEqual(b.params, a.params);
    assert.deepEqual(b.png, a.png);
    await fresh.screenshot({ path: join(shots, 'shared.png') });
    const native = execFileSync(formica, ['run', '--url', link]).toString();
    assert.ok(native.includes(a.hash), `formica run --url prints ${a.hash}: ${native}`);
  },

  async 'a corrupt link shows the error and the page still runs'() {
    const page = await open('/#s=AQ-this-is-not-a-scenario');
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await page.textContent('#error'), /link cannot be opened/);
    await page.screenshot({ path: join(shots, 'corrupt-link.png') });
    await page.click('#play');
    await waitForSteps(page, 10); // still running
  },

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

  async 'the 45-robot formation of Fig. 5.2 runs and draws'() {
    const page = await open('/?preset=test1-45');
    await page.click('#play');
    // Issue 20: a fixed 1.5 s here once saw fewer than 50 steps on a loaded machine.
    await waitForSteps(page, 50); // it runs
    assert.equal((await bodies(page)).length, 46);
    await waitForColour(page, [20, 170, 40], 45 * 20);
    assert.ok(await countColour(page, [20, 170, 40]) > 45 * 20, 'every robot drawn');
    await page.screenshot({ path: join(shots, 'formation-45.png') });
  },
};

Object.assign(tests, {
  async 'the swarm preset runs 10 000 robots with the leader dragged through it'() {
    const page = await open('/?preset=swarm');
    assert.equal((await bodies(page)).length, 10001);
    await page.click('#play');
    // Drag the leader east, as a person would.
    const box = await page.locator('#world').boundingBox();
    const [lx, ly] = (await bodies(page))[0];
    const w = await page.evaluate(() => window.formica.sim.worldWidth());
    const px = (x) => box.x + (x / w) * box.width;
    const py = (y) => box.y + box.height - (y / (w * box.height / box.width)) * box.height;
    await page.mouse.move(px(lx), py(ly));
    await page.mouse.down();
    await page.mouse.move(px(lx + 30), py(ly), { steps: 10 });
    await page.waitForFunction((lx) => window.formica.views().center[0] > lx + 1, lx, PATIENCE);
    await waitForSteps(page, 20); // it runs
    // The frame rate shows once a second of frames has been counted.
    await page.waitForFunction(() => /[\d.]+ fps/.test(document.getElementById('perf').textContent), null, PATIENCE);
    await page.mouse.up();
    const [lx1] = (await bodies(page))[0];
    assert.ok(lx1 - lx > 1, `the leader was dragged east: ${lx} → ${lx1}`);
    const perf = await page.textContent('#perf');
    const m = perf.match(/step ([\d.]+) ms · draw ([\d.]+) ms · ([\d.]+) fps/);
    assert.ok(m, `the overlay shows step time and frame rate: ${perf}`);
    assert.ok(Number(m[1]) > 0 && Number(m[3]) > 0, perf);
    await page.screenshot({ path: join(shots, 'swarm.png') });
    assert.ok(await countColour(page, [20, 170, 40]) > 20000, 'the swarm is drawn');
  },

  async 'a world over the robot limit is refused naming the limit and the page runs on'() {
    const page = await open('/?preset=test1');
    // 1100 × 1000 pixels, a robot every second pixel both ways: 275 000 robots.
    const [b64, count] = await page.evaluate(() => {
      const c = document.createElement('canvas');
      c.width = 1100; c.height = 1000;
      const g = c.getContext('2d');
      g.fillStyle = '#fff'; g.fillRect(0, 0, 1100, 1000);
      g.fillStyle = '#ff0000'; g.fillRect(2, 2, 1, 1);
      g.fillStyle = '#00ff00';
      let n = 0; // off the bitmap's edge, which counts as obstacle
      for (let y = 6; y < 996; y += 2) for (let x = 4; x < 1096; x += 2) { g.fillRect(x, y, 1, 1); n++; }
      return [c.toDataURL('image/png').split(',')[1], n];
    });
    assert.ok(count > 250000, `${count} robots`);
    await page.setInputFiles('#upload', { name: 'crowd.png', mimeType: 'image/png', buffer: Buffer.from(b64, 'base64') });
    await page.waitForSelector('#error:not([hidden])');
    const text = await page.textContent('#error');
    // Counting stops at one over the limit, so the error names the limit.
    assert.match(text, /more robots than the limit of 250000 \(MAX_ROBOTS\)/, text);
    assert.equal((await bodies(page)).length, 6, 'the old world stays');
    await page.click('#play');
    await waitForSteps(page, 5); // still running
  },
});

// Issue 7's bugs: the panel is a view of the core, never a second state.
const setField = (page, key, value) => page.evaluate(([key, value]) => {
  const input = document.querySelector(`[data-key="${key}"]`);
  if (input.type === 'checkbox') input.checked = value; else input.value = value;
  input.dispatchEvent(new Event('change', { bubbles: true }));
}, [key, value]);
const fieldState = (page, key) => page.evaluate((key) => {
  const input = document.querySelector(`[data-key="${key}"]`);
  const note = input.closest('label').querySelector('.field-error');
  return { tag: input.tagName, value: input.value, invalid: input.classList.contains('invalid'), error: note && !note.hidden ? note.textContent : '' };
}, key);
const core = (page) => page.evaluate(() => window.formica.sim.params());

Object.assign(tests, {
  async 'keys with a few names are menus of those names'() {
    const page = await open('/?preset=test1');
    for (const [key, names] of [['potential.kind', ['spring', 'constant', 'log']], ['robot.kind', ['holonomic', 'differential']], ['tracking.mode', ['off', 'v1', 'v2', 'v3', 'navigation']]]) {
      const options = await page.evaluate((key) => {
        const el = document.querySelector(`[data-key="${key}"]`);
        return el.tagName === 'SELECT' ? [...el.options].map((o) => o.value) : el.tagName;
      }, key);
      assert.deepEqual(options, names, key);
    }
  },

  async 'a bad value blocks no other edit and says what is wrong next to its field'() {
    const page = await open('/?preset=test1');
    await setField(page, 'robot.radius', '-1');
    let radius = await fieldState(page, 'robot.radius');
    assert.ok(radius.invalid && /radius/.test(radius.error) && /above 0/.test(radius.error), JSON.stringify(radius));
    await setField(page, 'robot.kappa', '3');
    assert.equal((await core(page)).robot.kappa, 3, 'κ applied despite the bad radius');
    assert.equal((await fieldState(page, 'robot.kappa')).invalid, false);
    await setField(page, 'robot.radius', '0.3');
    radius = await fieldState(page, 'robot.radius');
    assert.ok(!radius.invalid && radius.error === '', JSON.stringify(radius));
    assert.equal((await core(page)).robot.radius, 0.3);
    await setField(page, 'robot.kappa', 'abc');
    assert.match((await fieldState(page, 'robot.kappa')).error, /not a number/);
    await setField(page, 'robot.kappa', '1e400');
    assert.match((await fieldState(page, 'robot.kappa')).error, /too large/);
    assert.equal((await core(page)).robot.kappa, 3, 'a refused value changes nothing');
    await setField(page, 'tracking.log_len', '2.5');
    const len = await fieldState(page, 'tracking.log_len');
    assert.ok(/whole number/.test(len.error) && !/line \d|column/.test(len.error), len.error);
  },

  async 'the panel shows what the core has, through replays and resets'() {
    const page = await open('/?preset=test1');
    await page.evaluate(() => window.formica.sim.step(30));
    await setField(page, 'robot.kappa', '7');
    await page.evaluate(() => window.formica.sim.step(30));
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const fresh = await open(link.slice(link.indexOf('/', 8)));
    assert.equal((await fieldState(fresh, 'robot.kappa')).value, '2', 'the link starts at κ = 2');
    await fresh.evaluate(() => window.formica.sim.step(45));
    assert.equal((await core(fresh)).robot.kappa, 7);
    // The panel follows the core at its next readout.
    await fresh.waitForFunction(() => document.querySelector('[data-key="robot.kappa"]').value === '7', null, PATIENCE);
    await setField(fresh, 'robot.v_max', '5');
    assert.equal((await core(fresh)).robot.kappa, 7, 'another edit keeps the replayed κ');
    await fresh.click('#reset');
    assert.equal((await core(fresh)).robot.kappa, 2);
    assert.equal((await fieldState(fresh, 'robot.kappa')).value, '2', 'reset shows the start');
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

  async 'an unknown preset opens the default one with a notice'() {
    for (const path of ['/?preset=nope', '/?embed=1&preset=nope']) {
      const page = await open(path);
      assert.match(await page.textContent('#error'), /nope/, path);
      await page.click('#play');
      await waitForSteps(page, 3); // the page runs
      await page.click('#play');
      await page.click('#step');
    }
  },

  async 'after a reset the user can take over the replayed drive'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    await driveLeader(page, 'ArrowUp', 0.5);
    await page.click('#reset');
    // Reset keeps the run playing: the recorded drive replays at once.
    assert.ok(await page.evaluate(() => window.formica.playing), 'still playing after reset');
    assert.ok(await page.evaluate(() => window.formica.sim.replaying()), 'the drive replays');
    const y0 = (await bodies(page))[0][1];
    await driveLeader(page, 'ArrowDown', 0.5);
    assert.equal(await page.evaluate(() => window.formica.sim.replaying()), false, 'the recording is cut');
    const y1 = (await bodies(page))[0][1];
    assert.ok(y1 < y0 - 0.3, `the leader follows the key: ${y0} → ${y1}`);
  },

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
});

Object.assign(tests, {
  async 'removing the leader says to move it, in the words of the page, and the world stays'() {
    const page = await open('/?preset=test1');
    await page.check('input[name=tool][value=remove]');
    const box = await page.locator('#world').boundingBox();
    const [lx, ly] = (await bodies(page))[0];
    const [w, h] = await page.evaluate(() => [window.formica.sim.worldWidth(), window.formica.sim.worldHeight()]);
    await page.mouse.click(box.x + (lx / w) * box.width, box.y + (1 - ly / h) * box.height);
    const text = await page.textContent('#error');
    assert.match(text, /leader tool/i, text);
    assert.doesNotMatch(text, /red pixel/, text);
    assert.equal((await bodies(page)).length, 6, 'nothing removed');
  },

  async 'a paused page does not redraw every frame'() {
    const page = await open('/?preset=test1');
    const draws = await page.evaluate(async () => {
      const sim = window.formica.sim;
      let n = 0;
      const draw = sim.draw.bind(sim);
      sim.draw = (...a) => { n++; return draw(...a); };
      // A fixed second on purpose: what is measured is an upper bound on the
      // draws in a window of time, not progress, and a slow machine only
      // draws fewer.
      await new Promise((ok) => setTimeout(ok, 1000));
      return n;
    });
    assert.ok(draws <= 6, `${draws} draws in a paused second`);
  },

  async 'five hundred robots do not drown the world in link lines'() {
    const page = await open('/?preset=test1');
    const b64 = await page.evaluate(() => {
      const c = document.createElement('canvas');
      c.width = 400; c.height = 300;
      const g = c.getContext('2d');
      g.fillStyle = '#fff'; g.fillRect(0, 0, 400, 300);
      g.fillStyle = '#ff0000'; g.fillRect(200, 150, 1, 1);
      g.fillStyle = '#00ff00';
      let n = 0;
      for (let y = 40; y < 260 && n < 500; y += 8) for (let x = 40; x < 360 && n < 500; x += 8) { if (Math.abs(x - 200) + Math.abs(y - 150) > 6) { g.fillRect(x, y, 1, 1); n++; } }
      return c.toDataURL('image/png').split(',')[1];
    });
    await page.setInputFiles('#upload', { name: 'crowd.png', mimeType: 'image/png', buffer: Buffer.from(b64, 'base64') });
    await page.waitForFunction(() => window.formica.views().center.length === 2 * 501);
    assert.ok(await page.isChecked('input[data-overlay="1"]'), 'links on');
    const area = await page.evaluate(() => { const c = document.getElementById('world'); return c.width * c.height; });
    const blue = await countColour(page, [30, 60, 220], 60);
    assert.ok(blue < 0.02 * area, `link blue covers ${(100 * blue / area).toFixed(1)} % of the world`);
  },
});

Object.assign(tests, {
  async 'on a 390 px phone nothing overflows and Play is under the world'() {
    const context = await browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true, deviceScaleFactor: 2 });
    context.setDefaultTimeout(PATIENCE.timeout);
    contexts.push(context);
    const page = await context.newPage();
    await page.goto(`${base}/?preset=test11`);
    await page.waitForFunction(() => window.formica && window.formica.sim);
    const m = await page.evaluate(() => {
      const play = document.getElementById('play').getBoundingClientRect();
      const world = document.getElementById('world').getBoundingClientRect();
      return { width: document.documentElement.scrollWidth, play: [play.top, play.bottom, play.height], world: [world.left, world.right, world.bottom] };
    });
    assert.ok(m.width <= 390, `page ${m.width} px wide`);
    assert.ok(m.world[0] >= 0 && m.world[1] <= 390, `world inside the screen: ${m.world}`);
    assert.ok(m.play[0] > m.world[2] && m.play[1] <= 844, `Play under the world, on the first screen: ${m.play}`);
    assert.ok(m.play[2] >= 44, `Play is a 44 px touch target: ${m.play[2]}`);
    await page.tap('#play');
    await waitForSteps(page, 5); // a tap plays
    await page.screenshot({ path: join(shots, 'phone.png') });
  },
});

Object.assign(tests, {
  async 'a replay stops at the end of its recording and says whether the hash matches'() {
    const page = await open('/?preset=test1');
    await page.click('#play');
    await driveLeader(page, 'ArrowRight', 0.5);
    await waitForSteps(page, await page.evaluate(() => window.formica.sim.steps()) + 20);
    await page.click('#play');
    await page.click('#copy-link');
    const link = await page.inputValue('#link');
    const steps = await page.evaluate(() => window.formica.sim.steps());
    assert.match(link, /&h=[0-9a-f]{16}(&|$)/, link);
    for (const [url, says] of [[link, /match the link's/], [link.replace(/&h=[0-9a-f]{16}/, '&h=0123456789abcdef'), /differs from the link/]]) {
      const fresh = await open(url.slice(url.indexOf('/', 8)));
      await fresh.click('#play');
      await fresh.waitForFunction(() => !window.formica.playing, null, PATIENCE);
      assert.equal(await fresh.evaluate(() => window.formica.sim.steps()), steps, 'stopped at the end of the recording');
      assert.match(await fresh.textContent('#status'), says);
    }
  },

  async 'reset to this preset brings back the preset, thesis defaults the thesis'() {
    const page = await open('/?preset=test11');
    await setField(page, 'potential.leader.xi', '0.3');
    assert.equal((await core(page)).potential.leader.xi, 0.3);
    await page.click('#preset-params');
    assert.equal((await core(page)).potential.leader.xi, 0.1, 'Test 11 has ξ = 0.1');
    assert.equal((await fieldState(page, 'potential.leader.xi')).value, '0.1');
    await page.click('#defaults');
    assert.equal((await core(page)).potential.leader.xi, 0.05, 'the thesis default');
    await page.setInputFiles('#upload', join(root, 'worlds/field.png'));
    await page.waitForFunction(() => window.formica.views().center.length === 10);
    assert.ok(await page.isDisabled('#preset-params'), 'no preset behind an upload');
  },
});

Object.assign(tests, teachingTests({ browser, contexts, open, base, shots, countColour, bodies, toPage, driveLeader, waitForColour, waitForSteps, PATIENCE }));
Object.assign(tests, hostileTests({ open, root, shots, PATIENCE }));
Object.assign(tests, trustTests({ open, base, shots, formica, countColour, bodies, toPage, PATIENCE }));

let failed = 0;
// E2E_ONLY=word runs just the tests whose names contain it (words|apart: any of them).
const only = process.env.E2E_ONLY?.split('|');
for (const [name, test] of Object.entries(tests)) {
  if (only && !only.some((word) => name.includes(word))) continue;
  // How long each took, to find where a slow run's time went (never judged).
  const started = Date.now();
  const took = () => `(${((Date.now() - started) / 1000).toFixed(1)} s)`;
  try {
    await test();
    console.log(`ok   ${name} ${took()}`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${name} ${took()}\n     ${e.stack ?? e}`);
  } finally {
    for (const c of contexts.splice(0)) await c.close();
  }
}
await browser.close();
server.kill();
console.log(failed ? `${failed} end-to-end test(s) failed` : 'all end-to-end tests passed');
process.exit(failed ? 1 : 0);
