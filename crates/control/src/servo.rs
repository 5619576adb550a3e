//! The joint servo: six independent PD loops in the style of the C500C (thesis
//! §3.1.2, Eq. 3.1), from joint set-points to motor amplifier volts.
//!
//! # The law
//!
//! Eq. 3.1 prints `V = KP_p(θ_d − θ) + KD_p θ̇`, with θ the *joint* angle in
//! **degrees** (so `KP_p` is in V/deg and `KD_p` in V·s/deg; the thesis's
//! KP_p = 7.5, KD_p = 0.02). Taken literally the derivative term is negative
//! damping: a joint moving towards +θ would be pushed further. The thesis's own
//! Cartesian form, Eq. 3.6d, differentiates the error, `KD_p de_p/dt`, which is
//! damping; so the printed `+θ̇` is read as a sign slip and this servo uses
//!
//! `V_joint = KP_p (θ_d − θ) + KD_p d(θ_d − θ)/dt` ([`DerivativeOn::Error`], default,
//! as Eq. 3.6d and the per-joint PD blocks of Appendix C, Fig. C.7), or
//!
//! `V_joint = KP_p (θ_d − θ) − KD_p θ̇` ([`DerivativeOn::Measurement`]: Eq. 3.1 with
//! the damping sign; no derivative kick when the set-point jumps).
//!
//! The error is the plain difference θ_d − θ, not wrapped: every A465 joint has
//! limits inside ±π, so the short way round through ±π is never a way the joint
//! can actually move.
//!
//! # Velocity
//!
//! The derivative is the backward difference of the (error or joint) angle over
//! one period, through a first-order low-pass of cut-off `derivative_filter_hz`
//! (exact ZOH pole `e^{−2π f T}`). One encoder pulse on joint 4 is 0.0071° of
//! joint, 3.6 °/s over 2 ms: the filter keeps that quantisation step out of the
//! volts while its lag at the arm's few-hertz position bandwidth stays small.
//!
//! # Motor polarity
//!
//! The PD acts on the joint angle, as the thesis says; the amplifier drives the
//! motor. A positive volt turns the motor the way its encoder counts up, and the
//! joint turns with the sign of its gear ratio ([`arm::model::Transmission`]:
//! 100, 100, −100, −101, −100, −101 on the A465). So motor volts are
//! `sign(ratio_i) · V_joint,i`, saturated at ±[`hw::MAX_MOTOR_VOLTAGE`] (10 V): a
//! joint below its set-point gets positive volts on joints 1–2 and negative volts
//! on joints 3–6, and both move it up.

use std::f64::consts::TAU;

use arm::{JOINT_COUNT, JointVector, SerialArm};

use crate::error::{GainError, non_negative, positive};

/// What the derivative term differentiates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DerivativeOn {
    /// `KD_p · d(θ_d − θ)/dt` (Eq. 3.6d; default).
    #[default]
    Error,
    /// `−KD_p · θ̇` (Eq. 3.1 with the damping sign).
    Measurement,
}

/// Gains of the six joint PD loops, thesis units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPdGains {
    /// `KP_p` per joint, V/deg of joint angle (thesis: 7.5).
    pub kp_p: [f64; JOINT_COUNT],
    /// `KD_p` per joint, V·s/deg (thesis: 0.02).
    pub kd_p: [f64; JOINT_COUNT],
    /// What the derivative acts on.
    pub derivative_on: DerivativeOn,
    /// Cut-off of the low-pass on the differenced angle, Hz (default 20).
    pub derivative_filter_hz: f64,
}

/// The derivative filter's default cut-off, Hz: the thesis does not give it; 20 Hz
/// is near Simulink's PID default (filter coefficient N = 100 rad/s, 16 Hz) and keeps
/// encoder quantisation out of the volts (module docs). It lags the damping of the
/// wrist's servo mode near 23 Hz.
pub const DEFAULT_DERIVATIVE_FILTER_HZ: f64 = 20.0;

impl JointPdGains {
    /// The same `KP_p` (V/deg) and `KD_p` (V·s/deg) on every joint, as the thesis ran,
    /// the derivative filtered at [`DEFAULT_DERIVATIVE_FILTER_HZ`].
    pub fn uniform(kp_p: f64, kd_p: f64) -> Self {
        Self {
            kp_p: [kp_p; JOINT_COUNT],
            kd_p: [kd_p; JOINT_COUNT],
            derivative_on: DerivativeOn::Error,
            derivative_filter_hz: DEFAULT_DERIVATIVE_FILTER_HZ,
        }
    }
}

/// The six PD loops with their derivative filters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPd {
    gains: JointPdGains,
    /// `sign(gear ratio)` per joint.
    polarity: [f64; JOINT_COUNT],
    period_s: f64,
    /// Pole of the derivative low-pass.
    pole: f64,
    /// The differenced quantity at the previous sample, deg.
    previous_deg: [f64; JOINT_COUNT],
    /// Filtered derivative, deg/s.
    rate_deg_s: [f64; JOINT_COUNT],
    primed: bool,
}

/// One servo sample's output.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ServoOutput {
    /// Motor amplifier volts, within ±10 V, joint 1 first.
    pub volts: [f64; JOINT_COUNT],
    /// True where the PD asked for more than ±10 V.
    pub saturated: [bool; JOINT_COUNT],
}

impl JointPd {
    /// Validates `gains` (finite, `KP_p`, `KD_p` ≥ 0; filter cut-off above 0 and below
    /// Nyquist) and builds the servo for `arm`'s motor polarities at `period_s`.
    pub fn new(gains: JointPdGains, arm: &SerialArm, period_s: f64) -> Result<Self, GainError> {
        positive("period", period_s, " s")?;
        for i in 0..JOINT_COUNT {
            non_negative(&format!("KP_p (joint {})", i + 1), gains.kp_p[i], " V/deg")?;
            non_negative(
                &format!("KD_p (joint {})", i + 1),
                gains.kd_p[i],
                " V·s/deg",
            )?;
        }
        let nyquist = 0.5 / period_s;
        let f = gains.derivative_filter_hz;
        if !(f.is_finite() && f > 0.0 && f < nyquist) {
            return Err(GainError::new(
                "derivative_filter_hz",
                f,
                format!("above 0 and below the Nyquist frequency {nyquist} Hz"),
            ));
        }
        let ratio = arm.transmission().gear_ratio;
        Ok(Self {
            gains,
            polarity: std::array::from_fn(|i| ratio[i].signum()),
            period_s,
            pole: (-TAU * f * period_s).exp(),
            previous_deg: [0.0; JOINT_COUNT],
            rate_deg_s: [0.0; JOINT_COUNT],
            primed: false,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &JointPdGains {
        &self.gains
    }

    /// `sign(gear ratio)` per joint: the motor direction that moves the joint up.
    pub fn polarity(&self) -> &[f64; JOINT_COUNT] {
        &self.polarity
    }

    /// Forgets the derivative history; the next sample starts it afresh (no kick).
    pub fn reset(&mut self) {
        self.primed = false;
        self.rate_deg_s = [0.0; JOINT_COUNT];
    }

    /// Re-seeds the derivative's difference at the next sample while keeping the
    /// filtered rate: a set-point that jumps (the safe stop freezing the joints
    /// where they are) then gives no derivative kick, and the damping carries on.
    pub fn rebase(&mut self) {
        self.primed = false;
    }

    /// Volts for set-points `setpoint_rad` and measured joints `joints_rad` (user
    /// joint angles, rad; converted to degrees for Eq. 3.1).
    #[inline]
    pub fn step(&mut self, setpoint_rad: &JointVector, joints_rad: &JointVector) -> ServoOutput {
        let mut out = ServoOutput::default();
        for i in 0..JOINT_COUNT {
            let error_deg = (setpoint_rad[i] - joints_rad[i]).to_degrees();
            let differenced = match self.gains.derivative_on {
                DerivativeOn::Error => error_deg,
                DerivativeOn::Measurement => joints_rad[i].to_degrees(),
            };
            if self.primed {
                let raw = (differenced - self.previous_deg[i]) / self.period_s;
                self.rate_deg_s[i] = self.pole * self.rate_deg_s[i] + (1.0 - self.pole) * raw;
            }
            self.previous_deg[i] = differenced;
            let damping = match self.gains.derivative_on {
                DerivativeOn::Error => self.gains.kd_p[i] * self.rate_deg_s[i],
                DerivativeOn::Measurement => -self.gains.kd_p[i] * self.rate_deg_s[i],
            };
            let joint_volts = self.gains.kp_p[i] * error_deg + damping;
            let motor = self.polarity[i] * joint_volts;
            // NaN never reaches here from finite inputs; clamp would pass it through,
            // so a non-finite demand is treated as saturated at zero drive.
            let volts = if motor.is_finite() {
                motor.clamp(-hw::MAX_MOTOR_VOLTAGE, hw::MAX_MOTOR_VOLTAGE)
            } else {
                0.0
            };
            out.volts[i] = volts;
            out.saturated[i] = !motor.is_finite() || motor.abs() > hw::MAX_MOTOR_VOLTAGE;
        }
        self.primed = true;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.002;

    fn pd(gains: JointPdGains) -> JointPd {
        JointPd::new(gains, &SerialArm::crs_a465(), T).unwrap()
    }

    #[test]
    fn a_joint_below_its_setpoint_is_driven_up_through_its_gear_sign() {
        // Protects the servo's sign: 0.1° below the set-point gives KP_p·0.1 V on the
        // joint, sent as positive motor volts where the gear ratio is positive (joints
        // 1–2) and negative where it is negative (joints 3–6), which turns the joint up.
        let mut s = pd(JointPdGains::uniform(7.5, 0.02));
        let q = JointVector::repeat(0.3);
        let sp = q.add_scalar(0.1f64.to_radians());
        let out = s.step(&sp, &q);
        let expected = [0.75, 0.75, -0.75, -0.75, -0.75, -0.75];
        for (i, want) in expected.iter().enumerate() {
            let got = out.volts[i];
            assert!((got - want).abs() < 1e-12, "joint {}: {got}", i + 1);
            assert!(!out.saturated[i]);
        }
    }

    #[test]
    fn volts_saturate_at_ten() {
        // Protects the amplifier limit: 5° of error at 7.5 V/deg asks 37.5 V, gets ±10 V.
        let mut s = pd(JointPdGains::uniform(7.5, 0.02));
        let q = JointVector::zeros();
        for sign in [1.0, -1.0] {
            s.reset();
            let out = s.step(&JointVector::repeat(sign * 5f64.to_radians()), &q);
            for i in 0..JOINT_COUNT {
                assert_eq!(out.volts[i].abs(), hw::MAX_MOTOR_VOLTAGE);
                assert_eq!(out.volts[i].signum(), sign * s.polarity()[i]);
                assert!(out.saturated[i]);
            }
        }
    }

    #[test]
    fn the_derivative_term_damps() {
        // Protects the D sign (Eq. 3.1 read with damping): a joint moving up at its
        // set-point gets volts that push it back down, in either derivative mode.
        for mode in [DerivativeOn::Error, DerivativeOn::Measurement] {
            let mut g = JointPdGains::uniform(0.0, 0.02);
            g.derivative_on = mode;
            let mut s = pd(g);
            let sp = JointVector::zeros();
            let mut last = [0.0; JOINT_COUNT];
            for k in 0..500 {
                // 10 °/s upward on every joint.
                let q = JointVector::repeat((10.0 * k as f64 * T).to_radians());
                last = s.step(&sp, &q).volts;
            }
            for (i, motor_volts) in last.iter().enumerate() {
                // Joint volts −KD_p·10 °/s = −0.2 V, motor volts with the gear sign.
                let joint_volts = motor_volts * s.polarity()[i];
                assert!(
                    (joint_volts + 0.2).abs() < 1e-6,
                    "{mode:?} joint {}: {joint_volts}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn the_first_sample_has_no_derivative_kick() {
        // Protects start-up: an initial error gives the proportional volts only.
        let mut s = pd(JointPdGains::uniform(1.0, 1.0));
        let out = s.step(
            &JointVector::repeat(1f64.to_radians()),
            &JointVector::zeros(),
        );
        assert!((out.volts[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_rebased_setpoint_jump_gives_no_kick() {
        // Protects rebase: after it, a set-point step gives the proportional volts only.
        let mut s = pd(JointPdGains::uniform(1.0, 1.0));
        let q = JointVector::zeros();
        s.step(&q, &q);
        s.rebase();
        let out = s.step(&JointVector::repeat(1f64.to_radians()), &q);
        assert!((out.volts[0] - 1.0).abs() < 1e-12, "{}", out.volts[0]);
    }

    #[test]
    fn gains_are_validated() {
        // Protects validation: negative or NaN gains and a filter at Nyquist are refused.
        let arm = SerialArm::crs_a465();
        let mut g = JointPdGains::uniform(7.5, 0.02);
        g.kd_p[2] = -0.02;
        let e = JointPd::new(g, &arm, T).unwrap_err();
        assert!(e.to_string().starts_with("KD_p (joint 3) is -0.02"), "{e}");
        let mut g = JointPdGains::uniform(f64::NAN, 0.02);
        assert!(JointPd::new(g, &arm, T).is_err());
        g = JointPdGains::uniform(7.5, 0.02);
        g.derivative_filter_hz = 250.0;
        assert!(
            JointPd::new(g, &arm, T)
                .unwrap_err()
                .to_string()
                .contains("Nyquist")
        );
    }

    proptest::proptest! {
        #[test]
        fn volts_are_bounded_and_push_towards_the_setpoint(
            error_deg in -30.0..30.0f64,
            q in -1.5..1.5f64,
            kp in 0.0..20.0f64,
        ) {
            // Protects saturation and sign as a property: any first-sample error gives
            // |V| ≤ 10 V and joint volts (motor volts × gear sign) of the error's sign.
            let mut s = pd(JointPdGains::uniform(kp, 0.02));
            let joints = JointVector::repeat(q);
            let out = s.step(&joints.add_scalar(error_deg.to_radians()), &joints);
            for (i, v) in out.volts.iter().enumerate() {
                proptest::prop_assert!(v.abs() <= hw::MAX_MOTOR_VOLTAGE);
                let joint_volts = v * s.polarity()[i];
                proptest::prop_assert!(joint_volts * error_deg >= 0.0);
            }
        }
    }
}
