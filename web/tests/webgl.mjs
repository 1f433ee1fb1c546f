// End-to-end tests of the WebGL2 renderer: it draws what the 2D canvas
// draws, the 100 000-robot swarm is drawn with it where asked, `auto` keeps
// the 2D canvas on a software GL, and a page without WebGL2, or whose
// context is lost, draws on with the 2D canvas and says why.
// Run by e2e.mjs over harness.mjs.

import { join } from 'node:path';
import assert from 'node:assert/strict';
import { open, waitForSteps, shots, PATIENCE } from './harness.mjs';

/** The world as a person sees it: the GL canvas (when it shows) under the 2D canvas, as RGBA bytes. */
async function picture(page) {
  return page.evaluate(() => {
    window.formica.redraw();
    const top = document.getElementById('world');
    const gl = document.getElementById('world-gl');
    const c = document.createElement('canvas');
    c.width = top.width;
    c.height = top.height;
    const g = c.getContext('2d');
    if (!gl.hidden) g.drawImage(gl, 0, 0);
    g.drawImage(top, 0, 0);
    return Array.from(g.getImageData(0, 0, c.width, c.height).data);
  });
}

/** The share of pixels of two pictures whose colours differ by more than a quarter in some channel. */
function differing(a, b) {
  assert.equal(a.length, b.length, 'pictures of one size');
  let n = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2])) > 64) n++;
  }
  return n / (a.length / 4);
}

/** Draws the run with `renderer` from the Overlays menu and returns the picture. */
async function drawnWith(page, renderer) {
  await page.selectOption('#renderer', renderer);
  const p = await picture(page);
  assert.equal(await page.evaluate(() => window.formica.drawnWith), renderer);
  return p;
}

/** Counts the pixels of `picture` close to `rgb`. */
function count(picture, rgb) {
  let n = 0;
  for (let i = 0; i < picture.length; i += 4) {
    if (Math.abs(picture[i] - rgb[0]) < 40 && Math.abs(picture[i + 1] - rgb[1]) < 40 && Math.abs(picture[i + 2] - rgb[2]) < 40) n++;
  }
  return n;
}

export default {
  async 'WebGL2 draws the world as the 2D canvas does'() {
    // The U trap under way: obstacles, the goal, links, the track log, the
    // potential field's colours and contours, the scale bar's label.
    const page = await open('/?preset=test11&overlays=links,tracklog,potential,scale');
    await page.click('#play');
    await waitForSteps(page, 150);
    await page.click('#play');
    const canvas = await drawnWith(page, 'canvas');
    const gl = await drawnWith(page, 'webgl');
    const off = differing(canvas, gl);
    await page.locator('#world').screenshot({ path: join(shots, 'webgl-test11.png') });
    assert.ok(off < 0.01, `${(100 * off).toFixed(2)} % of the pixels differ between the renderers`);
    // The measure sees a real difference: the field overlay off changes far more.
    await page.uncheck('input[data-overlay="32"]');
    const plain = await picture(page);
    assert.ok(differing(gl, plain) > 20 * off + 0.05, 'the potential field is a large part of the picture');
    assert.deepEqual(page.errors, []);
  },

  async 'the 100 000-robot swarm is drawn with WebGL2 where asked'() {
    const page = await open('/?preset=swarm-100k&renderer=webgl');
    assert.equal(await page.evaluate(() => window.formica.sim.robotCount()), 100000);
    await page.waitForFunction(() => window.formica.drawnWith === 'webgl', null, PATIENCE);
    await page.waitForFunction(() => /WebGL2/.test(document.getElementById('perf').textContent), null, PATIENCE);
    const p = await picture(page);
    // 100 000 robots a metre apart fill a square of the world green.
    assert.ok(count(p, [20, 170, 40]) > 50000, `${count(p, [20, 170, 40])} green pixels`);
    assert.ok(count(p, [0, 0, 0]) > 2000, 'the obstacles are drawn');
    await page.click('#play');
    await waitForSteps(page, 2);
    await page.screenshot({ path: join(shots, 'swarm-100k.png') });
    assert.deepEqual(page.errors, []);
  },

  async 'auto keeps the 2D canvas for a small world, and for a swarm on a software GL'() {
    const small = await open('/?preset=test1');
    assert.equal(await small.evaluate(() => window.formica.drawnWith), 'canvas');
    assert.equal(await small.locator('#world-gl').isHidden(), true);
    const swarm = await open('/?preset=swarm-100k');
    await swarm.waitForFunction(() => /fps/.test(document.getElementById('perf').textContent), null, PATIENCE);
    // Headless Chromium's GL is SwiftShader, on the CPU.
    assert.equal(await swarm.evaluate(() => window.formica.drawnWith), 'canvas');
    assert.equal(await swarm.locator('#notice').isHidden(), true, 'no failure to report');
  },

  async 'a page without WebGL2 draws with the 2D canvas and says why'() {
    const page = await open('/?preset=test1&renderer=webgl', () => {
      const get = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
        return kind === 'webgl2' ? null : get.call(this, kind, ...rest);
      };
    });
    await page.waitForSelector('#notice:not([hidden])');
    assert.match(await page.textContent('#notice'), /WebGL2 cannot draw here \(this browser offers no WebGL2 context\)/);
    assert.equal(await page.evaluate(() => window.formica.drawnWith), 'canvas');
    assert.ok(count(await picture(page), [20, 170, 40]) > 100, 'the robots are drawn');
    assert.deepEqual(page.errors, []);
  },

  async 'a lost WebGL2 context hands the drawing to the 2D canvas'() {
    const page = await open('/?preset=test1&renderer=webgl');
    await page.waitForFunction(() => window.formica.drawnWith === 'webgl', null, PATIENCE);
    await page.evaluate(() => document.getElementById('world-gl').getContext('webgl2').getExtension('WEBGL_lose_context').loseContext());
    await page.waitForSelector('#notice:not([hidden])');
    assert.match(await page.textContent('#notice'), /WebGL2 cannot draw here \(the WebGL2 context was lost\)/);
    await page.click('#play');
    await waitForSteps(page, 5);
    assert.equal(await page.evaluate(() => window.formica.drawnWith), 'canvas');
    assert.ok(count(await picture(page), [20, 170, 40]) > 100, 'the robots are drawn');
    assert.deepEqual(page.errors, []);
  },
};
