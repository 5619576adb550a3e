//! Protects the real-time property: physics steps and the hw calls of a control tick
//! allocate nothing once the cell is built (counting global allocator).
mod common;

use arm::alloc_count::{CountingAllocator, allocations_on_this_thread};

use common::*;
use hw::{ArmCommand, Clock, ForceSensor, Robot};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn sanding_steps_and_hw_calls_allocate_nothing() {
    let config = thesis(21);
    let probe = sim::SimCell::new(&config).unwrap();
    let bowl = probe.bowl().unwrap().clone();
    let start = joints_for(&probe, &above_bottom(&bowl, 1.0));
    let press = joints_for(&probe, &above_bottom(&bowl, -0.3));
    let mut cell = cell_at(config, start);
    cell.send(&ArmCommand::Position(press)).unwrap();
    cell.wait_until(0.1);
    let before = allocations_on_this_thread();
    for k in 1..=250 {
        let t = 0.1 + k as f64 * 2e-3;
        let r = cell.read_encoders().unwrap();
        let w = cell.read_wrench().unwrap();
        std::hint::black_box((r, w));
        cell.send(&ArmCommand::Position(press)).unwrap();
        cell.wait_until(t);
    }
    let after = allocations_on_this_thread();
    assert!(cell.events().contact_steps > 0);
    assert_eq!(
        after - before,
        0,
        "{} allocations in 0.5 s of sanding",
        after - before
    );
}
