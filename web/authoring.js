// Lessons made and opened in the page (issue 23, authoring): "Save as lesson
// step" writes the page as it is now — world as painted, parameters changed,
// overlays and sections shown, robot inspected, the locks ticked in a small
// dialog — as a lesson file (the text is made and checked by the core,
// Formica.lessonDraft); "Open lesson file" (or a dropped .md) registers a
// teacher's lesson file, with its translations beside it, and plays it.

import { registerLesson } from './pkg/formica_wasm.js';
import { overlayNames } from './overlays.js';
import { download } from './plots.js';
import { t } from './i18n.js';


// The file a saved step downloads as.
const FILE_NAME = 'lesson.md';

const el = (tag, props = {}, ...children) => {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...children);
  return e;
};

/** The page's sections shown now, by the names lessons give them. */
function shownSections(sections) {
  return sections.filter((name) => [...document.querySelectorAll(`[data-section=${name}]`)].some((e) => !e.classList.contains('off')));
}

/**
 * Opens the dialog that saves the page as a lesson step. `page` is the
 * page's side: `sim()`, `overlays()` (the bits drawn), `sections` (every
 * section's name), `inLesson()`, `announce(text)`, `showError(e)`.
 */
export function saveLessonStep(page) {
  const sim = page.sim();
  const { changed, locked } = sim.draftKeys();
  const keys = [...new Set([...locked, ...changed])];
  const list = el('ul', { className: 'draft-locks' }, ...keys.map((key) => el('li', {},
    el('label', {}, el('input', { type: 'checkbox', checked: locked.includes(key), value: key }), ` ${key}`))));
  const save = el('button', { type: 'button', id: 'save-lesson-ok', textContent: t('authoring.save') });
  const cancel = el('button', { type: 'button', id: 'save-lesson-cancel', textContent: t('authoring.cancel') });
  const dialog = el('dialog', { id: 'save-lesson-dialog', className: 'draft' },
    el('h2', { textContent: t('authoring.heading') }),
    el('p', { textContent: page.inLesson() ? t('authoring.introLesson') : t('authoring.intro') }),
    keys.length ? list : el('p', { className: 'muted', textContent: t('authoring.none') }),
    el('p', {}, save, ' ', cancel));
  document.body.append(dialog);
  const close = () => { dialog.close(); dialog.remove(); };
  cancel.onclick = close;
  dialog.addEventListener('cancel', () => dialog.remove());
  save.onclick = () => {
    try {
      const lock = [...list.querySelectorAll('input:checked')].map((box) => box.value);
      const text = sim.lessonDraft({
        controls: shownSections(page.sections),
        overlays: overlayNames(page.overlays()).split(',').filter(Boolean),
        lock,
      });
      download(new Blob([text], { type: 'text/markdown' }), FILE_NAME);
      page.announce(t('authoring.saved'));
    } catch (e) { page.showError(e); }
    close();
  };
  dialog.showModal();
}

/**
 * Registers the lesson among `files` (a FileList or array: one `ID.md`,
 * and its translations `ID.LANG.md`) and returns its id.
 */
export async function registerLessonFiles(files) {
  const all = [...files];
  for (const f of all) if (!f.name.toLowerCase().endsWith('.md')) throw new Error(t('authoring.notLesson', { name: f.name }));
  const language = (f) => /\.([a-z]{2})\.md$/i.exec(f.name)?.[1]?.toLowerCase();
  const lessons = all.filter((f) => !language(f));
  if (lessons.length !== 1) throw new Error(t('authoring.twoLessons'));
  const translations = {};
  for (const f of all) if (language(f)) translations[language(f)] = await f.text();
  return registerLesson(await lessons[0].text(), translations);
}
