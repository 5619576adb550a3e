//! The *true* bowl the simulator uses: the nominal shape perturbed, from a seed,
//! within the thesis's tolerances (§3.3, Fig. 3.12; DESIGN §5).
//!
//! # Model
//!
//! - **Dimensions**: D, H, d_f drawn uniformly within ±8, ±5, ±3 mm of nominal.
//! - **Out of round**: a radial scaling of space about the bowl axis,
//!   `Φ(r, θ, z) = (r·(1 + ε(θ, z)), θ, z)` with
//!   `ε(θ, z) = s(z/H) · Σ_{k=2..4} (α_k cos kθ + β_k sin kθ)`, `s(x) = 3x² − 2x³`
//!   (zero on the flat, full at and above the rim, C¹). The amplitudes are scaled so that
//!   the rim's diameter `D(θ) = R(2 + ε(θ) + ε(θ+π))` varies by a drawn 5–10 mm peak to
//!   peak (the thesis's "outer diameter varies by 5 to 10 mm").
//! - **Waviness**: four plane waves `W(x) = Σ a_j sin(k_j·x + ψ_j)` (wavelengths 10–40 mm,
//!   random directions, total RMS 0.03–0.08 mm), displacing the surface along its normal.
//! - **Placement**: off-centre on the chuck by up to 1.5 mm and tilted by up to 0.5°
//!   about a random horizontal axis; the inside bottom sits `base_thickness` above the
//!   chuck face.
//! - **Wood**: growth rings around a horizontal pith line ([`WoodGrain`]).
//!
//! # Surface queries (method and accuracy)
//!
//! The true surface is the zero set of the level-set function
//! `φ(x) = d_Φ(x) − W(x_b)`, where `d_Φ = ψ/|∇ψ|` with `ψ(x) = d_nom(Φ⁻¹(x))` is the
//! (first-order) distance to the out-of-round surface, `d_nom` the exact signed distance
//! to the profile of the true dimensions ([`BowlProfile::closest`]), and
//! `x_b = x − d_Φ·∇ψ/|∇ψ|` the base point on that surface: the waviness displaces the
//! out-of-round surface along its normal by `W(x_b)`. `Φ⁻¹` is exact and cheap
//! (`ρ = r/(1+ε(θ, z))`, since ε depends only on θ and z), and `∇ψ` follows by the
//! chain rule in cylindrical coordinates:
//!
//! ```text
//! ∂ψ/∂r = n_r/(1+ε),  (1/r)∂ψ/∂θ = −n_r ε_θ/(1+ε)²,  ∂ψ/∂z = n_z − n_r ρ ε_z/(1+ε)
//! ```
//!
//! and `∇φ ≈ ∇ψ/|∇ψ| − (tangential part of ∇W at x_b)`.
//!
//! - [`BowlSurface::query`] (fast, used per pad point): one evaluation, the first-order
//!   (Newton) distance `d = φ/|∇φ|`, normal `∇φ/|∇φ|`, closest point `x − d·n`. Its error
//!   comes from the curvature of the perturbations and grows with the distance `d`:
//!   `≤ 0.0005·(|d| + d²)` mm within 8 mm of the surface (≤ 0.1 % of a 1 mm pad
//!   penetration; tested against the refined query).
//! - [`BowlSurface::patch`] / [`BowlSurface::query_or_clearance_on_patches`] (a
//!   simulation's pad samples, step after step): the mapped surface `d_Φ`, `∇ψ/|∇ψ|`
//!   from a second-order model built at a nearby point (its own distance, gradient
//!   and normal Jacobian by central differences), the waviness as above; within
//!   2.5 µm and 1.5e-3 rad of the one-evaluation query over a 4.2 mm reach (tested),
//!   never across the flat's edge or the rim's corner.
//! - [`TrueBowl::closest_point`] (refined): Newton projection onto `φ = 0` along `∇φ`,
//!   alternated with re-projection of the query onto the tangent plane, until the foot
//!   point moves less than 1e-10 mm; it returns a point with `|φ| < 1e-9` whose normal is
//!   parallel to the offset (tested against brute-force search).

use std::f64::consts::TAU;

use arm::Pose;
use arm::math::sin_cos_array;
use nalgebra::{Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::bowl::{BowlSurface, QUERY_LANES, SurfacePatch, SurfaceSample, revolution_hessian};
use crate::error::{CellError, finite, in_range, non_negative};
use crate::profile::{BowlDimensions, BowlProfile, ProfileFoot, ProfileSegment};
use crate::rng::SplitMix64;
use crate::wood::{WoodGrain, WoodProperties};

/// Number of plane waves in the waviness texture.
pub const WAVE_COUNT: usize = 4;

/// One plane wave of the surface waviness: `a·sin(k·x + ψ)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceWave {
    /// Wave vector `k` (bowl frame), rad/mm; wavelength `2π/|k|`.
    pub wave_vector: Vector3<f64>,
    /// Amplitude `a`, mm (displacement along the normal; positive moves the surface into the air).
    pub amplitude: f64,
    /// Phase `ψ`, rad.
    pub phase: f64,
}

/// Everything that defines a true bowl (what [`TrueBowl::generate`] draws from a seed).
#[derive(Clone, Debug, PartialEq)]
pub struct TrueBowlParts {
    /// The bowl's real dimensions, mm.
    pub dimensions: BowlDimensions,
    /// Out-of-round cosine coefficients `α_k` for k = 2, 3, 4 (dimensionless).
    pub out_of_round_cos: [f64; 3],
    /// Out-of-round sine coefficients `β_k` for k = 2, 3, 4 (dimensionless).
    pub out_of_round_sin: [f64; 3],
    /// Surface waviness.
    pub waves: [SurfaceWave; WAVE_COUNT],
    /// Pose of the bowl frame in the chuck frame (off-centre, tilt, base thickness), mm.
    pub mount: Pose,
    /// Pose of the chuck frame (centre of the chuck face, z up) in the world, mm.
    pub chuck: Pose,
    /// The wood's ring structure.
    pub grain: WoodGrain,
}

/// Ranges a true bowl is drawn from. [`Default`] gives the thesis's tolerances.
#[derive(Clone, Debug, PartialEq)]
pub struct TrueBowlVariation {
    /// Half-range of the rim diameter, mm (thesis ±8).
    pub rim_diameter_tolerance: f64,
    /// Half-range of the depth, mm (thesis ±5).
    pub depth_tolerance: f64,
    /// Half-range of the flat diameter, mm (thesis ±3).
    pub flat_diameter_tolerance: f64,
    /// Range of the rim diameter's peak-to-peak variation around the bowl, mm (thesis 5–10).
    pub diameter_variation: (f64, f64),
    /// Largest off-centre offset on the chuck, mm.
    pub max_offset: f64,
    /// Largest tilt on the chuck, rad.
    pub max_tilt: f64,
    /// Range of the waviness RMS, mm.
    pub waviness_rms: (f64, f64),
    /// Range of the waviness wavelengths, mm.
    pub waviness_wavelength: (f64, f64),
    /// Range of the growth-ring width, mm.
    pub ring_width: (f64, f64),
    /// Range of the latewood fraction of a ring.
    pub latewood_fraction: (f64, f64),
    /// Latewood/earlywood hardness ratio (issue 4: about 5).
    pub hardness_ratio: f64,
    /// Height of the inside bottom above the chuck face, mm.
    pub base_thickness: f64,
}

impl Default for TrueBowlVariation {
    fn default() -> Self {
        let (td, th, tf) = BowlDimensions::THESIS_TOLERANCES;
        Self {
            rim_diameter_tolerance: td,
            depth_tolerance: th,
            flat_diameter_tolerance: tf,
            diameter_variation: (5.0, 10.0),
            max_offset: 1.5,
            max_tilt: 0.5_f64.to_radians(),
            waviness_rms: (0.03, 0.08),
            waviness_wavelength: (10.0, 40.0),
            ring_width: (2.0, 5.0),
            latewood_fraction: (0.25, 0.45),
            hardness_ratio: 5.0,
            base_thickness: 25.0,
        }
    }
}

impl TrueBowlVariation {
    fn validated(&self) -> Result<(), CellError> {
        non_negative(
            "rim diameter tolerance (mm)",
            self.rim_diameter_tolerance,
            "mm",
        )?;
        non_negative("depth tolerance (mm)", self.depth_tolerance, "mm")?;
        non_negative(
            "flat diameter tolerance (mm)",
            self.flat_diameter_tolerance,
            "mm",
        )?;
        range_pair(
            "diameter variation (mm)",
            self.diameter_variation,
            0.0,
            100.0,
        )?;
        non_negative("maximum offset (mm)", self.max_offset, "mm")?;
        in_range("maximum tilt (rad)", self.max_tilt, 0.0, 0.5, "rad")?;
        range_pair("waviness RMS (mm)", self.waviness_rms, 0.0, 5.0)?;
        range_pair(
            "waviness wavelength (mm)",
            self.waviness_wavelength,
            0.5,
            1e4,
        )?;
        range_pair("ring width (mm)", self.ring_width, 0.1, 100.0)?;
        range_pair("latewood fraction", self.latewood_fraction, 0.05, 0.9)?;
        in_range("hardness ratio", self.hardness_ratio, 1.0, 100.0, "")?;
        non_negative("base thickness (mm)", self.base_thickness, "mm")?;
        Ok(())
    }
}

fn range_pair(
    name: &'static str,
    (lo, hi): (f64, f64),
    min: f64,
    max: f64,
) -> Result<(), CellError> {
    in_range(name, lo, min, max, "")?;
    in_range(name, hi, lo, max, "(and ≥ the range's low end)")?;
    Ok(())
}

/// A true bowl: perturbed geometry, placement on the chuck and wood structure.
#[derive(Clone, Debug, PartialEq)]
pub struct TrueBowl {
    parts: TrueBowlParts,
    profile: BowlProfile,
    world_from_bowl: Pose,
    inv_depth: f64,
    /// `Σ|a_j|`: the largest displacement the waviness can make, mm.
    wave_bound: f64,
    /// Bound on how much the perturbations can raise `|∇φ|` above 1.
    slope_bound: f64,
    /// The waviness's plane waves, component by component (see [`WaveSet`]).
    wave_set: WaveSet,
}

/// The waves of [`TrueBowlParts::waves`] as one array per component, so that the four
/// phases, sines and sums of a query are straight loops over the waves the compiler can
/// run side by side; `a·k` is kept premultiplied for the gradient.
#[derive(Clone, Debug, PartialEq)]
struct WaveSet {
    /// Wave vector components, rad/mm.
    k: [[f64; WAVE_COUNT]; 3],
    /// `a_j·k_j` components, mm·rad/mm.
    ak: [[f64; WAVE_COUNT]; 3],
    /// Amplitudes, mm.
    amplitude: [f64; WAVE_COUNT],
    /// Phases, rad.
    phase: [f64; WAVE_COUNT],
}

impl WaveSet {
    fn new(waves: &[SurfaceWave; WAVE_COUNT]) -> Self {
        let comp = |f: &dyn Fn(&SurfaceWave) -> f64| std::array::from_fn(|j| f(&waves[j]));
        Self {
            k: [
                comp(&|w| w.wave_vector.x),
                comp(&|w| w.wave_vector.y),
                comp(&|w| w.wave_vector.z),
            ],
            ak: [
                comp(&|w| w.amplitude * w.wave_vector.x),
                comp(&|w| w.amplitude * w.wave_vector.y),
                comp(&|w| w.amplitude * w.wave_vector.z),
            ],
            amplitude: comp(&|w| w.amplitude),
            phase: comp(&|w| w.phase),
        }
    }

    /// The phases `k_j·x + ψ_j` at `x` (bowl frame, mm), rad.
    #[inline(always)]
    fn phases(&self, x: &Point3<f64>) -> [f64; WAVE_COUNT] {
        let mut ph = [0.0; WAVE_COUNT];
        for (j, ph) in ph.iter_mut().enumerate() {
            *ph = self.k[0][j] * x.x + self.k[1][j] * x.y + self.k[2][j] * x.z + self.phase[j];
        }
        ph
    }
}

/// The out-of-round map at a point: [`TrueBowl::map_at`].
#[derive(Clone, Copy)]
struct MapAt {
    c: f64,
    s: f64,
    r: f64,
    sum: f64,
    dsum: f64,
    w: f64,
    dw: f64,
}

/// The out-of-round (mapped) surface at a point: [`TrueBowl::mapped_at`].
#[derive(Clone, Copy)]
struct Mapped {
    /// First-order signed distance, mm.
    distance: f64,
    /// Outward unit normal.
    normal: Vector3<f64>,
    foot: ProfileFoot,
}

/// One evaluation of the level-set function and its gradient.
#[derive(Clone, Copy, Debug)]
struct LevelSample {
    phi: f64,
    grad: Vector3<f64>,
    foot: ProfileFoot,
}

impl TrueBowl {
    /// Draws a true bowl around `nominal` from `seed` within `variation`, on a chuck at
    /// `chuck` (world pose). Same seed → identical bowl.
    pub fn generate(
        nominal: BowlDimensions,
        chuck: Pose,
        variation: &TrueBowlVariation,
        seed: u64,
    ) -> Result<Self, CellError> {
        let nominal = nominal.validated()?;
        variation.validated()?;
        let v = variation;
        let mut root = SplitMix64::new(seed);
        let mut g_dim = root.fork();
        let mut g_round = root.fork();
        let mut g_place = root.fork();
        let mut g_wave = root.fork();
        let mut g_wood = root.fork();

        let sym = |g: &mut SplitMix64, tol: f64| g.uniform(-tol, tol);
        let dimensions = BowlDimensions::new(
            nominal.rim_diameter + sym(&mut g_dim, v.rim_diameter_tolerance),
            nominal.depth + sym(&mut g_dim, v.depth_tolerance),
            (nominal.flat_diameter + sym(&mut g_dim, v.flat_diameter_tolerance)).max(0.0),
        )?
        .with_rim_width(nominal.rim_width)?;

        // Out of round: raw harmonics, then scaled to the drawn diameter variation.
        let raw_amp = [1.0, g_round.uniform(0.2, 0.6), g_round.uniform(0.1, 0.4)];
        let mut ca = [0.0; 3];
        let mut sa = [0.0; 3];
        for i in 0..3 {
            let ph = g_round.uniform(0.0, TAU);
            ca[i] = raw_amp[i] * ph.cos();
            sa[i] = -raw_amp[i] * ph.sin();
        }
        let target = g_round.uniform(v.diameter_variation.0, v.diameter_variation.1);
        let pp = diameter_peak_to_peak(0.5 * dimensions.rim_diameter, &ca, &sa);
        let k = if pp > 0.0 { target / pp } else { 0.0 };
        for i in 0..3 {
            ca[i] *= k;
            sa[i] *= k;
        }

        // Placement on the chuck.
        let off_r = v.max_offset * g_place.next_f64().sqrt();
        let off_a = g_place.uniform(0.0, TAU);
        let tilt = g_place.uniform(0.0, v.max_tilt);
        let tilt_axis = g_place.uniform(0.0, TAU);
        let axis = Unit::new_normalize(Vector3::new(tilt_axis.cos(), tilt_axis.sin(), 0.0));
        let mount = Pose::from_parts(
            Translation3::new(off_r * off_a.cos(), off_r * off_a.sin(), v.base_thickness),
            UnitQuaternion::from_axis_angle(&axis, tilt),
        );

        // Waviness.
        let rms = g_wave.uniform(v.waviness_rms.0, v.waviness_rms.1);
        let mut waves = [SurfaceWave {
            wave_vector: Vector3::zeros(),
            amplitude: 0.0,
            phase: 0.0,
        }; WAVE_COUNT];
        let mut sum_sq = 0.0;
        for w in waves.iter_mut() {
            let lambda = g_wave.uniform(v.waviness_wavelength.0, v.waviness_wavelength.1);
            let mut dir = Vector3::new(g_wave.normal(), g_wave.normal(), g_wave.normal());
            if dir.norm() < 1e-9 {
                dir = Vector3::z();
            }
            w.wave_vector = dir.normalize() * (TAU / lambda);
            w.amplitude = g_wave.uniform(0.5, 1.0);
            w.phase = g_wave.uniform(0.0, TAU);
            sum_sq += 0.5 * w.amplitude * w.amplitude;
        }
        for w in waves.iter_mut() {
            w.amplitude *= rms / sum_sq.sqrt();
        }

        // Wood.
        let pa = g_wood.uniform(0.0, TAU);
        let pith_direction = Vector3::new(pa.cos(), pa.sin(), 0.0);
        let across = Vector3::new(-pa.sin(), pa.cos(), 0.0);
        let pith_point = Point3::from(
            across * g_wood.uniform(-50.0, 50.0)
                + Vector3::z() * (dimensions.depth + g_wood.uniform(40.0, 150.0)),
        );
        let early = WoodProperties::EARLYWOOD;
        let eta = v.hardness_ratio;
        let late = WoodProperties {
            stiffness: early.stiffness * eta,
            friction: WoodProperties::LATEWOOD.friction,
            preston: early.preston / eta,
            relative_hardness: eta,
        };
        let grain = WoodGrain {
            pith_point,
            pith_direction,
            ring_width: g_wood.uniform(v.ring_width.0, v.ring_width.1),
            latewood_fraction: g_wood.uniform(v.latewood_fraction.0, v.latewood_fraction.1),
            earlywood: early,
            latewood: late,
        };

        Self::from_parts(TrueBowlParts {
            dimensions,
            out_of_round_cos: ca,
            out_of_round_sin: sa,
            waves,
            mount,
            chuck,
            grain,
        })
    }

    /// A true bowl from explicit parts (validated: dimensions, finite coefficients).
    pub fn from_parts(parts: TrueBowlParts) -> Result<Self, CellError> {
        let profile = BowlProfile::new(parts.dimensions)?;
        for c in parts
            .out_of_round_cos
            .iter()
            .chain(parts.out_of_round_sin.iter())
        {
            in_range("out-of-round coefficient", *c, -0.2, 0.2, "")?;
        }
        for w in &parts.waves {
            finite("waviness amplitude (mm)", w.amplitude)?;
            finite("waviness phase (rad)", w.phase)?;
            for c in w.wave_vector.iter() {
                finite("waviness wave vector (rad/mm)", *c)?;
            }
        }
        finite("ring width (mm)", parts.grain.ring_width)?;
        if parts.grain.ring_width <= 0.0 {
            return Err(CellError::OutOfRange {
                name: "ring width (mm)",
                value: parts.grain.ring_width,
                allowed: "> 0 mm".into(),
            });
        }
        let world_from_bowl = parts.chuck * parts.mount;
        Ok(Self {
            inv_depth: 1.0 / parts.dimensions.depth,
            wave_bound: parts.waves.iter().map(|w| w.amplitude.abs()).sum(),
            slope_bound: parts
                .waves
                .iter()
                .map(|w| w.amplitude.abs() * w.wave_vector.norm())
                .sum::<f64>()
                + 0.5,
            wave_set: WaveSet::new(&parts.waves),
            parts,
            profile,
            world_from_bowl,
        })
    }

    /// The perfect bowl of `dims` as a `TrueBowl` (no out-of-round, waviness, offset or
    /// tilt; uniform `wood`), inside bottom `base_thickness` above the chuck face.
    pub fn perfect(
        dims: BowlDimensions,
        chuck: Pose,
        base_thickness: f64,
        wood: WoodProperties,
    ) -> Result<Self, CellError> {
        Self::from_parts(TrueBowlParts {
            dimensions: dims,
            out_of_round_cos: [0.0; 3],
            out_of_round_sin: [0.0; 3],
            waves: [SurfaceWave {
                wave_vector: Vector3::x(),
                amplitude: 0.0,
                phase: 0.0,
            }; WAVE_COUNT],
            mount: Pose::translation(0.0, 0.0, base_thickness),
            chuck,
            grain: WoodGrain::uniform(wood),
        })
    }

    /// The parts this bowl was built from.
    pub fn parts(&self) -> &TrueBowlParts {
        &self.parts
    }

    /// Pose of the bowl frame in the chuck frame.
    pub fn mount(&self) -> &Pose {
        &self.parts.mount
    }

    /// Pose of the chuck frame in the world.
    pub fn chuck(&self) -> &Pose {
        &self.parts.chuck
    }

    /// Inside rim diameter across the bowl at azimuth `θ` (bowl frame, rad), mm:
    /// `R(2 + ε(θ, H) + ε(θ + π, H))` (waviness excluded).
    pub fn rim_diameter_at(&self, theta: f64) -> f64 {
        let r = self.profile.rim_radius();
        r * (2.0 + self.epsilon_at_rim(theta) + self.epsilon_at_rim(theta + std::f64::consts::PI))
    }

    /// Peak-to-peak variation of [`Self::rim_diameter_at`] around the bowl, mm.
    pub fn diameter_variation(&self) -> f64 {
        diameter_peak_to_peak(
            self.profile.rim_radius(),
            &self.parts.out_of_round_cos,
            &self.parts.out_of_round_sin,
        )
    }

    fn epsilon_at_rim(&self, theta: f64) -> f64 {
        harmonic_sum(
            theta,
            &self.parts.out_of_round_cos,
            &self.parts.out_of_round_sin,
        )
    }

    /// The out-of-round map at `p` (bowl frame, above the flat): the azimuth's cosine
    /// and sine, the radius, the harmonics' sum `Σ a_k cos kθ + b_k sin kθ` (k = 2…4)
    /// and its θ-derivative, the depth blend `w(z) = 3x² − 2x³` (x = z/H) and its
    /// slope, 1/mm. Shared by the single and the lane-wise query so that both run the
    /// same operations.
    #[inline(always)]
    fn map_at(&self, p: &Point3<f64>) -> MapAt {
        let r = (p.x * p.x + p.y * p.y).sqrt();
        // The division runs unconditionally (branch-free for the lanes); at r = 0 its
        // infinity is discarded by the select.
        let ir = 1.0 / r;
        let (c, s) = if r > 1e-12 {
            (p.x * ir, p.y * ir)
        } else {
            (1.0, 0.0)
        };
        // cos kθ, sin kθ by complex multiplication: no trigonometric calls.
        let (ca, sa) = (&self.parts.out_of_round_cos, &self.parts.out_of_round_sin);
        let (mut ck, mut sk) = (c, s);
        let (mut sum, mut dsum) = (0.0, 0.0);
        for i in 0..3 {
            let nk = ck * c - sk * s;
            sk = sk * c + ck * s;
            ck = nk;
            let k = (i + 2) as f64;
            sum += ca[i] * ck + sa[i] * sk;
            dsum += k * (sa[i] * ck - ca[i] * sk);
        }
        let x = (p.z * self.inv_depth).clamp(0.0, 1.0);
        let dw = if p.z > 0.0 && p.z < self.parts.dimensions.depth {
            6.0 * x * (1.0 - x) * self.inv_depth
        } else {
            0.0
        };
        MapAt {
            c,
            s,
            r,
            sum,
            dsum,
            w: x * x * (3.0 - 2.0 * x),
            dw,
        }
    }

    /// Level-set value and gradient at `p` (bowl frame).
    #[inline]
    fn level(&self, p: &Point3<f64>) -> LevelSample {
        self.level_within(p, f64::INFINITY)
            .unwrap_or_else(|_| unreachable_level())
    }

    /// Level-set sample at `p`, or `Err(c)` when the unwaved distance already exceeds
    /// `band` plus the largest possible waviness (so the point is surely farther out),
    /// `c > band` the lower bound of the query's distance that proves it.
    #[inline]
    fn level_within(&self, p: &Point3<f64>, band: f64) -> Result<LevelSample, f64> {
        let m = self.mapped_at(p);
        // Waviness displaces the mapped surface along its normal by W at the base point.
        self.clear_of(band, m.distance)?;
        Ok(self.waved(p, m.normal, m.distance, m.foot))
    }

    /// The out-of-round (mapped) surface at `p`, before the waviness: its first-order
    /// distance `ψ/|∇ψ|`, unit normal `∇ψ/|∇ψ|` and profile foot (module docs).
    #[inline(always)]
    fn mapped_at(&self, p: &Point3<f64>) -> Mapped {
        if p.z <= 0.0 {
            return self.mapped_at_flat(p);
        }
        let MapAt {
            c: c1,
            s: s1,
            r,
            sum,
            dsum,
            w,
            dw,
        } = self.map_at(p);
        let eps = w * sum;
        let scale = 1.0 + eps;
        let inv_scale = 1.0 / scale;
        let rho = r * inv_scale;
        let foot = self.profile.closest(rho, p.z);
        let (nr, nz) = (foot.normal_r, foot.normal_z);
        let g_r = nr * inv_scale;
        let g_t = -nr * w * dsum * inv_scale * inv_scale;
        let g_z = nz - nr * rho * dw * sum * inv_scale;
        let g_map = Vector3::new(g_r * c1 - g_t * s1, g_r * s1 + g_t * c1, g_z);
        let gm = g_map.norm();
        let inv_gm = 1.0 / gm;
        Mapped {
            distance: foot.signed_distance * inv_gm,
            normal: g_map * inv_gm,
            foot,
        }
    }

    /// [`Self::mapped_at`] for `z ≤ 0` (at and below the flat, where a pressed pad
    /// spends most of its time): the blend `s(z/H)` and its slope vanish there, so the
    /// out-of-round map is the identity (`ε = 0`, `∇ψ = ∇d_nom`, a unit vector) and the
    /// harmonics, the map's gradient and its normalisation drop out. Same formulas as the
    /// general case with `ε = ε_z = ε_θ = 0`.
    #[inline]
    fn mapped_at_flat(&self, p: &Point3<f64>) -> Mapped {
        let r = (p.x * p.x + p.y * p.y).sqrt();
        let (c1, s1) = if r > 1e-12 {
            let ir = 1.0 / r;
            (p.x * ir, p.y * ir)
        } else {
            (1.0, 0.0)
        };
        let foot = self.profile.closest(r, p.z);
        Mapped {
            distance: foot.signed_distance,
            normal: Vector3::new(foot.normal_r * c1, foot.normal_r * s1, foot.normal_z),
            foot,
        }
    }

    /// `Err(c)` when the mapped distance `d_map` proves the query's distance exceeds
    /// `band`: `φ ≥ d_map − ΣW` and `|∇φ| ≤ 1 + slope_bound`, so
    /// `d = φ/|∇φ| ≥ c = (d_map − wave_bound)/(1 + slope_bound)`.
    #[inline]
    fn clear_of(&self, band: f64, d_map: f64) -> Result<(), f64> {
        if d_map - self.wave_bound > band * (1.0 + self.slope_bound) && d_map > self.wave_bound {
            return Err((d_map - self.wave_bound) / (1.0 + self.slope_bound));
        }
        Ok(())
    }

    /// The waviness applied to the out-of-round surface: `φ = d_map − W(x_b)`,
    /// `∇φ = n_map − (∇W at x_b, tangential part)`, with the base point
    /// `x_b = p − d_map·n_map` (so W's curvature adds no error at distance).
    #[inline(always)]
    fn waved(
        &self,
        p: &Point3<f64>,
        n_map: Vector3<f64>,
        d_map: f64,
        foot: ProfileFoot,
    ) -> LevelSample {
        let base = p - n_map * d_map;
        let ws = &self.wave_set;
        let (sn, cs) = sin_cos_array(&ws.phases(&base));
        let (mut w_sum, mut w_grad) = (0.0, Vector3::zeros());
        for j in 0..WAVE_COUNT {
            w_sum += ws.amplitude[j] * sn[j];
            w_grad += Vector3::new(ws.ak[0][j], ws.ak[1][j], ws.ak[2][j]) * cs[j];
        }
        let w_tan = w_grad - n_map * n_map.dot(&w_grad);
        LevelSample {
            phi: d_map - w_sum,
            grad: n_map - w_tan,
            foot,
        }
    }

    /// The lanes' waviness at their base points `p − d_map·n_map` (the sixteen phases'
    /// sines in one pass) and the query's answer from it, as [`Self::waved`] and
    /// [`BowlSurface::query_or_clearance`] compute it one point at a time; `feet` are
    /// the lanes' profile pieces and foot `(r, z)`.
    #[inline(always)]
    fn waved_lanes(
        &self,
        p: &[Point3<f64>; QUERY_LANES],
        band: &[f64; QUERY_LANES],
        n_map: &[Vector3<f64>; QUERY_LANES],
        d_map: &[f64; QUERY_LANES],
        feet: &[(ProfileSegment, f64, f64); QUERY_LANES],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        const L: usize = QUERY_LANES;
        let mut phases = [0.0; L * WAVE_COUNT];
        for j in 0..L {
            let base = p[j] - n_map[j] * d_map[j];
            let ph = self.wave_set.phases(&base);
            phases[j * WAVE_COUNT..(j + 1) * WAVE_COUNT].copy_from_slice(&ph);
        }
        let (sn, cs) = sin_cos_array(&phases);
        let ws = &self.wave_set;
        let mut out = [Err(f64::INFINITY); L];
        for j in 0..L {
            if let Err(c) = self.clear_of(band[j], d_map[j]) {
                out[j] = Err(c);
                continue;
            }
            let (mut w_sum, mut w_grad) = (0.0, Vector3::zeros());
            for i in 0..WAVE_COUNT {
                let q = j * WAVE_COUNT + i;
                w_sum += ws.amplitude[i] * sn[q];
                w_grad += Vector3::new(ws.ak[0][i], ws.ak[1][i], ws.ak[2][i]) * cs[q];
            }
            let n0 = n_map[j];
            let grad = n0 - (w_grad - n0 * n0.dot(&w_grad));
            let ign = 1.0 / grad.norm();
            let n = grad * ign;
            let d = (d_map[j] - w_sum) * ign;
            let (segment, profile_r, profile_z) = feet[j];
            out[j] = if d >= band[j] {
                Err(d)
            } else {
                Ok(SurfaceSample {
                    signed_distance: d,
                    normal: n,
                    closest: p[j] - n * d,
                    segment,
                    profile_r,
                    profile_z,
                })
            };
        }
        out
    }

    /// Refined closest point, signed distance and normal at `p` (bowl frame, mm); see the
    /// module docs. Several times the cost of [`BowlSurface::query`].
    pub fn closest_point(&self, p: &Point3<f64>) -> SurfaceSample {
        let first = self.query(p);
        let mut x = first.closest;
        for _ in 0..8 {
            // Newton projection onto φ = 0 along ∇φ.
            for _ in 0..6 {
                let l = self.level(&x);
                let g2 = l.grad.norm_squared();
                x -= l.grad * (l.phi / g2);
                if l.phi.abs() < 1e-12 {
                    break;
                }
            }
            // Re-project the query onto the tangent plane there.
            let l = self.level(&x);
            let n = l.grad / l.grad.norm();
            let d = (p - x).dot(&n);
            let nx = p - n * d;
            let moved = (nx - x).norm();
            x = nx;
            if moved < 1e-10 {
                break;
            }
        }
        for _ in 0..6 {
            let l = self.level(&x);
            x -= l.grad * (l.phi / l.grad.norm_squared());
            if l.phi.abs() < 1e-12 {
                break;
            }
        }
        let l = self.level(&x);
        let n = l.grad / l.grad.norm();
        let dist = (p - x).norm();
        let sign = if self.level(p).phi >= 0.0 { 1.0 } else { -1.0 };
        SurfaceSample {
            signed_distance: sign * dist,
            normal: n,
            closest: x,
            segment: l.foot.segment,
            profile_r: l.foot.r,
            profile_z: l.foot.z,
        }
    }
}

impl BowlSurface for TrueBowl {
    /// First-order (one-evaluation) query; see the module docs for its accuracy.
    #[inline]
    fn query(&self, p: &Point3<f64>) -> SurfaceSample {
        let l = self.level(p);
        let ign = 1.0 / l.grad.norm();
        let n = l.grad * ign;
        let d = l.phi * ign;
        SurfaceSample {
            signed_distance: d,
            normal: n,
            closest: p - n * d,
            segment: l.foot.segment,
            profile_r: l.foot.r,
            profile_z: l.foot.z,
        }
    }

    #[inline]
    fn wood_at(&self, p: &Point3<f64>) -> WoodProperties {
        self.parts.grain.at(p)
    }

    #[inline(always)]
    fn wood_over(&self, p: &Point3<f64>, footprint: &crate::wood::Footprint) -> WoodProperties {
        self.parts.grain.mean_over(p, footprint)
    }

    #[inline]
    fn query_or_clearance(&self, p: &Point3<f64>, band: f64) -> Result<SurfaceSample, f64> {
        let l = self.level_within(p, band)?;
        let ign = 1.0 / l.grad.norm();
        let n = l.grad * ign;
        let d = l.phi * ign;
        if d >= band {
            return Err(d);
        }
        Ok(SurfaceSample {
            signed_distance: d,
            normal: n,
            closest: p - n * d,
            segment: l.foot.segment,
            profile_r: l.foot.r,
            profile_z: l.foot.z,
        })
    }

    /// The lanes side by side: the same formulas as [`Self::query_or_clearance`]'s
    /// (`level_within` and `waved`), in straight loops over the lanes, the profile feet
    /// from [`BowlProfile::closest_lanes`], the sixteen wave phases' sines in one pass.
    /// At and below the flat (z ≤ 0) the out-of-round map's blend and slope are exactly
    /// zero here too, so those lanes reduce to the flat case up to the rounding of one
    /// more normalisation.
    fn query_or_clearance_lanes(
        &self,
        p: &[Point3<f64>; QUERY_LANES],
        band: &[f64; QUERY_LANES],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        const L: usize = QUERY_LANES;
        // Out-of-round map: azimuth, harmonics, blend, the mapped radius.
        let (mut c1, mut s1, mut rho) = ([0.0; L], [0.0; L], [0.0; L]);
        let (mut sum, mut dsum, mut w, mut dw, mut inv_scale) =
            ([0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        let mut z = [0.0; L];
        for j in 0..L {
            z[j] = p[j].z;
        }
        for j in 0..L {
            let m = self.map_at(&p[j]);
            let is = 1.0 / (1.0 + m.w * m.sum);
            (c1[j], s1[j], rho[j]) = (m.c, m.s, m.r * is);
            (sum[j], dsum[j], w[j], dw[j], inv_scale[j]) = (m.sum, m.dsum, m.w, m.dw, is);
        }
        let feet = self.profile.closest_lanes(&rho, &z);
        // The mapped surface's normal and distance.
        let mut n_map = [Vector3::zeros(); L];
        let mut d_map = [0.0; L];
        for j in 0..L {
            let (nr, nz) = (feet[j].normal_r, feet[j].normal_z);
            let is = inv_scale[j];
            let g_r = nr * is;
            let g_t = -nr * w[j] * dsum[j] * is * is;
            let g_z = nz - nr * rho[j] * dw[j] * sum[j] * is;
            let g_map = Vector3::new(g_r * c1[j] - g_t * s1[j], g_r * s1[j] + g_t * c1[j], g_z);
            let inv_gm = 1.0 / g_map.norm();
            n_map[j] = g_map * inv_gm;
            d_map[j] = feet[j].signed_distance * inv_gm;
        }
        let feet = feet.map(|f| (f.segment, f.r, f.z));
        self.waved_lanes(p, band, &n_map, &d_map, &feet)
    }

    /// A patch of the mapped (out-of-round) surface at `p`: its distance and normal
    /// there, and the Hessian by central differences of the normal over ±0.25 mm, whose
    /// error (≈ h²/6·|∇³n|) is far below the model's own third-order term. Declined
    /// on the rim's pieces, within `1.1·reach` of the flat's edge, within
    /// `2(reach + |d|)` of the rim's corner, and wherever a difference point's foot lies
    /// on another piece.
    fn patch(&self, p: &Point3<f64>, reach: f64) -> Option<SurfacePatch> {
        const STEP_MM: f64 = 0.25;
        let m = self.mapped_at(p);
        // The patch must not reach across a junction of the profile. Along a smooth
        // piece the foot of a point within `reach` of the anchor stays within
        // `reach/(1 − |d|κ)` of the anchor's foot (κ ≤ 1/36 mm⁻¹ here: 10 % covers
        // |d| ≤ 3 mm), but across the rim's convex corner it can jump: a point within
        // `reach + |d|` of the anchor's foot takes the corner as its foot only if the
        // corner is within twice that.
        let (a, rim, h) = (
            self.profile.flat_radius(),
            self.profile.rim_radius(),
            self.profile.depth(),
        );
        let (fr, fz) = (m.foot.r, m.foot.z);
        let along = 1.1 * reach + STEP_MM;
        let corner = 2.0 * (reach + m.distance.abs()) + STEP_MM;
        let clear = match m.foot.segment {
            ProfileSegment::Flat => a - fr > along,
            ProfileSegment::Wall => {
                (fr - a).hypot(fz) > along && (rim - fr).hypot(h - fz) > corner && fr > along
            }
            ProfileSegment::RimTop | ProfileSegment::OuterWall => false,
        };
        if !clear {
            return None;
        }
        // The first-order distance's gradient is the normal only up to `d·∇(1/|∇ψ|)`,
        // which over a few mm is worth microns: the distance is modelled with its own
        // differenced gradient, the normal with its own Jacobian.
        let (mut gradient, mut jacobian) = (Vector3::zeros(), Matrix3::zeros());
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = STEP_MM;
            let (plus, minus) = (self.mapped_at(&(p + e)), self.mapped_at(&(p - e)));
            if plus.foot.segment != m.foot.segment || minus.foot.segment != m.foot.segment {
                return None;
            }
            gradient[i] = (plus.distance - minus.distance) * (0.5 / STEP_MM);
            jacobian.set_column(i, &((plus.normal - minus.normal) * (0.5 / STEP_MM)));
        }
        let base = p - m.normal * m.distance;
        let r = (base.x * base.x + base.y * base.y).sqrt();
        Some(SurfacePatch {
            anchor: *p,
            reach,
            distance: m.distance,
            gradient,
            hessian: (jacobian + jacobian.transpose()) * 0.5,
            normal: m.normal,
            normal_jacobian: jacobian,
            segment: m.foot.segment,
            profile_r: m.foot.r,
            profile_z: m.foot.z,
            radial_scale: if r > 1e-9 { m.foot.r / r } else { 1.0 },
        })
    }

    /// The mapped surface from each lane's patch ([`SurfacePatch::smooth_at`]), the
    /// waviness and the rest exactly as in [`Self::query_or_clearance_lanes`].
    fn query_or_clearance_on_patches(
        &self,
        patches: [&SurfacePatch; QUERY_LANES],
        p: &[Point3<f64>; QUERY_LANES],
        band: &[f64; QUERY_LANES],
    ) -> [Result<SurfaceSample, f64>; QUERY_LANES] {
        const L: usize = QUERY_LANES;
        let mut n_map = [Vector3::zeros(); L];
        let mut d_map = [0.0; L];
        let mut feet = [(ProfileSegment::Flat, 0.0, 0.0); L];
        for j in 0..L {
            let (d, n, (r, z)) = patches[j].smooth_at(&p[j]);
            (d_map[j], n_map[j], feet[j]) = (d, n, (patches[j].segment, r, z));
        }
        self.waved_lanes(p, band, &n_map, &d_map, &feet)
    }

    /// The true-dimension surface of revolution's Hessian ([`revolution_hessian`]) plus
    /// the waviness's own, `−∇²W = Σ a_j sin(k_j·x + ψ_j) P k_j k_jᵀ P` at the closest
    /// point (P: the tangent projection; φ = d − W). The out-of-round map's share, of the
    /// order of its ~1 % strain, is left out.
    fn distance_hessian(&self, s: &SurfaceSample, reach: f64) -> Option<Matrix3<f64>> {
        let mut h = revolution_hessian(&self.profile, s, reach)?;
        let n = s.normal;
        let ws = &self.wave_set;
        let (sn, _) = sin_cos_array(&ws.phases(&s.closest));
        for (j, sn) in sn.iter().enumerate() {
            let k = Vector3::new(ws.k[0][j], ws.k[1][j], ws.k[2][j]);
            let kt = k - n * n.dot(&k);
            h += kt * kt.transpose() * (ws.amplitude[j] * sn);
        }
        Some(h)
    }

    fn world_from_bowl(&self) -> &Pose {
        &self.world_from_bowl
    }

    fn profile(&self) -> &BowlProfile {
        &self.profile
    }
}

/// Never reached: `level_within` with an infinite band always returns a sample.
#[cold]
fn unreachable_level() -> LevelSample {
    LevelSample {
        phi: f64::NAN,
        grad: Vector3::z(),
        foot: ProfileFoot {
            r: 0.0,
            z: 0.0,
            normal_r: 0.0,
            normal_z: 1.0,
            signed_distance: f64::NAN,
            segment: crate::profile::ProfileSegment::Flat,
        },
    }
}

/// `Σ_{k=2..4} α_k cos kθ + β_k sin kθ`.
fn harmonic_sum(theta: f64, ca: &[f64; 3], sa: &[f64; 3]) -> f64 {
    (0..3)
        .map(|i| {
            let k = (i + 2) as f64;
            ca[i] * (k * theta).cos() + sa[i] * (k * theta).sin()
        })
        .sum()
}

/// Peak-to-peak of `R(2 + ε(θ) + ε(θ+π))` over 1440 azimuths.
fn diameter_peak_to_peak(rim_radius: f64, ca: &[f64; 3], sa: &[f64; 3]) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..1440 {
        let th = TAU * i as f64 / 1440.0;
        let d = rim_radius
            * (2.0 + harmonic_sum(th, ca, sa) + harmonic_sum(th + std::f64::consts::PI, ca, sa));
        lo = lo.min(d);
        hi = hi.max(d);
    }
    hi - lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bowl::NominalBowl;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn bowl(seed: u64) -> TrueBowl {
        TrueBowl::generate(
            BowlDimensions::NOMINAL,
            Pose::translation(600.0, 0.0, 0.0),
            &TrueBowlVariation::default(),
            seed,
        )
        .unwrap()
    }

    /// Property: equal seeds give the same bowl; different seeds differ.
    #[test]
    fn deterministic_for_equal_seeds() {
        assert_eq!(bowl(11), bowl(11));
        assert_ne!(bowl(11), bowl(12));
        let p = Point3::new(80.0, -40.0, 30.0);
        assert_eq!(bowl(5).query(&p), bowl(5).query(&p));
    }

    /// Property: drawn bowls respect the thesis's tolerances and out-of-roundness.
    #[test]
    fn within_thesis_tolerances() {
        for seed in 0..50 {
            let b = bowl(seed);
            let d = b.parts().dimensions;
            assert!((d.rim_diameter - 370.0).abs() <= 8.0);
            assert!((d.depth - 148.0).abs() <= 5.0);
            assert!((d.flat_diameter - 72.0).abs() <= 3.0);
            let v = b.diameter_variation();
            assert!((5.0 - 1e-6..=10.0 + 1e-6).contains(&v), "variation {v}");
            let t = b.mount().translation.vector;
            assert!(t.x.hypot(t.y) <= 1.5 + 1e-12);
            assert!(b.mount().rotation.angle() <= 0.5_f64.to_radians() + 1e-12);
        }
    }

    /// Property: a perfect true bowl answers exactly like the nominal bowl.
    #[test]
    fn perfect_bowl_equals_nominal() {
        let chuck = Pose::translation(500.0, 10.0, 0.0);
        let t =
            TrueBowl::perfect(BowlDimensions::NOMINAL, chuck, 25.0, WoodProperties::MEAN).unwrap();
        let n = NominalBowl::new(
            BowlDimensions::NOMINAL,
            chuck * Pose::translation(0.0, 0.0, 25.0),
        )
        .unwrap();
        for p in [
            Point3::new(50.0, 20.0, 10.0),
            Point3::new(-150.0, 30.0, 100.0),
            Point3::new(0.0, 0.0, -3.0),
        ] {
            let a = t.query(&p);
            let b = n.query(&p);
            assert_relative_eq!(a.signed_distance, b.signed_distance, epsilon = 1e-12);
            assert_relative_eq!(a.normal, b.normal, epsilon = 1e-12);
        }
    }

    /// Property: the rim's measured diameter in the bowl frame follows `rim_diameter_at`.
    #[test]
    fn rim_diameter_matches_surface() {
        let b = bowl(3);
        let depth = b.parts().dimensions.depth;
        let h = depth - 5.0;
        let rho = b.profile.radius_at_height(h).unwrap();
        let x = h / depth;
        let s = x * x * (3.0 - 2.0 * x);
        let eps =
            |a: f64| s * harmonic_sum(a, &b.parts.out_of_round_cos, &b.parts.out_of_round_sin);
        for i in 0..12 {
            let th = i as f64 * 0.5;
            let mut ends = [0.0; 2];
            for (j, dir) in [1.0, -1.0].iter().enumerate() {
                // Bisection for the wall along the ray at height h.
                let (mut lo, mut hi) = (
                    100.0,
                    rho * (1.0 + eps(th).max(eps(th + std::f64::consts::PI))) + 6.0,
                );
                for _ in 0..60 {
                    let m = 0.5 * (lo + hi);
                    let p = Point3::new(dir * m * th.cos(), dir * m * th.sin(), h);
                    if b.closest_point(&p).signed_distance > 0.0 {
                        lo = m
                    } else {
                        hi = m
                    }
                }
                ends[j] = 0.5 * (lo + hi);
            }
            // Waviness (≤ 0.25 mm amplitude) shifts each end.
            let expected = rho * (2.0 + eps(th) + eps(th + std::f64::consts::PI));
            assert!(
                (ends[0] + ends[1] - expected).abs() < 0.6,
                "{} vs {expected}",
                ends[0] + ends[1]
            );
        }
    }

    /// Brute-force closest distance to the true surface near `p`: surface points found
    /// by bisection along nominal normals on a (t, θ) grid, then a finer grid.
    fn brute(b: &TrueBowl, p: &Point3<f64>, guess: &SurfaceSample) -> f64 {
        let prof = b.profile;
        let surf = |t: f64, th: f64| -> Point3<f64> {
            let (r0, z0) = prof.wall_point(t);
            let f = prof.closest(r0, z0);
            let dir = Vector3::new(f.normal_r * th.cos(), f.normal_r * th.sin(), f.normal_z);
            let base = Point3::new(r0 * th.cos(), r0 * th.sin(), z0);
            let (mut lo, mut hi) = (-12.0, 12.0);
            for _ in 0..50 {
                let m = 0.5 * (lo + hi);
                if b.level(&(base + dir * m)).phi > 0.0 {
                    hi = m
                } else {
                    lo = m
                }
            }
            base + dir * (0.5 * (lo + hi))
        };
        let t0 = prof.wall_parameter_of(guess.profile_r, guess.profile_z);
        let th0 = guess.closest.y.atan2(guess.closest.x);
        let (mut bt, mut bth, mut best) = (t0, th0, f64::INFINITY);
        let mut span = (0.08, 0.08);
        for _ in 0..4 {
            let (ct, cth) = (bt, bth);
            for i in -20..=20 {
                for j in -20..=20 {
                    let t = (ct + span.0 * i as f64 / 20.0).clamp(0.0, std::f64::consts::FRAC_PI_2);
                    let th = cth + span.1 * j as f64 / 20.0;
                    let d = (surf(t, th) - p).norm();
                    if d < best {
                        best = d;
                        bt = t;
                        bth = th;
                    }
                }
            }
            span = (span.0 / 8.0, span.1 / 8.0);
        }
        best
    }

    /// Patches of reach `reach` (mm) built at 6000 random anchors on the wall and the
    /// flat of three true bowls (within ±4.5 mm of the surface, as far as a patch that
    /// covers a pressed sample can have been built), each queried at four points within
    /// its reach against the exact query. Asserts that a patch is declined only near the
    /// flat's edge, the rim's corner and the axis, and that a patch's profile piece is
    /// the exact one; returns the patches built and the worst distance (mm), normal and
    /// profile-foot (mm) differences.
    fn patch_errors(reach: f64) -> (usize, f64, f64, f64) {
        let mut rng = SplitMix64::new(7);
        let (mut worst_d, mut worst_n, mut worst_foot) = (0.0f64, 0.0f64, 0.0f64);
        let (mut built, mut declined_near_junction) = (0, 0);
        for seed in [2, 5, 11] {
            let b = bowl(seed);
            let prof = b.profile;
            for _ in 0..2000 {
                let th = rng.uniform(-3.2, 3.2);
                let (r, z) = if rng.next_f64() < 0.7 {
                    let (r0, z0) = prof.wall_point(rng.uniform(0.0, std::f64::consts::FRAC_PI_2));
                    let f = prof.closest(r0, z0);
                    let off = rng.uniform(-4.5, 4.5);
                    (r0 + off * f.normal_r, z0 + off * f.normal_z)
                } else {
                    (rng.uniform(0.0, 40.0), rng.uniform(-4.5, 4.5))
                };
                let anchor = Point3::new(r * th.cos(), r * th.sin(), z);
                let Some(patch) = b.patch(&anchor, reach) else {
                    let foot = b.mapped_at(&anchor).foot;
                    let (a, rim, h) = (prof.flat_radius(), prof.rim_radius(), prof.depth());
                    let near_mm = 2.0 * (reach + foot.signed_distance.abs()) + 0.5;
                    let near = (foot.r - a).hypot(foot.z) < near_mm
                        || (foot.r - rim).hypot(foot.z - h) < near_mm
                        || foot.r < near_mm
                        || foot.segment != ProfileSegment::Wall
                            && foot.segment != ProfileSegment::Flat;
                    assert!(near, "declined away from the junctions at {anchor:?}");
                    declined_near_junction += 1;
                    continue;
                };
                built += 1;
                let mut pts = [Point3::origin(); QUERY_LANES];
                for p in pts.iter_mut() {
                    let u = Vector3::new(rng.normal(), rng.normal(), rng.normal());
                    *p = anchor + u.normalize() * rng.uniform(0.0, reach);
                }
                let band = [f64::INFINITY; QUERY_LANES];
                let got = b.query_or_clearance_on_patches([&patch; QUERY_LANES], &pts, &band);
                for (p, g) in pts.iter().zip(got) {
                    let (Ok(g), exact) = (g, b.query(p)) else {
                        panic!("no answer at {p:?}");
                    };
                    worst_d = worst_d.max((g.signed_distance - exact.signed_distance).abs());
                    worst_n = worst_n.max((g.normal - exact.normal).norm());
                    assert_eq!(g.segment, exact.segment, "{p:?}");
                    worst_foot = worst_foot
                        .max((g.profile_r - exact.profile_r).hypot(g.profile_z - exact.profile_z));
                }
            }
        }
        eprintln!(
            "reach {reach} mm: {built} patches ({declined_near_junction} declined near a junction); worst distance {worst_d:e} mm, normal {worst_n:e}, foot {worst_foot:e} mm"
        );
        (built, worst_d, worst_n, worst_foot)
    }

    /// Property: a surface patch reproduces the exact query within its reach
    /// ([`patch_errors`], the waviness evaluated exactly). For a 3.2 mm orbit plus 1 mm
    /// of drift: the distance within 2.5 µm (≈ 1 % of a 0.25 mm pad penetration; the
    /// worst is the hoop curvature's variation low on the wall), the normal within
    /// 1.5e-3 rad and the profile foot within 0.3 mm (the out-of-round's strain over the
    /// offset; the foot only places removal on 5 mm cells). For the default (and
    /// fitted) 5 mm orbit plus 1 mm: within 5 µm, 3e-3 rad and 0.4 mm (the fitted cell's
    /// runs read the same force RMSEs within 0.2 % with exact queries).
    #[test]
    fn patch_matches_the_exact_query_within_its_reach() {
        for (reach, max_d, max_n, max_foot) in [(4.2, 2.5e-3, 1.5e-3, 0.3), (6.0, 5e-3, 3e-3, 0.4)]
        {
            let (built, d, n, foot) = patch_errors(reach);
            assert!(built > 4000, "{built}");
            assert!(
                d < max_d && n < max_n && foot < max_foot,
                "reach {reach} mm: {d} {n} {foot}"
            );
        }
    }

    /// Property: the lane-wise query answers every lane as the single query does —
    /// the same clearance verdict (unless the distance is within 1e-9 mm of the band),
    /// distance within 1e-10 mm, closest point and normal within 1e-9 (the profile foot's
    /// Newton tolerance, see `lane_closest_matches_the_single_one`, carried through the
    /// out-of-round map and the waviness at the base point) — on the wall,
    /// the flat, across the flat's edge, near the rim, on the axis, inside the wood and
    /// beyond the band, on several true bowls; and a lane's answer does not depend on
    /// the other lanes' points.
    #[test]
    fn lane_query_matches_the_single_query() {
        let mut rng = SplitMix64::new(99);
        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        let mut compared = 0;
        for seed in [1, 4, 9] {
            let b = bowl(seed);
            let prof = b.profile;
            for _ in 0..3000 {
                let mut pts = [Point3::origin(); QUERY_LANES];
                let mut bands = [0.0; QUERY_LANES];
                for j in 0..QUERY_LANES {
                    let th = rng.uniform(-3.2, 3.2);
                    let (r, z) = match rng.next_f64() {
                        u if u < 0.5 => {
                            let (r0, z0) =
                                prof.wall_point(rng.uniform(0.0, std::f64::consts::FRAC_PI_2));
                            let f = prof.closest(r0, z0);
                            let off = rng.uniform(-8.0, 10.0);
                            (r0 + off * f.normal_r, z0 + off * f.normal_z)
                        }
                        u if u < 0.8 => (rng.uniform(0.0, 60.0), rng.uniform(-6.0, 8.0)),
                        u if u < 0.95 => (rng.uniform(150.0, 230.0), rng.uniform(120.0, 170.0)),
                        _ => (rng.uniform(0.0, 1e-13), rng.uniform(-3.0, 3.0)),
                    };
                    pts[j] = Point3::new(r.max(0.0) * th.cos(), r.max(0.0) * th.sin(), z);
                    bands[j] = rng.uniform(0.5, 9.0);
                }
                let lanes = b.query_or_clearance_lanes(&pts, &bands);
                for j in 0..QUERY_LANES {
                    let single = b.query_or_clearance(&pts[j], bands[j]);
                    match (lanes[j], single) {
                        (Ok(l), Ok(s)) => {
                            worst.0 = worst.0.max((l.signed_distance - s.signed_distance).abs());
                            worst.1 = worst.1.max((l.closest - s.closest).norm());
                            worst.2 = worst.2.max((l.normal - s.normal).norm());
                            assert_eq!(l.segment, s.segment, "{:?}", pts[j]);
                            compared += 1;
                        }
                        (Err(l), Err(s)) => assert!(l > bands[j] && (l - s).abs() < 1e-9),
                        (l, s) => {
                            let d = b.query(&pts[j]).signed_distance;
                            assert!((d - bands[j]).abs() < 1e-9, "{:?}: {l:?} vs {s:?}", pts[j]);
                        }
                    }
                    // The same point in another batch gives the same bits.
                    let mut other = [Point3::new(10.0, 5.0, 1.0); QUERY_LANES];
                    other[QUERY_LANES - 1 - j] = pts[j];
                    let mut ob = [2.0; QUERY_LANES];
                    ob[QUERY_LANES - 1 - j] = bands[j];
                    assert_eq!(
                        b.query_or_clearance_lanes(&other, &ob)[QUERY_LANES - 1 - j],
                        lanes[j]
                    );
                }
            }
        }
        eprintln!("{compared} lanes; worst (distance, closest point, normal) {worst:?}");
        assert!(
            compared > 10_000 && worst.0 < 1e-10 && worst.1 < 1e-9 && worst.2 < 1e-9,
            "{worst:?}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        /// Property: the refined closest point is on the true surface (φ = 0), really is
        /// the closest (vs brute force), and the fast query agrees with it near the surface.
        #[test]
        fn closest_point_on_true_surface(seed in 0u64..1000, t in 0.05f64..1.45, th in -3.1f64..3.1, off in -8.0f64..8.0) {
            let b = bowl(seed);
            let (r0, z0) = b.profile.wall_point(t);
            let f = b.profile.closest(r0, z0);
            let p = Point3::new((r0 + off * f.normal_r) * th.cos(), (r0 + off * f.normal_r) * th.sin(), z0 + off * f.normal_z);
            let c = b.closest_point(&p);
            prop_assert!(b.level(&c.closest).phi.abs() < 1e-8);
            prop_assert!(((p - c.closest).norm() - c.signed_distance.abs()).abs() < 1e-9);
            let bf = brute(&b, &p, &c);
            prop_assert!(c.signed_distance.abs() <= bf + 1e-6, "refined {} brute {bf}", c.signed_distance);
            prop_assert!(bf - c.signed_distance.abs() < 2e-3, "refined {} brute {bf}", c.signed_distance);
            let q = b.query(&p);
            let err = (q.signed_distance - c.signed_distance).abs();
            let d = c.signed_distance.abs();
            prop_assert!(err <= 0.0005 * d + 0.0005 * d * d + 1e-6, "fast {} refined {}", q.signed_distance, c.signed_distance);
            prop_assert!((q.normal - c.normal).norm() < 0.05);
        }
    }
}
