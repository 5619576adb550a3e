//! `bowlsand sensor calibrate` on the thesis's own Table 3.2 readings.

use std::process::Command;

#[test]
fn table_3_2_gives_equation_3_2_on_the_command_line() {
    // Protects the calibration command end to end: Fz = 0.432·Fa + 0.038, r = 0.999.
    let csv = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/thesis_table_3_2.csv"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_bowlsand"))
        .args(["sensor", "calibrate", csv])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("Fz = 0.432·Fa + 0.038"), "{out}");
    assert!(out.contains("0.999"), "{out}");
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    // Protects the boundary: a bad path exits non-zero with a message naming it.
    let o = Command::new(env!("CARGO_BIN_EXE_bowlsand"))
        .args(["sensor", "calibrate", "/nonexistent/weights.csv"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(
        String::from_utf8(o.stderr)
            .unwrap()
            .contains("/nonexistent/weights.csv")
    );
}
