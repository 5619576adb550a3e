//! The run log (data): one [`LogRow`] per control sample, and its CSV form, written
//! row by row as the run goes so that whatever happens the file holds every sample
//! up to the last one run.
//!
//! Columns (world frame, mm, N, rad, V, s): `time_s`, `sp_{x,y,z}_mm` (S_p),
//! `p_{x,y,z}_mm` (forward kinematics of the encoders), `po_{x,y,z}_mm` (p_o),
//! `sf_{x,y,z}_n` (S_f), `f_{x,y,z}_n` (calibrated, compensated), `uf_{x,y,z}_n`,
//! `qd1_rad…qd6_rad` (joint set-points), `q1_rad…q6_rad` (encoders), `v1…v6` (motor
//! volts), `expected_contact`, `contact` (|f| above the threshold), `force_loop`,
//! `true_f_{x,y,z}_n` (the force the tool truly applies to the bowl, from the
//! simulator, for checking the sensor chain), `status` (`running`, `hold`, `retract`, `done`) and `event` (the
//! plan's marker, or empty).

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use control::{SafeStopPhase, Status, TickReport};
use nalgebra::Vector3;
use plan::Event;

use crate::error::LabError;

/// One control sample as logged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRow {
    /// Plan time, s.
    pub time_s: f64,
    /// S_p, mm.
    pub s_p: Vector3<f64>,
    /// p, mm.
    pub p: Vector3<f64>,
    /// p_o, mm.
    pub p_o: Vector3<f64>,
    /// S_f, N.
    pub s_f: Vector3<f64>,
    /// f, N.
    pub f: Vector3<f64>,
    /// u_f, N.
    pub u_f: Vector3<f64>,
    /// Joint set-points, rad.
    pub joint_setpoints_rad: [f64; 6],
    /// Encoder joints, rad.
    pub joints_rad: [f64; 6],
    /// Motor volts.
    pub volts: [f64; 6],
    /// The plan expects contact.
    pub expected_contact: bool,
    /// The controller sees contact.
    pub contact: bool,
    /// The force law acted.
    pub force_loop: bool,
    /// The force the tool truly applies to the bowl (simulator), world, N.
    pub true_f: Vector3<f64>,
    /// Controller status.
    pub status: Status,
    /// The plan's event marker.
    pub event: Option<Event>,
}

impl LogRow {
    /// A row from a tick's report and what the log adds to it.
    pub fn new(r: &TickReport, true_f: Vector3<f64>, event: Option<Event>) -> Self {
        LogRow {
            time_s: r.time_s,
            s_p: r.s_p,
            p: r.p,
            p_o: r.p_o,
            s_f: r.s_f,
            f: r.f,
            u_f: r.u_f,
            joint_setpoints_rad: r.joint_setpoints_rad.into(),
            joints_rad: r.joints_rad.into(),
            volts: r.volts,
            expected_contact: r.expected_contact,
            contact: r.contact,
            force_loop: r.force_loop_active,
            true_f,
            status: r.status,
            event,
        }
    }

    /// Position error `S_p − p`, mm.
    pub fn position_error(&self) -> Vector3<f64> {
        self.s_p - self.p
    }

    /// Force error `S_f − f`, N.
    pub fn force_error(&self) -> Vector3<f64> {
        self.s_f - self.f
    }
}

/// The CSV header line (module docs), without the newline.
pub fn csv_header() -> String {
    let mut h = String::from("time_s");
    for name in ["sp", "p", "po"] {
        for a in ["x", "y", "z"] {
            let _ = write!(h, ",{name}_{a}_mm");
        }
    }
    for name in ["sf", "f", "uf"] {
        for a in ["x", "y", "z"] {
            let _ = write!(h, ",{name}_{a}_n");
        }
    }
    for name in ["qd", "q"] {
        for j in 1..=6 {
            let _ = write!(h, ",{name}{j}_rad");
        }
    }
    for j in 1..=6 {
        let _ = write!(h, ",v{j}");
    }
    h.push_str(
        ",expected_contact,contact,force_loop,true_f_x_n,true_f_y_n,true_f_z_n,status,event",
    );
    h
}

/// The status column's word.
pub fn status_name(s: &Status) -> &'static str {
    match s {
        Status::Running => "running",
        Status::SafeStop { phase, .. } => match phase {
            SafeStopPhase::Hold => "hold",
            SafeStopPhase::Retract => "retract",
            SafeStopPhase::Done => "done",
        },
    }
}

/// Appends one row to `line` (cleared first), with a newline (ASCII).
pub fn format_row(row: &LogRow, line: &mut Vec<u8>) {
    line.clear();
    push_fixed(line, row.time_s, 3);
    for v in [row.s_p, row.p, row.p_o, row.s_f, row.f, row.u_f] {
        for &x in v.iter() {
            line.push(b',');
            push_fixed(line, x, 4);
        }
    }
    for q in [&row.joint_setpoints_rad, &row.joints_rad] {
        for &x in q {
            line.push(b',');
            push_fixed(line, x, 6);
        }
    }
    for &x in &row.volts {
        line.push(b',');
        push_fixed(line, x, 4);
    }
    let b = |v: bool| if v { b",1" } else { b",0" };
    line.extend_from_slice(b(row.expected_contact));
    line.extend_from_slice(b(row.contact));
    line.extend_from_slice(b(row.force_loop));
    for x in [row.true_f.x, row.true_f.y, row.true_f.z] {
        line.push(b',');
        push_fixed(line, x, 4);
    }
    for word in [status_name(&row.status), row.event.map_or("", |e| e.name())] {
        line.push(b',');
        line.extend_from_slice(word.as_bytes());
    }
    line.push(b'\n');
}

/// `"00"`, `"01"`, … `"99"`: two digits per division by 100.
const DIGIT_PAIRS: &[u8; 200] = b"\
    0001020304050607080910111213141516171819\
    2021222324252627282930313233343536373839\
    4041424344454647484950515253545556575859\
    6061626364656667686970717273747576777879\
    8081828384858687888990919293949596979899";

/// Appends `x` with `decimals` digits after the point (at most 9), rounded half away
/// from zero. Equal to `format!("{x:.decimals$}")` except in the last digit of exact
/// decimal ties, where that rounds the binary value exactly; much faster, because the
/// general formatter falls back to big-number arithmetic for many values. Values of
/// whose scaled magnitude reaches 10¹⁸ and non-finite values use the general formatter.
/// Always inlined: the call sites' constant `decimals` turn its divisions by `10^d` into
/// multiplications.
#[inline(always)]
fn push_fixed(line: &mut Vec<u8>, x: f64, decimals: u32) {
    const POW10: [f64; 10] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
    let d = decimals.min(9) as usize;
    if !x.is_finite() || x.abs() * POW10[d] >= 1e18 {
        let _ = write!(line, "{x:.d$}");
        return;
    }
    let scaled = (x.abs() * POW10[d]).round() as u64;
    // Built backwards in one buffer, two digits per step, and appended at once: a 2 ms
    // log row has 48 numbers, and per-character pushes or the general integer
    // formatter cost more than the digits. At most 18 digits, a point and a sign.
    let mut text = [0u8; 20];
    let mut at = text.len();
    let pair = |text: &mut [u8; 20], at: &mut usize, v: u64| {
        *at -= 2;
        let k = 2 * v as usize;
        text[*at..*at + 2].copy_from_slice(&DIGIT_PAIRS[k..k + 2]);
    };
    let unit = POW10[d] as u64;
    let (mut int, mut frac) = (scaled / unit, scaled % unit);
    // The fraction's exactly d digits and the point, then the integer part (at least
    // one digit); a pair below ten that is a number's last writes its leading zero one
    // place early, and `at` steps back over it.
    if d > 0 {
        let mut left = d;
        while left >= 2 {
            pair(&mut text, &mut at, frac % 100);
            frac /= 100;
            left -= 2;
        }
        if left == 1 {
            pair(&mut text, &mut at, frac);
            at += 1;
        }
        at -= 1;
        text[at] = b'.';
    }
    while int >= 100 {
        pair(&mut text, &mut at, int % 100);
        int /= 100;
    }
    pair(&mut text, &mut at, int);
    if int < 10 {
        at += 1;
    }
    if x < 0.0 && scaled != 0 {
        at -= 1;
        text[at] = b'-';
    }
    line.extend_from_slice(&text[at..]);
}

/// A CSV log file being written row by row.
pub struct CsvLog {
    out: BufWriter<File>,
    path: PathBuf,
    line: Vec<u8>,
}

impl CsvLog {
    /// Creates `path` and writes the header.
    pub fn create(path: &Path) -> Result<Self, LabError> {
        let file = File::create(path).map_err(LabError::io(path))?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        writeln!(out, "{}", csv_header()).map_err(LabError::io(path))?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
            line: Vec::with_capacity(512),
        })
    }

    /// Where the log goes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a row.
    pub fn write(&mut self, row: &LogRow) -> Result<(), LabError> {
        format_row(row, &mut self.line);
        self.out
            .write_all(&self.line)
            .map_err(LabError::io(&self.path))
    }

    /// Flushes what has been written to the file.
    pub fn flush(&mut self) -> Result<(), LabError> {
        self.out.flush().map_err(LabError::io(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_formatting_equals_the_standard_one_except_at_exact_ties() {
        // Property: `push_fixed` prints what `{:.d$}` prints; where they differ the value
        // sits on a decimal tie (within rounding of x·10^d), the only place the fast
        // path rounds differently.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut bytes = Vec::new();
        for i in 0..200_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = (unit - 0.5) * 10f64.powi(i % 14 - 4);
            for d in [0u32, 1, 3, 4, 6, 9] {
                bytes.clear();
                push_fixed(&mut bytes, x, d);
                let line = String::from_utf8(bytes.clone()).unwrap();
                let std = format!("{x:.*}", d as usize);
                if line != std {
                    let scaled = x.abs() * 10f64.powi(d as i32);
                    let frac = scaled - scaled.floor();
                    assert!(
                        (frac - 0.5).abs() < 1e-6 * scaled.max(1.0) || std == format!("-{line}"),
                        "{x:e} at {d}: {line} vs {std}"
                    );
                }
            }
        }
        for x in [f64::NAN, f64::INFINITY, -1e20, 1e13] {
            bytes.clear();
            push_fixed(&mut bytes, x, 4);
            assert_eq!(bytes, format!("{x:.4}").into_bytes());
        }
    }

    #[test]
    fn every_row_has_as_many_fields_as_the_header() {
        // Property: the CSV is rectangular — the header's column count matches a row's.
        let mut report = control::Controller::new(
            &arm::SerialArm::crs_a465(),
            control::ControllerSettings::thesis_table_5_6(),
        )
        .unwrap()
        .last_report()
        .to_owned();
        report.time_s = 1.5;
        let row = LogRow::new(&report, Vector3::zeros(), Some(Event::Centre));
        let mut bytes = Vec::new();
        format_row(&row, &mut bytes);
        let line = String::from_utf8(bytes).unwrap();
        assert_eq!(line.matches(',').count(), csv_header().matches(',').count());
        assert!(
            line.starts_with("1.500,") && line.ends_with(",running,centre\n"),
            "{line}"
        );
    }
}
