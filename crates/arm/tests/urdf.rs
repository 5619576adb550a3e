//! URDF export round trip through `urdf-rs` (issue 3): the document parses, and its
//! kinematics and inertials are ours.

use arm::dynamics::DynamicModel;
use arm::kinematics::{chain_frames, forward_kinematics};
use arm::model::{JointVector, SerialArm};
use arm::pose::WorldCoordinates;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

fn origin(p: &urdf_rs::Pose) -> Isometry3<f64> {
    // URDF rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll), fixed axes.
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// World poses (m) of every link reached from `world`, joints at `q` in document order
/// of the revolute joints.
fn urdf_fk(
    robot: &urdf_rs::Robot,
    q: &JointVector,
) -> std::collections::HashMap<String, Isometry3<f64>> {
    let mut poses = std::collections::HashMap::new();
    poses.insert("world".to_string(), Isometry3::identity());
    let revolute: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
        .map(|j| j.name.as_str())
        .collect();
    // Joints are listed parent before child, so one pass suffices.
    for j in &robot.joints {
        let parent = poses[&j.parent.link];
        let mut t = parent * origin(&j.origin);
        if let Some(k) = revolute.iter().position(|n| *n == j.name) {
            let axis = nalgebra::Unit::new_normalize(Vector3::new(
                j.axis.xyz[0],
                j.axis.xyz[1],
                j.axis.xyz[2],
            ));
            t *= UnitQuaternion::from_axis_angle(&axis, q[k]);
        }
        poses.insert(j.child.link.clone(), t);
    }
    poses
}

#[test]
fn urdf_round_trip_reproduces_our_kinematics_and_inertials() {
    // Protects the export: urdf-rs reads it; with user joint angles its tool and link
    // frames are our forward kinematics (offsets δ folded into the joint origins), and its
    // inertials, limits and friction are the model's.
    let arm = SerialArm::crs_a465()
        .with_base(WorldCoordinates::from_array([100.0, -50.0, 20.0, 0.3, 0.1, -0.2]).to_pose())
        .with_tool(WorldCoordinates::from_array([0.0, 0.0, 120.0, 0.0, 0.5, 0.0]).to_pose());
    let model = DynamicModel::crs_a465();
    let text = arm::urdf::to_urdf(&arm, &model).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(
        robot
            .joints
            .iter()
            .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
            .count(),
        6
    );
    let mut rng = arm::dynamics::identification::SplitMix64::new(3);
    for _ in 0..50 {
        let q = JointVector::from_fn(|j, _| {
            rng.uniform(arm.limits()[j].min_rad, arm.limits()[j].max_rad)
        });
        let poses = urdf_fk(&robot, &q);
        let ours = forward_kinematics(&arm, &q);
        let theirs = poses["tool"];
        assert!((theirs.translation.vector * 1e3 - ours.translation.vector).norm() < 1e-9);
        assert!(theirs.rotation.angle_to(&ours.rotation) < 1e-9);
        let frames = chain_frames(&arm, &q);
        for i in 0..6 {
            let p = poses[&format!("link{}", i + 1)];
            let m: Matrix3<f64> = *p.rotation.to_rotation_matrix().matrix();
            assert!((m - frames.joints[i].rotation).abs().max() < 1e-9);
            assert!((p.translation.vector * 1e3 - frames.joints[i].translation).norm() < 1e-9);
        }
    }
    for i in 0..6 {
        let link = robot
            .links
            .iter()
            .find(|l| l.name == format!("link{}", i + 1))
            .unwrap();
        let ours = &model.links[i];
        assert_eq!(link.inertial.mass.value, ours.mass_kg);
        for k in 0..3 {
            assert!((link.inertial.origin.xyz[k] * 1e3 - ours.com_mm[k]).abs() < 1e-9);
        }
        let it = &link.inertial.inertia;
        let i3 = &ours.inertia_kg_m2;
        assert_eq!(
            [it.ixx, it.iyy, it.izz, it.ixy, it.ixz, it.iyz],
            [
                i3[(0, 0)],
                i3[(1, 1)],
                i3[(2, 2)],
                i3[(0, 1)],
                i3[(0, 2)],
                i3[(1, 2)]
            ]
        );
        let joint = robot
            .joints
            .iter()
            .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
            .nth(i)
            .unwrap();
        assert_eq!(joint.limit.lower, arm.limits()[i].min_rad);
        assert_eq!(joint.limit.upper, arm.limits()[i].max_rad);
        assert_eq!(
            joint.dynamics.as_ref().unwrap().friction,
            model.joints[i].coulomb_nm
        );
    }
    let payload = robot.links.iter().find(|l| l.name == "payload").unwrap();
    assert_eq!(payload.inertial.mass.value, model.payload.mass_kg);
}
