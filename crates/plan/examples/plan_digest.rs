//! Plans 40 configurations (4 trajectory kinds × 2 orientation modes × 5 contact
//! angles of 20–40°, on the default, the inverted and the BTU cell in turn) and prints one
//! line each: the outcome and a digest of the whole result written out with every
//! float in its shortest round-trip form, so two builds print the same line exactly
//! when their plans (or failures: check, time and numbers) are identical bit for bit.
//! A second digest covers the samples alone (failures included), so a change to the
//! checks' certificates, which may move the report's σ_min nodes, can be told from a
//! change to the planned motion.
//!
//! ```text
//! cargo run --release -p plan --example plan_digest > before.txt
//! # change the planner, then
//! cargo run --release -p plan --example plan_digest | diff before.txt -
//! ```

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use plan::{Cell, OrientationMode, PlanRequest, Tool, TrajectoryKind};

fn main() {
    let kinds = [
        TrajectoryKind::Thesis1,
        TrajectoryKind::Thesis2,
        TrajectoryKind::Passes(3),
        TrajectoryKind::Spiral { turns: 1.5 },
    ];
    let cells = [
        Cell::default(),
        Cell::inverted(),
        Cell {
            tool: Tool::btu(),
            ..Cell::default()
        },
    ];
    let mut n = 0;
    for kind in kinds {
        for orientation in [OrientationMode::World, OrientationMode::Normal] {
            for deg in [20.0f64, 25.0, 30.0, 35.0, 40.0] {
                let cell = &cells[n % cells.len()];
                let mut request = PlanRequest {
                    kind,
                    orientation,
                    contact_angle_rad: deg.to_radians(),
                    ..PlanRequest::default()
                };
                // Faster joint moves so the inverted cell's long move to the
                // pre-approach pose fits the default timeline.
                request.limits.joint_speed_rad_s = 1.5;
                let result = plan::plan(cell, &request);
                // DefaultHasher::new() has fixed keys: the digest is the same in every run.
                let mut h = DefaultHasher::new();
                format!("{result:?}").hash(&mut h);
                let mut motion = DefaultHasher::new();
                match &result {
                    Ok(p) => format!("{:?}", p.samples),
                    Err(e) => format!("{e:?}"),
                }
                .hash(&mut motion);
                let outcome = match &result {
                    Ok(p) => format!("ok {} samples", p.samples.len()),
                    Err(e) => {
                        let e = e.to_string();
                        format!("err {}", e.chars().take(90).collect::<String>())
                    }
                };
                println!(
                    "{n:2} cell {} {kind:?} {orientation:?} {deg}°: {:016x} samples {:016x} {outcome}",
                    n % cells.len(),
                    h.finish(),
                    motion.finish()
                );
                n += 1;
            }
        }
    }
}
