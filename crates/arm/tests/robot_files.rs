//! Arms from TOML files: the A465 file equals the preset, other arms are
//! describable, and bad files are rejected with the line and value.

use arm::ik::joint_distance_squared;
use arm::motor::{joints_from_pulses, motor_pulses};
use arm::numeric_ik::{NumericIkOptions, solve_numeric};
use arm::robot_file::{arm_from_toml, arm_to_toml};
use arm::{AnalyticIk, JointVector, SerialArm, Stance, WorldCoordinates, forward_kinematics};
use proptest::prelude::*;

const A465_FILE: &str = include_str!("../../../robots/a465.toml");
const UR5E_FILE: &str = include_str!("../../../robots/ur5e.toml");

fn same_fk(a: &SerialArm, b: &SerialArm, q: &JointVector) -> bool {
    let (pa, pb) = (forward_kinematics(a, q), forward_kinematics(b, q));
    (pa.translation.vector - pb.translation.vector).norm() < 1e-9
        && pa.rotation.angle_to(&pb.rotation) < 1e-12
}

proptest! {
    #[test]
    fn a465_file_gives_the_preset_fk(q in proptest::array::uniform6(-3.0..3.0f64)) {
        // Protects the generic DH chain from TOML: the A465 file matches the preset.
        let from_file = arm_from_toml(A465_FILE).unwrap();
        let preset = SerialArm::crs_a465();
        prop_assert!(same_fk(&from_file, &preset, &JointVector::from(q)));
    }

    #[test]
    fn written_toml_reads_back_to_the_same_arm(q in proptest::array::uniform6(-3.0..3.0f64)) {
        // Protects the writer: arm → TOML → arm keeps FK, limits and transmission.
        let tool = WorldCoordinates::from_array([1.0, 2.0, 120.0, 0.1, -0.2, 0.3]).to_pose();
        let preset = SerialArm::crs_a465().with_tool(tool);
        let back = arm_from_toml(&arm_to_toml(&preset)).unwrap();
        let q = JointVector::from(q);
        prop_assert!(same_fk(&preset, &back, &q));
        prop_assert_eq!(preset.limits(), back.limits());
        prop_assert_eq!(motor_pulses(&preset, &q), motor_pulses(&back, &q));
    }

    #[test]
    fn pulses_round_trip_exactly(p in proptest::array::uniform6(-2_000_000i64..2_000_000)) {
        // Protects motor ⇄ joint: pulses → joints → pulses is the identity, coupling included.
        let arm = SerialArm::crs_a465();
        let q = joints_from_pulses(&arm, &p);
        prop_assert_eq!(motor_pulses(&arm, &q).unwrap(), p);
    }

    #[test]
    fn joints_round_trip_within_half_a_pulse(q in proptest::array::uniform6(-3.0..3.0f64)) {
        // Protects joint → pulses → joint: the error is at most half a pulse per joint.
        let arm = SerialArm::crs_a465();
        let q = JointVector::from(q);
        let back = joints_from_pulses(&arm, &motor_pulses(&arm, &q).unwrap());
        let per_rad = arm.transmission().pulses_per_rad();
        for i in 0..6 {
            // Joint 3's error also carries joint 2's (1/100 of it).
            let bound = 0.5 / per_rad[i].abs() + if i == 2 { 0.5 / per_rad[1].abs() / 100.0 } else { 0.0 } + 1e-12;
            prop_assert!((back[i] - q[i]).abs() <= bound, "joint {}", i + 1);
        }
    }
}

#[test]
fn pulse_counts_match_the_design_numbers() {
    // Protects DESIGN §4: 15915.494 pulses per rad on joint 1; motor 3 turns with joint 2.
    let arm = SerialArm::crs_a465();
    let per_rad = arm.transmission().pulses_per_rad();
    assert!((per_rad[0] - 15915.494).abs() < 1e-3);
    let p = motor_pulses(&arm, &JointVector::from([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])).unwrap();
    assert_eq!(p, [15915, 0, 0, 0, 0, 0]);
    // j2 = 1 rad, j3 = 0: motor 3 = (0 + 1/(−100)) · (1000·(−100)/2π) = 159.15 → 159.
    let p = motor_pulses(&arm, &JointVector::from([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])).unwrap();
    assert_eq!(p, [0, 15915, 159, 0, 0, 0]);
    // Nearest pulse on both sides of zero (f64::round rounds halves away from zero).
    let (q4, q5) = (0.6 / per_rad[3], -1.4 / per_rad[4]);
    let p = motor_pulses(&arm, &JointVector::from([0.0, 0.0, 0.0, q4, q5, 0.0])).unwrap();
    assert_eq!((p[3], p[4]), (1, -1));
    let bad = motor_pulses(
        &arm,
        &JointVector::from([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]),
    );
    assert_eq!(bad.unwrap_err().joint, 2);
}

#[test]
fn ur5e_zero_pose_matches_its_published_geometry() {
    // Protects describing another arm: at zero the UR5e flange sits at
    // (a2 + a3, −(d4 + d6), d1 − d5) = (−817.2, −232.9, 62.8) mm.
    let ur = arm_from_toml(UR5E_FILE).unwrap();
    let p = forward_kinematics(&ur, &JointVector::zeros())
        .translation
        .vector;
    assert!(
        (p - nalgebra::Vector3::new(-817.2, -232.9, 62.8)).norm() < 1e-9,
        "{p}"
    );
    assert!(AnalyticIk::new(&ur).is_err(), "the UR5e is not A465-shaped");
}

#[test]
fn numeric_ik_solves_the_ur5e_and_agrees_with_the_closed_form_on_the_a465() {
    // Protects the damped-least-squares solver: it converges from a nearby seed and,
    // on the A465, lands on the closed-form solution of the same branch.
    let ur = arm_from_toml(UR5E_FILE).unwrap();
    let q = JointVector::from([0.4, -1.1, 1.3, -0.9, 1.2, 0.3]);
    let target = forward_kinematics(&ur, &q);
    let seed = q + JointVector::repeat(0.15);
    let s = solve_numeric(&ur, &target, &seed, &NumericIkOptions::default()).unwrap();
    let back = forward_kinematics(&ur, &s.joints_rad);
    assert!((back.translation.vector - target.translation.vector).norm() < 1e-6);
    assert!(back.rotation.angle_to(&target.rotation) < 1e-8);

    let a465 = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&a465).unwrap();
    let q = JointVector::from([0.3, 0.4, -1.0, 0.5, 0.7, -0.3]);
    let target = forward_kinematics(&a465, &q);
    let numeric = solve_numeric(&a465, &target, &(q * 0.9), &NumericIkOptions::default()).unwrap();
    let closed = ik.solve(&a465, &target, Stance::FREE, &q).unwrap();
    assert!(joint_distance_squared(&numeric.joints_rad, &closed.joints_rad) < 1e-14);
}

#[test]
fn numeric_ik_reports_an_unreachable_target() {
    // Protects the failure path: no convergence is an error with the remaining error, not a wrong answer.
    let arm = SerialArm::crs_a465();
    let far = WorldCoordinates::from_array([2000.0, 0.0, 500.0, 0.0, 0.0, 0.0]).to_pose();
    let e = solve_numeric(
        &arm,
        &far,
        arm.ready_position(),
        &NumericIkOptions::default(),
    );
    assert!(e.unwrap_err().to_string().contains("no convergence"));
}

#[test]
fn bad_files_name_the_line_and_the_value() {
    // Protects the file boundary: unknown keys, wrong joint counts and bad values say where.
    let unknown = A465_FILE.replacen("a_mm = 304.8", "a_mm = 304.8\nlength = 3", 1);
    let e = arm_from_toml(&unknown).unwrap_err();
    let line = unknown
        .lines()
        .position(|l| l.starts_with("length"))
        .unwrap()
        + 1;
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains("unknown field `length`"), "{e}");

    let bad_limit = A465_FILE.replacen("max_rad = 2.007", "max_rad = -2.5", 1);
    let e = arm_from_toml(&bad_limit).unwrap_err();
    let line = bad_limit
        .lines()
        .position(|l| l == "max_rad = -2.5")
        .unwrap()
        + 1;
    assert_eq!(e.line, line);
    assert!(e.to_string().contains("max_rad of joint 3 is -2.5"), "{e}");

    let five = A465_FILE.rsplit_once("[[joint]]").unwrap().0;
    let e = arm_from_toml(five).unwrap_err();
    assert!(e.message.contains("found 5 [[joint]] tables"), "{e}");

    let nan = A465_FILE.replacen("d_mm = 330.2", "d_mm = nan", 1);
    assert!(
        arm_from_toml(&nan)
            .unwrap_err()
            .to_string()
            .contains("d_mm of joint 4 is NaN")
    );

    let typo = A465_FILE.replacen("gear_ratio = 100.0", "gear_ratio = \"x\"", 1);
    assert!(arm_from_toml(&typo).is_err());
}
