//! `bowlsand kin`: forward and inverse kinematics and motor conversions from the
//! command line. Angles in rad (deg with `--deg`), lengths in mm.

use std::path::PathBuf;

use anyhow::Context;
use arm::kinematics::forward_kinematics;
use arm::motor::{joints_from_pulses, motor_pulses};
use arm::numeric_ik::{NumericIkOptions, solve_numeric};
use arm::{AnalyticIk, JointVector, SerialArm, Stance, WorldCoordinates};
use clap::{Args, Subcommand};
use serde_json::json;

use crate::io::{Answer, Failure, numbers, parse_numbers, serve, tidy};

/// `bowlsand kin …`
#[derive(Debug, Args)]
pub struct KinArgs {
    #[command(subcommand)]
    command: KinCommand,
}

#[derive(Debug, Subcommand)]
enum KinCommand {
    /// Forward kinematics: J1..J6 → x y z yaw pitch roll of the tool.
    Fk {
        /// Six user joint angles (rad, or deg with --deg).
        #[arg(allow_negative_numbers = true)]
        joints: Vec<String>,
        #[command(flatten)]
        common: Common,
    },
    /// Inverse kinematics: X Y Z YAW PITCH ROLL → LABEL j1..j6.
    ///
    /// With --batch each stdin line is `S X Y Z YAW PITCH ROLL [O1..O6]`: the stance,
    /// the pose and optionally the previous joints (default: the ready position).
    Ik {
        /// Tool pose in the world: x y z (mm) yaw pitch roll (rad, or deg with --deg).
        #[arg(allow_negative_numbers = true)]
        pose: Vec<String>,
        /// Stance: reach F|B, elbow U|D, wrist N|F, each may be * (free).
        #[arg(long, default_value = "***")]
        stance: String,
        /// Previous joints J1,J2,J3,J4,J5,J6 that pick the nearest solution (default: ready).
        #[arg(long, allow_negative_numbers = true, allow_hyphen_values = true)]
        from: Option<String>,
        /// Print all eight solutions with their limit status.
        #[arg(long)]
        all: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Joint angles → motor encoder pulses: J1..J6 → m1..m6.
    Motor {
        /// Six user joint angles (rad, or deg with --deg).
        #[arg(allow_negative_numbers = true)]
        joints: Vec<String>,
        #[command(flatten)]
        common: Common,
    },
    /// Motor encoder pulses → joint angles: M1..M6 → j1..j6.
    Joints {
        /// Six integer pulse counts.
        #[arg(allow_negative_numbers = true)]
        pulses: Vec<String>,
        #[command(flatten)]
        common: Common,
    },
}

#[derive(Debug, Args)]
struct Common {
    /// Angles in and out in degrees instead of radians.
    #[arg(long)]
    deg: bool,
    /// Read one input per stdin line and answer each on its own line.
    #[arg(long)]
    batch: bool,
    /// Print results as JSON (one value per line).
    #[arg(long)]
    json: bool,
    /// Arm description (TOML); the CRS A465 by default.
    #[arg(long, value_name = "FILE.toml")]
    robot: Option<PathBuf>,
}

impl Common {
    fn arm(&self) -> anyhow::Result<SerialArm> {
        match &self.robot {
            None => Ok(SerialArm::crs_a465()),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                arm::robot_file::arm_from_toml(&text)
                    .with_context(|| format!("in {}", path.display()))
            }
        }
    }

    /// Angle unit factors: input → rad, rad → output.
    fn angle_scale(&self) -> (f64, f64) {
        if self.deg {
            (1f64.to_radians(), 1f64.to_degrees())
        } else {
            (1.0, 1.0)
        }
    }
}

const JOINT_NAMES: [&str; 6] = ["J1", "J2", "J3", "J4", "J5", "J6"];
const POSE_NAMES: [&str; 6] = ["X", "Y", "Z", "YAW", "PITCH", "ROLL"];
const PREVIOUS_NAMES: [&str; 6] = ["O1", "O2", "O3", "O4", "O5", "O6"];

/// Runs a `kin` command; returns the exit status.
pub fn run(args: KinArgs) -> anyhow::Result<i32> {
    match args.command {
        KinCommand::Fk { joints, common } => {
            let arm = common.arm()?;
            let (to_rad, from_rad) = common.angle_scale();
            serve(common.batch, common.json, &joints, |t| {
                let q = parse_joints(t, &JOINT_NAMES, to_rad)?;
                let w = WorldCoordinates::from_pose(&forward_kinematics(&arm, &q));
                let v = [
                    w.x,
                    w.y,
                    w.z,
                    w.yaw * from_rad,
                    w.pitch * from_rad,
                    w.roll * from_rad,
                ]
                .map(tidy);
                Ok(Answer {
                    text: numbers(v),
                    json: json!({"x": v[0], "y": v[1], "z": v[2], "yaw": v[3], "pitch": v[4], "roll": v[5]}),
                })
            })
        }
        KinCommand::Ik {
            pose,
            stance,
            from,
            all,
            common,
        } => {
            if all && common.batch && !common.json {
                eprintln!(
                    "error: invalid-input: --all --batch prints eight lines per input; add --json to get one line each"
                );
                return Ok(2);
            }
            let arm = common.arm()?;
            let solver = IkSolver::new(&arm);
            let (to_rad, from_rad) = common.angle_scale();
            // One-shot calls are turned into a batch line `S X..ROLL [O1..O6]`.
            let mut tokens = Vec::new();
            if !common.batch {
                tokens.push(stance);
                tokens.extend(pose);
                if let Some(from) = from {
                    tokens.extend(from.split(',').map(|s| s.trim().to_string()));
                }
            } else if !pose.is_empty() || from.is_some() || stance != "***" {
                eprintln!(
                    "error: invalid-input: with --batch, stance, pose and previous joints come from stdin lines"
                );
                return Ok(2);
            }
            serve(common.batch, common.json, &tokens, |t| {
                let (stance, rest) = t
                    .split_first()
                    .ok_or_else(|| Failure::invalid("empty line"))?;
                let stance: Stance = stance
                    .parse()
                    .map_err(|e| Failure::invalid(format!("{e}")))?;
                if rest.len() != 6 && rest.len() != 12 {
                    return Err(Failure::invalid(format!(
                        "expected a stance, 6 pose numbers (X Y Z YAW PITCH ROLL) and optionally 6 previous joints, got {} numbers",
                        rest.len()
                    )));
                }
                let p = parse_numbers(&rest[..6], &POSE_NAMES)?;
                let w = WorldCoordinates::from_array([
                    p[0],
                    p[1],
                    p[2],
                    p[3] * to_rad,
                    p[4] * to_rad,
                    p[5] * to_rad,
                ]);
                let previous = if rest.len() == 12 {
                    parse_joints(&rest[6..], &PREVIOUS_NAMES, to_rad)?
                } else {
                    *arm.ready_position()
                };
                let target = w.to_pose();
                let deg = |q: &JointVector| q.map(|v| tidy(v * from_rad));
                if all {
                    let candidates = solver.all(&arm, &target, &previous)?;
                    let text = candidates
                        .iter()
                        .map(|(label, q, ok)| {
                            let status = if *ok {
                                "within-limits"
                            } else {
                                "out-of-limits"
                            };
                            format!("{label} {} {status}", numbers(deg(q).iter().copied()))
                        })
                        .collect::<Vec<_>>()
                        .join("\n");
                    let json = candidates
                        .iter()
                        .map(|(label, q, ok)| json!({"label": label, "joints": deg(q).as_slice(), "within_limits": ok}))
                        .collect::<Vec<_>>();
                    Ok(Answer {
                        text,
                        json: json.into(),
                    })
                } else {
                    let (label, q) = solver.one(&arm, &target, stance, &previous)?;
                    let q = deg(&q);
                    Ok(Answer {
                        text: format!("{label} {}", numbers(q.iter().copied())),
                        json: json!({"label": label, "joints": q.as_slice()}),
                    })
                }
            })
        }
        KinCommand::Motor { joints, common } => {
            let arm = common.arm()?;
            let (to_rad, _) = common.angle_scale();
            serve(common.batch, common.json, &joints, |t| {
                let q = parse_joints(t, &JOINT_NAMES, to_rad)?;
                let p = motor_pulses(&arm, &q).map_err(|e| Failure::invalid(e.to_string()))?;
                Ok(Answer {
                    text: p.map(|v| v.to_string()).join(" "),
                    json: json!(p),
                })
            })
        }
        KinCommand::Joints { pulses, common } => {
            let arm = common.arm()?;
            let (_, from_rad) = common.angle_scale();
            serve(common.batch, common.json, &pulses, |t| {
                if t.len() != 6 {
                    return Err(Failure::invalid(format!(
                        "expected 6 integer pulse counts (M1 M2 M3 M4 M5 M6), got {}",
                        t.len()
                    )));
                }
                let mut p = [0i64; 6];
                for (i, tok) in t.iter().enumerate() {
                    p[i] = tok.parse().map_err(|_| {
                        Failure::invalid(format!("M{} is `{tok}`, which is not an integer", i + 1))
                    })?;
                }
                let q = joints_from_pulses(&arm, &p).map(|v| tidy(v * from_rad));
                Ok(Answer {
                    text: numbers(q.iter().copied()),
                    json: json!(q.as_slice()),
                })
            })
        }
    }
}

fn parse_joints(tokens: &[&str], names: &[&str], to_rad: f64) -> Result<JointVector, Failure> {
    let v = parse_numbers(tokens, names)?;
    Ok(JointVector::from_fn(|i, _| v[i] * to_rad))
}

/// The closed form where the arm has one, damped least squares otherwise.
// Built once per command, so the size difference between the variants costs nothing.
#[allow(clippy::large_enum_variant)]
enum IkSolver {
    Analytic(AnalyticIk),
    Numeric,
}

impl IkSolver {
    fn new(arm: &SerialArm) -> Self {
        match AnalyticIk::new(arm) {
            Ok(ik) => IkSolver::Analytic(ik),
            Err(_) => IkSolver::Numeric,
        }
    }

    fn ik_failure(e: arm::IkError) -> Failure {
        Failure {
            kind: e.kind(),
            message: e.to_string(),
        }
    }

    fn one(
        &self,
        arm: &SerialArm,
        target: &arm::Pose,
        stance: Stance,
        previous: &JointVector,
    ) -> Result<(String, JointVector), Failure> {
        match self {
            IkSolver::Analytic(ik) => ik
                .solve(arm, target, stance, previous)
                .map(|s| (s.label.to_string(), s.joints_rad))
                .map_err(Self::ik_failure),
            IkSolver::Numeric => {
                if stance != Stance::FREE {
                    return Err(Failure::invalid(format!(
                        "{} has no closed-form IK, so stances do not apply; use ***",
                        arm.name()
                    )));
                }
                solve_numeric(arm, target, previous, &NumericIkOptions::default())
                    .map(|s| ("NUM".to_string(), s.joints_rad))
                    .map_err(|e| Failure {
                        kind: "out-of-reach",
                        message: format!("numeric IK from the previous joints: {e}"),
                    })
            }
        }
    }

    fn all(
        &self,
        arm: &SerialArm,
        target: &arm::Pose,
        previous: &JointVector,
    ) -> Result<Vec<(String, JointVector, bool)>, Failure> {
        match self {
            IkSolver::Analytic(ik) => Ok(ik
                .solve_all(arm, target, previous)
                .map_err(Self::ik_failure)?
                .iter()
                .map(|c| (c.label.to_string(), c.joints_rad, c.within_limits()))
                .collect()),
            IkSolver::Numeric => Err(Failure::invalid(format!(
                "{} has no closed-form IK, so there are no branches to list",
                arm.name()
            ))),
        }
    }
}
