// Turns the person's input — a pointer drag, arrow keys / WASD, a gamepad
// stick — into one velocity command for the leader. The leader is driven,
// never teleported: the core still applies its dynamics and obstacle repulsion.

/** Arrow keys (and WASD) as directions in the world, +y up; keycursor.js moves its cursor by them too. */
export const KEYS = {
  ArrowUp: [0, 1], KeyW: [0, 1], ArrowDown: [0, -1], KeyS: [0, -1],
  ArrowLeft: [-1, 0], KeyA: [-1, 0], ArrowRight: [1, 0], KeyD: [1, 0],
};
const DEADZONE = 0.15;
// A dragged leader heads for the pointer at this many metres per second per metre of distance.
const DRAG_GAIN = 1.5;

export class Driver {
  /** `toWorld` maps a pointer event to metres; `drives(event)` says whether a key press drives (main.js: not on the world while another tool has the keys). */
  constructor(toWorld, drives = () => true) {
    this.toWorld = toWorld;
    this.target = null;
    this.keys = new Set();
    this.active = false; // whether any input drove the leader last frame
    // Keys drive from anywhere on the page except while typing in a field,
    // or in a widget that uses the arrow keys itself (`data-own-keys`: the shape editor).
    const typing = (e) => e.target instanceof Element && e.target.closest('input, select, textarea, [data-own-keys]');
    window.addEventListener('keydown', (e) => {
      if (KEYS[e.code] && !typing(e) && drives(e)) { this.keys.add(e.code); e.preventDefault(); }
    });
    window.addEventListener('keyup', (e) => { this.keys.delete(e.code); });
    window.addEventListener('blur', () => this.keys.clear());
  }

  /** Starts or moves a drag towards a canvas point. */
  dragTo(event) { this.target = this.toWorld(event); }

  /** Ends a drag. */
  release() { this.target = null; }

  /** The velocity command [vx, vy] in m/s for a leader at `leader`, or null when nobody drives. */
  command(leader, speed) {
    let v = null;
    if (this.target) {
      v = [DRAG_GAIN * (this.target[0] - leader[0]), DRAG_GAIN * (this.target[1] - leader[1])];
    }
    if (!v && this.keys.size) {
      v = [0, 0];
      for (const k of this.keys) { v[0] += KEYS[k][0] * speed; v[1] += KEYS[k][1] * speed; }
    }
    if (!v) {
      for (const pad of navigator.getGamepads ? navigator.getGamepads() : []) {
        if (!pad) continue;
        const [x, y] = [pad.axes[0] ?? 0, pad.axes[1] ?? 0];
        if (Math.hypot(x, y) > DEADZONE) { v = [x * speed, -y * speed]; break; }
      }
    }
    if (v) {
      const len = Math.hypot(v[0], v[1]);
      if (len > speed) { v = [v[0] * speed / len, v[1] * speed / len]; }
    }
    return v;
  }
}
