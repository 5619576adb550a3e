//! The lab: scenarios, the experiment runner, the run log, the thesis's metrics,
//! the report and its plots — everything between "a description of an experiment"
//! and "its numbers and figures" (DESIGN §2).
//!
//! - [`scenario`]: what to run (data), its TOML form, built-ins and overrides;
//! - [`setup`]: scenario → plan + simulated cell + controller;
//! - [`runner`]: the closed loop on the simulated cell, logged every sample;
//! - [`log`], [`metrics`], [`report`]: the log's CSV, Eq. 5.1 and the tables;
//! - [`plots`] (feature `plots`): Fig. 5.2/5.3-style PNG and SVG and the sanding map;
//! - `mcap_log` (feature `mcap`): the log as MCAP for Foxglove;
//! - [`outputs`]: a run written to a directory (log, scenario, report, figures);
//! - [`fault`]: sensor faults injected between rig and controller;
//! - [`reproduce`], [`findings`], [`reproduction_report`]: the thesis's tables rerun
//!   (issue 7), its findings checked, the agreement summarised;
//! - [`calibrate`]: the one fit of the cell's unmeasured parameters.

pub mod calibrate;
pub mod error;
pub mod fault;
pub mod findings;
pub mod log;
#[cfg(feature = "mcap")]
pub mod mcap_log;
pub mod metrics;
pub mod outputs;
#[cfg(feature = "plots")]
pub mod plots;
pub mod report;
pub mod reproduce;
pub mod reproduction_report;
pub mod runner;
pub mod scenario;
pub mod setup;

pub use error::LabError;
pub use runner::{RunRecord, run};
pub use scenario::{Scenario, ScenarioError};
