//! Typed errors of the planner. Every message names what was wrong, where (time,
//! pose, azimuth) and by how much; nothing is ever silently clipped.

use arm::WorldCoordinates;
use thiserror::Error;

/// Which of the checks every plan gets (see [`crate::check`]) failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CheckKind {
    /// No inverse-kinematics solution in the plan's one fixed stance.
    InverseKinematics,
    /// A joint came closer to its limit than the required margin.
    JointLimits,
    /// A joint's finite-difference speed exceeded the limit.
    JointSpeed,
    /// A joint's finite-difference acceleration exceeded the limit.
    JointAcceleration,
    /// The smallest singular value of the normalised Jacobian fell below the threshold.
    Singularity,
    /// A part of the tool went below the nominal surface.
    ToolClearance,
    /// The pad-contact solver did not converge.
    ContactSolver,
}

impl CheckKind {
    /// The check's name as printed: `inverse kinematics`, `joint limits`, …
    pub fn name(&self) -> &'static str {
        match self {
            CheckKind::InverseKinematics => "inverse kinematics",
            CheckKind::JointLimits => "joint limits",
            CheckKind::JointSpeed => "joint speed",
            CheckKind::JointAcceleration => "joint acceleration",
            CheckKind::Singularity => "singularity",
            CheckKind::ToolClearance => "tool clearance",
            CheckKind::ContactSolver => "contact solver",
        }
    }
}

impl std::fmt::Display for CheckKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A failed check: which, when, where, and by how much.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckFailure {
    /// The check that failed.
    pub check: CheckKind,
    /// Plan time of the offending sample, s.
    pub time_s: f64,
    /// Tool pose (S_p and orientation, world) at that sample.
    pub pose: WorldCoordinates,
    /// Azimuth of the contact location about the bowl axis, rad (0 = the far wall,
    /// +x), when the sample belongs to a pass or spiral.
    pub azimuth_rad: Option<f64>,
    /// The measured quantity (rad, rad/s, rad/s², mm or dimensionless σ_min).
    pub measured: f64,
    /// The limit it was held against, same unit.
    pub limit: f64,
    /// By how much the limit was violated (positive), same unit.
    pub by: f64,
    /// Details in words: which joint, which tool part, the IK error, …
    pub detail: String,
    /// σ_min of the normalised Jacobian at the offending sample (for an IK failure:
    /// at the last solved sample), filled in by the planner.
    pub sigma_min: Option<f64>,
}

impl std::fmt::Display for CheckFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.pose;
        write!(
            f,
            "{} check failed at t = {:.3} s, pose x {:.2} y {:.2} z {:.2} mm yaw {:.4} pitch {:.4} roll {:.4} rad",
            self.check, self.time_s, p.x, p.y, p.z, p.yaw, p.pitch, p.roll
        )?;
        if let Some(a) = self.azimuth_rad {
            write!(f, ", azimuth {:.2}°", a.to_degrees())?;
        }
        write!(
            f,
            ": {} (measured {:.6}, limit {:.6}, off by {:.6})",
            self.detail, self.measured, self.limit, self.by
        )?;
        if let Some(s) = self.sigma_min {
            write!(f, "; σ_min there {s:.4}")?;
        }
        Ok(())
    }
}

/// Everything that can go wrong while planning.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A request parameter is out of its range or not a finite number.
    #[error("{name} = {value} is out of range: must be {allowed}")]
    InvalidInput {
        /// Which parameter, with its unit.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: String,
    },
    /// The bowl dimensions were rejected by the cell's geometry.
    #[error("bowl: {0}")]
    Bowl(#[from] cell::CellError),
    /// A cell file could not be read: the message names the key and the line.
    #[error("cell file: {0}")]
    CellFile(String),
    /// The timeline cannot hold the motion (e.g. the joint move to the approach pose
    /// needs longer than the time between leaving ready and first contact).
    #[error("timeline: {0}")]
    Timeline(String),
    /// The bowl, tool and mounting give no solution for the first pose of the pass.
    #[error("reachability: {0}")]
    Reachability(String),
    /// A check failed (boxed: the failure is large).
    #[error("{0}")]
    Check(Box<CheckFailure>),
}

impl PlanError {
    /// The failed check, when this error is one.
    pub fn check(&self) -> Option<&CheckFailure> {
        match self {
            PlanError::Check(c) => Some(c),
            _ => None,
        }
    }
}

/// `value` when finite and within `[min, max]`, else an [`PlanError::InvalidInput`].
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<f64, PlanError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(PlanError::InvalidInput {
            name,
            value,
            allowed: format!("a finite number in [{min}, {max}] {unit}"),
        })
    }
}

/// `value` when finite and `> 0`, else an [`PlanError::InvalidInput`].
pub(crate) fn positive(name: &'static str, value: f64, unit: &str) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlanError::InvalidInput {
            name,
            value,
            allowed: format!("a finite number > 0 {unit}"),
        })
    }
}
