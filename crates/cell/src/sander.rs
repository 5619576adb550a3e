//! Contact of the orbital sander's compliant pad with the bowl (thesis §3.4, §5.1.4).
//!
//! # Model
//!
//! The Ø76 mm pad face is sampled by `N = m·n²` points in `n` equal-width rings, ring `j`
//! holding `m(2j+1)` points at its area-centroid radius (staggered between rings), so
//! every point stands for the same area `a = πR²/N`. Each point is a Winkler element:
//!
//! ```text
//! δ  = −d(x)                          penetration along the surface normal, mm (d: signed distance)
//! k  = (1/k_foam + 1/k_wood(x))⁻¹      series stiffness of foam and wood, N/mm³
//! p  = max(0, k·δ + k_b·(δ − t_f)⁺ + c·δ̇),   c = τ_d·k      pressure, N/mm² (MPa)
//! τ  = −p·(μ(x)·v_t/√(|v_t|² + v_ε²) + β·v_t)                 tangential traction, N/mm²
//! F  = Σ a·(p·n + τ),  M = Σ (x − c) × a·(p·n + τ)            on the tool at the pad centre c
//! ```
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

use crate::bowl::BowlSurface;
use crate::error::{CellError, in_range, non_negative, positive};
use crate::profile::ProfileSegment;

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
}

impl Default for PadModel {
    /// The 3M 3" pad; 5 rings × 3 → 75 sample points (see `sampling_convergence` test:
    /// force within 1 % of a 3456-point reference on the worst case, partial contact of a
    /// tilted pad on the curved wall).
    fn default() -> Self {
        Self {
            radius: 38.0,
            foam_modulus: 0.01,
            foam_thickness: 10.0,
            backing_modulus: 1.0,
            damping_time: 2.5e-4,
            viscous_friction: 5e-5,
            stiction_velocity: 5.0,
            rings: 5,
            points_in_first_ring: 3,
        }
    }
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
        in_range("points in the first ring", p.points_in_first_ring as f64, 1.0, 64.0, "")?;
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
    /// Nominal-profile wall parameter of the contact point (see [`crate::SurfaceSample`]).
    pub wall_parameter: f64,
    /// Nominal-profile foot radius, mm.
    pub foot_radius: f64,
}

impl PadPointState {
    const IDLE: Self = Self {
        surface_point: Point3::new(0.0, 0.0, 0.0),
        pressure: 0.0,
        slide_speed: 0.0,
        preston: 0.0,
        segment: ProfileSegment::Flat,
        wall_parameter: 0.0,
        foot_radius: 0.0,
    };
}

/// The sander's contact evaluator: the model plus preallocated per-point workspace.
#[derive(Clone, Debug, PartialEq)]
pub struct SanderContact {
    model: SanderModel,
    /// Pad-plane sample offsets (x, y) from the pad centre, mm.
    samples: Vec<(f64, f64)>,
    /// Area each sample stands for, mm².
    sample_area: f64,
    points: Vec<PadPointState>,
    wrench: ContactWrench,
}

impl SanderContact {
    /// A contact evaluator for a validated model (allocates its workspace once).
    pub fn new(model: SanderModel) -> Result<Self, CellError> {
        let model = model.validated()?;
        let (samples, sample_area) = pad_samples(&model.pad);
        let points = vec![PadPointState::IDLE; samples.len()];
        Ok(Self {
            model,
            samples,
            sample_area,
            points,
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
    /// docs for the model). Allocation-free; cost ∝ number of sample points.
    pub fn evaluate<S: BowlSurface + ?Sized>(&mut self, bowl: &S, tool: &ToolState) -> &ContactWrench {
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
        let (sp, cp) = phase.sin_cos();
        let e = 0.5 * orbit.orbit_diameter;
        let ecc = Vector3::new(e * cp, e * sp, 0.0);
        let v_orbit = Vector3::new(-e * omega * sp, e * omega * cp, 0.0);
        let spin_rate = orbit.pad_spin_ratio * omega;
        let (ss, cs) = (spin_rate * tool.time).sin_cos();

        let n_total = self.samples.len();
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        let mut normal_sum = Vector3::zeros();
        let mut tangential_sum = Vector3::zeros();
        let (mut in_contact, mut max_pen) = (0usize, 0.0f64);
        let a = self.sample_area;
        let band = 0.0;
        // Quick reject: the whole pad (with orbit) is farther than its own size.
        let reach = pad.radius + e + 1.0;
        let far = bowl
            .query_within(&centre, reach)
            .is_none();
        for (k, &(sx, sy)) in self.samples.iter().enumerate() {
            let state = &mut self.points[k];
            *state = PadPointState::IDLE;
            if far {
                continue;
            }
            let (rx, ry) = (cs * sx - ss * sy, ss * sx + cs * sy);
            let local = Vector3::new(ecc.x + rx, ecc.y + ry, 0.0);
            let v_local = v_orbit + Vector3::new(-spin_rate * ry, spin_rate * rx, 0.0);
            let arm = rm * local;
            let x = centre + arm;
            let Some(s) = bowl.query_within(&x, band) else {
                continue;
            };
            let pen = -s.signed_distance;
            if pen <= 0.0 {
                continue;
            }
            let v = v_c + w_b.cross(&arm) + rm * v_local;
            let n = s.normal;
            let vn = v.dot(&n);
            let wood = bowl.wood_at(&s.closest);
            let k_s = 1.0 / (1.0 / pad.foam_modulus + 1.0 / wood.stiffness);
            let bottom = (pen - pad.foam_thickness).max(0.0);
            let p = (k_s * pen + pad.backing_modulus * bottom - pad.damping_time * k_s * vn).max(0.0);
            if p <= 0.0 {
                continue;
            }
            let vt = v - n * vn;
            let speed = vt.norm();
            let mu = wood.friction / (speed * speed + pad.stiction_velocity * pad.stiction_velocity).sqrt()
                + pad.viscous_friction;
            let f_n = n * (p * a);
            let f_t = vt * (-p * a * mu);
            let f = f_n + f_t;
            force += f;
            moment += arm.cross(&f);
            normal_sum += f_n;
            tangential_sum += f_t;
            in_contact += 1;
            max_pen = max_pen.max(pen);
            *state = PadPointState {
                surface_point: s.closest,
                pressure: p,
                slide_speed: speed,
                preston: wood.preston,
                segment: s.segment,
                wall_parameter: s.wall_parameter,
                foot_radius: s.foot_radius,
            };
        }
        self.wrench = ContactWrench {
            force: wb.transform_vector(&force),
            moment: wb.transform_vector(&moment),
            normal_force: normal_sum.norm(),
            tangential_force: tangential_sum.norm(),
            contact_area: in_contact as f64 * a,
            contact_fraction: in_contact as f64 / n_total as f64,
            max_penetration: max_pen,
        };
        &self.wrench
    }
}

/// Equal-area pad samples: `n` equal-width rings, ring j with m(2j+1) points at its
/// area-centroid radius `(2/3)(r₁³ − r₀³)/(r₁² − r₀²)`, alternate rings rotated by half
/// a pitch. Returns the (x, y) offsets and the area per point.
fn pad_samples(pad: &PadModel) -> (Vec<(f64, f64)>, f64) {
    let (n, m) = (pad.rings, pad.points_in_first_ring);
    let width = pad.radius / n as f64;
    let mut pts = Vec::with_capacity(m * n * n);
    for j in 0..n {
        let (r0, r1) = (j as f64 * width, (j + 1) as f64 * width);
        let rc = 2.0 / 3.0 * (r1.powi(3) - r0.powi(3)) / (r1 * r1 - r0 * r0);
        let count = m * (2 * j + 1);
        let pitch = std::f64::consts::TAU / count as f64;
        let offset = if j % 2 == 1 { 0.5 * pitch } else { 0.0 };
        for i in 0..count {
            let a = offset + pitch * i as f64;
            pts.push((rc * a.cos(), rc * a.sin()));
        }
    }
    let area = std::f64::consts::PI * pad.radius * pad.radius / pts.len() as f64;
    (pts, area)
}
