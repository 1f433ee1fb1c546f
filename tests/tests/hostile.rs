//! The hostile corpus of `tests/hostile/` (written by its `make.py`): every
//! file in `bad/` — bitmaps, scenarios, share links — is refused with exit
//! status 2 and one `error:` line, promptly and without a panic; every file
//! in `odd/` is odd but valid, and runs.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn corpus(folder: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("hostile")
        .join(folder);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the corpus folder")
        .map(|e| e.expect("an entry").path())
        .collect();
    files.sort();
    files
}

/// `formica run` on a file: a link file through `--url @FILE`, anything else as the scenario.
fn run(file: &Path) -> (Output, Duration) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_formica"));
    cmd.arg("run");
    if file.extension().is_some_and(|e| e == "link") {
        cmd.arg("--url").arg(format!("@{}", file.display()));
    } else {
        cmd.arg(file);
    }
    cmd.args(["--steps", "20"]);
    let start = Instant::now();
    let out = cmd.output().expect("formica runs");
    (out, start.elapsed())
}

#[test]
fn every_bad_input_is_refused_with_one_error_line_before_any_work() {
    let bad = corpus("bad");
    assert!(bad.len() >= 30, "the corpus is there: {} files", bad.len());
    for file in &bad {
        let (out, took) = run(file);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        assert_eq!(out.status.code(), Some(2), "{name:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name:?}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{name:?}: one line: {stderr}");
        assert!(lines[0].starts_with("error: "), "{name:?}: {stderr}");
        // A guard against a refusal that first does the work (decodes a
        // huge image, runs the steps), not a speed test: a refusal takes
        // milliseconds, the bound is far above what load can add to that.
        assert!(
            took < Duration::from_secs(10),
            "{name:?} took {took:?}: {stderr}"
        );
    }
}

#[test]
fn every_odd_but_valid_input_runs() {
    let odd = corpus("odd");
    assert!(odd.len() >= 10, "the corpus is there: {} files", odd.len());
    for file in odd
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e != "py"))
    {
        let (out, _) = run(file);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{}: {stderr}", file.display());
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains("trajectory hash"),
            "{}: {stdout}",
            file.display()
        );
    }
}

/// A link longer than the limit is refused before it is decoded, and a file
/// holding one is not even read whole.
#[test]
fn an_oversized_link_is_refused_by_its_length() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let file = dir.join("oversized.link");
    let text = "A".repeat(formica_core::limits::MAX_LINK_BYTES + 1);
    std::fs::write(&file, format!("#s={text}")).expect("writes");
    let (out, _) = run(&file);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("MAX_LINK_BYTES"), "{stderr}");
    assert!(formica_core::share::decode(&text).is_err());
}

/// A scenario file of exactly the size limit is read; one byte more is
/// refused by its size, naming the limit, before it is parsed.
#[test]
fn a_scenario_file_is_read_up_to_its_size_limit() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let tiny = Path::new(env!("CARGO_MANIFEST_DIR")).join("hostile/odd/tiny.png");
    std::fs::copy(&tiny, dir.join("tiny.png")).expect("copies the world");
    let head = "world = \"tiny.png\"\nsteps = 5\n#";
    let limit = usize::try_from(formica_core::limits::MAX_SCENARIO_FILE_BYTES).expect("fits");
    for (size, refused) in [(limit, false), (limit + 1, true)] {
        let file = dir.join(format!("size-{size}.toml"));
        let pad = "x".repeat(size - head.len() - 1);
        let size = u64::try_from(size).expect("fits");
        std::fs::write(&file, format!("{head}{pad}\n")).expect("writes");
        assert_eq!(std::fs::metadata(&file).expect("written").len(), size);
        let (out, _) = run(&file);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if refused {
            assert_eq!(out.status.code(), Some(2), "{stderr}");
            assert!(stderr.contains("MAX_SCENARIO_FILE_BYTES"), "{stderr}");
        } else {
            assert_eq!(out.status.code(), Some(0), "{stderr}");
        }
    }
}
