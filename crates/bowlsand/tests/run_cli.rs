//! The `bowlsand run` and `bowlsand scenario show` contract: exit codes, messages,
//! files written.

use std::process::Command;

fn bowlsand(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bowlsand"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn scenario_show_prints_a_file_that_runs_with_overrides() {
    // Protects the round trip through the command line: `scenario show` prints a
    // complete scenario; `run FILE --set …` reads it, applies the overrides, prints
    // the RMSE table and the stop reason, writes the files and exits 1 (safe stop).
    let (code, toml, _) = bowlsand(&["scenario", "show"]);
    assert_eq!(code, 0);
    assert!(
        toml.contains("[controller]") && toml.contains("tau_s = 2.45"),
        "{toml}"
    );
    let dir = std::env::temp_dir().join(format!("bowlsand-run-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(&file, &toml).unwrap();
    let out = dir.join("out");
    let (code, stdout, stderr) = bowlsand(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "fault.kind=frozen",
        "--set",
        "fault.at_s=0.5",
        "--mcap",
    ]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("E_f^z (N)") && stdout.contains("SAFE STOP"),
        "{stdout}"
    );
    assert!(stdout.contains("× real time"), "{stdout}");
    for f in [
        "run.csv",
        "scenario.toml",
        "report.md",
        "force.png",
        "force.svg",
        "run.mcap",
    ] {
        assert!(out.join(f).is_file(), "{f} missing: {stdout}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenarios_exit_2_naming_the_key() {
    // Protects the error contract: an unknown key and an out-of-range override are
    // refused with the key, where it was, and the allowed range; exit code 2.
    let dir = std::env::temp_dir().join(format!("bowlsand-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[controller]\ntau_s = 2.0\ngain = 1\n").unwrap();
    let (code, _, stderr) = bowlsand(&["run", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("controller.gain") && stderr.contains("line 3"),
        "{stderr}"
    );
    let (code, _, stderr) = bowlsand(&["run", "--set", "controller.k_t=0"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("controller.k_t") && stderr.contains("from 0.001 to 100 N/mm"),
        "{stderr}"
    );
    let (code, _, stderr) = bowlsand(&["scenario", "show", "nope"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no built-in scenario `nope`"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_prints_thesis_beside_simulated_and_checks_the_findings() {
    // Protects the reproduction's contract on a reduced set of tables (5.1, 5.7 and
    // 5.8: eight runs): each cell reads `thesis | simulated`; the findings these
    // tables decide hold on the fitted cell — 1 (the K_t weighting, and K_t = 0.125
    // unstable), 7 (repeated trials agree) and 8a (f_p = 63 the worst Butterworth) —
    // the others say they were not run, and the report is written.
    let dir = std::env::temp_dir().join(format!("bowlsand-repro-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, stdout, stderr) = bowlsand(&[
        "reproduce",
        "--tables",
        "5.1,5.7,5.8",
        "--jobs",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(code == 0 || code == 1, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("Table 5.7") && stdout.contains("1.7 | "),
        "{stdout}"
    );
    for finding in ["1", "7", "8a"] {
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(&format!("held: {finding} "))),
            "finding {finding}:\n{stdout}"
        );
    }
    assert!(
        stdout.lines().any(|l| l.starts_with("not run: 2 ")),
        "{stdout}"
    );
    // The fit-set line's loss is the mean squared log ratio of Table 5.1's printed
    // `thesis | simulated` cells (to their one-decimal rounding).
    let printed_loss: f64 = stdout
        .lines()
        .find(|l| l.starts_with("fit set"))
        .and_then(|l| l.rsplit("; loss ").next())
        .and_then(|x| x.trim().parse().ok())
        .unwrap_or_else(|| panic!("no fit-set loss:\n{stdout}"));
    let table: Vec<&str> = stdout
        .lines()
        .skip_while(|l| !l.contains("Table 5.1"))
        .skip(1)
        .take_while(|l| !l.contains("Table 5."))
        .collect();
    let number = |t: &str| t.trim_end_matches('*').parse::<f64>().ok();
    let mut logs = Vec::new();
    for l in &table {
        let t: Vec<&str> = l.split_whitespace().collect();
        for w in t.windows(3).filter(|w| w[1] == "|") {
            if let (Some(a), Some(b)) = (number(w[0]), number(w[2])) {
                logs.push((b / a).ln().powi(2));
            }
        }
    }
    assert_eq!(logs.len(), 12, "{table:?}");
    let from_cells = logs.iter().sum::<f64>() / logs.len() as f64;
    assert!(
        (from_cells - printed_loss).abs() < 0.05,
        "loss {printed_loss} vs {from_cells} from the cells"
    );
    assert!(dir.join("reproduction.md").is_file());
    let (code, _, stderr) = bowlsand(&["reproduce", "--tables", "9.9"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no Table 9.9"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Property: a reader that went away (`bowlsand plan | head`) costs no result: with
/// stdout a pipe whose reading end is already closed, `plan` still writes its CSV and
/// exits 0, without a panic (std's `println!` panicked there, before the file).
#[test]
fn a_closed_stdout_loses_no_result() {
    let dir = std::env::temp_dir().join(format!("bowlsand-closed-stdout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("plan.csv");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_bowlsand"))
        .args(["plan", "--out", csv.to_str().unwrap()])
        .stdout(writer)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 27_502);
    std::fs::remove_dir_all(&dir).unwrap();
}
