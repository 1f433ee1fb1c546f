// The world's drawing surfaces: which renderer draws a run — WebGL2 (one
// instanced call for a swarm's bodies) or the 2D canvas — and the fall back
// to the 2D canvas when WebGL2 is missing, lost or cannot hold the world.
// The 2D canvas stays on top either way: it takes the pointer, and over
// WebGL2 it is cleared to transparent and carries the labels and the
// page's own overlays (who hears whom, the class ring).

import { GlRenderer } from './pkg/formica_wasm.js';

/** Robots from which `auto` draws with WebGL2: below, the 2D canvas is as fast and is the figures' look. */
export const GL_FROM = 20000;

/**
 * GL renderers that run on the CPU. `auto` keeps the 2D canvas on them:
 * SwiftShader drew 100 000 robots in 265 ms a frame here where the 2D
 * canvas took about 180 (BENCHMARKS.md, "Drawing").
 */
const SOFTWARE_GL = /swiftshader|llvmpipe|softpipe|software|basic render/i;

/** The renderers a person may ask for (the `renderer` link parameter and the Overlays menu). */
export const RENDERERS = ['auto', 'webgl', 'canvas'];

const message = (e) => (e instanceof Error ? e.message : String(e));

export class Surface {
  /** A surface over the 2D canvas `canvas`, with `glCanvas` beneath it for WebGL2. */
  constructor(canvas, glCanvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.glCanvas = glCanvas;
    this.gl = null;
    /** Why WebGL2 cannot draw here, once it failed (then the 2D canvas draws from then on). */
    this.failed = null;
    /** What drew the last frame: 'webgl' or 'canvas'. */
    this.drawn = 'canvas';
    /** Whether the GL renderer runs on the CPU (known once WebGL2 was tried). */
    this.software = null;
    glCanvas.addEventListener('webglcontextlost', (e) => { e.preventDefault(); this.fail('the WebGL2 context was lost'); });
  }


  /** Stops drawing with WebGL2, saying why once (through `onFail`). */
  fail(why) {
    if (this.failed) return;
    this.failed = why;
    this.gl = null;
    this.onFail?.(why);
  }

  /**
   * Draws `handle`'s scene with `overlays` by the renderer `choice` asks for
   * ('auto', 'webgl' or 'canvas'); the 2D canvas draws when WebGL2 fails.
   */
  draw(handle, overlays, choice) {
    if (this.wantsGl(choice, handle.robotCount())) {
      try {
        this.place();
        handle.drawGl(this.gl, this.ctx, overlays);
        this.show('webgl');
        return;
      } catch (e) {
        this.fail(message(e));
      }
    }
    this.show('canvas');
    handle.draw(this.ctx, overlays);
  }

  /**
   * Whether WebGL2 draws `robots` robots under `choice`: when asked for, or
   * under `auto` for a big swarm on a GPU. Makes the renderer the first time.
   */
  wantsGl(choice, robots) {
    if (this.failed || choice === 'canvas' || (choice === 'auto' && robots < GL_FROM)) return false;
    if (!this.gl) {
      try {
        this.gl = new GlRenderer(this.glCanvas);
        this.software = SOFTWARE_GL.test(this.gl.name());
      } catch (e) {
        this.fail(message(e));
        return false;
      }
    }
    return choice === 'webgl' || !this.software;
  }

  /** Lays the GL canvas exactly under the 2D canvas's content box. */
  place() {
    const c = this.canvas;
    const s = this.glCanvas.style;
    const [left, top, width, height] = [`${c.offsetLeft + c.clientLeft}px`, `${c.offsetTop + c.clientTop}px`, `${c.clientWidth}px`, `${c.clientHeight}px`];
    if (s.left !== left) s.left = left;
    if (s.top !== top) s.top = top;
    if (s.width !== width) s.width = width;
    if (s.height !== height) s.height = height;
  }

  show(which) {
    if (this.drawn === which) return;
    this.drawn = which;
    this.glCanvas.hidden = which !== 'webgl';
    this.canvas.classList.toggle('over-gl', which === 'webgl');
  }
}
