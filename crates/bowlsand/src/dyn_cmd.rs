//! `bowlsand dyn rnea|mass|gravity|identify` and `bowlsand model urdf`: the arm's
//! dynamics from the command line (issue 3).
//!
//! ```text
//! bowlsand dyn rnea Q1..Q6 V1..V6 A1..A6      → τ1..τ6 (rigid body + gravity; no rotor, no friction)
//! bowlsand dyn mass Q1..Q6                    → 36 numbers, row-major, kg·m²
//! bowlsand dyn gravity Q1..Q6                 → g1..g6, N·m
//! bowlsand dyn identify [--noise N] [--seed S] → table: parameter true estimated error
//! bowlsand model urdf [--robot FILE.toml] [--dynamics FILE.toml] → URDF on stdout
//! ```
//! Joint values are user-space radians (rad/s, rad/s²); torques N·m. Numbers print in
//! Rust's shortest round-trip form, space-separated.
//!
//! `--batch` reads one input per stdin line (the numbers the positional arguments would
//! hold) and answers each line with one line: the result, or `error: KIND: message`; the
//! exit code is 0 when every line was answered. Without `--batch`, an input error goes to
//! stderr as `error: KIND: message` with exit code 2 (as `bowlsand kin`). `--json` prints
//! one JSON object per answer instead (`{"tau_nm": [...]}`, `{"mass_matrix": [[...], ...]}`,
//! or `{"error": {"kind": ..., "message": ...}}`). Zero prints as `0`, never `-0`.
//!
//! Error kinds: `invalid-input` (not a number, wrong count, NaN or infinite), `overflow`
//! (a result not finite), `singular`, `invalid-model` (impossible parameters),
//! `identification`. An unreadable or invalid `--robot`/`--dynamics` file is an error of
//! the command (anyhow, with the file and line).
//!
//! Wiring (in `main.rs`): `Dyn(dyn_cmd::DynArgs)` → `dyn_cmd::run(args)`, and
//! `Model(dyn_cmd::ModelArgs)` → `dyn_cmd::run_model(args)`; both return the exit code.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::Context as _;
use arm::SerialArm;
use arm::dynamics::identification::{SimulatedIdentification, identify_simulated};
use arm::dynamics::{
    ArmDynamics, DynamicModel, DynamicsError, dynamic_model_from_toml, gravity_torques,
    joint_vector_from_slice, mass_matrix, rnea,
};
use clap::{Args, Subcommand};
use serde_json::json;

/// `bowlsand dyn …`: inverse dynamics, mass matrix, gravity, identification.
#[derive(Args, Debug, Clone, PartialEq)]
pub struct DynArgs {
    /// What to compute.
    #[command(subcommand)]
    pub command: DynCommand,
    /// Options shared by every `dyn` command.
    #[command(flatten)]
    pub common: CommonArgs,
}

/// Options of every dynamics command.
#[derive(Args, Debug, Clone, PartialEq, Default)]
pub struct CommonArgs {
    /// Arm geometry (robot TOML file); default: the CRS A465 preset.
    #[arg(long, global = true, value_name = "FILE.toml")]
    pub robot: Option<PathBuf>,
    /// Inertial model (dynamics TOML file, see `arm::dynamics::file`); default: the A465's
    /// assumed preset with the sanding tool.
    #[arg(long, global = true, value_name = "FILE.toml")]
    pub dynamics: Option<PathBuf>,
    /// Read one input per stdin line; answer each with one line.
    #[arg(long, global = true)]
    pub batch: bool,
    /// Print JSON objects instead of plain numbers.
    #[arg(long, global = true)]
    pub json: bool,
}

/// The `dyn` subcommands.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum DynCommand {
    /// Inverse dynamics τ = M(q)q̈ + C(q,q̇)q̇ + g(q) of the rigid bodies (no rotor inertia,
    /// no friction): Q1..Q6 (rad) V1..V6 (rad/s) A1..A6 (rad/s²) → τ1..τ6 (N·m).
    #[command(allow_negative_numbers = true)]
    Rnea {
        /// 18 numbers: joint angles, speeds, accelerations (omit with --batch).
        values: Vec<String>,
    },
    /// Mass matrix M(q), rigid bodies: Q1..Q6 (rad) → 36 numbers row-major (kg·m²).
    #[command(allow_negative_numbers = true)]
    Mass {
        /// 6 joint angles (omit with --batch).
        values: Vec<String>,
    },
    /// Gravity torques g(q): Q1..Q6 (rad) → g1..g6 (N·m).
    #[command(allow_negative_numbers = true)]
    Gravity {
        /// 6 joint angles (omit with --batch).
        values: Vec<String>,
    },
    /// Identify the base parameters from simulated measurements of the model: a random
    /// Fourier excitation, weighted least squares, validation on another trajectory.
    Identify {
        /// Standard deviation of the torque noise, N·m.
        #[arg(long, default_value_t = 0.5)]
        noise: f64,
        /// Seed of the trajectories and the noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// `bowlsand model …`.
#[derive(Args, Debug, Clone, PartialEq)]
pub struct ModelArgs {
    /// What to export.
    #[command(subcommand)]
    pub command: ModelCommand,
}

/// The `model` subcommands.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum ModelCommand {
    /// The arm (with tool and payload) as URDF on stdout: joint angles are user angles,
    /// inertials the model's.
    Urdf {
        /// Arm geometry (robot TOML file); default: the CRS A465 preset.
        #[arg(long, value_name = "FILE.toml")]
        robot: Option<PathBuf>,
        /// Inertial model (dynamics TOML file); default: the A465's assumed preset.
        #[arg(long, value_name = "FILE.toml")]
        dynamics: Option<PathBuf>,
    },
}

/// A failure to answer one input, with the kind printed before its message.
#[derive(Debug)]
struct Failure {
    kind: &'static str,
    message: String,
}

impl From<DynamicsError> for Failure {
    fn from(e: DynamicsError) -> Self {
        let kind = match e {
            DynamicsError::NonFiniteInput { .. } | DynamicsError::WrongCount { .. } => {
                "invalid-input"
            }
            DynamicsError::NonFiniteResult { .. } => "overflow",
            DynamicsError::Singular { .. } => "singular",
            DynamicsError::InvalidParameter { .. } => "invalid-model",
            DynamicsError::Identification { .. } => "identification",
        };
        Failure {
            kind,
            message: e.to_string(),
        }
    }
}

fn load_arm(path: Option<&PathBuf>) -> anyhow::Result<SerialArm> {
    let Some(path) = path else {
        return Ok(SerialArm::crs_a465());
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    arm::robot_file::arm_from_toml(&text).with_context(|| format!("in {}", path.display()))
}

fn load_model(path: Option<&PathBuf>) -> anyhow::Result<DynamicModel> {
    let Some(path) = path else {
        return Ok(DynamicModel::crs_a465());
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    dynamic_model_from_toml(&text).with_context(|| format!("in {}", path.display()))
}

/// The compiled dynamics of the chosen arm and inertial model.
fn load(robot: Option<&PathBuf>, dynamics: Option<&PathBuf>) -> anyhow::Result<ArmDynamics> {
    let arm = load_arm(robot)?;
    let model = load_model(dynamics)?;
    ArmDynamics::new(&arm, &model).context("the inertial model does not fit the arm")
}

/// Parses every word as an f64, naming the first that is not a number.
fn parse_numbers<S: AsRef<str>>(words: &[S]) -> Result<Vec<f64>, Failure> {
    words
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let w = w.as_ref();
            w.parse::<f64>().map_err(|_| Failure {
                kind: "invalid-input",
                message: format!("value {} is `{w}`, which is not a number", i + 1),
            })
        })
        .collect()
}

/// −0 as 0, so no output shows a sign on zero.
fn tidy(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

fn numbers_line(xs: &[f64]) -> String {
    xs.iter()
        .map(|x| format!("{}", tidy(*x)))
        .collect::<Vec<_>>()
        .join(" ")
}

fn tidy_all(xs: &[f64]) -> Vec<f64> {
    xs.iter().copied().map(tidy).collect()
}

/// One answer: plain numbers and their JSON form.
struct Answer {
    text: String,
    json: serde_json::Value,
}

fn answer(d: &ArmDynamics, command: &DynCommand, words: &[&str]) -> Result<Answer, Failure> {
    let x = parse_numbers(words)?;
    match command {
        DynCommand::Rnea { .. } => {
            if x.len() != 18 {
                return Err(DynamicsError::WrongCount {
                    what: "rnea needs Q1..Q6 V1..V6 A1..A6",
                    expected: 18,
                    found: x.len(),
                }
                .into());
            }
            let q = joint_vector_from_slice("joint angle", &x[0..6])?;
            let v = joint_vector_from_slice("joint speed", &x[6..12])?;
            let a = joint_vector_from_slice("joint acceleration", &x[12..18])?;
            let tau = rnea(d, &q, &v, &a)?;
            Ok(Answer {
                text: numbers_line(tau.as_slice()),
                json: json!({ "tau_nm": tidy_all(tau.as_slice()) }),
            })
        }
        DynCommand::Mass { .. } | DynCommand::Gravity { .. } => {
            let q = joint_vector_from_slice("joint angle", &x)?;
            if matches!(command, DynCommand::Mass { .. }) {
                let m = mass_matrix(d, &q)?;
                let rows: Vec<Vec<f64>> = (0..6)
                    .map(|i| (0..6).map(|j| tidy(m[(i, j)])).collect())
                    .collect();
                Ok(Answer {
                    text: numbers_line(&rows.concat()),
                    json: json!({ "mass_matrix": rows }),
                })
            } else {
                let g = gravity_torques(d, &q)?;
                Ok(Answer {
                    text: numbers_line(g.as_slice()),
                    json: json!({ "tau_nm": tidy_all(g.as_slice()) }),
                })
            }
        }
        DynCommand::Identify { .. } => unreachable!("identify takes no numbers"),
    }
}

fn failure_text(f: &Failure, as_json: bool) -> String {
    if as_json {
        json!({ "error": { "kind": f.kind, "message": f.message } }).to_string()
    } else {
        format!("error: {}: {}", f.kind, f.message)
    }
}

/// A reader that went away (`bowlsand dyn mass --batch | head`) is not an error of ours.
fn quiet_broken_pipe(r: anyhow::Result<i32>) -> anyhow::Result<i32> {
    match r {
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(0)
        }
        other => other,
    }
}

/// Runs `bowlsand dyn …` on the process's stdin and stdout; returns the exit code.
pub fn run(args: DynArgs) -> anyhow::Result<i32> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let stderr = std::io::stderr();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let code = run_dyn_with(&args, &mut stdin.lock(), &mut out, &mut stderr.lock());
    quiet_broken_pipe(code.and_then(|c| {
        out.flush()?;
        Ok(c)
    }))
}

/// [`run`] on given streams (for tests and embedding).
pub fn run_dyn_with(
    args: &DynArgs,
    input: &mut dyn BufRead,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> anyhow::Result<i32> {
    let c = &args.common;
    if c.robot.is_some() && c.dynamics.is_none() {
        // The preset's link frames are the A465's; on another arm they mean little.
        writeln!(
            err,
            "note: no --dynamics file given; using the CRS A465's assumed inertial preset"
        )?;
    }
    let d = load(c.robot.as_ref(), c.dynamics.as_ref())?;
    let values = match &args.command {
        DynCommand::Identify { noise, seed } => {
            return identify(&d, *noise, *seed, c.json, out, err);
        }
        DynCommand::Rnea { values }
        | DynCommand::Mass { values }
        | DynCommand::Gravity { values } => values,
    };
    if c.batch {
        if !values.is_empty() {
            let f = Failure {
                kind: "invalid-input",
                message: format!(
                    "--batch reads its inputs from stdin, but {} argument(s) were given",
                    values.len()
                ),
            };
            writeln!(err, "{}", failure_text(&f, false))?;
            return Ok(2);
        }
        let mut line = String::new();
        loop {
            line.clear();
            if input.read_line(&mut line).context("reading stdin")? == 0 {
                break;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            let result = if words.is_empty() {
                Err(Failure {
                    kind: "invalid-input",
                    message: "empty line".into(),
                })
            } else {
                answer(&d, &args.command, &words)
            };
            let text = match result {
                Ok(a) if c.json => a.json.to_string(),
                Ok(a) => a.text,
                Err(f) => failure_text(&f, c.json),
            };
            writeln!(out, "{text}")?;
        }
        out.flush()?;
        return Ok(0);
    }
    let words: Vec<&str> = values.iter().map(String::as_str).collect();
    match answer(&d, &args.command, &words) {
        Ok(a) => {
            writeln!(out, "{}", if c.json { a.json.to_string() } else { a.text })?;
            Ok(0)
        }
        Err(f) => {
            if c.json {
                writeln!(out, "{}", failure_text(&f, true))?;
            }
            writeln!(err, "{}", failure_text(&f, false))?;
            Ok(2)
        }
    }
}

fn identify(
    d: &ArmDynamics,
    noise: f64,
    seed: u64,
    as_json: bool,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> anyhow::Result<i32> {
    let cfg = SimulatedIdentification {
        noise_nm: noise,
        seed,
        ..Default::default()
    };
    let r = match identify_simulated(d, &cfg) {
        Ok(r) => r,
        Err(e) => {
            let f: Failure = e.into();
            if as_json {
                writeln!(out, "{}", failure_text(&f, true))?;
            }
            writeln!(err, "{}", failure_text(&f, false))?;
            return Ok(2);
        }
    };
    // Absolute errors: many base parameters are truly zero (symmetric links), where a
    // relative error means nothing; the summary lines give the relative norms.
    let error = |k: usize| r.weighted[k] - r.true_values[k];
    if as_json {
        let rows: Vec<serde_json::Value> = (0..r.names.len())
            .map(|k| {
                json!({
                    "parameter": r.names[k],
                    "definition": r.base.combination_text(k),
                    "true": r.true_values[k],
                    "estimated": r.weighted[k],
                    "ordinary_least_squares": r.ordinary[k],
                    "error": error(k),
                })
            })
            .collect();
        let v = json!({
            "noise_nm": noise,
            "seed": seed,
            "samples": r.samples,
            "base_parameters": r.names.len(),
            "condition_number": r.condition_number,
            "relative_parameter_error": r.relative_parameter_error(),
            "validation_relative_rms": r.validation_relative_rms.as_slice(),
            "validation_overall_relative_rms": r.validation_overall_relative_rms,
            "parameters": rows,
        });
        writeln!(out, "{v}")?;
        return Ok(0);
    }
    writeln!(
        out,
        "# simulated identification: noise {noise} N·m, seed {seed}, {} samples, {} base parameters, condition number {}",
        r.samples,
        r.names.len(),
        r.condition_number
    )?;
    writeln!(
        out,
        "# estimate: weighted least squares; error = estimated - true; SI units (kg, kg·m, kg·m², N·m·s/rad, N·m)"
    )?;
    writeln!(out, "parameter true estimated error")?;
    for k in 0..r.names.len() {
        writeln!(
            out,
            "{} {} {} {}",
            r.names[k],
            r.true_values[k],
            r.weighted[k],
            error(k)
        )?;
    }
    writeln!(
        out,
        "# relative parameter error |estimated - true| / |true| = {}",
        r.relative_parameter_error()
    )?;
    writeln!(
        out,
        "# held-out trajectory, torque prediction RMS error / RMS torque, joints 1..6: {}",
        numbers_line(r.validation_relative_rms.as_slice())
    )?;
    writeln!(
        out,
        "# held-out trajectory, all joints: {}",
        r.validation_overall_relative_rms
    )?;
    writeln!(out, "# starred parameters absorb others:")?;
    for k in 0..r.names.len() {
        if r.names[k].ends_with('*') {
            writeln!(out, "#   {} = {}", r.names[k], r.base.combination_text(k))?;
        }
    }
    Ok(0)
}

/// Runs `bowlsand model …` on the process's stdout; returns the exit code.
pub fn run_model(args: ModelArgs) -> anyhow::Result<i32> {
    let stdout = std::io::stdout();
    quiet_broken_pipe(run_model_with(&args, &mut stdout.lock()))
}

/// [`run_model`] on a given stream.
pub fn run_model_with(args: &ModelArgs, out: &mut dyn Write) -> anyhow::Result<i32> {
    let ModelCommand::Urdf { robot, dynamics } = &args.command;
    let arm = load_arm(robot.as_ref())?;
    let model = load_model(dynamics.as_ref())?;
    let text = arm::urdf::to_urdf(&arm, &model).context("the inertial model is not valid")?;
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct Cli {
        #[command(subcommand)]
        top: Top,
    }

    #[derive(clap::Subcommand, Debug)]
    enum Top {
        Dyn(DynArgs),
        Model(ModelArgs),
    }

    fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
        let cli =
            Cli::try_parse_from(std::iter::once("bowlsand").chain(args.iter().copied())).unwrap();
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let code = match &cli.top {
            Top::Dyn(a) => run_dyn_with(a, &mut stdin.as_bytes(), &mut out, &mut err).unwrap(),
            Top::Model(a) => run_model_with(a, &mut out).unwrap(),
        };
        (
            code,
            String::from_utf8(out).unwrap(),
            String::from_utf8(err).unwrap(),
        )
    }

    #[test]
    fn gravity_prints_six_round_trip_numbers() {
        // Protects the plain output: six space-separated numbers equal to the library's.
        let (code, out, _) = run(
            &["dyn", "gravity", "0.1", "-0.2", "0.3", "0", "0.5", "0"],
            "",
        );
        assert_eq!(code, 0);
        let xs: Vec<f64> = out.split_whitespace().map(|w| w.parse().unwrap()).collect();
        let q = arm::model::JointVector::from([0.1, -0.2, 0.3, 0.0, 0.5, 0.0]);
        let g = gravity_torques(&ArmDynamics::crs_a465(), &q).unwrap();
        assert_eq!(xs, g.as_slice());
    }

    #[test]
    fn batch_answers_every_line_with_result_or_error() {
        // Protects --batch: one output line per input line, errors in place, exit 0.
        let input = "0 0 0 0 0 0\n1 2 3\n0 0 nan 0 0 0\n0 0 x 0 0 0\n\n";
        let (code, out, _) = run(&["dyn", "mass", "--batch"], input);
        assert_eq!(code, 0);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0].split_whitespace().count(), 36);
        assert!(
            lines[1].starts_with("error: invalid-input: joint angle: expected 6"),
            "{}",
            lines[1]
        );
        assert!(
            lines[2].starts_with("error: invalid-input: joint angle of joint 3"),
            "{}",
            lines[2]
        );
        assert!(
            lines[3].starts_with("error: invalid-input: value 3"),
            "{}",
            lines[3]
        );
        assert_eq!(lines[4], "error: invalid-input: empty line");
    }

    #[test]
    fn rnea_json_and_errors() {
        // Protects --json output and the single-input error path (stderr, exit 1).
        let mut args = vec!["dyn", "rnea", "--json"];
        let nums = [
            "0.3", "-0.7", "0.5", "1.1", "-0.4", "0.9", "0.5", "-0.2", "0.3", "-0.6", "0.8", "-1",
            "1", "0.5", "-0.5", "0.7", "-0.3", "0.2",
        ];
        args.extend(nums);
        let (code, out, _) = run(&args, "");
        assert_eq!(code, 0);
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["tau_nm"].as_array().unwrap().len(), 6);
        let (code, _, err) = run(&["dyn", "rnea", "1", "2"], "");
        assert_eq!(code, 2);
        assert!(err.starts_with("error: invalid-input: "), "{err}");
    }

    #[test]
    fn identify_prints_a_table() {
        // Protects the identify report: header, one row per base parameter, 4 columns.
        let (code, out, _) = run(&["dyn", "identify", "--noise", "0.1", "--seed", "3"], "");
        assert_eq!(code, 0, "{out}");
        let rows: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(rows[0], "parameter true estimated error");
        assert!(rows.len() > 30);
        assert!(rows[1..].iter().all(|r| r.split_whitespace().count() == 4));
    }

    #[test]
    fn model_urdf_is_a_robot_document() {
        // Protects `model urdf`: a URDF robot with six revolute joints on stdout.
        let (code, out, _) = run(&["model", "urdf"], "");
        assert_eq!(code, 0);
        assert!(out.contains("<robot name=\"CRS_A465\">"));
        assert_eq!(out.matches("type=\"revolute\"").count(), 6);
    }
}
