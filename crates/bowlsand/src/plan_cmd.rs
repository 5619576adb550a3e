//! `bowlsand plan`: plan a trajectory on the bowl, print its summary, write its
//! samples to CSV. Angles on the command line in degrees (`--angle`), everything
//! else in mm, rad, s.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use plan::{Cell, Mounting, OrientationMode, PlanRequest, TrajectoryKind};

/// `bowlsand plan …`
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Trajectory: 1, 2 (thesis), spiral[:TURNS] or passes:N.
    #[arg(long, default_value = "2")]
    pub trajectory: String,
    /// Contact angle θ, degrees, in [0, 80] (thesis: 30; 45 in Table 5.2).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub angle: f64,
    /// Tool orientation: fixed in the world (thesis) or at θ to the local normal.
    #[arg(long, value_enum, default_value_t = Orientation::World)]
    pub orientation: Orientation,
    /// Cell layout TOML (default: the built-in cell).
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Robot mounting; overrides the cell file's.
    #[arg(long, value_enum)]
    pub mounting: Option<MountingArg>,
    /// Write the samples to this CSV file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Joint speed limit, rad/s (default 0.62; at most the arm's 3.14).
    #[arg(long)]
    pub joint_speed: Option<f64>,
    /// Time to leave the ready position, s (default 18; first contact stays at 25 s).
    #[arg(long)]
    pub leave_ready: Option<f64>,
    /// Time from the last contact back to ready, s (default 8).
    #[arg(long)]
    pub return_time: Option<f64>,
}

/// `--orientation`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Orientation {
    /// u = (sin θ, 0, −cos θ) fixed in the world.
    World,
    /// u = Ry(−θ)·m, m the inward normal of the nominal bowl.
    Normal,
}

/// `--mounting`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MountingArg {
    /// On the table (thesis).
    Upright,
    /// Hung above the bowl (`plan::Mounting::inverted_over` its axis).
    Inverted,
}

/// Parses `1`, `2`, `spiral`, `spiral:T`, `passes:N` (as scenario files do).
fn trajectory(s: &str) -> anyhow::Result<TrajectoryKind> {
    lab::scenario::parse_trajectory(s).with_context(|| {
        format!("--trajectory {s}: expected 1, 2, spiral, spiral:TURNS (0 < TURNS ≤ 50) or passes:N (1 ≤ N ≤ 64)")
    })
}

/// Runs `bowlsand plan`; returns the exit code (0 planned, 1 refused by a check or
/// out of reach, 2 bad input).
pub fn run(args: PlanArgs) -> anyhow::Result<i32> {
    let mut cell = match &args.cell {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            Cell::from_toml_str(&text).with_context(|| format!("in {}", path.display()))?
        }
        None => Cell::default(),
    };
    match args.mounting {
        Some(MountingArg::Upright) => cell.mounting = Mounting::Upright,
        Some(MountingArg::Inverted) if !matches!(cell.mounting, Mounting::Inverted { .. }) => {
            cell.mounting = Mounting::inverted_over(cell.bowl_x_mm, cell.bowl_y_mm);
        }
        _ => {}
    }
    let mut req = PlanRequest {
        kind: trajectory(&args.trajectory)?,
        contact_angle_rad: args.angle.to_radians(),
        orientation: match args.orientation {
            Orientation::World => OrientationMode::World,
            Orientation::Normal => OrientationMode::Normal,
        },
        ..PlanRequest::default()
    };
    if let Some(t) = args.return_time {
        req.timeline.return_s = t;
    }
    if let Some(t) = args.leave_ready {
        req.timeline.leave_ready_s = t;
    }
    if let Some(v) = args.joint_speed {
        req.limits.joint_speed_rad_s = v;
    }
    let p = match plan::plan(&cell, &req) {
        Ok(p) => p,
        Err(
            e @ (plan::PlanError::Check(_)
            | plan::PlanError::Reachability(_)
            | plan::PlanError::Timeline(_)),
        ) => {
            eprintln!("plan refused: {e}");
            return Ok(1);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(2);
        }
    };
    let s = p.summary();
    let r = &p.report;
    let names = [
        "waist",
        "shoulder",
        "elbow",
        "wrist roll",
        "wrist pitch",
        "tool roll",
    ];
    outln!(
        "trajectory {} · θ = {}° · {:?} orientation · {} mounting · {} · stance {}",
        args.trajectory,
        args.angle,
        req.orientation,
        cell.mounting.name(),
        cell.tool.name,
        p.stance
    );
    outln!(
        "duration            {:.3} s ({} samples at {} Hz)",
        s.duration_s,
        p.samples.len(),
        (1.0 / p.sample_period_s).round()
    );
    match s.contact_window_s {
        Some((a, b)) => outln!("contact window      {a:.3} – {b:.3} s"),
        None => outln!("contact window      none"),
    }
    outln!(
        "path in contact     {:.1} mm on the surface, {:.1} mm of S_p",
        s.contact_path_mm,
        s.sp_path_mm
    );
    let (v, j, t) = r.peak_joint_speed;
    outln!(
        "peak joint speed    {v:.4} rad/s, joint {} ({}), t = {t:.3} s (limit {})",
        j + 1,
        names[j],
        req.limits.joint_speed_rad_s
    );
    let (m, j, t) = r.closest_joint_limit;
    outln!(
        "closest joint limit {m:.4} rad, joint {} ({}), t = {t:.3} s",
        j + 1,
        names[j]
    );
    let (sg, t) = r.closest_singularity;
    outln!(
        "closest singularity σ_min {sg:.4} at t = {t:.3} s (certified ≥ {:.4} on every Cartesian sample)",
        r.singularity_lower_bound
    );
    for e in plan::Event::ALL {
        let times: Vec<String> = p
            .samples
            .iter()
            .filter(|x| x.event == Some(e))
            .map(|x| format!("{:.3}", x.time_s))
            .collect();
        if !times.is_empty() {
            outln!("  {:<14} {}", e.name(), times.join(", "));
        }
    }
    if let Some(path) = &args.out {
        std::fs::write(path, p.to_csv()).with_context(|| format!("writing {}", path.display()))?;
        outln!("wrote {}", path.display());
    }
    Ok(0)
}
