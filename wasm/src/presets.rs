//! The thesis scenarios of `worlds/`, built into the module so the page can
//! offer them with no server behind it: file, title, the figure each
//! reproduces, the TOML and its bitmap.

use formica_core::lang::Lang;
use wasm_bindgen::prelude::*;

/// What the page is told of a preset: its name, title, figure and the
/// explanation its world file opens with.
#[wasm_bindgen]
#[derive(Clone, Debug)]
pub struct PresetInfo {
    name: &'static str,
    title: &'static str,
    figure: &'static str,
    toml: &'static str,
}

#[wasm_bindgen]
impl PresetInfo {
    /// File stem in `worlds/` (`?preset=` takes it).
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn name(&self) -> String {
        self.name.into()
    }

    /// Menu title.
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn title(&self) -> String {
        self.title.into()
    }

    /// The thesis figure it reproduces.
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn figure(&self) -> String {
        self.figure.into()
    }

    /// What the scenario shows and why its values are what they are, in
    /// the page's language: the comment its world file opens with, or its
    /// translation in `worlds/i18n/`, as plain text, paragraphs apart by a
    /// blank line.
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn about(&self) -> String {
        self.about_in(crate::words::lang())
    }
}

impl PresetInfo {
    /// [`PresetInfo::about`] in `lang` (the English where a translation
    /// lacks it, which the tests forbid).
    #[must_use]
    pub fn about_in(&self, lang: Lang) -> String {
        match lang {
            Lang::En => about(self.toml),
            Lang::Pt => translated(PORTUGUESE, self.name).unwrap_or_else(|| about(self.toml)),
        }
    }
}

/// The scenarios' explanations in Portuguese.
const PORTUGUESE: &str = include_str!("../../worlds/i18n/pt.toml");

/// The explanations of a translation file: `[about]`, a text per preset name.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Translations {
    about: std::collections::BTreeMap<String, String>,
}

/// Preset `name`'s explanation in the translation file `toml`, trimmed.
fn translated(toml: &str, name: &str) -> Option<String> {
    let file: Translations = toml::from_str(toml).ok()?;
    file.about.get(name).map(|text| text.trim().to_owned())
}

/// The comment lines `toml` opens with, unwrapped: lines joined by a space,
/// an empty comment line a paragraph break.
fn about(toml: &str) -> String {
    let mut text = String::new();
    for line in toml.lines() {
        let Some(words) = line.trim_start().strip_prefix('#') else {
            break;
        };
        let words = words.trim();
        if words.is_empty() {
            if !text.is_empty() && !text.ends_with("\n\n") {
                text.push_str("\n\n");
            }
        } else {
            if !(text.is_empty() || text.ends_with('\n')) {
                text.push(' ');
            }
            text.push_str(words);
        }
    }
    text.trim_end().to_owned()
}

impl PresetInfo {
    /// The page's view of `p`.
    #[must_use]
    pub fn of(p: &Preset) -> Self {
        Self {
            name: p.name,
            title: p.title,
            figure: p.figure,
            toml: p.toml,
        }
    }
}

/// One preset scenario.
pub struct Preset {
    /// File stem in `worlds/`.
    pub name: &'static str,
    /// Menu title.
    pub title: &'static str,
    /// The thesis figure it reproduces.
    pub figure: &'static str,
    /// The scenario file.
    pub toml: &'static str,
    /// Its bitmap's file name (the scenario's `world` key).
    pub bitmap_name: &'static str,
    /// Its bitmap.
    pub bitmap: &'static [u8],
}

macro_rules! preset {
    ($name:literal, $bitmap:literal, $title:literal, $figure:literal) => {
        Preset {
            name: $name,
            title: $title,
            figure: $figure,
            toml: include_str!(concat!("../../worlds/", $name, ".toml")),
            bitmap_name: $bitmap,
            bitmap: include_bytes!(concat!("../../worlds/", $bitmap)),
        }
    };
}

/// Every preset, in the order of the thesis.
pub const PRESETS: &[Preset] = &[
    preset!(
        "test1",
        "free-5.png",
        "Test 1 · five robots settle under V_I3",
        "Fig. 5.1"
    ),
    preset!(
        "test1-3",
        "free-3.png",
        "Test 1 · three robots, every link at d0",
        "Fig. 5.1"
    ),
    preset!(
        "test1-45",
        "free-45.png",
        "Test 1 · 45 robots, ξ scaled by 1/N(N−1)",
        "Fig. 5.2"
    ),
    preset!(
        "test2",
        "free-24.png",
        "Test 2 · short vehicle range: the leader's circle",
        "Fig. 5.3"
    ),
    preset!(
        "test3",
        "free-7.png",
        "Test 3 · tracks settling, then following",
        "Fig. 5.4"
    ),
    preset!(
        "test4",
        "three-body.png",
        "Test 4 · no dissipation: three bodies, chaos",
        "Fig. 5.5"
    ),
    preset!(
        "test5",
        "free-22.png",
        "Test 5 · Brownian swarm",
        "Fig. 5.6"
    ),
    preset!(
        "test6",
        "hierarchy.png",
        "Test 6 · two-level hierarchy, four groups",
        "Fig. 5.7"
    ),
    preset!(
        "test7",
        "diff-20.png",
        "Test 7a · 20 differential-drive robots",
        "Fig. 5.8"
    ),
    preset!(
        "test7b",
        "diff-6.png",
        "Test 7b · differential robots following",
        "Fig. 5.9"
    ),
    preset!(
        "test8-1",
        "field-1.png",
        "Test 8 · one robot through an obstacle field",
        "Fig. 5.10"
    ),
    preset!(
        "test8",
        "field.png",
        "Test 8 · four robots through an obstacle field",
        "Fig. 5.11"
    ),
    preset!(
        "test8-trap",
        "u-trap.png",
        "Test 8 · trapped in the U",
        "Fig. 5.12"
    ),
    preset!(
        "test9",
        "field-diff.png",
        "Test 9 · differential robots among obstacles",
        "Fig. 5.15"
    ),
    preset!(
        "test10",
        "l-wall.png",
        "Test 10 · Version I's false clearance",
        "Fig. 5.17"
    ),
    preset!(
        "test11",
        "u-trap.png",
        "Test 11 · Version II out of the U trap",
        "Fig. 5.18"
    ),
    preset!(
        "test12",
        "u-trap-diff.png",
        "Test 12 · differential robots follow the track",
        "Fig. 5.20"
    ),
    preset!(
        "test10-near",
        "l-wall-near.png",
        "Test 10 · the false clearance as Fig. 5.17 tells it (try Version III)",
        "Fig. 5.17"
    ),
    preset!(
        "bottle-1",
        "bottle-1.png",
        "Version II's cycle in a bottle (try Version III or navigation)",
        "Sec. 5.2.2"
    ),
    preset!(
        "bottle",
        "bottle.png",
        "Three robots and a narrow neck",
        "Sec. 5.2.2"
    ),
    preset!(
        "dead-end",
        "dead-end.png",
        "A dead-end corridor",
        "beyond the thesis"
    ),
    preset!(
        "u-back",
        "u-back.png",
        "The U trap approached from behind",
        "beyond the thesis"
    ),
    preset!(
        "l-wall-outer",
        "l-wall-outer.png",
        "The L wall approached from outside",
        "beyond the thesis"
    ),
    preset!(
        "swarm",
        "swarm.png",
        "Swarm · 10 000 robots follow the leader through obstacles",
        "beyond the thesis"
    ),
    preset!(
        "swarm-100k",
        "swarm-100k.png",
        "Swarm · 100 000 robots, drawn with WebGL2",
        "beyond the thesis"
    ),
];

/// The preset called `name`.
#[must_use]
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::{about, PresetInfo, Translations, PORTUGUESE, PRESETS};
    use formica_core::lang::Lang;
    use formica_core::scenario::{decode_bitmap, parse_config, world_from_image};

    /// Every preset's TOML names the bitmap embedded with it, and builds.
    #[test]
    fn presets_match_their_files_and_build() {
        assert!(PRESETS.len() >= 12);
        for p in PRESETS {
            let c = parse_config(p.toml, std::path::Path::new(p.name))
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(c.world.as_deref(), Some(p.bitmap_name), "{}", p.name);
            assert_eq!(c.name, p.name);
            let (w, h, rgba) =
                decode_bitmap(p.bitmap).unwrap_or_else(|e| panic!("{}: {e}", p.name));
            world_from_image(w, h, &rgba, &c).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
    }

    #[test]
    fn a_world_file_s_opening_comment_is_its_explanation() {
        let toml =
            "# Test 9: two lines\n#   of one paragraph.\n#\n# A second.\nname = \"x\"\n# not this";
        assert_eq!(
            about(toml),
            "Test 9: two lines of one paragraph.\n\nA second."
        );
        assert_eq!(about("name = \"x\"\n# late"), "");
        // Every preset explains itself in at least a sentence.
        for p in PRESETS {
            let text = PresetInfo::of(p).about();
            assert!(
                text.len() > 40 && text.contains(' '),
                "{}: {text:?}",
                p.name
            );
        }
    }

    /// Every preset explains itself in Portuguese too, in as many
    /// paragraphs as in English, and the translation names no other world.
    #[test]
    fn every_preset_is_explained_in_portuguese_paragraph_for_paragraph() {
        let file: Translations = toml::from_str(PORTUGUESE).unwrap_or_else(|e| panic!("{e}"));
        for name in file.about.keys() {
            assert!(
                PRESETS.iter().any(|p| p.name == name),
                "worlds/i18n/pt.toml explains `{name}`, which is no preset"
            );
        }
        for p in PRESETS {
            let info = PresetInfo::of(p);
            let (en, pt) = (info.about_in(Lang::En), info.about_in(Lang::Pt));
            assert!(
                file.about.contains_key(p.name),
                "{}: no Portuguese explanation in worlds/i18n/pt.toml",
                p.name
            );
            assert_ne!(en, pt, "{}: the Portuguese is the English", p.name);
            assert_eq!(
                en.split("\n\n").count(),
                pt.split("\n\n").count(),
                "{}: paragraphs differ",
                p.name
            );
        }
    }
}
