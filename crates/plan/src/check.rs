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
//!   Cartesian sample. Threshold 0.05: a position correction δx of the force
//!   controller needs joint motion up to `|δx|/(ℓ σ_min)`, so at σ_min = 0.05 a 10 mm
//!   correction may need 0.31 rad — half a second at the thesis's 0.62 rad/s, the
//!   most the loop can absorb without saturating. Joint-space segments (holds and
//!   the moves to and from ready) are exempt: the ready position itself has joint 5
//!   at 0, the wrist singularity, and joint interpolation inverts nothing.
//!   σ_min is evaluated exactly (SVD) on every 10th sample and certified in between
//!   with the bound `|σ_min(J(q)) − σ_min(J(q'))| ≤ ‖J(q) − J(q')‖_F ≤ Σⱼ Lⱼ Σ|Δqⱼ|`,
//!   `Lⱼ² = Σᵢ cᵢⱼ²`, `cᵢⱼ = √((2ρ/ℓ)² + 1)` for i > j (axis i and the tool both turn
//!   with joint j) and `ρ/ℓ` for i ≤ j (only the tool moves), ρ bounding the distance
//!   from any axis to the tool point; samples the bound cannot certify are evaluated
//!   exactly.
//! - **Tool clearance**: sample points on the pad rim (16) and centre, and on both end
//!   circles (8 points each) of every tool body cylinder, have gap ≥ 0 to the nominal
//!   bowl (the cavity is convex, so a body's minimum distance inside it is on its end
//!   circles), except the pad's planned contact, which may be ≥ −0.01 mm. Samples
//!   whose tool lies wholly above the rim plane are clear without evaluation.
//!
//! Samples of a time-reversed return leg carry `mirror_of` and reuse the results of
//! the sample they mirror for the two expensive checks.

use arm::{
    JOINT_COUNT, SerialArm, WorldCoordinates, jacobian, pose::rotation_from_yaw_pitch_roll,
    singularity_measure,
};
use cell::BowlProfile;
use nalgebra::Vector3;

use crate::contact::unit_ring;
use crate::error::{CheckFailure, CheckKind, PlanError};
use crate::layout::Cell;
use crate::request::Limits;
use crate::samples::{CheckReport, Motion, Sample};
use crate::tool::ContactShape;

/// Tolerance on the pad's planned contact: it may sit this far (mm) below the surface.
pub const CONTACT_TOLERANCE_MM: f64 = 0.01;
/// Exact σ_min evaluation stride on Cartesian runs.
const SINGULARITY_STRIDE: usize = 10;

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

fn sigma(arm: &SerialArm, s: &Sample) -> f64 {
    singularity_measure(
        &jacobian(arm, &s.joints_rad),
        arm.characteristic_length_mm(),
    )
    .min_singular_value
}

/// Runs every check on `samples`; the earliest failure (by time) wins.
pub fn check_all(
    cell: &Cell,
    nominal: &BowlProfile,
    arm: &SerialArm,
    limits: &Limits,
    samples: &[Sample],
) -> Result<CheckReport, PlanError> {
    let dt = samples
        .get(1)
        .map_or(limits.sample_period_s, |s| s.time_s - samples[0].time_s);
    let mut failures: Vec<PlanError> = Vec::new();
    let mut report = CheckReport {
        peak_joint_speed: (0.0, 0, 0.0),
        peak_joint_acceleration: (0.0, 0, 0.0),
        closest_joint_limit: (f64::INFINITY, 0, 0.0),
        closest_singularity: (f64::INFINITY, 0.0),
        singularity_lower_bound: f64::INFINITY,
        least_body_clearance: (f64::INFINITY, 0.0),
        worst_contact_gap_mm: 0.0,
    };
    let name = |j: usize| format!("joint {} ({})", j + 1, arm.joint_names()[j]);

    // Joint limits with margin.
    let mut first_limit: Option<PlanError> = None;
    for s in samples {
        for j in 0..JOINT_COUNT {
            let l = arm.limits()[j];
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

    // Joint speed and acceleration by finite differences.
    let mut first_speed: Option<PlanError> = None;
    let mut first_accel: Option<PlanError> = None;
    for k in 1..samples.len() {
        let v = (samples[k].joints_rad - samples[k - 1].joints_rad) / dt;
        for j in 0..JOINT_COUNT {
            let vj = v[j].abs();
            if vj > report.peak_joint_speed.0 {
                report.peak_joint_speed = (vj, j, samples[k].time_s);
            }
            if vj > limits.joint_speed_rad_s * (1.0 + 1e-9) && first_speed.is_none() {
                let s = &samples[k];
                first_speed = Some(fail(
                    CheckKind::JointSpeed,
                    s.time_s,
                    s.pose(),
                    s.azimuth_rad,
                    vj,
                    limits.joint_speed_rad_s,
                    vj - limits.joint_speed_rad_s,
                    format!("{} moves at {:.4} rad/s", name(j), vj),
                ));
            }
        }
        if k + 1 < samples.len() {
            let a = (samples[k + 1].joints_rad - samples[k].joints_rad * 2.0
                + samples[k - 1].joints_rad)
                / (dt * dt);
            for j in 0..JOINT_COUNT {
                let aj = a[j].abs();
                if aj > report.peak_joint_acceleration.0 {
                    report.peak_joint_acceleration = (aj, j, samples[k].time_s);
                }
                if aj > limits.joint_acceleration_rad_s2 * (1.0 + 1e-9) && first_accel.is_none() {
                    let s = &samples[k];
                    first_accel = Some(fail(
                        CheckKind::JointAcceleration,
                        s.time_s,
                        s.pose(),
                        s.azimuth_rad,
                        aj,
                        limits.joint_acceleration_rad_s2,
                        aj - limits.joint_acceleration_rad_s2,
                        format!("{} accelerates at {:.4} rad/s²", name(j), aj),
                    ));
                }
            }
        }
    }
    failures.extend(first_speed);
    failures.extend(first_accel);

    // Singularity on Cartesian runs (mirrors reuse their source).
    let lip = jacobian_lipschitz(arm);
    let mut first_sing: Option<PlanError> = None;
    let threshold = limits.min_singular_value;
    let mut k = 0;
    while k < samples.len() {
        if samples[k].motion != Motion::Cartesian || samples[k].mirror_of.is_some() {
            k += 1;
            continue;
        }
        let start = k;
        while k < samples.len()
            && samples[k].motion == Motion::Cartesian
            && samples[k].mirror_of.is_none()
        {
            k += 1;
        }
        let run = &samples[start..k];
        // Prefix sums of Σⱼ Lⱼ|Δqⱼ| along the run.
        let mut d = Vec::with_capacity(run.len());
        d.push(0.0);
        for w in run.windows(2) {
            let dq = w[1].joints_rad - w[0].joints_rad;
            let inc: f64 = (0..JOINT_COUNT).map(|j| lip[j] * dq[j].abs()).sum();
            d.push(d.last().copied().unwrap_or(0.0) + inc);
        }
        let mut nodes: Vec<usize> = (0..run.len()).step_by(SINGULARITY_STRIDE).collect();
        if nodes.last() != Some(&(run.len() - 1)) {
            nodes.push(run.len() - 1);
        }
        let sig: Vec<f64> = nodes.iter().map(|&i| sigma(arm, &run[i])).collect();
        let mut consider = |i: usize, value: f64, exact: bool| {
            let s = &run[i];
            if exact && value < report.closest_singularity.0 {
                report.closest_singularity = (value, s.time_s);
            }
            if value < report.singularity_lower_bound {
                report.singularity_lower_bound = value;
            }
            if exact && value < threshold && first_sing.is_none() {
                first_sing = Some(fail(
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
                ));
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
    failures.extend(first_sing);

    // Tool clearance.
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
    // The ring directions are the same for every sample: compute their sines once.
    let pad_ring = unit_ring(16);
    let body_ring = unit_ring(8);
    for s in samples {
        if s.motion == Motion::Hold || s.mirror_of.is_some() {
            continue;
        }
        let [yaw, pitch, roll] = s.yaw_pitch_roll;
        let r = rotation_from_yaw_pitch_roll(yaw, pitch, roll);
        let m = r.matrix();
        let u: Vector3<f64> = m.column(0).into();
        let e1: Vector3<f64> = m.column(1).into();
        let e2: Vector3<f64> = m.column(2).into();
        let tcp = s.sp_mm - origin;
        let back = tcp - u * reach;
        if tcp.z.min(back.z) - rmax > h + 1.0 {
            continue;
        }
        let allowed = if s.expected_contact {
            -CONTACT_TOLERANCE_MM
        } else {
            0.0
        };
        // Only gaps below `floor` can change the outcome (a failure, or a new worst
        // contact gap), so rim points that provably lie above it are not evaluated.
        let floor = if s.expected_contact {
            allowed.max(report.worst_contact_gap_mm)
        } else {
            allowed
        };
        let g = pad_gap_below(nominal, tool.contact, &tcp, &e1, &e2, &pad_ring, floor);
        if s.expected_contact && g < report.worst_contact_gap_mm {
            report.worst_contact_gap_mm = g;
        }
        if g < allowed && first_clear.is_none() {
            let pose = arm::pose::pose_from_parts(m, tcp);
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
        tool.for_each_body_point(&tcp, &u, &e1, &e2, &body_ring, |b, p| {
            // Above the rim plane the gap is a distance to the rim's top face or one of
            // its edges, so at least the height above that plane (and never negative):
            // such a point can neither fail nor lower the least clearance when that
            // height already reaches it, and its (libm hypot) gap is skipped.
            if p.z >= h && p.z - h >= report.least_body_clearance.0 {
                return;
            }
            let g = crate::surface::gap(nominal, (p.x * p.x + p.y * p.y).sqrt(), p.z);
            if g < report.least_body_clearance.0 {
                report.least_body_clearance = (g, s.time_s);
            }
            if g < 0.0 && first_clear.is_none() {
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
        });
    }
    failures.extend(first_clear);

    if let Some(first) = failures.into_iter().min_by(|a, b| {
        let ta = a.check().map_or(f64::INFINITY, |c| c.time_s);
        let tb = b.check().map_or(f64::INFINITY, |c| c.time_s);
        ta.total_cmp(&tb)
    }) {
        return Err(first);
    }
    Ok(report)
}

/// The contact shape's least gap (as [`crate::contact::tool_contact_gap_on_ring`]) where
/// it is below `floor` (≤ 0), else some value ≥ `floor`.
///
/// Rim points at or above the rim plane (z ≥ H) have a gap of at least 0 ≥ `floor`
/// ([`crate::surface::gap`] is a distance there), so they are not evaluated; every
/// other point is evaluated exactly, hence a least gap below `floor` is returned exactly.
fn pad_gap_below(
    profile: &BowlProfile,
    shape: ContactShape,
    tcp: &Vector3<f64>,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
    ring: &[(f64, f64)],
    floor: f64,
) -> f64 {
    let h = profile.depth();
    let gap3 = |q: &Vector3<f64>| crate::surface::gap(profile, (q.x * q.x + q.y * q.y).sqrt(), q.z);
    match shape {
        ContactShape::Ball { radius_mm } => gap3(tcp) - radius_mm,
        ContactShape::Pad { radius_mm } => {
            debug_assert!(floor <= 0.0);
            let mut best = if tcp.z >= h { f64::INFINITY } else { gap3(tcp) };
            for &(c, s) in ring {
                let q = tcp + (e1 * c + e2 * s) * radius_mm;
                if q.z >= h {
                    continue;
                }
                best = best.min(gap3(&q));
            }
            best
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::tool_contact_gap;
    use cell::BowlDimensions;

    /// Property: skipping rim points above the rim plane never changes the clearance
    /// check's outcome: wherever the exact least pad gap (all 16 rim points and the
    /// centre) is below the floor, `pad_gap_below` returns it bit for bit, and
    /// elsewhere it returns a value at or above the floor. Poses on a grid over the
    /// rim, its edge, the wall and the flat, tilted both ways.
    #[test]
    fn skipping_points_above_the_rim_keeps_the_pad_check_exact() {
        let profile = BowlProfile::new(BowlDimensions::NOMINAL).unwrap();
        let shape = ContactShape::Pad { radius_mm: 38.0 };
        let ring = unit_ring(16);
        let mut below = 0;
        for pitch_deg in [0.0f64, 30.0, 60.0, 90.0, 120.0] {
            let r = rotation_from_yaw_pitch_roll(0.0, pitch_deg.to_radians(), 0.0);
            let m = r.matrix();
            let (e1, e2): (Vector3<f64>, Vector3<f64>) = (m.column(1).into(), m.column(2).into());
            for i in 0..=60 {
                for k in 0..=40 {
                    let tcp = Vector3::new(i as f64 * 4.0, 0.0, k as f64 * 5.0 - 10.0);
                    let (exact, _) = tool_contact_gap(&profile, shape, &tcp, &e1, &e2, 16);
                    for floor in [0.0, -0.01] {
                        let got = pad_gap_below(&profile, shape, &tcp, &e1, &e2, &ring, floor);
                        if exact < floor {
                            below += 1;
                            assert_eq!(got.to_bits(), exact.to_bits(), "{tcp} {pitch_deg}");
                        } else {
                            assert!(got >= floor, "{tcp} {pitch_deg}: {got}");
                        }
                    }
                }
            }
        }
        assert!(below > 100, "{below}");
    }
}
