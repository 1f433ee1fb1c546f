// Static checks of the page's words (no browser): every key of the English
// catalogue is in the Portuguese one and the reverse, with the same `{name}`
// placeholders; every key the page's scripts and index.html name is in the
// catalogue; and every text of index.html with letters in it, and every
// title, aria-label and placeholder, is marked for translation and says in
// English what the catalogue says — so a new English-only string fails here.
// Run alone (`node web/tests/catalogue.mjs`) or by e2e.mjs with the browser
// tests (E2E_ONLY=i18n).

import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const web = join(dirname(fileURLToPath(import.meta.url)), '..');
const en = (await import(pathToFileURL(join(web, 'i18n/en.js')))).default;
const pt = (await import(pathToFileURL(join(web, 'i18n/pt.js')))).default;
const CATALOGUES = { en, pt };

// The texts of index.html that are no words of any language: the program's
// name, file formats, the inspector's symbols, the readouts' first values.
const ALLOWED = new Set(['Formica', 'CSV', 'PNG', '|F|', 'x', 'y', '0.0 s', '1.0 m']);
// The attributes a person reads (i18n.js's ATTRIBUTES).
const READ = ['title', 'aria-label', 'placeholder', 'alt'];
const VOID = new Set(['meta', 'link', 'input', 'br', 'img', 'hr', 'source', 'col', 'wbr']);

const letters = (text) => /\p{L}/u.test(text);
const squash = (text) => text.replace(/\s+/g, ' ').trim();
const placeholders = (text) => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();

/** index.html's elements and texts: `{ texts: [{ text, parent }], elements: [{ tag, attrs }] }`. */
function parseHtml(html) {
  const bare = html.replace(/<!--[\s\S]*?-->|<!doctype[^>]*>/gi, '').replace(/<(script|style)\b[^>]*>[\s\S]*?<\/\1>/g, '');
  const stack = [];
  const texts = [];
  const elements = [];
  for (const m of bare.matchAll(/<(\/?)([a-zA-Z][\w-]*)([^>]*)>|([^<]+)/g)) {
    const [, closing, tag, rest, text] = m;
    if (text !== undefined) {
      if (squash(text)) texts.push({ text: squash(text), parent: stack.at(-1) });
    } else if (closing) {
      const at = stack.map((e) => e.tag).lastIndexOf(tag.toLowerCase());
      if (at >= 0) stack.length = at;
    } else {
      const attrs = Object.fromEntries([...rest.matchAll(/([\w-]+)(?:="([^"]*)")?/g)].map(([, k, v]) => [k, v ?? '']));
      const element = { tag: tag.toLowerCase(), attrs };
      elements.push(element);
      if (!VOID.has(element.tag) && !rest.trim().endsWith('/')) stack.push(element);
    }
  }
  return { texts, elements };
}

/** Every catalogue key the page's scripts (not i18n.js, which defines t) name with a literal: t('key'), tn('key') and the two keys of t(c ? 'a' : 'b'). */
function keysInScripts() {
  const found = [];
  for (const file of readdirSync(web).filter((f) => f.endsWith('.js') && f !== 'i18n.js')) {
    const text = readFileSync(join(web, file), 'utf8');
    for (const m of text.matchAll(/\bt\(\s*'([^']+)'/g)) found.push({ file, key: m[1] });
    for (const m of text.matchAll(/\btn\(\s*'([^']+)'/g)) found.push({ file, key: `${m[1]}.one` }, { file, key: `${m[1]}.other` });
    for (const m of text.matchAll(/\bt\([^,()]*\?\s*'([^']+)'\s*:\s*'([^']+)'/g)) found.push({ file, key: m[1] }, { file, key: m[2] });
  }
  return found;
}

const tests = {
  'i18n catalogue: every key in both languages, with the same placeholders'() {
    for (const [lang, other] of [['en', 'pt'], ['pt', 'en']]) {
      const missing = Object.keys(CATALOGUES[lang]).filter((k) => !Object.hasOwn(CATALOGUES[other], k));
      assert.deepEqual(missing, [], `keys of ${lang}.js missing in ${other}.js`);
    }
    for (const [key, text] of Object.entries(en)) {
      assert.equal(typeof text, 'string', `en ${key}`);
      assert.equal(typeof pt[key], 'string', `pt ${key}`);
      assert.ok(pt[key].trim(), `pt ${key} is empty`);
      assert.deepEqual(placeholders(pt[key]), placeholders(text), `the placeholders of ${key}`);
    }
  },

  'i18n catalogue: every key the scripts name exists'() {
    const unknown = keysInScripts().filter(({ key }) => !Object.hasOwn(en, key)).map(({ file, key }) => `${file}: ${key}`);
    assert.deepEqual(unknown, [], 'keys named in web/*.js that the catalogue lacks');
  },

  'i18n catalogue: no script that imports t names anything else t'() {
    // A local `t` hides the catalogue's: the page's words fail only when that line runs.
    const shadowed = [];
    for (const file of readdirSync(web).filter((f) => f.endsWith('.js') && f !== 'i18n.js')) {
      const text = readFileSync(join(web, file), 'utf8');
      if (!/import \{[^}]*\bt\b[^}]*\} from '\.\/i18n\.js'/.test(text)) continue;
      for (const [n, line] of text.split('\n').entries()) {
        if (/\b(const|let|var|function)\s+t\b|[(,]\s*t\s*[,)]\s*=>|\bt\s*=>/.test(line)) shadowed.push(`${file}:${n + 1}: ${line.trim()}`);
      }
    }
    assert.deepEqual(shadowed, [], 'a local t in a script that uses the catalogue');
  },

  'i18n catalogue: every word of index.html is marked, and its English is the catalogue\'s'() {
    const { texts, elements } = parseHtml(readFileSync(join(web, 'index.html'), 'utf8'));
    const problems = [];
    for (const { text, parent } of texts) {
      if (!letters(text) || ALLOWED.has(text)) continue;
      const key = parent?.attrs['data-i18n'];
      if (key === undefined) problems.push(`text not marked with data-i18n (in <${parent?.tag}>): “${text}”`);
      else if (!Object.hasOwn(en, key)) problems.push(`data-i18n="${key}" is no key of the catalogue`);
      else if (squash(en[key]) !== text) problems.push(`data-i18n="${key}": the page says “${text}”, the catalogue “${en[key]}”`);
    }
    for (const { tag, attrs } of elements) {
      for (const attribute of READ) {
        const value = attrs[attribute];
        if (value === undefined || !letters(value)) continue;
        const key = attrs[`data-i18n-${attribute}`];
        if (key === undefined) problems.push(`${attribute} of <${tag}> not marked with data-i18n-${attribute}: “${value}”`);
        else if (!Object.hasOwn(en, key)) problems.push(`data-i18n-${attribute}="${key}" is no key of the catalogue`);
        else if (en[key] !== value) problems.push(`data-i18n-${attribute}="${key}": the page says “${value}”, the catalogue “${en[key]}”`);
      }
      // A marked element names a key that exists, whatever its text.
      for (const [name, key] of Object.entries(attrs)) {
        if (name.startsWith('data-i18n') && !Object.hasOwn(en, key)) problems.push(`${name}="${key}" is no key of the catalogue`);
      }
    }
    assert.deepEqual(problems, [], 'index.html');
  },
};
export default tests;

// Run alone: `node web/tests/catalogue.mjs`.
if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  let failed = 0;
  for (const [name, test] of Object.entries(tests)) {
    try { await test(); console.log(`ok   ${name}`); } catch (e) { failed++; console.log(`FAIL ${name}\n     ${e.message}`); }
  }
  process.exit(failed ? 1 : 0);
}
