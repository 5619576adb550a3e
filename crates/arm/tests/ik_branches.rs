//! The stance-restricted IK (`AnalyticIk::solve`, `AnalyticIk::solve_label`), which
//! computes only the branches a stance admits, against the reference rule: all
//! eight branches from `solve_all`, then `ik::select`. Poses cover the whole
//! workspace, joints outside the limits (joint-limit failures), the wrist and
//! shoulder singularities, the wrist hold, the reach boundary (out-of-reach
//! failures) and non-finite previous joints (invalid input).

use arm::ik::{select, wrist_centre};
use arm::{
    AnalyticIk, Elbow, IkError, IkSolution, JointVector, Label, Pose, Reach, SerialArm, Stance,
    Wrist, forward_kinematics,
};
use nalgebra::{Translation3, Vector3};
use proptest::prelude::*;

/// All 27 stances: each of reach, elbow and wrist fixed either way or free.
fn all_stances() -> Vec<Stance> {
    let mut out = Vec::new();
    for reach in [None, Some(Reach::Forward), Some(Reach::Back)] {
        for elbow in [None, Some(Elbow::Up), Some(Elbow::Down)] {
            for wrist in [None, Some(Wrist::NoFlip), Some(Wrist::Flip)] {
                out.push(Stance {
                    reach,
                    elbow,
                    wrist,
                });
            }
        }
    }
    out
}

/// Joints up to 0.3 rad outside each limit, so that some targets have branches
/// (or no branch) within the limits.
fn joints_around_limits() -> impl Strategy<Value = JointVector> {
    let arm = SerialArm::crs_a465();
    let l = *arm.limits();
    let r = |i: usize| (l[i].min_rad - 0.3)..(l[i].max_rad + 0.3);
    (r(0), r(1), r(2), r(3), r(4), r(5))
        .prop_map(|(a, b, c, d, e, f)| JointVector::from([a, b, c, d, e, f]))
}

/// How the target is made special.
#[derive(Clone, Copy, Debug)]
enum Special {
    /// FK of the joints as drawn.
    None,
    /// Joint 5 set to ±10^−e (e in 2..15): near or at the wrist singularity and
    /// inside the wrist-hold band.
    WristNear(f64),
    /// Joint 5 exactly 0.
    WristAt,
    /// The target shifted so the wrist centre lies within (dx, dy) mm of the
    /// joint-1 axis (both below the 0.001 mm shoulder threshold or just above).
    Shoulder(f64, f64),
    /// The target shifted radially from the shoulder so the wrist centre lies
    /// this far beyond full stretch, mm (around the 0.05 mm tolerance).
    Beyond(f64),
}

fn special() -> impl Strategy<Value = Special> {
    prop_oneof![
        3 => Just(Special::None),
        2 => (2.0f64..15.0, any::<bool>())
            .prop_map(|(e, neg)| Special::WristNear(if neg { -1.0 } else { 1.0 } * 10f64.powf(-e))),
        1 => Just(Special::WristAt),
        1 => (-0.002f64..0.002, -0.002f64..0.002).prop_map(|(x, y)| Special::Shoulder(x, y)),
        1 => (-0.01f64..0.1).prop_map(Special::Beyond),
    ]
}

/// The target for joints `q` made `special`.
fn target(arm: &SerialArm, q: &JointVector, special: Special) -> Pose {
    let mut q = *q;
    match special {
        Special::WristNear(j5) => q[4] = j5,
        Special::WristAt => q[4] = 0.0,
        _ => {}
    }
    let pose = forward_kinematics(arm, &q);
    let wc = wrist_centre(arm, &pose);
    let shoulder = arm.shoulder().translation.vector;
    let shift = match special {
        // The A465's joint-1 axis is the world z axis through the shoulder.
        Special::Shoulder(dx, dy) => {
            Vector3::new(shoulder.x + dx - wc.x, shoulder.y + dy - wc.y, 0.0)
        }
        Special::Beyond(mm) => {
            let out = wc - shoulder;
            let max = arm.links()[2].a_mm + arm.links()[3].d_mm;
            out * ((max + mm) / out.norm() - 1.0)
        }
        _ => Vector3::zeros(),
    };
    Pose::from_parts(
        Translation3::from(pose.translation.vector + shift),
        pose.rotation,
    )
}

/// A result written out with every float in its shortest round-trip form, so two
/// results print alike exactly when they are equal bit for bit (−0 and +0 differ,
/// NaN equals NaN, unlike `PartialEq`).
fn bits(r: &Result<IkSolution, IkError>) -> String {
    format!("{r:?}")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    #[test]
    fn stance_restricted_solve_equals_select_over_all_eight(
        q in joints_around_limits(),
        previous in joints_around_limits(),
        previous_is_q in any::<bool>(),
        special in special(),
        hold in prop_oneof![Just(0.0), Just(1e-3), Just(0.05)],
        nan_joint in prop_oneof![8 => Just(None), 1 => (0usize..6).prop_map(Some)],
    ) {
        // Protects the single-branch / stance-restricted fast path of
        // AnalyticIk::solve: for every stance it returns exactly (bit for bit,
        // errors included) what selecting among all eight branches returns.
        let arm = SerialArm::crs_a465();
        let ik = AnalyticIk::new(&arm).unwrap().with_wrist_hold(hold);
        let pose = target(&arm, &q, special);
        let mut previous = if previous_is_q { q } else { previous };
        if let Some(i) = nan_joint {
            previous[i] = f64::NAN;
        }
        let all = ik.solve_all(&arm, &pose, &previous);
        for stance in all_stances() {
            let reference = all.and_then(|a| select(&a, stance, &previous));
            let fast = ik.solve(&arm, &pose, stance, &previous);
            prop_assert_eq!(bits(&fast), bits(&reference), "stance {}", stance);
        }
        for label in Label::ALL {
            let reference = all.and_then(|a| select(&a, Stance::exactly(label), &previous));
            let fast = ik.solve_label(&arm, &pose, label, &previous);
            prop_assert_eq!(bits(&fast), bits(&reference), "label {}", label);
        }
    }
}

#[test]
fn the_generated_targets_reach_every_outcome() {
    // Protects the property test above from testing only the easy case: its target
    // kinds do produce solutions, joint-limit failures, out-of-reach failures and
    // the singular branches.
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).unwrap();
    let q = JointVector::from([0.3, 0.2, -1.2, 0.8, 0.7, 0.5]);
    let ok = ik.solve(&arm, &target(&arm, &q, Special::None), Stance::FREE, &q);
    assert!(ok.is_ok());
    let beyond = ik.solve(
        &arm,
        &target(&arm, &q, Special::Beyond(0.08)),
        Stance::FREE,
        &q,
    );
    assert_eq!(beyond.unwrap_err().kind(), "out-of-reach");
    // Joint 1 beyond its 175° limit: the branch through these joints fails.
    let far = JointVector::from([3.1, 0.2, -1.2, 0.8, 0.7, 0.5]);
    let far_pose = target(&arm, &far, Special::None);
    let own = ik
        .solve_all(&arm, &far_pose, &far)
        .unwrap()
        .into_iter()
        .find(|c| arm::ik::joint_distance_squared(&c.joints_rad, &far) < 1e-18)
        .unwrap();
    let limits = ik.solve_label(&arm, &far_pose, own.label, &far);
    assert_eq!(limits.unwrap_err().kind(), "joint-limits");
    for s in [Special::WristAt, Special::Shoulder(0.0002, -0.0003)] {
        let all = ik.solve_all(&arm, &target(&arm, &q, s), &q).unwrap();
        // At either singularity the previous joint is kept on the NoFlip branches.
        let j = if matches!(s, Special::WristAt) { 3 } else { 0 };
        assert!((all[0].joints_rad[j] - q[j]).abs() < 1e-9, "{s:?}: {all:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn an_oriented_solver_kept_along_a_run_answers_as_each_poses_solve(
        q in joints_around_limits(),
        previous in joints_around_limits(),
        steps in proptest::collection::vec((-40.0f64..40.0, -40.0f64..40.0, -40.0f64..40.0), 1..8),
        hold in prop_oneof![Just(0.0), Just(0.05)],
        nan_at in prop_oneof![6 => Just(None), 1 => (0usize..3).prop_map(Some)],
    ) {
        // Protects AnalyticIk::orient / OrientedIk: one prepared rotation reused for
        // a run of tool positions (what the planner does along a line) gives, for
        // every position, exactly (bit for bit, errors included) what solving the
        // whole pose from scratch gives, for every stance and for all eight.
        let arm = SerialArm::crs_a465();
        let ik = AnalyticIk::new(&arm).unwrap().with_wrist_hold(hold);
        let start = forward_kinematics(&arm, &q);
        let oriented = ik.orient(&arm, &start.rotation);
        prop_assert_eq!(oriented.rotation(), &start.rotation);
        let mut t = start.translation.vector;
        for (i, &(dx, dy, dz)) in steps.iter().enumerate() {
            t += Vector3::new(dx, dy, dz);
            let mut p = t;
            if let (Some(j), true) = (nan_at, i == 0) {
                p[j] = f64::NAN;
            }
            let pose = Pose::from_parts(Translation3::from(p), start.rotation);
            let all = ik.solve_all(&arm, &pose, &previous);
            prop_assert_eq!(format!("{:?}", oriented.solve_all(&p, &previous)), format!("{all:?}"));
            for stance in all_stances() {
                let whole = ik.solve(&arm, &pose, stance, &previous);
                prop_assert_eq!(bits(&oriented.solve(&p, stance, &previous)), bits(&whole));
            }
            for label in Label::ALL {
                let whole = ik.solve_label(&arm, &pose, label, &previous);
                prop_assert_eq!(bits(&oriented.solve_label(&p, label, &previous)), bits(&whole));
            }
        }
    }
}

#[test]
fn an_oriented_solver_reports_a_bad_rotation_and_a_wrong_arm_in_the_solvers_order() {
    // Protects the error order of OrientedIk::solve, which checks at each solve what
    // AnalyticIk::orient recorded: a NaN position component before a NaN rotation,
    // that before a NaN previous joint, the arm last.
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).unwrap();
    let mut rotation = forward_kinematics(&arm, arm.ready_position()).rotation;
    rotation.as_mut_unchecked().coords[2] = f64::NAN;
    let oriented = ik.orient(&arm, &rotation);
    let p = Vector3::new(400.0, 0.0, 300.0);
    let ready = *arm.ready_position();
    let what = |r: Result<IkSolution, IkError>| match r {
        Err(IkError::InvalidInput { what, .. }) => what,
        other => panic!("expected invalid input, got {other:?}"),
    };
    assert_eq!(
        what(oriented.solve(&p, Stance::FREE, &ready)),
        "target quaternion k"
    );
    let mut bad = p;
    bad[1] = f64::INFINITY;
    assert_eq!(what(oriented.solve(&bad, Stance::FREE, &ready)), "target y");
    let pose = Pose::from_parts(Translation3::from(bad), rotation);
    assert_eq!(
        bits(&oriented.solve(&bad, Stance::FREE, &ready)),
        bits(&ik.solve(&arm, &pose, Stance::FREE, &ready))
    );
    // A different DH chain is refused, after the inputs.
    let mut d = arm::model::a465_description();
    d.links[2].a_mm += 1.0;
    let other = SerialArm::new(d).unwrap();
    let good = forward_kinematics(&arm, &ready).rotation;
    let on_other = ik.orient(&other, &good);
    assert_eq!(
        on_other.solve(&p, Stance::FREE, &ready),
        Err(IkError::WrongArm)
    );
    let mut nan_prev = ready;
    nan_prev[2] = f64::NAN;
    assert_eq!(
        what(on_other.solve(&p, Stance::FREE, &nan_prev)),
        "previous joint 3"
    );
}
