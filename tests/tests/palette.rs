//! The page's colours are the core's palette: `web/style.css` holds the CSS
//! variables `render::style::css_variables` writes, and every legend swatch in
//! `web/index.html` takes the variable of its own name — so the legend cannot
//! drift from what the renderer draws.

use std::fs;
use std::path::Path;

use formica_core::render::style::{css_variables, CSS_NAMED};

const BEGIN: &str = "/* palette: begin */";
const END: &str = "/* palette: end */";

fn web(file: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../web")
        .join(file);
    fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text between the stylesheet's palette markers.
fn palette_block(css: &str) -> Option<&str> {
    let start = css.find(BEGIN)? + BEGIN.len();
    let end = start + css[start..].find(END)?;
    Some(css[start..end].trim())
}

/// Every `data-colour="…"` value the page's markup uses.
fn swatch_names(html: &str) -> Vec<&str> {
    html.split("data-colour=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .collect()
}

#[test]
fn the_stylesheet_holds_the_core_palette() {
    let css = web("style.css");
    let block = palette_block(&css).expect("web/style.css has its palette markers");
    assert_eq!(
        block,
        css_variables(),
        "web/style.css's palette differs from the core's: put this between its markers:\n{}",
        css_variables()
    );
}

#[test]
fn every_legend_swatch_takes_the_palette_colour_of_its_name() {
    let (css, html) = (web("style.css"), web("index.html"));
    let names = swatch_names(&html);
    assert!(names.len() >= 5, "the legend has its swatches: {names:?}");
    for name in names {
        assert!(
            CSS_NAMED.iter().any(|(n, _)| *n == name),
            "data-colour=\"{name}\" is not a palette name"
        );
        // A dot or bar fills with it; a ring draws its border, a ramp its
        // gradient — in every case a rule for this swatch uses its variable.
        let selector = format!("[data-colour={name}]");
        let variable = format!("var(--{name})");
        let ruled = css.lines().any(|line| {
            line.starts_with(".legend ")
                && line
                    .split_once('{')
                    .is_some_and(|(sel, body)| sel.contains(&selector) && body.contains(&variable))
        });
        assert!(
            ruled,
            "web/style.css has no `.legend …{selector} {{ … {variable} … }}` rule"
        );
    }
}

#[test]
fn a_changed_colour_or_swatch_is_found() {
    let css = web("style.css");
    let tampered = css.replacen("--leader: #dc1414;", "--leader: #dc1415;", 1);
    assert_ne!(
        tampered, css,
        "the premise: the stylesheet names the leader's colour"
    );
    assert_ne!(palette_block(&tampered), Some(css_variables().as_str()));
    assert_eq!(palette_block("no markers"), None);
    assert_eq!(
        swatch_names(r#"<i data-colour="leader"></i><i data-colour="x-y">"#),
        ["leader", "x-y"]
    );
}
