//! Forward dynamics by a Cholesky solve of the joint-space inertia, and the energies
//! that the integration tests check it against.
//!
//! `q̈ = (M + M_r)⁻¹ (τ − b)`, where the bias `b` is the inverse dynamics at `q̈ = 0`
//! (Coriolis, gravity, friction, −Jᵀ F_ext). For six joints this is cheaper than the
//! articulated-body algorithm: one trig pass shared by CRBA and RNEA, then a 6×6
//! Cholesky factorisation (about 90 flops) on the stack.

use nalgebra::Matrix6;

use crate::dynamics::crba::{mass_matrix_core, spatial_chain};
use crate::dynamics::rnea::{friction_torques, rnea_core, trig};
use crate::dynamics::{ArmDynamics, DynamicsError, Effects, Wrench, all_finite, check_finite};
use crate::model::{JOINT_COUNT, JointVector};

/// Solves `A x = b` for symmetric positive definite `A` by Cholesky `A = L Lᵀ`, on the
/// stack. `None` when `A` is not positive definite (a pivot ≤ 0 or not finite).
// Index loops mirror the textbook recurrences L[i][j] = (A[i][j] − Σₖ L[i][k]L[j][k]) / L[j][j].
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn cholesky_solve(a: &Matrix6<f64>, b: &JointVector) -> Option<JointVector> {
    const N: usize = JOINT_COUNT;
    let mut l = [[0.0f64; N]; N];
    let mut inv_diag = [0.0f64; N];
    for j in 0..N {
        let mut s = a[(j, j)];
        for k in 0..j {
            s -= l[j][k] * l[j][k];
        }
        if s.is_nan() || s <= 0.0 {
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

/// `M(q) [+ M_r]` and the bias `C q̇ [+ g] [+ B q̇ + F_c sgn q̇] − Jᵀ F_ext` from one
/// shared trigonometry pass; inputs already checked by the caller.
#[inline]
fn inertia_and_bias_core(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    effects: Effects,
    external: Option<&Wrench>,
) -> (Matrix6<f64>, JointVector) {
    let cs = trig(d, q);
    let mut m = mass_matrix_core(d, &cs);
    if effects.rotor_inertia {
        m += d.rotor_matrix;
    }
    let mut bias = rnea_core(d, &cs, v, &JointVector::zeros(), effects.gravity, external);
    if effects.friction {
        bias += friction_torques(d, v);
    }
    (m, bias)
}

/// Forward dynamics: joint accelerations (rad/s²) under joint torques `tau` (N·m) at user
/// angles `q` (rad) and speeds `v` (rad/s), the inverse of
/// [`inverse_dynamics`](crate::dynamics::inverse_dynamics) with the same `effects` and
/// `external` wrench on the tool (world frame). Stack only.
#[inline]
pub fn forward_dynamics(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    tau: &JointVector,
    effects: Effects,
    external: Option<&Wrench>,
) -> Result<JointVector, DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    check_finite("joint torque", tau)?;
    if let Some(w) = external {
        w.check_finite()?;
    }
    let (m, bias) = inertia_and_bias_core(d, q, v, effects, external);
    let acc = cholesky_solve(&m, &(tau - bias)).ok_or_else(|| DynamicsError::Singular {
        what: "joint-space inertia",
        detail: "not positive definite (a chain with massless links?)".into(),
    })?;
    if all_finite(acc.as_slice()) {
        Ok(acc)
    } else {
        Err(DynamicsError::NonFiniteResult {
            what: "joint acceleration",
        })
    }
}

/// Kinetic energy `½ q̇ᵀ (M(q) [+ M_r]) q̇`, J.
pub fn kinetic_energy(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    rotor_inertia: bool,
) -> Result<f64, DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    let mut m = mass_matrix_core(d, &trig(d, q));
    if rotor_inertia {
        m += d.rotor_matrix;
    }
    Ok(0.5 * v.dot(&(m * v)))
}

/// Potential energy of gravity `V = −Σ mᵢ g · cᵢ` (thesis Eq. 4.33), J, with the
/// centres of mass `cᵢ` in the world frame (zero at the world origin's height).
pub fn potential_energy(d: &ArmDynamics, q: &JointVector) -> Result<f64, DynamicsError> {
    check_finite("joint angle", q)?;
    let chain = spatial_chain(d, &trig(d, q));
    // The composite of all bodies holds Σ m and Σ m c (about frame 0's origin, frame 0).
    let all = &chain.composite[0];
    let first_moment_world = d.world_from_frame0 * all.first_moment + d.frame0_origin_m * all.mass;
    // Gravity straight from the model, not from the frame-0 vector the RNEA uses, so that
    // tests of g = ∂V/∂q also check how the Base transform enters.
    let g_world = nalgebra::Vector3::new(0.0, 0.0, -d.model.gravity_m_s2);
    Ok(-g_world.dot(&first_moment_world))
}

/// The two halves of the equation of motion at one state, from one shared trig pass:
/// the joint-space inertia `M(q) [+ M_r]` (kg·m²) and the bias
/// `b = C(q, q̇) q̇ [+ g(q)] [+ B q̇ + F_c sgn(q̇)] − Jᵀ F_ext` (N·m), so that
/// `(M [+ M_r]) q̈ + b = τ`. For integrators that must solve with a modified inertia
/// (e.g. implicit joint compliance, `M + h·Λ`); [`forward_dynamics`] is the plain solve.
/// Stack only.
#[inline]
pub fn inertia_and_bias(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    effects: Effects,
    external: Option<&Wrench>,
) -> Result<(Matrix6<f64>, JointVector), DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    if let Some(w) = external {
        w.check_finite()?;
    }
    let (m, bias) = inertia_and_bias_core(d, q, v, effects, external);
    if all_finite(m.as_slice()) && all_finite(bias.as_slice()) {
        Ok((m, bias))
    } else {
        Err(DynamicsError::NonFiniteResult {
            what: "joint-space inertia or bias",
        })
    }
}
