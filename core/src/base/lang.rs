//! The languages Formica speaks (English and European Portuguese) and how a
//! message is put in one: [`Explain`], which the errors a person meets
//! implement, and [`Phrase`], a fixed phrase written in both.
//!
//! The page chooses the language; the core only writes what it is asked
//! for. What a library wrote (serde's, the TOML parser's, the image
//! decoder's, Rhai's words) stays as the library wrote it, in English,
//! inside a sentence of the chosen language.

use alloc::string::String;

/// A language the core writes messages and help in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Lang {
    /// English, the language of the source, of `Display` and of the logs.
    #[default]
    En,
    /// European Portuguese.
    Pt,
}

impl Lang {
    /// The language of a code such as `pt`, `pt-PT` or `en`; English for any
    /// other, as the page falls back.
    #[must_use]
    pub fn from_code(code: &str) -> Self {
        if code.to_ascii_lowercase().starts_with("pt") {
            Self::Pt
        } else {
            Self::En
        }
    }

    /// `en` or `pt` as this language's words.
    #[must_use]
    pub const fn pick<T: Copy>(self, en: T, pt: T) -> T {
        match self {
            Self::En => en,
            Self::Pt => pt,
        }
    }

    /// A number as this language writes it: `0.5` in English, `0,5` in
    /// Portuguese (the decimal mark only; numbers here carry no grouping).
    #[must_use]
    pub fn number(self, x: f64) -> String {
        self.decimal(alloc::format!("{x}"))
    }

    /// `text` (a number Rust formatted, e.g. with `{:.2}` or `{:e}`) with
    /// this language's decimal mark.
    #[must_use]
    pub fn decimal(self, text: String) -> String {
        match self {
            Self::En => text,
            Self::Pt => text.replace('.', ","),
        }
    }
}

/// A fixed phrase in each language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phrase {
    /// In English.
    pub en: &'static str,
    /// In European Portuguese.
    pub pt: &'static str,
}

impl Phrase {
    /// The phrase in `lang`.
    #[must_use]
    pub const fn get(self, lang: Lang) -> &'static str {
        lang.pick(self.en, self.pt)
    }
}

/// A message a person reads, in either language. `Display` writes
/// `explain(Lang::En)`.
pub trait Explain {
    /// The message in `lang`.
    fn explain(&self, lang: Lang) -> String;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_code_names_its_language_and_anything_else_is_english() {
        assert_eq!(Lang::from_code("pt-PT"), Lang::Pt);
        assert_eq!(Lang::from_code("PT"), Lang::Pt);
        assert_eq!(Lang::from_code("en-GB"), Lang::En);
        assert_eq!(Lang::from_code("fr"), Lang::En);
        assert_eq!(Lang::from_code(""), Lang::En);
    }

    #[test]
    fn portuguese_numbers_take_a_decimal_comma() {
        assert_eq!(Lang::Pt.number(0.25), "0,25");
        assert_eq!(Lang::En.number(0.25), "0.25");
        assert_eq!(Lang::Pt.number(3.0), "3");
        assert_eq!(Lang::Pt.decimal(alloc::format!("{:e}", 1.5e-6)), "1,5e-6");
    }
}
