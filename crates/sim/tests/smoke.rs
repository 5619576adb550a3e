mod common;
use common::*;
use hw::{ArmCommand, Clock, Robot};

#[test]
fn smoke() {
    let cfg = perfect_bowl_config(1, Default::default());
    let cell0 = sim::SimCell::new(&cfg).unwrap();
    let bowl = cell0.bowl().unwrap().clone();
    let q = joints_for(&cell0, &above_bottom(&bowl, 20.0));
    println!("q {q:?}");
    let mut cell = cell_at(cfg, q);
    let t0 = std::time::Instant::now();
    cell.wait_until(1.0);
    println!("1 s in {:?}, q err {:?}", t0.elapsed(), cell.plant_state().q - q);
    let qp = joints_for(&cell, &above_bottom(&bowl, -0.5));
    cell.send(&ArmCommand::Position(qp)).unwrap();
    let t0 = std::time::Instant::now();
    for k in 1..=20 {
        cell.wait_until(1.0 + k as f64 * 0.1);
        let f = force_on_workpiece_world(&mut cell);
        println!("t {:.1} f {:?} contact {:?}", cell.now_s(), f, cell.probe().contact.normal_force);
    }
    println!("2 s contact in {:?}", t0.elapsed());
    println!("{:?}", cell.events());
}
