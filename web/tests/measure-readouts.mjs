// Times the Swarm preset's readouts in headless Chromium (a measurement for
// BENCHMARKS.md, never a test): one step, then the energy and the minimum
// separation as the page's readouts call them, each the median of 7.
// node measure-readouts.mjs [path/to/formica] [web dir]

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const web = process.argv[3] ?? join(root, 'web');
const port = 8950 + Math.floor(Math.random() * 40);
const server = spawn(formica, ['serve', web, '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok) => server.stdout.once('data', ok));
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--headless', '--no-sandbox', '--disable-gpu'] });
try {
  const page = await browser.newPage();
  await page.goto(`http://127.0.0.1:${port}/?preset=swarm`);
  await page.waitForFunction(() => window.formica && window.formica.sim);
  const times = await page.evaluate(() => {
    const sim = window.formica.sim;
    const median = (f) => {
      const t = [];
      for (let k = 0; k < 7; k++) { const t0 = performance.now(); f(); t.push(performance.now() - t0); }
      return t.sort((a, b) => a - b)[3];
    };
    sim.step(100);
    const step = median(() => sim.step(1));
    // A fresh step before each readout, so no cache answers it.
    const energy = median(() => { sim.step(1); sim.energy(); }) - step;
    const separation = median(() => { sim.step(1); sim.minSeparation(); }) - step;
    return { step, energy, separation };
  });
  console.log(JSON.stringify(times));
} finally {
  await browser.close();
  server.kill();
}
