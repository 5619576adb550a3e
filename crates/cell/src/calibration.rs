//! Sensor calibration from static weights (thesis §3.2, Table 3.2, Eq. 3.2–3.4):
//! per-axis least-squares line `recorded = gain·applied + offset` and the correlation
//! coefficient `r`.
//!
//! Input files are CSV with a header naming the columns `axis` (x, y, z, mx, my, mz),
//! `recorded_N` and either `applied_N` or `mass_g` (applied = mass·9.81 m/s²; when both
//! are present `applied_N` wins, because the thesis fitted its printed, rounded applied
//! forces). Lines starting with `#` and blank lines are ignored.

use crate::error::CellError;

/// Standard gravity used to turn static masses into forces, m/s² (thesis: 9.81).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// One static-weight observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationPoint {
    /// Axis index 0–5 (Fx, Fy, Fz, Mx, My, Mz).
    pub axis: usize,
    /// Applied load, N (N·m for moments).
    pub applied: f64,
    /// Recorded load, N (N·m for moments).
    pub recorded: f64,
}

/// A least-squares line for one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisFit {
    /// Axis index 0–5.
    pub axis: usize,
    /// Slope: recorded per applied.
    pub gain: f64,
    /// Intercept, N.
    pub offset: f64,
    /// Pearson correlation coefficient of recorded vs applied.
    pub r: f64,
    /// Number of observations.
    pub count: usize,
}

/// Axis names in file order.
pub const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "mx", "my", "mz"];

/// Parses an axis name (`x`, `Fx`, `mz`, …; case-insensitive).
pub fn parse_axis(s: &str) -> Option<usize> {
    let s = s.trim().to_ascii_lowercase();
    let s = s.strip_prefix('f').unwrap_or(&s);
    AXIS_NAMES.iter().position(|n| *n == s)
}

/// Reads calibration observations from CSV text (see the module docs).
pub fn parse_csv(text: &str) -> Result<Vec<CalibrationPoint>, CellError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| CellError::BadData("calibration file is empty".into()))?;
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let find = |name: &str| cols.iter().position(|c| c == name);
    let axis_col = find("axis")
        .ok_or_else(|| CellError::BadData("calibration file has no `axis` column".into()))?;
    let rec_col = find("recorded_n")
        .ok_or_else(|| CellError::BadData("calibration file has no `recorded_N` column".into()))?;
    let applied_col = find("applied_n");
    let mass_col = find("mass_g");
    if applied_col.is_none() && mass_col.is_none() {
        return Err(CellError::BadData(
            "calibration file needs an `applied_N` or a `mass_g` column".into(),
        ));
    }
    let mut out = Vec::new();
    for (line_no, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |c: usize| -> Result<&str, CellError> {
            fields.get(c).copied().ok_or_else(|| {
                CellError::BadData(format!(
                    "line {line_no}: expected {} fields, got {}",
                    cols.len(),
                    fields.len()
                ))
            })
        };
        let num = |c: usize, what: &str| -> Result<f64, CellError> {
            let s = get(c)?;
            let v: f64 = s.parse().map_err(|_| {
                CellError::BadData(format!("line {line_no}: {what} `{s}` is not a number"))
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CellError::BadData(format!(
                    "line {line_no}: {what} = {v} is not finite"
                )))
            }
        };
        let a = get(axis_col)?;
        let axis = parse_axis(a).ok_or_else(|| {
            CellError::BadData(format!(
                "line {line_no}: axis `{a}` is not one of x, y, z, mx, my, mz"
            ))
        })?;
        let applied = match applied_col {
            Some(c) if !get(c)?.is_empty() => num(c, "applied_N")?,
            _ => match mass_col {
                Some(c) => num(c, "mass_g")? * 1e-3 * STANDARD_GRAVITY,
                None => {
                    return Err(CellError::BadData(format!(
                        "line {line_no}: no applied force"
                    )));
                }
            },
        };
        out.push(CalibrationPoint {
            axis,
            applied,
            recorded: num(rec_col, "recorded_N")?,
        });
    }
    if out.is_empty() {
        return Err(CellError::BadData(
            "calibration file has no data rows".into(),
        ));
    }
    Ok(out)
}

/// Least-squares line through `(applied, recorded)` pairs of one axis:
/// `gain = S_xy/S_xx`, `offset = ȳ − gain·x̄`, `r = S_xy/√(S_xx·S_yy)`.
/// Needs at least two distinct applied loads.
pub fn fit_axis(axis: usize, points: &[CalibrationPoint]) -> Result<AxisFit, CellError> {
    let pts: Vec<&CalibrationPoint> = points.iter().filter(|p| p.axis == axis).collect();
    let n = pts.len();
    if n < 2 {
        return Err(CellError::BadData(format!(
            "axis {}: {n} observation(s), need at least 2",
            AXIS_NAMES.get(axis).unwrap_or(&"?")
        )));
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.applied).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.recorded).sum::<f64>() / nf;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &pts {
        let (dx, dy) = (p.applied - mx, p.recorded - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if sxx <= 1e-300 {
        return Err(CellError::BadData(format!(
            "axis {}: all applied loads are equal, the gain is undetermined",
            AXIS_NAMES[axis]
        )));
    }
    let gain = sxy / sxx;
    let r = if syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        1.0
    };
    Ok(AxisFit {
        axis,
        gain,
        offset: my - gain * mx,
        r,
        count: n,
    })
}

/// Fits every axis present in `points`, in axis order.
pub fn fit_all(points: &[CalibrationPoint]) -> Result<Vec<AxisFit>, CellError> {
    (0..6)
        .filter(|a| points.iter().any(|p| p.axis == *a))
        .map(|a| fit_axis(a, points))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE_3_2: &str = include_str!("../../../data/thesis_table_3_2.csv");

    /// Property: the thesis's Table 3.2 gives Eq. 3.2, Fz = 0.432·Fa + 0.038, r = 0.999.
    #[test]
    fn thesis_table_3_2_gives_eq_3_2() {
        let pts = parse_csv(TABLE_3_2).unwrap();
        assert_eq!(pts.len(), 4);
        let fits = fit_all(&pts).unwrap();
        assert_eq!(fits.len(), 1);
        let f = fits[0];
        assert_eq!(f.axis, 2);
        assert_eq!(format!("{:.3}", f.gain), "0.432");
        assert_eq!(format!("{:.3}", f.offset), "0.038");
        assert_eq!(format!("{:.3}", f.r), "0.999");
    }

    /// Property: from the masses alone (exact m·g) the offset differs in the third
    /// decimal — the thesis fitted its rounded applied forces.
    #[test]
    fn masses_alone_give_the_unrounded_fit() {
        let text: String = TABLE_3_2
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                if f.len() == 4 {
                    format!("{},{},{}\n", f[0], f[1], f[3])
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        let f = fit_all(&parse_csv(&text).unwrap()).unwrap()[0];
        assert_eq!(format!("{:.3}", f.gain), "0.432");
        assert_eq!(format!("{:.3}", f.offset), "0.036");
    }

    /// Property: a perfect line is recovered exactly, per axis.
    #[test]
    fn exact_lines_are_recovered() {
        let mut pts = Vec::new();
        for axis in 0..3 {
            for k in 1..6 {
                let a = k as f64 * 2.0;
                pts.push(CalibrationPoint {
                    axis,
                    applied: a,
                    recorded: (0.4 + 0.01 * axis as f64) * a + 0.05,
                });
            }
        }
        for f in fit_all(&pts).unwrap() {
            assert!((f.gain - (0.4 + 0.01 * f.axis as f64)).abs() < 1e-12);
            assert!((f.offset - 0.05).abs() < 1e-12);
            assert!((f.r - 1.0).abs() < 1e-12);
        }
    }

    /// Property: bad files are rejected with a message naming the problem.
    #[test]
    fn bad_files_are_rejected() {
        assert!(parse_csv("").is_err());
        assert!(
            parse_csv("axis,recorded_N\nz,1")
                .unwrap_err()
                .to_string()
                .contains("applied_N")
        );
        let e = parse_csv("axis,applied_N,recorded_N\nq,1,2")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("`q`"), "{e}");
        let e = parse_csv("axis,applied_N,recorded_N\nz,abc,2")
            .unwrap_err()
            .to_string();
        assert!(e.contains("abc"), "{e}");
        let pts = parse_csv("axis,applied_N,recorded_N\nz,1,2\nz,1,3").unwrap();
        assert!(fit_axis(2, &pts).unwrap_err().to_string().contains("equal"));
        assert!(fit_axis(0, &pts).is_err());
    }
}
