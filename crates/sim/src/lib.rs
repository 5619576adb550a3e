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

//!
//! # Performance (criterion, `cargo bench -p sim --bench physics -- --warm-up-time 1
//! --measurement-time 3`, 2-core machine shared with other builds)
//!
//! | what | time |
//! | --- | --- |
//! | physics step, arm + sensor, no bowl | 1.6 µs |
//! | physics step, arm + sander in contact (true bowl, 8000 rpm) | 21 µs |
//! | — of which `cell`'s sander contact (64 pad cells, full-face contact) | 15–16 µs |
//! | — of which the removal map (every 8th step, 20 µs each) | 2.5 µs |
//! | — of which the implicit plant step | 0.8 µs |
//! | one simulated second of sanding contact (4000 steps) | 83 ms (12× real time) |
//!
//! Without contact the plant runs at ≈ 150× real time. In contact the `cell` crate's
//! per-pad-cell work dominates: ≈ 250 ns a cell, of which the true-bowl query (profile
//! foot, out-of-round map, four waviness waves) is about two thirds and the cell's
//! pressure, friction and moment the rest. The 4 µs / 100× targets need that to become
//! about five times cheaper still (issue 4).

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
