//! Helpers shared by the integration tests: scenes, poses, IK, gravity compensation.
#![allow(dead_code)]

use arm::model::JointVector;
use arm::{AnalyticIk, Pose, Stance};
use cell::sander::SanderModel;
use cell::{BowlDimensions, BowlSurface, TrueBowl, WoodProperties};
use hw::{ForceSensor, Robot};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use sim::{BowlSource, SimCell, SimConfig, ToolConfig};

/// Chuck face centre of the test scenes, world, mm.
pub const CHUCK: [f64; 3] = [480.0, 0.0, 0.0];

/// The thesis cell with the chuck at [`CHUCK`].
pub fn thesis(seed: u64) -> SimConfig {
    SimConfig::thesis(seed, Vector3::from(CHUCK))
}

/// A perfect bowl with a 160 mm flat (wider than the pad) and uniform wood, on the chuck.
pub fn perfect_bowl_config(seed: u64, sander: SanderModel) -> SimConfig {
    let mut c = thesis(seed);
    let dims = BowlDimensions::new(370.0, 148.0, 160.0).unwrap();
    let chuck = Pose::translation(CHUCK[0], CHUCK[1], CHUCK[2]);
    let bowl = TrueBowl::perfect(dims, chuck, 10.0, WoodProperties::MEAN).unwrap();
    c.workpiece.as_mut().unwrap().bowl = BowlSource::Given(Box::new(bowl));
    c.tool = ToolConfig::sander(sander);
    c
}

/// The tool pose with the pad face `height_mm` above the bowl's bottom centre (negative:
/// pressed into it), pad pointing straight down (tool z = −world z).
pub fn above_bottom(bowl: &TrueBowl, height_mm: f64) -> Pose {
    let w = bowl.world_from_bowl();
    let bottom = w * nalgebra::Point3::origin();
    let down = Rotation3::from_matrix_unchecked(Matrix3::new(
        1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0,
    ));
    Isometry3::from_parts(
        Translation3::new(bottom.x, bottom.y, bottom.z + height_mm),
        UnitQuaternion::from_rotation_matrix(&down),
    )
}

/// User joints for a tool pose (closed-form IK nearest to the ready position).
pub fn joints_for(cell: &SimCell, pose: &Pose) -> JointVector {
    let arm = cell.arm();
    let ik = AnalyticIk::new(arm).unwrap();
    ik.solve(arm, pose, Stance::FREE, arm.ready_position())
        .unwrap()
        .joints_rad
}

/// A cell built from `config` that starts holding `joints`.
pub fn cell_at(mut config: SimConfig, joints: JointVector) -> SimCell {
    config.initial_joints = joints;
    SimCell::new(&config).unwrap()
}

/// The encoder reading as user joint angles, rad.
pub fn encoder_joints(cell: &mut SimCell) -> JointVector {
    let r = cell.read_encoders().unwrap();
    arm::motor::joints_from_pulses(cell.arm(), &r.pulses)
}

/// The sensor reading in newtons (sensor frame) with the tool's weight removed, then
/// turned into the world frame: the force the tool applies to the workpiece (DESIGN §3).
pub fn force_on_workpiece_world(cell: &mut SimCell) -> Vector3<f64> {
    let (_, w) = cell.read_wrench().unwrap();
    let r = cell.sensor_rotation();
    let m = cell.sensor_model().tool().mass;
    // At rest the sensor holds the tool up with m·g (world +z), sensor frame rᵀ(m g ẑ).
    let weight_in_sensor = r.transpose() * Vector3::new(0.0, 0.0, m * 9.81);
    r * (w.force - weight_in_sensor)
}
