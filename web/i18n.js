// The page's language and words: which language the page speaks (`?lang=`,
// else the browser's; English or Portuguese), the catalogue of its words
// (i18n/en.js, i18n/pt.js), the markup that names a word by key
// (`data-i18n` for an element's text, `data-i18n-title`,
// `data-i18n-aria-label`, `data-i18n-placeholder`, `data-i18n-alt` for attributes), and
// numbers written with the language's decimal mark. Messages from the Rust
// core (a refused parameter, a lesson that does not exist) stay in English:
// the page translates its own words around them.

import en from './i18n/en.js';
import pt from './i18n/pt.js';

/** Every catalogue, by language. */
export const CATALOGUES = { en, pt };

/** The attributes `applyTo` fills, each from `data-i18n-<attribute>`. */
export const ATTRIBUTES = ['title', 'aria-label', 'placeholder', 'alt'];

/** The language of `query` (`?lang=`), else of the browser's `browser` language: pt or en. */
export function pickLanguage(query, browser) {
  const asked = (query.get('lang') ?? browser ?? 'en').toLowerCase();
  return asked.startsWith('pt') ? 'pt' : 'en';
}

// Decided once: the page does not change language while it runs.
const current = pickLanguage(new URLSearchParams(location.search), navigator.language);

/** The page's language: `pt` or `en`. */
export const language = () => current;

/**
 * The text of `key` in the page's language, each `{name}` replaced by
 * `vars.name`. A key missing from the catalogue (a test guards against it)
 * shows its English, else `fallback`, else the key itself.
 */
export function t(key, vars = {}, fallback = key) {
  const text = CATALOGUES[current][key] ?? en[key] ?? fallback;
  return text.replace(/\{(\w+)\}/g, (whole, name) => (Object.hasOwn(vars, name) ? String(vars[name]) : whole));
}

/** The plural form of `key` for `n` (`key.one` for 1, else `key.other`), with `{n}` filled in. */
export const tn = (key, n, vars = {}) => t(`${key}.${n === 1 ? 'one' : 'other'}`, { n, ...vars });

/** A name the core gives (a choice, a term), as the catalogue's `prefix.name` says it, or as it is. */
export const named = (prefix, name) => t(`${prefix}.${name}`, {}, name);

/**
 * `x` to `digits` decimals, with the language's decimal mark (pt-PT writes a
 * comma) and no grouping, so a readout's width does not jump at a thousand.
 * Not finite: as JavaScript writes it.
 */
export function number(x, digits) {
  if (!Number.isFinite(x)) return String(x);
  return mark(x.toFixed(digits));
}

/** `x` to `digits` significant digits, with the language's decimal mark. */
export const precise = (x, digits) => mark(x.toPrecision(digits));

/** A number JavaScript wrote with a point (`String(x)`), with the language's decimal mark instead. */
export const mark = (text) => (current === 'pt' ? text.replace('.', ',') : text);

/**
 * Fills every element under `root` marked for translation with the page's
 * language, and sets `<html lang>`. index.html holds the English, so a page
 * in English shows the same before and after.
 */
export function applyTo(root = document) {
  document.documentElement.lang = current;
  for (const e of root.querySelectorAll('[data-i18n]')) e.textContent = t(e.dataset.i18n);
  for (const attribute of ATTRIBUTES) {
    for (const e of root.querySelectorAll(`[data-i18n-${attribute}]`)) e.setAttribute(attribute, t(e.getAttribute(`data-i18n-${attribute}`)));
  }
}
