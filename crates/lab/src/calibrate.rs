//! Fitting the simulated cell's unmeasured parameters to the thesis (issue 7), once:
//! on Tables 5.1, 5.4 and 5.6 only ([`FIT_TABLES`]), every other table held out.
//!
//! # Procedure
//!
//! The loss is the mean squared log ratio `mean (ln(sim/thesis))²` over the fit
//! set's RMSE cells (a factor of 2 either way costs the same). Each parameter has a
//! short list of candidate values inside its plausible range ([`PARAMETERS`]);
//! coordinate descent tries every candidate of one parameter with the others held
//! (every pair of candidates for the two of [`PAIRED`], which act together),
//! keeps the best, and moves to the next parameter, for [`SWEEPS`] sweeps or until a
//! sweep changes nothing. One descent starts from each candidate of [`STARTS`] (the
//! others at their presets) and the lowest loss wins. A run that does not reach the
//! end of the thesis's window (unstable, refused) makes the candidate lose. The
//! result — values, their ranges and reasons, and the agreement on the fit and
//! held-out sets — is written as `data/cell_calibration.toml`, which every built-in
//! scenario reads.

use std::fmt::Write as _;

use crate::error::LabError;
use crate::reproduce::{Agreement, FIT_TABLES, RowResult, agreement, reproduce};
use crate::scenario::Scenario;

/// Indices into [`PARAMETERS`] of the two parameters searched jointly, over every
/// pair of their candidates: the back-EMF damping sets how high a torque gain the
/// joint PD stays stable at, so neither improves the loss alone.
pub const PAIRED: (usize, usize) = (0, 1);

/// Index into [`PARAMETERS`] of the parameter each of whose candidates starts a
/// descent of its own: the JR3 filter decides which servo parameters keep the
/// force loops stable, so a descent from one filter stays in that filter's basin
/// (from the preset 125 Hz it ends at a loss of 0.558; from 31.25 Hz at 0.414).
pub const STARTS: usize = 5;

/// Coordinate-descent sweeps at most.
pub const SWEEPS: usize = 2;

/// One fitted parameter: its key, candidates, plausible range and why.
pub struct Parameter {
    /// Scenario key (`cell.…`).
    pub key: &'static str,
    /// Values tried, inside the plausible range.
    pub candidates: &'static [f64],
    /// Plausible range (inclusive).
    pub plausible: (f64, f64),
    /// Why that range (source or reasoning).
    pub why: &'static str,
}

/// The fitted parameters.
pub static PARAMETERS: &[Parameter] = &[
    Parameter {
        key: "cell.motor_back_emf_v_s_per_rad",
        candidates: &[0.005, 0.01, 0.02, 0.03],
        plausible: (0.005, 0.032),
        why: "Eq. 3.1's V is the voltage applied to the motor: behind a voltage-mode amplifier a DC servo motor's back-EMF constant, 2-20 V per 1000 rpm (0.02-0.2 V·s/rad) for small servo motors, damps it by K·K_e; read in command volts it is that over the amplifier's voltage gain (1 to about 4, hence 0.005). Above 0.032 the ±10 V command could not turn a 100:1 joint at the A465's rated 3.14 rad/s (314 rad/s at the motor) even unloaded, so more damping is not plausible, however well it would steady the force loops. 0 (a current-mode amplifier, no such damping) is not plausible here either: with it the simulated arm limit-cycles in free air, ±1.2 mm in x through Table 5.4's no-bowl row, where the real arm's whole E_p^x is 0.9 mm; from 0.005 up it runs smooth. Before the torque gain, whose stable range it sets",
    },
    Parameter {
        key: "cell.torque_per_volt_scale",
        candidates: &[0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0],
        plausible: (0.5, 5.0),
        why: "scale on 0.08 N·m/V (motor side): the C500C amplifiers' gain and the motors' torque constants and resistances are unpublished; 0.04-0.4 N·m/V covers small DC servos behind 100:1 drives",
    },
    Parameter {
        key: "cell.gear_stiffness_scale",
        candidates: &[0.5, 1.0, 2.0],
        plausible: (0.5, 2.0),
        why: "catalogue torsional stiffness of size 14-25 harmonic drives spans about a factor of 4",
    },
    Parameter {
        key: "cell.pad_foam_modulus_n_mm3",
        candidates: &[0.003, 0.005, 0.01, 0.02, 0.035, 0.05],
        plausible: (0.003, 0.05),
        why: "interface-pad foams of 0.03-0.5 MPa compressive modulus over 10 mm",
    },
    Parameter {
        key: "cell.orbit_diameter_mm",
        candidates: &[2.4, 3.2, 4.0, 5.0],
        plausible: (2.4, 5.0),
        why: "the common 3/32-3/16 inch finishing orbits (2.4-4.8 mm); at the runs' 0.5 ms step halving the step moves the default run's force RMSEs by less than 1 % anywhere in this range",
    },
    Parameter {
        key: "cell.sensor_filter_hz",
        candidates: &[500.0, 125.0, 31.25, 7.8125, 1.953125],
        plausible: (1.953, 500.0),
        why: "the JR3 DSP's fixed filter choices (500, 125, 31.25, 7.8 and 1.95 Hz); the thesis reads the sensor's analog outputs through a USB-6210 and does not say which it used",
    },
    Parameter {
        key: "cell.bowl_deviation_scale",
        candidates: &[0.5, 1.0, 1.5],
        plausible: (0.5, 1.5),
        why: "around the thesis's stated tolerances (D ± 8, H ± 5, d_f ± 3 mm)",
    },
];

/// The fit's outcome.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// `(key, value)` per parameter.
    pub values: Vec<(&'static str, f64)>,
    /// Loss on the fit set.
    pub loss: f64,
    /// Agreement on the fit set.
    pub fit: Agreement,
    /// Agreement on the held-out set.
    pub held_out: Agreement,
    /// Scenarios evaluated.
    pub evaluations: usize,
}

/// Mean squared log ratio over the cells of `results` (∞ when a cell is missing).
pub fn loss<'a>(results: impl IntoIterator<Item = &'a RowResult>) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for r in results {
        for m in 0..4 {
            if let Some(t) = r.row.rmse[m] {
                match r.simulated[m] {
                    Some(s) if s > 0.0 && s.is_finite() => {
                        sum += (s / t).ln().powi(2);
                        n += 1;
                    }
                    _ => return f64::INFINITY,
                }
            }
        }
    }
    if n == 0 {
        f64::INFINITY
    } else {
        sum / n as f64
    }
}

/// The candidate closest to `x`.
fn nearest(candidates: &[f64], x: f64) -> f64 {
    candidates
        .iter()
        .copied()
        .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()))
        .unwrap_or(x)
}

fn with(base: &Scenario, values: &[Assignment]) -> Result<Scenario, LabError> {
    let mut s = base.clone();
    let sets: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v:?}")).collect();
    s.apply_overrides(&sets)?;
    Ok(s)
}

/// Runs the procedure (module docs) from the preset values; `progress` gets a line
/// per evaluation.
pub fn calibrate(jobs: usize, progress: &(dyn Fn(&str) + Sync)) -> Result<Calibration, LabError> {
    let base = Scenario::uncalibrated();
    let fit_tables: Vec<String> = FIT_TABLES.iter().map(|t| t.to_string()).collect();
    // Each parameter starts at the candidate nearest its preset: the fit only ever
    // holds values it tried and the file says it tried.
    let preset: Vec<Assignment> = PARAMETERS
        .iter()
        .map(|p| {
            let preset = match base.get(p.key) {
                Some(crate::scenario::Value::Number(x)) => x,
                _ => p.candidates[0],
            };
            (p.key, nearest(p.candidates, preset))
        })
        .collect();
    let mut evaluations = 0usize;
    let mut evaluate = |values: &[Assignment]| -> Result<f64, LabError> {
        evaluations += 1;
        let s = with(&base, values)?;
        let r = reproduce(&s, &fit_tables, jobs, None, &|_, _| {})?;
        Ok(loss(&r))
    };
    let (values, best) = fit(&preset, &mut evaluate, progress)?;
    let s = with(&base, &values)?;
    let all = reproduce(&s, &[], jobs, None, &|_, _| {})?;
    let (fit, held): (Vec<&RowResult>, Vec<&RowResult>) = all
        .iter()
        .partition(|r| FIT_TABLES.contains(&r.row.table.as_str()));
    Ok(Calibration {
        values,
        loss: best,
        fit: agreement(fit),
        held_out: agreement(held),
        evaluations,
    })
}

/// A fitted parameter's key and value.
type Assignment = (&'static str, f64);

/// The search of the procedure (module docs) over any loss: a descent from `preset`
/// with [`STARTS`] set to each of its candidates in turn; the values of the lowest
/// loss (the earliest start on a tie) and that loss.
fn fit(
    preset: &[Assignment],
    evaluate: &mut dyn FnMut(&[Assignment]) -> Result<f64, LabError>,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<(Vec<Assignment>, f64), LabError> {
    let mut best: Option<(Vec<Assignment>, f64)> = None;
    for &start in PARAMETERS[STARTS].candidates {
        let mut values = preset.to_vec();
        values[STARTS].1 = start;
        let loss = descend(&mut values, evaluate, &|line| {
            progress(&format!(
                "start {} = {start}: {line}",
                PARAMETERS[STARTS].key
            ))
        })?;
        if best.as_ref().is_none_or(|(_, b)| loss < *b) {
            best = Some((values, loss));
        }
    }
    Ok(best.unwrap_or((preset.to_vec(), f64::INFINITY)))
}

/// Coordinate descent (module docs) from `values`, left at the best candidates
/// found; returns their loss.
fn descend(
    values: &mut Vec<Assignment>,
    evaluate: &mut dyn FnMut(&[Assignment]) -> Result<f64, LabError>,
    progress: &dyn Fn(&str),
) -> Result<f64, LabError> {
    let mut best = evaluate(values)?;
    progress(&format!("loss {best:.4}"));
    for sweep in 0..SWEEPS {
        let mut changed = false;
        for (i, p) in PARAMETERS.iter().enumerate() {
            if i == PAIRED.1 {
                continue; // searched with PAIRED.0
            }
            // One coordinate is one parameter, or the pair's whole grid.
            let mut trials: Vec<Vec<Assignment>> = Vec::new();
            for &c in p.candidates {
                if i == PAIRED.0 {
                    for &d in PARAMETERS[PAIRED.1].candidates {
                        let mut t = values.clone();
                        t[i].1 = c;
                        t[PAIRED.1].1 = d;
                        trials.push(t);
                    }
                } else {
                    let mut t = values.clone();
                    t[i].1 = c;
                    trials.push(t);
                }
            }
            for trial in trials {
                if trial == *values {
                    continue;
                }
                let l = evaluate(&trial)?;
                let what: Vec<String> = trial
                    .iter()
                    .zip(values.iter())
                    .filter(|(t, v)| t.1 != v.1)
                    .map(|(t, _)| format!("{} = {}", t.0, t.1))
                    .collect();
                progress(&format!(
                    "sweep {} {}: loss {l:.4} (best {best:.4})",
                    sweep + 1,
                    what.join(", ")
                ));
                if l < best {
                    best = l;
                    *values = trial;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Ok(best)
}

fn agreement_comment(out: &mut String, name: &str, a: &Agreement) {
    let _ = writeln!(out, "# {}", a.describe(name, ";\n#   "));
}

/// The calibration file for `c` (module docs).
pub fn calibration_toml(c: &Calibration) -> String {
    let mut out = String::new();
    out.push_str(
        "# The simulated cell's parameters the thesis does not give (issue 7), overlaid on\n\
         # every built-in scenario. Written by `bowlsand calibrate`: coordinate descent over\n\
         # the candidates below, from each JR3 filter candidate, on the mean squared log\n\
         # ratio simulated/thesis of the RMSE cells of Tables 5.1, 5.4 and 5.6; every\n\
         # other table is held out.\n#\n",
    );
    let _ = writeln!(
        out,
        "# Result: fit-set loss {:.4} after {} evaluations.",
        c.loss, c.evaluations
    );
    agreement_comment(&mut out, "fit set", &c.fit);
    agreement_comment(&mut out, "held-out set", &c.held_out);
    out.push_str("\n[cell]\n");
    for (p, (key, v)) in PARAMETERS.iter().zip(&c.values) {
        let name = key.trim_start_matches("cell.");
        let _ = writeln!(
            out,
            "# plausible {}–{}: {}\n# candidates tried: {:?}\n{name} = {v:?}",
            p.plausible.0, p.plausible.1, p.why, p.candidates
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_stay_in_their_plausible_ranges_and_the_keys_exist() {
        // Property: the fit can only choose physically plausible values, and every
        // fitted key is a scenario key that accepts its candidates.
        for p in PARAMETERS {
            for &c in p.candidates {
                assert!(
                    (p.plausible.0..=p.plausible.1).contains(&c),
                    "{} {c}",
                    p.key
                );
                let mut s = Scenario::default();
                s.apply_overrides(&[format!("{}={c:?}", p.key)]).unwrap();
            }
        }
    }

    #[test]
    fn the_shipped_calibration_holds_only_candidates() {
        // Property: every value in data/cell_calibration.toml is one the fit tried
        // (the file lists them beside it), so it stays inside its plausible range.
        let s = Scenario::default();
        for p in PARAMETERS {
            let Some(crate::scenario::Value::Number(v)) = s.get(p.key) else {
                panic!("{} is not a number", p.key);
            };
            assert!(
                p.candidates.contains(&v),
                "{} = {v} not in {:?}",
                p.key,
                p.candidates
            );
        }
    }

    #[test]
    fn the_loss_is_symmetric_in_log_ratio_and_refuses_missing_cells() {
        // Property: twice and half the thesis cost the same; a missing cell is ∞.
        let row = crate::reproduce::thesis_rows().remove(0);
        let mk = |k: f64| RowResult {
            simulated: row.rmse.map(|v| v.map(|x| x * k)),
            row: row.clone(),
            scenario: Scenario::default(),
            stop: None,
            failed: None,
            shared_with: None,
            overrange: None,
            free_air: None,
        };
        let (a, b) = (loss(&[mk(2.0)]), loss(&[mk(0.5)]));
        assert!((a - b).abs() < 1e-12 && (a - 2f64.ln().powi(2)).abs() < 1e-12);
        let mut missing = mk(1.0);
        missing.simulated[0] = None;
        assert_eq!(loss(&[missing]), f64::INFINITY);
    }

    #[test]
    fn the_indices_name_the_parameters_their_docs_say() {
        // Property: PAIRED and STARTS, indices into PARAMETERS, still point at the
        // motor pair and the JR3 filter after any edit of the list.
        assert_eq!(PARAMETERS[PAIRED.0].key, "cell.motor_back_emf_v_s_per_rad");
        assert_eq!(PARAMETERS[PAIRED.1].key, "cell.torque_per_volt_scale");
        assert_eq!(PARAMETERS[STARTS].key, "cell.sensor_filter_hz");
    }

    #[test]
    fn the_search_leaves_a_basin_that_one_descent_cannot() {
        // Property: with a loss whose lowest value needs another JR3 filter *and*
        // another torque gain than the presets — each change alone costs more — one
        // descent from the preset filter stays put, and the search from every filter
        // candidate finds the lower basin; it only ever holds tried candidates.
        let preset: Vec<Assignment> = PARAMETERS
            .iter()
            .map(|p| (p.key, p.candidates[0]))
            .collect();
        let (filter, gain) = (
            PARAMETERS[STARTS].candidates[1],
            PARAMETERS[1].candidates[3],
        );
        let synthetic = |v: &[Assignment]| -> Result<f64, LabError> {
            Ok(match (v[STARTS].1 == filter, v[1].1 == gain) {
                (true, true) => 0.1,
                (false, false) => 0.5,
                _ => 0.9,
            })
        };
        let mut one = preset.clone();
        let stuck = descend(&mut one, &mut |v: &[Assignment]| synthetic(v), &|_| {}).unwrap();
        assert_eq!((stuck, one.clone()), (0.5, preset.clone()));
        let (values, loss) = fit(&preset, &mut |v: &[Assignment]| synthetic(v), &|_| {}).unwrap();
        assert_eq!(loss, 0.1);
        assert_eq!((values[STARTS].1, values[1].1), (filter, gain));
        for (p, (_, v)) in PARAMETERS.iter().zip(&values) {
            assert!(p.candidates.contains(v));
        }
    }

    #[test]
    fn the_file_written_is_the_file_read() {
        // Property: the calibration file round-trips through the scenario reader.
        let c = Calibration {
            values: PARAMETERS
                .iter()
                .map(|p| (p.key, p.candidates[0]))
                .collect(),
            loss: 0.5,
            fit: crate::reproduce::agreement(&[]),
            held_out: crate::reproduce::agreement(&[]),
            evaluations: 3,
        };
        let mut s = Scenario::uncalibrated();
        s.overlay(&calibration_toml(&c)).unwrap();
        assert_eq!(
            s.cell.motor_back_emf_v_s_per_rad,
            PARAMETERS[0].candidates[0]
        );
        assert_eq!(s.cell.torque_per_volt_scale, PARAMETERS[1].candidates[0]);
        assert_eq!(s.cell.bowl_deviation_scale, PARAMETERS[6].candidates[0]);
        assert_eq!(s.cell.sensor_filter_hz, PARAMETERS[STARTS].candidates[0]);
    }
}
