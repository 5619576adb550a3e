//! The run's metrics as the thesis defines them (Eq. 5.1) and the ones it asks for.
//!
//! - RMSE per axis of the position error `S_p − p` (mm), of the position
//!   controller's error `e_p = p_o − p` (Eq. 3.6c, mm — the thesis's nomenclature
//!   names its tables' E_p "position error" and Eq. 3.6c defines the position error
//!   as this one, so it is the column to compare with the thesis), and of the force
//!   error `S_f − f` (N), `√(Σ e²/n)`, over two windows: the thesis's fixed one (24–46 s,
//!   its data points 12001–23001, n = 11001 at 2 ms) and the contact window detected
//!   in the run (first to last sample with `|f|` above the contact threshold while
//!   the plan expects contact or within 1 s of it, so offsets far from the bowl do
//!   not count).
//! - Peak `|f|`, contact losses (gaps of at least [`LOSS_MIN_S`] without contact
//!   inside the detected window — shorter ones are the orbit's ripple crossing the
//!   threshold, not the pad leaving the wood),
//!   the share of the planned contact window spent in contact, time in contact.
//! - The sanding map's coverage and removal spread (from the simulated cell).

use cell::removal::RemovalStats;

use crate::log::LogRow;

/// The thesis's RMSE window, s (§5, Eq. 5.1).
pub const THESIS_WINDOW_S: (f64, f64) = (24.0, 46.0);

/// Shortest gap in contact that counts as a contact loss, s.
pub const LOSS_MIN_S: f64 = 0.02;

/// How far outside the planned contact a detected contact still counts, s.
const DETECTION_SLACK_S: f64 = 1.0;

/// Per-axis RMSE over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rmse {
    /// Window, s (first and last sample time).
    pub window_s: (f64, f64),
    /// Samples in it.
    pub samples: usize,
    /// RMSE of `S_p − p`, x, y, z, mm.
    pub position_mm: [f64; 3],
    /// RMSE of `e_p = p_o − p` (Eq. 3.6c), x, y, z, mm.
    pub servo_mm: [f64; 3],
    /// Force RMSE x, y, z, N.
    pub force_n: [f64; 3],
}

/// Everything measured on one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// RMSE over the thesis's fixed window (None if the run ended before it).
    pub thesis_window: Option<Rmse>,
    /// RMSE over the detected contact window (None without contact).
    pub contact_window: Option<Rmse>,
    /// Largest `|f|`, N, and its time, s.
    pub peak_force: (f64, f64),
    /// Times contact was lost inside the detected window.
    pub contact_losses: u32,
    /// Time with `|f|` above the threshold, s.
    pub time_in_contact_s: f64,
    /// Planned contact time, s.
    pub planned_contact_s: f64,
    /// Share of the planned contact samples with contact, 0–1.
    pub planned_contact_held: f64,
    /// The sanding map (None without a bowl).
    pub removal: Option<RemovalStats>,
}

/// RMSE of the rows whose time is in `[t0, t1]`.
pub fn rmse(rows: &[LogRow], t0: f64, t1: f64) -> Option<Rmse> {
    let eps = 1e-9;
    let mut sp = [0.0; 3];
    let mut so = [0.0; 3];
    let mut sf = [0.0; 3];
    let mut n = 0usize;
    let (mut first, mut last) = (f64::NAN, f64::NAN);
    for r in rows
        .iter()
        .filter(|r| r.time_s >= t0 - eps && r.time_s <= t1 + eps)
    {
        let (ep, ef) = (r.position_error(), r.force_error());
        let eo = r.p_o - r.p;
        for i in 0..3 {
            sp[i] += ep[i] * ep[i];
            so[i] += eo[i] * eo[i];
            sf[i] += ef[i] * ef[i];
        }
        if n == 0 {
            first = r.time_s;
        }
        last = r.time_s;
        n += 1;
    }
    (n > 0).then(|| Rmse {
        window_s: (first, last),
        samples: n,
        position_mm: sp.map(|s| (s / n as f64).sqrt()),
        servo_mm: so.map(|s| (s / n as f64).sqrt()),
        force_n: sf.map(|s| (s / n as f64).sqrt()),
    })
}

/// The detected contact window, s (module docs).
pub fn detected_contact_window(rows: &[LogRow]) -> Option<(f64, f64)> {
    let planned: Vec<f64> = rows
        .iter()
        .filter(|r| r.expected_contact)
        .map(|r| r.time_s)
        .collect();
    let (p0, p1) = (*planned.first()?, *planned.last()?);
    let near = |r: &&LogRow| {
        r.contact && r.time_s >= p0 - DETECTION_SLACK_S && r.time_s <= p1 + DETECTION_SLACK_S
    };
    let first = rows.iter().find(near)?.time_s;
    let last = rows.iter().rev().find(near)?.time_s;
    Some((first, last))
}

/// The metrics of a run's log (`period_s` its control period).
pub fn metrics(rows: &[LogRow], period_s: f64, removal: Option<RemovalStats>) -> Metrics {
    let (t0, t1) = THESIS_WINDOW_S;
    let reaches = rows.last().is_some_and(|r| r.time_s >= t1 - 1e-9);
    let thesis_window = if reaches { rmse(rows, t0, t1) } else { None };
    let window = detected_contact_window(rows);
    let contact_window = window.and_then(|(a, b)| rmse(rows, a, b));
    let mut peak = (0.0f64, 0.0);
    for r in rows {
        let m = r.f.norm();
        if m > peak.0 {
            peak = (m, r.time_s);
        }
    }
    let mut losses = 0;
    if let Some((a, b)) = window {
        let inside: Vec<&LogRow> = rows
            .iter()
            .filter(|r| r.time_s >= a && r.time_s <= b)
            .collect();
        let min_samples = (LOSS_MIN_S / period_s).round().max(1.0) as usize;
        let mut gap = 0usize;
        for r in inside {
            if r.contact {
                if gap >= min_samples {
                    losses += 1;
                }
                gap = 0;
            } else {
                gap += 1;
            }
        }
    }
    let planned = rows.iter().filter(|r| r.expected_contact).count();
    let held = rows
        .iter()
        .filter(|r| r.expected_contact && r.contact)
        .count();
    Metrics {
        thesis_window,
        contact_window,
        peak_force: peak,
        contact_losses: losses,
        time_in_contact_s: rows.iter().filter(|r| r.contact).count() as f64 * period_s,
        planned_contact_s: planned as f64 * period_s,
        planned_contact_held: if planned > 0 {
            held as f64 / planned as f64
        } else {
            0.0
        },
        removal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::Status;
    use nalgebra::Vector3;

    fn row(t: f64, ez: f64, fz: f64, contact: bool) -> LogRow {
        LogRow {
            time_s: t,
            s_p: Vector3::new(0.0, 0.0, ez),
            p: Vector3::zeros(),
            p_o: Vector3::zeros(),
            s_f: Vector3::new(0.0, 0.0, -10.0),
            f: Vector3::new(0.0, 0.0, fz),
            u_f: Vector3::zeros(),
            joint_setpoints_rad: [0.0; 6],
            joints_rad: [0.0; 6],
            volts: [0.0; 6],
            expected_contact: contact,
            contact,
            force_loop: true,
            true_f: Vector3::zeros(),
            status: Status::Running,
            event: None,
        }
    }

    #[test]
    fn rmse_is_eq_5_1_over_the_thesis_window() {
        // Property: a constant error e gives RMSE |e|; a ±a square wave gives a; only
        // the samples of 24–46 s count (11001 of them at 2 ms).
        let rows: Vec<LogRow> = (0..=25_000)
            .map(|k| {
                let t = k as f64 * 0.002;
                let inside = (24.0..=46.0).contains(&t);
                let ez = if inside {
                    if k % 2 == 0 { 3.0 } else { -3.0 }
                } else {
                    100.0
                };
                row(t, ez, if inside { -8.0 } else { 50.0 }, inside)
            })
            .collect();
        let m = metrics(&rows, 0.002, None);
        let r = m.thesis_window.unwrap();
        assert_eq!(r.samples, 11001);
        assert!((r.position_mm[2] - 3.0).abs() < 1e-12);
        assert!((r.force_n[2] - 2.0).abs() < 1e-12);
        assert_eq!(r.position_mm[0], 0.0);
        let c = m.contact_window.unwrap();
        assert!((c.window_s.0 - 24.0).abs() < 1e-9 && (c.window_s.1 - 46.0).abs() < 1e-9);
        assert_eq!(m.contact_losses, 0);
        assert!((m.planned_contact_held - 1.0).abs() < 1e-12);
        assert!((m.peak_force.0 - 50.0).abs() < 1e-12);
    }

    #[test]
    fn contact_losses_are_counted_inside_the_window() {
        // Property: a 20 ms gap is a loss, a 10 ms one is ripple; the share held drops
        // by both.
        let rows: Vec<LogRow> = (0..100)
            .map(|k| {
                let mut r = row(k as f64 * 0.01, 0.0, -10.0, true);
                r.contact = !(k == 30 || k == 31 || k == 60);
                r
            })
            .collect();
        let m = metrics(&rows, 0.01, None);
        assert_eq!(m.contact_losses, 1);
        assert!((m.planned_contact_held - 0.97).abs() < 1e-12);
        assert!(m.thesis_window.is_none(), "the run ends before 46 s");
    }
}
