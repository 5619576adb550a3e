//! The serial-arm model: an immutable description of a six-joint revolute chain.
//!
//! Geometry is given by Denavit–Hartenberg parameters in Craig's (modified)
//! convention (thesis Eq. 4.2): the transform from frame i−1 to frame i is
//! `Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i)`, so each [`DhLink`] holds the
//! twist and length *before* its joint and the offset *along* it. The full chain is
//! `T_world = Base · Shoulder · T_arm(θ) · Flange · Tool` (DESIGN §4).
//!
//! Two joint spaces exist. *User* angles are what the robot reports and what the
//! limits apply to; *kinematic* angles enter the DH equations:
//! `θ = wrap(q + δ)`, `q = wrap(θ − δ)`, with `wrap` into (−π, π].
//!
//! The model is built once, validated, and never changed (Pinocchio's "model"); all
//! algorithms are free functions over it.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use std::f64::consts::{FRAC_PI_2, TAU};

use crate::pose::{Pose, WorldCoordinates};

/// Number of joints of every arm this crate models.
pub const JOINT_COUNT: usize = 6;

/// One value per joint (angles in rad, speeds in rad/s, torques in N·m — the
/// name of each use says which), joint 1 first.
pub type JointVector = Vector6<f64>;

pub use crate::math::wrap_angle;

/// Geometry of one link in Craig's DH convention (thesis Eq. 4.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhLink {
    /// Twist α_{i−1} about x_{i−1} before joint i, rad.
    pub alpha_rad: f64,
    /// Length a_{i−1} along x_{i−1} before joint i, mm.
    pub a_mm: f64,
    /// Offset d_i along z_i after joint i turns, mm.
    pub d_mm: f64,
}

/// A link twist α, sorted into the values that make `Rx(α)` a permutation.
///
/// Most arms (the A465 among them) use only 0 and ±π/2; for those `Rx(α)` swaps
/// and negates axes, so the forward kinematics skip its multiplications. Twists
/// within 1e-15 rad of those values count as exact (cos(π/2) in doubles is 6e-17,
/// which is the same approximation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Twist {
    /// α = 0.
    Zero,
    /// α = +π/2.
    PlusHalfPi,
    /// α = −π/2.
    MinusHalfPi,
    /// Any other α, as (cos α, sin α).
    General(f64, f64),
}

impl Twist {
    /// Classifies a twist angle, rad.
    pub fn of(alpha_rad: f64) -> Twist {
        const EXACT: f64 = 1e-15;
        let a = wrap_angle(alpha_rad);
        if a.abs() < EXACT {
            Twist::Zero
        } else if (a - FRAC_PI_2).abs() < EXACT {
            Twist::PlusHalfPi
        } else if (a + FRAC_PI_2).abs() < EXACT {
            Twist::MinusHalfPi
        } else {
            let (s, c) = crate::math::sin_cos(a);
            Twist::General(c, s)
        }
    }
}

/// The range a joint may move in, user space, rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// Lowest allowed angle, rad.
    pub min_rad: f64,
    /// Highest allowed angle, rad.
    pub max_rad: f64,
}

impl JointLimit {
    /// A symmetric range ±`half_range_rad`.
    pub const fn symmetric(half_range_rad: f64) -> Self {
        Self {
            min_rad: -half_range_rad,
            max_rad: half_range_rad,
        }
    }

    /// How far `angle_rad` lies outside the range (positive above, negative
    /// below, zero inside), rad.
    #[inline]
    pub fn excess(&self, angle_rad: f64) -> f64 {
        if angle_rad > self.max_rad {
            angle_rad - self.max_rad
        } else if angle_rad < self.min_rad {
            angle_rad - self.min_rad
        } else {
            0.0
        }
    }

    /// True when `angle_rad` lies in the closed range.
    #[inline]
    pub fn contains(&self, angle_rad: f64) -> bool {
        self.excess(angle_rad) == 0.0
    }
}

/// Motors, gears and encoders: how joint angles become motor encoder pulses.
///
/// Motor angle in joint units is `C · q_user` with the coupling matrix `C`
/// (identity plus the mechanical couplings; on the A465, joint 3's motor also
/// turns with joint 2: `C[3][2] = 1/ratio₃`). Pulses are that angle times
/// `pulses_per_motor_rev · ratio / 2π`, rounded to the nearest integer, halves away
/// from zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Transmission {
    /// Gear ratio per joint (motor turns per joint turn, signed).
    pub gear_ratio: JointVector,
    /// Encoder pulses per motor revolution.
    pub encoder_pulses_per_rev: JointVector,
    /// Motor-to-joint coupling `C` (see the type's docs).
    pub coupling: Matrix6<f64>,
    /// `C⁻¹`, cached at construction.
    pub(crate) coupling_inverse: Matrix6<f64>,
}

impl Transmission {
    /// Pulses per joint radian, `pulses_per_rev · ratio / 2π` per joint.
    pub fn pulses_per_rad(&self) -> JointVector {
        self.encoder_pulses_per_rev
            .component_mul(&self.gear_ratio)
            .map(|p| p / TAU)
    }
}

/// A validated, immutable six-joint revolute arm.
#[derive(Clone, Debug)]
pub struct SerialArm {
    pub(crate) name: String,
    pub(crate) links: [DhLink; JOINT_COUNT],
    pub(crate) joint_names: [String; JOINT_COUNT],
    pub(crate) joint_offsets_rad: JointVector,
    pub(crate) limits: [JointLimit; JOINT_COUNT],
    pub(crate) max_speed_rad_s: JointVector,
    pub(crate) base: Pose,
    pub(crate) shoulder: Pose,
    pub(crate) flange: Pose,
    pub(crate) tool: Pose,
    pub(crate) ready_user_rad: JointVector,
    pub(crate) transmission: Transmission,
    /// `Base · Shoulder` as a rotation matrix and translation (cached for speed).
    pub(crate) prefix: Frame,
    /// `Flange · Tool`, cached.
    pub(crate) suffix: Frame,
    /// Each link's twist, classified for the structured DH product.
    pub(crate) twists: [Twist; JOINT_COUNT],
}

/// A rigid transform as a rotation matrix and a translation in mm: the form the
/// kinematics work in, since composing and applying matrices is cheaper than
/// quaternions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Orientation; columns are the frame's x, y, z axes in the parent frame.
    pub rotation: Matrix3<f64>,
    /// Origin in the parent frame, mm.
    pub translation: Vector3<f64>,
}

impl Frame {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// The frame of a pose.
    pub fn from_pose(pose: &Pose) -> Self {
        Self {
            rotation: *pose.rotation.to_rotation_matrix().matrix(),
            translation: pose.translation.vector,
        }
    }

    /// The frame of a fixed model transform, with rotation entries within 1e-15
    /// of 0 or ±1 made exact: the quaternion → matrix conversion leaves 2e-16
    /// residue on axis-aligned transforms such as the A465 flange, and exact
    /// entries keep the kinematics free of that noise.
    pub fn from_pose_snapped(pose: &Pose) -> Self {
        let mut f = Self::from_pose(pose);
        for v in f.rotation.iter_mut() {
            for exact in [0.0, 1.0, -1.0] {
                if (*v - exact).abs() < 1e-15 {
                    *v = exact;
                }
            }
        }
        f
    }

    /// The pose of this frame (re-orthonormalised through a quaternion).
    pub fn to_pose(&self) -> Pose {
        crate::pose::pose_from_parts(&self.rotation, self.translation)
    }

    /// `self · other`.
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// `self⁻¹`.
    #[inline]
    pub fn inverse(&self) -> Frame {
        let rt = self.rotation.transpose();
        Frame {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }
}

impl SerialArm {
    /// The arm's name, e.g. "CRS A465".
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The DH links, joint 1 first.
    pub fn links(&self) -> &[DhLink; JOINT_COUNT] {
        &self.links
    }

    /// Joint names, joint 1 first.
    pub fn joint_names(&self) -> &[String; JOINT_COUNT] {
        &self.joint_names
    }

    /// δ: kinematic = wrap(user + δ), rad.
    pub fn joint_offsets_rad(&self) -> &JointVector {
        &self.joint_offsets_rad
    }

    /// User-space joint limits.
    pub fn limits(&self) -> &[JointLimit; JOINT_COUNT] {
        &self.limits
    }

    /// Maximum joint speeds, rad/s.
    pub fn max_speed_rad_s(&self) -> &JointVector {
        &self.max_speed_rad_s
    }

    /// World → robot base mounting.
    pub fn base(&self) -> &Pose {
        &self.base
    }

    /// Base → first DH frame (on the A465: 330.2 mm up the column).
    pub fn shoulder(&self) -> &Pose {
        &self.shoulder
    }

    /// Last DH frame (wrist) → mechanical flange.
    pub fn flange(&self) -> &Pose {
        &self.flange
    }

    /// Flange → tool point (identity without a tool).
    pub fn tool(&self) -> &Pose {
        &self.tool
    }

    /// The ready (home) position, user joint angles, rad.
    pub fn ready_position(&self) -> &JointVector {
        &self.ready_user_rad
    }

    /// Motors, gears and encoders.
    pub fn transmission(&self) -> &Transmission {
        &self.transmission
    }

    /// A copy of this arm carrying `tool` (flange → tool point).
    pub fn with_tool(&self, tool: Pose) -> SerialArm {
        let mut arm = self.clone();
        arm.tool = tool;
        arm.suffix =
            Frame::from_pose_snapped(&arm.flange).compose(&Frame::from_pose_snapped(&tool));
        arm
    }

    /// A copy of this arm mounted at `base` (world → robot base), e.g. inverted.
    pub fn with_base(&self, base: Pose) -> SerialArm {
        let mut arm = self.clone();
        arm.base = base;
        arm.prefix =
            Frame::from_pose_snapped(&base).compose(&Frame::from_pose_snapped(&arm.shoulder));
        arm
    }

    /// Kinematic angles of user angles: `θ = wrap(q + δ)`.
    #[inline]
    pub fn to_kinematic(&self, user_rad: &JointVector) -> JointVector {
        (user_rad + self.joint_offsets_rad).map(wrap_angle)
    }

    /// User angles of kinematic angles: `q = wrap(θ − δ)`.
    #[inline]
    pub fn to_user(&self, kinematic_rad: &JointVector) -> JointVector {
        (kinematic_rad - self.joint_offsets_rad).map(wrap_angle)
    }

    /// A length that makes the Jacobian's linear rows comparable with its angular
    /// ones: the sum of the link lengths and offsets, mm (635 mm on the A465).
    pub fn characteristic_length_mm(&self) -> f64 {
        self.links
            .iter()
            .map(|l| l.a_mm.abs() + l.d_mm.abs())
            .sum::<f64>()
            .max(1.0)
    }

    /// Per joint, how far `user_rad` lies outside its limit (0 inside), rad.
    pub fn limit_excess(&self, user_rad: &JointVector) -> JointVector {
        JointVector::from_fn(|i, _| self.limits[i].excess(user_rad[i]))
    }

    /// True when every joint lies within its limit.
    pub fn within_limits(&self, user_rad: &JointVector) -> bool {
        (0..JOINT_COUNT).all(|i| self.limits[i].contains(user_rad[i]))
    }
}

/// Everything needed to build a [`SerialArm`]; validated by [`SerialArm::new`].
#[derive(Clone, Debug)]
pub struct ArmDescription {
    /// The arm's name.
    pub name: String,
    /// Joint names, joint 1 first.
    pub joint_names: [String; JOINT_COUNT],
    /// DH geometry, Craig's convention.
    pub links: [DhLink; JOINT_COUNT],
    /// δ: kinematic = wrap(user + δ), rad.
    pub joint_offsets_rad: JointVector,
    /// User-space limits.
    pub limits: [JointLimit; JOINT_COUNT],
    /// Maximum joint speeds, rad/s.
    pub max_speed_rad_s: JointVector,
    /// World → base.
    pub base: Pose,
    /// Base → first DH frame.
    pub shoulder: Pose,
    /// Last DH frame → flange.
    pub flange: Pose,
    /// Flange → tool point.
    pub tool: Pose,
    /// Ready position, user space, rad.
    pub ready_user_rad: JointVector,
    /// Gear ratios, signed.
    pub gear_ratio: JointVector,
    /// Encoder pulses per motor revolution.
    pub encoder_pulses_per_rev: JointVector,
    /// Motor couplings `(motor joint, driving joint, factor)`, 0-based: motor angle
    /// of `motor` gains `factor · q[driving]`.
    pub couplings: Vec<(usize, usize, f64)>,
}

/// Why an arm description was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A value is out of its allowed range or not finite.
    #[error("{what} of joint {joint} is {value}, allowed {allowed}")]
    InvalidJointValue {
        /// 1-based joint number.
        joint: usize,
        /// Which quantity, e.g. "max_rad".
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A transform or the coupling is unusable.
    #[error("{what}: {reason}")]
    InvalidTransform {
        /// Which transform, e.g. "tool".
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

impl SerialArm {
    /// Validates a description and builds the model.
    ///
    /// Every length, angle and ratio must be finite; limits ordered; speeds,
    /// gear ratios and encoder counts non-zero (speeds positive); couplings must
    /// name two different joints and leave `C` invertible.
    pub fn new(d: ArmDescription) -> Result<Self, ModelError> {
        for i in 0..JOINT_COUNT {
            let joint = i + 1;
            let finite = |what, value: f64| {
                if value.is_finite() {
                    Ok(())
                } else {
                    Err(ModelError::InvalidJointValue {
                        joint,
                        what,
                        value,
                        allowed: "a finite number",
                    })
                }
            };
            finite("alpha_rad", d.links[i].alpha_rad)?;
            finite("a_mm", d.links[i].a_mm)?;
            finite("d_mm", d.links[i].d_mm)?;
            finite("offset_rad", d.joint_offsets_rad[i])?;
            finite("min_rad", d.limits[i].min_rad)?;
            finite("max_rad", d.limits[i].max_rad)?;
            finite("ready_rad", d.ready_user_rad[i])?;
            if d.limits[i].max_rad < d.limits[i].min_rad {
                return Err(ModelError::InvalidJointValue {
                    joint,
                    what: "max_rad",
                    value: d.limits[i].max_rad,
                    allowed: "at least min_rad",
                });
            }
            if !d.limits[i].contains(d.ready_user_rad[i]) {
                return Err(ModelError::InvalidJointValue {
                    joint,
                    what: "ready_rad",
                    value: d.ready_user_rad[i],
                    allowed: "within [min_rad, max_rad]",
                });
            }
            let speed = d.max_speed_rad_s[i];
            if !(speed.is_finite() && speed > 0.0) {
                return Err(ModelError::InvalidJointValue {
                    joint,
                    what: "max_speed_rad_s",
                    value: speed,
                    allowed: "a finite number above 0",
                });
            }
            for (what, value) in [
                ("gear_ratio", d.gear_ratio[i]),
                ("encoder_pulses_per_rev", d.encoder_pulses_per_rev[i]),
            ] {
                if !(value.is_finite() && value != 0.0) {
                    return Err(ModelError::InvalidJointValue {
                        joint,
                        what,
                        value,
                        allowed: "a finite non-zero number",
                    });
                }
            }
        }
        for (what, pose) in [
            ("base", &d.base),
            ("shoulder", &d.shoulder),
            ("flange", &d.flange),
            ("tool", &d.tool),
        ] {
            if !WorldCoordinates::from_pose(pose).is_finite() {
                return Err(ModelError::InvalidTransform {
                    what,
                    reason: "has a non-finite entry".into(),
                });
            }
        }
        let mut coupling = Matrix6::identity();
        for &(motor, joint, factor) in &d.couplings {
            if motor >= JOINT_COUNT || joint >= JOINT_COUNT || motor == joint || !factor.is_finite()
            {
                return Err(ModelError::InvalidTransform {
                    what: "coupling",
                    reason: format!(
                        "motor {} driven by joint {} with factor {factor}: joints must be two different numbers in 1..=6 and the factor finite",
                        motor + 1,
                        joint + 1
                    ),
                });
            }
            coupling[(motor, joint)] += factor;
        }
        let coupling_inverse = coupling.try_inverse().ok_or(ModelError::InvalidTransform {
            what: "coupling",
            reason: "the motor coupling matrix is singular".into(),
        })?;
        let twists = d.links.map(|l| Twist::of(l.alpha_rad));
        let prefix =
            Frame::from_pose_snapped(&d.base).compose(&Frame::from_pose_snapped(&d.shoulder));
        let suffix =
            Frame::from_pose_snapped(&d.flange).compose(&Frame::from_pose_snapped(&d.tool));
        Ok(SerialArm {
            name: d.name,
            links: d.links,
            joint_names: d.joint_names,
            joint_offsets_rad: d.joint_offsets_rad,
            limits: d.limits,
            max_speed_rad_s: d.max_speed_rad_s,
            base: d.base,
            shoulder: d.shoulder,
            flange: d.flange,
            tool: d.tool,
            ready_user_rad: d.ready_user_rad,
            transmission: Transmission {
                gear_ratio: d.gear_ratio,
                encoder_pulses_per_rev: d.encoder_pulses_per_rev,
                coupling,
                coupling_inverse,
            },
            prefix,
            suffix,
            twists,
        })
    }

    /// The CRS A465 with every fact of DESIGN §4 and thesis Table 4.1, no tool.
    ///
    /// DH (Craig): α₀..α₅ = 0, π/2, 0, −π/2, π/2, −π/2; a₂ = 304.8 mm; d₄ = 330.2 mm.
    /// Shoulder 330.2 mm up the column; flange rows (0,0,−1), (0,1,0), (1,0,0) and
    /// 76.2 mm along the wrist's z. δ = (0, π/2, −π/2, 0, 0, 0). Limits ±3.0, ±1.571,
    /// ±2.007, ±3.1416, ±1.8325, ±3.1416 rad; 3.14 rad/s; gears 100, 100, −100, −101,
    /// −100, −101; encoders 1000 (joints 1–3) and 500 (4–6) pulses per motor turn;
    /// joint 3's motor turns with joint 2 by 1/ratio₃.
    pub fn crs_a465() -> SerialArm {
        SerialArm::new(a465_description()).expect("the A465 preset is valid")
    }
}

/// The description behind [`SerialArm::crs_a465`], for users who want to change
/// one fact (a tool, a base) before building.
// 3.1416 rad and 3.14 rad/s are the arm's published limits, not approximations of π.
#[allow(clippy::approx_constant)]
pub fn a465_description() -> ArmDescription {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    let link = |alpha_rad, a_mm, d_mm| DhLink {
        alpha_rad,
        a_mm,
        d_mm,
    };
    let gear_ratio = JointVector::from([100.0, 100.0, -100.0, -101.0, -100.0, -101.0]);
    ArmDescription {
        name: "CRS A465".into(),
        joint_names: [
            "waist",
            "shoulder",
            "elbow",
            "wrist roll",
            "wrist pitch",
            "tool roll",
        ]
        .map(String::from),
        links: [
            link(0.0, 0.0, 0.0),
            link(FRAC_PI_2, 0.0, 0.0),
            link(0.0, 304.8, 0.0),
            link(-FRAC_PI_2, 0.0, 330.2),
            link(FRAC_PI_2, 0.0, 0.0),
            link(-FRAC_PI_2, 0.0, 0.0),
        ],
        joint_offsets_rad: JointVector::from([0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0]),
        limits: [3.0, 1.571, 2.007, 3.1416, 1.8325, 3.1416].map(JointLimit::symmetric),
        max_speed_rad_s: JointVector::repeat(3.14),
        base: Pose::identity(),
        shoulder: Isometry3::translation(0.0, 0.0, 330.2),
        flange: Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 76.2),
            UnitQuaternion::from_euler_angles(0.0, -FRAC_PI_2, 0.0),
        ),
        tool: Pose::identity(),
        ready_user_rad: JointVector::from([0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0]),
        gear_ratio,
        encoder_pulses_per_rev: JointVector::from([1000.0, 1000.0, 1000.0, 500.0, 500.0, 500.0]),
        couplings: vec![(2, 1, 1.0 / gear_ratio[2])],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::f64::consts::{PI, TAU};

    #[test]
    fn wrap_maps_into_half_open_interval() {
        // Protects the (−π, π] convention of DESIGN §4 at its edges.
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 + TAU * 4.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn flange_rotation_has_the_design_rows() {
        // Protects DESIGN §4's flange rows (0,0,−1), (0,1,0), (1,0,0).
        let f = Frame::from_pose(SerialArm::crs_a465().flange());
        let expected = Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
        assert!((f.rotation - expected).abs().max() < 1e-15);
    }

    #[test]
    fn invalid_descriptions_name_the_joint_and_value() {
        // Protects validation at the boundary: the message says which joint and value.
        let mut d = a465_description();
        d.limits[3] = JointLimit {
            min_rad: 1.0,
            max_rad: -1.0,
        };
        let e = SerialArm::new(d).unwrap_err();
        assert_eq!(
            e.to_string(),
            "max_rad of joint 4 is -1, allowed at least min_rad"
        );
        let mut d = a465_description();
        d.links[2].a_mm = f64::NAN;
        assert!(
            SerialArm::new(d)
                .unwrap_err()
                .to_string()
                .contains("a_mm of joint 3")
        );
        let mut d = a465_description();
        d.couplings = vec![(2, 2, 1.0)];
        assert!(SerialArm::new(d).is_err());
    }
}
