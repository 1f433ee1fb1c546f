//! The core's layering, checked: every `crate::` path in `core/src` starts
//! with a layer's name, and no module names a layer above its own. The
//! layers, bottom to top, are those `lib.rs` declares.

mod common;

use std::fs;
use std::path::Path;

use common::sources;

/// The layers, bottom to top. A module may name its own layer and those
/// before it.
const LAYERS: [&str; 6] = ["base", "world", "model", "step", "observe", "exchange"];

/// Files `core/src` may hold directly, besides the layers' folders.
const MAX_ROOT_FILES: usize = 8;

/// One `crate::` path that breaks the layering: where, and why.
#[derive(Debug, PartialEq)]
struct Breach {
    line: usize,
    why: String,
}

/// The layer of a file from its path under `core/src`, or `None` for the root.
fn layer_of(relative: &Path) -> Option<usize> {
    let first = relative.components().next()?.as_os_str().to_str()?;
    LAYERS.iter().position(|l| *l == first)
}

/// The breaches of layering in one file's source, a module of layer `own`.
/// Comment lines (doc links included) are not imports and are skipped.
fn breaches(source: &str, own: usize) -> Vec<Breach> {
    let mut found = Vec::new();
    for (n, line) in source.lines().enumerate() {
        if line.trim_start().starts_with("//") {
            continue;
        }
        let mut rest = line;
        while let Some(at) = rest.find("crate::") {
            // `$crate::` and `formica_core::crate` are not this crate's paths.
            let before = &rest[..at];
            let is_path = !before.ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == '$');
            rest = &rest[at + "crate::".len()..];
            if !is_path {
                continue;
            }
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let why = match LAYERS.iter().position(|l| *l == name) {
                Some(layer) if layer <= own => continue,
                Some(layer) => format!(
                    "a {} module names `crate::{}`, a layer above it",
                    LAYERS[own], LAYERS[layer]
                ),
                None if name.is_empty() => {
                    "a grouped `crate::{…}` import: name the layer of each path".into()
                }
                // The root's own items (the glam re-export) belong to no layer.
                None if name == "DVec2" => continue,
                None => {
                    format!("`crate::{name}` does not name a layer: write `crate::<layer>::{name}`")
                }
            };
            found.push(Breach { line: n + 1, why });
        }
    }
    found
}

#[test]
fn no_module_of_the_core_imports_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files).expect("core/src is readable");
    files.sort();
    let mut report = Vec::new();
    let mut layered = 0;
    for file in &files {
        let relative = file.strip_prefix(&src).expect("under core/src");
        let Some(own) = layer_of(relative) else {
            continue; // lib.rs: the root declares and re-exports the layers
        };
        layered += 1;
        let text = fs::read_to_string(file).expect("a source file is readable");
        for b in breaches(&text, own) {
            report.push(format!("{}:{}: {}", relative.display(), b.line, b.why));
        }
    }
    assert!(
        layered > 30,
        "the walk found the layered modules ({layered})"
    );
    assert!(
        report.is_empty(),
        "imports against the layering:\n{}",
        report.join("\n")
    );
}

#[test]
fn the_core_root_holds_at_most_eight_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let root: Vec<_> = fs::read_dir(&src)
        .expect("core/src is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    assert!(!root.is_empty(), "lib.rs is there");
    assert!(
        root.len() <= MAX_ROOT_FILES,
        "{} files directly in core/src: {root:?}",
        root.len()
    );
    for dir in src
        .read_dir()
        .expect("readable")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
    {
        let name = dir
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_owned();
        assert!(
            LAYERS.contains(&name.as_str()),
            "core/src/{name} is not a layer"
        );
    }
}

#[test]
fn the_check_finds_an_import_up_a_layer() {
    let world = LAYERS
        .iter()
        .position(|l| *l == "world")
        .expect("a world layer");
    let source = "use crate::base::math;\nuse crate::step::sim::Simulation;\n";
    assert_eq!(
        breaches(source, world),
        vec![Breach {
            line: 2,
            why: "a world module names `crate::step`, a layer above it".into()
        }]
    );
}

#[test]
fn the_check_finds_paths_that_skip_the_layer_or_group_them() {
    let step = LAYERS
        .iter()
        .position(|l| *l == "step")
        .expect("a step layer");
    let source =
        "let g = crate::grid::ObstacleGrid::new();\nuse crate::{base::math, observe::view};\n";
    let found = breaches(source, step);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].why.contains("does not name a layer"), "{found:?}");
    assert!(found[1].why.contains("grouped"), "{found:?}");
}

#[test]
fn the_check_passes_comments_and_lower_layers() {
    let model = LAYERS
        .iter()
        .position(|l| *l == "model")
        .expect("a model layer");
    let source = "/// See [`crate::observe::view`].\nuse crate::world::grid::ObstacleGrid;\nlet v: crate::DVec2;\n";
    assert!(breaches(source, model).is_empty());
}

/// Where a file reads the step's scratch (`.scratch()`, `Scratch`, the
/// `scratch` module): the lines that do, outside comments.
fn scratch_reads(source: &str) -> Vec<usize> {
    source
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .filter(|(_, l)| {
            l.contains(".scratch()") || l.contains("Scratch") || l.contains("step::scratch")
        })
        .map(|(n, _)| n + 1)
        .collect()
}

/// Scratch is the step's own: the observing and exchanging layers, the wasm
/// crate and the harness read the last step through its readout.
#[test]
fn nothing_outside_the_step_reads_its_scratch() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for dir in ["core/src", "wasm/src", "tests/src"] {
        sources(&root.join(dir), &mut files).expect("a source folder is readable");
    }
    let (step, core_root) = (root.join("core/src/step"), root.join("core/src/lib.rs"));
    let mut report = Vec::new();
    for file in files
        .iter()
        .filter(|f| !f.starts_with(&step) && **f != core_root)
    {
        let text = fs::read_to_string(file).expect("a source file is readable");
        for line in scratch_reads(&text) {
            report.push(format!(
                "{}:{line}",
                file.strip_prefix(&root).unwrap_or(file).display()
            ));
        }
    }
    assert!(
        files.len() > 60,
        "the walk found the sources ({})",
        files.len()
    );
    assert!(
        report.is_empty(),
        "reads of the step's scratch outside the step:\n{}",
        report.join("\n")
    );
    assert_eq!(
        scratch_reads("let s = sim.scratch();\n// sim.scratch()\nlet r = sim.readout();\n"),
        [1]
    );
}
