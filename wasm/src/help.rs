//! The scenario keys' units and sentences of help (`formica_core::help`) for
//! the page's Parameters panel, handed out whole once at start-up in the
//! page's language.

use std::collections::BTreeMap;

use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::js_err;

/// One key's help as the page reads it.
#[derive(Serialize)]
struct Entry {
    unit: &'static str,
    text: &'static str,
}

/// Every key's help in `lang` (`en`, `pt`; none or another: English):
/// `{ "robot.radius": { unit: "m", text: "…" }, … }`.
///
/// # Errors
/// Never in practice.
#[wasm_bindgen(js_name = paramHelp)]
#[expect(
    clippy::needless_pass_by_value,
    reason = "wasm-bindgen takes an optional string only owned"
)]
pub fn param_help(lang: Option<String>) -> Result<JsValue, JsError> {
    let lang = formica_core::help::Lang::from_code(lang.as_deref().unwrap_or("en"));
    let map: BTreeMap<&str, Entry> = formica_core::help::keys()
        .filter_map(|k| {
            formica_core::help::help_in(k, lang).map(|h| {
                (
                    k,
                    Entry {
                        unit: h.unit,
                        text: h.text,
                    },
                )
            })
        })
        .collect();
    // A plain object (not a JS Map), so the page can index it by key.
    map.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}
