//! Motor encoder pulses ⇄ user joint angles (DESIGN §4).
//!
//! `pulses = round(P ∘ (C · q))` with `P` the pulses per joint radian
//! (`pulses_per_rev · ratio / 2π`) and `C` the coupling matrix of the
//! [`Transmission`](crate::model::Transmission); the inverse is `q = C⁻¹ (pulses ∘ P⁻¹)`.
//! On the A465 this is `motor₃ = (j₃ + j₂/ratio₃)·P₃` and `j₃ = motor₃/P₃ − j₂/ratio₃`.

use crate::model::{JOINT_COUNT, JointVector, SerialArm};

/// Motor encoder readings, pulses, joint 1 first.
pub type MotorPulses = [i64; JOINT_COUNT];

/// Largest pulse count accepted (2⁵³: beyond it f64 no longer holds every integer).
pub const MAX_PULSES: f64 = 9_007_199_254_740_992.0;

/// A joint angle that cannot become a pulse count.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "joint {joint} is {value} rad, which gives no pulse count (needs a finite angle below {MAX_PULSES} pulses)"
)]
pub struct PulseRangeError {
    /// 1-based joint number.
    pub joint: usize,
    /// The offending angle, rad.
    pub value: f64,
}

/// Motor pulses for user joint angles (rad), rounded to the nearest integer,
/// halves away from zero.
pub fn motor_pulses(arm: &SerialArm, q_rad: &JointVector) -> Result<MotorPulses, PulseRangeError> {
    // Checked first: a NaN on one joint would reach every motor through C (0·NaN = NaN).
    if let Some(i) = q_rad.iter().position(|v| !v.is_finite()) {
        return Err(PulseRangeError {
            joint: i + 1,
            value: q_rad[i],
        });
    }
    let t = arm.transmission();
    let motor = t.coupling * q_rad;
    let per_rad = t.pulses_per_rad();
    let mut out = [0i64; JOINT_COUNT];
    for i in 0..JOINT_COUNT {
        let p = (motor[i] * per_rad[i]).round();
        if p.abs() > MAX_PULSES {
            return Err(PulseRangeError {
                joint: i + 1,
                value: q_rad[i],
            });
        }
        out[i] = p as i64;
    }
    Ok(out)
}

/// User joint angles (rad) for motor pulses; exact up to float rounding.
pub fn joints_from_pulses(arm: &SerialArm, pulses: &MotorPulses) -> JointVector {
    let t = arm.transmission();
    let per_rad = t.pulses_per_rad();
    let motor = JointVector::from_fn(|i, _| pulses[i] as f64 / per_rad[i]);
    t.coupling_inverse * motor
}
