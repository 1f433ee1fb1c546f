//! The hostile corpus of `tests/hostile/` (written by its `make.py`): every
//! file in `bad/` — bitmaps, scenarios, share links — is refused with exit
//! status 2 and one `error:` line, without a panic and within a bound on
//! its work (CPU seconds and memory, which load does not inflate as it does
//! wall time); every file in `odd/` is odd but valid, and runs.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
fn run(file: &Path) -> Output {
    bounded_run(file, None)
}

/// [`run`] under a bound on its work: at most `cpu_seconds` of CPU (the
/// kernel stops it past that with SIGXCPU) and 2 GiB of address space.
fn bounded_run(file: &Path, cpu_seconds: Option<u32>) -> Output {
    let mut cmd = match cpu_seconds {
        Some(s) => {
            let mut c = Command::new("bash");
            c.arg("-c")
                .arg(format!("ulimit -t {s} -v 2097152 && exec \"$0\" \"$@\""))
                .arg(env!("CARGO_BIN_EXE_formica"));
            c
        }
        None => Command::new(env!("CARGO_BIN_EXE_formica")),
    };
    cmd.arg("run");
    if file.extension().is_some_and(|e| e == "link") {
        cmd.arg("--url").arg(format!("@{}", file.display()));
    } else {
        cmd.arg(file);
    }
    cmd.args(["--steps", "20"]);
    cmd.output().expect("formica runs")
}

/// Whether `text` holds a character a terminal would act on (beyond the
/// line breaks that end its lines).
fn has_control(text: &str) -> bool {
    text.chars().any(|c| c.is_control() && c != '\n')
}

#[test]
fn every_bad_input_is_refused_with_one_error_line_before_any_work() {
    let bad = corpus("bad");
    assert!(bad.len() >= 30, "the corpus is there: {} files", bad.len());
    for file in &bad {
        // A guard against a refusal that first does the work (decodes a
        // huge image, runs the steps): a refusal takes milliseconds of CPU;
        // past 5 s the kernel stops the process and the status shows it.
        let out = bounded_run(file, Some(5));
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        assert_eq!(out.status.code(), Some(2), "{name:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name:?}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{name:?}: one line: {stderr}");
        assert!(lines[0].starts_with("error: "), "{name:?}: {stderr}");
        assert!(
            !has_control(&stderr),
            "{name:?}: raw control characters: {stderr:?}"
        );
    }
}

/// The links and files whose derived sizes once stalled or aborted a run
/// (issue 20, item 1): each is refused within one CPU second, naming the
/// keys that make it too large.
#[test]
fn derived_sizes_are_refused_within_a_cpu_second_naming_their_keys() {
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("hostile/bad");
    for (file, names) in [
        (
            "v3-margin-1000.link",
            &["tracking.v3_margin", "obstacles.sensor_range"][..],
        ),
        ("v3-margin-1e300.link", &["tracking.v3_margin"][..]),
        ("v3-margin-huge.toml", &["tracking.v3_margin"][..]),
        (
            "v3-grown-radius.link",
            &[
                "(robot.radius + tracking.v3_margin) / meters_per_pixel",
                "MAX_GROWN_RADIUS_PX",
            ][..],
        ),
        ("mpp-1e-300-navigation.link", &["meters_per_pixel"][..]),
        ("mpp-1e-300.toml", &["meters_per_pixel"][..]),
        ("mpp-1e305.link", &["meters_per_pixel"][..]),
        (
            "radius-1e300-navigation.link",
            &["robot.radius / meters_per_pixel", "MAX_GROWN_RADIUS_PX"][..],
        ),
        (
            "navigation-radius-1e300.toml",
            &["robot.radius / meters_per_pixel", "MAX_GROWN_RADIUS_PX"][..],
        ),
        ("radius-40px.link", &["robot.radius / meters_per_pixel"][..]),
        (
            "v3-sight-5000.link",
            &["tracking.break_links", "MAX_SIGHT_CELLS"][..],
        ),
        // Not a derived size, but the same stall: a file that says it is empty.
        (
            "world-pagemap.toml",
            &["/proc/self/pagemap", "MAX_BITMAP_FILE_BYTES"][..],
        ),
    ] {
        let out = bounded_run(&bad.join(file), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(stderr.starts_with("error: "), "{file}: {stderr}");
        for name in names {
            assert!(stderr.contains(name), "{file}: names {name}: {stderr}");
        }
    }
}

/// A name or key that would command the terminal is refused (a name) or
/// shown escaped (a key the error quotes), never printed raw.
#[test]
fn names_and_keys_that_command_the_terminal_are_never_printed_raw() {
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("hostile/bad");
    for (file, says) in [
        (
            "name-escapes.toml",
            "must not hold control characters: U+001B",
        ),
        (
            "name-newline.link",
            "must not hold control characters: U+000A",
        ),
        ("key-escapes.toml", "\\u{1b}]0;pwned\\u{7}"),
    ] {
        let out = run(&bad.join(file));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(stderr.contains(says), "{file}: {stderr}");
        assert!(!has_control(&stderr), "{file}: {stderr:?}");
        assert_eq!(stderr.lines().count(), 1, "{file}: {stderr}");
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
        let out = run(file);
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
    let out = run(&file);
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
        let out = run(&file);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if refused {
            assert_eq!(out.status.code(), Some(2), "{stderr}");
            assert!(stderr.contains("MAX_SCENARIO_FILE_BYTES"), "{stderr}");
        } else {
            assert_eq!(out.status.code(), Some(0), "{stderr}");
        }
    }
}
