//! `bowlsand`: the command-line program. Thin: parse, call the libraries, print.

/// `print!` for the commands' reports. A reader that went away (`bowlsand plan |
/// head`) is not an error of the command, which goes on to write its files (std's
/// `print!` would panic there, before the files); any other failure to write to
/// stdout is said on stderr.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout().lock(), $($arg)*) {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                eprintln!("bowlsand: writing to stdout: {e}");
            }
        }
    }};
}

/// [`out!`] with a newline, as `println!` is `print!`.
macro_rules! outln {
    () => {
        out!("\n")
    };
    ($($arg:tt)*) => {
        out!("{}\n", format_args!($($arg)*))
    };
}

mod dyn_cmd;
mod io;
mod kin;
mod plan_cmd;
mod reproduce_cmd;
mod run_cmd;
mod sensor_cmd;

use clap::{Parser, Subcommand};

/// Force-controlled robotic sanding of wooden bowls.
#[derive(Debug, Parser)]
#[command(name = "bowlsand", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a sanding pass on the simulated cell (default: the thesis's best result).
    Run(run_cmd::RunArgs),
    /// Rerun the thesis's tables on the simulated cell and check its findings.
    Reproduce(reproduce_cmd::ReproduceArgs),
    /// Fit the simulated cell's unmeasured parameters on Tables 5.1, 5.4 and 5.6.
    Calibrate(reproduce_cmd::CalibrateArgs),
    /// Scenarios: show a complete scenario file.
    #[command(subcommand)]
    Scenario(run_cmd::ScenarioCommand),
    /// Kinematics of the arm: fk, ik, motor, joints.
    Kin(kin::KinArgs),
    /// Dynamics of the arm: rnea, mass, gravity, identify.
    Dyn(dyn_cmd::DynArgs),
    /// Model export: urdf.
    Model(dyn_cmd::ModelArgs),
    /// Plan a trajectory on the bowl: summary, and the samples to CSV.
    Plan(plan_cmd::PlanArgs),
    /// The force sensor: calibration from static weights, tool mass and COM.
    #[command(subcommand)]
    Sensor(sensor_cmd::SensorCommand),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Run(args) => run_cmd::run(args)?,
        Command::Scenario(command) => run_cmd::scenario(&command)?,
        Command::Reproduce(args) => reproduce_cmd::run(args)?,
        Command::Calibrate(args) => reproduce_cmd::calibrate(args)?,
        Command::Kin(args) => kin::run(args)?,
        Command::Plan(args) => plan_cmd::run(args)?,
        Command::Sensor(command) => sensor_cmd::run(&command)?,
        Command::Dyn(args) => dyn_cmd::run(args)?,
        Command::Model(args) => dyn_cmd::run_model(args)?,
    };
    std::process::exit(code);
}
