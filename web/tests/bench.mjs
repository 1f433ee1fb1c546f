// Benchmark, not a test: what one frame of the page costs in headless Chromium
// for the 45-robot formation of Fig. 5.2 — the wasm step(s) a frame takes at
// ×1, and the draw — against the 16.7 ms a 60 Hz frame allows.
//
// node bench.mjs [path/to/formica]   (serves web/ itself, like e2e.mjs)

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const port = 8950;
const server = spawn(formica, ['serve', join(root, 'web'), '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok) => server.stdout.once('data', ok));
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
for (const preset of ['test1-45', 'test11', 'swarm']) {
  await page.goto(`http://127.0.0.1:${port}/?preset=${preset}`);
  await page.waitForFunction(() => window.formica && window.formica.sim);
  const r = await page.evaluate(() => {
    const s = window.formica.sim;
    const ctx = document.getElementById('world').getContext('2d');
    // At ×1 and 60 Hz a frame advances 1/60 s: this many steps of dt.
    const steps = Math.max(1, Math.round(1 / 60 / s.dt()));
    const time = (f, n) => { const t0 = performance.now(); for (let i = 0; i < n; i++) f(); return (performance.now() - t0) / n; };
    time(() => { s.step(steps); s.draw(ctx, 9); }, 30); // warm up
    return {
      steps,
      step: time(() => s.step(steps), 300),
      draw: time(() => s.draw(ctx, 9), 300),
      drawAll: time(() => s.draw(ctx, 31), 300),
    };
  });
  console.log(`${preset}: ${r.steps} steps ${r.step.toFixed(2)} ms, draw ${r.draw.toFixed(2)} ms (every overlay ${r.drawAll.toFixed(2)} ms) per frame; budget 16.7 ms`);
}
await browser.close();
server.kill();
