//! The `Range` header (RFC 9110 §14): one byte range, in any of its three
//! forms (`a-b`, `a-`, `-n`). A request for several ranges is answered with
//! the whole file, as the RFC lets a server do: the page never asks for
//! them, and a multipart body is code no client of this server needs.

/// What to send of a file `len` bytes long.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The whole file (no `Range`, several ranges, or one the RFC says to ignore).
    Whole,
    /// Bytes `first..=last` (206).
    Bytes {
        /// First byte sent.
        first: u64,
        /// Last byte sent, included.
        last: u64,
    },
    /// A range that starts past the end, or asks for no bytes (416).
    Unsatisfiable,
}

/// The part of a `len`-byte file that `range` (the header's value) asks for.
/// A header that does not parse is ignored, as RFC 9110 §14.2 says: the
/// client gets the whole file, not an error.
#[must_use]
pub fn part(range: &str, len: u64) -> Part {
    let Some((unit, set)) = range.trim().split_once('=') else {
        return Part::Whole;
    };
    if !unit.eq_ignore_ascii_case("bytes") || set.contains(',') {
        return Part::Whole;
    }
    let Some((first, last)) = set.trim().split_once('-') else {
        return Part::Whole;
    };
    match (number(first), number(last)) {
        // `-n`: the last n bytes (all of them when n ≥ len).
        (None, Some(n)) if first.is_empty() => {
            if n == 0 || len == 0 {
                Part::Unsatisfiable
            } else {
                Part::Bytes {
                    first: len.saturating_sub(n),
                    last: len - 1,
                }
            }
        }
        // `a-`: from a to the end.
        (Some(a), None) if last.is_empty() => from(a, len.saturating_sub(1), len),
        // `a-b`: a last byte past the end means the end.
        (Some(a), Some(b)) if a <= b => from(a, b.min(len.saturating_sub(1)), len),
        _ => Part::Whole,
    }
}

fn from(first: u64, last: u64, len: u64) -> Part {
    if first >= len {
        Part::Unsatisfiable
    } else {
        Part::Bytes { first, last }
    }
}

/// A run of ASCII digits (no sign, no space); too large for u64 is u64::MAX,
/// which is past the end of any file.
fn number(text: &str) -> Option<u64> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some(text.bytes().fold(0u64, |n, d| {
        n.saturating_mul(10).saturating_add(u64::from(d - b'0'))
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const fn bytes(first: u64, last: u64) -> Part {
        Part::Bytes { first, last }
    }

    #[test]
    fn the_three_forms() {
        assert_eq!(part("bytes=0-9", 100), bytes(0, 9));
        assert_eq!(part("bytes=10-", 100), bytes(10, 99));
        assert_eq!(part("bytes=-5", 100), bytes(95, 99));
        assert_eq!(part("Bytes=5-5", 100), bytes(5, 5));
        assert_eq!(part(" bytes= 1-2 ", 100), bytes(1, 2));
    }

    #[test]
    fn past_the_end_is_cut_or_unsatisfiable() {
        assert_eq!(part("bytes=90-1000", 100), bytes(90, 99));
        assert_eq!(part("bytes=0-99999999999999999999999", 100), bytes(0, 99));
        assert_eq!(part("bytes=-1000", 100), bytes(0, 99));
        assert_eq!(part("bytes=100-", 100), Part::Unsatisfiable);
        assert_eq!(part("bytes=100-200", 100), Part::Unsatisfiable);
        assert_eq!(
            part("bytes=99999999999999999999999-", 100),
            Part::Unsatisfiable
        );
        assert_eq!(part("bytes=-0", 100), Part::Unsatisfiable);
        assert_eq!(part("bytes=0-", 0), Part::Unsatisfiable);
        assert_eq!(part("bytes=-5", 0), Part::Unsatisfiable);
    }

    #[test]
    fn what_does_not_parse_is_ignored() {
        for range in [
            "bytes=5-3",
            "bytes=-",
            "bytes=",
            "bytes=a-b",
            "bytes=+1-2",
            "bytes=1--2",
            "bytes=0-1,3-4",
            "items=0-1",
            "bytes 0-1",
            "",
        ] {
            assert_eq!(part(range, 100), Part::Whole, "{range:?}");
        }
    }
}
