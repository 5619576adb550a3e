//! The force laws of thesis §3.6: what turns the force error `e_f = S_f − f` (N)
//! into the force action `u_f` (N) that the impedance factor scales into a
//! position offset, `p_o = S_p + u_f / K_t` (Eq. 3.6b).
//!
//! | law | thesis | continuous | discrete (T = 2 ms) |
//! | --- | --- | --- | --- |
//! | [`ForceLaw::Fo`] | Eq. 3.8 | `1/(1 + τs)` | exact zero-order hold ([`FirstOrderLag`]) |
//! | [`ForceLaw::Bw`] | Eq. 3.9–3.10 | `ω_c²/(s² + √2ω_c s + ω_c²)` | Tustin pre-warped at ω_c ([`Butterworth2`]) |
//! | [`ForceLaw::Pi`] | Eq. 3.7 | `KP_f + KI_f/s` | Tustin (trapezoidal) integral, clamping anti-windup |
//! | [`ForceLaw::Fopi`] | Eq. 3.11 | `(KP_f + KI_f/s)/(1 + τs)` | exact zero-order hold of both states, clamping anti-windup |
//!
//! # Units of `u_f`
//!
//! Every law has unit DC gain from N to N in its filter part (FO, BW) or a
//! dimensionless `KP_f` and an `KI_f` in 1/s (PI, FOPI), so `u_f` is in newtons and
//! the impedance factor `K_t` is a stiffness in **N/mm**: `u_f / K_t` is the
//! position offset in mm. This is the only reading under which the thesis's
//! numbers hang together: with K_t = 0.25 N/mm the 8.66 N setpoint error before
//! contact moves p_o 35 mm towards the bowl, the same order as the 5–7 mm position
//! RMSEs and 24 mm at K_t = 0.125 of Table 5.1, whereas N/m (or u_f/K_t in m)
//! would move it 35 m.
//!
//! # Anti-windup
//!
//! Every law's output is clipped to ±`limit` (N), the largest position offset the
//! controller allows times K_t. The integrators of PI and FOPI use *clamping*
//! (conditional integration): a sample whose integral increment would push an
//! output that is already at the limit further out is not integrated, and the
//! integral term itself never exceeds the limit, `|KI_f·I| ≤ limit`. So the
//! integral never winds up, and the output leaves the limit the sample the error
//! changes sign. Clamping was chosen over back-calculation because it has no extra
//! tracking gain to tune and is exact about the bound.

use std::f64::consts::TAU;

use nalgebra::Complex;

use crate::error::{GainError, non_negative, positive};
use crate::filters::{Butterworth2, FirstOrderLag, butterworth_cutoff};

/// The unit of the Butterworth pass-band edge `f_p` as typed in.
///
/// The thesis prints `f_p` as "Hz" (Table 5.8: 6.3, 12.6, 63), but its filter was
/// Simulink's Analog Filter Design block, whose pass-band edge is in rad/s, and the
/// printed values are 2π × (1, 2, 10), the text's "cut-off 15 … time constant
/// 0.06 s" is 1/15 s only in rad/s. So [`FrequencyUnit::RadPerSecond`] is the
/// reading that reproduces the filter the thesis ran; [`FrequencyUnit::Hertz`]
/// takes the label at its word.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FrequencyUnit {
    /// rad/s (the Simulink block's unit; default).
    #[default]
    RadPerSecond,
    /// Hz.
    Hertz,
}

impl FrequencyUnit {
    /// rad/s per unit.
    pub fn rad_s_per_unit(self) -> f64 {
        match self {
            FrequencyUnit::RadPerSecond => 1.0,
            FrequencyUnit::Hertz => TAU,
        }
    }

    fn name(self) -> &'static str {
        match self {
            FrequencyUnit::RadPerSecond => "rad/s",
            FrequencyUnit::Hertz => "Hz",
        }
    }
}

/// Gain at the pass-band edge of the half-power convention, dB (`−10 log₁₀ 2`):
/// with it Eq. 3.10 gives ω_c = f_p.
pub const HALF_POWER_DB: f64 = -3.010_299_956_639_812;

/// One axis's force law with its gains in the thesis's names and units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForceLaw {
    /// First-order filter, Eq. 3.8: `u_f = e_f / (1 + τs)`.
    Fo {
        /// Time constant τ, s (thesis: 2.45).
        tau_s: f64,
    },
    /// Second-order Butterworth low-pass, Eq. 3.9, with ω_c from Eq. 3.10.
    Bw {
        /// Pass-band edge `f_p`, in `unit` (thesis Table 5.8: 6.3, 12.6, 63).
        f_p: f64,
        /// `K_p`: gain at `f_p`, dB, negative (see [`butterworth_cutoff`]);
        /// [`HALF_POWER_DB`] makes ω_c = f_p.
        k_p_db: f64,
        /// Unit of `f_p` (see [`FrequencyUnit`]).
        unit: FrequencyUnit,
    },
    /// PI force control, Eq. 3.7: `u_f = KP_f e_f + KI_f ∫e_f dt`.
    Pi {
        /// `KP_f`, N/N.
        kp_f: f64,
        /// `KI_f`, 1/s.
        ki_f: f64,
    },
    /// FO filter then PI, Eq. 3.11: `u_f = KP_f g + KI_f ∫g dt`, `g = e_f/(1 + τs)`.
    Fopi {
        /// `KP_f`, N/N.
        kp_f: f64,
        /// `KI_f`, 1/s.
        ki_f: f64,
        /// Time constant τ, s.
        tau_s: f64,
    },
}

impl ForceLaw {
    /// The Butterworth of Eq. 3.9 with pass-band edge `f_p` in rad/s and the
    /// half-power edge gain, so ω_c = f_p (what Simulink's block designs).
    pub fn bw(f_p_rad_s: f64) -> Self {
        ForceLaw::Bw {
            f_p: f_p_rad_s,
            k_p_db: HALF_POWER_DB,
            unit: FrequencyUnit::RadPerSecond,
        }
    }

    /// The thesis's short name: `FO`, `BW`, `PI`, `FOPI`.
    pub fn name(&self) -> &'static str {
        match self {
            ForceLaw::Fo { .. } => "FO",
            ForceLaw::Bw { .. } => "BW",
            ForceLaw::Pi { .. } => "PI",
            ForceLaw::Fopi { .. } => "FOPI",
        }
    }
}

/// PI with a trapezoidal integral and clamping anti-windup (Eq. 3.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiLaw {
    kp_f: f64,
    ki_f: f64,
    period_s: f64,
    limit: f64,
    /// `∫e dt`, N·s.
    integral: f64,
    previous_error: f64,
}

impl PiLaw {
    /// The integral `∫e_f dt` so far, N·s.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// `u[k] = KP_f e[k] + KI_f I[k]`, `I[k] = I[k−1] + T (e[k] + e[k−1])/2`,
    /// clipped to ±limit with the integral clamped (module docs).
    #[inline]
    pub fn step(&mut self, error: f64) -> f64 {
        let increment = 0.5 * self.period_s * (error + self.previous_error);
        self.previous_error = error;
        let proportional = self.kp_f * error;
        if self.ki_f > 0.0 {
            let trial = proportional + self.ki_f * (self.integral + increment);
            let winding_up =
                (trial > self.limit && increment > 0.0) || (trial < -self.limit && increment < 0.0);
            if !winding_up {
                let bound = self.limit / self.ki_f;
                self.integral = (self.integral + increment).clamp(-bound, bound);
            }
        }
        (proportional + self.ki_f * self.integral).clamp(-self.limit, self.limit)
    }

    /// `KP_f + KI_f (T/2)(1 + z⁻¹)/(1 − z⁻¹)` at z = e^{jωT} (no clipping).
    pub fn frequency_response(&self, omega_rad_s: f64) -> Complex<f64> {
        let z1 = Complex::from_polar(1.0, -omega_rad_s * self.period_s);
        let one = Complex::new(1.0, 0.0);
        one * self.kp_f + (one + z1) / (one - z1) * (self.ki_f * 0.5 * self.period_s)
    }
}

/// FO filter then PI (Eq. 3.11), both states discretised exactly for a held input.
///
/// With `x` the lag's output and `I = ∫x dt`, over one period of constant input e:
/// `x[k+1] = a x[k] + (1 − a) e[k]` and
/// `I[k+1] = I[k] + τ(1 − a) x[k] + (T − τ(1 − a)) e[k]`, `a = e^{−T/τ}`
/// (the integral of the exponential approach). Output `u[k] = KP_f x[k] + KI_f I[k]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FopiLaw {
    kp_f: f64,
    ki_f: f64,
    pole: f64,
    /// `τ(1 − a)`, s.
    gain_state: f64,
    /// `T − τ(1 − a)`, s.
    gain_input: f64,
    limit: f64,
    filtered: f64,
    integral: f64,
}

impl FopiLaw {
    /// The integral `∫g dt` of the filtered error so far, N·s.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Returns `u[k]` and advances both states with `e[k]` held (see the type docs).
    #[inline]
    pub fn step(&mut self, error: f64) -> f64 {
        let x = self.filtered;
        let u = self.kp_f * x + self.ki_f * self.integral;
        let increment = self.gain_state * x + self.gain_input * error;
        if self.ki_f > 0.0 {
            let trial = self.kp_f * x + self.ki_f * (self.integral + increment);
            let winding_up =
                (trial > self.limit && increment > 0.0) || (trial < -self.limit && increment < 0.0);
            if !winding_up {
                let bound = self.limit / self.ki_f;
                self.integral = (self.integral + increment).clamp(-bound, bound);
            }
        }
        self.filtered = self.pole * x + (1.0 - self.pole) * error;
        u.clamp(-self.limit, self.limit)
    }

    /// `U/E` at z = e^{jωT} of the state equations above (no clipping).
    pub fn frequency_response(&self, omega_rad_s: f64, period_s: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, omega_rad_s * period_s);
        let one = Complex::new(1.0, 0.0);
        let x = (one * (1.0 - self.pole)) / (z - self.pole);
        let i = (x * self.gain_state + self.gain_input) / (z - one);
        x * self.kp_f + i * self.ki_f
    }
}

/// A force law ready to run at the control period: one per axis, state included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DiscreteForceLaw {
    /// [`ForceLaw::Fo`].
    Fo {
        /// The lag.
        lag: FirstOrderLag,
        /// Output clip, N.
        limit: f64,
    },
    /// [`ForceLaw::Bw`].
    Bw {
        /// The filter.
        filter: Butterworth2,
        /// Output clip, N.
        limit: f64,
    },
    /// [`ForceLaw::Pi`].
    Pi(PiLaw),
    /// [`ForceLaw::Fopi`].
    Fopi(FopiLaw),
}

impl DiscreteForceLaw {
    /// Validates `law` and discretises it for `period_s` with the output clipped to
    /// ±`limit_n` (N; `f64::INFINITY` for no clip). `axis` names the axis in
    /// errors, e.g. `"x"`.
    ///
    /// Allowed: τ, `KP_f`, `KI_f` finite (τ > 0, gains ≥ 0); `K_p` < 0 dB; `f_p`
    /// and the resulting ω_c above 0 and below the Nyquist frequency.
    pub fn new(law: &ForceLaw, period_s: f64, limit_n: f64, axis: &str) -> Result<Self, GainError> {
        positive("period", period_s, " s")?;
        if limit_n.is_nan() || limit_n <= 0.0 {
            return Err(GainError::new(
                format!("force law limit ({axis} axis)"),
                limit_n,
                "a number above 0 N (infinity for none)",
            ));
        }
        let name = |gain: &str| format!("{gain} ({axis} axis)");
        let lag = |tau_s: f64| {
            positive(&name("tau"), tau_s, " s")?;
            FirstOrderLag::new(tau_s, period_s)
        };
        Ok(match *law {
            ForceLaw::Fo { tau_s } => DiscreteForceLaw::Fo {
                lag: lag(tau_s)?,
                limit: limit_n,
            },
            ForceLaw::Bw { f_p, k_p_db, unit } => {
                let nyquist = 0.5 / period_s * TAU / unit.rad_s_per_unit();
                if !(f_p.is_finite() && f_p > 0.0 && f_p < nyquist) {
                    return Err(GainError::new(
                        name("f_p"),
                        f_p,
                        format!(
                            "a pass-band edge above 0 and below the Nyquist frequency {nyquist} {}",
                            unit.name()
                        ),
                    ));
                }
                if !(k_p_db.is_finite() && k_p_db < 0.0) {
                    return Err(GainError::new(
                        name("K_p"),
                        k_p_db,
                        "a finite gain below 0 dB at the pass-band edge (Eq. 3.10 needs K_p < 0; \
                         -3.0103 puts the cut-off at f_p)",
                    ));
                }
                let wc = butterworth_cutoff(f_p, k_p_db, 2) * unit.rad_s_per_unit();
                let filter = Butterworth2::new(wc, period_s).map_err(|e| {
                    GainError::new(
                        name("omega_c from f_p and K_p"),
                        e.value,
                        format!("{} (lower f_p or make K_p more negative)", e.allowed),
                    )
                })?;
                DiscreteForceLaw::Bw {
                    filter,
                    limit: limit_n,
                }
            }
            ForceLaw::Pi { kp_f, ki_f } => DiscreteForceLaw::Pi(PiLaw {
                kp_f: non_negative(&name("KP_f"), kp_f, " N/N")?,
                ki_f: non_negative(&name("KI_f"), ki_f, " 1/s")?,
                period_s,
                limit: limit_n,
                integral: 0.0,
                previous_error: 0.0,
            }),
            ForceLaw::Fopi { kp_f, ki_f, tau_s } => {
                let l = lag(tau_s)?;
                let one_minus_a = -(-period_s / tau_s).exp_m1();
                DiscreteForceLaw::Fopi(FopiLaw {
                    kp_f: non_negative(&name("KP_f"), kp_f, " N/N")?,
                    ki_f: non_negative(&name("KI_f"), ki_f, " 1/s")?,
                    pole: l.pole(),
                    gain_state: tau_s * one_minus_a,
                    gain_input: period_s - tau_s * one_minus_a,
                    limit: limit_n,
                    filtered: 0.0,
                    integral: 0.0,
                })
            }
        })
    }

    /// The force action `u_f[k]` (N) for the force error `e_f[k]` (N).
    #[inline]
    pub fn step(&mut self, error_n: f64) -> f64 {
        match self {
            DiscreteForceLaw::Fo { lag, limit } => lag.step(error_n).clamp(-*limit, *limit),
            DiscreteForceLaw::Bw { filter, limit } => filter.step(error_n).clamp(-*limit, *limit),
            DiscreteForceLaw::Pi(pi) => pi.step(error_n),
            DiscreteForceLaw::Fopi(fopi) => fopi.step(error_n),
        }
    }

    /// Back to rest: every state zero, as at construction.
    pub fn reset(&mut self) {
        match self {
            DiscreteForceLaw::Fo { lag, .. } => lag.reset(0.0),
            DiscreteForceLaw::Bw { filter, .. } => filter.reset_steady(0.0),
            DiscreteForceLaw::Pi(pi) => {
                pi.integral = 0.0;
                pi.previous_error = 0.0;
            }
            DiscreteForceLaw::Fopi(f) => {
                f.filtered = 0.0;
                f.integral = 0.0;
            }
        }
    }

    /// The discrete law's frequency response at z = e^{jωT}, ω in rad/s, before
    /// the output clip.
    pub fn frequency_response(&self, omega_rad_s: f64, period_s: f64) -> Complex<f64> {
        match self {
            DiscreteForceLaw::Fo { lag, .. } => lag.frequency_response(omega_rad_s),
            DiscreteForceLaw::Bw { filter, .. } => filter.frequency_response(omega_rad_s),
            DiscreteForceLaw::Pi(pi) => pi.frequency_response(omega_rad_s),
            DiscreteForceLaw::Fopi(f) => f.frequency_response(omega_rad_s, period_s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.002;

    fn build(law: ForceLaw) -> DiscreteForceLaw {
        DiscreteForceLaw::new(&law, T, f64::INFINITY, "z").unwrap()
    }

    /// The continuous law of each variant at jω, written from the thesis's equations.
    fn continuous(law: &ForceLaw, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let one = Complex::new(1.0, 0.0);
        match *law {
            ForceLaw::Fo { tau_s } => (one + s * tau_s).inv(),
            ForceLaw::Bw { f_p, k_p_db, unit } => {
                let wc = butterworth_cutoff(f_p, k_p_db, 2) * unit.rad_s_per_unit();
                let sn = s / wc;
                (sn * sn + sn * std::f64::consts::SQRT_2 + one).inv()
            }
            ForceLaw::Pi { kp_f, ki_f } => one * kp_f + s.inv() * ki_f,
            ForceLaw::Fopi { kp_f, ki_f, tau_s } => {
                (one * kp_f + s.inv() * ki_f) / (one + s * tau_s)
            }
        }
    }

    #[test]
    fn every_law_matches_its_continuous_frequency_response() {
        // Protects the discretisation of all four laws: gain and phase at several
        // frequencies within O((ωT)²) of the continuous law; the ZOH laws (FO, FOPI)
        // after the hold's half-period delay, Tustin's (BW, PI) as they are.
        // Per law: the lag's τ for the zero-order-hold laws, and the pre-warp
        // frequency of the Tustin ones (0 when not pre-warped).
        let laws = [
            (ForceLaw::Fo { tau_s: 2.45 }, Some(2.45), 0.0),
            (ForceLaw::Fo { tau_s: 0.06 }, Some(0.06), 0.0),
            (ForceLaw::bw(12.6), None, 12.6),
            (
                ForceLaw::Bw {
                    f_p: 6.3,
                    k_p_db: -1.0,
                    unit: FrequencyUnit::Hertz,
                },
                None,
                butterworth_cutoff(6.3, -1.0, 2) * TAU,
            ),
            (
                ForceLaw::Pi {
                    kp_f: 0.3,
                    ki_f: 0.6,
                },
                None,
                0.0,
            ),
            (
                ForceLaw::Pi {
                    kp_f: 0.5,
                    ki_f: 0.0,
                },
                None,
                0.0,
            ),
            (
                ForceLaw::Fopi {
                    kp_f: 0.3,
                    ki_f: 0.8,
                    tau_s: 2.45,
                },
                Some(2.45),
                0.0,
            ),
            (
                ForceLaw::Fopi {
                    kp_f: 0.3,
                    ki_f: 0.6,
                    tau_s: 0.25,
                },
                Some(0.25),
                0.0,
            ),
        ];
        for (law, held_tau, prewarp) in laws {
            let d = build(law);
            for omega in [0.05, 0.4, 1.0, 5.0, 12.6, 40.0, 100.0] {
                let hd = d.frequency_response(omega, T);
                let mut hc = continuous(&law, omega);
                let wt = omega * T;
                // Tustin warps the frequency axis by a relative (ωT)²/12, or by
                // (ω_cT)²/12 below a pre-warp frequency ω_c; the hold's aliasing
                // leaves ωT·(ωT + T/τ) once its half-period delay is taken out.
                let tol = match held_tau {
                    Some(tau) => {
                        hc *= Complex::from_polar(1.0, -omega * T / 2.0);
                        wt * (wt + T / tau)
                    }
                    None => (omega.max(prewarp) * T).powi(2),
                }
                .max(1e-9);
                let mag = (hd.norm() / hc.norm() - 1.0).abs();
                let phase = (hd / hc).arg().abs();
                assert!(
                    mag < tol,
                    "{law:?} ω {omega}: gain off by {mag} (tol {tol})"
                );
                assert!(phase < tol, "{law:?} ω {omega}: phase off by {phase} rad");
            }
        }
    }

    #[test]
    fn fo_step_is_the_exponential() {
        // Protects FO's step response: u(kT) = 1 − e^{−kT/τ} (exact for a held step).
        let mut d = build(ForceLaw::Fo { tau_s: 2.45 });
        for k in 0..10_000 {
            let t = k as f64 * T;
            let u = d.step(-8.66);
            assert!((u + 8.66 * (1.0 - (-t / 2.45).exp())).abs() < 1e-10);
        }
    }

    #[test]
    fn pi_step_is_a_ramp() {
        // Protects PI's step response: u(t) = KP_f + KI_f t, to within the trapezoid's
        // half-sample start (KI_f·T/2).
        let (kp, ki) = (0.3, 0.6);
        let mut d = build(ForceLaw::Pi { kp_f: kp, ki_f: ki });
        for k in 0..5000 {
            let t = k as f64 * T;
            let u = d.step(1.0);
            assert!(
                (u - (kp + ki * t)).abs() <= ki * T / 2.0 + 1e-12,
                "k {k}: {u}"
            );
        }
    }

    #[test]
    fn fopi_step_follows_the_closed_form() {
        // Protects FOPI's step response: g = 1 − e^{−t/τ},
        // u = KP_f g + KI_f (t − τ(1 − e^{−t/τ})), exact at the samples for a held step.
        let (kp, ki, tau) = (0.3, 0.8, 2.45);
        let mut d = build(ForceLaw::Fopi {
            kp_f: kp,
            ki_f: ki,
            tau_s: tau,
        });
        for k in 0..20_000 {
            let t = k as f64 * T;
            let g = 1.0 - (-t / tau).exp();
            let exact = kp * g + ki * (t - tau * g);
            let u = d.step(1.0);
            assert!((u - exact).abs() < 1e-9, "k {k}: {u} vs {exact}");
        }
    }

    #[test]
    fn bw_step_follows_the_closed_form() {
        // Protects BW's step response via the force-law entry point (ω_c = f_p = 12.6 rad/s).
        let mut d = build(ForceLaw::bw(12.6));
        let (wc, z) = (12.6, std::f64::consts::FRAC_1_SQRT_2);
        let wd = wc * (1.0 - z * z).sqrt();
        for k in 0..2000 {
            let t = k as f64 * T;
            let exact = 1.0 - (-z * wc * t).exp() * ((wd * t).cos() + (wd * t).sin());
            assert!((d.step(1.0) - exact).abs() < 0.5 * wc * T);
        }
    }

    #[test]
    fn pi_anti_windup_bounds_the_integrator() {
        // Protects clamping anti-windup: under a long saturating error the output stays
        // at the limit, |KI_f·I| ≤ limit, and the output leaves the limit the sample the
        // error reverses (no wind-down delay).
        for law in [
            ForceLaw::Pi {
                kp_f: 0.3,
                ki_f: 0.6,
            },
            ForceLaw::Fopi {
                kp_f: 0.3,
                ki_f: 0.6,
                tau_s: 0.05,
            },
        ] {
            let limit = 10.0;
            let mut d = DiscreteForceLaw::new(&law, T, limit, "z").unwrap();
            for _ in 0..100_000 {
                let u = d.step(50.0);
                assert!(u <= limit);
            }
            let (integral, ki) = match d {
                DiscreteForceLaw::Pi(p) => (p.integral(), 0.6),
                DiscreteForceLaw::Fopi(f) => (f.integral(), 0.6),
                _ => unreachable!(),
            };
            assert!(
                ki * integral <= limit + 1e-12,
                "{law:?}: KI·I = {}",
                ki * integral
            );
            // Reverse the error: a wound-up integral (200 s × 50 N) would hold the
            // output at the limit for minutes; a clamped one lets go at once.
            let mut left_at = None;
            for k in 0..5000 {
                if d.step(-5.0) < limit - 1e-9 {
                    left_at = Some(k);
                    break;
                }
            }
            let k = left_at.expect("output never left the limit");
            assert!(k < 100, "{law:?}: left the limit after {k} samples");
        }
    }

    #[test]
    fn gains_are_validated_with_their_names() {
        // Protects construction-time validation: the error names gain, axis and range.
        let e = DiscreteForceLaw::new(&ForceLaw::Fo { tau_s: -1.0 }, T, 10.0, "x").unwrap_err();
        assert_eq!(
            e.to_string(),
            "tau (x axis) is -1, allowed a finite number above 0 s"
        );
        let e = DiscreteForceLaw::new(&ForceLaw::bw(1600.0), T, 10.0, "z").unwrap_err();
        assert!(e.to_string().starts_with("f_p (z axis) is 1600"), "{e}");
        assert!(e.to_string().contains("Nyquist"), "{e}");
        let hz = ForceLaw::Bw {
            f_p: 250.0,
            k_p_db: -3.0,
            unit: FrequencyUnit::Hertz,
        };
        assert!(DiscreteForceLaw::new(&hz, T, 10.0, "z").is_err());
        let k_p = ForceLaw::Bw {
            f_p: 12.6,
            k_p_db: 3.0,
            unit: FrequencyUnit::RadPerSecond,
        };
        let e = DiscreteForceLaw::new(&k_p, T, 10.0, "z").unwrap_err();
        assert!(e.to_string().starts_with("K_p (z axis) is 3"), "{e}");
        // A valid f_p whose cut-off lands beyond Nyquist (K_p close to 0 dB).
        let edge = ForceLaw::Bw {
            f_p: 200.0,
            k_p_db: -0.01,
            unit: FrequencyUnit::Hertz,
        };
        let e = DiscreteForceLaw::new(&edge, T, 10.0, "z").unwrap_err();
        assert!(e.to_string().contains("omega_c"), "{e}");
        let e = DiscreteForceLaw::new(
            &ForceLaw::Pi {
                kp_f: f64::NAN,
                ki_f: 0.6,
            },
            T,
            10.0,
            "y",
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("KP_f (y axis) is NaN"), "{e}");
        assert!(DiscreteForceLaw::new(&ForceLaw::Fo { tau_s: 1.0 }, T, 0.0, "x").is_err());
    }

    proptest::proptest! {
        #[test]
        fn integrators_stay_bounded_for_any_error_sequence(
            kp in 0.0..2.0f64,
            ki in 0.01..5.0f64,
            tau in 0.01..5.0f64,
            limit in 0.5..100.0f64,
            errors in proptest::collection::vec(-500.0..500.0f64, 1..400),
        ) {
            // Protects anti-windup as a property: whatever the error sequence, the
            // output stays within ±limit and the integral term within ±limit.
            for law in [ForceLaw::Pi { kp_f: kp, ki_f: ki }, ForceLaw::Fopi { kp_f: kp, ki_f: ki, tau_s: tau }] {
                let mut d = DiscreteForceLaw::new(&law, T, limit, "z").unwrap();
                for e in &errors {
                    let u = d.step(*e);
                    proptest::prop_assert!(u.abs() <= limit);
                    let integral = match d {
                        DiscreteForceLaw::Pi(p) => p.integral(),
                        DiscreteForceLaw::Fopi(f) => f.integral(),
                        _ => unreachable!(),
                    };
                    proptest::prop_assert!((ki * integral).abs() <= limit * (1.0 + 1e-12));
                }
            }
        }
    }
}
