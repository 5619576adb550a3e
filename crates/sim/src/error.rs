//! Typed errors of the simulated cell. Building a cell validates every parameter up
//! front; a running cell reports failures to the controller through [`hw::HwError`].

use thiserror::Error;

/// Why a simulated cell could not be built, or a physics step could not be taken.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A plant parameter is out of its allowed range.
    #[error("{name} is {value}, allowed {allowed}")]
    InvalidParameter {
        /// Which parameter, with its unit (e.g. "stiffness of joint 2 (N·m/rad)").
        name: String,
        /// The offending value.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The arm's dynamics rejected the model or an input.
    #[error("arm dynamics: {0}")]
    Dynamics(#[from] arm::dynamics::DynamicsError),
    /// A cell model (bowl, contact, chuck, sensor) rejected its parameters.
    #[error("cell model: {0}")]
    Cell(#[from] cell::CellError),
    /// A step produced a non-finite state (the step was not committed).
    #[error("physics step diverged: {what} is not finite")]
    Diverged {
        /// Which quantity.
        what: &'static str,
    },
    /// The joint-space matrix of the implicit step is not positive definite.
    #[error("the implicit step's inertia matrix is not positive definite")]
    SingularInertia,
}

/// Checks `value` is finite and within `[lo, hi]`.
pub(crate) fn check_range(
    name: impl FnOnce() -> String,
    value: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<f64, SimError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter {
            name: name(),
            value,
            allowed,
        })
    }
}
