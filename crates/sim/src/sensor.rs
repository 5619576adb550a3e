//! The simulated JR3 between flange and tool: what it measures and how its reading
//! reaches the controller (thesis §3.2; issue 4 "The force sensor").
//!
//! # Signal chain, per physics step (a model plus its state)
//!
//! 1. **Mechanics**: the wrench the sensor applies to the tool (sensor frame, N and
//!    N·mm about the sensor origin) from the tool's mass, centre of mass and inertia,
//!    the sensor's motion and the contact wrench — Newton–Euler of the tool below the
//!    gauge, [`cell::sensor::Jr3Sensor::true_wrench`]. At rest and out of contact it is
//!    the tool's weight, which turns with the wrist (the thesis's initial offsets).
//! 2. **Noise**: white, Gaussian, seeded; `σ` is given per 8 kHz sample (the JR3 DSP
//!    rate) and scaled by `√(1/(8000·h))` for the physics step `h`, so the noise power
//!    per hertz, and the filtered noise, do not depend on `h`.
//! 3. **Low-pass**: the JR3's filter choice, [`crate::filter`].
//! 4. **Resolution**: 16-bit counts per axis over the sensor's range (LSB = range/32767:
//!    3.1 mN on x and y, 6.1 mN on z, 0.31 N·mm on the moments); beyond the range the
//!    counts saturate and the sample counts as an overload.
//! 5. **Raw channels**: the bridge voltages the calibration of `hw` turns back into
//!    newtons, `c = C⁻¹ (g ∘ w + o)` ([`hw::ForceCalibration::channels`], Table 3.1 and
//!    Eq. 3.2–3.4), so the controller must apply the calibration exactly as on the rig.
//!
//! The sensor is taken as rigid: its 5.3·10⁶ N/m stiffness in series with the pad's
//! ≈ 4.5·10⁴ N/m changes the contact compliance by 0.9 %, and its own mode with the tool
//! (≈ 370 Hz) lies above the filter cut-offs of interest.

use cell::rng::SplitMix64;
use cell::sensor::{Jr3Sensor, Jr3Spec, SensorInput, ToolInertia};
use hw::{ForceCalibration, RawWrench, Wrench};
use nalgebra::Vector3;

use crate::error::SimError;
use crate::filter::{LowPassModel, LowPassState};

/// The JR3 DSP's sample rate, Hz: the rate at which [`Jr3Spec`]'s noise is specified.
pub const JR3_SAMPLE_RATE_HZ: f64 = 8000.0;

/// Largest count magnitude of the sensor's 16-bit output.
pub const FULL_SCALE_COUNTS: f64 = 32767.0;

/// The sensor model: specification, tool below the gauge, calibration, filter.
#[derive(Clone, Debug)]
pub struct SensorModel {
    spec: Jr3Spec,
    mechanics: Jr3Sensor,
    calibration: ForceCalibration,
    filter: LowPassModel,
    /// Per-step noise standard deviation per axis, N and N·mm.
    noise: [f64; 6],
    /// One count per axis, N and N·mm.
    lsb: [f64; 6],
    range: [f64; 6],
}

impl SensorModel {
    /// A sensor for the physics step `h` seconds with the tool `tool` below the gauge.
    pub fn new(
        spec: Jr3Spec,
        tool: ToolInertia,
        calibration: ForceCalibration,
        h: f64,
    ) -> Result<Self, SimError> {
        // The cell's sensor supplies the tool mechanics (and validates spec and tool);
        // its own noise generator, filter and ADC are not used here.
        let chain = cell::sensor::CalibrationChain::new(calibration.clone(), 10.0)?;
        let mechanics = Jr3Sensor::new(spec, chain, tool, h, 0)?;
        let scale = (1.0 / (JR3_SAMPLE_RATE_HZ * h)).sqrt();
        let range = [
            spec.force_range.x,
            spec.force_range.y,
            spec.force_range.z,
            spec.moment_range.x,
            spec.moment_range.y,
            spec.moment_range.z,
        ];
        Ok(Self {
            filter: LowPassModel::new(spec.filter.cutoff_hz(), h),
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
            mechanics,
            calibration,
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

    /// The tool below the gauge.
    pub fn tool(&self) -> &ToolInertia {
        self.mechanics.tool()
    }

    /// Measuring range, N and N·mm.
    pub fn range(&self) -> Wrench {
        Wrench {
            force: Vector3::new(self.range[0], self.range[1], self.range[2]),
            moment: Vector3::new(self.range[3], self.range[4], self.range[5]),
        }
    }

    /// The noise-free, unfiltered wrench the sensor applies to the tool, sensor frame
    /// (N, N·mm about the sensor origin).
    pub fn true_wrench(&self, input: &SensorInput) -> Wrench {
        let w = self.mechanics.true_wrench(input);
        Wrench {
            force: w.force,
            moment: w.moment,
        }
    }
}

/// The sensor's state: noise generator, filter, last output, overload count.
#[derive(Clone, Debug)]
pub struct SensorState {
    rng: SplitMix64,
    filter: LowPassState,
    primed: bool,
    /// The latest sample.
    pub last: RawWrench,
    /// Samples in which a component exceeded the range (counts saturated).
    pub overloads: u64,
}

impl SensorState {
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

    /// One sample at `time_s` (s) of the sensor moving and loaded as `input` says;
    /// stores and returns the raw channels. Allocation-free.
    pub fn sample(&mut self, m: &SensorModel, input: &SensorInput, time_s: f64) -> RawWrench {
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
            let mut w0 = [0.0; 6];
            w0.copy_from_slice(w.as_slice());
            self.filter = LowPassState::settled(&w0);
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
        let quantised = Wrench {
            force: Vector3::new(q[0], q[1], q[2]),
            moment: Vector3::new(q[3], q[4], q[5]),
        };
        self.last = RawWrench {
            time_s,
            channels: m.calibration.channels(&quantised),
        };
        self.last
    }
}
