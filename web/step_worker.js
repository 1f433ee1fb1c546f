// The step worker: a copy of the page's run, stepped here so the page's
// thread keeps to input and drawing. It opens the seed the page sends
// (the run at its step), takes the same inputs at the same steps as the
// page records them, and hands back its state after each batch of steps;
// the page takes that on (web/stepper.js, ARCHITECTURE.md "The step in a
// worker").

import init, { Formica, setLanguage } from './pkg/formica_wasm.js';

/** The inputs a batch may carry: those the page records while it plays. */
const INPUTS = new Set(['drive', 'takeOver', 'resumeRoute']);

const ready = init();
let run = null;

const message = (e) => (e instanceof Error ? e.message : String(e));

onmessage = async ({ data }) => {
  try {
    await ready;
    if (data.kind === 'seed') {
      setLanguage(data.language);
      run?.free();
      run = null;
      run = Formica.fromLink(data.seed);
      postMessage({ kind: 'seeded', id: data.id });
    } else if (data.kind === 'step') {
      if (!run) throw new Error('the worker has no run to step');
      for (const [name, ...args] of data.inputs) {
        if (!INPUTS.has(name)) throw new Error(`the worker takes no input “${name}”`);
        run[name](...args);
      }
      const t0 = performance.now();
      const bytes = run.workerStep(data.n);
      const ms = performance.now() - t0;
      // The energy and separation of a swarm cost steps of their own: worked out here, when asked.
      const measures = data.measure ? { energy: run.energy(), separation: run.minSeparation() } : null;
      // When the batch ran, on the clock the page reads too.
      const ran = [performance.timeOrigin + t0, performance.timeOrigin + t0 + ms];
      postMessage({ kind: 'stepped', id: data.id, bytes, ms, ran, measures }, [bytes.buffer]);
    }
  } catch (e) {
    postMessage({ kind: 'failed', id: data.id, why: message(e) });
  }
};
