//! [`SimCell`]: the whole simulated sanding cell behind the `hw` traits — arm plant,
//! tool contact with the true bowl, material removal, vacuum chuck, JR3 — advanced at a
//! fixed physics step, seeded and bit-for-bit deterministic.
//!
//! # One physics step (from `t_n = n·h` to `t_{n+1}`)
//!
//! 1. Kinematics at the step's midpoint `q + h q̇/2`: tool frame and geometric Jacobian
//!    ([`arm::kinematics::jacobian_and_tool`]); tool twist `J q̇` (mm/s, rad/s).
//! 2. Contact at `t_n + h/2`: the sander (or BTU) against the true bowl at that pose
//!    and twist ([`cell::sander::SanderContact::evaluate`]); the result is the wrench the
//!    wood applies to the tool (world frame, N, N·mm about the tool point). It enters the
//!    dynamics as the external wrench (moments ÷ 1000 → N·m), it is deposited into the
//!    Preston removal map, and its reaction loads the chuck, which reports the first slip.
//!    Evaluating the contact at the midpoint makes its impulse second-order accurate
//!    (a kick-drift scheme for the contact stiffness).
//! 3. Drives and links advance to `t_{n+1}` ([`crate::plant::step_with_inertia`], with
//!    the links' `M(q)` rebuilt every [`SimConfig::inertia_refresh_s`]).
//! 4. The JR3 samples at `t_n + h/2` ([`cell::sensor`]): the tool's twist there,
//!    `J (q̇ + q̇')/2`, its rate `J (q̇' − q̇)/h + J̇ q̇` (J̇ from the previous step's
//!    Jacobian), and the contact wrench of step 2. A reading is thus at most `h/2` old.
//!
//! Time is the step count times `h` (no accumulated sums, no wall clock), so equal seeds
//! and equal command sequences give identical readings.
//!
//! # Physics step
//!
//! The default step is **h = 0.25 ms (4 kHz)**, 8 steps per 2 ms control period:
//! - the orbit (8000 rpm, 133 Hz) is sampled 30 times per turn (midpoint rule: the
//!   orbital impulse per step is exact to `(ωh)²/24` ≈ 0.2 %);
//! - the pad contact (≈ 45 N/mm) against the arm's link-side inertia oscillates near
//!   30 Hz, `ω h` ≈ 0.05, far inside the explicit limit 2;
//! - the gear springs are implicit ([`crate::plant`]); the gears' 65 Hz locked-link modes
//!   have `ω h` = 0.1; the trapezoidal rule adds no numerical damping and a phase error
//!   of `(ωh)²/12` ≈ 0.1 %;
//! - the servo (15 Hz, trapezoidal) and the friction tangent (backward Euler) are
//!   implicit too.
//!
//! The step-halving test (`tests/step_halving.rs`) shows that h/2 changes a sanding run's
//! force RMSE by 0.3 % (the RMSE converges at second order: from h = 1 ms down to
//! 62.5 µs it reads 16.97, 17.68, 17.89, 17.94, 17.96 N; 0.5 ms would pass the 2 %
//! criterion with 1.2 %, but 0.25 ms leaves a margin for harsher scenes).

use arm::dynamics::{ArmDynamics, DynamicModel, Wrench as ArmWrench, gravity_torques, mass_matrix};
use arm::kinematics::jacobian_and_tool;
use arm::model::{Frame, JOINT_COUNT, JointVector, SerialArm};
use arm::motor::motor_pulses;
use cell::btu::BtuContact;
use cell::chuck::{ChuckMonitor, SlipEvent, VacuumChuck};
use cell::removal::{RemovalAccumulator, RemovalMap};
use cell::rng::SplitMix64;
use cell::sander::{ContactWrench, SanderContact, ToolState};
use cell::sensor::{Jr3Model, Jr3Spec, Jr3State, SensorInput};
use cell::{BowlDimensions, BowlSurface, TrueBowl, TrueBowlVariation};
use hw::{ArmCommand, EncoderReading, ForceCalibration, HwError, RawWrench};
use nalgebra::{Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};

use crate::drive::{DriveModel, GearCompliance, PositionServo, a465_gears};
use crate::error::{SimError, check_range};
use crate::plant::{DriveInput, PlantState, StepReport, step_with_inertia};
use crate::tool::{ContactTool, ToolConfig};

/// Default physics step, s (module docs).
pub const DEFAULT_STEP_S: f64 = 2.5e-4;

/// Where the bowl comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum BowlSource {
    /// A true bowl drawn from the cell's seed around nominal dimensions, on the chuck.
    Generated {
        /// The nominal dimensions (what the controller knows), mm.
        nominal: BowlDimensions,
        /// How far the true bowl may differ.
        variation: TrueBowlVariation,
    },
    /// A given bowl (e.g. [`TrueBowl::perfect`]); its own chuck pose replaces the
    /// chuck's.
    Given(Box<TrueBowl>),
}

/// The workpiece on its chuck.
#[derive(Clone, Debug, PartialEq)]
pub struct Workpiece {
    /// The bowl.
    pub bowl: BowlSource,
    /// The vacuum chuck; its `pose` places the bowl in the world.
    pub chuck: VacuumChuck,
    /// Cell size of the removal map, mm.
    pub removal_cell_mm: f64,
    /// Interval between deposits into the removal map, s (rounded to whole physics
    /// steps). Every step's Preston removal is summed per pad sample
    /// ([`RemovalAccumulator`]) and deposited at its centroid once per interval and when
    /// contact ends. The 40 ms default moves the pad about 1.2 mm at the thesis's
    /// ≈ 30 mm/s, under half a map cell (5 mm) and a tenth of the deposit kernel's
    /// ≈ 13 mm, and spares the kernel work on 79 steps in 80: against 10 ms the default
    /// run's removal mean, spread and largest depth move by 0.1 % (8.65 → 8.66 µm,
    /// 7.93 → 7.94 µm, 39.02 → 39.05 µm), its coverage not at all, and a contact step
    /// costs 2.4–3.1 k instructions (5–6 %) less.
    pub removal_interval_s: f64,
}

/// Everything a simulated cell is built from.
#[derive(Clone, Debug)]
pub struct SimConfig {
    /// Seed of every random choice (true bowl, sensor noise).
    pub seed: u64,
    /// Physics step h, s ([`DEFAULT_STEP_S`]).
    pub physics_step_s: f64,
    /// Arm geometry without tool (its tool transform is replaced by the tool's).
    pub arm: SerialArm,
    /// Links and drives; the payload is replaced by the tool's bodies.
    pub dynamics: DynamicModel,
    /// Harmonic-drive compliance per joint.
    pub gears: [GearCompliance; JOINT_COUNT],
    /// The arm's own position servo.
    pub servo: PositionServo,
    /// The tool.
    pub tool: ToolConfig,
    /// The bowl on its chuck; `None` is the "no bowl" cell.
    pub workpiece: Option<Workpiece>,
    /// The JR3 (ranges, noise, filter).
    pub sensor: Jr3Spec,
    /// The JR3's calibration (Table 3.1, Eq. 3.2–3.4).
    pub calibration: ForceCalibration,
    /// User joint angles the arm holds at t = 0 (position mode), rad.
    pub initial_joints: JointVector,
    /// How often the links' joint-space inertia `M(q)` is rebuilt, s
    /// ([`DEFAULT_INERTIA_REFRESH_S`]; 0: every step). Between rebuilds the plant steps
    /// with the last one ([`crate::plant::step_with_inertia`]).
    pub inertia_refresh_s: f64,
}

/// [`SimConfig::inertia_refresh_s`] of the thesis's cell, s: the control period. At the
/// plan's joint-speed limit (0.62 rad/s) the joints turn 1.2 mrad in 2 ms and `M`
/// changes by about 0.1 %. Against rebuilding it every step, a pressed sander's force
/// RMSE moves by 0.05 % (`tests/step_halving.rs`, held below 0.5 %), a fast servo move's
/// link angles by 1.1e-5 rad (`tests/plant.rs`), the default `bowlsand run`'s RMSEs not
/// in their second decimal; the mass matrix, 6.5 % of a run's instructions when built
/// every step, then costs a fifth of that.
pub const DEFAULT_INERTIA_REFRESH_S: f64 = 0.002;

impl SimConfig {
    /// The thesis's cell: A465 with the assumed preset, sander, the nominal bowl of DESIGN
    /// §5 drawn as a true bowl on a chuck whose face centre is at `chuck_world` (mm),
    /// the JR3 of Appendix A, the arm holding its ready position.
    pub fn thesis(seed: u64, chuck_world: Vector3<f64>) -> Self {
        let chuck = VacuumChuck {
            pose: arm::Pose::translation(chuck_world.x, chuck_world.y, chuck_world.z),
            ..VacuumChuck::default()
        };
        let arm = SerialArm::crs_a465();
        let ready = *arm.ready_position();
        Self {
            seed,
            physics_step_s: DEFAULT_STEP_S,
            initial_joints: ready,
            inertia_refresh_s: DEFAULT_INERTIA_REFRESH_S,
            arm,
            dynamics: DynamicModel::crs_a465(),
            gears: a465_gears(),
            servo: PositionServo::default(),
            tool: ToolConfig::sander(Default::default()),
            workpiece: Some(Workpiece {
                bowl: BowlSource::Generated {
                    nominal: BowlDimensions::default(),
                    variation: TrueBowlVariation::default(),
                },
                chuck,
                removal_cell_mm: 5.0,
                removal_interval_s: 4e-2,
            }),
            sensor: Jr3Spec::default(),
            calibration: ForceCalibration::thesis_jr3(),
        }
    }
}

/// The contact evaluator of the mounted tool.
#[derive(Clone, Debug)]
enum Contact {
    /// The sander (boxed: its evaluator is several times the BTU's size), and its pad
    /// samples' removal since the last deposit.
    Sander(Box<SanderContact>, RemovalAccumulator),
    Btu(BtuContact),
}

/// The bowl side of the cell: geometry, removal, chuck.
#[derive(Clone, Debug)]
struct Bowl {
    surface: TrueBowl,
    removal: RemovalMap,
    chuck: ChuckMonitor,
    /// The bowl's centre of mass, world, mm (assumed 0.4·depth up the axis).
    com_world: Point3<f64>,
    /// Physics steps per removal deposit.
    removal_every: u64,
}

/// What happened during a run besides the readings.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SimEvents {
    /// The first chuck slip and its time, s.
    pub chuck_slip: Option<(f64, SlipEvent)>,
    /// Sensor samples with a saturated axis.
    pub sensor_overloads: u64,
    /// Physics steps in which at least one amplifier saturated (position mode).
    pub saturated_steps: u64,
    /// Physics steps with the tool touching the bowl.
    pub contact_steps: u64,
}

/// The last evaluated kinematic and contact quantities (for logs and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepProbe {
    /// Time of the evaluation, s.
    pub time_s: f64,
    /// Tool frame in the world, mm.
    pub tool: Frame,
    /// Tool-point velocity, world, mm/s.
    pub tool_velocity: Vector3<f64>,
    /// Tool angular velocity, world, rad/s.
    pub tool_angular_velocity: Vector3<f64>,
    /// Sensor frame in the world, mm.
    pub sensor: Frame,
    /// Contact wrench on the tool (world, N, N·mm about the tool point) and summary.
    pub contact: ContactWrench,
    /// The plant's step report.
    pub step: StepReport,
}

/// The simulated cell: arm, tool, bowl, chuck and sensor behind [`hw::Robot`],
/// [`hw::ForceSensor`] and [`hw::Clock`].
#[derive(Clone, Debug)]
pub struct SimCell {
    // Model (constant).
    h: f64,
    dynamics: ArmDynamics,
    drives: DriveModel,
    sensor_model: Jr3Model,
    sensor_in_tool: Frame,
    coupling_inverse_t: nalgebra::Matrix6<f64>,
    /// Steps between rebuilds of `inertia`.
    inertia_every: u64,
    // State.
    plant: PlantState,
    /// The links' `M(q)` at the last rebuild, kg·m².
    inertia: nalgebra::Matrix6<f64>,
    steps: u64,
    command: ArmCommand,
    contact: Option<Contact>,
    bowl: Option<Bowl>,
    sensor: Jr3State,
    previous_jacobian: Option<nalgebra::Matrix6<f64>>,
    probe: StepProbe,
    events: SimEvents,
    fault: Option<&'static str>,
}

impl SimCell {
    /// Builds and validates a cell; the arm starts at rest holding
    /// `config.initial_joints` in position mode, gears deflected under gravity.
    pub fn new(config: &SimConfig) -> Result<Self, SimError> {
        let h = check_range(
            || "physics step (s)".into(),
            config.physics_step_s,
            1e-6,
            1e-3,
            "a finite number in [1e-6, 1e-3] s",
        )?;
        let refresh = check_range(
            || "inertia refresh interval (s)".into(),
            config.inertia_refresh_s,
            0.0,
            0.01,
            "a finite number in [0, 0.01] s",
        )?;
        let inertia_every = ((refresh / h).round() as u64).max(1);
        let arm = config.arm.with_tool(config.tool.tool_from_flange);
        let model = DynamicModel {
            payload: config.tool.payload(),
            ..config.dynamics.clone()
        };
        let dynamics = ArmDynamics::new(&arm, &model)?;
        let drives = DriveModel::new(&dynamics, &config.gears, &config.servo)?;
        let sensor_model = Jr3Model::new(
            config.sensor,
            config.tool.sensed_tool(),
            config.calibration.clone(),
            h,
        )?;
        let sensor_in_tool = Frame::from_pose(
            &(config.tool.tool_from_flange.inverse() * config.tool.sensor_from_flange),
        );
        let mut root = SplitMix64::new(config.seed);
        let bowl_seed = root.next_u64();
        let sensor_seed = root.next_u64();
        let contact = match config.tool.contact {
            ContactTool::Sander(m) => {
                let sander = SanderContact::new(m)?;
                let pending = RemovalAccumulator::new(&sander);
                Contact::Sander(Box::new(sander), pending)
            }
            ContactTool::Btu(m) => Contact::Btu(BtuContact::new(m)?),
        };
        let bowl = match &config.workpiece {
            None => None,
            Some(w) => {
                let surface = match &w.bowl {
                    BowlSource::Generated { nominal, variation } => {
                        TrueBowl::generate(*nominal, w.chuck.pose, variation, bowl_seed)?
                    }
                    BowlSource::Given(b) => (**b).clone(),
                };
                let chuck = VacuumChuck {
                    pose: *surface.chuck(),
                    ..w.chuck
                };
                check_range(
                    || "removal cell size (mm)".into(),
                    w.removal_cell_mm,
                    0.1,
                    100.0,
                    "a finite number in [0.1, 100] mm",
                )?;
                check_range(
                    || "removal interval (s)".into(),
                    w.removal_interval_s,
                    0.0,
                    1.0,
                    "a finite number in [0, 1] s",
                )?;
                let removal_every = ((w.removal_interval_s / h).round() as u64).max(1);
                let depth = surface.profile().depth();
                let com_world = surface.world_from_bowl() * Point3::new(0.0, 0.0, 0.4 * depth);
                Some(Bowl {
                    removal: RemovalMap::new(&surface, w.removal_cell_mm)?,
                    chuck: ChuckMonitor::new(chuck)?,
                    surface,
                    com_world,
                    removal_every,
                })
            }
        };
        let q_ref = config.initial_joints;
        arm::dynamics::check_finite("initial joint angle", &q_ref)?;
        for (i, l) in arm.limits().iter().enumerate() {
            if !l.contains(q_ref[i]) {
                return Err(SimError::InvalidParameter {
                    name: format!("initial angle of joint {} (rad)", i + 1),
                    value: q_ref[i],
                    allowed: "within the joint's limits",
                });
            }
        }
        // At rest: motor at the servo's set-point, link sagging by the gear deflection
        // that carries gravity (two fixed-point passes: g depends on the link angles).
        let c = drives.coupling;
        let ci = drives.coupling_inverse;
        let psi = c * q_ref;
        let mut q = q_ref;
        for _ in 0..3 {
            let g = gravity_torques(&dynamics, &q)?;
            let tau_s = ci.transpose() * g;
            let delta = tau_s.component_div(&drives.stiffness);
            q = ci * (psi - delta);
        }
        let plant = PlantState {
            q,
            v: JointVector::zeros(),
            psi,
            omega: JointVector::zeros(),
        };
        let mut cell = Self {
            h,
            coupling_inverse_t: ci.transpose(),
            dynamics,
            drives,
            sensor_model,
            sensor_in_tool,
            inertia_every,
            plant,
            inertia: nalgebra::Matrix6::identity(),
            steps: 0,
            command: ArmCommand::Position(q_ref),
            contact: Some(contact),
            bowl,
            sensor: Jr3State::new(sensor_seed),
            previous_jacobian: None,
            probe: StepProbe {
                time_s: 0.0,
                tool: Frame::identity(),
                tool_velocity: Vector3::zeros(),
                tool_angular_velocity: Vector3::zeros(),
                sensor: Frame::identity(),
                contact: ContactWrench::NONE,
                step: StepReport {
                    acceleration: JointVector::zeros(),
                    gear_torque: JointVector::zeros(),
                    motor_torque: JointVector::zeros(),
                    saturated: 0,
                },
            },
            events: SimEvents::default(),
            fault: None,
        };
        // A first sample so that the sensor holds a reading before the first step.
        let (q0, v0) = (cell.plant.q, cell.plant.v);
        let (jac, _) = cell.kinematics_and_contact(&q0, &v0, 0.0);
        let zero = nalgebra::Vector6::zeros();
        cell.sample_sensor(&(jac * v0), &zero, 0.0);
        Ok(cell)
    }

    /// The physics step h, s.
    pub fn physics_step_s(&self) -> f64 {
        self.h
    }

    /// Simulated time, s (`steps·h`).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.h
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The plant's state (link and motor angles and speeds).
    pub fn plant_state(&self) -> &PlantState {
        &self.plant
    }

    /// The compiled arm dynamics (tool included as payload, tool point at the tool frame).
    pub fn dynamics(&self) -> &ArmDynamics {
        &self.dynamics
    }

    /// The arm with the tool transform (what the controller's kinematics should use).
    pub fn arm(&self) -> &SerialArm {
        self.dynamics.arm()
    }

    /// The drives' model.
    pub fn drives(&self) -> &DriveModel {
        &self.drives
    }

    /// The sensor's model.
    pub fn sensor_model(&self) -> &Jr3Model {
        &self.sensor_model
    }

    /// The last step's kinematics, contact and drive report.
    pub fn probe(&self) -> &StepProbe {
        &self.probe
    }

    /// Events so far.
    pub fn events(&self) -> SimEvents {
        let mut e = self.events;
        e.sensor_overloads = self.sensor.overloads;
        e.chuck_slip = self.bowl.as_ref().and_then(|b| b.chuck.first_slip());
        e
    }

    /// The true bowl, if any.
    pub fn bowl(&self) -> Option<&TrueBowl> {
        self.bowl.as_ref().map(|b| &b.surface)
    }

    /// The Preston removal map, if there is a bowl.
    pub fn removal(&self) -> Option<&RemovalMap> {
        self.bowl.as_ref().map(|b| &b.removal)
    }

    /// The sander's contact evaluator with its per-pad-point state of the last step
    /// (`None` when the BTU is mounted).
    pub fn sander(&self) -> Option<&SanderContact> {
        match &self.contact {
            Some(Contact::Sander(s, _)) => Some(s),
            _ => None,
        }
    }

    /// The command currently acting.
    pub fn command(&self) -> &ArmCommand {
        &self.command
    }

    /// Steps 1–2 of the module docs: kinematics at the link angles `q` and speeds `v`,
    /// contact at time `t` (with removal and chuck updates). Returns the Jacobian and the
    /// external wrench (N, N·m).
    fn kinematics_and_contact(
        &mut self,
        q: &JointVector,
        v: &JointVector,
        t: f64,
    ) -> (nalgebra::Matrix6<f64>, ArmWrench) {
        let arm = self.dynamics.arm();
        let (jac, tool) = jacobian_and_tool(arm, q);
        let twist = jac * v;
        let lin = Vector3::new(twist[0], twist[1], twist[2]);
        let ang = Vector3::new(twist[3], twist[4], twist[5]);
        let mut contact = ContactWrench::NONE;
        if let (Some(bowl), Some(c)) = (self.bowl.as_mut(), self.contact.as_mut()) {
            let state = ToolState {
                pose: tool.to_pose(),
                linear_velocity: lin,
                angular_velocity: ang,
                time: t,
            };
            contact = match c {
                Contact::Sander(s, pending) => {
                    let w = *s.evaluate_tracking(&bowl.surface, &state);
                    if w.contact_fraction > 0.0 {
                        pending.add(s, self.h);
                    }
                    // Flushed every interval, and as soon as contact ends, so the map
                    // is complete whenever the pad is off the wood.
                    if self.steps % bowl.removal_every == 0 || w.contact_fraction == 0.0 {
                        pending.flush_into(&mut bowl.removal);
                    }
                    w
                }
                Contact::Btu(b) => *b.evaluate(&bowl.surface, &state),
            };
            if contact.contact_area > 0.0 || contact.normal_force > 0.0 {
                self.events.contact_steps += 1;
                let point = Point3::from(tool.translation);
                let load = bowl
                    .chuck
                    .chuck()
                    .load_from_contact(&contact, &point, &bowl.com_world);
                bowl.chuck.update(t, &load);
            }
        }
        self.probe.time_s = t;
        self.probe.tool = tool;
        self.probe.tool_velocity = lin;
        self.probe.tool_angular_velocity = ang;
        self.probe.contact = contact;
        (
            jac,
            ArmWrench {
                force_n: contact.force,
                torque_nm: contact.moment * 1e-3,
            },
        )
    }

    /// Step 3: a sensor sample at time `t` with the tool frame of the last contact
    /// evaluation, the tool twist `twist` (mm/s, rad/s) and its rate `twist_rate`
    /// (mm/s², rad/s²), and the last contact wrench.
    fn sample_sensor(
        &mut self,
        twist: &nalgebra::Vector6<f64>,
        twist_rate: &nalgebra::Vector6<f64>,
        t: f64,
    ) {
        let tool = self.probe.tool;
        let contact = self.probe.contact;
        let sensor = tool.compose(&self.sensor_in_tool);
        let r = sensor.translation - tool.translation;
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let a_tool = Vector3::new(twist_rate[0], twist_rate[1], twist_rate[2]);
        let alpha = Vector3::new(twist_rate[3], twist_rate[4], twist_rate[5]);
        let acc = a_tool + alpha.cross(&r) + w.cross(&w.cross(&r));
        let rot = Rotation3::from_matrix_unchecked(sensor.rotation);
        let input = SensorInput {
            orientation: UnitQuaternion::from_rotation_matrix(&rot),
            position: Point3::from(sensor.translation),
            acceleration: acc,
            angular_velocity: w,
            angular_acceleration: alpha,
            contact_force: contact.force,
            contact_moment: contact.moment,
            contact_point: Point3::from(tool.translation),
        };
        self.sensor.sample(&self.sensor_model, &input, t);
        self.probe.sensor = sensor;
    }

    /// One physics step (module docs). On error nothing is committed to the arm's state
    /// and the cell records a fault that its `hw` calls then report.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some(what) = self.fault {
            return Err(SimError::Diverged { what });
        }
        let r = self.step_inner();
        if r.is_err() {
            self.fault = Some("physics step failed");
        }
        r
    }

    fn step_inner(&mut self) -> Result<(), SimError> {
        // Contact and sensor at the step's midpoint (q + h q̇/2, t + h/2): the contact
        // impulse and the sensor's mean acceleration are then centred (second order).
        let h = self.h;
        let t_mid = self.time_s() + 0.5 * h;
        let v0 = self.plant.v;
        let q_mid = self.plant.q + v0 * (0.5 * h);
        let (jac, external) = self.kinematics_and_contact(&q_mid, &v0, t_mid);
        let input = match &self.command {
            ArmCommand::Voltage(v) => DriveInput::Voltage(JointVector::from_column_slice(v)),
            ArmCommand::Position(q_ref) => {
                let c = &self.drives.coupling;
                let encoder_q = self.drives.coupling_inverse * self.plant.psi;
                let g = gravity_torques(&self.dynamics, &encoder_q)?;
                DriveInput::Position {
                    psi_ref: c * q_ref,
                    feed_forward: self.coupling_inverse_t * g,
                }
            }
        };
        let external = (self.contact.is_some() && self.bowl.is_some()).then_some(&external);
        if self.steps % self.inertia_every == 0 {
            self.inertia = mass_matrix(&self.dynamics, &self.plant.q)?;
        }
        let report = step_with_inertia(
            &self.dynamics,
            &self.drives,
            &mut self.plant,
            &input,
            external,
            &self.inertia,
            h,
        )?;
        if report.saturated != 0 {
            self.events.saturated_steps += 1;
        }
        self.probe.step = report;
        // Tool twist and its rate at the midpoint: J (q̇ + q̇')/2 and
        // J (q̇' − q̇)/h + J̇ q̇ with J̇ from the previous step's Jacobian.
        let v_mid = (v0 + self.plant.v) * 0.5;
        let twist = jac * v_mid;
        let j_dot = match &self.previous_jacobian {
            Some(prev) => (jac - prev) / h,
            None => nalgebra::Matrix6::zeros(),
        };
        let twist_rate = jac * report.acceleration + j_dot * v_mid;
        self.previous_jacobian = Some(jac);
        self.sample_sensor(&twist, &twist_rate, t_mid);
        self.steps += 1;
        Ok(())
    }

    /// Advances until the simulated time reaches `time_s` (the first step time at or
    /// after it, within 1 ns).
    pub fn advance_to(&mut self, time_s: f64) -> Result<(), SimError> {
        while self.time_s() < time_s - 1e-9 {
            self.step()?;
        }
        Ok(())
    }

    /// User joint angles the encoders report, rad: the motor angles through `C⁻¹`
    /// (before rounding to pulses).
    pub fn encoder_joints(&self) -> JointVector {
        self.drives.coupling_inverse * self.plant.psi
    }

    /// The sensor frame's orientation in the world at the last sample.
    pub fn sensor_rotation(&self) -> Matrix3<f64> {
        self.probe.sensor.rotation
    }

    fn check_fault(&self, device: &'static str) -> Result<(), HwError> {
        match self.fault {
            Some(reason) => Err(HwError::Fault { device, reason }),
            None => Ok(()),
        }
    }
}

impl hw::Robot for SimCell {
    fn read_encoders(&mut self) -> Result<EncoderReading, HwError> {
        self.check_fault("simulated arm")?;
        let q = self.encoder_joints();
        let pulses = motor_pulses(self.dynamics.arm(), &q).map_err(|_| HwError::Fault {
            device: "simulated arm",
            reason: "encoder count out of range",
        })?;
        Ok(EncoderReading {
            time_s: self.time_s(),
            pulses,
        })
    }

    fn send(&mut self, command: &ArmCommand) -> Result<(), HwError> {
        self.check_fault("simulated arm")?;
        command.validate()?;
        if let ArmCommand::Position(q) = command {
            for (i, l) in self.dynamics.arm().limits().iter().enumerate() {
                if !l.contains(q[i]) {
                    return Err(HwError::InvalidCommand {
                        joint: i + 1,
                        value: q[i],
                        allowed: "an angle within the joint's limits",
                    });
                }
            }
        }
        self.command = *command;
        Ok(())
    }
}

impl hw::ForceSensor for SimCell {
    fn read_raw(&mut self) -> Result<RawWrench, HwError> {
        self.check_fault("simulated JR3")?;
        Ok(self.sensor.last)
    }

    fn calibration(&self) -> &ForceCalibration {
        self.sensor_model.calibration()
    }

    fn range(&self) -> hw::Wrench {
        self.sensor_model.range()
    }
}

impl hw::Clock for SimCell {
    fn now_s(&self) -> f64 {
        self.time_s()
    }

    /// Advances the physics to `time_s`; after a failed step the clock stops and the
    /// arm and sensor report a fault.
    fn wait_until(&mut self, time_s: f64) {
        let _ = self.advance_to(time_s);
    }
}
