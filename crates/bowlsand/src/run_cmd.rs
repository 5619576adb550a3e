//! `bowlsand run` and `bowlsand scenario show`: one sanding pass on the simulated
//! cell with the thesis's controller, and the complete scenario file to start from.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use lab::Scenario;
use lab::outputs::{Outputs, run_into};

/// `bowlsand run …`
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario TOML (default: the built-in scenario, thesis Table 5.6).
    pub scenario: Option<PathBuf>,
    /// Output directory (default: runs/NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a key, e.g. `--set controller.tau_s=1.5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also write the log as MCAP (Foxglove).
    #[arg(long)]
    pub mcap: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// `bowlsand scenario …`
#[derive(Debug, Subcommand)]
pub enum ScenarioCommand {
    /// Print a complete scenario TOML (every key, commented) to start from.
    Show {
        /// Built-in scenario name.
        #[arg(default_value = "default")]
        name: String,
    },
}

/// Reads the scenario of `args` (file or built-in) with its overrides.
fn scenario_of(args: &RunArgs) -> anyhow::Result<Scenario> {
    let mut s = match &args.scenario {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            Scenario::from_toml_str(&text).with_context(|| format!("in {}", path.display()))?
        }
        None => Scenario::default(),
    };
    s.apply_overrides(&args.overrides)?;
    Ok(s)
}

/// Runs `bowlsand run`; returns the exit code (0 completed, 1 ended in the safe
/// stop, 2 bad input).
pub fn run(args: RunArgs) -> anyhow::Result<i32> {
    let scenario = match scenario_of(&args) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e:#}");
            return Ok(2);
        }
    };
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));
    let started = Instant::now();
    let mut last_shown = -1.0;
    let mut progress = |fraction: f64| {
        // Progress only once the run has taken a second, then every 5 %.
        if started.elapsed().as_secs_f64() > 1.0 && fraction - last_shown >= 0.05 {
            last_shown = fraction;
            eprint!("\r  running {:3.0} %", 100.0 * fraction);
            let _ = std::io::stderr().flush();
        }
    };
    let outputs = Outputs {
        plots: !args.no_plots,
        mcap: args.mcap,
    };
    let written = match run_into(&scenario, &dir, outputs, &mut progress) {
        Ok(w) => w,
        Err(
            e @ (lab::LabError::Scenario(_)
            | lab::LabError::Plan(_)
            | lab::LabError::Timing { .. }
            | lab::LabError::DerivativeFilter { .. }),
        ) => {
            eprintln!("error: {e}");
            return Ok(2);
        }
        Err(e) => return Err(e.into()),
    };
    if last_shown >= 0.0 {
        eprintln!();
    }
    let wall = started.elapsed().as_secs_f64();
    let r = &written.record;
    outln!("{} — {}", scenario.name, scenario.description);
    out!("{}", lab::report::rmse_table(&scenario, &r.metrics));
    for line in lab::report::summary_lines(r) {
        outln!("{line}");
    }
    outln!(
        "simulated {:.1} s in {:.2} s (loop {:.2} s, {:.0}× real time)",
        r.sim_time_s,
        wall,
        r.wall_s,
        r.sim_time_s / wall.max(1e-9)
    );
    outln!("wrote {} files to {}:", written.files.len(), dir.display());
    for f in &written.files {
        outln!("  {}", f.display());
    }
    Ok(if r.stop.is_some() { 1 } else { 0 })
}

/// Runs `bowlsand scenario show`.
pub fn scenario(command: &ScenarioCommand) -> anyhow::Result<i32> {
    match command {
        ScenarioCommand::Show { name } => match Scenario::built_in(name) {
            Ok(s) => {
                out!("{}", s.to_toml());
                Ok(0)
            }
            Err(e) => {
                eprintln!("error: {e}");
                Ok(2)
            }
        },
    }
}
