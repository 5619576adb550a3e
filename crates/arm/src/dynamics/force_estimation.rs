//! Sensorless force estimation from motor torques (thesis §4.5.5, Eq. 4.45):
//!
//! `F = J⁻ᵀ (τ_motor − (M + M_r) q̈ − C q̇ − B q̇ − g − F_c sgn(q̇))`
//!
//! is the wrench the tool applies to the workpiece (DESIGN §3's sign, what the JR3
//! reads), at the tool point in the world frame; the wrench on the tool is its negative.
//! As in the thesis, joint speeds come from differentiated encoder angles passed through a
//! 5 Hz low-pass filter, and accelerations from differentiating the filtered speeds
//! through the same filter.
//!
//! At rest the estimate has no model error left from speeds and accelerations, but
//! static friction can hold up to `F_c` per joint without moving; below
//! `coulomb_deadband_rad_s` the estimator therefore leaves Coulomb friction out rather
//! than let filter noise flip its sign.

use std::f64::consts::TAU;

use nalgebra::{Matrix6, Vector3};

use crate::dynamics::inertia::M_PER_MM;
use crate::dynamics::rnea::{rnea_core, sign, trig};
use crate::dynamics::{ArmDynamics, DynamicsError, Wrench, check_finite};
use crate::kinematics::{jacobian, singularity_measure};
use crate::model::JointVector;

/// What one estimator step reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceEstimate {
    /// Filtered joint speeds, rad/s.
    pub velocity_rad_s: JointVector,
    /// Filtered joint accelerations, rad/s².
    pub acceleration_rad_s2: JointVector,
    /// Eq. 4.45: the wrench the tool applies to the workpiece (world frame, tool point).
    pub tool_on_workpiece: Wrench,
    /// The wrench the environment applies to the tool, `−tool_on_workpiece` (the
    /// `F_ext` argument of [`inverse_dynamics`](crate::dynamics::inverse_dynamics)).
    pub on_tool: Wrench,
}

#[derive(Clone, Copy, Debug)]
struct FilterState {
    q_prev: JointVector,
    v: JointVector,
    a: JointVector,
}

/// The estimator's filters and settings; feed it one encoder reading and the motor
/// torques per control period. Stack only.
#[derive(Clone, Debug)]
pub struct ForceEstimator {
    sample_period_s: f64,
    alpha: f64,
    /// Speeds below this (rad/s) count as rest for Coulomb friction.
    pub coulomb_deadband_rad_s: f64,
    /// Smallest allowed singular value of the length-normalised Jacobian; below it the
    /// estimate is refused (J⁻ᵀ would amplify torque errors without bound).
    pub min_singular_value: f64,
    state: Option<FilterState>,
}

impl ForceEstimator {
    /// An estimator for a sample period (s) and low-pass cut-off (Hz). The first-order
    /// filter is discretised exactly for a held input: `y += α (x − y)`,
    /// `α = 1 − exp(−2π f_c T)`.
    pub fn new(sample_period_s: f64, cutoff_hz: f64) -> Result<Self, DynamicsError> {
        let bad = |what, value| DynamicsError::InvalidParameter {
            body: "force estimator",
            index: 1,
            what,
            value,
            allowed: "a finite number above 0",
        };
        if !(sample_period_s.is_finite() && sample_period_s > 0.0) {
            return Err(bad("sample_period_s", sample_period_s));
        }
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(bad("cutoff_hz", cutoff_hz));
        }
        Ok(Self {
            sample_period_s,
            alpha: 1.0 - (-TAU * cutoff_hz * sample_period_s).exp(),
            coulomb_deadband_rad_s: 0.01,
            min_singular_value: 1e-3,
            state: None,
        })
    }

    /// The thesis's set-up: 5 Hz low-pass at the given sample period (2 ms in the thesis).
    pub fn thesis(sample_period_s: f64) -> Result<Self, DynamicsError> {
        Self::new(sample_period_s, 5.0)
    }

    /// Forgets the filter state; the next reading starts from rest.
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// One step: `q` the encoder angles (user space, rad), `motor_torque` the joint
    /// torques the motors apply (N·m; from voltages by
    /// [`ArmDynamics::joint_torque_from_voltage`]).
    pub fn update(
        &mut self,
        d: &ArmDynamics,
        q: &JointVector,
        motor_torque: &JointVector,
    ) -> Result<ForceEstimate, DynamicsError> {
        check_finite("encoder angle", q)?;
        check_finite("motor torque", motor_torque)?;
        let dt = self.sample_period_s;
        let s = match self.state {
            None => FilterState {
                q_prev: *q,
                v: JointVector::zeros(),
                a: JointVector::zeros(),
            },
            Some(s) => {
                let v_raw = (q - s.q_prev) / dt;
                let v = s.v + (v_raw - s.v) * self.alpha;
                let a_raw = (v - s.v) / dt;
                let a = s.a + (a_raw - s.a) * self.alpha;
                FilterState { q_prev: *q, v, a }
            }
        };
        self.state = Some(s);
        let cs = trig(d, q);
        let mut model = rnea_core(d, &cs, &s.v, &s.a, true, None) + d.rotor_matrix * s.a;
        for i in 0..model.len() {
            let v = s.v[i];
            let coulomb = if v.abs() < self.coulomb_deadband_rad_s {
                0.0
            } else {
                d.coulomb[i] * sign(v)
            };
            model[i] += d.viscous[i] * v + coulomb;
        }
        let residual = motor_torque - model;
        let j_mm = jacobian(&d.arm, q);
        let sm = singularity_measure(&j_mm, d.arm.characteristic_length_mm());
        if sm.min_singular_value.is_nan() || sm.min_singular_value < self.min_singular_value {
            return Err(DynamicsError::Singular {
                what: "Jacobian",
                detail: format!(
                    "smallest normalised singular value {:e} is below {:e}: the wrench is not observable from joint torques here",
                    sm.min_singular_value, self.min_singular_value
                ),
            });
        }
        // τ = Jᵀ F with the linear rows in m: J_SI = diag(10⁻³ I, I) J_mm.
        let mut j = j_mm;
        j.fixed_view_mut::<3, 6>(0, 0).scale_mut(M_PER_MM);
        let jt: Matrix6<f64> = j.transpose();
        let f = jt
            .lu()
            .solve(&residual)
            .ok_or_else(|| DynamicsError::Singular {
                what: "Jacobian",
                detail: "Jᵀ has no inverse".into(),
            })?;
        let tool_on_workpiece = Wrench {
            force_n: Vector3::new(f[0], f[1], f[2]),
            torque_nm: Vector3::new(f[3], f[4], f[5]),
        };
        if !tool_on_workpiece.to_array().iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFiniteResult {
                what: "estimated wrench",
            });
        }
        Ok(ForceEstimate {
            velocity_rad_s: s.v,
            acceleration_rad_s2: s.a,
            tool_on_workpiece,
            on_tool: -tool_on_workpiece,
        })
    }
}
