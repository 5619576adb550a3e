//! Inverse dynamics by the recursive Newton–Euler algorithm (Craig's form for modified
//! DH frames, with link parameters about the frame origins so that the equations stay
//! linear in them, the form the regressor mirrors).
//!
//! Outward, link by link in its own frame `i` (`R` = ⁱ⁻¹Rᵢ = Rx(α)Rz(θ), `p` = frame i's
//! origin in frame i−1, `ẑ` = (0, 0, 1)):
//!
//! ```text
//! ωᵢ  = Rᵀωᵢ₋₁ + q̇ᵢ ẑ
//! ω̇ᵢ  = Rᵀω̇ᵢ₋₁ + (Rᵀωᵢ₋₁) × q̇ᵢ ẑ + q̈ᵢ ẑ
//! v̇ᵢ  = Rᵀ(v̇ᵢ₋₁ + ω̇ᵢ₋₁ × p + ωᵢ₋₁ × (ωᵢ₋₁ × p))        v̇₀ = −g (gravity as a lift)
//! fᵢ  = m v̇ᵢ + ω̇ᵢ × h + ωᵢ × (ωᵢ × h)                    (h = m c)
//! nᵢ  = I_o ω̇ᵢ + ωᵢ × I_o ωᵢ + h × v̇ᵢ                    (I_o about the origin)
//! ```
//! then inward `Fᵢ = fᵢ + R Fᵢ₊₁`, `Nᵢ = nᵢ + R Nᵢ₊₁ + p × (R Fᵢ₊₁)`, `τᵢ = Nᵢ · ẑ`, with
//! the environment's reaction at the tool closing the chain.

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::{
    ArmDynamics, DynamicsError, Effects, JointGeometry, Wrench, all_finite, check_finite,
};
use crate::model::{JOINT_COUNT, JointVector};

/// `(cos θᵢ, sin θᵢ)` of the kinematic angles `θ = q + δ` (sin/cos are periodic, so no
/// wrapping is needed). Computed once per call and shared by the passes that need it.
pub(crate) type Trig = [(f64, f64); JOINT_COUNT];

/// The six angles' pairs in one branch-free loop ([`crate::math::sin_cos_array`]),
/// which the compiler vectorises where the CPU has AVX2.
#[inline(always)]
pub(crate) fn trig(d: &ArmDynamics, q: &JointVector) -> Trig {
    let theta: [f64; JOINT_COUNT] = std::array::from_fn(|i| q[i] + d.joints[i].offset_rad);
    let (s, c) = crate::math::sin_cos_array(&theta);
    std::array::from_fn(|i| (c[i], s[i]))
}

/// ⁱ⁻¹Rᵢ = Rx(α)·Rz(θ) = [[cθ, −sθ, 0], [cα sθ, cα cθ, −sα], [sα sθ, sα cθ, cα]].
#[inline(always)]
pub(crate) fn local_rotation(j: &JointGeometry, (ct, st): (f64, f64)) -> Matrix3<f64> {
    let (ca, sa) = (j.cos_alpha, j.sin_alpha);
    Matrix3::new(ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca)
}

/// `Rᵀ x` for a rotation from [`local_rotation`].
#[inline(always)]
fn tr_mul(r: &Matrix3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    r.tr_mul(x)
}

/// Core of the algorithm on precomputed trig values, no input checks. `gravity`
/// switches the lift `v̇₀ = −g`; `external` is the wrench on the tool (world frame).
#[inline(always)]
pub(crate) fn rnea_core(
    d: &ArmDynamics,
    cs: &Trig,
    v: &JointVector,
    a: &JointVector,
    gravity: bool,
    external: Option<&Wrench>,
) -> JointVector {
    let mut rot = [Matrix3::zeros(); JOINT_COUNT];
    let mut force = [Vector3::zeros(); JOINT_COUNT];
    let mut moment = [Vector3::zeros(); JOINT_COUNT];
    let mut w = Vector3::zeros();
    let mut wd = Vector3::zeros();
    let mut vd = if gravity {
        -d.gravity_frame0
    } else {
        Vector3::zeros()
    };
    for i in 0..JOINT_COUNT {
        let j = &d.joints[i];
        let r = local_rotation(j, cs[i]);
        let p = &j.origin_m;
        let vd_parent = vd + wd.cross(p) + w.cross(&w.cross(p));
        vd = tr_mul(&r, &vd_parent);
        let w_in = tr_mul(&r, &w);
        let qd = v[i];
        w = Vector3::new(w_in.x, w_in.y, w_in.z + qd);
        // (Rᵀω) × q̇ẑ = q̇ (ω_y, −ω_x, 0).
        let wd_in = tr_mul(&r, &wd);
        wd = Vector3::new(wd_in.x + w_in.y * qd, wd_in.y - w_in.x * qd, wd_in.z + a[i]);
        let b = &d.bodies[i];
        let h = &b.first_moment;
        force[i] = vd * b.mass + wd.cross(h) + w.cross(&w.cross(h));
        let iw = b.inertia * w;
        moment[i] = b.inertia * wd + w.cross(&iw) + h.cross(&vd);
        rot[i] = r;
    }
    // What link 6 exerts on the environment: −F_ext, moved from the tool point to
    // frame 6's origin and expressed in frame 6.
    let (mut f_next, mut n_next) = match external {
        Some(wrench) => {
            let mut r_w6 = d.world_from_frame0;
            for r in &rot {
                r_w6 *= r;
            }
            let f6 = tr_mul(&r_w6, &wrench.force_n);
            let m6 = tr_mul(&r_w6, &wrench.torque_nm);
            (-f6, -(m6 + d.tool_point_in_6_m.cross(&f6)))
        }
        None => (Vector3::zeros(), Vector3::zeros()),
    };
    let mut tau = JointVector::zeros();
    for i in (0..JOINT_COUNT).rev() {
        let (mut f, mut n) = (force[i], moment[i]);
        if i + 1 < JOINT_COUNT {
            let r = &rot[i + 1];
            let rf = r * f_next;
            f += rf;
            n += r * n_next + d.joints[i + 1].origin_m.cross(&rf);
        } else {
            f += f_next;
            n += n_next;
        }
        tau[i] = n.z;
        f_next = f;
        n_next = n;
    }
    tau
}

/// `sgn` with `sgn(0) = 0`: a joint at rest has no defined Coulomb direction.
#[inline(always)]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Friction torques `B q̇ + F_c sgn(q̇)` (thesis Eq. 4.43–4.44), N·m, for joint speeds in
/// rad/s; `sgn(0) = 0`.
#[inline]
pub fn friction_torques(d: &ArmDynamics, v: &JointVector) -> JointVector {
    JointVector::from_fn(|i, _| d.viscous[i] * v[i] + d.coulomb[i] * sign(v[i]))
}

#[inline(always)]
fn finite_result(what: &'static str, tau: JointVector) -> Result<JointVector, DynamicsError> {
    if all_finite(tau.as_slice()) {
        Ok(tau)
    } else {
        Err(DynamicsError::NonFiniteResult { what })
    }
}

/// Inverse dynamics: the joint torques (N·m) that give accelerations `a` (rad/s²) at
/// user angles `q` (rad) and speeds `v` (rad/s):
///
/// `τ = M(q) q̈ + C(q, q̇) q̇ [+ g(q)] [+ M_r q̈] [+ B q̇ + F_c sgn(q̇)] − Jᵀ(q) F_ext`
///
/// with the bracketed terms switched by `effects` and `external` the wrench the
/// environment applies to the tool at the tool point (world frame, N and N·m).
/// Stack only; about 3 000 instructions per call (Pinocchio's `rnea`: 6 000, peers/README).
#[inline]
pub fn inverse_dynamics(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    a: &JointVector,
    effects: Effects,
    external: Option<&Wrench>,
) -> Result<JointVector, DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    check_finite("joint acceleration", a)?;
    if let Some(w) = external {
        w.check_finite()?;
    }
    let cs = trig(d, q);
    let mut tau = rnea_core(d, &cs, v, a, effects.gravity, external);
    if effects.rotor_inertia {
        tau += d.rotor_matrix * a;
    }
    if effects.friction {
        tau += friction_torques(d, v);
    }
    finite_result("inverse dynamics torque", tau)
}

/// Rigid-body inverse dynamics with gravity, `τ = M q̈ + C q̇ + g` (no rotors, no
/// friction, no external wrench): what `bowlsand dyn rnea` prints. N·m.
#[inline]
pub fn rnea(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    a: &JointVector,
) -> Result<JointVector, DynamicsError> {
    inverse_dynamics(d, q, v, a, Effects::RIGID_BODY, None)
}

/// The gravity vector `g(q) = ∂V/∂q` (thesis Eq. 4.42): the torques that hold the arm
/// still at user angles `q`, N·m.
#[inline]
pub fn gravity_torques(d: &ArmDynamics, q: &JointVector) -> Result<JointVector, DynamicsError> {
    check_finite("joint angle", q)?;
    let cs = trig(d, q);
    let zero = JointVector::zeros();
    finite_result(
        "gravity torque",
        rnea_core(d, &cs, &zero, &zero, true, None),
    )
}
