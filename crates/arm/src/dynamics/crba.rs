//! The mass matrix by the composite-rigid-body algorithm, its derivatives, and the
//! Coriolis matrix in Christoffel form (thesis Eq. 4.41).
//!
//! Everything is written in DH frame 0 with spatial (Plücker) vectors about its origin
//! O, which makes composite inertias plain sums:
//!
//! - joint i's unit motion is `sᵢ = (zᵢ; pᵢ × zᵢ)` (angular; linear velocity of the point
//!   at O), zᵢ its axis and pᵢ a point on it;
//! - a body's spatial inertia maps a motion `(ω; v)` to its momentum
//!   `(I_O ω + h × v; m v − h × ω)`, with `h` its first moment and `I_O` its inertia about O;
//! - the composite `Iᶜⱼ` of bodies j..6 is the sum of theirs, and `Mᵢⱼ = sᵢᵀ Iᶜⱼ sⱼ`
//!   for i ≤ j.
//!
//! Differentiating `Mᵢⱼ = sᵢᵀ Iᶜⱼ sⱼ` with `∂sᵢ/∂qₗ = sₗ × sᵢ` (l < i) and
//! `∂Iᶜ/∂qₗ = sₗ×* Iᶜ − Iᶜ sₗ×` on the bodies joint l moves gives, for i ≤ j:
//!
//! ```text
//! ∂Mᵢⱼ/∂qₗ = 0                                              l < i
//!          = (sᵢ × sₗ)ᵀ Iᶜⱼ sⱼ                              i ≤ l ≤ j
//!          = (sᵢ × sₗ)ᵀ Iᶜₗ sⱼ + (sⱼ × sₗ)ᵀ Iᶜₗ sᵢ          l > j
//! ```
//! and from those the Christoffel symbols
//! `C_kj = Σᵢ ½ (∂M_kj/∂qᵢ + ∂M_ki/∂qⱼ − ∂M_ij/∂q_k) q̇ᵢ`.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::dynamics::rnea::{Trig, local_rotation, trig};
use crate::dynamics::{ArmDynamics, BodyParameters, DynamicsError, check_finite};
use crate::model::{JOINT_COUNT, JointVector};

/// A spatial motion vector about O: (angular, linear at O).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Motion {
    pub(crate) w: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
}

impl Motion {
    /// Spatial cross product `self × other` of motion vectors.
    #[inline(always)]
    fn cross(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// Pairing with a force (moment at O; force): power.
    #[inline(always)]
    fn dot(&self, f: &Motion) -> f64 {
        self.w.dot(&f.w) + self.v.dot(&f.v)
    }
}

/// Momentum `(I_O ω + h × v; m v − h × ω)` of a body moving with `s`.
#[inline(always)]
fn momentum(b: &BodyParameters, s: &Motion) -> Motion {
    Motion {
        w: b.inertia * s.w + b.first_moment.cross(&s.v),
        v: s.v * b.mass - b.first_moment.cross(&s.w),
    }
}

#[inline(always)]
fn add(a: &BodyParameters, b: &BodyParameters) -> BodyParameters {
    BodyParameters {
        mass: a.mass + b.mass,
        first_moment: a.first_moment + b.first_moment,
        inertia: a.inertia + b.inertia,
    }
}

/// Joint motions and composite inertias in frame 0.
pub(crate) struct SpatialChain {
    pub(crate) motion: [Motion; JOINT_COUNT],
    pub(crate) composite: [BodyParameters; JOINT_COUNT],
}

#[inline(always)]
pub(crate) fn spatial_chain(d: &ArmDynamics, cs: &Trig) -> SpatialChain {
    let zero = Motion {
        w: Vector3::zeros(),
        v: Vector3::zeros(),
    };
    let mut motion = [zero; JOINT_COUNT];
    let mut composite = d.bodies;
    let mut r = Matrix3::identity();
    let mut p = Vector3::zeros();
    for i in 0..JOINT_COUNT {
        let j = &d.joints[i];
        p += r * j.origin_m;
        r *= local_rotation(j, cs[i]);
        let z: Vector3<f64> = r.column(2).into_owned();
        motion[i] = Motion { w: z, v: p.cross(&z) };
        composite[i] = d.bodies[i].in_parent(&r, &p);
    }
    for i in (0..JOINT_COUNT - 1).rev() {
        composite[i] = add(&composite[i], &composite[i + 1]);
    }
    SpatialChain { motion, composite }
}

/// Rigid-body mass matrix on precomputed trig values, no checks.
#[inline(always)]
pub(crate) fn mass_matrix_core(d: &ArmDynamics, cs: &Trig) -> Matrix6<f64> {
    let c = spatial_chain(d, cs);
    let mut m = Matrix6::zeros();
    for j in 0..JOINT_COUNT {
        let f = momentum(&c.composite[j], &c.motion[j]);
        for i in 0..=j {
            let mij = c.motion[i].dot(&f);
            m[(i, j)] = mij;
            m[(j, i)] = mij;
        }
    }
    m
}

/// The rigid-body mass matrix `M(q)` (thesis Eq. 4.37–4.38: `KE = ½ q̇ᵀ M q̇`), kg·m²,
/// symmetric positive definite, at user angles `q` (rad). Rotor inertia is not included:
/// add [`ArmDynamics::rotor_inertia_matrix`] for the joint-space inertia the motors see.
#[inline]
pub fn mass_matrix(d: &ArmDynamics, q: &JointVector) -> Result<Matrix6<f64>, DynamicsError> {
    check_finite("joint angle", q)?;
    let m = mass_matrix_core(d, &trig(d, q));
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(DynamicsError::NonFiniteResult { what: "mass matrix" })
    }
}

/// `∂M/∂qₗ` for l = 1..6 (index l−1), kg·m²/rad, in closed form (module docs).
pub fn mass_matrix_derivatives(d: &ArmDynamics, q: &JointVector) -> Result<[Matrix6<f64>; JOINT_COUNT], DynamicsError> {
    check_finite("joint angle", q)?;
    Ok(derivatives_core(&spatial_chain(d, &trig(d, q))))
}

fn derivatives_core(c: &SpatialChain) -> [Matrix6<f64>; JOINT_COUNT] {
    let s = &c.motion;
    let ic = &c.composite;
    let mut dm = [Matrix6::zeros(); JOINT_COUNT];
    for i in 0..JOINT_COUNT {
        for j in i..JOINT_COUNT {
            let fj = momentum(&ic[j], &s[j]);
            for l in i..JOINT_COUNT {
                let x = if l <= j {
                    s[i].cross(&s[l]).dot(&fj)
                } else {
                    s[i].cross(&s[l]).dot(&momentum(&ic[l], &s[j])) + s[j].cross(&s[l]).dot(&momentum(&ic[l], &s[i]))
                };
                dm[l][(i, j)] = x;
                dm[l][(j, i)] = x;
            }
        }
    }
    dm
}

/// The Coriolis and centrifugal matrix `C(q, q̇)` in Christoffel form (thesis Eq. 4.41),
/// N·m·s/rad: `C q̇` is the velocity part of the inverse dynamics and `Ṁ − 2C` is
/// skew-symmetric. Rotor inertia is constant and adds nothing here.
pub fn coriolis_matrix(d: &ArmDynamics, q: &JointVector, v: &JointVector) -> Result<Matrix6<f64>, DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    let dm = derivatives_core(&spatial_chain(d, &trig(d, q)));
    let mut c = Matrix6::zeros();
    for k in 0..JOINT_COUNT {
        for j in 0..JOINT_COUNT {
            let mut sum = 0.0;
            for i in 0..JOINT_COUNT {
                sum += (dm[i][(k, j)] + dm[j][(k, i)] - dm[k][(i, j)]) * v[i];
            }
            c[(k, j)] = 0.5 * sum;
        }
    }
    if c.iter().all(|x| x.is_finite()) {
        Ok(c)
    } else {
        Err(DynamicsError::NonFiniteResult { what: "Coriolis matrix" })
    }
}
