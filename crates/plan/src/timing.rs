//! Time laws: the quintic rest-to-rest blend used for every segment of a plan.
//!
//! `σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]` has zero first and second derivatives
//! at both ends, so segments joined at rest have continuous velocity and
//! acceleration. Its peak rate is `σ'(½) = 15/8` and its peak acceleration
//! `σ''(½ ∓ √3/6) = ±10/√3`.

/// Peak of `σ'(τ)`: a move of size Δ in time T peaks at `1.875 Δ / T`.
pub const QUINTIC_PEAK_RATE: f64 = 1.875;
/// Peak of `|σ''(τ)|`: a move of size Δ in time T peaks at `(10/√3) Δ / T²`.
pub const QUINTIC_PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;

/// The quintic blend `σ(τ)` and its derivatives `σ'(τ)`, `σ''(τ)`; τ clamped to [0, 1].
#[inline]
pub fn quintic(tau: f64) -> (f64, f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    let t3 = t2 * t;
    (
        t3 * (10.0 + t * (-15.0 + 6.0 * t)),
        30.0 * t2 * (1.0 - t) * (1.0 - t),
        60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
    )
}

/// The shortest duration (s), rounded up to whole sample periods, for a quintic move
/// of size `delta` whose peak rate stays within `rate_limit` and whose peak
/// acceleration stays within `acceleration_limit` (both per second, same unit as
/// `delta`); at least one sample period.
pub fn quintic_duration(
    delta: f64,
    rate_limit: f64,
    acceleration_limit: f64,
    sample_period_s: f64,
) -> f64 {
    let by_rate = QUINTIC_PEAK_RATE * delta.abs() / rate_limit;
    let by_acceleration = (QUINTIC_PEAK_ACCELERATION * delta.abs() / acceleration_limit).sqrt();
    let t = by_rate.max(by_acceleration).max(sample_period_s);
    (t / sample_period_s).ceil() * sample_period_s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the blend starts and ends at rest and its peaks are the documented constants.
    #[test]
    fn quintic_is_rest_to_rest_with_documented_peaks() {
        assert_eq!(quintic(0.0), (0.0, 0.0, 0.0));
        let (s, v, a) = quintic(1.0);
        assert!((s - 1.0).abs() < 1e-15 && v.abs() < 1e-15 && a.abs() < 1e-12);
        let (mut peak_v, mut peak_a) = (0.0f64, 0.0f64);
        for i in 0..=100_000 {
            let (_, v, a) = quintic(i as f64 / 100_000.0);
            peak_v = peak_v.max(v);
            peak_a = peak_a.max(a.abs());
        }
        assert!((peak_v - QUINTIC_PEAK_RATE).abs() < 1e-9);
        assert!((peak_a - QUINTIC_PEAK_ACCELERATION).abs() < 1e-6);
    }
}
