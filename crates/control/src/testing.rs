//! A small test double of a cell: ideal joints that follow the commands and a
//! force sensor that returns a scripted wrench. For this crate's tests and bench
//! and for any upper layer that needs a controller to run without the simulator.
//!
//! - Joints are ideal velocity sources: on a voltage command joint i turns at
//!   `rad_s_per_volt · sign(ratio_i) · V_i` (so positive motor volts turn the motor
//!   the way its encoder counts up, as [`crate::servo`] assumes); a position
//!   command moves the joints there at once. Motion is integrated exactly over
//!   each [`Clock::wait_until`], as the simulated plant advances there.
//! - The sensor returns `script(time, tool frame)` (sensor-frame wrench, N and
//!   N·mm) through the JR3 calibration of the thesis, so the controller's
//!   calibrated reading equals the script's wrench up to rounding, plus a 1 pN
//!   dither on z that alternates in sign: a live sensor never repeats exactly, and
//!   the dither keeps the controller's frozen-reading check quiet without changing
//!   any result at test precision.
//!
//! Nothing here allocates after construction.

use arm::kinematics::tool_frame;
use arm::model::Frame;
use arm::motor::motor_pulses;
use arm::{JointVector, SerialArm};
use hw::{
    ArmCommand, Clock, EncoderReading, ForceCalibration, ForceSensor, HwError, RawWrench, Robot,
    Wrench,
};

/// The fake cell (module docs). `S` maps (time s, tool frame) to the sensor-frame
/// wrench.
pub struct FakeRig<S: FnMut(f64, &Frame) -> Wrench> {
    arm: SerialArm,
    /// Joint angles, user space, rad.
    pub joints_rad: JointVector,
    /// Joint speed per motor volt, rad/s/V.
    pub rad_s_per_volt: f64,
    /// The wrench script.
    pub script: S,
    /// Measuring range reported by [`ForceSensor::range`].
    pub range: Wrench,
    /// When true, [`Robot::read_encoders`] fails.
    pub encoder_fault: bool,
    /// When true, the sensor repeats its previous raw channels on every read (a
    /// stuck driver or DSP).
    pub sensor_frozen: bool,
    last_raw: Option<RawWrench>,
    calibration: ForceCalibration,
    polarity: [f64; 6],
    command: ArmCommand,
    now_s: f64,
    dither_n: f64,
    /// Commands received.
    pub commands_sent: u64,
}

impl<S: FnMut(f64, &Frame) -> Wrench> FakeRig<S> {
    /// A rig for `arm` at `joints_rad` with the wrench `script`, the thesis JR3's
    /// range (100, 100, 200 N; moments unchecked) and 0.5 rad/s per volt.
    pub fn new(arm: &SerialArm, joints_rad: JointVector, script: S) -> Self {
        let ratio = arm.transmission().gear_ratio;
        Self {
            arm: arm.clone(),
            joints_rad,
            rad_s_per_volt: 0.5,
            script,
            range: Wrench {
                force: nalgebra::Vector3::new(100.0, 100.0, 200.0),
                moment: nalgebra::Vector3::repeat(f64::INFINITY),
            },
            encoder_fault: false,
            sensor_frozen: false,
            last_raw: None,
            calibration: ForceCalibration::thesis_jr3(),
            polarity: std::array::from_fn(|i| ratio[i].signum()),
            command: ArmCommand::Voltage([0.0; 6]),
            now_s: 0.0,
            dither_n: 1e-12,
            commands_sent: 0,
        }
    }

    /// The tool frame at the current joints (world, mm).
    pub fn tool_frame(&self) -> Frame {
        tool_frame(&self.arm, &self.joints_rad)
    }

    /// The last command received.
    pub fn last_command(&self) -> &ArmCommand {
        &self.command
    }
}

impl<S: FnMut(f64, &Frame) -> Wrench> Robot for FakeRig<S> {
    fn read_encoders(&mut self) -> Result<EncoderReading, HwError> {
        if self.encoder_fault {
            return Err(HwError::Fault {
                device: "fake encoders",
                reason: "injected fault",
            });
        }
        let pulses = motor_pulses(&self.arm, &self.joints_rad).map_err(|_| HwError::Fault {
            device: "fake encoders",
            reason: "joint angle beyond the pulse range",
        })?;
        Ok(EncoderReading {
            time_s: self.now_s,
            pulses,
        })
    }

    fn send(&mut self, command: &ArmCommand) -> Result<(), HwError> {
        command.validate()?;
        self.command = *command;
        self.commands_sent += 1;
        if let ArmCommand::Position(q) = command {
            self.joints_rad = *q;
        }
        Ok(())
    }
}

impl<S: FnMut(f64, &Frame) -> Wrench> ForceSensor for FakeRig<S> {
    fn read_raw(&mut self) -> Result<RawWrench, HwError> {
        if let (true, Some(raw)) = (self.sensor_frozen, self.last_raw) {
            return Ok(raw);
        }
        let frame = tool_frame(&self.arm, &self.joints_rad);
        let mut wrench = (self.script)(self.now_s, &frame);
        self.dither_n = -self.dither_n;
        wrench.force.z += self.dither_n;
        let raw = RawWrench {
            time_s: self.now_s,
            channels: self.calibration.channels(&wrench),
        };
        self.last_raw = Some(raw);
        Ok(raw)
    }

    fn calibration(&self) -> &ForceCalibration {
        &self.calibration
    }

    fn range(&self) -> Wrench {
        self.range
    }
}

impl<S: FnMut(f64, &Frame) -> Wrench> Clock for FakeRig<S> {
    fn now_s(&self) -> f64 {
        self.now_s
    }

    fn wait_until(&mut self, time_s: f64) {
        let dt = time_s - self.now_s;
        if dt > 0.0 {
            if let ArmCommand::Voltage(v) = self.command {
                for (i, volts) in v.iter().enumerate() {
                    self.joints_rad[i] += dt * self.rad_s_per_volt * self.polarity[i] * volts;
                }
            }
            self.now_s = time_s;
        }
    }
}

/// One force law of each kind with gains of the thesis's order (FO τ = 2.45 s, BW
/// f_p = 12.6, PI, FOPI), for tests that must hold for every law.
pub fn one_of_each_law() -> [crate::ForceLaw; 4] {
    use crate::ForceLaw;
    [
        ForceLaw::Fo { tau_s: 2.45 },
        ForceLaw::bw(12.6),
        ForceLaw::Pi {
            kp_f: 0.3,
            ki_f: 0.6,
        },
        ForceLaw::Fopi {
            kp_f: 0.3,
            ki_f: 0.8,
            tau_s: 2.45,
        },
    ]
}
