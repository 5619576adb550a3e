//! Physics-step and real-time-factor benchmarks of the simulated cell (issue 4
//! "Performance"): one physics step of the arm with the sander in contact, its parts,
//! and one simulated second of a sanding-contact run.
//!
//! Run: `cargo bench -p sim --bench physics -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use arm::Pose;
use arm::dynamics::{Effects, inertia_and_bias};
use arm::kinematics::jacobian_and_tool;
use arm::model::JointVector;
use cell::BowlSurface;
use cell::sander::{SanderContact, ToolState};
use criterion::{Criterion, criterion_group, criterion_main};
use hw::{Clock, Robot};
use nalgebra::Vector3;
use sim::{SimCell, SimConfig};

#[path = "support/scenes.rs"]
mod scenes;
use scenes::{pad_down_above_bottom, pad_on_far_wall, sanding_cell};

fn physics(c: &mut Criterion) {
    // The default pad's sampling (4 rings, 32 cells).
    let rings = cell::sander::PadModel::default().rings;
    let mut bottom = sanding_cell(sim::DEFAULT_STEP_S, pad_down_above_bottom, rings);
    c.bench_function("physics step, arm + sander in contact", |b| {
        b.iter(|| bottom.step().unwrap())
    });
    let mut wall = sanding_cell(sim::DEFAULT_STEP_S, pad_on_far_wall, rings);
    c.bench_function("physics step, arm + sander tilted on the wall", |b| {
        b.iter(|| wall.step().unwrap())
    });

    let mut free = {
        let mut config = SimConfig::thesis(7, Vector3::new(480.0, 0.0, 0.0));
        config.workpiece = None;
        SimCell::new(&config).unwrap()
    };
    c.bench_function("physics step, arm + sensor, no bowl", |b| {
        b.iter(|| free.step().unwrap())
    });

    let q: JointVector = bottom.plant_state().q;
    let v: JointVector = bottom.plant_state().v;
    let d = bottom.dynamics().clone();
    c.bench_function("part: jacobian_and_tool", |b| {
        b.iter(|| jacobian_and_tool(d.arm(), black_box(&q)))
    });
    c.bench_function("part: inertia_and_bias", |b| {
        b.iter(|| inertia_and_bias(&d, black_box(&q), &v, Effects::RIGID_BODY, None).unwrap())
    });
    let bowl = bottom.bowl().unwrap().clone();
    let tool = bottom.probe().tool;
    let mut sander = SanderContact::new(Default::default()).unwrap();
    let state = ToolState {
        pose: tool.to_pose(),
        linear_velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        time: 0.5,
    };
    c.bench_function(
        &format!("part: sander contact ({} pad cells)", sander.sample_count()),
        |b| b.iter(|| *sander.evaluate(&bowl, black_box(&state))),
    );
    let mut removal = bottom.removal().unwrap().clone();
    sander.evaluate(&bowl, &state);
    c.bench_function("part: removal deposit", |b| {
        b.iter(|| removal.deposit(black_box(&sander), 2.5e-4))
    });
    let drives = bottom.drives().clone();
    let plant0 = *bottom.plant_state();
    let input = sim::plant::DriveInput::Voltage(JointVector::repeat(1.0));
    c.bench_function("part: plant step (drives + links, implicit)", |b| {
        b.iter(|| {
            let mut s = plant0;
            sim::plant::step(&d, &drives, &mut s, black_box(&input), None, 2.5e-4).unwrap()
        })
    });
    let p = nalgebra::Point3::new(10.0, 5.0, 0.2);
    c.bench_function("part: true-bowl query", |b| {
        b.iter(|| bowl.query(black_box(&p)))
    });

    let mut group = c.benchmark_group("real time");
    group.sample_size(10);
    for (name, step, pose_at) in [
        (
            "one simulated second, bottom, 0.25 ms step (500 Hz loop)",
            sim::DEFAULT_STEP_S,
            pad_down_above_bottom as fn(&SimCell, f64) -> Pose,
        ),
        (
            "one simulated second, wall, 0.5 ms step (the runs' step)",
            5e-4,
            pad_on_far_wall,
        ),
    ] {
        let mut run = sanding_cell(step, pose_at, rings);
        group.bench_function(name, |b| {
            b.iter(|| {
                let t0 = run.now_s();
                for k in 1..=500 {
                    run.wait_until(t0 + k as f64 * 0.002);
                    black_box(run.read_encoders().unwrap());
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, physics);
criterion_main!(benches);
