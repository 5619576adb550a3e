//! The JR3 force-torque sensor (thesis §3.2, Appendix A) between flange and tool: what
//! it measures and how its reading reaches the controller, a model ([`Jr3Model`],
//! constant during a run) and its state ([`Jr3State`], one per run).
//!
//! # What it measures
//!
//! The sensor reports the wrench it applies to the tool (sensor frame, moments about
//! its origin). For a tool of mass `m`, centre of mass `c` and inertia `I_c` (about the
//! COM) moving with the sensor, with the wood applying `(F_e, M_e)` to the tool,
//! Newton–Euler gives (world frame, g = (0, 0, −9.81) m/s², accelerations converted
//! from mm/s²):
//!
//! ```text
//! F_s = m·(a_c − g) − F_e
//! M_s = I_c·α + ω × I_c·ω + c × m·(a_c − g) − M_e        (about the sensor origin)
//! a_c = a_o + α × c + ω × (ω × c)
//! ```
//!
//! so at rest and out of contact `F_s = −m·g` (it holds the tool up), and after gravity
//! compensation the reading is the force the tool applies to the workpiece (DESIGN §3):
//! pressing down gives negative F_z. The reading changes as the wrist turns because
//! `g` rotates in the sensor frame (the thesis's initial offsets).
//!
//! # Signal chain, per sample of period `h`
//!
//! 1. **Mechanics**: the true wrench above ([`Jr3Model::true_wrench`]).
//! 2. **Noise**: white, Gaussian, seeded; `σ` is given per 8 kHz sample (the JR3 DSP
//!    rate) and scaled by `√(1/(8000·h))`, so the noise power per hertz, and the
//!    filtered noise, do not depend on `h`.
//! 3. **Low-pass**: the JR3's filter choice ([`Jr3Filter`]) as its continuous
//!    Butterworth prototype, discretised exactly for an input held over each sample, so
//!    the response does not depend on `h` either (the step-halving test relies on it).
//! 4. **Resolution**: 16-bit counts per axis over the sensor's range (LSB = range/32767:
//!    3.1 mN on x and y, 6.1 mN on z, 0.31 N·mm on the moments); beyond the range the
//!    counts saturate and the sample counts as an overload.
//! 5. **Raw channels**: the bridge voltages the calibration of `hw` turns back into
//!    newtons, `c = C⁻¹ (g ∘ w + o)` ([`hw::ForceCalibration::channels`], Table 3.1 and
//!    Eq. 3.2–3.4; the project's one copy of the matrix), so the controller must apply
//!    the calibration exactly as on the rig. Moments are N·mm here (hw converts to the
//!    matrix's N·m).
//!
//! The sensor is taken as rigid: its 5.3·10⁶ N/m stiffness in series with the pad's
//! ≈ 4.5·10⁴ N/m changes the contact compliance by 0.9 %, and its own mode with the tool
//! (≈ 370 Hz) lies above the filter cut-offs of interest.

mod filter;

use hw::{ForceCalibration, RawWrench};
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3, Vector6};

use crate::error::{CellError, in_range, non_negative, positive};
use crate::rng::SplitMix64;
use filter::{LowPassModel, LowPassState};

/// Standard gravity vector, world frame, mm/s².
pub const GRAVITY_MM_S2: Vector3<f64> = Vector3::new(0.0, 0.0, -9810.0);

/// The JR3 DSP's sample rate, Hz: the rate at which [`Jr3Spec`]'s noise is specified.
pub const JR3_SAMPLE_RATE_HZ: f64 = 8000.0;

/// Largest count magnitude of the sensor's 16-bit output.
pub const FULL_SCALE_COUNTS: f64 = 32767.0;

pub use arm::wrench::Wrench;

/// The JR3's internal low-pass filter choices (cut-off frequencies of its DSP filters,
/// each a quarter of the previous), modelled as second-order Butterworth sections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Jr3Filter {
    /// No filtering.
    Unfiltered,
    /// 500 Hz.
    Hz500,
    /// 125 Hz.
    Hz125,
    /// 31.25 Hz.
    Hz31,
    /// 7.813 Hz.
    Hz7_8,
    /// 1.953 Hz.
    Hz1_95,
    /// 0.4883 Hz.
    Hz0_49,
}

impl Jr3Filter {
    /// Cut-off frequency, Hz (`None` when unfiltered).
    pub fn cutoff_hz(self) -> Option<f64> {
        match self {
            Self::Unfiltered => None,
            Self::Hz500 => Some(500.0),
            Self::Hz125 => Some(125.0),
            Self::Hz31 => Some(31.25),
            Self::Hz7_8 => Some(7.8125),
            Self::Hz1_95 => Some(1.953_125),
            Self::Hz0_49 => Some(0.488_281_25),
        }
    }
}

/// The sensor's specification (Appendix A) and simulation choices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jr3Spec {
    /// Force ranges (x, y, z), N (Appendix A: 100, 100, 200).
    pub force_range: Vector3<f64>,
    /// Moment ranges, N·mm (not in Appendix A; 10 N·m assumed, the JR3 67M25's class).
    pub moment_range: Vector3<f64>,
    /// Stiffness, N/mm (Appendix A: 5.3·10⁶ N/m), for the plant's compliance.
    pub stiffness: f64,
    /// Standard deviation of the force noise per axis and 8 kHz sample, N (before
    /// filtering).
    pub force_noise: f64,
    /// Standard deviation of the moment noise per axis and 8 kHz sample, N·mm.
    pub moment_noise: f64,
    /// Internal filter.
    pub filter: Jr3Filter,
}

impl Default for Jr3Spec {
    /// Noise 0.05 N / 2.5 N·mm r.m.s. per unfiltered 8 kHz sample (≈ 0.05 % of range,
    /// inside the stated ±0.25 % accuracy), filter 125 Hz (passes the 133 Hz orbit's effect attenuated,
    /// as a force controller at 500 Hz would need).
    fn default() -> Self {
        Self {
            force_range: Vector3::new(100.0, 100.0, 200.0),
            moment_range: Vector3::new(10_000.0, 10_000.0, 10_000.0),
            stiffness: 5300.0,
            force_noise: 0.05,
            moment_noise: 2.5,
            filter: Jr3Filter::Hz125,
        }
    }
}

/// Mass properties of the tool below the sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, sensor frame, mm.
    pub com: Vector3<f64>,
    /// Inertia about the COM, sensor frame, kg·mm².
    pub inertia: Matrix3<f64>,
}

impl ToolInertia {
    /// The 3M 3" pneumatic sander on its aluminium adapter plate: ≈ 0.9 kg, COM 60 mm out
    /// along the tool axis (sensor z), inertia of a Ø80 × 100 mm cylinder.
    pub fn thesis_sander() -> Self {
        let (m, r, h) = (0.9, 40.0, 100.0);
        let ixx = m * (3.0 * r * r + h * h) / 12.0;
        Self {
            mass: m,
            com: Vector3::new(0.0, 0.0, 60.0),
            inertia: Matrix3::from_diagonal(&Vector3::new(ixx, ixx, 0.5 * m * r * r)),
        }
    }

    /// Checks mass ≥ 0 kg, finite COM and a symmetric inertia.
    pub fn validated(self) -> Result<Self, CellError> {
        non_negative("tool mass (kg)", self.mass, "kg")?;
        for c in self.com.iter() {
            in_range("tool centre of mass (mm)", *c, -5000.0, 5000.0, "mm")?;
        }
        if (self.inertia - self.inertia.transpose()).amax() > 1e-9
            || self.inertia.iter().any(|v| !v.is_finite())
        {
            return Err(CellError::BadData(
                "tool inertia must be finite and symmetric".into(),
            ));
        }
        Ok(self)
    }
}

/// The motion of the sensor and the contact load at one sample (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorInput {
    /// Orientation of the sensor frame in the world.
    pub orientation: UnitQuaternion<f64>,
    /// Position of the sensor origin, world, mm.
    pub position: Point3<f64>,
    /// Acceleration of the sensor origin, world, mm/s².
    pub acceleration: Vector3<f64>,
    /// Angular velocity, world, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration, world, rad/s².
    pub angular_acceleration: Vector3<f64>,
    /// Contact force the wood applies to the tool, world, N.
    pub contact_force: Vector3<f64>,
    /// Contact moment about `contact_point`, world, N·mm.
    pub contact_moment: Vector3<f64>,
    /// Reference point of the contact moment, world, mm.
    pub contact_point: Point3<f64>,
}

impl SensorInput {
    /// A sensor at rest with orientation `q` and no contact.
    pub fn static_pose(q: UnitQuaternion<f64>) -> Self {
        Self {
            orientation: q,
            position: Point3::origin(),
            acceleration: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
            contact_force: Vector3::zeros(),
            contact_moment: Vector3::zeros(),
            contact_point: Point3::origin(),
        }
    }
}

/// The sensor model: specification, tool below the gauge, calibration, the filter for
/// the sample period, and the per-sample noise and count size (constant during a run).
#[derive(Clone, Debug, PartialEq)]
pub struct Jr3Model {
    spec: Jr3Spec,
    tool: ToolInertia,
    calibration: ForceCalibration,
    sample_period: f64,
    filter: LowPassModel,
    /// Per-sample noise standard deviation per axis, N and N·mm.
    noise: [f64; 6],
    /// One count per axis, N and N·mm.
    lsb: [f64; 6],
    range: [f64; 6],
}

impl Jr3Model {
    /// A sensor sampled every `sample_period` seconds (1 µs to 1 s) with the tool `tool`
    /// below the gauge and its channels through `calibration`. Checks the noise
    /// (≥ 0), stiffness and ranges (> 0) and the tool.
    pub fn new(
        spec: Jr3Spec,
        tool: ToolInertia,
        calibration: ForceCalibration,
        sample_period: f64,
    ) -> Result<Self, CellError> {
        in_range("sensor sample period (s)", sample_period, 1e-6, 1.0, "s")?;
        non_negative("force noise (N)", spec.force_noise, "N")?;
        non_negative("moment noise (N·mm)", spec.moment_noise, "N·mm")?;
        positive("sensor stiffness (N/mm)", spec.stiffness, "N/mm")?;
        for r in spec.force_range.iter().chain(spec.moment_range.iter()) {
            positive("sensor range", *r, "N or N·mm")?;
        }
        let scale = (1.0 / (JR3_SAMPLE_RATE_HZ * sample_period)).sqrt();
        let range = [
            spec.force_range.x,
            spec.force_range.y,
            spec.force_range.z,
            spec.moment_range.x,
            spec.moment_range.y,
            spec.moment_range.z,
        ];
        Ok(Self {
            filter: LowPassModel::new(spec.filter.cutoff_hz(), sample_period),
            noise: std::array::from_fn(|i| {
                scale
                    * if i < 3 {
                        spec.force_noise
                    } else {
                        spec.moment_noise
                    }
            }),
            lsb: range.map(|r| r / FULL_SCALE_COUNTS),
            range,
            spec,
            tool: tool.validated()?,
            calibration,
            sample_period,
        })
    }

    /// The specification (ranges in N and N·mm, noise, filter).
    pub fn spec(&self) -> &Jr3Spec {
        &self.spec
    }

    /// The calibration the raw channels go through.
    pub fn calibration(&self) -> &ForceCalibration {
        &self.calibration
    }

    /// The tool's mass properties.
    pub fn tool(&self) -> &ToolInertia {
        &self.tool
    }

    /// Sample period, s.
    pub fn sample_period(&self) -> f64 {
        self.sample_period
    }

    /// Measuring range, N and N·mm.
    pub fn range(&self) -> Wrench {
        Wrench::from_vector(&Vector6::from(self.range))
    }

    /// One count on each axis, N and N·mm: the sensor's resolution.
    pub fn resolution(&self) -> Wrench {
        Wrench::from_vector(&Vector6::from(self.lsb))
    }

    /// The true (noise-free, unfiltered) wrench the sensor applies to the tool, sensor
    /// frame, moments about the sensor origin (see the module docs).
    pub fn true_wrench(&self, u: &SensorInput) -> Wrench {
        let t = &self.tool;
        let rot = u.orientation;
        let c = rot * t.com;
        let w = u.angular_velocity;
        let al = u.angular_acceleration;
        let a_c = u.acceleration + al.cross(&c) + w.cross(&w.cross(&c));
        let inert = (a_c - GRAVITY_MM_S2) * (t.mass * 1e-3); // N
        let i_w = rot.to_rotation_matrix().matrix()
            * t.inertia
            * rot.to_rotation_matrix().matrix().transpose();
        let m_e = u.contact_moment + (u.contact_point - u.position).cross(&u.contact_force);
        let f_s = inert - u.contact_force;
        let m_s = (i_w * al + w.cross(&(i_w * w))) * 1e-3 + c.cross(&inert) - m_e;
        Wrench {
            force: rot.inverse_transform_vector(&f_s),
            moment: rot.inverse_transform_vector(&m_s),
        }
    }
}

/// The sensor's state: noise generator, filter, last output, overload count.
#[derive(Clone, Debug)]
pub struct Jr3State {
    rng: SplitMix64,
    filter: LowPassState,
    primed: bool,
    /// The latest sample.
    pub last: RawWrench,
    /// Samples in which a component exceeded the range (counts saturated).
    pub overloads: u64,
}

impl Jr3State {
    /// A sensor state whose noise is drawn from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            filter: LowPassState::default(),
            primed: false,
            last: RawWrench {
                time_s: 0.0,
                channels: [0.0; 6],
            },
            overloads: 0,
        }
    }

    /// One sample at `time_s` (s) of the sensor moving and loaded as `input` says
    /// (module docs, steps 1–5); stores and returns the raw channels. Allocation-free.
    pub fn sample(&mut self, m: &Jr3Model, input: &SensorInput, time_s: f64) -> RawWrench {
        let w = m.true_wrench(input).to_vector();
        let mut x = [0.0; 6];
        // Both deviates of each Box–Muller pair: half the logarithms and cosines.
        for i in (0..6).step_by(2) {
            let (a, b) = self.rng.normal_pair();
            x[i] = w[i] + m.noise[i] * a;
            x[i + 1] = w[i + 1] + m.noise[i + 1] * b;
        }
        if !self.primed {
            // The JR3's filters have settled on the load before the run starts.
            self.filter = LowPassState::settled(&w.into());
            self.primed = true;
        }
        let y = self.filter.step(&m.filter, &x);
        let mut q = [0.0; 6];
        let mut over = false;
        for i in 0..6 {
            // Beyond 2⁵¹ counts the rounding is inexact, but those clip to full scale.
            let counts = arm::math::round_to_nearest(y[i] / m.lsb[i]);
            let clipped = counts.clamp(-FULL_SCALE_COUNTS, FULL_SCALE_COUNTS);
            over |= clipped != counts;
            q[i] = clipped * m.lsb[i];
        }
        if over {
            self.overloads += 1;
        }
        self.last = RawWrench {
            time_s,
            channels: m
                .calibration
                .channels(&Wrench::from_vector(&Vector6::from(q))),
        };
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A massless tool, so the true wrench is exactly minus the contact's.
    const NO_TOOL: ToolInertia = ToolInertia {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    fn model(spec: Jr3Spec, tool: ToolInertia, h: f64) -> Jr3Model {
        Jr3Model::new(spec, tool, ForceCalibration::thesis_jr3(), h).unwrap()
    }

    /// A noiseless, unfiltered sensor with no tool below it, sampled at 1 kHz.
    fn ideal() -> Jr3Model {
        let spec = Jr3Spec {
            force_noise: 0.0,
            moment_noise: 0.0,
            filter: Jr3Filter::Unfiltered,
            ..Jr3Spec::default()
        };
        model(spec, NO_TOOL, 1e-3)
    }

    /// One sample converted back through the calibration, N and N·mm.
    fn read(m: &Jr3Model, s: &mut Jr3State, u: &SensorInput) -> Wrench {
        let raw = s.sample(m, u, 0.0);
        m.calibration().wrench(&raw.channels)
    }

    /// A sensor at rest loaded by the contact wrench `w` applied to the tool: with no
    /// tool mass it measures `−w`.
    fn loaded_by(w: &Wrench) -> SensorInput {
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        u.contact_force = -w.force;
        u.contact_moment = -w.moment;
        u
    }

    proptest! {
        /// Property: newtons → counts → raw channels → newtons returns the wrench within
        /// half a count per axis (the calibration chain's round trip through hw's
        /// calibration and the 16-bit output).
        #[test]
        fn calibration_chain_round_trip(
            fx in -100.0f64..100.0, fy in -100.0f64..100.0, fz in -200.0f64..200.0,
            mx in -10_000.0f64..10_000.0, my in -10_000.0f64..10_000.0, mz in -10_000.0f64..10_000.0,
        ) {
            let m = ideal();
            let w = Wrench { force: Vector3::new(fx, fy, fz), moment: Vector3::new(mx, my, mz) };
            let mut s = Jr3State::new(1);
            let back = read(&m, &mut s, &loaded_by(&w));
            prop_assert_eq!(s.overloads, 0);
            let half = m.resolution().to_vector() * 0.5;
            let err = back.to_vector() - w.to_vector();
            for i in 0..6 {
                prop_assert!(err[i].abs() <= half[i] * (1.0 + 1e-6) + 1e-9, "axis {}: {:?}", i, err);
            }
        }
    }

    /// Property: one count is a few millinewtons (16 bits over the range); a load past
    /// the range saturates and counts as an overload; the thesis's Fz gain (Eq. 3.2)
    /// holds on the channels the chain produces.
    #[test]
    fn resolution_range_and_gain() {
        let m = ideal();
        let res = m.resolution();
        assert!(res.force.x < 0.004 && res.force.z < 0.007, "{res:?}");
        let mut s = Jr3State::new(1);
        let full = Wrench {
            force: Vector3::new(100.0, 100.0, 200.0),
            moment: Vector3::new(1e4, 1e4, 1e4),
        };
        read(&m, &mut s, &loaded_by(&full));
        assert_eq!(s.overloads, 0);
        let over = Wrench {
            force: Vector3::new(0.0, 0.0, 600.0),
            moment: Vector3::zeros(),
        };
        let back = read(&m, &mut s, &loaded_by(&over));
        assert_eq!(s.overloads, 1);
        assert!((back.force.z - 200.0).abs() < 0.01, "{:?}", back.force);
        // 9.81 N applied records 0.432·9.81 + 0.038 on the matrix's output.
        let one_kg = Wrench {
            force: Vector3::new(0.0, 0.0, 9.81),
            moment: Vector3::zeros(),
        };
        let raw = Jr3State::new(1).sample(&m, &loaded_by(&one_kg), 0.0);
        let rec = m.calibration().matrix() * Vector6::from(raw.channels);
        assert!((rec[2] - (0.432 * 9.81 + 0.038)).abs() < 2e-3, "{}", rec[2]);
        assert!(Jr3Model::new(*m.spec(), NO_TOOL, ForceCalibration::thesis_jr3(), 0.0).is_err());
    }

    /// Property: the reading of a resting tool is its weight, and it changes with the
    /// wrist orientation (the thesis's initial offsets).
    #[test]
    fn reading_follows_wrist_orientation() {
        let tool = ToolInertia::thesis_sander();
        let spec = Jr3Spec {
            force_noise: 0.0,
            moment_noise: 0.0,
            ..Jr3Spec::default()
        };
        let m = model(spec, tool, 1e-3);
        let u = SensorInput::static_pose(UnitQuaternion::identity());
        let up = read(&m, &mut Jr3State::new(1), &u);
        assert!((up.force.z - 0.9 * 9.81).abs() < 0.02, "{:?}", up.force);
        let q = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let side = read(&m, &mut Jr3State::new(1), &SensorInput::static_pose(q));
        assert!(
            side.force.z.abs() < 0.02 && (side.force.norm() - 0.9 * 9.81).abs() < 0.02,
            "{:?}",
            side.force
        );
        // The COM 60 mm out gives a moment m·g·60 N·mm when the tool is horizontal.
        assert!(
            (side.moment.norm() - 0.9 * 9.81 * 60.0).abs() < 20.0,
            "{:?}",
            side.moment
        );
    }

    /// Property: a contact force shows up with the sign of DESIGN §3; the noise has its
    /// specified σ per 8 kHz sample, and the same filtered spread at any sample period;
    /// the internal filter smooths it.
    #[test]
    fn contact_noise_and_filter() {
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        u.contact_force = Vector3::new(0.0, 0.0, 10.0); // wood pushes the tool up
        let spread = |filter, h: f64| {
            let spec = Jr3Spec {
                filter,
                ..Jr3Spec::default()
            };
            let m = model(spec, NO_TOOL, h);
            let mut s = Jr3State::new(9);
            let xs: Vec<f64> = (0..8000).map(|_| read(&m, &mut s, &u).force.z).collect();
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
            (mean, var.sqrt())
        };
        let (m0, s0) = spread(Jr3Filter::Unfiltered, 1.0 / JR3_SAMPLE_RATE_HZ);
        let (m1, s1) = spread(Jr3Filter::Hz31, 1.0 / JR3_SAMPLE_RATE_HZ);
        let (m2, s2) = spread(Jr3Filter::Hz31, 5e-4);
        for m in [m0, m1, m2] {
            assert!((m + 10.0).abs() < 0.01, "{m}");
        }
        assert!((s0 - 0.05).abs() < 0.005, "{s0}");
        assert!(s1 < 0.3 * s0, "{s1} vs {s0}");
        assert!((s2 - s1).abs() < 0.25 * s1, "{s2} vs {s1}");
    }

    /// Property: the tool's inertia loads the sensor: accelerating the wrist upward by
    /// a adds m·a, and spinning it about an axis off the COM adds the centripetal force.
    #[test]
    fn inertia_loads_the_sensor() {
        let tool = ToolInertia::thesis_sander();
        let m = model(Jr3Spec::default(), tool, 1e-3);
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        let rest = m.true_wrench(&u);
        u.acceleration = Vector3::new(0.0, 0.0, 2000.0); // 2 m/s² up
        let up = m.true_wrench(&u);
        assert!((up.force.z - rest.force.z - 0.9 * 2.0).abs() < 1e-9);
        // Spin about sensor x at 3 rad/s: COM 60 mm out feels ω²·r towards the axis.
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        u.angular_velocity = Vector3::new(3.0, 0.0, 0.0);
        let spin = m.true_wrench(&u);
        assert!((spin.force.z - rest.force.z + 0.9 * 9.0 * 60.0e-3).abs() < 1e-9);
    }
}
