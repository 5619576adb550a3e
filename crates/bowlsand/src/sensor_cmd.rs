//! `bowlsand sensor …`: force-sensor calibration from static weights (thesis §3.2,
//! Table 3.2, Eq. 3.2–3.4) and tool mass/COM estimation for gravity compensation.
//!
//! The command parses and prints; the fitting lives in `cell::calibration` and
//! `cell::gravity`.

use std::path::PathBuf;

use anyhow::Context;
use cell::calibration::{self, AXIS_NAMES};
use cell::gravity::estimate_tool_gravity;
use cell::sensor::Wrench;
use clap::Subcommand;
use nalgebra::{UnitQuaternion, Vector3};

/// Force-sensor commands.
#[derive(Debug, Subcommand)]
pub enum SensorCommand {
    /// Fit gain and offset per axis (recorded = gain·applied + offset) by least squares
    /// from static-weight readings and print them with the correlation coefficient r.
    ///
    /// FILE is CSV with columns `axis` (x, y, z, mx, my, mz), `recorded_N` and
    /// `applied_N` or `mass_g` (applied = mass·9.81 m/s²).
    Calibrate {
        /// Calibration CSV file.
        file: PathBuf,
    },
    /// Estimate the tool's mass, centre of mass and the sensor's zero offsets from static
    /// readings at several wrist orientations (least squares), for gravity compensation.
    ///
    /// FILE is CSV with columns `yaw,pitch,roll,fx,fy,fz,mx,my,mz`: the sensor frame's
    /// orientation in the world (R = Rz(yaw)·Ry(pitch)·Rx(roll)) and the calibrated
    /// reading in the sensor frame (N, N·mm).
    EstimateTool {
        /// Readings CSV file.
        file: PathBuf,
        /// The angles in the file are in degrees (radians otherwise).
        #[arg(long)]
        degrees: bool,
    },
}

/// Runs a sensor command; returns the process exit code.
pub fn run(cmd: &SensorCommand) -> anyhow::Result<i32> {
    match cmd {
        SensorCommand::Calibrate { file } => {
            let text = std::fs::read_to_string(file)
                .with_context(|| format!("reading {}", file.display()))?;
            let points =
                calibration::parse_csv(&text).with_context(|| format!("in {}", file.display()))?;
            let fits = calibration::fit_all(&points)?;
            outln!("axis  n   gain    offset   r");
            for f in &fits {
                outln!(
                    "{:<4} {:>2}  {:.3}  {:+.3}  {:.3}    F{} = {:.3}·Fa {} {:.3}",
                    AXIS_NAMES[f.axis],
                    f.count,
                    f.gain,
                    f.offset,
                    f.r,
                    AXIS_NAMES[f.axis],
                    f.gain,
                    if f.offset < 0.0 { '-' } else { '+' },
                    f.offset.abs()
                );
            }
            Ok(0)
        }
        SensorCommand::EstimateTool { file, degrees } => {
            let text = std::fs::read_to_string(file)
                .with_context(|| format!("reading {}", file.display()))?;
            let samples = parse_readings(&text, *degrees)
                .with_context(|| format!("in {}", file.display()))?;
            let est = estimate_tool_gravity(&samples)?;
            let t = est.tool;
            outln!("orientations      {}", samples.len());
            outln!("mass              {:.4} kg", t.mass);
            outln!(
                "centre of mass    ({:.2}, {:.2}, {:.2}) mm, sensor frame",
                t.com.x,
                t.com.y,
                t.com.z
            );
            outln!(
                "force offset      ({:.3}, {:.3}, {:.3}) N",
                t.force_bias.x,
                t.force_bias.y,
                t.force_bias.z
            );
            outln!(
                "moment offset     ({:.1}, {:.1}, {:.1}) N·mm",
                t.moment_bias.x,
                t.moment_bias.y,
                t.moment_bias.z
            );
            outln!(
                "residual (RMS)    {:.4} N, {:.2} N·mm",
                est.force_rms,
                est.moment_rms
            );
            Ok(0)
        }
    }
}

/// Parses `yaw,pitch,roll,fx,fy,fz,mx,my,mz` rows (header required; `#` comments).
fn parse_readings(text: &str, degrees: bool) -> anyhow::Result<Vec<(UnitQuaternion<f64>, Wrench)>> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().context("the readings file is empty")?;
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let names = ["yaw", "pitch", "roll", "fx", "fy", "fz", "mx", "my", "mz"];
    let idx: Vec<usize> = names
        .iter()
        .map(|n| {
            cols.iter()
                .position(|c| c == n)
                .with_context(|| format!("no `{n}` column in the header"))
        })
        .collect::<anyhow::Result<_>>()?;
    let unit = if degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let mut out = Vec::new();
    for (line_no, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let mut v = [0.0; 9];
        for (k, &c) in idx.iter().enumerate() {
            let s = f
                .get(c)
                .with_context(|| format!("line {line_no}: missing `{}`", names[k]))?;
            v[k] = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| {
                    format!("line {line_no}: {} `{s}` is not a finite number", names[k])
                })?;
        }
        let q = UnitQuaternion::from_euler_angles(v[2] * unit, v[1] * unit, v[0] * unit);
        out.push((
            q,
            Wrench {
                force: Vector3::new(v[3], v[4], v[5]),
                moment: Vector3::new(v[6], v[7], v[8]),
            },
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the estimator command's parser reads degrees and radians alike.
    #[test]
    fn readings_parse_in_both_units() {
        let deg = "yaw,pitch,roll,fx,fy,fz,mx,my,mz\n90,0,0,1,2,3,4,5,6\n";
        let rad = format!(
            "yaw,pitch,roll,fx,fy,fz,mx,my,mz\n{},0,0,1,2,3,4,5,6\n",
            std::f64::consts::FRAC_PI_2
        );
        let a = parse_readings(deg, true).unwrap();
        let b = parse_readings(&rad, false).unwrap();
        assert!(a[0].0.angle_to(&b[0].0) < 1e-12);
        assert!(parse_readings("yaw,pitch\n1,2\n", false).is_err());
    }
}
