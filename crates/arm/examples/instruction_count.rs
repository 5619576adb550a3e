//! Calls one kinematics function N times, for counting instructions per call
//! under valgrind (noise-free, unlike wall time on a shared VM):
//!
//! ```text
//! cargo build --release -p arm --example instruction_count
//! for n in 2000 4000; do valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!   target/release/examples/instruction_count fk $n; done   # (Ir(4000) − Ir(2000)) / 2000
//! ```
//! Functions: `frame` (FK as a rotation matrix), `fk` (FK as an isometry), `jacobian`,
//! `ik-all`, `ik` (all eight and selection), `ik-label` (one branch, the planner's
//! case), `ik-arm` (reach and elbow fixed, the controller's case). Inputs cycle
//! through 256 joint sets.

use arm::kinematics::tool_frame;
use arm::{AnalyticIk, JointVector, SerialArm, Stance, forward_kinematics, jacobian};
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(what), Some(n)) = (
        args.next(),
        args.next().and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: instruction_count frame|fk|jacobian|ik-all|ik|ik-label|ik-arm N");
        std::process::exit(2);
    };
    let arm = SerialArm::crs_a465();
    let ik = AnalyticIk::new(&arm).expect("the A465 has a closed form");
    let qs: Vec<JointVector> = (0..256)
        .map(|i| JointVector::from_fn(|j, _| ((i * 7 + j * 13) % 17) as f64 * 0.1 - 0.8))
        .collect();
    let poses: Vec<_> = qs.iter().map(|q| forward_kinematics(&arm, q)).collect();
    // Each target's own branch, as a planner that fixed its stance would ask for.
    let labels: Vec<_> = poses
        .iter()
        .zip(&qs)
        .map(|(p, q)| {
            ik.solve_all(&arm, p, q)
                .ok()
                .and_then(|all| {
                    all.iter()
                        .find(|c| arm::ik::joint_distance_squared(&c.joints_rad, q) < 1e-12)
                        .map(|c| c.label)
                })
                .unwrap_or(arm::Label::ALL[0])
        })
        .collect();
    for k in 0..n {
        let i = k & 255;
        match what.as_str() {
            "frame" => drop(black_box(tool_frame(&arm, black_box(&qs[i])))),
            "fk" => drop(black_box(forward_kinematics(&arm, black_box(&qs[i])))),
            "jacobian" => drop(black_box(jacobian(&arm, black_box(&qs[i])))),
            "ik-all" => drop(black_box(ik.solve_all(&arm, black_box(&poses[i]), &qs[i]))),
            "ik" => drop(black_box(ik.solve(
                &arm,
                black_box(&poses[i]),
                Stance::FREE,
                &qs[i],
            ))),
            "ik-label" => drop(black_box(ik.solve_label(
                &arm,
                black_box(&poses[i]),
                labels[i],
                &qs[i],
            ))),
            "ik-arm" => drop(black_box(ik.solve(
                &arm,
                black_box(&poses[i]),
                Stance {
                    wrist: None,
                    ..Stance::exactly(labels[i])
                },
                &qs[i],
            ))),
            other => {
                eprintln!("unknown function `{other}`");
                std::process::exit(2);
            }
        }
    }
}
