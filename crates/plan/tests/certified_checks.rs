//! The certified checks ([`plan::check::check_all`]: σ_min at sparse nodes with a
//! Lipschitz bound between them, tool points skipped while a motion bound certifies
//! them) against the exhaustive reference that evaluates σ_min by SVD on every
//! Cartesian sample and every tool point on every sample.

use nalgebra::Vector3;
use plan::check::{Evaluation, check_all_with};
use plan::{
    Cell, CheckReport, Limits, OrientationMode, PlanError, PlanRequest, Sample, Tool,
    TrajectoryKind, plan,
};

fn both(
    cell: &Cell,
    limits: &Limits,
    samples: &[Sample],
) -> (
    Result<CheckReport, PlanError>,
    Result<CheckReport, PlanError>,
) {
    let nominal = cell.profile().unwrap();
    let arm = cell.arm();
    let run = |e| check_all_with(cell, &nominal, &arm, limits, samples, e);
    (run(Evaluation::Certified), run(Evaluation::Exhaustive))
}

/// The plans the tests start from: both thesis trajectories at 30° and 45°, radial
/// passes, the BTU, and normal orientation.
fn plans() -> Vec<(String, Cell, PlanRequest, plan::Plan)> {
    let btu = Cell {
        tool: Tool::btu(),
        ..Cell::default()
    };
    let mut out = Vec::new();
    for (cell, kind, deg, orientation) in [
        (
            Cell::default(),
            TrajectoryKind::Thesis2,
            30.0f64,
            OrientationMode::World,
        ),
        (
            Cell::default(),
            TrajectoryKind::Thesis2,
            45.0,
            OrientationMode::World,
        ),
        (
            Cell::default(),
            TrajectoryKind::Thesis1,
            30.0,
            OrientationMode::World,
        ),
        (
            Cell::default(),
            TrajectoryKind::Passes(3),
            30.0,
            OrientationMode::World,
        ),
        (
            Cell::default(),
            TrajectoryKind::Thesis2,
            30.0,
            OrientationMode::Normal,
        ),
        (btu, TrajectoryKind::Thesis2, 30.0, OrientationMode::World),
    ] {
        let req = PlanRequest {
            kind,
            orientation,
            contact_angle_rad: deg.to_radians(),
            ..PlanRequest::default()
        };
        let name = format!("{kind:?} {orientation:?} {deg}° {}", cell.tool.name);
        let p = plan(&cell, &req).unwrap_or_else(|e| panic!("{name}: {e}"));
        out.push((name, cell, req, p));
    }
    out
}

/// Property: on every plan the certified and the exhaustive checks both pass with the
/// same report, except σ_min, where the certified closest approach is over a subset
/// of the samples (so not below the exhaustive one) and its lower bound is below the
/// exhaustive minimum; the least body clearance agrees to the certificates' 1e-9 mm;
/// the planner's own report (its parts checked apart) is the same but for σ_min, which
/// keeps the same bounds.
#[test]
fn certified_and_exhaustive_checks_agree_on_the_plans() {
    for (name, cell, req, p) in plans() {
        let (c, e) = both(&cell, &req.limits, &p.samples);
        let (c, e) = (c.unwrap(), e.unwrap_or_else(|e| panic!("{name}: {e}")));
        assert_eq!(c.peak_joint_speed, e.peak_joint_speed, "{name}");
        assert_eq!(
            c.peak_joint_acceleration, e.peak_joint_acceleration,
            "{name}"
        );
        assert_eq!(c.closest_joint_limit, e.closest_joint_limit, "{name}");
        assert_eq!(c.worst_contact_gap_mm, e.worst_contact_gap_mm, "{name}");
        let (cl, el) = (c.least_body_clearance, e.least_body_clearance);
        assert!((cl.0 - el.0).abs() <= 1e-9, "{name}: {cl:?} vs {el:?}");
        // A certified σ_min report: its closest approach over a subset of the samples
        // (not below the exhaustive one), its lower bound below the exhaustive
        // minimum and above half of it.
        let sigma_bounds_hold = |r: &CheckReport, who: &str| {
            assert!(
                r.closest_singularity.0 >= e.closest_singularity.0,
                "{name} ({who}): {:?} vs {:?}",
                r.closest_singularity,
                e.closest_singularity
            );
            assert!(
                r.singularity_lower_bound <= e.closest_singularity.0,
                "{name} ({who})"
            );
            assert!(
                r.singularity_lower_bound > 0.5 * e.closest_singularity.0,
                "{name} ({who})"
            );
        };
        sigma_bounds_hold(&c, "certified");
        // The planner checks its parts where it builds them, so its σ_min nodes sit
        // elsewhere: the same report but for σ_min, which keeps the same bounds.
        let r = p.report;
        assert_eq!(
            CheckReport {
                closest_singularity: c.closest_singularity,
                singularity_lower_bound: c.singularity_lower_bound,
                ..r
            },
            c,
            "{name}: the planner's report is the certified one"
        );
        sigma_bounds_hold(&r, "planner");
    }
}

/// Property: a σ_min threshold just above the plan's least σ_min fails only on the few
/// samples next to that minimum, which lie between the certified check's nodes; the
/// certified check must refuse the plan with exactly the exhaustive check's error
/// (check, time, pose, amount).
#[test]
fn a_singularity_violation_between_nodes_is_caught() {
    for (name, cell, req, p) in plans() {
        let (_, e) = both(&cell, &req.limits, &p.samples);
        let least = e.unwrap().closest_singularity.0;
        for excess in [1e-6, 1e-3] {
            let limits = Limits {
                min_singular_value: least + excess,
                ..req.limits
            };
            let (c, e) = both(&cell, &limits, &p.samples);
            let (c, e) = (c.unwrap_err(), e.unwrap_err());
            assert_eq!(c, e, "{name}, threshold {excess} above the least σ_min");
            assert_eq!(c.check().unwrap().check, plan::CheckKind::Singularity);
        }
    }
}

/// Both refuse with the same error, or both pass with the same clearance figures.
fn same_clearance_outcome(
    c: &Result<CheckReport, PlanError>,
    e: &Result<CheckReport, PlanError>,
    what: &str,
) {
    match (c, e) {
        (Ok(c), Ok(e)) => {
            assert_eq!(c.worst_contact_gap_mm, e.worst_contact_gap_mm, "{what}");
            let (cl, el) = (c.least_body_clearance, e.least_body_clearance);
            assert!((cl.0 - el.0).abs() <= 1e-9, "{what}: {cl:?} vs {el:?}");
        }
        _ => assert_eq!(c, e, "{what}"),
    }
}

/// Property: tool bodies made fatter until they cut the wall, and single samples
/// pushed into the bowl, are refused by the certified clearance check with exactly
/// the exhaustive check's error.
#[test]
fn a_clearance_violation_between_certified_samples_is_caught() {
    let mut pushed = 0;
    for (name, cell, req, p) in plans() {
        for extra in [5.0, 20.0] {
            let mut fat = cell.clone();
            for b in &mut fat.tool.bodies {
                b.radius_mm += extra;
            }
            let (c, e) = both(&fat, &req.limits, &p.samples);
            same_clearance_outcome(&c, &e, &format!("{name}: bodies {extra} mm fatter"));
        }
        // Samples a third and two thirds into the contact, 0.5 mm into the wood along
        // the surface normal at their contact, and one 40 mm down.
        let profile = cell.profile().unwrap();
        // (Contacts on the wall and the flat: the pad's face against the rim's inside
        // edge lies between the checked rim points, see the module docs of `check`.)
        let below_rim = cell.bowl_origin_mm().z + cell.bowl.depth - 5.0;
        let contact: Vec<usize> = (0..p.samples.len())
            .filter(|&k| {
                let s = &p.samples[k];
                s.expected_contact
                    && s.mirror_of.is_none()
                    && s.contact_mm.is_some_and(|c| c.z < below_rim)
            })
            .collect();
        for &k in [contact[contact.len() / 3], contact[2 * contact.len() / 3]].iter() {
            let mut samples = p.samples.clone();
            let s = &mut samples[k];
            let c = s.contact_mm.unwrap() - cell.bowl_origin_mm();
            let r = c.x.hypot(c.y);
            let f = profile.closest(r, c.z);
            let outward = Vector3::new(f.normal_r * c.x / r, f.normal_r * c.y / r, f.normal_z);
            s.sp_mm -= outward * 0.5;
            // Trajectory 1 plans on its flat-less profile, which is not the nominal
            // surface the check holds it against: test only where the push cuts it.
            if let plan::ContactShape::Pad { radius_mm } = cell.tool.contact {
                let mut pose = samples[k].pose().to_pose();
                pose.translation.vector -= cell.bowl_origin_mm();
                if plan::contact::pad_signed_distance(&profile, &pose, radius_mm, 720) > -0.1 {
                    continue;
                }
            }
            pushed += 1;
            let (c, e) = both(&cell, &req.limits, &samples);
            assert_eq!(c, e, "{name}: sample {k} pushed in");
            let c = c.expect_err(&format!(
                "{name}: sample {k} at {:?} pushed in",
                samples[k].contact_mm
            ));
            let f = c.check().unwrap();
            assert_eq!(f.check, plan::CheckKind::ToolClearance, "{name}: {c}");
            assert_eq!(f.time_s, p.samples[k].time_s, "{name}: {c}");
        }
        let mut samples = p.samples.clone();
        let k = contact[contact.len() / 2];
        samples[k].sp_mm += Vector3::new(0.0, 0.0, -40.0);
        let (c, e) = both(&cell, &req.limits, &samples);
        assert!(c.is_err(), "{name}");
        assert_eq!(c, e, "{name}: sample {k} 40 mm down");
    }
    assert!(pushed >= 8, "{pushed} samples pushed in");
}

/// Property (the rim's inside edge against the pad's face, issue #5): on Trajectory 1
/// at 30° the pad slides its face over the edge. A contact sample pushed 0.2 mm further
/// along the pressing direction there puts the edge 0.2 mm behind the face (the exact
/// pad signed distance, which measures the edge point in the pad's meridian plane,
/// says so independently) while the 16 sampled rim points and the centre, all the
/// clearance check used to look at, stay within the contact allowance. Both the
/// certified and the exhaustive check now refuse it: the tool clearance check, at
/// that sample's time, by the edge's depth behind the face.
#[test]
fn the_pad_cutting_the_rims_edge_between_its_rim_points_is_refused() {
    let cell = Cell::default();
    let req = PlanRequest {
        kind: TrajectoryKind::Thesis1,
        ..PlanRequest::default()
    };
    let p = plan(&cell, &req).unwrap();
    let profile = cell.profile().unwrap();
    let origin = cell.bowl_origin_mm();
    let push = 0.2;
    let ring = plan::contact::unit_ring(16);
    let mut found = None;
    for (k, s) in p.samples.iter().enumerate() {
        if !s.expected_contact || s.mirror_of.is_some() {
            continue;
        }
        let [y, pi, r] = s.yaw_pitch_roll;
        let m = *arm::pose::rotation_from_yaw_pitch_roll(y, pi, r).matrix();
        let (u, e1, e2): (Vector3<f64>, Vector3<f64>, Vector3<f64>) =
            (m.column(0).into(), m.column(1).into(), m.column(2).into());
        let tcp = s.sp_mm - origin + u * push;
        let Some((depth, _)) = plan::check::edge_behind_face(&profile, &tcp, &u, 38.0, 12.0) else {
            continue;
        };
        let (old, _) = plan::contact::tool_contact_gap_on_ring(
            &profile,
            cell.tool.contact,
            &tcp,
            &e1,
            &e2,
            &ring,
        );
        if depth < -0.15 && old >= -plan::check::CONTACT_TOLERANCE_MM {
            found = Some((k, u, depth, tcp, m));
            break;
        }
    }
    let (k, u, depth, tcp, m) = found.expect("a contact sample with the face over the edge");
    let pose = arm::pose::pose_from_parts(&m, tcp);
    let exact = plan::contact::pad_signed_distance(&profile, &pose, 38.0, 720);
    assert!(exact < -0.15, "exact pad signed distance {exact}");
    assert!(
        (depth + push).abs() < 0.05,
        "edge {depth} mm behind the face"
    );
    let mut samples = p.samples.clone();
    samples[k].sp_mm += u * push;
    let (c, e) = both(&cell, &req.limits, &samples);
    assert_eq!(c, e);
    let err = c.unwrap_err();
    let f = err.check().unwrap();
    assert_eq!(f.check, plan::CheckKind::ToolClearance, "{err}");
    assert_eq!(f.time_s, p.samples[k].time_s, "{err}");
    assert!((f.measured - depth).abs() < 1e-9, "{err}");
    assert!(f.detail.contains("rim's inside edge"), "{err}");
    assert!((f.by - (-depth - plan::check::CONTACT_TOLERANCE_MM)).abs() < 1e-9);
}

/// The joint checks done by hand on every sample, as the module docs define them: the
/// least margin to a limit, the first-difference speeds and second-difference
/// accelerations, each peak the first largest value (joint, time), and the time of
/// the first sample breaking each limit (margin, speed, acceleration).
#[allow(clippy::type_complexity)]
fn joint_checks_by_hand(
    cell: &Cell,
    limits: &Limits,
    samples: &[Sample],
) -> (
    (f64, usize, f64),
    (f64, usize, f64),
    (f64, usize, f64),
    [Option<f64>; 3],
) {
    let arm = cell.arm();
    let dt = samples[1].time_s - samples[0].time_s;
    let mut closest = (f64::INFINITY, 0, 0.0);
    let (mut speed, mut accel) = ((0.0, 0, 0.0), (0.0, 0, 0.0));
    let mut first = [None; 3];
    for (k, s) in samples.iter().enumerate() {
        for (j, l) in arm.limits().iter().enumerate() {
            let q = s.joints_rad[j];
            let m = (q - l.min_rad).min(l.max_rad - q);
            if m < closest.0 {
                closest = (m, j, s.time_s);
            }
            if m < limits.joint_margin_rad && first[0].is_none() {
                first[0] = Some(s.time_s);
            }
        }
        if k == 0 {
            continue;
        }
        let v = (s.joints_rad - samples[k - 1].joints_rad) / dt;
        let a = samples
            .get(k + 1)
            .map(|n| (n.joints_rad - s.joints_rad * 2.0 + samples[k - 1].joints_rad) / (dt * dt));
        for j in 0..6 {
            let r = v[j].abs();
            if r > speed.0 {
                speed = (r, j, s.time_s);
            }
            if r > limits.joint_speed_rad_s * (1.0 + 1e-9) && first[1].is_none() {
                first[1] = Some(s.time_s);
            }
            if let Some(a) = a {
                let r = a[j].abs();
                if r > accel.0 {
                    accel = (r, j, s.time_s);
                }
                if r > limits.joint_acceleration_rad_s2 * (1.0 + 1e-9) && first[2].is_none() {
                    first[2] = Some(s.time_s);
                }
            }
        }
    }
    (closest, speed, accel, first)
}

/// Property (the checks pass over samples whose joints stand still, e.g. the holds at
/// ready): the closest joint limit and the peak joint speed and acceleration (value,
/// joint, time) are those of visiting every sample by hand, on every plan; and with
/// the limits tightened until each check fails, the plan is refused at the first
/// sample the hand count finds breaking it (unless another check fails earlier).
#[test]
fn joint_checks_skipping_still_samples_match_a_visit_of_every_sample() {
    for (name, cell, req, p) in plans() {
        let (closest, speed, accel, _) = joint_checks_by_hand(&cell, &req.limits, &p.samples);
        let r = &p.report;
        assert_eq!(r.closest_joint_limit, closest, "{name}");
        assert_eq!(r.peak_joint_speed, speed, "{name}");
        assert_eq!(r.peak_joint_acceleration, accel, "{name}");
        for (kind, limits) in [
            (
                plan::CheckKind::JointLimits,
                Limits {
                    joint_margin_rad: closest.0 + 0.01,
                    ..req.limits
                },
            ),
            (
                plan::CheckKind::JointSpeed,
                Limits {
                    joint_speed_rad_s: 0.5 * speed.0,
                    ..req.limits
                },
            ),
            (
                plan::CheckKind::JointAcceleration,
                Limits {
                    joint_acceleration_rad_s2: 0.5 * accel.0,
                    ..req.limits
                },
            ),
        ] {
            let (_, _, _, first) = joint_checks_by_hand(&cell, &limits, &p.samples);
            let i = match kind {
                plan::CheckKind::JointLimits => 0,
                plan::CheckKind::JointSpeed => 1,
                _ => 2,
            };
            let expected = first[i].expect("the tightened limit is broken somewhere");
            let (certified, _) = both(&cell, &limits, &p.samples);
            let e = certified.expect_err("the tightened limit fails");
            let c = e.check().expect("a check failure");
            // Another check may fail earlier (they are independent); this one is
            // reported only when it is the earliest.
            if c.check == kind {
                assert_eq!(c.time_s, expected, "{name} {kind:?}");
            } else {
                assert!(c.time_s <= expected, "{name} {kind:?}: {e}");
            }
        }
    }
}
