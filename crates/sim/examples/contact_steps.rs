//! Steps the bench's sanding scenes (pad on the bottom, pad tilted 10° on the wall) a
//! fixed number of times, for instruction-count profiles of the contact step:
//! `valgrind --tool=callgrind target/release/examples/contact_steps wall 2000`.
//! Prints the mean contact force (so the work cannot be optimised away) and the time
//! per step of the fastest 500-step chunk.

use arm::{AnalyticIk, Pose, Stance};
use cell::BowlSurface;
use hw::{ArmCommand, Clock, Robot};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use sim::{SimCell, SimConfig};

fn pad_down_above_bottom(cell: &SimCell, height_mm: f64) -> Pose {
    let bottom = cell.bowl().unwrap().world_from_bowl() * nalgebra::Point3::origin();
    let down = Rotation3::from_matrix_unchecked(Matrix3::new(
        1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0,
    ));
    Isometry3::from_parts(
        Translation3::new(bottom.x + 20.0, bottom.y, bottom.z + height_mm),
        UnitQuaternion::from_rotation_matrix(&down),
    )
}

fn pad_on_far_wall(cell: &SimCell, height_mm: f64) -> Pose {
    let bowl = cell.bowl().unwrap();
    let wall = bowl.closest_point(&nalgebra::Point3::new(140.0, 0.0, 60.0));
    let to_world = bowl.world_from_bowl();
    let (at, normal) = (to_world * wall.closest, to_world * wall.normal);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 10f64.to_radians());
    let z = tilt * -normal;
    let x = Vector3::y().cross(&z).normalize();
    let rot = Rotation3::from_basis_unchecked(&[x, z.cross(&x), z]);
    Isometry3::from_parts(
        Translation3::from(at.coords - z * height_mm),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map(String::as_str).unwrap_or("wall");
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let pose_at: fn(&SimCell, f64) -> Pose = match scene {
        "bottom" => pad_down_above_bottom,
        _ => pad_on_far_wall,
    };
    let mut config = SimConfig::thesis(7, Vector3::new(480.0, 0.0, 0.0));
    config.physics_step_s = 4e-4;
    let probe = SimCell::new(&config).unwrap();
    let arm = probe.arm();
    let ik = AnalyticIk::new(arm).unwrap();
    let solve = |h| {
        ik.solve(arm, &pose_at(&probe, h), Stance::FREE, arm.ready_position())
            .unwrap()
            .joints_rad
    };
    config.initial_joints = solve(5.0);
    let mut cell = SimCell::new(&config).unwrap();
    cell.send(&ArmCommand::Position(solve(-0.3))).unwrap();
    cell.wait_until(0.5);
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
