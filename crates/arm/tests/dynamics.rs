//! Properties of the dynamics (issue 3): each test names what it protects.

use arm::dynamics::identification::{BaseParameters, SimulatedIdentification, identify_simulated};
use arm::dynamics::{
    ArmDynamics, DynamicModel, DynamicsError, Effects, ForceEstimator, Wrench, coriolis_matrix,
    forward_dynamics, gravity_torques, inverse_dynamics, kinetic_energy, mass_matrix,
    mass_matrix_derivatives, parameter_vector, potential_energy, regressor, rnea,
};
use arm::kinematics::{chain_frames, jacobian};
use arm::model::{JointVector, SerialArm};
use arm::pose::WorldCoordinates;
use nalgebra::{Matrix6, Vector3};
use proptest::prelude::*;

/// The A465 with the preset, but mounted tilted and off the world origin and with a
/// tool offset, so that every test also exercises the Base and Tool transforms.
fn tilted() -> ArmDynamics {
    let arm = SerialArm::crs_a465()
        .with_base(WorldCoordinates::from_array([120.0, -40.0, 25.0, 0.3, 0.4, -0.2]).to_pose())
        .with_tool(WorldCoordinates::from_array([150.0, 10.0, -20.0, 0.1, -0.2, 0.3]).to_pose());
    ArmDynamics::new(&arm, &DynamicModel::crs_a465()).unwrap()
}

fn upright() -> ArmDynamics {
    ArmDynamics::crs_a465()
}

fn jv(a: [f64; 6]) -> JointVector {
    JointVector::from(a)
}

/// A deterministic spread of states within the limits (no proptest shrinking needed).
fn states(n: usize, seed: u64) -> Vec<(JointVector, JointVector, JointVector)> {
    let mut rng = arm::dynamics::identification::SplitMix64::new(seed);
    let arm = SerialArm::crs_a465();
    (0..n)
        .map(|_| {
            let q = JointVector::from_fn(|j, _| {
                rng.uniform(arm.limits()[j].min_rad, arm.limits()[j].max_rad)
            });
            let v = JointVector::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let a = JointVector::from_fn(|_, _| rng.uniform(-5.0, 5.0));
            (q, v, a)
        })
        .collect()
}

fn max_abs(m: &Matrix6<f64>) -> f64 {
    m.abs().max()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn forward_dynamics_inverts_inverse_dynamics(
        q in proptest::array::uniform6(-3.0..3.0f64),
        v in proptest::array::uniform6(-3.0..3.0f64),
        a in proptest::array::uniform6(-10.0..10.0f64),
        f in proptest::array::uniform6(-50.0..50.0f64),
    ) {
        // Protects inverse ∘ forward = identity with every term on (gravity, rotors,
        // friction, an external wrench), on a tilted base with a tool.
        let d = tilted();
        let (q, v, a) = (jv(q), jv(v), jv(a));
        let w = Wrench { force_n: Vector3::new(f[0], f[1], f[2]), torque_nm: Vector3::new(f[3], f[4], f[5]) * 0.1 };
        let tau = inverse_dynamics(&d, &q, &v, &a, Effects::ALL, Some(&w)).unwrap();
        let back = forward_dynamics(&d, &q, &v, &tau, Effects::ALL, Some(&w)).unwrap();
        prop_assert!((back - a).abs().max() < 1e-8 * (1.0 + a.abs().max()), "{back} vs {a}");
        // And the rigid-body-only variants.
        let tau = inverse_dynamics(&d, &q, &v, &a, Effects::RIGID_BODY, None).unwrap();
        let back = forward_dynamics(&d, &q, &v, &tau, Effects::RIGID_BODY, None).unwrap();
        prop_assert!((back - a).abs().max() < 1e-7 * (1.0 + a.abs().max()), "{back} vs {a}");
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q in proptest::array::uniform6(-3.2..3.2f64)) {
        // Protects M(q) = Mᵀ ≻ 0 (kinetic energy is positive for any motion).
        let d = tilted();
        let m = mass_matrix(&d, &jv(q)).unwrap();
        prop_assert!(max_abs(&(m - m.transpose())) == 0.0);
        let e = m.symmetric_eigenvalues();
        prop_assert!(e.min() > 0.0, "eigenvalues {e}");
    }
}

#[test]
fn regressor_times_parameters_equals_newton_euler() {
    // Protects τ = Y(q, q̇, q̈) θ with θ the model's own parameters, for every term.
    for d in [upright(), tilted()] {
        let theta = parameter_vector(&d);
        for (q, v, a) in states(50, 7) {
            for effects in [Effects::ALL, Effects::INERTIAL] {
                let y = regressor(&d, &q, &v, &a, effects).unwrap();
                let effects_full = Effects {
                    friction: true,
                    ..effects
                };
                let tau = inverse_dynamics(&d, &q, &v, &a, effects_full, None).unwrap();
                let err = (y * theta - tau).abs().max();
                assert!(err < 1e-10 * (1.0 + tau.abs().max()), "err {err}");
            }
        }
    }
}

#[test]
fn mass_matrix_matches_link_jacobians_from_the_kinematics() {
    // Protects CRBA against an independent construction: M = Σ m J_vᵀ J_v + J_ωᵀ I_w J_ω
    // with each link's centre-of-mass Jacobian built from the kinematics module's frames.
    let d = tilted();
    let model = DynamicModel::crs_a465();
    let arm = d.arm().clone();
    let flange = arm::model::Frame::from_pose(arm.flange());
    for (q, _, _) in states(20, 3) {
        let frames = chain_frames(&arm, &q);
        let mut m = Matrix6::zeros();
        for k in 0..6 {
            let mut body = model.links[k];
            if k == 5 {
                body = body.combined(&model.payload.transformed(&flange));
            }
            let f = &frames.joints[k];
            let c = f.rotation * body.com_mm + f.translation; // mm, world
            let iw = f.rotation * body.inertia_kg_m2 * f.rotation.transpose();
            let mut jvel = nalgebra::Matrix3x6::zeros();
            let mut jw = nalgebra::Matrix3x6::zeros();
            for i in 0..=k {
                let z: Vector3<f64> = frames.joints[i].rotation.column(2).into_owned();
                let lin = z.cross(&((c - frames.joints[i].translation) * 1e-3));
                jvel.set_column(i, &lin);
                jw.set_column(i, &z);
            }
            m += jvel.transpose() * jvel * body.mass_kg + jw.transpose() * iw * jw;
        }
        let ours = mass_matrix(&d, &q).unwrap();
        assert!(max_abs(&(ours - m)) < 1e-12, "{ours} vs {m}");
    }
}

#[test]
fn mass_matrix_derivatives_match_finite_differences() {
    // Protects the closed-form ∂M/∂q that the Christoffel symbols are built from.
    let d = tilted();
    let h = 1e-6;
    for (q, _, _) in states(10, 11) {
        let dm = mass_matrix_derivatives(&d, &q).unwrap();
        for l in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[l] += h;
            qm[l] -= h;
            let fd = (mass_matrix(&d, &qp).unwrap() - mass_matrix(&d, &qm).unwrap()) / (2.0 * h);
            assert!(
                max_abs(&(fd - dm[l])) < 1e-7,
                "joint {l}: {}",
                max_abs(&(fd - dm[l]))
            );
        }
    }
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    // Protects the Christoffel form of C (thesis Eq. 4.41): Ṁ − 2C is skew-symmetric,
    // with Ṁ = dM/dt along q̇ by central finite differences.
    let d = tilted();
    let h = 1e-6;
    for (q, v, _) in states(30, 5) {
        let mdot = (mass_matrix(&d, &(q + v * h)).unwrap()
            - mass_matrix(&d, &(q - v * h)).unwrap())
            / (2.0 * h);
        let c = coriolis_matrix(&d, &q, &v).unwrap();
        let n = mdot - c * 2.0;
        let scale = 1.0 + max_abs(&mdot);
        assert!(
            max_abs(&(n + n.transpose())) < 1e-7 * scale,
            "{}",
            max_abs(&(n + n.transpose()))
        );
    }
}

#[test]
fn coriolis_times_speed_is_the_velocity_part_of_rnea() {
    // Protects C q̇ = RNEA(q, q̇, 0) without gravity, and τ = M q̈ + C q̇ + g.
    let d = tilted();
    let zero = JointVector::zeros();
    let no_gravity = Effects {
        gravity: false,
        rotor_inertia: false,
        friction: false,
    };
    for (q, v, a) in states(30, 9) {
        let c = coriolis_matrix(&d, &q, &v).unwrap();
        let bias = inverse_dynamics(&d, &q, &v, &zero, no_gravity, None).unwrap();
        assert!((c * v - bias).abs().max() < 1e-10 * (1.0 + bias.abs().max()));
        let tau = rnea(&d, &q, &v, &a).unwrap();
        let sum = mass_matrix(&d, &q).unwrap() * a + c * v + gravity_torques(&d, &q).unwrap();
        assert!((tau - sum).abs().max() < 1e-10 * (1.0 + tau.abs().max()));
    }
}

#[test]
fn gravity_is_the_gradient_of_potential_energy() {
    // Protects g(q) = ∂V/∂q (thesis Eq. 4.42) by central finite differences, on a
    // tilted base where gravity is not along frame 0's z.
    for d in [upright(), tilted()] {
        let h = 1e-6;
        for (q, _, _) in states(30, 13) {
            let g = gravity_torques(&d, &q).unwrap();
            for l in 0..6 {
                let mut qp = q;
                let mut qm = q;
                qp[l] += h;
                qm[l] -= h;
                let fd = (potential_energy(&d, &qp).unwrap() - potential_energy(&d, &qm).unwrap())
                    / (2.0 * h);
                assert!((fd - g[l]).abs() < 1e-6, "joint {l}: {fd} vs {}", g[l]);
            }
        }
    }
}

#[test]
fn potential_energy_matches_centre_of_mass_heights_from_the_kinematics() {
    // Protects the Base transform in the dynamics: V = Σ m g z_com with the centres of
    // mass placed by the kinematics module's world frames.
    let d = tilted();
    let model = DynamicModel::crs_a465();
    let flange = arm::model::Frame::from_pose(d.arm().flange());
    for (q, _, _) in states(10, 17) {
        let frames = chain_frames(d.arm(), &q);
        let mut v = 0.0;
        for k in 0..6 {
            let mut body = model.links[k];
            if k == 5 {
                body = body.combined(&model.payload.transformed(&flange));
            }
            let c = frames.joints[k].rotation * body.com_mm + frames.joints[k].translation;
            v += body.mass_kg * 9.80665 * c.z * 1e-3;
        }
        assert!((potential_energy(&d, &q).unwrap() - v).abs() < 1e-10);
    }
}

#[test]
fn external_wrench_enters_as_minus_jacobian_transpose() {
    // Protects τ −= Jᵀ F_ext: the RNEA's tool-wrench term equals the kinematics module's
    // Jacobian (linear rows in mm, converted to m) transposed times the wrench.
    let d = tilted();
    let w = Wrench {
        force_n: Vector3::new(5.0, -8.66, 12.0),
        torque_nm: Vector3::new(0.3, -0.2, 0.5),
    };
    for (q, v, a) in states(20, 19) {
        let with = inverse_dynamics(&d, &q, &v, &a, Effects::ALL, Some(&w)).unwrap();
        let without = inverse_dynamics(&d, &q, &v, &a, Effects::ALL, None).unwrap();
        let mut j = jacobian(d.arm(), &q);
        j.fixed_view_mut::<3, 6>(0, 0).scale_mut(1e-3);
        let f = nalgebra::Vector6::from(w.to_array());
        let expected = without - j.transpose() * f;
        assert!(
            (with - expected).abs().max() < 1e-10,
            "{with} vs {expected}"
        );
    }
}

#[test]
fn rotor_inertia_is_reflected_through_the_gear_ratio() {
    // Protects I_rotor·r² on the joints (and the A465's joint-2/3 motor coupling term).
    let d = upright();
    let m_r = d.rotor_inertia_matrix();
    let model = DynamicModel::crs_a465();
    let r = d.arm().transmission().gear_ratio;
    for j in [0, 3, 4, 5] {
        assert!((m_r[(j, j)] - model.joints[j].rotor_inertia_kg_m2 * r[j] * r[j]).abs() < 1e-15);
    }
    // Motor 3 turns r₃(q̇₃ + q̇₂/r₃) = r₃q̇₃ + q̇₂, so it adds I₃ to M₂₂ and I₃ r₃ to M₂₃.
    let i3 = model.joints[2].rotor_inertia_kg_m2;
    assert!((m_r[(1, 1)] - (model.joints[1].rotor_inertia_kg_m2 * r[1] * r[1] + i3)).abs() < 1e-15);
    assert!((m_r[(1, 2)] - i3 * r[2]).abs() < 1e-15);
    let v = JointVector::from([0.1, 0.2, -0.3, 0.4, 0.5, -0.6]);
    let volts = d.voltage_from_joint_torque(&v);
    assert!((d.joint_torque_from_voltage(&volts) - v).abs().max() < 1e-12);
}

/// Gravity and rotors but no friction: a conservative system.
const CONSERVATIVE: Effects = Effects {
    gravity: true,
    rotor_inertia: true,
    friction: false,
};

fn rk4_step(
    d: &ArmDynamics,
    q: &JointVector,
    v: &JointVector,
    h: f64,
) -> (JointVector, JointVector) {
    let tau = JointVector::zeros();
    let f = |q: &JointVector, v: &JointVector| {
        forward_dynamics(d, q, v, &tau, CONSERVATIVE, None).unwrap()
    };
    let a1 = f(q, v);
    let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
    let a2 = f(&q2, &v2);
    let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
    let a3 = f(&q3, &v3);
    let (q4, v4) = (q + v3 * h, v + a3 * h);
    let a4 = f(&q4, &v4);
    (
        q + (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0),
        v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0),
    )
}

#[test]
fn free_motion_conserves_energy() {
    // Protects the consistency of forward dynamics with the energies: frictionless free
    // motion under gravity, RK4 at 1 kHz for 10 s from a random state, drifts < 1e-6.
    let d = tilted();
    let (mut q, mut v, _) = states(1, 23)[0];
    let energy = |q: &JointVector, v: &JointVector| {
        kinetic_energy(&d, q, v, true).unwrap() + potential_energy(&d, q).unwrap()
    };
    let e0 = energy(&q, &v);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        (q, v) = rk4_step(&d, &q, &v, 1e-3);
        worst = worst.max((energy(&q, &v) - e0).abs());
    }
    let rel = worst / e0.abs();
    assert!(rel < 1e-6, "relative drift {rel:e} (E0 = {e0} J)");
}

#[test]
fn identification_without_noise_recovers_the_base_parameters() {
    // Protects the regressor reduction and least squares: exact data give the true base
    // parameters to 1e-6 relative, each of them.
    let d = upright();
    let cfg = SimulatedIdentification {
        noise_nm: 0.0,
        ..Default::default()
    };
    let r = identify_simulated(&d, &cfg).unwrap();
    assert!(
        r.relative_parameter_error() < 1e-6,
        "{}",
        r.relative_parameter_error()
    );
    let scale = r.true_values.abs().max();
    for k in 0..r.true_values.len() {
        let t = r.true_values[k];
        let err = (r.weighted[k] - t).abs() / t.abs().max(1e-6 * scale);
        assert!(
            err < 1e-6,
            "{}: true {t}, estimated {}",
            r.names[k],
            r.weighted[k]
        );
    }
    assert!(r.validation_overall_relative_rms < 1e-8);
}

#[test]
fn identification_with_noise_predicts_held_out_torques() {
    // Protects the practical use: with 0.5 N·m torque noise, the weighted estimate
    // predicts the torques of a different trajectory within 5 % RMS on every joint.
    let d = upright();
    let r = identify_simulated(&d, &SimulatedIdentification::default()).unwrap();
    assert!(
        r.validation_overall_relative_rms < 0.05,
        "{}",
        r.validation_overall_relative_rms
    );
    for j in 0..6 {
        assert!(
            r.validation_relative_rms[j] < 0.05,
            "joint {}: {}",
            j + 1,
            r.validation_relative_rms[j]
        );
    }
}

#[test]
fn base_parameters_reproduce_the_full_regressor() {
    // Protects β = P θ: Y θ = Y_S β on states the reduction never saw, for a model whose
    // parameters differ from the preset's.
    let d = upright();
    let base = BaseParameters::compute(&d, 40, 99).unwrap();
    let mut model = DynamicModel::crs_a465();
    model.links[2].mass_kg = 3.3;
    model.links[4].com_mm = Vector3::new(5.0, -7.0, 9.0);
    model.payload.mass_kg = 1.7;
    let other = ArmDynamics::new(d.arm(), &model).unwrap();
    let theta = parameter_vector(&other);
    let beta = base.values(&theta);
    for (q, v, a) in states(20, 31) {
        let y = regressor(&d, &q, &v, &a, Effects::ALL).unwrap();
        let full = y * theta;
        let reduced = nalgebra::DVector::from_fn(6, |i, _| {
            (0..base.count())
                .map(|k| y[(i, base.independent[k])] * beta[k])
                .sum::<f64>()
        });
        for i in 0..6 {
            assert!((full[i] - reduced[i]).abs() < 1e-9 * (1.0 + full.abs().max()));
        }
    }
    assert!(base.count() < 78 && base.count() > 30, "{}", base.count());
}

#[test]
fn force_estimate_converges_at_rest_to_the_applied_wrench() {
    // Protects Eq. 4.45 with the thesis's 5 Hz filtering: the arm moves, stops, and holds
    // against a known wrench on the tool; from quantised encoder angles and noisy motor
    // torques the estimate settles within 0.5 N of the wrench.
    let arm = SerialArm::crs_a465()
        .with_tool(WorldCoordinates::from_array([120.0, 0.0, 0.0, 0.0, 0.0, 0.0]).to_pose());
    let d = ArmDynamics::new(&arm, &DynamicModel::crs_a465()).unwrap();
    let on_tool = Wrench {
        force_n: Vector3::new(-5.0, 2.0, 8.66),
        torque_nm: Vector3::zeros(),
    };
    let q0 = jv([0.1, 0.2, -1.2, 0.3, -0.8, 0.2]);
    let q1 = jv([0.3, 0.35, -1.0, 0.1, -0.6, 0.4]);
    let dt = 0.002;
    let motion_s = 1.0;
    let pulses = arm.transmission().pulses_per_rad();
    let mut est = ForceEstimator::thesis(dt).unwrap();
    let mut rng = arm::dynamics::identification::SplitMix64::new(5);
    let mut last = None;
    for k in 0..1500 {
        let t = k as f64 * dt;
        // Quintic rest-to-rest motion, then rest.
        let s = (t / motion_s).min(1.0);
        let (p, pd, pdd) = (
            10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
            if s < 1.0 {
                (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / motion_s
            } else {
                0.0
            },
            if s < 1.0 {
                (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (motion_s * motion_s)
            } else {
                0.0
            },
        );
        let q = q0 + (q1 - q0) * p;
        let v = (q1 - q0) * pd;
        let a = (q1 - q0) * pdd;
        let mut tau = inverse_dynamics(&d, &q, &v, &a, Effects::ALL, Some(&on_tool)).unwrap();
        for x in tau.iter_mut() {
            *x += 0.02 * rng.normal();
        }
        let measured = JointVector::from_fn(|j, _| (q[j] * pulses[j]).round() / pulses[j]);
        last = Some(est.update(&d, &measured, &tau).unwrap());
    }
    let e = last.unwrap();
    let err = (e.on_tool.force_n - on_tool.force_n).norm();
    assert!(
        err < 0.5,
        "estimate {} vs {} (error {err} N)",
        e.on_tool.force_n,
        on_tool.force_n
    );
    assert!((e.tool_on_workpiece.force_n + e.on_tool.force_n).norm() == 0.0);
}

#[test]
fn bad_inputs_are_typed_errors_naming_the_joint() {
    // Protects input validation: NaN, infinities and wrong counts are errors that say
    // which joint and value; nothing panics or returns NaN.
    let d = upright();
    let ok = JointVector::zeros();
    let mut bad = ok;
    bad[3] = f64::NAN;
    let e = rnea(&d, &bad, &ok, &ok).unwrap_err();
    assert!(
        matches!(e, DynamicsError::NonFiniteInput { joint: 4, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("joint 4"), "{e}");
    bad[3] = f64::INFINITY;
    assert!(
        forward_dynamics(&d, &ok, &bad, &ok, Effects::ALL, None)
            .unwrap_err()
            .to_string()
            .contains("joint speed of joint 4")
    );
    assert!(mass_matrix(&d, &bad).is_err());
    assert!(gravity_torques(&d, &bad).is_err());
    assert!(coriolis_matrix(&d, &ok, &bad).is_err());
    let w = Wrench {
        force_n: Vector3::new(0.0, f64::NAN, 0.0),
        torque_nm: Vector3::zeros(),
    };
    assert!(inverse_dynamics(&d, &ok, &ok, &ok, Effects::ALL, Some(&w)).is_err());
    let e = arm::dynamics::joint_vector_from_slice("joint angles", &[1.0, 2.0]).unwrap_err();
    assert_eq!(e.to_string(), "joint angles: expected 6 numbers, found 2");
    // Finite but absurd inputs overflow into an error, not a NaN.
    let huge = JointVector::repeat(1e200);
    assert!(matches!(
        rnea(&d, &ok, &huge, &huge),
        Err(DynamicsError::NonFiniteResult { .. })
    ));
    // An impossible model is refused with its parameter named.
    let mut m = DynamicModel::crs_a465();
    m.joints[1].coulomb_nm = -1.0;
    let e = ArmDynamics::new(&SerialArm::crs_a465(), &m).unwrap_err();
    assert_eq!(
        e.to_string(),
        "coulomb_nm of joint 2 is -1, allowed a finite number ≥ 0"
    );
}

#[test]
fn gravity_at_the_ready_position_matches_a_hand_calculation() {
    // Protects the preset's frames and the sign of g: at the ready position (upper arm
    // vertical, forearm and tool horizontal along world x) the shoulder and elbow carry the
    // moment of everything beyond the elbow about their horizontal axes, computed here
    // from the preset's numbers by hand (centres of mass in world x).
    let d = upright();
    let q = *d.arm().ready_position();
    let g = gravity_torques(&d, &q).unwrap();
    let model = DynamicModel::crs_a465();
    // World x of each body's centre of mass at ready, from the frames in preset.rs:
    // link 3: forearm along +x, x = 110 mm (its 15 mm x₃ offset points down at ready);
    // link 4: 330.2 − 100; link 5: 330.2 + 20; link 6: 330.2 + 60; tool: 330.2 + 76.2 + x.
    let payload = model.payload;
    let xs = [
        (model.links[2].mass_kg, 110.0),
        (model.links[3].mass_kg, 230.2),
        (model.links[4].mass_kg, 350.2),
        (model.links[5].mass_kg, 390.2),
        (payload.mass_kg, 406.4 + payload.com_mm.x),
    ];
    let moment: f64 = xs.iter().map(|(m, x)| m * x * 1e-3 * 9.80665).sum();
    // Joint 3 holds it; joint 2 the same plus link 2 (vertical, its offset along x₂ is
    // vertical too, so no moment). The sign is fixed by the DH axes: z₂ = z₃ = −y_world.
    assert!((g[2].abs() - moment).abs() < 1e-9, "{} vs {moment}", g[2]);
    assert!((g[1].abs() - moment).abs() < 1e-9, "{} vs {moment}", g[1]);
    assert!(g[0].abs() < 1e-12);
}

/// The peers' benchmark arm (`shared/peers/README.md`, `a465_model.py`): standard DH
/// `Rz(q) Tz(d) Tx(a) Rx(α)` with the inertials of its table, rewritten in Craig's
/// convention: link i keeps α and a of the previous link and its own d, and Craig frame i
/// is the peers' link frame shifted by dᵢ along the joint axis (their centres of mass move
/// by −dᵢ in z).
fn peer_arm() -> ArmDynamics {
    use arm::dynamics::{Axis, LinkInertia};
    use arm::model::{DhLink, JointLimit, a465_description};
    use std::f64::consts::FRAC_PI_2;
    let mut desc = a465_description();
    let link = |alpha_rad, a_mm, d_mm| DhLink {
        alpha_rad,
        a_mm,
        d_mm,
    };
    desc.links = [
        link(0.0, 0.0, 330.2),
        link(FRAC_PI_2, 0.0, 0.0),
        link(0.0, 304.8, 0.0),
        link(-FRAC_PI_2, 0.0, 330.2),
        link(FRAC_PI_2, 0.0, 0.0),
        link(-FRAC_PI_2, 0.0, 76.2),
    ];
    desc.joint_offsets_rad = JointVector::zeros();
    desc.limits = [JointLimit::symmetric(std::f64::consts::TAU); 6];
    desc.ready_user_rad = JointVector::zeros();
    desc.shoulder = arm::Pose::identity();
    desc.flange = arm::Pose::identity();
    desc.couplings.clear();
    let arm = SerialArm::new(desc).unwrap();
    let v = Vector3::new;
    let mut model = DynamicModel::crs_a465();
    model.links = [
        LinkInertia::solid_cylinder(9.0, 80.0, 330.0, Axis::Z, v(0.0, 0.0, 165.0 - 330.2)),
        LinkInertia::solid_cylinder(7.0, 60.0, 304.8, Axis::X, v(152.4, 0.0, 0.0)),
        LinkInertia::solid_cylinder(4.5, 50.0, 330.0, Axis::Y, v(0.0, 120.0, 0.0)),
        LinkInertia::solid_cylinder(2.5, 40.0, 160.0, Axis::Z, v(0.0, 0.0, 250.0 - 330.2)),
        LinkInertia {
            mass_kg: 1.5,
            com_mm: Vector3::zeros(),
            inertia_kg_m2: nalgebra::Matrix3::identity() * 0.0015,
        },
        LinkInertia::solid_cylinder(0.5, 40.0, 30.0, Axis::Z, v(0.0, 0.0, 60.0 - 76.2)),
    ];
    model.payload = LinkInertia::zero();
    model.gravity_m_s2 = 9.81; // Pinocchio's default
    ArmDynamics::new(&arm, &model).unwrap()
}

#[test]
fn peer_model_matches_pinocchio() {
    // Protects agreement with an independent implementation: Pinocchio 4.1.0 (pip `pin`)
    // on `shared/peers/models/a465.urdf` at a465_model.py's Q_TEST, V_TEST, A_TEST gave
    // these numbers (printed with repr; the URDF rounds to 10 significant digits, hence
    // the tolerance).
    let d = peer_arm();
    let q = jv([0.3, -0.7, 0.5, 1.1, -0.4, 0.9]);
    let v = jv([0.5, -0.2, 0.3, -0.6, 0.8, -1.0]);
    let a = jv([1.0, 0.5, -0.5, 0.7, -0.3, 0.2]);
    let pin_rnea = [
        0.6936890677905636,
        32.64207508751052,
        3.6863085555705313,
        0.028985642123328072,
        0.13147479589667296,
        0.0007138723585746107,
    ];
    let pin_mass_diag = [
        0.8580456706772397,
        1.0311587572906107,
        0.5106857443483999,
        0.004148321381722008,
        0.0035375,
        0.0004,
    ];
    let pin_mass_01_12 = (0.0018180418531265098, 0.24132169081950516);
    let pin_aba = [
        -0.37536780279742943,
        -32.113152323164435,
        6.506329297906148,
        145.08367927846058,
        -71.87778903599181,
        357.73551284415214,
    ];
    let tau = rnea(&d, &q, &v, &a).unwrap();
    let m = mass_matrix(&d, &q).unwrap();
    let acc = forward_dynamics(&d, &q, &v, &a, Effects::RIGID_BODY, None).unwrap();
    for i in 0..6 {
        assert!(
            (tau[i] - pin_rnea[i]).abs() < 1e-7 * (1.0 + pin_rnea[i].abs()),
            "rnea {i}: {} vs {}",
            tau[i],
            pin_rnea[i]
        );
        assert!(
            (m[(i, i)] - pin_mass_diag[i]).abs() < 1e-8,
            "M {i}{i}: {} vs {}",
            m[(i, i)],
            pin_mass_diag[i]
        );
        assert!(
            (acc[i] - pin_aba[i]).abs() < 1e-6 * (1.0 + pin_aba[i].abs()),
            "aba {i}: {} vs {}",
            acc[i],
            pin_aba[i]
        );
    }
    assert!((m[(0, 1)] - pin_mass_01_12.0).abs() < 1e-8);
    assert!((m[(1, 2)] - pin_mass_01_12.1).abs() < 1e-8);
}

#[test]
fn shipped_a465_dynamics_file_is_the_preset() {
    // Protects robots/a465_dynamics.toml: the file users start from reads back as the
    // preset (and stays in step with it).
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/a465_dynamics.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let model = arm::dynamics::dynamic_model_from_toml(&text).unwrap();
    assert_eq!(
        model,
        DynamicModel::crs_a465(),
        "regenerate with dynamic_model_to_toml"
    );
}
