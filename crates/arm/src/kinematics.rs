//! Forward kinematics, the geometric Jacobian and nearness to singularity.
//!
//! All functions take *user* joint angles (rad) and return world-frame results
//! with lengths in mm. Nothing here allocates: frames live on the stack.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::math::sin_cos;
use crate::model::{Frame, JOINT_COUNT, JointVector, SerialArm, Twist};
use crate::pose::Pose;

/// World frames of every DH frame `0..6` (after each joint turns) and of the tool.
#[derive(Clone, Copy, Debug)]
pub struct ChainFrames {
    /// Frame i+1 of the DH chain (joint i+1 turns about its z axis), world frame.
    pub joints: [Frame; JOINT_COUNT],
    /// The tool point's frame, world.
    pub tool: Frame,
}

/// `frame · Rx(α)·Tx(a)·Rz(θ)·Tz(d)` for one Craig DH link, with (cos θ, sin θ)
/// given. The product is written on the columns: `Rx(α)` mixes y and z (or just
/// swaps them for α = ±π/2), `Rz(θ)` mixes x and y, and the origin moves by `a`
/// along the old x and `d` along the new z.
#[inline(always)]
fn dh_step(frame: &Frame, a_mm: f64, d_mm: f64, twist: Twist, (ct, st): (f64, f64)) -> Frame {
    let r = &frame.rotation;
    let x: Vector3<f64> = r.column(0).into_owned();
    let y0: Vector3<f64> = r.column(1).into_owned();
    let z0: Vector3<f64> = r.column(2).into_owned();
    let (y, z) = match twist {
        Twist::Zero => (y0, z0),
        Twist::PlusHalfPi => (z0, -y0),
        Twist::MinusHalfPi => (-z0, y0),
        Twist::General(ca, sa) => (y0 * ca + z0 * sa, z0 * ca - y0 * sa),
    };
    let xn = x * ct + y * st;
    let yn = y * ct - x * st;
    let mut translation = frame.translation;
    if a_mm != 0.0 {
        translation += x * a_mm;
    }
    if d_mm != 0.0 {
        translation += z * d_mm;
    }
    Frame {
        rotation: Matrix3::from_columns(&[xn, yn, z]),
        translation,
    }
}

/// (cos θᵢ, sin θᵢ) of every kinematic angle, computed before the chain so the
/// six independent evaluations overlap instead of waiting on each frame product.
#[inline(always)]
fn joint_cos_sin(arm: &SerialArm, q_rad: &JointVector) -> [(f64, f64); JOINT_COUNT] {
    // sin/cos are 2π-periodic, so the kinematic angle needs no wrapping here.
    let mut out = [(1.0, 0.0); JOINT_COUNT];
    for (i, cs) in out.iter_mut().enumerate() {
        let (s, c) = sin_cos(q_rad[i] + arm.joint_offsets_rad[i]);
        *cs = (c, s);
    }
    out
}

/// World frames of all joints and of the tool for user angles `q_rad`.
#[inline]
pub fn chain_frames(arm: &SerialArm, q_rad: &JointVector) -> ChainFrames {
    let cs = joint_cos_sin(arm, q_rad);
    let mut frame = arm.prefix;
    let mut joints = [Frame::identity(); JOINT_COUNT];
    for (i, joint) in joints.iter_mut().enumerate() {
        let link = &arm.links[i];
        frame = dh_step(&frame, link.a_mm, link.d_mm, arm.twists[i], cs[i]);
        *joint = frame;
    }
    ChainFrames {
        joints,
        tool: frame.compose(&arm.suffix),
    }
}

/// The tool point's frame in the world: `Base·Shoulder·T_arm(θ)·Flange·Tool`.
#[inline]
pub fn tool_frame(arm: &SerialArm, q_rad: &JointVector) -> Frame {
    let cs = joint_cos_sin(arm, q_rad);
    let mut frame = arm.prefix;
    for (i, link) in arm.links.iter().enumerate() {
        frame = dh_step(&frame, link.a_mm, link.d_mm, arm.twists[i], cs[i]);
    }
    frame.compose(&arm.suffix)
}

/// Forward kinematics: the tool pose in the world for user joint angles (rad).
///
/// For the A465 this equals the closed form of thesis Eq. 4.8–4.10 composed with
/// the shoulder, flange and tool transforms (tested).
#[inline]
pub fn forward_kinematics(arm: &SerialArm, q_rad: &JointVector) -> Pose {
    tool_frame(arm, q_rad).to_pose()
}

/// The geometric Jacobian at the tool point in the world frame (thesis Eq. 4.27–4.28):
/// `[v; ω] = J q̇` with `v` in mm/s (rows 0–2) over `ω` in rad/s (rows 3–5); column
/// i is `[zᵢ × (p_tool − pᵢ); zᵢ]` for joint i's axis `zᵢ` through `pᵢ`.
#[inline]
pub fn jacobian(arm: &SerialArm, q_rad: &JointVector) -> Matrix6<f64> {
    jacobian_and_tool(arm, q_rad).0
}

/// The Jacobian of [`jacobian`] and the tool frame from one pass over the chain.
#[inline]
pub fn jacobian_and_tool(arm: &SerialArm, q_rad: &JointVector) -> (Matrix6<f64>, Frame) {
    let frames = chain_frames(arm, q_rad);
    let tip = frames.tool.translation;
    let mut j = Matrix6::zeros();
    for (i, f) in frames.joints.iter().enumerate() {
        let z: Vector3<f64> = f.rotation.column(2).into_owned();
        let v = z.cross(&(tip - f.translation));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    (j, frames.tool)
}

/// How near a configuration is to a singularity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityMeasure {
    /// Yoshikawa's manipulability `√det(Jₙ Jₙᵀ) = |det Jₙ|`, dimensionless.
    pub manipulability: f64,
    /// Smallest singular value of `Jₙ`, dimensionless; zero at a singularity.
    pub min_singular_value: f64,
    /// Largest over smallest singular value (∞ at a singularity).
    pub condition_number: f64,
}

/// Nearness to singularity of a Jacobian from [`jacobian`].
///
/// The linear rows are divided by `length_scale_mm` (use
/// [`SerialArm::characteristic_length_mm`]) so that all entries are
/// dimensionless and the singular values do not depend on the choice of mm.
pub fn singularity_measure(jacobian: &Matrix6<f64>, length_scale_mm: f64) -> SingularityMeasure {
    let mut jn = *jacobian;
    jn.fixed_view_mut::<3, 6>(0, 0).unscale_mut(length_scale_mm);
    let manipulability = jn.determinant().abs();
    let sv = jn.singular_values();
    let (min, max) = (sv.min(), sv.max());
    SingularityMeasure {
        manipulability,
        min_singular_value: min,
        condition_number: if min > 0.0 { max / min } else { f64::INFINITY },
    }
}
