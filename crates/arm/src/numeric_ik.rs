//! Numeric inverse kinematics by damped least squares, for chains without a closed form.
//!
//! Each iteration solves `(Jₙᵀ Jₙ + λ² I) Δq = Jₙᵀ eₙ` for the pose error `e`
//! (position in mm over the rotation vector in rad, the linear rows scaled by the
//! arm's characteristic length so both count alike), steps, and clamps every joint
//! into its limits, so the answer is always within limits. λ adapts
//! (Levenberg–Marquardt): it shrinks after a step that lowers the error and grows
//! after one that does not, which is then undone.

use nalgebra::{Matrix6, Vector6};

use crate::kinematics::{jacobian_and_tool, tool_frame};
use crate::model::{Frame, JOINT_COUNT, JointVector, SerialArm};
use crate::pose::{Pose, rotation_log};

/// Settings of [`solve_numeric`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumericIkOptions {
    /// Accepted position error, mm.
    pub position_tolerance_mm: f64,
    /// Accepted orientation error, rad.
    pub orientation_tolerance_rad: f64,
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// Initial damping λ (dimensionless).
    pub initial_damping: f64,
}

impl Default for NumericIkOptions {
    fn default() -> Self {
        Self {
            position_tolerance_mm: 1e-7,
            orientation_tolerance_rad: 1e-9,
            max_iterations: 200,
            initial_damping: 1e-2,
        }
    }
}

/// A numeric solution and how it was reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumericIkSolution {
    /// User joint angles, rad, within limits.
    pub joints_rad: JointVector,
    /// Remaining position error, mm.
    pub position_error_mm: f64,
    /// Remaining orientation error, rad.
    pub orientation_error_rad: f64,
    /// Iterations used.
    pub iterations: usize,
}

/// Why the numeric solver stopped without a solution.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum NumericIkError {
    /// A target or seed value is NaN or infinite.
    #[error("{what} is not a finite number")]
    InvalidInput {
        /// Which input.
        what: &'static str,
    },
    /// The error did not fall below the tolerances (unreachable pose, limits, or a poor seed).
    #[error(
        "no convergence after {iterations} iterations: {position_error_mm} mm and {orientation_error_rad} rad remain"
    )]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// Position error left, mm.
        position_error_mm: f64,
        /// Orientation error left, rad.
        orientation_error_rad: f64,
        /// The best joints found, rad.
        best_rad: JointVector,
    },
}

/// Pose error `[Δp; Δθ]` of `current` towards `target` (world frame), mm and rad.
fn pose_error(target: &Frame, current: &Frame) -> Vector6<f64> {
    let dp = target.translation - current.translation;
    let dw = rotation_log(&(target.rotation * current.rotation.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, dw.x, dw.y, dw.z)
}

fn clamp_to_limits(arm: &SerialArm, q: &mut JointVector) {
    for i in 0..JOINT_COUNT {
        let l = arm.limits()[i];
        q[i] = q[i].clamp(l.min_rad, l.max_rad);
    }
}

/// Solves for user joints that put the tool at `target`, starting from `seed_rad`.
pub fn solve_numeric(
    arm: &SerialArm,
    target: &Pose,
    seed_rad: &JointVector,
    options: &NumericIkOptions,
) -> Result<NumericIkSolution, NumericIkError> {
    if !seed_rad.iter().all(|v| v.is_finite()) {
        return Err(NumericIkError::InvalidInput {
            what: "seed joints",
        });
    }
    let t = target.translation.vector;
    let qc = target.rotation.coords;
    if !(t.iter().all(|v| v.is_finite()) && qc.iter().all(|v| v.is_finite())) {
        return Err(NumericIkError::InvalidInput {
            what: "target pose",
        });
    }
    let target = Frame::from_pose(target);
    let scale = arm.characteristic_length_mm();
    let weight = Vector6::new(1.0 / scale, 1.0 / scale, 1.0 / scale, 1.0, 1.0, 1.0);
    let cost = |e: &Vector6<f64>| e.component_mul(&weight).norm_squared();

    let mut q = *seed_rad;
    clamp_to_limits(arm, &mut q);
    let mut lambda = options.initial_damping;
    let (mut j, frame) = jacobian_and_tool(arm, &q);
    let mut e = pose_error(&target, &frame);
    let mut c = cost(&e);
    let mut iterations = 0;
    loop {
        let (pe, oe) = (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm());
        if pe <= options.position_tolerance_mm && oe <= options.orientation_tolerance_rad {
            return Ok(NumericIkSolution {
                joints_rad: q,
                position_error_mm: pe,
                orientation_error_rad: oe,
                iterations,
            });
        }
        if iterations == options.max_iterations {
            return Err(NumericIkError::NotConverged {
                iterations,
                position_error_mm: pe,
                orientation_error_rad: oe,
                best_rad: q,
            });
        }
        iterations += 1;
        let jn = Matrix6::from_fn(|r, col| j[(r, col)] * weight[r]);
        let en = e.component_mul(&weight);
        let a = jn.transpose() * jn + Matrix6::identity() * (lambda * lambda);
        let Some(chol) = a.cholesky() else {
            lambda = (lambda * 10.0).min(1e6);
            continue;
        };
        let mut trial = q + chol.solve(&(jn.transpose() * en));
        clamp_to_limits(arm, &mut trial);
        let trial_e = pose_error(&target, &tool_frame(arm, &trial));
        let trial_c = cost(&trial_e);
        if trial_c < c {
            q = trial;
            e = trial_e;
            c = trial_c;
            lambda = (lambda * 0.3).max(1e-9);
            j = jacobian_and_tool(arm, &q).0;
        } else {
            lambda = (lambda * 10.0).min(1e6);
        }
    }
}
