// Where the page's run takes its steps: on the page's own thread, or in a
// step worker (web/step_worker.js) so input and drawing never wait for a
// slow step. The page's handle stays the run either way: it records every
// input, and takes on the worker's state after each batch of steps, which
// the worker took from the same inputs at the same steps. A batch whose
// run changed meanwhile (an edit, a pause, another world) is dropped, and
// the worker is sent the run again before the next one.

/** Robots from which `auto` steps in a worker: below, a step is short enough for the page's thread. */
export const WORKER_FROM = 20000;

/** The choices of the `step` link parameter. */
export const STEPPERS = ['auto', 'worker', 'page'];

const message = (e) => (e instanceof Error ? e.message : String(e));

export class Stepper {
  /** A stepper that asks for `choice` ('auto', 'worker' or 'page'), told of a failure through `failed(why)`. */
  constructor(choice, failed) {
    this.choice = STEPPERS.includes(choice) ? choice : 'auto';
    this.failed = failed;
    this.worker = null;
    /** Why the worker cannot step here, once it failed: the page steps from then on. */
    this.broken = null;
    /** The run the worker holds a copy of: its handle and its edits when sent. */
    this.seeded = null;
    /** The batch asked for and not yet back: its id, run, edits after its inputs, and steps. */
    this.asked = null;
    /** A batch back and not yet taken on. */
    this.back = null;
    this.nextId = 1;
    /** The run as the worker's last batch left it: its handle, edits and step. */
    this.left = null;
    /** The energy and minimum separation the worker worked out last, with their step and when they came. */
    this.measures = null;
    /** Pointer inputs handled while the worker was in the middle of a batch (for the tests). */
    this.inputsDuringSteps = 0;
    /** When the pointer inputs not yet matched against a batch were handled. */
    this.inputTimes = [];
  }

  /** Whether the worker should step `sim` (a run of `robots` robots) now. */
  wanted(robots) {
    if (this.broken || typeof Worker === 'undefined' || location.protocol === 'file:') return false;
    return this.choice === 'worker' || (this.choice === 'auto' && robots >= WORKER_FROM);
  }

  /** Whether the last steps of `sim`, as it is now, were the worker's. */
  tookLast(sim) {
    const left = this.left;
    return left !== null && left.sim === sim && left.edits === sim.edits() && left.step === sim.steps();
  }

  /** Whether a batch is being stepped now. */
  get busy() { return this.asked !== null; }

  /** A pointer input was handled now: counted once a batch comes back that was being stepped then. */
  inputHandled() {
    if (!this.busy) return;
    this.inputTimes.push(performance.timeOrigin + performance.now());
    if (this.inputTimes.length > 1000) this.inputTimes.shift();
  }

  /** Forgets the batch in flight and the worker's copy: the run changed under them. */
  drop() {
    this.asked = null;
    this.back = null;
    this.seeded = null;
  }

  /** Starts the worker, once; false (with the reason kept) where it cannot start. */
  start() {
    if (this.worker) return true;
    try {
      this.worker = new Worker(new URL('./step_worker.js', import.meta.url), { type: 'module' });
    } catch (e) {
      this.fail(message(e));
      return false;
    }
    this.worker.onmessage = ({ data }) => this.heard(data);
    this.worker.onerror = (e) => { e.preventDefault?.(); this.fail(e.message || 'the step worker did not load'); };
    return true;
  }

  fail(why) {
    this.broken = why;
    this.drop();
    this.worker?.terminate();
    this.worker = null;
    this.failed(why);
  }

  heard(data) {
    if (data.kind === 'failed') { this.fail(data.why); return; }
    if (data.kind === 'stepped') {
      // Inputs this thread handled while the worker's steps ran.
      const [from, to] = data.ran;
      this.inputsDuringSteps += this.inputTimes.filter((t) => t >= from && t <= to).length;
      this.inputTimes = this.inputTimes.filter((t) => t > to);
    }
    if (data.kind === 'stepped' && this.asked?.id === data.id) {
      this.back = { ...this.asked, bytes: data.bytes, ms: data.ms, measures: data.measures };
      this.asked = null;
    }
  }

  /**
   * Sends `sim` to the worker when its copy is not this run as it is now.
   * `language` is the page's, for the worker's messages.
   */
  seed(sim, language) {
    if (this.seeded?.sim === sim && this.seeded.edits === sim.edits() && this.seeded.step === sim.steps()) return true;
    if (!this.start()) return false;
    this.drop();
    this.measures = null;
    let seed;
    try { seed = sim.workerSeed(); } catch (e) { this.fail(message(e)); return false; }
    this.worker.postMessage({ kind: 'seed', id: this.nextId++, seed, language });
    this.seeded = { sim, edits: sim.edits(), step: sim.steps() };
    return true;
  }

  /**
   * Asks the worker for `n` steps of `sim` after `inputs` (the inputs the
   * page has just recorded at this step, as [method, ...arguments]), and
   * for the energy and separation after them when `measure`.
   */
  ask(sim, inputs, n, measure) {
    const id = this.nextId++;
    this.worker.postMessage({ kind: 'step', id, inputs, n, measure });
    this.asked = { id, sim, edits: sim.edits(), step: sim.steps() + n, n };
    // The copy moves on with the batch: it is this run again once taken on.
    this.seeded = { sim, edits: sim.edits(), step: sim.steps() + n };
  }

  /**
   * Takes the batch back into `sim` when it is still the run it was asked
   * for; returns its steps and the worker's time a step (null for none).
   * Throws what the handle throws for a batch it cannot take on.
   */
  takeBack(sim) {
    const back = this.back;
    if (!back) return null;
    this.back = null;
    if (back.sim !== sim || back.edits !== sim.edits() || back.step !== sim.steps() + back.n) {
      this.seeded = null;
      return null;
    }
    sim.adoptProgress(back.bytes);
    this.left = { sim, edits: sim.edits(), step: sim.steps() };
    if (back.measures) this.measures = { ...back.measures, step: sim.steps(), at: performance.now() };
    return { n: back.n, msPerStep: back.ms / Math.max(1, back.n) };
  }
}
