//! A run written to a directory: `run.csv` (row by row, as the run goes),
//! `scenario.toml` (the complete scenario, so the run can be repeated), `report.md`
//! (the metrics in the thesis's layout), and with the `plots` feature `force.png`/
//! `.svg` (Fig. 5.2), `position_error.png`/`.svg` (Fig. 5.3) and `sanding_map.png`,
//! and on request with the `mcap` feature `run.mcap`.

use std::path::{Path, PathBuf};

use crate::error::LabError;
use crate::log::CsvLog;
use crate::runner::{RunRecord, run};
use crate::scenario::Scenario;

/// What to write besides the CSV log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Draw the figures (needs the `plots` feature; ignored without it).
    pub plots: bool,
    /// Write `run.mcap` (needs the `mcap` feature; ignored without it).
    pub mcap: bool,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            plots: true,
            mcap: false,
        }
    }
}

/// A finished run and the files it wrote.
#[derive(Debug)]
pub struct WrittenRun {
    /// The run.
    pub record: RunRecord,
    /// Every file written, the CSV log first.
    pub files: Vec<PathBuf>,
}

/// Runs `scenario`, writing into `dir` (created if missing; module docs).
pub fn run_into(
    scenario: &Scenario,
    dir: &Path,
    outputs: Outputs,
    progress: &mut dyn FnMut(f64),
) -> Result<WrittenRun, LabError> {
    std::fs::create_dir_all(dir).map_err(LabError::io(dir))?;
    let toml_path = dir.join("scenario.toml");
    std::fs::write(&toml_path, scenario.to_toml()).map_err(LabError::io(&toml_path))?;
    let csv_path = dir.join("run.csv");
    let mut csv = CsvLog::create(&csv_path)?;
    let record = run(scenario, Some(&mut csv), progress)?;
    let mut files = vec![csv_path, toml_path];
    if outputs.plots {
        files.extend(figures(&record, dir)?);
    }
    #[cfg(feature = "mcap")]
    if outputs.mcap {
        let path = dir.join("run.mcap");
        crate::mcap_log::write_mcap(&path, &record.log)?;
        files.push(path);
    }
    let report_path = dir.join("report.md");
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    std::fs::write(&report_path, crate::report::markdown(&record, &names))
        .map_err(LabError::io(&report_path))?;
    files.push(report_path);
    Ok(WrittenRun { record, files })
}

#[cfg(feature = "plots")]
fn figures(record: &RunRecord, dir: &Path) -> Result<Vec<PathBuf>, LabError> {
    let mut files = crate::plots::force_figure(record, dir)?;
    files.extend(crate::plots::position_error_figure(record, dir)?);
    files.extend(crate::plots::sanding_map(record, dir)?);
    Ok(files)
}

#[cfg(not(feature = "plots"))]
fn figures(_: &RunRecord, _: &Path) -> Result<Vec<PathBuf>, LabError> {
    Ok(Vec::new())
}
