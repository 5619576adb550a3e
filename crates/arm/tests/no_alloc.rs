//! The per-call kinematics allocate nothing: a counting global allocator proves it.

use arm::alloc_count::{CountingAllocator, allocations_on_this_thread};

use arm::kinematics::singularity_measure;
use arm::motor::{joints_from_pulses, motor_pulses};
use arm::numeric_ik::{NumericIkOptions, solve_numeric};
use arm::{AnalyticIk, JointVector, SerialArm, Stance, forward_kinematics, jacobian};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn kinematics_calls_do_not_allocate() {
    // Protects the control loop's no-heap rule for FK, Jacobian, IK, motors, numeric IK.
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).unwrap();
    let q = JointVector::from([0.3, 0.4, -1.0, 0.5, 0.7, -0.3]);
    let pose = forward_kinematics(&arm, &q);
    let ready_pose = forward_kinematics(&arm, arm.ready_position());
    let options = NumericIkOptions::default();
    let before = allocations_on_this_thread();
    for _ in 0..100 {
        std::hint::black_box(forward_kinematics(&arm, &q));
        let j = std::hint::black_box(jacobian(&arm, &q));
        std::hint::black_box(singularity_measure(&j, 635.0));
        std::hint::black_box(ik.solve_all(&arm, &pose, &q).unwrap());
        std::hint::black_box(ik.solve(&arm, &pose, Stance::FREE, &q).unwrap());
        let e = ik.solve(
            &arm,
            &ready_pose,
            "B**".parse().unwrap(),
            arm.ready_position(),
        );
        std::hint::black_box(e.unwrap_err());
        let p = motor_pulses(&arm, &q).unwrap();
        std::hint::black_box(joints_from_pulses(&arm, &p));
        std::hint::black_box(solve_numeric(&arm, &pose, &(q * 0.95), &options).unwrap());
    }
    assert_eq!(allocations_on_this_thread() - before, 0);
}
