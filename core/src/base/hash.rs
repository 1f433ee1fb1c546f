//! FNV-1a 64, the trajectory digest: hashed over the bits of every position at
//! every step, it pins determinism natively and in wasm with one number.

/// An FNV-1a 64-bit hasher.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// A hasher at the FNV offset basis.
    #[must_use]
    pub fn new() -> Self {
        Self(Self::OFFSET)
    }

    /// A hasher that goes on from `digest`, what [`Self::finish`] gave:
    /// FNV's whole state is its digest, so a run resumed from a snapshot
    /// hashes on to the same number as the run that never stopped.
    #[must_use]
    pub fn resumed(digest: u64) -> Self {
        Self(digest)
    }

    /// Feeds bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    /// Feeds the IEEE bits of `x`, little-endian.
    pub fn write_f64(&mut self, x: f64) {
        self.write(&x.to_bits().to_le_bytes());
    }

    /// The digest so far.
    #[must_use]
    pub fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv1a64;

    #[test]
    fn matches_published_fnv1a_vectors() {
        // Test vectors of the FNV reference (Fowler, Noll, Vo).
        let mut h = Fnv1a64::new();
        assert_eq!(h.finish(), 0xcbf2_9ce4_8422_2325);
        h.write(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
        let mut h = Fnv1a64::new();
        h.write(b"foobar");
        assert_eq!(h.finish(), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn a_float_is_hashed_as_its_little_endian_bits() {
        // FNV-1a 64 of 1.5's bytes 00 00 00 00 00 00 f8 3f (by a separate script).
        let mut h = Fnv1a64::default();
        h.write_f64(1.5);
        assert_eq!(h.finish(), 0xaa95_e932_29a2_7c80);
        assert_eq!(Fnv1a64::default(), Fnv1a64::new());
    }
}
