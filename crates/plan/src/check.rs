//! The checks every plan gets before it is used (algorithm). A failure names the
//! check, the time, the pose and by how much; nothing is clipped.
//!
//! - **Inverse kinematics with stance continuity**: every Cartesian sample is solved
//!   in the one stance (reach, elbow, wrist) chosen at the pre-approach pose, nearest
//!   to the previous sample's joints ([`crate::trajectory`]); no solution there fails.
//! - **Joint limits with margin**: every joint of every sample keeps
//!   `joint_margin_rad` from its user-space limit.
//! - **Joint speed and acceleration**: first and second finite differences of the
//!   sampled joints, `(q[k+1] − q[k])/Δt` and `(q[k+1] − 2q[k] + q[k−1])/Δt²`, within
//!   the limits (relative slack 1e-9 for rounding).
//! - **Distance to singularity**: σ_min of the Jacobian whose linear rows are divided
//!   by the arm's characteristic length ℓ (635 mm on the A465;
//!   [`arm::singularity_measure`]) stays above `min_singular_value` on every
//!   Cartesian sample (0.04 by default). Why a threshold of that order: a position
//!   correction δx of the force controller needs joint motion up to
//!   `|δx|/(ℓ σ_min)`, so at σ_min = 0.05 a 10 mm correction may need 0.31 rad —
//!   half a second at the thesis's 0.62 rad/s, the most the loop can absorb without
//!   saturating. Joint-space segments (holds and
//!   the moves to and from ready) are exempt: the ready position itself has joint 5
//!   at 0, the wrist singularity, and joint interpolation inverts nothing.
//!   σ_min is evaluated at *nodes* (by [`min_singular_value`]'s certified inverse
//!   iteration, exact to a relative 5e-10 from below; the SVD near singularities)
//!   and certified in between with the
//!   bound `|σ_min(J(q)) − σ_min(J(q'))| ≤ ‖J(q) − J(q')‖_F ≤ Σⱼ Lⱼ Σ|Δqⱼ|`,
//!   `Lⱼ² = Σᵢ cᵢⱼ²`, `cᵢⱼ = √((2ρ/ℓ)² + 1)` for i > j (axis i and the tool both turn
//!   with joint j) and `ρ/ℓ` for i ≤ j (only the tool moves), ρ bounding the distance
//!   from any axis to the tool point. Nodes are the ends of every Cartesian run and
//!   the first sample after each [`SINGULARITY_BUDGET`] (0.04) of accumulated bound,
//!   so a sample between two nodes is certified to within 0.02 of the nearer node's
//!   σ_min wherever the joints move, and slow stretches need few evaluations (≈ 340
//!   on the default plan instead of one per 10 samples, 946); samples whose bound
//!   falls below the threshold are evaluated, so the failing samples found are those
//!   an evaluation on every sample finds (a σ_min within the certificate's 5e-10,
//!   relative, above the threshold may count as failing), and the earliest is
//!   reported.
//! - **Tool clearance**: sample points on the pad rim (16) and centre, and on both end
//!   circles (8 points each) of every tool body cylinder, have gap ≥ 0 to the nominal
//!   bowl (the cavity is convex, so a body's minimum distance inside it is on its end
//!   circles), except the pad's planned contact, which may be ≥ −0.01 mm. A ball (the
//!   BTU) is checked by the exact distance of its centre ([`BowlProfile::closest`]):
//!   the gap's first-order distance is tenths of a millimetre off a ball radius
//!   away. Samples whose tool lies wholly above the rim plane are clear without
//!   evaluation.
//! - **The pad's face against the rim's inside edge**, exactly: the edge is convex, so
//!   the face can cut it between the sampled rim points (before this check a pad
//!   pressed 0.29 mm onto the edge at Trajectory 1's pivot passed). On every sample
//!   whose pad is within reach of the edge circle, [`edge_behind_face`] finds the
//!   edge point deepest behind the face within the pad's footprint (to 1e-9 mm); it
//!   must be no deeper than the contact allowance (0 off contact, 0.01 mm in it).
//!   Evaluated on every such sample in both [`Evaluation`]s.
//!
//!   Points are certified rather than evaluated while they provably stay clear: with
//!   `m = min(A, H)` (the wall ellipse's semi-axes) and `ρ = √(u² + v²)`,
//!   `u = max(r − a, 0)/A`, `v = (z − H)/H`, the bound `b(p) = max(m(1 − ρ), z − H)`
//!   is 1-Lipschitz in p (the map to (u, v) is 1/m-Lipschitz) and ≤ 0 wherever the
//!   gap is negative (the wood has ρ ≥ 1 and z < H), so the distance from p to the
//!   wood is at least b(p); where b(p) > 0 the gap is at least b(p) (piece by piece:
//!   on the flat gap = z ≥ b, on the wall `F/|∇F| ≥ (1 − ρ)/|∇ρ| ≥ m(1 − ρ)`, above
//!   the rim plane the gap is a distance to the rim's faces or edges ≥ z − H). A tool
//!   point c (mm from the tool point, in the tool frame) moves between two samples by
//!   at most `|ΔS_p| + |c|·(|Δyaw| + |Δpitch| + |Δroll|)` (angles wrapped; the
//!   rotation metric is bi-invariant, so the three factors' angles add). A point
//!   evaluated with bound b is skipped at later samples while b minus its motion
//!   bound since exceeds 1e-9 mm (rounding slack) plus, for body points, the least
//!   body clearance found so far: its gap is then above that, so it can neither fail
//!   nor change the report. Points in contact (b ≈ 0) are evaluated every sample, so
//!   the worst contact gap and every failure are exactly those of evaluating every
//!   point ([`Evaluation::Exhaustive`]; `tests/certified_checks.rs`). On the default
//!   plan about 6 000 pad and 9 400 body points are evaluated instead of 810 000.
//!
//! Samples of a time-reversed return leg carry `mirror_of` and reuse the results of
//! the sample they mirror for the two expensive checks.

use arm::{
    JOINT_COUNT, JointVector, SerialArm, WorldCoordinates, jacobian,
    pose::rotation_from_yaw_pitch_roll,
};
use std::f64::consts::PI;

use cell::BowlProfile;
use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::contact::unit_ring;
use crate::error::{CheckFailure, CheckKind, PlanError};
use crate::layout::Cell;
use crate::request::Limits;
use crate::samples::{CheckReport, Motion, Sample};
use crate::tool::ContactShape;

/// Tolerance on the pad's planned contact: it may sit this far (mm) below the surface.
pub const CONTACT_TOLERANCE_MM: f64 = 0.01;
/// Exact σ_min evaluations on a Cartesian run are at most this much of the
/// Lipschitz bound `Σⱼ Lⱼ Σ|Δqⱼ|` apart (module docs), dimensionless.
pub const SINGULARITY_BUDGET: f64 = 0.04;

/// A boxed check failure as a [`PlanError`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn fail(
    check: CheckKind,
    time_s: f64,
    pose: WorldCoordinates,
    azimuth_rad: Option<f64>,
    measured: f64,
    limit: f64,
    by: f64,
    detail: String,
) -> PlanError {
    PlanError::Check(Box::new(CheckFailure {
        check,
        time_s,
        pose,
        azimuth_rad,
        measured,
        limit,
        by,
        detail,
        sigma_min: None,
    }))
}

/// Per-joint Lipschitz constants `Lⱼ` of the normalised Jacobian (module docs).
pub fn jacobian_lipschitz(arm: &SerialArm) -> [f64; JOINT_COUNT] {
    let ell = arm.characteristic_length_mm();
    let rho = arm
        .links()
        .iter()
        .map(|l| l.a_mm.abs() + l.d_mm.abs())
        .sum::<f64>()
        + arm.flange().translation.vector.norm()
        + arm.tool().translation.vector.norm();
    let r = rho / ell;
    let moving_axis = ((2.0 * r).powi(2) + 1.0).sqrt();
    let mut out = [0.0; JOINT_COUNT];
    for (j, o) in out.iter_mut().enumerate() {
        let after = (JOINT_COUNT - 1 - j) as f64;
        let upto = (j + 1) as f64;
        *o = (after * moving_axis * moving_axis + upto * r * r).sqrt();
    }
    out
}

/// σ_min of the normalised Jacobian at a sample (the value of
/// [`arm::singularity_measure`], without its determinant), by
/// [`min_singular_value`].
fn sigma(arm: &SerialArm, s: &Sample) -> f64 {
    min_singular_value(&normalised_jacobian(arm, &s.joints_rad))
}

/// The world-frame Jacobian at `q` with its linear rows divided by the arm's
/// characteristic length (dimensionless, as [`arm::singularity_measure`] takes it).
fn normalised_jacobian(arm: &SerialArm, q: &JointVector) -> Matrix6<f64> {
    let mut jn = jacobian(arm, q);
    jn.fixed_view_mut::<3, 6>(0, 0)
        .unscale_mut(arm.characteristic_length_mm());
    jn
}

/// How far below the exact σ_min² [`min_singular_value`] may answer, relative.
pub const SIGMA_CERTIFICATE_RELATIVE: f64 = 1e-9;

/// σ_min of a 6×6 matrix `j`, never above the exact value and at most
/// `SIGMA_CERTIFICATE_RELATIVE / 2` (relative) below it, at a third of an SVD's
/// cost (on the default plan 4 700 instructions a node against 13 700, the Jacobian
/// included).
///
/// The least eigenvalue λ of `G = JᵀJ` is found by inverse iteration, whose Rayleigh
/// quotients ρ fall to λ from above (any unit vector's ρ is ≥ λ): three steps with
/// G itself from the unit vector of G's least diagonal entry, then steps with
/// `G − 0.9ρI`, whose least eigenvalue is far smaller than its others, so that a few
/// steps settle ρ (if that shift is not below λ its Cholesky factorisation fails and
/// the unshifted steps go on). ρ is then certified: with
/// `μ = ρ·(1 − SIGMA_CERTIFICATE_RELATIVE)` a Cholesky factorisation of `G − μI`
/// exists only if every eigenvalue exceeds μ, so λ ∈ (μ, ρ], and √μ is returned. The
/// factorisation is backward stable (it proves `G − μI + E` definite,
/// `‖E‖ ≲ 10 ε ‖G‖`), so the certificate is taken only where that rounding is far
/// inside the interval, λ > 1e-5·trace G; a nearly singular matrix, an iteration
/// that has not settled in 40 steps or a failed certificate fall back to the SVD.
fn min_singular_value(j: &Matrix6<f64>) -> f64 {
    certified_least_eigenvalue(&j.tr_mul(j))
        .map(f64::sqrt)
        .unwrap_or_else(|| j.singular_values().min())
}

/// The certified lower end μ of [`min_singular_value`]'s interval for the least
/// eigenvalue of the symmetric `g`, or `None` where it falls back.
fn certified_least_eigenvalue(g: &Matrix6<f64>) -> Option<f64> {
    let plain = nalgebra::Cholesky::new(*g)?;
    let k = (0..6).min_by(|&a, &b| g[(a, a)].total_cmp(&g[(b, b)]))?;
    let mut x = nalgebra::Vector6::<f64>::zeros();
    x[k] = 1.0;
    // One step with the factor of `G − shift·I`: with (G − shift·I) y = x, the
    // Rayleigh quotient of y for G is shift + yᵀx / yᵀy.
    let step = |chol: &nalgebra::Cholesky<f64, nalgebra::U6>,
                shift: f64,
                x: &mut nalgebra::Vector6<f64>| {
        let y = chol.solve(x);
        let rho = shift + x.dot(&y) / y.norm_squared();
        *x = y.normalize();
        rho
    };
    let mut rho = f64::INFINITY;
    for _ in 0..3 {
        rho = step(&plain, 0.0, &mut x);
    }
    let shift = 0.9 * rho;
    let shifted = nalgebra::Cholesky::new(g - Matrix6::identity() * shift);
    let (chol, shift) = match &shifted {
        Some(c) => (c, shift),
        None => (&plain, 0.0),
    };
    for _ in 0..40 {
        let next = step(chol, shift, &mut x);
        let settled = (rho - next).abs() <= 1e-11 * next;
        rho = next;
        if settled {
            let mu = rho * (1.0 - SIGMA_CERTIFICATE_RELATIVE);
            if mu.is_nan() || mu <= 1e-5 * g.trace() {
                return None;
            }
            return nalgebra::Cholesky::new(g - Matrix6::identity() * mu).map(|_| mu);
        }
    }
    None
}

/// How much of the checks' work [`check_all_with`] may certify instead of evaluating.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// σ_min exactly at nodes [`SINGULARITY_BUDGET`] of Lipschitz motion apart and
    /// certified in between; tool points skipped while their motion bound certifies
    /// them (module docs). What [`check_all`] does.
    Certified,
    /// σ_min evaluated on every Cartesian sample and every tool point evaluated on
    /// every sample: the reference the certified checks are tested against.
    Exhaustive,
}

/// Runs every check on `samples` ([`Evaluation::Certified`]); the earliest failure
/// (by time) wins.
pub fn check_all(
    cell: &Cell,
    nominal: &BowlProfile,
    arm: &SerialArm,
    limits: &Limits,
    samples: &[Sample],
) -> Result<CheckReport, PlanError> {
    check_all_with(cell, nominal, arm, limits, samples, Evaluation::Certified)
}

/// A joint-rate limit (speed or acceleration) checked sample by sample.
struct RateLimit {
    kind: CheckKind,
    /// The limit, rad/s or rad/s² (compared with a relative slack of 1e-9 for rounding).
    limit: f64,
    /// The failure message's verb ("moves at").
    what: &'static str,
    unit: &'static str,
}

impl RateLimit {
    /// Whether [`Self::track`] has anything to do for `rates`: their largest raises
    /// `peak` or breaks the limit (the test `track` starts with).
    #[inline]
    fn matters(&self, rates: &JointVector, peak: &(f64, usize, f64)) -> bool {
        let max = largest_abs(rates);
        !(max <= peak.0 && max <= self.limit * (1.0 + 1e-9))
    }

    /// Raises `peak` (value, joint, time) with sample `s`'s joint rates `rates` and keeps
    /// the first failure. The joints are visited one by one only when the largest rate
    /// raises the peak or breaks the limit.
    fn track(
        &self,
        rates: &JointVector,
        s: &Sample,
        peak: &mut (f64, usize, f64),
        first: &mut Option<PlanError>,
        name: &dyn Fn(usize) -> String,
    ) {
        let slack = self.limit * (1.0 + 1e-9);
        let max = largest_abs(rates);
        if max <= peak.0 && max <= slack {
            return;
        }
        for j in 0..JOINT_COUNT {
            let r = rates[j].abs();
            if r > peak.0 {
                *peak = (r, j, s.time_s);
            }
            if r > slack && first.is_none() {
                *first = Some(fail(
                    self.kind,
                    s.time_s,
                    s.pose(),
                    s.azimuth_rad,
                    r,
                    self.limit,
                    r - self.limit,
                    format!("{} {} {r:.4} {}", name(j), self.what, self.unit),
                ));
            }
        }
    }
}

/// The largest `|xⱼ|`, NaN elements ignored (the joint-by-joint checks ignore them
/// too: every comparison with NaN is false).
#[inline]
fn largest_abs(x: &JointVector) -> f64 {
    let mut m = 0.0f64;
    for j in 0..JOINT_COUNT {
        let a = x[j].abs();
        if a > m {
            m = a;
        }
    }
    m
}

/// Keeps the earliest (by time; on a tie the one found first) of two failures.
fn keep_earliest(slot: &mut Option<PlanError>, e: PlanError) {
    let t = |x: &PlanError| x.check().map_or(f64::INFINITY, |c| c.time_s);
    if slot.as_ref().is_none_or(|old| t(&e) < t(old)) {
        *slot = Some(e);
    }
}

/// [`check_all`] with the choice of [`Evaluation`]. Both give the same outcome (the
/// same failure: check, time, pose, amount) and the same report, except
/// `closest_singularity` and `singularity_lower_bound`, which are over the exactly
/// evaluated samples and the certified bounds respectively.
///
/// The samples are checked in two parts (`split_for_checks`), the later one on a
/// second thread of rayon's pool where it has one (`rayon::join`). Every check is
/// sample by sample or over windows of three samples, which read across the split,
/// and the certificates start afresh in each part, so the parts' results merge into
/// exactly the outcome and report of checking in one part (the earlier part's
/// failure wins; extremes keep the earlier part's on a tie, as the strict
/// comparisons do sample by sample), but for the exactly evaluated σ_min nodes,
/// which are also placed at the split. The split is fixed by the samples, not by
/// the machine, so the report is the same everywhere.
pub fn check_all_with(
    cell: &Cell,
    nominal: &BowlProfile,
    arm: &SerialArm,
    limits: &Limits,
    samples: &[Sample],
    evaluation: Evaluation,
) -> Result<CheckReport, PlanError> {
    let at = split_for_checks(samples);
    let dt = samples
        .get(1)
        .map_or(limits.sample_period_s, |s| s.time_s - samples[0].time_s);
    let part = |range: std::ops::Range<usize>| {
        check_part(cell, nominal, arm, limits, samples, range, dt, evaluation)
    };
    let (early, late) = rayon::join(|| part(0..at), || part(at..samples.len()));
    merge_parts([early, late])
}

/// What [`check_part`] found on one part of a plan's samples: its report and its
/// earliest failure.
pub(crate) type PartCheck = (CheckReport, Option<PlanError>);

/// The outcome of checking a plan whose samples were checked in parts, given in
/// time order: the earliest part's failure if any; else the report over all of
/// them. Extremes use the checks' own strict comparisons, so on a tie the earlier
/// part's sample stays, as sample by sample.
pub(crate) fn merge_parts(
    parts: impl IntoIterator<Item = PartCheck>,
) -> Result<CheckReport, PlanError> {
    let mut merged: Option<CheckReport> = None;
    for (r, first) in parts {
        if let Some(e) = first {
            return Err(e);
        }
        let Some(report) = merged.as_mut() else {
            merged = Some(r);
            continue;
        };
        if r.peak_joint_speed.0 > report.peak_joint_speed.0 {
            report.peak_joint_speed = r.peak_joint_speed;
        }
        if r.peak_joint_acceleration.0 > report.peak_joint_acceleration.0 {
            report.peak_joint_acceleration = r.peak_joint_acceleration;
        }
        if r.closest_joint_limit.0 < report.closest_joint_limit.0 {
            report.closest_joint_limit = r.closest_joint_limit;
        }
        if r.closest_singularity.0 < report.closest_singularity.0 {
            report.closest_singularity = r.closest_singularity;
        }
        if r.least_body_clearance.0 < report.least_body_clearance.0 {
            report.least_body_clearance = r.least_body_clearance;
        }
        report.singularity_lower_bound = report
            .singularity_lower_bound
            .min(r.singularity_lower_bound);
        report.worst_contact_gap_mm = report.worst_contact_gap_mm.min(r.worst_contact_gap_mm);
    }
    Ok(merged.unwrap_or_else(empty_report))
}

/// The report of checking no samples: nothing found yet.
fn empty_report() -> CheckReport {
    CheckReport {
        peak_joint_speed: (0.0, 0, 0.0),
        peak_joint_acceleration: (0.0, 0, 0.0),
        closest_joint_limit: (f64::INFINITY, 0, 0.0),
        closest_singularity: (f64::INFINITY, 0.0),
        singularity_lower_bound: f64::INFINITY,
        least_body_clearance: (f64::INFINITY, 0.0),
        worst_contact_gap_mm: 0.0,
    }
}

/// Where [`check_all_with`] splits the samples: the first sample of the later part,
/// chosen so that each part holds about half of the samples the expensive checks
/// evaluate (Cartesian samples that are not mirrors; the others are limit and rate
/// checks only, or skipped as holds).
pub(crate) fn split_for_checks(samples: &[Sample]) -> usize {
    let evaluated = |s: &Sample| s.motion == Motion::Cartesian && s.mirror_of.is_none();
    let total = samples.iter().filter(|s| evaluated(s)).count();
    let mut seen = 0;
    for (k, s) in samples.iter().enumerate() {
        if evaluated(s) {
            seen += 1;
            if 2 * seen > total {
                return k;
            }
        }
    }
    samples.len()
}

/// Every check on the samples `range` of `samples` (the windows of the rate checks
/// read the neighbours outside it; the certificates start at `range.start`; `dt` the
/// sample period, s): the part's report and its earliest failure.
#[allow(clippy::too_many_arguments)]
pub(crate) fn check_part(
    cell: &Cell,
    nominal: &BowlProfile,
    arm: &SerialArm,
    limits: &Limits,
    samples: &[Sample],
    range: std::ops::Range<usize>,
    dt: f64,
    evaluation: Evaluation,
) -> PartCheck {
    let mut failures: Vec<PlanError> = Vec::new();
    let mut report = empty_report();
    let name = |j: usize| format!("joint {} ({})", j + 1, arm.joint_names()[j]);

    // Joint limits with margin. A sample whose least margin does not lower the
    // closest approach and keeps the required margin is passed over with one
    // comparison; otherwise its joints are visited in order, as always.
    let lims = arm.limits();
    let mut first_limit: Option<PlanError> = None;
    for k in range.clone() {
        let s = &samples[k];
        let q = &s.joints_rad;
        // A sample with the joints of the one before (a hold) has its margins: they
        // cannot lower the closest approach (strict `<`) and fail only where the
        // earlier sample already did.
        if k > 0 && *q == samples[k - 1].joints_rad {
            continue;
        }
        // A NaN margin passes both comparisons below in the joint-by-joint visit too,
        // so ignoring it here changes nothing.
        let mut least = f64::INFINITY;
        for (j, l) in lims.iter().enumerate() {
            let m = (q[j] - l.min_rad).min(l.max_rad - q[j]);
            if m < least {
                least = m;
            }
        }
        if least >= report.closest_joint_limit.0 && least >= limits.joint_margin_rad {
            continue;
        }
        for (j, &l) in lims.iter().enumerate() {
            let q = s.joints_rad[j];
            let margin = (q - l.min_rad).min(l.max_rad - q);
            if margin < report.closest_joint_limit.0 {
                report.closest_joint_limit = (margin, j, s.time_s);
            }
            if margin < limits.joint_margin_rad && first_limit.is_none() {
                first_limit = Some(fail(
                    CheckKind::JointLimits,
                    s.time_s,
                    s.pose(),
                    s.azimuth_rad,
                    margin,
                    limits.joint_margin_rad,
                    limits.joint_margin_rad - margin,
                    format!(
                        "{} at {:.4} rad is {:.4} rad from its limit [{}, {}]",
                        name(j),
                        q,
                        margin,
                        l.min_rad,
                        l.max_rad
                    ),
                ));
            }
        }
    }
    failures.extend(first_limit);

    // Joint speed and acceleration by finite differences; as above, a sample is
    // visited joint by joint only when its largest value raises the peak or breaks
    // the limit.
    let mut first_speed: Option<PlanError> = None;
    let mut first_accel: Option<PlanError> = None;
    let speed = RateLimit {
        kind: CheckKind::JointSpeed,
        limit: limits.joint_speed_rad_s,
        what: "moves at",
        unit: "rad/s",
    };
    let accel = RateLimit {
        kind: CheckKind::JointAcceleration,
        limit: limits.joint_acceleration_rad_s2,
        what: "accelerates at",
        unit: "rad/s²",
    };
    // Where the joints stand still the rates are exactly 0: they raise no peak (it
    // starts at 0, raised by strict `>`) and break no limit that is not negative.
    let still = |k: usize| samples[k].joints_rad == samples[k - 1].joints_rad;
    let zero_passes = |l: &RateLimit| l.limit.is_nan() || l.limit >= 0.0;
    let skip_still = zero_passes(&speed) && zero_passes(&accel);
    for k in range.start.max(1)..range.end {
        // Speed 0 at k, and acceleration 0 when k + 1 stands too (or has none).
        if skip_still && still(k) && (k + 1 == samples.len() || still(k + 1)) {
            continue;
        }
        let v = (samples[k].joints_rad - samples[k - 1].joints_rad) / dt;
        if speed.matters(&v, &report.peak_joint_speed) {
            speed.track(
                &v,
                &samples[k],
                &mut report.peak_joint_speed,
                &mut first_speed,
                &name,
            );
        }
        if k + 1 < samples.len() {
            let a = (samples[k + 1].joints_rad - samples[k].joints_rad * 2.0
                + samples[k - 1].joints_rad)
                / (dt * dt);
            let peak = &mut report.peak_joint_acceleration;
            if accel.matters(&a, peak) {
                accel.track(&a, &samples[k], peak, &mut first_accel, &name);
            }
        }
    }
    failures.extend(first_speed);
    failures.extend(first_accel);

    failures.extend(check_singularity(
        arm,
        limits,
        samples,
        range.clone(),
        evaluation,
        &mut report,
    ));
    failures.extend(check_clearance(
        cell,
        nominal,
        samples,
        range,
        evaluation,
        &mut report,
    ));
    let first = failures.into_iter().min_by(|a, b| {
        let ta = a.check().map_or(f64::INFINITY, |c| c.time_s);
        let tb = b.check().map_or(f64::INFINITY, |c| c.time_s);
        ta.total_cmp(&tb)
    });
    (report, first)
}

/// The singularity check on the Cartesian runs within `range` (mirrors reuse their
/// source; a run crossing the range's ends is cut there): the earliest
/// sample whose σ_min is below the threshold, if any; fills the report's
/// `closest_singularity` and `singularity_lower_bound`.
fn check_singularity(
    arm: &SerialArm,
    limits: &Limits,
    samples: &[Sample],
    range: std::ops::Range<usize>,
    evaluation: Evaluation,
    report: &mut CheckReport,
) -> Option<PlanError> {
    let lip = jacobian_lipschitz(arm);
    let mut first_sing: Option<PlanError> = None;
    let threshold = limits.min_singular_value;
    let mut d: Vec<f64> = Vec::new();
    let mut nodes: Vec<usize> = Vec::new();
    let mut sig: Vec<f64> = Vec::new();
    let mut k = range.start;
    while k < range.end {
        if samples[k].motion != Motion::Cartesian || samples[k].mirror_of.is_some() {
            k += 1;
            continue;
        }
        let start = k;
        while k < range.end
            && samples[k].motion == Motion::Cartesian
            && samples[k].mirror_of.is_none()
        {
            k += 1;
        }
        let run = &samples[start..k];
        // Prefix sums of Σⱼ Lⱼ|Δqⱼ| along the run.
        d.clear();
        d.push(0.0);
        for w in run.windows(2) {
            let dq = w[1].joints_rad - w[0].joints_rad;
            let inc: f64 = (0..JOINT_COUNT).map(|j| lip[j] * dq[j].abs()).sum();
            d.push(d.last().copied().unwrap_or(0.0) + inc);
        }
        // Nodes: the run's ends, and the first sample after each SINGULARITY_BUDGET of
        // bound (every sample when exhaustive).
        nodes.clear();
        nodes.push(0);
        for i in 1..run.len() {
            let last = *nodes.last().unwrap_or(&0);
            if evaluation == Evaluation::Exhaustive
                || d[i] - d[last] >= SINGULARITY_BUDGET
                || i + 1 == run.len()
            {
                nodes.push(i);
            }
        }
        sig.clear();
        sig.extend(nodes.iter().map(|&i| sigma(arm, &run[i])));
        let mut consider = |i: usize, value: f64, exact: bool| {
            let s = &run[i];
            if exact && value < report.closest_singularity.0 {
                report.closest_singularity = (value, s.time_s);
            }
            if value < report.singularity_lower_bound {
                report.singularity_lower_bound = value;
            }
            if exact && value < threshold {
                keep_earliest(
                    &mut first_sing,
                    fail(
                        CheckKind::Singularity,
                        s.time_s,
                        s.pose(),
                        s.azimuth_rad,
                        value,
                        threshold,
                        threshold - value,
                        format!(
                            "σ_min of the Jacobian is {value:.4} (joint 5 at {:.4} rad; the wrist is singular at joint 5 = 0, the shoulder with the wrist centre on the joint-1 axis, the elbow at full stretch)",
                            s.joints_rad[4]
                        ),
                    ),
                );
            }
        };
        for (n, &i) in nodes.iter().enumerate() {
            consider(i, sig[n], true);
        }
        for n in 0..nodes.len().saturating_sub(1) {
            let (a, b) = (nodes[n], nodes[n + 1]);
            for i in a + 1..b {
                let lb = (sig[n] - (d[i] - d[a])).max(sig[n + 1] - (d[b] - d[i]));
                if lb < threshold {
                    let exact = sigma(arm, &run[i]);
                    consider(i, exact, true);
                } else {
                    consider(i, lb, false);
                }
            }
        }
    }
    first_sing
}

/// How far outside the pad's footprint (mm) an edge point may lie and still be
/// counted under the pad by [`edge_behind_face`]: its footprint test resolves to this.
pub const EDGE_FOOTPRINT_TOLERANCE_MM: f64 = 1e-9;

/// Where the rim's inside edge lies deepest behind a pad's face: the least
/// `δ(ψ) = (K(ψ) − C)·u` over the edge points `K(ψ) = (R cos ψ, R sin ψ, H)` (bowl
/// frame, R the rim radius, H the depth) whose projection onto the pad's plane lies
/// in the disc (in-plane distance `w(ψ) ≤ ρ` from the centre C, to
/// [`EDGE_FOOTPRINT_TOLERANCE_MM`]; u the pad's unit normal, from the pad into the
/// work) and which lie at most `slab_mm` behind the face (`δ ≥ −slab_mm`: deeper,
/// the edge is behind the pad itself, among the bodies the body check covers).
/// Returns `(δ, ψ)` when that least `δ` is negative (the edge is behind the face: the
/// pad cuts the rim's corner by `−δ` mm), `None` when no such edge point exists.
///
/// Method, exact but for the footprint's resolution: `δ` is the sinusoid
/// `a cos ψ + b sin ψ + e` (`a = R u_x`, `b = R u_y`, `e = (H − C_z)u_z − C_x u_x −
/// C_y u_y`), least at ψ* with `(cos ψ*, sin ψ*) ∝ −(u_x, u_y)`, `δ(ψ* ± t) =
/// e − |(a, b)| cos t`, increasing from there on both sides, so on each side the least `δ` over the footprint is at the
/// first point from ψ* (among those with `−slab ≤ δ < 0`, a closed-form arc) that
/// lies in the footprint. `f(ψ) = w² − ρ² = |K − C|² − δ² − ρ²` is a trigonometric
/// polynomial of degree 2, `A₀ + A₁cos ψ + B₁sin ψ + A₂cos 2ψ + B₂sin 2ψ`, so
/// `|f''| ≤ M = |A₁| + |B₁| + 4(|A₂| + |B₂|)`, and from a point outside the footprint
/// `f(ψ + t) ≥ f + f′t − Mt²/2` is positive until
/// `t = (f′ + √(f′² + 2Mf))/M`: each side is marched by such steps, none of which can
/// pass over a footprint point, until `w ≤ ρ + tolerance` or the arc ends. A pad away
/// from the rim is rejected first by the distance from C to the edge circle (one
/// square root).
pub fn edge_behind_face(
    profile: &BowlProfile,
    c: &Vector3<f64>,
    u: &Vector3<f64>,
    rho: f64,
    slab_mm: f64,
) -> Option<(f64, f64)> {
    let (big_r, h) = (profile.rim_radius(), profile.depth());
    // Plain roots and arm's atan2 (a few ulp of libm's): millimetre-sized inputs
    // cannot overflow, and the planner calls this on every sample near the rim.
    let rc = (c.x * c.x + c.y * c.y).sqrt();
    let dz = h - c.z;
    // An edge point under the pad's slab is within √(ρ² + slab²) of C.
    let near2 = (rc - big_r) * (rc - big_r) + dz * dz;
    if near2.is_nan() || near2 > rho * rho + slab_mm * slab_mm {
        return None;
    }
    let (a, b) = (big_r * u.x, big_r * u.y);
    let e = dz * u.z - c.x * u.x - c.y * u.y;
    let amp = (a * a + b * b).sqrt();
    // δ over the circle lies in [e − amp, e + amp]; the arc of interest has
    // −slab ≤ δ < 0, i.e. cos(ψ − ψ*) between (e + slab)/amp and e/amp.
    let least = e - amp;
    if least.is_nan() || least >= 0.0 || amp <= 0.0 {
        return None;
    }
    let psi_star = arm::math::atan2(-b, -a);
    let from = if e - amp >= -slab_mm {
        0.0
    } else {
        ((e + slab_mm) / amp).clamp(-1.0, 1.0).acos()
    };
    let to = (e / amp).clamp(-1.0, 1.0).acos();
    // The window of ψ with |K(ψ) − C|² = R² + r_C² + dz² − 2R·r_C·cos(ψ − ψ_C) within
    // the slab's reach: each side's arc is marched only where it overlaps it.
    let reach2 = rho * rho + slab_mm * slab_mm;
    let psi_c = arm::math::atan2(c.y, c.x);
    let cos_half = (big_r * big_r + rc * rc + dz * dz - reach2) / (2.0 * big_r * rc);
    let half = if 2.0 * big_r * rc > 1e-12 && cos_half > -1.0 {
        cos_half.min(1.0).acos()
    } else {
        PI
    };
    // f = w² − ρ² as a trigonometric polynomial.
    let a0 = big_r * big_r + rc * rc + dz * dz - rho * rho - e * e - 0.5 * (a * a + b * b);
    let (a1, b1) = (
        -2.0 * big_r * c.x - 2.0 * a * e,
        -2.0 * big_r * c.y - 2.0 * b * e,
    );
    let (a2, b2) = (-0.5 * (a * a - b * b), -a * b);
    let bend = a1.abs() + b1.abs() + 4.0 * (a2.abs() + b2.abs());
    let tol = 2.0 * rho * EDGE_FOOTPRINT_TOLERANCE_MM;
    let f_and_slope = |psi: f64| {
        let (s1, c1) = arm::math::sin_cos(psi);
        let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
        (
            a0 + a1 * c1 + b1 * s1 + a2 * c2 + b2 * s2,
            -a1 * s1 + b1 * c1 - 2.0 * a2 * s2 + 2.0 * b2 * c2,
        )
    };
    let mut best: Option<(f64, f64)> = None;
    // (side, t from, t to) with ψ = ψ* + side·t: the overlaps of each side's arc
    // [from, to] with the window, whose centre lies at t = side·(ψ_C − ψ*) (mod 2π).
    let mut runs: [(f64, f64, f64); 6] = [(0.0, 1.0, 0.0); 6];
    let mut n_runs = 0;
    for side in [1.0f64, -1.0] {
        let centre = side * (psi_c - psi_star);
        for k in [-1.0, 0.0, 1.0] {
            let m = centre + k * std::f64::consts::TAU;
            let (lo, hi) = (from.max(m - half), to.min(m + half));
            if lo <= hi && n_runs < runs.len() {
                runs[n_runs] = (side, lo, hi);
                n_runs += 1;
            }
        }
    }
    for &(side, from, to) in &runs[..n_runs] {
        let mut t = from;
        while t <= to {
            let psi = psi_star + side * t;
            let (f, slope) = f_and_slope(psi);
            if f <= tol {
                let d = e - amp * t.cos();
                if d < 0.0 && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, psi));
                }
                break;
            }
            // Along this side f changes at `side · slope` per radian.
            let g1 = side * slope;
            let step = if bend > 0.0 {
                (g1 + (g1 * g1 + 2.0 * bend * f).sqrt()) / bend
            } else if g1 < 0.0 {
                -f / g1
            } else {
                f64::INFINITY
            };
            // A step below the representable spacing of t cannot make progress: the
            // footprint's edge is grazed here to within the rounding of ψ.
            let next = t + step;
            if next.is_nan() || next <= t {
                let d = e - amp * t.cos();
                if d < 0.0 && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, psi));
                }
                break;
            }
            t = next;
        }
    }
    best
}

/// [`crate::surface::gap_lower_bound`] (module docs, "Tool clearance").
#[inline]
fn clearance_lower_bound(p: &BowlProfile, q: &Vector3<f64>) -> f64 {
    crate::surface::gap_lower_bound(p, q)
}

/// Margin (mm) a certificate must keep over what it has to prove, for the rounding
/// of the points' coordinates and of the bounds (≈ 1e-13 mm at these sizes).
const CERTIFICATE_SLACK_MM: f64 = 1e-9;

/// One clearance sample point, fixed in the tool frame: `tcp − along·u + (c·e1 + s·e2)·radius`.
#[derive(Clone, Copy, Debug)]
struct ToolPoint {
    /// Index of the tool body, or `None` for the pad (rim and centre).
    body: Option<usize>,
    along: f64,
    c: f64,
    s: f64,
    radius: f64,
}

impl ToolPoint {
    /// The point's position for the tool point `tcp` and tool axes `u`, `e1`, `e2`, by
    /// the same operations as the clearance checks always used.
    #[inline]
    fn at(
        &self,
        tcp: &Vector3<f64>,
        u: &Vector3<f64>,
        e1: &Vector3<f64>,
        e2: &Vector3<f64>,
    ) -> Vector3<f64> {
        if self.body.is_none() {
            if self.radius == 0.0 {
                *tcp
            } else {
                tcp + (e1 * self.c + e2 * self.s) * self.radius
            }
        } else {
            let c = tcp - u * self.along;
            c + (e1 * self.c + e2 * self.s) * self.radius
        }
    }
}

/// Points of the clearance check sharing one certificate bookkeeping: a circle of
/// points (the pad with its centre, or one end circle of a body).
struct PointGroup {
    /// The points' indices.
    range: std::ops::Range<usize>,
    /// The most any of them is from the tool point, mm: it moves at most this much per
    /// radian the tool turns.
    lever: f64,
}

/// The clearance check (module docs) on the samples `range` (its certificates start
/// at the range's first sample): the earliest failing sample, if any; fills the
/// report's `least_body_clearance` and `worst_contact_gap_mm`.
fn check_clearance(
    cell: &Cell,
    nominal: &BowlProfile,
    samples: &[Sample],
    range: std::ops::Range<usize>,
    evaluation: Evaluation,
    report: &mut CheckReport,
) -> Option<PlanError> {
    let origin = cell.bowl_origin_mm();
    let h = nominal.depth();
    let tool = &cell.tool;
    let reach = tool.bodies.iter().map(|b| b.to_mm).fold(0.0f64, f64::max);
    let rmax = tool
        .bodies
        .iter()
        .map(|b| b.radius_mm)
        .fold(tool.contact_radius_mm(), f64::max);
    let mut first_clear: Option<PlanError> = None;
    // The points, in the order the checks visit them: the pad's centre and 16 rim
    // points (a ball is checked at its centre, without certificates), then 8 points
    // on each end circle of every body.
    let mut points: Vec<ToolPoint> = Vec::new();
    let mut groups: Vec<PointGroup> = Vec::new();
    let ball = match tool.contact {
        ContactShape::Pad { radius_mm } => {
            points.push(ToolPoint {
                body: None,
                along: 0.0,
                c: 0.0,
                s: 0.0,
                radius: 0.0,
            });
            for (c, s) in unit_ring(16) {
                points.push(ToolPoint {
                    body: None,
                    along: 0.0,
                    c,
                    s,
                    radius: radius_mm,
                });
            }
            groups.push(PointGroup {
                range: 0..points.len(),
                lever: radius_mm,
            });
            None
        }
        ContactShape::Ball { radius_mm } => Some(radius_mm),
    };
    let n_pad = points.len();
    let n_pad_groups = groups.len();
    let pad_radius = match tool.contact {
        ContactShape::Pad { radius_mm } => Some(radius_mm),
        ContactShape::Ball { .. } => None,
    };
    // The pad's own thickness: the face to the nearest body behind it (deeper, the
    // edge is among the bodies, which their check covers).
    let edge_slab = tool
        .bodies
        .iter()
        .map(|b| b.from_mm)
        .fold(f64::INFINITY, f64::min)
        .min(tool.contact_radius_mm());
    let body_ring = unit_ring(8);
    for (k, b) in tool.bodies.iter().enumerate() {
        for along in [b.from_mm, b.to_mm] {
            let first = points.len();
            for &(c, s) in &body_ring {
                points.push(ToolPoint {
                    body: Some(k),
                    along,
                    c,
                    s,
                    radius: b.radius_mm,
                });
            }
            groups.push(PointGroup {
                range: first..points.len(),
                lever: along.hypot(b.radius_mm),
            });
        }
    }
    // Certificates (never when exhaustive): point i of group g is certified to have a
    // gap ≥ `floor` at a sample where `key[i] − moved − lever_g·turned ≥ floor`, with
    // `key[i]` its lower bound plus the same motion measure at its last evaluation,
    // `moved` and `turned` the cumulative translation (mm) and rotation (rad) bounds;
    // `least[g]` is the least key of group g, which certifies it as a whole.
    let certify = evaluation == Evaluation::Certified;
    let mut key = vec![f64::NEG_INFINITY; points.len()];
    let mut least = vec![f64::NEG_INFINITY; groups.len()];
    let (mut moved_mm, mut turned_rad) = (0.0f64, 0.0f64);
    let mut frame: Option<([f64; 3], Matrix3<f64>)> = None;
    for k in range.clone() {
        let s = &samples[k];
        if k > range.start {
            let prev = &samples[k - 1];
            // A sample that stays (a hold, a world-mode run's orientation) adds exactly
            // 0 to the non-negative sums, which the root and the wrapping can skip.
            let step = s.sp_mm - prev.sp_mm;
            if step != Vector3::zeros() {
                moved_mm += step.norm();
            }
            let d = [0, 1, 2].map(|i| s.yaw_pitch_roll[i] - prev.yaw_pitch_roll[i]);
            if d != [0.0; 3] {
                turned_rad += d
                    .iter()
                    .map(|&d| {
                        // |wrap(d)| is |d| for |d| ≤ π.
                        if d.abs() <= PI {
                            d.abs()
                        } else {
                            arm::math::wrap_angle(d).abs()
                        }
                    })
                    .sum::<f64>();
            }
        }
        if s.motion == Motion::Hold || s.mirror_of.is_some() {
            continue;
        }
        if let Some(rho) = pad_radius {
            let tcp = s.sp_mm - origin;
            let [yaw, pitch, roll] = s.yaw_pitch_roll;
            // Only the pressing direction is needed; the full rotation is computed below
            // only where the rim's edge is near (the reject inside needs just the centre).
            // `edge_behind_face`'s own reject, computed the same way.
            let near_edge = {
                let big_r = nominal.rim_radius();
                let (dr, dz) = ((tcp.x * tcp.x + tcp.y * tcp.y).sqrt() - big_r, h - tcp.z);
                dr * dr + dz * dz <= rho * rho + edge_slab * edge_slab
            };
            if near_edge {
                let m = match frame {
                    Some((ypr, m)) if ypr == s.yaw_pitch_roll => m,
                    _ => {
                        let m = *rotation_from_yaw_pitch_roll(yaw, pitch, roll).matrix();
                        frame = Some((s.yaw_pitch_roll, m));
                        m
                    }
                };
                let u: Vector3<f64> = m.column(0).into();
                let allowed = if s.expected_contact {
                    -CONTACT_TOLERANCE_MM
                } else {
                    0.0
                };
                if let Some((d, psi)) = edge_behind_face(nominal, &tcp, &u, rho, edge_slab) {
                    if s.expected_contact && d < report.worst_contact_gap_mm {
                        report.worst_contact_gap_mm = d;
                    }
                    if d < allowed && first_clear.is_none() {
                        first_clear = Some(fail(
                            CheckKind::ToolClearance,
                            s.time_s,
                            s.pose(),
                            s.azimuth_rad,
                            d,
                            allowed,
                            allowed - d,
                            format!(
                                "the {} pad's face is {:.4} mm behind the rim's inside edge (at the edge's azimuth {psi:.4} rad, bowl frame), between its checked rim points",
                                tool.name, -d
                            ),
                        ));
                    }
                }
            }
        }
        let motion = |g: usize| moved_mm + groups[g].lever * turned_rad;
        let body_floor = report.least_body_clearance.0.max(0.0) + CERTIFICATE_SLACK_MM;
        let floor_of = |g: usize| {
            if g < n_pad_groups {
                CERTIFICATE_SLACK_MM
            } else {
                body_floor
            }
        };
        if certify
            && ball.is_none()
            && (0..groups.len()).all(|g| least[g] - motion(g) >= floor_of(g))
        {
            continue;
        }
        // Wholly above the rim plane (the test below, skipped as below) with the tool
        // axis unknown: no body point is lower than `tcp.z − reach − rmax` (|u| = 1;
        // the slack covers u's rounding), so that height alone may clear it before the
        // rotation is computed.
        let tcp = s.sp_mm - origin;
        if tcp.z - reach * (1.0 + 1e-12) - rmax > h + 1.0 + CERTIFICATE_SLACK_MM {
            continue;
        }
        // The rotation, reused while the orientation stays the same.
        let m = match frame {
            Some((ypr, m)) if ypr == s.yaw_pitch_roll => m,
            _ => {
                let [yaw, pitch, roll] = s.yaw_pitch_roll;
                let m = *rotation_from_yaw_pitch_roll(yaw, pitch, roll).matrix();
                frame = Some((s.yaw_pitch_roll, m));
                m
            }
        };
        let u: Vector3<f64> = m.column(0).into();
        let e1: Vector3<f64> = m.column(1).into();
        let e2: Vector3<f64> = m.column(2).into();
        let back = tcp - u * reach;
        if tcp.z.min(back.z) - rmax > h + 1.0 {
            continue;
        }
        let allowed = if s.expected_contact {
            -CONTACT_TOLERANCE_MM
        } else {
            0.0
        };
        // The contact shape's least gap where it matters: rim points at or above the
        // rim plane (gap ≥ 0) and points certified clear (gap > 0) are not evaluated,
        // so a least gap below 0 (a failure, or a new worst contact gap) is exact.
        let g = match ball {
            // The ball's centre is a radius away from the surface, where the gap's
            // first-order distance is off by tenths of a millimetre (13.29 for 12.70
            // on the default wall): its exact distance instead.
            Some(radius_mm) => {
                nominal.closest(tcp.x.hypot(tcp.y), tcp.z).signed_distance - radius_mm
            }
            None => {
                let mut best = f64::INFINITY;
                let d = motion(0);
                if !(certify && least[0] - d >= CERTIFICATE_SLACK_MM) {
                    for i in 0..n_pad {
                        if certify && key[i] - d >= CERTIFICATE_SLACK_MM {
                            continue;
                        }
                        let q = points[i].at(&tcp, &u, &e1, &e2);
                        if certify {
                            key[i] = clearance_lower_bound(nominal, &q) + d;
                        }
                        if q.z >= h {
                            continue;
                        }
                        best = best.min(gap3(nominal, &q));
                    }
                    if certify {
                        least[0] = key[..n_pad].iter().copied().fold(f64::INFINITY, f64::min);
                    }
                }
                best
            }
        };
        if s.expected_contact && g < report.worst_contact_gap_mm {
            report.worst_contact_gap_mm = g;
        }
        if g < allowed && first_clear.is_none() {
            let pose = arm::pose::pose_from_parts(&m, tcp);
            let exact =
                crate::contact::pad_signed_distance(nominal, &pose, tool.contact_radius_mm(), 720);
            first_clear = Some(fail(
                CheckKind::ToolClearance,
                s.time_s,
                s.pose(),
                s.azimuth_rad,
                g,
                allowed,
                allowed - g,
                format!(
                    "the {} contact shape is {:.4} mm below the nominal surface (exact pad signed distance {exact:.4} mm)",
                    tool.name, -g
                ),
            ));
        }
        for grp in n_pad_groups..groups.len() {
            let d = motion(grp);
            // A certified point's gap is above the least clearance found so far (and
            // above 0), so it can neither fail nor lower it.
            let floor = |least_clearance: f64| least_clearance.max(0.0) + CERTIFICATE_SLACK_MM;
            if certify && least[grp] - d >= floor(report.least_body_clearance.0) {
                continue;
            }
            for i in groups[grp].range.clone() {
                let least_clearance = report.least_body_clearance.0;
                if certify && key[i] - d >= floor(least_clearance) {
                    continue;
                }
                let p = points[i].at(&tcp, &u, &e1, &e2);
                if certify {
                    key[i] = clearance_lower_bound(nominal, &p) + d;
                }
                // Above the rim plane the gap is a distance to the rim's top face or
                // one of its edges, so at least the height above that plane (and never
                // negative): such a point can neither fail nor lower the least
                // clearance when that height already reaches it, and its (libm hypot)
                // gap is skipped.
                if p.z >= h && p.z - h >= least_clearance {
                    continue;
                }
                let g = gap3(nominal, &p);
                if g < least_clearance {
                    report.least_body_clearance = (g, s.time_s);
                }
                if g < 0.0 && first_clear.is_none() {
                    let b = points[i].body.unwrap_or(0);
                    first_clear = Some(fail(
                        CheckKind::ToolClearance,
                        s.time_s,
                        s.pose(),
                        s.azimuth_rad,
                        g,
                        0.0,
                        -g,
                        format!(
                            "the {} is {:.3} mm inside the bowl's wood",
                            tool.bodies[b].name, -g
                        ),
                    ));
                }
            }
            if certify {
                least[grp] = key[groups[grp].range.clone()]
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
            }
        }
    }
    first_clear
}

/// Gap of a bowl-frame point to the profile ([`crate::surface::gap`]).
#[inline]
fn gap3(profile: &BowlProfile, q: &Vector3<f64>) -> f64 {
    crate::surface::gap(profile, (q.x * q.x + q.y * q.y).sqrt(), q.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::gap;
    use cell::BowlDimensions;
    use proptest::prelude::*;

    fn profiles() -> [BowlProfile; 3] {
        [
            BowlProfile::new(BowlDimensions::NOMINAL).unwrap(),
            BowlProfile::new(BowlDimensions {
                flat_diameter: 0.0,
                ..BowlDimensions::NOMINAL
            })
            .unwrap(),
            BowlProfile::new(BowlDimensions {
                rim_diameter: 300.0,
                depth: 60.0,
                ..BowlDimensions::NOMINAL
            })
            .unwrap(),
        ]
    }

    proptest! {
        /// Property: the clearance bound is a lower bound on the gap wherever it is
        /// positive (so a point with a positive bound is not in the wood), and it is
        /// 1-Lipschitz, which the motion certificates rely on; over the air, the
        /// wall, the flat, the rim and beyond the outer wall, on a deep, a flat-less
        /// and a shallow bowl.
        #[test]
        fn clearance_bound_is_below_the_gap_and_one_lipschitz(
            x in -300.0f64..300.0, y in -300.0f64..300.0, z in -80.0f64..400.0,
            dx in -20.0f64..20.0, dy in -20.0f64..20.0, dz in -20.0f64..20.0,
        ) {
            for prof in profiles() {
                let p = Vector3::new(x, y, z);
                let lb = clearance_lower_bound(&prof, &p);
                let g = gap(&prof, x.hypot(y), z);
                if lb > 0.0 {
                    prop_assert!(g >= lb - 1e-9, "{p}: gap {g} below the bound {lb}");
                }
                if g < 0.0 {
                    prop_assert!(lb <= 0.0, "{p}: gap {g} but bound {lb}");
                }
                let q = p + Vector3::new(dx, dy, dz);
                let lq = clearance_lower_bound(&prof, &q);
                prop_assert!((lb - lq).abs() <= (q - p).norm() + 1e-9, "{p} {q}: {lb} {lq}");
            }
        }
    }

    /// Property: [`edge_behind_face`] finds what a dense scan of the edge circle finds
    /// (the least `(K − C)·u` over edge points in the footprint and the slab, 400 000
    /// points around the circle, then the best one's neighbourhood scanned finer), on
    /// pads near the rim at many positions and tilts; and nothing where the scan finds
    /// nothing behind the face.
    #[test]
    fn the_edge_depth_is_the_dense_scans() {
        let prof = BowlProfile::new(BowlDimensions::NOMINAL).unwrap();
        let (big_r, h) = (prof.rim_radius(), prof.depth());
        let (rho, slab) = (38.0, 12.0);
        let scan = |c: &Vector3<f64>, u: &Vector3<f64>, lo: f64, hi: f64, n: usize| {
            let mut best: Option<(f64, f64)> = None;
            for i in 0..=n {
                let psi = lo + (hi - lo) * i as f64 / n as f64;
                let k = Vector3::new(big_r * psi.cos(), big_r * psi.sin(), h);
                let d = k - c;
                let delta = d.dot(u);
                let w = (d - u * delta).norm();
                if w <= rho && delta >= -slab && delta < 0.0 && best.is_none_or(|b| delta < b.0) {
                    best = Some((delta, psi));
                }
            }
            best
        };
        let mut compared = 0;
        for az in [0.0f64, 0.7, -2.0] {
            for tilt_deg in [10.0f64, 30.0, 45.0, 70.0, 89.0] {
                for yaw_deg in [0.0f64, 20.0, -50.0] {
                    for (dr, dz) in [
                        (-30.0, -5.0),
                        (-20.0, 2.0),
                        (-10.0, 10.0),
                        (5.0, 3.0),
                        (-35.0, -15.0),
                    ] {
                        let t = tilt_deg.to_radians();
                        let yw = az + yaw_deg.to_radians();
                        let u = Vector3::new(t.sin() * yw.cos(), t.sin() * yw.sin(), -t.cos());
                        let c =
                            Vector3::new((big_r + dr) * az.cos(), (big_r + dr) * az.sin(), h + dz);
                        let got = edge_behind_face(&prof, &c, &u, rho, slab);
                        let coarse = scan(&c, &u, -PI, PI, 400_000);
                        match (got, coarse) {
                            (None, None) => {}
                            (Some((d, psi)), Some((ds, ps))) => {
                                let step = std::f64::consts::TAU / 400_000.0;
                                let fine = scan(&c, &u, ps - step, ps + step, 20_000).unwrap();
                                assert!(d <= ds + 1e-9, "{c} {u}: {d} at {psi} vs scan {ds}");
                                assert!((d - fine.0).abs() < 1e-6, "{c} {u}: {d} vs {fine:?}");
                                compared += 1;
                            }
                            (g, sc) => {
                                // Only a sliver thinner than the scan's spacing may differ.
                                let d = g.or(sc).unwrap().0;
                                assert!(d > -1e-4, "{c} {u}: {g:?} vs scan {sc:?}");
                            }
                        }
                    }
                }
            }
        }
        assert!(
            compared > 20,
            "{compared} poses with the edge behind the face"
        );
    }

    /// Property: the bound is tight where the certificates need it: on a nominal
    /// bowl's flat it is the height above the flat, on the wall within 1 mm of the
    /// distance to the surface for points within 10 mm of it.
    #[test]
    fn clearance_bound_is_tight_near_the_surface() {
        let prof = BowlProfile::new(BowlDimensions::NOMINAL).unwrap();
        for k in 0..100 {
            let z = 0.1 + k as f64 * 0.5;
            let lb = clearance_lower_bound(&prof, &Vector3::new(10.0, 5.0, z));
            assert!((lb - z).abs() < 1e-9 || lb <= z, "{z}: {lb}");
            assert!(lb > z - 1.0, "{z}: {lb}");
        }
        for k in 0..=50 {
            let t = k as f64 / 50.0 * std::f64::consts::FRAC_PI_2;
            let (a, big_a, h) = (prof.flat_radius(), prof.wall_semi_axis(), prof.depth());
            let on = Vector3::new(a + big_a * t.sin(), 0.0, h - h * t.cos());
            let c = prof.closest(on.x, on.z);
            for d in [0.5, 2.0, 10.0] {
                let p = on + Vector3::new(c.normal_r, 0.0, c.normal_z) * d;
                let exact = prof.closest(p.x, p.z).signed_distance;
                let lb = clearance_lower_bound(&prof, &p);
                assert!(
                    lb <= exact + 1e-9 && lb > exact - 1.0,
                    "{p}: {lb} vs {exact}"
                );
            }
        }
    }
}

#[cfg(test)]
mod sigma_tests {
    use super::*;
    use proptest::prelude::*;

    fn brackets(j: &Matrix6<f64>) -> Result<(), TestCaseError> {
        let exact = j.singular_values().min();
        let fast = min_singular_value(j);
        prop_assert!(fast <= exact * (1.0 + 1e-13), "{fast} above {exact}");
        prop_assert!(
            fast >= exact * (1.0 - SIGMA_CERTIFICATE_RELATIVE),
            "{fast} too far below {exact}"
        );
        Ok(())
    }

    proptest! {
        #[test]
        fn the_certified_sigma_min_is_the_svds_to_within_its_interval(
            q in prop::array::uniform6(-3.0f64..3.0),
            wrist in -1e-3f64..1e-3,
            elbow in -1e-3f64..1e-3,
        ) {
            // Property: σ_min by certified inverse iteration is never above the SVD's
            // and at most the certificate's width below it, anywhere in joint space
            // and next to the wrist (θ₅ = 0) and elbow singularities, where it falls
            // back to the SVD.
            let arm = SerialArm::crs_a465();
            let q = JointVector::from_row_slice(&q);
            brackets(&normalised_jacobian(&arm, &q))?;
            let mut at_wrist = q;
            at_wrist[4] = wrist;
            brackets(&normalised_jacobian(&arm, &at_wrist))?;
            let mut stretched = q;
            stretched[2] = elbow;
            brackets(&normalised_jacobian(&arm, &stretched))?;
        }
    }

    #[test]
    fn the_default_plan_certifies_its_nodes_without_the_svd() {
        // Property: on the default plan's Cartesian samples the certificate is taken
        // (the SVD fallback is for near-singular matrices) and brackets the SVD.
        let cell = Cell::default();
        let plan = crate::plan(&cell, &crate::PlanRequest::default()).unwrap();
        let arm = cell.arm();
        let (mut certified, mut all) = (0, 0);
        for s in plan
            .samples
            .iter()
            .filter(|s| s.motion == Motion::Cartesian)
            .step_by(7)
        {
            let j = normalised_jacobian(&arm, &s.joints_rad);
            brackets(&j).unwrap();
            all += 1;
            certified += usize::from(certified_least_eigenvalue(&j.tr_mul(&j)).is_some());
        }
        assert!(all > 1000 && certified == all, "{certified} of {all}");
    }
}
