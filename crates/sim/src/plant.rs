//! The arm plant: the state of links and motors, and the step that advances it.
//!
//! # Integrator: trapezoidal in the gear springs and servo, implicit in friction
//!
//! Over one step `h` the inertia `M(q)`, the bias `b = c(q, q̇) + g(q) − Jᵀ F_ext` (from
//! [`arm::dynamics::inertia_and_bias`]) and the contact wrench are frozen at the step's
//! start (explicit). Everything stiff is implicit: the gear springs and dampers and the
//! position servo by the **trapezoidal rule** (A-stable and free of numerical damping,
//! second order: the gear modes near the 133 Hz orbit keep their physical damping),
//! the friction tangent by **backward Euler** (L-stable: the regularised Coulomb slope
//! `F_c/ω_ε` is 10³–10⁴ times stiffer than anything else and must not ring).
//!
//! With `δ = ψ − C q`, `δ̇ = ψ̇ − C q̇` and, per joint, `ê = h k/4 + d/2`, the mean gear
//! torque over the step is `τ̄ = k δ + ê δ̇ + ê δ̇'` (the average of its end values with
//! `δ' = δ + h (δ̇ + δ̇')/2`). The motor equation, diagonal, gives
//!
//! ```text
//! ψ̇' = α + β ∘ (C q̇'),   D = J_m + h (ê + c + f'(ψ̇)),   β = h ê / D
//! α  = [J_m ψ̇ + h (u₀ − k δ − ê δ̇ − f(ψ̇) + f'(ψ̇) ψ̇)] / D
//! ```
//!
//! (`u₀ − c ψ̇'` the mean drive torque: `K r V` in voltage mode, the trapezoidal servo
//! `K_p (ψ_ref − ψ) − c ψ̇ + u_ff − c ψ̇'` with `c = K_p h/4 + K_d/2` in position mode),
//! and the link equation then leaves one symmetric positive-definite 6×6 solve:
//!
//! ```text
//! (M + h Cᵀ Λ C) Δq̇ = h [Cᵀ (k δ + ê δ̇ + ê ∘ α) − Cᵀ Λ C q̇ − b],   Λ = diag(ê ∘ (1 − β))
//! q̇' = q̇ + Δq̇,   q' = q + h (q̇ + q̇')/2,   ψ' = ψ + h (ψ̇ + ψ̇')/2
//! ```
//!
//! The contact stays explicit: its stiffest direction (the pad pressed along its axis,
//! ≈ 45 N/mm in series with the arm) oscillates near 30 Hz, far inside the explicit limit.
//!
//! [`step_with_inertia`] takes `M` from the caller instead: [`crate::SimCell`] rebuilds
//! it every [`crate::SimConfig::inertia_refresh_s`] (2 ms) rather than every step,
//! since over 2 ms at the plan's 0.62 rad/s the joints turn by 1.2 mrad and `M` changes
//! by about 0.1 % (the bias, with the velocity terms and gravity, is still evaluated
//! every step).
//!
//! Allocation-free; everything lives on the stack.

use arm::dynamics::{ArmDynamics, Effects, Wrench, inertia_and_bias, inverse_dynamics};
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
    /// Mean gear torques over the step τ̄, N·m.
    pub gear_torque: JointVector,
    /// Mean amplifier torques over the step (joint units), N·m.
    pub motor_torque: JointVector,
    /// Joints whose amplifier saturated during the step (bit i = joint i+1).
    pub saturated: u8,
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
    let (m, bias) = inertia_and_bias(dynamics, &state.q, &state.v, LINKS_ONLY, external)?;
    advance(drives, state, input, &m, &bias, h)
}

/// [`step`] with the links' joint-space inertia `m` (kg·m², rigid links without rotors,
/// as [`arm::dynamics::mass_matrix`] gives it) supplied by the caller, for a caller that
/// rebuilds it less often than every step (module docs); the bias is evaluated here.
pub fn step_with_inertia(
    dynamics: &ArmDynamics,
    drives: &DriveModel,
    state: &mut PlantState,
    input: &DriveInput,
    external: Option<&Wrench>,
    m: &Matrix6<f64>,
    h: f64,
) -> Result<StepReport, SimError> {
    let bias = inverse_dynamics(
        dynamics,
        &state.q,
        &state.v,
        &JointVector::zeros(),
        LINKS_ONLY,
        external,
    )?;
    advance(drives, state, input, m, &bias, h)
}

/// The links' rigid bodies and gravity: rotor inertia and friction sit on the motor
/// side of the gear springs, in the drives.
const LINKS_ONLY: Effects = Effects {
    gravity: true,
    rotor_inertia: false,
    friction: false,
};

/// The step of the module docs with the links' inertia `m` and bias `bias` at the
/// step's start.
#[inline(always)]
fn advance(
    drives: &DriveModel,
    state: &mut PlantState,
    input: &DriveInput,
    m: &Matrix6<f64>,
    bias: &JointVector,
    h: f64,
) -> Result<StepReport, SimError> {
    let c = &drives.coupling_rows;
    let cq = c.mul(&state.q);
    let mut alpha = JointVector::zeros();
    let mut beta = JointVector::zeros();
    let mut lambda = JointVector::zeros();
    let mut spring = JointVector::zeros();
    let mut e = JointVector::zeros();
    let mut motor_torque = JointVector::zeros();
    let mut servo_c = JointVector::zeros();
    let mut saturated = 0u8;
    let cv = c.mul(&state.v);
    for i in 0..JOINT_COUNT {
        let k = drives.stiffness[i];
        let ei = 0.25 * h * k + 0.5 * drives.damping[i];
        let delta = state.psi[i] - cq[i];
        let w = state.omega[i];
        let delta_rate = w - cv[i];
        let (f, df) = drives.friction(i, w);
        // Mean drive torque over the step u = u0 − c·ψ̇' (c = 0 in voltage mode).
        let (u0, ci) = match input {
            DriveInput::Voltage(volts) => (drives.torque_per_volt[i] * volts[i], 0.0),
            DriveInput::Position {
                psi_ref,
                feed_forward,
            } => {
                let kp = drives.servo_kp[i];
                let kd = drives.servo_kd[i];
                let ci = 0.25 * h * kp + 0.5 * kd;
                let u0 = kp * (psi_ref[i] - state.psi[i]) - ci * w + feed_forward[i];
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
        let spring_i = k * delta + ei * delta_rate;
        alpha[i] = (drives.motor_inertia[i] * w + h * (u0 - spring_i - f + df * w)) / d;
        beta[i] = h * ei / d;
        lambda[i] = ei * (1.0 - beta[i]);
        spring[i] = spring_i;
        e[i] = ei;
        motor_torque[i] = u0;
        servo_c[i] = ci;
    }
    // Cᵀ Λ C and the right-hand side.
    let ctlc = c.congruence(&lambda);
    let a = m + ctlc * h;
    let drive_side = spring + e.component_mul(&alpha);
    let rhs = (c.tr_mul(&drive_side) - ctlc * state.v - bias) * h;
    // nalgebra's Cholesky on a fixed-size matrix lives on the stack.
    let dv = a.cholesky().ok_or(SimError::SingularInertia)?.solve(&rhs);
    let v_new = state.v + dv;
    let cv_new = c.mul(&v_new);
    let omega_new = alpha + beta.component_mul(&cv_new);
    let q_new = state.q + (state.v + v_new) * (0.5 * h);
    let psi_new = state.psi + (state.omega + omega_new) * (0.5 * h);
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
