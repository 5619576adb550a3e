//! Surface queries on a bowl — closest point, signed distance, outward normal, wood
//! properties — behind one trait so the contact models work on the nominal bowl the
//! controller knows and on the true bowl the simulator uses alike.
//!
//! All per-point queries take and return *bowl-frame* coordinates (origin at the centre
//! of the inside bottom, z up the axis; mm), allocate nothing, and are meant to be called
//! for every pad point at every physics step. [`BowlSurface::world_from_bowl`] places
//! the bowl in the world (an [`arm::Pose`]); world-frame helpers transform once.

use arm::Pose;
use nalgebra::{Matrix3, Point3, Vector3};

use crate::error::CellError;
use crate::profile::{BowlDimensions, BowlProfile, ProfileSegment};
use crate::wood::WoodProperties;

/// The result of one surface query at a point, in the bowl frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceSample {
    /// Signed distance to the surface, mm: positive in the air (inside the bowl's
    /// cavity), negative in the wood.
    pub signed_distance: f64,
    /// Outward unit normal (pointing from the wood into the air) at the closest point.
    pub normal: Vector3<f64>,
    /// The closest surface point, mm, bowl frame.
    pub closest: Point3<f64>,
    /// Which piece of the nominal profile the point maps onto.
    pub segment: ProfileSegment,
    /// Radius of the foot point on the (true-dimension) profile before the out-of-round
    /// and waviness are applied, mm; with `profile_z` it locates the point along the
    /// meridian (see [`crate::removal`]). Equals the closest point's radius on a nominal bowl.
    pub profile_r: f64,
    /// Height of that profile foot point, mm.
    pub profile_z: f64,
}

/// Number of points [`BowlSurface::query_or_clearance_lanes`] answers at once.
pub const QUERY_LANES: usize = 4;

/// A second-order model of a bowl's *smooth* surface part around one point, from which
/// [`BowlSurface::query_or_clearance_on_patches`] answers queries at nearby points for a
/// fraction of an exact query's cost; what the implementation adds on top of the smooth
/// part (the true bowl's waviness) is still evaluated exactly at every query.
///
/// At `x = anchor + u`, `|u| ≤ reach`: `d(x) ≈ d₀ + g₀·u + ½uᵀHu`, `n(x) ≈ (n₀ + Ju)/|n₀ + Ju|`
/// (bowl frame; mm, 1/mm). Built by [`BowlSurface::patch`] only where the profile is
/// smooth within `reach` (never across the flat's edge or the rim's corner), so the
/// model's error is the third-order term, `≈ |∇³d|·reach³/6`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePatch {
    /// Where the model was built (bowl frame, mm).
    pub anchor: Point3<f64>,
    /// The largest offset from the anchor the model is used for, mm.
    pub reach: f64,
    /// The smooth part's signed distance at the anchor, mm.
    pub distance: f64,
    /// Its gradient there (a unit vector up to the distance's first-order error).
    pub gradient: Vector3<f64>,
    /// Its Hessian there (symmetric), 1/mm.
    pub hessian: Matrix3<f64>,
    /// The outward unit normal the implementation reports at the anchor.
    pub normal: Vector3<f64>,
    /// That normal's Jacobian `∂n/∂x` there, 1/mm (the Hessian where the normal is the
    /// distance's gradient).
    pub normal_jacobian: Matrix3<f64>,
    /// The profile piece of the anchor's foot (the same within `reach`).
    pub segment: ProfileSegment,
    /// The anchor's profile foot radius, mm, as in [`SurfaceSample`].
    pub profile_r: f64,
    /// The anchor's profile foot height, mm.
    pub profile_z: f64,
    /// The anchor's profile foot radius over its surface point's distance from the
    /// bowl's axis (1 on a surface of revolution; the true bowl's out-of-round makes it
    /// `1/(1 + ε)`), to place the foot of a nearby surface point.
    pub radial_scale: f64,
}

impl SurfacePatch {
    /// A patch covering only its anchor at the origin (a placeholder for unused lanes).
    pub const EMPTY: Self = Self {
        anchor: Point3::new(0.0, 0.0, 0.0),
        reach: 0.0,
        distance: 0.0,
        gradient: Vector3::new(0.0, 0.0, 1.0),
        hessian: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        normal: Vector3::new(0.0, 0.0, 1.0),
        normal_jacobian: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        segment: ProfileSegment::Flat,
        profile_r: 0.0,
        profile_z: 0.0,
        radial_scale: 1.0,
    };

    /// True when `p` (bowl frame, mm) is within the patch's reach of its anchor.
    #[inline]
    pub fn covers(&self, p: &Point3<f64>) -> bool {
        (p - self.anchor).norm_squared() <= self.reach * self.reach
    }

    /// The smooth part at `p` = anchor + `u`: distance (mm), unit normal, and the
    /// profile foot `(r, z)` (mm) of its surface point `p − d·n`.
    #[inline(always)]
    pub fn smooth_at(&self, p: &Point3<f64>) -> (f64, Vector3<f64>, (f64, f64)) {
        let u = p - self.anchor;
        let d = self.distance + self.gradient.dot(&u) + 0.5 * u.dot(&(self.hessian * u));
        let g = self.normal + self.normal_jacobian * u;
        let n = g / g.norm();
        let base = p - n * d;
        let foot = (
            (base.x * base.x + base.y * base.y).sqrt() * self.radial_scale,
            base.z,
        );
        (d, n, foot)
    }
}

/// A bowl's surface, queried in its own frame.
pub trait BowlSurface {
    /// Signed distance, normal and closest point at `p` (bowl frame, mm). The fast query
    /// used by the contact models; its accuracy is documented by each implementation.
    fn query(&self, p: &Point3<f64>) -> SurfaceSample;

    /// The query at `p` if the point may lie within `band` mm of the surface on the air
    /// side or anywhere in the wood (signed distance < `band`); `None` when it is surely
    /// farther out. Contact models call this so out-of-contact points cost less.
    #[inline]
    fn query_within(&self, p: &Point3<f64>, band: f64) -> Option<SurfaceSample> {
        self.query_or_clearance(p, band).ok()
    }

    /// [`Self::query_within`] that says how far out a rejected point is: `Err(c)` with
    /// `c > band` a lower bound of the signed distance [`Self::query`] would report at
    /// `p`, mm. The signed distance is 1-Lipschitz, so a contact model may skip a point
    /// that has moved less than `c − band` (less the query's own error) since.
    #[inline]
    fn query_or_clearance(&self, p: &Point3<f64>, band: f64) -> Result<SurfaceSample, f64> {
        let s = self.query(p);
        if s.signed_distance < band {
            Ok(s)
        } else {
            Err(s.signed_distance)
        }
    }

    /// [`Self::query_or_clearance`] of [`QUERY_LANES`] points at once: `p[j]` with band
    /// `band[j]`. An implementation may answer them together (the true bowl does, so
    /// that the lanes' dependency chains overlap); each lane must then be as accurate as
    /// the single query (not necessarily bit for bit) and depend on its own point and
    /// band only. The default asks one by one.
    #[inline]
    fn query_or_clearance_lanes(
        &self,
        p: &[Point3<f64>; QUERY_LANES],
        band: &[f64; QUERY_LANES],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        std::array::from_fn(|j| self.query_or_clearance(&p[j], band[j]))
    }

    /// A [`SurfacePatch`] of the surface's smooth part built at `p` (bowl frame, mm) for
    /// offsets up to `reach` mm, or `None` where the profile is not smooth within
    /// `reach` (or the implementation has none: the default). A contact model that
    /// follows its points from step to step builds one per point and queries through it
    /// while the point stays within reach.
    fn patch(&self, _p: &Point3<f64>, _reach: f64) -> Option<SurfacePatch> {
        None
    }

    /// [`Self::query_or_clearance_lanes`] answered from `patches[j]` for lane `j` (each
    /// covering its point, [`SurfacePatch::covers`]): the smooth part from the patch,
    /// the rest exactly. The default (for implementations without patches) is the exact
    /// lane query.
    #[inline]
    fn query_or_clearance_on_patches(
        &self,
        _patches: [&SurfacePatch; QUERY_LANES],
        p: &[Point3<f64>; QUERY_LANES],
        band: &[f64; QUERY_LANES],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        self.query_or_clearance_lanes(p, band)
    }

    /// Hessian of the query's signed distance at the sample `s` (bowl frame, 1/mm), for
    /// a second-order model `d(x + u) ≈ d + n·u + ½uᵀHu` over offsets `|u| ≤ reach`
    /// mm; `None` within `reach` of a kink or junction of the profile (flat edge, rim
    /// corner), where the curvature jumps. The default is the surface of revolution's
    /// ([`revolution_hessian`]).
    fn distance_hessian(&self, s: &SurfaceSample, reach: f64) -> Option<Matrix3<f64>> {
        revolution_hessian(self.profile(), s, reach)
    }

    /// Wood properties (stiffness, friction, Preston coefficient) at a surface point
    /// (bowl frame, mm).
    fn wood_at(&self, p: &Point3<f64>) -> WoodProperties;

    /// Wood properties averaged over a pad cell's footprint around the surface point `p`
    /// (bowl frame, mm); uniform wood needs no average.
    fn wood_over(&self, p: &Point3<f64>, _footprint: &crate::wood::Footprint) -> WoodProperties {
        self.wood_at(p)
    }

    /// Pose of the bowl frame in the world (translation in mm).
    fn world_from_bowl(&self) -> &Pose;

    /// The profile (of the true dimensions, for a true bowl) used for meridian
    /// coordinates and removal-grid areas.
    fn profile(&self) -> &BowlProfile;

    /// Arc length along the inner surface from the centre to the rim, mm:
    /// `a + ∫₀^{π/2} √(A² cos²t + H² sin²t) dt`.
    fn meridian_length(&self) -> f64 {
        meridian_of(self.profile(), ProfileSegment::RimTop, 0.0, 0.0)
    }

    /// The query at a world-frame point; the result's vectors and points are returned in
    /// the world frame.
    fn query_world(&self, p_world: &Point3<f64>) -> SurfaceSample {
        let t = self.world_from_bowl();
        let mut s = self.query(&t.inverse_transform_point(p_world));
        s.normal = t.transform_vector(&s.normal);
        s.closest = t.transform_point(&s.closest);
        s
    }
}

/// True when the profile foot of the sample `s` lies within `reach` mm of the rim's
/// square inner corner, or on the rim's pieces (its top and outer wall): where the
/// surface has a kink, not just a jump in curvature as at the flat's edge.
#[inline]
pub fn near_rim_corner(profile: &BowlProfile, s: &SurfaceSample, reach: f64) -> bool {
    match s.segment {
        ProfileSegment::Flat => false,
        ProfileSegment::Wall => {
            let (dr, dz) = (
                profile.rim_radius() - s.profile_r,
                profile.depth() - s.profile_z,
            );
            dr * dr + dz * dz <= reach * reach
        }
        ProfileSegment::RimTop | ProfileSegment::OuterWall => true,
    }
}

/// True when the profile foot of the sample `s` lies within `reach` mm of a junction of
/// `profile` (the flat's edge, the rim's corner), within `reach` of the bowl's axis on
/// the wall, or on the rim's pieces: where one sample's normal and curvature cannot
/// stand for its neighbourhood.
#[inline]
pub fn near_junction(profile: &BowlProfile, s: &SurfaceSample, reach: f64) -> bool {
    if near_rim_corner(profile, s, reach) {
        return true;
    }
    let a = profile.flat_radius();
    let (r, z) = (s.profile_r, s.profile_z);
    match s.segment {
        ProfileSegment::Flat => a - r <= reach,
        ProfileSegment::Wall => {
            // Squared distances, not `hypot`: this runs per pad cell per step, and libm's
            // overflow-safe hypot costs more than the rest of the test.
            let r2 = reach * reach;
            let rc2 = s.closest.x * s.closest.x + s.closest.y * s.closest.y;
            rc2 <= r2 || (r - a) * (r - a) + z * z <= r2
        }
        // On the rim's pieces `near_rim_corner` already holds.
        ProfileSegment::RimTop | ProfileSegment::OuterWall => true,
    }
}

/// The signed distance's Hessian of a surface of revolution with this profile at the
/// sample `s`, 1/mm: `H = −(κ_m t_m t_mᵀ + κ_h t_h t_hᵀ)` with the meridian curvature
/// `κ_m` ([`BowlProfile::wall_curvature`]) along `t_m = n × t_h` and the hoop curvature
/// `κ_h = −n_r/r` along the horizontal tangent `t_h` (both positive where the cavity is
/// concave; zero on the flat). `None` where [`near_junction`] holds.
pub fn revolution_hessian(
    profile: &BowlProfile,
    s: &SurfaceSample,
    reach: f64,
) -> Option<Matrix3<f64>> {
    if near_junction(profile, s, reach) {
        return None;
    }
    if s.segment != ProfileSegment::Wall {
        return Some(Matrix3::zeros());
    }
    let irc = 1.0 / (s.closest.x * s.closest.x + s.closest.y * s.closest.y).sqrt();
    let t_h = Vector3::new(-s.closest.y * irc, s.closest.x * irc, 0.0);
    let t_m = s.normal.cross(&t_h);
    let n_r = (s.normal.x * s.closest.x + s.normal.y * s.closest.y) * irc;
    let (k_m, k_h) = (profile.wall_curvature(s.profile_r, s.profile_z), -n_r * irc);
    Some(-(t_m * t_m.transpose() * k_m + t_h * t_h.transpose() * k_h))
}

/// The quadratic forms `(aᵀHa, bᵀHb)` of [`revolution_hessian`]'s `H` along two
/// directions (bowl frame, unit), 1/mm, without the matrix: `−(κ_m (t_m·e)² + κ_h
/// (t_h·e)²)` on the wall, 0 on the flat and the rim pieces (the rim's corner is a kink
/// no curvature stands for). Per pad cell per step, so without a square root beyond the
/// meridian curvature's: with `ρ = (x, y, 0)` the foot's horizontal offset,
/// `t_h = (−y, x, 0)/|ρ|`, `t_m·e = t_h·(e × n)` and `κ_h = −n·ρ/|ρ|²`.
#[inline]
pub fn revolution_curvature_along(
    profile: &BowlProfile,
    s: &SurfaceSample,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> (f64, f64) {
    let (x, y) = (s.closest.x, s.closest.y);
    let r2 = x * x + y * y;
    if s.segment != ProfileSegment::Wall || r2 <= 0.0 {
        return (0.0, 0.0);
    }
    let inv_r2 = 1.0 / r2;
    let k_m = profile.wall_curvature(s.profile_r, s.profile_z) * inv_r2;
    let k_h = -(s.normal.x * x + s.normal.y * y) * inv_r2 * inv_r2;
    let form = |e: &Vector3<f64>| {
        let m = e.cross(&s.normal);
        let (tm, th) = (x * m.y - y * m.x, x * e.y - y * e.x);
        -(k_m * tm * tm + k_h * th * th)
    };
    (form(a), form(b))
}

/// Meridian arc length at a profile point: `r` on the flat, `a + L(t)` on the wall,
/// where `L(t)` is the ellipse arc length from the flat's edge, and the full inner
/// length on the rim pieces. The ellipse arc length uses 8-point Gauss–Legendre
/// quadrature (error < 1e-6 mm for the bowls of interest).
pub(crate) fn meridian_of(p: &BowlProfile, seg: ProfileSegment, r: f64, t: f64) -> f64 {
    match seg {
        ProfileSegment::Flat => r,
        ProfileSegment::Wall => p.flat_radius() + ellipse_arc(p, t),
        ProfileSegment::RimTop | ProfileSegment::OuterWall => {
            p.flat_radius() + ellipse_arc(p, std::f64::consts::FRAC_PI_2)
        }
    }
}

/// Ellipse arc length from t = 0 to `t`, mm (Gauss–Legendre, 8 points).
fn ellipse_arc(p: &BowlProfile, t: f64) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let (a, h) = (p.wall_semi_axis(), p.depth());
    let half = 0.5 * t;
    let mut sum = 0.0;
    for i in 0..4 {
        for sgn in [-1.0, 1.0] {
            let x = half + sgn * half * X[i];
            let (s, c) = x.sin_cos();
            sum += W[i] * (a * a * c * c + h * h * s * s).sqrt();
        }
    }
    sum * half
}

/// The nominal bowl: an exact solid of revolution with uniform wood — what the
/// controller knows (DESIGN §5).
#[derive(Clone, Debug, PartialEq)]
pub struct NominalBowl {
    profile: BowlProfile,
    world_from_bowl: Pose,
    wood: WoodProperties,
}

impl NominalBowl {
    /// A nominal bowl of the given dimensions placed at `world_from_bowl`, with the
    /// mean wood properties of [`WoodProperties::MEAN`].
    pub fn new(dims: BowlDimensions, world_from_bowl: Pose) -> Result<Self, CellError> {
        Ok(Self {
            profile: BowlProfile::new(dims)?,
            world_from_bowl,
            wood: WoodProperties::MEAN,
        })
    }

    /// The same bowl with uniform wood properties `wood`.
    pub fn with_wood(mut self, wood: WoodProperties) -> Self {
        self.wood = wood;
        self
    }
}

impl BowlSurface for NominalBowl {
    /// Exact (see [`BowlProfile::closest`]).
    #[inline]
    fn query(&self, p: &Point3<f64>) -> SurfaceSample {
        let r = (p.x * p.x + p.y * p.y).sqrt();
        let (cth, sth) = if r > 1e-12 {
            let ir = 1.0 / r;
            (p.x * ir, p.y * ir)
        } else {
            (1.0, 0.0)
        };
        let f = self.profile.closest(r, p.z);
        SurfaceSample {
            signed_distance: f.signed_distance,
            normal: Vector3::new(f.normal_r * cth, f.normal_r * sth, f.normal_z),
            closest: Point3::new(f.r * cth, f.r * sth, f.z),
            segment: f.segment,
            profile_r: f.r,
            profile_z: f.z,
        }
    }

    fn wood_at(&self, _p: &Point3<f64>) -> WoodProperties {
        self.wood
    }

    fn world_from_bowl(&self) -> &Pose {
        &self.world_from_bowl
    }

    fn profile(&self) -> &BowlProfile {
        &self.profile
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Translation3, UnitQuaternion};

    /// The matrix-free curvature forms equal the Hessian's `eᵀHe` on the wall (and are 0
    /// on the flat), for directions in and across the tangent plane.
    #[test]
    fn curvature_forms_match_the_hessian() {
        let bowl = NominalBowl::new(BowlDimensions::NOMINAL, Pose::identity()).unwrap();
        let dirs = [
            Vector3::new(0.3, -0.8, 0.5).normalize(),
            Vector3::new(-0.6, 0.1, 0.79).normalize(),
        ];
        for p in [
            Point3::new(120.0, 10.0, 40.0),
            Point3::new(-60.0, 90.0, 80.0),
            Point3::new(10.0, 5.0, 0.5),
        ] {
            let s = bowl.query(&p);
            let h = revolution_hessian(bowl.profile(), &s, 0.0).unwrap();
            let (a, b) = revolution_curvature_along(bowl.profile(), &s, &dirs[0], &dirs[1]);
            assert_relative_eq!(a, dirs[0].dot(&(h * dirs[0])), epsilon = 1e-12);
            assert_relative_eq!(b, dirs[1].dot(&(h * dirs[1])), epsilon = 1e-12);
        }
    }

    /// Property: world-frame queries equal bowl-frame queries moved by the placement.
    #[test]
    fn world_queries_follow_the_placement() {
        let place = Pose::from_parts(
            Translation3::new(500.0, -20.0, 100.0),
            UnitQuaternion::from_euler_angles(0.1, -0.05, 0.7),
        );
        let b = NominalBowl::new(BowlDimensions::NOMINAL, place).unwrap();
        let local = Point3::new(60.0, 30.0, 20.0);
        let s0 = b.query(&local);
        let s1 = b.query_world(&place.transform_point(&local));
        assert_relative_eq!(s0.signed_distance, s1.signed_distance, epsilon = 1e-9);
        assert_relative_eq!(
            place.transform_vector(&s0.normal),
            s1.normal,
            epsilon = 1e-9
        );
    }

    /// Property: the meridian length of a circular-wall bowl is a + πA/2.
    #[test]
    fn meridian_length_of_a_circular_wall() {
        let d = BowlDimensions::new(300.0, 100.0, 100.0).unwrap();
        let b = NominalBowl::new(d, Pose::identity()).unwrap();
        assert_relative_eq!(
            b.meridian_length(),
            50.0 + std::f64::consts::PI * 50.0,
            epsilon = 1e-6
        );
        let d = BowlDimensions::NOMINAL;
        let b = NominalBowl::new(d, Pose::identity()).unwrap();
        // Between the quarter circles of radius 148 and 149.
        let l = b.meridian_length() - 36.0;
        assert!(l > 148.0 * std::f64::consts::FRAC_PI_2 && l < 149.0 * std::f64::consts::FRAC_PI_2);
    }
}
