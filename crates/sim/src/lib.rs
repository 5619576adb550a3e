//! The simulated sanding cell: the plant behind bowlsand's `hw` traits (DESIGN §2, §5;
//! issue 4 "`hw` and `sim`", "Joint servos and the arm").
//!
//! - [`drive`]: motors, harmonic-drive compliance, friction, amplifiers and the arm's
//!   own position servo (model and parameter choice);
//! - [`plant`]: the arm plant's state and its linearly implicit step;
//! - [`tool`]: the sander or BTU on the flange, sensor frame and tool masses;
//! - [`cell`]: [`SimCell`], the whole cell implementing [`hw::Robot`],
//!   [`hw::ForceSensor`] and [`hw::Clock`], sampling the JR3 of [`::cell::sensor`] (its
//!   one signal chain, from the tool's mechanics to raw channels) every step.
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
//! README). The build targets the building CPU (`.cargo/config.toml`; AVX2 here),
//! which computes the same bits as a baseline x86-64 build with fewer instructions:
//!
//! | scene | per step (32 cells over their areas) | 72 cells sampled at their points | at c439cfe, baseline x86-64 build | the 64-cell refined pad | before surface patches |
//! | --- | --- | --- | --- | --- | --- |
//! | pad tilted 10° on the wall, 100 N, 0.5 ms step | 45 k | 69 k | 91 k (0.4 ms) | 108 k | 134 k |
//! | pad flat on the bottom, every cell pressed | 52 k | 82 k | 111 k | 104 k (64 cells) | 112 k |
//! | `bowlsand run` (55 s, logs and figures) | 2.28 G in all | 2.80 G (3.39 G at 0.4 ms) | 4.66 G (0.4 ms) | 6.30 G (6.06 G with LTO) | 7.13 G |
//!
//! The same run without a bowl (`--set tool.kind=none`, the same plan) takes 1.13 G:
//! the plant, sensor, controller and log are half of a run, the bowl and the pad's
//! contact the other half. Of the baseline build's run (2026-12-18, the 72-cell pad)
//! the `cell` crate's per-pad-sample work was 53 % — the patch query of each sample
//! in reach ≈ 20 % (`cell::sander::SanderContact::evaluate_tracking`: the
//! out-of-round surface's second-order model with the four waves evaluated afresh,
//! ≈ 400 instructions a sample, a third of them the waves' sines), the exact queries
//! that remain near the flat's edge and the rim's corner ≈ 6 %, the mechanics
//! (pressure, friction, moments, removal) ≈ 27 % — then the plant 23 %, the
//! kinematics 8 %, the sensor 5 %, the log 4 %. From 6.30 G: the pad's layout
//! (−1.1 G: 72 unsplit cells instead of 64 with their fronts split 2×2, more accurate
//! on the wall), whole-program optimisation (−0.25 G), the log's formatting (−0.23 G),
//! the JR3's paired noise, the plant's sparse coupling products and smaller things
//! (−0.1 G), the CPU's own instructions (−0.91 G), and the sines of the waviness
//! (instead of a table) and of the plant's joint angles (instead of libm's) from
//! `arm::math::sin_cos_array`, vectorised (−0.09 G), and the links' mass matrix
//! rebuilt every 2 ms instead of every step (−0.25 G, [`SimConfig::inertia_refresh_s`]),
//! the JR3 noise's Box–Muller sines without libm (−0.02 G); then the scenarios'
//! physics step from 0.4 to 0.5 ms, as accurate by the step-halving criterion
//! (−0.56 G, `lab::scenario::DEFAULT_PHYSICS_STEP_S`), each answered pad sample's
//! point and sag computed once instead of twice (−0.02 G), and 32 cells each taken
//! over its area instead of 72 sampled at their points (−0.52 G; more accurate, see
//! `cell::sander::PadModel`: a cell costs ≈ 1.2 times what a point-sampled one did).
//! The contact step (7–8.4 µs) is now about MuJoCo's tool-in-bowl step (8 µs, 84–93 k
//! instructions for 4–4.6 contacts) but about twice the 4 µs the issue asks; 18 cells
//! (`sim.pad_rings = 3`) take 4.8–5.4 µs at three times the sampling error.

#![warn(missing_docs)]

pub mod cell;
pub mod drive;
pub mod error;
pub mod plant;
pub mod tool;

pub use crate::cell::{
    BowlSource, DEFAULT_INERTIA_REFRESH_S, DEFAULT_STEP_S, SimCell, SimConfig, SimEvents,
    StepProbe, Workpiece,
};
pub use drive::{DriveModel, GearCompliance, PositionServo, a465_gears};
pub use error::SimError;
pub use tool::{ContactTool, ToolConfig};
