//! The per-step functions allocate nothing: surface queries, sander and BTU contact,
//! removal deposits and sensor samples, checked with a counting global allocator.

use arm::alloc_count::{CountingAllocator, allocations_on_this_thread};

use arm::Pose;
use cell::btu::{BtuContact, BtuModel};
use cell::removal::RemovalMap;
use cell::sander::{SanderContact, SanderModel, ToolState};
use cell::sensor::{CalibrationChain, Jr3Sensor, Jr3Spec, SensorInput, ToolInertia};
use cell::{BowlDimensions, BowlSurface, TrueBowl, TrueBowlVariation};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Property: no heap allocation in any per-step function.
#[test]
fn per_step_functions_do_not_allocate() {
    let bowl = TrueBowl::generate(
        BowlDimensions::NOMINAL,
        Pose::identity(),
        &TrueBowlVariation::default(),
        2,
    )
    .unwrap();
    let mut sander = SanderContact::new(SanderModel::default()).unwrap();
    let mut btu = BtuContact::new(BtuModel::default()).unwrap();
    let mut map = RemovalMap::new(&bowl, 2.0).unwrap();
    let mut sensor = Jr3Sensor::new(
        Jr3Spec::default(),
        CalibrationChain::thesis(),
        ToolInertia::thesis_sander(),
        1e-4,
        3,
    )
    .unwrap();
    let s = bowl.closest_point(&Point3::new(110.0, 0.0, 30.0));
    let t = bowl.world_from_bowl();
    let dir = -t.transform_vector(&s.normal);
    let q = UnitQuaternion::rotation_between(&Vector3::z(), &dir).unwrap();
    let pose = Pose::from_parts(
        Translation3::from(t.transform_point(&s.closest).coords + dir * 1.0),
        q,
    );
    let mut pending = cell::removal::RemovalAccumulator::new(&sander);
    let before = allocations_on_this_thread();
    let mut acc = 0.0;
    for i in 0..200 {
        let tool = ToolState::at_rest(pose, i as f64 * 1e-4);
        acc += bowl
            .query(&Point3::new(100.0, 1.0 * i as f64, 20.0))
            .signed_distance;
        acc += sander.evaluate(&bowl, &tool).force.z;
        acc += sander.evaluate_coherent(&bowl, &tool).force.z;
        acc += sander.evaluate_tracking(&bowl, &tool).force.z;
        acc += btu.evaluate(&bowl, &tool).force.z;
        map.deposit(&sander, 1e-4);
        pending.add(&sander, 1e-4);
        if i % 20 == 0 {
            pending.flush_into(&mut map);
        }
        let raw = sensor.sample(&SensorInput::static_pose(q));
        acc += sensor.chain().raw_to_newtons(&raw).force.z;
    }
    let after = allocations_on_this_thread();
    assert!(acc.is_finite());
    assert!(sander.wrench().contact_fraction > 0.0);
    assert_eq!(
        after - before,
        0,
        "per-step functions allocated {} times",
        after - before
    );
}
