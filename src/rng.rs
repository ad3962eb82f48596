//! The one pseudo-random generator of the crate: SplitMix64 (Steele, Lea & Flood, *Fast
//! splittable pseudorandom number generators*, OOPSLA 2014), small, seeded and the same on
//! every platform, so a seeded run (the closed loop's measurement noise, spec/06 §6.11; the
//! certificate's random states) is reproducible bit for bit.

/// SplitMix64 state.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1]: the top 53 bits, plus one, over 2⁵³ (never 0, so its logarithm is
    /// finite).
    pub fn uniform_open0(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1): the top 53 bits over 2⁵², minus one.
    pub fn symmetric_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn matches_the_reference_sequence() {
        // Reference: the first outputs of splitmix64.c (Vigna, prng.di.unimi.it) seeded with 0.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn the_unit_intervals_hold_their_ends() {
        // Both maps on the extreme bit patterns: all zeros and all ones in the top 53 bits.
        let lo = 0u64;
        let hi = u64::MAX;
        let open0 = |b: u64| ((b >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let sym = |b: u64| (b >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
        assert!(open0(lo) > 0.0 && open0(hi) == 1.0);
        assert!(sym(lo) == -1.0 && sym(hi) < 1.0);
        let mut r = SplitMix64::new(7);
        for _ in 0..10_000 {
            let u = r.uniform_open0();
            let s = r.symmetric_unit();
            assert!(u > 0.0 && u <= 1.0 && (-1.0..1.0).contains(&s));
        }
    }
}
