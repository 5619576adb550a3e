//! The CRS A465's assumed inertial preset and its default tool.
//!
//! **Every number here is an assumption.** CRS publishes the arm's total weight (31 kg)
//! and payload rating (2 kg) (thesis §3.1.1) but no link masses, centres of mass,
//! inertias, friction or amplifier gains; the thesis's Appendix B is not reliable. The
//! values below are chosen to be plausible for the arm's geometry and are written so that
//! each can be traced: masses split the 31 kg by where the arm's bulk and motors sit,
//! inertias are solid cylinders and boxes of the visible dimensions. Replace them with
//! identified ones ([`crate::dynamics::identification`]) or a TOML file
//! ([`crate::dynamics::dynamic_model_from_toml`]).
//!
//! Frames (Craig DH, kinematic angles; A465 DH of DESIGN §4): frame 1 sits at the shoulder
//! with z up; frame 2 at the shoulder with x along the upper arm; frame 3 at the elbow,
//! the forearm along +y₃; frames 4–6 at the wrist centre, z₄ along the forearm, z₆ along the
//! tool-roll axis with the flange 76.2 mm out along it. The flange frame's x axis is z₆.

use nalgebra::Vector3;

use crate::dynamics::inertia::{Axis, LinkInertia};
use crate::dynamics::{DynamicModel, JointDrive, STANDARD_GRAVITY};

/// Mass of the A465's fixed base (not part of the dynamics; kept so the 31 kg total is
/// visible), kg. Assumption: the base casting with the waist motor and gear.
pub const A465_FIXED_BASE_KG: f64 = 8.0;

/// The datasheet's total arm weight, kg (thesis §3.1.1).
pub const A465_TOTAL_KG: f64 = 31.0;

/// The datasheet's nominal payload, kg (thesis §3.1.1).
pub const A465_PAYLOAD_RATING_KG: f64 = 2.0;

/// The six moving links of the A465 (assumed; module docs). 23.0 kg in all.
pub fn a465_links() -> [LinkInertia; 6] {
    let v = Vector3::new;
    [
        // Link 1, turret: the column from the base top up to the shoulder, carrying the
        // shoulder motor and gear. 8.0 kg, a solid cylinder r = 90 mm, 250 mm tall, whose
        // centre lies 90 mm below the shoulder (frame 1's origin).
        LinkInertia::solid_cylinder(8.0, 90.0, 250.0, Axis::Z, v(0.0, 0.0, -90.0)),
        // Link 2, upper arm: 304.8 mm from shoulder to elbow along x₂, with the elbow
        // motor near the shoulder end, so the centre of mass sits at 140 mm rather than
        // half-way. 6.0 kg, a 380 × 110 × 130 mm box.
        LinkInertia::solid_box(6.0, v(380.0, 110.0, 130.0), v(140.0, 0.0, 0.0)),
        // Link 3, elbow housing and forearm up to the wrist-roll bearing, carrying the
        // three wrist motors close to the elbow: 5.2 kg, a cylinder r = 60 mm, 300 mm long
        // along y₃ (the forearm), centre 110 mm out and 15 mm off-axis for the housing.
        LinkInertia::solid_cylinder(5.2, 60.0, 300.0, Axis::Y, v(15.0, 110.0, 0.0)),
        // Link 4, the rolling distal forearm tube ending at the wrist: 2.2 kg, a cylinder
        // r = 45 mm, 200 mm long along z₄, centred 100 mm back from the wrist centre.
        LinkInertia::solid_cylinder(2.2, 45.0, 200.0, Axis::Z, v(0.0, 0.0, -100.0)),
        // Link 5, wrist-pitch housing: 1.2 kg, a 70 × 80 × 70 mm box centred 20 mm
        // towards the flange (z₆ = +y₅).
        LinkInertia::solid_box(1.2, v(70.0, 80.0, 70.0), v(0.0, 20.0, 0.0)),
        // Link 6, tool-roll shaft and flange plate: 0.4 kg, a cylinder r = 35 mm, 40 mm
        // long along z₆, centred 60 mm out (the flange face is at 76.2 mm).
        LinkInertia::solid_cylinder(0.4, 35.0, 40.0, Axis::Z, v(0.0, 0.0, 60.0)),
    ]
}

/// The joint drives of the A465 (assumed): small DC servo motors behind 100:1 harmonic
/// drives, driven by the C500C amplifiers from ±10 V commands.
///
/// - Rotor inertia (motor rotor plus wave generator, motor side): 1.2·10⁻⁵ kg·m² for the
///   larger motors of joints 1–3, 3·10⁻⁶ kg·m² for the wrist motors; through the 100:1
///   gears that is 0.12 and 0.03 kg·m² at the joint.
/// - Friction, joint side: harmonic drives have notable Coulomb friction; 3.0, 3.5, 2.5 N·m
///   on joints 1–3 and 0.8, 0.8, 0.5 N·m on the wrist; viscous 2.0, 2.0, 1.5, 0.4, 0.4,
///   0.3 N·m·s/rad.
/// - Gain K: 0.08 N·m/V (joints 1–3) and 0.02 N·m/V (wrist), so that 10 V gives 80 N·m and
///   20 N·m at the joints, above the roughly 50 N·m that gravity needs at the shoulder with
///   the arm stretched out and the tool on.
pub fn a465_drives() -> [JointDrive; 6] {
    let drive = |rotor, viscous, coulomb, k| JointDrive {
        rotor_inertia_kg_m2: rotor,
        viscous_nm_s_per_rad: viscous,
        coulomb_nm: coulomb,
        torque_per_volt_nm_per_v: k,
        voltage_limit_v: 10.0,
    };
    [
        drive(1.2e-5, 2.0, 3.0, 0.08),
        drive(1.2e-5, 2.0, 3.5, 0.08),
        drive(1.2e-5, 1.5, 2.5, 0.08),
        drive(3.0e-6, 0.4, 0.8, 0.02),
        drive(3.0e-6, 0.4, 0.8, 0.02),
        drive(3.0e-6, 0.3, 0.5, 0.02),
    ]
}

/// The thesis's sanding tool as one rigid body in the flange frame (x along the tool-roll
/// axis, away from the wrist): 1.03 kg, within the 2 kg rating.
///
/// - JR3 force sensor: 0.28 kg (its datasheet mass), a disc of 75 mm diameter and 30 mm
///   thickness (assumed size) against the flange, centre 15 mm out.
/// - Adapter plate between sensor and sander: assumed 0.15 kg aluminium disc, 75 mm
///   diameter, 10 mm thick, centre 35 mm out.
/// - 3M 3-inch pneumatic orbital sander: about 0.6 kg, its body taken as a
///   150 × 70 × 90 mm box whose centre is 115 mm out.
pub fn sanding_tool_payload() -> LinkInertia {
    let v = Vector3::new;
    let sensor = LinkInertia::solid_cylinder(0.28, 37.5, 30.0, Axis::X, v(15.0, 0.0, 0.0));
    let adapter = LinkInertia::solid_cylinder(0.15, 37.5, 10.0, Axis::X, v(35.0, 0.0, 0.0));
    let sander = LinkInertia::solid_box(0.6, v(150.0, 70.0, 90.0), v(115.0, 0.0, 0.0));
    sensor.combined(&adapter).combined(&sander)
}

impl DynamicModel {
    /// The CRS A465 with the assumed inertial preset ([`a465_links`], [`a465_drives`]) and
    /// the sanding tool on the flange ([`sanding_tool_payload`]); standard gravity.
    pub fn crs_a465() -> Self {
        Self {
            links: a465_links(),
            joints: a465_drives(),
            payload: sanding_tool_payload(),
            gravity_m_s2: STANDARD_GRAVITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_masses_add_up_to_the_datasheet() {
        // Protects the documented split: 8 kg base + 23 kg moving = 31 kg (datasheet), and
        // the tool (1.03 kg) within the 2 kg payload rating.
        let m = DynamicModel::crs_a465();
        let links: f64 = m.links.iter().map(|l| l.mass_kg).sum();
        assert!((links + A465_FIXED_BASE_KG - A465_TOTAL_KG).abs() < 1e-12);
        assert!((m.payload.mass_kg - 1.03).abs() < 1e-12);
        assert!(m.payload.mass_kg < A465_PAYLOAD_RATING_KG);
        m.validate().unwrap();
    }
}
