//! `formica lesson ID --html OUT.html`: a lesson as one self-contained page
//! that opens from `file://` with no server and no network — for a class
//! without a connection, or a course site that takes files.
//!
//! The page is the web folder's own, read when the command runs (the
//! module is built after this binary): `index.html` with its stylesheet
//! inlined, every ES module of the page as a `data:` URL in an import map
//! (the page's relative imports rewritten to the map's bare `formica/…`
//! names, since a `data:` module has no base to resolve `./x.js` against),
//! the wasm module as base64 in a data block the page hands to the glue's
//! `init`, and the lesson in a JSON data block the page reads at boot: a
//! built-in lesson by its id, a teacher's lesson file as its text (with its
//! translations), registered in the module by `registerLesson`.
//!
//! A teacher's lesson whose world is a scenario file is carried with that
//! world as a share link (the scenario and its bitmap as they are on disk,
//! `formica lesson check` having read them): the page opens only its own
//! presets by name, and a teacher's `worlds/` file may be none of them, or
//! an edited copy of one.
//!
//! The page keeps a Content-Security-Policy: no `'unsafe-inline'`; the two
//! inline scripts (the import map and the loader) and the inline
//! stylesheet are allowed by their hashes, and `'strict-dynamic'` lets the
//! modules the loader starts import one another (their `data:` URLs cannot
//! be listed by hash). Nothing may be fetched: `default-src 'none'`.

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use base64::Engine as _;
use formica_core::lesson::{Lesson, Source, BUILT_IN};
use formica_core::limits::Limit;
use formica_core::scenario::ScenarioError;
use serde::Serialize;

use crate::lesson::translation_path;

/// The glue and the module wasm-pack writes into the web folder.
const GLUE: &str = "pkg/formica_wasm.js";
const MODULE: &str = "pkg/formica_wasm_bg.wasm";
/// How the module is built (README.md's words).
const BUILD: &str = "wasm-pack build wasm --target web --out-dir ../web/pkg --profile web";
/// The prefix of the import map's names for the page's modules.
const PREFIX: &str = "formica/";

/// Why the page is not written.
#[derive(Debug, thiserror::Error)]
pub enum OfflineError {
    /// Neither a built-in lesson nor a file.
    #[error("no lesson `{0}`: the built-in lessons are {list}; or name a lesson file (ID.md)", list = BUILT_IN.join(", "))]
    NoLesson(String),
    /// The lesson file is refused (at its line).
    #[error(transparent)]
    Lesson(#[from] ScenarioError),
    /// The lesson's world does not fit in a share link.
    #[error("{}: its world is too large to carry as a share link ({limit})", .path.display())]
    TooLarge {
        /// The bound passed.
        limit: formica_core::limits::Exceeded,
        /// The lesson file.
        path: PathBuf,
    },
    /// The lesson's text could not be made to carry its world.
    #[error("{}: {}", .0.display(), .1)]
    Rewrite(PathBuf, String),
    /// A file of the page cannot be read.
    #[error("{}: cannot read: {source} (--web names the folder of the page, web/ by default)", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// The web folder has no built module.
    #[error("{}: no built module (the page's wasm): build it with `{BUILD}`", .0.display())]
    NoModule(PathBuf),
    /// Something of the page this command cannot carry.
    #[error("{}: {}", .0.display(), .1)]
    Page(PathBuf, String),
    /// The page cannot be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

/// What the page carries to play: `{ "id": … }` for a built-in lesson, or
/// a teacher's `{ "text": …, "translations": { "pt": … } }`.
#[derive(Debug, Serialize)]
pub struct Carried {
    /// A built-in lesson's id.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// A lesson file's text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// Its translations' texts, by language.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub translations: std::collections::BTreeMap<String, String>,
}

/// The lesson `which` names: a built-in id, or a lesson file (checked as
/// `formica lesson check` checks it, its world carried as a share link).
///
/// # Errors
/// No such lesson, or a lesson file refused.
pub fn carried(which: &str) -> Result<(Carried, String), OfflineError> {
    let path = Path::new(which);
    let is_file = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("md"))
        || path.components().count() > 1
        || path.is_file();
    if !is_file {
        if !BUILT_IN.contains(&which) {
            return Err(OfflineError::NoLesson(which.to_owned()));
        }
        return Ok((
            Carried {
                id: Some(which.to_owned()),
                text: None,
                translations: std::collections::BTreeMap::new(),
            },
            format!("the lesson `{which}`"),
        ));
    }
    if !path.exists() {
        return Err(OfflineError::NoLesson(which.to_owned()));
    }
    let checked = crate::lesson::check(path)?;
    let text = read_text(path)?;
    let text = match &checked.lesson.world {
        Source::Link(_) => text,
        Source::Scenario(_) => {
            let link = formica_core::share::encode(&checked.start.shared);
            Limit::LinkBytes
                .check_count(link.len())
                .map_err(|limit| OfflineError::TooLarge {
                    limit,
                    path: path.to_path_buf(),
                })?;
            with_link(&text, &checked.lesson, &link)
                .map_err(|e| OfflineError::Rewrite(path.to_path_buf(), e))?
        }
    };
    let mut translations = std::collections::BTreeMap::new();
    for language in checked.languages {
        let words = read_text(&translation_path(path, language))?;
        translations.insert(language.to_owned(), words);
    }
    let title = checked.lesson.title.clone();
    Ok((
        Carried {
            id: None,
            text: Some(text),
            translations,
        },
        format!("“{title}”"),
    ))
}

fn read_text(path: &Path) -> Result<String, OfflineError> {
    std::fs::read_to_string(path).map_err(|source| OfflineError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// `text` (the file of `lesson`) with its `scenario = …` line replaced by
/// `link = "…"`: one line for one, so every other line keeps its number;
/// read back, the lesson must be the same but for its world.
fn with_link(text: &str, lesson: &Lesson, link: &str) -> Result<String, String> {
    let line = Lesson::line_of_key(text, "scenario", 1);
    let mut out = String::with_capacity(text.len() + link.len());
    let mut replaced = false;
    for (n, l) in text.split_inclusive('\n').enumerate() {
        if n + 1 == line && l.trim_start().starts_with("scenario") {
            let _ = write!(out, "link = \"{link}\"");
            out.push_str(if l.ends_with("\r\n") {
                "\r\n"
            } else if l.ends_with('\n') {
                "\n"
            } else {
                ""
            });
            replaced = true;
        } else {
            out.push_str(l);
        }
    }
    let back = Lesson::parse(&out).map_err(|e| e.to_string());
    match back {
        Ok(back) if replaced && back.steps == lesson.steps && matches!(back.world, Source::Link(_)) => {
            Ok(out)
        }
        _ => Err("its `scenario = \"…\"` must be a line of its own for the world to be carried as a share link".to_owned()),
    }
}

/// A file of the web folder, its bytes.
fn read_page_file(web: &Path, name: &str) -> Result<Vec<u8>, OfflineError> {
    let path = web.join(name);
    std::fs::read(&path).map_err(|source| OfflineError::Read { path, source })
}

/// `name` of a tag's attribute (`name="value"`), if it has one.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = tag;
    let needle = format!("{name}=\"");
    while let Some(at) = rest.find(&needle) {
        let before = rest[..at].chars().next_back();
        let value = &rest[at + needle.len()..];
        if before.is_some_and(char::is_whitespace) {
            return value.find('"').map(|end| &value[..end]);
        }
        rest = value;
    }
    None
}

/// Every `<NAME …>` tag of `html`, with its byte range.
fn tags<'a>(html: &'a str, name: &str) -> Vec<(usize, usize, &'a str)> {
    let open = format!("<{name}");
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = html[from..].find(&open).map(|i| i + from) {
        let Some(end) = html[at..].find('>').map(|i| at + i + 1) else {
            break;
        };
        let next = html[at + open.len()..].chars().next();
        if next.is_some_and(|c| c.is_whitespace() || c == '>') {
            out.push((at, end, &html[at..end]));
        }
        from = end;
    }
    out
}

/// A relative path of the web folder (`pkg/formica_wasm.js`), `..` and `.`
/// resolved; `None` when it leaves the folder.
fn normalised(path: &Path) -> Option<String> {
    let mut parts: Vec<String> = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(p) => parts.push(p.to_str()?.to_owned()),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            _ => return None,
        }
    }
    Some(parts.join("/"))
}

/// The module specifiers of `source` that are relative (`'./x.js'`,
/// `"../y.js"`), by their byte ranges (the quotes excluded): those after
/// `from`, after `import` (a bare `import './x.js'`), and in `import(…)`.
fn relative_imports(source: &str) -> Vec<(usize, usize)> {
    let bytes = source.as_bytes();
    let mut out = Vec::new();
    for (at, _) in source.match_indices(['\'', '"']) {
        let quote = bytes[at];
        let rest = &source[at + 1..];
        if !(rest.starts_with("./") || rest.starts_with("../")) {
            continue;
        }
        let Some(len) = rest.find(char::from(quote)) else {
            continue;
        };
        let before = source[..at].trim_end();
        let keyword = before.ends_with("from")
            || before.ends_with("import")
            || before
                .strip_suffix('(')
                .is_some_and(|b| b.trim_end().ends_with("import"));
        if keyword && !rest[..len].contains('\n') {
            out.push((at + 1, at + 1 + len));
        }
    }
    out
}

/// The page's modules from `entries` on, each with its imports rewritten to
/// the import map's names: `(name, text)`, in the order found.
fn modules(web: &Path, entries: &[String]) -> Result<Vec<(String, String)>, OfflineError> {
    let mut done: Vec<(String, String)> = Vec::new();
    let mut todo: Vec<String> = entries.to_vec();
    while let Some(name) = todo.pop() {
        if done.iter().any(|(n, _)| *n == name) {
            continue;
        }
        let bytes = read_page_file(web, &name)?;
        let text = String::from_utf8(bytes)
            .map_err(|_| OfflineError::Page(web.join(&name), "is not UTF-8 text".into()))?;
        let dir = Path::new(&name).parent().unwrap_or(Path::new(""));
        let mut out = String::with_capacity(text.len());
        let mut last = 0;
        for (start, end) in relative_imports(&text) {
            let target = normalised(&dir.join(&text[start..end])).ok_or_else(|| {
                OfflineError::Page(
                    web.join(&name),
                    format!("imports {}, outside the page's folder", &text[start..end]),
                )
            })?;
            if !web.join(&target).is_file() {
                return Err(OfflineError::Page(
                    web.join(&name),
                    format!("imports {}, which is not there", &text[start..end]),
                ));
            }
            out.push_str(&text[last..start]);
            out.push_str(PREFIX);
            out.push_str(&target);
            last = end;
            todo.push(target);
        }
        out.push_str(&text[last..]);
        done.push((name, out));
    }
    Ok(done)
}

/// The CSP hash source of `text`: `'sha256-…'`.
fn hash_source(text: &str) -> String {
    let digest = sha256(text.as_bytes());
    format!(
        "'sha256-{}'",
        base64::engine::general_purpose::STANDARD.encode(digest)
    )
}

/// JSON for a `<script>` data block: `<` escaped, so no `</script>` in a
/// lesson's words can end the block.
fn script_json(value: &impl Serialize) -> String {
    serde_json::to_string(value)
        .unwrap_or_default()
        .replace('<', "\\u003c")
}

/// The loader: a classic inline script (allowed by its hash) that adds the
/// page's entry modules as script elements — which `'strict-dynamic'` then
/// trusts, and every module they import through the map.
fn loader(entries: &[String]) -> String {
    let names: Vec<String> = entries.iter().map(|e| format!("{PREFIX}{e}")).collect();
    format!(
        "\n// Starts the page's modules from the import map: scripts this one adds are trusted by 'strict-dynamic'.\nfor (const name of {}) {{\n  const s = document.createElement('script');\n  s.type = 'module';\n  s.src = JSON.parse(document.getElementById('formica-modules').textContent).imports[name];\n  document.body.append(s);\n}}\n",
        serde_json::to_string(&names).unwrap_or_default()
    )
}

/// The style-src hashes of the page's own policy (its `<meta>`): the style
/// attributes it allows stay allowed.
fn page_style_hashes(html: &str) -> Vec<String> {
    tags(html, "meta")
        .into_iter()
        .filter(|(_, _, t)| {
            attribute(t, "http-equiv")
                .is_some_and(|v| v.eq_ignore_ascii_case("Content-Security-Policy"))
        })
        .filter_map(|(_, _, t)| attribute(t, "content"))
        .flat_map(|policy| {
            policy
                .split(';')
                .map(str::trim)
                .filter_map(|d| d.strip_prefix("style-src "))
                .flat_map(|d| d.split_whitespace().filter(|s| s.starts_with("'sha256-")))
                .map(str::to_owned)
                .collect::<Vec<_>>()
        })
        .collect()
}

/// A replacement of the bytes `start..end` of the page by a text.
type Edit = (usize, usize, String);

/// The page's stylesheets inlined: the edits of `index` that replace each
/// `<link rel="stylesheet">` by a `<style>`, and the hash of each.
fn inline_styles(web: &Path, index: &str) -> Result<(Vec<Edit>, Vec<String>), OfflineError> {
    let bad = |why: String| OfflineError::Page(web.join("index.html"), why);
    let mut edits = Vec::new();
    let mut style_hashes = Vec::new();
    for (start, end, tag) in tags(index, "link") {
        let Some(href) = attribute(tag, "href") else {
            continue;
        };
        if href.starts_with("data:") {
            continue;
        }
        if attribute(tag, "rel") != Some("stylesheet") {
            return Err(bad(format!(
                "a <link> to {href}, which one file cannot carry"
            )));
        }
        let css = String::from_utf8(read_page_file(web, href)?)
            .map_err(|_| OfflineError::Page(web.join(href), "is not UTF-8 text".into()))?;
        let fetches = css.match_indices("url(").any(|(at, _)| {
            !css[at + 4..]
                .trim_start_matches(['"', '\''])
                .starts_with("data:")
        });
        if css.contains("</style") || css.contains("@import") || fetches {
            return Err(OfflineError::Page(
                web.join(href),
                "fetches or ends a <style>, which one file cannot carry".into(),
            ));
        }
        style_hashes.push(hash_source(&css));
        edits.push((start, end, format!("<style>{css}</style>")));
    }
    Ok((edits, style_hashes))
}

/// The page's module scripts taken out: the edits of `index` that remove
/// each, and its module's path (the loader starts them instead).
fn entry_scripts(web: &Path, index: &str) -> Result<(Vec<Edit>, Vec<String>), OfflineError> {
    let bad = |why: String| OfflineError::Page(web.join("index.html"), why);
    let mut edits = Vec::new();
    let mut entries = Vec::new();
    for (start, end, tag) in tags(index, "script") {
        let Some(src) = attribute(tag, "src") else {
            continue;
        };
        if attribute(tag, "type") != Some("module") {
            return Err(bad(format!(
                "a classic <script> of {src}: the page's scripts are modules"
            )));
        }
        let close = index[end..]
            .find("</script>")
            .map(|i| end + i + "</script>".len())
            .ok_or_else(|| bad(format!("the <script> of {src} is not closed")))?;
        let name = normalised(Path::new(src))
            .ok_or_else(|| bad(format!("{src} is outside the page's folder")))?;
        entries.push(name);
        edits.push((start, close, String::new()));
    }
    Ok((edits, entries))
}

/// The one-file page of the web folder `web`, carrying `lesson`.
///
/// # Errors
/// A file of the page that cannot be read, no built module, or a page that
/// has something this cannot carry (a relative address it does not know).
pub fn page(web: &Path, lesson: &Carried) -> Result<String, OfflineError> {
    if !web.join(GLUE).is_file() || !web.join(MODULE).is_file() {
        return Err(OfflineError::NoModule(web.join("pkg")));
    }
    let index = String::from_utf8(read_page_file(web, "index.html")?)
        .map_err(|_| OfflineError::Page(web.join("index.html"), "is not UTF-8 text".into()))?;
    let bad = |why: String| OfflineError::Page(web.join("index.html"), why);
    let (mut edits, style_hashes) = inline_styles(web, &index)?;
    let (scripts, entries) = entry_scripts(web, &index)?;
    edits.extend(scripts);
    if entries.is_empty() {
        return Err(bad(
            "no <script type=\"module\" src=…>: no page to carry".into()
        ));
    }
    let modules = modules(web, &entries)?;
    let imports: std::collections::BTreeMap<String, String> = modules
        .iter()
        .map(|(name, text)| {
            (
                format!("{PREFIX}{name}"),
                format!(
                    "data:text/javascript;base64,{}",
                    base64::engine::general_purpose::STANDARD.encode(text)
                ),
            )
        })
        .collect();
    let map = script_json(&serde_json::json!({ "imports": imports }));
    let boot = loader(&entries);
    let mut styles = style_hashes;
    styles.extend(page_style_hashes(&index));
    // Inline: a file has no origin to allow its own files from, so every
    // script, the import map and the stylesheet are allowed by their hashes.
    let policy = format!(
        "default-src 'none'; script-src {} {} 'strict-dynamic' 'wasm-unsafe-eval'; style-src 'unsafe-hashes' {}; img-src data: blob:; media-src blob:; object-src 'none'; base-uri 'none'; form-action 'none'",
        hash_source(&map),
        hash_source(&boot),
        styles.join(" ")
    );
    for (start, end, tag) in tags(&index, "meta") {
        if attribute(tag, "http-equiv")
            .is_some_and(|v| v.eq_ignore_ascii_case("Content-Security-Policy"))
        {
            edits.push((start, end, String::new()));
        }
    }
    let head = index
        .find("<head>")
        .map(|i| i + "<head>".len())
        .ok_or_else(|| bad("no <head>".into()))?;
    let body_end = index
        .rfind("</body>")
        .ok_or_else(|| bad("no </body>".into()))?;
    let wasm = read_page_file(web, MODULE)?;
    let lesson_json = script_json(lesson);
    // The policy first: it must be in force before any script of the head.
    edits.push((
        head,
        head,
        format!(
            "\n  <!-- One file made by `formica lesson --html`: the page, its modules and the lesson, for file:// with no network. -->\n  <meta http-equiv=\"Content-Security-Policy\" content=\"{policy}\">\n  <script type=\"importmap\" id=\"formica-modules\">{map}</script>"
        ),
    ));
    edits.push((
        body_end,
        body_end,
        format!(
            "<script type=\"application/json\" id=\"formica-lesson\">{lesson_json}</script>\n<script type=\"application/octet-stream\" id=\"formica-wasm\">{}</script>\n<script>{boot}</script>\n",
            base64::engine::general_purpose::STANDARD.encode(wasm)
        ),
    ));
    edits.sort_by_key(|&(start, end, _)| (start, end));
    let mut out = String::with_capacity(index.len() + 8 * 1024 * 1024);
    let mut last = 0;
    for (start, end, text) in edits {
        out.push_str(&index[last..start]);
        out.push_str(&text);
        last = end;
    }
    out.push_str(&index[last..]);
    if let Some(left) = relative_address(&out) {
        return Err(bad(format!(
            "it refers to {left}, which one file cannot carry"
        )));
    }
    Ok(out)
}

/// The first `src="…"` or `href="…"` of `html` that is neither a `data:`
/// or `blob:` URL nor a fragment: what a page opened from a file would
/// fetch (or miss).
#[must_use]
pub fn relative_address(html: &str) -> Option<String> {
    ["src=\"", "href=\""].iter().find_map(|needle| {
        html.match_indices(needle).find_map(|(at, _)| {
            let value = &html[at + needle.len()..];
            let value = &value[..value.find('"').unwrap_or(value.len())];
            let fine =
                value.starts_with("data:") || value.starts_with("blob:") || value.starts_with('#');
            (!fine).then(|| value.to_owned())
        })
    })
}

/// Runs `formica lesson ID --html OUT`, returning what it prints.
///
/// # Errors
/// See [`OfflineError`].
pub fn command(which: &str, out: &Path, web: &Path) -> Result<String, OfflineError> {
    let (lesson, named) = carried(which)?;
    let html = page(web, &lesson)?;
    crate::output::write(out, html.as_bytes())?;
    Ok(format!(
        "{}: {named} as one page ({} KB) that opens from file:// with no network\n",
        out.display(),
        html.len() / 1024
    ))
}

/// SHA-256 of `data` (FIPS 180-4), for the policy's hashes.
fn sha256(data: &[u8]) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(data).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_is_the_standards() {
        let hex = |d: [u8; 32]| {
            use std::fmt::Write;
            d.iter().fold(String::new(), |mut s, b| {
                let _ = write!(s, "{b:02x}");
                s
            })
        };
        assert_eq!(
            hex(sha256(b"")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            hex(sha256(b"abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        let long = vec![b'a'; 1000];
        assert_eq!(
            hex(sha256(&long)),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3"
        );
    }

    #[test]
    fn relative_imports_are_found_and_nothing_else() {
        let src = "import init, { a } from './pkg/x.js';\nimport './side.js';\nexport { b } from \"../up.js\";\nconst m = import('./lazy.js');\nconst s = './not-an-import.js';\nimport { c } from 'bare';\n";
        let found: Vec<&str> = relative_imports(src)
            .into_iter()
            .map(|(s, e)| &src[s..e])
            .collect();
        assert_eq!(found, ["./pkg/x.js", "./side.js", "../up.js", "./lazy.js"]);
    }

    #[test]
    fn only_data_blob_and_fragment_addresses_are_carried() {
        assert_eq!(
            relative_address("<link rel=\"icon\" href=\"data:,\"><a href=\"#x\">"),
            None
        );
        assert_eq!(
            relative_address("<img src=\"a.png\">").as_deref(),
            Some("a.png")
        );
        assert_eq!(
            relative_address("<a href=\"https://x\">").as_deref(),
            Some("https://x")
        );
    }
}
