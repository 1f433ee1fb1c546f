//! The lessons of `lessons/`: each checks against its world and has every
//! language's words, and each challenge is met by the change a student is
//! meant to make — and not without it — played natively as the page plays
//! it. And `formica lesson check` refuses a broken lesson at its line.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use std::path::PathBuf;

use common::formica;
use formica_core::lesson::LANGUAGES;
use formica_headless::lesson::{check, play, translation_path};

fn lessons_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../lessons")
}

/// Every lesson file (a translation `ID.LANG.md` is not one).
fn lesson_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(lessons_dir())
        .expect("lessons/")
        .map(|e| e.expect("an entry").path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "md")
                && p.file_stem()
                    .and_then(|s| s.to_str())
                    .is_some_and(|s| !s.contains('.'))
                && p.file_name().is_some_and(|n| n != "README.md")
        })
        .collect();
    files.sort();
    files
}

#[test]
fn every_lesson_checks_and_has_every_language() {
    let files = lesson_files();
    assert!(!files.is_empty());
    for file in files {
        let checked = check(&file).unwrap_or_else(|e| panic!("{e}"));
        for language in LANGUAGES {
            assert!(
                checked.languages.contains(language),
                "{} has no {language} words ({})",
                file.display(),
                translation_path(&file, language).display()
            );
        }
        let challenges = checked.lesson.challenges().count();
        assert!(
            challenges >= 2,
            "{}: {challenges} challenges",
            file.display()
        );
    }
}

/// Plays `step` of `lesson` with `changes`; the ids of the challenges met.
fn met(lesson: &str, step: &str, changes: &[&str]) -> Vec<String> {
    met_in(lesson, step, changes, None)
}

/// [`met`] within `steps` steps (`None`: the scenario's own).
fn met_in(lesson: &str, step: &str, changes: &[&str], steps: Option<u64>) -> Vec<String> {
    let changes: Vec<String> = changes.iter().map(|&c| c.to_owned()).collect();
    play(&lessons_dir().join(lesson), step, &changes, steps)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .filter(|m| m.at_s.is_some())
        .map(|m| m.id)
        .collect()
}

#[test]
fn the_u_trap_is_met_by_the_right_changes_only() {
    let l = "u-trap.md";
    assert_eq!(met(l, "trapped", &[]), ["stuck"]);
    assert!(met(l, "escape", &[]).is_empty(), "nothing without a change");
    assert_eq!(met(l, "escape", &["tracking.mode=v2"]), ["out"]);
    assert_eq!(met(l, "escape", &["tracking.mode=v3"]), ["out", "cleanly"]);
    assert_eq!(met(l, "blind", &[]), ["see-blind"]);
    assert_eq!(met(l, "blind", &["tracking.mode=v3"]), ["no-blind"]);
}

/// Every challenge of these lessons is decided within 30 s of simulated
/// time (3000 steps at their 10 ms); a little more, so that a condition
/// "time_s >= 30" is sure to be reached.
const HALF_MINUTE: Option<u64> = Some(3100);

#[test]
fn the_potentials_are_met_by_the_right_changes_only() {
    let l = "potentials.md";
    let m = |step, changes: &[&str]| met_in(l, step, changes, HALF_MINUTE);
    assert_eq!(m("settle", &[]), ["rest"]);
    assert!(m("stiffness", &[]).is_empty(), "the thesis' ξ is neither");
    assert_eq!(m("stiffness", &["potential.vehicle.xi=0.3"]), ["quick"]);
    assert_eq!(
        m(
            "stiffness",
            &["potential.leader.xi=0.2", "potential.vehicle.xi=0.2"]
        ),
        ["quick"]
    );
    assert!(
        m("stiffness", &["potential.leader.xi=1"]).is_empty(),
        "the leader's links are not the ones out of shape"
    );
    assert_eq!(
        m(
            "stiffness",
            &["potential.leader.xi=0.05", "potential.vehicle.xi=0.05"]
        ),
        ["sluggish"]
    );
    assert!(
        m("shapes", &[]).is_empty(),
        "a spring with ξ = 0.1 is too soft"
    );
    assert_eq!(
        m(
            "shapes",
            &["potential.leader.xi=1.2", "potential.vehicle.xi=2.1"]
        ),
        ["spring"]
    );
    assert_eq!(m("shapes", &["potential.kind=constant"]), ["crawl"]);
    assert!(m("shapes", &["potential.kind=log"]).is_empty());
}

#[test]
fn the_energy_is_met_by_the_right_changes_only() {
    let l = "energy.md";
    let m = |step, changes: &[&str]| met_in(l, step, changes, HALF_MINUTE);
    assert_eq!(m("frictionless", &[]), ["kept", "close-call"]);
    assert!(m("damping", &[]).is_empty(), "κ = 0 never loses energy");
    assert_eq!(m("damping", &["robot.kappa=0.5"]), ["calm", "fastest"]);
    assert_eq!(
        m("damping", &["robot.kappa=2"]),
        ["calm"],
        "the thesis' κ is slower"
    );
    assert_eq!(
        m("damping", &["robot.kappa=0.1"]),
        Vec::<String>::new(),
        "too little"
    );
}

#[test]
fn the_hierarchy_is_met_by_the_right_changes_only() {
    let l = "hierarchy.md";
    let m = |step, changes: &[&str]| met_in(l, step, changes, HALF_MINUTE);
    assert_eq!(m("levels", &[]), ["graze"]);
    assert!(m("care", &[]).is_empty());
    assert_eq!(m("care", &["robot.kappa=3"]), ["no-touch"]);
    assert_eq!(m("care", &["potential.vehicle.d0=3"]), ["no-touch"]);
    assert!(m("care", &["hierarchy.vehicle.xi=2"]).is_empty());
    assert_eq!(m("ghosts", &[]), ["overlap"]);
    assert_eq!(m("ghosts", &["hierarchy.vehicle.d0=16"]), ["apart"]);
    assert_eq!(
        m("ghosts", &["hierarchy.leader.d0=20"]),
        ["overlap"],
        "the distance to the operator does not part the groups"
    );
}

#[test]
fn the_differential_robots_are_met_by_the_right_changes_only() {
    let l = "differential.md";
    let m = |step, changes: &[&str]| met_in(l, step, changes, HALF_MINUTE);
    assert_eq!(m("follow", &[]), ["together"]);
    assert!(m("point", &[]).is_empty(), "α = 1 is calm");
    assert_eq!(m("point", &["robot.hp_alpha=0.1"]), ["spin-out"]);
    assert!(m("point", &["robot.hp_alpha=0.3"]).is_empty());
    assert!(m("tame", &[]).is_empty());
    assert_eq!(m("tame", &["robot.v_max=2"]), ["calm"]);
    assert!(
        m("tame", &["robot.kappa=5"]).is_empty(),
        "dissipation alone"
    );
}

#[test]
fn the_controllers_are_met_by_the_right_changes_only() {
    let l = "controllers.md";
    let m = |step, changes: &[&str]| met_in(l, step, changes, HALF_MINUTE);
    assert_eq!(m("swarm", &[]), ["touch"]);
    assert!(m("filters", &[]).is_empty());
    assert_eq!(
        m("filters", &["safety.filter=cbf"]),
        ["safe", "light-touch"]
    );
    assert_eq!(m("filters", &["safety.filter=orca"]), ["safe"]);
    assert!(m("laws", &[]).is_empty());
    assert_eq!(m("laws", &["controller.kind=flocking"]), ["lattice"]);
    assert!(m("laws", &["controller.kind=rigidity"]).is_empty());
    assert_eq!(
        m("laws", &["controller.kind=rigidity", "safety.filter=cbf"]),
        ["rigid-safe"]
    );
}

#[test]
fn the_track_log_cycle_is_met_by_the_right_changes_only() {
    let l = "tracklog.md";
    // The cycle's second return comes at about 54 s, the goal at 50 s.
    let m = |step, changes: &[&str]| met_in(l, step, changes, Some(6000));
    assert_eq!(m("cycle", &[]), ["trigger", "back-again"]);
    assert!(
        m("escape", &[]).is_empty(),
        "Version II stays in the chamber"
    );
    assert_eq!(m("escape", &["tracking.mode=off"]), ["no-track"]);
    assert!(
        m("escape", &["tracking.mode=v1"]).is_empty(),
        "Version I gets out with blind returns"
    );
    assert_eq!(m("escape", &["tracking.mode=v3"]), ["out-clean"]);
    assert_eq!(m("escape", &["tracking.mode=navigation"]), ["out-clean"]);
}

/// A lesson `text` written beside the worlds, checked by the binary.
fn check_text(name: &str, text: &str) -> std::process::Output {
    let dir = std::env::temp_dir().join(format!("formica-lessons-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join(name);
    let text = text.replace(
        "../worlds/test11.toml",
        &lessons_dir()
            .join("../worlds/test11.toml")
            .to_string_lossy(),
    );
    std::fs::write(&path, text).expect("written");
    formica(&["lesson", "check", path.to_str().expect("UTF-8")])
}

#[test]
fn a_broken_lesson_is_refused_at_its_file_and_line() {
    let good = std::fs::read_to_string(lessons_dir().join("u-trap.md")).expect("the lesson");
    let out = check_text("good.md", &good);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        said.contains("3 steps, 5 challenges, 4 followers, in English only"),
        "{said}"
    );
    // Each: what is broken, the line it is on (counted in u-trap.md by hand), what the error says.
    let cases = [
        (
            good.replace("mode = \"off\" } }\nlock", "mood = \"off\" } }\nlock"),
            10,
            "unknown key `tracking.mood`",
        ),
        (
            good.replace("mode = \"v2\" } }", "mode = \"v9\" } }"),
            36,
            "tracking.mode",
        ),
        (
            good.replace(
                "lock = [\"goal.radius\"]\n\n[[step.challenge]]\nid = \"out\"",
                "lock = [\"goal.radius\", \"goal.centre\"]\n\n[[step.challenge]]\nid = \"out\"",
            ),
            22,
            "unknown key `goal.centre`",
        ),
        (
            good.replace("inspect = 0", "inspect = 4"),
            37,
            "inspects robot 4, but its world has 4 followers",
        ),
        (
            good.replace("\"tracking.mode != off\"", "\"tracking.mode != 2\""),
            26,
            "holds no number",
        ),
        (
            good.replace("\"tracking.mode != off\"", "\"tracking.mode != v7\""),
            26,
            "v7",
        ),
        (
            good.replace("\"links_broken <= 6\"", "\"links <= 6\""),
            30,
            "no metric of a run",
        ),
        (
            good.replace("test11.toml", "test99.toml"),
            3,
            "its scenario",
        ),
    ];
    for (text, line, says) in cases {
        let out = check_text("broken.md", &text);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(&format!("broken.md:{line}: ")),
            "line {line}: {stderr}"
        );
        assert!(stderr.contains(says), "says {says}: {stderr}");
    }
}
