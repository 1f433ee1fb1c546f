// Benchmark, not a test: the page playing a big run with its steps in the
// step worker and on its own thread, in one headless Chromium, for the
// "The step in a worker" rows of BENCHMARKS.md. Each case plays for a
// while and counts, over a fixed window, the frames drawn, the steps
// taken and the longest gap between two frames (the longest the page
// could not answer input). Prints one JSON line per case.
//
// node bench-worker.mjs [path/to/formica] [CASE:STEPPER ...]
// CASE is a preset, or `script` (the Swarm under the script law).

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const cases = (process.argv.length > 3 ? process.argv.slice(3) : ['swarm-100k:worker', 'swarm-100k:page', 'script:worker', 'script:page'])
  .map((c) => { const [world, stepper] = c.split(':'); return { world, stepper }; });
const WINDOW_MS = 10000;
const port = 8953;
const server = spawn(formica, ['serve', join(root, 'web'), '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok) => server.stdout.once('data', ok));
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
for (const c of cases) {
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 1000 } })).newPage();
  const preset = c.world === 'script' ? 'swarm' : c.world;
  await page.goto(`http://127.0.0.1:${port}/?preset=${preset}&step=${c.stepper}`);
  await page.waitForFunction(() => window.formica && window.formica.sim, null, { timeout: 300000 });
  if (c.world === 'script') {
    await page.selectOption('[data-key="controller.kind"]', 'script');
    await page.waitForFunction(() => window.formica.sim.params().controller.kind === 'script', null, { timeout: 300000 });
  }
  await page.click('#play');
  await page.waitForFunction(() => window.formica.sim.steps() >= 3, null, { timeout: 300000 });
  const r = await page.evaluate(async (windowMs) => {
    const f = window.formica;
    const s0 = f.sim.steps();
    let frames = 0;
    let worst = 0;
    const t0 = performance.now();
    let last = t0;
    await new Promise((done) => {
      const frame = (now) => {
        frames++;
        worst = Math.max(worst, now - last);
        last = now;
        if (now - t0 < windowMs) requestAnimationFrame(frame); else done();
      };
      requestAnimationFrame(frame);
    });
    const seconds = (performance.now() - t0) / 1000;
    return {
      fps: frames / seconds,
      steps_per_s: (f.sim.steps() - s0) / seconds,
      longest_frame_ms: worst,
      stepped_in: f.steppedIn,
      perf: document.getElementById('perf').textContent,
    };
  }, WINDOW_MS);
  console.log(JSON.stringify({ world: c.world, stepper: c.stepper, robots: await page.evaluate(() => window.formica.sim.robotCount()), ...r }));
  await page.context().close();
}
await browser.close();
server.kill();
