// Benchmark, not a test: the swarm of `formica bench` stepped by the page's
// wasm module in headless Chromium, for the wasm rows of BENCHMARKS.md.
// Prints one JSON line per case, with the same fields as `formica bench --json`.
//
// node bench-swarm.mjs [path/to/formica] [ROBOTS:STEPS:D1:SENSORS ...]

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const cases = (process.argv.length > 3 ? process.argv.slice(3) : ['1000:10:100:off'])
  .map((c) => { const [robots, steps, d1, sensors] = c.split(':'); return { robots: +robots, steps: +steps, d1: +d1, sensors: sensors === 'on' }; });
const port = 8951;
const server = spawn(formica, ['serve', join(root, 'web'), '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok) => server.stdout.once('data', ok));
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await (await browser.newContext()).newPage();
await page.goto(`http://127.0.0.1:${port}/?embed=1`);
await page.waitForFunction(() => window.formica && window.formica.sim);
for (const c of cases) {
  const r = await page.evaluate(async (c) => {
    const wasm = await import('./pkg/formica_wasm.js');
    const b = new wasm.SwarmBench(c.robots, c.d1, c.sensors, 1);
    b.step(3); // warm up, as natively
    // and let the engine tier the module up to its optimising compiler
    const until = performance.now() + 1500; while (performance.now() < until) b.step(1);
    const t0 = performance.now();
    b.step(c.steps);
    const s = (performance.now() - t0) / 1000;
    const n = b.robots();
    const out = {
      robots: n, steps: c.steps, d1: c.d1, sensors: c.sensors, neighbours: b.neighbours(), backend: b.backend(),
      steps_per_s: c.steps / s, ns_per_robot_step: s * 1e9 / (c.steps * n), pairs_per_s: n * (n - 1) * c.steps / s,
      wasm_memory_bytes: wasm.memoryBytes ? wasm.memoryBytes() : null,
    };
    b.free();
    return out;
  }, c);
  console.log(JSON.stringify(r));
}
await browser.close();
server.kill();
