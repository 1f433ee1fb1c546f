// The page as one client of a class (`formica serve --class`, docs/class.md):
// the WebSocket to the room, the tokens that bring a seat or the teacher's
// role back after a reload, and the lockstep — open the room's link, schedule
// every tick's inputs at their steps, step only as far as the room confirmed,
// report the trajectory hash at every report step. No DOM here: main.js shows
// what the hooks are told.

/** Where the class server listens, on the page's own address. */
export const SOCKET_PATH = '/class/ws';

// A frame spends at most this long catching up with the room: a late joiner
// steps through the room's past over several frames and the page stays live.
// Far behind (a join, a reload), a frame spends longer, so that a slow device
// catches up with a room that runs on meanwhile.
const CATCH_UP_MS = 12;
const CATCH_UP_FAR_MS = 60;
export const FAR_BEHIND = 300;
// Steps per call into the module while catching up (a report step is never skipped).
const CATCH_UP_CHUNK = 30;
// A seat's drive goes out at most this often, and only when it changed: the
// server allows 60 messages a second, and a tick is 30 ms.
const DRIVE_EVERY_MS = 50;
// The page measures its own round trip this often.
const PING_EVERY_MS = 2000;
// The hash reports a client keeps, for whoever compares clients (the tests).
const REPORTS_KEPT = 64;
// Waits before reconnecting after a dropped connection, doubled up to the last.
const RECONNECT_MS = [300, 600, 1200, 2500, 5000];

/** The seat token of room `code` (a tab's own: a reload keeps it, another tab takes another seat). */
const seatKey = (code) => `formica.class.seat.${code}`;
/** The teacher token of room `code` (the browser's: the teacher's next tab teaches too). */
const teacherKey = (code) => `formica.class.teacher.${code}`;

function stored(storage, key) {
  try { return storage.getItem(key); } catch { return null; }
}
function store(storage, key, value) {
  try { if (value === null) storage.removeItem(key); else storage.setItem(key, value); } catch { /* private mode: the seat lasts as long as the page */ }
}

/** The room code as typed (spaces, dashes, lower case), or null when it cannot be one. */
export function normaliseCode(typed) {
  const code = String(typed ?? '').toUpperCase().replace(/[\s-]/g, '').replace(/[IL]/g, '1').replace(/O/g, '0');
  return /^[0-9A-HJKMNP-TV-Z]{8}$/.test(code) ? code : null;
}

/**
 * One client of one room. `hooks`:
 * - `open(link)`: make a run of the room's link the page's, and return it;
 * - `sim()`: the page's run now;
 * - `changed(client)`: the connection, seat, clock or sync changed (show it);
 * - `seats(list, desyncs)`: the teacher's seat table, once a second;
 * - `refused(why)`: a message the server refused, in its words;
 * - `failed(why)`: the run could not follow the room (a link or input refused).
 */
export class ClassClient {
  constructor(url, hooks) {
    this.url = url;
    this.hooks = hooks;
    this.ws = null;
    this.code = null;       // the room's code, once known
    this.role = null;       // 'teacher' | 'student' | 'observer'
    this.name = null;
    this.seat = null;       // the student's seat number
    this.target = null;     // what the seat drives: { kind: 'leader' } | { kind: 'robot', robot }
    this.state = 'connecting'; // 'connecting' | 'connected' | 'reconnecting' | 'closed'
    this.why = '';          // why the server closed the connection, in its words
    this.upto = 0;          // the room's confirmed step
    this.paused = false;
    this.hashEvery = 100;
    this.reported = 0;      // the last step whose hash went out
    this.report = null;     // { step, hash } of the last report
    this.reports = new Map(); // step → hash of the last reports (REPORTS_KEPT), since the run was opened
    this.applied = new Map(); // seat → inputs of that seat's the room sent since the welcome
    this.resyncs = 0;       // times the room sent this client its state again
    this.latencyMs = null;  // the last round trip of a ping
    this.welcomed = false;
    this.first = null;      // the message that opens the connection
    this.attempt = 0;
    this.lastDrive = null;  // the last drive sent: [vx, vy] or null when released
    this.lastDriveAt = -Infinity;
    this.pingTimer = null;
    this.pings = new Map();
    this.nextPing = 1;
    this.seq = 0;
  }

  /** Opens a new room on share link payload `link`; this page teaches it. */
  create(link) {
    this.role = 'teacher';
    this.first = { t: 'create', link };
    this.connect();
  }

  /** Joins room `code` as `role`, with the token this tab or browser holds for it. */
  join(code, role, name = null) {
    this.code = code;
    this.role = role;
    this.name = name;
    this.first = null;
    this.connect();
  }

  /** The message that joins again: with the seat's or the teacher's token, when this browser holds one. */
  joinMessage() {
    const token = this.role === 'teacher' ? stored(localStorage, teacherKey(this.code))
      : this.role === 'student' ? stored(sessionStorage, seatKey(this.code)) : null;
    const msg = { t: 'join', room: this.code, role: this.role };
    if (token) msg.token = token;
    if (this.name) msg.name = this.name;
    return msg;
  }

  connect() {
    this.state = this.attempt === 0 ? 'connecting' : 'reconnecting';
    this.hooks.changed(this);
    let ws;
    try { ws = new WebSocket(this.url); } catch (e) { this.closed(`${e.message ?? e}`); return; }
    this.ws = ws;
    this.why = '';
    let bye = null;
    ws.onopen = () => {
      ws.send(JSON.stringify(this.first ?? this.joinMessage()));
    };
    ws.onmessage = (event) => {
      let down;
      try { down = JSON.parse(event.data); } catch { return; }
      // A goodbye to come back from (the page fell behind, went quiet, the
      // server is stopping) is a dropped connection; any other is final.
      if (down.t === 'bye') { if (!down.retry) bye = down.why; else this.why = down.why; return; }
      this.receive(down);
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      clearInterval(this.pingTimer);
      this.pingTimer = null;
      if (bye !== null || this.state === 'closed') { this.closed(bye ?? this.why); return; }
      // Dropped (a server restart, a network blip): join again, with the token.
      if (this.role === 'teacher' && this.code) this.first = null;
      if (this.first && this.first.t === 'create') { this.closed(this.why || 'the connection closed before the room opened'); return; }
      const wait = RECONNECT_MS[Math.min(this.attempt, RECONNECT_MS.length - 1)];
      this.attempt += 1;
      this.state = 'reconnecting';
      this.hooks.changed(this);
      setTimeout(() => { if (this.state === 'reconnecting') this.connect(); }, wait);
    };
  }

  closed(why) {
    this.state = 'closed';
    this.why = why;
    this.hooks.changed(this);
  }

  /** Leaves the room: the connection closes and nothing reconnects. */
  leave() {
    this.state = 'closed';
    this.why = '';
    clearInterval(this.pingTimer);
    if (this.ws) this.ws.close(1000);
    this.ws = null;
    this.hooks.changed(this);
  }

  send(msg) {
    if (this.ws?.readyState === WebSocket.OPEN) { this.ws.send(JSON.stringify(msg)); return true; }
    return false;
  }

  receive(down) {
    switch (down.t) {
      case 'welcome': {
        this.code = down.room;
        this.role = down.role;
        this.seat = down.seat ?? null;
        this.target = down.target ?? null;
        if (down.token && this.role === 'teacher') store(localStorage, teacherKey(this.code), down.token);
        if (down.token && this.role === 'student') store(sessionStorage, seatKey(this.code), down.token);
        this.hashEvery = Math.max(1, down.hash_every ?? 100);
        this.paused = Boolean(down.paused);
        this.first = null;
        this.attempt = 0;
        this.state = 'connected';
        this.lastDrive = null;
        this.open(down.link, down.upto);
        clearInterval(this.pingTimer);
        this.pingTimer = setInterval(() => this.ping(), PING_EVERY_MS);
        this.ping();
        break;
      }
      case 'resync':
        this.resyncs += 1;
        this.open(down.link, down.upto);
        break;
      case 'tick': {
        const sim = this.welcomed ? this.hooks.sim() : null;
        if (!sim) break;
        try {
          for (const s of down.inputs ?? []) {
            sim.schedule(s.step, JSON.stringify(s.input));
            if (s.seat != null) this.applied.set(s.seat, (this.applied.get(s.seat) ?? 0) + 1);
          }
        } catch (e) {
          // Never step on without an input: join again, and the welcome brings the room's state.
          this.hooks.failed(e.message ?? String(e));
          this.welcomed = false;
          this.ws?.close();
          break;
        }
        this.upto = Math.max(this.upto, down.upto);
        break;
      }
      case 'paused': this.paused = Boolean(down.paused); break;
      case 'seats': this.hooks.seats(down.seats ?? [], down.desyncs ?? 0); break;
      case 'pong': {
        const sent = this.pings.get(down.id);
        this.pings.delete(down.id);
        if (sent !== undefined) this.latencyMs = performance.now() - sent;
        break;
      }
      case 'refused': this.hooks.refused(down.why ?? ''); break;
      default: break;
    }
    this.hooks.changed(this);
  }

  open(link, upto) {
    try {
      const sim = this.hooks.open(link);
      this.reported = sim.steps();
      this.reports.clear();
      this.applied.clear();
      this.upto = upto;
      this.welcomed = true;
    } catch (e) {
      this.welcomed = false;
      this.hooks.failed(e.message ?? String(e));
    }
  }

  ping() {
    const id = this.nextPing++;
    this.pings.set(id, performance.now());
    if (this.pings.size > 16) this.pings.delete(this.pings.keys().next().value);
    this.send({ t: 'ping', id });
  }

  /** The steps the page still owes the room. */
  behind() {
    const sim = this.welcomed ? this.hooks.sim() : null;
    return sim ? Math.max(0, this.upto - sim.steps()) : 0;
  }

  /**
   * Steps the run towards the room's confirmed step for at most a frame's
   * budget, sending the hash on reaching each report step; the number of
   * steps taken. A run that stops stepping (a bound) stays put, as on every
   * other client.
   */
  catchUp() {
    const sim = this.welcomed ? this.hooks.sim() : null;
    if (!sim) return 0;
    const t0 = performance.now();
    const budget = this.upto - sim.steps() > FAR_BEHIND ? CATCH_UP_FAR_MS : CATCH_UP_MS;
    let taken = 0;
    while (sim.steps() < this.upto) {
      const at = sim.steps();
      const nextReport = (Math.floor(at / this.hashEvery) + 1) * this.hashEvery;
      sim.step(Math.min(this.upto - at, nextReport - at, CATCH_UP_CHUNK));
      const now = sim.steps();
      if (now === at) break;
      taken += now - at;
      if (now % this.hashEvery === 0 && now > this.reported) {
        this.reported = now;
        this.report = { step: now, hash: sim.hash() };
        this.reports.set(now, this.report.hash);
        if (this.reports.size > REPORTS_KEPT) this.reports.delete(this.reports.keys().next().value);
        this.send({ t: 'hash', step: now, hash: this.report.hash });
      }
      if (performance.now() - t0 > budget) break;
    }
    return taken;
  }

  /** Whether this page drives a body: a student with a seat, or the teacher (the leader). */
  drives() {
    return this.state === 'connected' && (this.role === 'teacher' || (this.role === 'student' && this.seat !== null));
  }

  /** The body this page drives, as an index of the view's bodies (0 the leader), or null. */
  ownBody() {
    if (this.role === 'teacher') return 0;
    if (this.role !== 'student' || !this.target) return null;
    return this.target.kind === 'robot' ? this.target.robot + 1 : 0;
  }

  /** Drives the seat at [vx, vy] m/s, or lets it go (null); sent when it changed, at most every 50 ms. */
  drive(v, now = performance.now()) {
    if (!this.drives()) return;
    const same = (a, b) => (a === null ? b === null : b !== null && Math.abs(a[0] - b[0]) < 1e-3 && Math.abs(a[1] - b[1]) < 1e-3);
    if (same(v, this.lastDrive)) return;
    if (v !== null && now - this.lastDriveAt < DRIVE_EVERY_MS) return;
    const sent = v === null ? this.send({ t: 'release' }) : this.send({ t: 'drive', vx: v[0], vy: v[1], seq: ++this.seq });
    if (sent) { this.lastDrive = v; this.lastDriveAt = now; }
  }

  // The teacher's actions (the server refuses them from anyone else).
  setPaused(paused) { this.send({ t: 'pause', paused }); }
  restart() { this.send({ t: 'reset' }); }
  free(seat) { this.send({ t: 'free', seat }); }
  kick(seat) { this.send({ t: 'kick', seat }); }
  close() { this.send({ t: 'close' }); }
  params(params) { this.send({ t: 'params', params }); }
  paint(x, y, radius, obstacle) { this.send({ t: 'paint', x, y, radius, obstacle }); }

  /** Forgets this tab's seat token (the teacher freed the seat): the next join takes a new seat. */
  forgetSeat() { if (this.code) store(sessionStorage, seatKey(this.code), null); }
}
