//! `bowlsand reproduce`: every RMSE row of the thesis's tables on the simulated
//! cell, in parallel; the thesis's layout with `thesis | simulated` in each cell,
//! the agreement, and the findings (`held: N` / `not held: N`).

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use lab::Scenario;
use lab::reproduce::reproduce;
use lab::reproduction_report::{agreement_lines, markdown, tables_text};

/// `bowlsand reproduce …`
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Tables to run, e.g. `5.1,5.4,D.2` (default: all).
    #[arg(long, value_delimiter = ',')]
    pub tables: Vec<String>,
    /// Output directory for the report and figures (default: runs/reproduction).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Parallel runs (default: the machine's cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Override a key of every row's scenario, e.g. `--set sim.seed=3`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
}

/// Runs `bowlsand reproduce`; exit 0 when every finding run held, 1 otherwise,
/// 2 on bad input.
pub fn run(args: ReproduceArgs) -> anyhow::Result<i32> {
    let mut base = Scenario::default();
    if let Err(e) = base.apply_overrides(&args.overrides) {
        eprintln!("error: {e}");
        return Ok(2);
    }
    let known: Vec<String> = lab::reproduce::thesis_rows()
        .into_iter()
        .map(|r| r.table)
        .collect();
    if let Some(bad) = args.tables.iter().find(|t| !known.contains(t)) {
        eprintln!(
            "error: --tables: no Table {bad} in the thesis's results (known: 5.1–5.12, D.1–D.3)"
        );
        return Ok(2);
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs/reproduction"));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let started = Instant::now();
    let progress = |done: usize, total: usize| {
        let width = 30;
        let filled = width * done / total.max(1);
        eprint!(
            "\r  [{}{}] {done}/{total} runs, {:.0} s",
            "#".repeat(filled),
            " ".repeat(width - filled),
            started.elapsed().as_secs_f64()
        );
        let _ = std::io::stderr().flush();
    };
    let results = reproduce(
        &base,
        &args.tables,
        jobs,
        Some(&dir.join("runs")),
        &progress,
    )?;
    eprintln!();
    let findings = lab::findings::check(&results);
    out!("{}", tables_text(&results));
    outln!();
    for l in agreement_lines(&results) {
        outln!("{l}");
    }
    outln!();
    for f in &findings {
        outln!("{}", f.line());
    }
    let figure = lab::plots::tuned_figure(&results, &dir)?;
    let name = figure
        .first()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned());
    let report = dir.join("reproduction.md");
    std::fs::write(&report, markdown(&results, &findings, name.as_deref()))
        .with_context(|| format!("writing {}", report.display()))?;
    outln!(
        "\n{} rows in {:.1} s on {jobs} thread(s); report in {}",
        results.len(),
        started.elapsed().as_secs_f64(),
        report.display()
    );
    Ok(if findings.iter().all(|f| f.held != Some(false)) {
        0
    } else {
        1
    })
}

/// `bowlsand calibrate …`
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Parallel runs (default: the machine's cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Where to write the fitted parameters (compiled into the next build).
    #[arg(long, default_value = "data/cell_calibration.toml")]
    pub write: PathBuf,
}

/// Runs `bowlsand calibrate`: the fit of `lab::calibrate`, written to `--write`.
pub fn calibrate(args: CalibrateArgs) -> anyhow::Result<i32> {
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = Instant::now();
    let c = lab::calibrate::calibrate(jobs, &|line| {
        eprintln!("  [{:5.0} s] {line}", started.elapsed().as_secs_f64());
    })?;
    let text = lab::calibrate::calibration_toml(&c);
    std::fs::write(&args.write, &text)
        .with_context(|| format!("writing {}", args.write.display()))?;
    out!("{text}");
    outln!(
        "
wrote {} in {:.0} s; rebuild to make it the default",
        args.write.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(0)
}
