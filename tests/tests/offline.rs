//! `formica lesson ID --html OUT.html`: one self-contained file, for a
//! built-in lesson and for a teacher's lesson file (its world carried as a
//! share link), with nothing relative or remote for a browser to fetch; and
//! its refusals — no such lesson, no built module, a broken lesson file at
//! its line — none of which needs the wasm build. The success cases run on
//! a web folder made here: the page's own files with a stand-in module, so
//! they run before (and without) wasm-pack.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use std::path::{Path, PathBuf};

use base64::Engine as _;
use common::{assert_refused, formica, ok, read};
use formica_headless::offline::relative_address;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A web folder in `dir`: the page's index.html, style.css and modules
/// (its folders of modules too, as web/i18n/; not pkg/ or tests/), and, when
/// `module`, a stand-in glue and wasm module in pkg/.
fn web_dir(dir: &Path, module: bool) -> PathBuf {
    let web = dir.join("web");
    std::fs::create_dir_all(web.join("pkg")).expect("pkg/");
    copy_page(&repo().join("web"), &web);
    if module {
        std::fs::write(
            web.join("pkg/formica_wasm.js"),
            "// A stand-in glue.\nexport default async function init() {}\nexport const Formica = {}, Overlay = {}, Tool = {};\n",
        )
        .expect("glue");
        std::fs::write(web.join("pkg/formica_wasm_bg.wasm"), b"\0asm\x01\0\0\0").expect("module");
    }
    web
}

/// The page's files of `from` (and of its folders but pkg/ and tests/) into `to`.
fn copy_page(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("a folder");
    for entry in std::fs::read_dir(from).expect("web/") {
        let path = entry.expect("an entry").path();
        let name = path.file_name().expect("a name");
        if path.is_dir() {
            if name != "pkg" && name != "tests" {
                copy_page(&path, &to.join(name));
            }
        } else if path
            .extension()
            .is_some_and(|e| e == "js" || e == "html" || e == "css")
        {
            std::fs::copy(&path, to.join(name)).expect("copied");
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formica-offline-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch");
    dir
}

/// The text of the data block `id` of `html`.
fn block<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("id=\"{id}\">");
    let at = html.find(&open).expect("the block") + open.len();
    &html[at..at + html[at..].find("</script>").expect("closed")]
}

/// What every page written must be: one file, nothing relative or remote
/// to fetch, every module inlined, the policy strict.
fn assert_self_contained(html: &str) {
    assert_eq!(relative_address(html), None, "a src or href to fetch");
    for remote in ["src=\"http", "href=\"http", "@import", "url(http"] {
        assert!(!html.contains(remote), "{remote}");
    }
    let map: serde_json::Value =
        serde_json::from_str(block(html, "formica-modules")).expect("the import map");
    let imports = map["imports"].as_object().expect("imports");
    for name in [
        "formica/main.js",
        "formica/lesson.js",
        "formica/pkg/formica_wasm.js",
    ] {
        assert!(imports.contains_key(name), "{name} in {imports:?}");
    }
    for (name, url) in imports {
        let url = url.as_str().expect("a URL");
        let source = url
            .strip_prefix("data:text/javascript;base64,")
            .unwrap_or_else(|| panic!("{name} is no data: URL"));
        let source = base64::engine::general_purpose::STANDARD
            .decode(source)
            .expect("base64");
        let source = String::from_utf8(source).expect("text");
        assert!(
            !source.contains("from './"),
            "{name} still imports relatively"
        );
    }
    let policy = html
        .split("http-equiv=\"Content-Security-Policy\" content=\"")
        .nth(1)
        .and_then(|p| p.split('"').next())
        .expect("a policy");
    assert!(policy.starts_with("default-src 'none'"), "{policy}");
    assert!(!policy.contains("unsafe-inline"), "{policy}");
    assert_eq!(
        html.matches("Content-Security-Policy").count(),
        1,
        "the page's own policy is replaced"
    );
    assert!(
        !html.contains("<link rel=\"stylesheet\""),
        "the stylesheet is inlined"
    );
    assert!(!block(html, "formica-wasm").is_empty());
}

#[test]
fn a_built_in_lesson_is_written_as_one_file() {
    let dir = scratch("built-in");
    let web = web_dir(&dir, true);
    let out = dir.join("u-trap.html");
    let said = ok(&formica(&[
        "lesson",
        "u-trap",
        "--html",
        out.to_str().expect("utf-8"),
        "--web",
        web.to_str().expect("utf-8"),
    ]));
    assert!(said.contains("the lesson `u-trap`"), "{said}");
    let html = read(&out);
    assert_self_contained(&html);
    let lesson: serde_json::Value =
        serde_json::from_str(block(&html, "formica-lesson")).expect("json");
    assert_eq!(lesson, serde_json::json!({ "id": "u-trap" }));
    let files: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert_eq!(
        files.len(),
        2,
        "the page and the web folder, nothing beside"
    );
}

#[test]
fn a_teachers_lesson_file_is_written_with_its_world_as_a_link() {
    let dir = scratch("teacher");
    let web = web_dir(&dir, true);
    let lesson = std::fs::read_to_string(repo().join("lessons/u-trap.md"))
        .expect("u-trap")
        .replace(
            "\"../worlds/test11.toml\"",
            &format!("\"{}\"", repo().join("worlds/test11.toml").display()),
        )
        .replace("title = \"", "title = \"Mine: </script> ");
    std::fs::write(dir.join("mine.md"), &lesson).expect("written");
    std::fs::copy(repo().join("lessons/u-trap.pt.md"), dir.join("mine.pt.md")).expect("copied");
    let out = dir.join("mine.html");
    let said = ok(&formica(&[
        "lesson",
        dir.join("mine.md").to_str().expect("utf-8"),
        "--html",
        out.to_str().expect("utf-8"),
        "--web",
        web.to_str().expect("utf-8"),
    ]));
    assert!(said.contains("“Mine: </script> The U trap"), "{said}");
    let html = read(&out);
    assert_self_contained(&html);
    let carried: serde_json::Value =
        serde_json::from_str(block(&html, "formica-lesson")).expect("json");
    let text = carried["text"].as_str().expect("its text");
    assert!(
        text.contains("\nlink = \"") && !text.contains("scenario ="),
        "{text}"
    );
    let read_back = formica_core::lesson::Lesson::parse(text).expect("reads");
    let original = formica_core::lesson::Lesson::parse(&lesson).expect("reads");
    assert_eq!(
        read_back.steps, original.steps,
        "the same steps, lines and all"
    );
    assert!(carried["translations"]["pt"]
        .as_str()
        .is_some_and(|t| t.contains("{#info}")));
    // The block is not ended by the words' own `</script>`.
    assert!(!block(&html, "formica-lesson").contains("</script"));
}

#[test]
fn a_lesson_that_does_not_exist_is_refused() {
    let dir = scratch("missing");
    let web = web_dir(&dir, true);
    let out = dir.join("x.html");
    let args = |which: &str| {
        formica(&[
            "lesson",
            which,
            "--html",
            out.to_str().expect("utf-8"),
            "--web",
            web.to_str().expect("utf-8"),
        ])
    };
    assert_refused(
        &args("no-such"),
        "no lesson `no-such`: the built-in lessons are potentials",
    );
    assert_refused(
        &args("nowhere/no-such.md"),
        "no lesson `nowhere/no-such.md`",
    );
    assert!(!out.exists());
}

#[test]
fn a_broken_lesson_file_is_refused_at_its_line() {
    let dir = scratch("broken");
    let web = web_dir(&dir, true);
    let lesson = std::fs::read_to_string(repo().join("lessons/u-trap.md"))
        .expect("u-trap")
        .replace(
            "\"reached_goal >= 4\", \"tracking.mode != off\"",
            "\"reached >= 4\"",
        );
    std::fs::write(dir.join("broken.md"), lesson).expect("written");
    let out = formica(&[
        "lesson",
        dir.join("broken.md").to_str().expect("utf-8"),
        "--html",
        dir.join("x.html").to_str().expect("utf-8"),
        "--web",
        web.to_str().expect("utf-8"),
    ]);
    assert_refused(&out, "broken.md:26");
    assert_refused(&out, "no metric of a run");
}

#[test]
fn a_web_folder_without_its_module_is_refused_with_how_to_build_it() {
    let dir = scratch("no-module");
    let web = web_dir(&dir, false);
    let out = formica(&[
        "lesson",
        "u-trap",
        "--html",
        dir.join("x.html").to_str().expect("utf-8"),
        "--web",
        web.to_str().expect("utf-8"),
    ]);
    assert_refused(&out, "no built module");
    assert_refused(
        &out,
        "wasm-pack build wasm --target web --out-dir ../web/pkg --profile web",
    );
}

#[test]
fn lesson_keeps_its_subcommands_and_asks_for_html() {
    let checked = ok(&formica(&[
        "lesson",
        "check",
        repo().join("lessons/u-trap.md").to_str().expect("utf-8"),
    ]));
    assert!(checked.contains("3 steps"), "{checked}");
    let out = formica(&["lesson", "u-trap"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        common::stderr(&out).contains("--html"),
        "{}",
        common::stderr(&out)
    );
}
