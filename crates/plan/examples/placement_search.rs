//! The search that chose the default bowl placement ([`plan::layout::DEFAULT_BOWL_X_MM`],
//! [`plan::layout::DEFAULT_BOWL_Y_MM`], [`plan::layout::DEFAULT_CHUCK_HEIGHT_MM`]).
//!
//! Over a grid of bowl-axis position x, y (world, mm) and chuck height (mm), plan every
//! trajectory/angle combination the thesis ran on its one cell — Trajectory 2 at 30°
//! (most tables) and 45° (Table 5.2), Trajectory 1 at 30° (Table 5.3) — plus
//! Trajectory 1 at 45° and Trajectory 2 at 30° with the ball transfer unit, all in
//! world orientation with the default timeline and limits. A placement scores the
//! least, over the combinations, of min(closest joint-limit margin in rad, σ_min of
//! the normalised Jacobian), the σ_min being the smaller of the least evaluated one
//! and the certified lower bound (see `plan::check`); a placement where any
//! combination fails scores −1. Prints the ten best with each combination's margin and
//! σ_min.
//!
//! With `--y0` a placement must also plan Trajectory 2 at 30° with its axis moved to
//! y = 0: the lab's built-in scenario (`lab::Scenario::uncalibrated`) takes x and the
//! chuck height from this crate's defaults but still sets y = 0, and `bowlsand run`
//! must keep planning until it reads [`plan::layout::DEFAULT_BOWL_Y_MM`].
//!
//! `cargo run --release -p plan --example placement_search [x0 x1 dx h0 h1 dh [y0 y1 dy]] [--y0] [--why]`
//! (`--why` prints every placement's margins or failures). The default grid is
//! x ∈ [400, 560] step 20, h ∈ [100, 300] step 20, y = 0.

use ::plan::{Cell, PlanRequest, Tool, TrajectoryKind, plan};

#[path = "support/grid.rs"]
mod grid;
use grid::grid;

/// One thing every placement must plan.
struct Combination {
    /// Column label.
    label: &'static str,
    /// Which trajectory.
    kind: TrajectoryKind,
    /// Contact angle, deg.
    angle_deg: f64,
    /// The ball transfer unit instead of the sander.
    btu: bool,
}

/// The combinations every placement must plan.
const COMBINATIONS: [Combination; 5] = [
    Combination {
        label: "T2@30",
        kind: TrajectoryKind::Thesis2,
        angle_deg: 30.0,
        btu: false,
    },
    Combination {
        label: "T2@45",
        kind: TrajectoryKind::Thesis2,
        angle_deg: 45.0,
        btu: false,
    },
    Combination {
        label: "T1@30",
        kind: TrajectoryKind::Thesis1,
        angle_deg: 30.0,
        btu: false,
    },
    Combination {
        label: "T1@45",
        kind: TrajectoryKind::Thesis1,
        angle_deg: 45.0,
        btu: false,
    },
    Combination {
        label: "BTU T2@30",
        kind: TrajectoryKind::Thesis2,
        angle_deg: 30.0,
        btu: true,
    },
];

/// Margins of one plan: (joint-limit margin rad, σ_min), or the failure's text.
type Margins = Result<(f64, f64), String>;

/// Plans `kind` at `angle_deg` on `cell` and returns its margins.
fn margins(cell: &Cell, kind: TrajectoryKind, angle_deg: f64) -> Margins {
    let req = PlanRequest {
        kind,
        contact_angle_rad: angle_deg.to_radians(),
        ..PlanRequest::default()
    };
    let p = plan(cell, &req).map_err(|e| e.to_string())?;
    // The certified bound covers the samples between exact evaluations.
    let sigma = p
        .report
        .closest_singularity
        .0
        .min(p.report.singularity_lower_bound.max(0.0));
    Ok((p.report.closest_joint_limit.0, sigma))
}

/// Plans every combination on the placement (x, y, h) — and, with `y0`, Trajectory 2
/// at 30° at (x, 0, h) — and returns the score (−1 when any fails) with each
/// combination's margins.
fn score(x: f64, y: f64, h: f64, y0: bool) -> (f64, Vec<Margins>) {
    let cell = Cell {
        bowl_x_mm: x,
        bowl_y_mm: y,
        chuck_height_mm: h,
        ..Cell::default()
    };
    let mut parts: Vec<Margins> = COMBINATIONS
        .iter()
        .map(|c| {
            let cell = if c.btu {
                Cell {
                    tool: Tool::btu(),
                    ..cell.clone()
                }
            } else {
                cell.clone()
            };
            margins(&cell, c.kind, c.angle_deg)
        })
        .collect();
    let mut s = parts
        .iter()
        .map(|p| p.as_ref().map_or(-1.0, |(m, sg)| m.min(*sg)))
        .fold(f64::INFINITY, f64::min);
    if y0 {
        let on_axis = Cell {
            bowl_y_mm: 0.0,
            ..cell
        };
        let p = margins(&on_axis, TrajectoryKind::Thesis2, 30.0);
        if p.is_err() {
            s = -1.0;
        }
        parts.push(p);
    }
    (s, parts)
}

fn main() {
    let why = std::env::args().any(|a| a == "--why");
    let y0 = std::env::args().any(|a| a == "--y0");
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|v| v.parse().ok())
        .collect();
    let (xs, hs) = if a.len() >= 6 {
        (grid(a[0], a[1], a[2]), grid(a[3], a[4], a[5]))
    } else {
        (grid(400.0, 560.0, 20.0), grid(100.0, 300.0, 20.0))
    };
    let ys = if a.len() >= 9 {
        grid(a[6], a[7], a[8])
    } else {
        vec![0.0]
    };
    let mut labels: Vec<&str> = COMBINATIONS.iter().map(|c| c.label).collect();
    if y0 {
        labels.push("T2@30 at y=0");
    }
    let mut results = Vec::new();
    for &y in &ys {
        for &x in &xs {
            for &h in &hs {
                let (s, parts) = score(x, y, h, y0);
                if why {
                    for (label, p) in labels.iter().zip(&parts) {
                        match p {
                            Ok((m, sg)) => {
                                println!("{x:.0} {y:.0} {h:.0} {label} margin {m:.4} σ_min {sg:.4}")
                            }
                            Err(e) => println!("{x:.0} {y:.0} {h:.0} {label} FAILS: {e}"),
                        }
                    }
                }
                results.push((s, x, y, h, parts));
            }
        }
    }
    results.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "score = min over {} of min(joint-limit margin rad, σ_min)",
        labels.join(", ")
    );
    print!("x_mm y_mm chuck_mm score");
    for label in &labels {
        print!(" | {label} margin σ_min");
    }
    println!();
    for (s, x, y, h, parts) in results.iter().take(10) {
        print!("{x:.0} {y:.0} {h:.0} {s:.4}");
        for p in parts {
            match p {
                Ok((m, sg)) => print!(" | {m:.4} {sg:.4}"),
                Err(_) => print!(" | fails"),
            }
        }
        println!();
    }
    let feasible = results.iter().filter(|r| r.0 >= 0.0).count();
    println!("{feasible} of {} placements plan all", results.len());
}
