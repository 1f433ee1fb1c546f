//! Where `formica` writes, as a user meets it: an output that is one of the
//! command's inputs is refused and the input is left as it was (a sweep's
//! `--out` on its scenario, `run --png` on its bitmap, `sweep plot --out` on
//! its table, an output twice); and a run that fails on the way leaves no
//! half-written file behind.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{formica, world_path};

/// A scratch folder of its own for each test, holding copies of `files` of `worlds/`.
fn folder(name: &str, files: &[&str]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("outputs")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    for f in files {
        std::fs::copy(world_path(f), dir.join(f)).expect("a copy of the world");
    }
    dir
}

fn text(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Exit status 2, one `error:` line saying `says`.
fn refused(out: &Output, says: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains(says),
        "{stderr}"
    );
}

#[test]
fn an_output_on_an_input_is_refused_and_the_input_kept() {
    let dir = folder("clash", &["test5.toml", "free-22.png"]);
    let scenario = dir.join("test5.toml");
    let bitmap = dir.join("free-22.png");
    let before = (
        std::fs::read(&scenario).expect("the scenario"),
        std::fs::read(&bitmap).expect("the bitmap"),
    );
    let sweep = |out: &Path| {
        formica(&[
            "sweep",
            text(&scenario),
            "--param",
            "seed=1,2",
            "--steps",
            "5",
            "--out",
            text(out),
        ])
    };
    refused(&sweep(&scenario), "is an input of this command");
    refused(&sweep(&bitmap), "is an input of this command");
    // By another path to the same file: `./`, and a symbolic link.
    let link = dir.join("also.toml");
    std::os::unix::fs::symlink(&scenario, &link).expect("a link");
    refused(&sweep(&dir.join(".").join("test5.toml")), "is an input");
    refused(&sweep(&link), "is an input");
    for flag in ["--png", "--json", "--csv", "--gif"] {
        let out = formica(&["run", text(&scenario), "--steps", "5", flag, text(&bitmap)]);
        refused(&out, &format!("{flag} {}: is an input", bitmap.display()));
    }
    let both = formica(&[
        "run",
        text(&scenario),
        "--steps",
        "5",
        "--json",
        text(&dir.join("m.json")),
        "--csv",
        text(&dir.join("m.json")),
    ]);
    refused(&both, "are the same file");
    // `sweep plot` onto its own table, `sweep merge` onto one of its shards.
    let table = dir.join("t.csv");
    let ok = sweep(&table);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let table_before = std::fs::read(&table).expect("the table");
    let plot = |out: &Path| {
        formica(&[
            "sweep",
            "plot",
            text(&table),
            "--x",
            "seed",
            "--y",
            "runs",
            "--metric",
            "final_energy",
            "--out",
            text(out),
        ])
    };
    refused(&plot(&table), "is an input");
    let merge = formica(&["sweep", "merge", text(&table), "--out", text(&table)]);
    refused(&merge, "is an input");
    assert_eq!(std::fs::read(&table).expect("the table"), table_before);
    assert_eq!(
        (
            std::fs::read(&scenario).expect("the scenario"),
            std::fs::read(&bitmap).expect("the bitmap")
        ),
        before,
        "the inputs are as they were"
    );
}

/// A run that stops on an error leaves no temporary file beside its
/// outputs, and what it finished is whole.
#[test]
fn a_failed_write_keeps_the_old_file_and_leaves_no_part() {
    let dir = folder("whole", &["test5.toml", "free-22.png"]);
    let scenario = dir.join("test5.toml");
    let gif = dir.join("run.gif");
    std::fs::write(&gif, b"the old GIF").expect("an old file");
    // The run fails after the GIF has begun: the scenario's steps are fine,
    // but --csv cannot be written (a folder stands in its place).
    std::fs::create_dir_all(dir.join("taken.csv")).expect("a folder");
    let out = formica(&[
        "run",
        text(&scenario),
        "--steps",
        "20",
        "--gif",
        text(&gif),
        "--csv",
        text(&dir.join("taken.csv")),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let parts: Vec<String> = std::fs::read_dir(&dir)
        .expect("the folder")
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".formica-"))
        .collect();
    assert!(parts.is_empty(), "temporary files left: {parts:?}");
    // The GIF was complete before --csv failed, so it is in place, whole.
    let written = std::fs::read(&gif).expect("the GIF");
    assert!(
        written.starts_with(b"GIF89a") && written.ends_with(b";"),
        "a whole GIF"
    );
}
