//! The JR3 force-torque sensor (thesis §3.2, Appendix A) as the controller sees it:
//! raw channel values that only become newtons through the calibration chain.
//!
//! # What it measures
//!
//! The sensor sits between the flange and the tool. It reports the wrench it applies
//! to the tool (sensor frame, moments about its origin). For a tool of mass `m`, centre
//! of mass `c` and inertia `I_c` (about the COM) moving with the sensor, with the wood
//! applying `(F_e, M_e)` to the tool, Newton–Euler gives (world frame, g = (0, 0, −9.81)
//! m/s², accelerations converted from mm/s²):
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
//! # Signal chain (per sample)
//!
//! `true wrench + noise (seeded Gaussian) → internal low-pass (JR3 filter choice) →
//! channel voltages c = C⁻¹·(g ∘ F + o) → 16-bit ADC over ±10 V (the NI USB-6210 / Q8
//! inputs) → raw counts`, where `C` (Table 3.1), `g` and `o` (Eq. 3.2–3.4) are the one
//! calibration of the project, [`hw::ForceCalibration`] (this crate keeps no copy of
//! the matrix). [`CalibrationChain::raw_to_newtons`] inverts the chain:
//! `c = counts·10 V/32768`, `F = (C·c − o) ⊘ g`. The ±10 V inputs span the sensor's
//! range: 200 N on z records ≈ 86 N ≈ 8.6 V, 100 N on x/y ≈ 4.5 V, 10 N·m ≈ 1 V.
//! Moments are N·mm in the API (hw converts to the matrix's N·m).

use hw::ForceCalibration;
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3, Vector6};

use crate::error::{CellError, in_range, non_negative, positive};
use crate::rng::SplitMix64;

/// Standard gravity vector, world frame, mm/s².
pub const GRAVITY_MM_S2: Vector3<f64> = Vector3::new(0.0, 0.0, -9810.0);

pub use arm::wrench::Wrench;

/// Raw channel values of one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RawReading {
    /// ADC counts of channels C1…C6, in [−32768, 32767].
    pub counts: [i32; 6],
    /// True when a channel saturated or the load exceeded the sensor's range.
    pub overload: bool,
}

/// The sensor's output stage: the calibration ([`hw::ForceCalibration`]: matrix, gains,
/// offsets) and the ADC: newtons ⇄ raw counts.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationChain {
    calibration: ForceCalibration,
    full_scale_volts: f64,
}

const COUNTS_HALF: f64 = 32768.0;

impl CalibrationChain {
    /// The thesis's chain: [`ForceCalibration::thesis_jr3`] (Table 3.1, Eq. 3.2–3.4),
    /// 16-bit ADC over ±10 V.
    pub fn thesis() -> Self {
        Self {
            calibration: ForceCalibration::thesis_jr3(),
            full_scale_volts: 10.0,
        }
    }

    /// A chain from a calibration (validated by [`ForceCalibration::new`]) and the ADC's
    /// full-scale voltage (> 0 V).
    pub fn new(calibration: ForceCalibration, full_scale_volts: f64) -> Result<Self, CellError> {
        positive("ADC full scale (V)", full_scale_volts, "V")?;
        Ok(Self {
            calibration,
            full_scale_volts,
        })
    }

    /// The calibration the channels go through.
    pub fn calibration(&self) -> &ForceCalibration {
        &self.calibration
    }

    /// Volts per ADC count.
    pub fn volts_per_count(&self) -> f64 {
        self.full_scale_volts / COUNTS_HALF
    }

    /// Raw counts for a wrench (sensor frame, N, N·mm): the channel voltages
    /// [`ForceCalibration::channels`] quantised by the 16-bit ADC (round to nearest,
    /// saturating at −32768/32767, which sets `overload`).
    pub fn newtons_to_raw(&self, w: &Wrench) -> RawReading {
        let c = self.calibration.channels(w);
        let mut out = RawReading::default();
        for (i, volts) in c.iter().enumerate() {
            let x = (volts / self.volts_per_count()).round();
            let q = if x.is_nan() {
                0.0
            } else {
                x.clamp(-COUNTS_HALF, COUNTS_HALF - 1.0)
            };
            out.overload |= q != x;
            out.counts[i] = q as i32;
        }
        out
    }

    /// The wrench (sensor frame, N, N·mm) a raw reading stands for:
    /// [`ForceCalibration::wrench`] of the counts' voltages.
    pub fn raw_to_newtons(&self, raw: &RawReading) -> Wrench {
        let c: [f64; 6] = std::array::from_fn(|i| raw.counts[i] as f64 * self.volts_per_count());
        self.calibration.wrench(&c)
    }

    /// The resolution of each axis: the change one count on its own channel makes, N
    /// (N·mm for moments).
    pub fn resolution(&self) -> Vector6<f64> {
        let zero = self.calibration.wrench(&[0.0; 6]).to_vector();
        Vector6::from_fn(|i, _| {
            let mut c = [0.0; 6];
            c[i] = self.volts_per_count();
            (self.calibration.wrench(&c).to_vector()[i] - zero[i]).abs()
        })
    }
}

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
    /// Standard deviation of the force noise per axis, N (before filtering).
    pub force_noise: f64,
    /// Standard deviation of the moment noise per axis, N·mm.
    pub moment_noise: f64,
    /// Internal filter.
    pub filter: Jr3Filter,
}

impl Default for Jr3Spec {
    /// Noise 0.05 N / 2.5 N·mm r.m.s. unfiltered (≈ 0.05 % of range, inside the stated
    /// ±0.25 % accuracy), filter 125 Hz (passes the 133 Hz orbit's effect attenuated,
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

/// Second-order low-pass section (bilinear transform with pre-warping), direct form II
/// transposed, six channels.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LowPass {
    b: [f64; 3],
    a: [f64; 2],
    z: [[f64; 2]; 6],
    primed: bool,
}

impl LowPass {
    fn new(cutoff: Option<f64>, dt: f64) -> Self {
        let mut f = Self {
            b: [1.0, 0.0, 0.0],
            a: [0.0, 0.0],
            z: [[0.0; 2]; 6],
            primed: false,
        };
        if let Some(fc) = cutoff {
            // Above ~0.45 of the sample rate the filter is transparent at this rate.
            if fc < 0.45 / dt {
                let k = (std::f64::consts::PI * fc * dt).tan();
                let q = std::f64::consts::FRAC_1_SQRT_2;
                let norm = 1.0 / (1.0 + k / q + k * k);
                let b0 = k * k * norm;
                f.b = [b0, 2.0 * b0, b0];
                f.a = [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm];
            }
        }
        f
    }

    /// Filters one six-channel sample; the first sample initialises the state to steady
    /// state (as the JR3's filters settle before a run starts).
    fn step(&mut self, x: &Vector6<f64>) -> Vector6<f64> {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        if !self.primed {
            for i in 0..6 {
                // Steady state for a constant input x: y = x.
                self.z[i][1] = (b2 - a2) * x[i];
                self.z[i][0] = (b1 - a1) * x[i] + self.z[i][1];
            }
            self.primed = true;
        }
        Vector6::from_fn(|i, _| {
            let y = b0 * x[i] + self.z[i][0];
            self.z[i][0] = b1 * x[i] - a1 * y + self.z[i][1];
            self.z[i][1] = b2 * x[i] - a2 * y;
            y
        })
    }
}

/// The simulated JR3: tool, signal chain, noise and filter state.
#[derive(Clone, Debug, PartialEq)]
pub struct Jr3Sensor {
    spec: Jr3Spec,
    chain: CalibrationChain,
    tool: ToolInertia,
    rng: SplitMix64,
    filter: LowPass,
    sample_period: f64,
}

impl Jr3Sensor {
    /// A sensor sampled every `sample_period` seconds (the filter is designed for it),
    /// with noise drawn from `seed`.
    pub fn new(
        spec: Jr3Spec,
        chain: CalibrationChain,
        tool: ToolInertia,
        sample_period: f64,
        seed: u64,
    ) -> Result<Self, CellError> {
        in_range("sensor sample period (s)", sample_period, 1e-6, 1.0, "s")?;
        non_negative("force noise (N)", spec.force_noise, "N")?;
        non_negative("moment noise (N·mm)", spec.moment_noise, "N·mm")?;
        positive("sensor stiffness (N/mm)", spec.stiffness, "N/mm")?;
        for r in spec.force_range.iter().chain(spec.moment_range.iter()) {
            positive("sensor range", *r, "N or N·mm")?;
        }
        Ok(Self {
            filter: LowPass::new(spec.filter.cutoff_hz(), sample_period),
            spec,
            chain,
            tool: tool.validated()?,
            rng: SplitMix64::new(seed),
            sample_period,
        })
    }

    /// The specification.
    pub fn spec(&self) -> &Jr3Spec {
        &self.spec
    }

    /// The calibration chain the raw values must go through.
    pub fn chain(&self) -> &CalibrationChain {
        &self.chain
    }

    /// The tool's mass properties.
    pub fn tool(&self) -> &ToolInertia {
        &self.tool
    }

    /// Sample period, s.
    pub fn sample_period(&self) -> f64 {
        self.sample_period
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

    /// One sample: true wrench + noise → filter → calibration chain → ADC counts.
    /// Allocation-free. `overload` is set when the load exceeds the sensor's range.
    pub fn sample(&mut self, u: &SensorInput) -> RawReading {
        let w = self.true_wrench(u);
        let over = (0..3).any(|i| {
            w.force[i].abs() > self.spec.force_range[i]
                || w.moment[i].abs() > self.spec.moment_range[i]
        });
        let mut v = w.to_vector();
        for i in 0..3 {
            let (a, b) = self.rng.normal_pair();
            v[i] += self.spec.force_noise * a;
            v[i + 3] += self.spec.moment_noise * b;
        }
        let filtered = Wrench::from_vector(&self.filter.step(&v));
        let mut raw = self.chain.newtons_to_raw(&filtered);
        raw.overload |= over;
        raw
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Property: newtons → raw → newtons returns the wrench within one count's
        /// resolution (calibration chain round trip through hw's calibration and the ADC).
        #[test]
        fn calibration_chain_round_trip(
            fx in -100.0f64..100.0, fy in -100.0f64..100.0, fz in -200.0f64..200.0,
            mx in -10_000.0f64..10_000.0, my in -10_000.0f64..10_000.0, mz in -10_000.0f64..10_000.0,
        ) {
            let chain = CalibrationChain::thesis();
            let w = Wrench { force: Vector3::new(fx, fy, fz), moment: Vector3::new(mx, my, mz) };
            let raw = chain.newtons_to_raw(&w);
            prop_assert!(!raw.overload);
            let back = chain.raw_to_newtons(&raw);
            // Half a count on every channel, through C and the gains: ≈ 0.01 N, ≈ 2 N·mm.
            let tol_f = 0.02;
            let tol_m = 20.0;
            prop_assert!((back.force - w.force).amax() < tol_f, "{:?} vs {:?}", back.force, w.force);
            prop_assert!((back.moment - w.moment).amax() < tol_m);
        }
    }

    /// Property: one count is a few millinewtons (16-bit over ±10 V), and the sensor's
    /// range fits the ADC without saturating.
    #[test]
    fn resolution_and_range() {
        let chain = CalibrationChain::thesis();
        let res = chain.resolution();
        assert!(res[0] < 0.01 && res[2] < 0.01, "{res:?}");
        let full = Wrench {
            force: Vector3::new(100.0, 100.0, 200.0),
            moment: Vector3::new(1e4, 1e4, 1e4),
        };
        assert!(!chain.newtons_to_raw(&full).overload);
        let over = Wrench {
            force: Vector3::new(0.0, 0.0, 600.0),
            moment: Vector3::zeros(),
        };
        assert!(chain.newtons_to_raw(&over).overload);
        // The thesis's Fz gain (Eq. 3.2): 9.81 N applied records 0.432·9.81 + 0.038 on
        // the matrix's output, from the voltages the chain puts on the channels.
        let one_kg = Wrench {
            force: Vector3::new(0.0, 0.0, 9.81),
            moment: Vector3::zeros(),
        };
        let volts = Vector6::from(chain.calibration().channels(&one_kg));
        let rec = chain.calibration().matrix() * volts;
        assert!((rec[2] - (0.432 * 9.81 + 0.038)).abs() < 1e-9);
        assert!(CalibrationChain::new(ForceCalibration::thesis_jr3(), 0.0).is_err());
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
        let mut s = Jr3Sensor::new(spec, CalibrationChain::thesis(), tool, 1e-3, 1).unwrap();
        let raw = s.sample(&SensorInput::static_pose(UnitQuaternion::identity()));
        let up = s.chain().raw_to_newtons(&raw);
        assert!((up.force.z - 0.9 * 9.81).abs() < 0.02, "{:?}", up.force);
        let mut s = Jr3Sensor::new(spec, CalibrationChain::thesis(), tool, 1e-3, 1).unwrap();
        let q = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let raw = s.sample(&SensorInput::static_pose(q));
        let side = s.chain().raw_to_newtons(&raw);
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

    /// Property: a contact force shows up with the sign of DESIGN §3 after removing the
    /// weight, and the internal filter smooths the noise.
    #[test]
    fn contact_and_filter() {
        let tool = ToolInertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        };
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        u.contact_force = Vector3::new(0.0, 0.0, 10.0); // wood pushes the tool up
        let spread = |filter| {
            let spec = Jr3Spec {
                filter,
                ..Jr3Spec::default()
            };
            let mut s =
                Jr3Sensor::new(spec, CalibrationChain::thesis(), tool, 1.0 / 8000.0, 9).unwrap();
            let xs: Vec<f64> = (0..4000)
                .map(|_| {
                    let raw = s.sample(&u);
                    s.chain().raw_to_newtons(&raw).force.z
                })
                .collect();
            let m = xs.iter().sum::<f64>() / xs.len() as f64;
            (
                m,
                (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64).sqrt(),
            )
        };
        let (m0, s0) = spread(Jr3Filter::Unfiltered);
        let (m1, s1) = spread(Jr3Filter::Hz31);
        assert!(
            (m0 + 10.0).abs() < 0.01 && (m1 + 10.0).abs() < 0.01,
            "{m0} {m1}"
        );
        assert!((s0 - 0.05).abs() < 0.01, "{s0}");
        assert!(s1 < 0.3 * s0, "{s1} vs {s0}");
    }

    /// Property: the tool's inertia loads the sensor: accelerating the wrist upward by
    /// a adds m·a, and spinning it about an axis off the COM adds the centripetal force.
    #[test]
    fn inertia_loads_the_sensor() {
        let tool = ToolInertia::thesis_sander();
        let spec = Jr3Spec {
            force_noise: 0.0,
            moment_noise: 0.0,
            filter: Jr3Filter::Unfiltered,
            ..Jr3Spec::default()
        };
        let s = Jr3Sensor::new(spec, CalibrationChain::thesis(), tool, 1e-3, 1).unwrap();
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        let rest = s.true_wrench(&u);
        u.acceleration = Vector3::new(0.0, 0.0, 2000.0); // 2 m/s² up
        let up = s.true_wrench(&u);
        assert!((up.force.z - rest.force.z - 0.9 * 2.0).abs() < 1e-9);
        // Spin about sensor x at 3 rad/s: COM 60 mm out feels ω²·r towards the axis.
        let mut u = SensorInput::static_pose(UnitQuaternion::identity());
        u.angular_velocity = Vector3::new(3.0, 0.0, 0.0);
        let spin = s.true_wrench(&u);
        assert!((spin.force.z - rest.force.z + 0.9 * 9.0 * 60.0e-3).abs() < 1e-9);
    }
}
