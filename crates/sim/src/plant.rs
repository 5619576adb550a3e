//! The arm plant: the state of links and motors, and the step that advances it.
//!
//! # Integrator: linearly implicit Euler in the gear springs, friction and servo
//!
//! Over one step `h` the inertia `M(q)`, the bias `b = c(q, q̇) + g(q) − Jᵀ F_ext` (from
//! [`arm::dynamics::inertia_and_bias`]) and the contact wrench are frozen at the step's
//! start (explicit), while everything stiff — the gear springs and dampers, the friction
//! tangent and the position servo — is taken at the step's end (implicit). With
//! `e = h k + d` (per joint), the gear torque at the end of the step is
//! `τ_s' = k δ + e ∘ (ψ̇' − C q̇')`, and the motor equation, diagonal, gives
//!
//! ```text
//! ψ̇' = α + β ∘ (C q̇'),   D = J_m + h (e + f'(ψ̇) + c_servo)
//! α  = [J_m ψ̇ + h (u₀ − k δ − f(ψ̇) + f'(ψ̇) ψ̇)] / D,   β = h e / D
//! ```
//!
//! which, put into the link equation, leaves one symmetric positive-definite 6×6 solve:
//!
//! ```text
//! (M + h Cᵀ Λ C) Δq̇ = h [Cᵀ (k δ + e ∘ α) − Cᵀ Λ C q̇ − b],   Λ = diag(e ∘ (1 − β))
//! q̇' = q̇ + Δq̇,   q' = q + h q̇',   ψ' = ψ + h ψ̇'           (positions symplectically)
//! ```
//!
//! For the linear spring–damper–motor–link subsystem this is implicit Euler: stable for
//! any `h`, and it damps modes above `1/h` numerically (the 360 Hz tool-roll mode is
//! damped, the modes below 100 Hz that shape the contact force are integrated to within
//! the step-halving test's tolerance). The contact stays explicit: its stiffest
//! direction (the pad pressed along its axis, 45 N/mm, against the arm's link-side
//! inertia) oscillates near 30 Hz, far inside the explicit limit.
//!
//! Allocation-free; everything lives on the stack.

use arm::dynamics::{ArmDynamics, Effects, Wrench, inertia_and_bias};
use arm::model::{JOINT_COUNT, JointVector};
use nalgebra::Matrix6;

use crate::drive::DriveModel;
use crate::error::SimError;

/// The plant's state: link and motor angles and speeds (joint units), user space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// Link (user) joint angles q, rad.
    pub q: JointVector,
    /// Link joint speeds q̇, rad/s.
    pub v: JointVector,
    /// Motor angles in joint units ψ (motor shaft angle / gear ratio), rad.
    pub psi: JointVector,
    /// Motor speeds in joint units ψ̇, rad/s.
    pub omega: JointVector,
}

/// What drives the motors during a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriveInput {
    /// Amplifier voltages, V (already within the limit).
    Voltage(JointVector),
    /// Position servo towards motor angles `psi_ref` (= C q_ref, joint units, rad), with
    /// the feed-forward torque `feed_forward` (joint units, N·m).
    Position {
        /// Motor-angle set-point ψ_ref, rad.
        psi_ref: JointVector,
        /// Feed-forward motor torque, N·m.
        feed_forward: JointVector,
    },
}

/// What a step reports besides the new state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Link accelerations over the step, `(q̇' − q̇)/h`, rad/s².
    pub acceleration: JointVector,
    /// Gear torques at the end of the step τ_s', N·m.
    pub gear_torque: JointVector,
    /// Amplifier torques applied (joint units), N·m.
    pub motor_torque: JointVector,
    /// Joints whose amplifier saturated during the step (bit i = joint i+1).
    pub saturated: u8,
}

/// Solves `A x = b` for symmetric positive-definite `A` (Cholesky on the stack).
#[inline(always)]
fn cholesky_solve(a: &Matrix6<f64>, b: &JointVector) -> Option<JointVector> {
    const N: usize = JOINT_COUNT;
    let mut l = [[0.0f64; N]; N];
    let mut inv_diag = [0.0f64; N];
    for j in 0..N {
        let mut s = a[(j, j)];
        for k in 0..j {
            s -= l[j][k] * l[j][k];
        }
        if !(s > 0.0) {
            return None;
        }
        let inv = 1.0 / s.sqrt();
        inv_diag[j] = inv;
        for i in j + 1..N {
            let mut t = a[(i, j)];
            for k in 0..j {
                t -= l[i][k] * l[j][k];
            }
            l[i][j] = t * inv;
        }
    }
    let mut y = [0.0f64; N];
    for i in 0..N {
        let mut t = b[i];
        for k in 0..i {
            t -= l[i][k] * y[k];
        }
        y[i] = t * inv_diag[i];
    }
    let mut x = JointVector::zeros();
    for i in (0..N).rev() {
        let mut t = y[i];
        for k in i + 1..N {
            t -= l[k][i] * x[k];
        }
        x[i] = t * inv_diag[i];
    }
    Some(x)
}

/// Advances `state` by `h` seconds under `input` and the environment's wrench on the
/// tool `external` (tool point, world frame, N and N·m — the `arm::dynamics` units).
/// On error the state is left unchanged.
pub fn step(
    dynamics: &ArmDynamics,
    drives: &DriveModel,
    state: &mut PlantState,
    input: &DriveInput,
    external: Option<&Wrench>,
    h: f64,
) -> Result<StepReport, SimError> {
    let link_only = Effects {
        gravity: true,
        rotor_inertia: false,
        friction: false,
    };
    let (m, bias) = inertia_and_bias(dynamics, &state.q, &state.v, link_only, external)?;
    let c = &drives.coupling;
    let cq = c * state.q;
    let mut alpha = JointVector::zeros();
    let mut beta = JointVector::zeros();
    let mut lambda = JointVector::zeros();
    let mut spring = JointVector::zeros();
    let mut e = JointVector::zeros();
    let mut motor_torque = JointVector::zeros();
    let mut servo_c = JointVector::zeros();
    let mut saturated = 0u8;
    for i in 0..JOINT_COUNT {
        let k = drives.stiffness[i];
        let ei = h * k + drives.damping[i];
        let delta = state.psi[i] - cq[i];
        let w = state.omega[i];
        let (f, df) = drives.friction(i, w);
        // Drive torque u = u0 − c·ψ̇' (c = 0 in voltage mode).
        let (u0, ci) = match input {
            DriveInput::Voltage(volts) => (drives.torque_per_volt[i] * volts[i], 0.0),
            DriveInput::Position {
                psi_ref,
                feed_forward,
            } => {
                let kp = drives.servo_kp[i];
                let kd = drives.servo_kd[i];
                let u0 = kp * (psi_ref[i] - state.psi[i]) + feed_forward[i];
                let ci = h * kp + kd;
                let limit = (drives.torque_per_volt[i] * drives.voltage_limit[i]).abs();
                let predicted = u0 - ci * w;
                if predicted.abs() > limit {
                    saturated |= 1 << i;
                    (predicted.clamp(-limit, limit), 0.0)
                } else {
                    (u0, ci)
                }
            }
        };
        let d = drives.motor_inertia[i] + h * (ei + df + ci);
        let spring_i = k * delta;
        alpha[i] = (drives.motor_inertia[i] * w + h * (u0 - spring_i - f + df * w)) / d;
        beta[i] = h * ei / d;
        lambda[i] = ei * (1.0 - beta[i]);
        spring[i] = spring_i;
        e[i] = ei;
        motor_torque[i] = u0;
        servo_c[i] = ci;
    }
    // Cᵀ Λ C and the right-hand side.
    let mut lc = *c;
    for i in 0..JOINT_COUNT {
        for j in 0..JOINT_COUNT {
            lc[(i, j)] *= lambda[i];
        }
    }
    let ctlc = c.tr_mul(&lc);
    let a = m + ctlc * h;
    let drive_side = spring + e.component_mul(&alpha);
    let rhs = (c.tr_mul(&drive_side) - ctlc * state.v - bias) * h;
    let dv = cholesky_solve(&a, &rhs).ok_or(SimError::SingularInertia)?;
    let v_new = state.v + dv;
    let cv_new = c * v_new;
    let omega_new = alpha + beta.component_mul(&cv_new);
    let q_new = state.q + v_new * h;
    let psi_new = state.psi + omega_new * h;
    let gear_torque = drive_side - lambda.component_mul(&cv_new);
    for i in 0..JOINT_COUNT {
        motor_torque[i] -= servo_c[i] * omega_new[i];
    }
    let probe = v_new.sum() + omega_new.sum() + q_new.sum() + psi_new.sum();
    if !probe.is_finite() {
        return Err(SimError::Diverged {
            what: "joint state",
        });
    }
    *state = PlantState {
        q: q_new,
        v: v_new,
        psi: psi_new,
        omega: omega_new,
    };
    Ok(StepReport {
        acceleration: dv / h,
        gear_torque,
        motor_torque,
        saturated,
    })
}
