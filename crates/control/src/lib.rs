//! The controller of bowlsand: the thesis's hybrid force/position impedance
//! control (§3.6, Eq. 3.5–3.11) over the C500C-style joint servo (§3.1.2, Eq. 3.1),
//! with a safety supervisor, running against the [`hw`] traits at 2 ms.
//!
//! - [`filters`]: the discrete first-order lag (exact ZOH) and second-order
//!   Butterworth (Tustin, pre-warped), and the Eq. 3.10 cut-off design;
//! - [`force_law`]: FO, BW, PI and FOPI force laws with the thesis's gains, and
//!   what unit `u_f` has (N, so `K_t` is in N/mm);
//! - [`servo`]: the six joint PD loops, degrees in, volts out, gear signs;
//! - [`force`]: Eq. 3.5 setpoints and the measured contact force (sensor frame →
//!   world, sign, tool weight);
//! - [`supervisor`]: stop reasons and the hold-then-retract safe stop;
//! - [`controller`]: the [`Controller`] that ties them together, one tick at a time;
//! - [`testing`]: a fake rig (ideal joints, scripted wrench) for tests and benches.
//!
//! Units: mm, rad (degrees only inside the PD, as Eq. 3.1), N, s, V. Forces are
//! the force the tool applies to the workpiece, world frame (DESIGN §3). Nothing
//! allocates per tick; construction validates every gain once.

#![warn(missing_docs)]

pub mod controller;
pub mod error;
pub mod filters;
pub mod force;
pub mod force_law;
pub mod servo;
pub mod supervisor;
pub mod testing;

pub use controller::{
    BuildError, Controller, ControllerSettings, ForceLoopActivation, Reference, Status, Stop,
    THESIS_PERIOD_S, TickReport,
};
pub use error::GainError;
pub use force::{ForceSetpoint, SensorMount, SensorReading, ToolGravity};
pub use force_law::{ForceLaw, FrequencyUnit};
pub use servo::{DerivativeOn, JointPdGains};
pub use supervisor::{SafeStopPhase, SafeStopSettings, StopReason, WrenchComponent};
