// What a class looks like on the page: the class bar over the world (the
// room, whom this page drives, the connection, the step and hash), the
// teacher's Class section (the room code, its QR code, the seats with who is
// here, their latency and sync, and the teacher's actions), and the ring
// around the body this page drives. class.js keeps the connection and the
// lockstep; main.js hands this module the few page actions it needs.

import { ClassClient, SOCKET_PATH, FAR_BEHIND, normaliseCode } from './class.js';
import { t, number } from './i18n.js';

const $ = (id) => document.getElementById(id);
// The bar is written at every tick: an unchanged text is left alone, so its
// live region says a change once, not thirty times a second.
const setText = (id, text) => { if ($(id).textContent !== text) $(id).textContent = text; };

/** The room code as people read it: two groups of four. */
export const spaced = (code) => `${code.slice(0, 4)}-${code.slice(4)}`;

/** The class server's address for this page. */
function socketUrl() {
  return `${location.protocol === 'https:' ? 'wss:' : 'ws:'}//${location.host}${SOCKET_PATH}`;
}

/** The page's address with `?class=` (and `role`, and the page's language), nothing else. */
export function classAddress(code, role) {
  const url = new URL(location.pathname, location.origin);
  url.searchParams.set('class', code);
  if (role !== 'student') url.searchParams.set('role', role);
  const lang = new URLSearchParams(location.search).get('lang');
  if (lang) url.searchParams.set('lang', lang);
  return url.href;
}

/** What seat target `target` drives, in words. */
const drives = (target) => (target?.kind === 'robot' ? t('class.robot', { n: target.robot + 1 }) : t('class.leader'));

/**
 * The page in a class. `page` gives: `open(link, label)` (the room's run
 * becomes the page's; returns it), `sim()`, `notice(text)`,
 * `showError(text)`, `refit()` (the world's room changed), `resetPanel()`.
 */
export class ClassView {
  constructor(page) {
    this.page = page;
    this.everConnected = false;
    this.shownState = '';
    this.client = new ClassClient(socketUrl(), {
      open: (link) => page.open(link, this.client.code ? t('class.room', { code: spaced(this.client.code) }) : ''),
      sim: () => page.sim(),
      changed: () => this.changed(),
      seats: (list, desyncs) => this.seats(list, desyncs),
      refused: (why) => { page.notice(t('class.refused', { why })); page.resetPanel(); },
      failed: (why) => page.showError(t('class.failed', { why })),
    });
    $('class-rejoin').onclick = () => { this.client.forgetSeat(); this.client.join(this.client.code, this.client.role, this.client.name); };
    $('class-pause').onclick = () => this.client.setPaused(!this.client.paused);
    $('class-reset').onclick = () => this.client.restart();
    $('class-leave').onclick = () => this.leave();
    $('class-end').onclick = () => { this.client.close(); this.leave(); };
    // The bar's words wrap on a phone: the world takes what is left under it.
    let barHeight = 0;
    new ResizeObserver(() => {
      if ($('class-bar').offsetHeight === barHeight) return;
      barHeight = $('class-bar').offsetHeight;
      page.refit();
    }).observe($('class-bar'));
  }

  /** Whether the page follows a room now (or is on its way to one). */
  active() { return this.client.state !== 'closed'; }

  /** Teaches a new room on share link payload `link`. */
  create(link) { this.client.create(link); this.enter('teacher'); }

  /** Joins room `code` as `role` ('student', 'teacher', 'observer'). */
  join(code, role, name) { this.client.join(code, role, name); this.enter(role); }

  enter(role) {
    document.body.classList.remove('class-teacher', 'class-student', 'class-observer');
    document.body.classList.add('in-class', `class-${role}`);
    $('class-bar').hidden = false;
    this.page.refit();
  }

  leave() {
    this.client.leave();
    document.body.classList.remove('in-class', 'class-teacher', 'class-student', 'class-observer');
    $('class-bar').hidden = true;
    $('class-before').hidden = false;
    $('class-teach').hidden = true;
    $('class-seats').replaceChildren();
    this.rows = new Map();
    const lang = new URLSearchParams(location.search).get('lang');
    history.replaceState(null, '', location.pathname + (lang ? `?lang=${encodeURIComponent(lang)}` : ''));
    this.page.refit();
  }

  /** The connection, seat, clock or sync changed: the bar and the section say so. */
  changed() {
    const c = this.client;
    if (c.state === 'connected' && !this.everConnected) {
      this.everConnected = true;
      // The address now names the room and role: a reload comes back to it.
      history.replaceState(null, '', classAddress(c.code, c.role));
      if (c.role === 'teacher') this.page.notice(t('class.started', { code: spaced(c.code) }));
    }
    setText('class-room', c.code ? t('class.room', { code: spaced(c.code) }) : '');
    setText('class-you', c.role === 'teacher' ? t('class.youTeach')
      : c.role === 'observer' ? t('class.youWatch')
        : c.seat === null ? (c.state === 'connected' ? t('class.youWait') : '')
          : c.target?.kind === 'robot' ? t('class.youRobot', { n: c.target.robot + 1 }) : t('class.youLeader'));
    this.showState();
    $('class-rejoin').hidden = c.state !== 'closed' || c.role === 'teacher' || !c.code;
    if (c.state === 'closed' && this.shownState !== 'closed') {
      this.page.showError(c.why ? t('class.closedWhy', { why: c.why }) : t('class.noServer'));
    }
    this.shownState = c.state;
    if (c.role === 'observer' && c.code && !$('class-bar-qr').getAttribute('src')) $('class-bar-qr').src = `/class/${c.code}/qr.svg`;
    const teaching = c.role === 'teacher' && c.code !== null && c.state !== 'closed';
    $('class-before').hidden = teaching;
    $('class-teach').hidden = !teaching;
    if (teaching) {
      setText('class-code', spaced(c.code));
      const qr = `/class/${c.code}/qr.svg`;
      if ($('class-qr').getAttribute('src') !== qr) $('class-qr').src = qr;
      const join = classAddress(c.code, 'student');
      $('class-join-link').value = join;
      $('class-projector').href = classAddress(c.code, 'observer');
      setText('class-pause', c.paused ? t('class.resume') : t('class.pause'));
    }
  }

  /** The connection's state in words, with the clock's when it matters (a live region: no number that changes every frame). */
  showState() {
    const c = this.client;
    const behind = c.behind();
    setText('class-conn', c.state !== 'connected' ? t(`class.state.${c.state}`)
      : behind > FAR_BEHIND ? t('class.state.behind')
        : c.paused ? t('class.state.paused') : t('class.state.connected'));
    $('class-conn').dataset.state = c.state;
  }

  /** Four times a second: the step and hash this page is at. */
  showClock() {
    const sim = this.page.sim();
    setText('class-step', String(sim.steps()));
    setText('class-hash', sim.hash());
    this.showState();
  }

  /** The teacher's table of seats, changed in place: a focused Free or Kick button keeps its focus. */
  seats(list, desyncs) {
    const body = $('class-seats');
    this.rows ??= new Map();
    const change = (td, text) => { if (td.textContent !== text) td.textContent = text; };
    for (const s of list) {
      let row = this.rows.get(s.seat);
      if (!row) {
        const tr = document.createElement('tr');
        tr.dataset.seat = String(s.seat);
        const cells = Array.from({ length: 7 }, () => tr.appendChild(document.createElement('td')));
        row = { tr, cells, taken: null };
        this.rows.set(s.seat, row);
        body.append(tr);
      }
      const [seat, target, name, here, latency, sync, actions] = row.cells;
      change(seat, String(s.seat + 1));
      change(target, drives(s.target));
      change(name, s.name ?? '');
      change(here, s.connected ? t('class.yes') : t('class.no'));
      change(latency, s.latency_ms == null ? '—' : `${number(s.latency_ms, 0)} ms`);
      change(sync, s.in_sync == null ? '—' : s.in_sync ? t('class.yes') : t('class.no'));
      sync.dataset.sync = String(s.in_sync);
      if (row.taken !== s.taken) {
        row.taken = s.taken;
        actions.replaceChildren();
        if (s.taken) {
          for (const [word, title, act] of [['class.free', 'class.freeTitle', () => this.client.free(s.seat)], ['class.kick', 'class.kickTitle', () => this.client.kick(s.seat)]]) {
            const b = document.createElement('button');
            b.type = 'button';
            b.textContent = t(word);
            b.title = t(title);
            b.setAttribute('aria-label', `${t(word)}: ${t('class.seat')} ${s.seat + 1}`);
            b.onclick = act;
            actions.append(b);
          }
        }
      }
    }
    const taken = list.filter((s) => s.taken).length;
    const here = list.filter((s) => s.connected).length;
    change($('class-summary'), t('class.summary', { taken, seats: list.length, here, desyncs }));
  }

  /** A ring around the body this page drives, on the world's canvas. */
  ring(ctx, views) {
    const own = this.client.ownBody();
    if (own === null || this.client.role === 'teacher' || !views.center || views.center.length < 2 * own + 2) return;
    const [px, py] = this.page.sim().toCanvas(views.center[2 * own], views.center[2 * own + 1]);
    const scale = window.devicePixelRatio || 1;
    ctx.save();
    ctx.lineWidth = 3 * scale;
    ctx.strokeStyle = '#1f6feb';
    ctx.beginPath();
    ctx.arc(px, py, 14 * scale, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.setLineDash([4 * scale, 4 * scale]);
    ctx.beginPath();
    ctx.arc(px, py, 22 * scale, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.restore();
  }
}

/** The code a person typed, or null and a sentence why not. */
export function typedCode(text) {
  const code = normaliseCode(text);
  return code ? { code } : { why: t('class.badCode', { code: String(text).trim() }) };
}
