//! Forces as the controller sees them: the setpoints of thesis Eq. 3.5 and the
//! measured contact force, both in the world frame as the force the tool applies to
//! the workpiece (DESIGN §3: pushing down is negative `Fz`, pushing the far wall of
//! the bowl away from the robot is positive `Fx`).
//!
//! # From sensor reading to contact force
//!
//! The sensor sits between the flange and the tool and reads the load the tool
//! exerts on it, in its own axes ([`SensorReading::LoadOnSensor`], the JR3's
//! convention). With the tool (mass m, centre of mass c) in equilibrium,
//! `F_sensor = F_workpiece→tool + m g`, and the force the tool applies to the
//! workpiece is the opposite of `F_workpiece→tool`:
//!
//! `f = −R_ws (F_s − F_tare − R_wsᵀ m g)`, `g = (0, 0, −9.81) m/s²`,
//!
//! with `R_ws = R_wt · R_ts` the sensor's orientation in the world: the tool
//! orientation from forward kinematics of the encoder angles times the sensor's
//! fixed mounting in the tool frame, and `F_tare` the stored zero of an offset reset
//! ([`SensorMount::tare_force_n`]). Without contact `f = 0` in every orientation.
//! The moment carries the tool weight's lever arm too: `M_s − c × (R_wsᵀ m g)`.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{GainError, non_negative};

/// Standard gravity used for the tool-weight compensation, m/s² (the thesis's
/// 1 kg → 9.81 N, Table 3.2).
pub const GRAVITY_M_S2: f64 = 9.81;

/// The world-frame force setpoint `S_f`: from the desired normal force and contact
/// angle by Eq. 3.5, or typed in per axis as the thesis's tables print it (they keep
/// +5 / 0 / −8.7 N at 45° too, Table 5.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForceSetpoint {
    /// Eq. 3.5 from `F_N` and θ.
    Normal {
        /// `F_N`, the desired normal force, N (thesis: 10).
        normal_force_n: f64,
        /// θ, the contact angle of the sander with the bowl, rad (thesis: 30°).
        contact_angle_rad: f64,
    },
    /// `S_f` given per world axis x, y, z, N.
    World(Vector3<f64>),
}

impl ForceSetpoint {
    /// The thesis's 10 N at 30° (§3.4).
    pub fn thesis() -> Self {
        Self::Normal {
            normal_force_n: 10.0,
            contact_angle_rad: 30f64.to_radians(),
        }
    }

    /// `S_f`, N, world frame. For [`ForceSetpoint::Normal`] Eq. 3.5:
    /// `S_f = (F_N sin θ, 0, −F_N cos θ)`; the radial pass lies in the world x–z plane,
    /// so `S_f^y = 0`.
    pub fn world(&self) -> Vector3<f64> {
        match *self {
            Self::Normal {
                normal_force_n,
                contact_angle_rad,
            } => {
                let (s, c) = contact_angle_rad.sin_cos();
                Vector3::new(normal_force_n * s, 0.0, -normal_force_n * c)
            }
            Self::World(v) => v,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), GainError> {
        match *self {
            Self::Normal {
                normal_force_n,
                contact_angle_rad: a,
            } => {
                non_negative("F_N", normal_force_n, " N")?;
                if !(a.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&a)) {
                    return Err(GainError::new(
                        "contact angle",
                        a,
                        "a finite angle from 0 to π/2 rad",
                    ));
                }
            }
            Self::World(v) => {
                for (axis, f) in ["S_f x", "S_f y", "S_f z"].iter().zip(v.iter()) {
                    if !f.is_finite() {
                        return Err(GainError::new(*axis, *f, "a finite force in N"));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The tool's weight as the force-sensor compensation needs it (the cell crate
/// estimates it; the controller takes it as given).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolGravity {
    /// Mass hanging on the sensor (sander, adapter plate, half the sensor), kg.
    pub mass_kg: f64,
    /// Its centre of mass in the sensor frame, mm.
    pub com_mm: Vector3<f64>,
}

impl ToolGravity {
    /// No tool weight to compensate.
    pub const NONE: ToolGravity = ToolGravity {
        mass_kg: 0.0,
        com_mm: Vector3::new(0.0, 0.0, 0.0),
    };

    pub(crate) fn validate(&self) -> Result<(), GainError> {
        non_negative("tool mass", self.mass_kg, " kg")?;
        for (axis, v) in ["x", "y", "z"].iter().zip(self.com_mm.iter()) {
            if !v.is_finite() {
                return Err(GainError::new(
                    format!("tool centre of mass {axis}"),
                    *v,
                    "a finite length in mm",
                ));
            }
        }
        Ok(())
    }
}

/// What the sensor's calibrated wrench means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SensorReading {
    /// The load the tool exerts on the sensor (JR3 convention; default).
    #[default]
    LoadOnSensor,
    /// The load the sensor exerts on the tool (the opposite sign).
    LoadOnTool,
}

/// How the sensor is mounted and what its reading means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorMount {
    /// Orientation of the sensor axes in the tool frame `R_ts` (identity when the
    /// robot's tool transform is built on the sensor's axes).
    pub sensor_in_tool: Rotation3<f64>,
    /// Sign convention of the reading.
    pub reading: SensorReading,
    /// Offset subtracted from every calibrated force reading, sensor frame, N: the
    /// zero a JR3 offset reset stores (the thesis zeroed the sensor at the ready
    /// position, so the wrist's turn to the sanding orientation shows as an initial
    /// offset, §5 Fig. 5.2).
    pub tare_force_n: Vector3<f64>,
    /// Offset subtracted from every moment reading, sensor frame, N·mm.
    pub tare_moment_nmm: Vector3<f64>,
}

impl SensorMount {
    /// +1 when the reading is the load on the sensor, −1 when it is the load on the
    /// tool.
    fn sign(&self) -> f64 {
        match self.reading {
            SensorReading::LoadOnSensor => 1.0,
            SensorReading::LoadOnTool => -1.0,
        }
    }

    /// What this sensor reads (its sign convention, before the tare) when the tool's
    /// weight alone loads it, the sensor at orientation `r_ws` in the world: force
    /// `± R_wsᵀ m g` (N) and moment `± c × R_wsᵀ m g` (N·mm), sensor frame. A reading
    /// taken at rest minus this is the sensor's own offset.
    pub fn weight_reading(
        &self,
        gravity: &ToolGravity,
        r_ws: &Matrix3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let weight_s = r_ws.transpose() * Vector3::new(0.0, 0.0, -gravity.mass_kg * GRAVITY_M_S2);
        let s = self.sign();
        (weight_s * s, gravity.com_mm.cross(&weight_s) * s)
    }

    pub(crate) fn validate(&self) -> Result<(), GainError> {
        let names = [
            "tare Fx", "tare Fy", "tare Fz", "tare Mx", "tare My", "tare Mz",
        ];
        let values = self.tare_force_n.iter().chain(self.tare_moment_nmm.iter());
        for (name, v) in names.iter().zip(values) {
            if !v.is_finite() {
                return Err(GainError::new(*name, *v, "a finite offset in N or N·mm"));
            }
        }
        Ok(())
    }
}

impl Default for SensorMount {
    fn default() -> Self {
        Self {
            sensor_in_tool: Rotation3::identity(),
            reading: SensorReading::LoadOnSensor,
            tare_force_n: Vector3::zeros(),
            tare_moment_nmm: Vector3::zeros(),
        }
    }
}

/// The contact wrench after gravity compensation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Force the tool applies to the workpiece, world frame, N.
    pub force_world_n: Vector3<f64>,
    /// Contact moment on the sensor, sensor frame, N·mm (tool weight removed).
    pub moment_sensor_nmm: Vector3<f64>,
}

/// The contact force from a sensor-frame wrench (N, N·mm) and the tool
/// orientation `tool_rotation` (world, from forward kinematics); see the module docs.
#[inline]
pub fn contact_force(
    force_sensor_n: &Vector3<f64>,
    moment_sensor_nmm: &Vector3<f64>,
    tool_rotation: &Matrix3<f64>,
    mount: &SensorMount,
    gravity: &ToolGravity,
) -> ContactForce {
    let r_ws = tool_rotation * mount.sensor_in_tool.matrix();
    let sign = mount.sign();
    // The contact's load on the sensor, in sensor axes: the reading without tare and
    // tool weight, turned to the load-on-sensor convention.
    let (weight_f, weight_m) = mount.weight_reading(gravity, &r_ws);
    let load_s = (force_sensor_n - mount.tare_force_n - weight_f) * sign;
    let moment_s = (moment_sensor_nmm - mount.tare_moment_nmm - weight_m) * sign;
    ContactForce {
        force_world_n: -(r_ws * load_s),
        moment_sensor_nmm: moment_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_3_5_gives_the_thesis_setpoints() {
        // Protects Eq. 3.5 and its signs: 10 N at 30° is +5, 0, −8.66 N.
        let s = ForceSetpoint::thesis().world();
        assert!((s.x - 5.0).abs() < 1e-12);
        assert_eq!(s.y, 0.0);
        assert!((s.z + 8.660_254_037_844_386).abs() < 1e-12);
        let s45 = ForceSetpoint::Normal {
            normal_force_n: 10.0,
            contact_angle_rad: 45f64.to_radians(),
        }
        .world();
        let typed = Vector3::new(5.0, 0.0, -8.7);
        assert_eq!(ForceSetpoint::World(typed).world(), typed);
        assert!((s45.x - 7.0710678).abs() < 1e-6 && (s45.z + 7.0710678).abs() < 1e-6);
    }

    #[test]
    fn the_tool_weight_alone_reads_as_no_contact_in_any_orientation() {
        // Protects gravity compensation: a hanging 0.9 kg tool gives f = 0 and no moment.
        let g = ToolGravity {
            mass_kg: 0.9,
            com_mm: Vector3::new(5.0, -3.0, 60.0),
        };
        let mount = SensorMount::default();
        for (yaw, pitch, roll) in [(0.0, 0.0, 0.0), (0.3, -0.5, 2.0), (1.0, 1.2, -0.4)] {
            let r = *Rotation3::from_euler_angles(roll, pitch, yaw).matrix();
            let weight_s = r.transpose() * Vector3::new(0.0, 0.0, -0.9 * GRAVITY_M_S2);
            let moment = g.com_mm.cross(&weight_s);
            let c = contact_force(&weight_s, &moment, &r, &mount, &g);
            assert!(c.force_world_n.norm() < 1e-12, "{}", c.force_world_n);
            assert!(c.moment_sensor_nmm.norm() < 1e-10);
        }
    }

    #[test]
    fn a_reading_equal_to_the_tare_is_no_force() {
        // Protects the offset reset: whatever the sensor read when it was zeroed reads
        // as f = 0 afterwards, and a change from it shows in full.
        let r = *Rotation3::from_euler_angles(0.2, -0.4, 1.1).matrix();
        let mount = SensorMount {
            tare_force_n: Vector3::new(1.0, -2.0, 7.0),
            tare_moment_nmm: Vector3::new(30.0, 0.0, -5.0),
            ..SensorMount::default()
        };
        let c = contact_force(
            &mount.tare_force_n,
            &mount.tare_moment_nmm,
            &r,
            &mount,
            &ToolGravity::NONE,
        );
        assert_eq!(c.force_world_n.norm(), 0.0);
        assert_eq!(c.moment_sensor_nmm.norm(), 0.0);
        let push = Vector3::new(0.0, 0.0, 3.0);
        let c = contact_force(
            &(mount.tare_force_n + push),
            &mount.tare_moment_nmm,
            &r,
            &mount,
            &ToolGravity::NONE,
        );
        assert!((c.force_world_n + r * push).norm() < 1e-12);
        let bad = SensorMount {
            tare_force_n: Vector3::new(f64::NAN, 0.0, 0.0),
            ..SensorMount::default()
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn pushing_down_reads_negative_fz() {
        // Protects the sign convention: the bowl pushing the tool up by 8.66 N (tool
        // pressing down) is f_z = −8.66 N, whatever way the sensor axes point.
        let r = *Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0).matrix();
        let push_on_tool_world = Vector3::new(0.0, 0.0, 8.66);
        // The sensor reads the load the tool puts on it = the bowl's push on the tool.
        let reading = r.transpose() * push_on_tool_world;
        let c = contact_force(
            &reading,
            &Vector3::zeros(),
            &r,
            &SensorMount::default(),
            &ToolGravity::NONE,
        );
        assert!((c.force_world_n - Vector3::new(0.0, 0.0, -8.66)).norm() < 1e-12);
        let flipped = SensorMount {
            reading: SensorReading::LoadOnTool,
            ..SensorMount::default()
        };
        let c = contact_force(
            &(-reading),
            &Vector3::zeros(),
            &r,
            &flipped,
            &ToolGravity::NONE,
        );
        assert!((c.force_world_n.z + 8.66).abs() < 1e-12);
    }
}
