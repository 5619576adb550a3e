//! What to plan (data): the trajectory kind, the contact angle and orientation mode,
//! the timeline and the limits the checks hold the plan to.

use crate::error::{PlanError, in_range, positive};

/// Which trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrajectoryKind {
    /// Thesis Trajectory 1: long curved approach, first contact on top of the rim,
    /// a flat-less quarter ellipse (semi-axes R, H) to the centre and back.
    Thesis1,
    /// Thesis Trajectory 2: straight approach from above, first contact on the inside
    /// edge of the rim, the nominal wall and flat to the centre and back.
    Thesis2,
    /// N radial passes of Trajectory 2, the indexing chuck turning the bowl by 360°/N
    /// between passes.
    Passes(u32),
    /// A continuous spiral from the rim to the centre, `turns` times around the bowl
    /// axis, the tool orientation following the azimuth.
    Spiral {
        /// Turns around the axis (> 0).
        turns: f64,
    },
}

/// How the tool is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrientationMode {
    /// Fixed in the world (the thesis): `u = (sin θ, 0, −cos θ)` in the pass plane,
    /// i.e. yaw 0, pitch π/2 − θ, roll 0.
    World,
    /// At the contact angle to the nominal bowl's local inward normal m:
    /// `u = Ry(−θ)·m` in the pass plane, i.e. pitch π/2 − θ − φ for slope φ; equal to
    /// the world mode on the flat.
    Normal,
}

/// The timeline, s from the start of the run (defaults: thesis Fig. 5.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timeline {
    /// Leave the ready position, s (18).
    pub leave_ready_s: f64,
    /// First contact, s (25).
    pub contact_start_s: f64,
    /// Last contact of a single pass, s (45); the centre turn is half-way.
    pub contact_end_s: f64,
    /// Back at ready after the last contact, s after that contact (8 → 53 s). A single
    /// radial pass returns by its way there reversed (7 s on the default timeline) and
    /// holds above the bowl for the rest; a shorter return is planned on its own,
    /// leaving the bowl faster than the approach came.
    pub return_s: f64,
    /// Hold at ready after returning, s (2 → 55 s).
    pub final_hold_s: f64,
    /// Height of the pre-approach pose above the first contact, mm (60).
    pub approach_height_mm: f64,
    /// Radius of Trajectory 1's curved approach, mm (60): an arc of this radius from
    /// its circle's top down to the first contact, where it moves along the pressing
    /// direction (length `R·(π/2 − θ)`).
    pub arc_radius_mm: f64,
    /// Lift, index and descent between radial passes, s each (1.5, 2, 1.5).
    pub index_lift_s: f64,
    /// Dwell while the chuck turns, s.
    pub index_dwell_s: f64,
    /// Time per spiral turn, s (20).
    pub spiral_turn_s: f64,
}

impl Default for Timeline {
    fn default() -> Self {
        Timeline {
            leave_ready_s: 18.0,
            contact_start_s: 25.0,
            contact_end_s: 45.0,
            return_s: 8.0,
            final_hold_s: 2.0,
            approach_height_mm: 60.0,
            arc_radius_mm: 60.0,
            index_lift_s: 1.5,
            index_dwell_s: 2.0,
            spiral_turn_s: 20.0,
        }
    }
}

/// Limits the checks hold a plan to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Joint speed limit, rad/s (thesis 0.62; never above the arm's 3.14).
    pub joint_speed_rad_s: f64,
    /// Joint acceleration limit, rad/s² (assumption: 2.0, several times what the
    /// 0.62 rad/s quintic moves need).
    pub joint_acceleration_rad_s2: f64,
    /// Least distance every joint keeps from its limit, rad (0.05 ≈ 2.9°).
    pub joint_margin_rad: f64,
    /// Least σ_min of the Jacobian normalised by the arm's characteristic length
    /// (0.04, see [`crate::check`]).
    pub min_singular_value: f64,
    /// Sample period, s (0.002: the thesis's control period, 500 Hz).
    pub sample_period_s: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            joint_speed_rad_s: 0.62,
            joint_acceleration_rad_s2: 2.0,
            joint_margin_rad: 0.05,
            min_singular_value: 0.04,
            sample_period_s: 0.002,
        }
    }
}

/// The most samples a plan may hold: 5·10⁶ (about 0.9 GB of samples; the default
/// plan holds 27 501).
pub const MAX_PLAN_SAMPLES: f64 = 5e6;

/// A planning request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanRequest {
    /// Which trajectory.
    pub kind: TrajectoryKind,
    /// Contact angle θ between the pad normal and the surface normal (or the vertical
    /// in world mode), rad, in [0°, 80°] (thesis: 30°, also 45°).
    pub contact_angle_rad: f64,
    /// How the tool is held.
    pub orientation: OrientationMode,
    /// When things happen.
    pub timeline: Timeline,
    /// What the checks demand.
    pub limits: Limits,
}

impl Default for PlanRequest {
    fn default() -> Self {
        PlanRequest {
            kind: TrajectoryKind::Thesis2,
            contact_angle_rad: 30f64.to_radians(),
            orientation: OrientationMode::World,
            timeline: Timeline::default(),
            limits: Limits::default(),
        }
    }
}

/// The arm's published maximum joint speed, rad/s.
// 3.14 rad/s is the arm's published limit, not an approximation of π.
#[allow(clippy::approx_constant)]
pub const ARM_MAX_JOINT_SPEED_RAD_S: f64 = 3.14;

impl PlanRequest {
    /// Checks every number; errors name the value and its range.
    pub fn validated(self) -> Result<PlanRequest, PlanError> {
        if !(self.contact_angle_rad.is_finite()
            && (0.0..=80f64.to_radians() + 1e-12).contains(&self.contact_angle_rad))
        {
            return Err(PlanError::InvalidInput {
                name: "contact angle (deg)",
                value: self.contact_angle_rad.to_degrees(),
                allowed: "a finite number in [0, 80] deg".into(),
            });
        }
        match self.kind {
            TrajectoryKind::Passes(n) if n == 0 || n > 360 => {
                return Err(PlanError::InvalidInput {
                    name: "number of passes",
                    value: n as f64,
                    allowed: "an integer in [1, 360]".into(),
                });
            }
            TrajectoryKind::Spiral { turns } => {
                in_range("spiral turns", turns, 0.01, 50.0, "turns")?;
            }
            _ => {}
        }
        let t = &self.timeline;
        for (name, v) in [
            ("leave-ready time (s)", t.leave_ready_s),
            ("return time (s)", t.return_s),
            ("approach height (mm)", t.approach_height_mm),
            ("arc radius (mm)", t.arc_radius_mm),
            ("index lift time (s)", t.index_lift_s),
            ("spiral turn time (s)", t.spiral_turn_s),
        ] {
            positive(name, v, "")?;
        }
        in_range("final hold (s)", t.final_hold_s, 0.0, 3600.0, "s")?;
        in_range("index dwell (s)", t.index_dwell_s, 0.0, 3600.0, "s")?;
        in_range(
            "contact start (s)",
            t.contact_start_s,
            t.leave_ready_s,
            3600.0,
            "s",
        )?;
        in_range(
            "contact end (s)",
            t.contact_end_s,
            t.contact_start_s + 0.1,
            7200.0,
            "s",
        )?;
        let l = &self.limits;
        in_range(
            "joint speed limit (rad/s)",
            l.joint_speed_rad_s,
            1e-3,
            ARM_MAX_JOINT_SPEED_RAD_S,
            "rad/s",
        )?;
        positive(
            "joint acceleration limit (rad/s²)",
            l.joint_acceleration_rad_s2,
            "rad/s²",
        )?;
        in_range(
            "joint-limit margin (rad)",
            l.joint_margin_rad,
            0.0,
            0.5,
            "rad",
        )?;
        in_range(
            "singularity threshold σ_min",
            l.min_singular_value,
            0.0,
            1.0,
            "",
        )?;
        in_range("sample period (s)", l.sample_period_s, 1e-4, 0.1, "s")?;
        // The plan is held in memory at the sample period: bound its length (a
        // conservative estimate of every part) before anything is allocated.
        let passes = match self.kind {
            TrajectoryKind::Passes(n) => f64::from(n),
            _ => 1.0,
        };
        let turns = match self.kind {
            TrajectoryKind::Spiral { turns } => turns,
            _ => 0.0,
        };
        let duration_s = t.contact_end_s
            + passes
                * (t.contact_end_s - t.contact_start_s + 2.0 * t.index_lift_s + t.index_dwell_s)
            + turns * t.spiral_turn_s
            + t.return_s
            + t.final_hold_s;
        in_range(
            "plan length (samples)",
            duration_s / l.sample_period_s,
            0.0,
            MAX_PLAN_SAMPLES,
            "samples (the timeline's times over the sample period)",
        )?;
        Ok(self)
    }
}
