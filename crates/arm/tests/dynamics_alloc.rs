//! The dynamics allocate nothing per call (issue 3): a counting global allocator
//! watches this thread while every real-time entry point runs.

use arm::alloc_count::{CountingAllocator, allocations_on_this_thread};

use arm::dynamics::{
    ArmDynamics, Effects, ForceEstimator, Wrench, coriolis_matrix, forward_dynamics,
    gravity_torques, inverse_dynamics, mass_matrix, regressor, rnea,
};
use arm::model::JointVector;
use nalgebra::Vector3;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn realtime_dynamics_do_not_allocate() {
    // Protects the control-loop contract: RNEA, CRBA, forward dynamics (and gravity,
    // Coriolis, regressor, force estimation) run on the stack only.
    let d = ArmDynamics::crs_a465();
    let q = JointVector::from([0.3, -0.7, 0.5, 1.1, -0.4, 0.9]);
    let v = JointVector::from([0.5, -0.2, 0.3, -0.6, 0.8, -1.0]);
    let a = JointVector::from([1.0, 0.5, -0.5, 0.7, -0.3, 0.2]);
    let w = Wrench::force(Vector3::new(5.0, 0.0, -8.66));
    let mut est = ForceEstimator::thesis(0.002).unwrap();
    let _ = est.update(&d, &q, &v);
    let before = allocations_on_this_thread();
    let mut sink = 0.0;
    for k in 0..100 {
        let qk = q * (1.0 + k as f64 * 1e-3);
        sink += rnea(&d, &qk, &v, &a).unwrap()[0];
        sink += inverse_dynamics(&d, &qk, &v, &a, Effects::ALL, Some(&w)).unwrap()[1];
        sink += mass_matrix(&d, &qk).unwrap()[(2, 2)];
        sink += forward_dynamics(&d, &qk, &v, &a, Effects::ALL, Some(&w)).unwrap()[3];
        sink += gravity_torques(&d, &qk).unwrap()[4];
        sink += coriolis_matrix(&d, &qk, &v).unwrap()[(0, 1)];
        sink += regressor(&d, &qk, &v, &a, Effects::ALL).unwrap()[(5, 70)];
        sink += est.update(&d, &qk, &v).unwrap().on_tool.force_n.x;
    }
    let after = allocations_on_this_thread();
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "allocations in the real-time path");
}
