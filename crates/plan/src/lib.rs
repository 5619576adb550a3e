//! Trajectory planning on the bowl (DESIGN §2: may use `arm` and `cell` only).
//!
//! The thesis's arm follows a radial line from the rim to the centre of the bowl and
//! back, the sander held at a constant contact angle, planned from nothing but the
//! bowl's nominal diameter, depth and flat (thesis §3.3, §5.1.3, Fig. 5.12). This crate
//! plans that, the thesis's two approach variants, radial passes with an indexing
//! chuck and a spiral, at the 500 Hz control rate, and checks every plan before use.
//!
//! - model: [`layout`] (the [`Cell`]: bowl placement, [`tool`], mounting), [`request`]
//!   (what to plan: kind, angle, orientation mode, timeline, limits);
//! - algorithms: [`surface`] (the path on the profile, arc length, gap function),
//!   [`contact`] (where the pad centre S_p must be to just touch the surface),
//!   [`timing`] (quintic blends), [`trajectory`] (segments → samples, the entry point [`plan()`]), [`check`] (IK with one stance, joint limits, speed, acceleration,
//!   singularity, tool clearance);
//! - data: [`samples`] (samples, events, report, CSV).
//!
//! Units: mm, rad, s; world frame of DESIGN §3 (x forward from the robot, z up, origin
//! on the base at the table top); orientations `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.

#![warn(missing_docs)]

pub mod check;
pub mod contact;
pub mod error;
pub mod layout;
pub mod request;
pub mod samples;
pub mod surface;
pub mod timing;
pub mod tool;
pub mod trajectory;

pub use error::{CheckFailure, CheckKind, PlanError};
pub use layout::{Cell, Mounting};
pub use request::{Limits, OrientationMode, PlanRequest, Timeline, TrajectoryKind};
pub use samples::{CheckReport, Event, Motion, Plan, Sample, Summary, parse_csv};
pub use tool::{ContactShape, Tool};
pub use trajectory::plan;
