//! Per-call cost of the dynamics on the A465 preset (issue 3 targets: RNEA ≤ 500 ns,
//! CRBA ≤ 320 ns, forward dynamics ≤ 1.1 µs on the project's 2-core VM).
//!
//! Inputs cycle through 256 random states, as the peers' Pinocchio bench does, so that
//! branch prediction and constant folding cannot flatter the numbers.
//! Run: `cargo bench -p arm --bench dynamics -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use arm::dynamics::{
    ArmDynamics, Effects, ForceEstimator, coriolis_matrix, forward_dynamics, gravity_torques,
    inverse_dynamics, mass_matrix, regressor, rnea,
};
use arm::model::JointVector;
use arm::rng::SplitMix64;
use criterion::{Criterion, criterion_group, criterion_main};

fn inputs() -> Vec<(JointVector, JointVector, JointVector)> {
    let mut rng = SplitMix64::new(42);
    (0..256)
        .map(|_| {
            let r = |rng: &mut SplitMix64, s: f64| JointVector::from_fn(|_, _| rng.uniform(-s, s));
            (r(&mut rng, 3.0), r(&mut rng, 2.0), r(&mut rng, 5.0))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let d = ArmDynamics::crs_a465();
    let xs = inputs();
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) & 255;
        k
    };
    let mut g = c.benchmark_group("dynamics");
    g.bench_function("rnea (rigid body + gravity)", |b| {
        b.iter(|| {
            let (q, v, a) = &xs[next()];
            black_box(rnea(&d, black_box(q), black_box(v), black_box(a)).unwrap())
        })
    });
    g.bench_function("inverse dynamics (all terms + wrench)", |b| {
        let w = arm::dynamics::Wrench::force(nalgebra::Vector3::new(5.0, 0.0, -8.66));
        b.iter(|| {
            let (q, v, a) = &xs[next()];
            black_box(
                inverse_dynamics(
                    &d,
                    black_box(q),
                    black_box(v),
                    black_box(a),
                    Effects::ALL,
                    Some(&w),
                )
                .unwrap(),
            )
        })
    });
    g.bench_function("six sin_cos (timing floor of every call)", |b| {
        b.iter(|| {
            let (q, _, _) = &xs[next()];
            let q = black_box(q);
            let angles: [f64; 6] = std::array::from_fn(|i| q[i]);
            black_box(arm::math::sin_cos_array(&angles))
        })
    });
    g.bench_function("six libm sin_cos (for comparison)", |b| {
        b.iter(|| {
            let (q, _, _) = &xs[next()];
            let q = black_box(q);
            black_box(std::array::from_fn::<_, 6, _>(|i| q[i].sin_cos()))
        })
    });
    g.bench_function("crba (mass matrix)", |b| {
        b.iter(|| {
            let (q, _, _) = &xs[next()];
            black_box(mass_matrix(&d, black_box(q)).unwrap())
        })
    });
    g.bench_function("forward dynamics (crba + rnea + cholesky)", |b| {
        b.iter(|| {
            let (q, v, a) = &xs[next()];
            black_box(
                forward_dynamics(
                    &d,
                    black_box(q),
                    black_box(v),
                    black_box(a),
                    Effects::ALL,
                    None,
                )
                .unwrap(),
            )
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| {
            let (q, _, _) = &xs[next()];
            black_box(gravity_torques(&d, black_box(q)).unwrap())
        })
    });
    g.bench_function("coriolis matrix (christoffel)", |b| {
        b.iter(|| {
            let (q, v, _) = &xs[next()];
            black_box(coriolis_matrix(&d, black_box(q), black_box(v)).unwrap())
        })
    });
    g.bench_function("regressor (6x78)", |b| {
        b.iter(|| {
            let (q, v, a) = &xs[next()];
            black_box(
                regressor(&d, black_box(q), black_box(v), black_box(a), Effects::ALL).unwrap(),
            )
        })
    });
    g.bench_function("force estimator step", |b| {
        let mut est = ForceEstimator::thesis(0.002).unwrap();
        let q0 = JointVector::from([0.1, 0.2, -1.2, 0.3, -0.8, 0.2]);
        b.iter(|| {
            let (_, v, _) = &xs[next()];
            black_box(
                est.update(&d, black_box(&(q0 + v * 1e-3)), black_box(v))
                    .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
