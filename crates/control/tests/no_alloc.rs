//! The controller allocates nothing per tick: a counting global allocator watches
//! this thread through a running pass, a fault, the safe stop and the ticks after it.

use arm::alloc_count::{CountingAllocator, allocations_on_this_thread};

use arm::model::Frame;
use arm::{JointVector, SerialArm, forward_kinematics};
use control::testing::{self, FakeRig};
use control::{Controller, ControllerSettings, Reference};
use hw::{Clock, Wrench};
use nalgebra::Vector3;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn ticks_allocate_nothing() {
    // Protects the real-time rule: zero heap allocations per tick, for every force
    // law, in running, safe-stop and stopped ticks alike.
    let arm = SerialArm::crs_a465();
    let q0 = JointVector::from([0.1, 0.3, -1.2, 0.05, -0.4, 0.1]);
    let start = forward_kinematics(&arm, &q0);
    for law in testing::one_of_each_law() {
        let mut settings = ControllerSettings::thesis_table_5_6();
        settings.force_law = [law; 3];
        let mut c = Controller::new(&arm, settings).unwrap();
        // Contact force until 2 s, then a 300 N spike: running, then the safe stop.
        let mut rig = FakeRig::new(&arm, q0, |t, _: &Frame| Wrench {
            force: Vector3::new(0.0, 0.0, if t < 2.0 { 8.0 } else { 300.0 }),
            moment: Vector3::zeros(),
        });
        let mut ticks_ok = 0u32;
        let mut ticks_stopped = 0u32;
        let before = allocations_on_this_thread();
        for k in 0..3000u32 {
            let t = k as f64 * 0.002;
            rig.wait_until(t);
            let reference = Reference {
                time_s: t,
                position_mm: start.translation.vector + Vector3::new(0.0, 10.0 * t.sin(), 0.0),
                orientation: start.rotation,
                expected_contact: true,
                force_setpoint_on: true,
            };
            match c.tick(&mut rig, &reference) {
                Ok(_) => ticks_ok += 1,
                Err(_) => ticks_stopped += 1,
            }
        }
        let count = allocations_on_this_thread() - before;
        assert_eq!(count, 0, "{law:?}: {count} allocations in 3000 ticks");
        assert!(
            ticks_ok > 1000 && ticks_stopped > 100,
            "{law:?}: {ticks_ok} ok, {ticks_stopped} stopped"
        );
    }
}
