//! Per-call cost of the A465 kinematics, comparable with `../shared/peers/`:
//! inputs cycle through 256 random joint sets within the limits, like the peer benches.

use arm::kinematics::tool_frame;
use arm::{AnalyticIk, JointVector, Label, SerialArm, Stance, forward_kinematics, jacobian};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// 256 joint sets from a fixed linear congruential sequence (no rand dependency).
fn joint_sets(arm: &SerialArm) -> Vec<JointVector> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..256)
        .map(|_| {
            JointVector::from_fn(|i, _| {
                let l = arm.limits()[i];
                l.min_rad + (l.max_rad - l.min_rad) * (0.05 + 0.9 * next())
            })
        })
        .collect()
}

fn kinematics(c: &mut Criterion) {
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).unwrap();
    let qs = joint_sets(&arm);
    let poses: Vec<_> = qs.iter().map(|q| forward_kinematics(&arm, q)).collect();
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) & 255;
        k
    };
    c.bench_function("fk tool frame (rotation matrix)", |b| {
        b.iter(|| tool_frame(&arm, black_box(&qs[next()])))
    });
    c.bench_function("fk tool pose (isometry)", |b| {
        b.iter(|| forward_kinematics(&arm, black_box(&qs[next()])))
    });
    c.bench_function("jacobian world", |b| {
        b.iter(|| jacobian(&arm, black_box(&qs[next()])))
    });
    c.bench_function("ik all 8", |b| {
        b.iter(|| {
            let i = next();
            ik.solve_all(&arm, black_box(&poses[i]), &qs[i])
        })
    });
    c.bench_function("ik all 8 + select", |b| {
        b.iter(|| {
            let i = next();
            ik.solve(&arm, black_box(&poses[i]), Stance::FREE, &qs[i])
        })
    });
    // The planner's case: the stance fixed to one label, one branch computed.
    let labels: Vec<Label> = poses
        .iter()
        .zip(&qs)
        .map(|(p, q)| ik.solve(&arm, p, Stance::FREE, q).map(|s| s.label))
        .collect::<Result<_, _>>()
        .unwrap();
    c.bench_function("ik one branch (solve_label)", |b| {
        b.iter(|| {
            let i = next();
            ik.solve_label(&arm, black_box(&poses[i]), labels[i], &qs[i])
        })
    });
    // The controller's case: reach and elbow fixed, wrist free (two branches).
    let arm_stances: Vec<Stance> = labels
        .iter()
        .map(|l| Stance {
            wrist: None,
            ..Stance::exactly(*l)
        })
        .collect();
    c.bench_function("ik reach and elbow fixed (2 wrists)", |b| {
        b.iter(|| {
            let i = next();
            ik.solve(&arm, black_box(&poses[i]), arm_stances[i], &qs[i])
        })
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
