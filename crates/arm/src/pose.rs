//! Poses in the world frame and their `x y z yaw pitch roll` coordinates.
//!
//! A pose is an [`Isometry3<f64>`] with its translation in millimetres. World
//! coordinates follow DESIGN §3: `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (intrinsic
//! z-y'-x'', the aerospace convention), angles in radians.

use crate::math::atan2;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform: rotation plus translation in millimetres.
pub type Pose = Isometry3<f64>;

/// Below this value of `cos(pitch)` the yaw and roll axes coincide (gimbal lock)
/// and only their combination is observable.
const GIMBAL_LOCK_COS_PITCH: f64 = 1e-12;

/// A pose written as world coordinates: position in mm and Z-Y-X Euler angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldCoordinates {
    /// Position along world x, mm.
    pub x: f64,
    /// Position along world y, mm.
    pub y: f64,
    /// Position along world z, mm.
    pub z: f64,
    /// Rotation about world z, rad, in (−π, π].
    pub yaw: f64,
    /// Rotation about the once-rotated y axis, rad, in [−π/2, π/2].
    pub pitch: f64,
    /// Rotation about the twice-rotated x axis, rad, in (−π, π].
    pub roll: f64,
}

impl WorldCoordinates {
    /// Builds world coordinates from the six numbers in the order `x y z yaw pitch roll`.
    pub fn from_array(v: [f64; 6]) -> Self {
        Self {
            x: v[0],
            y: v[1],
            z: v[2],
            yaw: v[3],
            pitch: v[4],
            roll: v[5],
        }
    }

    /// The six numbers in the order `x y z yaw pitch roll`.
    pub fn to_array(self) -> [f64; 6] {
        [self.x, self.y, self.z, self.yaw, self.pitch, self.roll]
    }

    /// True when every coordinate is a finite number.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The pose these coordinates describe: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
    pub fn to_pose(self) -> Pose {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, self.z),
            UnitQuaternion::from_euler_angles(self.roll, self.pitch, self.yaw),
        )
    }

    /// The world coordinates of a pose.
    ///
    /// At gimbal lock (pitch = ±π/2, where `cos(pitch)` is below 1e-12) only
    /// `yaw ∓ roll` is defined; we report yaw = 0 and put the whole rotation
    /// about world z into roll, so the coordinates still reproduce the pose.
    pub fn from_pose(pose: &Pose) -> Self {
        let r = pose.rotation.to_rotation_matrix();
        let (yaw, pitch, roll) = yaw_pitch_roll(r.matrix());
        let t = pose.translation.vector;
        Self {
            x: t.x,
            y: t.y,
            z: t.z,
            yaw,
            pitch,
            roll,
        }
    }
}

/// Z-Y-X Euler angles `(yaw, pitch, roll)` of a rotation matrix, with the
/// gimbal-lock rule of [`WorldCoordinates::from_pose`].
///
/// The angles come from [`crate::math::atan2`] (a few ulp of libm's, at a third of
/// its cost: the planner converts every joint-space sample) and `cos pitch` from a
/// plain root, which cannot overflow on a rotation's entries (|rᵢⱼ| ≤ 1).
pub fn yaw_pitch_roll(r: &Matrix3<f64>) -> (f64, f64, f64) {
    let cos_pitch = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
    let pitch = atan2(-r[(2, 0)], cos_pitch);
    if cos_pitch > GIMBAL_LOCK_COS_PITCH {
        let yaw = atan2(r[(1, 0)], r[(0, 0)]);
        let roll = atan2(r[(2, 1)], r[(2, 2)]);
        (yaw, pitch, roll)
    } else if r[(2, 0)] < 0.0 {
        // pitch = +π/2: R = Ry(π/2)·Rx(roll) has r12 = sin(roll), r22 = cos(roll).
        (
            0.0,
            std::f64::consts::FRAC_PI_2,
            atan2(r[(0, 1)], r[(1, 1)]),
        )
    } else {
        // pitch = −π/2: R = Ry(−π/2)·Rx(roll) has r12 = −sin(roll), r22 = cos(roll).
        (
            0.0,
            -std::f64::consts::FRAC_PI_2,
            atan2(-r[(0, 1)], r[(1, 1)]),
        )
    }
}

/// Rotation matrix `Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rotation_from_yaw_pitch_roll(yaw: f64, pitch: f64, roll: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// A pose from a rotation matrix (must be orthonormal) and a translation in mm.
pub fn pose_from_parts(rotation: &Matrix3<f64>, translation: Vector3<f64>) -> Pose {
    let rot = Rotation3::from_matrix_unchecked(*rotation);
    Isometry3::from_parts(
        Translation3::from(translation),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// The rotation vector `θ·u` of a rotation matrix (its matrix logarithm), rad.
///
/// Uses `θ = atan2(|vee(R − Rᵀ)|/2, (tr R − 1)/2)`, which keeps full relative
/// precision for small angles (an `acos` of the trace loses half the digits there,
/// which matters for finite differences and for IK convergence tests). Near θ = π
/// the axis comes from the symmetric part instead.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    let c = (r.trace() - 1.0) * 0.5;
    let angle = s.atan2(c);
    if s > 1e-6 || c > 0.0 {
        // sin θ/θ → 1 as θ → 0, so v/sinc(θ) is well conditioned here.
        if s < 1e-300 {
            return Vector3::zeros();
        }
        return v * (angle / s);
    }
    // θ ≈ π: R ≈ 2uuᵀ − I, so the axis is the largest column of R + I.
    let b = r + Matrix3::identity();
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis = b.column(k).into_owned();
    axis /= axis.norm();
    // Pick the sign that agrees with the (small) skew part.
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn euler_convention_is_z_then_y_then_x() {
        // Protects DESIGN §3: R = Rz(yaw)·Ry(pitch)·Rx(roll), checked against explicit products.
        let (yaw, pitch, roll) = (0.3, -0.4, 1.1);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), pitch);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
        let expected = rz * ry * rx;
        let pose = WorldCoordinates::from_array([1.0, 2.0, 3.0, yaw, pitch, roll]).to_pose();
        assert_relative_eq!(
            pose.rotation.to_rotation_matrix().matrix(),
            expected.matrix(),
            epsilon = 1e-15
        );
    }

    #[test]
    fn gimbal_lock_puts_rotation_into_roll() {
        // Protects the documented pitch = ±π/2 rule: yaw = 0 and the pose is reproduced.
        for pitch in [FRAC_PI_2, -FRAC_PI_2] {
            let pose = WorldCoordinates::from_array([0.0, 0.0, 0.0, 0.7, pitch, 0.2]).to_pose();
            let w = WorldCoordinates::from_pose(&pose);
            assert_eq!(w.yaw, 0.0);
            assert_relative_eq!(w.pitch, pitch, epsilon = 1e-7);
            let back = w.to_pose();
            assert_relative_eq!(
                back.rotation.to_rotation_matrix().matrix(),
                pose.rotation.to_rotation_matrix().matrix(),
                epsilon = 1e-12
            );
        }
    }

    proptest::proptest! {
        #[test]
        fn rotation_log_inverts_axis_angle(
            ax in -1.0..1.0f64, ay in -1.0..1.0f64, az in -1.0..1.0f64, angle in 1e-9..(PI - 1e-4),
        ) {
            // Protects rotation_log against Rodrigues' formula, small angles included.
            let axis = Vector3::new(ax, ay, az);
            proptest::prop_assume!(axis.norm() > 1e-3);
            let w = axis.normalize() * angle;
            let r = Rotation3::from_scaled_axis(w);
            let back = rotation_log(r.matrix());
            proptest::prop_assert!((back - w).norm() <= 1e-12 * angle.max(1e-3) * 10.0, "{} vs {}", back, w);
        }

        #[test]
        fn coordinates_round_trip(
            x in -1e3..1e3f64, y in -1e3..1e3f64, z in -1e3..1e3f64,
            yaw in -3.1..3.1f64, pitch in -1.5..1.5f64, roll in -3.1..3.1f64,
        ) {
            // Protects coordinates → pose → coordinates away from gimbal lock.
            let w = WorldCoordinates::from_array([x, y, z, yaw, pitch, roll]);
            let back = WorldCoordinates::from_pose(&w.to_pose());
            for (a, b) in w.to_array().iter().zip(back.to_array()) {
                proptest::prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            }
        }
    }
}
