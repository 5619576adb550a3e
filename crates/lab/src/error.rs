//! The lab's errors: what was wrong with a scenario, its plan, its cell or the
//! files of a run, and where.

use std::path::PathBuf;

/// Why a run could not be set up, run or written.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// The scenario file or an override is wrong.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// The planner refused the scenario's trajectory.
    #[error("the plan was refused: {0}")]
    Plan(#[from] plan::PlanError),
    /// The true bowl could not be made.
    #[error("the bowl: {0}")]
    Bowl(#[from] cell::CellError),
    /// The simulated cell refused its configuration.
    #[error("the simulated cell: {0}")]
    Sim(#[from] sim::SimError),
    /// The controller refused its settings.
    #[error("the controller: {0}")]
    Controller(#[from] control::BuildError),
    /// A device of the cell failed before the pass began.
    #[error("device: {0}")]
    Device(hw::HwError),
    /// The control period is not a whole number of physics steps.
    #[error(
        "controller.period_s = {period_s} s is not a whole number (≥ 1) of sim.physics_step_s = {step_s} s"
    )]
    Timing {
        /// Control period, s.
        period_s: f64,
        /// Physics step, s.
        step_s: f64,
    },
    /// The joint PD's derivative filter is not below the control rate's Nyquist
    /// frequency.
    #[error(
        "controller.kd_filter_hz = {filter_hz} Hz is not below the Nyquist frequency 1/(2·controller.period_s) = {nyquist_hz} Hz"
    )]
    DerivativeFilter {
        /// The cut-off asked for, Hz.
        filter_hz: f64,
        /// Half the control rate, Hz.
        nyquist_hz: f64,
    },
    /// A row of the thesis reproduction could not be run.
    #[error("{row}: {reason}")]
    Reproduction {
        /// Which row ("Table 5.1 Test 2").
        row: String,
        /// Why.
        reason: String,
    },
    /// The plan has no samples.
    #[error("the plan has no samples")]
    EmptyPlan,
    /// A file of the run could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// Which file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("drawing {path}: {reason}")]
    Plot {
        /// Which file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

impl LabError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> LabError {
        let path = path.into();
        move |source| LabError::Io { path, source }
    }
}
