//! The thesis's findings (issue 7), checked on a reproduction: each is `held` or
//! `not held` on the simulated numbers, printed with the numbers it rests on.
//! "Position RMSE" and "force RMSE" of a row are the means of its x and z values
//! unless a finding names an axis.

use crate::reproduce::RowResult;

/// One checked finding.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// "1" … "7", "8a", "8b", "8c".
    pub id: &'static str,
    /// What the thesis found.
    pub text: &'static str,
    /// Whether the simulated numbers show it; `None` when its rows were not run.
    pub held: Option<bool>,
    /// The simulated numbers it rests on.
    pub numbers: String,
}

impl Finding {
    /// `held: 1 — …` / `not held: 1 — …` / `not run: 1 — …`.
    pub fn line(&self) -> String {
        let head = match self.held {
            Some(true) => "held",
            Some(false) => "not held",
            None => "not run",
        };
        format!("{head}: {} — {} ({})", self.id, self.text, self.numbers)
    }
}

/// The simulated cells of a row: E_p^x, E_p^z, E_f^x, E_f^z.
fn sim(results: &[RowResult], table: &str, row: &str) -> Option<[f64; 4]> {
    let r = results
        .iter()
        .find(|r| r.row.table == table && r.row.row == row)?;
    let s = r.simulated;
    Some([s[0]?, s[1]?, s[2]?, s[3]?])
}

fn pos(c: &[f64; 4]) -> f64 {
    0.5 * (c[0] + c[1])
}

fn force(c: &[f64; 4]) -> f64 {
    0.5 * (c[2] + c[3])
}

fn fmt4(c: &[f64; 4]) -> String {
    format!("{:.1}/{:.1} mm, {:.1}/{:.1} N", c[0], c[1], c[2], c[3])
}

/// Checks the findings of issue 7 on `results`.
pub fn check(results: &[RowResult]) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut push = |id, text, v: Option<(bool, String)>| {
        out.push(match v {
            Some((held, numbers)) => Finding {
                id,
                text,
                held: Some(held),
                numbers,
            },
            None => Finding {
                id,
                text,
                held: None,
                numbers: "rows missing".into(),
            },
        })
    };
    let s = |t: &str, r: &str| sim(results, t, r);

    push(
        "1",
        "K_t = 2 gives lower position and higher force RMSE than K_t = 0.25; K_t = 0.125 is worse on both than 0.25 (Table 5.1)",
        (|| {
            let (a, b, c) = (
                s("5.1", "Test 1")?,
                s("5.1", "Test 2")?,
                s("5.1", "Test 3")?,
            );
            let held = pos(&a) < pos(&b)
                && force(&a) > force(&b)
                && pos(&c) > pos(&b)
                && force(&c) > force(&b);
            Some((
                held,
                format!(
                    "K_t 2: {}; 0.25: {}; 0.125: {}",
                    fmt4(&a),
                    fmt4(&b),
                    fmt4(&c)
                ),
            ))
        })(),
    );
    push(
        "2",
        "30° gives lower force RMSE than 45° on both axes (Table 5.2)",
        (|| {
            let (d45, d30) = (s("5.2", "Test 4")?, s("5.2", "Test 5")?);
            Some((
                d30[2] < d45[2] && d30[3] < d45[3],
                format!("30°: {}; 45°: {}", fmt4(&d30), fmt4(&d45)),
            ))
        })(),
    );
    push(
        "3",
        "Trajectory 2 beats Trajectory 1 on all four RMSEs, and Trajectory 1's x-force RMSE is its worst number (Table 5.3)",
        (|| {
            let (t1, t2) = (s("5.3", "Test 6")?, s("5.3", "Test 7")?);
            let beats = (0..4).all(|i| t2[i] < t1[i]);
            let worst = t1[2] >= t1[0] && t1[2] >= t1[1] && t1[2] >= t1[3];
            Some((
                beats && worst,
                format!("T1: {}; T2: {}", fmt4(&t1), fmt4(&t2)),
            ))
        })(),
    );
    push(
        "4",
        "position RMSE rises from no bowl to BTU to sander, on both axes (Table 5.4)",
        (|| {
            let r = |row: &str| {
                results
                    .iter()
                    .find(|x| x.row.table == "5.4" && x.row.row == row)
                    .and_then(|x| Some([x.simulated[0]?, x.simulated[1]?]))
            };
            let (n, b, d) = (
                r("Without contact (no bowl)")?,
                r("With contact and BTU")?,
                r("With contact and sander")?,
            );
            Some((
                (0..2).all(|i| n[i] < b[i] && b[i] < d[i]),
                format!(
                    "no bowl {:.1}/{:.1}, BTU {:.1}/{:.1}, sander {:.1}/{:.1} mm",
                    n[0], n[1], b[0], b[1], d[0], d[1]
                ),
            ))
        })(),
    );
    push(
        "5",
        "integral action (FOPI) cuts the BTU force RMSE by at least 30 % on both axes (Table 5.5)",
        (|| {
            let (fo, fopi) = (s("5.5", "FO/PD with BTU")?, s("5.5", "FOPI/PD with BTU")?);
            let cut = [1.0 - fopi[2] / fo[2], 1.0 - fopi[3] / fo[3]];
            Some((
                cut[0] >= 0.3 && cut[1] >= 0.3,
                format!(
                    "FO {:.1}/{:.1} N → FOPI {:.1}/{:.1} N, cut {:.0} %/{:.0} %",
                    fo[2],
                    fo[3],
                    fopi[2],
                    fopi[3],
                    100.0 * cut[0],
                    100.0 * cut[1]
                ),
            ))
        })(),
    );
    push(
        "6",
        "of the four tuned controllers FO/PD has the lowest force RMSE and PI/PD the lowest position RMSE (Table 5.12)",
        (|| {
            let names = ["FO/PD", "BW/PD", "PI/PD", "FOPI/PD"];
            let c: Vec<[f64; 4]> = names
                .iter()
                .map(|n| s("5.12", n))
                .collect::<Option<Vec<_>>>()?;
            let fo_best = (1..4).all(|i| force(&c[0]) < force(&c[i]));
            let pi_best = [0, 1, 3].iter().all(|&i| pos(&c[2]) < pos(&c[i]));
            let nums: Vec<String> = names
                .iter()
                .zip(&c)
                .map(|(n, v)| format!("{n} {:.1} mm {:.1} N", pos(v), force(v)))
                .collect();
            Some((fo_best && pi_best, nums.join("; ")))
        })(),
    );
    push(
        "7",
        "repeated trials differing only in noise seeds agree within 0.2 mm and 0.3 N (Table 5.7)",
        (|| {
            let (a, b) = (s("5.7", "Trial 1")?, s("5.7", "Trial 2")?);
            let dp = (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
            let df = (a[2] - b[2]).abs().max((a[3] - b[3]).abs());
            Some((
                // 1e-9: the thesis's own 2.6 − 2.4 is 0.2 in print, not in binary.
                dp <= 0.2 + 1e-9 && df <= 0.3 + 1e-9,
                format!("largest differences {dp:.2} mm, {df:.2} N"),
            ))
        })(),
    );
    push(
        "8a",
        "a Butterworth pass-band edge of 63 gives the highest force RMSE of the three (Table 5.8)",
        (|| {
            let c: Vec<[f64; 4]> = ["Test 1", "Test 2", "Test 3"]
                .iter()
                .map(|r| s("5.8", r))
                .collect::<Option<Vec<_>>>()?;
            Some((
                force(&c[2]) > force(&c[0]) && force(&c[2]) > force(&c[1]),
                format!(
                    "force RMSE at 6.3 / 12.6 / 63: {:.1} / {:.1} / {:.1} N",
                    force(&c[0]),
                    force(&c[1]),
                    force(&c[2])
                ),
            ))
        })(),
    );
    push(
        "8b",
        "τ = 2.45 s beats 1.5 s and 3.5 s on all four RMSEs (Table D.1)",
        (|| {
            let c: Vec<[f64; 4]> = ["Test 1", "Test 2", "Test 3"]
                .iter()
                .map(|r| s("D.1", r))
                .collect::<Option<Vec<_>>>()?;
            let held = (0..4).all(|i| c[1][i] < c[0][i] && c[1][i] < c[2][i]);
            Some((
                held,
                format!(
                    "1.5 s: {}; 2.45 s: {}; 3.5 s: {}",
                    fmt4(&c[0]),
                    fmt4(&c[1]),
                    fmt4(&c[2])
                ),
            ))
        })(),
    );
    push(
        "8c",
        "KP_p = 12.5 is far worse (at least twice the position RMSE) than 7.5 (Table D.2)",
        (|| {
            let (a, b) = (s("D.2", "Test 2")?, s("D.2", "Test 3")?);
            Some((
                pos(&b) >= 2.0 * pos(&a),
                format!("7.5: {}; 12.5: {}", fmt4(&a), fmt4(&b)),
            ))
        })(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn as_if_simulated(k: f64) -> Vec<RowResult> {
        crate::reproduce::thesis_rows()
            .into_iter()
            .map(|row| RowResult {
                simulated: row.rmse.map(|v| v.map(|x| x * k)),
                scenario: Scenario::default(),
                row,
                stop: None,
                failed: None,
                shared_with: None,
                overrange: None,
                free_air: None,
            })
            .collect()
    }

    #[test]
    fn every_finding_holds_on_the_thesis_own_numbers() {
        // Protects the findings' logic with independent truth: fed the thesis's own
        // tables as the "simulated" numbers, every finding the thesis states holds.
        for f in check(&as_if_simulated(1.0)) {
            assert_eq!(f.held, Some(true), "{}", f.line());
            assert!(f.line().starts_with("held: "));
        }
    }

    #[test]
    fn findings_can_fail_and_report_missing_rows() {
        // Protects against findings that cannot fail: scaling every number by 3 breaks
        // the absolute bounds of finding 7, and no rows leaves every finding unrun.
        let f7 = check(&as_if_simulated(3.0))
            .into_iter()
            .find(|f| f.id == "7")
            .unwrap();
        assert_eq!(f7.held, Some(false), "{}", f7.line());
        assert!(check(&[]).iter().all(|f| f.held.is_none()));
    }
}
