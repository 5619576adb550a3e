//! The dynamic regressor `Y(q, q̇, q̈)` with `τ = Y θ` (thesis §4.5.6).
//!
//! `θ` holds, per link i = 1..6, the ten standard parameters about its DH frame origin in
//! SI, `[m, m cₓ, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]` (link 6 includes the
//! payload), then per joint `[I_rotor, f_v, f_c]` (rotor inertia motor side, viscous and
//! Coulomb friction): 78 parameters. `Y θ` equals
//! [`inverse_dynamics`](crate::dynamics::inverse_dynamics) with [`Effects::ALL`] and no
//! external wrench.
//!
//! The Newton–Euler equations of link k in its own frame are linear in its parameters:
//! `f = m v̇ + ([ω̇]× + [ω]×[ω]×) h`, `n = −[v̇]× h + (L(ω̇) + [ω]× L(ω)) ι` with
//! `I x = L(x) ι`. Each link's 3×10 force and moment blocks are carried inward frame by
//! frame like the wrenches of the RNEA (`A' = R A`, `B' = R B + [p]× A'`), and the z row of
//! the moment block in frame i is the link's contribution to joint i's torque.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::dynamics::inertia::skew;
use crate::dynamics::rnea::{local_rotation, sign, trig};
use crate::dynamics::{ArmDynamics, DynamicsError, Effects, all_finite, check_finite};
use crate::model::{JOINT_COUNT, JointVector};

/// Standard parameters per link.
pub const LINK_PARAMETERS: usize = 10;
/// Parameters per joint drive: rotor inertia, viscous and Coulomb friction.
pub const DRIVE_PARAMETERS: usize = 3;
/// Length of θ: 6 × 10 link parameters + 6 × 3 drive parameters.
pub const PARAMETER_COUNT: usize = JOINT_COUNT * (LINK_PARAMETERS + DRIVE_PARAMETERS);

/// The parameter vector θ (layout in the module docs).
pub type ParameterVector = SVector<f64, PARAMETER_COUNT>;

/// The regressor: 6 joint torques × 78 parameters.
pub type Regressor = SMatrix<f64, JOINT_COUNT, PARAMETER_COUNT>;

/// Column of link `link`'s (0-based) parameter `k` (0..10).
#[inline]
pub const fn link_column(link: usize, k: usize) -> usize {
    LINK_PARAMETERS * link + k
}

/// Column of joint `joint`'s (0-based) drive parameter `k` (0 rotor, 1 viscous, 2 Coulomb).
#[inline]
pub const fn drive_column(joint: usize, k: usize) -> usize {
    LINK_PARAMETERS * JOINT_COUNT + DRIVE_PARAMETERS * joint + k
}

/// Names and units of θ's entries, e.g. `("m1", "kg")`, `("Ixy3", "kg·m²")`,
/// `("fc6", "N·m")`.
pub fn parameter_names() -> [(String, &'static str); PARAMETER_COUNT] {
    const LINK: [(&str, &str); LINK_PARAMETERS] = [
        ("m", "kg"),
        ("mx", "kg·m"),
        ("my", "kg·m"),
        ("mz", "kg·m"),
        ("Ixx", "kg·m²"),
        ("Ixy", "kg·m²"),
        ("Ixz", "kg·m²"),
        ("Iyy", "kg·m²"),
        ("Iyz", "kg·m²"),
        ("Izz", "kg·m²"),
    ];
    const DRIVE: [(&str, &str); DRIVE_PARAMETERS] =
        [("Ia", "kg·m²"), ("fv", "N·m·s/rad"), ("fc", "N·m")];
    std::array::from_fn(|c| {
        if c < LINK_PARAMETERS * JOINT_COUNT {
            let (n, u) = LINK[c % LINK_PARAMETERS];
            (format!("{n}{}", c / LINK_PARAMETERS + 1), u)
        } else {
            let c = c - LINK_PARAMETERS * JOINT_COUNT;
            let (n, u) = DRIVE[c % DRIVE_PARAMETERS];
            (format!("{n}{}", c / DRIVE_PARAMETERS + 1), u)
        }
    })
}

/// θ of a compiled model (payload merged into link 6).
pub fn parameter_vector(d: &ArmDynamics) -> ParameterVector {
    let mut theta = ParameterVector::zeros();
    for (i, b) in d.bodies.iter().enumerate() {
        for (k, x) in b.to_array().iter().enumerate() {
            theta[link_column(i, k)] = *x;
        }
    }
    for (j, drive) in d.model.joints.iter().enumerate() {
        theta[drive_column(j, 0)] = drive.rotor_inertia_kg_m2;
        theta[drive_column(j, 1)] = drive.viscous_nm_s_per_rad;
        theta[drive_column(j, 2)] = drive.coulomb_nm;
    }
    theta
}

/// `L(x)` with `I x = L(x) ι`, ι = (I_xx, I_xy, I_xz, I_yy, I_yz, I_zz).
#[inline(always)]
fn inertia_operator(x: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    SMatrix::<f64, 3, 6>::new(
        x.x, x.y, x.z, 0.0, 0.0, 0.0, //
        0.0, x.x, 0.0, x.y, x.z, 0.0, //
        0.0, 0.0, x.x, 0.0, x.y, x.z,
    )
}

/// The regressor `Y(q, q̇, q̈)` at user angles `q` (rad), speeds `v` (rad/s) and
/// accelerations `a` (rad/s²), with gravity as `effects.gravity` says (rotor and friction
/// columns are always filled; θ decides whether they count). `Y θ` is in N·m. Stack only.
pub fn regressor(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    a: &JointVector,
    effects: Effects,
) -> Result<Regressor, DynamicsError> {
    check_finite("joint angle", q)?;
    check_finite("joint speed", v)?;
    check_finite("joint acceleration", a)?;
    let cs = trig(d, q);
    let mut y = Regressor::zeros();
    let mut rot = [Matrix3::zeros(); JOINT_COUNT];
    let mut blocks = [(
        SMatrix::<f64, 3, 10>::zeros(),
        SMatrix::<f64, 3, 10>::zeros(),
    ); JOINT_COUNT];
    let mut w = Vector3::zeros();
    let mut wd = Vector3::zeros();
    let mut vd = if effects.gravity {
        -d.gravity_frame0
    } else {
        Vector3::zeros()
    };
    for i in 0..JOINT_COUNT {
        let j = &d.joints[i];
        let r = local_rotation(j, cs[i]);
        let p = &j.origin_m;
        vd = r.tr_mul(&(vd + wd.cross(p) + w.cross(&w.cross(p))));
        let w_in = r.tr_mul(&w);
        w = w_in + Vector3::z() * v[i];
        wd = r.tr_mul(&wd) + w_in.cross(&(Vector3::z() * v[i])) + Vector3::z() * a[i];
        rot[i] = r;
        let (sw, swd, svd) = (skew(&w), skew(&wd), skew(&vd));
        let mut f = SMatrix::<f64, 3, 10>::zeros();
        let mut n = SMatrix::<f64, 3, 10>::zeros();
        f.fixed_view_mut::<3, 1>(0, 0).copy_from(&vd);
        f.fixed_view_mut::<3, 3>(0, 1).copy_from(&(swd + sw * sw));
        n.fixed_view_mut::<3, 3>(0, 1).copy_from(&(-svd));
        n.fixed_view_mut::<3, 6>(0, 4)
            .copy_from(&(inertia_operator(&wd) + sw * inertia_operator(&w)));
        blocks[i] = (f, n);
    }
    for (k, (f0, n0)) in blocks.iter().enumerate() {
        let (mut f, mut n) = (*f0, *n0);
        for i in (0..=k).rev() {
            for c in 0..LINK_PARAMETERS {
                y[(i, link_column(k, c))] = n[(2, c)];
            }
            if i > 0 {
                let r = &rot[i];
                f = r * f;
                n = r * n + skew(&d.joints[i].origin_m) * f;
            }
        }
    }
    // Rotor j: M_r = Σⱼ I_j gⱼ gⱼᵀ with gⱼ row j of G = diag(r)·C, so its column is gⱼ (gⱼ·q̈).
    let t = d.arm.transmission();
    for jn in 0..JOINT_COUNT {
        let g = JointVector::from_fn(|c, _| t.gear_ratio[jn] * t.coupling[(jn, c)]);
        let ga = g.dot(a);
        for i in 0..JOINT_COUNT {
            y[(i, drive_column(jn, 0))] = g[i] * ga;
        }
        y[(jn, drive_column(jn, 1))] = v[jn];
        y[(jn, drive_column(jn, 2))] = sign(v[jn]);
    }
    if all_finite(y.as_slice()) {
        Ok(y)
    } else {
        Err(DynamicsError::NonFiniteResult { what: "regressor" })
    }
}
