//! Every key of the scenario has help (`formica_core::help`), and no help
//! names a key the scenario lacks: a new key without a sentence, or a renamed
//! one whose old sentence stays behind, fails here — in English and in
//! Portuguese alike.

use std::collections::BTreeSet;
use std::error::Error;
use std::path::Path;

use formica_core::config::Config;
use formica_core::help::{help, help_in, keys, keys_in, Lang};
use formica_core::scenario::parse_config;
use serde_json::Value;

mod full;
use full::EVERYTHING;

/// The dotted keys of the leaves under `value`: a list is one leaf (its
/// items have no keys of their own), a table is walked.
fn leaves(value: &Value, path: &str, out: &mut BTreeSet<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let key = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                leaves(v, &key, out);
            }
        }
        _ => {
            out.insert(path.to_owned());
        }
    }
}

/// The schema's leaf keys: those of the defaults, where an absent optional
/// table (`goal`, `trap`, `hierarchy`) is one `null` leaf an editor fills in,
/// and those of [`EVERYTHING`], where each such table holds its own keys.
fn schema_keys() -> Result<BTreeSet<String>, Box<dyn Error>> {
    let full = parse_config(EVERYTHING, Path::new("everything.toml"))?;
    let mut found = BTreeSet::new();
    for config in [Config::default(), full] {
        leaves(&serde_json::to_value(config)?, "", &mut found);
    }
    Ok(found)
}

#[test]
fn the_full_scenario_sets_every_option() -> Result<(), Box<dyn Error>> {
    let keys = schema_keys()?;
    for key in [
        "goal.center",
        "trap.max",
        "hierarchy.leader.d0",
        "comms.burst",
    ] {
        assert!(keys.contains(key), "{key} missing from {keys:?}");
    }
    assert!(
        keys.contains("goal") && keys.contains("hierarchy"),
        "absent by default"
    );
    Ok(())
}

#[test]
fn every_key_has_help() -> Result<(), Box<dyn Error>> {
    let missing: Vec<_> = schema_keys()?
        .into_iter()
        .filter(|k| help(k).is_none_or(|h| h.text.trim().is_empty()))
        .collect();
    assert!(missing.is_empty(), "keys without help: {missing:?}");
    Ok(())
}

#[test]
fn no_help_names_a_missing_key() -> Result<(), Box<dyn Error>> {
    let schema = schema_keys()?;
    let stale: Vec<_> = keys().filter(|k| !schema.contains(*k)).collect();
    assert!(
        stale.is_empty(),
        "help for keys the scenario lacks: {stale:?}"
    );
    Ok(())
}

#[test]
fn every_key_has_help_in_portuguese() -> Result<(), Box<dyn Error>> {
    let mut missing = Vec::new();
    let mut untranslated = Vec::new();
    for key in schema_keys()? {
        match (help(&key), help_in(&key, Lang::Pt)) {
            (Some(en), Some(pt)) if !pt.text.trim().is_empty() => {
                if pt.text == en.text {
                    untranslated.push(key);
                }
            }
            _ => missing.push(key),
        }
    }
    assert!(
        missing.is_empty(),
        "keys without Portuguese help: {missing:?}"
    );
    assert!(
        untranslated.is_empty(),
        "Portuguese help that is the English: {untranslated:?}"
    );
    Ok(())
}

#[test]
fn no_portuguese_help_names_a_missing_key() -> Result<(), Box<dyn Error>> {
    let schema = schema_keys()?;
    let stale: Vec<_> = keys_in(Lang::Pt).filter(|k| !schema.contains(*k)).collect();
    assert!(
        stale.is_empty(),
        "Portuguese help for keys the scenario lacks: {stale:?}"
    );
    Ok(())
}

#[test]
fn a_sample_key_reads_its_unit_and_sentence() {
    let h = help("robot.radius").expect("robot.radius has help");
    assert_eq!(h.unit, "m");
    assert!(h.text.contains("radius") || h.text.contains("Radius"));
}
