//! The run's figures, in the style of the thesis: force and setpoint against time
//! with the event markers (Fig. 5.2), the position error against time (Fig. 5.3),
//! each as PNG and SVG, and the sanding map (removal depth over the inside of the
//! bowl, unrolled: azimuth −180°…180° across, meridian distance from the centre up)
//! as PNG.
//!
//! Text uses the bundled DejaVu Sans (`assets/`, Bitstream Vera licence), so the
//! figures look the same on a machine without system fonts. Long series are drawn
//! through a min/max envelope of at most [`MAX_POINTS`] points, which keeps every
//! peak of the 500 Hz log while the SVG stays small.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::LabError;
use crate::log::LogRow;
use crate::runner::RunRecord;

/// Largest number of points one series is drawn with.
pub const MAX_POINTS: usize = 4000;

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known to parse; a failure would only lose text.
        let _ = register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// The min/max envelope of `(t, y)` in at most `max_points` points, in time order.
pub fn envelope(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if points.len() <= max_points {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (chunk[0], chunk[0]);
        for p in chunk {
            if p.1 < lo.1 {
                lo = *p;
            }
            if p.1 > hi.1 {
                hi = *p;
            }
        }
        if lo.0 <= hi.0 {
            out.extend([lo, hi]);
        } else {
            out.extend([hi, lo]);
        }
    }
    out
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> LabError {
    LabError::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// A named series with its colour.
type Series = (String, RGBColor, Vec<(f64, f64)>);

/// One panel's data: title, y label, and its series.
struct Panel<'a> {
    title: String,
    y_label: &'a str,
    series: Vec<Series>,
}

fn range_of(panels: &[Panel<'_>]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in panels {
        for (_, _, s) in &p.series {
            for &(_, y) in s {
                if y.is_finite() {
                    lo = lo.min(y);
                    hi = hi.max(y);
                }
            }
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.5);
    (lo - pad, hi + pad)
}

/// Draws stacked panels sharing the time axis, with the event markers.
fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel<'_>],
    t_end: f64,
    events: &[(f64, &'static str)],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, (FONT, 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (lo, hi) = range_of(std::slice::from_ref(panel));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT, 16))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..t_end, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(panel.y_label)
            .label_style((FONT, 12))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        for &(t, name) in events {
            chart
                .draw_series(LineSeries::new(
                    [(t, lo), (t, hi)],
                    RGBColor(150, 150, 150).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.to_string(),
                    (t, hi),
                    (FONT, 10).into_font().color(&RGBColor(90, 90, 90)),
                )))
                .map_err(|e| e.to_string())?;
        }
        for (name, colour, points) in &panel.series {
            let c = *colour;
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(1)))
                .map_err(|e| e.to_string())?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
        }
        legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The figures' legend: white, framed, 12 pt, at `position`.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 12))
        .draw()
        .map_err(|e| e.to_string())
}

fn series(log: &[LogRow], f: impl Fn(&LogRow) -> f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = log.iter().map(|r| (r.time_s, f(r))).collect();
    envelope(&pts, MAX_POINTS)
}

fn events(log: &[LogRow]) -> Vec<(f64, &'static str)> {
    log.iter()
        .filter_map(|r| r.event.map(|e| (r.time_s, e.name())))
        .collect()
}

const MEASURED: RGBColor = RGBColor(31, 119, 180);
const SETPOINT: RGBColor = RGBColor(214, 39, 40);

/// Writes `stem.png` and `stem.svg` of the given panels; returns the paths.
fn write_both(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &[Panel<'_>],
    t_end: f64,
    ev: &[(f64, &'static str)],
) -> Result<Vec<PathBuf>, LabError> {
    register();
    let size = (1000, 300 * panels.len() as u32 + 40);
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_panels(&root, title, panels, t_end, ev).map_err(|e| plot_error(&png, e))?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_panels(&root, title, panels, t_end, ev).map_err(|e| plot_error(&svg, e))?;
    }
    Ok(vec![png, svg])
}

/// Fig. 5.2: F_x and F_z with their setpoints against time, with event markers.
pub fn force_figure(record: &RunRecord, dir: &Path) -> Result<Vec<PathBuf>, LabError> {
    let log = &record.log;
    let t_end = log.last().map_or(1.0, |r| r.time_s.max(1.0));
    let panel = |axis: usize, name: &str| Panel {
        title: format!("F_{name}: measured and setpoint"),
        y_label: "force (N)",
        series: vec![
            (format!("F_{name}"), MEASURED, series(log, |r| r.f[axis])),
            (
                format!("S_f^{name}"),
                SETPOINT,
                series(log, |r| r.s_f[axis]),
            ),
        ],
    };
    write_both(
        dir,
        "force",
        &format!("{}: force (Fig. 5.2 style)", record.scenario.name),
        &[panel(0, "x"), panel(2, "z")],
        t_end,
        &events(log),
    )
}

/// Fig. 5.3: the position errors against time, with event markers: E_p, the
/// position controller's error `p_o − p` (Eq. 3.6c), and the deviation from the
/// plan `S_p − p`.
pub fn position_error_figure(record: &RunRecord, dir: &Path) -> Result<Vec<PathBuf>, LabError> {
    let log = &record.log;
    let t_end = log.last().map_or(1.0, |r| r.time_s.max(1.0));
    let panel = |axis: usize, name: &str| Panel {
        title: format!("E_p^{name} = p_o − p and S_p − p"),
        y_label: "position error (mm)",
        series: vec![
            (
                format!("E_p^{name}"),
                MEASURED,
                series(log, |r| (r.p_o - r.p)[axis]),
            ),
            (
                format!("S_p − p ({name})"),
                RGBColor(150, 150, 150),
                series(log, |r| r.position_error()[axis]),
            ),
        ],
    };
    write_both(
        dir,
        "position_error",
        &format!("{}: position error (Fig. 5.3 style)", record.scenario.name),
        &[panel(0, "x"), panel(2, "z")],
        t_end,
        &events(log),
    )
}

/// Depth colour: white (none) through yellow to dark red (the deepest cell).
fn heat(fraction: f64) -> RGBColor {
    let f = fraction.clamp(0.0, 1.0);
    if f <= 0.0 {
        return RGBColor(245, 245, 245);
    }
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if f < 0.5 {
        let t = f / 0.5;
        RGBColor(
            lerp(255.0, 253.0, t),
            lerp(237.0, 141.0, t),
            lerp(160.0, 60.0, t),
        )
    } else {
        let t = (f - 0.5) / 0.5;
        RGBColor(
            lerp(253.0, 128.0, t),
            lerp(141.0, 0.0, t),
            lerp(60.0, 38.0, t),
        )
    }
}

/// The sanding map: removal depth over azimuth (0–360°, across) and meridian
/// distance from the bowl's centre (mm, up), as `sanding_map.png`.
pub fn sanding_map(record: &RunRecord, dir: &Path) -> Result<Option<PathBuf>, LabError> {
    let Some(map) = &record.removal else {
        return Ok(None);
    };
    register();
    let path = dir.join("sanding_map.png");
    let length = map.meridian_length();
    let (nm, na) = (120usize, 180usize);
    let mut max = 0.0f64;
    let mut cells = vec![0.0; nm * na];
    for j in 0..nm {
        let m = (j as f64 + 0.5) / nm as f64 * length;
        for i in 0..na {
            // Centred on azimuth 0, where the radial pass runs.
            let theta = ((i as f64 + 0.5) / na as f64 - 0.5) * std::f64::consts::TAU;
            let d = map.depth_at(m, theta);
            cells[j * na + i] = d;
            max = max.max(d);
        }
    }
    let draw = || -> Result<(), String> {
        let root = BitMapBackend::new(&path, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: removal depth (max {:.1} µm)",
                    record.scenario.name,
                    max * 1e3
                ),
                (FONT, 18),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(-180.0..180.0, 0.0..length)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("azimuth (deg)")
            .y_desc("meridian distance from the centre (mm)")
            .label_style((FONT, 12))
            .disable_mesh()
            .draw()
            .map_err(|e| e.to_string())?;
        let (dm, da) = (length / nm as f64, 360.0 / na as f64);
        chart
            .draw_series((0..nm).flat_map(|j| {
                let cells = &cells;
                (0..na).map(move |i| {
                    let d = cells[j * na + i];
                    let c = heat(if max > 0.0 { d / max } else { 0.0 });
                    Rectangle::new(
                        [
                            (i as f64 * da - 180.0, j as f64 * dm),
                            ((i + 1) as f64 * da - 180.0, (j + 1) as f64 * dm),
                        ],
                        c.filled(),
                    )
                })
            }))
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    };
    draw().map_err(|e| plot_error(&path, e))?;
    Ok(Some(path))
}

/// Fig. 5.35: the tuned controllers of Table 5.12, thesis beside simulated, position
/// RMSE above and force RMSE below, as `tuned_controllers.png` and `.svg`.
pub fn tuned_figure(
    results: &[crate::reproduce::RowResult],
    dir: &Path,
) -> Result<Vec<PathBuf>, LabError> {
    register();
    let rows: Vec<&crate::reproduce::RowResult> =
        results.iter().filter(|r| r.row.table == "5.12").collect();
    if rows.is_empty() {
        return Ok(Vec::new());
    }
    let png = dir.join("tuned_controllers.png");
    {
        let root = BitMapBackend::new(&png, (1000, 700)).into_drawing_area();
        draw_tuned(&root, &rows).map_err(|e| plot_error(&png, e))?;
    }
    let svg = dir.join("tuned_controllers.svg");
    {
        let root = SVGBackend::new(&svg, (1000, 700)).into_drawing_area();
        draw_tuned(&root, &rows).map_err(|e| plot_error(&svg, e))?;
    }
    Ok(vec![png, svg])
}

fn draw_tuned<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[&crate::reproduce::RowResult],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(
            "Tuned controllers (Table 5.12): thesis vs simulated",
            (FONT, 22),
        )
        .map_err(|e| e.to_string())?;
    let areas = root.split_evenly((2, 1));
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(174, 199, 232),
        RGBColor(214, 39, 40),
        RGBColor(255, 152, 150),
    ];
    for (panel, area) in areas.iter().enumerate() {
        let (m0, unit) = if panel == 0 { (0, "mm") } else { (2, "N") };
        let value = |r: &crate::reproduce::RowResult, k: usize| -> f64 {
            let (metric, thesis) = (m0 + k / 2, k % 2 == 0);
            let v = if thesis {
                r.row.rmse[metric]
            } else {
                r.simulated[metric]
            };
            v.unwrap_or(0.0)
        };
        let top = rows
            .iter()
            .flat_map(|r| (0..4).map(move |k| value(r, k)))
            .fold(1.0f64, f64::max)
            * 1.15;
        let names: Vec<String> = rows.iter().map(|r| r.row.row.clone()).collect();
        let n = rows.len() as f64;
        let mut chart = ChartBuilder::on(area)
            .caption(
                if panel == 0 {
                    "position RMSE"
                } else {
                    "force RMSE"
                },
                (FONT, 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..n, 0.0..top)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(rows.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x.floor() as usize;
                if (x - x.floor() - 0.5).abs() < 0.26 && i < names.len() {
                    names[i].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(format!("RMSE ({unit})"))
            .label_style((FONT, 12))
            .draw()
            .map_err(|e| e.to_string())?;
        let axis = if panel == 0 {
            ["E_p^x", "E_p^z"]
        } else {
            ["E_f^x", "E_f^z"]
        };
        for k in 0..4 {
            let c = colours[k];
            let label = format!(
                "{} {}",
                axis[k / 2],
                if k % 2 == 0 { "thesis" } else { "simulated" }
            );
            chart
                .draw_series(rows.iter().enumerate().map(|(i, r)| {
                    let x0 = i as f64 + 0.1 + 0.2 * k as f64;
                    Rectangle::new([(x0, 0.0), (x0 + 0.18, value(r, k))], c.filled())
                }))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_keeps_every_peak_and_the_time_order() {
        // Property: decimation keeps the global min and max and stays sorted in time.
        let pts: Vec<(f64, f64)> = (0..50_000)
            .map(|k| {
                let t = k as f64 * 0.002;
                (t, (t * 40.0).sin() + if k == 31_337 { 9.0 } else { 0.0 })
            })
            .collect();
        let e = envelope(&pts, 4000);
        assert!(e.len() <= 4000);
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
        let max = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = e.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!((max - (9.0 + (31_337.0f64 * 0.002 * 40.0).sin())).abs() < 1e-12);
        assert!(min <= -0.999);
        assert_eq!(envelope(&pts[..10], 4000), pts[..10].to_vec());
    }
}
