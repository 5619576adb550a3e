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
use crate::dynamics::{ArmDynamics, BodyParameters, DynamicsError, all_finite, check_finite};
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
        motion[i] = Motion {
            w: z,
            v: p.cross(&z),
        };
        composite[i] = d.bodies[i].in_parent(&r, &p);
    }
    for i in (0..JOINT_COUNT - 1).rev() {
        composite[i] = add(&composite[i], &composite[i + 1]);
    }
    SpatialChain { motion, composite }
}

/// A symmetric 3×3 tensor by its six entries.
#[derive(Clone, Copy, Debug)]
struct Sym {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

/// A (composite) body in a link frame: mass, first moment, inertia about the origin.
#[derive(Clone, Copy, Debug)]
struct Local {
    m: f64,
    h: [f64; 3],
    i: Sym,
}

impl Local {
    #[inline(always)]
    fn of(b: &BodyParameters) -> Self {
        let i = &b.inertia;
        Local {
            m: b.mass,
            h: [b.first_moment.x, b.first_moment.y, b.first_moment.z],
            i: Sym {
                xx: i[(0, 0)],
                yy: i[(1, 1)],
                zz: i[(2, 2)],
                xy: i[(0, 1)],
                xz: i[(0, 2)],
                yz: i[(1, 2)],
            },
        }
    }
}

/// `Rz(θ) S Rz(θ)ᵀ` with `c2 = cos 2θ`, `s2 = sin 2θ`: the x–y block turns by 2θ.
#[inline(always)]
fn rotate_xy(s: &Sym, c: f64, sn: f64, c2: f64, s2: f64) -> Sym {
    let mean = 0.5 * (s.xx + s.yy);
    let half = 0.5 * (s.xx - s.yy);
    Sym {
        xx: mean + half * c2 - s.xy * s2,
        yy: mean - half * c2 + s.xy * s2,
        xy: half * s2 + s.xy * c2,
        xz: c * s.xz - sn * s.yz,
        yz: sn * s.xz + c * s.yz,
        zz: s.zz,
    }
}

/// `Rx(α) S Rx(α)ᵀ`: the y–z block turns by 2α.
#[inline(always)]
fn rotate_yz(s: &Sym, c: f64, sn: f64, c2: f64, s2: f64) -> Sym {
    let mean = 0.5 * (s.yy + s.zz);
    let half = 0.5 * (s.yy - s.zz);
    Sym {
        yy: mean + half * c2 - s.yz * s2,
        zz: mean - half * c2 + s.yz * s2,
        yz: half * s2 + s.yz * c2,
        xy: c * s.xy - sn * s.xz,
        xz: sn * s.xy + c * s.xz,
        xx: s.xx,
    }
}

/// `Rx(α)·Rz(θ)·v` by the two plane rotations (8 multiplications).
#[inline(always)]
fn rotate(v: [f64; 3], (ct, st): (f64, f64), ca: f64, sa: f64) -> [f64; 3] {
    let x = ct * v[0] - st * v[1];
    let y = st * v[0] + ct * v[1];
    [x, ca * y - sa * v[2], sa * y + ca * v[2]]
}

#[inline(always)]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Rigid-body mass matrix on precomputed trig values, no checks.
///
/// Composite-rigid-body algorithm in link frames (Featherstone), specialised to Craig DH
/// joints: composite inertias move from frame i+1 to frame i by two plane rotations
/// (θ about z, then α about x, each turning a 2×2 block by the double angle) and the
/// parallel-axis shift; then each column's momentum `Iᶜⱼ ẑ` travels down the chain and
/// its z moment in frame i is `Mᵢⱼ`. (The frame-0 form in [`spatial_chain`] gives the
/// same matrix and serves the derivatives; this one is about twice as fast.)
#[inline(always)]
pub(crate) fn mass_matrix_core(d: &ArmDynamics, cs: &Trig) -> Matrix6<f64> {
    const N: usize = JOINT_COUNT;
    // A plain array: constant-size indexing lets the compiler drop the bounds checks that
    // nalgebra's `(i, j)` indexing keeps; M is symmetric, so rows and columns agree.
    let mut out = [[0.0f64; N]; N];
    // Column j's momentum (moment about the frame origin; force), carried down the chain.
    let mut n = [[0.0f64; 3]; N];
    let mut f = [[0.0f64; 3]; N];
    let mut comp = Local::of(&d.bodies[N - 1]);
    // Momentum of composite j turning about its own z: (I ẑ; −h × ẑ).
    n[N - 1] = [comp.i.xz, comp.i.yz, comp.i.zz];
    f[N - 1] = [-comp.h[1], comp.h[0], 0.0];
    out[N - 1][N - 1] = comp.i.zz;
    // Level by level from frame i+1 down to frame i: the composite moves one frame, and so
    // do the momenta of all columns already started. Those column updates are independent
    // of each other, which keeps the pipeline full.
    for i in (0..N - 1).rev() {
        let jn = &d.joints[i + 1];
        let (ct, st) = cs[i + 1];
        let (ca, sa) = (jn.cos_alpha, jn.sin_alpha);
        let p = [jn.origin_m.x, jn.origin_m.y, jn.origin_m.z];
        for j in i + 1..N {
            let fj = rotate(f[j], (ct, st), ca, sa);
            let rn = rotate(n[j], (ct, st), ca, sa);
            let pf = cross(&p, &fj);
            n[j] = [rn[0] + pf[0], rn[1] + pf[1], rn[2] + pf[2]];
            f[j] = fj;
            out[i][j] = n[j][2];
            out[j][i] = n[j][2];
        }
        let r1 = rotate_xy(&comp.i, ct, st, ct * ct - st * st, 2.0 * ct * st);
        let r2 = rotate_yz(&r1, ca, sa, ca * ca - sa * sa, 2.0 * ca * sa);
        let h = rotate(comp.h, (ct, st), ca, sa);
        let m = comp.m;
        // I' = R I Rᵀ + m(p·p 1 − p pᵀ) + (2 p·h 1 − h pᵀ − p hᵀ).
        let pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        let ph = p[0] * h[0] + p[1] * h[1] + p[2] * h[2];
        let diag = m * pp + 2.0 * ph;
        let own = Local::of(&d.bodies[i]);
        comp = Local {
            m: own.m + m,
            h: [
                own.h[0] + h[0] + m * p[0],
                own.h[1] + h[1] + m * p[1],
                own.h[2] + h[2] + m * p[2],
            ],
            i: Sym {
                xx: own.i.xx + r2.xx + diag - m * p[0] * p[0] - 2.0 * h[0] * p[0],
                yy: own.i.yy + r2.yy + diag - m * p[1] * p[1] - 2.0 * h[1] * p[1],
                zz: own.i.zz + r2.zz + diag - m * p[2] * p[2] - 2.0 * h[2] * p[2],
                xy: own.i.xy + r2.xy - m * p[0] * p[1] - h[0] * p[1] - p[0] * h[1],
                xz: own.i.xz + r2.xz - m * p[0] * p[2] - h[0] * p[2] - p[0] * h[2],
                yz: own.i.yz + r2.yz - m * p[1] * p[2] - h[1] * p[2] - p[1] * h[2],
            },
        };
        n[i] = [comp.i.xz, comp.i.yz, comp.i.zz];
        f[i] = [-comp.h[1], comp.h[0], 0.0];
        out[i][i] = comp.i.zz;
    }
    Matrix6::from(out)
}

/// The same matrix from the frame-0 spatial chain (`Mᵢⱼ = sᵢᵀ Iᶜⱼ sⱼ`); kept as the
/// reference the fast form is tested against.
#[cfg(test)]
pub(crate) fn mass_matrix_frame0(d: &ArmDynamics, cs: &Trig) -> Matrix6<f64> {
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
    if all_finite(m.as_slice()) {
        Ok(m)
    } else {
        Err(DynamicsError::NonFiniteResult {
            what: "mass matrix",
        })
    }
}

/// `∂M/∂qₗ` for l = 1..6 (index l−1), kg·m²/rad, in closed form (module docs).
pub fn mass_matrix_derivatives(
    d: &ArmDynamics,
    q: &JointVector,
) -> Result<[Matrix6<f64>; JOINT_COUNT], DynamicsError> {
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
                    s[i].cross(&s[l]).dot(&momentum(&ic[l], &s[j]))
                        + s[j].cross(&s[l]).dot(&momentum(&ic[l], &s[i]))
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
pub fn coriolis_matrix(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
) -> Result<Matrix6<f64>, DynamicsError> {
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
    if all_finite(c.as_slice()) {
        Ok(c)
    } else {
        Err(DynamicsError::NonFiniteResult {
            what: "Coriolis matrix",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_frame_crba_equals_the_frame0_form() {
        // Protects the specialised plane-rotation CRBA against the plain spatial-algebra
        // form the Coriolis derivatives use, so both describe the same M(q).
        let arm = crate::model::SerialArm::crs_a465().with_base(
            crate::pose::WorldCoordinates::from_array([10.0, 20.0, 30.0, 0.4, -0.3, 0.2]).to_pose(),
        );
        let d = ArmDynamics::new(&arm, &crate::dynamics::DynamicModel::crs_a465()).unwrap();
        for k in 0..20 {
            let q = JointVector::from_fn(|i, _| ((k * 7 + i * 3) as f64 * 0.37).sin() * 3.0);
            let cs = trig(&d, &q);
            let a = mass_matrix_core(&d, &cs);
            let b = mass_matrix_frame0(&d, &cs);
            assert!((a - b).abs().max() < 1e-13, "{a} vs {b}");
        }
    }
}
