//! Dynamic parameter identification (thesis §2.2, refs \[13\] Kinsheel et al., \[14\]
//! Radkhah et al.): Fourier-series excitation trajectories, reduction of the regressor to
//! the base (identifiable) parameters, ordinary and weighted least squares, validation on
//! another trajectory, and a simulated end-to-end run for `bowlsand dyn identify`.
//!
//! Identification works on joint torques. With commanded voltages `V` from a real C500C,
//! map them first with [`ArmDynamics::joint_torque_from_voltage`]; if the gain K is not
//! known, every identified parameter comes out divided by K (thesis Eq. 4.46).
//!
//! Unlike the dynamics algorithms this module allocates (the stacked regressor has
//! thousands of rows); it is not meant for the control loop.

use nalgebra::{DMatrix, DVector};

use crate::dynamics::regressor::{
    PARAMETER_COUNT, ParameterVector, parameter_names, parameter_vector, regressor,
};
use crate::dynamics::{ArmDynamics, DynamicsError, Effects, inverse_dynamics};
use crate::model::{JOINT_COUNT, JointVector, SerialArm};

pub use crate::rng::SplitMix64;

/// `x` rounded to `digits` significant decimal digits.
fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// Harmonics per joint of an excitation trajectory.
pub const HARMONICS: usize = 5;

/// A periodic excitation trajectory (Swevers et al.): per joint j,
///
/// `q_j(t) = c_j + Σₗ (aⱼₗ/(ω_f l)) sin(ω_f l t) − (bⱼₗ/(ω_f l)) cos(ω_f l t)`,
///
/// l = 1..[`HARMONICS`], ω_f = 2π·`base_frequency_hz`; its speed and acceleration are the
/// exact derivatives, so data sampled from it need no numerical differentiation.
#[derive(Clone, Debug, PartialEq)]
pub struct FourierTrajectory {
    /// Fundamental frequency, Hz (the period is its inverse).
    pub base_frequency_hz: f64,
    /// Centre `c_j` of each joint's motion, user space, rad.
    pub center_rad: JointVector,
    /// Sine coefficients `aⱼₗ`, rad/s.
    pub sine: [[f64; HARMONICS]; JOINT_COUNT],
    /// Cosine coefficients `bⱼₗ`, rad/s.
    pub cosine: [[f64; HARMONICS]; JOINT_COUNT],
}

impl FourierTrajectory {
    /// Angles (rad), speeds (rad/s) and accelerations (rad/s²) at time `t_s`.
    pub fn sample(&self, t_s: f64) -> (JointVector, JointVector, JointVector) {
        let wf = std::f64::consts::TAU * self.base_frequency_hz;
        let mut q = self.center_rad;
        let mut v = JointVector::zeros();
        let mut a = JointVector::zeros();
        for j in 0..JOINT_COUNT {
            for l in 0..HARMONICS {
                let wl = wf * (l + 1) as f64;
                let (s, c) = (wl * t_s).sin_cos();
                let (aj, bj) = (self.sine[j][l], self.cosine[j][l]);
                q[j] += (aj * s - bj * c) / wl;
                v[j] += aj * c + bj * s;
                a[j] += wl * (bj * c - aj * s);
            }
        }
        (q, v, a)
    }

    /// A random trajectory scaled to stay within `margin` (0..1) of each joint's range
    /// about its centre and of its speed limit: coefficients uniform in [−1, 1), then
    /// each joint's scaled so that its largest excursion and speed over a densely sampled
    /// period meet those bounds.
    pub fn random(
        arm: &SerialArm,
        rng: &mut SplitMix64,
        base_frequency_hz: f64,
        margin: f64,
    ) -> Self {
        let mut t = FourierTrajectory {
            base_frequency_hz,
            center_rad: JointVector::from_fn(|j, _| {
                0.5 * (arm.limits()[j].min_rad + arm.limits()[j].max_rad)
            }),
            sine: [[0.0; HARMONICS]; JOINT_COUNT],
            cosine: [[0.0; HARMONICS]; JOINT_COUNT],
        };
        for j in 0..JOINT_COUNT {
            for l in 0..HARMONICS {
                t.sine[j][l] = rng.uniform(-1.0, 1.0);
                t.cosine[j][l] = rng.uniform(-1.0, 1.0);
            }
        }
        let period = 1.0 / base_frequency_hz;
        let steps = 2000;
        let mut excursion = JointVector::zeros();
        let mut speed = JointVector::zeros();
        for k in 0..steps {
            let (q, v, _) = t.sample(period * k as f64 / steps as f64);
            for j in 0..JOINT_COUNT {
                excursion[j] = excursion[j].max((q[j] - t.center_rad[j]).abs());
                speed[j] = speed[j].max(v[j].abs());
            }
        }
        for j in 0..JOINT_COUNT {
            let half_range = 0.5 * (arm.limits()[j].max_rad - arm.limits()[j].min_rad);
            let scale = (margin * half_range / excursion[j].max(1e-12))
                .min(margin * arm.max_speed_rad_s()[j] / speed[j].max(1e-12));
            for l in 0..HARMONICS {
                t.sine[j][l] *= scale;
                t.cosine[j][l] *= scale;
            }
        }
        t
    }
}

/// The base (identifiable) parameters of an arm: a set of θ's columns whose regressor
/// columns are independent, and how the others fold into them, `β = θ_S + K θ_D`, so that
/// `Y θ = Y_S β` for every motion.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// Indices into θ of the kept (independent) columns, ascending.
    pub independent: Vec<usize>,
    /// `P` with `β = P θ` (rows: base parameters; columns: θ's 78 entries).
    pub combination: DMatrix<f64>,
}

impl BaseParameters {
    /// Finds the base parameters from the regressor stacked over `samples` random states
    /// (angles uniform within the limits, speeds within the speed limits, accelerations in
    /// ±5 rad/s²) drawn from `seed`.
    ///
    /// Columns are taken in θ's order; a column is kept when what remains of it (scaled to
    /// unit length) after removing its projection on the columns kept so far is above 1e-8,
    /// by modified Gram–Schmidt done twice. `K` is the least-squares solution of
    /// `Y_S K = Y_D`, with entries below 1e-10 set to zero (they are rounding).
    pub fn compute(d: &ArmDynamics, samples: usize, seed: u64) -> Result<Self, DynamicsError> {
        let mut rng = SplitMix64::new(seed);
        let arm = d.arm();
        let rows = samples * JOINT_COUNT;
        let mut w = DMatrix::<f64>::zeros(rows, PARAMETER_COUNT);
        for s in 0..samples {
            let q = JointVector::from_fn(|j, _| {
                rng.uniform(arm.limits()[j].min_rad, arm.limits()[j].max_rad)
            });
            let v = JointVector::from_fn(|j, _| rng.uniform(-1.0, 1.0) * arm.max_speed_rad_s()[j]);
            let a = JointVector::from_fn(|_, _| rng.uniform(-5.0, 5.0));
            let y = regressor(d, &q, &v, &a, Effects::ALL)?;
            w.view_mut((s * JOINT_COUNT, 0), (JOINT_COUNT, PARAMETER_COUNT))
                .copy_from(&y);
        }
        let max_norm = (0..PARAMETER_COUNT)
            .map(|c| w.column(c).norm())
            .fold(0.0, f64::max);
        let mut basis: Vec<DVector<f64>> = Vec::new();
        let mut independent = Vec::new();
        let mut dependent = Vec::new();
        for c in 0..PARAMETER_COUNT {
            let norm = w.column(c).norm();
            if norm <= 1e-12 * max_norm {
                dependent.push(c);
                continue;
            }
            let mut r: DVector<f64> = w.column(c) / norm;
            for _ in 0..2 {
                for b in &basis {
                    let proj = b.dot(&r);
                    r.axpy(-proj, b, 1.0);
                }
            }
            let rn = r.norm();
            if rn > 1e-8 {
                basis.push(r / rn);
                independent.push(c);
            } else {
                dependent.push(c);
            }
        }
        let nb = independent.len();
        let ws = w.select_columns(independent.iter());
        let wd = w.select_columns(dependent.iter());
        let k =
            ws.svd(true, true)
                .solve(&wd, 1e-14)
                .map_err(|e| DynamicsError::Identification {
                    reason: e.to_string(),
                })?;
        let mut p = DMatrix::<f64>::zeros(nb, PARAMETER_COUNT);
        for (r, &c) in independent.iter().enumerate() {
            p[(r, c)] = 1.0;
            for (kc, &dc) in dependent.iter().enumerate() {
                let x = round_significant(k[(r, kc)], 10);
                if x.abs() > 1e-10 {
                    p[(r, dc)] = x;
                }
            }
        }
        Ok(Self {
            independent,
            combination: p,
        })
    }

    /// Number of base parameters.
    pub fn count(&self) -> usize {
        self.independent.len()
    }

    /// β = P θ.
    pub fn values(&self, theta: &ParameterVector) -> DVector<f64> {
        &self.combination * DVector::from_column_slice(theta.as_slice())
    }

    /// A short name per base parameter: θ's name of its kept column, with `*` when it
    /// absorbs other parameters (see [`BaseParameters::combination_text`]), e.g. `Izz2*`.
    /// Names contain no spaces, so tables of them stay space-separated.
    pub fn names(&self) -> Vec<String> {
        let theta_names = parameter_names();
        (0..self.count())
            .map(|r| {
                let c0 = self.independent[r];
                let combined =
                    (0..PARAMETER_COUNT).any(|c| c != c0 && self.combination[(r, c)] != 0.0);
                format!("{}{}", theta_names[c0].0, if combined { "*" } else { "" })
            })
            .collect()
    }

    /// Base parameter `r` written out, e.g. `Izz2 + 0.0929·m3 + 0.0929·m4`, with the
    /// factors in shortest round-trip form.
    pub fn combination_text(&self, r: usize) -> String {
        let theta_names = parameter_names();
        let c0 = self.independent[r];
        let mut s = theta_names[c0].0.clone();
        for (c, (name, _)) in theta_names.iter().enumerate() {
            let k = self.combination[(r, c)];
            if c != c0 && k != 0.0 {
                let sign = if k < 0.0 { '-' } else { '+' };
                s.push_str(&format!(" {sign} {}·{}", k.abs(), name));
            }
        }
        s
    }

    /// The base regressor `Y_S` (6 × count) of a full regressor.
    fn reduce(&self, y: &crate::dynamics::Regressor) -> DMatrix<f64> {
        DMatrix::from_fn(JOINT_COUNT, self.count(), |i, r| {
            y[(i, self.independent[r])]
        })
    }
}

/// One measured sample: angles (rad), speeds (rad/s), accelerations (rad/s²), joint
/// torques (N·m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// User joint angles, rad.
    pub q: JointVector,
    /// Joint speeds, rad/s.
    pub v: JointVector,
    /// Joint accelerations, rad/s².
    pub a: JointVector,
    /// Measured joint torques, N·m.
    pub tau: JointVector,
}

/// A least-squares problem `Y_S β ≈ τ` stacked over samples, rows ordered sample by
/// sample, joint by joint.
#[derive(Clone, Debug)]
pub struct StackedProblem {
    /// The stacked base regressor (6N × count).
    pub regressor: DMatrix<f64>,
    /// The stacked torques (6N).
    pub torque: DVector<f64>,
}

impl StackedProblem {
    /// Stacks the base regressor of `samples` for the arm geometry of `d` (its inertial
    /// values do not enter).
    pub fn new(
        d: &ArmDynamics,
        base: &BaseParameters,
        samples: &[Sample],
    ) -> Result<Self, DynamicsError> {
        let n = samples.len();
        let mut y = DMatrix::<f64>::zeros(n * JOINT_COUNT, base.count());
        let mut t = DVector::<f64>::zeros(n * JOINT_COUNT);
        for (k, s) in samples.iter().enumerate() {
            let full = regressor(d, &s.q, &s.v, &s.a, Effects::ALL)?;
            y.view_mut((k * JOINT_COUNT, 0), (JOINT_COUNT, base.count()))
                .copy_from(&base.reduce(&full));
            t.rows_mut(k * JOINT_COUNT, JOINT_COUNT).copy_from(&s.tau);
        }
        Ok(Self {
            regressor: y,
            torque: t,
        })
    }

    /// Solves `min ‖W (Y β − τ)‖` with row weights `1/σ_j` per joint (`None`: all 1), by
    /// SVD. Fails when the regressor is rank-deficient (the trajectory does not excite
    /// every base parameter).
    pub fn solve(&self, sigma: Option<&JointVector>) -> Result<DVector<f64>, DynamicsError> {
        let mut y = self.regressor.clone();
        let mut t = self.torque.clone();
        if let Some(s) = sigma {
            for r in 0..y.nrows() {
                let w = 1.0 / s[r % JOINT_COUNT];
                y.row_mut(r).scale_mut(w);
                t[r] *= w;
            }
        }
        let svd = y.svd(true, true);
        let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
        if smin.is_nan() || smin <= 1e-10 * smax {
            return Err(DynamicsError::Identification {
                reason: format!(
                    "the trajectory does not excite every base parameter (σ_min/σ_max = {:e})",
                    smin / smax
                ),
            });
        }
        svd.solve(&t, 0.0)
            .map_err(|e| DynamicsError::Identification {
                reason: e.to_string(),
            })
    }

    /// Per-joint residual standard deviation `σ_j = ‖r_j‖ / √(N − count/6)` of an
    /// estimate, the weights of weighted least squares (Gautier); floored at 1e-9 N·m so a
    /// noise-free fit keeps finite weights.
    pub fn residual_sigma(&self, beta: &DVector<f64>) -> JointVector {
        let r = &self.regressor * beta - &self.torque;
        let n = self.torque.len() / JOINT_COUNT;
        let dof = (n as f64 - self.regressor.ncols() as f64 / JOINT_COUNT as f64).max(1.0);
        JointVector::from_fn(|j, _| {
            let ss: f64 = (0..n).map(|k| r[k * JOINT_COUNT + j].powi(2)).sum();
            (ss / dof).sqrt().max(1e-9)
        })
    }

    /// The condition number of the stacked regressor (σ_max/σ_min): how well the
    /// trajectory excites the base parameters (smaller is better).
    pub fn condition_number(&self) -> f64 {
        let s = self.regressor.singular_values();
        s.max() / s.min()
    }
}

/// Settings of a simulated identification run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedIdentification {
    /// Standard deviation of the Gaussian noise added to each measured joint torque, N·m.
    pub noise_nm: f64,
    /// Seed of every random choice (trajectories, noise, base-parameter samples).
    pub seed: u64,
    /// Sampling rate of the simulated measurements, Hz.
    pub sample_rate_hz: f64,
    /// Fundamental frequency of the excitation, Hz; one period is measured.
    pub base_frequency_hz: f64,
    /// Fraction of each joint's range and speed limit the excitation may use.
    pub margin: f64,
}

impl Default for SimulatedIdentification {
    /// 0.5 N·m noise, seed 1, 100 Hz, a 10 s period, 80 % of the ranges.
    fn default() -> Self {
        Self {
            noise_nm: 0.5,
            seed: 1,
            sample_rate_hz: 100.0,
            base_frequency_hz: 0.1,
            margin: 0.8,
        }
    }
}

/// The outcome of [`identify_simulated`].
#[derive(Clone, Debug)]
pub struct IdentificationReport {
    /// The base parameters used.
    pub base: BaseParameters,
    /// Their names ([`BaseParameters::names`]).
    pub names: Vec<String>,
    /// True base parameter values (of the simulated model).
    pub true_values: DVector<f64>,
    /// Ordinary least-squares estimate.
    pub ordinary: DVector<f64>,
    /// Weighted least-squares estimate (weights from the ordinary fit's residuals).
    pub weighted: DVector<f64>,
    /// Condition number of the stacked identification regressor.
    pub condition_number: f64,
    /// Samples used for the fit.
    pub samples: usize,
    /// Per joint, RMS of (predicted − true) torque on the held-out validation trajectory
    /// over the RMS of the true torque there, for the weighted estimate.
    pub validation_relative_rms: JointVector,
    /// The same over all joints together: ‖τ̂ − τ‖ / ‖τ‖.
    pub validation_overall_relative_rms: f64,
}

impl IdentificationReport {
    /// ‖β̂ − β‖ / ‖β‖ of the weighted estimate.
    pub fn relative_parameter_error(&self) -> f64 {
        (&self.weighted - &self.true_values).norm() / self.true_values.norm()
    }
}

fn measure(
    d: &ArmDynamics,
    traj: &FourierTrajectory,
    cfg: &SimulatedIdentification,
    noise: Option<&mut SplitMix64>,
) -> Result<Vec<Sample>, DynamicsError> {
    let n = (cfg.sample_rate_hz / cfg.base_frequency_hz).round() as usize;
    let mut out = Vec::with_capacity(n);
    let mut noise = noise;
    for k in 0..n {
        let (q, v, a) = traj.sample(k as f64 / cfg.sample_rate_hz);
        let mut tau = inverse_dynamics(d, &q, &v, &a, Effects::ALL, None)?;
        if let Some(rng) = noise.as_deref_mut() {
            for t in tau.iter_mut() {
                *t += cfg.noise_nm * rng.normal();
            }
        }
        out.push(Sample { q, v, a, tau });
    }
    Ok(out)
}

/// Identification on simulated data: the model `d` plays the real arm. One period of a
/// random excitation trajectory is measured (torques from the full model of Eq. 4.31 plus
/// Gaussian noise), the base parameters are estimated by ordinary then weighted least
/// squares, and the estimate predicts the torques of a second, different trajectory.
pub fn identify_simulated(
    d: &ArmDynamics,
    cfg: &SimulatedIdentification,
) -> Result<IdentificationReport, DynamicsError> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(cfg.noise_nm.is_finite() && cfg.noise_nm >= 0.0) {
        return Err(DynamicsError::Identification {
            reason: format!(
                "noise must be a finite number ≥ 0 N·m, got {}",
                cfg.noise_nm
            ),
        });
    }
    if !(ok(cfg.sample_rate_hz)
        && ok(cfg.base_frequency_hz)
        && cfg.sample_rate_hz >= 10.0 * cfg.base_frequency_hz
        && cfg.margin > 0.0
        && cfg.margin <= 1.0)
    {
        return Err(DynamicsError::Identification {
            reason:
                "need a sample rate ≥ 10× the base frequency, both positive, and a margin in (0, 1]"
                    .into(),
        });
    }
    let base = BaseParameters::compute(d, 40, cfg.seed ^ 0x5EED)?;
    let mut rng = SplitMix64::new(cfg.seed);
    let train = FourierTrajectory::random(d.arm(), &mut rng, cfg.base_frequency_hz, cfg.margin);
    let held_out = FourierTrajectory::random(d.arm(), &mut rng, cfg.base_frequency_hz, cfg.margin);
    let samples = measure(d, &train, cfg, Some(&mut rng))?;
    let problem = StackedProblem::new(d, &base, &samples)?;
    let ordinary = problem.solve(None)?;
    let sigma = problem.residual_sigma(&ordinary);
    let weighted = problem.solve(Some(&sigma))?;
    let validation = StackedProblem::new(d, &base, &measure(d, &held_out, cfg, None)?)?;
    let predicted = &validation.regressor * &weighted;
    let err = &predicted - &validation.torque;
    let n = validation.torque.len() / JOINT_COUNT;
    let rms = |v: &DVector<f64>, j: usize| {
        ((0..n).map(|k| v[k * JOINT_COUNT + j].powi(2)).sum::<f64>() / n as f64).sqrt()
    };
    let validation_relative_rms =
        JointVector::from_fn(|j, _| rms(&err, j) / rms(&validation.torque, j).max(1e-12));
    Ok(IdentificationReport {
        names: base.names(),
        true_values: base.values(&parameter_vector(d)),
        condition_number: problem.condition_number(),
        samples: samples.len(),
        validation_overall_relative_rms: err.norm() / validation.torque.norm(),
        validation_relative_rms,
        base,
        ordinary,
        weighted,
    })
}
