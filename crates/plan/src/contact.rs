//! Where the tool point must be for the tool to just touch the surface (algorithm).
//!
//! Frame: the *meridian frame* of a pass — the bowl frame turned about its axis so the
//! contact location lies in its x–z half-plane (x = radius ≥ 0, y normal to the plane,
//! z up). Tool orientations there are `R = Ry(β)`, so the pressing direction
//! `u = R·x̂` and the pad's in-plane axis `R·ẑ` lie in the x–z plane and `R·ŷ = ŷ`;
//! by the bowl's rotational symmetry every pass and the spiral reduce to this case.
//!
//! **Ball (BTU):** `S_p = S + ρ n` (exact: the sphere touches a surface whose radii of
//! curvature exceed ρ at the point S).
//!
//! **Pad (sander):** a disc of radius ρ, centre C, normal u. Start from
//! `C₀ = S − ρ·p/max(|p|, sin 5°)` with `p = m − (m·u)u` the projection of the inward
//! normal `m = −n` onto the pad plane (so the pad's lowest rim point sits on S when
//! the pad is tilted by more than 5°, and C₀ → S continuously as the pad becomes
//! flush), then move along `n`, `C = C₀ + λn`, until the pad's minimum gap to the
//! surface is zero: `g(λ) = min(min_φ gap(C + ρ(cos φ ŵ + sin φ ŷ)), gap_edge(C)) = 0`,
//! ŵ = R·ẑ. The pad's minimum over its face lies on its rim circle wherever the
//! surface is concave (the cavity is convex, and the distance to the boundary of a
//! convex set is concave inside it, so its minimum over the disc is at an extreme
//! point); the rim's inside edge, which is convex, is handled by the exact
//! point-to-disc distance `gap_edge`. By symmetry about the meridian plane φ ∈ [0, π].
//! The gap function ([`crate::surface::gap`]) has the signed distance's zero set and
//! sign, so its root λ is exact; λ is found by a safeguarded secant to 1e-7 mm and φ
//! by parabolic steps to 1e-7 rad.

use arm::Pose;
use cell::BowlProfile;
use nalgebra::{Matrix3, Vector3};

use crate::surface::{PathPoint, gap, gap_below};
use crate::tool::ContactShape;

/// Tilt below which the pad counts as flush and C₀ shrinks towards S: sin 5°.
const FLUSH_SIN: f64 = 0.087_155_742_747_658_17;
/// Rim samples over φ ∈ [0, π] for the global search.
const RIM_SCAN: usize = 24;
/// Rim samples over φ ∈ [0, π] for the dense search of [`touch_over_edge`].
const DENSE_SCAN: usize = 360;
/// Tolerance on λ, mm.
const LIFT_TOLERANCE_MM: f64 = 1e-7;

/// The solved contact of one sample, in the meridian frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// Tool point (pad or ball centre) S_p, mm.
    pub tcp: Vector3<f64>,
    /// The tool's point touching the surface, mm.
    pub contact: Vector3<f64>,
    /// λ: how far C was moved along n from C₀, mm.
    pub lift_mm: f64,
    /// Rim angle φ ∈ [0, π] of the touching rim point (π + 1 when the rim's edge
    /// touches the pad's face; 0 for the ball).
    pub rim_angle: f64,
}

/// Why the contact solver gave up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoTouch {
    /// Last λ tried, mm.
    pub lift_mm: f64,
    /// Gap left there, mm.
    pub gap_mm: f64,
}

/// Gap of a meridian-frame point to the profile.
#[inline]
fn gap3(p: &BowlProfile, q: &Vector3<f64>) -> f64 {
    gap(p, (q.x * q.x + q.y * q.y).sqrt(), q.z)
}

/// Memory of the warm solves' verification scans, so that scan points far from the
/// surface are not evaluated on every solve.
///
/// For the pad at a reference pose (centre `C₀`, in-plane axis `ŵ₀`) it keeps, per
/// scan point, a lower bound on [`crate::surface::gap_lower_bound`] of that point at
/// the reference pose. That bound is 1-Lipschitz and, where positive, below the gap;
/// a scan point `C + ρ(cos φ ŵ + sin φ ŷ)` of a pad at `(C, ŵ)` is at most
/// `|C − C₀| + ρ|ŵ − ŵ₀|` from its place at the reference pose, so a point whose bound
/// exceeds that distance has a positive gap and cannot dip below a threshold ≤ 0:
/// the scan's answer is the same as evaluating every point. A point evaluated at
/// another pose stores its bound there minus that distance (a bound at the reference
/// pose); the reference moves to the current pose once the points may have moved
/// 1 mm from it (`SCAN_MEMO_RESET_MM`).
/// Valid for one profile and pad radius (one [`crate::trajectory`] contact path).
#[derive(Clone, Copy, Debug)]
pub struct ScanMemo {
    centre: Vector3<f64>,
    axis: Vector3<f64>,
    bound: [f64; RIM_SCAN + 1],
}

impl Default for ScanMemo {
    fn default() -> Self {
        ScanMemo {
            centre: Vector3::zeros(),
            axis: Vector3::zeros(),
            bound: [f64::NEG_INFINITY; RIM_SCAN + 1],
        }
    }
}

/// How far (mm) the scan points may have moved from the memo's reference pose before
/// it is reset to the current pose (the bounds loosen by the distance moved).
const SCAN_MEMO_RESET_MM: f64 = 1.0;

/// The rim circle of a pad: centre, in-plane axis ŵ (in the x–z plane) and radius.
struct Rim<'a> {
    profile: &'a BowlProfile,
    w: Vector3<f64>,
    rho: f64,
}

/// `(sin φᵢ, cos φᵢ)` of the rim scan angles `φᵢ = π i / RIM_SCAN`, computed once per
/// process: every cold contact solve scans them, and their values are exactly those
/// [`arm::math::sin_cos`] gives, so a scan from the table equals one computed inline.
fn scan_table() -> &'static [(f64, f64); RIM_SCAN + 1] {
    static TABLE: std::sync::OnceLock<[(f64, f64); RIM_SCAN + 1]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [(0.0, 1.0); RIM_SCAN + 1];
        for (i, v) in t.iter_mut().enumerate() {
            *v = arm::math::sin_cos(std::f64::consts::PI * i as f64 / RIM_SCAN as f64);
        }
        t
    })
}

impl Rim<'_> {
    #[inline]
    fn at(&self, c: &Vector3<f64>, phi: f64) -> f64 {
        let (s, co) = arm::math::sin_cos(phi);
        self.at_sin_cos(c, s, co)
    }

    /// [`Rim::at`] with `(sin φ, cos φ)` given.
    #[inline]
    fn at_sin_cos(&self, c: &Vector3<f64>, s: f64, co: f64) -> f64 {
        gap3(self.profile, &self.rim_point(c, s, co))
    }

    /// The rim point at `(sin φ, cos φ)` of the pad centred at `c`, meridian frame, mm.
    #[inline]
    fn rim_point(&self, c: &Vector3<f64>, s: f64, co: f64) -> Vector3<f64> {
        Vector3::new(
            c.x + self.rho * co * self.w.x,
            self.rho * s,
            c.z + self.rho * co * self.w.z,
        )
    }

    /// Local minimum near `phi` by parabolic steps on three points, `(φ, gap)`.
    fn refine(&self, c: &Vector3<f64>, mut phi: f64) -> (f64, f64) {
        let mut h = 0.05;
        let mut f0 = self.at(c, phi);
        for _ in 0..40 {
            let fm = self.at(c, phi - h);
            let fp = self.at(c, phi + h);
            let curv = fp + fm - 2.0 * f0;
            let step = if curv > 1e-300 {
                (0.5 * h * (fm - fp) / curv).clamp(-2.0 * h, 2.0 * h)
            } else if fp < fm {
                h
            } else {
                -h
            };
            let cand = phi + step;
            let fc = self.at(c, cand);
            if fc <= f0 {
                phi = cand;
                f0 = fc;
                h = (step.abs() * 0.5).clamp(1e-8, 0.05);
            } else {
                h *= 0.25;
            }
            if h <= 1e-7 || (fc <= f0 && step.abs() < 1e-7) {
                break;
            }
        }
        let phi = phi.rem_euclid(std::f64::consts::TAU);
        let phi = if phi > std::f64::consts::PI {
            std::f64::consts::TAU - phi
        } else {
            phi
        };
        (phi, f0)
    }

    /// Whether some scan point's gap is below `threshold` (≤ 0, mm): exactly
    /// "the least gap over the scan points < threshold", answered from the gaps'
    /// signs where they decide ([`gap_below`]) and stopping at the first point below.
    fn scan_dips_below(&self, c: &Vector3<f64>, threshold: f64) -> bool {
        scan_table().iter().any(|&(s, co)| {
            let q = self.rim_point(c, s, co);
            gap_below(self.profile, (q.x * q.x + q.y * q.y).sqrt(), q.z, threshold)
        })
    }

    /// [`Rim::scan_dips_below`], the same answer, skipping the scan points that
    /// `memo` certifies clear (see [`ScanMemo`]) and refreshing the bounds of those it
    /// evaluates.
    fn scan_dips_below_memo(&self, c: &Vector3<f64>, threshold: f64, memo: &mut ScanMemo) -> bool {
        debug_assert!(threshold <= 0.0);
        let mut moved = (c - memo.centre).norm() + self.rho * (self.w - memo.axis).norm();
        if moved.is_nan() || moved > SCAN_MEMO_RESET_MM {
            memo.centre = *c;
            memo.axis = self.w;
            memo.bound = [f64::NEG_INFINITY; RIM_SCAN + 1];
            moved = 0.0;
        }
        for (i, &(s, co)) in scan_table().iter().enumerate() {
            if memo.bound[i] - moved > 0.0 {
                continue;
            }
            let q = self.rim_point(c, s, co);
            if gap_below(self.profile, (q.x * q.x + q.y * q.y).sqrt(), q.z, threshold) {
                return true;
            }
            memo.bound[i] = crate::surface::gap_lower_bound(self.profile, &q) - moved;
        }
        false
    }

    /// Global minimum over φ ∈ [0, π] for a rim whose gap has kinks (where the pad's
    /// rim passes over the rim's inside edge the gap is a minimum of distances to two
    /// faces, and parabolic steps stall on the ridge between them): a dense scan of
    /// [`DENSE_SCAN`] points, then golden-section search, which needs only
    /// unimodality, in the two intervals beside the best sample.
    fn global_dense(&self, c: &Vector3<f64>) -> (f64, f64) {
        let step = std::f64::consts::PI / DENSE_SCAN as f64;
        let mut best = (0.0, f64::INFINITY);
        for i in 0..=DENSE_SCAN {
            let phi = step * i as f64;
            let g = self.at(c, phi);
            if g < best.1 {
                best = (phi, g);
            }
        }
        let (mut a, mut b) = (
            (best.0 - step).max(0.0),
            (best.0 + step).min(std::f64::consts::PI),
        );
        let k = 0.618_033_988_749_895;
        let (mut x1, mut x2) = (b - k * (b - a), a + k * (b - a));
        let (mut f1, mut f2) = (self.at(c, x1), self.at(c, x2));
        while b - a > 1e-9 {
            if f1 < f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - k * (b - a);
                f1 = self.at(c, x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + k * (b - a);
                f2 = self.at(c, x2);
            }
        }
        let (phi, g) = if f1 < f2 { (x1, f1) } else { (x2, f2) };
        if g < best.1 { (phi, g) } else { best }
    }

    /// Global minimum over φ ∈ [0, π]: scan, then refine the best sample.
    fn global(&self, c: &Vector3<f64>) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        for (i, &(s, co)) in scan_table().iter().enumerate() {
            let phi = std::f64::consts::PI * i as f64 / RIM_SCAN as f64;
            let g = self.at_sin_cos(c, s, co);
            if g < best.1 {
                best = (phi, g);
            }
        }
        self.refine(c, best.0)
    }
}

/// Exact signed distance from the rim's inside edge point `(R, 0, H)` to the pad disc.
#[inline]
fn edge_gap(profile: &BowlProfile, c: &Vector3<f64>, u: &Vector3<f64>, rho: f64) -> f64 {
    let k = Vector3::new(profile.rim_radius(), 0.0, profile.depth());
    let d = k - c;
    let delta = d.dot(u);
    let w = (d - u * delta).norm();
    if w <= rho {
        delta
    } else {
        delta.hypot(w - rho)
    }
}

/// Solves the touching tool point for the surface point `at` (meridian frame) and the
/// tool orientation `rotation` (meridian frame, `u = R·x̂`).
///
/// `warm` = (λ, φ) of a neighbouring solution restricts the rim search to the local
/// minimum near φ (the caller guarantees that the touching rim point does not jump
/// between the two, see [`crate::trajectory`]); without it the rim is searched globally.
pub fn touch(
    profile: &BowlProfile,
    at: &PathPoint,
    rotation: &Matrix3<f64>,
    shape: ContactShape,
    warm: Option<(f64, f64)>,
) -> Result<Touch, NoTouch> {
    touch_with(profile, at, rotation, shape, warm, false, None)
}

/// [`touch`] with a [`ScanMemo`] for the warm solves' verification scan: the same
/// answer, bit for bit, with fewer scan points evaluated when consecutive solves are
/// close (the sample loop along a contact path).
pub fn touch_remembering(
    profile: &BowlProfile,
    at: &PathPoint,
    rotation: &Matrix3<f64>,
    shape: ContactShape,
    warm: Option<(f64, f64)>,
    memo: &mut ScanMemo,
) -> Result<Touch, NoTouch> {
    touch_with(profile, at, rotation, shape, warm, false, Some(memo))
}

/// [`touch`] for a pad passing over the rim's inside edge (Trajectory 1 in world
/// mode): every rim search is the dense global one (`DENSE_SCAN` = 360 samples and a
/// golden-section refinement) and no warm start is used, because there the pad's
/// rim dips into the rim's top beside the edge, where the gap along the rim has
/// kinks on which the local parabolic search stalls by up to tenths of a millimetre
/// of lift — enough to make S_p's path jagged.
pub fn touch_over_edge(
    profile: &BowlProfile,
    at: &PathPoint,
    rotation: &Matrix3<f64>,
    shape: ContactShape,
) -> Result<Touch, NoTouch> {
    touch_with(profile, at, rotation, shape, None, true, None)
}

fn touch_with(
    profile: &BowlProfile,
    at: &PathPoint,
    rotation: &Matrix3<f64>,
    shape: ContactShape,
    warm: Option<(f64, f64)>,
    dense: bool,
    mut memo: Option<&mut ScanMemo>,
) -> Result<Touch, NoTouch> {
    let s = Vector3::new(at.r, 0.0, at.z);
    let n = Vector3::new(at.normal_r, 0.0, at.normal_z);
    let rho = match shape {
        ContactShape::Ball { radius_mm } => {
            return Ok(Touch {
                tcp: s + n * radius_mm,
                contact: s,
                lift_mm: radius_mm,
                rim_angle: 0.0,
            });
        }
        ContactShape::Pad { radius_mm } => radius_mm,
    };
    let u: Vector3<f64> = rotation.column(0).into_owned();
    let m = -n;
    let p = m - u * m.dot(&u);
    let c0 = s - p * (rho / p.norm().max(FLUSH_SIN));
    let rim = Rim {
        profile,
        w: rotation.column(2).into_owned(),
        rho,
    };
    let evaluate = |lift: f64, phi_hint: Option<f64>| -> (f64, f64) {
        let c = c0 + n * lift;
        let (phi, g) = match phi_hint {
            _ if dense => rim.global_dense(&c),
            Some(phi) => rim.refine(&c, phi),
            None => rim.global(&c),
        };
        let e = edge_gap(profile, &c, &u, rho);
        // The rim point nearest the edge: where a narrow dip of the rim circle into
        // the rim's wood, too narrow for the scan, would be.
        let k = Vector3::new(profile.rim_radius(), 0.0, profile.depth());
        let d = k - c;
        let inplane = d - u * d.dot(&u);
        let q_gap = if inplane.norm() > 1e-12 {
            gap3(profile, &(c + inplane * (rho / inplane.norm())))
        } else {
            f64::INFINITY
        };
        if e <= g && e <= q_gap {
            (std::f64::consts::PI + 1.0, e)
        } else if q_gap < g {
            let w = rim.w;
            let (sn, co) = (inplane.y / inplane.norm(), inplane.dot(&w) / inplane.norm());
            (sn.abs().atan2(co), q_gap)
        } else {
            (phi, g)
        }
    };
    let hint = |phi: f64| {
        if phi <= std::f64::consts::PI {
            Some(phi)
        } else {
            None
        }
    };
    let (mut l0, phi_w) = warm.unwrap_or((0.0, f64::NAN));
    let mut phi = if phi_w.is_nan() { None } else { hint(phi_w) };
    let (mut a0, mut g0) = evaluate(l0, phi);
    phi = hint(a0).or(phi);
    let mut l1 = l0 - g0;
    let (mut a1, mut g1) = evaluate(l1, phi);
    // Bracket [lo, hi] with g(lo) < 0 < g(hi) once found; secant inside it.
    let mut lo: Option<(f64, f64)> = None;
    let mut hi: Option<(f64, f64)> = None;
    for _ in 0..60 {
        for (l, g) in [(l0, g0), (l1, g1)] {
            if g < 0.0 && lo.is_none_or(|(x, _)| l > x) {
                lo = Some((l, g));
            }
            if g > 0.0 && hi.is_none_or(|(x, _)| l < x) {
                hi = Some((l, g));
            }
        }
        if (l1 - l0).abs() < LIFT_TOLERANCE_MM || g1 == 0.0 {
            let c = c0 + n * l1;
            // A warm (local) rim search may miss a rim point dipping lower elsewhere:
            // verify on the global scan and re-solve globally if one does.
            if warm.is_some() {
                let dips = match memo.as_deref_mut() {
                    Some(m) => rim.scan_dips_below_memo(&c, -LIFT_TOLERANCE_MM, m),
                    None => rim.scan_dips_below(&c, -LIFT_TOLERANCE_MM),
                };
                if dips {
                    return touch(profile, at, rotation, shape, None);
                }
            }
            let contact = if a1 > std::f64::consts::PI {
                let k = Vector3::new(profile.rim_radius(), 0.0, profile.depth());
                k - u * (k - c).dot(&u)
            } else {
                let (sn, co) = a1.sin_cos();
                c + (rim.w * co + Vector3::y() * sn) * rho
            };
            return Ok(Touch {
                tcp: c,
                contact,
                lift_mm: l1,
                rim_angle: a1,
            });
        }
        let mut next = if (g1 - g0).abs() > 1e-300 {
            l1 - g1 * (l1 - l0) / (g1 - g0)
        } else {
            l1 - g1
        };
        if let (Some((xl, _)), Some((xh, _))) = (lo, hi) {
            if !(next > xl.min(xh) && next < xl.max(xh)) {
                next = 0.5 * (xl + xh);
            }
        }
        l0 = l1;
        g0 = g1;
        a0 = a1;
        l1 = next;
        phi = hint(a0).or(phi);
        (a1, g1) = evaluate(l1, phi);
    }
    Err(NoTouch {
        lift_mm: l1,
        gap_mm: g1,
    })
}

/// Accuracy assumed of an exact touch from [`touch`]: its lift is found to
/// `LIFT_TOLERANCE_MM` (1e-7 mm), and so the tool's least signed distance to the
/// surface is within this of zero, mm.
pub const TOUCH_ACCURACY_MM: f64 = 1e-7;

/// One end of an interval interpolated by [`hermite_gap_bound`]: an exact touch and
/// the interpolant's end tangent (meridian frame, mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchNode {
    /// The exact touch.
    pub touch: Touch,
    /// The cubic's derivative at this end with respect to the interval's fraction
    /// x ∈ [0, 1] (the S_p path's unit tangent times the interval's length), mm.
    pub tangent: Vector3<f64>,
}

/// The cubic Hermite curve from `a.touch.tcp` (x = 0) to `b.touch.tcp` (x = 1) with
/// end derivatives `a.tangent`, `b.tangent`: `h₀₀P₀ + h₁₀m₀ + h₀₁P₁ + h₁₁m₁`,
/// meridian frame, mm.
#[inline]
pub fn hermite_point(a: &TouchNode, b: &TouchNode, x: f64) -> Vector3<f64> {
    let (x2, x3) = (x * x, x * x * x);
    let h00 = 2.0 * x3 - 3.0 * x2 + 1.0;
    let h10 = x3 - 2.0 * x2 + x;
    let h01 = 3.0 * x2 - 2.0 * x3;
    let h11 = x3 - x2;
    a.touch.tcp * h00 + a.tangent * h10 + b.touch.tcp * h01 + b.tangent * h11
}

/// A bound (mm) on the tool's least signed distance to `profile`, in absolute value,
/// for the tool at fixed orientation (in-plane pad axis `w`, shape `shape`) with its
/// tool point anywhere on the [`hermite_point`] curve between two exact touches `a`
/// and `b`; `None` where the bound's premises fail (then the caller must solve).
///
/// Why it holds. Let K be the bowl's cavity continued upward as the cylinder r ≤ R
/// (R the rim radius): a convex set (the cavity is convex and its wall is vertical at
/// the rim), whose signed distance `d_K` (positive inside) is concave everywhere.
/// The true signed distance `d` to the wood is ≥ `d_K` everywhere (the wood lies
/// outside K) and equals it at points of the air below the rim plane z = H. With the
/// tool at C, `g(C) = min over the tool's points q of d(C + q)` and
/// `g_K(C) = min d_K(C + q)`, a minimum of concave functions, concave in C; and `g`
/// is 1-Lipschitz in C (each `d` is).
///
/// - On the chord `L(x) = P₀ + xΔ`, `Δ = P₁ − P₀`: `g ≥ g_K ≥ min(g_K(P₀), g_K(P₁))`
///   by concavity; at the ends the whole tool lies below the rim plane (premise), so
///   there `g_K = g ≥ −e`, e the touches' accuracy.
/// - The touching point c₀ of the tool at P₀ moves to `c₀ + xΔ` with the tool, so
///   `g(L(x)) ≤ d(c₀ + xΔ)`; while that point is below the rim plane (premise) it is
///   either in the wood (`d ≤ 0`) or in K, where `d = d_K ≤ d_K(f₀) + n₀·(c₀ + xΔ − f₀)`
///   by concavity, f₀ the surface point nearest c₀ (`d_K(f₀) = 0`) and n₀ the outward
///   (wood → air) unit normal there, a supergradient of `d_K` (the wall and the flat
///   meet tangentially, so the surface is C¹ and n₀ is its gradient):
///   `g ≤ e₀ + x·n₀·Δ`, e₀ = |c₀ − f₀|; from the other end `g ≤ e₁ − (1 − x)·n₁·Δ`.
///   So `g(L(x)) ≤ max(e₀, e₁) + ab/(a + b)` with `a = n₀·Δ`, `b = −n₁·Δ` when both are
///   positive (else `max(e₀, e₁)`): the chord's lift-off, second order in the
///   interval's length.
/// - The cubic is `L(x) + h₁₀(x)(m₀ − Δ) + h₁₁(x)(m₁ − Δ)` with `|h₁₀|, |h₁₁| ≤ 4/27`
///   on [0, 1], so it is within `D = (4/27)(|m₀ − Δ| + |m₁ − Δ|)` of the chord, and
///   by the Lipschitz bound `|g| ≤ max(e₀, e₁) + ab/(a + b) + D` on it.
///
/// Premises checked: both touches below the rim plane with the whole tool (pad: its
/// highest point `C_z + ρ|w_z|`; ball: `C_z + ρ`), neither touch on the rim's edge,
/// and the moving touching points `c₀ + xΔ`, `c₁ − (1 − x)Δ` below the rim plane.
/// The touches' accuracy e is `|c − f|` (the exact distance of the touching point,
/// [`BowlProfile::closest`]) plus [`TOUCH_ACCURACY_MM`].
pub fn hermite_gap_bound(
    profile: &BowlProfile,
    w: &Vector3<f64>,
    shape: ContactShape,
    a: &TouchNode,
    b: &TouchNode,
) -> Option<f64> {
    let h = profile.depth();
    let reach = match shape {
        ContactShape::Pad { radius_mm } => radius_mm * w.z.abs(),
        ContactShape::Ball { radius_mm } => radius_mm,
    };
    let (ta, tb) = (&a.touch, &b.touch);
    let delta = tb.tcp - ta.tcp;
    let edge = std::f64::consts::PI;
    let below = |z: f64| z < h;
    if ta.rim_angle > edge
        || tb.rim_angle > edge
        || !below(ta.tcp.z + reach)
        || !below(tb.tcp.z + reach)
        || !below(ta.contact.z + delta.z.max(0.0))
        || !below(tb.contact.z + (-delta.z).max(0.0))
    {
        return None;
    }
    // Outward normal and distance of a touching point's nearest surface point.
    let foot = |c: &Vector3<f64>| {
        let r = c.x.hypot(c.y);
        let f = profile.closest(r, c.z);
        let (cr, sr) = if r > 0.0 {
            (c.x / r, c.y / r)
        } else {
            (1.0, 0.0)
        };
        (
            Vector3::new(f.normal_r * cr, f.normal_r * sr, f.normal_z),
            f.signed_distance.abs() + TOUCH_ACCURACY_MM,
        )
    };
    let (n0, e0) = foot(&ta.contact);
    let (n1, e1) = foot(&tb.contact);
    let (lift_a, lift_b) = (n0.dot(&delta), -n1.dot(&delta));
    let lift_off = if lift_a > 0.0 && lift_b > 0.0 {
        lift_a * lift_b / (lift_a + lift_b)
    } else {
        0.0
    };
    let bend = 4.0 / 27.0 * ((a.tangent - delta).norm() + (b.tangent - delta).norm());
    let bound = e0.max(e1) + lift_off + bend;
    bound.is_finite().then_some(bound)
}

/// `(cos aᵢ, sin aᵢ)` of the angles `aᵢ = 2π i / n`, `i = 0..n`: the unit circle the
/// clearance checks sample, computed once per plan instead of once per sample (the
/// values are exactly those [`arm::math::sin_cos`] gives for each angle, so the checks'
/// points are bit for bit the same as when evaluated inline).
pub fn unit_ring(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let (s, c) = arm::math::sin_cos(a);
            (c, s)
        })
        .collect()
}

/// The pad's (or ball's) minimum gap to `profile` for a tool at `tcp` with in-plane
/// unit axes `e1`, `e2` (bowl frame, mm): `rim_points` samples on the pad rim plus
/// the pad centre; for a ball, the gap of its centre minus its radius. Returns
/// (gap, the sampled point with the least gap).
pub fn tool_contact_gap(
    profile: &BowlProfile,
    shape: ContactShape,
    tcp: &Vector3<f64>,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
    rim_points: usize,
) -> (f64, Vector3<f64>) {
    tool_contact_gap_on_ring(profile, shape, tcp, e1, e2, &unit_ring(rim_points))
}

/// [`tool_contact_gap`] with the rim's sample directions given as `(cos, sin)` pairs
/// (from [`unit_ring`]): the pad rim point `i` is `tcp + ρ (e1 cᵢ + e2 sᵢ)`.
pub fn tool_contact_gap_on_ring(
    profile: &BowlProfile,
    shape: ContactShape,
    tcp: &Vector3<f64>,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
    ring: &[(f64, f64)],
) -> (f64, Vector3<f64>) {
    match shape {
        ContactShape::Ball { radius_mm } => (gap3(profile, tcp) - radius_mm, *tcp),
        ContactShape::Pad { radius_mm } => {
            let mut best = (gap3(profile, tcp), *tcp);
            for &(c, s) in ring {
                let q = tcp + (e1 * c + e2 * s) * radius_mm;
                let g = gap3(profile, &q);
                if g < best.0 {
                    best = (g, q);
                }
            }
            best
        }
    }
}

/// Exact minimum signed distance (via [`BowlProfile::closest`]) of a pad at `pose`
/// (tool pose in the bowl frame, pad normal = pose x axis) to the profile: the rim
/// sampled at `rim_points` points and refined, for tests and reports.
pub fn pad_signed_distance(
    profile: &BowlProfile,
    pose: &Pose,
    radius_mm: f64,
    rim_points: usize,
) -> f64 {
    let r = pose.rotation.to_rotation_matrix();
    let (e1, e2): (Vector3<f64>, Vector3<f64>) =
        (r.matrix().column(1).into(), r.matrix().column(2).into());
    let c = pose.translation.vector;
    let sd = |phi: f64| {
        let (s, co) = phi.sin_cos();
        let q = c + (e1 * co + e2 * s) * radius_mm;
        profile.closest(q.x.hypot(q.y), q.z).signed_distance
    };
    let mut best = (0.0, f64::INFINITY);
    for i in 0..rim_points {
        let phi = std::f64::consts::TAU * i as f64 / rim_points as f64;
        let d = sd(phi);
        if d < best.1 {
            best = (phi, d);
        }
    }
    // Golden-section refinement around the best sample.
    let step = std::f64::consts::TAU / rim_points as f64;
    let (mut a, mut b) = (best.0 - step, best.0 + step);
    let g = 0.618_033_988_749_895;
    for _ in 0..60 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if sd(x1) < sd(x2) { b = x2 } else { a = x1 }
    }
    let mut min = best
        .1
        .min(sd(0.5 * (a + b)))
        .min(profile.closest(c.x.hypot(c.y), c.z).signed_distance);
    // The rim's inside edge against the face (exact point-to-disc distance).
    let u: Vector3<f64> = r.matrix().column(0).into();
    let az = c.y.atan2(c.x);
    let k = Vector3::new(
        profile.rim_radius() * az.cos(),
        profile.rim_radius() * az.sin(),
        profile.depth(),
    );
    let d = k - c;
    let delta = d.dot(&u);
    let w = (d - u * delta).norm();
    if w <= radius_mm {
        min = min.min(delta);
    }
    min
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::SurfacePath;
    use cell::BowlDimensions;

    /// Property: warm solves with a [`ScanMemo`] give the same touches, bit for bit, as
    /// without it, along the whole path in both orientation styles (fixed pitch and
    /// following the slope) and at several angles, with the solves taken in order
    /// (the sample loop), backwards, and jumping about (every 37th of 600 parameters,
    /// wrapping), so the memo is reused near its reference pose, reset, and reused far
    /// from it.
    #[test]
    fn the_scan_memo_changes_no_touch() {
        for dims in [
            BowlDimensions::NOMINAL,
            BowlDimensions {
                flat_diameter: 0.0,
                ..BowlDimensions::NOMINAL
            },
        ] {
            let profile = BowlProfile::new(dims).unwrap();
            let path = SurfacePath::new(profile, 0.0);
            let shape = ContactShape::Pad { radius_mm: 38.0 };
            let n = 600;
            for deg in [20.0f64, 30.0, 45.0] {
                for follow_slope in [false, true] {
                    let mut memo = ScanMemo::default();
                    let orders: [Vec<usize>; 3] = [
                        (0..=n).collect(),
                        (0..=n).rev().collect(),
                        (0..=n).map(|i| i * 37 % (n + 1)).collect(),
                    ];
                    for order in orders {
                        let mut warm = None;
                        for i in order {
                            let at = path.point(path.length_mm() * i as f64 / n as f64);
                            let slope = if follow_slope { at.slope_rad() } else { 0.0 };
                            let beta = std::f64::consts::FRAC_PI_2 - deg.to_radians() - slope;
                            let r = *nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), beta)
                                .matrix();
                            let plain = touch(&profile, &at, &r, shape, warm);
                            let kept = touch_remembering(&profile, &at, &r, shape, warm, &mut memo);
                            assert_eq!(plain, kept, "{deg}° slope {follow_slope} i {i}");
                            warm = plain.ok().map(|t| (t.lift_mm, t.rim_angle));
                        }
                    }
                }
            }
        }
    }
}
