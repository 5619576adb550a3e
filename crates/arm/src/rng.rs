//! A small seeded pseudo-random generator (SplitMix64), so every random choice of the
//! project — the true bowl, the sensor noise, identification runs — is reproducible bit for bit from a seed.
//!
//! SplitMix64 (Steele, Lea & Flood 2014) passes BigCrush, has a 2⁶⁴ period and one
//! 64-bit word of state; that is all a simulator needs, and it keeps the crate free
//! of a random-number dependency.

/// SplitMix64 generator. Same seed → same sequence, on every platform.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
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
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Standard normal deviate (Box–Muller; one of the pair is discarded so the
    /// generator carries no hidden cached value).
    pub fn normal(&mut self) -> f64 {
        self.normal_pair().0
    }

    /// Two independent standard normal deviates (both of a Box–Muller pair).
    pub fn normal_pair(&mut self) -> (f64, f64) {
        // 1 − u is in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        // arm's pair: within an ulp of libm's, without its call.
        let (s, c) = crate::math::sin_cos(std::f64::consts::TAU * u2);
        (r * c, r * s)
    }

    /// A generator for an independent sub-stream (e.g. one per model part), derived
    /// from this one's next output, so adding a part never shifts another's numbers.
    pub fn fork(&mut self) -> Self {
        Self::new(self.next_u64() ^ 0xD1B5_4A32_D192_ED03)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: equal seeds give equal sequences; different seeds differ.
    #[test]
    fn deterministic_for_a_seed() {
        let mut a = SplitMix64::new(42);
        let mut b = SplitMix64::new(42);
        let mut c = SplitMix64::new(43);
        for _ in 0..100 {
            let x = a.next_u64();
            assert_eq!(x, b.next_u64());
            assert_ne!(x, c.next_u64());
        }
    }

    /// Property: uniform deviates stay in range and normals have unit variance.
    #[test]
    fn distributions_are_sane() {
        let mut g = SplitMix64::new(7);
        let n = 20_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let u = g.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&u));
            let z = g.normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "var {var}");
    }

    /// Property: both deviates of a Box–Muller pair are standard normal and
    /// uncorrelated (the JR3 model draws its six channels' noise three pairs a sample).
    #[test]
    fn pair_deviates_are_independent_standard_normals() {
        let mut g = SplitMix64::new(11);
        let n = 20_000;
        let (mut sa, mut sb, mut saa, mut sbb, mut sab) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let (a, b) = g.normal_pair();
            (sa, sb) = (sa + a, sb + b);
            (saa, sbb, sab) = (saa + a * a, sbb + b * b, sab + a * b);
        }
        let n = n as f64;
        for (mean, second) in [(sa / n, saa / n), (sb / n, sbb / n)] {
            assert!(mean.abs() < 0.03, "mean {mean}");
            assert!((second - mean * mean - 1.0).abs() < 0.05, "var {second}");
        }
        let corr = sab / n - (sa / n) * (sb / n);
        assert!(corr.abs() < 0.03, "correlation {corr}");
    }
}
