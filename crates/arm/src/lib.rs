//! Serial-arm models and their kinematics, for the CRS A465 and arms like it.
//!
//! - [`model`]: the immutable arm description (DH chain in Craig's convention,
//!   joint spaces, limits, transmission) and the A465 preset;
//! - [`pose`]: poses and their world coordinates `x y z yaw pitch roll`;
//! - [`kinematics`]: forward kinematics, the geometric Jacobian, singularity measures;
//! - [`ik`]: the A465's closed-form inverse kinematics with stance selection;
//! - [`numeric_ik`]: damped-least-squares IK for any chain;
//! - [`motor`]: encoder pulses ⇄ joint angles;
//! - [`math`]: libm-free sine–cosine and angle wrapping for the hot paths;
//! - [`robot_file`]: arms read from and written to TOML.
//!
//! Units: mm, rad, s everywhere (DESIGN §3). Functions allocate nothing unless
//! their docs say so.
//!
//! Dynamics: [`dynamics`] (inverse/forward dynamics, mass and Coriolis matrices,
//! regressor, identification, sensorless force estimation, the A465's assumed inertial
//! preset) and [`urdf`] (URDF export with the inertial model).

#![warn(missing_docs)]

pub mod alloc_count;
pub mod dynamics;
pub mod ik;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod motor;
pub mod numeric_ik;
pub mod pose;
pub mod rng;
pub mod robot_file;
pub mod urdf;
pub mod wrench;

pub use ik::{
    AnalyticIk, Elbow, IkCandidate, IkError, IkSolution, Label, OrientedIk, Reach, Stance, Wrist,
};
pub use kinematics::{SingularityMeasure, forward_kinematics, jacobian, singularity_measure};
pub use model::{JOINT_COUNT, JointLimit, JointVector, SerialArm};
pub use pose::{Pose, WorldCoordinates};
