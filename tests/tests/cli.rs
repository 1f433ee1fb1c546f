//! The `formica` command as a user meets it: real files in, real files out,
//! and bad input answered with status 2 and one `error:` line naming the file.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{formica, world_path};

fn scratch(name: &str) -> PathBuf {
    common::scratch_in("cli", name)
}

fn assert_bad_input(out: &Output, names: &str, says: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "status for {names}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(lines[0].contains(names), "names {names}: {stderr}");
    assert!(lines[0].contains(says), "says {says}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn run_writes_metrics_figure_and_trajectory() {
    let (json, png, csv) = (scratch("t8.json"), scratch("t8.png"), scratch("t8.csv"));
    let scenario = world_path("test8.toml");
    let out = formica(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--steps",
        "300",
        "--json",
        json.to_str().expect("utf-8"),
        "--png",
        png.to_str().expect("utf-8"),
        "--csv",
        csv.to_str().expect("utf-8"),
        "--rays",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("test8: 4 robots, 300 steps"));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json written"))
            .expect("valid JSON");
    for key in [
        "scenario",
        "steps",
        "time_s",
        "robots",
        "reached_goal",
        "robot_collisions",
        "obstacle_collisions",
        "min_separation_m",
        "min_obstacle_clearance_m",
        "final_energy",
        "trajectory_hash",
    ] {
        assert!(m.get(key).is_some(), "metrics key {key}: {m}");
    }
    assert_eq!(m["steps"], 300);
    assert_eq!(m["robots"], 4);
    assert_eq!(m["trajectory_hash"].as_str().map(str::len), Some(16));
    let img = image::open(&png).expect("a PNG").to_rgba8();
    assert!(
        img.pixels()
            .any(|p| p.0[0] > 200 && p.0[1] < 60 && p.0[2] < 60),
        "a red leader is drawn"
    );
    assert!(
        img.pixels().any(|p| p.0[1] > 150 && p.0[0] < 60),
        "green robots are drawn"
    );
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,robot,x,y,heading"));
    assert_eq!(text.lines().count(), 1 + 301 * 5, "301 frames of 5 bodies");
}

#[test]
fn overrides_change_the_run_and_a_bare_bitmap_is_a_scenario() {
    let scenario = world_path("test5.toml");
    let s = scenario.to_str().expect("utf-8");
    let hash = |args: &[&str]| {
        let out = formica(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout)
            .rsplit(' ')
            .next()
            .unwrap_or_default()
            .trim()
            .to_string()
    };
    assert_eq!(
        hash(&["run", s, "--steps", "100"]),
        hash(&["run", s, "--steps", "100"])
    );
    assert_ne!(
        hash(&["run", s, "--steps", "100"]),
        hash(&["run", s, "--steps", "100", "--seed", "99"])
    );
    let trap = world_path("test8-trap.toml");
    let t = trap.to_str().expect("utf-8");
    assert_ne!(
        hash(&["run", t, "--steps", "3000"]),
        hash(&["run", t, "--steps", "3000", "--tracking", "v2"])
    );
    let bmp = world_path("field.png");
    let out = formica(&["run", bmp.to_str().expect("utf-8"), "--steps", "50"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("field: 4 robots"));
    // The same world saved as BMP runs the same.
    let bmp_path = scratch("field.bmp");
    image::open(world_path("field.png"))
        .expect("png")
        .save(&bmp_path)
        .expect("bmp");
    let out = formica(&["run", bmp_path.to_str().expect("utf-8"), "--steps", "50"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("field: 4 robots"));
    let png_hash = hash(&["run", bmp.to_str().expect("utf-8"), "--steps", "50"]);
    assert_eq!(
        hash(&["run", bmp_path.to_str().expect("utf-8"), "--steps", "50"]),
        png_hash,
        "BMP and PNG are the same world"
    );
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = scratch(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

fn png_of(w: u32, h: u32, paint: &[((u32, u32), [u8; 3])]) -> Vec<u8> {
    let mut img = image::RgbaImage::from_pixel(w, h, image::Rgba([255, 255, 255, 255]));
    for &((x, y), [r, g, b]) in paint {
        img.put_pixel(x, y, image::Rgba([r, g, b, 255]));
    }
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("encode");
    out.into_inner()
}

fn run_path(p: &Path) -> Output {
    formica(&["run", p.to_str().expect("utf-8"), "--steps", "10"])
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_file() {
    let missing = scratch("nope.toml");
    assert_bad_input(&run_path(&missing), "nope.toml", "cannot read");
    let broken = write("broken.png", b"\x89PNG\r\n\x1a\n not really a png");
    assert_bad_input(&run_path(&broken), "broken.png", "broken image");
    let text = write("text.png", b"hello");
    assert_bad_input(&run_path(&text), "text.png", "not a PNG or BMP");
    let no_leader = write("no-leader.png", &png_of(20, 20, &[((5, 5), [0, 255, 0])]));
    assert_bad_input(&run_path(&no_leader), "no-leader.png", "no leader");
    let inside = write(
        "inside.png",
        &png_of(
            20,
            20,
            &[
                ((2, 2), [255, 0, 0]),
                ((10, 10), [0, 255, 0]),
                ((11, 10), [0, 0, 0]),
            ],
        ),
    );
    assert_bad_input(&run_path(&inside), "inside.png", "inside an obstacle");
    let bad_toml = write("bad.toml", b"name = \"x\"\n[robot\nradius = 1\n");
    assert_bad_input(&run_path(&bad_toml), "bad.toml:2", "");
    let unknown = write(
        "unknown.toml",
        b"world = \"no-leader.png\"\n[leader]\nspeed = 1.0\nturbo = true\n",
    );
    assert_bad_input(&run_path(&unknown), "unknown.toml:4", "turbo");
    let wrong = write(
        "wrong.toml",
        b"world = \"x.png\"\n[obstacles]\neta = \"strong\"\n",
    );
    assert_bad_input(&run_path(&wrong), "wrong.toml:3", "obstacles.eta");
    let no_world = write("noworld.toml", b"name = \"x\"\n");
    assert_bad_input(&run_path(&no_world), "noworld.toml", "world");
    let txt = write("scenario.txt", b"");
    assert_bad_input(&run_path(&txt), "scenario.txt", "expected a .toml");
}

#[test]
fn a_share_link_replays_natively_to_the_same_hash() {
    use formica_core::bitmap::{ClassMap, Palette};
    use formica_core::session::Session;
    let s = common::scenario("test8.toml");
    let bytes = std::fs::read(&s.bitmap_path).expect("bitmap");
    let (w, h, rgba) = formica_core::scenario::decode_bitmap(&bytes).expect("decodes");
    let map = ClassMap::from_rgba(w, h, &rgba, &Palette::new(vec![])).expect("map");
    let mut session = Session::new(s.config.clone(), map).expect("builds");
    for step in 0..400u32 {
        if step % 100 == 0 {
            session.drive(formica_core::DVec2::new(1.0, f64::from(step) / 400.0));
        }
        session.step().expect("steps");
    }
    let link = format!(
        "http://127.0.0.1:8000/#s={}",
        formica_core::share::encode(&session.shared())
    );
    let json = scratch("url.json");
    let out = formica(&[
        "run",
        "--url",
        &link,
        "--json",
        json.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("JSON");
    assert_eq!(m["steps"], 400);
    assert_eq!(
        m["trajectory_hash"].as_str(),
        Some(format!("{:016x}", session.hash()).as_str())
    );
    let bad = formica(&["run", "--url", "http://127.0.0.1:8000/#s=AQ-not-a-link"]);
    assert_bad_input(&bad, "--url", "link");
}

/// Issue 20: a link whose world was painted — before the first step and
/// while running — replays natively to the page's world hash as well as its
/// trajectory hash, and checks both against the hashes the page put in it.
#[test]
fn a_painted_link_replays_natively_to_the_same_world_hash_and_checks_it() {
    use formica_core::bitmap::{ClassMap, Palette};
    use formica_core::session::Session;
    let s = common::scenario("test8.toml");
    let bytes = std::fs::read(&s.bitmap_path).expect("bitmap");
    let (w, h, rgba) = formica_core::scenario::decode_bitmap(&bytes).expect("decodes");
    let map = ClassMap::from_rgba(w, h, &rgba, &Palette::new(vec![])).expect("map");
    let mut session = Session::new(s.config.clone(), map).expect("builds");
    let bare = session.world_hash();
    session.paint(250.0, 60.0, 20.0, true); // paused at step 0
    for step in 0..300u32 {
        if step == 120 {
            session.paint(550.0, 450.0, 20.0, true); // while running
        }
        if step == 200 {
            session.drive(formica_core::DVec2::new(0.0, 1.0));
        }
        session.step().expect("steps");
    }
    let (hash, world) = (session.hash(), session.world_hash());
    assert_ne!(world, bare);
    let link = format!(
        "http://127.0.0.1:8000/#s={}&h={hash:016x}&w={world:016x}&o=links",
        formica_core::share::encode(&session.shared())
    );
    let run = |link: &str| {
        let out = formica(&["run", "--url", link]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).expect("utf-8")
    };
    let said = run(&link);
    assert!(
        said.contains(&format!("trajectory hash {hash:016x}")),
        "{said}"
    );
    assert!(said.contains(&format!("world hash {world:016x}")), "{said}");
    assert!(said.contains("link check: both match the link's"), "{said}");
    let other = link.replace(&format!("&w={world:016x}"), "&w=0123456789abcdef");
    let said = run(&other);
    assert!(
        said.contains("the trajectory hash matches the link's, and the world hash differs from the link's 0123456789abcdef"),
        "{said}"
    );
    let old = link.replace(&format!("&w={world:016x}"), "");
    let said = run(&old);
    assert!(
        said.contains("the trajectory hash matches the link's; the link carries no world hash"),
        "{said}"
    );
    let said = run(&format!("{link}&x=1").replace("&o=links", ""));
    assert!(said.contains("both match"), "{said}");
    let out = formica(&["run", "--url", &link, "--steps", "10"]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("--steps ran others"), "{said}");
}

#[test]
fn serve_answers_files_with_their_types_and_nothing_outside() {
    use std::io::{BufRead, BufReader, Read, Write};
    let dir = scratch("site");
    std::fs::create_dir_all(dir.join("pkg")).expect("dir");
    std::fs::write(dir.join("index.html"), "<!doctype html><title>t</title>").expect("write");
    std::fs::write(dir.join("pkg/m.wasm"), b"\0asm\x01\0\0\0").expect("write");
    /// Stops the server however the test ends, so no orphan holds the pipes.
    #[expect(
        clippy::items_after_statements,
        reason = "the guard belongs to this test alone"
    )]
    struct Server(std::process::Child);
    #[expect(
        clippy::items_after_statements,
        reason = "the guard belongs to this test alone"
    )]
    impl Drop for Server {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut server = Server(
        Command::new(env!("CARGO_BIN_EXE_formica"))
            .args([
                "serve",
                dir.to_str().expect("utf-8"),
                "--address",
                "127.0.0.1:0",
            ])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("serve starts"),
    );
    let mut line = String::new();
    BufReader::new(server.0.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("banner");
    let address = line
        .split("http://")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .expect("address")
        .to_string();
    let get = |path: &str| {
        let mut s = std::net::TcpStream::connect(&address).expect("connect");
        write!(
            s,
            "GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
        )
        .expect("send");
        let mut out = Vec::new();
        s.read_to_end(&mut out).expect("read");
        String::from_utf8_lossy(&out).into_owned()
    };
    let index = get("/");
    assert!(
        index.starts_with("HTTP/1.1 200")
            && index.contains("text/html")
            && index.contains("<title>t</title>"),
        "{index}"
    );
    let wasm = get("/pkg/m.wasm");
    assert!(
        wasm.to_ascii_lowercase()
            .contains("content-type: application/wasm"),
        "{wasm}"
    );
    assert!(get("/missing.js").starts_with("HTTP/1.1 404"));
    assert!(
        get("/../Cargo.toml").starts_with("HTTP/1.1 404"),
        "no climbing out of the folder"
    );
    drop(server);
    let missing = formica(&["serve", "/definitely/not/here"]);
    assert_bad_input(&missing, "/definitely/not/here", "not a folder");
}

/// The trajectory hash of the JSON report `formica ARGS --json FILE` writes
/// to the scratch file `file`.
fn reported_hash(args: &[&str], file: &str) -> Option<String> {
    let json = scratch(file);
    let path = json.to_string_lossy().into_owned();
    let mut args = args.to_vec();
    args.extend_from_slice(&["--json", &path]);
    let out = formica(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&json).expect("the report is written");
    let report: serde_json::Value = serde_json::from_str(&text).expect("the report is JSON");
    report["trajectory_hash"].as_str().map(String::from)
}

/// The trajectory hash `formica bench` reports for 300 robots, 2 steps and `extra`.
fn bench_hash(extra: &[&str]) -> Option<String> {
    let mut args = vec!["bench", "--robots", "300", "--steps", "2"];
    args.extend_from_slice(extra);
    reported_hash(&args, "bench-hash.json")
}

/// `formica run --threads N` is the run of one thread, hash for hash, on the
/// swarm world (its pair pass on the neighbour grid); 0 threads is refused.
#[test]
fn run_on_several_threads_is_the_same_run() {
    let world = common::world_path("swarm.toml")
        .to_string_lossy()
        .into_owned();
    let hash = |threads: &str| {
        let args = ["run", &world, "--steps", "200", "--threads", threads];
        reported_hash(&args, &format!("run-threads-{threads}.json"))
    };
    let one = hash("1");
    assert!(one.is_some());
    assert_eq!(hash("2"), one);
    assert_eq!(hash("3"), one);
    let zero = formica(&["run", &world, "--threads", "0"]);
    assert_bad_input(&zero, "--threads 0", "at least one thread");
}

/// Several thread counts in one bench: a report each, in the order asked,
/// every one the same run bit for bit — on a swarm large enough for every
/// per-robot stage to split into blocks and the pair pass into bands; a
/// count of 0 is refused by name.
#[test]
fn bench_times_every_thread_count_asked_for_with_one_hash() {
    let json = scratch("bench-threads.json");
    let path = json.to_string_lossy().into_owned();
    let out = formica(&[
        "bench",
        "--robots",
        "5000",
        "--d1",
        "3",
        "--steps",
        "3",
        "--warmup",
        "1",
        "--threads",
        "1,2,3",
        "--json",
        &path,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&json).expect("the report is written");
    let reports: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let reports = reports.as_array().expect("one report per count");
    let threads: Vec<u64> = reports
        .iter()
        .filter_map(|r| r["threads"].as_u64())
        .collect();
    assert_eq!(threads, [1, 2, 3]);
    let hashes: Vec<&str> = reports
        .iter()
        .filter_map(|r| r["trajectory_hash"].as_str())
        .collect();
    assert_eq!(hashes.len(), 3);
    assert!(hashes.iter().all(|h| *h == hashes[0]), "{hashes:?}");
    assert_eq!(reports[0]["neighbours"], "grid");
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(
        summary.contains("3 threads:") && summary.contains("the same trajectory hash"),
        "{summary}"
    );
    let zero = formica(&["bench", "--robots", "10", "--threads", "1,0"]);
    assert_bad_input(&zero, "--threads", "at least 1");
}

/// `formica bench` reports what it ran, as the issue defines the fields; its
/// timings are not checked (benchmarks, not tests).
#[test]
fn bench_reports_its_swarm_in_json() {
    let json = scratch("bench.json");
    let mut hashes = Vec::new();
    for (extra, neighbours, backend_is_baseline) in [
        (&["--d1", "5"][..], "grid", false),
        (&["--baseline"][..], "all_pairs", true),
    ] {
        let mut args = vec![
            "bench",
            "--robots",
            "300",
            "--steps",
            "2",
            "--json",
            json.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = formica(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(report["robots"], 300);
        assert_eq!(report["steps"], 2);
        assert_eq!(report["neighbours"], neighbours);
        assert_eq!(
            report["account"], "lean",
            "a bench keeps what the step needs"
        );
        assert_eq!(report["backend"] == "Baseline", backend_is_baseline);
        for key in ["steps_per_s", "ns_per_robot_step", "pairs_per_s"] {
            assert!(
                report[key].as_f64().is_some_and(|v| v > 0.0),
                "{key}: {report}"
            );
        }
        assert_eq!(
            report["stage_s"].as_array().map(Vec::len),
            Some(formica_core::step::Stage::ALL.len())
        );
        hashes.push(report["trajectory_hash"].as_str().map(String::from));
    }
    // The run's hash: 16 hex digits, the same for the same run, another
    // for another seed.
    let again = bench_hash(&["--d1", "5"]);
    assert_eq!(hashes[0], again);
    assert!(again
        .as_deref()
        .is_some_and(|h| h.len() == 16 && h.bytes().all(|b| b.is_ascii_hexdigit())));
    assert_ne!(again, bench_hash(&["--d1", "5", "--seed", "2"]));
    // The step on two threads, and with every term kept: the same run, bit for bit.
    assert_eq!(again, bench_hash(&["--d1", "5", "--threads", "2"]));
    assert_eq!(again, bench_hash(&["--d1", "5", "--account", "full"]));
}

/// `formica bench` times a script law from its file and keeps the rays it
/// reads; what it cannot run it refuses by name.
#[test]
fn bench_times_a_script_law_and_refuses_what_it_cannot_run() {
    let json = scratch("bench-law.json");
    let law = common::world_path("laws/follow.rhai");
    let out = formica(&[
        "bench",
        "--robots",
        "50",
        "--steps",
        "2",
        "--controller",
        "script",
        "--script",
        law.to_str().unwrap(),
        "--filter",
        "cbf",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        (&report["controller"], &report["filter"]),
        (&"script".into(), &"cbf".into())
    );
    let out = formica(&["bench", "--robots", "50", "--controller", "script"]);
    assert_bad_input(&out, "controller.kind", "script");
    let out = formica(&[
        "bench",
        "--robots",
        "50",
        "--controller",
        "script",
        "--script",
        "/definitely/not/here.rhai",
    ]);
    assert_bad_input(&out, "controller.script", "/definitely/not/here.rhai");
    let out = formica(&[
        "bench",
        "--robots",
        "2000001",
        "--steps",
        "1",
        "--sensors",
        "off",
    ]);
    assert_bad_input(&out, "2000001 robots", "limit of 2000000 (MAX_ROBOTS)");
    // Refused before a placement is made for each, so this is no allocation abort.
    let out = formica(&["bench", "--robots", "1000000000000", "--steps", "1"]);
    assert_bad_input(
        &out,
        "1000000000000 robots",
        "limit of 2000000 (MAX_ROBOTS)",
    );
}

/// A link whose world holds more robots than the core accepts is refused,
/// naming the limit, not an out-of-memory abort (counting stops at the limit).
#[test]
fn a_link_over_the_robot_limit_is_refused_with_its_count() {
    use formica_core::bitmap::{ClassMap, PixelClass};
    let mut map = ClassMap::new(2910, 2910).expect("size");
    map.set(2, 2, PixelClass::Leader);
    let mut robots = 0;
    for row in (6..2906).step_by(2) {
        for col in (4..2904).step_by(2) {
            map.set(col, row, PixelClass::Robot);
            robots += 1;
        }
    }
    assert!(robots > formica_core::limits::MAX_ROBOTS);
    let shared = formica_core::share::Shared {
        config: formica_core::config::Config::default(),
        map,
        resume: None,
        steps: 1,
        events: Vec::new(),
    };
    let link = format!("#s={}", formica_core::share::encode(&shared));
    let out = formica(&["run", "--url", &link]);
    assert_bad_input(
        &out,
        "more robots than the limit",
        "of 2000000 (MAX_ROBOTS)",
    );
}

#[test]
fn run_writes_an_animated_gif_in_real_time_and_bounded() {
    use image::AnimationDecoder;
    let gif = scratch("t11.gif");
    let out = formica(&[
        "run",
        world_path("test11.toml").to_str().expect("utf-8"),
        "--steps",
        "600",
        "--gif",
        gif.to_str().expect("utf-8"),
        "--gif-every",
        "20",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = std::io::BufReader::new(std::fs::File::open(&gif).expect("a GIF"));
    let frames = image::codecs::gif::GifDecoder::new(file)
        .expect("decodes")
        .into_frames()
        .collect_frames()
        .expect("frames");
    // The initial state and every 20th of 600 steps.
    assert_eq!(frames.len(), 1 + 600 / 20);
    let (ms, denom) = frames[1].delay().numer_denom_ms();
    assert_eq!(ms / denom, 200, "20 steps of 10 ms, in real time");
    let first = frames[0].buffer();
    let last = frames.last().expect("a frame").buffer();
    assert!(first.width() <= 640 && first.height() <= 640);
    let red = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| p.0[0] > 150 && p.0[1] < 100 && p.0[2] < 100)
            .count()
    };
    assert!(red(first) > 5, "the red leader is drawn");
    assert_ne!(first.as_raw(), last.as_raw(), "the formation moves");
    // More frames than the bound are refused by raising the interval.
    let out = formica(&[
        "run",
        world_path("test1.toml").to_str().expect("utf-8"),
        "--steps",
        "3000",
        "--gif",
        gif.to_str().expect("utf-8"),
        "--gif-every",
        "1",
    ]);
    assert!(out.status.success());
    let file = std::io::BufReader::new(std::fs::File::open(&gif).expect("a GIF"));
    let n = image::codecs::gif::GifDecoder::new(file)
        .expect("decodes")
        .into_frames()
        .count();
    assert!(n <= 301, "{n} frames");
    let out_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../out");
    std::fs::create_dir_all(&out_dir).expect("out/");
    last.save(out_dir.join("gif-last-frame.png"))
        .expect("a PNG to look at");
}

#[test]
fn a_gif_that_cannot_be_written_is_one_error_line() {
    let out = formica(&[
        "run",
        world_path("test1.toml").to_str().expect("utf-8"),
        "--steps",
        "10",
        "--gif",
        "/no/such/dir/run.gif",
    ]);
    assert_bad_input(&out, "/no/such/dir/run.gif", "cannot write");
}
