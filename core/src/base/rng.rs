//! The seeded random generator behind the random forces: SplitMix64, small,
//! fast and identical on every target (no platform entropy, no floats in its state).

/// A deterministic 64-bit generator (SplitMix64, Steele, Lea & Flood 2014).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator whose whole future is fixed by `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "counts and indices stay far below 2^52"
        )]
        let mantissa = (self.next_u64() >> 11) as f64;
        mantissa * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Uniform in `[min, max)`.
    pub fn uniform(&mut self, min: f64, max: f64) -> f64 {
        min + (max - min) * self.next_f64()
    }
}

/// Uniform in `[0, 1)`, fixed by `keys` alone: a counter-based draw, the
/// same for the same keys whatever else was drawn before and in whatever
/// order (the communication model draws each link's fate by its seed, step
/// and ends, so it takes nothing from the random forces' stream).
#[must_use]
pub fn keyed_f64(keys: &[u64]) -> f64 {
    let mut h = 0x6A09_E667_F3BC_C908_u64;
    for &k in keys {
        h = Rng::new(h ^ k).next_u64();
    }
    Rng::new(h).next_f64()
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn same_seed_same_stream_and_different_seed_differs() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xs: [u64; 4] = core::array::from_fn(|_| a.next_u64());
        let ys: [u64; 4] = core::array::from_fn(|_| b.next_u64());
        let zs: [u64; 4] = core::array::from_fn(|_| c.next_u64());
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
    }

    #[test]
    fn uniform_stays_in_range_and_covers_it() {
        let mut r = Rng::new(1);
        let (mut lo, mut hi, mut sum) = (f64::MAX, f64::MIN, 0.0);
        for _ in 0..10_000 {
            let x = r.uniform(-3.0, 3.0);
            assert!((-3.0..3.0).contains(&x));
            lo = lo.min(x);
            hi = hi.max(x);
            sum += x;
        }
        assert!(lo < -2.99 && hi > 2.99, "range covered: {lo} {hi}");
        assert!((sum / 10_000.0).abs() < 0.1, "mean near zero");
    }

    /// SplitMix64's published first outputs from state 0, and the unit
    /// interval from the top 53 bits (the values by a separate script).
    #[test]
    fn the_stream_is_splitmix64() {
        let mut r = Rng::new(0);
        let first: [u64; 3] = core::array::from_fn(|_| r.next_u64());
        assert_eq!(
            first,
            [
                0xe220_a839_7b1d_cdaf,
                0x6e78_9e6a_a1b9_65f4,
                0x06c4_5d18_8009_454f
            ]
        );
        let mut r = Rng::new(7);
        assert_eq!(r.next_f64(), 0.389_829_748_391_271_5);
        let mut r = Rng::new(7);
        assert_eq!(r.uniform(2.0, 4.0), 2.0 + 2.0 * 0.389_829_748_391_271_5);
    }
}
