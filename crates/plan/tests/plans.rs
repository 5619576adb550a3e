//! Properties of plans on the default cell and the planner's refusals.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;
use plan::contact::pad_signed_distance;
use plan::{
    Cell, CheckKind, Event, OrientationMode, PlanError, PlanRequest, TrajectoryKind, parse_csv,
    plan,
};

fn default_plan() -> plan::Plan {
    plan(&Cell::default(), &PlanRequest::default()).expect("the default trajectory plans")
}

/// Pressing direction u = tool x of a sample.
fn pressing(s: &plan::Sample) -> Vector3<f64> {
    let [y, p, r] = s.yaw_pitch_roll;
    let rot = arm::pose::rotation_from_yaw_pitch_roll(y, p, r);
    rot.matrix().column(0).into()
}

/// Property: during contact the pad's minimum exact signed distance to the nominal
/// profile is within ±0.01 mm (the planned path lies on the nominal surface).
#[test]
fn path_lies_on_the_nominal_surface_in_the_contact_window() {
    let cell = Cell::default();
    let profile = cell.profile().unwrap();
    for orientation in [OrientationMode::World, OrientationMode::Normal] {
        let req = PlanRequest {
            orientation,
            ..PlanRequest::default()
        };
        let p = plan(&cell, &req).unwrap();
        let contact: Vec<_> = p.samples.iter().filter(|s| s.expected_contact).collect();
        assert!(contact.len() > 9000);
        for s in contact.iter().step_by(7) {
            let mut pose = s.pose().to_pose();
            pose.translation.vector -= cell.bowl_origin_mm();
            let d = pad_signed_distance(&profile, &pose, 38.0, 360);
            assert!(
                d.abs() <= 0.01,
                "{orientation:?} t {} : pad signed distance {d} mm",
                s.time_s
            );
        }
    }
}

/// Property: the contact angle holds within 0.01° in world mode against the fixed
/// direction (sin θ, 0, −cos θ) (normal mode: `trajectory::tests`).
#[test]
fn contact_angle_holds_within_a_hundredth_of_a_degree() {
    let cell = Cell::default();
    for deg in [30.0f64, 45.0] {
        let theta = deg.to_radians();
        let req = PlanRequest {
            contact_angle_rad: theta,
            ..PlanRequest::default()
        };
        if let Ok(p) = plan(&cell, &req) {
            let want = Vector3::new(theta.sin(), 0.0, -theta.cos());
            for s in p.samples.iter().filter(|s| s.expected_contact) {
                let err = pressing(s).angle(&want).to_degrees();
                assert!(err < 0.01, "world {deg}°: off by {err}°");
            }
        }
    }
}

/// Property: no joint exceeds the 0.62 rad/s limit (finite differences), and S_p's
/// velocity is continuous (bounded second differences).
#[test]
fn joint_speed_limit_holds_and_velocity_is_continuous() {
    let p = default_plan();
    let dt = p.sample_period_s;
    for w in p.samples.windows(3) {
        let v = (w[1].joints_rad - w[0].joints_rad) / dt;
        assert!(
            v.abs().max() <= 0.62 * (1.0 + 1e-9),
            "t {}: {}",
            w[1].time_s,
            v.abs().max()
        );
        let a = (w[2].sp_mm - w[1].sp_mm * 2.0 + w[0].sp_mm) / (dt * dt);
        assert!(
            a.norm() < 2000.0,
            "t {}: S_p acceleration {} mm/s²",
            w[1].time_s,
            a.norm()
        );
    }
    assert!(
        p.report.peak_joint_speed.0 > 0.5,
        "the joint moves use the limit"
    );
}

/// Property: Trajectory 2 plans on the default cell with the thesis's event times.
#[test]
fn trajectory_2_plans_on_the_default_cell_with_the_thesis_timeline() {
    let p = default_plan();
    let t = |e| p.event_time(e).unwrap_or(f64::NAN);
    assert!((t(Event::LeaveReady) - 18.0).abs() < 1e-9);
    assert!((t(Event::ContactStart) - 25.0).abs() < 1e-9);
    assert!((t(Event::Centre) - 35.0).abs() < 1e-9);
    assert!((t(Event::ContactEnd) - 45.0).abs() < 1e-9);
    assert!((t(Event::ReadyReached) - 53.0).abs() < 1e-9);
    assert!(t(Event::FlatReached) < t(Event::Centre) && t(Event::Centre) < t(Event::FlatLeft));
    let s = p.summary();
    assert_eq!(s.contact_window_s, Some((25.0, 45.0)));
    assert!((s.duration_s - 55.0).abs() < 1e-9);
    assert!(p.report.closest_joint_limit.0 >= 0.05 && p.report.closest_singularity.0 >= 0.04);
}

/// Property: Trajectory 1 plans on the default cell within the default joint speed
/// (0.62 rad/s) and acceleration (2 rad/s²) limits, with continuous S_p velocity
/// (bounded second differences, as for Trajectory 2), and its first contact is on
/// the rim's top face.
#[test]
fn trajectory_1_plans_on_the_default_cell() {
    let req = PlanRequest {
        kind: TrajectoryKind::Thesis1,
        ..PlanRequest::default()
    };
    let cell = Cell::default();
    let p = plan(&cell, &req).unwrap_or_else(|e| panic!("{e}"));
    let dt = p.sample_period_s;
    for w in p.samples.windows(3) {
        let v = (w[1].joints_rad - w[0].joints_rad) / dt;
        assert!(v.abs().max() <= 0.62 * (1.0 + 1e-9), "t {}", w[1].time_s);
        let a = (w[2].joints_rad - w[1].joints_rad * 2.0 + w[0].joints_rad) / (dt * dt);
        assert!(a.abs().max() <= 2.0 * (1.0 + 1e-9), "t {}", w[1].time_s);
        let sa = (w[2].sp_mm - w[1].sp_mm * 2.0 + w[0].sp_mm) / (dt * dt);
        assert!(sa.norm() < 2000.0, "t {}: {}", w[1].time_s, sa.norm());
    }
    let first = p
        .samples
        .iter()
        .find(|s| s.event == Some(Event::ContactStart))
        .and_then(|s| s.contact_mm)
        .unwrap();
    let c = first - cell.bowl_origin_mm();
    let profile = cell.profile().unwrap();
    assert!((c.z - profile.depth()).abs() < 1e-6, "{c}");
    assert!(c.x.hypot(c.y) > profile.rim_radius(), "{c}");
}

/// Property (issues #5, #7): the thesis ran Trajectory 2 at 30° (most tables) and 45°
/// (Table 5.2) and Trajectory 1 at 30° (Table 5.3) on one cell; all of them, and
/// Trajectory 1 at 45°, plan on the default cell, and not just barely. The margins
/// are recomputed here from the samples and the arm's own limits and Jacobian rather
/// than read from the planner's report: every joint keeps ≥ 0.1 rad (twice the
/// planner's 0.05) from its limit, and σ_min of the normalised Jacobian on every
/// 5th Cartesian sample is ≥ 0.06 (1.5 × the planner's 0.04).
#[test]
fn the_thesis_trajectories_and_angles_all_plan_on_the_default_cell_with_margin() {
    let cell = Cell::default();
    let arm = cell.arm();
    for (kind, deg) in [
        (TrajectoryKind::Thesis2, 30.0f64),
        (TrajectoryKind::Thesis2, 45.0),
        (TrajectoryKind::Thesis1, 30.0),
        (TrajectoryKind::Thesis1, 45.0),
    ] {
        let req = PlanRequest {
            kind,
            contact_angle_rad: deg.to_radians(),
            ..PlanRequest::default()
        };
        let p = plan(&cell, &req).unwrap_or_else(|e| panic!("{kind:?} at {deg}°: {e}"));
        let margin = p
            .samples
            .iter()
            .flat_map(|s| {
                arm.limits()
                    .iter()
                    .zip(s.joints_rad.iter())
                    .map(|(l, q)| (q - l.min_rad).min(l.max_rad - q))
            })
            .fold(f64::INFINITY, f64::min);
        let sigma = p
            .samples
            .iter()
            .filter(|s| s.motion == plan::Motion::Cartesian)
            .step_by(5)
            .map(|s| {
                arm::singularity_measure(
                    &arm::jacobian(&arm, &s.joints_rad),
                    arm.characteristic_length_mm(),
                )
                .min_singular_value
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            margin >= 0.1,
            "{kind:?} at {deg}°: joint margin {margin} rad"
        );
        assert!(sigma >= 0.06, "{kind:?} at {deg}°: σ_min {sigma}");
    }
}

/// Property: with the tool held at the angle to the local normal (u = Ry(−θ)·m), the
/// tool's pitch sweeps 90° over the wall and joint 5 must pass near 0 on the upright
/// arm. With the bowl in the arm's plane (y = 0) σ_min drops below the threshold and
/// the plan is refused at the wrist, the check and the wrist joint named. With the
/// default cell's axis off that plane (y = 230 mm) σ_min stays above 0.09 but the wrist
/// roll (joint 4) has to turn fast to get round it: the planner slows the wall piece
/// (`ContactPath::retime`) and the plan passes with every joint within 0.62 rad/s and
/// 2 rad/s², the contact window longer than the thesis's 20 s but under 30 s.
#[test]
fn normal_mode_plans_off_the_arm_plane_and_is_refused_in_it() {
    let req = PlanRequest {
        orientation: OrientationMode::Normal,
        ..PlanRequest::default()
    };
    let p = plan(&Cell::default(), &req).unwrap_or_else(|e| panic!("{e}"));
    let dt = p.sample_period_s;
    for w in p.samples.windows(3) {
        let v = (w[1].joints_rad - w[0].joints_rad) / dt;
        let a = (w[2].joints_rad - w[1].joints_rad * 2.0 + w[0].joints_rad) / (dt * dt);
        assert!(
            v.amax() <= 0.62 * (1.0 + 1e-9),
            "t {}: {}",
            w[1].time_s,
            v.amax()
        );
        assert!(
            a.amax() <= 2.0 * (1.0 + 1e-9),
            "t {}: {}",
            w[1].time_s,
            a.amax()
        );
    }
    let (t0, t1) = p.summary().contact_window_s.unwrap();
    assert!(
        (t0 - 25.0).abs() < 1e-9 && t1 > 45.0 && t1 < 55.0,
        "{t0}–{t1}"
    );
    let on_axis = Cell {
        bowl_y_mm: 0.0,
        bowl_x_mm: 450.0,
        chuck_height_mm: 220.0,
        ..Cell::default()
    };
    let e = plan(&on_axis, &req).unwrap_err();
    let c = e.check().unwrap_or_else(|| panic!("{e}"));
    assert!(
        matches!(
            c.check,
            CheckKind::Singularity | CheckKind::JointSpeed | CheckKind::JointAcceleration
        ),
        "{e}"
    );
    let m = e.to_string();
    assert!(m.contains("joint 4") || m.contains("joint 5"), "{m}");
}

/// Property: Trajectory 2 plans on the default cell in both orientation modes with
/// the peak joint speed (as the checks report it and as recomputed from the samples)
/// within the 0.62 rad/s limit.
#[test]
fn both_orientations_plan_on_the_default_cell_within_the_joint_speed_limit() {
    for orientation in [OrientationMode::World, OrientationMode::Normal] {
        let req = PlanRequest {
            orientation,
            ..PlanRequest::default()
        };
        let p = plan(&Cell::default(), &req).unwrap_or_else(|e| panic!("{orientation:?}: {e}"));
        let peak = p
            .samples
            .windows(2)
            .map(|w| ((w[1].joints_rad - w[0].joints_rad) / p.sample_period_s).amax())
            .fold(0.0f64, f64::max);
        assert!(peak <= 0.62 * (1.0 + 1e-9), "{orientation:?}: {peak}");
        assert_eq!(p.report.peak_joint_speed.0, peak, "{orientation:?}");
    }
}

/// Property: the spiral on the upright A465 is refused at the wrist, and the error says
/// where (time, azimuth, pose, σ_min).
#[test]
fn spiral_on_the_upright_arm_is_refused_at_the_wrist() {
    let req = PlanRequest {
        kind: TrajectoryKind::Spiral { turns: 4.0 },
        ..PlanRequest::default()
    };
    let e = plan(&Cell::default(), &req).unwrap_err();
    let c = e.check().unwrap_or_else(|| panic!("{e}"));
    assert!(
        matches!(c.check, CheckKind::Singularity | CheckKind::JointLimits),
        "{e}"
    );
    let m = e.to_string();
    assert!(
        m.contains("joint 4")
            || m.contains("joint 5")
            || m.contains("joint 6")
            || m.contains("σ_min of the Jacobian"),
        "{m}"
    );
    assert!(c.azimuth_rad.is_some() && c.sigma_min.is_some(), "{m}");
    assert!(m.contains("azimuth") && m.contains("t = "), "{m}");
}

/// Property: radial passes repeat the pass with an index event between passes.
#[test]
fn radial_passes_index_the_chuck_between_passes() {
    let req = PlanRequest {
        kind: TrajectoryKind::Passes(3),
        ..PlanRequest::default()
    };
    let p = plan(&Cell::default(), &req).unwrap();
    let n = p
        .samples
        .iter()
        .filter(|s| s.event == Some(Event::Index))
        .count();
    assert_eq!(n, 2);
    let centres = p
        .samples
        .iter()
        .filter(|s| s.event == Some(Event::Centre))
        .count();
    assert_eq!(centres, 3);
}

/// Property: bowls from 150 to 450 mm diameter plan, or are refused with a reason that
/// names what fails (reachability, IK or a check) with numbers.
#[test]
fn bowls_from_150_to_450_mm_plan_or_are_refused_with_a_reason() {
    let mut planned = 0;
    for d in (150..=450).step_by(50) {
        let d = d as f64;
        let cell = Cell {
            bowl: cell::BowlDimensions::new(d, 0.4 * d, 0.2 * d).unwrap(),
            ..Cell::default()
        };
        match plan(&cell, &PlanRequest::default()) {
            Ok(_) => planned += 1,
            Err(e) => {
                let m = e.to_string();
                assert!(
                    matches!(
                        e,
                        PlanError::Reachability(_) | PlanError::Check(_) | PlanError::Timeline(_)
                    ),
                    "{d} mm: {m}"
                );
                assert!(m.chars().any(|c| c.is_ascii_digit()), "{d} mm: {m}");
            }
        }
    }
    assert!(planned >= 3, "only {planned} bowl sizes plan");
}

/// Property: bad input is refused with the value and its range named.
#[test]
fn bad_input_gets_a_clear_error() {
    for deg in [85.0f64, -1.0, f64::NAN] {
        let req = PlanRequest {
            contact_angle_rad: deg.to_radians(),
            ..PlanRequest::default()
        };
        let m = plan(&Cell::default(), &req).unwrap_err().to_string();
        assert!(m.contains("contact angle") && m.contains("[0, 80]"), "{m}");
    }
    let dims = |d: f64, h: f64, f: f64| cell::BowlDimensions {
        rim_diameter: d,
        depth: h,
        flat_diameter: f,
        rim_width: 12.0,
    };
    for (b, what) in [
        (dims(370.0, 0.0, 72.0), "depth"),
        (dims(370.0, -3.0, 72.0), "depth"),
        (dims(370.0, 148.0, 370.0), "flat diameter"),
        (dims(f64::NAN, 148.0, 72.0), "rim diameter"),
    ] {
        let cell = Cell {
            bowl: b,
            ..Cell::default()
        };
        let m = plan(&cell, &PlanRequest::default())
            .unwrap_err()
            .to_string();
        assert!(m.contains(what), "{m}");
    }
    let req = PlanRequest {
        kind: TrajectoryKind::Passes(0),
        ..PlanRequest::default()
    };
    assert!(
        plan(&Cell::default(), &req)
            .unwrap_err()
            .to_string()
            .contains("passes")
    );
    let mut req = PlanRequest::default();
    req.limits.joint_speed_rad_s = 4.0;
    assert!(
        plan(&Cell::default(), &req)
            .unwrap_err()
            .to_string()
            .contains("3.14")
    );
    // A timeline too long to hold is refused before anything is allocated (1e9 s of
    // return took the process down when the plan sized its samples from it).
    let mut req = PlanRequest::default();
    req.timeline.return_s = 1e9;
    let m = plan(&Cell::default(), &req).unwrap_err().to_string();
    assert!(m.contains("plan length") && m.contains("5000000"), "{m}");
}

/// Property: the way back of a single pass is the way there reversed: every sample
/// from the last contact to ready has the pose and joints of the outbound sample it
/// names (mirrored in time about the contact), but for the hold above the bowl that
/// takes up the return's spare time; a return shorter than the way there is built
/// instead and still reaches ready on time.
#[test]
fn the_way_back_is_the_way_there_reversed() {
    let p = default_plan();
    let index = |e| {
        p.samples
            .iter()
            .position(|s| s.event == Some(e))
            .expect("the event is planned")
    };
    let (leave, first, last, ready) = (
        index(Event::LeaveReady),
        index(Event::ContactStart),
        index(Event::ContactEnd),
        index(Event::ReadyReached),
    );
    let mut held = 0;
    let mut expected = first;
    for s in &p.samples[last + 1..=ready] {
        match s.mirror_of {
            Some(m) => {
                expected -= 1;
                assert_eq!(m, expected, "t {}", s.time_s);
                let o = &p.samples[m];
                assert_eq!((s.sp_mm, s.yaw_pitch_roll), (o.sp_mm, o.yaw_pitch_roll));
                assert_eq!(s.joints_rad, o.joints_rad);
                assert!(!s.expected_contact);
            }
            None => {
                held += 1;
                assert_eq!(s.joints_rad, p.samples[expected].joints_rad);
            }
        }
    }
    assert_eq!(expected, leave);
    // 8 s of return against 7 s from leaving ready to the first contact.
    assert_eq!(held, 500);
    let mut req = PlanRequest::default();
    req.timeline.return_s = 6.5;
    let short = plan(&Cell::default(), &req).unwrap();
    assert!(
        short
            .samples
            .iter()
            .all(|s| s.time_s <= 45.0 || s.mirror_of.is_none())
    );
    let t = short.event_time(Event::ReadyReached).unwrap();
    assert!((t - 51.5).abs() < 1e-9, "{t}");
}

/// Property: a timeline that cannot hold the motion names the time that would (the
/// latest time to leave ready, the least return time), and that time does.
#[test]
fn a_timeline_refusal_names_a_time_that_fits() {
    let number_after = |m: &str, key: &str| -> f64 {
        let rest = &m[m.find(key).unwrap_or_else(|| panic!("{key:?} in {m}")) + key.len()..];
        let end = rest.find(' ').unwrap_or(rest.len());
        rest[..end].parse().unwrap_or_else(|e| panic!("{e}: {m}"))
    };
    let cell = Cell::default();
    let mut late = PlanRequest::default();
    late.timeline.leave_ready_s = 22.0;
    let m = plan(&cell, &late).unwrap_err().to_string();
    late.timeline.leave_ready_s = number_after(&m, "leave ready at ");
    assert!(late.timeline.leave_ready_s < 22.0, "{m}");
    plan(&cell, &late).unwrap_or_else(|e| panic!("{m} → {e}"));
    let mut short = PlanRequest::default();
    short.timeline.return_s = 3.0;
    let m = plan(&cell, &short).unwrap_err().to_string();
    short.timeline.return_s = number_after(&m, "it needs ");
    assert!(short.timeline.return_s > 3.0, "{m}");
    plan(&cell, &short).unwrap_or_else(|e| panic!("{m} → {e}"));
}

/// Property: a plan written to CSV and parsed back gives the same samples.
#[test]
fn csv_round_trip_gives_the_same_samples() {
    let p = default_plan();
    let rows = parse_csv(&p.to_csv()).unwrap();
    assert_eq!(rows.len(), p.samples.len());
    for (r, s) in rows.iter().zip(&p.samples) {
        assert_eq!(r.time_s, s.time_s);
        assert_eq!(r.sp_mm, s.sp_mm);
        assert_eq!(r.yaw_pitch_roll, s.yaw_pitch_roll);
        assert_eq!(r.contact_mm, s.contact_mm);
        assert_eq!(r.joints_rad, s.joints_rad);
        assert_eq!(r.expected_contact, s.expected_contact);
        assert_eq!(r.event, s.event);
    }
}

/// Property: the BTU plans too, its ball centre one radius off the surface along the normal.
#[test]
fn btu_plans_with_the_ball_on_the_surface() {
    let cell = Cell {
        tool: plan::Tool::btu(),
        ..Cell::default()
    };
    let p = plan(&cell, &PlanRequest::default()).unwrap();
    let profile = cell.profile().unwrap();
    for s in p.samples.iter().filter(|s| s.expected_contact).step_by(11) {
        let c = s.sp_mm - cell.bowl_origin_mm();
        let d = profile.closest(c.x.hypot(c.y), c.z).signed_distance;
        assert!((d - 12.7).abs() < 0.01, "t {}: {d}", s.time_s);
    }
    let _ = FRAC_PI_2;
}

/// Property: hung above the bowl (the default inverted base, 130 mm beyond the bowl
/// axis and 1250 mm up) the A465 follows a spiral of 0.9 turns from the rim to the
/// centre with no singularity (joint 1 turns with the azimuth instead of the wrist);
/// a spiral of 4 turns is refused there, with the check, time and pose named.
#[test]
fn spiral_on_the_inverted_arm_plans() {
    let cell = Cell::inverted();
    let mut req = PlanRequest {
        kind: TrajectoryKind::Spiral { turns: 0.9 },
        ..PlanRequest::default()
    };
    req.timeline.leave_ready_s = 10.0;
    req.timeline.return_s = 14.0;
    req.timeline.spiral_turn_s = 25.0;
    let p = plan(&cell, &req).unwrap_or_else(|e| panic!("{e}"));
    assert!(p.report.closest_singularity.0 >= 0.04);
    let az: Vec<f64> = p.samples.iter().filter_map(|s| s.azimuth_rad).collect();
    let sweep = az.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - az.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        (sweep - 0.9 * std::f64::consts::TAU).abs() < 1e-6,
        "{sweep}"
    );
    let req4 = PlanRequest {
        kind: TrajectoryKind::Spiral { turns: 4.0 },
        ..req
    };
    let e = plan(&cell, &req4).unwrap_err();
    assert!(e.check().is_some(), "{e}");
    assert!(e.to_string().contains("check failed at t = "), "{e}");
}
