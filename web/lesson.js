// The lesson player: `?lesson=ID` (and `&step=N`, from 1) opens a lesson of
// lessons/, built into the module. Its words beside the world (under it on a
// phone), its steps one at a time, each step's start made by the core
// (`Formica.fromLesson`: the lesson's world with the step's settings), the
// sections, overlays, locks and inspected robot the step asks for, and its
// challenges checked by the core after every step, shown live with a clear
// done state. Progress is kept in this browser and can be exported as a
// small file a teacher collects.

import { Formica, lessonWords } from './pkg/formica_wasm.js';
import { parseOverlays } from './overlays.js';
import { t, number } from './i18n.js';

const PROGRESS_KEY = 'formica-lesson-progress';

/** Every challenge met so far in this browser: { lesson: { challenge: { at, link } } }. */
function progress() {
  try { return JSON.parse(localStorage.getItem(PROGRESS_KEY) ?? '{}') ?? {}; } catch { return {}; }
}

function remember(lesson, challenge, link) {
  const all = progress();
  all[lesson] ??= {};
  all[lesson][challenge] ??= { at: new Date().toISOString(), link };
  try { localStorage.setItem(PROGRESS_KEY, JSON.stringify(all)); } catch { /* private mode: kept for this page only */ }
}

const el = (tag, props = {}, ...children) => {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...children);
  return e;
};

/** HTML the core rendered from a lesson's Markdown (its raw HTML dropped there). */
const rendered = (html, className) => {
  const div = el('div', { className });
  div.innerHTML = html;
  return div;
};

/**
 * Opens lesson `id` at step `first` (0-based) in `box`. `page` is the page's
 * side: `adopt(handle, label)`, `setOverlays(bits)`, `showSections(names |
 * null)`, `select(i)`, `pause()`, `announce(text)`, `sim()`, `link()` (the
 * share link of the run now). Returns `{ lock(), refresh() }`: the page
 * calls `lock()` whenever it rebuilds its parameter fields and `refresh()`
 * a few times a second.
 */
export function startLesson(box, id, first, lang, page) {
  const words = lessonWords(id, lang);
  // A lesson not written in the page's language is shown in English, and says so to a screen reader.
  box.lang = words.lang;
  const steps = words.steps;
  let index = Math.min(Math.max(0, first), steps.length - 1);
  const shownMet = new Set();

  const open = (i) => {
    index = i;
    page.pause();
    page.adopt(Formica.fromLesson(id, index), `${t('player.lesson')} · ${words.title}`, '');
    const step = steps[index];
    page.showSections(step.controls ?? null);
    if (step.overlays) page.setOverlays(parseOverlays(step.overlays.join(',')).bits);
    if (step.inspect !== null && step.inspect !== undefined) page.select(step.inspect);
    lock();
    shownMet.clear();
    draw();
  };

  const lock = () => {
    for (const key of steps[index].lock) {
      for (const input of document.querySelectorAll(`[data-key="${key}"]`)) {
        input.disabled = true;
        input.title = t('player.locked');
        input.closest('label')?.classList.add('locked');
      }
    }
  };

  const challengeBox = (c) => {
    const section = words.sections[c.id];
    const hint = words.sections[`${c.id}-hint`];
    const done = words.sections[`${c.id}-done`];
    const item = el('li', { className: 'challenge', id: `challenge-${c.id}` });
    item.dataset.met = 'false';
    const state = el('span', { className: 'challenge-state', textContent: t('player.notYet') });
    item.append(el('h4', {}, el('span', { className: 'challenge-mark', ariaHidden: 'true', textContent: '○' }), ` ${section.title} `, state));
    item.append(rendered(section.html, 'words'));
    if (hint) {
      const details = el('details', { className: 'hint' }, el('summary', { textContent: t('player.hint') }));
      details.append(rendered(hint.html, 'words'));
      item.append(details);
    }
    if (done) {
      const shows = rendered(done.html, 'words challenge-done');
      shows.hidden = true;
      item.append(shows);
    }
    return item;
  };

  const draw = () => {
    const step = steps[index];
    const section = words.sections[step.id];
    box.replaceChildren();
    box.append(el('h2', { textContent: words.title }));
    if (words.figures.length) box.append(el('p', { className: 'muted', textContent: t('player.figures', { figures: words.figures.join(', ') }) }));
    if (words.sections.info) {
      const about = el('details', { className: 'lesson-info' }, el('summary', { textContent: t('player.about') }));
      about.append(rendered(words.sections.info.html, 'words'));
      box.append(about);
    }
    const nav = el('nav', { className: 'lesson-steps', ariaLabel: t('player.lesson') });
    const prev = el('button', { type: 'button', id: 'lesson-prev', textContent: t('player.previous'), disabled: index === 0 });
    const next = el('button', { type: 'button', id: 'lesson-next', textContent: t('player.next'), disabled: index === steps.length - 1 });
    const reset = el('button', { type: 'button', id: 'lesson-reset', textContent: t('player.reset') });
    prev.onclick = () => open(index - 1);
    next.onclick = () => open(index + 1);
    reset.onclick = () => open(index);
    nav.append(el('span', { id: 'lesson-step', textContent: t('player.step', { i: index + 1, n: steps.length }) }), prev, next, reset);
    box.append(nav);
    box.append(el('h3', { id: 'lesson-step-title', textContent: section.title }));
    box.append(rendered(section.html, 'words'));
    box.append(el('ol', { className: 'challenges', ariaLabel: t('player.challenge') }, ...step.challenges.map(challengeBox)));
    const exportButton = el('button', { type: 'button', id: 'lesson-export', textContent: t('player.export') });
    exportButton.onclick = exportProgress;
    box.append(exportButton);
    box.hidden = false;
    refresh();
  };

  const refresh = () => {
    let status;
    try { status = page.sim().lessonStatus(); } catch { return; }
    for (const { id: cid, met_at_s: at } of status) {
      const item = document.getElementById(`challenge-${cid}`);
      if (!item) continue;
      const met = at !== null && at !== undefined;
      item.dataset.met = String(met);
      item.classList.toggle('met', met);
      item.querySelector('.challenge-mark').textContent = met ? '✓' : '○';
      item.querySelector('.challenge-state').textContent = met ? `${t('player.done')} · ${t('player.metAt', { t: number(at, 1) })}` : t('player.notYet');
      const shows = item.querySelector('.challenge-done');
      if (shows) shows.hidden = !met;
      if (met && !shownMet.has(cid)) {
        shownMet.add(cid);
        remember(id, cid, page.link());
        page.announce(t('player.announceMet', { title: words.sections[cid].title }));
      }
    }
  };

  const exportProgress = () => {
    const file = { lesson: id, title: words.title, exported: new Date().toISOString(), challenges: progress()[id] ?? {} };
    const url = URL.createObjectURL(new Blob([JSON.stringify(file, null, 2)], { type: 'application/json' }));
    const a = el('a', { href: url, download: `formica-${id}-progress.json` });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  };

  open(index);
  return { lock, refresh };
}
