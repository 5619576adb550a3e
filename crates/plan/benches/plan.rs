//! Planning the default trajectory (Trajectory 2, world orientation, 30°, default
//! cell): samples, contact solves, IK for every sample and all checks.
//!
//! `cargo bench -p plan -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use plan::{Cell, PlanRequest};

fn bench(c: &mut Criterion) {
    let cell = Cell::default();
    let req = PlanRequest::default();
    c.bench_function("plan default trajectory 2 (55 s at 500 Hz, checked)", |b| {
        b.iter(|| {
            plan::plan(std::hint::black_box(&cell), std::hint::black_box(&req)).expect("plans")
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
