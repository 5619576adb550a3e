//! Steps the bench's sanding scenes (pad on the bottom, pad tilted 10° on the wall) a
//! fixed number of times, for instruction-count profiles of the contact step:
//! `valgrind --tool=callgrind target/release/examples/contact_steps wall 2000 [rings]`
//! (`rings`: the pad's sampling rings, default 4 = 32 cells).
//! Prints the mean contact force (so the work cannot be optimised away) and the time
//! per step of the fastest 500-step chunk.

use arm::Pose;
use sim::SimCell;

#[path = "../benches/support/scenes.rs"]
mod scenes;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map(String::as_str).unwrap_or("wall");
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let pose_at: fn(&SimCell, f64) -> Pose = match scene {
        "bottom" => scenes::pad_down_above_bottom,
        _ => scenes::pad_on_far_wall,
    };
    let rings: usize = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(cell::sander::PadModel::default().rings);
    let mut cell = scenes::sanding_cell(5e-4, pose_at, rings);
    // Wall time per step: the fastest of the 500-step chunks, robust to other jobs'
    // preemptions on a shared machine (callgrind's instruction counts are the steadier
    // measure; this one is for orientation).
    let mut sum = 0.0;
    let mut best = f64::INFINITY;
    let mut done = 0;
    while done < steps {
        let chunk = (steps - done).min(500);
        let t0 = std::time::Instant::now();
        for _ in 0..chunk {
            cell.step().unwrap();
            sum += cell.probe().contact.normal_force;
        }
        best = best.min(t0.elapsed().as_secs_f64() / chunk as f64);
        done += chunk;
    }
    println!(
        "{scene}: {steps} steps, mean normal force {:.6} N, fastest chunk {:.2} µs/step",
        sum / steps as f64,
        best * 1e6
    );
}
