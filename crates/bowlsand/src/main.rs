//! `bowlsand`: the command-line program. Thin: parse, call the libraries, print.

mod io;
mod kin;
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
    /// Kinematics of the arm: fk, ik, motor, joints.
    Kin(kin::KinArgs),
    /// The force sensor: calibration from static weights, tool mass and COM.
    #[command(subcommand)]
    Sensor(sensor_cmd::SensorCommand),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Kin(args) => kin::run(args)?,
        Command::Sensor(command) => sensor_cmd::run(&command)?,
    };
    std::process::exit(code);
}
