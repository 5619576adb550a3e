//! The search that chose the default bowl placement ([`plan::layout::DEFAULT_BOWL_X_MM`],
//! [`plan::layout::DEFAULT_CHUCK_HEIGHT_MM`]).
//!
//! Over a grid of bowl-axis distance x (mm) and chuck height (mm), plan the thesis's
//! Trajectory 2 (world orientation, 30°, default timeline and limits) in one stance and score the placement by the least, over all samples, of min(closest joint-limit margin in rad, σ_min of the normalised
//! Jacobian); placements where a plan fails score −1. Prints the ten best.
//!
//! `cargo run --release -p plan --example placement_search [x0 x1 dx h0 h1 dh] [--both]`
//! (`--both` also requires Trajectory 1 to plan and scores it too).

use ::plan::{Cell, PlanRequest, TrajectoryKind, plan};

/// Score of one placement: (score, [margin, σ_min, unused, unused]).
fn score(x: f64, h: f64, both: bool) -> (f64, [f64; 4]) {
    let cell = Cell {
        bowl_x_mm: x,
        chuck_height_mm: h,
        ..Cell::default()
    };
    let mut out = [f64::NAN; 4];
    let mut s = f64::INFINITY;
    let kinds: &[TrajectoryKind] = if both {
        &[TrajectoryKind::Thesis2, TrajectoryKind::Thesis1]
    } else {
        &[TrajectoryKind::Thesis2]
    };
    for (k, &kind) in kinds.iter().enumerate() {
        let req = PlanRequest {
            kind,
            ..PlanRequest::default()
        };
        match plan(&cell, &req) {
            Ok(p) => {
                let m = p.report.closest_joint_limit.0;
                let sg = p
                    .report
                    .closest_singularity
                    .0
                    .min(p.report.singularity_lower_bound.max(0.0));
                out[2 * k] = m;
                out[2 * k + 1] = sg;
                s = s.min(m.min(sg));
            }
            Err(_) => return (-1.0, out),
        }
    }
    (s, out)
}

fn main() {
    let both = std::env::args().any(|a| a == "--both");
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|v| v.parse().ok())
        .collect();
    let (x0, x1, dx, h0, h1, dh) = if a.len() == 6 {
        (a[0], a[1], a[2], a[3], a[4], a[5])
    } else {
        (400.0, 700.0, 20.0, 0.0, 300.0, 20.0)
    };
    let mut results = Vec::new();
    let mut x = x0;
    while x <= x1 + 1e-9 {
        let mut h = h0;
        while h <= h1 + 1e-9 {
            let (s, parts) = score(x, h, both);
            results.push((s, x, h, parts));
            h += dh;
        }
        x += dx;
    }
    results.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!("score = min over Trajectory 2 of min(joint-limit margin rad, σ_min)");
    println!("x_mm chuck_mm score | margin σ_min");
    for (s, x, h, p) in results.iter().take(10) {
        println!(
            "{x:.0} {h:.0} {s:.4} | {:.4} {:.4} | {:.4} {:.4}",
            p[0], p[1], p[2], p[3]
        );
    }
    let feasible = results.iter().filter(|r| r.0 >= 0.0).count();
    println!("{feasible} of {} placements plan", results.len());
}
