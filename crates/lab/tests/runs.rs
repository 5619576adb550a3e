//! Closed-loop runs of the lab on the simulated cell: the default pass, determinism
//! through the scenario file, and the safe stop on injected sensor faults with the
//! log complete on disk.

use lab::Scenario;
use lab::log::csv_header;
use lab::outputs::{Outputs, run_into};
use lab::scenario::FaultKind;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("bowlsand-lab-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn the_default_pass_holds_contact_and_the_sensor_reads_the_true_force() {
    // Protects issue 6's acceptance: the default scenario completes with the sander
    // in contact for ≥ 90 % of the planned window; and the whole sensor chain (JR3
    // mechanics, calibration, frames, weight compensation) reads the force the
    // simulator applies: over the contact window the mean of f matches the mean of
    // the true contact force within 0.3 N per axis.
    let s = Scenario::default();
    let r = lab::run(&s, None, &mut |_| {}).unwrap();
    eprint!("{}", lab::report::rmse_table(&s, &r.metrics));
    assert!(r.stop.is_none(), "{:?}", r.stop);
    let m = &r.metrics;
    assert!(
        m.planned_contact_held >= 0.9,
        "held {}",
        m.planned_contact_held
    );
    let inside: Vec<_> = r.log.iter().filter(|x| x.expected_contact).collect();
    let n = inside.len() as f64;
    for axis in 0..3 {
        let f: f64 = inside.iter().map(|x| x.f[axis]).sum::<f64>() / n;
        let t: f64 = inside.iter().map(|x| x.true_f[axis]).sum::<f64>() / n;
        assert!((f - t).abs() < 0.3, "axis {axis}: f {f} vs true {t}");
    }
    let rmse = m.thesis_window.unwrap();
    assert!(rmse.force_n.iter().all(|v| v.is_finite() && *v > 0.0));
}

fn faulted(kind: FaultKind) -> Scenario {
    Scenario {
        fault: kind,
        fault_at_s: 1.0,
        ..Scenario::default()
    }
}

#[test]
fn every_sensor_fault_ends_in_the_safe_stop_with_the_log_complete_on_disk() {
    // Protects the supervisor end to end: NaN, a frozen reading and a 300 N spike
    // each stop the pass with their own reason soon after the fault, and the CSV on
    // disk holds every sample that was run, up to the last, with the stop recorded.
    for (kind, reason) in [
        (FaultKind::Nan, "non-finite reading"),
        (FaultKind::Frozen, "force sensor frozen"),
        (FaultKind::Spike, "beyond its range"),
    ] {
        let dir = tmp(kind.name());
        let w = run_into(
            &faulted(kind),
            &dir,
            Outputs {
                plots: false,
                mcap: kind == FaultKind::Spike,
            },
            &mut |_| {},
        )
        .unwrap();
        let stop = w.record.stop.expect("the fault must stop the pass");
        assert!(
            stop.reason.to_string().contains(reason),
            "{kind:?}: {}",
            stop.reason
        );
        assert!(
            (1.0..1.1).contains(&stop.time_s),
            "{kind:?} stopped at {}",
            stop.time_s
        );
        let text = std::fs::read_to_string(dir.join("run.csv")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], csv_header());
        assert_eq!(lines.len() - 1, w.record.log.len(), "{kind:?}");
        assert!(
            lines.last().unwrap().contains(",done,"),
            "{kind:?}: {}",
            lines.last().unwrap()
        );
        assert!(text.lines().any(|l| l.contains(",hold,")));
        if kind == FaultKind::Spike {
            // The MCAP file starts and ends with the format's magic.
            let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
            assert!(bytes.starts_with(b"\x89MCAP0\r\n") && bytes.ends_with(b"\x89MCAP0\r\n"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_shown_scenario_reads_back_to_the_same_run() {
    // Protects the scenario round trip and determinism: `scenario show` → parse →
    // run gives bit-for-bit the same log as the scenario itself (a short run that the
    // frozen-sensor stop ends at 1 s), and a different noise seed does not.
    let s = faulted(FaultKind::Frozen);
    let back = Scenario::from_toml_str(&s.to_toml()).unwrap();
    assert_eq!(back, s);
    let a = lab::run(&s, None, &mut |_| {}).unwrap();
    let b = lab::run(&back, None, &mut |_| {}).unwrap();
    assert_eq!(a.log, b.log);
    let mut other = s.clone();
    other.sim_seed = 2;
    let c = lab::run(&other, None, &mut |_| {}).unwrap();
    assert_ne!(a.log, c.log);
}

#[test]
fn a_bad_scenario_is_refused_before_anything_runs() {
    // Protects the boundary: a control period that is not a whole number of physics
    // steps, a derivative filter at the control rate's Nyquist frequency and a flat
    // wider than the rim are refused with the keys named.
    let refused = |overrides: &[&str]| {
        let mut s = Scenario::default();
        s.apply_overrides(overrides).unwrap();
        lab::run(&s, None, &mut |_| {}).unwrap_err().to_string()
    };
    let e = refused(&["sim.physics_step_s=0.0003"]);
    assert!(
        e.contains("controller.period_s") && e.contains("sim.physics_step_s"),
        "{e}"
    );
    let e = refused(&["controller.kd_filter_hz=250"]);
    assert!(
        e.contains("controller.kd_filter_hz = 250") && e.contains("= 250 Hz"),
        "{e}"
    );
    let e = refused(&["bowl.flat_diameter_mm=400"]);
    assert!(e.contains("flat"), "{e}");
}

/// The force RMSEs (x, y, z, N) of `s` over the thesis's window.
fn force_rmse(s: &Scenario) -> [f64; 3] {
    let m = lab::run(s, None, &mut |_| {}).unwrap().metrics;
    m.thesis_window.unwrap().force_n
}

/// Asserts that the x and z force RMSEs of `b` are within `bound` (relative) of `a`'s.
fn assert_close(what: &str, a: [f64; 3], b: [f64; 3], bound: f64) {
    for axis in [0, 2] {
        let rel = (a[axis] - b[axis]).abs() / b[axis];
        eprintln!(
            "{what}, axis {axis}: {} vs {} N ({:.2} %)",
            a[axis],
            b[axis],
            100.0 * rel
        );
        assert!(rel < bound, "{what}, axis {axis}: {rel}");
    }
}

#[test]
fn halving_the_scenario_physics_step_changes_the_force_rmse_by_under_2_percent() {
    // Protects the choice of the scenarios' 0.5 ms step (issue 4's criterion): the
    // default run's force RMSEs at h and h/2 agree within 2 %.
    let s = Scenario::default();
    let mut half = s.clone();
    half.physics_step_s = s.physics_step_s / 2.0;
    assert_close("h vs h/2", force_rmse(&s), force_rmse(&half), 0.02);
}

#[test]
fn the_pad_sampling_is_converged_at_the_run_level() {
    // Protects the default pad (4 rings, 32 cells) as resolved enough: the default run
    // sampled by 72 cells (6 rings) reads force RMSEs within 2 % of the default's
    // (measured 0.8 % and 0.9 %), and `sim.pad_rings = 3` (18 cells) as a speed setting
    // within 5 % (measured 1.5 % and 1.1 %).
    let s = Scenario::default();
    let default = force_rmse(&s);
    let (mut fine, mut coarse) = (s.clone(), s.clone());
    (fine.pad_rings, coarse.pad_rings) = (6, 3);
    assert_close("72 vs 32 cells", force_rmse(&fine), default, 0.02);
    assert_close("18 vs 32 cells", force_rmse(&coarse), default, 0.05);
}
