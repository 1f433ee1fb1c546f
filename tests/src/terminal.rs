//! What the command line prints, made safe for a terminal: text that came
//! from input (a scenario's name, a key, a path) may hold escape sequences
//! that set the terminal's title or clear it, or a newline that forges a
//! line of its own. Control characters are written as visible escapes.

/// `text` with every control character (C0, DEL, C1) and every bidirectional
/// override written as a visible `\u{…}` escape, newlines and tabs too:
/// for a piece of input set into a line.
#[must_use]
pub fn escape(text: &str) -> String {
    escape_but(text, &[])
}

/// `text` with the control characters escaped as [`escape`] does, except
/// the line breaks `text` is made of: for a whole multi-line message whose
/// input-derived pieces were escaped where they were set in.
#[must_use]
pub fn escape_but_newlines(text: &str) -> String {
    escape_but(text, &['\n'])
}

fn escape_but(text: &str, keep: &[char]) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if is_unsafe(c) && !keep.contains(&c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// Whether a terminal would act on `c` rather than show it: the control
/// characters, and the bidirectional embeddings, overrides and isolates that
/// reorder what follows them on the line.
fn is_unsafe(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_become_visible_and_plain_text_stays() {
        assert_eq!(
            escape("\u{1b}]0;pwned\u{7}\u{1b}[2J"),
            "\\u{1b}]0;pwned\\u{7}\\u{1b}[2J"
        );
        assert_eq!(escape("a\nerror: fake"), "a\\u{a}error: fake");
        assert_eq!(escape("x\u{9b}31m\u{7f}"), "x\\u{9b}31m\\u{7f}");
        assert_eq!(escape("abc\u{202e}txt"), "abc\\u{202e}txt");
        let plain = "Test 11 — ξ = 0.5, μ ∈ [0, 1] <b>ok</b>";
        assert_eq!(escape(plain), plain);
        assert_eq!(
            escape_but_newlines("line one\n  x\u{1b}[2J\n"),
            "line one\n  x\\u{1b}[2J\n"
        );
    }
}
