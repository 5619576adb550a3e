//! Discrete linear filters at the control period: the first-order lag and the
//! second-order Butterworth low-pass of thesis §3.6.2–3.6.3.
//!
//! # Discretisation
//!
//! - **First-order lag** `1/(1 + τs)` (Eq. 3.8): the exact zero-order-hold (step
//!   invariant) equivalent, `y[k+1] = a·y[k] + (1 − a)·x[k]` with `a = e^{−T/τ}`,
//!   i.e. `H(z) = (1 − a) z⁻¹ / (1 − a z⁻¹)`. The force sample is held over the
//!   period, so this is not an approximation: the output equals the continuous
//!   filter's at every sample instant. Its pole `a` lies in (0, 1) for every τ > 0,
//!   so a short τ typed in by mistake (τ ≈ T) still gives a smooth, non-ringing lag,
//!   which Tustin's pole `(2τ − T)/(2τ + T)` does not (it turns negative for τ < T/2).
//!   The price is the hold's own delay: the output at sample k depends on inputs up
//!   to k − 1, one period (2 ms) of lag, negligible against τ = 2.45 s.
//! - **Butterworth** `ω_c² / (s² + √2 ω_c s + ω_c²)` (Eq. 3.9): Tustin
//!   (`s = K (z − 1)/(z + 1)`) pre-warped at ω_c, `K = ω_c / tan(ω_c T/2)`, so the
//!   discrete filter has exactly the continuous gain and phase at the cut-off and
//!   `H_d(e^{jωT}) = H_c(j K tan(ωT/2))` everywhere: the frequency axis is warped,
//!   the shape is not. Here pre-warping matters, since the thesis's pass-band edges
//!   reach 63 (rad/s or Hz, see [`crate::force_law`]) where plain Tustin would move
//!   the cut-off by several per cent.
//!
//! Filters keep their state in a few `f64`s and never allocate.

use std::f64::consts::{PI, SQRT_2};

use nalgebra::Complex;

use crate::error::{GainError, positive};

/// The cut-off ω_c of an order-`order` Butterworth low-pass whose gain at the
/// pass-band edge `f_p` is `k_p_db` (thesis Eq. 3.10):
///
/// `ω_c = f_p / (10^{−K_p/10} − 1)^{1/(2N)}`
///
/// It follows from the Butterworth magnitude `|H(jω)|² = 1/(1 + (ω/ω_c)^{2N})`
/// set equal to `10^{K_p/10}` at ω = f_p, so `K_p` is the (negative) gain in dB at
/// the edge — the thesis calls it the attenuation, but its formula needs `K_p < 0`.
/// `K_p = −10·log₁₀2 ≈ −3.0103 dB` gives ω_c = f_p, the half-power convention of
/// MATLAB's `butter` and of Simulink's Analog Filter Design block. The result has
/// the unit of `f_p`. Returns NaN unless `k_p_db < 0` and `order ≥ 1`.
pub fn butterworth_cutoff(f_p: f64, k_p_db: f64, order: u32) -> f64 {
    if k_p_db.is_nan() || k_p_db >= 0.0 || order == 0 {
        return f64::NAN;
    }
    let excess = 10f64.powf(-k_p_db / 10.0) - 1.0;
    f_p / excess.powf(1.0 / (2.0 * order as f64))
}

/// `z = e^{jωT}`, the point on the unit circle where a discrete filter's
/// frequency response at ω (rad/s) is read.
fn unit_circle(omega_rad_s: f64, period_s: f64) -> Complex<f64> {
    Complex::from_polar(1.0, omega_rad_s * period_s)
}

/// The first-order lag `1/(1 + τs)` of thesis Eq. 3.8, discretised exactly for a
/// zero-order-held input (see the module docs).
///
/// Unit gain at DC: the output has the input's unit (N for a force error).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrderLag {
    /// Pole `a = e^{−T/τ}`.
    pole: f64,
    /// Time constant τ, s.
    tau_s: f64,
    /// Sample period T, s.
    period_s: f64,
    /// Output at the current sample, `y[k]`.
    state: f64,
}

impl FirstOrderLag {
    /// A lag with time constant `tau_s` (s) sampled every `period_s` (s), at rest.
    ///
    /// Errors name `tau` when τ is not a finite number above 0 and `period` when T
    /// is not.
    pub fn new(tau_s: f64, period_s: f64) -> Result<Self, GainError> {
        positive("tau", tau_s, " s")?;
        positive("period", period_s, " s")?;
        Ok(Self {
            pole: (-period_s / tau_s).exp(),
            tau_s,
            period_s,
            state: 0.0,
        })
    }

    /// The pole `a = e^{−T/τ}` of the discrete filter.
    pub fn pole(&self) -> f64 {
        self.pole
    }

    /// Time constant τ, s.
    pub fn tau_s(&self) -> f64 {
        self.tau_s
    }

    /// The output at the current sample, `y[k]`.
    pub fn output(&self) -> f64 {
        self.state
    }

    /// Returns `y[k]` and advances the state with the input `x[k]` held over the
    /// coming period: `y[k+1] = a·y[k] + (1 − a)·x[k]`.
    #[inline]
    pub fn step(&mut self, input: f64) -> f64 {
        let y = self.state;
        self.state = self.pole * y + (1.0 - self.pole) * input;
        y
    }

    /// Sets the output (and so the state) to `value`, e.g. the steady state of a
    /// constant input.
    pub fn reset(&mut self, value: f64) {
        self.state = value;
    }

    /// `H(e^{jωT}) = (1 − a) z⁻¹ / (1 − a z⁻¹)` at ω (rad/s).
    pub fn frequency_response(&self, omega_rad_s: f64) -> Complex<f64> {
        let z_inv = unit_circle(omega_rad_s, self.period_s).inv();
        z_inv * (1.0 - self.pole) / (Complex::new(1.0, 0.0) - z_inv * self.pole)
    }
}

/// A second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)` in
/// transposed direct form II (two states, well conditioned at low ω_c·T).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    period_s: f64,
    s1: f64,
    s2: f64,
}

impl Biquad {
    /// Numerator `b0 b1 b2`, denominator `1 a1 a2`.
    pub fn coefficients(&self) -> ([f64; 3], [f64; 2]) {
        (self.b, self.a)
    }

    /// Returns `y[k]` for the input `x[k]` (direct feed-through: `b0 ≠ 0`).
    #[inline]
    pub fn step(&mut self, input: f64) -> f64 {
        let y = self.b[0] * input + self.s1;
        self.s1 = self.b[1] * input - self.a[0] * y + self.s2;
        self.s2 = self.b[2] * input - self.a[1] * y;
        y
    }

    /// Puts the section in the steady state of a constant input `input` (for a
    /// unit-DC-gain low-pass the output is then `input` too).
    pub fn reset_steady(&mut self, input: f64) {
        let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let y = dc * input;
        self.s2 = self.b[2] * input - self.a[1] * y;
        self.s1 = self.b[1] * input - self.a[0] * y + self.s2;
    }

    /// `H(e^{jωT})` at ω (rad/s).
    pub fn frequency_response(&self, omega_rad_s: f64) -> Complex<f64> {
        let z1 = unit_circle(omega_rad_s, self.period_s).inv();
        let z2 = z1 * z1;
        let one = Complex::new(1.0, 0.0);
        (one * self.b[0] + z1 * self.b[1] + z2 * self.b[2])
            / (one + z1 * self.a[0] + z2 * self.a[1])
    }
}

/// The second-order Butterworth low-pass of thesis Eq. 3.9, Tustin-discretised
/// with pre-warping at its cut-off (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Butterworth2 {
    section: Biquad,
    cutoff_rad_s: f64,
}

impl Butterworth2 {
    /// A filter with cut-off `cutoff_rad_s` (ω_c, rad/s) sampled every `period_s`.
    ///
    /// ω_c must lie strictly between 0 and the Nyquist frequency π/T: at π/T the
    /// pre-warp `tan(ω_c T/2)` is infinite.
    pub fn new(cutoff_rad_s: f64, period_s: f64) -> Result<Self, GainError> {
        positive("period", period_s, " s")?;
        let nyquist = PI / period_s;
        if !(cutoff_rad_s.is_finite() && cutoff_rad_s > 0.0 && cutoff_rad_s < nyquist) {
            return Err(GainError::new(
                "omega_c",
                cutoff_rad_s,
                format!(
                    "a cut-off above 0 and below the Nyquist frequency {nyquist} rad/s ({} Hz)",
                    0.5 / period_s
                ),
            ));
        }
        // s = K(z−1)/(z+1) with K = ω_c/tan(ω_c T/2): in units of ω_c the
        // substitution is s/ω_c = (z−1)/(k(z+1)), k = tan(ω_c T/2).
        let k = (cutoff_rad_s * period_s / 2.0).tan();
        let k2 = k * k;
        let norm = 1.0 / (1.0 + SQRT_2 * k + k2);
        let b0 = k2 * norm;
        Ok(Self {
            section: Biquad {
                b: [b0, 2.0 * b0, b0],
                a: [2.0 * (k2 - 1.0) * norm, (1.0 - SQRT_2 * k + k2) * norm],
                period_s,
                s1: 0.0,
                s2: 0.0,
            },
            cutoff_rad_s,
        })
    }

    /// The cut-off ω_c, rad/s.
    pub fn cutoff_rad_s(&self) -> f64 {
        self.cutoff_rad_s
    }

    /// The Tustin pre-warp constant `K = ω_c / tan(ω_c T/2)`, 1/s: the discrete
    /// response at ω is the continuous one at `K·tan(ωT/2)`.
    pub fn prewarp_constant(&self) -> f64 {
        self.cutoff_rad_s / (self.cutoff_rad_s * self.section.period_s / 2.0).tan()
    }

    /// The underlying second-order section.
    pub fn section(&self) -> &Biquad {
        &self.section
    }

    /// Returns `y[k]` for the input `x[k]`.
    #[inline]
    pub fn step(&mut self, input: f64) -> f64 {
        self.section.step(input)
    }

    /// Puts the filter in the steady state of a constant input.
    pub fn reset_steady(&mut self, input: f64) {
        self.section.reset_steady(input);
    }

    /// `H(e^{jωT})` at ω (rad/s).
    pub fn frequency_response(&self, omega_rad_s: f64) -> Complex<f64> {
        self.section.frequency_response(omega_rad_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.002;

    /// `1/(1 + jωτ)`, the continuous first-order lag.
    fn lag_c(omega: f64, tau: f64) -> Complex<f64> {
        Complex::new(1.0, omega * tau).inv()
    }

    /// `1/((jω/ω_c)² + √2 (jω/ω_c) + 1)`, the continuous Butterworth.
    fn bw_c(omega: f64, wc: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega / wc);
        (s * s + s * SQRT_2 + 1.0).inv()
    }

    #[test]
    fn eq_3_10_inverts_the_butterworth_magnitude() {
        // Protects the reading of Eq. 3.10: at f_p the designed filter has gain K_p dB,
        // and K_p = −3.0103 dB puts the cut-off at f_p itself.
        for (f_p, k_p) in [(12.6, -3.0), (12.6, -1.76), (63.0, -0.5), (6.3, -6.0)] {
            let wc = butterworth_cutoff(f_p, k_p, 2);
            let gain_db = 20.0 * bw_c(f_p, wc).norm().log10();
            assert!((gain_db - k_p).abs() < 1e-9, "{f_p} {k_p}: {gain_db}");
        }
        let half_power = -10.0 * 2f64.log10();
        assert!((butterworth_cutoff(12.6, half_power, 2) - 12.6).abs() < 1e-12);
        // The thesis's pairing "cut-off 15, pass-band edge 12.6" is K_p ≈ −1.76 dB.
        assert!((butterworth_cutoff(12.6, -1.755, 2) - 15.0).abs() < 0.01);
        assert!(butterworth_cutoff(12.6, 3.0, 2).is_nan());
        assert!(butterworth_cutoff(12.6, 0.0, 2).is_nan());
    }

    #[test]
    fn lag_step_is_exact_at_the_samples() {
        // Protects the ZOH discretisation: y[k] = 1 − e^{−kT/τ} for a unit step at k = 0.
        for tau in [2.45, 0.06, 0.002, 0.0005] {
            let mut f = FirstOrderLag::new(tau, T).unwrap();
            for k in 0..5000 {
                let y = f.step(1.0);
                let exact = 1.0 - (-(k as f64) * T / tau).exp();
                assert!((y - exact).abs() < 1e-12, "tau {tau} k {k}: {y} vs {exact}");
            }
        }
    }

    #[test]
    fn lag_frequency_response_is_the_continuous_one_plus_the_hold() {
        // Protects the lag's gain and phase: within O((ωT)²) of 1/(1+jωτ) once the
        // zero-order hold's half-period delay e^{−jωT/2} is accounted for
        // (the residue is second order: ωT·(ωT + T/τ)).
        for tau in [2.45, 0.25, 0.06] {
            let f = FirstOrderLag::new(tau, T).unwrap();
            for omega in [0.01, 0.1, 1.0 / tau, 1.0, 10.0, 50.0, 150.0] {
                let d = f.frequency_response(omega);
                let c = lag_c(omega, tau) * Complex::from_polar(1.0, -omega * T / 2.0);
                // The hold's aliasing leaves a second-order residue in ωT and T/τ.
                let wt = omega * T;
                let tol = wt * (wt + T / tau);
                let mag_err = (d.norm() / c.norm() - 1.0).abs();
                let phase_err = (d.arg() - c.arg()).abs();
                assert!(mag_err < tol, "tau {tau} ω {omega}: |H| off by {mag_err}");
                assert!(
                    phase_err < tol,
                    "tau {tau} ω {omega}: phase off by {phase_err}"
                );
            }
        }
    }

    #[test]
    fn butterworth_matches_the_continuous_filter_on_the_warped_axis() {
        // Protects the Tustin design: H_d(e^{jωT}) = H_c(jK tan(ωT/2)) to rounding,
        // the exact gain and phase at ω_c (pre-warping), and within the warp error of
        // H_c(jω) below ω_c.
        for wc in [6.3, 15.0, 79.2, 395.8] {
            let f = Butterworth2::new(wc, T).unwrap();
            let k = f.prewarp_constant();
            for omega in [0.1, 1.0, 0.5 * wc, wc, 2.0 * wc, 600.0] {
                let d = f.frequency_response(omega);
                let warped = bw_c(k * (omega * T / 2.0).tan(), wc);
                assert!((d - warped).norm() < 1e-9, "ωc {wc} ω {omega}");
            }
            let at_wc = f.frequency_response(wc) - bw_c(wc, wc);
            assert!(at_wc.norm() < 1e-9, "ωc {wc}: {at_wc}");
            for omega in [0.1, 1.0, 0.25 * wc, 0.5 * wc, 0.9 * wc] {
                let d = f.frequency_response(omega);
                let c = bw_c(omega, wc);
                // The warped frequency differs from ω by a relative (ω_cT)²/12 at most.
                let tol = 2.0 * (wc * T).powi(2) / 12.0 + 1e-12;
                assert!((d.norm() - c.norm()).abs() < tol, "ωc {wc} ω {omega}");
                assert!((d.arg() - c.arg()).abs() < 2.0 * tol, "ωc {wc} ω {omega}");
            }
        }
    }

    #[test]
    fn butterworth_step_follows_the_closed_form() {
        // Protects the Butterworth's step response: y(t) = 1 − e^{−ζω_c t}(cos ω_d t +
        // ζ/√(1−ζ²) sin ω_d t), ζ = 1/√2, within the Tustin error of a few ω_c·T per cent.
        for wc in [6.3, 15.0, 79.2] {
            let mut f = Butterworth2::new(wc, T).unwrap();
            let zeta = 1.0 / SQRT_2;
            let wd = wc * (1.0 - zeta * zeta).sqrt();
            let mut worst: f64 = 0.0;
            for k in 0..(10.0 / wc / T) as usize {
                let t = k as f64 * T;
                let y = f.step(1.0);
                let exact = 1.0
                    - (-zeta * wc * t).exp()
                        * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
                worst = worst.max((y - exact).abs());
            }
            assert!(worst < 0.5 * wc * T, "ωc {wc}: worst step error {worst}");
        }
    }

    #[test]
    fn butterworth_rejects_cutoffs_at_or_beyond_nyquist() {
        // Protects validation: ω_c ≥ π/T has no Tustin design, and the error says so.
        let e = Butterworth2::new(PI / T, T).unwrap_err();
        assert!(e.to_string().contains("Nyquist"), "{e}");
        assert!(Butterworth2::new(-1.0, T).is_err());
        assert!(Butterworth2::new(f64::NAN, T).is_err());
        assert!(
            FirstOrderLag::new(-2.45, T)
                .unwrap_err()
                .to_string()
                .starts_with("tau is -2.45")
        );
    }

    #[test]
    fn steady_reset_starts_without_a_transient() {
        // Protects reset_steady: a filter reset to a constant input stays on it.
        let mut f = Butterworth2::new(15.0, T).unwrap();
        f.reset_steady(-8.66);
        for _ in 0..100 {
            // 1 + a1 + a2 ≈ 9e-4 at ω_cT = 0.03, so the DC gain is 1 to ~1e-12 only.
            assert!((f.step(-8.66) + 8.66).abs() < 1e-9);
        }
    }
}
