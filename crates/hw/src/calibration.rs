//! Force-sensor calibration: raw channels → wrench (the fit of gains from static
//! weights, `bowlsand sensor calibrate`, lives in `cell::calibration`).
//!
//! The JR3 of the thesis (§3.2) turns its six bridge voltages `c` into a wrench with
//! the maker's 6×6 matrix (Table 3.1): `w_rec = C · c`. Static weights then showed
//! the recorded force to be a linear function of the applied one,
//! `F_rec = g·F_applied + o` per axis (Eq. 3.2–3.4: g = 0.444, 0.419, 0.432;
//! o = 0.094, 0.010, 0.038 N for x, y, z), so the applied force is
//! `(F_rec − o)/g`. Moments carry no correction (gain 1, offset 0) since the thesis
//! measured none.
//!
//! The maker's matrix gives moments in N·m (with about 10 N or N·m per volt on every
//! axis, a realistic moment then needs a realistic voltage); the [`Wrench`] carries
//! them in N·mm, so the moment rows are scaled by 1000 on the way out and back.

use nalgebra::{Matrix6, Vector6};

pub use arm::wrench::Wrench;

/// Raw channels → wrench: `w = (C·c − offset) ⊘ gain` per component.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceCalibration {
    matrix: Matrix6<f64>,
    matrix_inverse: Matrix6<f64>,
    gain: Vector6<f64>,
    offset: Vector6<f64>,
}

/// Why a calibration or a fit was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The 6×6 matrix cannot be inverted (or has a non-finite entry).
    #[error("the calibration matrix is singular or not finite")]
    SingularMatrix,
    /// A gain is zero or not finite, or an offset is not finite.
    #[error("{what} of axis {axis} is {value}, allowed {allowed}")]
    InvalidCorrection {
        /// `gain` or `offset`.
        what: &'static str,
        /// Axis name, e.g. "Fz".
        axis: &'static str,
        /// The value.
        value: f64,
        /// Allowed range in words.
        allowed: &'static str,
    },
}

/// Factors from the matrix's units (N, N·m) to the [`Wrench`]'s (N, N·mm).
const MATRIX_TO_WRENCH_UNITS: Vector6<f64> = Vector6::new(1.0, 1.0, 1.0, 1000.0, 1000.0, 1000.0);

/// Axis names in component order.
pub const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];

impl ForceCalibration {
    /// A calibration from the maker's matrix and per-axis gain and offset.
    pub fn new(
        matrix: Matrix6<f64>,
        gain: Vector6<f64>,
        offset: Vector6<f64>,
    ) -> Result<Self, CalibrationError> {
        let matrix_inverse = matrix
            .iter()
            .all(|v| v.is_finite())
            .then(|| matrix.try_inverse())
            .flatten()
            .ok_or(CalibrationError::SingularMatrix)?;
        for i in 0..6 {
            if !(gain[i].is_finite() && gain[i] != 0.0) {
                return Err(CalibrationError::InvalidCorrection {
                    what: "gain",
                    axis: AXES[i],
                    value: gain[i],
                    allowed: "a finite non-zero number",
                });
            }
            if !offset[i].is_finite() {
                return Err(CalibrationError::InvalidCorrection {
                    what: "offset",
                    axis: AXES[i],
                    value: offset[i],
                    allowed: "a finite number",
                });
            }
        }
        Ok(Self {
            matrix,
            matrix_inverse,
            gain,
            offset,
        })
    }

    /// The thesis's JR3: Table 3.1 matrix and the gains and offsets of Eq. 3.2–3.4.
    pub fn thesis_jr3() -> Self {
        #[rustfmt::skip]
        let matrix = Matrix6::new(
            10.0,   -0.267,  0.092, -0.606, -0.007,  0.663,
            -0.049, 10.0,    0.226,  0.056, -0.323,  0.011,
            -0.049,  0.078, 10.0,   -0.207,  0.285,  0.418,
             0.065, -0.189, -0.056, 10.0,    1.397, -0.121,
             0.091,  0.003,  0.073,  1.277, 10.0,   -0.111,
            -0.11,  -0.038,  0.295,  0.106,  0.102, 10.0,
        );
        let gain = Vector6::new(0.444, 0.419, 0.432, 1.0, 1.0, 1.0);
        let offset = Vector6::new(0.094, 0.010, 0.038, 0.0, 0.0, 0.0);
        Self::new(matrix, gain, offset).expect("Table 3.1 is invertible")
    }

    /// The maker's matrix `C`.
    pub fn matrix(&self) -> &Matrix6<f64> {
        &self.matrix
    }

    /// Per-axis gains `g`.
    pub fn gain(&self) -> &Vector6<f64> {
        &self.gain
    }

    /// Per-axis offsets `o` (N, and N·m for the moments, the matrix's units).
    pub fn offset(&self) -> &Vector6<f64> {
        &self.offset
    }

    /// Wrench in the sensor frame from raw channels: `(C·c − o) ⊘ g`, moments
    /// converted from the matrix's N·m to N·mm.
    #[inline]
    pub fn wrench(&self, channels: &[f64; 6]) -> Wrench {
        let recorded = self.matrix * Vector6::from_column_slice(channels);
        let w = (recorded - self.offset).component_div(&self.gain);
        Wrench::from_vector(&w.component_mul(&MATRIX_TO_WRENCH_UNITS))
    }

    /// The raw channels a sensor with this calibration gives for a true wrench:
    /// `c = C⁻¹ (g ∘ w + o)` (what a simulated sensor must output).
    #[inline]
    pub fn channels(&self, wrench: &Wrench) -> [f64; 6] {
        let w = wrench.to_vector().component_div(&MATRIX_TO_WRENCH_UNITS);
        let recorded = self.gain.component_mul(&w) + self.offset;
        let c = self.matrix_inverse * recorded;
        [c[0], c[1], c[2], c[3], c[4], c[5]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn newtons_to_raw_to_newtons_is_the_identity(
            f in proptest::array::uniform3(-200.0..200.0f64),
            m in proptest::array::uniform3(-5000.0..5000.0f64),
        ) {
            // Protects the calibration chain round trip through Table 3.1 and Eq. 3.2–3.4.
            let cal = ForceCalibration::thesis_jr3();
            let w = Wrench { force: nalgebra::Vector3::from(f), moment: nalgebra::Vector3::from(m) };
            let back = cal.wrench(&cal.channels(&w));
            prop_assert!((back.to_vector() - w.to_vector()).norm() < 1e-9);
        }
    }

    #[test]
    fn bad_corrections_are_rejected_by_name() {
        // Protects validation: a zero gain names its axis.
        let e = ForceCalibration::new(
            Matrix6::identity(),
            Vector6::new(1.0, 1.0, 0.0, 1.0, 1.0, 1.0),
            Vector6::zeros(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "gain of axis Fz is 0, allowed a finite non-zero number"
        );
        assert!(
            ForceCalibration::new(Matrix6::zeros(), Vector6::repeat(1.0), Vector6::zeros())
                .is_err()
        );
    }
}
