//! The thesis's experiments, rerun on the simulated cell (issue 7): every RMSE row
//! of its Chapter 5 and Appendix D tables as a built-in scenario, run in parallel,
//! with the thesis's and our numbers side by side, the thesis's findings checked,
//! and the agreement summarised.
//!
//! The rows come from `data/thesis_results.csv` (transcribed from the thesis and
//! checked against its text, with its inconsistencies noted per row), compiled in.
//! Each row becomes the default scenario with the row's parameters typed in as
//! printed; what a row leaves out is assumed as [`ThesisRow::assumptions`] says.
//! Rows with identical parameters (the thesis repeats some runs in several tables)
//! are run once and share the result, except the repeated trials of Table 5.7, which
//! differ in their noise seed as the real trials differed in their noise.
//!
//! When PI/PD rows are among them, a ladder of free-air passes runs beside them
//! ([`FreeAirLimit`]): how much proportional force feedback the simulated arm holds
//! before contact, set against the rows' own `KP_f/K_t` where they go unstable.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::LabError;
use crate::log::LogRow;
use crate::metrics::Rmse;
use crate::runner::{RunRecord, run};
use crate::scenario::{Activation, LawKind, Scenario, ToolKind};

/// The thesis's RMSE rows as transcribed (CSV, with a header).
pub static THESIS_RESULTS_CSV: &str = include_str!("../../../data/thesis_results.csv");

/// The tables the cell's unmeasured parameters are fitted on (issue 7).
pub const FIT_TABLES: [&str; 3] = ["5.1", "5.4", "5.6"];

/// One RMSE row of the thesis with its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisRow {
    /// Table, e.g. "5.1" or "D.2".
    pub table: String,
    /// Row label as printed, e.g. "Test 3".
    pub row: String,
    /// Controller as printed: "FO/PD", "BW/PD", "PI/PD", "FOPI/PD", "PD".
    pub controller: String,
    /// "sander", "btu" or "none".
    pub tool: String,
    /// Trajectory 1 or 2.
    pub trajectory: u8,
    /// Contact angle, degrees.
    pub angle_deg: f64,
    /// S_f x, y, z, N (absent for the force-off row).
    pub sf_n: Option<[f64; 3]>,
    /// KP_p, V/deg.
    pub kp_p: f64,
    /// KD_p, V·s/deg.
    pub kd_p: f64,
    /// KP_f x and z.
    pub kp_f: Option<(f64, f64)>,
    /// KI_f.
    pub ki_f: Option<f64>,
    /// τ, s.
    pub tau_s: Option<f64>,
    /// Butterworth pass-band edge as printed.
    pub fp: Option<f64>,
    /// K_t, N/mm.
    pub k_t: Option<f64>,
    /// The thesis's RMSEs E_p^x, E_p^z (mm), E_f^x, E_f^z (N).
    pub rmse: [Option<f64>; 4],
    /// The transcription's note.
    pub note: String,
}

fn opt(field: &str) -> Result<Option<f64>, String> {
    if field.trim().is_empty() {
        Ok(None)
    } else {
        field
            .trim()
            .parse()
            .map(Some)
            .map_err(|_| format!("`{field}` is not a number"))
    }
}

/// Parses the CSV of [`THESIS_RESULTS_CSV`]'s layout.
pub fn parse_rows(text: &str) -> Result<Vec<ThesisRow>, String> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.splitn(22, ',').collect();
        let at = |e: String| format!("thesis results line {}: {e}", i + 1);
        if f.len() < 21 {
            return Err(at(format!("{} fields, expected 22", f.len())));
        }
        let num = |k: usize| opt(f[k]).map_err(at);
        let need = |k: usize, name: &str| num(k)?.ok_or_else(|| at(format!("{name} is missing")));
        let sf = match (num(6)?, num(7)?, num(8)?) {
            (Some(x), Some(y), Some(z)) => Some([x, y, z]),
            _ => None,
        };
        let kp_f = match (num(11)?, num(12)?) {
            (Some(x), Some(z)) => Some((x, z)),
            _ => None,
        };
        rows.push(ThesisRow {
            table: f[0].into(),
            row: f[1].into(),
            controller: f[2].into(),
            tool: f[3].into(),
            trajectory: need(4, "trajectory")? as u8,
            angle_deg: need(5, "angle")?,
            sf_n: sf,
            kp_p: need(9, "kp_p")?,
            kd_p: need(10, "kd_p")?,
            kp_f,
            ki_f: num(13)?,
            tau_s: num(14)?,
            fp: num(15)?,
            k_t: num(16)?,
            rmse: [num(17)?, num(18)?, num(19)?, num(20)?],
            note: f.get(21).map_or("", |s| s.trim()).into(),
        });
    }
    Ok(rows)
}

/// Every row of the thesis's tables (compiled in).
pub fn thesis_rows() -> Vec<ThesisRow> {
    // The compiled-in file is checked by this crate's tests; an error here cannot
    // happen at run time, so it yields no rows rather than a panic.
    parse_rows(THESIS_RESULTS_CSV).unwrap_or_default()
}

impl ThesisRow {
    /// `Table 5.1 Test 2`.
    pub fn label(&self) -> String {
        format!("Table {} {}", self.table, self.row)
    }

    /// The row's scenario: `base` with the row's parameters typed in.
    pub fn scenario(&self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        // A file name: letters, digits and '.' kept, every other run of characters
        // (spaces, brackets, the '/' of "FOPI/PD") one '-'.
        let mut name = String::new();
        for c in format!("table-{}-{}", self.table, self.row).chars() {
            if c.is_alphanumeric() || c == '.' {
                name.extend(c.to_lowercase());
            } else if !name.ends_with('-') {
                name.push('-');
            }
        }
        s.name = name.trim_end_matches('-').to_string();
        s.description = format!("{}: {}", self.label(), self.controller);
        s.tool = ToolKind::from_name(&self.tool);
        s.trajectory = if self.trajectory == 1 {
            plan::TrajectoryKind::Thesis1
        } else {
            plan::TrajectoryKind::Thesis2
        };
        s.angle_deg = self.angle_deg;
        if let Some(sf) = self.sf_n {
            s.sf_n = sf;
        }
        let c = &mut s.controller;
        c.kp_p = self.kp_p;
        c.kd_p = self.kd_p;
        if let Some(k) = self.k_t {
            c.k_t = k;
        }
        if let Some((x, z)) = self.kp_f {
            c.kp_f_x = x;
            c.kp_f_z = z;
        }
        if let Some(ki) = self.ki_f {
            c.ki_f = ki;
        }
        if let Some(t) = self.tau_s {
            c.tau_s = t;
        }
        if let Some(fp) = self.fp {
            c.fp = fp;
        }
        match self.controller.as_str() {
            "BW/PD" => c.law = LawKind::Bw,
            "PI/PD" => c.law = LawKind::Pi,
            "FOPI/PD" => c.law = LawKind::Fopi,
            "PD" => c.activation = Activation::Never,
            _ => c.law = LawKind::Fo,
        }
        if self.table == "5.7" && self.row == "Trial 2" {
            s.sim_seed = base.sim_seed + 1;
        }
        // The thesis's rig had no range stop: its runs went on with the reading
        // saturated, and their RMSEs include those stretches.
        s.controller.stop_on_overrange = false;
        // Nor a frozen-reading stop: with the arm resting at ready for 18 s and the
        // JR3's slower DSP filters, a live reading can repeat its counts for longer
        // than the 50 ms that check allows.
        s.controller.frozen_reading_ticks = 0;
        s
    }

    /// What the row leaves out and the scenario assumes.
    pub fn assumptions(&self) -> Vec<String> {
        let mut a = vec![
            "a reading beyond the sensor's range does not stop the pass (the thesis's rig had no such stop)".to_string(),
            "a reading that repeats does not stop the pass (nor had it a frozen-sensor stop)".to_string(),
        ];
        if !self.note.is_empty() {
            a.push(format!("transcription note: {}", self.note));
        }
        if self.controller == "BW/PD" {
            a.push("f_p taken in rad/s, the unit of the thesis's Simulink block (see control::FrequencyUnit)".into());
        }
        if self.controller == "PI/PD" && self.tau_s.is_some() {
            a.push("the τ printed for a PI row is not used: PI has no filter".into());
        }
        if self.controller == "PD" {
            a.push("force loop off, no bowl on the chuck; the sander stays mounted".into());
        }
        if self.table == "5.7" && self.row == "Trial 2" {
            a.push("a second trial: the same run with the next noise seed".into());
        }
        a
    }
}

/// A row and what the simulated cell gave for it.
#[derive(Clone, Debug)]
pub struct RowResult {
    /// The thesis's row.
    pub row: ThesisRow,
    /// The scenario run.
    pub scenario: Scenario,
    /// Simulated RMSEs over the thesis's window, E_p^x, E_p^z (of `e_p = p_o − p`,
    /// Eq. 3.6c, the thesis's position error), E_f^x, E_f^z.
    pub simulated: [Option<f64>; 4],
    /// Why the run stopped early, if it did.
    pub stop: Option<String>,
    /// Why the row could not be run at all (e.g. its plan was refused).
    pub failed: Option<String>,
    /// Whether this result is shared with an identical earlier row.
    pub shared_with: Option<String>,
    /// Whether, when and how far the run read beyond the JR3's force range (`None`
    /// if it stayed within it or did not run).
    pub overrange: Option<Overrange>,
    /// For a PI/PD row: how much proportional force feedback the simulated arm takes
    /// in free air (measured once per reproduction that has such a row).
    pub free_air: Option<FreeAirLimit>,
}

/// Proportional force-to-position gains `KP_f/K_t` of the free-air ladder, mm/N
/// ([`FreeAirLimit`]): about a factor of 2 apart, from a tenth of the thesis's
/// smallest PI/PD gain (0.05 mm/N, Table 5.9 Test 7) to above its largest (1.2 mm/N,
/// Table 5.11).
pub const FREE_AIR_GAINS_MM_PER_N: [f64; 9] = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0];

/// How much proportional force feedback the simulated arm holds in free air.
///
/// Before contact the sensor reads the tool's own inertia (the 0.75 kg below the
/// gauge): a force law with a proportional path `KP_f/K_t` (mm/N) moves `p_o` by that
/// much per newton of it, and the loop `p_o → servo → tool acceleration → reading`
/// is stable only while `m ω² |T(jω)| G < 1` (G = KP_f/K_t in m/N) wherever its phase
/// turns by 180° (`T`: the arm's response to `p_o`, with the sensor's filter). Measured on
/// [`free_air_scenario`] at each [`FREE_AIR_GAINS_MM_PER_N`]: a pass is stable when
/// it runs to its end and its reading never exceeds the normal-force setpoint
/// `F_N` (a free-air reading that large is the loop driving the tool, not the tool's
/// weight or the arm's path). The first unstable gain up the ladder ends it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeAirLimit {
    /// Largest ladder gain below [`Self::unstable_mm_per_n`] whose pass was stable,
    /// mm/N (`None`: not even the smallest).
    pub stable_mm_per_n: Option<f64>,
    /// Smallest ladder gain whose pass went unstable, mm/N (`None`: none did).
    pub unstable_mm_per_n: Option<f64>,
    /// The joint PD's `(KP_p, KD_p)` the ladder ran at (V/deg, V·s/deg).
    pub servo: (f64, f64),
}

impl FreeAirLimit {
    /// The limit from the ladder's outcomes, `stable[i]` for
    /// [`FREE_AIR_GAINS_MM_PER_N`]`[i]`, run at the joint PD gains `servo`.
    pub fn from_ladder(stable: &[bool; FREE_AIR_GAINS_MM_PER_N.len()], servo: (f64, f64)) -> Self {
        let first_unstable = stable.iter().position(|s| !s);
        let below = first_unstable.unwrap_or(stable.len());
        Self {
            stable_mm_per_n: below.checked_sub(1).map(|i| FREE_AIR_GAINS_MM_PER_N[i]),
            unstable_mm_per_n: first_unstable.map(|i| FREE_AIR_GAINS_MM_PER_N[i]),
            servo,
        }
    }

    /// `stable up to 0.01 mm/N, unstable from 0.02 mm/N`.
    pub fn describe(&self) -> String {
        match (self.stable_mm_per_n, self.unstable_mm_per_n) {
            (Some(s), Some(u)) => format!("stable up to {s} mm/N, unstable from {u} mm/N"),
            (None, Some(u)) => format!("unstable even at {u} mm/N"),
            (Some(s), None) => format!("stable up to {s} mm/N, the most tried"),
            (None, None) => "not measured".to_string(),
        }
    }
}

/// The free-air pass that measures [`FreeAirLimit`] at gain `g` (mm/N): `base` with no
/// bowl, the force loop on from the start as a proportional law (PI with `KI_f = 0`,
/// `K_t = 1 N/mm`, `KP_f = g`), and neither the range nor the frozen-reading stop
/// (their readings are what the ladder judges).
pub fn free_air_scenario(base: &Scenario, g: f64) -> Scenario {
    let mut s = base.clone();
    s.name = format!("free-air-gain-{g}");
    s.description = format!("free air, proportional force feedback {g} mm/N");
    s.tool = ToolKind::None;
    let c = &mut s.controller;
    c.law = LawKind::Pi;
    c.activation = Activation::FromStart;
    (c.kp_f_x, c.kp_f_z, c.ki_f, c.k_t) = (g, g, 0.0, 1.0);
    c.stop_on_overrange = false;
    c.frozen_reading_ticks = 0;
    s
}

/// A scenario's joint PD gains `(KP_p, KD_p)`.
pub fn servo(s: &Scenario) -> (f64, f64) {
    (s.controller.kp_p, s.controller.kd_p)
}

/// [`free_air_scenario`] at each of [`FREE_AIR_GAINS_MM_PER_N`].
fn free_air_ladder(base: &Scenario) -> Vec<Scenario> {
    FREE_AIR_GAINS_MM_PER_N
        .iter()
        .map(|&g| free_air_scenario(base, g))
        .collect()
}

/// Whether a free-air pass held ([`FreeAirLimit`]'s criterion).
fn free_air_stable(r: &Result<RunRecord, LabError>) -> bool {
    match r {
        Ok(r) => r.stop.is_none() && r.metrics.peak_force.0 < r.scenario.normal_force_n,
        Err(_) => false,
    }
}

/// A PI/PD row's largest proportional force-to-position gain `KP_f/K_t`, mm/N.
pub fn proportional_gain_mm_per_n(r: &ThesisRow) -> Option<f64> {
    match (r.controller.as_str(), r.kp_f, r.k_t) {
        ("PI/PD", Some((x, z)), Some(k)) if k > 0.0 => Some(x.max(z) / k),
        _ => None,
    }
}

/// A run whose force reading left the JR3's range (±100 N on x and y): the sign of a
/// simulated loop gone unstable, since the thesis's rows all ran within it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overrange {
    /// Largest |f| the controller read, N.
    pub peak_n: f64,
    /// First time |f| reached the range, s.
    pub first_s: f64,
    /// Whether the pad touched the bowl then (true contact force above 2 N): an
    /// instability that begins in free air fed back the tool's own inertia.
    pub touching: bool,
}

impl Overrange {
    /// The run's overrange, read from its log (`None` if |f| stayed below `range_n`).
    pub fn of(log: &[LogRow], peak_n: f64, range_n: f64) -> Option<Self> {
        let first = log.iter().find(|r| r.f.norm() >= range_n)?;
        Some(Self {
            peak_n,
            first_s: first.time_s,
            touching: first.true_f.norm() > TOUCH_N,
        })
    }
}

/// True contact force above which the pad counts as touching the bowl, N (the
/// controller's default contact threshold).
const TOUCH_N: f64 = 2.0;

fn cells(r: &Option<Rmse>) -> [Option<f64>; 4] {
    match r {
        Some(r) => [
            Some(r.servo_mm[0]),
            Some(r.servo_mm[2]),
            Some(r.force_n[0]),
            Some(r.force_n[2]),
        ],
        None => [None; 4],
    }
}

/// The JR3's force range on x and y, N: what the thesis's rows stayed within.
pub fn jr3_range_n() -> f64 {
    cell::sensor::Jr3Spec::default().force_range.x
}

/// The scenario's identity for sharing runs: everything but its name and text.
fn key(s: &Scenario) -> String {
    let mut k = s.clone();
    k.name.clear();
    k.description.clear();
    k.to_toml()
}

/// Runs the rows of `tables` (all when empty) on `jobs` threads; `progress` gets
/// (runs done, runs in all) after each run. With `plots_dir` each run's figures go
/// to `plots_dir/NAME/` (feature `plots`).
pub fn reproduce(
    base: &Scenario,
    tables: &[String],
    jobs: usize,
    plots_dir: Option<&std::path::Path>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<RowResult>, LabError> {
    let rows: Vec<ThesisRow> = thesis_rows()
        .into_iter()
        .filter(|r| tables.is_empty() || tables.contains(&r.table))
        .collect();
    let scenarios: Vec<Scenario> = rows.iter().map(|r| r.scenario(base)).collect();
    // One run per distinct scenario.
    let mut unique: Vec<usize> = Vec::new();
    let mut run_of: Vec<usize> = Vec::with_capacity(rows.len());
    let keys: Vec<String> = scenarios.iter().map(key).collect();
    for (i, k) in keys.iter().enumerate() {
        match unique.iter().position(|&u| keys[u] == *k) {
            Some(p) => run_of.push(p),
            None => {
                run_of.push(unique.len());
                unique.push(i);
            }
        }
    }
    // The free-air ladder runs beside the rows when a PI/PD row needs it.
    let ladder = if rows.iter().any(|r| proportional_gain_mm_per_n(r).is_some()) {
        free_air_ladder(base)
    } else {
        Vec::new()
    };
    let work: Vec<&Scenario> = unique
        .iter()
        .map(|&u| &scenarios[u])
        .chain(&ladder)
        .collect();
    let records = run_pool(&work, jobs, unique.len(), plots_dir, progress);
    let free_air = (!ladder.is_empty()).then(|| {
        FreeAirLimit::from_ladder(&ladder_outcomes(&records[unique.len()..]), servo(base))
    });
    let mut out = Vec::with_capacity(rows.len());
    for (i, row) in rows.into_iter().enumerate() {
        let k = run_of[i];
        let first = unique[k];
        let (simulated, stop, failed, overrange) = match &records[k] {
            Ok(r) => (
                cells(&r.metrics.thesis_window),
                r.stop.map(|s| s.reason.to_string()),
                None,
                Overrange::of(&r.log, r.metrics.peak_force.0, jr3_range_n()),
            ),
            Err(e) => ([None; 4], None, Some(e.to_string()), None),
        };
        out.push(RowResult {
            simulated,
            stop,
            failed,
            overrange,
            shared_with: (first != i).then(|| out_label(&out, first)),
            scenario: scenarios[i].clone(),
            free_air: free_air.filter(|_| proportional_gain_mm_per_n(&row).is_some()),
            row,
        });
    }
    Ok(out)
}

/// Runs every scenario of `work` on `jobs` threads, the results in `work`'s order;
/// `progress` gets (runs done, runs in all) after each. The first `rows` runs are
/// kept whole, their figures in `plots_dir/NAME/` when given; the others (the
/// free-air ladder, judged by its stop and metrics) drop their logs as they finish,
/// so that a reproduction's memory stays that of its rows.
fn run_pool(
    work: &[&Scenario],
    jobs: usize,
    rows: usize,
    plots_dir: Option<&std::path::Path>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Result<RunRecord, LabError>> {
    let results: Vec<Mutex<Option<Result<RunRecord, LabError>>>> =
        work.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let total = work.len();
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, 64) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= total {
                        break;
                    }
                    let mut r = run(work[k], None, &mut |_| {});
                    if k >= rows {
                        if let Ok(record) = &mut r {
                            record.log = Vec::new();
                            record.removal = None;
                        }
                    } else if let (Ok(record), Some(dir)) = (&r, plots_dir)
                        && let Err(e) = run_figures(record, &dir.join(&record.scenario.name))
                    {
                        r = Err(e);
                    }
                    if let Ok(mut slot) = results[k].lock() {
                        *slot = Some(r);
                    }
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
            });
        }
    });
    results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .ok()
                .flatten()
                .unwrap_or(Err(LabError::Reproduction {
                    row: "a run".into(),
                    reason: "its worker thread stopped".into(),
                }))
        })
        .collect()
}

/// [`FreeAirLimit`] of `base`'s cell and servo gains, with each ladder gain's
/// outcome (true: stable), measured on `jobs` threads.
pub fn free_air_limit(
    base: &Scenario,
    jobs: usize,
) -> (FreeAirLimit, [bool; FREE_AIR_GAINS_MM_PER_N.len()]) {
    let ladder = free_air_ladder(base);
    let work: Vec<&Scenario> = ladder.iter().collect();
    let records = run_pool(&work, jobs, 0, None, &|_, _| {});
    let stable = ladder_outcomes(&records);
    (FreeAirLimit::from_ladder(&stable, servo(base)), stable)
}

/// Each ladder run's outcome (true: stable), in [`FREE_AIR_GAINS_MM_PER_N`]'s order.
fn ladder_outcomes(
    records: &[Result<RunRecord, LabError>],
) -> [bool; FREE_AIR_GAINS_MM_PER_N.len()] {
    std::array::from_fn(|i| records.get(i).is_some_and(free_air_stable))
}

#[cfg(feature = "plots")]
fn run_figures(record: &RunRecord, dir: &std::path::Path) -> Result<(), LabError> {
    std::fs::create_dir_all(dir).map_err(LabError::io(dir))?;
    crate::plots::force_figure(record, dir)?;
    crate::plots::position_error_figure(record, dir)?;
    Ok(())
}

#[cfg(not(feature = "plots"))]
fn run_figures(_: &RunRecord, _: &std::path::Path) -> Result<(), LabError> {
    Ok(())
}

fn out_label(out: &[RowResult], i: usize) -> String {
    out.get(i).map_or_else(String::new, |r| r.row.label())
}

/// Spearman's rank correlation of paired samples (average ranks for ties); `None`
/// with fewer than three pairs or no spread.
pub fn spearman(pairs: &[(f64, f64)]) -> Option<f64> {
    if pairs.len() < 3 {
        return None;
    }
    let ranks = |v: Vec<f64>| -> Vec<f64> {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        let mut i = 0;
        while i < idx.len() {
            let mut j = i;
            while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
                j += 1;
            }
            let avg = (i + j) as f64 / 2.0 + 1.0;
            for &k in &idx[i..=j] {
                r[k] = avg;
            }
            i = j + 1;
        }
        r
    };
    let a = ranks(pairs.iter().map(|p| p.0).collect());
    let b = ranks(pairs.iter().map(|p| p.1).collect());
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(&b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    (va > 0.0 && vb > 0.0).then(|| cov / (va * vb).sqrt())
}

/// Agreement of simulated with thesis cells over a set of rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agreement {
    /// Cells compared.
    pub cells: usize,
    /// Median of simulated / thesis per metric E_p^x, E_p^z, E_f^x, E_f^z.
    pub median_ratio: [Option<f64>; 4],
    /// Share of cells within a factor of 2, 0–1.
    pub within_factor_2: f64,
    /// Spearman's rank correlation over the position cells (x and z pooled).
    pub spearman_position: Option<f64>,
    /// Spearman's rank correlation over the force cells (x and z pooled).
    pub spearman_force: Option<f64>,
}

impl Agreement {
    /// One line for set `name`: cell count and median ratios, then `separator`, then
    /// the share within a factor of 2 and the rank correlations.
    pub fn describe(&self, name: &str, separator: &str) -> String {
        let m = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.2}"));
        format!(
            "{name}: {} cells; median simulated/thesis E_p^x {} E_p^z {} E_f^x {} E_f^z {}{separator}{:.0} % within a factor of 2; Spearman position {}, force {}",
            self.cells,
            m(self.median_ratio[0]),
            m(self.median_ratio[1]),
            m(self.median_ratio[2]),
            m(self.median_ratio[3]),
            100.0 * self.within_factor_2,
            m(self.spearman_position),
            m(self.spearman_force)
        )
    }
}

/// The agreement over `results` (module docs; issue 7's measures).
pub fn agreement<'a>(results: impl IntoIterator<Item = &'a RowResult>) -> Agreement {
    let mut per: [Vec<f64>; 4] = Default::default();
    let (mut pos, mut force) = (Vec::new(), Vec::new());
    let (mut n, mut within) = (0usize, 0usize);
    for r in results {
        for (m, ratios) in per.iter_mut().enumerate() {
            if let (Some(t), Some(s)) = (r.row.rmse[m], r.simulated[m]) {
                if t > 0.0 && s.is_finite() {
                    let ratio = s / t;
                    ratios.push(ratio);
                    n += 1;
                    if (0.5..=2.0).contains(&ratio) {
                        within += 1;
                    }
                    if m < 2 {
                        pos.push((t, s));
                    } else {
                        force.push((t, s));
                    }
                }
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let k = v.len();
        Some(if k % 2 == 1 {
            v[k / 2]
        } else {
            0.5 * (v[k / 2 - 1] + v[k / 2])
        })
    };
    Agreement {
        cells: n,
        median_ratio: [
            median(&mut per[0]),
            median(&mut per[1]),
            median(&mut per[2]),
            median(&mut per[3]),
        ],
        within_factor_2: if n > 0 { within as f64 / n as f64 } else { 0.0 },
        spearman_position: spearman(&pos),
        spearman_force: spearman(&force),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_air_limit_is_the_first_instability_up_the_ladder() {
        // Property: the limit brackets the first unstable gain, whatever follows it,
        // and the ends of the ladder read as such.
        let mut stable = [true; FREE_AIR_GAINS_MM_PER_N.len()];
        let all = FreeAirLimit::from_ladder(&stable, (7.5, 0.02));
        assert_eq!(
            (all.stable_mm_per_n, all.unstable_mm_per_n),
            (Some(2.0), None)
        );
        assert_eq!(all.describe(), "stable up to 2 mm/N, the most tried");
        stable[2] = false;
        stable[5] = false;
        let l = FreeAirLimit::from_ladder(&stable, (7.5, 0.02));
        assert_eq!(
            (l.stable_mm_per_n, l.unstable_mm_per_n),
            (Some(0.01), Some(0.02))
        );
        assert_eq!(
            l.describe(),
            "stable up to 0.01 mm/N, unstable from 0.02 mm/N"
        );
        stable[0] = false;
        let none = FreeAirLimit::from_ladder(&stable, (7.5, 0.02));
        assert_eq!(
            (none.stable_mm_per_n, none.unstable_mm_per_n),
            (None, Some(0.005))
        );
        assert_eq!(none.describe(), "unstable even at 0.005 mm/N");
    }

    #[test]
    fn pi_rows_carry_their_proportional_force_feedback() {
        // Property: KP_f/K_t of the PI/PD rows as printed (Table 5.11's PI/PD: 0.3 at
        // K_t 0.25 is 1.2 mm/N; Table 5.10 Test 10: max(0.5, 0.3)/2), none for the
        // laws whose proportional path is filtered; the ladder spans them all.
        let rows = thesis_rows();
        let gain = |t: &str, r: &str| {
            proportional_gain_mm_per_n(rows.iter().find(|x| x.table == t && x.row == r).unwrap())
        };
        assert_eq!(gain("5.11", "PI/PD"), Some(1.2));
        assert_eq!(gain("5.10", "Test 10"), Some(0.25));
        assert_eq!(gain("5.11", "FOPI/PD"), None);
        assert_eq!(gain("5.6", "Best FO/PD"), None);
        let gains: Vec<f64> = rows.iter().filter_map(proportional_gain_mm_per_n).collect();
        assert_eq!(gains.len(), 14);
        let (lo, hi) = (FREE_AIR_GAINS_MM_PER_N[0], FREE_AIR_GAINS_MM_PER_N[8]);
        assert!(gains.iter().all(|&g| g > 5.0 * lo && g < hi), "{gains:?}");
    }

    #[test]
    fn every_thesis_row_is_read_with_its_numbers() {
        // Property: the compiled-in CSV parses to the thesis's 39 rows, and a few
        // cells read back as printed (Table 5.6: 1.7, 2.4, 5.7, 3.9 at K_t 0.25).
        let rows = parse_rows(THESIS_RESULTS_CSV).unwrap();
        assert_eq!(rows.len(), 39);
        let best = rows.iter().find(|r| r.table == "5.6").unwrap();
        assert_eq!(best.rmse, [Some(1.7), Some(2.4), Some(5.7), Some(3.9)]);
        assert_eq!(best.k_t, Some(0.25));
        let no_bowl = rows.iter().find(|r| r.tool == "none").unwrap();
        assert_eq!(no_bowl.rmse[2], None);
        assert!(
            parse_rows("h\n5.1,x,FO/PD\n")
                .unwrap_err()
                .contains("line 2")
        );
    }

    #[test]
    fn rows_become_scenarios_with_their_parameters() {
        // Property: a row's printed parameters land in the scenario's keys.
        let rows = thesis_rows();
        let base = Scenario::default();
        let bw = rows.iter().find(|r| r.controller == "BW/PD").unwrap();
        let s = bw.scenario(&base);
        assert_eq!(s.controller.law, LawKind::Bw);
        assert_eq!(s.controller.fp, 6.3);
        assert_eq!(s.controller.k_t, 3.33);
        let t1 = rows
            .iter()
            .find(|r| r.trajectory == 1)
            .unwrap()
            .scenario(&base);
        assert_eq!(t1.trajectory, plan::TrajectoryKind::Thesis1);
        let pd = rows
            .iter()
            .find(|r| r.controller == "PD")
            .unwrap()
            .scenario(&base);
        assert_eq!(pd.controller.activation, Activation::Never);
        assert_eq!(pd.tool, ToolKind::None);
        // Each row's figures go to a directory of its own: names are single path
        // components ("FOPI/PD with BTU" once made a nested directory), and distinct.
        let names: Vec<String> = rows.iter().map(|r| r.scenario(&base).name).collect();
        for n in &names {
            assert!(
                n.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "-.".contains(c)),
                "{n}"
            );
        }
        assert!(names.contains(&"table-5.5-fopi-pd-with-btu".to_string()));
        let unique: std::collections::BTreeSet<&String> = names.iter().collect();
        assert_eq!(unique.len(), names.len());
    }

    #[test]
    fn spearman_is_one_for_monotone_and_minus_one_for_reversed() {
        // Property: rank correlation depends only on order; ties share ranks.
        let up: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, (i as f64).exp())).collect();
        assert!((spearman(&up).unwrap() - 1.0).abs() < 1e-12);
        let down: Vec<(f64, f64)> = up.iter().map(|&(a, b)| (a, -b)).collect();
        assert!((spearman(&down).unwrap() + 1.0).abs() < 1e-12);
        assert!(spearman(&[(1.0, 1.0), (2.0, 2.0)]).is_none());
        assert!(spearman(&[(1.0, 3.0), (2.0, 3.0), (3.0, 3.0)]).is_none());
    }
}
