//! The search that chose the inverted robot's default base
//! ([`plan::layout::DEFAULT_INVERTED_BASE_OFFSET_MM`] from the bowl axis,
//! [`plan::layout::DEFAULT_INVERTED_BASE_Z_MM`] high).
//!
//! Over a grid of base offsets from the bowl axis (world x, y, mm) and base heights
//! (mm), with the robot hung above the default bowl, plan a spiral of `turns` turns
//! (the timeline of the inverted spiral test: leave ready at 10 s, 25 s a turn, 14 s
//! back to ready). A placement scores the smaller of its certified σ_min over 0.04 and
//! its closest joint-limit margin over 0.05 rad (the checks' thresholds; above 1 it
//! plans); the ten best are printed, and with `--why` every placement's outcome.
//!
//! `cargo run --release -p plan --example inverted_placement_search [turns [dx0 dx1 ddx dy0 dy1 ddy z0 z1 dz]] [--why]`
//! (default: 0.9 turns, dx ∈ [100, 180], dy ∈ [−60, 20], z ∈ [1200, 1300], all in 10 mm steps).

use plan::{Cell, Mounting, PlanRequest, TrajectoryKind, plan};

#[path = "support/grid.rs"]
mod grid;
use grid::grid;

fn main() {
    let why = std::env::args().any(|a| a == "--why");
    let nums: Vec<f64> = std::env::args()
        .skip(1)
        .filter(|a| a != "--why")
        .map(|a| {
            a.parse()
                .expect("numbers: turns [dx0 dx1 ddx dy0 dy1 ddy z0 z1 dz]")
        })
        .collect();
    let turns = nums.first().copied().unwrap_or(0.9);
    let g = if nums.len() >= 10 {
        [
            grid(nums[1], nums[2], nums[3]),
            grid(nums[4], nums[5], nums[6]),
            grid(nums[7], nums[8], nums[9]),
        ]
    } else {
        [
            grid(100.0, 180.0, 10.0),
            grid(-60.0, 20.0, 10.0),
            grid(1200.0, 1300.0, 10.0),
        ]
    };
    let mut req = PlanRequest {
        kind: TrajectoryKind::Spiral { turns },
        ..PlanRequest::default()
    };
    req.timeline.leave_ready_s = 10.0;
    req.timeline.return_s = 14.0;
    req.timeline.spiral_turn_s = 25.0;
    let mut scored = Vec::new();
    for &z in &g[2] {
        for &dx in &g[0] {
            for &dy in &g[1] {
                let mut cell = Cell::default();
                cell.mounting = Mounting::Inverted {
                    base_mm: nalgebra::Vector3::new(cell.bowl_x_mm + dx, cell.bowl_y_mm + dy, z),
                };
                match plan(&cell, &req) {
                    Ok(p) => {
                        let (sigma, limit) = (
                            p.report.singularity_lower_bound,
                            p.report.closest_joint_limit.0,
                        );
                        let score = (sigma / 0.04).min(limit / 0.05);
                        if why {
                            println!(
                                "dx {dx} dy {dy} z {z}: σ_min ≥ {sigma:.4}, joint limit {limit:.4} rad"
                            );
                        }
                        scored.push((score, dx, dy, z, sigma, limit));
                    }
                    Err(e) if why => println!("dx {dx} dy {dy} z {z}: {e}"),
                    Err(_) => {}
                }
            }
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "{} of {} placements plan a {turns}-turn spiral; the best:",
        scored.len(),
        g.iter().map(Vec::len).product::<usize>()
    );
    for (score, dx, dy, z, sigma, limit) in scored.iter().take(10) {
        println!(
            "  offset ({dx}, {dy}) mm, {z} mm high: score {score:.3} (σ_min ≥ {sigma:.4}, joint limit {limit:.4} rad)"
        );
    }
}
