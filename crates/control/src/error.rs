//! Errors raised when gains and settings are validated, once, at construction.
//!
//! Nothing in the control loop returns these: a controller that was built is a
//! controller whose every gain was checked. Run-time faults are
//! [`StopReason`](crate::supervisor::StopReason)s instead.

/// A gain or setting outside its allowed range.
///
/// The message names the gain as the thesis does (`tau`, `f_p`, `KP_p`, `K_t`, …),
/// the offending value and the allowed range, e.g.
/// `tau (x axis) is -1, allowed a finite number above 0 s`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} is {value}, allowed {allowed}")]
pub struct GainError {
    /// The gain's name, with the axis or joint it belongs to, e.g. `KP_p (joint 3)`.
    pub name: String,
    /// The rejected value.
    pub value: f64,
    /// The allowed range in words, with units.
    pub allowed: String,
}

impl GainError {
    /// A rejection of `value` for the gain `name`, allowed `allowed`.
    pub fn new(name: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value,
            allowed: allowed.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &str, value: f64, unit: &str) -> Result<f64, GainError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GainError::new(
            name,
            value,
            format!("a finite number above 0{unit}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(name: &str, value: f64, unit: &str) -> Result<f64, GainError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(GainError::new(
            name,
            value,
            format!("a finite number of at least 0{unit}"),
        ))
    }
}
