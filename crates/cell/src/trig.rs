//! Table-driven sine–cosine pair for the surface waviness, the true bowl's hottest
//! trigonometry (four plane waves per surface query, every pad sample, every step).
//!
//! `sin(u + r) = sin u₀ cos r + cos u₀ sin r` with `u₀ = 2πk/N` the nearest of `N = 256`
//! tabulated angles and `|r| ≤ π/N ≈ 0.0123` rad, whose sine and cosine are short Taylor
//! series: the first neglected terms, `r⁹/9!` and `r⁸/8!`, are below 1e-22, so the pair
//! is as accurate as the table (within an ulp or two of libm; tested). The reduction
//! `r = (u − k·h₁) − k·h₂` splits the table step `h = 2π/N` in a 33-bit head `h₁` (so
//! `k·h₁` is exact for |k| < 2²⁰, |u| ≲ 25 000 rad) and its tail `h₂`. Against
//! [`arm::math::sin_cos`] (two full minimax kernels and a three-part reduction) this is a
//! table load, two short polynomials and a rotation, and it stays history-free: the same
//! argument always gives the same bits.

use std::f64::consts::TAU;

use arm::math::round_to_nearest;

/// Number of tabulated angles over one turn (a power of two: the index is a mask).
const N: usize = 256;

/// `N/2π`, 1/rad.
const INV_STEP: f64 = N as f64 / TAU;

/// Head of the table step `2π/N` rounded to 33 significant bits (so `k·STEP_HI` is exact
/// for |k| < 2²⁰), rad.
const STEP_HI: f64 = truncate_to_33_bits(TAU / N as f64);

/// Tail of the table step, `2π/N − STEP_HI`, rad: `TAU/N − STEP_HI` is exact (the head's
/// cut-off bits), and 2π's own part below `TAU`'s last bit is added.
const STEP_LO: f64 = (TAU / N as f64 - STEP_HI) + TAU_TAIL / N as f64;

/// `2π − TAU` (the part of 2π below TAU's last bit), rad.
const TAU_TAIL: f64 = 2.449_293_598_294_706_4e-16;

/// `x` with its significand cut to 33 bits (towards zero); `x` positive and normal.
const fn truncate_to_33_bits(x: f64) -> f64 {
    f64::from_bits(x.to_bits() & !((1u64 << (52 - 32)) - 1))
}

/// `(sin x, cos x)` for `|x| ≤ π/4` by their Taylor series to x²⁹/x²⁸ in Horner form,
/// `sin x = x(1 − x²/(2·3)(1 − x²/(4·5)(1 − …)))`, `cos x = 1 − x²/(1·2)(1 − x²/(3·4)(1 − …))`
/// (the terms left out are below 1e-30), evaluated at compile time.
const fn taylor_sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let (mut s, mut c) = (1.0, 1.0);
    let mut n = 14;
    while n >= 1 {
        s = 1.0 - x2 / ((2 * n) as f64 * (2 * n + 1) as f64) * s;
        c = 1.0 - x2 / ((2 * n - 1) as f64 * (2 * n) as f64) * c;
        n -= 1;
    }
    (x * s, c)
}

/// `(sin, cos)` of `2πi/N` for i in 0..N, each from the Taylor kernel on `[0, π/4]`
/// and the octant and quadrant symmetries (so the four quadrants agree exactly).
static TABLE: [(f64, f64); N] = build_table();

const fn build_table() -> [(f64, f64); N] {
    let mut t = [(0.0, 0.0); N];
    let quarter = N / 4;
    let mut i = 0;
    while i < N {
        let (q, j) = (i / quarter, i % quarter);
        // sin and cos of 2πj/N with j < N/4, from the nearer of 0 and π/2.
        let (s, c) = if 2 * j <= quarter {
            taylor_sin_cos(TAU * j as f64 / N as f64)
        } else {
            let (s, c) = taylor_sin_cos(TAU * (quarter - j) as f64 / N as f64);
            (c, s)
        };
        t[i] = match q {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        };
        i += 1;
    }
    t
}

/// `(sin u, cos u)`, `u` in rad: within a few 1e-16 of libm for |u| up to thousands of
/// rad (see the module docs). Never panics; a non-finite `u` gives NaN.
#[inline(always)]
pub(crate) fn sin_cos(u: f64) -> (f64, f64) {
    let k = round_to_nearest(u * INV_STEP);
    let r = (u - k * STEP_HI) - k * STEP_LO;
    // `as` saturates (NaN → 0), and the mask keeps the index in the table.
    let (s0, c0) = TABLE[(k as i64 as usize) & (N - 1)];
    let r2 = r * r;
    let sr = r * (1.0 - r2 * (1.0 / 6.0) * (1.0 - r2 * (1.0 / 20.0) * (1.0 - r2 * (1.0 / 42.0))));
    let cr = 1.0 - r2 * 0.5 * (1.0 - r2 * (1.0 / 12.0) * (1.0 - r2 * (1.0 / 30.0)));
    (s0 * cr + c0 * sr, c0 * cr - s0 * sr)
}

/// [`sin_cos`] of each element: a few waves at once, as one loop the compiler can
/// interleave or vectorise.
#[inline(always)]
pub(crate) fn sin_cos_array<const M: usize>(u: &[f64; M]) -> ([f64; M], [f64; M]) {
    let mut s = [0.0; M];
    let mut c = [0.0; M];
    for j in 0..M {
        (s[j], c[j]) = sin_cos(u[j]);
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the table pair agrees with libm within 4e-16 over ±200 rad (the
    /// waviness phases of a bowl up to 500 mm across stay inside ±200 rad) and within
    /// 2e-15 out to ±20 000 rad; every table entry is within 2.3e-16 of the sine and
    /// cosine of the exact angle 2πi/N (libm's at the nearest double angle, corrected
    /// to first order for the rest); the step's head is exact in 33 bits
    /// and head + tail is 2π/N to the last bit; NaN and infinities give NaN, no panic.
    #[test]
    fn table_pair_matches_libm() {
        let mut worst = (0.0f64, 0.0f64);
        let n = 400_000;
        for i in 0..=n {
            for (span, slot) in [(200.0, 0), (20_000.0, 1)] {
                let u = -span + 2.0 * span * i as f64 / n as f64 + 1e-3 * (i % 7) as f64;
                let (s, c) = sin_cos(u);
                let e = (s - u.sin()).abs().max((c - u.cos()).abs());
                if slot == 0 {
                    worst.0 = worst.0.max(e);
                } else {
                    worst.1 = worst.1.max(e);
                }
            }
        }
        eprintln!(
            "worst |Δ| {:e} (±200 rad), {:e} (±20 000 rad)",
            worst.0, worst.1
        );
        assert!(worst.0 <= 4e-16 && worst.1 <= 2e-15, "{worst:?}");
        for (i, (s, c)) in TABLE.iter().enumerate() {
            // 2πi/N = a + δ: δ the rounding of TAU·i/N (exact by FMA) and 2π's tail.
            let f = i as f64 / N as f64;
            let a = TAU * f;
            let d = TAU.mul_add(f, -a) + TAU_TAIL * f;
            let (es, ec) = (a.sin() + a.cos() * d, a.cos() - a.sin() * d);
            assert!(
                (s - es).abs() <= 2.3e-16 && (c - ec).abs() <= 2.3e-16,
                "{i} {:e} {:e}",
                s - es,
                c - ec
            );
        }
        assert_eq!(STEP_HI.to_bits() & ((1 << 20) - 1), 0);
        let h = TAU / N as f64;
        assert!((STEP_HI + STEP_LO - h).abs() <= f64::EPSILON * h);
        for u in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(u);
            assert!(s.is_nan() && c.is_nan());
        }
        let u = [-123.4, -0.3, 0.0, 7.7, 150.25];
        let (s, c) = sin_cos_array(&u);
        for j in 0..u.len() {
            assert_eq!((s[j], c[j]), sin_cos(u[j]));
        }
    }
}
