//! Ticks per second of the controller alone, inverse kinematics included, against
//! the fake rig (target ≥ 200 000 ticks/s, ≤ 5 µs per tick; issue 6).
//!
//! The tick reads the encoders and the scripted sensor (through the JR3
//! calibration), runs FO or FOPI on three axes, solves the A465 IK of `p_o` and the
//! six-joint PD, and sends the volts. The reference moves the tool on a 20 mm
//! circle in contact, so every tick takes the full path.

use std::hint::black_box;

use arm::model::Frame;
use arm::{JointVector, SerialArm, forward_kinematics};
use control::testing::FakeRig;
use control::{Controller, ControllerSettings, ForceLaw, Reference, Status};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hw::{Clock, Wrench};
use nalgebra::Vector3;

fn contact(_: f64, _: &Frame) -> Wrench {
    // The bowl pushing back on the tool a little less than the setpoint asks.
    Wrench {
        force: Vector3::new(-4.0, 0.3, 7.5),
        moment: Vector3::zeros(),
    }
}

fn bench_law(c: &mut Criterion, name: &str, law: ForceLaw) {
    let arm = SerialArm::crs_a465();
    let q0 = JointVector::from([0.1, 0.3, -1.2, 0.05, -0.4, 0.1]);
    let start = forward_kinematics(&arm, &q0);
    let centre = start.translation.vector;
    let mut settings = ControllerSettings::thesis_table_5_6();
    settings.force_law = [law; 3];
    let mut controller = Controller::new(&arm, settings).unwrap();
    let mut rig = FakeRig::new(&arm, q0, contact);
    let period = settings.period_s;
    let mut k = 0u64;
    let reference = move |k: u64| {
        let t = k as f64 * period;
        let a = t * 0.5;
        Reference {
            time_s: t,
            position_mm: centre + Vector3::new(20.0 * a.cos() - 20.0, 20.0 * a.sin(), 0.0),
            orientation: start.rotation,
            expected_contact: true,
            force_setpoint_on: true,
        }
    };
    // Warm up into the steady circle; the bench is void if the pass stopped.
    for _ in 0..2000 {
        rig.wait_until(k as f64 * period);
        controller.tick(&mut rig, &reference(k)).unwrap();
        k += 1;
    }
    assert_eq!(controller.last_report().status, Status::Running);
    let mut group = c.benchmark_group("controller");
    group.throughput(Throughput::Elements(1));
    group.bench_function(format!("tick {name} + IK + PD (fake rig)"), |b| {
        b.iter(|| {
            rig.wait_until(k as f64 * period);
            let r = controller.tick(&mut rig, black_box(&reference(k)));
            k += 1;
            black_box(r)
        })
    });
    group.finish();
    assert_eq!(controller.last_report().status, Status::Running);
}

fn controller(c: &mut Criterion) {
    bench_law(c, "FO", ForceLaw::Fo { tau_s: 2.45 });
    bench_law(
        c,
        "FOPI",
        ForceLaw::Fopi {
            kp_f: 0.3,
            ki_f: 0.8,
            tau_s: 2.45,
        },
    );
}

criterion_group!(benches, controller);
criterion_main!(benches);
