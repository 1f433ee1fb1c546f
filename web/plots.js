// The plots panel: the core's history drawn by plotters on a canvas beside
// the world, exported as CSV or PNG, and a WebM recording of the world canvas
// for slides (canvas.captureStream + MediaRecorder).

import { t } from './i18n.js';

/** Saves `blob` as a download called `name`. */
export function download(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** The plots' height at `width` CSS pixels: four panels in a column when narrow, two by two when wide. */
export function plotsHeight(width) {
  return width < 560 ? 4 * 170 : 2 * 190;
}

/**
 * Sizes the plot canvas to its box, in device pixels, at most `maxHeight`
 * CSS pixels tall (an embed shares its frame with the world) but never
 * under 110 px a panel.
 */
export function fitPlots(canvas, maxHeight = Infinity) {
  const width = Math.max(240, Math.round(canvas.parentElement.clientWidth));
  const panels = width < 560 ? 4 : 2;
  const height = Math.round(Math.max(panels * 110, Math.min(plotsHeight(width), maxHeight)));
  const ratio = window.devicePixelRatio || 1;
  canvas.style.width = `${width}px`;
  canvas.style.height = `${height}px`;
  // plotters draws in canvas pixels with no transform: one per CSS pixel keeps its text legible.
  if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
  return ratio;
}

/** A recorder of `canvas` as WebM; `start()` and `stop()` (which resolves to the Blob). */
export class Recorder {
  constructor(canvas) { this.canvas = canvas; this.recorder = null; this.chunks = []; }

  get recording() { return this.recorder !== null; }

  /** Whether this browser can record a canvas as WebM at all. */
  static supported() {
    return typeof MediaRecorder !== 'undefined' && typeof HTMLCanvasElement.prototype.captureStream === 'function';
  }

  start() {
    const stream = this.canvas.captureStream(30);
    const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'].find((kind) => MediaRecorder.isTypeSupported(kind));
    if (!type) throw new Error(t('plots.noWebm'));
    this.chunks = [];
    this.recorder = new MediaRecorder(stream, { mimeType: type, videoBitsPerSecond: 4_000_000 });
    this.recorder.ondataavailable = (e) => { if (e.data.size) this.chunks.push(e.data); };
    this.recorder.start(250);
  }

  stop() {
    const r = this.recorder;
    this.recorder = null;
    return new Promise((ok) => {
      r.onstop = () => ok(new Blob(this.chunks, { type: 'video/webm' }));
      r.stop();
    });
  }
}
