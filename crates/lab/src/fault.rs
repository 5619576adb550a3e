//! Sensor faults injected between a rig and the controller, to show that every one
//! ends the pass in the safe stop with its reason: from `at_s` on the force sensor
//! reads NaN, repeats its last reading (frozen), or, for one control period, reads
//! a spike on its z force. The arm and clock pass through untouched.

use hw::{
    ArmCommand, Clock, EncoderReading, ForceCalibration, ForceSensor, HwError, RawWrench, Robot,
    Wrench,
};

use crate::scenario::FaultKind;

/// A rig with a sensor fault (module docs).
pub struct FaultyRig<'a, R> {
    inner: &'a mut R,
    kind: FaultKind,
    at_s: f64,
    /// How long the spike lasts, s (one control period).
    spike_duration_s: f64,
    spike_n: f64,
    held: Option<RawWrench>,
}

impl<'a, R: Robot + ForceSensor + Clock> FaultyRig<'a, R> {
    /// Wraps `inner`; `period_s` is the control period (the spike's length).
    pub fn new(inner: &'a mut R, kind: FaultKind, at_s: f64, spike_n: f64, period_s: f64) -> Self {
        Self {
            inner,
            kind,
            at_s,
            spike_duration_s: period_s,
            spike_n,
            held: None,
        }
    }

    /// The wrapped rig.
    pub fn inner(&self) -> &R {
        self.inner
    }
}

impl<R: Robot> Robot for FaultyRig<'_, R> {
    fn read_encoders(&mut self) -> Result<EncoderReading, HwError> {
        self.inner.read_encoders()
    }

    fn send(&mut self, command: &ArmCommand) -> Result<(), HwError> {
        self.inner.send(command)
    }
}

impl<R: ForceSensor + Clock> ForceSensor for FaultyRig<'_, R> {
    fn read_raw(&mut self) -> Result<RawWrench, HwError> {
        let raw = self.inner.read_raw()?;
        let t = self.inner.now_s();
        if t < self.at_s {
            return Ok(raw);
        }
        Ok(match self.kind {
            FaultKind::None => raw,
            FaultKind::Nan => RawWrench {
                channels: [f64::NAN; 6],
                ..raw
            },
            FaultKind::Frozen => *self.held.get_or_insert(raw),
            FaultKind::Spike if t < self.at_s + self.spike_duration_s => {
                let calibration = self.inner.calibration();
                let mut w: Wrench = calibration.wrench(&raw.channels);
                w.force.z = self.spike_n;
                RawWrench {
                    channels: calibration.channels(&w),
                    ..raw
                }
            }
            FaultKind::Spike => raw,
        })
    }

    fn calibration(&self) -> &ForceCalibration {
        self.inner.calibration()
    }

    fn range(&self) -> Wrench {
        self.inner.range()
    }
}

impl<R: Clock> Clock for FaultyRig<'_, R> {
    fn now_s(&self) -> f64 {
        self.inner.now_s()
    }

    fn wait_until(&mut self, time_s: f64) {
        self.inner.wait_until(time_s)
    }
}
