//! Kinematics of the A465 against independent truth: the thesis's closed form,
//! finite differences, round trips, and the singular cases of DESIGN §4.

use std::f64::consts::{FRAC_PI_2, PI};

use arm::ik::{REACH_TOLERANCE_MM, joint_distance_squared, wrist_centre};
use arm::kinematics::{chain_frames, jacobian, singularity_measure};
use arm::model::wrap_angle;
use arm::pose::rotation_log;
use arm::{
    AnalyticIk, Elbow, IkError, JointVector, Label, Pose, Reach, SerialArm, Stance,
    WorldCoordinates, Wrist, forward_kinematics,
};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

const A2: f64 = 304.8;
const D4: f64 = 330.2;

fn a465() -> (SerialArm, AnalyticIk) {
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).unwrap();
    (arm, ik)
}

/// Thesis Eq. 4.8–4.10: slide s, approach a and position p of the wrist frame in
/// the shoulder frame, kinematic angles; n = s × a.
fn closed_form_wrist(theta: &JointVector) -> (Matrix3<f64>, Vector3<f64>) {
    let (s1, c1) = theta[0].sin_cos();
    let c2 = theta[1].cos();
    let s2 = theta[1].sin();
    let (s4, c4) = theta[3].sin_cos();
    let (s5, c5) = theta[4].sin_cos();
    let (s6, c6) = theta[5].sin_cos();
    let (s23, c23) = (theta[1] + theta[2]).sin_cos();
    let p = Vector3::new(
        c1 * (-D4 * s23 + A2 * c2),
        s1 * (-D4 * s23 + A2 * c2),
        D4 * c23 + A2 * s2,
    );
    let s = Vector3::new(
        c1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) - s1 * (-s4 * c5 * s6 + c4 * c6),
        s1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) + c1 * (-s4 * c5 * s6 + c4 * c6),
        -s23 * (c4 * c5 * s6 + s4 * c6) - c23 * s5 * s6,
    );
    let a = Vector3::new(
        -c1 * (c23 * c4 * s5 + s23 * c5) + s1 * (s4 * s5),
        -s1 * (c23 * c4 * s5 + s23 * c5) - c1 * (s4 * s5),
        -s23 * c4 * s5 + c23 * c5,
    );
    (Matrix3::from_columns(&[s.cross(&a), s, a]), p)
}

fn pose_gap(a: &Pose, b: &Pose) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    (dp, dr)
}

fn joints_within_limits() -> impl Strategy<Value = JointVector> {
    let arm = SerialArm::crs_a465();
    let l = *arm.limits();
    (
        l[0].min_rad..l[0].max_rad,
        l[1].min_rad..l[1].max_rad,
        l[2].min_rad..l[2].max_rad,
        l[3].min_rad..l[3].max_rad,
        l[4].min_rad..l[4].max_rad,
        l[5].min_rad..l[5].max_rad,
    )
        .prop_map(|(a, b, c, d, e, f)| JointVector::from([a, b, c, d, e, f]))
}

/// Joints away from the three singularities: the wrist (sin θ5), the shoulder
/// (wrist centre near the joint-1 axis) and the elbow (full stretch, cos θ3).
fn regular(arm: &SerialArm, q: &JointVector) -> bool {
    let theta = arm.to_kinematic(q);
    let (_, p) = closed_form_wrist(&theta);
    theta[4].sin().abs() > 0.05 && p.xy().norm() > 20.0 && theta[2].cos().abs() > 0.05
}

#[test]
fn ready_position_is_the_design_pose() {
    // Protects DESIGN §4: ready = world (406.4, 0, 635) mm, tool axes = world axes.
    let (arm, _) = a465();
    let w = WorldCoordinates::from_pose(&forward_kinematics(&arm, arm.ready_position()));
    let expected = [406.4, 0.0, 635.0, 0.0, 0.0, 0.0];
    for (got, want) in w.to_array().iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "{:?}", w);
    }
}

#[test]
fn ready_position_is_fun_and_solves_back_to_itself() {
    // Protects the label semantics at the ready pose (elbow straight up, wrist at j5 = 0).
    let (arm, ik) = a465();
    let ready = *arm.ready_position();
    let pose = forward_kinematics(&arm, &ready);
    let s = ik.solve(&arm, &pose, Stance::FREE, &ready).unwrap();
    assert_eq!(s.label.to_string(), "FUN");
    assert!(joint_distance_squared(&s.joints_rad, &ready) < 1e-20);
}

#[test]
fn shoulder_singularity_keeps_previous_joint_one() {
    // Protects DESIGN §4: a wrist centre on the joint-1 axis keeps the previous joint 1.
    let (arm, ik) = a465();
    // θ2 + θ3 chosen so that −D4 s23 + A2 c2 = 0 puts the wrist centre on the axis.
    let theta2 = 0.3_f64;
    let s23 = A2 * theta2.cos() / D4;
    let theta3 = s23.asin() - theta2;
    let kin = JointVector::from([0.7, theta2, theta3, 0.4, 0.9, -0.2]);
    let q = arm.to_user(&kin);
    let pose = forward_kinematics(&arm, &q);
    let wc = wrist_centre(&arm, &pose);
    assert!(wc.x.abs() < 1e-9 && wc.y.abs() < 1e-9);
    for previous_j1 in [0.7, -1.2] {
        let mut previous = q;
        previous[0] = previous_j1;
        let all = ik.solve_all(&arm, &pose, &previous).unwrap();
        assert!((all[0].joints_rad[0] - previous_j1).abs() < 1e-12);
        for c in &all {
            let (dp, dr) = pose_gap(&forward_kinematics(&arm, &c.joints_rad), &pose);
            assert!(
                dp < 1e-9 && dr < 1e-9,
                "{} off by {dp} mm {dr} rad",
                c.label
            );
        }
    }
}

#[test]
fn wrist_singularity_keeps_previous_joint_four() {
    // Protects DESIGN §4: at j5 = 0, j5 is set to 0 and the previous j4 is kept.
    let (arm, ik) = a465();
    let q = JointVector::from([0.3, 0.2, -1.2, 0.8, 0.0, 0.5]);
    let pose = forward_kinematics(&arm, &q);
    for previous_j4 in [0.8, -2.0, 1.5] {
        let mut previous = q;
        previous[3] = previous_j4;
        let s = ik.solve(&arm, &pose, Stance::FREE, &previous).unwrap();
        assert_eq!(s.joints_rad[4], 0.0);
        assert!((s.joints_rad[3] - previous_j4).abs() < 1e-12, "{:?}", s);
        let (dp, dr) = pose_gap(&forward_kinematics(&arm, &s.joints_rad), &pose);
        assert!(dp < 1e-9 && dr < 1e-9);
    }
}

#[test]
fn wrist_hold_keeps_joint_four_near_the_singularity_within_its_error_bound() {
    // Protects AnalyticIk::with_wrist_hold: with |sin θ5| below the hold, θ4 stays at
    // its previous value whatever tiny pitch is asked, the wrist centre is exact, the
    // orientation within the hold (rad) and so the tool point within hold × its
    // distance from the wrist centre; above the hold the solution is exact.
    let (arm, ik) = a465();
    let hold = 1e-3;
    let ik = ik.with_wrist_hold(hold);
    for (j4, j5) in [(0.8, 2e-4), (-2.0, -5e-4), (1.5, 9e-4), (0.3, 0.02)] {
        let q = JointVector::from([0.3, 0.2, -1.2, j4, j5, 0.5]);
        let pose = forward_kinematics(&arm, &q);
        for previous_j4 in [0.0, 2.5] {
            let mut previous = q;
            previous[3] = previous_j4;
            let s = ik.solve(&arm, &pose, Stance::FREE, &previous).unwrap();
            let (dp, dr) = pose_gap(&forward_kinematics(&arm, &s.joints_rad), &pose);
            let reach = (pose.translation.vector - wrist_centre(&arm, &pose)).norm();
            assert!(dp <= hold * reach + 1e-9, "position {dp}");
            if j5.abs() < hold {
                assert!((s.joints_rad[3] - previous_j4).abs() < 1e-12, "{s:?}");
                assert!(dr <= hold, "orientation error {dr} above the hold");
            } else {
                assert!(dr < 1e-9, "exact away from the singularity: {dr}");
            }
        }
    }
}

#[test]
fn full_stretch_tolerance_is_enforced() {
    // Protects the reach rule: ≤ 0.05 mm beyond full stretch solves at full stretch,
    // 0.1 mm beyond is out of reach with the distance and range in the error.
    let (arm, ik) = a465();
    // Straight arm pointing forward and up: θ3 such that s3 = −1 (full stretch).
    let kin = JointVector::from([0.2, 0.5, -FRAC_PI_2, 0.3, 0.8, 0.1]);
    let q = arm.to_user(&kin);
    let pose = forward_kinematics(&arm, &q);
    let wc = wrist_centre(&arm, &pose);
    let shoulder = arm.shoulder().translation.vector;
    let dir = (wc - shoulder).normalize();
    let shifted = |mm: f64| {
        let mut p = pose;
        p.translation.vector += dir * mm;
        p
    };
    for beyond in [0.0, 0.02, REACH_TOLERANCE_MM] {
        let s = ik.solve(&arm, &shifted(beyond), Stance::FREE, &q).unwrap();
        let (dp, dr) = pose_gap(&forward_kinematics(&arm, &s.joints_rad), &shifted(beyond));
        assert!(dp <= beyond + 1e-9 && dr < 1e-9, "{beyond}: {dp} {dr}");
    }
    match ik.solve(&arm, &shifted(0.1), Stance::FREE, &q) {
        Err(IkError::OutOfReach {
            distance_mm,
            min_mm,
            max_mm,
        }) => {
            assert!((distance_mm - 635.1).abs() < 1e-6);
            assert!((max_mm - 635.0).abs() < 1e-9 && (min_mm - 25.4).abs() < 1e-9);
        }
        other => panic!("expected out of reach, got {other:?}"),
    }
}

#[test]
fn too_close_to_the_shoulder_is_out_of_reach() {
    // Protects the inner reach bound |D4 − A2| = 25.4 mm.
    let (arm, ik) = a465();
    // Tool axes = world axes put the wrist centre 76.2 mm behind the tool along x,
    // here 10 mm in front of the shoulder.
    let target = WorldCoordinates::from_array([86.2, 0.0, 330.2, 0.0, 0.0, 0.0]);
    let e = ik
        .solve(&arm, &target.to_pose(), Stance::FREE, arm.ready_position())
        .unwrap_err();
    assert_eq!(e.kind(), "out-of-reach");
}

#[test]
fn stance_restricts_the_choice() {
    // Protects stance selection: a fixed choice is honoured even when another branch is nearer.
    let (arm, ik) = a465();
    let q = JointVector::from([0.3, 0.4, -1.0, 0.5, 0.7, -0.3]);
    let pose = forward_kinematics(&arm, &q);
    let free = ik.solve(&arm, &pose, Stance::FREE, &q).unwrap();
    assert!(joint_distance_squared(&free.joints_rad, &q) < 1e-18);
    let flipped: Stance = format!("{}{}F", reach_char(free.label), elbow_char(free.label))
        .parse()
        .unwrap();
    let s = ik.solve(&arm, &pose, flipped, &q).unwrap();
    assert_eq!(s.label.wrist, Wrist::Flip);
    assert_eq!(s.label.reach, free.label.reach);
}

fn reach_char(l: Label) -> char {
    l.to_string().chars().next().unwrap()
}
fn elbow_char(l: Label) -> char {
    l.to_string().chars().nth(1).unwrap()
}

#[test]
fn joint_limit_errors_name_the_joints_out() {
    // Protects the joint-limits error: it names the nearest candidate's joints out of range.
    let (arm, ik) = a465();
    let ready = *arm.ready_position();
    let pose = forward_kinematics(&arm, &ready);
    // Back reach from the ready pose needs j1 = π, beyond the ±3.0 rad limit.
    let e = ik
        .solve(&arm, &pose, "B**".parse().unwrap(), &ready)
        .unwrap_err();
    assert_eq!(e.kind(), "joint-limits");
    let text = e.to_string();
    assert!(text.contains("stance B**"), "{text}");
    assert!(text.contains("joint 1 at 3.14159"), "{text}");
    assert!(text.contains("above max"), "{text}");
}

#[test]
fn non_finite_inputs_are_invalid_input() {
    // Protects boundary validation: NaN or ∞ anywhere gives a typed error, never NaN joints.
    let (arm, ik) = a465();
    let ready = *arm.ready_position();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut w = WorldCoordinates::from_array([400.0, 0.0, 600.0, 0.0, 0.0, 0.0]);
        w.y = bad;
        let e = ik
            .solve(&arm, &w.to_pose(), Stance::FREE, &ready)
            .unwrap_err();
        assert_eq!(e.kind(), "invalid-input");
        let mut previous = ready;
        previous[2] = bad;
        let pose = forward_kinematics(&arm, &ready);
        let e = ik.solve(&arm, &pose, Stance::FREE, &previous).unwrap_err();
        assert!(e.to_string().contains("previous joint 3"), "{e}");
    }
}

#[test]
fn stance_strings_parse_and_print() {
    // Protects the three-letter stance syntax and its error.
    for s in ["***", "FUN", "b*f", "*D*"] {
        let st: Stance = s.parse().unwrap();
        assert_eq!(st.to_string(), s.to_ascii_uppercase());
    }
    for bad in ["", "FU", "FUNN", "XUN", "FXN", "FUX"] {
        assert!(bad.parse::<Stance>().is_err(), "{bad}");
    }
    let order: Vec<String> = Label::ALL.iter().map(|l| l.to_string()).collect();
    assert_eq!(
        order,
        ["FUN", "FUF", "FDN", "FDF", "BUN", "BUF", "BDN", "BDF"]
    );
}

#[test]
fn singularity_measure_vanishes_at_the_wrist_singularity() {
    // Protects the nearness measure: σ_min → 0 as j5 → 0, and is comfortably positive elsewhere.
    let arm = SerialArm::crs_a465();
    let scale = arm.characteristic_length_mm();
    let at = |j5: f64| {
        let q = JointVector::from([0.1, 0.3, -1.0, 0.4, j5, 0.2]);
        singularity_measure(&jacobian(&arm, &q), scale)
    };
    assert!(at(0.0).min_singular_value < 1e-12);
    assert!(at(0.0).manipulability < 1e-12);
    assert!(at(1e-3).min_singular_value < 2e-3);
    assert!(at(0.8).min_singular_value > 0.05);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn generic_chain_equals_thesis_closed_form(q in joints_within_limits()) {
        // Protects DESIGN §4: the Craig DH chain reproduces Eq. 4.8–4.10 exactly.
        let arm = SerialArm::crs_a465();
        let frames = chain_frames(&arm, &q);
        let wrist = frames.joints[5];
        let (r, p) = closed_form_wrist(&arm.to_kinematic(&q));
        let shoulder = Vector3::new(0.0, 0.0, 330.2);
        prop_assert!((wrist.translation - shoulder - p).norm() < 1e-9);
        prop_assert!((wrist.rotation - r).abs().max() < 1e-12);
    }

    #[test]
    fn fk_then_ik_returns_the_original_joints(q in joints_within_limits()) {
        // Protects the IK round trip with a free stance and previous = original.
        let (arm, ik) = a465();
        prop_assume!(regular(&arm, &q));
        let pose = forward_kinematics(&arm, &q);
        let s = ik.solve(&arm, &pose, Stance::FREE, &q).unwrap();
        for i in 0..6 {
            prop_assert!(wrap_angle(s.joints_rad[i] - q[i]).abs() < 1e-9,
                "joint {} got {} want {}", i + 1, s.joints_rad[i], q[i]);
        }
    }

    #[test]
    fn all_eight_solutions_reproduce_the_pose_and_carry_their_labels(q in joints_within_limits()) {
        // Protects every IK branch and the label semantics of the issue:
        // Forward ⇔ θ1 = atan2(p_y, p_x) of the wrist centre; Up ⇔ the elbow above the
        // shoulder–wrist line; Flip ⇔ sin θ5 < 0.
        let (arm, ik) = a465();
        prop_assume!(regular(&arm, &q));
        let pose = forward_kinematics(&arm, &q);
        let all = ik.solve_all(&arm, &pose, &q).unwrap();
        let wc = wrist_centre(&arm, &pose);
        let shoulder = arm.shoulder().translation.vector;
        for (c, label) in all.iter().zip(Label::ALL) {
            prop_assert_eq!(c.label, label);
            let (dp, dr) = pose_gap(&forward_kinematics(&arm, &c.joints_rad), &pose);
            prop_assert!(dp < 1e-9 && dr < 1e-9, "{} off by {} mm, {} rad", label, dp, dr);
            let theta = arm.to_kinematic(&c.joints_rad);
            let forward = wc.y.atan2(wc.x);
            let is_forward = wrap_angle(theta[0] - forward).abs() < 1e-9;
            prop_assert_eq!(is_forward, label.reach == Reach::Forward);
            let frames = chain_frames(&arm, &c.joints_rad);
            let elbow = frames.joints[2].translation - shoulder;
            let line = wc - shoulder;
            let off_line = elbow - line * (elbow.dot(&line) / line.norm_squared());
            prop_assert_eq!(off_line.z > 0.0, label.elbow == Elbow::Up);
            prop_assert_eq!(theta[4].sin() < 0.0, label.wrist == Wrist::Flip);
            prop_assert_eq!(c.within_limits(), arm.within_limits(&c.joints_rad));
        }
    }

    #[test]
    fn jacobian_matches_finite_differences(q in joints_within_limits()) {
        // Protects the geometric Jacobian (Eq. 4.27): central differences of FK.
        let arm = SerialArm::crs_a465().with_tool(
            WorldCoordinates::from_array([10.0, -20.0, 150.0, 0.1, 0.2, 0.3]).to_pose(),
        );
        let j = jacobian(&arm, &q);
        let h = 1e-5;
        for i in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let (fp, fm) = (forward_kinematics(&arm, &qp), forward_kinematics(&arm, &qm));
            let v = (fp.translation.vector - fm.translation.vector) / (2.0 * h);
            let dr = fp.rotation * fm.rotation.inverse();
            let w = rotation_log(dr.to_rotation_matrix().matrix()) / (2.0 * h);
            for k in 0..3 {
                prop_assert!((j[(k, i)] - v[k]).abs() < 1e-6, "v[{}] col {}: {} vs {}", k, i, j[(k, i)], v[k]);
                prop_assert!((j[(k + 3, i)] - w[k]).abs() < 1e-6, "w[{}] col {}", k, i);
            }
        }
    }

    #[test]
    fn back_reach_turns_joint_one_by_pi(q in joints_within_limits()) {
        // Protects Eq. 4.13: the back solutions' kinematic θ1 is the forward θ1 + π.
        let (arm, ik) = a465();
        prop_assume!(regular(&arm, &q));
        let all = ik.solve_all(&arm, &forward_kinematics(&arm, &q), &q).unwrap();
        let t_f = arm.to_kinematic(&all[0].joints_rad)[0];
        let t_b = arm.to_kinematic(&all[4].joints_rad)[0];
        prop_assert!((wrap_angle(t_b - t_f).abs() - PI).abs() < 1e-12);
    }
}

#[test]
fn one_solver_serves_any_tool_but_refuses_another_chain() {
    // Protects the solver/arm pairing: tools and mountings are read per call, other DH links are refused.
    let (arm, ik) = a465();
    let tool = WorldCoordinates::from_array([139.0, 0.0, 0.0, 0.0, 0.0, 0.0]).to_pose();
    let sander = arm.with_tool(tool);
    let q = JointVector::from([0.3, 0.4, -1.0, 0.5, 0.7, -0.3]);
    let s = ik
        .solve(&sander, &forward_kinematics(&sander, &q), Stance::FREE, &q)
        .unwrap();
    assert!(joint_distance_squared(&s.joints_rad, &q) < 1e-18);
    let mut d = arm::model::a465_description();
    d.links[2].a_mm = 300.0;
    let other = SerialArm::new(d).unwrap();
    let e = ik
        .solve(&other, &forward_kinematics(&other, &q), Stance::FREE, &q)
        .unwrap_err();
    assert_eq!(e, IkError::WrongArm);
}
