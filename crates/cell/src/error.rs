//! Typed errors of the cell crate: every message names the offending value and the
//! range it must lie in.

use thiserror::Error;

/// A bad input to one of the cell's models (geometry, contact, chuck, sensor).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CellError {
    /// A parameter that must be a finite number was NaN or infinite.
    #[error("{name} = {value} is not a finite number")]
    NotFinite {
        /// Which parameter, in the field's words and with its unit.
        name: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// A parameter lies outside its allowed range.
    #[error("{name} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        /// Which parameter, in the field's words and with its unit.
        name: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range, written for a person (e.g. "> 0 mm").
        allowed: String,
    },
    /// The flat at the bottom is at least as wide as the rim.
    #[error(
        "flat diameter = {flat_diameter} mm must be smaller than the rim diameter = {rim_diameter} mm"
    )]
    FlatWiderThanRim {
        /// Flat diameter given, mm.
        flat_diameter: f64,
        /// Rim diameter given, mm.
        rim_diameter: f64,
    },
    /// A table or data set does not have the size or content an algorithm needs.
    #[error("{0}")]
    BadData(String),
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64, unit: &str) -> Result<f64, CellError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(CellError::OutOfRange {
            name,
            value,
            allowed: format!("> 0 {unit}"),
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64, unit: &str) -> Result<f64, CellError> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(CellError::OutOfRange {
            name,
            value,
            allowed: format!(">= 0 {unit}"),
        })
    }
}

/// Checks that `value` is finite and lies in `[lo, hi]`.
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, CellError> {
    finite(name, value)?;
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(CellError::OutOfRange {
            name,
            value,
            allowed: format!("in [{lo}, {hi}] {unit}"),
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, CellError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CellError::NotFinite { name, value })
    }
}
