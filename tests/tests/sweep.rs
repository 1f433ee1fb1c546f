//! `formica sweep` as a user runs it: real tables on disk, compared with
//! `formica run` of the same settings, across `--jobs`, shards, merges,
//! `--resume`, Ctrl-C, the Slurm scripts run by hand, and the heat map.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{assert_refused, formica, ok, read, rows, run_slurm_array, stderr, world_path};

/// A fresh path in the sweep tests' scratch folder (an older file removed).
fn scratch(name: &str) -> PathBuf {
    let path = common::scratch_in("sweep", name);
    let _ = std::fs::remove_file(&path);
    path
}

/// Starts `formica args` writing its table to `table`, waits until the table
/// has `lines` lines, sends `signal` and returns what the process said.
fn signalled(args: &[String], table: &Path, lines: usize, signal: &str) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_formica"))
        .args(args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("formica starts");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(table).map_or(0, |t| t.lines().count()) < lines {
        assert!(
            started.elapsed().as_secs() < 120,
            "{lines} lines within two minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    child.wait_with_output().expect("formica ends")
}

/// A small study of Test 5 (22 robots with random forces): 2 × 2 points ×
/// 2 seeds, 300 steps a run.
fn test5(extra: &[&str]) -> Vec<String> {
    test5_steps("300", extra)
}

/// [`test5`] with `steps` steps a run (another study).
fn test5_steps(steps: &str, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "sweep",
        world_path("test5.toml").to_str().expect("utf-8 path"),
        "--param",
        "potential.leader.xi=2:5:2",
        "--param",
        "noise.force.1=1,3",
        "--seeds",
        "2",
        "--steps",
        steps,
    ]
    .map(String::from)
    .to_vec();
    args.extend(extra.iter().map(|&s| s.to_owned()));
    args
}

/// Four runs of Test 5 long enough (10⁵ steps, about a second each) to be
/// stopped in the middle.
fn slow_study(extra: &[&str]) -> Vec<String> {
    one_axis("test5.toml", "potential.leader.xi=1:5:4", "100000", extra)
}

/// `formica sweep` of `world` along one `--param`, `steps` steps a run.
fn one_axis(world: &str, param: &str, steps: &str, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "sweep",
        world_path(world).to_str().expect("utf-8"),
        "--param",
        param,
        "--steps",
        steps,
    ]
    .map(String::from)
    .to_vec();
    a.extend(extra.iter().map(|&s| s.to_owned()));
    a
}

fn sweep(args: &[String]) -> Output {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    formica(&args)
}

#[test]
fn every_row_is_the_single_run_with_the_same_settings() {
    let table = ok(&sweep(&test5(&["--jobs", "2"])));
    let rows = rows(&table);
    let header = &rows[0];
    assert_eq!(rows.len(), 9, "8 runs: {table}");
    assert_eq!(
        &header[..6],
        [
            "run",
            "runs",
            "study",
            "potential.leader.xi",
            "noise.force.1",
            "seed"
        ]
    );
    assert_eq!(header.last().map(String::as_str), Some("error"));
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    // The seeds vary fastest, the first --param slowest.
    let seeds: Vec<&str> = rows[1..].iter().map(|r| r[col("seed")].as_str()).collect();
    assert_eq!(seeds, ["5", "6", "5", "6", "5", "6", "5", "6"]);
    let xis: Vec<&str> = rows[1..].iter().map(|r| r[3].as_str()).collect();
    assert_eq!(
        xis,
        ["2.0", "2.0", "2.0", "2.0", "5.0", "5.0", "5.0", "5.0"]
    );
    let hashes: std::collections::BTreeSet<&str> = rows[1..]
        .iter()
        .map(|r| r[col("trajectory_hash")].as_str())
        .collect();
    assert_eq!(hashes.len(), 8, "every run differs (the seeds too)");
    for row in [&rows[1], &rows[4], &rows[8]] {
        let json = scratch(&format!("run-{}.json", row[0]));
        let out = formica(&[
            "run",
            world_path("test5.toml").to_str().expect("utf-8 path"),
            "--set",
            &format!("potential.leader.xi={}", row[3]),
            "--set",
            &format!("noise.force.1={}", row[4]),
            "--seed",
            &row[5],
            "--steps",
            "300",
            "--json",
            json.to_str().expect("utf-8 path"),
        ]);
        ok(&out);
        let metrics: serde_json::Value = serde_json::from_str(&read(&json)).expect("metrics JSON");
        let object = metrics.as_object().expect("an object");
        assert_eq!(
            header[6..header.len() - 1].len(),
            object.len(),
            "every metric is a column"
        );
        for (name, value) in object {
            let cell = &row[col(name)];
            match value {
                serde_json::Value::Null => assert_eq!(cell, "", "{name}"),
                serde_json::Value::String(s) => assert_eq!(cell, s, "{name}"),
                v => {
                    let want = v.as_f64().expect("a number");
                    let got: f64 = cell.parse().expect("a number cell");
                    assert_eq!(got.to_bits(), want.to_bits(), "{name} of run {}", row[0]);
                }
            }
        }
        assert_eq!(row[col("error")], "");
    }
}

#[test]
fn the_table_is_the_same_bits_whatever_jobs() {
    let one = ok(&sweep(&test5(&["--jobs", "1"])));
    let three = ok(&sweep(&test5(&["--jobs", "3"])));
    assert_eq!(one, three);
    let runs: Vec<String> = rows(&one)[1..].iter().map(|r| r[0].clone()).collect();
    assert_eq!(runs, ["0", "1", "2", "3", "4", "5", "6", "7"]);
}

/// Runs that step on several threads give the rows of one thread: the
/// 10 000-robot swarm, past the size where the step splits into blocks
/// and bands. The Slurm task then asks for the CPUs of all of them.
#[test]
fn the_table_is_the_same_bits_whatever_threads_each_run_steps_on() {
    let study = |extra: &[&str]| one_axis("swarm.toml", "robot.kappa=1,3", "6", extra);
    let one = ok(&sweep(&study(&["--jobs", "1"])));
    assert_eq!(rows(&one).len(), 3, "a header and two runs: {one}");
    for extra in [
        &["--threads", "2"][..],
        &["--threads", "3", "--jobs", "2"][..],
    ] {
        assert_eq!(ok(&sweep(&study(extra))), one, "{extra:?}");
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep/slurm-threads");
    let _ = std::fs::remove_dir_all(&dir);
    let dir_arg = dir.to_str().expect("utf-8");
    ok(&sweep(&study(&[
        "--slurm",
        dir_arg,
        "--tasks",
        "2",
        "--jobs",
        "3",
        "--threads",
        "2",
    ])));
    let array = read(&dir.join("sweep.sbatch"));
    assert!(array.contains("#SBATCH --cpus-per-task=6"), "{array}");
    assert!(array.contains("--threads 2"), "{array}");
    run_slurm_array(&dir, "sweep.sbatch", 2);
    assert_eq!(read(&dir.join("sweep.csv")), one);
}

#[test]
fn shards_merge_into_the_whole_and_a_missing_one_is_named() {
    let whole = ok(&sweep(&test5(&[])));
    let mut shards = Vec::new();
    for k in 0..3 {
        let path = scratch(&format!("shard-{k}.csv"));
        let out = sweep(&test5(&[
            "--shard",
            &format!("{k}/3"),
            "--out",
            path.to_str().expect("utf-8"),
        ]));
        ok(&out);
        let runs: Vec<u64> = rows(&read(&path))[1..]
            .iter()
            .map(|r| r[0].parse().expect("run"))
            .collect();
        assert!(
            runs.iter().all(|r| r % 3 == k),
            "shard {k} holds runs {runs:?}"
        );
        shards.push(path);
    }
    let merged = scratch("merged.csv");
    let mut args = vec!["sweep", "merge", "--out", merged.to_str().expect("utf-8")];
    args.extend(shards.iter().rev().map(|p| p.to_str().expect("utf-8")));
    let out = formica(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("all 8 runs"), "{}", stderr(&out));
    assert_eq!(
        read(&merged),
        whole,
        "the merge is the local run, row for row"
    );

    let partial = scratch("partial.csv");
    let out = formica(&[
        "sweep",
        "merge",
        "--out",
        partial.to_str().expect("utf-8"),
        shards[0].to_str().expect("utf-8"),
        shards[2].to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("missing 3: 1, 4, 7"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        rows(&read(&partial)).len(),
        6,
        "the rows there are are kept"
    );

    // A shard of another study is refused.
    let other = scratch("other.csv");
    ok(&formica(&[
        "sweep",
        world_path("test5.toml").to_str().expect("utf-8"),
        "--param",
        "potential.leader.xi=2:5:2",
        "--steps",
        "10",
        "--out",
        other.to_str().expect("utf-8"),
    ]));
    let out = formica(&[
        "sweep",
        "merge",
        "--out",
        scratch("mixed.csv").to_str().expect("utf-8"),
        shards[0].to_str().expect("utf-8"),
        other.to_str().expect("utf-8"),
    ]);
    assert_refused(&out, "not the same study");
}

#[test]
fn resume_runs_only_the_rows_missing() {
    let whole = ok(&sweep(&test5(&[])));
    let path = scratch("resume.csv");
    // Keep the header and runs 0, 1 and 5, as a stopped sweep would have left them.
    let kept: Vec<&str> = whole
        .lines()
        .enumerate()
        .filter(|(i, _)| [0, 1, 2, 6].contains(i))
        .map(|(_, l)| l)
        .collect();
    std::fs::write(&path, kept.join("\n") + "\n").expect("write");
    let out = sweep(&test5(&[
        "--out",
        path.to_str().expect("utf-8"),
        "--resume",
    ]));
    ok(&out);
    assert!(stderr(&out).starts_with("5 runs"), "{}", stderr(&out));
    assert_eq!(read(&path), whole);
    let out = sweep(&test5(&[
        "--out",
        path.to_str().expect("utf-8"),
        "--resume",
    ]));
    assert!(
        stderr(&out).starts_with("0 runs"),
        "nothing left: {}",
        stderr(&out)
    );

    // A table of another study is not resumed into.
    let out = sweep(&test5_steps(
        "301",
        &["--out", path.to_str().expect("utf-8"), "--resume"],
    ));
    assert_refused(&out, "holds rows of study");
    assert_eq!(read(&path), whole, "and it is left as it was");
}

#[test]
fn ctrl_c_stops_cleanly_keeping_the_finished_rows() {
    let args = slow_study;
    let path = scratch("interrupted.csv");
    let out_arg = ["--out", path.to_str().expect("utf-8")];
    // Ctrl-C once the first row is in.
    let out = signalled(
        &args(&[out_arg[0], out_arg[1], "--jobs", "1"]),
        &path,
        2,
        "-INT",
    );
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    let partial = read(&path);
    let kept = rows(&partial).len() - 1;
    assert!((1..4).contains(&kept), "{kept} rows kept");
    let resumed = ok(&sweep(&args(&[out_arg[0], out_arg[1], "--resume"])));
    assert_eq!(resumed, "");
    let whole = ok(&sweep(&args(&["--jobs", "2"])));
    assert_eq!(
        read(&path),
        whole,
        "the kept rows and the resumed ones are the whole study"
    );
    assert!(
        whole.starts_with(&partial),
        "the kept rows were the first, whole"
    );
}

#[test]
fn sigterm_stops_like_ctrl_c() {
    let path = scratch("terminated.csv");
    let args: Vec<String> = [
        "sweep",
        world_path("test5.toml").to_str().expect("utf-8"),
        "--param",
        "potential.leader.xi=1:5:2",
        "--steps",
        "1000000",
        "--jobs",
        "1",
        "--out",
        path.to_str().expect("utf-8"),
    ]
    .map(String::from)
    .to_vec();
    // The header is written once the handler is in place.
    let out = signalled(&args, &path, 1, "-TERM");
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("interrupted: 0 of 2 rows"),
        "{}",
        stderr(&out)
    );
    assert_eq!(rows(&read(&path)).len(), 1, "the header, whole");
}

#[test]
fn a_point_that_is_not_a_scenario_is_a_row_with_its_error() {
    let out = formica(&[
        "sweep",
        world_path("test1.toml").to_str().expect("utf-8"),
        "--param",
        "potential.vehicle.d1=4,6",
        "--steps",
        "50",
    ]);
    let table = ok(&out);
    let rows = rows(&table);
    let error = rows[1].last().expect("error cell");
    assert!(
        error.contains("potential.vehicle.d1") && error.contains("above d0"),
        "{error}"
    );
    assert_eq!(rows[1][7], "", "no metrics for it");
    assert_eq!(rows[2].last().map(String::as_str), Some(""), "d1 = 6 runs");
}

#[test]
fn bad_sweeps_are_refused_naming_what_is_wrong() {
    let t = world_path("test5.toml");
    let t = t.to_str().expect("utf-8");
    for (args, says) in [
        (
            vec!["--param", "potential.leader.xii=1,2"],
            "unknown key `potential.leader.xii`",
        ),
        (vec!["--param", "potential.leader.xi=1:2"], "A:B:COUNT"),
        (vec!["--param", "tracking.mode=v1,v7"], "tracking.mode"),
        (
            vec!["--param", "seed=1,2", "--seeds", "3"],
            "give one of them",
        ),
        (
            vec!["--param", "dt=0.01,0.02", "--param", "dt=0.03"],
            "swept twice",
        ),
        (vec!["--shard", "3/3"], "K from 0 to N−1"),
        (vec!["--jobs", "0"], "--jobs 0"),
        (vec!["--threads", "0"], "--threads 0"),
        (vec!["--seeds", "2000000"], "MAX_SWEEP_RUNS"),
        (
            vec![
                "--param",
                "dt=0.001:0.01:1000",
                "--param",
                "robot.kappa=0:4:1001",
            ],
            "MAX_SWEEP_RUNS",
        ),
        (vec!["--steps", "2000000"], "MAX_STEPS"),
        (
            vec!["--steps", "10", "--param", "steps=5,6"],
            "give one of them",
        ),
        (
            vec![
                "--param",
                "noise.force.1=1,2",
                "--param",
                "noise.force.01=3",
            ],
            "swept twice",
        ),
    ] {
        let mut all = vec!["sweep", t];
        all.extend(args.iter());
        let out = formica(&all);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.starts_with("error: ") && e.contains(says),
            "{args:?}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(out.stdout.is_empty(), "{args:?}: no table");
    }
    // A bad key through `formica run --set` reads the same.
    let out = formica(&["run", t, "--set", "potential.leader.xii=1"]);
    assert_refused(&out, "--set potential.leader.xii=1: unknown key");
}

#[test]
fn the_slurm_scripts_run_by_hand_give_the_local_table() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep/slurm");
    let _ = std::fs::remove_dir_all(&dir);
    let out = sweep(&test5(&[
        "--slurm",
        dir.to_str().expect("utf-8"),
        "--tasks",
        "3",
    ]));
    ok(&out);
    let array = read(&dir.join("sweep.sbatch"));
    assert!(array.contains("#SBATCH --array=0-2"), "{array}");
    assert!(
        array.contains("SLURM_ARRAY_TASK_ID") && array.contains("/3\""),
        "{array}"
    );
    run_slurm_array(&dir, "sweep.sbatch", 3);
    assert_eq!(read(&dir.join("sweep.csv")), ok(&sweep(&test5(&[]))));
    // Outside an array, the task says what it needs.
    let out = Command::new("bash")
        .arg(dir.join("sweep.sbatch"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("bash runs");
    assert!(!out.status.success());
    assert!(stderr(&out).contains("Slurm job array"), "{}", stderr(&out));
}

#[test]
fn plot_draws_the_heat_map_with_its_scale_and_mark() {
    let table = scratch("plot.csv");
    ok(&sweep(&test5(&["--out", table.to_str().expect("utf-8")])));
    let png = scratch("plot.png");
    // `formica sweep plot` of the table over ξ × the noise, with `extra`.
    let plot = |extra: &[&str]| {
        let mut all = vec![
            "sweep",
            "plot",
            table.to_str().expect("utf-8"),
            "--x",
            "potential.leader.xi",
            "--y",
            "noise.force.1",
            "--out",
            png.to_str().expect("utf-8"),
        ];
        all.extend(extra);
        formica(&all)
    };
    let out = plot(&[
        "--metric",
        "final_energy",
        "--mark",
        "3.5,3",
        "--mark-label",
        "here",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("2 × 2 cells, up to 2 runs each"),
        "{}",
        stderr(&out)
    );
    let img = image::open(&png).expect("a PNG").to_rgb8();
    let count = |rgb: [u8; 3]| {
        img.pixels()
            .filter(|p| p.0.iter().zip(rgb).all(|(a, b)| a.abs_diff(b) < 12))
            .count()
    };
    // Viridis' two ends fill the lowest and the highest cell; the mark is red.
    assert!(count([68, 1, 84]) > 10_000, "the lowest cell");
    assert!(count([253, 231, 37]) > 10_000, "the highest cell");
    assert!(count([255, 0, 0]) > 50, "the mark");
    // A scenario's own point: Test 5's ξ = 5 and noise up to 3 N, a corner of the grid.
    let t5 = world_path("test5.toml");
    let out = plot(&[
        "--metric",
        "final_energy",
        "--mark",
        t5.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for (args, says) in [
        (vec!["--metric", "nope"], "no column `nope`"),
        (vec!["--metric", "scenario"], "not a number"),
        (
            vec!["--metric", "final_energy", "--mark", "9,9"],
            "outside the study",
        ),
    ] {
        let out = plot(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn rows_come_in_run_order_when_later_runs_finish_first() {
    // Run 0 is long, the three after it short: on two threads they finish first.
    let t = world_path("test5.toml");
    let args = [
        "sweep",
        t.to_str().expect("utf-8"),
        "--param",
        "steps=3000,2,3,4",
        "--jobs",
        "2",
    ];
    let table = ok(&formica(&args));
    let runs: Vec<String> = rows(&table)[1..].iter().map(|r| r[0].clone()).collect();
    assert_eq!(runs, ["0", "1", "2", "3"]);
}

#[test]
fn the_study_fingerprint_follows_the_scenario_the_bitmap_and_the_values() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep/fingerprint");
    std::fs::create_dir_all(&dir).expect("dir");
    let toml = std::fs::read_to_string(world_path("test5.toml")).expect("test5");
    std::fs::copy(world_path("free-22.png"), dir.join("free-22.png")).expect("bitmap");
    let id = |scenario: &str, spec: &str| {
        let path = dir.join("s.toml");
        std::fs::write(&path, scenario).expect("write");
        let out = formica(&[
            "sweep",
            path.to_str().expect("utf-8"),
            "--param",
            spec,
            "--steps",
            "1",
        ]);
        rows(&ok(&out))[1][2].clone()
    };
    let base = id(&toml, "potential.leader.xi=2,5");
    assert_eq!(id(&toml, "potential.leader.xi=2,5"), base, "the same study");
    assert_ne!(id(&toml, "potential.leader.xi=2,6"), base, "another value");
    assert_ne!(id(&toml, "potential.leader.d0=2,5"), base, "another key");
    let kappa = toml.replace("[potential]", "[robot]\nkappa = 3.0\n[potential]");
    assert_ne!(
        id(&kappa, "potential.leader.xi=2,5"),
        base,
        "another scenario file"
    );
    // One pixel of the bitmap painted black, far from every body.
    let mut img = image::open(dir.join("free-22.png"))
        .expect("png")
        .to_rgba8();
    img.put_pixel(0, 0, image::Rgba([0, 0, 0, 255]));
    img.save(dir.join("free-22.png")).expect("save");
    assert_ne!(id(&toml, "potential.leader.xi=2,5"), base, "another bitmap");
}

#[test]
fn a_killed_resume_keeps_every_row_it_had() {
    let path = scratch("killed.csv");
    let study = slow_study;
    let out_arg = path.to_str().expect("utf-8");
    // A first session stopped after one row, a second one killed outright
    // (no handler runs) after one more: both rows are there.
    let out = signalled(&study(&["--out", out_arg, "--jobs", "1"]), &path, 2, "-INT");
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let first = read(&path);
    let before = first.lines().count();
    let resumed = study(&["--out", out_arg, "--jobs", "1", "--resume"]);
    let out = signalled(&resumed, &path, before + 1, "-KILL");
    assert_eq!(out.status.code(), None, "killed by the signal");
    let after = read(&path);
    assert!(
        after.starts_with(&first),
        "the first session's rows are kept"
    );
    assert_eq!(
        after.lines().count(),
        before + 1,
        "and the one the killed session added"
    );
    // A torn last line, as a kill in the middle of a write leaves it.
    let mut text = read(&path);
    text.push_str("3,4,");
    std::fs::write(&path, text).expect("write");
    ok(&sweep(&study(&[
        "--out", out_arg, "--jobs", "2", "--resume",
    ])));
    assert_eq!(read(&path), ok(&sweep(&study(&["--jobs", "2"]))));
}

#[test]
fn resuming_one_shard_keeps_the_other_shards_rows() {
    let path = scratch("two-shards.csv");
    let out_arg = path.to_str().expect("utf-8");
    let whole = ok(&sweep(&test5(&[])));
    ok(&sweep(&test5(&["--shard", "1/2", "--out", out_arg])));
    ok(&sweep(&test5(&[
        "--shard", "0/2", "--out", out_arg, "--resume",
    ])));
    assert_eq!(read(&path), whole, "both shards' rows, in run order");
}

#[test]
fn merging_tables_without_rows_is_not_a_success() {
    let empty = scratch("empty.csv");
    let out = signalled(
        &test5_steps(
            "1000000",
            &["--out", empty.to_str().expect("utf-8"), "--jobs", "1"],
        ),
        &empty,
        1,
        "-INT",
    );
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let merged = scratch("merged-empty.csv");
    let out = formica(&[
        "sweep",
        "merge",
        "--out",
        merged.to_str().expect("utf-8"),
        empty.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("no rows"), "{}", stderr(&out));
}

/// `formica sweep plot` of a table of `rows` (metric `m` over `a` × `b`), as an image.
fn plot_rows(name: &str, rows: &[&str]) -> image::RgbImage {
    let table = scratch(&format!("{name}.csv"));
    std::fs::write(&table, rows.join("\n") + "\n").expect("a table");
    let png = scratch(&format!("{name}.png"));
    let out = formica(&[
        "sweep",
        "plot",
        table.to_str().expect("utf-8"),
        "--x",
        "a",
        "--y",
        "b",
        "--metric",
        "m",
        "--out",
        png.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    image::open(&png).expect("a PNG").to_rgb8()
}

/// Pixels of `img` within 12 of `rgb` in each channel.
fn pixels_near(img: &image::RgbImage, rgb: [u8; 3]) -> usize {
    img.pixels()
        .filter(|p| p.0.iter().zip(rgb).all(|(a, b)| a.abs_diff(b) < 12))
        .count()
}

/// Cells that are NaN or infinite, or values that span more than an `f64`,
/// are drawn, not a panic: the non-finite cells crossed as "no value" with
/// their legend entry, the finite ones in viridis from end to end.
#[test]
fn plot_draws_non_finite_cells_as_no_value_and_any_finite_span() {
    let img = plot_rows(
        "non-finite",
        &[
            "run,runs,study,a,b,m",
            "0,6,s,1,x,NaN",
            "1,6,s,2,x,inf",
            "2,6,s,3,x,-inf",
            "3,6,s,1,y,1.7e308",
            "4,6,s,2,y,-1.7e308",
            "5,6,s,3,y,",
        ],
    );
    let low = pixels_near(&img, [68, 1, 84]);
    assert!(
        low > 10_000,
        "the least finite value, viridis' low end: {low}"
    );
    let high = pixels_near(&img, [253, 231, 37]);
    assert!(high > 10_000, "the most, viridis' high end: {high}");
    let crossed = pixels_near(&img, [178, 34, 34]);
    assert!(
        crossed > 1_000,
        "three cells and the legend crossed: {crossed}"
    );
    let grey = pixels_near(&img, [200, 200, 200]);
    assert!(grey > 10_000, "the cell not run, grey: {grey}");
    // The mean of values whose sum overflows is still finite.
    let img = plot_rows(
        "huge-mean",
        &[
            "run,runs,study,a,b,m",
            "0,3,s,1,x,1.7e308",
            "1,3,s,1,x,1.7e308",
            "2,3,s,2,x,0",
        ],
    );
    assert_eq!(
        pixels_near(&img, [178, 34, 34]),
        0,
        "no cell without a value"
    );
}

/// A grid over the bound is refused from the specs' counts alone, before a
/// value is parsed: within one CPU second (the kernel stops it past that),
/// however many values the axes list.
#[test]
fn an_oversized_grid_is_refused_before_its_values_are_read() {
    let t = world_path("test5.toml");
    let masses: Vec<String> = (1..=11).map(|m| m.to_string()).collect();
    // As long a list as one argument may be (128 KiB), and a hundred more values.
    let list: Vec<String> = (1..=15_000).map(|k| k.to_string()).collect();
    let hundred: Vec<String> = (1..=100).map(|m| m.to_string()).collect();
    for axes in [
        vec![
            "leader.speed=1:2:100000".to_owned(),
            format!("robot.mass={}", masses.join(",")),
        ],
        vec![
            "leader.speed=1:2:1000000".to_owned(),
            "robot.mass=1,2".to_owned(),
        ],
        vec![
            format!("leader.speed={}", list.join(",")),
            format!("robot.mass={}", hundred.join(",")),
        ],
    ] {
        let mut cmd = Command::new("bash");
        cmd.arg("-c")
            .arg("ulimit -t 1 && exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_formica"))
            .arg("sweep")
            .arg(&t);
        for a in &axes {
            cmd.arg("--param").arg(a);
        }
        let out = cmd.output().expect("formica runs");
        assert_refused(&out, "the grid: ");
        assert!(stderr(&out).contains("MAX_SWEEP_RUNS"), "{}", stderr(&out));
    }
}
