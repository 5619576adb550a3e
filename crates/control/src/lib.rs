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
//! # Readings of the thesis
//!
//! - **`u_f` is in N, `K_t` in N/mm** ([`force_law`]): the only units under which
//!   `p_o = S_p + u_f/K_t` lands in mm with the thesis's K_t = 0.25 … 3.33
//!   (8.66 N / 0.25 = 35 mm before contact, the scale of its 2–24 mm RMSEs).
//! - **Butterworth** ([`filters::butterworth_cutoff`]): Eq. 3.10 is the Butterworth
//!   magnitude solved for ω_c, with `K_p` the gain at `f_p` in dB (negative);
//!   −3.0103 dB gives ω_c = f_p, as MATLAB's `butter` and Simulink's block design.
//!   `f_p` is read in rad/s by default (the Simulink block's unit; the printed
//!   6.3/12.6/63 are 2π × 1/2/10, "τ = 0.06 s" is 1/15 rad/s), Hz on request.
//! - **Joint PD** ([`servo`]): Eq. 3.1 on joint angles in degrees, with the
//!   derivative read as damping (`d(θ_d − θ)/dt`, Eq. 3.6d), not the printed `+θ̇`;
//!   motor volts carry the gear sign and saturate at ±10 V.
//! - **Per-joint PD on the IK of `p_o`** ([`controller`]), as Appendix C's Simulink
//!   ran it, not Eq. 3.6c–d's Cartesian PD.
//! - **Force loop from the start** ([`ForceLoopActivation::FromStart`]), as the
//!   thesis's offsets before contact (Fig. 5.6–5.7) show it ran.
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
