//! Runs one dynamics call N times, for instruction counting under valgrind (noise-free
//! comparison with the peers' `count_instructions.sh`):
//!
//! ```text
//! cargo build --release -p arm --example dynamics_count
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/dynamics_count rnea 2000
//! ```
//! Per call = (Ir(n₂) − Ir(n₁)) / (n₂ − n₁). Algorithms: rnea, crba, forward, gravity.

use std::hint::black_box;

use arm::dynamics::identification::SplitMix64;
use arm::dynamics::{ArmDynamics, Effects, forward_dynamics, gravity_torques, mass_matrix, rnea};
use arm::model::JointVector;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let alg = args.get(1).map_or("rnea", String::as_str);
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let d = ArmDynamics::crs_a465();
    let mut rng = SplitMix64::new(42);
    let xs: Vec<[JointVector; 3]> = (0..256)
        .map(|_| {
            std::array::from_fn(|k| {
                JointVector::from_fn(|_, _| rng.uniform(-1.0, 1.0) * [3.0, 2.0, 5.0][k])
            })
        })
        .collect();
    let mut sink = 0.0;
    for i in 0..n {
        let [q, v, a] = &xs[i & 255];
        sink += match alg {
            "rnea" => rnea(&d, black_box(q), black_box(v), black_box(a)).unwrap()[0],
            "crba" => mass_matrix(&d, black_box(q)).unwrap()[(1, 2)],
            "forward" => forward_dynamics(
                &d,
                black_box(q),
                black_box(v),
                black_box(a),
                Effects::ALL,
                None,
            )
            .unwrap()[0],
            "gravity" => gravity_torques(&d, black_box(q)).unwrap()[1],
            other => {
                eprintln!("unknown algorithm {other}: use rnea, crba, forward or gravity");
                std::process::exit(2);
            }
        };
    }
    println!("sink {sink}");
}
