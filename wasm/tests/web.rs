//! The wasm exports in a real browser (`wasm-pack test --headless --chrome`):
//! presets, stepping, parameters, painting, share links, the golden
//! trajectory hash of the native determinism test, which must come out the
//! same in the browser, and the SIMD128 pair kernel against the portable one.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

use formica_core::hash::Fnv1a64;
use formica_core::pairs::Backend;
use formica_core::sim::Simulation;
use formica_core::swarm;
use formica_wasm::{Formica, Tool};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

/// `tests/tests/determinism.rs`: test1.toml, 2000 steps.
const GOLDEN_TEST1: &str = "4e8394f6c4bedd09";
/// `tests/tests/determinism.rs`: test11.toml, 3000 steps.
const GOLDEN_TEST11: &str = "6dbaadee098f1397";

#[wasm_bindgen_test]
fn the_browser_reproduces_the_native_golden_hashes() {
    let mut f = Formica::from_preset("test1").expect("preset");
    assert!(f.step(2000).is_ok(), "steps");
    assert_eq!(f.hash(), GOLDEN_TEST1);
    let mut f = Formica::from_preset("test11").expect("preset");
    for _ in 0..30 {
        assert!(f.step(100).is_ok(), "steps");
    }
    assert_eq!(f.hash(), GOLDEN_TEST11);
}

/// The controllers', filters' and communication model's golden table of
/// the native determinism test (`tests/tests/determinism.rs`).
const CONTROLS: &[(&str, &str, u64, &str)] = include!("../../tests/golden/controls.rs");

/// A scenario of `worlds/` and its bitmap, as the page would upload them.
fn scenario_files(name: &str) -> (&'static str, &'static [u8]) {
    match name {
        "test5.toml" => (
            include_str!("../../worlds/test5.toml"),
            include_bytes!("../../worlds/free-22.png"),
        ),
        "test6.toml" => (
            include_str!("../../worlds/test6.toml"),
            include_bytes!("../../worlds/hierarchy.png"),
        ),
        "test11.toml" => (
            include_str!("../../worlds/test11.toml"),
            include_bytes!("../../worlds/u-trap.png"),
        ),
        other => panic!("no files for {other}: add them here"),
    }
}

#[wasm_bindgen_test]
fn every_controller_and_filter_gives_the_native_hash_in_the_browser() {
    for &(name, tables, steps, golden) in CONTROLS {
        let (text, bitmap) = scenario_files(name);
        let mut f = Formica::from_scenario(&format!("{text}\n{tables}"), bitmap).expect("builds");
        let steps = u32::try_from(steps).expect("a u32");
        assert!(f.step(steps).is_ok(), "steps");
        assert_eq!(f.hash(), golden, "{name} with {tables}");
    }
}

/// Each row stopped half-way, saved as a snapshot link and opened again in
/// the browser ends at the native golden hash: a snapshot's bits are the
/// same on every target, and so is the run that goes on from it.
#[wasm_bindgen_test]
fn a_run_reopened_from_its_snapshot_link_ends_at_the_native_hash() {
    for &(name, tables, steps, golden) in CONTROLS {
        let (text, bitmap) = scenario_files(name);
        let mut f = Formica::from_scenario(&format!("{text}\n{tables}"), bitmap).expect("builds");
        let steps = u32::try_from(steps).expect("a u32");
        assert!(f.step(steps / 3).is_ok(), "steps");
        let link = f.snapshot_link().expect("a snapshot link");
        let mut g = Formica::from_link(&link).expect("opens");
        assert_eq!(g.hash(), f.hash(), "{name}: the digest so far");
        assert!(g.step(steps - steps / 3).is_ok(), "steps");
        assert_eq!(g.hash(), golden, "{name} with {tables}");
    }
}

#[wasm_bindgen_test]
fn every_preset_loads_and_steps() {
    let list = formica_wasm::presets();
    assert!(list.len() >= 12);
    for p in list {
        let (name, figure) = (p.name(), p.figure());
        assert!(
            figure.starts_with("Fig. 5.")
                || figure.starts_with("Sec. 5.")
                || figure == "beyond the thesis",
            "{name}: {figure}"
        );
        let mut f = Formica::from_preset(&name).expect("preset");
        assert!(f.step(10).is_ok(), "steps");
        assert!((f.time() - 10.0 * f.dt()).abs() < 1e-9);
        assert!(f.energy().is_finite());
    }
    assert!(Formica::from_preset("no-such").is_err());
}

#[wasm_bindgen_test]
fn views_over_memory_hold_the_bodies() {
    let mut f = Formica::from_preset("test8").expect("preset");
    assert!(f.step(5).is_ok(), "steps");
    let layout = f.layout();
    let names = Formica::layout_names();
    assert_eq!(layout.len(), 2 * names.len());
    let centers = names.iter().position(|n| n == "center").expect("center");
    assert_eq!(layout[2 * centers + 1], 2 * 5, "leader + 4 robots, x and y");
    let kinds = names.iter().position(|n| n == "bodyKind").expect("kinds");
    assert_eq!(layout[2 * kinds + 1], 5);
}

#[wasm_bindgen_test]
fn params_round_trip_and_bad_params_are_refused() {
    let mut f = Formica::from_preset("test8").expect("preset");
    let params = f.params().expect("params");
    if let Err(e) = f.set_params(&params) {
        let e: js_sys::Error = wasm_bindgen::JsValue::from(e).into();
        panic!(
            "the same params must be valid: {}",
            String::from(e.message())
        );
    }
    let bad = js_sys::JSON::parse(r#"{"robot": {"radius": -1}}"#).expect("json");
    assert!(f.set_params(&bad).is_err(), "negative radius");
    let unknown = js_sys::JSON::parse(r#"{"robot": {"wheels": 3}}"#).expect("json");
    assert!(f.set_params(&unknown).is_err(), "unknown key");
    let ok = js_sys::JSON::parse(r#"{"robot": {"kappa": 3.5}}"#).expect("json");
    f.set_params(&ok)
        .expect("partial params take defaults for the rest");
}

#[wasm_bindgen_test]
fn share_links_replay_identically_and_corrupt_links_fail() {
    let mut live = Formica::from_preset("test8").expect("preset");
    live.drive(1.0, 0.5);
    assert!(live.step(100).is_ok(), "steps");
    live.paint(Tool::Obstacle, 30.0, 40.0, 1.0).expect("paint");
    live.drive(-0.5, 0.0);
    assert!(live.step(150).is_ok(), "steps");
    let link = live.share_link();
    let mut replay = Formica::from_link(&format!("http://127.0.0.1:8000/#s={link}")).expect("link");
    assert!(replay.replaying());
    assert!(replay.step(250).is_ok(), "steps");
    assert_eq!(replay.hash(), live.hash());
    assert_eq!(
        replay.world_png().expect("png"),
        live.world_png().expect("png"),
        "the painted obstacle came along"
    );
    assert!(Formica::from_link("AQ-definitely-not-a-link").is_err());
    assert!(Formica::from_link(&link[..link.len() / 2]).is_err());
}

/// Issue 20 through the handle: a stroke of step 0 is in a link's world
/// before its first step, a replayed stroke reaches the world hash, Replay
/// from the start and Start over keep the strokes, and a return to the route
/// replays.
#[wasm_bindgen_test]
fn strokes_survive_resets_and_links_and_the_route_resumes() {
    let mut live = Formica::from_preset("test8").expect("preset");
    let bare = live.world_hash();
    live.paint(Tool::Obstacle, 25.0, 44.0, 2.0).expect("paint");
    let first = live.world_hash();
    assert_ne!(first, bare);
    live.rewind().expect("rewinds");
    assert_eq!(live.world_hash(), first, "step 0 keeps its stroke");
    assert!(live.step(60).is_ok(), "steps");
    live.paint(Tool::Obstacle, 55.0, 5.0, 2.0).expect("paint");
    live.drive(0.0, 1.0);
    assert!(
        !live.on_route() && live.has_route(),
        "a drive takes it off the route"
    );
    assert!(live.step(60).is_ok(), "steps");
    live.resume_route();
    assert!(live.on_route());
    assert!(live.step(60).is_ok(), "steps");
    assert!(live.at_recording_end());
    let (hash, world) = (live.hash(), live.world_hash());
    let mut replay = Formica::from_link(&live.share_link()).expect("link");
    assert_eq!(
        replay.world_hash(),
        first,
        "the link opens with step 0's stroke"
    );
    assert!(replay.replaying_drive() && !replay.at_recording_end());
    assert!(replay.step(180).is_ok(), "steps");
    assert_eq!(
        (replay.hash(), replay.world_hash()),
        (hash.clone(), world.clone())
    );
    replay.start_over().expect("starts over");
    assert_eq!(replay.steps(), 0.0);
    assert!(!replay.replaying());
    assert_eq!(replay.world_hash(), world, "both strokes are the new start");
}

/// The energy readout is kept per state: asked again it answers the same,
/// and every change — a step, new parameters, a reset — works it out anew.
#[wasm_bindgen_test]
fn the_energy_readout_follows_every_change() {
    let mut f = Formica::from_preset("test8").expect("preset");
    assert!(f.step(50).is_ok(), "steps");
    let e = f.energy();
    assert_eq!(f.energy().to_bits(), e.to_bits(), "the same state");
    assert!(f.step(1).is_ok(), "steps");
    let stepped = f.energy();
    assert_ne!(stepped, e, "a step");
    let text: String = js_sys::JSON::stringify(&f.params().expect("params"))
        .expect("json")
        .into();
    let stiffer = text.replacen(r#""xi":0.05"#, r#""xi":0.5"#, 1);
    assert_ne!(stiffer, text, "test8's links have ξ = 0.05");
    f.set_params(&js_sys::JSON::parse(&stiffer).expect("json"))
        .expect("valid");
    assert_ne!(f.energy(), stepped, "a stiffer link");
    f.rewind().expect("rewinds");
    assert_ne!(f.energy(), stepped, "back at the start");
}

#[wasm_bindgen_test]
fn painting_bodies_edits_the_world_and_bad_edits_are_refused() {
    let mut f = Formica::from_preset("test8").expect("preset");
    assert!(f.paint(Tool::Robot, 10.0, 10.0, 0.5).is_ok());
    assert_eq!(f.layout()[1], 2 * 6, "a fifth robot");
    assert!(
        f.paint(Tool::Drive, 1.0, 1.0, 1.0).is_err(),
        "the drive tool does not paint"
    );
    assert!(f.paint(Tool::Obstacle, f64::NAN, 1.0, 1.0).is_err());
    let png = f.world_png().expect("png");
    let mut g = Formica::from_preset("test1").expect("preset");
    g.load_bitmap(&png)
        .expect("the downloaded world loads back");
    assert!(g.load_bitmap(b"not an image").is_err());
}

#[wasm_bindgen_test]
fn the_inspector_history_and_camera_answer_from_the_core() {
    let mut f = Formica::from_preset("test11").expect("preset");
    assert!(f.step(200).is_ok(), "steps");
    assert_eq!(f.selected(), -1);
    assert!(f.inspection().expect("null").is_null());
    f.select(2);
    assert_eq!(f.selected(), 2);
    let i = f.inspection().expect("an object");
    let terms = js_sys::Reflect::get(&i, &"terms".into()).expect("terms");
    assert_eq!(js_sys::Array::from(&terms).length(), 7);
    f.select(99);
    assert_eq!(f.selected(), -1, "no such robot");
    // 200 steps, a sample every 10 plus the first.
    assert_eq!(f.history_length(), 21);
    let csv = f.history_csv();
    assert!(csv.starts_with("time_s,kinetic,potential,energy"));
    assert_eq!(csv.lines().count(), 22);
    // Before the first draw the camera shows the whole world at one pixel per metre.
    let p = f.to_canvas(10.0, 5.0);
    let back = f.to_world(p[0], p[1]);
    assert!((back[0] - 10.0).abs() < 1e-9 && (back[1] - 5.0).abs() < 1e-9);
}

/// Hashes `steps` steps of an `n`-robot swarm (obstacles, link breaking on)
/// on `backend`, and counts its robots and the steps in which its first moved.
fn swarm_run(n: usize, backend: Backend, steps: u32) -> (u64, usize, u32) {
    let (world, extent) = swarm::world(n, true, 11);
    let mut c = swarm::config(5.0, true);
    c.tracking.break_links = true;
    let mut sim = Simulation::new(&c, world).expect("a valid swarm");
    sim.set_backend(backend);
    let mut h = Fnv1a64::new();
    let mut moved = 0;
    for _ in 0..steps {
        let before = sim.robot(0).body.control_point();
        let v = swarm::circle_command(2.0, extent / 4.0, sim.time());
        sim.set_leader_velocity(v);
        sim.step();
        sim.hash_positions(&mut h);
        moved += u32::from(sim.robot(0).body.control_point() != before);
    }
    (h.finish(), sim.robot_count(), moved)
}

/// In the browser `Auto` is the SIMD128 pair kernel, and it gives the
/// portable kernel's bits: on all pairs with a count that leaves a part-filled
/// chunk of eight, and on the cell grid past the all-pairs bound. The host's
/// mutation runs cannot build this kernel; this is the test that pins it.
#[wasm_bindgen_test]
fn the_simd128_pair_kernel_gives_the_portable_bits() {
    assert!(Backend::Simd128.available());
    assert_eq!(Backend::Auto.resolve(), Backend::Simd128);
    for n in [37, 601] {
        let portable = swarm_run(n, Backend::Portable, 40);
        assert_ne!(portable.1 % 8, 0, "{n} robots: a part-filled chunk");
        assert_eq!(portable.2, 40, "{n} robots: the swarm moves every step");
        assert_eq!(swarm_run(n, Backend::Simd128, 40), portable, "{n} robots");
    }
}

/// A value the page gets from the handle, as JSON (`null` as `Value::Null`).
fn json(value: &wasm_bindgen::JsValue) -> serde_json::Value {
    let text: String = js_sys::JSON::stringify(value).expect("json").into();
    serde_json::from_str(&text).expect("json text")
}

/// `f`'s parameters with `change` made to their `[controller]` table, applied.
fn set_controller(f: &mut Formica, change: impl FnOnce(&mut serde_json::Value)) {
    let mut params = json(&f.params().expect("params"));
    change(&mut params["controller"]);
    let text = serde_json::to_string(&params).expect("json");
    if let Err(e) = f.set_params(&js_sys::JSON::parse(&text).expect("json")) {
        let e: js_sys::Error = wasm_bindgen::JsValue::from(e).into();
        panic!("refused: {}", String::from(e.message()));
    }
}

#[wasm_bindgen_test]
fn a_law_that_does_not_compile_is_said_at_its_line_and_one_that_fails_halts_the_run() {
    assert_eq!(
        json(
            &Formica::check_law("fn control(me, neighbours, leader) { [0.0, 0.0] }")
                .expect("checks")
        ),
        serde_json::Value::Null
    );
    let e = json(
        &Formica::check_law(
            "fn control(me, neighbours, leader) {\n  let a = 1;\n  let b = a * ;\n}",
        )
        .expect("checks"),
    );
    assert_eq!(e["line"], 3, "{e}");
    assert!(
        e["column"].as_u64().is_some() && e["robot"].is_null(),
        "{e}"
    );
    let e = json(&Formica::check_law("fn steer(me) { [0.0, 0.0] }").expect("checks"));
    assert!(
        e["message"].as_str().is_some_and(|m| m.contains("control")),
        "{e}"
    );

    let mut f = Formica::from_preset("test1").expect("preset");
    assert_eq!(json(&f.halted().expect("halted")), serde_json::Value::Null);
    let endless = "fn control(me, neighbours, leader) {\n  let x = 0;\n  loop {}\n}";
    set_controller(&mut f, |c| {
        c["kind"] = "script".into();
        c["source"] = endless.into();
    });
    f.step(3).expect("steps");
    let halt = json(&f.halted().expect("halted"));
    assert_eq!(
        (halt["robot"].clone(), halt["line"].clone()),
        (0.into(), 3.into()),
        "{halt}"
    );
    assert!(
        halt["message"]
            .as_str()
            .is_some_and(|m| m.contains("operations")),
        "{halt}"
    );
    assert_eq!(
        f.steps(),
        1.0,
        "the run stopped after the step the law failed in"
    );
    // A change of parameters clears it.
    set_controller(&mut f, |c| {
        c["source"] = "fn control(me, neighbours, leader) { [0.0, 0.0] }".into();
    });
    assert_eq!(json(&f.halted().expect("halted")), serde_json::Value::Null);
    f.step(2).expect("steps");
    assert_eq!(f.steps(), 3.0);
}

#[wasm_bindgen_test]
fn a_shape_resolves_to_the_cores_slots_for_this_runs_robots() {
    let f = Formica::from_preset("test5").expect("preset");
    assert_eq!(f.robot_count(), 22);
    // test5: no spacing given, so the vehicle potential's d0 of 5 m.
    let got = json(&f.shape_slots(&"wedge".into()).expect("a shape"));
    let want = formica_core::control::shape::named_slots(
        formica_core::controls::NamedShape::Wedge,
        22,
        5.0,
    );
    let slots = got["slots"].as_array().expect("slots");
    assert_eq!(slots.len(), 22);
    for (s, w) in slots.iter().zip(&want) {
        assert_eq!((s[0].as_f64(), s[1].as_f64()), (Some(w.x), Some(w.y)));
    }
    let edges = got["edges"].as_array().expect("edges");
    assert!(
        !edges.is_empty() && edges.len() <= 3 * 23,
        "{}",
        edges.len()
    );
    for e in edges {
        let (a, b) = (e[0].as_u64().expect("a"), e[1].as_u64().expect("b"));
        assert!(a <= 22 && b <= 22 && a != b, "{e}");
    }
    let two = js_sys::JSON::parse("[[-1, 0], [-2, 0]]").expect("json");
    let e: js_sys::Error =
        wasm_bindgen::JsValue::from(f.shape_slots(&two).expect_err("refused")).into();
    assert!(String::from(e.message()).contains("2 slots for 22 robots"));
    let e: js_sys::Error =
        wasm_bindgen::JsValue::from(f.shape_slots(&"star".into()).expect_err("refused")).into();
    assert!(String::from(e.message()).contains("a shape's name"));
}

/// A lesson's step starts with its settings, and its challenges are met in
/// the browser when `formica lesson play` meets them natively (Blind: the
/// blind return at 7.05 s, no `no-blind` without a change).
#[wasm_bindgen_test]
fn a_lesson_step_starts_with_its_settings_and_meets_its_challenges_as_natively() {
    let trapped = Formica::from_lesson("u-trap", 0).expect("builds");
    let params: serde_json::Value =
        serde_wasm_bindgen::from_value(trapped.params().expect("params")).expect("JSON");
    assert_eq!(params["tracking"]["mode"], "off", "the step's `set`");
    let mut blind = Formica::from_lesson("u-trap", 2).expect("builds");
    assert!(blind.step(1000).is_ok());
    let status: serde_json::Value =
        serde_wasm_bindgen::from_value(blind.lesson_status().expect("status")).expect("JSON");
    assert_eq!(status[0]["id"], "see-blind");
    let at = status[0]["met_at_s"].as_f64().expect("met");
    assert!((at - 7.05).abs() < 0.006, "met at {at} s");
    assert!(status[1]["met_at_s"].is_null(), "{status}");
    assert!(Formica::from_lesson("u-trap", 3).is_err());
    assert!(Formica::from_lesson("no-such-lesson", 0).is_err());
    let words: serde_json::Value =
        serde_wasm_bindgen::from_value(formica_wasm::lesson_words("u-trap", "pt").expect("words"))
            .expect("JSON");
    assert!(
        words["title"]
            .as_str()
            .is_some_and(|t| t.starts_with("A armadilha")),
        "{words}"
    );
    assert!(
        words["sections"]["out"]["html"]
            .as_str()
            .is_some_and(|h| h.contains("<strong>um</strong>")),
        "{words}"
    );
}

/// A class client's inputs: one scheduled at a step is the same input given
/// when the run is at that step; a late, fractional or foreign input is
/// refused and nothing is scheduled.
#[wasm_bindgen_test]
fn a_scheduled_class_input_applies_at_its_step_and_bad_ones_are_refused() {
    let mut live = Formica::from_preset("test6").expect("preset");
    assert!(live.step(30).is_ok(), "steps");
    live.drive(1.0, 0.5);
    assert!(live.step(70).is_ok(), "steps");

    let mut lockstep = Formica::from_preset("test6").expect("preset");
    let drive = r#"{"kind":"drive","vx":1.0,"vy":0.5}"#;
    assert!(lockstep.schedule(30.0, drive).is_ok(), "a drive at step 30");
    assert!(lockstep.step(100).is_ok(), "steps");
    assert_eq!(
        lockstep.hash(),
        live.hash(),
        "the same drive at the same step"
    );

    let steer = r#"{"kind":"steer","robot":3,"vx":-0.5,"vy":0.25}"#;
    // A steer and a drive at one step, and the steered robot let go later.
    let steered_run = || {
        let mut f = Formica::from_preset("test6").expect("preset");
        assert!(f.schedule(10.0, steer).is_ok(), "a steer");
        assert!(
            f.schedule(10.0, drive).is_ok(),
            "a second input at one step"
        );
        let release = r#"{"kind":"release","robot":3}"#;
        assert!(f.schedule(60.0, release).is_ok(), "a release");
        f
    };
    let mut steered = steered_run();
    assert!(steered.step(100).is_ok(), "steps");
    assert_ne!(
        steered.hash(),
        live.hash(),
        "a steered robot moved otherwise"
    );

    assert!(steered.schedule(50.0, drive).is_err(), "a step passed");
    assert!(steered.schedule(150.5, drive).is_err(), "half a step");
    assert!(steered.schedule(-1.0, drive).is_err(), "a negative step");
    assert!(steered.schedule(f64::NAN, drive).is_err(), "no number");
    assert!(
        steered.schedule(150.0, r#"{"kind":"teleport"}"#).is_err(),
        "no such event"
    );
    assert!(steered.schedule(150.0, "not json").is_err(), "no JSON");
    let before = steered.hash();
    assert!(steered.step(100).is_ok(), "steps");
    let mut unscheduled = steered_run();
    assert!(unscheduled.step(200).is_ok(), "steps");
    assert_ne!(before, steered.hash());
    assert_eq!(
        unscheduled.hash(),
        steered.hash(),
        "the refused inputs changed nothing"
    );
}
