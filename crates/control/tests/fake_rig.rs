//! The controller end to end against the fake rig: the loop's signs and units on a
//! compliant surface, and every safe-stop path.

use arm::model::Frame;
use arm::motor::{joints_from_pulses, motor_pulses};
use arm::{IkError, JointVector, SerialArm, forward_kinematics};
use control::testing::{self, FakeRig};
use control::{
    Controller, ControllerSettings, ForceLaw, ForceLoopActivation, ForceSetpoint, Reference,
    SafeStopPhase, Status, Stop, StopReason, TickReport, WrenchComponent,
};
use hw::{ArmCommand, Clock, Rig, Wrench};
use nalgebra::{UnitQuaternion, Vector3};

/// A comfortable, non-singular A465 configuration (user joints, rad).
const Q0: [f64; 6] = [0.1, 0.3, -1.2, 0.05, -0.4, 0.1];

fn arm() -> SerialArm {
    SerialArm::crs_a465()
}

/// Q0 rounded to whole encoder pulses, so that the encoders read it exactly.
fn q0(arm: &SerialArm) -> JointVector {
    joints_from_pulses(arm, &motor_pulses(arm, &JointVector::from(Q0)).unwrap())
}

/// A reference that stays where the arm starts.
fn still(arm: &SerialArm) -> impl Fn(f64) -> Reference {
    let pose = forward_kinematics(arm, &q0(arm));
    move |t| Reference {
        time_s: t,
        position_mm: pose.translation.vector,
        orientation: pose.rotation,
        expected_contact: false,
        force_setpoint_on: true,
    }
}

/// Runs ticks on the 2 ms grid until `until_s` or the pass stops; the reports and
/// the stop, if any.
fn run<R: Rig>(
    controller: &mut Controller,
    rig: &mut R,
    reference: impl Fn(f64) -> Reference,
    until_s: f64,
) -> (Vec<TickReport>, Option<Stop>) {
    let period = controller.settings().period_s;
    let mut reports = Vec::new();
    let mut k = 0u64;
    loop {
        let t = k as f64 * period;
        if t > until_s {
            return (reports, None);
        }
        rig.wait_until(t);
        match controller.tick(rig, &reference(t)) {
            Ok(r) => reports.push(r),
            Err(stop) => return (reports, Some(stop)),
        }
        k += 1;
    }
}

/// The sensor reading (load of the tool on the sensor, sensor = tool axes) when the
/// tool applies `force_world` to the workpiece: the workpiece pushes back with
/// `−force_world`, which is what the sensor carries.
fn reading_for(force_world: Vector3<f64>, tool: &Frame) -> Wrench {
    Wrench {
        force: tool.rotation.transpose() * (-force_world),
        moment: Vector3::zeros(),
    }
}

#[test]
fn zero_force_error_keeps_p_o_on_s_p() {
    // Protects Eq. 3.6b's link: when the measured force equals the setpoint every
    // force law outputs nothing and p_o = S_p (to the calibration's rounding).
    let arm = arm();
    for law in testing::one_of_each_law() {
        let mut settings = ControllerSettings::thesis_table_5_6();
        settings.force_law = [law; 3];
        let mut c = Controller::new(&arm, settings).unwrap();
        let s_f = c.force_setpoint();
        // Whole pulses: the controller's forward kinematics sees the rig's true
        // orientation, so the scripted force comes back without quantisation error.
        let mut rig = FakeRig::new(&arm, q0(&arm), move |_, tool: &Frame| {
            reading_for(s_f, tool)
        });
        let (reports, stop) = run(&mut c, &mut rig, still(&arm), 2.0);
        assert!(stop.is_none());
        for r in &reports {
            assert!(
                (r.f - r.s_f).norm() < 1e-9,
                "{law:?}: f {} vs S_f {}",
                r.f,
                r.s_f
            );
            assert!(
                (r.p_o - r.s_p).norm() < 1e-6,
                "{law:?}: p_o {} vs S_p {}",
                r.p_o,
                r.s_p
            );
            assert!(r.force_loop_active);
        }
        // Ideal joints at rest on the set-point: the tool stays on S_p.
        let last = reports.last().unwrap();
        assert!((last.p - last.s_p).norm() < 0.01, "{law:?}: p {}", last.p);
    }
}

#[test]
fn the_setpoints_are_eq_3_5() {
    // Protects the controller's Eq. 3.5 setpoint: +5, 0, −8.66 N at 10 N and 30°.
    let c = Controller::new(&arm(), ControllerSettings::thesis_table_5_6()).unwrap();
    let s = c.force_setpoint();
    assert!((s - Vector3::new(5.0, 0.0, -8.660254)).norm() < 1e-6, "{s}");
}

/// A horizontal surface at height `z_s` (world, mm) with stiffness `k` (N/mm).
fn surface(z_s: f64, k: f64) -> impl FnMut(f64, &Frame) -> Wrench {
    move |_, tool: &Frame| {
        let depth = z_s - tool.translation.z;
        let pressing = if depth > 0.0 { -k * depth } else { 0.0 };
        reading_for(Vector3::new(0.0, 0.0, pressing), tool)
    }
}

#[test]
fn pressing_on_a_compliant_surface_reaches_the_impedance_equilibrium() {
    // Protects the loop's signs and units end to end (e_f = S_f − f, u_f in N, K_t in
    // N/mm): FO on a k = 2 N/mm surface at S_p settles where
    // e = S_f/(1 + k/K_t), f_z = S_f − e; FOPI removes the error.
    let arm = arm();
    let start = forward_kinematics(&arm, &JointVector::from(Q0));
    let z_s = start.translation.vector.z;
    let (k, k_t, s_fz) = (2.0, 0.25, -10.0);
    for (law, expected_fz) in [
        (ForceLaw::Fo { tau_s: 0.5 }, s_fz - s_fz / (1.0 + k / k_t)),
        (
            ForceLaw::Fopi {
                kp_f: 1.0,
                ki_f: 1.0,
                tau_s: 0.5,
            },
            s_fz,
        ),
    ] {
        let mut settings = ControllerSettings::thesis_table_5_6();
        settings.force_law = [law; 3];
        settings.k_t = [k_t; 3];
        settings.setpoint = ForceSetpoint::Normal {
            normal_force_n: 10.0,
            contact_angle_rad: 0.0,
        };
        let mut c = Controller::new(&arm, settings).unwrap();
        let mut rig = FakeRig::new(&arm, JointVector::from(Q0), surface(z_s, k));
        let (reports, stop) = run(&mut c, &mut rig, still(&arm), 20.0);
        assert!(stop.is_none(), "{stop:?}");
        let last = reports.last().unwrap();
        assert!(
            (last.f.z - expected_fz).abs() < 0.05,
            "{law:?}: f_z {} vs {expected_fz}",
            last.f.z
        );
        assert!(last.contact && last.p.z < z_s);
    }
}

#[test]
fn the_force_loop_can_wait_for_contact_or_stay_off() {
    // Protects the activation setting: OnContact keeps p_o = S_p until |f| passes the
    // threshold and then acts; Never keeps p_o = S_p throughout.
    let arm = arm();
    let start = forward_kinematics(&arm, &JointVector::from(Q0));
    let z0 = start.translation.vector.z;
    // The plan goes 5 mm into a surface 2 mm below the start, over 1 s.
    let plan = move |t: f64| Reference {
        time_s: t,
        position_mm: start.translation.vector - Vector3::new(0.0, 0.0, 5.0 * t.min(1.0)),
        orientation: start.rotation,
        expected_contact: true,
        force_setpoint_on: true,
    };
    for activation in [ForceLoopActivation::OnContact, ForceLoopActivation::Never] {
        let mut settings = ControllerSettings::thesis_table_5_6();
        settings.activation = activation;
        let mut c = Controller::new(&arm, settings).unwrap();
        let mut rig = FakeRig::new(&arm, JointVector::from(Q0), surface(z0 - 2.0, 2.0));
        let (reports, _) = run(&mut c, &mut rig, plan, 2.0);
        let first_contact = reports.iter().position(|r| r.contact);
        let first_contact = first_contact.expect("the plan reaches the surface");
        for r in &reports[..first_contact] {
            assert!(!r.force_loop_active && (r.p_o - r.s_p).norm() == 0.0);
        }
        let acted = reports[first_contact..]
            .iter()
            .any(|r| (r.p_o - r.s_p).norm() > 0.1);
        assert_eq!(
            acted,
            activation == ForceLoopActivation::OnContact,
            "{activation:?}"
        );
    }
}

/// Runs a still pass whose sensor reads `fault` from 0.1 s on; the stop and reports.
fn pass_with_fault(fault: Wrench) -> (Vec<TickReport>, Option<Stop>, Controller) {
    let arm = arm();
    let mut c = Controller::new(&arm, ControllerSettings::thesis_table_5_6()).unwrap();
    let s_f = c.force_setpoint();
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), move |t, tool: &Frame| {
        if t >= 0.1 {
            fault
        } else {
            reading_for(s_f, tool)
        }
    });
    let (reports, stop) = run(&mut c, &mut rig, still(&arm), 5.0);
    (reports, stop, c)
}

/// Reasons compared by their debug text, so a NaN value compares equal to itself.
fn same(a: &StopReason, b: &StopReason) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn assert_safe_stop(reports: &[TickReport], stop: Option<Stop>, reason: StopReason) {
    let stop = stop.expect("the pass must stop");
    assert!(
        same(&stop.reason, &reason),
        "{:?} vs {reason:?}",
        stop.reason
    );
    assert!(
        (stop.time_s - 0.1).abs() < 1e-9,
        "stopped at {}",
        stop.time_s
    );
    let phases: Vec<_> = reports
        .iter()
        .filter_map(|r| match r.status {
            Status::SafeStop { reason: why, phase } => {
                assert!(same(&why, &reason), "{why:?} vs {reason:?}");
                Some(phase)
            }
            Status::Running => None,
        })
        .collect();
    assert_eq!(phases.first(), Some(&SafeStopPhase::Hold));
    assert!(phases.contains(&SafeStopPhase::Retract));
    assert_eq!(phases.last(), Some(&SafeStopPhase::Done));
    for r in reports {
        assert!(r.volts.iter().all(|v| v.is_finite() && v.abs() <= 10.0));
        assert!(r.joint_setpoints_rad.iter().all(|q| q.is_finite()));
    }
}

#[test]
fn a_nan_reading_ends_in_the_safe_stop_with_its_reason() {
    // Protects the non-finite-reading check: NaN on Fx stops the pass, says so,
    // and no NaN reaches the joints or the volts.
    let nan = Wrench {
        force: Vector3::new(f64::NAN, 0.0, 0.0),
        moment: Vector3::zeros(),
    };
    let (reports, stop, _) = pass_with_fault(nan);
    let reason = stop.unwrap().reason;
    assert!(matches!(reason, StopReason::NonFiniteReading { what: "Fx", value } if value.is_nan()));
    assert_safe_stop(&reports, stop, reason);
}

#[test]
fn a_300_newton_spike_ends_in_the_safe_stop() {
    // Protects the range check: 300 N on the sensor's z (range 200 N) stops the pass.
    let spike = Wrench {
        force: Vector3::new(0.0, 0.0, 300.0),
        moment: Vector3::zeros(),
    };
    let (reports, stop, _) = pass_with_fault(spike);
    let reason = stop.unwrap().reason;
    match reason {
        StopReason::ForceOutOfRange {
            component,
            value,
            range,
        } => {
            assert_eq!(component, WrenchComponent::Fz);
            assert!((value - 300.0).abs() < 1e-9 && range == 200.0);
        }
        other => panic!("wrong reason {other:?}"),
    }
    assert!(
        reason.to_string().starts_with("force sensor Fz is ")
            && reason.to_string().ends_with("beyond its range ±200"),
        "{reason}"
    );
    assert_safe_stop(&reports, stop, reason);
}

#[test]
fn an_unreachable_setpoint_stops_with_the_ik_failure() {
    // Protects the IK check: S_p 2 m away is out of reach, and the stop says so.
    let arm = arm();
    let mut c = Controller::new(&arm, ControllerSettings::thesis_table_5_6()).unwrap();
    let s_f = c.force_setpoint();
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), move |_, tool: &Frame| {
        reading_for(s_f, tool)
    });
    let base = still(&arm);
    let plan = move |t: f64| {
        let mut r = base(t);
        if t >= 0.1 {
            r.position_mm = Vector3::new(2000.0, 0.0, 500.0);
        }
        r
    };
    let (reports, stop) = run(&mut c, &mut rig, plan, 5.0);
    let reason = stop.unwrap().reason;
    assert!(
        matches!(
            reason,
            StopReason::InverseKinematics(IkError::OutOfReach { .. })
        ),
        "{reason:?}"
    );
    assert_safe_stop(&reports, stop, reason);
}

#[test]
fn a_non_finite_reference_stops_the_pass() {
    // Protects the reference check: a NaN S_p never reaches the IK.
    let arm = arm();
    let mut c = Controller::new(&arm, ControllerSettings::thesis_table_5_6()).unwrap();
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), |_, _: &Frame| {
        Wrench::default()
    });
    let base = still(&arm);
    let plan = move |t: f64| {
        let mut r = base(t);
        if t >= 0.1 {
            r.position_mm.y = f64::NAN;
        }
        r
    };
    let (reports, stop) = run(&mut c, &mut rig, plan, 5.0);
    let reason = stop.unwrap().reason;
    assert!(
        matches!(reason, StopReason::NonFiniteReference { what: "S_p y", .. }),
        "{reason:?}"
    );
    assert_safe_stop(&reports, stop, reason);
}

#[test]
fn the_retract_moves_away_from_the_surface() {
    // Protects the safe stop's motion: after a fault in contact the tool holds, then
    // rises the retract distance, leaves the surface and ends held there.
    let arm = arm();
    let start = forward_kinematics(&arm, &JointVector::from(Q0));
    let z_s = start.translation.vector.z;
    let mut settings = ControllerSettings::thesis_table_5_6();
    settings.force_law = [ForceLaw::Fo { tau_s: 0.3 }; 3];
    settings.setpoint = ForceSetpoint::Normal {
        normal_force_n: 10.0,
        contact_angle_rad: 0.0,
    };
    let mut c = Controller::new(&arm, settings).unwrap();
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), surface(z_s, 2.0));
    let (pressing, stop) = run(&mut c, &mut rig, still(&arm), 3.0);
    assert!(stop.is_none());
    let before = *pressing.last().unwrap();
    assert!(
        before.contact && before.f.z < -5.0,
        "not pressing: {}",
        before.f
    );
    c.request_safe_stop();
    let t0 = 3.0 + 0.002;
    let period = c.settings().period_s;
    let reference = still(&arm);
    let mut reports = Vec::new();
    let mut stop = None;
    for k in 0..3000 {
        let t = t0 + k as f64 * period;
        rig.wait_until(t);
        match c.tick(&mut rig, &reference(t)) {
            Ok(r) => reports.push(r),
            Err(s) => {
                stop = Some(s);
                break;
            }
        }
    }
    assert_eq!(stop.map(|s| s.reason), Some(StopReason::Requested));
    let held_z = reports[0].p.z;
    // Hold: 0.2 s without moving off the surface by more than the servo's settling.
    for r in reports.iter().take(90) {
        assert!(
            (r.p.z - held_z).abs() < 0.5,
            "moved during hold: {}",
            r.p.z - held_z
        );
    }
    // Retract: the tool rises (within the servo's lag) and never goes deeper.
    let mut highest = held_z;
    for r in &reports {
        assert!(r.p.z > held_z - 0.5, "went deeper: {}", r.p.z);
        assert!(r.p.z >= highest - 0.05, "came back down");
        highest = highest.max(r.p.z);
    }
    let last = reports.last().unwrap();
    assert!(
        last.p.z - held_z > 29.0,
        "rose only {} mm",
        last.p.z - held_z
    );
    assert!(
        !last.contact && last.f.norm() < 1e-6,
        "still touching: {}",
        last.f
    );
    // The orientation is held while retracting.
    let q_start = UnitQuaternion::from_matrix(
        &arm::kinematics::tool_frame(&arm, &reports[0].joints_rad).rotation,
    );
    let q_end = UnitQuaternion::from_matrix(&rig.tool_frame().rotation);
    assert!(q_start.angle_to(&q_end) < 1e-3);
}

#[test]
fn an_encoder_failure_stops_at_once_with_no_drive() {
    // Protects the hardware path: without encoders the controller sends 0 V and stops.
    let arm = arm();
    let mut c = Controller::new(&arm, ControllerSettings::thesis_table_5_6()).unwrap();
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), |_, _: &Frame| {
        Wrench::default()
    });
    let r = still(&arm);
    for k in 0..10 {
        c.tick(&mut rig, &r(k as f64 * 0.002)).unwrap();
    }
    rig.encoder_fault = true;
    let stop = c.tick(&mut rig, &r(0.02)).unwrap_err();
    assert!(matches!(
        stop.reason,
        StopReason::Hardware(hw::HwError::Fault { .. })
    ));
    assert_eq!(*rig.last_command(), ArmCommand::Voltage([0.0; 6]));
    rig.encoder_fault = false;
    assert!(
        c.tick(&mut rig, &r(0.022)).is_err(),
        "a halted pass stays stopped"
    );
    assert_eq!(*rig.last_command(), ArmCommand::Voltage([0.0; 6]));
}

#[test]
fn bad_settings_are_refused_with_the_gain_named() {
    // Protects construction-time validation of the controller's own settings.
    let arm = arm();
    let mut s = ControllerSettings::thesis_table_5_6();
    s.k_t[2] = 0.0;
    let e = Controller::new(&arm, s).unwrap_err();
    assert_eq!(
        e.to_string(),
        "K_t (z axis) is 0, allowed a finite number above 0 N/mm"
    );
    let mut s = ControllerSettings::thesis_table_5_6();
    s.force_law[0] = ForceLaw::Fo { tau_s: -2.45 };
    let e = Controller::new(&arm, s).unwrap_err();
    assert!(e.to_string().starts_with("tau (x axis) is -2.45"), "{e}");
    let mut s = ControllerSettings::thesis_table_5_6();
    s.force_law[2] = ForceLaw::bw(2000.0);
    let e = Controller::new(&arm, s).unwrap_err();
    assert!(e.to_string().starts_with("f_p (z axis) is 2000"), "{e}");
    let mut s = ControllerSettings::thesis_table_5_6();
    s.period_s = f64::NAN;
    assert!(Controller::new(&arm, s).is_err());
}

#[test]
fn a_frozen_sensor_stops_the_pass() {
    // Protects the stale-reading check: a sensor that returns the same six values
    // for more than `frozen_reading_ticks` ticks ends the pass in the safe stop
    // with FrozenReading, at the tick the limit is passed.
    let arm = SerialArm::crs_a465();
    let settings = ControllerSettings::thesis_table_5_6();
    let mut c = Controller::new(&arm, settings).unwrap();
    let stuck = Wrench {
        force: nalgebra::Vector3::new(0.5, 0.0, -1.0),
        moment: nalgebra::Vector3::zeros(),
    };
    let mut rig = FakeRig::new(&arm, JointVector::from(Q0), move |_, _| stuck);
    rig.sensor_frozen = true;
    let (reports, _) = run(&mut c, &mut rig, still(&arm), 1.0);
    let first_stop = reports
        .iter()
        .position(|r| {
            matches!(
                r.status,
                Status::SafeStop {
                    reason: StopReason::FrozenReading { .. },
                    ..
                }
            )
        })
        .expect("the frozen sensor must stop the pass");
    assert_eq!(first_stop, 25, "25 repeats after the first reading");
}

#[test]
fn an_overrange_reading_can_be_let_through_but_nan_never() {
    // Protects `stop_on_overrange = false`: a 300 N reading no longer stops the pass
    // (the thesis's rig had no range stop), while a NaN still does.
    let arm = SerialArm::crs_a465();
    let mut settings = ControllerSettings::thesis_table_5_6();
    settings.stop_on_overrange = false;
    for (force, stops) in [(300.0, false), (f64::NAN, true)] {
        let mut c = Controller::new(&arm, settings).unwrap();
        let w = Wrench {
            force: nalgebra::Vector3::new(0.0, 0.0, force),
            moment: nalgebra::Vector3::zeros(),
        };
        let mut rig = FakeRig::new(&arm, JointVector::from(Q0), move |_, _| w);
        let (reports, _) = run(&mut c, &mut rig, still(&arm), 0.1);
        let stopped = reports.iter().any(|r| r.status != Status::Running);
        assert_eq!(stopped, stops, "force {force}");
    }
}
