// Benchmark, not a test: the page drawing a preset's world with WebGL2 and
// with the 2D canvas in one headless Chromium (its software GL), for the
// "Drawing" rows of BENCHMARKS.md. The run is paused and redrawn every
// animation frame, so the frame rate is the drawing's alone. Prints one
// JSON line per case.
//
// node bench-draw.mjs [path/to/formica] [PRESET:RENDERER ...]

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formica = process.argv[2] ?? join(root, 'target/release/formica');
const cases = (process.argv.length > 3 ? process.argv.slice(3) : ['swarm:webgl', 'swarm:canvas', 'swarm-100k:webgl', 'swarm-100k:canvas'])
  .map((c) => { const [preset, renderer] = c.split(':'); return { preset, renderer }; });
const port = 8952;
const server = spawn(formica, ['serve', join(root, 'web'), '--address', `127.0.0.1:${port}`], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((ok) => server.stdout.once('data', ok));
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const WIDTH = 1400;
for (const c of cases) {
  const page = await (await browser.newContext({ viewport: { width: WIDTH, height: 1000 } })).newPage();
  await page.goto(`http://127.0.0.1:${port}/?preset=${c.preset}&renderer=${c.renderer}`);
  await page.waitForFunction(() => window.formica && window.formica.sim, null, { timeout: 300000 });
  const r = await page.evaluate(async () => {
    const f = window.formica;
    f.playing = false;
    const frames = async (n) => {
      const draws = [];
      const t0 = performance.now();
      for (let k = 0; k < n; k++) {
        await new Promise((ok) => requestAnimationFrame(ok));
        const d0 = performance.now();
        f.redraw();
        draws.push(performance.now() - d0);
      }
      return { fps: n / ((performance.now() - t0) / 1000), draw_ms: draws.sort((a, b) => a - b)[draws.length >> 1] };
    };
    await frames(10); // warm up: shaders, textures, the optimising compiler
    const m = await frames(60);
    const c = document.getElementById('world');
    return { robots: f.sim.robotCount(), drawn_with: f.drawnWith, canvas_px: [c.width, c.height], ...m };
  });
  console.log(JSON.stringify({ preset: c.preset, renderer: c.renderer, ...r }));
  await page.close();
}
await browser.close();
server.kill();
