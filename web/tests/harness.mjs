// The browser tests' shared harness: `formica serve` on localhost, Debian's
// headless Chromium driven by playwright-core, fresh pages on a desktop or a
// phone, the helpers the suites share (colours on the canvas, bodies, drives,
// parameter fields) and the runner that e2e.mjs hands the suites to.
//
// The server and the browser start when `run` does, not on import, so a suite
// module can be read (and its tests listed) without either.

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
/** The formica binary: the entry point's first argument, else the release build. */
export const formica = process.argv[2] ?? join(root, 'target/release/formica');
/** Where the screenshots land. */
export const shots = join(root, 'out/e2e');

// How long a test waits for what it needs — a step count reached, a frame
// drawn — before it gives up: generous, since a loaded machine steps slowly.
// A test waits for a condition, never for a fixed time, and judges no timing.
export const PATIENCE = { timeout: 60000 };

/** The page's address, once the server runs. */
export let base;
let browser;
// Every page of a test is closed after it, so no page animates behind the next test.
const contexts = [];

/** A browser context of the test, closed after it, with the generous deadline for every wait. */
export async function context(options) {
  // English unless a test asks for another locale: the page speaks the browser's language.
  const made = await browser.newContext({ acceptDownloads: true, locale: 'en-GB', ...options });
  // Every wait of the page's (a selector, a condition) gets the same generous deadline.
  made.setDefaultTimeout(PATIENCE.timeout);
  contexts.push(made);
  return made;
}

/** Goes to `path` in a new page of `ctx` and waits for the handle; `page.errors` collects the page's uncaught errors. */
async function visit(ctx, path, init) {
  const page = await ctx.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  if (init) await page.addInitScript(init);
  await page.goto(base + path);
  await page.waitForFunction(() => window.formica && window.formica.sim);
  page.errors = errors;
  return page;
}

/**
 * A fresh 1400 × 900 desktop page at `path`, with the handle ready; `init`
 * runs before the page's scripts; `options` are the browser context's
 * (`{ reducedMotion: 'reduce' }`, say).
 */
export async function open(path, init, options = {}) {
  return visit(await context({ viewport: { width: 1400, height: 900 }, ...options }), path, init);
}

/** A page on a 390 × 844 touch phone, with a CDP session (`page.cdp`) for raw touch events. */
export async function phone(path) {
  const ctx = await context({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true, deviceScaleFactor: 2 });
  const page = await visit(ctx, path);
  page.cdp = await ctx.newCDPSession(page);
  return page;
}

/** Pixels of the world canvas that are close to `rgb`. */
export async function countColour(page, rgb, tolerance = 40) {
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

/** Waits until the world canvas has more than `atLeast` pixels close to `rgb` (a frame drawn). */
export async function waitForColour(page, rgb, atLeast, tolerance = 40) {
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
export const waitForSteps = (page, n) => page.waitForFunction((n) => window.formica.sim.steps() > n, n, PATIENCE);

/** Body centres [[x, y], …] in metres, leader first, from the typed-array views. */
export const bodies = (page) => page.evaluate(() => {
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
export async function driveLeader(page, key, metres) {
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
export const toPage = (page, [x, y]) => page.evaluate(([x, y]) => {
  const c = document.getElementById('world');
  const r = c.getBoundingClientRect();
  const [px, py] = window.formica.sim.toCanvas(x, y);
  return [r.left + px * r.width / c.width, r.top + py * r.height / c.height];
}, [x, y]);

export const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;

/** Types `value` into the parameter field of `key` (ticks it, for a checkbox) and commits it as a person would. */
export const setField = (page, key, value) => page.evaluate(([key, value]) => {
  const input = document.querySelector(`[data-key="${key}"]`);
  if (input.type === 'checkbox') input.checked = value; else input.value = value;
  input.dispatchEvent(new Event('change', { bubbles: true }));
}, [key, value]);

/** What the field of `key` shows: its tag, its text, whether it is marked invalid and the error beside it. */
export const fieldState = (page, key) => page.evaluate((key) => {
  const input = document.querySelector(`[data-key="${key}"]`);
  const note = input.closest('label').querySelector('.field-error');
  return { tag: input.tagName, value: input.value, invalid: input.classList.contains('invalid'), error: note && !note.hidden ? note.textContent : '' };
}, key);

/** The core's parameters in force. */
export const core = (page) => page.evaluate(() => window.formica.sim.params());

/** Starts `formica serve --class` (the page and its class rooms, in memory) on a random local port and resolves once it listens. */
async function serve() {
  const port = 8000 + Math.floor(Math.random() * 900) + 50;
  const server = spawn(formica, ['serve', join(root, 'web'), '--class', '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
  await new Promise((ok, fail) => {
    server.stdout.once('data', ok);
    server.once('exit', (code) => fail(new Error(`formica serve exited with ${code}`)));
  });
  base = `http://127.0.0.1:${port}`;
  return server;
}

/** The suites' tests by name, in order; two tests of one name would hide one, so that is an error. */
function gather(suites) {
  const tests = new Map();
  for (const suite of suites) {
    for (const [name, test] of Object.entries(suite)) {
      if (tests.has(name)) throw new Error(`two tests are called “${name}”`);
      tests.set(name, test);
    }
  }
  return tests;
}

/**
 * Runs every test of `suites` (objects of tests by name), each in its own
 * pages, and exits 1 if any failed. E2E_ONLY=word runs just the tests whose
 * names contain it (words|apart: any of them).
 */
export async function run(suites) {
  const tests = gather(suites);
  const only = process.env.E2E_ONLY?.split('|');
  const chosen = [...tests].filter(([name]) => !only || only.some((word) => name.includes(word)));
  mkdirSync(shots, { recursive: true });
  const server = await serve();
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  let failed = 0;
  for (const [name, test] of chosen) {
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
  const ran = `${chosen.length} of ${tests.size} end-to-end tests run`;
  console.log(failed ? `${failed} end-to-end test(s) failed; ${ran}` : `all end-to-end tests passed; ${ran}`);
  if (!chosen.length) console.log(`E2E_ONLY=${process.env.E2E_ONLY} matches no test`);
  process.exit(failed || !chosen.length ? 1 : 0);
}
