//! The experiment runner: one scenario on the simulated cell, closed loop.
//!
//! 1. [`crate::setup`] plans the trajectory and builds the cell and the controller.
//! 2. At t = 0, with the arm at ready, the sensor is zeroed as the scenario says
//!    (`controller.compensation`): *tare* stores the reading (the thesis's offset
//!    reset), *model* stores the reading minus the modelled tool weight (the sensor's
//!    own offset), *none* stores nothing.
//! 3. Every control period `T` the clock advances the physics to `k·T`, the
//!    controller ticks against the rig (the simulated cell, behind a
//!    [`FaultyRig`] when a fault is injected), and the tick is logged — to memory
//!    and, when asked, to a CSV file row by row.
//! 4. The run ends at the plan's last sample, or when the safe stop is done.
//!
//! The control loop itself allocates nothing: the log is reserved for the plan's
//! length before the first tick.

use std::time::Instant;

use control::{Controller, Reference, Stop};
use hw::{Clock, ForceSensor};
use nalgebra::{UnitQuaternion, Vector3};
use sim::{SimCell, SimEvents};

use crate::error::LabError;
use crate::fault::FaultyRig;
use crate::log::{CsvLog, LogRow};
use crate::metrics::{Metrics, metrics};
use crate::scenario::{Compensation, Scenario};
use crate::setup::{RunSetup, setup};

/// Removal deeper than this counts as sanded, mm (1 µm).
pub const COVERAGE_THRESHOLD_MM: f64 = 1e-3;

/// A finished run.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// Every control sample.
    pub log: Vec<LogRow>,
    /// Why the pass stopped early, if it did.
    pub stop: Option<Stop>,
    /// The metrics.
    pub metrics: Metrics,
    /// The simulated cell's events (chuck slip, overloads, saturation).
    pub events: SimEvents,
    /// The sensor zero stored at t = 0 (sensor frame, N).
    pub tare_force_n: Vector3<f64>,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
    /// The removal map, for the sanding-map image.
    pub removal: Option<cell::removal::RemovalMap>,
}

impl RunRecord {
    /// Simulated seconds per wall-clock second.
    pub fn real_time_factor(&self) -> f64 {
        self.sim_time_s / self.wall_s.max(1e-12)
    }
}

/// Runs `scenario`; `csv` receives the log row by row (flushed at the end whatever
/// the outcome); `progress` is called with the fraction done about every 1 %.
pub fn run(
    scenario: &Scenario,
    csv: Option<&mut CsvLog>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunRecord, LabError> {
    let s = setup(scenario)?;
    run_setup(scenario, s, csv, progress)
}

/// Runs a prepared [`RunSetup`] (see [`run`]).
pub fn run_setup(
    scenario: &Scenario,
    setup: RunSetup,
    mut csv: Option<&mut CsvLog>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunRecord, LabError> {
    let RunSetup {
        plan,
        sim,
        arm,
        mut settings,
        ..
    } = setup;
    let mut rig = SimCell::new(&sim)?;
    // Zero the sensor at ready (runner step 2).
    let (_, reading) = rig.read_wrench().map_err(LabError::Device)?;
    let tare = match scenario.controller.compensation {
        Compensation::None => None,
        Compensation::Tare => Some((reading.force, reading.moment)),
        Compensation::Model => {
            // Only the sensor's own offset is stored: the reading less the tool weight's.
            let (f, m) = settings
                .sensor
                .weight_reading(&settings.tool_gravity, &rig.sensor_rotation());
            Some((reading.force - f, reading.moment - m))
        }
    };
    if let Some((f, m)) = tare {
        settings.sensor.tare_force_n = f;
        settings.sensor.tare_moment_nmm = m;
    }
    let mut controller = Controller::new(&arm, settings)?;
    let period = settings.period_s;
    let mut rig = FaultyRig::new(
        &mut rig,
        scenario.fault,
        scenario.fault_at_s,
        scenario.fault_spike_n,
        period,
    );

    let n = plan.samples.len();
    let mut log = Vec::with_capacity(n);
    let mut stop = None;
    let mut io_error = None;
    let every = (n / 100).max(1);
    let wall = Instant::now();
    for (k, sample) in plan.samples.iter().enumerate() {
        let t = k as f64 * period;
        rig.wait_until(t);
        let [yaw, pitch, roll] = sample.yaw_pitch_roll;
        let reference = Reference {
            time_s: t,
            position_mm: sample.sp_mm,
            orientation: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            expected_contact: sample.expected_contact,
            // S_f acts over the planned contact window only: outside it the setpoint
            // error would drive p_o tens of mm into the bowl before the planned first
            // contact (u_f/K_t = 8.7 N / 0.25 N/mm = 35 mm), whereas the thesis's first
            // contact is at 25 s as planned (Fig. 5.2).
            force_setpoint_on: sample.expected_contact,
        };
        let outcome = controller.tick(&mut rig, &reference);
        let report = match outcome {
            Ok(r) => r,
            Err(s) => {
                stop = Some(s);
                *controller.last_report()
            }
        };
        // The probe holds the wood's force on the tool; the tool's on the wood is its
        // opposite.
        let true_f = -rig.inner().probe().contact.force;
        let row = LogRow::new(&report, true_f, sample.event);
        if let Some(w) = csv.as_deref_mut() {
            if io_error.is_none() {
                io_error = w.write(&row).err();
            }
        }
        log.push(row);
        if stop.is_some() {
            break;
        }
        if k % every == 0 {
            progress(k as f64 / n as f64);
        }
    }
    let wall_s = wall.elapsed().as_secs_f64();
    if stop.is_none() && controller.is_stopping() {
        // The plan ended while the safe stop was still moving: report its reason.
        if let control::Status::SafeStop { reason, .. } = controller.last_report().status {
            stop = Some(Stop {
                reason,
                time_s: log
                    .iter()
                    .find(|r| r.status != control::Status::Running)
                    .map_or(0.0, |r| r.time_s),
            });
        }
    }
    if let Some(w) = csv {
        let flushed = w.flush();
        if io_error.is_none() {
            io_error = flushed.err();
        }
    }
    progress(1.0);
    let sim_cell = rig.inner();
    let removal = sim_cell.removal().cloned();
    let stats = removal
        .as_ref()
        .and_then(|m| m.stats(COVERAGE_THRESHOLD_MM).ok());
    let record = RunRecord {
        scenario: scenario.clone(),
        metrics: metrics(&log, period, stats),
        log,
        stop,
        events: sim_cell.events(),
        tare_force_n: tare.map_or(Vector3::zeros(), |t| t.0),
        sim_time_s: sim_cell.now_s(),
        wall_s,
        removal,
    };
    match io_error {
        Some(e) => Err(e),
        None => Ok(record),
    }
}
