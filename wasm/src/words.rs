//! The language the module writes its messages in: the page sets it once
//! ([`set_language`]), and every error a person may read is put in it —
//! the core's through [`said`], the module's own through [`pick`].

use std::sync::atomic::{AtomicBool, Ordering};

use formica_core::lang::{Explain, Lang};
use wasm_bindgen::prelude::*;

/// Whether the page speaks Portuguese (English otherwise): one flag for
/// the two languages, atomic so no `static mut` is needed.
static PORTUGUESE: AtomicBool = AtomicBool::new(false);

/// Sets the language of the module's messages from a code such as `pt`,
/// `pt-PT` or `en` (any other is English).
#[wasm_bindgen(js_name = setLanguage)]
pub fn set_language(code: &str) {
    PORTUGUESE.store(Lang::from_code(code) == Lang::Pt, Ordering::Relaxed);
}

/// The language of the module's messages.
pub fn lang() -> Lang {
    if PORTUGUESE.load(Ordering::Relaxed) {
        Lang::Pt
    } else {
        Lang::En
    }
}

/// `en` or `pt`, as the page speaks.
pub fn pick(en: &'static str, pt: &'static str) -> &'static str {
    lang().pick(en, pt)
}

/// A core error as a JavaScript error, in the page's language.
// By value, as `map_err` hands it over.
#[expect(clippy::needless_pass_by_value, reason = "the shape map_err takes")]
pub fn said(e: impl Explain) -> JsError {
    JsError::new(&e.explain(lang()))
}
