//! Properties of the simulated cell as a plant: servo dynamics, determinism, contact
//! equilibrium, encoders, position mode, saturation, the no-bowl tool, command checks.
mod common;

use arm::dynamics::{Wrench as ArmWrench, gravity_torques, mass_matrix};
use arm::kinematics::jacobian;
use arm::model::JointVector;
use cell::sander::{OrbitalMotion, SanderModel};
use common::*;
use hw::{ArmCommand, Clock, ForceSensor, HwError, Robot};
use nalgebra::Vector3;
use sim::SimCell;

fn no_bowl(seed: u64) -> sim::SimConfig {
    let mut c = thesis(seed);
    c.workpiece = None;
    c
}

/// Voltages for joint torques `tau` (N·m, joint space), checked within ±10 V.
fn volts(cell: &SimCell, tau: &JointVector) -> [f64; 6] {
    let v = cell.dynamics().voltage_from_joint_torque(tau);
    let mut out = [0.0; 6];
    for i in 0..6 {
        out[i] = v[i].clamp(-hw::MAX_MOTOR_VOLTAGE, hw::MAX_MOTOR_VOLTAGE);
    }
    out
}

#[test]
fn joint_servo_step_matches_its_linearised_model() {
    // Protects the drive chain of one joint (rotor inertia through the gear, the
    // voltage → torque gain K·r, viscous + Coulomb friction, encoder on the motor):
    // a voltage-mode PD of our own on the waist joint (others held) follows the
    // second-order model J θ̈ = K r (K_p e − K_d θ̇) − B θ̇ − F_c sat(θ̇), with
    // J = M₁₁ + I_rotor r².
    let mut cell = SimCell::new(&no_bowl(3)).unwrap();
    let q0 = encoder_joints(&mut cell);
    let j = mass_matrix(cell.dynamics(), &q0).unwrap()[(0, 0)] + cell.drives().motor_inertia()[0];
    let kr = cell.drives().torque_per_volt()[0];
    let (b, fc) = (cell.drives().viscous()[0], cell.drives().coulomb()[0]);
    let (wn, zeta) = (std::f64::consts::TAU * 2.0, 0.9);
    let kp = j * wn * wn / kr; // V/rad
    let kd = (2.0 * zeta * wn * j - b) / kr; // V·s/rad
    let step = 0.2;
    let target = q0 + JointVector::new(step, 0.0, 0.0, 0.0, 0.0, 0.0);
    let period = 2e-3;
    let mut prev = q0;
    let mut sim_traj = Vec::new();
    for k in 1..=750 {
        let q = encoder_joints(&mut cell);
        let qd = (q - prev) / period;
        prev = q;
        // Hold joints 2–6 with a stiff PD plus gravity feed-forward; joint 1 gets the PD.
        let g = gravity_torques(cell.dynamics(), &q).unwrap();
        let mut v = volts(&cell, &g);
        for i in 1..6 {
            v[i] = (v[i] + 400.0 * (target[i] - q[i]) - 8.0 * qd[i]).clamp(-10.0, 10.0);
        }
        v[0] = kp * (target[0] - q[0]) - kd * qd[0];
        assert!(v[0].abs() < 10.0, "the test PD must stay linear: {}", v[0]);
        cell.send(&ArmCommand::Voltage(v)).unwrap();
        cell.wait_until(k as f64 * period);
        sim_traj.push(cell.plant_state().q[0] - q0[0]);
    }
    // The model, integrated finely (RK4, 0.1 ms), with the plant's friction law.
    let eps = 1e-3;
    let rhs = |x: f64, w: f64| {
        let tau = kr * (kp * (step - x) - kd * w) - b * w - fc * w / (w * w + eps * eps).sqrt();
        (w, tau / j)
    };
    let (mut x, mut w) = (0.0f64, 0.0f64);
    let dt = 1e-4;
    let mut worst = 0.0f64;
    for (k, s) in sim_traj.iter().enumerate() {
        for _ in 0..20 {
            let (a1, b1) = rhs(x, w);
            let (a2, b2) = rhs(x + 0.5 * dt * a1, w + 0.5 * dt * b1);
            let (a3, b3) = rhs(x + 0.5 * dt * a2, w + 0.5 * dt * b2);
            let (a4, b4) = rhs(x + dt * a3, w + dt * b3);
            x += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            w += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        let _ = k;
        worst = worst.max((s - x).abs());
    }
    println!("worst deviation {:.4} rad of a {step} rad step", worst);
    assert!(worst < 0.03 * step, "worst deviation {worst} rad");
    // Coulomb friction leaves F_c/(K r K_p) ≈ 10 % of the step to creep off slowly;
    // the model and the plant agree on that too (checked above).
    assert!(*sim_traj.last().unwrap() > 0.85 * step);
}

/// A short sanding run on a seeded true bowl; returns every raw sample and encoder
/// reading at 500 Hz.
fn sanding_record(seed: u64) -> Vec<([f64; 6], [i64; 6])> {
    let config = thesis(seed);
    let probe = SimCell::new(&config).unwrap();
    let bowl = probe.bowl().unwrap().clone();
    let start = joints_for(&probe, &above_bottom(&bowl, 2.0));
    let press = joints_for(&probe, &above_bottom(&bowl, -0.2));
    let mut cell = cell_at(config, start);
    cell.send(&ArmCommand::Position(press)).unwrap();
    let mut out = Vec::new();
    for k in 1..=150 {
        cell.wait_until(k as f64 * 2e-3);
        out.push((
            cell.read_raw().unwrap().channels,
            cell.read_encoders().unwrap().pulses,
        ));
    }
    assert!(
        cell.events().contact_steps > 0,
        "the run must touch the bowl"
    );
    out
}

#[test]
fn equal_seeds_give_bit_identical_readings_and_different_seeds_differ() {
    // Protects determinism: no wall clock, no unseeded randomness, no order dependence.
    let a = sanding_record(5);
    let b = sanding_record(5);
    assert!(a == b, "equal seeds must give identical readings");
    let c = sanding_record(6);
    assert!(a != c, "different seeds must give different readings");
}

#[test]
fn pressing_with_a_known_force_reads_it_and_gives_the_predicted_penetration() {
    // Protects static contact equilibrium through the whole plant: joint torques
    // g(q) − Jᵀ F push the pad on the flat of a perfect bowl with 10 N (orbit off);
    // after settling, the calibrated, gravity-compensated sensor reads −10 N (world z,
    // DESIGN §3) and the pad sinks by F/(k A), k = (1/k_foam + 1/k_wood)⁻¹. The torques
    // use the plant's true link angles: the test is of the plant, not of an estimator.
    let sander = SanderModel {
        orbit: OrbitalMotion {
            speed_rpm: 0.0,
            // A stopped orbit still offsets the pad by half its diameter; centre it.
            orbit_diameter: 0.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut config = perfect_bowl_config(2, sander);
    // Without Coulomb friction the arm settles exactly where the torques balance; with
    // it, friction may hold a residual of up to F_c per joint (physics, not error).
    for j in config.dynamics.joints.iter_mut() {
        j.coulomb_nm = 0.0;
    }
    let probe = SimCell::new(&config).unwrap();
    let bowl = probe.bowl().unwrap().clone();
    let start = joints_for(&probe, &above_bottom(&bowl, 1.0));
    let mut cell = cell_at(config, start);
    cell.wait_until(0.2);
    let push = ArmWrench::force(Vector3::new(0.0, 0.0, 10.0)); // wood on tool, N
    let mut prev = encoder_joints(&mut cell);
    let mut sum = Vector3::zeros();
    let mut n = 0.0;
    let (mut plant_sum, mut pen_sum) = (Vector3::zeros(), 0.0);
    for k in 1..=2500 {
        let q_enc = encoder_joints(&mut cell);
        let qd = (q_enc - prev) / 2e-3;
        prev = q_enc;
        let q = cell.plant_state().q;
        let jac = jacobian(cell.arm(), &q);
        let f = Vector3::new(push.force_n.x, push.force_n.y, push.force_n.z);
        let jt_f = JointVector::from_fn(|i, _| {
            // Linear rows in mm/s per rad/s: N·mm per rad → N·m.
            (jac[(0, i)] * f.x + jac[(1, i)] * f.y + jac[(2, i)] * f.z) * 1e-3
        });
        let tau = gravity_torques(cell.dynamics(), &q).unwrap() - jt_f - qd * 3.0;
        let v = volts(&cell, &tau);
        cell.send(&ArmCommand::Voltage(v)).unwrap();
        cell.wait_until(0.2 + k as f64 * 2e-3);
        if k > 2250 {
            sum += force_on_workpiece_world(&mut cell);
            plant_sum += cell.probe().contact.force;
            pen_sum += cell.probe().contact.max_penetration;

            n += 1.0;
        }
    }
    let mean = sum / n;
    let plant = plant_sum / n;
    let penetration = pen_sum / n;
    println!("sensor {mean:?}, plant {plant:?}, penetration {penetration} mm");
    assert!(
        (mean - Vector3::new(0.0, 0.0, -10.0)).norm() < 0.1,
        "sensor reads {mean:?}"
    );
    assert!(
        (mean + plant).norm() < 0.05,
        "sensor {mean:?} vs plant {plant:?}"
    );
    let k = 1.0 / (1.0 / 0.01 + 1.0 / cell::WoodProperties::MEAN.stiffness);
    let area = std::f64::consts::PI * 38.0 * 38.0;
    let predicted = plant.norm() / (k * area);
    assert!(
        (penetration - predicted).abs() < 0.02 * predicted,
        "penetration {penetration} mm, predicted {predicted} mm"
    );
}

#[test]
fn encoders_report_integer_motor_pulses_consistent_with_arm_motor() {
    // Protects encoder quantisation: pulses are arm::motor's rounding of the MOTOR-side
    // angle (not the link angle), and decode to within half a pulse of it.
    let mut cell = SimCell::new(&no_bowl(1)).unwrap();
    let target = cell.arm().ready_position() + JointVector::new(0.1, -0.2, 0.15, 0.3, -0.4, 0.5);
    cell.send(&ArmCommand::Position(target)).unwrap();
    let per_rad = cell.arm().transmission().pulses_per_rad();
    for k in 1..=100 {
        cell.wait_until(k as f64 * 5e-3);
        let reading = cell.read_encoders().unwrap();
        let motor_q = cell.encoder_joints();
        let expected = arm::motor::motor_pulses(cell.arm(), &motor_q).unwrap();
        assert_eq!(reading.pulses, expected);
        let decoded = arm::motor::joints_from_pulses(cell.arm(), &reading.pulses);
        let c = cell.drives().coupling();
        let err = c * (decoded - motor_q);
        for i in 0..6 {
            assert!(err[i].abs() * per_rad[i].abs() <= 0.5 + 1e-9, "joint {i}");
        }
        assert_eq!(reading.time_s, cell.now_s());
    }
    // The link side differs from the encoders by the gear deflection under gravity.
    let link = cell.plant_state().q;
    assert!((link - cell.encoder_joints()).amax() > 1e-5);
}

#[test]
fn position_mode_reaches_its_set_points() {
    // Protects the arm's own servo: encoders settle on the set-point, links within the
    // gravity deflection of the gears.
    let mut cell = SimCell::new(&no_bowl(1)).unwrap();
    let target = cell.arm().ready_position() + JointVector::new(0.3, -0.25, 0.2, 0.4, -0.3, 0.6);
    cell.send(&ArmCommand::Position(target)).unwrap();
    cell.wait_until(2.0);
    let enc = encoder_joints(&mut cell);
    assert!((enc - target).amax() < 1e-3, "encoders {:?}", enc - target);
    assert!((cell.plant_state().q - target).amax() < 5e-3);
    assert!(cell.plant_state().v.amax() < 1e-3);
}

#[test]
fn holding_the_inertia_for_2_ms_tracks_rebuilding_it_every_step() {
    // Protects `SimConfig::inertia_refresh_s`: every joint stepped at once by 0.02–0.06
    // rad under the arm's own servo, whose response peaks near 2 rad/s (three times the
    // plan's joint-speed limit), with M(q) rebuilt every 2 ms and every step: the link
    // angles stay within 2e-5 rad of each other (measured 1.1e-5) and the speeds within
    // 0.2 % of the peak (0.16 %). The difference grows with the square of the speed
    // (8.6e-4 rad for the 0.6 rad step of `position_mode_reaches_its_set_points`, whose
    // wrist peaks at 15 rad/s, five times the A465's rating).
    let run = |refresh: f64| {
        let mut config = no_bowl(1);
        config.inertia_refresh_s = refresh;
        let mut cell = SimCell::new(&config).unwrap();
        let target =
            cell.arm().ready_position() + JointVector::new(0.03, -0.025, 0.02, 0.04, -0.03, 0.06);
        cell.send(&ArmCommand::Position(target)).unwrap();
        let mut out = Vec::new();
        for k in 1..=500 {
            cell.wait_until(k as f64 * 2e-3);
            out.push((cell.plant_state().q, cell.plant_state().v));
        }
        out
    };
    let (held, fresh) = (run(sim::DEFAULT_INERTIA_REFRESH_S), run(0.0));
    let (mut dq, mut dv, mut vmax) = (0.0f64, 0.0f64, 0.0f64);
    for ((qa, va), (qb, vb)) in held.iter().zip(&fresh) {
        dq = dq.max((qa - qb).amax());
        dv = dv.max((va - vb).amax());
        vmax = vmax.max(vb.amax());
    }
    println!("largest |Δq| {dq:e} rad, |Δq̇| {dv:e} rad/s (peak speed {vmax:.2} rad/s)");
    assert!(vmax > 1.0, "the move must be fast: {vmax}");
    assert!(dq < 2e-5, "link angles differ by {dq:e} rad");
    assert!(dv < 2e-3 * vmax, "link speeds differ by {dv:e} rad/s");
    // A refresh interval outside [0, 0.01] s is refused by name.
    let mut bad = no_bowl(1);
    bad.inertia_refresh_s = -1.0;
    let err = SimCell::new(&bad).unwrap_err().to_string();
    assert!(err.contains("inertia refresh"), "{err}");
}

#[test]
fn amplifiers_saturate_at_10_volts() {
    // Protects voltage saturation: the hw layer refuses > 10 V, and the position servo's
    // drive torque never exceeds |K r|·10 V, so a big step is acceleration-limited.
    let mut cell = SimCell::new(&no_bowl(1)).unwrap();
    let err = cell
        .send(&ArmCommand::Voltage([0.0, 0.0, 10.5, 0.0, 0.0, 0.0]))
        .unwrap_err();
    assert!(matches!(err, HwError::InvalidCommand { joint: 3, .. }));
    let target = cell.arm().ready_position() + JointVector::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    cell.send(&ArmCommand::Position(target)).unwrap();
    let limit = (cell.drives().torque_per_volt()[0] * 10.0).abs();
    let mut peak: f64 = 0.0;
    for _ in 0..2000 {
        cell.step().unwrap();
        peak = peak.max(cell.probe().step.motor_torque[0].abs());
    }
    assert!(cell.events().saturated_steps > 0);
    assert!(
        peak <= limit * (1.0 + 1e-12),
        "peak drive torque {peak} N·m over {limit}"
    );
}

#[test]
fn without_a_bowl_the_tool_feels_only_its_weight() {
    // Protects the sensor mechanics and the "no bowl" cell: at rest the calibrated
    // reading is the weight of the tool below the gauge, m·g up in the world, whatever
    // the wrist orientation, and its moment is c × m g.
    let mut cell = SimCell::new(&no_bowl(4)).unwrap();
    let m = cell.sensor_model().tool().mass;
    for (k, wrist) in [(1, 0.0), (2, 0.7), (3, -1.1)] {
        let target =
            cell.arm().ready_position() + JointVector::new(0.0, 0.0, 0.0, 0.4 * wrist, wrist, 0.3);
        cell.send(&ArmCommand::Position(target)).unwrap();
        cell.wait_until(1.5 * k as f64);
        let mut f = Vector3::zeros();
        let mut mo = Vector3::zeros();
        for i in 0..50 {
            cell.wait_until(1.5 * k as f64 + i as f64 * 2e-3);
            let (_, w) = cell.read_wrench().unwrap();
            f += cell.sensor_rotation() * w.force / 50.0;
            mo += w.moment / 50.0;
        }
        assert!(
            (f - Vector3::new(0.0, 0.0, m * 9.81)).norm() < 0.03,
            "force {f:?} at wrist {wrist}"
        );
        let r = cell.sensor_rotation();
        let g_sensor = r.transpose() * Vector3::new(0.0, 0.0, m * 9.81);
        let expected = cell.sensor_model().tool().com.cross(&g_sensor);
        assert!(
            (mo - expected).norm() < 2.0,
            "moment {mo:?} vs {expected:?} N·mm"
        );
        assert_eq!(cell.events().contact_steps, 0);
    }
}

#[test]
fn invalid_commands_are_rejected_without_touching_the_state() {
    // Protects command validation: NaN, out-of-range voltages and out-of-limit
    // positions come back as hw errors, and the run continues exactly as if they had
    // never been sent.
    let mut a = SimCell::new(&no_bowl(9)).unwrap();
    let mut b = SimCell::new(&no_bowl(9)).unwrap();
    let good = ArmCommand::Position(a.arm().ready_position() + JointVector::repeat(0.05));
    a.send(&good).unwrap();
    b.send(&good).unwrap();
    a.wait_until(0.1);
    b.wait_until(0.1);
    let nan = a
        .send(&ArmCommand::Voltage([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]))
        .unwrap_err();
    assert!(
        matches!(nan, HwError::InvalidCommand { joint: 2, .. }),
        "{nan}"
    );
    let mut q = *a.arm().ready_position();
    q[4] = f64::NAN;
    assert!(a.send(&ArmCommand::Position(q)).is_err());
    let mut q = *a.arm().ready_position();
    q[1] = 2.0; // joint 2's limit is ±1.571 rad
    let e = a.send(&ArmCommand::Position(q)).unwrap_err();
    assert!(matches!(e, HwError::InvalidCommand { joint: 2, .. }), "{e}");
    assert!(
        a.send(&ArmCommand::Voltage([-11.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
            .is_err()
    );
    assert_eq!(a.command(), &good);
    a.wait_until(0.3);
    b.wait_until(0.3);
    assert_eq!(a.plant_state(), b.plant_state());
    assert_eq!(a.read_raw().unwrap(), b.read_raw().unwrap());
}

#[test]
fn invalid_parameters_are_rejected_by_name() {
    // Protects up-front validation: a bad physics step or gear stiffness names itself.
    let mut c = no_bowl(1);
    c.physics_step_s = f64::NAN;
    let e = SimCell::new(&c).unwrap_err().to_string();
    assert!(e.contains("physics step"), "{e}");
    let mut c = no_bowl(1);
    c.gears[3].stiffness_nm_per_rad = -5.0;
    let e = SimCell::new(&c).unwrap_err().to_string();
    assert!(e.contains("gear stiffness of joint 4"), "{e}");
}

#[test]
fn a_weak_chuck_reports_the_slip_as_an_event() {
    // Protects chuck monitoring: with too little vacuum for the sanding load, the first
    // slip is reported with its time, and the run goes on.
    let mut config = thesis(8);
    let chuck = &mut config.workpiece.as_mut().unwrap().chuck;
    chuck.vacuum = 1e-4; // 1.1 N of vacuum force
    chuck.ring_friction = 0.05; // slippery rings: ≈ 2 N of sliding capacity under load
    let probe = SimCell::new(&config).unwrap();
    let bowl = probe.bowl().unwrap().clone();
    let start = joints_for(&probe, &above_bottom(&bowl, 5.0));
    let press = joints_for(&probe, &above_bottom(&bowl, -0.3));
    let mut cell = cell_at(config, start);
    assert!(cell.events().chuck_slip.is_none(), "{:?}", cell.events());
    cell.send(&ArmCommand::Position(press)).unwrap();
    cell.wait_until(0.3);
    let (t, event) = cell.events().chuck_slip.expect("the weak chuck must slip");
    assert!(
        t > 0.0 && t <= 0.3 && event.load > event.capacity,
        "{t} {event:?}"
    );
    let strong = SimCell::new(&thesis(8)).unwrap();
    assert!(strong.events().chuck_slip.is_none());
}

#[test]
fn the_ball_transfer_unit_rolls_where_the_sander_rubs() {
    // Protects the BTU tool path: it touches the bowl, and its tangential force per unit
    // normal load is a small fraction of the sander's (thesis §5.1.4).
    let mut btu_config = thesis(12);
    btu_config.tool = sim::ToolConfig::btu(Default::default());
    let run = |config: sim::SimConfig| {
        let probe = SimCell::new(&config).unwrap();
        let bowl = probe.bowl().unwrap().clone();
        let mut p = above_bottom(&bowl, 2.0);
        p.translation.vector.x += 30.0;
        let start = joints_for(&probe, &p);
        p.translation.vector.z -= 2.5;
        let press = joints_for(&probe, &p);
        let mut cell = cell_at(config, start);
        cell.send(&ArmCommand::Position(press)).unwrap();
        cell.wait_until(0.5);
        let (mut n, mut t) = (0.0, 0.0);
        for k in 1..=100 {
            cell.wait_until(0.5 + k as f64 * 1e-3);
            n += cell.probe().contact.normal_force;
            t += cell.probe().contact.tangential_force;
        }
        (n / 100.0, t / 100.0)
    };
    let (n_btu, t_btu) = run(btu_config);
    let (n_sander, t_sander) = run(thesis(12));
    println!("BTU N {n_btu:.2} T {t_btu:.3}; sander N {n_sander:.2} T {t_sander:.3}");
    assert!(n_btu > 1.0 && n_sander > 1.0);
    assert!(t_btu / n_btu < 0.2 * t_sander / n_sander);
}
