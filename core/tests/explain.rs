//! Every message the core writes for a person comes in Portuguese as well as
//! English: each parameter pushed out of its domain, each way a world, a
//! link or a bitmap is refused, each bound. A new check written in English
//! only, or a Portuguese sentence left in English, fails here.

use std::error::Error;
use std::path::Path;

use formica_core::bitmap::WorldError;
use formica_core::config::{domain, Config};
use formica_core::lang::{Explain, Lang};
use formica_core::limits::{Exceeded, Limit};
use formica_core::scenario::{parse_config, BitmapError};
use formica_core::share::{self, ShareError};
use serde_json::Value;

mod full;
use full::EVERYTHING;

/// English words that no Portuguese message holds (the key names and the
/// bounds' constant names it quotes are written in neither language's
/// words: `tracking.v3_margin`, `MAX_STEPS`).
const ENGLISH: &[&str] = &[
    "must", "got", "the", "above", "least", "most", "is", "not", "and", "of", "link", "robot",
];

/// Why `pt` does not read as the Portuguese of `en`, if it does not.
fn not_portuguese(en: &str, pt: &str) -> Option<String> {
    if en == pt {
        return Some(format!("the same in both languages: {en}"));
    }
    // Words outside backticks: what is quoted is a key or a value.
    let words: String = pt.split('`').step_by(2).collect::<Vec<_>>().join(" ");
    let english = words
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .find(|w| ENGLISH.contains(&w.to_lowercase().as_str()))?;
    Some(format!("`{english}` is English: {pt}"))
}

fn assert_portuguese(what: &str, e: &impl Explain) {
    let (en, pt) = (e.explain(Lang::En), e.explain(Lang::Pt));
    if let Some(why) = not_portuguese(&en, &pt) {
        panic!("{what}: {why}");
    }
}

/// Every number of `value`, by its JSON pointer, with its value.
fn numbers(value: &Value, path: &str, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                numbers(v, &format!("{path}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                numbers(v, &format!("{path}/{i}"), out);
            }
        }
        Value::Number(_) => out.push(path.to_owned()),
        _ => {}
    }
}

/// Every numeric parameter set, in turn, to values out of most domains:
/// each refusal the checks write must be Portuguese in Portuguese.
#[test]
fn every_parameter_refused_is_refused_in_portuguese() -> Result<(), Box<dyn Error>> {
    let full = serde_json::to_value(parse_config(EVERYTHING, Path::new("everything.toml"))?)?;
    let mut pointers = Vec::new();
    numbers(&full, "", &mut pointers);
    let bad = [-1.0, 0.0, -1e-9, 2.0, 1e9, 1e300, 1.5, -0.5];
    let mut refused = std::collections::BTreeSet::new();
    for pointer in &pointers {
        for value in bad {
            let mut config = full.clone();
            let Some(slot) = config.pointer_mut(pointer) else {
                continue;
            };
            *slot = serde_json::json!(value);
            // Integer keys refuse a fraction before any check runs.
            let Ok(config) = serde_json::from_value::<Config>(config) else {
                continue;
            };
            if let Err(e) = config.validate() {
                assert_portuguese(&format!("{pointer} = {value}"), &e);
                refused.insert(e.key.clone());
            }
        }
    }
    // The walk reached the checks of every table.
    for key in [
        "dt",
        "robot.hp_alpha",
        "potential.leader.d1",
        "tracking.xi_max1",
        "tracking.v3_margin",
        "noise.force",
        "goal.radius",
        "controller.flocking.r_ratio",
        "comms.loss",
        "safety.tau_s",
    ] {
        assert!(refused.contains(key), "no value refused {key}: {refused:?}");
    }
    Ok(())
}

#[test]
fn each_domain_and_bound_reads_in_both_languages() {
    for d in domain::ALL {
        assert_ne!(d.en, d.pt, "{}", d.en);
    }
    for limit in Limit::ALL {
        let e = Exceeded {
            limit,
            value: limit.max() + 1,
        };
        assert_portuguese(limit.name(), &e);
        assert!(e.explain(Lang::Pt).contains(limit.name()));
    }
}

#[test]
fn a_world_refused_is_refused_in_portuguese() {
    let over = Exceeded {
        limit: Limit::Robots,
        value: 1,
    };
    for e in [
        WorldError::BadSize {
            width: 0,
            height: 9,
        },
        WorldError::BadBuffer,
        WorldError::NoLeader,
        WorldError::SeveralLeaders {
            pixels: [(1, 2), (3, 4)],
        },
        WorldError::Limit(over),
        WorldError::RobotInObstacle {
            pixel: (5, 6),
            at_cm: (125, 250),
        },
    ] {
        assert_portuguese(&format!("{e:?}"), &e);
    }
    let inside = WorldError::RobotInObstacle {
        pixel: (5, 6),
        at_cm: (125, 250),
    };
    assert!(inside.explain(Lang::Pt).contains("(1,25 m; 2,50 m)"));
}

#[test]
fn a_link_refused_is_refused_in_portuguese() {
    for link in ["#s=!!!", "#s=AQ", "#s=_wAA", "#s=AAAA", ""] {
        if let Err(e) = share::decode(link) {
            assert_portuguese(link, &e);
        }
    }
    for e in [
        ShareError::Encoding,
        ShareError::Version(99),
        ShareError::Compression,
        ShareError::Foreign,
        ShareError::Corrupt("events"),
        ShareError::World(WorldError::NoLeader),
    ] {
        assert_portuguese(&format!("{e:?}"), &e);
    }
}

#[test]
fn a_bitmap_refused_is_refused_in_portuguese() {
    // A broken PNG's reason is the decoder's, in English either way.
    for bytes in [&b"GIF89a"[..], b"hello"] {
        if let Err(e) = formica_core::scenario::decode_bitmap(bytes) {
            assert_portuguese(&format!("{bytes:?}"), &e);
        }
    }
    assert_portuguese("not an image", &BitmapError::NotAnImage);
}
