//! The wrench type the cell, the sensor chain and the controller share: a force in N
//! and a moment in N·mm, in a frame and about a point its user names.
//!
//! (The dynamics use SI internally and have their own [`crate::dynamics::Wrench`] in N
//! and N·m; the two meet only in the simulator, which converts where they do.)

use nalgebra::{Vector3, Vector6};

/// A force (N) and moment (N·mm), forces first.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Wrench {
    /// Force, N.
    pub force: Vector3<f64>,
    /// Moment, N·mm.
    pub moment: Vector3<f64>,
}

impl Wrench {
    /// The six numbers `(Fx, Fy, Fz, Mx, My, Mz)` in N and N·mm.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.force.x,
            self.force.y,
            self.force.z,
            self.moment.x,
            self.moment.y,
            self.moment.z,
        )
    }

    /// From `(Fx, Fy, Fz, Mx, My, Mz)` in N and N·mm.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            force: Vector3::new(v[0], v[1], v[2]),
            moment: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force
            .iter()
            .chain(self.moment.iter())
            .all(|v| v.is_finite())
    }
}
