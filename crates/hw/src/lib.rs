//! The plant interface: what the controller may ask of an arm, a force-torque
//! sensor and a clock, whether they are real devices or the simulated cell.
//!
//! - [`Robot`]: read the encoders (integer motor pulses with a timestamp) and send
//!   motor voltages (as through the thesis's Quanser Q8 interface, §3.1.2) or joint
//!   positions (what modern arms accept);
//! - [`ForceSensor`]: read the raw channels of a six-axis sensor (JR3, thesis §3.2),
//!   which [`calibration`] turns into newtons;
//! - [`Clock`]: the time base, and waiting for the next control period;
//! - [`run_fixed_rate`]: the control loop runner, which counts deadline misses.
//!
//! Nothing here knows whether the plant is simulated. Every call is allocation-free.

#![warn(missing_docs)]

pub mod calibration;
pub mod rate;

pub use calibration::{ForceCalibration, Wrench};
pub use rate::{InvalidPeriod, LoopStats, SystemClock, Tick, run_fixed_rate};

use arm::motor::MotorPulses;

/// Motor voltage limit of the joint amplifiers' command input, V (±10 V, as the
/// C500C/Q8 analogue outputs).
pub const MAX_MOTOR_VOLTAGE: f64 = 10.0;

/// An encoder reading: motor pulses (joint 1 first) and when they were latched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderReading {
    /// Time of the reading on the plant's clock, s.
    pub time_s: f64,
    /// Motor encoder counts; [`arm::motor::joints_from_pulses`] gives user joint angles.
    pub pulses: MotorPulses,
}

/// A command for the six joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmCommand {
    /// Motor amplifier voltages, V, each within ±[`MAX_MOTOR_VOLTAGE`].
    Voltage([f64; 6]),
    /// Joint position set-points, user space, rad (the arm's own servo tracks them).
    Position(arm::JointVector),
}

impl ArmCommand {
    /// Checks the command before it reaches a device: every value finite, voltages
    /// within ±10 V. Devices call this; a controller may too.
    pub fn validate(&self) -> Result<(), HwError> {
        match self {
            ArmCommand::Voltage(v) => {
                for (i, volts) in v.iter().enumerate() {
                    if !(volts.is_finite() && volts.abs() <= MAX_MOTOR_VOLTAGE) {
                        return Err(HwError::InvalidCommand {
                            joint: i + 1,
                            value: *volts,
                            allowed: "a finite voltage within ±10 V",
                        });
                    }
                }
            }
            ArmCommand::Position(q) => {
                for (i, rad) in q.iter().enumerate() {
                    if !rad.is_finite() {
                        return Err(HwError::InvalidCommand {
                            joint: i + 1,
                            value: *rad,
                            allowed: "a finite angle in rad",
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// Raw channels of a six-axis force-torque sensor and when they were sampled.
///
/// For the JR3 these are the six bridge voltages C1..C6 of thesis Table 3.1 (V);
/// the [`ForceCalibration`] maps them to a wrench in newtons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawWrench {
    /// Time of the sample on the plant's clock, s.
    pub time_s: f64,
    /// Channel values C1..C6, in the sensor's own unit (V for the JR3).
    pub channels: [f64; 6],
}

/// A device failure or a rejected command. No variant allocates.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HwError {
    /// A command value out of range; nothing was sent.
    #[error("command for joint {joint} is {value}, allowed {allowed}")]
    InvalidCommand {
        /// 1-based joint number.
        joint: usize,
        /// The offending value.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The device does not accept this kind of command.
    #[error("{device} does not accept {what}")]
    Unsupported {
        /// Which device.
        device: &'static str,
        /// Which request.
        what: &'static str,
    },
    /// The device stopped answering or reported a fault.
    #[error("{device} fault: {reason}")]
    Fault {
        /// Which device.
        device: &'static str,
        /// What it reported.
        reason: &'static str,
    },
}

/// An arm: encoders in, joint commands out.
pub trait Robot {
    /// The latest encoder reading.
    fn read_encoders(&mut self) -> Result<EncoderReading, HwError>;
    /// Sends a command; it acts until the next one.
    fn send(&mut self, command: &ArmCommand) -> Result<(), HwError>;
}

/// A six-axis force-torque sensor between the flange and the tool.
pub trait ForceSensor {
    /// The latest raw sample.
    fn read_raw(&mut self) -> Result<RawWrench, HwError>;
    /// The calibration that turns raw channels into a wrench in the sensor frame.
    fn calibration(&self) -> &ForceCalibration;
    /// Measuring range per axis, |Fx| |Fy| |Fz| in N and |Mx| |My| |Mz| in N·mm
    /// (JR3 of the thesis: 100, 100, 200 N).
    fn range(&self) -> Wrench;
    /// The latest sample in newtons (sensor frame): raw channels through the calibration.
    fn read_wrench(&mut self) -> Result<(f64, Wrench), HwError> {
        let raw = self.read_raw()?;
        Ok((raw.time_s, self.calibration().wrench(&raw.channels)))
    }
}

/// The time base of the plant.
pub trait Clock {
    /// Current time, s (monotonic; zero at the start of a run for a simulation).
    fn now_s(&self) -> f64;
    /// Returns once `time_s` has been reached. A simulated plant advances its
    /// physics to that time here; a real clock sleeps.
    fn wait_until(&mut self, time_s: f64);
}

/// A whole cell as the controller sees it: arm, sensor and clock behind one value,
/// so the loop can borrow all three at once.
pub trait Rig: Robot + ForceSensor + Clock {}
impl<T: Robot + ForceSensor + Clock> Rig for T {}
