//! Scalar helpers for the kinematic hot paths: a sine–cosine pair, `atan2` and
//! angle wrapping without libm calls.
//!
//! `f64::sin_cos` calls libm's `sin` and `cos` separately and `%` calls `fmod`;
//! in the forward kinematics these calls were most of the time. [`sin_cos`] reduces
//! the argument once (Cody–Waite, π/2 split in three parts, exact for
//! |x| < 2¹⁹·π/2) and evaluates both fdlibm-style minimax kernels on [−π/4, π/4],
//! whose published coefficients give errors below one unit in the last place.
//! Larger arguments fall back to libm; [`sin_cos_array`] gives the same pairs for an
//! array of angles, several lanes at a time when all are moderate (four with AVX2:
//! the true bowl's sixteen waviness phases of a four-lane surface query, the six joint
//! angles of the dynamics). [`atan2`] reduces to `atan(t)`, `t ∈ [0, 1]`,
//! then to `atan(cₖ) + atan(u)` with `cₖ = k/16` (exact in binary, `atan(cₖ)`
//! tabulated) and `u = (t − cₖ)/(1 + t cₖ)`, `|u| < 1/32`, where the Taylor series to
//! u¹¹ is already accurate to 1e-20.

// The kernel constants keep the digits they are published with; each literal
// rounds to the intended double all the same.
#![allow(clippy::excessive_precision)]

use std::f64::consts::{FRAC_2_PI, FRAC_PI_4, PI, TAU};

/// 1.5·2⁵²: adding and subtracting it rounds a double of magnitude below 2⁵¹ to
/// the nearest integer (ties to even) without a libm call.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `x` rounded to the nearest integer, ties to even, for |x| < 2⁵¹ (beyond that the
/// result is off by up to one unit of `x`'s spacing; NaN stays NaN): `(x + 1.5·2⁵²) −
/// 1.5·2⁵²`, a few instructions where `f64::round` is a libm call on baseline x86-64.
#[inline(always)]
pub fn round_to_nearest(x: f64) -> f64 {
    (x + ROUND_MAGIC) - ROUND_MAGIC
}

// π/2 = PIO2_1 + PIO2_2 + PIO2_3 + …, each part with 33 significant bits so that
// k·PIO2_n is exact for |k| < 2²⁰.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// A non-zero multiple of π/2 closer than this (rad) to `x` is taken as exact, so
/// that `sin_cos(π/2)` is `(1, 0)` rather than `(1, 6.1e-17)`: the joint offsets
/// ±π/2 and the ready position then give exact zeros and ones. 1e-15 rad is a few
/// ulp of the angles involved (ulp(π) = 4.4e-16), below what their doubles resolve.
const SNAP_RAD: f64 = 1e-15;

/// Arguments beyond this use libm (the three-part reduction stays exact below it).
const FAST_LIMIT: f64 = 8.0e5;

#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + z * x * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // (1 − w) − hz recovers the rounding error of w, keeping cos accurate near ±π/4.
    w + (((1.0 - w) - hz) + z * r)
}

/// `(sin x, cos x)` for `x` in rad, each within about one ulp of the exact value
/// (within 1e-15 absolute next to non-zero multiples of π/2, which snap to exact).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= FAST_LIMIT {
        return x.sin_cos();
    }
    sin_cos_moderate(x)
}

/// [`sin_cos`] without its libm fallback, for loops over arrays of angles: no branch,
/// so the compiler can run such a loop several lanes at a time. The same bits as
/// [`sin_cos`] for |x| < 8·10⁵ rad; beyond, the reduction loses accuracy gradually,
/// and far beyond 2⁵¹ rad the pair is meaningless; NaN and infinities give NaN.
#[inline(always)]
fn sin_cos_moderate(x: f64) -> (f64, f64) {
    // k = round(2x/π); the biased sum's low significand bits are k mod 2⁵¹ (two's
    // complement), which give the quadrant without a float-to-integer conversion.
    let biased = x * FRAC_2_PI + ROUND_MAGIC;
    let k = biased - ROUND_MAGIC;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * (PIO2_3 + PIO2_3T);
    let r = if k != 0.0 && r.abs() < SNAP_RAD {
        0.0
    } else {
        r
    };
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    // Quadrant q = k mod 4 maps (sin r, cos r) to (s, c), (c, −s), (−s, −c), (−c, s).
    // Done with bit selects and sign flips: angles fall in random quadrants, and a
    // mispredicted branch per angle costs more than the kernels.
    let q = biased.to_bits();
    let odd = (q & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let u = (sb & !odd) | (cb & odd);
    let v = (cb & !odd) | (sb & odd);
    let sin_sign = ((q >> 1) & 1) << 63;
    let cos_sign = ((q.wrapping_add(1) >> 1) & 1) << 63;
    (f64::from_bits(u ^ sin_sign), f64::from_bits(v ^ cos_sign))
}

/// [`sin_cos`] of each element of `x` (rad), bit for bit: `(sines, cosines)`. The pair
/// without its libm branch runs over the array in one loop the compiler vectorises;
/// an array with an angle beyond the fallback's limit (or NaN) is then redone angle
/// by angle.
#[inline(always)]
pub fn sin_cos_array<const M: usize>(x: &[f64; M]) -> ([f64; M], [f64; M]) {
    let mut s = [0.0; M];
    let mut c = [0.0; M];
    // The test rides along in the vectorised loop (`&`, no early exit; NaN fails it).
    let mut moderate = true;
    for j in 0..M {
        (s[j], c[j]) = sin_cos_moderate(x[j]);
        moderate &= x[j].abs() < FAST_LIMIT;
    }
    if !moderate {
        return sin_cos_each(x);
    }
    (s, c)
}

/// [`sin_cos`] angle by angle: [`sin_cos_array`]'s path for arrays beyond the limit,
/// out of line so that the common path stays a short vectorised loop.
#[cold]
#[inline(never)]
fn sin_cos_each<const M: usize>(x: &[f64; M]) -> ([f64; M], [f64; M]) {
    let mut s = [0.0; M];
    let mut c = [0.0; M];
    for j in 0..M {
        (s[j], c[j]) = sin_cos(x[j]);
    }
    (s, c)
}

/// atan(k/16) for k = 0..=16, each the double nearest the exact value.
const ATAN_SIXTEENTHS: [f64; 17] = [
    0.0,
    0.06241880999595735,
    0.12435499454676144,
    0.18534794999569476,
    0.24497866312686414,
    0.3028848683749714,
    0.35877067027057225,
    0.4124104415973873,
    0.4636476090008061,
    0.5123894603107377,
    0.5585993153435624,
    0.6022873461349642,
    0.6435011087932844,
    0.6823165548747481,
    0.7188299996216245,
    0.7531512809621944,
    FRAC_PI_4,
];

/// atan(t) for t in [0, 1].
#[inline(always)]
fn atan_unit(t: f64) -> f64 {
    let k = round_to_nearest(t * 16.0);
    let c = k * 0.0625;
    let u = (t - c) / (1.0 + t * c);
    let z = u * u;
    let series = u
        * (1.0
            + z * (-1.0 / 3.0
                + z * (1.0 / 5.0 + z * (-1.0 / 7.0 + z * (1.0 / 9.0 + z * (-1.0 / 11.0))))));
    ATAN_SIXTEENTHS[(k as usize).min(16)] + series
}

/// `atan2(y, x)` in (−π, π], rad, within a few ulp of libm (which handles zeros,
/// infinities and NaN here).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let big = ax.max(ay);
    if !(big.is_finite() && big > 0.0 && ax.min(ay) > big * 1e-300) {
        return y.atan2(x);
    }
    let a = if ay <= ax {
        atan_unit(ay / ax)
    } else {
        std::f64::consts::FRAC_PI_2 - atan_unit(ax / ay)
    };
    let a = if x < 0.0 { PI - a } else { a };
    if y < 0.0 { -a } else { a }
}

/// Wraps an angle into (−π, π] (rad) without `fmod`.
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    if !angle.is_finite() {
        return f64::NAN;
    }
    if angle.abs() >= 1e15 {
        // Too large for `round_to_nearest`; rare enough for libm.
        let a = angle % TAU;
        return if a > PI {
            a - TAU
        } else if a <= -PI {
            a + TAU
        } else {
            a
        };
    }
    let turns = round_to_nearest(angle / TAU);
    let a = angle - turns * TAU;
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform deviates in [−0.5, 0.5) from an xorshift64 generator seeded with `state`.
    fn centred_units(mut state: u64) -> impl Iterator<Item = f64> {
        std::iter::repeat_with(move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
    }

    /// Property: `round_to_nearest` is `f64::round_ties_even` below 2⁵¹, ties
    /// included, and keeps NaN.
    #[test]
    fn round_to_nearest_is_round_ties_even() {
        for (i, unit) in centred_units(0x2545_f491_4f6c_dd1d)
            .take(100_000)
            .enumerate()
        {
            let x = unit * 2f64.powi(i as i32 % 52);
            assert_eq!(round_to_nearest(x), x.round_ties_even(), "{x:e}");
        }
        for x in [0.5, 1.5, 2.5, -0.5, -2.5, 1_125_899_906_842_624.5] {
            assert_eq!(round_to_nearest(x), x.round_ties_even(), "{x}");
        }
        assert!(round_to_nearest(f64::NAN).is_nan());
    }

    #[test]
    fn sin_cos_matches_libm_to_an_ulp() {
        // Protects the fast pair against libm over the joint range and beyond,
        // including quadrant boundaries.
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * i as f64 / n as f64;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        for k in -64..=64 {
            for d in [-1e-12, 1e-12] {
                let x = k as f64 * std::f64::consts::FRAC_PI_4 + d;
                let (s, c) = sin_cos(x);
                worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            }
        }
        assert!(worst <= 2.3e-16, "worst error {worst}");
        assert_eq!(sin_cos(std::f64::consts::FRAC_PI_2), (1.0, 0.0));
        assert_eq!(sin_cos(-std::f64::consts::PI), (-0.0, -1.0));
        assert_eq!(sin_cos(1e-300), (1e-300, 1.0));
        assert_eq!(sin_cos(1e7), 1e7f64.sin_cos());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    /// Property: the branch-free pair is [`sin_cos`] bit for bit below the libm
    /// fallback's limit (quadrant boundaries and the snap to exact values included),
    /// non-finite angles give NaN, and the array form is the element-wise pair for any
    /// angles.
    #[test]
    fn moderate_pair_is_the_fast_pair_without_its_branch() {
        for (i, unit) in centred_units(0x9e37_79b9_7f4a_7c15)
            .take(100_000)
            .enumerate()
        {
            let x = unit * 2.0 * 10f64.powi(i as i32 % 6) * 0.79;
            assert_eq!(sin_cos_moderate(x), sin_cos(x), "{x:e}");
        }
        for k in -64..=64 {
            for d in [-1e-15, -1e-16, 0.0, 1e-16, 1e-15] {
                let x = k as f64 * std::f64::consts::FRAC_PI_2 + d;
                assert_eq!(sin_cos_moderate(x), sin_cos(x), "{k} {d:e}");
            }
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos_moderate(x);
            assert!(s.is_nan() && c.is_nan());
        }
        let x = [-123.4, -0.3, 0.0, 7.7, 150.25, 1e-300, -5e5];
        let (s, c) = sin_cos_array(&x);
        for j in 0..x.len() {
            assert_eq!((s[j], c[j]), sin_cos(x[j]));
        }
        // One angle beyond the limit (or NaN) sends the whole array through libm's
        // fallback where needed: still the element-wise pairs.
        for odd in [1e7, -3e9, f64::NAN, f64::INFINITY] {
            let x = [0.5, odd, -2.0];
            let (s, c) = sin_cos_array(&x);
            for j in 0..x.len() {
                let (es, ec) = sin_cos(x[j]);
                assert!(s[j].to_bits() == es.to_bits() || (s[j].is_nan() && es.is_nan()));
                assert!(c[j].to_bits() == ec.to_bits() || (c[j].is_nan() && ec.is_nan()));
            }
        }
    }

    #[test]
    fn atan2_matches_libm_to_a_few_ulp() {
        // Protects the fast atan2 in every quadrant, on the axes and near the diagonals.
        let mut worst: f64 = 0.0;
        let n = 400;
        for i in 0..n {
            for j in 0..n {
                let x = -2.0 + 4.0 * i as f64 / (n - 1) as f64;
                let y = -2.0 + 4.0 * j as f64 / (n - 1) as f64;
                for (y, x) in [(y, x), (y * 1e-7, x), (y, x * 1e-7), (y * 300.0, x)] {
                    worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
                }
            }
        }
        assert!(worst <= 4.5e-16, "worst error {worst}");
        for (y, x) in [
            (0.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (f64::NAN, 1.0),
            (1.0, f64::INFINITY),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "{y} {x}");
        }
    }

    #[test]
    fn wrap_matches_the_fmod_definition() {
        // Protects (−π, π] wrapping against the plain fmod definition.
        for i in -5000..=5000 {
            let x = i as f64 * 0.0137 + 1e-3;
            let w = wrap_angle(x);
            assert!(w > -PI && w <= PI);
            assert!(((w - x) / TAU - ((w - x) / TAU).round()).abs() < 1e-12);
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!(wrap_angle(f64::INFINITY).is_nan());
    }
}
