//! The `bowlsand kin` commands as a user runs them: outputs, batch mode, JSON,
//! exit codes and the `error: KIND: message` answers to bad input.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn bowlsand(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_bowlsand"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bowlsand runs");
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(input);
    child.wait_with_output().unwrap()
}

fn text(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn values(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect()
}

#[test]
fn fk_of_the_ready_position_prints_the_design_pose() {
    // Protects the README's first command and the shortest round-trip printing.
    let o = bowlsand(
        &["kin", "fk", "0", "0", "-1.5707963267948966", "0", "0", "0"],
        None,
    );
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(text(&o), "406.4 0 635 0 0 0\n");
    let o = bowlsand(
        &["kin", "fk", "--deg", "0", "0", "-90", "0", "0", "0"],
        None,
    );
    assert_eq!(text(&o), "406.4 0 635 0 0 0\n");
}

#[test]
fn ik_round_trips_fk_through_the_command_line() {
    // Protects fk → ik on the CLI: the printed joints give back the printed pose.
    let q = ["0.3", "0.4", "-1", "0.5", "0.7", "-0.3"];
    let mut args = vec!["kin", "fk"];
    args.extend(q);
    let pose = text(&bowlsand(&args, None));
    let pose: Vec<String> = pose.split_whitespace().map(String::from).collect();
    let mut args = vec!["kin", "ik", "--from", "0.3,0.4,-1,0.5,0.7,-0.3"];
    args.extend(pose.iter().map(String::as_str));
    let o = bowlsand(&args, None);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let out = text(&o);
    let got = values(&out);
    for (g, want) in got.iter().zip(q.iter().map(|s| s.parse::<f64>().unwrap())) {
        assert!((g - want).abs() < 1e-9, "{out}");
    }
}

#[test]
fn ik_all_lists_eight_labelled_solutions() {
    // Protects `--all`: eight lines in the order FUN … BDF, each with its limit status.
    let o = bowlsand(
        &["kin", "ik", "406.4", "0", "635", "0", "0", "0", "--all"],
        None,
    );
    let out = text(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 8);
    let labels: Vec<&str> = lines.iter().map(|l| l.split(' ').next().unwrap()).collect();
    assert_eq!(
        labels,
        ["FUN", "FUF", "FDN", "FDF", "BUN", "BUF", "BDN", "BDF"]
    );
    assert!(lines[0].ends_with(" within-limits"));
    assert!(lines[4].ends_with(" out-of-limits"), "{}", lines[4]);
}

#[test]
fn single_failures_go_to_stderr_with_exit_two() {
    // Protects the one-shot error contract: typed message on stderr, exit status 2.
    let cases: [(&[&str], &str); 6] = [
        (
            &["kin", "ik", "2000", "0", "0", "0", "0", "0"],
            "error: out-of-reach: wrist centre is",
        ),
        (
            &[
                "kin", "ik", "406.4", "0", "635", "0", "0", "0", "--stance", "B**",
            ],
            "error: joint-limits: no solution within joint limits for stance B**",
        ),
        (
            &["kin", "ik", "400", "0", "600", "0", "nan", "0"],
            "error: invalid-input: PITCH is NaN",
        ),
        (
            &["kin", "fk", "0", "0", "inf", "0", "0", "0"],
            "error: invalid-input: J3 is inf",
        ),
        (
            &["kin", "fk", "1", "2", "3"],
            "error: invalid-input: expected 6 numbers",
        ),
        (
            &["kin", "joints", "1", "2", "3", "4", "5", "x"],
            "error: invalid-input: M6 is `x`",
        ),
    ];
    for (args, message) in cases {
        let o = bowlsand(args, None);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(err(&o).starts_with(message), "{args:?}: {}", err(&o));
        assert!(text(&o).is_empty());
    }
}

#[test]
fn batch_answers_every_line_in_order() {
    // Protects `--batch`: one output line per input line, failures in place, exit 0.
    let input = "FUN 406.4 0 635 0 0 0\n\
                 *** 2000 0 0 0 0 0\n\
                 bad 1 2 3 4 5 6\n\
                 *** 1 2 3\n\
                 \n\
                 *** 406.4 0 635 0 0 0 0 0 -1.5707963267948966 0 0.1 0\n";
    let o = bowlsand(&["kin", "ik", "--batch"], Some(input));
    assert_eq!(o.status.code(), Some(0));
    let out = text(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 6, "{out}");
    assert_eq!(lines[0], "FUN 0 0 -1.5707963267948966 0 0 0");
    assert!(lines[1].starts_with("error: out-of-reach: "));
    assert!(lines[2].starts_with("error: invalid-input: stance `bad`"));
    assert!(lines[3].starts_with("error: invalid-input: expected a stance, 6 pose numbers"));
    assert_eq!(lines[4], "error: invalid-input: empty line");
    assert!(lines[5].starts_with("FUN "));

    let o = bowlsand(
        &["kin", "fk", "--batch"],
        Some("0 0 -1.5707963267948966 0 0 0\nnan 0 0 0 0 0\n"),
    );
    assert_eq!(
        text(&o),
        "406.4 0 635 0 0 0\nerror: invalid-input: J1 is NaN, which is not a finite number\n"
    );
    let o = bowlsand(
        &["kin", "motor", "--batch"],
        Some("1 0 0 0 0 0\n0 1 0 0 0 0\n"),
    );
    assert_eq!(text(&o), "15915 0 0 0 0 0\n0 15915 159 0 0 0\n");
    let o = bowlsand(&["kin", "joints", "--batch"], Some("15915 0 0 0 0 0\n"));
    assert!(text(&o).starts_with("0.9999689416376311 0 "));
}

#[test]
fn json_gives_the_same_results() {
    // Protects `--json`: the same numbers, one JSON value per answer, errors as objects.
    let o = bowlsand(
        &["kin", "ik", "406.4", "0", "635", "0", "0", "0", "--json"],
        None,
    );
    assert_eq!(
        text(&o).trim(),
        r#"{"joints":[0.0,0.0,-1.5707963267948966,0.0,0.0,0.0],"label":"FUN"}"#
    );
    let o = bowlsand(
        &["kin", "ik", "--batch", "--json", "--all"],
        Some("*** 406.4 0 635 0 0 0\n*** 9000 0 0 0 0 0\n"),
    );
    let out = text(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2);
    assert!(lines[0].starts_with(r#"[{"joints""#) && lines[0].contains(r#""within_limits":true"#));
    assert!(
        lines[1].starts_with(r#"{"error":{"kind":"out-of-reach""#),
        "{}",
        lines[1]
    );
    let o = bowlsand(
        &[
            "kin",
            "fk",
            "--json",
            "0",
            "0",
            "-1.5707963267948966",
            "0",
            "0",
            "0",
        ],
        None,
    );
    assert_eq!(
        text(&o).trim(),
        r#"{"pitch":0.0,"roll":0.0,"x":406.4,"y":0.0,"yaw":0.0,"z":635.0}"#
    );
}

#[test]
fn other_arms_come_from_robot_files() {
    // Protects `--robot`: the UR5e file drives fk and the numeric ik; a bad file names its line.
    let ur5e = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/ur5e.toml");
    let o = bowlsand(
        &["kin", "fk", "--robot", ur5e, "0", "0", "0", "0", "0", "0"],
        None,
    );
    assert_eq!(text(&o), "-817.2 -232.9 62.8 0 0 1.5707963267948963\n");
    let q = "0.4,-1.1,1.3,-0.9,1.2,0.3";
    let pose = text(&bowlsand(
        &[
            "kin", "fk", "--robot", ur5e, "0.4", "-1.1", "1.3", "-0.9", "1.2", "0.3",
        ],
        None,
    ));
    let mut args = vec![
        "kin",
        "ik",
        "--robot",
        ur5e,
        "--from",
        "0.5,-1,1.2,-1,1.1,0.4",
    ];
    args.extend(pose.split_whitespace());
    let o = bowlsand(&args, None);
    let got = values(&text(&o));
    for (g, want) in got
        .iter()
        .zip(q.split(',').map(|s| s.parse::<f64>().unwrap()))
    {
        assert!((g - want).abs() < 1e-7, "{}", text(&o));
    }
    let dir = std::env::temp_dir().join(format!("bowlsand-kin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[[joint]]\nnam = \"waist\"\n").unwrap();
    let o = bowlsand(
        &[
            "kin",
            "fk",
            "--robot",
            bad.to_str().unwrap(),
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
        ],
        None,
    );
    assert_ne!(o.status.code(), Some(0));
    assert!(
        err(&o).contains("line 3: unknown field `nam`"),
        "{}",
        err(&o)
    );
}
