//! The run's report: the metrics in the layout of the thesis's tables (setpoints,
//! position controller, force law, impedance, then the four RMSEs E_p^x E_p^z E_f^x
//! E_f^z), as aligned text for the terminal and as Markdown for the run directory.
//! E_p is the position controller's error `e_p = p_o − p` (Eq. 3.6c), which the
//! thesis's nomenclature calls its tables' position error; the deviation from the
//! plan, `S_p − p`, follows in two more columns.

use std::fmt::Write as _;

use crate::metrics::{Metrics, Rmse, THESIS_WINDOW_S};
use crate::runner::RunRecord;
use crate::scenario::{LawKind, Scenario};

/// The force law's columns: header and values, as the thesis prints them.
fn law_columns(s: &Scenario) -> (Vec<&'static str>, Vec<String>) {
    let c = &s.controller;
    match c.law {
        LawKind::Fo => (vec!["τ (s)"], vec![format!("{}", c.tau_s)]),
        LawKind::Bw => (vec!["f_p"], vec![format!("{}", c.fp)]),
        LawKind::Pi => (
            vec!["KP_f^x", "KP_f^z", "KI_f"],
            vec![
                format!("{}", c.kp_f_x),
                format!("{}", c.kp_f_z),
                format!("{}", c.ki_f),
            ],
        ),
        LawKind::Fopi => (
            vec!["KP_f^x", "KP_f^z", "KI_f", "τ (s)"],
            vec![
                format!("{}", c.kp_f_x),
                format!("{}", c.kp_f_z),
                format!("{}", c.ki_f),
                format!("{}", c.tau_s),
            ],
        ),
    }
}

/// Header and value cells of the thesis-layout row for one RMSE window.
fn row_cells(s: &Scenario, rmse: Option<&Rmse>) -> (Vec<String>, Vec<String>) {
    let (law_h, law_v) = law_columns(s);
    let mut header: Vec<String> = ["S_f^x", "S_f^y", "S_f^z", "KP_p", "KD_p"]
        .iter()
        .map(|h| h.to_string())
        .collect();
    header.extend(law_h.iter().map(|h| h.to_string()));
    header.extend(
        [
            "K_t",
            "E_p^x (mm)",
            "E_p^z (mm)",
            "E_f^x (N)",
            "E_f^z (N)",
            "S_p−p x",
            "S_p−p z",
        ]
        .iter()
        .map(|h| h.to_string()),
    );
    let sf = crate::setup::setpoint_of(s).world();
    let mut values = vec![
        format!("{:+}", sf[0]),
        format!("{}", sf[1]),
        format!("{:+}", sf[2]),
        format!("{}", s.controller.kp_p),
        format!("{}", s.controller.kd_p),
    ];
    values.extend(law_v);
    values.push(format!("{}", s.controller.k_t));
    match rmse {
        Some(r) => values.extend([
            format!("{:.2}", r.servo_mm[0]),
            format!("{:.2}", r.servo_mm[2]),
            format!("{:.2}", r.force_n[0]),
            format!("{:.2}", r.force_n[2]),
            format!("{:.2}", r.position_mm[0]),
            format!("{:.2}", r.position_mm[2]),
        ]),
        None => values.extend(std::iter::repeat_n("—".to_string(), 6)),
    }
    (header, values)
}

fn window_label(name: &str, r: Option<&Rmse>) -> String {
    match r {
        Some(r) => format!(
            "{name} {:.2}–{:.2} s, n = {}",
            r.window_s.0, r.window_s.1, r.samples
        ),
        None => format!("{name}: none"),
    }
}

/// The RMSE table as aligned text: one header, a row for the thesis's window and
/// one for the detected contact window.
pub fn rmse_table(s: &Scenario, m: &Metrics) -> String {
    let (header, fixed) = row_cells(s, m.thesis_window.as_ref());
    let (_, detected) = row_cells(s, m.contact_window.as_ref());
    let labels = [
        window_label(
            &format!(
                "thesis window {}–{} s",
                THESIS_WINDOW_S.0, THESIS_WINDOW_S.1
            ),
            m.thesis_window.as_ref(),
        ),
        window_label("detected contact", m.contact_window.as_ref()),
    ];
    let widths: Vec<usize> = (0..header.len())
        .map(|i| {
            header[i]
                .chars()
                .count()
                .max(fixed[i].chars().count())
                .max(detected[i].chars().count())
        })
        .collect();
    let line = |cells: &[String]| {
        let mut l = String::new();
        for (c, w) in cells.iter().zip(&widths) {
            let pad = w.saturating_sub(c.chars().count());
            let _ = write!(l, "{}{}  ", " ".repeat(pad), c);
        }
        l.trim_end().to_string()
    };
    let mut out = String::new();
    let _ = writeln!(out, "{}", line(&header));
    let _ = writeln!(out, "{}   ← {}", line(&fixed), labels[0]);
    let _ = writeln!(out, "{}   ← {}", line(&detected), labels[1]);
    out
}

/// The lines after the table: contact, peak force, removal, stop reason.
pub fn summary_lines(r: &RunRecord) -> Vec<String> {
    let m = &r.metrics;
    let mut lines = vec![
        format!(
            "contact: {:.1} s in contact; {:.1} % of the planned {:.1} s window held; {} contact loss(es); peak |f| {:.1} N at {:.2} s",
            m.time_in_contact_s,
            100.0 * m.planned_contact_held,
            m.planned_contact_s,
            m.contact_losses,
            m.peak_force.0,
            m.peak_force.1
        ),
        format!(
            "sensor zero at ready: ({:.2}, {:.2}, {:.2}) N ({})",
            r.tare_force_n.x,
            r.tare_force_n.y,
            r.tare_force_n.z,
            r.scenario.controller.compensation.name()
        ),
    ];
    if let Some(st) = &m.removal {
        lines.push(format!(
            "sanding map: {:.1} % of the inside sanded; removal mean {:.2} µm, spread (s.d.) {:.2} µm, max {:.2} µm",
            100.0 * st.coverage,
            1e3 * st.mean_depth,
            1e3 * st.depth_std_dev,
            1e3 * st.max_depth
        ));
    }
    if let Some((t, slip)) = r.events.chuck_slip {
        lines.push(format!(
            "chuck: the bowl slipped at {t:.3} s ({:?}: load {:.1} over capacity {:.1})",
            slip.mode, slip.load, slip.capacity
        ));
    }
    match &r.stop {
        Some(s) => lines.push(format!("SAFE STOP at {:.3} s: {}", s.time_s, s.reason)),
        None => lines.push("pass completed".into()),
    }
    lines
}

/// The whole report as Markdown, with the files of the run listed.
pub fn markdown(r: &RunRecord, files: &[String]) -> String {
    let s = &r.scenario;
    let m = &r.metrics;
    let mut out = String::new();
    let _ = writeln!(out, "# Run `{}`\n\n{}\n", s.name, s.description);
    let _ = writeln!(
        out,
        "{} law, trajectory {}, {}°, tool {}, true bowl {} (seed {}), noise seed {}.\n",
        s.controller.law.name(),
        crate::scenario::trajectory_name(&s.trajectory),
        s.angle_deg,
        s.tool.name(),
        s.true_bowl.name(),
        s.true_bowl_seed,
        s.sim_seed
    );
    let (header, _) = row_cells(s, None);
    let _ = writeln!(out, "| window | {} |", header.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(header.len()));
    for (name, w) in [
        ("thesis 24–46 s", m.thesis_window.as_ref()),
        ("detected contact", m.contact_window.as_ref()),
    ] {
        let (_, v) = row_cells(s, w);
        let _ = writeln!(out, "| {} | {} |", window_label(name, w), v.join(" | "));
    }
    out.push('\n');
    for l in summary_lines(r) {
        let _ = writeln!(out, "- {l}");
    }
    let _ = writeln!(
        out,
        "- simulated {:.1} s in {:.2} s wall ({:.0}× real time)",
        r.sim_time_s,
        r.wall_s,
        r.real_time_factor()
    );
    if !files.is_empty() {
        let _ = writeln!(out, "\n## Files\n");
        for f in files {
            if f.ends_with(".png") {
                let _ = writeln!(out, "![{f}]({f})\n");
            } else {
                let _ = writeln!(out, "- [{f}]({f})");
            }
        }
    }
    out
}
