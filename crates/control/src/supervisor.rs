//! The safety supervisor: why a pass stops, and how it stops.
//!
//! Every tick the controller checks its inputs before it acts on them. An inverse
//! kinematics failure, a non-finite reading or reference, a force beyond the
//! sensor's range or a device error ends the pass in the *safe stop*:
//!
//! 1. **hold** — the joint set-points freeze at the joint angles measured when the
//!    fault was seen (not at the last set-point, which a force spike may have
//!    pushed into the bowl) for `hold_s`;
//! 2. **retract** — the tool moves in a straight line from the held pose along
//!    `retract_direction` (world, normalised) by `retract_distance_mm` over
//!    `retract_duration_s`, with the held orientation, along a smooth
//!    `(1 − cos πs)/2` profile (zero speed at both ends, peak speed
//!    `π/2 · distance/duration`). A retract point the inverse kinematics cannot
//!    reach leaves the arm held where it is;
//! 3. **done** — the arm is held at the end of the retract; the controller reports
//!    the pass as stopped.
//!
//! The force laws stop acting at the fault: nothing in the safe stop depends on
//! the force reading, since that may be the broken part.

use arm::IkError;
use hw::HwError;
use nalgebra::Vector3;

use crate::error::{GainError, non_negative, positive};

/// Component of a wrench, for the reasons that name one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrenchComponent {
    /// Force along the sensor's x, N.
    Fx,
    /// Force along y, N.
    Fy,
    /// Force along z, N.
    Fz,
    /// Moment about x, N·mm.
    Mx,
    /// Moment about y, N·mm.
    My,
    /// Moment about z, N·mm.
    Mz,
}

impl WrenchComponent {
    /// The six components in `[Fx Fy Fz Mx My Mz]` order.
    pub const ALL: [WrenchComponent; 6] = [
        WrenchComponent::Fx,
        WrenchComponent::Fy,
        WrenchComponent::Fz,
        WrenchComponent::Mx,
        WrenchComponent::My,
        WrenchComponent::Mz,
    ];
}

impl std::fmt::Display for WrenchComponent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// Why a pass went into the safe stop, with the value that caused it.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StopReason {
    /// A sensor value was NaN or infinite.
    #[error("non-finite reading: {what} is {value}")]
    NonFiniteReading {
        /// Which reading, e.g. "Fz" or "encoder time".
        what: &'static str,
        /// The value read.
        value: f64,
    },
    /// The force sensor read more than its measuring range on one component.
    #[error("force sensor {component} is {value}, beyond its range ±{range}")]
    ForceOutOfRange {
        /// Which component (sensor frame).
        component: WrenchComponent,
        /// The reading, N or N·mm.
        value: f64,
        /// The sensor's range on that component, N or N·mm.
        range: f64,
    },
    /// The force sensor returned the same six values on consecutive ticks for longer
    /// than a live, noisy sensor can (a stuck driver or DSP).
    #[error("force sensor frozen: the same reading for {ticks} ticks ({seconds} s)")]
    FrozenReading {
        /// Consecutive ticks with an identical reading.
        ticks: u32,
        /// The same as a duration, s.
        seconds: f64,
    },
    /// The trajectory handed the controller a non-finite value.
    #[error("non-finite reference: {what} is {value}")]
    NonFiniteReference {
        /// Which value, e.g. "S_p x".
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// Inverse kinematics of `p_o` failed (out of reach, joint limits, bad input).
    #[error("inverse kinematics of p_o failed: {0}")]
    InverseKinematics(IkError),
    /// A device reported a fault or refused a command.
    #[error("hardware: {0}")]
    Hardware(HwError),
    /// Someone asked for the stop ([`crate::Controller::request_safe_stop`]).
    #[error("safe stop requested")]
    Requested,
}

/// Where the safe stop is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SafeStopPhase {
    /// Holding the joints measured at the fault.
    Hold,
    /// Moving along the retract line.
    Retract,
    /// Held at the end of the retract; the pass is over.
    Done,
}

/// How the safe stop moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafeStopSettings {
    /// How long to hold before retracting, s (default 0.2).
    pub hold_s: f64,
    /// Retract direction, world frame, any length but zero (default +z, up and
    /// out of the bowl).
    pub retract_direction: Vector3<f64>,
    /// Retract distance, mm (default 30; 0 holds only).
    pub retract_distance_mm: f64,
    /// Retract duration, s (default 1.5: 31 mm/s peak).
    pub retract_duration_s: f64,
}

impl Default for SafeStopSettings {
    fn default() -> Self {
        Self {
            hold_s: 0.2,
            retract_direction: Vector3::z(),
            retract_distance_mm: 30.0,
            retract_duration_s: 1.5,
        }
    }
}

impl SafeStopSettings {
    pub(crate) fn validate(&self) -> Result<(), GainError> {
        non_negative("safe stop hold_s", self.hold_s, " s")?;
        non_negative("retract_distance_mm", self.retract_distance_mm, " mm")?;
        positive("retract_duration_s", self.retract_duration_s, " s")?;
        let n = self.retract_direction.norm();
        if !(n.is_finite() && n > 1e-9) {
            return Err(GainError::new(
                "retract_direction length",
                n,
                "a finite non-zero vector",
            ));
        }
        Ok(())
    }

    /// The retract offset from the held position after `elapsed_s` in the safe
    /// stop, mm, and the phase then.
    pub fn offset_at(&self, elapsed_s: f64) -> (Vector3<f64>, SafeStopPhase) {
        if elapsed_s < self.hold_s {
            return (Vector3::zeros(), SafeStopPhase::Hold);
        }
        let s = ((elapsed_s - self.hold_s) / self.retract_duration_s).min(1.0);
        let profile = 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        let offset = self.retract_direction.normalize() * (self.retract_distance_mm * profile);
        let phase = if s >= 1.0 {
            SafeStopPhase::Done
        } else {
            SafeStopPhase::Retract
        };
        (offset, phase)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_retract_profile_holds_then_moves_smoothly_to_the_distance() {
        // Protects the safe-stop timing: zero offset while holding, monotonic along the
        // direction, exactly the distance at the end, Done only then.
        let s = SafeStopSettings {
            retract_direction: Vector3::new(0.0, 0.0, 2.0),
            ..Default::default()
        };
        assert_eq!(s.offset_at(0.1), (Vector3::zeros(), SafeStopPhase::Hold));
        let mut last = -1.0;
        for k in 0..=100 {
            let t = 0.2 + 1.5 * k as f64 / 100.0;
            let (o, phase) = s.offset_at(t);
            assert!(o.z >= last && o.x == 0.0 && o.y == 0.0);
            last = o.z;
            assert_eq!(phase == SafeStopPhase::Done, k == 100, "k {k}");
        }
        assert!((last - 30.0).abs() < 1e-12);
    }

    #[test]
    fn settings_are_validated() {
        // Protects validation of the safe-stop settings.
        let bad = SafeStopSettings {
            retract_direction: Vector3::zeros(),
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        let bad = SafeStopSettings {
            retract_duration_s: 0.0,
            ..Default::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .starts_with("retract_duration_s is 0")
        );
        assert!(SafeStopSettings::default().validate().is_ok());
    }
}
