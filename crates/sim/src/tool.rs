//! The tool on the flange: what touches the bowl, where the force sensor sits, and the
//! mass of the parts above and below the sensor's gauge (a model).
//!
//! Frames: the flange frame of the A465 has x along the tool-roll axis, away from the
//! wrist (DESIGN §4). The *tool frame* — the arm's tool point — is the contact tool's
//! reference of the `cell` crate: the pad centre on the pad face for the sander, the
//! ball centre for the BTU, with z along the tool axis towards the work. The *sensor
//! frame* has its origin on the JR3's tool-side face and z along the tool axis too.
//! Lengths mm, masses kg, inertias kg·m² (as [`arm::dynamics::LinkInertia`]).

use std::f64::consts::FRAC_PI_2;

use arm::Pose;
use arm::dynamics::{Axis, LinkInertia};
use cell::btu::BtuModel;
use cell::sander::SanderModel;
use cell::sensor::ToolInertia;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Which contact tool is mounted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactTool {
    /// The 3" pneumatic orbital sander (compliant pad, orbit).
    Sander(SanderModel),
    /// The ball transfer unit.
    Btu(BtuModel),
}

/// The mounted tool: contact model, frames and mass properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolConfig {
    /// The contact model.
    pub contact: ContactTool,
    /// Tool frame in the flange frame, mm.
    pub tool_from_flange: Pose,
    /// Sensor frame in the flange frame, mm.
    pub sensor_from_flange: Pose,
    /// Rigid parts between flange and gauge (the sensor's mounting half), flange frame.
    pub above_sensor: LinkInertia,
    /// Parts below the gauge (what the sensor weighs), flange frame.
    pub below_sensor: LinkInertia,
}

/// A frame on the tool axis `along_mm` out from the flange with z along the axis
/// (flange x): rotation `Ry(π/2)` maps z to the flange's x.
pub fn on_tool_axis(along_mm: f64) -> Pose {
    Isometry3::from_parts(
        Translation3::new(along_mm, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
    )
}

impl ToolConfig {
    /// The thesis's sanding tool, with the masses of the `arm` preset's payload
    /// ([`arm::dynamics::preset::sanding_tool_payload`]): JR3 (0.28 kg, 30 mm thick,
    /// taken as the flange-side part), adapter plate (0.15 kg) and sander body (0.6 kg,
    /// 150 mm long) below the gauge, pad face 190 mm out from the flange; sensor frame
    /// on the JR3's tool-side face, 30 mm out.
    pub fn sander(model: SanderModel) -> Self {
        let v = Vector3::new;
        let sensor = LinkInertia::solid_cylinder(0.28, 37.5, 30.0, Axis::X, v(15.0, 0.0, 0.0));
        let adapter = LinkInertia::solid_cylinder(0.15, 37.5, 10.0, Axis::X, v(35.0, 0.0, 0.0));
        let body = LinkInertia::solid_box(0.6, v(150.0, 70.0, 90.0), v(115.0, 0.0, 0.0));
        Self {
            contact: ContactTool::Sander(model),
            tool_from_flange: on_tool_axis(190.0),
            sensor_from_flange: on_tool_axis(30.0),
            above_sensor: sensor,
            below_sensor: adapter.combined(&body),
        }
    }

    /// The ball transfer unit in the sander's place (thesis §5.1.4): the same sensor
    /// and adapter, a 0.25 kg BTU housing (assumed: Ø50 × 60 mm steel body) and the
    /// ball's centre 112.7 mm out from the flange (housing face at 100 mm, 1" ball).
    pub fn btu(model: BtuModel) -> Self {
        let v = Vector3::new;
        let sensor = LinkInertia::solid_cylinder(0.28, 37.5, 30.0, Axis::X, v(15.0, 0.0, 0.0));
        let adapter = LinkInertia::solid_cylinder(0.15, 37.5, 10.0, Axis::X, v(35.0, 0.0, 0.0));
        let housing = LinkInertia::solid_cylinder(0.25, 25.0, 60.0, Axis::X, v(70.0, 0.0, 0.0));
        Self {
            contact: ContactTool::Btu(model),
            tool_from_flange: on_tool_axis(100.0 + model.ball_radius),
            sensor_from_flange: on_tool_axis(30.0),
            above_sensor: sensor,
            below_sensor: adapter.combined(&housing),
        }
    }

    /// Everything on the flange as one body (the dynamics' payload), flange frame.
    pub fn payload(&self) -> LinkInertia {
        self.above_sensor.combined(&self.below_sensor)
    }

    /// The parts below the gauge in the sensor frame, in the units of the `cell` sensor
    /// model (COM mm, inertia kg·mm² about the COM).
    pub fn sensed_tool(&self) -> ToolInertia {
        let b = &self.below_sensor;
        let s = &self.sensor_from_flange;
        let r = s.rotation.to_rotation_matrix();
        let com = s.inverse_transform_point(&b.com_mm.into()).coords;
        let inertia = r.matrix().transpose() * b.inertia_kg_m2 * r.matrix() * 1e6;
        ToolInertia {
            mass: b.mass_kg,
            com,
            inertia: 0.5 * (inertia + inertia.transpose()),
        }
    }
}
