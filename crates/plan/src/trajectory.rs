//! Building a plan (algorithm): segments → 500 Hz samples → checks.
//!
//! Timeline of one radial pass (Trajectory 2; defaults in brackets):
//! hold at ready until `leave_ready_s` [18 s] → joint-space quintic to the
//! pre-approach pose (`approach_height_mm` [60 mm] above the first contact, wrist
//! already at the sanding orientation; duration from the joint speed and
//! acceleration limits) → straight line down to first contact at the inside edge of
//! the rim at `contact_start_s` [25 s] → along the surface to the centre (half-way,
//! [35 s]) → the exact time reverse back to the rim at `contact_end_s` [45 s] →
//! the way there reversed: the straight line up, a hold above the bowl for what the
//! return time leaves over, the joint move back to ready (`return_s` [8 s] after the
//! last contact, [53 s]; a return shorter than the way there is built, leaving
//! faster) → hold `final_hold_s` [2 s].
//!
//! Along the surface the planned contact location moves by arc length `s` with
//! quintic rest-to-rest blends between *stops*: the start, the centre, and every
//! point where the touching point of the pad jumps from one part of its rim to
//! another (world mode: where the wall's slope passes the pad's tilt; Trajectory 1:
//! over the rim's edge). There S_p's path has a corner, so the planner stops there
//! to keep the velocity continuous; stops are found on a 1 mm grid of `s` and
//! located by bisection to 1e-4 mm. Segment durations are ∝ √Δs (equal peak
//! accelerations). Where a segment's joints would then break the speed or
//! acceleration limit (normal orientation: the wrist roll turning round the wrist
//! singularity on the upright arm), the planner stretches that segment in time and
//! takes the time back from the others as far as they have room, then rebuilds the
//! leg (`ContactPath::retime`); the contact window grows only by what cannot be
//! taken back (Trajectory 2 in normal orientation at 30° on the default cell:
//! contact 25–52.7 s).
//!
//! The contact samples' touches: the tables of the pieces solve the touch exactly every
//! 0.5 mm of the surface path. In world mode (the pad at a fixed orientation) a sample
//! between two nodes takes its tool point from the cubic Hermite curve through the
//! nodes' tool points (tangents by central differences, so S_p's velocity stays
//! continuous) wherever [`hermite_gap_bound`] proves the pad's signed distance to the
//! surface stays within [`INTERPOLATION_TOLERANCE_MM`] (0.002 mm) along it — on the
//! default plan every interval but the first, where the pad reaches above the rim
//! plane; elsewhere, in normal mode, on the rim's top and over its edge, and for the
//! ball, it is solved.
//!
//! A plan is built in three parts, each starting from a known sample: to the bowl
//! (ending just before the first contact, which is solved on its own), in contact
//! (from the first contact), and back to ready (from the last contact sample). For a
//! single radial pass the last contact sample is the mirror of the first, so the two
//! outer parts are built beside the contact, on a second thread of rayon's pool where it
//! has one (`rayon::join`; each part is also checked there, see [`crate::check`], and
//! that thread then takes half of the contact's checks); the way back is the way
//! there reversed, copied sample by sample with `mirror_of`, so it is neither solved
//! nor expensively checked again;
//! the result is the same bit for bit whichever thread builds what, and as building
//! the way back after the contact. (Solving the first contact on its own, at exactly
//! the planned point rather than at the approach's last interpolated one, moved
//! Trajectory 1's first contact by rounding, ~1e-13 mm, on a few angles.)
//!
//! Everything in the meridian frame of [`crate::contact`] is mapped to the world by
//! `world = O_bowl + Rz(ψ)·p`, ψ the azimuth of the contact location (0 for radial
//! passes: the indexing chuck turns the bowl, the arm repeats the same pass).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use arm::{
    AnalyticIk, IkError, JointVector, Label, OrientedIk, SerialArm, Stance, WorldCoordinates,
    forward_kinematics,
};
use cell::BowlProfile;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::check::{self, fail};
use crate::contact::{
    ScanMemo, Touch, TouchNode, hermite_gap_bound, hermite_point, touch_over_edge,
    touch_remembering,
};
use crate::error::{CheckKind, PlanError};
use crate::layout::Cell;
use crate::request::{OrientationMode, PlanRequest, TrajectoryKind};
use crate::samples::{Event, Motion, Plan, Sample};
use crate::surface::{PathPiece, SurfacePath, flatless_profile};
use crate::timing::{quintic, quintic_duration};

/// Where Trajectory 1's first contact lies on the rim's top face: this fraction of the
/// rim width out from the inside edge. A quarter rather than the middle because the
/// tilted pad touches with its lowest rim point, so S_p sits ρ·cos θ (33 mm at 30°)
/// further out than the touching point, where the A465's elbow nears its stretch
/// singularity: on the default cell touching mid-rim leaves Trajectory 1 at 30° a
/// certified σ_min of 0.040 (0.061 evaluated) against the 0.04 threshold, a quarter
/// 0.067 (0.082). Not nearer the edge, so that the contact stays on the true rim's top
/// when the true rim lies a few mm off the nominal one (the thesis's tolerance on the
/// diameter is 8 mm, 4 mm on the radius; a quarter of the 30 mm rim is 7.5 mm).
const T1_RIM_TOP_FRACTION: f64 = 0.25;
/// The parameter intervals of a span cut at its corners, and the corner scan's
/// touches at the table nodes when it is not cut (the table's own nodes then).
type CornerSplit = (Vec<(f64, f64)>, Option<Vec<Touch>>);

/// Nodes of a table (and of the corner scan) over `[p0, p1]`: intervals of at most
/// [`TABLE_STEP_MM`] (surface) or [`TABLE_STEP_RAD`] (edge pivot), at least 8.
fn table_nodes(kind: PieceKind, p0: f64, p1: f64) -> usize {
    let step = if kind == PieceKind::Surface {
        TABLE_STEP_MM
    } else {
        TABLE_STEP_RAD
    };
    ((p1 - p0).abs() / step).ceil().max(8.0) as usize
}

/// The parameter of node `i` of `n` intervals over `[p0, p1]`.
fn table_param(p0: f64, p1: f64, n: usize, i: usize) -> f64 {
    p0 + (p1 - p0) * i as f64 / n as f64
}

/// Knot spacing of the stop search along the path, mm.
const STOP_GRID_MM: f64 = 1.0;
/// Cartesian speed used to size straight-line moves, mm/s (assumption; the joint
/// checks validate the result).
const LINE_SPEED_MM_S: f64 = 100.0;
/// Cartesian acceleration used to size straight-line moves, mm/s².
const LINE_ACCELERATION_MM_S2: f64 = 300.0;

/// Tool orientation in the meridian frame for a surface point of slope `slope_rad`:
/// `Ry(β)` with `β = π/2 − θ` (world mode) or `π/2 − θ − slope` (normal mode).
pub fn pitch_for(mode: OrientationMode, contact_angle_rad: f64, slope_rad: f64) -> f64 {
    match mode {
        OrientationMode::World => FRAC_PI_2 - contact_angle_rad,
        OrientationMode::Normal => FRAC_PI_2 - contact_angle_rad - slope_rad,
    }
}

/// `Ry(β)` as a matrix.
fn ry(beta: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::y_axis(), beta).matrix()
}

/// `Rz(ψ)` as a matrix.
fn rz(psi: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::z_axis(), psi).matrix()
}

/// What a contact piece's parameter moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PieceKind {
    /// The planned contact location moves along the surface path; the parameter is
    /// its arc length s, mm.
    Surface,
    /// The contact stays on the rim's inside edge while the normal used for placing
    /// the pad sweeps the edge's normal cone; the parameter is the normal's angle from
    /// the vertical, rad (0 → π/2). In world mode this slides the pad's face over the
    /// edge; in normal mode it rolls the pad over it.
    EdgePivot,
}

/// One stop-to-stop piece of the contact motion with its S_p path-length table.
struct Piece {
    kind: PieceKind,
    /// Parameter at the table nodes (increasing).
    param: Vec<f64>,
    /// Cumulative length of the S_p path at the nodes, mm.
    length: Vec<f64>,
    /// The exact touch at every node.
    touches: Vec<Touch>,
    /// The S_p path's tangent dS_p/dl at every node for the interpolating cubics:
    /// central differences of the nodes (one-sided at the ends), so the cubics join
    /// with a continuous derivative in l.
    tangents: Vec<Vector3<f64>>,
    /// Per interval between nodes, whether the samples in it take their touch from the
    /// cubic ([`hermite_gap_bound`] ≤ [`INTERPOLATION_TOLERANCE_MM`]) rather than from
    /// a solve.
    interpolated: Vec<bool>,
}

/// Where a sample lies in a piece's table: the interval `i` (nodes `i`, `i + 1`) and
/// the fraction `x` ∈ [0, 1] of its S_p path length.
#[derive(Clone, Copy, Debug)]
struct TableSpot {
    i: usize,
    x: f64,
}

impl Piece {
    fn total(&self) -> f64 {
        self.length.last().copied().unwrap_or(0.0)
    }

    /// The interval and fraction of S_p path length `l`; `exact` when `l` is a node's
    /// length (then `i` is that node and `x` is 0).
    fn locate(&self, l: f64) -> (TableSpot, bool) {
        let i = match self.length.binary_search_by(|v| v.total_cmp(&l)) {
            Ok(i) => return (TableSpot { i, x: 0.0 }, true),
            Err(i) => i.clamp(1, self.length.len() - 1),
        };
        let (l0, l1) = (self.length[i - 1], self.length[i]);
        let x = if l1 > l0 {
            ((l - l0) / (l1 - l0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (TableSpot { i: i - 1, x }, false)
    }

    /// Parameter at S_p path length `l` (linear in the dense table).
    #[cfg(test)]
    fn param_at(&self, l: f64) -> f64 {
        let (at, exact) = self.locate(l);
        self.param_at_spot(at, exact)
    }

    /// [`Self::param_at`] of the place [`Self::locate`] found.
    fn param_at_spot(&self, at: TableSpot, exact: bool) -> f64 {
        if exact {
            return self.param[at.i];
        }
        let i = at.i + 1;
        self.param[i - 1] + (self.param[i] - self.param[i - 1]) * at.x
    }

    /// The interpolated touch (tool point, touching point; meridian frame, mm) at
    /// `at`, where its interval is certified: the tool point on the cubic, the touching
    /// point on the chord between the nodes' touching points.
    fn interpolate(&self, at: TableSpot) -> Option<(Vector3<f64>, Vector3<f64>)> {
        if !self.interpolated.get(at.i).copied().unwrap_or(false) {
            return None;
        }
        let (a, b) = self.interval(at.i);
        let contact = a.touch.contact + (b.touch.contact - a.touch.contact) * at.x;
        Some((hermite_point(&a, &b, at.x), contact))
    }

    /// The ends of interval `i` for [`hermite_point`]: the nodes' touches with their
    /// tangents times the interval's length.
    fn interval(&self, i: usize) -> (TouchNode, TouchNode) {
        let h = self.length[i + 1] - self.length[i];
        (
            TouchNode {
                touch: self.touches[i],
                tangent: self.tangents[i] * h,
            },
            TouchNode {
                touch: self.touches[i + 1],
                tangent: self.tangents[i + 1] * h,
            },
        )
    }
}

/// Most the tool's signed distance to the planning surface may be off, by
/// [`hermite_gap_bound`], where a contact sample's touch is interpolated between the
/// table's exact touches instead of solved, mm: a fifth of the 0.01 mm the planned
/// path must keep to the nominal surface.
pub const INTERPOLATION_TOLERANCE_MM: f64 = 0.002;

/// Fraction of the joint speed and acceleration limits a retimed contact piece is
/// slowed to ([`ContactPath::retime`]): 1 % headroom for the finite differences.
const RETIME_TARGET: f64 = 0.99;
/// Fraction of the limits the other contact pieces may be sped up to when the time
/// added to the slowed ones is given back.
const RETIME_GIVE_BACK: f64 = 0.95;
/// Most a retimed contact leg may take, in multiples of the requested time.
const RETIME_MAX_STRETCH: f64 = 2.0;
/// Most rounds of retiming and rebuilding the inbound leg.
const RETIME_ROUNDS: usize = 4;

/// Table spacing of surface pieces, mm of path, and of the edge pivot, rad.
const TABLE_STEP_MM: f64 = 0.5;
const TABLE_STEP_RAD: f64 = 0.002;
/// A surface point counts as touched by the pad's designated rim point when the lift
/// needed there is below this, mm.
const TOUCHED_LIFT_MM: f64 = 1e-5;
/// A turn of S_p's path sharper than this between table nodes is a corner, rad (3°).
const CORNER_ANGLE: f64 = 0.052;

/// The contact part of a pass: its pieces, their S_p-length tables and time law.
///
/// With the orientation fixed in the world, a flat pad sliding down a concave wall
/// bridges the stretch where the wall's slope passes the pad's tilt: there no surface
/// point is touched by the rim point the pad is placed with (the lift needed is
/// positive), and the pad jumps from touching with its upper rim point to touching
/// with its lower one while S_p sits at the bridging pose. Such interior stretches are
/// skipped (they would make S_p double back), and the planner stops at the corner.
struct ContactPath {
    path: SurfacePath,
    mode: OrientationMode,
    theta: f64,
    shape: crate::tool::ContactShape,
    pieces: Vec<Piece>,
    durations: Vec<f64>,
    /// The touches on either side of the rim's inside edge (rim top just before it,
    /// wall at it) that the world-mode edge pivot interpolates between, or the
    /// contact failure there: solved on first use (the same cold solves every pivot
    /// sample made before, and so the same numbers), since they do not depend on the
    /// pivot parameter.
    edge_ends: std::sync::OnceLock<Result<(Touch, Touch), (f64, f64)>>,
    /// The warm solves' verification-scan memory ([`ScanMemo`]: the same answers). A
    /// lock (never contended: the scans split over threads keep their own, see
    /// [`Self::cold_solves`]) so that the scans can share the path.
    scan_memo: std::sync::Mutex<ScanMemo>,
}

impl ContactPath {
    fn point(&self, kind: PieceKind, p: f64) -> (crate::surface::PathPoint, f64) {
        match kind {
            PieceKind::Surface => {
                let at = self.path.point(p);
                (at, at.slope_rad())
            }
            PieceKind::EdgePivot => {
                let prof = self.path.profile();
                (
                    crate::surface::PathPoint {
                        r: prof.rim_radius(),
                        z: prof.depth(),
                        normal_r: -p.sin(),
                        normal_z: p.cos(),
                        piece: PathPiece::RimTop,
                    },
                    p,
                )
            }
        }
    }

    /// The tool's pitch when it does not depend on the place (world mode): the same
    /// number [`Self::pitch`] gives everywhere.
    fn fixed_pitch(&self) -> Option<f64> {
        (self.mode == OrientationMode::World).then(|| pitch_for(self.mode, self.theta, 0.0))
    }

    fn pitch(&self, kind: PieceKind, p: f64) -> f64 {
        pitch_for(self.mode, self.theta, self.point(kind, p).1)
    }

    fn solve(
        &self,
        kind: PieceKind,
        p: f64,
        warm: Option<(f64, f64)>,
    ) -> Result<Touch, (f64, f64)> {
        self.solve_pitched(kind, p, warm).map(|(t, _)| t)
    }

    /// [`Self::solve`] and [`Self::pitch`] at once: the sample loop needs both, and
    /// the surface point (one path evaluation) is shared; the pitch is computed by the
    /// same expression as in [`Self::pitch`], so it is the same number.
    fn solve_pitched(
        &self,
        kind: PieceKind,
        p: f64,
        warm: Option<(f64, f64)>,
    ) -> Result<(Touch, f64), (f64, f64)> {
        self.solve_pitched_in(kind, p, warm, None)
    }

    /// [`Self::solve_pitched`] with the scan memory `memo`, or the path's own.
    fn solve_pitched_in(
        &self,
        kind: PieceKind,
        p: f64,
        warm: Option<(f64, f64)>,
        memo: Option<&mut ScanMemo>,
    ) -> Result<(Touch, f64), (f64, f64)> {
        if kind == PieceKind::EdgePivot && self.mode == OrientationMode::World {
            // Fixed orientation: the pad's face slides over the edge along the straight
            // line from its pose on the rim top to its pose on the wall (both in the pad
            // plane through the edge point K), lifted along −u wherever the pad would
            // cut the rim's top beside K (the edge is a circle, the pad is flat).
            let ends = *self.edge_ends.get_or_init(|| {
                let edge = self.path.wall_start_mm();
                Ok((
                    self.solve(PieceKind::Surface, edge - 1e-9, None)?,
                    self.solve(PieceKind::Surface, edge, None)?,
                ))
            });
            let (a, b) = ends?;
            let x = (p / FRAC_PI_2).clamp(0.0, 1.0);
            let line = a.tcp + (b.tcp - a.tcp) * x;
            let r = ry(pitch_for(self.mode, self.theta, 0.0));
            let u: Vector3<f64> = r.column(0).into_owned();
            let at = crate::surface::PathPoint {
                r: line.x,
                z: line.z,
                normal_r: -u.x,
                normal_z: -u.z,
                piece: PathPiece::RimTop,
            };
            // No warm start here: see `touch_over_edge`.
            let _ = warm;
            // The edge pivot's slope parameter is `p` itself (see `Self::point`).
            let pitch = pitch_for(self.mode, self.theta, p);
            return touch_over_edge(self.path.profile(), &at, &r, self.shape)
                .map(|t| (t, pitch))
                .map_err(|e| (p, e.gap_mm));
        }
        let (at, slope) = self.point(kind, p);
        let pitch = pitch_for(self.mode, self.theta, slope);
        let r = ry(pitch);
        let prof = self.path.profile();
        match memo {
            Some(memo) => touch_remembering(prof, &at, &r, self.shape, warm, memo),
            None => {
                // A poisoned memo is still a valid one: it only ever holds proven bounds.
                let mut memo = self.scan_memo.lock().unwrap_or_else(|e| e.into_inner());
                touch_remembering(prof, &at, &r, self.shape, warm, &mut memo)
            }
        }
        .map(|t| (t, pitch))
        .map_err(|e| (p, e.gap_mm))
    }

    /// Cold solves ([`Self::solve`] without a warm start) at every parameter of `ps`,
    /// in order, the second half on another thread of rayon's pool where it has one.
    /// A solve's answer does not depend on the memo it uses, so the halves' own memos
    /// give the same touches as one pass; the first failure in order is returned.
    fn cold_solves(&self, kind: PieceKind, ps: &[f64]) -> Result<Vec<Touch>, (f64, f64)> {
        let (a, b) = ps.split_at(ps.len() / 2);
        let (a, b) = rayon::join(|| self.solve_each(kind, a), || self.solve_each(kind, b));
        let mut out = a?;
        out.extend(b?);
        Ok(out)
    }

    /// Cold solves at `ps` in order with a memo of their own.
    fn solve_each(&self, kind: PieceKind, ps: &[f64]) -> Result<Vec<Touch>, (f64, f64)> {
        let mut memo = ScanMemo::default();
        ps.iter()
            .map(|&p| {
                self.solve_pitched_in(kind, p, None, Some(&mut memo))
                    .map(|(t, _)| t)
            })
            .collect()
    }

    fn table(
        &self,
        kind: PieceKind,
        p0: f64,
        p1: f64,
        scanned: Option<Vec<Touch>>,
    ) -> Result<Piece, (f64, f64)> {
        let n = table_nodes(kind, p0, p1);
        let mut param = Vec::with_capacity(n + 1);
        let mut length = Vec::with_capacity(n + 1);
        let mut touches = Vec::with_capacity(n + 1);
        let mut prev: Option<Vector3<f64>> = None;
        let mut warm = None;
        let mut acc = 0.0;
        for i in 0..=n {
            let p = table_param(p0, p1, n, i);
            let t = match scanned.as_ref().and_then(|s| s.get(i)) {
                Some(t) => *t,
                None => self.solve(kind, p, warm)?,
            };
            warm = Some((t.lift_mm, t.rim_angle));
            let c = t.tcp;
            if let Some(q) = prev {
                acc += (c - q).norm();
            }
            prev = Some(c);
            param.push(p);
            length.push(acc);
            touches.push(t);
        }
        let tangents = (0..=n)
            .map(|i| {
                let (j, k) = (i.saturating_sub(1), (i + 1).min(n));
                let dl = length[k] - length[j];
                if dl > 0.0 {
                    (touches[k].tcp - touches[j].tcp) / dl
                } else {
                    Vector3::zeros()
                }
            })
            .collect();
        let mut piece = Piece {
            kind,
            param,
            length,
            touches,
            tangents,
            interpolated: Vec::new(),
        };
        // Only a tool at fixed orientation sliding over the wall and the flat is
        // covered by the bound (see `hermite_gap_bound`); a ball's touch is a closed
        // form, cheaper than the bound, so it is always solved.
        let pad = matches!(self.shape, crate::tool::ContactShape::Pad { .. });
        if pad && self.mode == OrientationMode::World && kind == PieceKind::Surface {
            let w: Vector3<f64> = ry(pitch_for(self.mode, self.theta, 0.0))
                .column(2)
                .into_owned();
            piece.interpolated = (0..n)
                .map(|i| {
                    let (a, b) = piece.interval(i);
                    hermite_gap_bound(self.path.profile(), &w, self.shape, &a, &b)
                        .is_some_and(|e| e <= INTERPOLATION_TOLERANCE_MM)
                })
                .collect();
        }
        Ok(piece)
    }

    /// Splits `[p0, p1]` where S_p's path turns by more than [`CORNER_ANGLE`] between
    /// table nodes (the touching point jumps between rim points or between the rim and
    /// the edge), the corner located by bisection to 1e-9 of the parameter, so the
    /// motion stops there.
    fn split_at_corners(
        &self,
        kind: PieceKind,
        p0: f64,
        p1: f64,
    ) -> Result<CornerSplit, (f64, f64)> {
        let n = table_nodes(kind, p0, p1);
        let at = |p: f64| self.solve(kind, p, None).map(|t| t.tcp);
        let ps: Vec<f64> = (0..=n).map(|i| table_param(p0, p1, n, i)).collect();
        let touches = self.cold_solves(kind, &ps)?;
        let cs: Vec<Vector3<f64>> = touches.iter().map(|t| t.tcp).collect();
        let mut cuts = Vec::new();
        let mut last_dir: Option<(Vector3<f64>, usize)> = None;
        for i in 1..=n {
            let d = cs[i] - cs[i - 1];
            if d.norm() < 1e-9 {
                continue;
            }
            if let Some((prev, j)) = last_dir {
                if prev.angle(&d) > CORNER_ANGLE {
                    // The corner lies in [ps[j], ps[i]]: bisect on "still heading along prev".
                    let (mut lo, mut hi) = (ps[j], ps[i]);
                    let c_lo0 = cs[j];
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        let cm = at(mid)?;
                        let v = cm - c_lo0;
                        if v.norm() < 1e-12 || prev.angle(&v) < 1e-3 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                        if hi - lo < 1e-9 {
                            break;
                        }
                    }
                    cuts.push(0.5 * (lo + hi));
                }
            }
            last_dir = Some((d, i - 1));
        }
        let mut out = Vec::new();
        let mut a = p0;
        for c in cuts {
            if c - a > 1e-6 && p1 - c > 1e-6 {
                out.push((a, c));
                a = c;
            }
        }
        out.push((a, p1));
        // Uncut, the scan's nodes are the table's own.
        let scanned = (out.len() == 1).then_some(touches);
        Ok((out, scanned))
    }

    /// Surface stretches of `[s0, s1]` whose points are touched (interior bridged
    /// stretches removed, located by bisection to 1e-4 mm).
    fn touched_runs(&self, s0: f64, s1: f64) -> Result<Vec<(f64, f64)>, (f64, f64)> {
        let n = ((s1 - s0) / STOP_GRID_MM).ceil().max(2.0) as usize;
        let is_touched = |t: &Touch| t.lift_mm.abs() < TOUCHED_LIFT_MM;
        let touched = |s: f64| {
            self.solve(PieceKind::Surface, s, None)
                .map(|t| is_touched(&t))
        };
        let grid: Vec<f64> = (0..=n)
            .map(|i| s0 + (s1 - s0) * i as f64 / n as f64)
            .collect();
        let flags: Vec<bool> = self
            .cold_solves(PieceKind::Surface, &grid)?
            .iter()
            .map(is_touched)
            .collect();
        if !flags.iter().any(|f| *f) {
            return Ok(vec![(s0, s1)]);
        }
        let edge = |a: f64, b: f64, a_touched: bool| -> Result<f64, (f64, f64)> {
            let (mut lo, mut hi) = (a, b);
            while hi - lo > 1e-4 {
                let mid = 0.5 * (lo + hi);
                if touched(mid)? == a_touched {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            Ok(if a_touched { lo } else { hi })
        };
        let mut runs = Vec::new();
        let mut start = Some(s0);
        for i in 1..=n {
            match (flags[i - 1], flags[i]) {
                (true, false) => {
                    let e = edge(grid[i - 1], grid[i], true)?;
                    if let Some(st) = start.take() {
                        runs.push((st, e));
                    }
                }
                (false, true) => start = Some(edge(grid[i - 1], grid[i], false)?),
                _ => {}
            }
        }
        match start {
            Some(st) => runs.push((st, s1)),
            // Bridged up to the end: keep the end piece (nothing after it to jump to).
            None => {
                if let Some(last) = runs.last_mut() {
                    last.1 = s1;
                }
            }
        }
        if !flags[0] {
            runs[0].0 = s0;
        }
        Ok(runs)
    }

    fn new(
        path: SurfacePath,
        mode: OrientationMode,
        theta: f64,
        shape: crate::tool::ContactShape,
        duration_s: f64,
    ) -> Result<ContactPath, (f64, f64)> {
        let mut cp = ContactPath {
            path,
            mode,
            theta,
            shape,
            pieces: Vec::new(),
            durations: Vec::new(),
            edge_ends: std::sync::OnceLock::new(),
            scan_memo: std::sync::Mutex::new(ScanMemo::default()),
        };
        let length = cp.path.length_mm();
        let edge = cp.path.wall_start_mm();
        let mut spans: Vec<(PieceKind, f64, f64)> = Vec::new();
        if edge > 0.0 {
            // The rim top ends just before the edge: at s = edge the path is on the wall.
            spans.push((PieceKind::Surface, 0.0, edge - 1e-9));
            spans.push((PieceKind::EdgePivot, 0.0, FRAC_PI_2));
        }
        for (a, b) in cp.touched_runs(edge, length)? {
            spans.push((PieceKind::Surface, a, b));
        }
        for (kind, a, b) in spans {
            let (parts, mut scanned) = cp.split_at_corners(kind, a, b)?;
            for (a, b) in parts {
                let piece = cp.table(kind, a, b, scanned.take())?;
                if piece.total() > 1e-6 {
                    cp.pieces.push(piece);
                }
            }
        }
        let weights: Vec<f64> = cp.pieces.iter().map(|p| p.total().sqrt()).collect();
        let total: f64 = weights.iter().sum();
        cp.durations = weights.iter().map(|w| duration_s * w / total).collect();
        Ok(cp)
    }

    /// Slows the pieces of a built inbound leg whose joints break the speed or
    /// acceleration limit, and gives the time back where the others have room.
    ///
    /// `samples` are the first contact and the inbound samples built with the current
    /// durations, `segs` the piece of each inbound sample. Nothing changes (and the
    /// answer is `false`) unless some piece's finite-difference joint speed or
    /// acceleration (as [`crate::check`] measures them) is above its limit. Then every
    /// piece that needs it is stretched in time by the factor that brings its peaks to
    /// [`RETIME_TARGET`] of the limits (a piece's path is fixed and its time law is a
    /// quintic over its duration, so stretching it by `k` divides its joint speeds by
    /// `k` and its accelerations by `k²`), and the time added is taken back from the
    /// other pieces as far as they can be sped up while staying within
    /// [`RETIME_GIVE_BACK`] of the limits and at least half their duration, so the
    /// contact window keeps its length where it can; the total is rounded up to whole
    /// sample periods. A leg that would take more than [`RETIME_MAX_STRETCH`] times
    /// `target_s` is left as it is. Returns `true` when the durations changed (the
    /// leg must be rebuilt and checked again).
    fn retime(
        &mut self,
        samples: &[Sample],
        segs: &[usize],
        dt: f64,
        lim: &crate::request::Limits,
        target_s: f64,
    ) -> bool {
        let n = self.pieces.len();
        let (mut v, mut a) = (vec![0.0f64; n], vec![0.0f64; n]);
        for i in 1..samples.len() {
            let seg = segs[i - 1];
            let dq = (samples[i].joints_rad - samples[i - 1].joints_rad) / dt;
            v[seg] = v[seg].max(dq.amax());
            if i + 1 < samples.len() {
                let d2 = (samples[i + 1].joints_rad - samples[i].joints_rad * 2.0
                    + samples[i - 1].joints_rad)
                    / (dt * dt);
                a[seg] = a[seg].max(d2.amax());
            }
        }
        let need = |k: usize, fraction: f64| {
            (v[k] / (fraction * lim.joint_speed_rad_s))
                .max((a[k] / (fraction * lim.joint_acceleration_rad_s2)).sqrt())
        };
        // The checks' own test, with their relative slack of 1e-9 for rounding.
        let (v_lim, a_lim) = (
            lim.joint_speed_rad_s * (1.0 + 1e-9),
            lim.joint_acceleration_rad_s2 * (1.0 + 1e-9),
        );
        if (0..n).all(|k| v[k] <= v_lim && a[k] <= a_lim) {
            return false;
        }
        let mut stretched = vec![false; n];
        let before = self.durations.clone();
        for (k, (d, st)) in self.durations.iter_mut().zip(&mut stretched).enumerate() {
            let f = need(k, RETIME_TARGET);
            if f > 1.0 {
                *d *= f;
                *st = true;
            }
        }
        // A piece that would need more than RETIME_MAX_STRETCH × the requested time
        // is not a matter of timing (a jump of the IK branch, a kink): leave it to
        // the checks to refuse.
        if self.durations.iter().sum::<f64>() > RETIME_MAX_STRETCH * target_s {
            self.durations = before;
            return false;
        }
        let excess = self.durations.iter().sum::<f64>() - target_s;
        if excess > 0.0 {
            let slack: Vec<f64> = (0..n)
                .map(|k| {
                    if stretched[k] {
                        0.0
                    } else {
                        self.durations[k] * (1.0 - need(k, RETIME_GIVE_BACK).max(0.5))
                    }
                })
                .map(|x| x.max(0.0))
                .collect();
            let room: f64 = slack.iter().sum();
            if room > 0.0 {
                let share = (excess / room).min(1.0);
                for (d, s) in self.durations.iter_mut().zip(&slack) {
                    *d -= share * s;
                }
            }
        }
        let total: f64 = self.durations.iter().sum();
        let rounded = (total / dt - 1e-9).ceil() * dt;
        for d in &mut self.durations {
            *d *= rounded / total;
        }
        true
    }

    /// Total S_p path length, mm.
    fn total_length(&self) -> f64 {
        self.pieces.iter().map(|p| p.total()).sum()
    }

    /// (piece index, parameter, S_p path length from the start) at time `t`.
    #[cfg(test)]
    fn at_time(&self, t: f64) -> (usize, f64, f64) {
        let (k, at, l) = self.at_time_in_piece(t);
        (k, self.pieces[k].param_at(at), l)
    }

    /// (piece index, S_p path length from the piece's start, S_p path length from the
    /// start) at time `t`.
    fn at_time_in_piece(&self, t: f64) -> (usize, f64, f64) {
        let mut t0 = 0.0;
        let mut l0 = 0.0;
        let last = self.pieces.len() - 1;
        for (k, (piece, d)) in self.pieces.iter().zip(&self.durations).enumerate() {
            if t <= t0 + d || k == last {
                let (sig, _, _) = quintic((t - t0) / d);
                let l = piece.total() * sig;
                return (k, l, l0 + l);
            }
            t0 += d;
            l0 += piece.total();
        }
        unreachable!("pieces is not empty")
    }
}

/// Sequential sample builder: owns the arm, the IK and the previous joints.
struct Builder<'a> {
    arm: &'a SerialArm,
    ik: AnalyticIk,
    /// `ik` prepared for the tool rotation of the last Cartesian sample
    /// ([`AnalyticIk::orient`]: the rotation-only work shared along a run), keyed by
    /// the bits of its (yaw, pitch) (so −0 and 0 stay apart; roll is 0). Its rotation
    /// is the quaternion [`WorldCoordinates::to_pose`] computes.
    oriented: Option<([u64; 2], OrientedIk<'a>)>,
    /// The branch every Cartesian sample is solved in (fixed by the pre-approach pose).
    stance: Label,
    dt: f64,
    origin: Vector3<f64>,
    /// The plan index of `samples[0]` (a builder holds one part of the plan).
    index0: usize,
    samples: Vec<Sample>,
    q: JointVector,
}

impl Builder<'_> {
    /// The time of the next sample, s.
    fn time(&self) -> f64 {
        (self.index0 + self.samples.len()) as f64 * self.dt
    }

    fn push_joints(&mut self, q: JointVector, motion: Motion, event: Option<Event>) {
        let pose = forward_kinematics(self.arm, &q);
        let w = WorldCoordinates::from_pose(&pose);
        self.samples.push(Sample {
            time_s: self.time(),
            sp_mm: Vector3::new(w.x, w.y, w.z),
            yaw_pitch_roll: [w.yaw, w.pitch, w.roll],
            contact_mm: None,
            joints_rad: q,
            expected_contact: false,
            event,
            azimuth_rad: None,
            motion,
            mirror_of: None,
        });
        self.q = q;
    }

    /// Holds the current joints until sample index `end` (exclusive).
    fn hold_until(&mut self, end: usize, event: Option<Event>) {
        if self.samples.len() < end {
            self.push_joints(self.q, Motion::Hold, event);
        }
        while self.samples.len() < end {
            let mut s = *self.samples.last().expect("a sample was just pushed");
            s.time_s = self.time();
            s.event = None;
            self.samples.push(s);
        }
    }

    /// Joint-space quintic from the current joints to `target`, `n` samples; the last
    /// sample is exactly `target`.
    fn joint_move(
        &mut self,
        target: JointVector,
        n: usize,
        first_event: Option<Event>,
        last_event: Option<Event>,
    ) {
        let start = self.q;
        for k in 1..=n {
            let (sig, _, _) = quintic(k as f64 / n as f64);
            let q = start + (target - start) * sig;
            let ev = if k == 1 {
                first_event
            } else if k == n {
                last_event
            } else {
                None
            };
            self.push_joints(q, Motion::JointSpace, ev);
        }
    }

    /// Solves and pushes a Cartesian sample given in the world.
    #[allow(clippy::too_many_arguments)]
    fn push_cartesian(
        &mut self,
        sp: Vector3<f64>,
        yaw: f64,
        pitch: f64,
        contact: Option<Vector3<f64>>,
        azimuth: Option<f64>,
        event: Option<Event>,
    ) -> Result<(), PlanError> {
        let w = WorldCoordinates {
            x: sp.x,
            y: sp.y,
            z: sp.z,
            yaw: arm::math::wrap_angle(yaw),
            pitch,
            roll: 0.0,
        };
        let time = self.time();
        // The prepared rotation stays while the orientation does (every sample of a
        // world-mode run); the pose is the one `w.to_pose()` builds.
        let key = [w.yaw.to_bits(), w.pitch.to_bits()];
        if self.oriented.as_ref().is_some_and(|(k, _)| *k != key) {
            self.oriented = None;
        }
        let (_, oriented) = self.oriented.get_or_insert_with(|| {
            let r = UnitQuaternion::from_euler_angles(w.roll, w.pitch, w.yaw);
            (key, self.ik.orient(self.arm, &r))
        });
        // The sample with the joints the solve starts from, where σ_min is reported
        // should it fail.
        let mut sample = Sample {
            time_s: time,
            sp_mm: sp,
            yaw_pitch_roll: [w.yaw, w.pitch, 0.0],
            contact_mm: contact,
            joints_rad: self.q,
            expected_contact: contact.is_some(),
            event,
            azimuth_rad: azimuth,
            motion: Motion::Cartesian,
            mirror_of: None,
        };
        let sol = oriented
            .solve_label(&sp, self.stance, &self.q)
            .map_err(|e| with_sigma(ik_failure(e, time, w, azimuth), self.arm, &[sample]))?;
        sample.joints_rad = sol.joints_rad;
        self.samples.push(sample);
        self.q = sol.joints_rad;
        Ok(())
    }

    /// World point of a meridian-frame point at azimuth ψ.
    fn world(&self, p: &Vector3<f64>, psi: f64) -> Vector3<f64> {
        self.origin + rz(psi) * p
    }

    /// Straight line (quintic) from the current S_p to `to` at fixed orientation, `n`
    /// samples of which the first `count` are pushed.
    fn line(
        &mut self,
        to: Vector3<f64>,
        yaw: f64,
        pitch: f64,
        n: usize,
        count: usize,
    ) -> Result<(), PlanError> {
        let from = self.samples.last().map(|s| s.sp_mm).unwrap_or(to);
        for k in 1..=count.min(n) {
            let (sig, _, _) = quintic(k as f64 / n as f64);
            self.push_cartesian(from + (to - from) * sig, yaw, pitch, None, None, None)?;
        }
        Ok(())
    }

    /// Trajectory 1's curved approach along `arc` (or, `reverse`, its departure) at
    /// ψ = 0 with the tool at `pitch`, the arc's angle following a quintic; `n`
    /// samples of which the first `count` are pushed.
    fn arc(
        &mut self,
        arc: &ApproachArc,
        pitch: f64,
        n: usize,
        reverse: bool,
        count: usize,
    ) -> Result<(), PlanError> {
        for k in 1..=count.min(n) {
            let (sig, _, _) = quintic(k as f64 / n as f64);
            let x = if reverse { 1.0 - sig } else { sig };
            let w = self.world(&arc.point(x), 0.0);
            self.push_cartesian(w, 0.0, pitch, None, None, None)?;
        }
        Ok(())
    }
}

/// Trajectory 1's long curved approach (reversed: its departure) in the meridian
/// plane at ψ = 0 (r along x, z up, mm): an arc of the circle of radius `R` through the
/// first-contact S_p `c` whose tangent there is the pressing direction
/// `u = (sin λ, 0, −cos λ)`, λ being u's angle from the vertical (pitch `π/2 − λ`; the
/// contact angle θ on the rim's flat top). Centre `m = c − R·(cos λ, 0, sin λ)`; points
/// `m + R·(cos φ, 0, sin φ)`, φ from π/2 (the circle's top, `R·cos λ` in from `c` and
/// `R·(1 − sin λ)` above it, moving horizontally outward) down to λ (at `c`, moving
/// along u); length `R·(π/2 − λ)`.
///
/// Why this shape: the pad lands on the rim moving along its own normal, so it does
/// not slide as it touches, and the whole arc lies on the inward side of the line
/// through `c` along u. The first version was the same circle with λ = 0 whatever the
/// tilt (a quarter circle from `c + (−R, 0, R)` ending straight down); it bulged
/// outward and upward of `c`, the way the A465's wrist centre moves away from the
/// shoulder, and on the former default cell (axis at x 450, y 0, chuck 220 mm) took
/// the wrist centre 6 mm further out than at the contact itself: σ_min 0.0496 against
/// the 0.04 threshold at 30°, and out of reach 20 mm further away. On this arc the
/// component of `point − c` along any direction at angle φ_g ∈ [−π/2, λ] above the
/// outward horizontal is `R·(cos(φ − φ_g) − cos(λ − φ_g)) ≤ 0` for φ ∈ [λ, π/2]:
/// nothing on it is further out that way than `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ApproachArc {
    /// Circle centre m, meridian frame, mm.
    centre: Vector3<f64>,
    /// R, mm.
    radius: f64,
    /// λ, rad, in [0, π/2).
    landing: f64,
}

impl ApproachArc {
    /// The arc ending at S_p `contact` (meridian frame, mm) moving along the pressing
    /// direction of a tool at `pitch` (rad; `π/2 − θ` on the rim's top).
    fn new(contact: Vector3<f64>, radius: f64, pitch: f64) -> ApproachArc {
        // pitch ∈ [10°, 90°] for contact angles in [0°, 80°]; the clamp only keeps the
        // arc from degenerating (λ → π/2 would leave no arc).
        let landing = (FRAC_PI_2 - pitch).clamp(0.0, FRAC_PI_2 - 1e-3);
        let (sl, cl) = landing.sin_cos();
        ApproachArc {
            centre: contact - Vector3::new(radius * cl, 0.0, radius * sl),
            radius,
            landing,
        }
    }

    /// The point at fraction `x` ∈ [0, 1] of the arc's angle from its top (0) to the
    /// contact (1), meridian frame, mm.
    fn point(&self, x: f64) -> Vector3<f64> {
        let phi = FRAC_PI_2 - (FRAC_PI_2 - self.landing) * x;
        self.centre + Vector3::new(self.radius * phi.cos(), 0.0, self.radius * phi.sin())
    }

    /// The arc's top, where the approach starts (the pre-approach S_p), meridian
    /// frame, mm.
    fn top(&self) -> Vector3<f64> {
        self.point(0.0)
    }

    /// Arc length `R·(π/2 − λ)`, mm.
    fn length_mm(&self) -> f64 {
        self.radius * (FRAC_PI_2 - self.landing)
    }
}

fn ik_failure(e: IkError, time_s: f64, pose: WorldCoordinates, azimuth: Option<f64>) -> PlanError {
    let (measured, limit, by) = match e {
        IkError::OutOfReach {
            distance_mm,
            min_mm,
            max_mm,
        } => {
            let by = if distance_mm > max_mm {
                distance_mm - max_mm
            } else {
                min_mm - distance_mm
            };
            (
                distance_mm,
                if distance_mm > max_mm { max_mm } else { min_mm },
                by,
            )
        }
        IkError::JointLimits { excess, .. } => {
            let worst = excess.excess_rad.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (worst, 0.0, worst)
        }
        IkError::InvalidInput { value, .. } => (value, 0.0, f64::NAN),
        IkError::WrongArm => (f64::NAN, f64::NAN, f64::NAN),
    };
    fail(
        CheckKind::InverseKinematics,
        time_s,
        pose,
        azimuth,
        measured,
        limit,
        by,
        format!("{} ({})", e, e.kind()),
    )
}

/// Index of the sample at time `t` on a grid of period `dt`.
fn index(t: f64, dt: f64) -> usize {
    (t / dt).round() as usize
}

/// Plans `request` in `cell` and checks the result (see [`crate::check`]).
pub fn plan(cell: &Cell, request: &PlanRequest) -> Result<Plan, PlanError> {
    let request = request.validated()?;
    let cell = cell.clone().validated()?;
    let nominal = cell.profile()?;
    let lim = request.limits;
    let tl = request.timeline;
    let dt = lim.sample_period_s;
    let arm = cell.arm();
    let ik = AnalyticIk::new(&arm).map_err(|e| PlanError::Reachability(e.to_string()))?;
    let theta = request.contact_angle_rad;
    let trajectory1 = matches!(request.kind, TrajectoryKind::Thesis1);
    // The surface the plan believes in: Trajectory 1 assumes no flat.
    let (planning, rim_top) = if trajectory1 {
        (
            flatless_profile(&cell.bowl)?,
            T1_RIM_TOP_FRACTION * cell.bowl.rim_width,
        )
    } else {
        (nominal, 0.0)
    };
    let path = SurfacePath::new(planning, rim_top);
    let has_flat = !trajectory1 && nominal.flat_radius() > 0.0;
    let flat_start = path.flat_start_mm();
    let half_pass_s = 0.5 * (tl.contact_end_s - tl.contact_start_s);
    let (surface_s, spiral_turns) = match request.kind {
        TrajectoryKind::Spiral { turns } => (turns * tl.spiral_turn_s, Some(turns)),
        _ => (half_pass_s, None),
    };
    let mut pass = ContactPath::new(
        path,
        request.orientation,
        theta,
        cell.tool.contact,
        surface_s,
    )
    .map_err(|(s, g)| {
        PlanError::Check(Box::new(crate::error::CheckFailure {
            check: CheckKind::ContactSolver,
            time_s: tl.contact_start_s,
            pose: WorldCoordinates::from_array([0.0; 6]),
            azimuth_rad: None,
            measured: g,
            limit: 1e-7,
            by: g.abs(),
            detail: format!("the pad does not settle on the surface at parameter {s:.4}"),
            sigma_min: None,
        }))
    })?;
    if pass.pieces.is_empty() {
        return Err(PlanError::Reachability(
            "the contact path has no length".into(),
        ));
    }
    let path_len = pass.total_length();
    // The spiral starts on the far wall (azimuth 0) on an upright arm; hung above the
    // bowl, it is centred on azimuth 0 so joint 1 (or the wrist) sweeps symmetrically.
    let psi0 = match (spiral_turns, cell.mounting) {
        (Some(t), crate::layout::Mounting::Inverted { .. }) => PI - PI * t,
        _ => 0.0,
    };
    let azimuth_of = |l: f64| spiral_turns.map(|t| psi0 + TAU * t * l / path_len);

    let origin = cell.bowl_origin_mm();

    // First contact and the pre-approach pose.
    let kind0 = pass.pieces[0].kind;
    let p0 = pass.pieces[0].param[0];
    let first = pass
        .solve(kind0, p0, None)
        .map_err(|(_, g)| PlanError::Reachability(format!("no first contact (gap {g} mm)")))?;
    let pitch0 = pass.pitch(kind0, p0);
    let yaw0 = azimuth_of(0.0).unwrap_or(0.0);
    let first_sp = b_world(origin, &first.tcp, yaw0);
    // Trajectory 1 comes down its arc (at ψ = 0: it has no spiral).
    let arc = ApproachArc::new(first.tcp, tl.arc_radius_mm, pitch0);
    let pre_sp = if trajectory1 {
        b_world(origin, &arc.top(), 0.0)
    } else {
        first_sp + Vector3::new(0.0, 0.0, tl.approach_height_mm)
    };
    let pre = WorldCoordinates {
        x: pre_sp.x,
        y: pre_sp.y,
        z: pre_sp.z,
        yaw: arm::math::wrap_angle(yaw0),
        pitch: pitch0,
        roll: 0.0,
    };
    let ready = *arm.ready_position();
    let sol = ik.solve(&arm, &pre.to_pose(), Stance::FREE, &ready).map_err(|e| {
        PlanError::Reachability(format!(
            "the pre-approach pose (x {:.1} y {:.1} z {:.1} mm, pitch {:.3} rad) has no solution: {e}",
            pre.x, pre.y, pre.z, pre.pitch
        ))
    })?;
    // Every Cartesian sample from here on is solved in this one branch.
    let stance_label: Label = sol.label;
    let builder = |index0: usize, capacity: usize, q: JointVector| Builder {
        arm: &arm,
        ik,
        oriented: None,
        stance: stance_label,
        dt,
        origin,
        index0,
        samples: Vec::with_capacity(capacity),
        q,
    };
    let q_pre = sol.joints_rad;
    let dq = (q_pre - ready).abs().max();
    let joint_move_s =
        quintic_duration(dq, lim.joint_speed_rad_s, lim.joint_acceleration_rad_s2, dt);
    let i_leave = index(tl.leave_ready_s, dt);
    let i_contact = index(tl.contact_start_s, dt);
    let n_joint = index(joint_move_s, dt).max(1);
    let approach_len = if trajectory1 {
        arc.length_mm()
    } else {
        tl.approach_height_mm
    };
    let line_min_s = quintic_duration(approach_len, LINE_SPEED_MM_S, LINE_ACCELERATION_MM_S2, dt);
    let n_approach = i_contact as i64 - i_leave as i64 - n_joint as i64;
    if n_approach < 1 || (n_approach as f64) * dt < line_min_s - 1e-9 {
        return Err(PlanError::Timeline(format!(
            "the joint move from ready to the pre-approach pose takes {joint_move_s:.3} s at {} rad/s and the approach {line_min_s:.3} s, \
             but leave ready ({} s) to first contact ({} s) leaves only {:.3} s (leave ready at {:.2} s at the latest)",
            lim.joint_speed_rad_s,
            tl.leave_ready_s,
            tl.contact_start_s,
            tl.contact_start_s - tl.leave_ready_s,
            // Down to the 10 ms below, and a sample more for the rounding to samples.
            ((tl.contact_start_s - joint_move_s - line_min_s - dt) * 100.0).floor() / 100.0
        )));
    }
    let n_approach = n_approach as usize;

    // The first contact, the approach's last sample: solved on its own, nearest the
    // pre-approach joints, so that the three parts of the plan — to the bowl, in
    // contact, back to ready — each start from a known sample and are built at once
    // (below). Along the approach the stance and the orientation are fixed, so the
    // closed form gives the same joints from any nearby seed but at the wrist
    // singularity, which the approach does not reach on a valid plan.
    let first_contact = (|| -> Result<Sample, PlanError> {
        let mut b = builder(i_contact, 1, q_pre);
        b.push_cartesian(
            first_sp,
            yaw0,
            pitch0,
            None,
            None,
            Some(Event::ContactStart),
        )?;
        let mut s = b.samples[0];
        s.contact_mm = Some(b_world(origin, &first.contact, yaw0));
        s.azimuth_rad = azimuth_of(0.0);
        s.expected_contact = true;
        Ok(s)
    })();
    let passes = match request.kind {
        TrajectoryKind::Passes(n) => n,
        _ => 1,
    };
    // To the bowl: hold at ready, joint move, the approach up to (not including) the
    // first contact.
    let to_bowl = || -> Result<Builder, PlanError> {
        // Room for the whole of a single pass's plan, which is appended to it (a
        // longer one grows).
        let mut b = builder(
            0,
            i_contact
                + 2 * index(surface_s, dt) * passes as usize
                + index(tl.return_s + tl.final_hold_s, dt)
                + 8,
            ready,
        );
        b.hold_until(i_leave + 1, None);
        if let Some(s) = b.samples.last_mut() {
            s.event = Some(Event::LeaveReady);
        }
        b.joint_move(q_pre, n_joint, None, None);
        // Its last sample is the first contact, solved above.
        if trajectory1 {
            b.arc(&arc, pitch0, n_approach, false, n_approach - 1)?;
        } else {
            b.line(first_sp, yaw0, pitch0, n_approach, n_approach - 1)?;
        }
        Ok(b)
    };

    // In contact: from the first contact to the last (every pass, with the index
    // moves between them), in a builder that starts with the first contact.
    let in_contact = |pass: &mut ContactPath,
                      first_contact: Sample|
     -> Result<Builder, PlanError> {
        let mut n_surface = index(surface_s, dt);
        let mut b = builder(
            i_contact,
            2 * n_surface * passes as usize + 1,
            first_contact.joints_rad,
        );
        b.samples.push(first_contact);
        // The inbound contact leg of a pass, `n` samples after the current last one
        // (the first contact): the contact solve and the IK of every sample; returns
        // the piece of each sample pushed.
        let inbound =
            |b: &mut Builder, pass: &ContactPath, n: usize| -> Result<Vec<usize>, PlanError> {
                let mut segs = Vec::with_capacity(n);
                let mut warm: Option<(f64, f64)> = Some((first.lift_mm, first.rim_angle));
                let mut seg_prev = 0usize;
                let mut flat_marked = false;
                for k in 1..=n {
                    let t = k as f64 * dt;
                    let (seg, in_piece, l) = pass.at_time_in_piece(t);
                    let piece = &pass.pieces[seg];
                    let (spot, exact) = piece.locate(in_piece);
                    let param = piece.param_at_spot(spot, exact);
                    let kind = piece.kind;
                    if seg != seg_prev {
                        warm = None;
                        seg_prev = seg;
                    }
                    let solved = match (piece.interpolate(spot), pass.fixed_pitch()) {
                        (Some((tcp, contact)), Some(pitch)) => {
                            // A neighbouring exact touch for the next solve, should it need one.
                            let node = &piece.touches[spot.i + 1];
                            warm = Some((node.lift_mm, node.rim_angle));
                            Ok((tcp, contact, pitch))
                        }
                        _ => pass.solve_pitched(kind, param, warm).map(|(t, pitch)| {
                            warm = Some((t.lift_mm, t.rim_angle));
                            (t.tcp, t.contact, pitch)
                        }),
                    };
                    let (tcp, contact, pitch) = match solved {
                        Ok(t) => t,
                        Err((_, g)) => {
                            let time = b.time();
                            return Err(fail(
                                CheckKind::ContactSolver,
                                time,
                                b.samples.last().map(|x| x.pose()).unwrap_or(pre),
                                azimuth_of(l),
                                g,
                                1e-7,
                                g.abs(),
                                format!(
                                    "the pad does not settle on the surface at parameter {param:.4}"
                                ),
                            ));
                        }
                    };
                    let psi = azimuth_of(l).unwrap_or(0.0);
                    let mut event = None;
                    if has_flat && !flat_marked && kind == PieceKind::Surface && param >= flat_start
                    {
                        event = Some(Event::FlatReached);
                        flat_marked = true;
                    }
                    if k == n && spiral_turns.is_none() {
                        event = Some(Event::Centre);
                    }
                    let sp = b.world(&tcp, psi);
                    let c = b.world(&contact, psi);
                    b.push_cartesian(sp, psi, pitch, Some(c), azimuth_of(l), event)?;
                    segs.push(seg);
                }
                Ok(segs)
            };
        for p in 0..passes {
            if p > 0 {
                // Lift, let the chuck index the bowl by 360°/N, descend.
                let n_lift = index(tl.index_lift_s, dt).max(1);
                b.line(pre_sp, 0.0, pitch0, n_lift, n_lift)?;
                let i_dwell_end = b.samples.len() + index(tl.index_dwell_s, dt);
                let q = b.q;
                let mut first_dwell = true;
                while b.samples.len() < i_dwell_end {
                    let mut s = *b.samples.last().expect("not empty");
                    s.time_s = b.time();
                    s.event = if first_dwell {
                        Some(Event::Index)
                    } else {
                        None
                    };
                    s.motion = Motion::Hold;
                    s.joints_rad = q;
                    first_dwell = false;
                    b.samples.push(s);
                }
                b.line(first_sp, 0.0, pitch0, n_lift, n_lift)?;
                if let Some(s) = b.samples.last_mut() {
                    s.contact_mm = Some(b_world(origin, &first.contact, 0.0));
                    s.expected_contact = true;
                }
            }
            // Inbound: rim → centre, on the first pass retimed until every piece keeps
            // the joint limits (see `ContactPath::retime`).
            let start = b.samples.len() - 1;
            let mut segs = inbound(&mut b, pass, n_surface)?;
            if p == 0 {
                for _ in 0..RETIME_ROUNDS {
                    if !pass.retime(&b.samples[start..], &segs, dt, &lim, surface_s) {
                        break;
                    }
                    n_surface = index(pass.durations.iter().sum::<f64>(), dt);
                    b.samples.truncate(start + 1);
                    b.q = b.samples[start].joints_rad;
                    segs = inbound(&mut b, pass, n_surface)?;
                }
            }
            if spiral_turns.is_some() {
                break;
            }
            // Outbound: the exact time reverse of the inbound leg.
            let end = b.samples.len() - 1;
            for k in (start..end).rev() {
                let mut s = b.samples[k];
                s.time_s = b.time();
                s.mirror_of = Some(b.index0 + k);
                s.event = match s.event {
                    Some(Event::FlatReached) => None,
                    Some(Event::ContactStart) => None,
                    e => e,
                };
                // The mirror of the first flat sample leaves the flat.
                if b.samples[k].event == Some(Event::FlatReached) {
                    s.event = Some(Event::FlatLeft);
                }
                if s.motion != Motion::Cartesian {
                    s.motion = Motion::Cartesian;
                }
                b.q = s.joints_rad;
                b.samples.push(s);
            }
            if let Some(s) = b.samples.last_mut() {
                s.event = if p + 1 == passes {
                    Some(Event::ContactEnd)
                } else {
                    None
                };
            }
        }
        if spiral_turns.is_some() {
            if let Some(s) = b.samples.last_mut() {
                s.event = Some(Event::ContactEnd);
            }
        }
        Ok(b)
    };

    // Back to ready: leave the bowl and the joint move to ready, in a builder that
    // starts with the last contact sample `last` (plan index `at`).
    let to_ready = |last: Sample, at: usize| -> Result<Builder, PlanError> {
        let mut b = builder(
            at,
            index(tl.return_s + tl.final_hold_s, dt) + 2,
            last.joints_rad,
        );
        b.samples.push(last);
        let i_ready = index(tl.return_s, dt);
        // The spiral ends at the centre, deep in the bowl: it leaves straight up to a
        // pad radius above the pre-approach height over the rim (at least
        // `approach_height_mm`), so the joint move back to ready swings the tilted pad
        // over the rim, not through the wall.
        let (leave_to, leave_yaw) = if spiral_turns.is_some() {
            let z = (pre_sp.z + cell.tool.contact_radius_mm())
                .max(last.sp_mm.z + tl.approach_height_mm);
            (
                Vector3::new(last.sp_mm.x, last.sp_mm.y, z),
                last.yaw_pitch_roll[0],
            )
        } else {
            (pre_sp, 0.0)
        };
        let leave_pitch = last.yaw_pitch_roll[1];
        // Size the return joint move from the joints at the end of the departure
        // (the departure ends at the pre-approach pose in the same branch: q_pre for a pass).
        let q_departed = if spiral_turns.is_some() {
            let w = WorldCoordinates {
                x: leave_to.x,
                y: leave_to.y,
                z: leave_to.z,
                yaw: arm::math::wrap_angle(leave_yaw),
                pitch: leave_pitch,
                roll: 0.0,
            };
            b.ik.solve_label(&arm, &w.to_pose(), b.stance, &last.joints_rad)
                .map(|s| s.joints_rad)
                .unwrap_or(last.joints_rad)
        } else {
            q_pre
        };
        let back_s = quintic_duration(
            (q_departed - ready).abs().max(),
            lim.joint_speed_rad_s,
            lim.joint_acceleration_rad_s2,
            dt,
        );
        let n_back = index(back_s, dt).max(1);
        let n_depart = i_ready as i64 - n_back as i64;
        let depart_len = if trajectory1 {
            arc.length_mm()
        } else {
            (leave_to - last.sp_mm).norm()
        };
        let depart_min = quintic_duration(depart_len, LINE_SPEED_MM_S, LINE_ACCELERATION_MM_S2, dt);
        if (n_depart as f64) * dt < depart_min - 1e-9 {
            return Err(PlanError::Timeline(format!(
                "leaving the bowl ({depart_min:.3} s) and the joint move back to ready ({back_s:.3} s) do not fit in the return time of {} s (it needs {:.2} s at least)",
                tl.return_s,
                // Up to the 10 ms above, and a sample more for the rounding to samples.
                ((depart_min + back_s + dt) * 100.0).ceil() / 100.0
            )));
        }
        if trajectory1 {
            b.arc(&arc, pitch0, n_depart as usize, true, n_depart as usize)?;
        } else {
            b.line(
                leave_to,
                leave_yaw,
                leave_pitch,
                n_depart as usize,
                n_depart as usize,
            )?;
        }
        b.joint_move(ready, n_back, None, Some(Event::ReadyReached));
        let i_end = b.samples.len() + index(tl.final_hold_s, dt);
        b.hold_until(i_end, None);
        Ok(b)
    };

    // A single radial pass ends where it began: its last contact sample is the
    // mirror of the first (same pose and joints), so the way back is known before
    // the contact is planned, and is built beside it with the way to the bowl: that
    // way reversed where the return has time for it (`mirrored_return`). Otherwise
    // it waits for the last contact sample `last` (plan index `at`).
    let single_pass = spiral_turns.is_none() && passes == 1;
    let way_back = |outbound: &[Sample], last: Sample, at: usize| {
        let mirrored = single_pass.then(|| {
            mirrored_return(
                outbound,
                (i_leave, i_leave + n_joint),
                last,
                at,
                index(tl.return_s, dt),
                index(tl.final_hold_s, dt),
                dt,
            )
        });
        match mirrored.flatten() {
            Some(samples) => Ok(samples),
            None => to_ready(last, at).map(|b| b.samples),
        }
    };
    let early_back = single_pass;
    #[cfg(test)]
    let early_back = early_back && !tests::BACK_AFTER_CONTACT.with(|c| c.get());
    // Failures in time order: on the way to the bowl, at the first contact, in contact.
    let first_contact = match first_contact {
        Ok(s) => s,
        Err(e) => return Err(to_bowl().err().unwrap_or(e)),
    };
    // Each part is checked where it was built, but for the samples whose rate windows
    // reach into the next part: those are checked once the parts are joined.
    let check = |samples: &[Sample], range: std::ops::Range<usize>| {
        check::check_part(
            &cell,
            &nominal,
            &arm,
            &lim,
            samples,
            range,
            dt,
            check::Evaluation::Certified,
        )
    };
    let checked = |samples: Vec<Sample>, range: std::ops::Range<usize>| {
        let c = check(&samples, range);
        (samples, c)
    };
    let back_part = |samples: Vec<Sample>| {
        let n = samples.len();
        checked(samples, 1..n)
    };
    // Where the last contact sample falls unless the contact is retimed.
    let at_expected = i_contact + 2 * index(surface_s, dt);
    let ((to_bowl, early_return), in_contact) = rayon::join(
        || {
            let bowl = to_bowl().map(|b| {
                let n = b.samples.len();
                checked(b.samples, 0..n.saturating_sub(1))
            });
            // (Without the way to the bowl the plan fails with its error.)
            let back = match &bowl {
                Ok((outbound, _)) if early_back => {
                    Some(way_back(outbound, first_contact, at_expected).map(back_part))
                }
                _ => None,
            };
            (bowl, back)
        },
        // The contact is most of the work: its checks run in two halves, the
        // second on the other thread once that has built the way to the bowl.
        || {
            in_contact(&mut pass, first_contact).map(|b| {
                let n = b.samples.len().saturating_sub(1);
                let mid = (1 + check::split_for_checks(&b.samples[1.min(n)..n])).min(n);
                let (early, late) =
                    rayon::join(|| check(&b.samples, 1..mid), || check(&b.samples, mid..n));
                (b.samples, [early, late])
            })
        },
    );
    let (mut samples, bowl_check) = to_bowl?;
    let (contact, [contact_early, contact_late]) = in_contact?;
    let at = samples.len() + contact.len() - 1;
    let last = *contact.last().expect("starts with the first contact");
    let (back, back_check) = match early_return {
        Some(Ok(done)) if at == at_expected => done,
        // Retimed: the way back depends only on the last contact sample's pose and
        // joints, which are the first contact's; only its times move (to those a
        // builder starting at `at` gives), and it is checked again.
        Some(Ok((mut back, _))) => {
            for (j, s) in back.iter_mut().enumerate() {
                s.time_s = (at + j) as f64 * dt;
            }
            back_part(back)
        }
        Some(Err(e)) if at == at_expected => return Err(e),
        // A failure whose time moved with the contact's end, or more than one pass:
        // built where the contact ends.
        _ => back_part(way_back(&samples, last, at)?),
    };
    samples.extend_from_slice(&contact);
    samples.extend_from_slice(&back[1..]);
    let first_edge = check(&samples, i_contact.saturating_sub(1)..i_contact + 1);
    // (A contact of one sample is the first contact, already at the first edge.)
    let last_edge = check(&samples, at.max(i_contact + 1)..at + 1);
    let report = check::merge_parts([
        bowl_check,
        first_edge,
        contact_early,
        contact_late,
        last_edge,
        back_check,
    ])
    .map_err(|e| with_sigma(e, &arm, &samples))?;
    Ok(Plan {
        samples,
        sample_period_s: dt,
        stance: stance_label,
        report,
    })
}

/// The way back to ready of a single radial pass as the time reverse of the way to
/// the bowl: from `last` (the last contact sample at plan index `at`, with the first
/// contact's pose and joints) the approach backwards, a hold at the pre-approach pose
/// for what the return time `i_ready` (samples) leaves over, the joint move backwards
/// to ready (its last sample carries [`Event::ReadyReached`]) and `final_hold`
/// samples there. `outbound` is the plan from index 0 up to the first contact
/// (exclusive), holding at ready up to `i_leave` (the [`Event::LeaveReady`] sample)
/// and reaching the pre-approach pose at `i_pre`, where the approach starts. `None`
/// when the return is shorter than the way there (it is then built, faster than the
/// approach).
///
/// Every reversed sample carries `mirror_of`, so the checks reuse the outbound
/// results, and none is solved again: the return costs copies where building it
/// solved one IK or forward kinematics per sample.
fn mirrored_return(
    outbound: &[Sample],
    (i_leave, i_pre): (usize, usize),
    last: Sample,
    at: usize,
    i_ready: usize,
    final_hold: usize,
    dt: f64,
) -> Option<Vec<Sample>> {
    let pause = i_ready.checked_sub(outbound.len() - i_leave)?;
    let mut out = Vec::with_capacity(i_ready + final_hold + 1);
    out.push(last);
    let push = |out: &mut Vec<Sample>, mut s: Sample, k: Option<usize>| {
        s.time_s = (at + out.len()) as f64 * dt;
        s.mirror_of = k;
        s.event = None;
        out.push(s);
    };
    for k in (i_pre..outbound.len()).rev() {
        push(&mut out, outbound[k], Some(k));
    }
    let held = Sample {
        motion: Motion::Hold,
        ..outbound[i_pre]
    };
    for _ in 0..pause {
        push(&mut out, held, None);
    }
    for k in (i_leave..i_pre).rev() {
        push(&mut out, outbound[k], Some(k));
    }
    let ready = out.len() - 1;
    out[ready].event = Some(Event::ReadyReached);
    let rest = Sample {
        motion: Motion::Hold,
        mirror_of: None,
        event: None,
        ..out[ready]
    };
    for _ in 0..final_hold {
        push(&mut out, rest, None);
    }
    Some(out)
}

/// Adds σ_min at the failing sample (or the one before an IK failure) to a check failure.
fn with_sigma(e: PlanError, arm: &SerialArm, samples: &[Sample]) -> PlanError {
    match e {
        PlanError::Check(mut c) => {
            let k = samples
                .iter()
                .position(|s| s.time_s >= c.time_s - 1e-9)
                .unwrap_or(samples.len())
                .min(samples.len().saturating_sub(1));
            if let Some(s) = samples.get(k) {
                let j = arm::jacobian(arm, &s.joints_rad);
                c.sigma_min = Some(
                    arm::singularity_measure(&j, arm.characteristic_length_mm()).min_singular_value,
                );
            }
            PlanError::Check(c)
        }
        other => other,
    }
}

fn b_world(origin: Vector3<f64>, p: &Vector3<f64>, psi: f64) -> Vector3<f64> {
    origin + rz(psi) * p
}

/// The profile a trajectory kind plans on (Trajectory 1: the flat-less ellipse).
pub fn planning_profile(cell: &Cell, kind: TrajectoryKind) -> Result<BowlProfile, PlanError> {
    if matches!(kind, TrajectoryKind::Thesis1) {
        flatless_profile(&cell.bowl)
    } else {
        cell.profile()
    }
}

/// Which path piece a plan's contact location is on at arc length `s` (for tests).
pub fn piece_at(cell: &Cell, kind: TrajectoryKind, s: f64) -> Result<PathPiece, PlanError> {
    let rim_top = if matches!(kind, TrajectoryKind::Thesis1) {
        T1_RIM_TOP_FRACTION * cell.bowl.rim_width
    } else {
        0.0
    };
    Ok(SurfacePath::new(planning_profile(cell, kind)?, rim_top)
        .point(s)
        .piece)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::pad_signed_distance;
    use cell::BowlDimensions;

    thread_local! {
        /// Set by a test to build the way back after the contact, as for a spiral,
        /// even for a single radial pass (see [`plan`]).
        pub(super) static BACK_AFTER_CONTACT: std::cell::Cell<bool> =
            const { std::cell::Cell::new(false) };
    }

    /// Property: the plan (or the failure) is the same bit for bit whether its parts
    /// are built on two threads or on one, and whether the way back of a single pass
    /// is built beside the contact from the first contact or after it from the last
    /// contact sample: Trajectories 1 and 2, passes and the spiral in both orientation
    /// modes (normal mode retimes the contact, moving the way back), on the upright
    /// and the inverted cell, and a timeline whose way back cannot fit.
    #[test]
    fn the_plan_depends_on_neither_threads_nor_the_order_of_its_parts() {
        let mut cramped = PlanRequest::default();
        cramped.timeline.return_s = 0.5;
        let mut requests = vec![cramped];
        for kind in [
            TrajectoryKind::Thesis1,
            TrajectoryKind::Thesis2,
            TrajectoryKind::Passes(2),
            TrajectoryKind::Spiral { turns: 1.0 },
        ] {
            for orientation in [OrientationMode::World, OrientationMode::Normal] {
                requests.push(PlanRequest {
                    kind,
                    orientation,
                    ..PlanRequest::default()
                });
            }
        }
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        for cell in [Cell::default(), Cell::inverted()] {
            for req in &requests {
                let two = format!("{:?}", plan(&cell, req));
                let one = format!("{:?}", one_thread.install(|| plan(&cell, req)));
                BACK_AFTER_CONTACT.with(|c| c.set(true));
                let after = format!("{:?}", plan(&cell, req));
                BACK_AFTER_CONTACT.with(|c| c.set(false));
                assert_eq!(two, one, "{:?} {:?}", req.kind, req.orientation);
                assert_eq!(two, after, "{:?} {:?}", req.kind, req.orientation);
            }
        }
    }

    /// Property: every Cartesian sample of the default plans (Trajectory 2 in world
    /// and normal orientation, Trajectory 1) has the joints the arm's closed-form
    /// solver gives for its pose in the plan's stance from the sample before (the
    /// planner's prepared rotations, [`AnalyticIk::orient`], kept along runs change
    /// nothing).
    #[test]
    fn plan_joints_are_the_closed_form_solvers() {
        let cell = crate::layout::Cell::default();
        let arm = cell.arm();
        let ik = AnalyticIk::new(&arm).unwrap();
        for (kind, orientation) in [
            (
                crate::TrajectoryKind::Thesis2,
                crate::OrientationMode::World,
            ),
            (
                crate::TrajectoryKind::Thesis2,
                crate::OrientationMode::Normal,
            ),
            (
                crate::TrajectoryKind::Thesis1,
                crate::OrientationMode::World,
            ),
        ] {
            let req = crate::PlanRequest {
                kind,
                orientation,
                ..crate::PlanRequest::default()
            };
            let p = crate::plan(&cell, &req).unwrap();
            let label = p.stance;
            let mut checked = 0;
            for w in p.samples.windows(2) {
                let s = &w[1];
                if s.motion != crate::Motion::Cartesian || s.mirror_of.is_some() {
                    continue;
                }
                let pose = s.pose().to_pose();
                let q = ik
                    .solve_label(&arm, &pose, label, &w[0].joints_rad)
                    .unwrap();
                assert_eq!(q.joints_rad, s.joints_rad, "{kind:?} t {}", s.time_s);
                checked += 1;
            }
            assert!(checked > 5000, "{checked}");
        }
    }

    /// Property (normal mode, both trajectories' surfaces): along the contact motion the
    /// pad's exact signed distance to the planning profile is within ±0.01 mm and the
    /// angle between u and the inward normal m at the touching point is θ within 0.01°.
    #[test]
    fn normal_mode_contact_holds_the_angle_on_the_surface() {
        let profile = BowlProfile::new(BowlDimensions::NOMINAL).unwrap();
        for deg in [30.0f64, 45.0, 0.0] {
            let theta = deg.to_radians();
            let shape = crate::tool::ContactShape::Pad { radius_mm: 38.0 };
            let cp = ContactPath::new(
                SurfacePath::new(profile, 0.0),
                OrientationMode::Normal,
                theta,
                shape,
                10.0,
            )
            .unwrap();
            let mut checked = 0;
            for k in 0..=500 {
                let (seg, p, _) = cp.at_time(10.0 * k as f64 / 500.0);
                let kind = cp.pieces[seg].kind;
                let t = cp.solve(kind, p, None).unwrap();
                let r = ry(cp.pitch(kind, p));
                let pose = arm::pose::pose_from_parts(&r, t.tcp);
                let d = pad_signed_distance(&profile, &pose, 38.0, 720);
                assert!(d.abs() < 0.01, "{deg}° p {p}: {d}");
                let f = profile.closest(t.contact.x.hypot(t.contact.y), t.contact.z);
                if deg > 0.0 && t.lift_mm.abs() < 1e-6 && t.contact.z < profile.depth() - 1e-6 {
                    let u: Vector3<f64> = r.column(0).into_owned();
                    let m = -Vector3::new(f.normal_r, 0.0, f.normal_z);
                    let err = (u.angle(&m) - theta).to_degrees().abs();
                    assert!(err < 0.01, "{deg}° p {p}: {err}°");
                    checked += 1;
                }
            }
            assert!(deg == 0.0 || checked > 400, "{checked}");
        }
    }

    /// Property (Trajectory 1, world mode): sliding the pad's face over the rim's inside
    /// edge is one smooth piece, not hundreds of stop-to-stop pieces. Before the dense
    /// rim search the lift over the edge jittered by up to 0.3 mm between neighbouring
    /// parameters, the corner detector stopped the motion at each jitter (≈ 300 pieces
    /// of 0.02–0.1 s) and the joints exceeded the acceleration limit right after first
    /// contact. The lift must also vary smoothly (second differences on the table grid
    /// far below the jitter).
    #[test]
    fn trajectory_1_passes_over_the_rim_edge_without_stops() {
        let dims = BowlDimensions::NOMINAL;
        let profile = flatless_profile(&dims).unwrap();
        let shape = crate::tool::ContactShape::Pad { radius_mm: 38.0 };
        let cp = ContactPath::new(
            SurfacePath::new(profile, T1_RIM_TOP_FRACTION * dims.rim_width),
            OrientationMode::World,
            30f64.to_radians(),
            shape,
            10.0,
        )
        .unwrap();
        let pivots = cp
            .pieces
            .iter()
            .filter(|p| p.kind == PieceKind::EdgePivot)
            .count();
        assert!(pivots <= 2, "{pivots} edge pieces");
        assert!(cp.pieces.len() <= 5, "{} pieces", cp.pieces.len());
        let n = 200;
        let lifts: Vec<f64> = (0..=n)
            .map(|i| {
                let p = FRAC_PI_2 * i as f64 / n as f64;
                cp.solve(PieceKind::EdgePivot, p, None).unwrap().lift_mm
            })
            .collect();
        for w in lifts.windows(3) {
            let d2 = w[2] - 2.0 * w[1] + w[0];
            assert!(d2.abs() < 2e-3, "lift second difference {d2} mm");
        }
    }

    /// Property (Trajectory 1's approach arc): it starts at its circle's top moving
    /// horizontally outward, ends exactly at the contact moving along the pressing
    /// direction u = (sin θ, 0, −cos θ), its length is the polygon length of dense
    /// points, and no point of it lies further than the contact along any direction
    /// between straight down (−90°) and θ above the outward horizontal (where the
    /// wrist-to-shoulder distance grows on the default cell). Checked from points and
    /// finite differences, not the formulas.
    #[test]
    fn trajectory_1_arc_lands_along_the_pressing_direction() {
        let c = Vector3::new(225.0, 0.0, 167.0);
        for deg in [0.0f64, 30.0, 45.0, 80.0] {
            let theta = deg.to_radians();
            let arc = ApproachArc::new(c, 60.0, FRAC_PI_2 - theta);
            assert!((arc.point(1.0) - c).norm() < 1e-12, "{deg}°");
            let e = 1e-6;
            let end = (arc.point(1.0) - arc.point(1.0 - e)).normalize();
            let u = Vector3::new(theta.sin(), 0.0, -theta.cos());
            assert!(end.angle(&u) < 1e-5, "{deg}°: lands along {end}");
            let start = (arc.point(e) - arc.point(0.0)).normalize();
            assert!(
                start.angle(&Vector3::x()) < 1e-5,
                "{deg}°: starts along {start}"
            );
            let n = 20_000;
            let pts: Vec<Vector3<f64>> = (0..=n).map(|k| arc.point(k as f64 / n as f64)).collect();
            let poly: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            assert!((poly - arc.length_mm()).abs() < 1e-4, "{deg}°: {poly}");
            assert!((arc.top() - pts[0]).norm() < 1e-12);
            for k in 0..=36 {
                let g = -FRAC_PI_2 + (theta + FRAC_PI_2) * k as f64 / 36.0;
                let dir = Vector3::new(g.cos(), 0.0, g.sin());
                let worst = pts
                    .iter()
                    .map(|p| (p - c).dot(&dir))
                    .fold(f64::MIN, f64::max);
                assert!(worst <= 1e-9, "{deg}°: {worst} mm out along {g} rad");
            }
        }
    }

    /// Property (world mode, both trajectories' surfaces, 20–45°): wherever a contact
    /// piece's samples take their touch from the interpolating cubic, the pad's exact
    /// signed distance to the planning profile ([`pad_signed_distance`], 720 rim points
    /// refined, and the rim's edge) at eight places along every such interval is within
    /// the interval's [`hermite_gap_bound`], which is within
    /// [`INTERPOLATION_TOLERANCE_MM`]; and most intervals are interpolated (the bound is
    /// not vacuous). Normal mode interpolates nothing.
    #[test]
    fn interpolated_touches_keep_their_bound() {
        let dims = BowlDimensions::NOMINAL;
        let shape = crate::tool::ContactShape::Pad { radius_mm: 38.0 };
        for (profile, rim_top) in [
            (BowlProfile::new(dims).unwrap(), 0.0),
            (
                flatless_profile(&dims).unwrap(),
                T1_RIM_TOP_FRACTION * dims.rim_width,
            ),
        ] {
            for deg in [20.0f64, 30.0, 45.0] {
                let theta = deg.to_radians();
                let cp = ContactPath::new(
                    SurfacePath::new(profile, rim_top),
                    OrientationMode::World,
                    theta,
                    shape,
                    10.0,
                )
                .unwrap();
                let r = ry(pitch_for(OrientationMode::World, theta, 0.0));
                let w: Vector3<f64> = r.column(2).into_owned();
                let (mut used, mut all) = (0, 0);
                for piece in cp.pieces.iter().filter(|p| p.kind == PieceKind::Surface) {
                    for i in 0..piece.param.len() - 1 {
                        all += 1;
                        if !piece.interpolated.get(i).copied().unwrap_or(false) {
                            continue;
                        }
                        used += 1;
                        let (a, b) = piece.interval(i);
                        let bound = hermite_gap_bound(&profile, &w, shape, &a, &b).unwrap();
                        assert!(bound <= INTERPOLATION_TOLERANCE_MM, "{bound}");
                        for k in 0..=8 {
                            let x = k as f64 / 8.0;
                            let at = TableSpot { i, x };
                            let (tcp, _) = piece.interpolate(at).unwrap();
                            assert_eq!(tcp, hermite_point(&a, &b, x));
                            let pose = arm::pose::pose_from_parts(&r, tcp);
                            let d = pad_signed_distance(&profile, &pose, 38.0, 720);
                            assert!(
                                d.abs() <= bound + 1e-9,
                                "{deg}° interval {i} x {x}: {d} mm against the bound {bound}"
                            );
                        }
                    }
                }
                assert!(used * 10 > all * 8, "{deg}°: {used} of {all} interpolated");
            }
        }
        let profile = BowlProfile::new(dims).unwrap();
        let cp = ContactPath::new(
            SurfacePath::new(profile, 0.0),
            OrientationMode::Normal,
            30f64.to_radians(),
            shape,
            10.0,
        )
        .unwrap();
        assert!(cp.pieces.iter().all(|p| p.interpolated.iter().all(|i| !i)));
    }

    /// Property (world mode): the pad touches with its upper rim point on the steep wall
    /// and its lower one on the flatter part, and the stretch it bridges in between is
    /// skipped with a stop (two surface pieces), S_p never doubling back.
    #[test]
    fn world_mode_skips_the_bridged_stretch_with_a_stop() {
        let profile = BowlProfile::new(BowlDimensions::NOMINAL).unwrap();
        let shape = crate::tool::ContactShape::Pad { radius_mm: 38.0 };
        let cp = ContactPath::new(
            SurfacePath::new(profile, 0.0),
            OrientationMode::World,
            30f64.to_radians(),
            shape,
            10.0,
        )
        .unwrap();
        assert_eq!(cp.pieces.len(), 2);
        let gap = cp.pieces[1].param[0] - cp.pieces[0].param.last().unwrap();
        assert!(gap > 10.0, "{gap}");
    }
}
