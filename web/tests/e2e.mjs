// The entry point of the page's end-to-end tests in Debian's headless
// Chromium: the page is served by `formica serve` on localhost and used as a
// person would, one suite a concern; harness.mjs holds the server, the
// browser, the helpers and the runner. Screenshots land in out/e2e/.
//
// node e2e.mjs [path/to/formica] — the binary defaults to target/release/formica;
// E2E_ONLY=word runs only the tests whose names contain the word (a|b: either).

import { run } from './harness.mjs';
import presets from './presets.mjs';
import drive from './drive.mjs';
import draw from './draw.mjs';
import paint from './paint.mjs';
import files from './files.mjs';
import params from './params.mjs';
import share from './share.mjs';
import embed from './embed.mjs';
import scale from './scale.mjs';
import access from './access.mjs';
import phone from './phone.mjs';
import teaching from './teaching.mjs';
import hostile from './hostile.mjs';
import trust from './trust.mjs';
import controllers from './controllers.mjs';
import editors from './editors.mjs';
import lessons from './lessons.mjs';
import axe from './axe.mjs';
import teacher from './teacher.mjs';
import i18n from './i18n.mjs';
import offline from './offline.mjs';
import authoring from './authoring.mjs';
import courses from './courses.mjs';
import classes from './class.mjs';
import webgl from './webgl.mjs';
import worker from './worker.mjs';

await run([presets, drive, draw, paint, files, params, share, embed, scale, access, phone, teaching, hostile, trust, controllers, editors, lessons, axe, teacher, i18n, offline, authoring, courses, classes, webgl, worker]);
