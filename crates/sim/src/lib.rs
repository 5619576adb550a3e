//! The simulated sanding cell: the plant behind bowlsand's `hw` traits (DESIGN §2, §5;
//! issue 4 "`hw` and `sim`", "Joint servos and the arm").
//!
//! - [`drive`]: motors, harmonic-drive compliance, friction, amplifiers and the arm's
//!   own position servo (model and parameter choice);
//! - [`plant`]: the arm plant's state and its linearly implicit step;
//! - [`filter`]: the JR3's low-pass filter, discretised exactly per step;
//! - [`sensor`]: the JR3 signal chain from tool mechanics to raw channels;
//! - [`tool`]: the sander or BTU on the flange, sensor frame and tool masses;
//! - [`cell`]: [`SimCell`], the whole cell implementing [`hw::Robot`],
//!   [`hw::ForceSensor`] and [`hw::Clock`].
//!
//! Units (DESIGN §3): mm, rad, N, s in the API. Two wrench conventions meet here and are
//! named where they do: `hw::Wrench` and the `cell` crate carry moments in **N·mm**,
//! `arm::dynamics::Wrench` in **N·m**. The controller sees only `hw`: integer motor
//! pulses, raw JR3 channels, the simulated clock.
//!
//! Determinism: one seed drives every random choice (true bowl, sensor noise) through
//! SplitMix64 sub-streams; time is a step count; nothing reads the wall clock. Per-step
//! work allocates nothing (tested with a counting allocator).

//! # Performance
//!
//! Instructions per physics step (callgrind, `examples/contact_steps.rs`, steady on
//! a shared machine whose wall times wander by tens of percent; wall times in the
//! README):
//!
//! | scene | per step | before surface patches (2026-12-18) |
//! | --- | --- | --- |
//! | pad tilted 10° on the wall, half of it pressed, 0.4 ms step | 115 k | 134 k |
//! | pad flat on the bottom, all 64 cells pressed | 104 k | 112 k |
//! | `bowlsand run` (55 s at 0.4 ms, logs and figures) | 6.59 G in all | 7.13 G |
//!
//! In contact the `cell` crate's per-pad-sample work dominates (58 % of the run's
//! instructions). A sample in reach of the surface is queried through the surface
//! patch it built at its last exact query
//! (`cell::sander::SanderContact::evaluate_tracking`: the out-of-round surface's
//! second-order model, with the waviness evaluated afresh: ≈ 440 instructions a
//! sample, against ≈ 1 100 for the exact four-lane query). About one query in
//! fourteen is still exact: near the flat's edge and the rim's corner, where patches
//! are declined, and where a sample has drifted out of its patch's reach. What remains
//! is the mechanics — pressure, friction, moments, and the 2×2 refinement of the cells
//! the contact front crosses, with its second-order surface (`distance_hessian`, 6 %)
//! — then the plant (17 %), the log (6 %) and the sensor (5 %). The 4 µs target would
//! need the step's instructions cut about fourfold, the 100× run about 40 % fewer in
//! all.

#![warn(missing_docs)]

pub mod cell;
pub mod drive;
pub mod error;
pub mod filter;
pub mod plant;
pub mod sensor;
pub mod tool;

pub use crate::cell::{
    BowlSource, DEFAULT_STEP_S, SimCell, SimConfig, SimEvents, StepProbe, Workpiece,
};
pub use drive::{DriveModel, GearCompliance, PositionServo, a465_gears};
pub use error::SimError;
pub use tool::{ContactTool, ToolConfig};
