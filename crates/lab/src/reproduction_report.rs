//! The reproduction's tables: per thesis table, each row's parameters and its four
//! RMSE cells as `thesis | simulated`, cells off by more than a factor of 2 marked
//! `*` and explained below the table; then the agreement on the fit and held-out
//! sets and the findings. As aligned text and as Markdown.

use std::fmt::Write as _;

use crate::findings::Finding;
use crate::reproduce::{
    Agreement, FIT_TABLES, FreeAirLimit, RowResult, agreement, proportional_gain_mm_per_n, servo,
};

const METRICS: [&str; 4] = ["E_p^x (mm)", "E_p^z (mm)", "E_f^x (N)", "E_f^z (N)"];

/// The parameters a row varies, in the thesis's names.
pub fn params(r: &RowResult) -> String {
    let c = &r.scenario.controller;
    let row = &r.row;
    let mut p = vec![row.controller.clone(), format!("{}", row.tool)];
    if row.trajectory == 1 {
        p.push("T1".into());
    }
    if row.angle_deg != 30.0 {
        p.push(format!("{}°", row.angle_deg));
    }
    if let Some(k) = row.k_t {
        p.push(format!("K_t {k}"));
    }
    match row.controller.as_str() {
        "FO/PD" => p.push(format!("τ {}", c.tau_s)),
        "BW/PD" => p.push(format!("f_p {}", c.fp)),
        "PI/PD" => p.push(format!("KP_f {}/{} KI_f {}", c.kp_f_x, c.kp_f_z, c.ki_f)),
        "FOPI/PD" => p.push(format!(
            "KP_f {}/{} KI_f {} τ {}",
            c.kp_f_x, c.kp_f_z, c.ki_f, c.tau_s
        )),
        _ => {}
    }
    if row.kp_p != 7.5 || row.kd_p != 0.02 {
        p.push(format!("KP_p {} KD_p {}", row.kp_p, row.kd_p));
    }
    p.join(" ")
}

/// Whether simulated `s` is more than a factor of 2 from thesis `t`.
fn beyond_2x(t: Option<f64>, s: Option<f64>) -> bool {
    matches!((t, s), (Some(t), Some(s)) if t > 0.0 && !(0.5..=2.0).contains(&(s / t)))
}

fn cell(t: Option<f64>, s: Option<f64>) -> (String, bool) {
    let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.1}"));
    let off = beyond_2x(t, s);
    (
        format!("{} | {}{}", f(t), f(s), if off { "*" } else { "" }),
        off,
    )
}

/// Why a row's cell may disagree: the run's stop, a simulated loop gone unstable, a
/// position error that the arm's free-air tracking already misses (the no-bowl row
/// off by more than 2 the same way), the thesis's own numbers for the same
/// parameters elsewhere (when one of them is within a factor of 2 of the simulated
/// value, so the thesis's spread covers the miss), or the row's note.
fn reason(r: &RowResult, all: &[RowResult], metric: usize) -> String {
    if let Some(stop) = &r.stop {
        return format!("the simulated pass ended in the safe stop ({stop})");
    }
    // The thesis's rows all ran without the sensor leaving its range; a simulated one
    // that read beyond the JR3's ±100 N (x, y) went unstable (the thesis rows run on
    // past an overrange so that their numbers exist at all).
    if let Some(o) = r.overrange {
        let when = match (o.touching, r.free_air, proportional_gain_mm_per_n(&r.row)) {
            (true, Some(l), Some(g)) if l.unstable_mm_per_n.is_some_and(|u| g >= u) => format!(
                "in contact; its proportional force feedback KP_f/K_t = {g:.3} mm/N is beyond what the simulated arm holds in free air too ({}{})",
                l.describe(),
                other_servo(r, &l)
            ),
            (true, ..) => "in contact".to_string(),
            (false, Some(l), Some(g)) => format!(
                "before the pad touched the bowl: its proportional force feedback KP_f/K_t = {g:.3} mm/N fed the tool's own inertia back, where the simulated arm in free air is {}{}",
                l.describe(),
                other_servo(r, &l)
            ),
            (false, ..) => {
                "before the pad touched the bowl: the force law fed the tool's own inertia back"
                    .to_string()
            }
        };
        return format!(
            "the simulated loop went unstable: |f| reached {:.0} N, beyond the JR3's ±{:.0} N, first at {:.1} s, {when}",
            o.peak_n,
            crate::reproduce::jr3_range_n(),
            o.first_s
        );
    }
    // A position error the free-air pass already misses the same way: the joint
    // servo's gravity droop and lag, not the contact.
    let free_air = all
        .iter()
        .find(|o| o.row.tool == "none" && o.row.rmse[metric].is_some())
        .filter(|o| o.row.label() != r.row.label());
    if let (Some(o), Some(t), Some(sim)) = (free_air, r.row.rmse[metric], r.simulated[metric])
        && let (Some(ot), Some(os)) = (o.row.rmse[metric], o.simulated[metric])
        && metric < 2
        && beyond_2x(Some(ot), Some(os))
        && (sim > t) == (os > ot)
    {
        return format!(
            "the simulated arm misses this axis without any contact too ({}: {os:.1} mm against the thesis's {ot}): the joint servo's gravity droop and lag, not the contact",
            o.row.label()
        );
    }
    // The same parameters elsewhere in the thesis, where it printed another number.
    let twins: Vec<&RowResult> = all
        .iter()
        .filter(|o| {
            o.row.label() != r.row.label()
                && o.scenario.controller == r.scenario.controller
                && o.scenario.tool == r.scenario.tool
                && o.scenario.trajectory == r.scenario.trajectory
                && o.scenario.angle_deg == r.scenario.angle_deg
                && o.row.rmse[metric] != r.row.rmse[metric]
        })
        .collect();
    // Only a spread that reaches the simulated value explains the miss.
    if twins.iter().any(|o| {
        o.row.rmse[metric].is_some() && !beyond_2x(o.row.rmse[metric], r.simulated[metric])
    }) {
        let printed: Vec<String> = twins
            .iter()
            .map(|o| {
                format!(
                    "{} prints {}",
                    o.row.label(),
                    o.row.rmse[metric].map_or("—".into(), |v| format!("{v}"))
                )
            })
            .collect();
        return format!(
            "the thesis's own number is noisy: the same parameters give {} elsewhere ({})",
            r.row.rmse[metric].map_or("—".into(), |v| format!("{v}")),
            printed.join(", ")
        );
    }
    if !r.row.note.is_empty() {
        return format!("see the row's note: {}", r.row.note);
    }
    "the cell's fitted parameters do not carry to this row's regime".into()
}

/// `", measured at KP_p 7.5 and KD_p 0.02 where this row runs …"` when the row's
/// joint PD differs from the free-air ladder's, else nothing.
fn other_servo(r: &RowResult, l: &FreeAirLimit) -> String {
    let (kp, kd) = servo(&r.scenario);
    if (kp, kd) == l.servo {
        return String::new();
    }
    format!(
        ", measured at KP_p {} and KD_p {} where this row runs KP_p {kp} and KD_p {kd}",
        l.servo.0, l.servo.1
    )
}

fn tables_in_order(results: &[RowResult]) -> Vec<String> {
    let mut t: Vec<String> = Vec::new();
    for r in results {
        if !t.contains(&r.row.table) {
            t.push(r.row.table.clone());
        }
    }
    t
}

/// The per-table text (module docs).
pub fn tables_text(results: &[RowResult]) -> String {
    let mut out = String::new();
    for table in tables_in_order(results) {
        let rows: Vec<&RowResult> = results.iter().filter(|r| r.row.table == table).collect();
        let _ = writeln!(
            out,
            "\nTable {table}   (thesis | simulated; * beyond a factor of 2)"
        );
        let pw = rows
            .iter()
            .map(|r| params(r).chars().count())
            .max()
            .unwrap_or(0);
        let lw = rows
            .iter()
            .map(|r| r.row.row.chars().count())
            .max()
            .unwrap_or(0);
        let _ = writeln!(
            out,
            "  {:lw$}  {:pw$}  {:>14} {:>14} {:>14} {:>14}",
            "row", "parameters", METRICS[0], METRICS[1], METRICS[2], METRICS[3]
        );
        let mut notes = Vec::new();
        for r in &rows {
            let mut line = format!("  {:lw$}  {:pw$}", r.row.row, params(r));
            for (m, metric) in METRICS.iter().enumerate() {
                let (c, off) = cell(r.row.rmse[m], r.simulated[m]);
                let _ = write!(line, " {c:>14}");
                if off {
                    notes.push(format!(
                        "    * {} {metric}: {}",
                        r.row.row,
                        reason(r, results, m)
                    ));
                }
            }
            if let Some(s) = &r.shared_with {
                let _ = write!(line, "  (same run as {s})");
            }
            let _ = writeln!(out, "{line}");
            if let Some(f) = &r.failed {
                notes.push(format!("    ! {} not run: {f}", r.row.row));
            }
            if let Some(stop) = &r.stop {
                notes.push(format!(
                    "    ! {} ended in the safe stop: {stop}",
                    r.row.row
                ));
            }
        }
        for n in notes {
            let _ = writeln!(out, "{n}");
        }
    }
    out
}

/// The agreement lines for the fit and held-out sets, and, when measured, the free-air
/// limit of proportional force feedback beside the PI/PD rows' gains.
pub fn agreement_lines(results: &[RowResult]) -> Vec<String> {
    let fit: Vec<&RowResult> = results
        .iter()
        .filter(|r| FIT_TABLES.contains(&r.row.table.as_str()))
        .collect();
    let held: Vec<&RowResult> = results
        .iter()
        .filter(|r| !FIT_TABLES.contains(&r.row.table.as_str()))
        .collect();
    let line = |name: &str, a: Agreement| a.describe(name, "; ");
    let mut fit_line = line(
        &format!("fit set (Tables {})", FIT_TABLES.join(", ")),
        agreement(fit.iter().copied()),
    );
    // The calibration's own measure, so that a run with `--set` overrides compares
    // with the fitted values' (over the fit-set rows that were run).
    if !fit.is_empty() {
        let _ = write!(fit_line, "; loss {:.4}", crate::calibrate::loss(fit));
    }
    let mut lines = vec![
        fit_line,
        line("held-out set (every other table)", agreement(held)),
    ];
    // The PI/PD rows' gains against what the simulated arm holds before contact.
    if let Some(l) = results.iter().find_map(|r| r.free_air) {
        let gains: Vec<f64> = results
            .iter()
            .filter_map(|r| proportional_gain_mm_per_n(&r.row))
            .collect();
        let (lo, hi) = gains.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &g| {
            (lo.min(g), hi.max(g))
        });
        lines.push(format!(
            "free air, proportional force feedback KP_f/K_t: the simulated arm is {}; the thesis ran its PI/PD rows at {lo:.3}–{hi:.3} mm/N",
            l.describe()
        ));
    }
    lines
}

/// The whole reproduction as Markdown.
pub fn markdown(results: &[RowResult], findings: &[Finding], figure: Option<&str>) -> String {
    let mut out = String::from("# The thesis's experiments on the simulated cell\n\n");
    out.push_str("Each RMSE cell is `thesis | simulated`; `*` marks a factor of 2 or more.\n");
    for table in tables_in_order(results) {
        let _ = writeln!(out, "\n## Table {table}\n");
        let _ = writeln!(
            out,
            "| row | parameters | {} | assumptions |",
            METRICS.join(" | ")
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|");
        for r in results.iter().filter(|r| r.row.table == table) {
            let cells: Vec<String> = (0..4)
                .map(|m| cell(r.row.rmse[m], r.simulated[m]).0)
                .collect();
            let mut a = r.row.assumptions();
            if let Some(s) = &r.shared_with {
                a.push(format!("same run as {s}"));
            }
            if let Some(f) = &r.failed {
                a.push(format!("NOT RUN: {f}"));
            }
            if let Some(stop) = &r.stop {
                a.push(format!("SAFE STOP: {stop}"));
            }
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} |",
                r.row.row,
                params(r),
                cells.join(" | "),
                a.join("; ")
            );
        }
        for r in results.iter().filter(|r| r.row.table == table) {
            for (m, metric) in METRICS.iter().enumerate() {
                if cell(r.row.rmse[m], r.simulated[m]).1 {
                    let _ = writeln!(out, "\n- {} {metric}: {}", r.row.row, reason(r, results, m));
                }
            }
        }
    }
    out.push_str("\n## Agreement\n\n");
    for l in agreement_lines(results) {
        let _ = writeln!(out, "- {l}");
    }
    out.push_str("\n## Findings\n\n");
    for f in findings {
        let _ = writeln!(out, "- {}", f.line());
    }
    if let Some(fig) = figure {
        let _ = writeln!(out, "\n![tuned controllers]({fig})");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::Overrange;
    use crate::scenario::Scenario;

    fn result(overrange: Option<Overrange>) -> RowResult {
        let row = crate::reproduce::thesis_rows().remove(0);
        RowResult {
            simulated: row.rmse.map(|v| v.map(|x| 5.0 * x)),
            row,
            scenario: Scenario::default(),
            stop: None,
            failed: None,
            shared_with: None,
            overrange,
            free_air: None,
        }
    }

    #[test]
    fn a_run_beyond_the_sensor_range_is_named_unstable() {
        // Property: the reason for a cell off by more than 2× names the instability
        // when the run read beyond the JR3's range, and only then.
        let wild = result(Some(Overrange {
            peak_n: 181.0,
            first_s: 19.42,
            touching: false,
        }));
        let text = reason(&wild, &[], 0);
        assert!(text.contains("went unstable: |f| reached 181 N"), "{text}");
        assert!(
            text.contains("first at 19.4 s, before the pad touched"),
            "{text}"
        );
        let calm = result(None);
        assert!(!reason(&calm, &[], 0).contains("unstable"));
    }

    #[test]
    fn an_unstable_pi_row_is_set_against_the_free_air_limit() {
        // Property: a PI/PD row gone unstable before contact names its own KP_f/K_t
        // and the measured free-air limit; in contact, it names the limit only when
        // its gain is beyond it; and the agreement lines add the limit beside the PI/PD
        // rows' range of gains.
        let rows = crate::reproduce::thesis_rows();
        let pi = rows
            .iter()
            .find(|r| r.table == "5.9" && r.row == "Test 8")
            .unwrap();
        let limit = FreeAirLimit {
            stable_mm_per_n: Some(0.01),
            unstable_mm_per_n: Some(0.02),
            servo: (7.5, 0.02),
        };
        let at = |touching: bool, limit: FreeAirLimit| RowResult {
            row: pi.clone(),
            free_air: Some(limit),
            ..result(Some(Overrange {
                peak_n: 249.0,
                first_s: 27.3,
                touching,
            }))
        };
        let before = reason(&at(false, limit), &[], 2);
        assert!(
            before.contains("KP_f/K_t = 0.150 mm/N")
                && before.ends_with("stable up to 0.01 mm/N, unstable from 0.02 mm/N"),
            "{before}"
        );
        // A row on other servo gains (Table D.2 Test 3, KP_p 12.5) is told the limit
        // was measured on the ladder's.
        let d2 = rows
            .iter()
            .find(|r| r.table == "D.2" && r.row == "Test 3")
            .unwrap();
        let other = RowResult {
            row: d2.clone(),
            scenario: d2.scenario(&Scenario::default()),
            ..at(false, limit)
        };
        let text = reason(&other, &[], 2);
        assert!(
            text.ends_with(
                ", measured at KP_p 7.5 and KD_p 0.02 where this row runs KP_p 12.5 and KD_p 0"
            ),
            "{text}"
        );
        assert!(reason(&at(true, limit), &[], 2).contains("beyond what the simulated arm holds"));
        let generous = FreeAirLimit {
            stable_mm_per_n: Some(0.2),
            unstable_mm_per_n: Some(0.5),
            ..limit
        };
        assert!(reason(&at(true, generous), &[], 2).ends_with("in contact"));
        let lines = agreement_lines(&[at(false, limit)]);
        assert!(
            lines[2].contains("unstable from 0.02 mm/N")
                && lines[2].ends_with("PI/PD rows at 0.150–0.150 mm/N"),
            "{lines:?}"
        );
    }

    #[test]
    fn a_position_miss_the_free_air_row_shares_is_laid_on_the_servo() {
        // Property: a position cell off by more than 2× is explained by the free-air
        // (no-bowl) row only when that row misses the same axis the same way, and
        // the thesis's spread only when another printing of the same parameters is
        // within 2× of the simulated value.
        let rows = crate::reproduce::thesis_rows();
        let with = |row: &crate::reproduce::ThesisRow, k: f64| RowResult {
            simulated: row.rmse.map(|v| v.map(|x| k * x)),
            row: row.clone(),
            scenario: row.scenario(&Scenario::default()),
            stop: None,
            failed: None,
            shared_with: None,
            overrange: None,
            free_air: None,
        };
        let no_bowl = rows.iter().find(|r| r.tool == "none").unwrap();
        let best = rows.iter().find(|r| r.table == "5.6").unwrap();
        let miss = with(best, 3.0);
        let high_free_air = [with(no_bowl, 3.0), miss.clone()];
        assert!(reason(&miss, &high_free_air, 1).contains("without any contact too"));
        // Free air low while the cell is high: not the servo.
        let low_free_air = [with(no_bowl, 0.3), miss.clone()];
        assert!(!reason(&miss, &low_free_air, 1).contains("without any contact"));
        // Table 5.1 Test 2 prints E_p^x 5.2 for Table 5.6's parameters (1.7): a
        // simulated 5.1 is covered by that spread, a simulated 20 is not.
        let test2 = rows
            .iter()
            .find(|r| r.table == "5.1" && r.row == "Test 2")
            .unwrap();
        let spread = [with(test2, 1.0), with(best, 3.0)];
        assert!(reason(&spread[1], &spread, 0).contains("noisy"));
        let far = [with(test2, 1.0), with(best, 12.0)];
        assert!(!reason(&far[1], &far, 0).contains("noisy"));
    }
}
