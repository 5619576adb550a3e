//! Contact of the orbital sander's compliant pad with the bowl (thesis §3.4, §5.1.4).
//!
//! # Model
//!
//! The Ø76 mm pad face is divided into `N = m·n²` cells in `n` equal-width rings, ring
//! `j` holding `m(2j+1)` annular sectors sampled at their area-centroid radius
//! (staggered between rings), so every cell stands for the same area `a = πR²/N`. Each
//! cell is a Winkler element (below, `x` its sample point):
//!
//! ```text
//! δ  = −d(x)                          penetration along the surface normal, mm (d: signed distance)
//! k  = (1/k_foam + 1/k_wood(x))⁻¹      series stiffness of foam and wood, N/mm³
//! p  = max(0, k·δ + k_b·(δ − t_f)⁺ + c·δ̇),   c = τ_d·k      pressure, N/mm² (MPa)
//! τ  = −p·(μ(x)·v_t/√(|v_t|² + v_ε²) + β·v_t)                 tangential traction, N/mm²
//! F  = Σ a·(p·n + τ),  M = Σ (x − c) × a·(p·n + τ)            on the tool at the pad centre c
//! ```
//!
//! A cell is wider than the features it crosses, so what it presses is taken over its
//! area, not at its sample alone:
//! - the mean penetration to second order, `δ + E[−∇d·u − ½uᵀHu]` over the sector's
//!   offsets `u` from its sample point: an annular sector's centroid lies inside its
//!   centroid radius, and the profile's curvature across a cell is worth as much as the
//!   penetration itself on the wall (`H` the surface of revolution's, the waviness left
//!   to the sample);
//! - partly pressed, the penetration's linear field spread uniformly with the sector's
//!   own variance along it, `E[max(0, δ̄ + X)]`;
//! - the wood averaged over the growth rings the cell spans ([`BowlSurface::wood_over`]):
//!   13 mm cells on 2–5 mm rings sampled at one point got the friction force up to
//!   20 % wrong.
//!
//! Cells by the rim's square corner are split in 2×2 sub-cells and split again where
//! the corner still crosses them ([`FrontRefinement`]); cells the contact front crosses
//! (partly pressed, or clear of the centre's tangent plane by less than the surface's
//! concave sag over the cell) by the flat's edge are split once. There the sub-cells are
//! queried exactly; split everywhere, their surface away from the junctions comes from
//! a second-order model around the cell's exact sample (its distance and normal, and
//! the bowl's [`BowlSurface::distance_hessian`]: profile curvatures and waviness) rather
//! than from four more queries.
//!
//! A simulation evaluates the same pad step after step, so a sample keeps what it
//! learnt ([`SanderContact::evaluate_tracking`]): a proven clearance while it stays out
//! of reach, and in reach a [`crate::bowl::SurfacePatch`] — a second-order model of
//! the bowl's smooth part built where it was last queried exactly, covering the orbit's
//! circle plus 1 mm of drift — through which it is queried with only the waviness
//! evaluated afresh.
//!
//! `t_f` is the foam thickness (beyond it the rigid backing plate, `k_b`, takes over),
//! `v_t` the point's velocity relative to the wood, tangential part, including the
//! orbit. Coulomb friction is *regularised* by `v/√(v² + v_ε²)` (smooth, bounded slope
//! `μp/v_ε` at rest, so explicit integrators stay stable); `β` adds the abrasive's
//! speed-proportional (viscous) part.
//!
//! **Orbit**: the pad centre runs on a circle of diameter `e₀` (default 5 mm, a 3/16"
//! finishing orbit) at 8000 rpm about the spindle axis; the pad does not turn relative to
//! the housing (fixed orbit, as a finishing "orbital" sander) unless `pad_spin_ratio ≠ 0`
//! (a random-orbit pad's free spin, prescribed as a fraction of the orbit rate). Every
//! pad point thus slides at ≈ `π·e₀·8000/60 ≈ 2.1 m/s` in a direction that turns at
//! 133 Hz: the "severe, highly dynamic" disturbance of §5.1.4.
//!
//! # Frames and units
//!
//! The tool frame ([`ToolState::pose`]) has its origin at the pad centre on the pad
//! face (the spindle axis, not orbiting) and its z axis along the pad's outward normal
//! (from the sander towards the work). Output wrench: the force the *wood applies to
//! the tool*, world frame, N, and its moment about the pad centre, N·mm.

use arm::Pose;
use nalgebra::{Point3, Vector3};

use crate::bowl::{
    BowlSurface, QUERY_LANES, SurfacePatch, SurfaceSample, near_junction, near_rim_corner,
    revolution_curvature_along,
};
use crate::error::{CellError, in_range, non_negative, positive};
use crate::profile::ProfileSegment;
use crate::wood::Footprint;

/// The sander's motion parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitalMotion {
    /// Orbit rate, rpm (thesis §3.4: 8000).
    pub speed_rpm: f64,
    /// Orbit diameter, mm (3/16" ≈ 4.8 mm is the common finishing orbit; 5 mm default).
    pub orbit_diameter: f64,
    /// Pad spin rate as a fraction of the orbit rate (0 = fixed orbit; a free
    /// random-orbit pad under load spins at a few percent).
    pub pad_spin_ratio: f64,
    /// Orbit phase at t = 0, rad.
    pub phase: f64,
}

impl Default for OrbitalMotion {
    fn default() -> Self {
        Self {
            speed_rpm: 8000.0,
            orbit_diameter: 5.0,
            pad_spin_ratio: 0.0,
            phase: 0.0,
        }
    }
}

impl OrbitalMotion {
    /// Orbit angular rate ω = 2π·rpm/60, rad/s.
    pub fn angular_rate(&self) -> f64 {
        self.speed_rpm * std::f64::consts::TAU / 60.0
    }

    /// Sliding speed of every pad point from the orbit alone, `ω·e₀/2`, mm/s.
    pub fn orbit_speed(&self) -> f64 {
        self.angular_rate() * 0.5 * self.orbit_diameter
    }
}

/// The pad and abrasive: geometry, compliance, damping, friction and sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadModel {
    /// Pad radius R, mm (3" pad: 38 mm).
    pub radius: f64,
    /// Winkler modulus of the foam interface pad, N/mm³: compressive modulus ≈ 0.1 MPa
    /// over 10 mm of foam → 0.01 N/mm³ (10 N on the full face compresses it 0.22 mm).
    pub foam_modulus: f64,
    /// Foam thickness t_f, mm; beyond it the backing plate bottoms out.
    pub foam_thickness: f64,
    /// Winkler modulus added once the foam is fully compressed, N/mm³.
    pub backing_modulus: f64,
    /// Damping time constant τ_d (c = τ_d·k), s: 0.25 ms gives a loss factor ≈ 0.2
    /// at the 133 Hz orbit, typical of polyurethane foam.
    pub damping_time: f64,
    /// Viscous part of the abrasive's friction β, s/mm (5·10⁻⁵: +0.1 on μ at 2 m/s).
    pub viscous_friction: f64,
    /// Regularisation speed of Coulomb friction v_ε, mm/s.
    pub stiction_velocity: f64,
    /// Number of equal-width rings n.
    pub rings: usize,
    /// Points in the innermost ring m (ring j has m(2j+1)).
    pub points_in_first_ring: usize,
    /// Which cells the contact front crosses are split into 2×2 sub-cells (one level).
    pub refine_fronts: FrontRefinement,
}

impl Default for PadModel {
    /// The 3M 3" pad. Sampling: 4 rings with 2, 6, 10, 14 cells (32 in all, ≈ 12 mm
    /// apart), each cell's mean penetration and wood taken over its own area (module
    /// docs). Tilted 5–20° against the wall at 10 N (edge contacts), over a whole orbit
    /// at seven places, the force stays within 1.5 % of a 3456-cell reference (1.3 % on
    /// average) with this foam and within 3.5 % (2.5 %) with the fitted 0.05 N/mm³ one
    /// (test `partial_contact_and_sampling_convergence`). Against a 13 824-cell
    /// reference, at those places and on the flat and across the wall: 32 cells 1.8 % /
    /// 3.6 % worst, 72 cells 1.3 % / 2.0 %, 18 cells 4.1 % / 11 %. Sampled at the cells'
    /// points alone, as before these averages, 72 cells were 5.9 % and 6.6 % off. Pads on
    /// the rim's corner are split by it ([`FrontRefinement::AtJunctions`]; test
    /// `rim_corner_contact_is_resolved`).
    fn default() -> Self {
        Self {
            radius: 38.0,
            foam_modulus: 0.01,
            foam_thickness: 10.0,
            backing_modulus: 1.0,
            damping_time: 2.5e-4,
            viscous_friction: 5e-5,
            stiction_velocity: 5.0,
            rings: 4,
            points_in_first_ring: 2,
            refine_fronts: FrontRefinement::AtJunctions,
        }
    }
}

/// Which pad cells are split into 2×2 sub-cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrontRefinement {
    /// None: every cell is one sample.
    Off,
    /// Those by the rim's corner ([`crate::bowl::near_rim_corner`] within the cell's
    /// reach), pressed fully or not, split again up to three levels where the corner
    /// still crosses a part: a cell across the corner would otherwise take one face's
    /// plane for all of it. And those the contact front crosses by the flat's edge
    /// ([`crate::bowl::near_junction`]), once. Their sub-cells are queried exactly.
    /// Elsewhere a finer layout of unsplit cells buys more accuracy for the same work
    /// ([`PadModel::default`]).
    AtJunctions,
    /// As `AtJunctions`, and every other cell the contact front crosses, once, its
    /// sub-cells' surface from a second-order model around the cell's sample.
    Everywhere,
}

/// The sander model: pad and motion.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SanderModel {
    /// Pad, compliance and friction.
    pub pad: PadModel,
    /// Orbit.
    pub orbit: OrbitalMotion,
}

impl SanderModel {
    /// Checks every parameter; errors name the value and its allowed range.
    pub fn validated(self) -> Result<Self, CellError> {
        let p = &self.pad;
        in_range("pad radius (mm)", p.radius, 1.0, 500.0, "mm")?;
        positive("foam modulus (N/mm³)", p.foam_modulus, "N/mm³")?;
        positive("foam thickness (mm)", p.foam_thickness, "mm")?;
        non_negative("backing modulus (N/mm³)", p.backing_modulus, "N/mm³")?;
        non_negative("damping time (s)", p.damping_time, "s")?;
        non_negative("viscous friction (s/mm)", p.viscous_friction, "s/mm")?;
        positive("stiction velocity (mm/s)", p.stiction_velocity, "mm/s")?;
        in_range("pad rings", p.rings as f64, 1.0, 64.0, "")?;
        in_range(
            "points in the first ring",
            p.points_in_first_ring as f64,
            1.0,
            64.0,
            "",
        )?;
        let o = &self.orbit;
        in_range("orbit speed (rpm)", o.speed_rpm, 0.0, 30_000.0, "rpm")?;
        in_range("orbit diameter (mm)", o.orbit_diameter, 0.0, 20.0, "mm")?;
        in_range("pad spin ratio", o.pad_spin_ratio, -1.0, 1.0, "")?;
        in_range("orbit phase (rad)", o.phase, -1e6, 1e6, "rad")?;
        Ok(self)
    }
}

/// Pose and velocity of the tool (pad centre frame) in the world, and the time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolState {
    /// Pad-centre frame in the world (z along the pad's outward normal), mm.
    pub pose: Pose,
    /// Velocity of the pad centre, world frame, mm/s.
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity of the tool, world frame, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Simulation time, s (sets the orbit phase).
    pub time: f64,
}

impl ToolState {
    /// A tool at rest at `pose` at time `time`.
    pub fn at_rest(pose: Pose, time: f64) -> Self {
        Self {
            pose,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            time,
        }
    }
}

/// Total contact wrench and contact summary of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactWrench {
    /// Force the wood applies to the tool, world frame, N.
    pub force: Vector3<f64>,
    /// Moment of that force about the tool reference point (pad centre), world, N·mm.
    pub moment: Vector3<f64>,
    /// Magnitude of the summed normal (pressure) forces, N.
    pub normal_force: f64,
    /// Magnitude of the summed tangential (friction / rolling) forces, N.
    pub tangential_force: f64,
    /// Pad area in contact, mm².
    pub contact_area: f64,
    /// Fraction of the pad's sample points in contact, 0–1.
    pub contact_fraction: f64,
    /// Largest penetration, mm.
    pub max_penetration: f64,
}

impl ContactWrench {
    /// No contact.
    pub const NONE: Self = Self {
        force: Vector3::new(0.0, 0.0, 0.0),
        moment: Vector3::new(0.0, 0.0, 0.0),
        normal_force: 0.0,
        tangential_force: 0.0,
        contact_area: 0.0,
        contact_fraction: 0.0,
        max_penetration: 0.0,
    };

    /// The force the tool applies to the workpiece (DESIGN §3 convention), world, N.
    pub fn force_on_workpiece(&self) -> Vector3<f64> {
        -self.force
    }
}

/// One sample cell of the pad face: an annular sector.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PadCell {
    /// Centroid offset from the pad centre, pad frame, mm.
    x: f64,
    /// Centroid offset from the pad centre, pad frame, mm.
    y: f64,
    /// Unit radial direction of the cell (cos α, sin α).
    radial: (f64, f64),
    /// Radial width, mm.
    dr: f64,
    /// Tangential width at the centroid, mm.
    dt: f64,
    /// Largest half-spread of the penetration over the cell, `½√(dr² + dt²)`, mm.
    reach: f64,
    /// The sector's moments about its sample point.
    shape: CellShape,
}

/// Moments of a pad cell's area about its sample point, in the cell's radial and
/// tangential axes (the tangential mean is 0 by symmetry, and so is the cross moment):
/// what the cell's mean penetration and its spread need beyond the sample itself.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CellShape {
    /// Mean radial offset of the cell's points from the sample point, mm (negative: an
    /// annular sector's centroid lies inside its centroid radius by the chord effect).
    mean_r: f64,
    /// Mean squared offsets `(E[u_r²], E[u_t²])` about the sample point, mm².
    second: (f64, f64),
    /// Variances of the offsets `(E[u_r²] − mean_r², E[u_t²])`, mm².
    variance: (f64, f64),
}

impl CellShape {
    /// A `dr × dt` rectangle sampled at its centre (the 2×2 sub-cells), mm.
    fn rectangle(dr: f64, dt: f64) -> Self {
        let second = (dr * dr / 12.0, dt * dt / 12.0);
        Self {
            mean_r: 0.0,
            second,
            variance: second,
        }
    }

    /// The annular sector `r₀ ≤ r ≤ r₁`, `|θ| ≤ h` about the sample point at radius
    /// `rc` on its mid-line, mm and rad, area-weighted: with `s = sin h / h` and
    /// `s₂ = sin 2h / 2h`, `E[r] = rc` at `rc = (2/3)(r₁³ − r₀³)/(r₁² − r₀²)`,
    /// `E[r²] = (r₁² + r₀²)/2`, so `E[u_r] = rc·(s − 1)`,
    /// `E[u_r²] = E[r²]·(1 + s₂)/2 − 2·rc²·s + rc²` and `E[u_t²] = E[r²]·(1 − s₂)/2`.
    fn sector(r0: f64, r1: f64, rc: f64, h: f64) -> Self {
        let (s, s2) = ((h.sin()) / h, (2.0 * h).sin() / (2.0 * h));
        let r2 = 0.5 * (r1 * r1 + r0 * r0);
        let mean_r = rc * (s - 1.0);
        let second = (
            r2 * 0.5 * (1.0 + s2) - 2.0 * rc * rc * s + rc * rc,
            r2 * 0.5 * (1.0 - s2),
        );
        Self {
            mean_r,
            second,
            variance: (second.0 - mean_r * mean_r, second.1),
        }
    }
}

/// Per-point contact state of the last evaluation (what material removal needs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadPointState {
    /// Closest surface point to the pad point, bowl frame, mm.
    pub surface_point: Point3<f64>,
    /// Contact pressure, N/mm² (MPa); 0 when out of contact.
    pub pressure: f64,
    /// Tangential sliding speed relative to the wood, mm/s.
    pub slide_speed: f64,
    /// Local Preston coefficient, mm²/N.
    pub preston: f64,
    /// Profile piece of the contact point.
    pub segment: ProfileSegment,
    /// Profile foot radius of the contact point, mm (see [`crate::SurfaceSample`]).
    pub profile_r: f64,
    /// Profile foot height of the contact point, mm.
    pub profile_z: f64,
}

impl PadPointState {
    const IDLE: Self = Self {
        surface_point: Point3::new(0.0, 0.0, 0.0),
        pressure: 0.0,
        slide_speed: 0.0,
        preston: 0.0,
        segment: ProfileSegment::Flat,
        profile_r: 0.0,
        profile_z: 0.0,
    };
}

/// The sander's contact evaluator: the model plus preallocated per-point workspace.
#[derive(Clone, Debug, PartialEq)]
pub struct SanderContact {
    model: SanderModel,
    /// Pad-plane sample cells.
    samples: Vec<PadCell>,
    /// Area each sample stands for, mm².
    sample_area: f64,
    points: Vec<PadPointState>,
    /// Whether the last evaluation wrote any of `points`.
    pressed: bool,
    /// Per sample: the bowl-frame point of its last out-of-reach query and the
    /// clearance proven there (see [`SanderContact::evaluate_coherent`]).
    clearance: Vec<Clearance>,
    /// The same for the pad centre's quick reject (the whole pad out of reach).
    centre_clearance: Clearance,
    /// Per sample: its surface patch while tracking ([`SanderContact::evaluate_tracking`]).
    patches: Vec<Tracked>,
    wrench: ContactWrench,
}

/// How far a pad sample may drift (with the arm, beyond its orbit) from the anchor of
/// its surface patch before the patch is rebuilt, mm: at the thesis's ≈ 30 mm/s along
/// the wall a patch serves ≈ 30 ms (≈ 60 steps of 0.5 ms), and the model's error over
/// `orbit + drift` stays below 2.5 µm of distance for a 3.2 mm orbit and 5 µm for the
/// default (and fitted) 5 mm one (tested in `cell::true_bowl`).
const PATCH_DRIFT_MM: f64 = 1.0;

/// A pad sample's surface patch while tracking.
// Inline, not boxed: the states live in a vector allocated once, and a boxed patch
// would allocate in the step loop each time one is rebuilt.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
enum Tracked {
    /// None yet.
    Unknown,
    /// The bowl declined one at this point (bowl frame, mm): a junction is near; asked
    /// again only once the sample has moved farther from it than a patch would reach.
    Declined(Point3<f64>),
    /// Queries go through this patch while it covers the sample.
    Patch(SurfacePatch),
}

impl Tracked {
    /// Renews the state in place after an exact query at `p` (bowl frame, mm): a new
    /// patch reaching `reach` mm, unless the bowl declined one within that reach of `p`
    /// before (in place: a declined state, the common case by a junction, is then not
    /// copied at all).
    fn renew<S: BowlSurface + ?Sized>(&mut self, bowl: &S, p: &Point3<f64>, reach: f64) {
        if let Tracked::Declined(x) = self
            && (p - *x).norm_squared() < reach * reach
        {
            return;
        }
        *self = bowl
            .patch(p, reach)
            .map_or(Tracked::Declined(*p), Tracked::Patch);
    }
}

/// Which of [`SanderContact`]'s evaluations runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Evaluation {
    /// Every sample queried: [`SanderContact::evaluate`].
    StandAlone,
    /// Proven clearances kept: [`SanderContact::evaluate_coherent`].
    Coherent,
    /// Clearances and surface patches kept: [`SanderContact::evaluate_tracking`].
    Tracking,
}

/// A proven clearance of one pad sample: at `anchor` (bowl frame, mm) the query's
/// signed distance was at least `bound` (mm; −∞ when nothing is known).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clearance {
    anchor: Point3<f64>,
    bound: f64,
}

impl Clearance {
    const UNKNOWN: Self = Self {
        anchor: Point3::new(0.0, 0.0, 0.0),
        bound: f64::NEG_INFINITY,
    };

    /// True when a point now at `p` is still surely farther than `band` from the
    /// surface: the distance is 1-Lipschitz, and the margin `0.5 mm + 5 %` of the bound
    /// covers the first-order query's own error (≤ 0.0005·(d + d²) within 8 mm of the
    /// surface, about the out-of-round's 2 % of d beyond).
    #[inline]
    fn holds(&self, p: &Point3<f64>, band: f64) -> bool {
        // |p − anchor| < slack, squared (no sqrt per skipped sample per step).
        let slack = self.bound * 0.95 - 0.5 - band;
        slack > 0.0 && (p - self.anchor).norm_squared() < slack * slack
    }
}

/// Up to [`QUERY_LANES`] pad samples waiting for one lane-wise query, with what their
/// mechanics reuse once answered.
struct LaneBatch {
    index: [usize; QUERY_LANES],
    point: [Point3<f64>; QUERY_LANES],
    band: [f64; QUERY_LANES],
    /// The samples' pad points and surface sags over their cells (mm).
    at: [(CellPoint, f64); QUERY_LANES],
    used: usize,
}

impl LaneBatch {
    const EMPTY: Self = Self {
        index: [0; QUERY_LANES],
        point: [Point3::new(0.0, 0.0, 0.0); QUERY_LANES],
        band: [0.0; QUERY_LANES],
        at: [(CellPoint::ORIGIN, 0.0); QUERY_LANES],
        used: 0,
    };

    /// Adds sample `k`, pad point `at` with sag `sag`, at `p` (bowl frame, mm) with band
    /// `band` (mm); the batch must not be full.
    #[inline]
    fn push(&mut self, k: usize, at: CellPoint, sag: f64, p: Point3<f64>, band: f64) {
        let j = self.used;
        (self.index[j], self.point[j], self.band[j], self.at[j]) = (k, p, band, (at, sag));
        self.used += 1;
    }

    /// The lane-wise query of the batch (spare lanes repeat the first point).
    #[inline]
    fn query<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        for j in self.used..QUERY_LANES {
            (self.point[j], self.band[j]) = (self.point[0], self.band[0]);
        }
        bowl.query_or_clearance_lanes(&self.point, &self.band)
    }

    /// [`Self::query`] through the samples' patches in `tracked` (spare lanes repeat the
    /// first).
    #[inline]
    fn query_on_patches<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tracked: &[Tracked],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        for j in self.used..QUERY_LANES {
            (self.index[j], self.point[j], self.band[j]) =
                (self.index[0], self.point[0], self.band[0]);
        }
        let patches = self.index.map(|k| match &tracked[k] {
            Tracked::Patch(p) => p,
            _ => &SurfacePatch::EMPTY,
        });
        bowl.query_or_clearance_on_patches(patches, &self.point, &self.band)
    }
}

/// The contact sums of one evaluation, bowl frame (N, N·mm about the pad centre, mm², mm).
struct Totals {
    force: Vector3<f64>,
    moment: Vector3<f64>,
    normal_sum: Vector3<f64>,
    tangential_sum: Vector3<f64>,
    area_in_contact: f64,
    max_pen: f64,
}

impl Totals {
    const ZERO: Self = Self {
        force: Vector3::new(0.0, 0.0, 0.0),
        moment: Vector3::new(0.0, 0.0, 0.0),
        normal_sum: Vector3::new(0.0, 0.0, 0.0),
        tangential_sum: Vector3::new(0.0, 0.0, 0.0),
        area_in_contact: 0.0,
        max_pen: 0.0,
    };

    /// Adds one cell's contact (cells of area `a`, mm²).
    #[inline]
    fn add(&mut self, c: &CellResult, a: f64) {
        self.force += c.force_n + c.force_t;
        self.moment += c.moment;
        self.normal_sum += c.force_n;
        self.tangential_sum += c.force_t;
        self.area_in_contact += c.fraction * a;
        self.max_pen = self.max_pen.max(c.penetration);
    }
}

/// The contact of pad cell `cell` (area `a`, mm²; pad point `point`, surface sag `sag`
/// over it, mm) whose centre's query is `s`: the cell's response, refined into 2×2
/// sub-cells where the contact front crosses it; with the surface sample its pad-point
/// state reports. `None` when it does not press.
#[inline]
fn cell_contact<S: BowlSurface + ?Sized>(
    bowl: &S,
    pad: &PadModel,
    frame: &CellFrame,
    cell: &PadCell,
    &(point, sag): &(CellPoint, f64),
    s: &SurfaceSample,
    a: f64,
) -> Option<(CellResult, SurfaceSample)> {
    let c = cell_response(bowl, frame, &point, s, cell.radial, &cell.shape, sag, a)?;
    // Cells by the rim's square corner are split in 2×2 sub-cells, and split again
    // where the corner still crosses them, pressed fully or not: one sample's plane
    // cannot stand for a cell across it, whose penetration is the lesser of two
    // planes'. Cells the contact front crosses next to the other junctions (the flat's
    // edge), or anywhere with `FrontRefinement::Everywhere`, are split once.
    let splits = match pad.refine_fronts {
        FrontRefinement::Off => return Some((c, *s)),
        _ if near_rim_corner(bowl.profile(), s, cell.reach) => RIM_CORNER_SPLITS,
        _ if c.fraction >= 1.0 => return Some((c, *s)),
        FrontRefinement::AtJunctions if !near_junction(bowl.profile(), s, cell.reach) => {
            return Some((c, *s));
        }
        _ => 1,
    };
    let local = match pad.refine_fronts {
        FrontRefinement::Everywhere if splits == 1 => LocalSurface::at(bowl, s, cell.reach),
        _ => None,
    };
    // Clear of the tangent plane by more than the local (not the global) sag: no corner
    // can touch.
    if let Some(l) = &local
        && c.fraction == 0.0
        && c.gap > l.sag(cell.reach)
    {
        return None;
    }
    let region = SplitRegion {
        x: cell.x,
        y: cell.y,
        radial: cell.radial,
        size: (cell.dr, cell.dt),
        reach: cell.reach,
        area: a,
    };
    split_cell(bowl, frame, local.as_ref(), &region, &point, *s, splits)
}

/// How many times a pad cell by the rim's corner is split 2×2 where the corner still
/// crosses its parts. Against a 13 824-cell reference, the 32-cell pad with the fitted
/// foam on and just inside the rim at 0–30° and across the flat's edge, the normal force
/// on an orbit's mean is off by 3.0 % on average split three times, 4.9 % twice, 17.8 %
/// once, and 24.3 % split once only where partly pressed (the former rule); a fourth
/// split gives 2.8 % at several times the queries.
const RIM_CORNER_SPLITS: u32 = 3;

/// A rectangle of the pad to split: its centre's pad offset (mm), radial direction, radial
/// and tangential size and reach (mm), and area (mm²).
struct SplitRegion {
    x: f64,
    y: f64,
    radial: (f64, f64),
    size: (f64, f64),
    reach: f64,
    area: f64,
}

/// The contact of `region` (pad point `point`, surface sample `s`) summed over its 2×2
/// sub-cells: from the second-order model `local` where there is one, else queried
/// exactly and, by the rim's corner, split again, `splits` levels in all.
fn split_cell<S: BowlSurface + ?Sized>(
    bowl: &S,
    frame: &CellFrame,
    local: Option<&LocalSurface>,
    region: &SplitRegion,
    point: &CellPoint,
    s: SurfaceSample,
    splits: u32,
) -> Option<(CellResult, SurfaceSample)> {
    let (ur, ut) = region.radial;
    let (tr, tt) = (-ut, ur);
    let (dr, dt) = (0.5 * region.size.0, 0.5 * region.size.1);
    let sub_reach = 0.5 * region.reach;
    let sub_sag = match local {
        Some(l) => l.sag(sub_reach),
        None => 0.5 * frame.curvature_bound * sub_reach * sub_reach,
    };
    let sub_shape = CellShape::rectangle(dr, dt);
    let mut sum = CellResult::ZERO;
    let mut surface = s;
    for (sr, st) in [(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)] {
        let (ox, oy) = (sr * dr * ur + st * dt * tr, sr * dr * ut + st * dt * tt);
        let sub = SplitRegion {
            x: region.x + ox,
            y: region.y + oy,
            size: (dr, dt),
            reach: sub_reach,
            area: 0.25 * region.area,
            ..*region
        };
        let sub_point = frame.point(sub.x, sub.y);
        let at = frame.centre + sub_point.arm;
        let sample = match local {
            Some(l) => Some(l.sample(&at, &(sub_point.arm - point.arm))),
            None => bowl.query_within(&at, sub_reach + sub_sag),
        };
        let Some(ss) = sample else {
            continue;
        };
        let Some(c) = cell_response(
            bowl,
            frame,
            &sub_point,
            &ss,
            region.radial,
            &sub_shape,
            sub_sag,
            sub.area,
        ) else {
            continue;
        };
        let c = if local.is_none() && splits > 1 && near_rim_corner(bowl.profile(), &ss, sub_reach)
        {
            match split_cell(bowl, frame, None, &sub, &sub_point, ss, splits - 1) {
                Some((c, _)) => c,
                None => continue,
            }
        } else {
            c
        };
        if sum.accumulate(&c) {
            surface = ss;
        }
    }
    (sum.fraction > 0.0).then_some((sum, surface))
}

impl SanderContact {
    /// A contact evaluator for a validated model (allocates its workspace once).
    pub fn new(model: SanderModel) -> Result<Self, CellError> {
        let model = model.validated()?;
        let (samples, sample_area) = pad_samples(&model.pad);
        let points = vec![PadPointState::IDLE; samples.len()];
        let clearance = vec![Clearance::UNKNOWN; samples.len()];
        let patches = vec![Tracked::Unknown; samples.len()];
        Ok(Self {
            model,
            samples,
            sample_area,
            points,
            pressed: false,
            clearance,
            centre_clearance: Clearance::UNKNOWN,
            patches,
            wrench: ContactWrench::NONE,
        })
    }

    /// The model.
    pub fn model(&self) -> &SanderModel {
        &self.model
    }

    /// Number of pad sample points.
    pub fn sample_count(&self) -> usize {
        self.samples.len()
    }

    /// Area each sample point stands for, mm².
    pub fn sample_area(&self) -> f64 {
        self.sample_area
    }

    /// Per-point states of the last evaluation.
    pub fn points(&self) -> &[PadPointState] {
        &self.points
    }

    /// The last evaluation's wrench.
    pub fn wrench(&self) -> &ContactWrench {
        &self.wrench
    }

    /// Evaluates the pad's contact with `bowl` for the tool state `tool` (see the module
    /// docs for the model). Allocation-free; cost ∝ number of sample points. Each call
    /// stands alone (any bowl, any tool state).
    pub fn evaluate<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tool: &ToolState,
    ) -> &ContactWrench {
        self.clearance.fill(Clearance::UNKNOWN);
        self.centre_clearance = Clearance::UNKNOWN;
        self.patches.fill(Tracked::Unknown);
        self.evaluate_with(bowl, tool, Evaluation::StandAlone)
    }

    /// [`Self::evaluate`] for a sequence of tool states against the *same* bowl (a
    /// simulation's steps), with the same result: a sample found out of reach keeps
    /// the clearance the query proved, and is not queried again while it has moved
    /// (in the bowl frame) less than that clearance allows — the pad's far side on a
    /// tilted contact. Call [`Self::evaluate`] once (or build a new evaluator) before
    /// switching to another bowl.
    pub fn evaluate_coherent<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tool: &ToolState,
    ) -> &ContactWrench {
        self.evaluate_with(bowl, tool, Evaluation::Coherent)
    }

    /// [`Self::evaluate_coherent`] that also follows each pad sample's surface: a sample
    /// in reach of the surface gets a [`SurfacePatch`] of the bowl's smooth part
    /// ([`BowlSurface::patch`]) reaching the orbit's diameter plus 1 mm of drift, and is
    /// queried through it ([`BowlSurface::query_or_clearance_on_patches`]) until it
    /// drifts out of that reach with the arm. The orbit carries a sample around a circle
    /// while the arm moves it ≈ 0.01 mm per step, so one patch serves tens of steps.
    /// Not bit for bit [`Self::evaluate`]: the patch's third-order error (≤ 2.5 µm of
    /// distance, ≈ 1 % of a typical 0.25 mm penetration at worst) and the summation
    /// order of the two query kinds differ. Same rules for switching bowls as
    /// [`Self::evaluate_coherent`]. A spinning pad (`pad_spin_ratio ≠ 0`) moves its
    /// samples out of a patch's reach within a few steps, so it is evaluated as by
    /// [`Self::evaluate_coherent`].
    pub fn evaluate_tracking<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tool: &ToolState,
    ) -> &ContactWrench {
        self.evaluate_with(bowl, tool, Evaluation::Tracking)
    }

    fn evaluate_with<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tool: &ToolState,
        mode: Evaluation,
    ) -> &ContactWrench {
        let coherent = mode != Evaluation::StandAlone;
        // A spinning pad carries its samples around its centre, out of a patch's reach
        // within a few steps, where rebuilding costs more than querying exactly.
        let tracking = mode == Evaluation::Tracking && self.model.orbit.pad_spin_ratio == 0.0;
        let pad = &self.model.pad;
        let orbit = &self.model.orbit;
        // Tool in the bowl frame.
        let wb = bowl.world_from_bowl();
        let bt = wb.inverse() * tool.pose;
        let rot = bt.rotation.to_rotation_matrix();
        let rm = rot.matrix();
        let centre = Point3::from(bt.translation.vector);
        let v_c = wb.inverse_transform_vector(&tool.linear_velocity);
        let w_b = wb.inverse_transform_vector(&tool.angular_velocity);
        // Orbit and spin.
        let omega = orbit.angular_rate();
        let phase = omega * tool.time + orbit.phase;
        // arm's pair (an ulp of libm's, without its two calls) for the orbit and spin.
        let (sp, cp) = arm::math::sin_cos(phase);
        let e = 0.5 * orbit.orbit_diameter;
        let ecc = Vector3::new(e * cp, e * sp, 0.0);
        let v_orbit = Vector3::new(-e * omega * sp, e * omega * cp, 0.0);
        let spin_rate = orbit.pad_spin_ratio * omega;
        let (ss, cs) = arm::math::sin_cos(spin_rate * tool.time);

        let n_total = self.samples.len();
        let a = self.sample_area;
        // Quick reject: the whole pad (with orbit) is farther than its own size.
        let reach = pad.radius + e + 1.0;
        // Coherent evaluations keep the clearance the centre's query proved, as the
        // samples do theirs (a pad hovering near the bowl skips the query too).
        let far = if coherent && self.centre_clearance.holds(&centre, reach) {
            true
        } else {
            match bowl.query_or_clearance(&centre, reach) {
                Ok(_) => {
                    self.centre_clearance = Clearance::UNKNOWN;
                    false
                }
                Err(bound) => {
                    self.centre_clearance = Clearance {
                        anchor: centre,
                        bound,
                    };
                    true
                }
            }
        };
        let profile = bowl.profile();
        let frame = CellFrame::new(
            rm,
            centre,
            (v_c, w_b),
            (ecc, v_orbit),
            (spin_rate, (cs, ss)),
            profile.curvature_bound(),
            pad,
        );
        // Only states left by a contact need resetting, and only after an evaluation
        // that wrote any: a contact state always has a positive pressure, an idle one
        // none (cheaper than rewriting all of them, and nothing to do in free air).
        if self.pressed {
            for state in self.points.iter_mut() {
                if state.pressure != 0.0 {
                    *state = PadPointState::IDLE;
                }
            }
            self.pressed = false;
        }
        let mut totals = Totals::ZERO;
        if !far {
            // The samples that may touch (no proven clearance) are queried QUERY_LANES
            // at a time, and their mechanics follow each batch: in the exact batch every
            // sample's contact is still added in sample order, and a lane's answer
            // depends on its own point only, so coherent and stand-alone evaluations
            // agree bit for bit although their batches differ. A last, short batch
            // repeats its first point in the spare lanes and drops their answers.
            // Tracking sends the samples its patches cover through a second batch.
            let patch_reach = orbit.orbit_diameter + PATCH_DRIFT_MM;
            let mut batch = LaneBatch::EMPTY;
            let mut patched = LaneBatch::EMPTY;
            let n = self.samples.len();
            for k in 0..n {
                let cell = &self.samples[k];
                let point = frame.point(cell.x, cell.y);
                // The surface's concave sag over the cell can bring its corners into
                // contact although the centre's tangent plane clears them.
                let sag = 0.5 * frame.curvature_bound * cell.reach * cell.reach;
                let (p_x, band) = (frame.centre + point.arm, cell.reach + sag);
                if !(coherent && self.clearance[k].holds(&p_x, band)) {
                    match &self.patches[k] {
                        Tracked::Patch(pt) if tracking && pt.covers(&p_x) => {
                            patched.push(k, point, sag, p_x, band)
                        }
                        _ => batch.push(k, point, sag, p_x, band),
                    }
                }
                let last = k + 1 == n;
                if !(last || batch.used == QUERY_LANES || patched.used == QUERY_LANES) {
                    continue;
                }
                for (b, on_patches) in [(&mut batch, false), (&mut patched, true)] {
                    if b.used == QUERY_LANES || (last && b.used > 0) {
                        let answers = if on_patches {
                            b.query_on_patches(bowl, &self.patches)
                        } else {
                            b.query(bowl)
                        };
                        for (j, answer) in answers.iter().enumerate().take(b.used) {
                            let (k, at) = (b.index[j], b.point[j]);
                            // An exact answer in reach, or just out of it (where a kept
                            // clearance would not hold for long), renews the patch.
                            if tracking && !on_patches {
                                let near = match answer {
                                    Ok(_) => true,
                                    Err(d) => *d < b.band[j] + patch_reach + 1.0,
                                };
                                if near {
                                    self.patches[k].renew(bowl, &at, patch_reach);
                                }
                            }
                            let s = match answer {
                                Ok(s) => {
                                    if coherent {
                                        self.clearance[k] = Clearance::UNKNOWN;
                                    }
                                    s
                                }
                                Err(bound) => {
                                    if coherent {
                                        self.clearance[k] = Clearance {
                                            anchor: at,
                                            bound: *bound,
                                        };
                                    }
                                    continue;
                                }
                            };
                            let cell = &self.samples[k];
                            if let Some((c, surface)) =
                                cell_contact(bowl, pad, &frame, cell, &b.at[j], s, a)
                            {
                                totals.add(&c, a);
                                self.pressed = true;
                                self.points[k] = PadPointState {
                                    surface_point: surface.closest,
                                    pressure: c.pressure,
                                    slide_speed: c.slide_speed,
                                    preston: c.preston,
                                    segment: surface.segment,
                                    profile_r: surface.profile_r,
                                    profile_z: surface.profile_z,
                                };
                            }
                        }
                        b.used = 0;
                    }
                }
            }
        }
        let Totals {
            force,
            moment,
            normal_sum,
            tangential_sum,
            area_in_contact,
            max_pen,
        } = totals;
        self.wrench = ContactWrench {
            force: wb.transform_vector(&force),
            moment: wb.transform_vector(&moment),
            normal_force: normal_sum.norm(),
            tangential_force: tangential_sum.norm(),
            contact_area: area_in_contact,
            contact_fraction: area_in_contact / (a * n_total as f64),
            max_penetration: max_pen,
        };
        &self.wrench
    }
}

/// The tool's motion in the bowl frame, shared by all cells of one evaluation, with
/// what every cell would otherwise recompute from it folded in once per evaluation.
struct CellFrame {
    /// The pad frame's x and y axes in the bowl frame (the columns of its rotation)
    /// turned by the pad's spin: a pad offset `(x, y)` lies at `x·axis_x + y·axis_y`.
    axis_x: Vector3<f64>,
    axis_y: Vector3<f64>,
    centre: Point3<f64>,
    /// Velocity every pad point shares: the centre's plus the orbit's, bowl frame, mm/s.
    v_base: Vector3<f64>,
    w_b: Vector3<f64>,
    /// The orbit's offset of the pad from the spindle axis, bowl frame, mm.
    ecc: Vector3<f64>,
    spin_rate: f64,
    /// [`crate::BowlProfile::curvature_bound`] of the bowl, 1/mm.
    curvature_bound: f64,
    /// `k_foam`, N/mm³, and `1/k_foam`.
    foam: (f64, f64),
    backing_modulus: f64,
    foam_thickness: f64,
    damping_time: f64,
    viscous_friction: f64,
    /// `v_ε²`, mm²/s².
    stiction_sq: f64,
}

/// A pad point of one evaluation, bowl frame.
#[derive(Clone, Copy)]
struct CellPoint {
    /// From the pad centre (spindle axis) to the point, including the orbit, mm.
    arm: Vector3<f64>,
    /// The point's offset from the orbiting pad centre before the spin, pad frame, mm.
    offset: (f64, f64),
}

impl CellPoint {
    /// A placeholder for unused batch lanes.
    const ORIGIN: Self = Self {
        arm: Vector3::new(0.0, 0.0, 0.0),
        offset: (0.0, 0.0),
    };
}

impl CellFrame {
    /// The frame of one evaluation: the pad's rotation `rm` and centre in the bowl frame,
    /// its linear and angular velocity `(v_c, w_b)`, the orbit's offset and velocity in
    /// the pad frame `(ecc, v_orbit)`, the spin rate and its `(cos, sin)`, the bowl's
    /// curvature bound, and the pad.
    fn new(
        rm: &nalgebra::Matrix3<f64>,
        centre: Point3<f64>,
        (v_c, w_b): (Vector3<f64>, Vector3<f64>),
        (ecc, v_orbit): (Vector3<f64>, Vector3<f64>),
        (spin_rate, spin): (f64, (f64, f64)),
        curvature_bound: f64,
        pad: &PadModel,
    ) -> Self {
        let (cs, ss) = spin;
        let (x, y) = (rm.column(0), rm.column(1));
        Self {
            axis_x: x * cs + y * ss,
            axis_y: y * cs - x * ss,
            centre,
            v_base: v_c + rm * v_orbit,
            w_b,
            ecc: rm * ecc,
            spin_rate,
            curvature_bound,
            foam: (pad.foam_modulus, 1.0 / pad.foam_modulus),
            backing_modulus: pad.backing_modulus,
            foam_thickness: pad.foam_thickness,
            damping_time: pad.damping_time,
            viscous_friction: pad.viscous_friction,
            stiction_sq: pad.stiction_velocity * pad.stiction_velocity,
        }
    }

    /// The pad point at pad offset `(x, y)` (mm, before spin and orbit).
    #[inline]
    fn point(&self, x: f64, y: f64) -> CellPoint {
        CellPoint {
            arm: self.ecc + self.axis_x * x + self.axis_y * y,
            offset: (x, y),
        }
    }

    /// Velocity of the pad point `p` relative to the wood, bowl frame, mm/s: the centre's,
    /// the orbit's, the tool's rotation and the pad's spin.
    #[inline]
    fn velocity(&self, p: &CellPoint) -> Vector3<f64> {
        let v = self.v_base + self.w_b.cross(&p.arm);
        if self.spin_rate == 0.0 {
            return v;
        }
        let (x, y) = p.offset;
        v + (self.axis_y * x - self.axis_x * y) * self.spin_rate
    }
}

/// Second-order model of the surface around one exact sample, used for the sub-cells
/// of a refined cell instead of four more exact queries:
/// `d(x₀ + u) ≈ d₀ + n₀·u + ½uᵀHu`, `∇d ≈ n₀ + Hu`, with the sample's own distance and
/// normal and the bowl's [`BowlSurface::distance_hessian`] (profile curvatures and
/// waviness). Declined near the profile's junctions (flat edge, rim corner), where the
/// curvature jumps; those sub-cells are queried exactly.
struct LocalSurface {
    base: SurfaceSample,
    hessian: nalgebra::Matrix3<f64>,
    /// Largest concave curvature, `max(0, −λ_min(H))` bounded by the trace, 1/mm.
    concave: f64,
}

impl LocalSurface {
    /// The model at sample `s` for offsets up to `reach` (mm), or `None`.
    fn at<S: BowlSurface + ?Sized>(bowl: &S, s: &SurfaceSample, reach: f64) -> Option<Self> {
        let hessian = bowl.distance_hessian(s, reach)?;
        // −H is positive semi-definite on a concave patch; its largest eigenvalue is at
        // most its Frobenius norm (cheap, and a bound is all the sag test needs).
        Some(Self {
            base: *s,
            hessian,
            concave: hessian.norm(),
        })
    }

    /// Largest sag of the modelled surface below its tangent plane within `reach` mm of
    /// the base point, `½ κ reach²`, mm.
    #[inline]
    fn sag(&self, reach: f64) -> f64 {
        0.5 * self.concave * reach * reach
    }

    /// The modelled sample at `p` = the base sample's query point + `u` (bowl frame, mm).
    #[inline]
    fn sample(&self, p: &Point3<f64>, u: &Vector3<f64>) -> SurfaceSample {
        let hu = self.hessian * u;
        let d = self.base.signed_distance + self.base.normal.dot(u) + 0.5 * u.dot(&hu);
        let g = self.base.normal + hu;
        let n = g / g.norm();
        SurfaceSample {
            signed_distance: d,
            normal: n,
            closest: p - n * d,
            ..self.base
        }
    }
}

/// The contact of one (sub-)cell (its surface sample stays with the caller).
#[derive(Clone, Copy)]
struct CellResult {
    force_n: Vector3<f64>,
    force_t: Vector3<f64>,
    moment: Vector3<f64>,
    /// Contact fraction of the cell, relative to the *parent* cell's area when summed.
    fraction: f64,
    /// How far the cell's linear penetration field clears the surface, mm (0 unless
    /// `fraction` is 0: a cell that may touch only by the surface's sag).
    gap: f64,
    penetration: f64,
    /// Mean pressure over the cell, N/mm².
    pressure: f64,
    slide_speed: f64,
    preston: f64,
}

impl CellResult {
    const ZERO: Self = Self {
        force_n: Vector3::new(0.0, 0.0, 0.0),
        force_t: Vector3::new(0.0, 0.0, 0.0),
        moment: Vector3::new(0.0, 0.0, 0.0),
        fraction: 0.0,
        gap: 0.0,
        penetration: 0.0,
        pressure: 0.0,
        slide_speed: 0.0,
        preston: 0.0,
    };

    /// Adds a sub-cell (a quarter of the parent): forces add, fraction and pressure
    /// average, the deepest sub-cell's point data are kept. True when they were (the
    /// caller then keeps that sub-cell's surface sample too).
    #[inline]
    fn accumulate(&mut self, sub: &CellResult) -> bool {
        self.force_n += sub.force_n;
        self.force_t += sub.force_t;
        self.moment += sub.moment;
        self.fraction += 0.25 * sub.fraction;
        self.pressure += 0.25 * sub.pressure;
        if sub.penetration >= self.penetration || self.slide_speed == 0.0 {
            self.penetration = self.penetration.max(sub.penetration);
            self.slide_speed = sub.slide_speed;
            self.preston = sub.preston;
            return true;
        }
        false
    }
}

/// Contact of one pad cell at `point` over the surface sample `s`, with radial direction
/// `radial` (pad frame before the spin, like the frame's turned axes), area moments
/// `shape`, concave sag bound `sag` (mm) and area `area` (mm²) (see the module docs).
/// `None` when no part of the cell presses.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn cell_response<S: BowlSurface + ?Sized>(
    bowl: &S,
    f: &CellFrame,
    point: &CellPoint,
    s: &SurfaceSample,
    (cr, sr): (f64, f64),
    shape: &CellShape,
    sag: f64,
    area: f64,
) -> Option<CellResult> {
    let pen = -s.signed_distance;
    let n = s.normal;
    // The cell's radial and tangential axes in the bowl frame, and the distance's
    // gradient along them (the normal's components).
    let e_r = f.axis_x * cr + f.axis_y * sr;
    let e_t = f.axis_y * cr - f.axis_x * sr;
    let (g_r, g_t) = (e_r.dot(&n), e_t.dot(&n));
    // The cell's mean penetration to second order, `δ + E[−∇d·u − ½uᵀHu]`: the
    // sector's centroid is off its sample point, and the profile's curvature across
    // the cell adds its share (the waviness's, whose wavelength is near the cell's
    // size, is left to the sample).
    let (h_rr, h_tt) = revolution_curvature_along(bowl.profile(), s, &e_r, &e_t);
    let mean = pen - g_r * shape.mean_r - 0.5 * (h_rr * shape.second.0 + h_tt * shape.second.1);
    // Positive part and contact fraction of the cell for its linear penetration field
    // spread uniformly over ±w, w² = 3·Var (the field's variance over the cell). A
    // cell whose linear field clears the surface can still touch at its corners by the
    // sag: it is reported with no force (fraction 0), so a refinement can look closer.
    // A fully pressed cell (mean ≥ w, decided on squares) needs no w itself.
    let w2 = 3.0 * (g_r * g_r * shape.variance.0 + g_t * g_t * shape.variance.1);
    let full = mean >= 0.0 && mean * mean >= w2;
    let w = if full { 0.0 } else { w2.sqrt() };
    let (mean_pen, frac) = if full {
        (mean, 1.0)
    } else if mean <= -w {
        if mean + w + sag > 0.0 {
            return Some(CellResult {
                gap: -(mean + w),
                ..CellResult::ZERO
            });
        }
        return None;
    } else {
        let u = mean + w;
        (u * u / (4.0 * w), u / (2.0 * w))
    };
    let v = f.velocity(point);
    let vn = v.dot(&n);
    let wood = bowl.wood_over(
        &s.closest,
        &Footprint {
            axes: [e_r, e_t],
            mean: (shape.mean_r, 0.0),
            covariance: (shape.variance.0, 0.0, shape.variance.1),
        },
    );
    // Foam and wood in series, (1/k_f + 1/k_w)⁻¹, with k_f's reciprocal kept per pad.
    let k_s = wood.stiffness / (1.0 + wood.stiffness * f.foam.1);
    let bottom = (mean - f.foam_thickness).max(0.0);
    let p = k_s * mean_pen + f.backing_modulus * bottom - f.damping_time * k_s * vn * frac;
    if p <= 0.0 {
        return None;
    }
    let vt = v - n * vn;
    let speed = vt.norm();
    let mu = wood.friction / (speed * speed + f.stiction_sq).sqrt() + f.viscous_friction;
    let force_n = n * (p * area);
    let force_t = vt * (-p * area * mu);
    Some(CellResult {
        force_n,
        force_t,
        moment: point.arm.cross(&(force_n + force_t)),
        fraction: frac,
        gap: 0.0,
        penetration: pen,
        pressure: p,
        slide_speed: speed,
        preston: wood.preston,
    })
}

/// Equal-area pad cells: `n` equal-width rings, ring j with m(2j+1) annular sectors,
/// each represented at its area centroid radius `(2/3)(r₁³ − r₀³)/(r₁² − r₀²)`,
/// alternate rings rotated by half a pitch. Returns the cells and the area per cell.
fn pad_samples(pad: &PadModel) -> (Vec<PadCell>, f64) {
    let (n, m) = (pad.rings, pad.points_in_first_ring);
    let width = pad.radius / n as f64;
    let mut cells = Vec::with_capacity(m * n * n);
    for j in 0..n {
        let (r0, r1) = (j as f64 * width, (j + 1) as f64 * width);
        let rc = 2.0 / 3.0 * (r1.powi(3) - r0.powi(3)) / (r1 * r1 - r0 * r0);
        let count = m * (2 * j + 1);
        let pitch = std::f64::consts::TAU / count as f64;
        let offset = if j % 2 == 1 { 0.5 * pitch } else { 0.0 };
        for i in 0..count {
            let a = offset + pitch * i as f64;
            let (dr, dt) = (width, rc * pitch);
            cells.push(PadCell {
                shape: CellShape::sector(r0, r1, rc, 0.5 * pitch),
                x: rc * a.cos(),
                y: rc * a.sin(),
                radial: (a.cos(), a.sin()),
                dr,
                dt,
                reach: 0.5 * (dr * dr + dt * dt).sqrt(),
            });
        }
    }
    let area = std::f64::consts::PI * pad.radius * pad.radius / cells.len() as f64;
    (cells, area)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BowlDimensions, TrueBowl, TrueBowlVariation};

    /// The closed-form sector moments match a direct area quadrature over the sector
    /// (first ring's half discs to narrow outer sectors, and a whole disc): the mean offset
    /// within 10⁻⁴ of the radial width, the second moments within 10⁻⁴ of its square.
    #[test]
    fn sector_moments_match_quadrature() {
        for (r0, r1, count) in [
            (0.0, 9.5, 2usize),
            (9.5, 19.0, 6),
            (28.5, 38.0, 14),
            (0.0, 5.0, 1),
        ] {
            let rc = 2.0 / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0) / (r1 * r1 - r0 * r0);
            let h = std::f64::consts::PI / count as f64;
            let shape = CellShape::sector(r0, r1, rc, h);
            let n = 400;
            let (mut w, mut m, mut rr, mut tt) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let r = r0 + (i as f64 + 0.5) / n as f64 * (r1 - r0);
                for j in 0..n {
                    let th = -h + (j as f64 + 0.5) / n as f64 * 2.0 * h;
                    let (ur, ut) = (r * th.cos() - rc, r * th.sin());
                    (w, m, rr, tt) = (w + r, m + r * ur, rr + r * ur * ur, tt + r * ut * ut);
                }
            }
            let tol = 1e-4 * (r1 - r0) * (r1 - r0);
            assert!(
                (shape.mean_r - m / w).abs() < 1e-4 * (r1 - r0),
                "{r0}..{r1}: mean"
            );
            assert!((shape.second.0 - rr / w).abs() < tol, "{r0}..{r1}: rr");
            assert!((shape.second.1 - tt / w).abs() < tol, "{r0}..{r1}: tt");
            assert!(shape.variance.0 >= 0.0 && shape.variance.1 >= 0.0);
        }
    }

    /// The sub-cells' second-order surface model agrees with the exact query over the
    /// offsets a refined cell uses (≤ 3 mm), on the wall and the flat of several true
    /// bowls: within 0.035 mm in distance and 0.03 rad in normal. What is left is the
    /// shortest (10 mm) waviness's third-order term `a·k³·u³/6`, the same order as the
    /// error of the linear penetration field a sub-cell then spreads over its 4 mm.
    #[test]
    fn local_surface_model_matches_the_exact_query() {
        let mut worst: (f64, f64) = (0.0, 0.0);
        for seed in [2, 5, 11] {
            let bowl = TrueBowl::generate(
                BowlDimensions::NOMINAL,
                Pose::identity(),
                &TrueBowlVariation::default(),
                seed,
            )
            .unwrap();
            for (i, base) in [(120.0, 40.0), (150.0, 90.0), (90.0, 12.0), (10.0, 0.0)]
                .into_iter()
                .enumerate()
            {
                for k in 0..12 {
                    let az = k as f64 * 0.52 + i as f64;
                    let (r, z) = base;
                    let p = Point3::new(r * az.cos(), r * az.sin(), z + 0.7);
                    let s = bowl.query(&p);
                    let Some(model) = LocalSurface::at(&bowl, &s, 6.0) else {
                        panic!("no model at {p:?}");
                    };
                    for j in 0..8 {
                        let a = j as f64 * std::f64::consts::FRAC_PI_4;
                        let t1 = s.normal.cross(&Vector3::z()).normalize();
                        let t2 = s.normal.cross(&t1);
                        let u = (t1 * a.cos() + t2 * a.sin()) * 3.0 + s.normal * 0.3;
                        let exact = bowl.query(&(p + u));
                        let m = model.sample(&(p + u), &u);
                        worst.0 = worst
                            .0
                            .max((m.signed_distance - exact.signed_distance).abs());
                        worst.1 = worst.1.max(m.normal.angle(&exact.normal));
                    }
                }
            }
        }
        eprintln!(
            "worst distance {:.4} mm, normal {:.4} rad",
            worst.0, worst.1
        );
        assert!(worst.0 < 0.035 && worst.1 < 0.03, "{worst:?}");
    }
}
