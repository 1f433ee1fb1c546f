//! The class's secrets: room codes a person types (8 characters of
//! Crockford's base32, 40 bits) and the tokens a browser keeps (128 bits),
//! all drawn from the operating system's random source, and compared in
//! time that does not depend on where they differ.
//!
//! Why 40 bits are enough for a code: a server holds at most
//! [`super::Bounds::max_rooms`] rooms and refuses more than
//! [`super::Bounds::joins_per_minute`] failed joins a minute from one address, so
//! finding any open room by guessing takes 2⁴⁰ / 64 / 20 ≈ 8.6 × 10⁸
//! minutes — some 1 600 years — from one address; and a code only lets a
//! student in: driving a seat takes its token, and teaching the teacher's.

use std::fmt::Write as _;

/// Crockford's base32: no I, L, O or U, so nothing reads as another.
const ALPHABET: &[u8; 32] = b"0123456789ABCDEFGHJKMNPQRSTVWXYZ";

/// Characters in a room code.
pub const CODE_CHARS: usize = 8;

/// Bits of chance in a room code.
pub const CODE_BITS: u32 = 40;

/// Bytes of chance in a token.
pub const TOKEN_BYTES: usize = 16;

/// Why no secret could be drawn.
#[derive(Debug, thiserror::Error)]
#[error("the system's random source failed: {0}")]
pub struct NoEntropy(String);

fn random<const N: usize>() -> Result<[u8; N], NoEntropy> {
    let mut bytes = [0u8; N];
    getrandom::fill(&mut bytes).map_err(|e| NoEntropy(e.to_string()))?;
    Ok(bytes)
}

/// A new room code, `ABCD2345`.
///
/// # Errors
/// When the system's random source fails.
pub fn room_code() -> Result<String, NoEntropy> {
    let bytes: [u8; 5] = random()?;
    let mut bits = bytes.iter().fold(0u64, |acc, b| acc << 8 | u64::from(*b));
    let mut code = [0u8; CODE_CHARS];
    for c in code.iter_mut().rev() {
        *c = ALPHABET[(bits & 31) as usize];
        bits >>= 5;
    }
    Ok(code.iter().map(|&b| char::from(b)).collect())
}

/// A code as a person typed it, in the form [`room_code`] writes: upper
/// case, without spaces or dashes, with the letters Crockford reads as
/// digits (`O` as 0, `I` and `L` as 1); `None` when it is no code at all.
#[must_use]
pub fn normalise_code(typed: &str) -> Option<String> {
    let mut code = String::with_capacity(CODE_CHARS);
    for c in typed.chars() {
        let c = match c.to_ascii_uppercase() {
            ' ' | '-' => continue,
            'O' => '0',
            'I' | 'L' => '1',
            c if c.is_ascii() && ALPHABET.contains(&(c as u8)) => c,
            _ => return None,
        };
        code.push(c);
    }
    (code.len() == CODE_CHARS).then_some(code)
}

/// A new token: 128 bits as 32 hex digits.
///
/// # Errors
/// When the system's random source fails.
pub fn token() -> Result<String, NoEntropy> {
    let bytes: [u8; TOKEN_BYTES] = random()?;
    let mut text = String::with_capacity(2 * TOKEN_BYTES);
    for b in bytes {
        let _ = write!(text, "{b:02x}");
    }
    Ok(text)
}

/// Whether `given` is `secret`, in time that depends only on their lengths.
#[must_use]
pub fn same(given: &str, secret: &str) -> bool {
    let (a, b) = (given.as_bytes(), secret.as_bytes());
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn codes_are_eight_crockford_characters_and_differ() {
        let codes: HashSet<String> = (0..2000).map(|_| room_code().expect("entropy")).collect();
        assert_eq!(codes.len(), 2000, "no repeat in 2 000 draws of 2^40");
        for c in &codes {
            assert_eq!(c.len(), CODE_CHARS);
            assert!(c.bytes().all(|b| ALPHABET.contains(&b)), "{c}");
            assert_eq!(normalise_code(c).as_deref(), Some(c.as_str()));
        }
        // Every character shows up: the 40 bits are spread over all eight.
        let seen: HashSet<u8> = codes
            .iter()
            .flat_map(|c| c.bytes().collect::<Vec<_>>())
            .collect();
        assert_eq!(seen.len(), 32);
        assert_eq!(CODE_BITS as usize, CODE_CHARS * 5);
    }

    #[test]
    fn a_typed_code_is_read_as_a_person_means_it() {
        assert_eq!(normalise_code("abcd-2345").as_deref(), Some("ABCD2345"));
        assert_eq!(
            normalise_code("o1l2 i3z4").as_deref(),
            Some("0112 1 3Z4".replace(' ', "").as_str())
        );
        assert_eq!(normalise_code("ABCD234"), None, "seven");
        assert_eq!(normalise_code("ABCD23456"), None, "nine");
        assert_eq!(normalise_code("ABCD234U"), None, "U is no character");
        assert_eq!(normalise_code("ABCD234é"), None);
    }

    #[test]
    fn tokens_are_128_bits_of_hex_and_compare_whole() {
        let t = token().expect("entropy");
        assert_eq!(t.len(), 32);
        assert!(t.bytes().all(|b| b.is_ascii_hexdigit()));
        assert_ne!(t, token().expect("entropy"));
        assert!(same(&t, &t.clone()));
        assert!(!same(&t[..31], &t));
        let mut other = t.clone().into_bytes();
        other[31] = if other[31] == b'0' { b'1' } else { b'0' };
        assert!(!same(&String::from_utf8(other).expect("ascii"), &t));
        assert!(!same("", &t));
    }
}
