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

//! # Performance (criterion, `cargo bench -p sim --bench physics -- --warm-up-time 1
//! --measurement-time 3`, shared 2-core machine, 2026-12-15 07:18 UTC, load ≈ 1; the
//! code before the contact-perf work in the same sitting in brackets)
//!
//! | what | time |
//! | --- | --- |
//! | physics step, arm + sensor, no bowl | 1.7 µs quiet (unchanged) |
//! | physics step, pad flat on the bottom, all 64 cells pressed, 0.25 ms step | 14.7 µs (22.1) |
//! | physics step, pad tilted 10° on the wall, half of it pressed | 17.9 µs (36.6) |
//! | — of which the 16 four-lane true-bowl queries (64 samples) | ≈ 6.5 µs |
//! | — of which pressure, friction, moments, 2×2 refinement of ≈ 14 cells | ≈ 7 µs |
//! | — of which plant, kinematics, sensor, removal | ≈ 4 µs |
//! | one simulated second on the wall, 0.4 ms step | 56 ms (97) |
//! | `bowlsand run` (55 s, 0.4 ms step) | ≈ 1.0 s loop, ≈ 50× real time (1.55 s, 35×); 7.3 G instructions (8.4 G) |
//!
//! In contact the `cell` crate's per-pad-sample work dominates: one exact true-bowl
//! query per pressed or nearly pressed sample (profile foot, out-of-round map, four
//! waviness waves), taken four samples at a time
//! (`cell::BowlSurface::query_or_clearance_lanes`: straight-line lane loops whose
//! square roots and divisions overlap; the waves' sines from a table), and its
//! pressure, friction and moment. Refined sub-cells come from a second-order model
//! instead of four more queries, samples with a proven clearance are not queried again
//! (`cell::sander::SanderContact::evaluate_coherent`), and the removal map is fed every
//! 10 ms from an accumulator. The 4 µs target needs the per-sample cost (≈ 105 ns of
//! query, ≈ 65 ns of mechanics per cell or sub-cell) to fall another fourfold; the 100×
//! target also needs the run's out-of-contact work (plant, controller, log: ≈ 0.4 s of
//! the run's ≈ 1 s) to shrink.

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
