//! A scenario (data): everything one run needs — cell, nominal and true bowl, tool,
//! trajectory, controller law and gains in the thesis's names, setpoints, timing,
//! seeds and an optional injected fault — and its TOML form.
//!
//! Every key is described once in [`KEYS`]: its section and name, what it means, its
//! unit and allowed values. That one table reads files (unknown keys and bad values
//! are errors naming key, line, value and allowed range), applies `--set key=value`
//! overrides, and writes the complete commented file of `bowlsand scenario show`, so
//! the three can never disagree. Missing keys keep the default, which is the thesis's
//! best result (Table 5.6: FO/PD, τ = 2.45 s, K_t = 0.25, KP_p = 7.5, KD_p = 0.02,
//! +5 / 0 / −8.7 N, 30°, Trajectory 2).

use std::fmt::Write as _;

use cell::BowlDimensions;
use control::FrequencyUnit;
use control::force_law::HALF_POWER_DB;
use plan::{OrientationMode, TrajectoryKind};
use toml::de::{DeTable, DeValue};

/// Why a scenario could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not TOML.
    #[error("scenario is not valid TOML: {0}")]
    Syntax(String),
    /// A key the scenario does not have.
    #[error("unknown key `{key}` ({origin}); known keys are listed by `bowlsand scenario show`")]
    UnknownKey {
        /// `section.name` as written.
        key: String,
        /// "line N" or "--set".
        origin: String,
    },
    /// A value of the wrong type or outside its range.
    #[error("key `{key}` ({origin}) = {value}: allowed {allowed}")]
    BadValue {
        /// `section.name`.
        key: String,
        /// "line N" or "--set".
        origin: String,
        /// The value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// An override that is not `key=value`.
    #[error("--set {0}: expected key=value, e.g. controller.tau_s=1.5")]
    BadOverride(String),
    /// No built-in scenario of that name.
    #[error("no built-in scenario `{0}` (known: {known})", known = BUILT_IN.join(", "))]
    UnknownBuiltIn(String),
}

/// Names of the built-in scenarios of `bowlsand scenario show NAME`.
pub const BUILT_IN: [&str; 1] = ["default"];

/// Force law of the three axes (thesis §3.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LawKind {
    /// First-order filter (Eq. 3.8), `tau_s`.
    #[default]
    Fo,
    /// Second-order Butterworth (Eq. 3.9–3.10), `fp_hz`, `kp_db`.
    Bw,
    /// PI (Eq. 3.7), `kp_f_x`, `kp_f_z`, `ki_f`.
    Pi,
    /// FO then PI (Eq. 3.11), `tau_s`, `kp_f_x`, `kp_f_z`, `ki_f`.
    Fopi,
}

/// How the force reading is corrected for the tool's weight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compensation {
    /// Zeroed at the ready position only: the wrist's turn to the sanding
    /// orientation then shows as an offset of up to twice the tool's weight (the
    /// "initial offsets" of thesis Fig. 5.2, had they lasted into contact).
    Tare,
    /// The tool's mass and centre of mass removed in every orientation, plus a zero
    /// at ready for the sensor's own offset (default: the thesis's forces read 0 N
    /// before contact in the sanding orientation, Fig. 5.2).
    #[default]
    Model,
    /// The raw calibrated reading.
    None,
}

/// Which tool touches the bowl.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToolKind {
    /// The orbital sander.
    #[default]
    Sander,
    /// The ball transfer unit (thesis §5.1.4).
    Btu,
    /// The sander mounted but no bowl on the chuck ("no bowl", Table 5.4).
    None,
}

/// The true bowl.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TrueBowlKind {
    /// Drawn from `true_bowl.seed` within the thesis's tolerances.
    #[default]
    Generated,
    /// Exactly the nominal bowl, centred, uniform wood.
    Nominal,
}

/// When the force loop acts (see `control::ForceLoopActivation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Activation {
    /// From the first tick (the thesis's Simulink).
    #[default]
    FromStart,
    /// From the first tick in contact.
    OnContact,
    /// Never (position control only).
    Never,
}

/// A fault injected into the force sensor's reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FaultKind {
    /// No fault.
    #[default]
    None,
    /// Every channel reads NaN from `fault.at_s` on.
    Nan,
    /// The reading stops changing at `fault.at_s`.
    Frozen,
    /// The sensor's z force reads `fault.spike_n` for one tick at `fault.at_s`.
    Spike,
}

/// Setpoint source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SetpointMode {
    /// `sf_x_n`, `sf_y_n`, `sf_z_n` as the thesis's tables print them.
    #[default]
    World,
    /// Eq. 3.5 from `normal_force_n` and the trajectory's contact angle.
    Normal,
}

/// The controller part of a scenario, in the thesis's names and units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSpec {
    /// Force law.
    pub law: LawKind,
    /// τ, s (FO, FOPI).
    pub tau_s: f64,
    /// Butterworth pass-band edge f_p, in `fp_unit` (thesis Table 5.8: 6.3, 12.6, 63).
    pub fp: f64,
    /// Unit of `fp`: the thesis labels it Hz but its Simulink block took rad/s
    /// (see `control::FrequencyUnit`).
    pub fp_unit: FrequencyUnit,
    /// Butterworth gain at f_p, dB.
    pub kp_db: f64,
    /// KP_f on the x axis (PI, FOPI).
    pub kp_f_x: f64,
    /// KP_f on the z axis (and y).
    pub kp_f_z: f64,
    /// KI_f, 1/s.
    pub ki_f: f64,
    /// K_t, N/mm, all axes.
    pub k_t: f64,
    /// KP_p, V/deg.
    pub kp_p: f64,
    /// KD_p, V·s/deg.
    pub kd_p: f64,
    /// Cut-off of the low-pass on the joint PD's derivative, Hz (below the control
    /// rate's Nyquist frequency).
    pub kd_filter_hz: f64,
    /// When the force loop acts.
    pub activation: Activation,
    /// Contact threshold on |f|, N.
    pub contact_threshold_n: f64,
    /// Tool weight handling.
    pub compensation: Compensation,
    /// Control period, s.
    pub period_s: f64,
    /// Identical readings in a row that count as a frozen sensor (0 = off).
    pub frozen_reading_ticks: u32,
    /// A reading beyond the sensor's range starts the safe stop.
    pub stop_on_overrange: bool,
}

/// The simulated cell's parameters that the thesis does not give, as scale factors
/// on the `sim`/`cell` presets or as values; fitted once by `bowlsand calibrate`
/// (`data/cell_calibration.toml` holds the values, their plausible ranges and why).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellParameters {
    /// Scale on every joint's amplifier voltage → motor torque gain.
    pub torque_per_volt_scale: f64,
    /// Back-EMF constant `K_e` of the joint motors behind voltage-mode amplifiers,
    /// V·s/rad of motor shaft (0: current-mode amplifiers, no back-EMF damping).
    /// Eq. 3.1's `V` is the voltage applied to the motor, so the motor current is
    /// `(V − K_e ω_m)/R`: besides `K = K_t/R` N·m/V it loses `K·K_e` N·m per rad/s of
    /// motor speed, `K·K_e·r²` N·m·s/rad at the joint, which the cell adds to the
    /// drive's viscous friction (it is part of Eq. 4.31's `B` of a voltage-driven arm).
    pub motor_back_emf_v_s_per_rad: f64,
    /// Scale on every harmonic drive's stiffness.
    pub gear_stiffness_scale: f64,
    /// Winkler modulus of the sander's foam pad, N/mm³.
    pub pad_foam_modulus_n_mm3: f64,
    /// Orbit diameter of the sander, mm.
    pub orbit_diameter_mm: f64,
    /// The JR3 DSP's low-pass filter, Hz (one of its fixed choices).
    pub sensor_filter_hz: f64,
    /// Scale on every deviation of the true bowl from nominal.
    pub bowl_deviation_scale: f64,
}

impl CellParameters {
    /// The presets of the `sim` and `cell` crates, before any fit.
    pub const PRESET: CellParameters = CellParameters {
        torque_per_volt_scale: 1.0,
        motor_back_emf_v_s_per_rad: 0.0,
        gear_stiffness_scale: 1.0,
        pad_foam_modulus_n_mm3: 0.01,
        orbit_diameter_mm: 5.0,
        sensor_filter_hz: 125.0,
        bowl_deviation_scale: 1.0,
    };
}

/// The fitted cell parameters (issue 7), overlaid on every default scenario.
pub static CELL_CALIBRATION_TOML: &str = include_str!("../../../data/cell_calibration.toml");

/// The scenarios' physics step, s: 0.5 ms (four per 2 ms control period, 15 samples
/// per turn of the 133 Hz orbit). On the default (fitted) scenario halving it to
/// 0.25 ms changes the force RMSEs by 0.07 % and 0.79 % (3.974/4.731 → 3.971/4.694 N;
/// `tests/runs.rs` checks the 2 % bound issue 4 sets), and by at most 1.2 % with the
/// JR3 filter at 125 or 500 Hz, K_t = 2 or the BTU; every stable row of
/// `bowlsand reproduce` reads the same within the printed 0.1 at 0.5 and 0.25 ms (the
/// marginal K_t = 0.125 row within 2 %), and the fit-set loss 0.5119 against 0.5118.
/// The harsher scene of `sim/tests/step_halving.rs` (a pad pressed by the position
/// servo, 17 N of orbit force) needs more: see [`sim::DEFAULT_STEP_S`], the library's
/// own default, 0.25 ms.
pub const DEFAULT_PHYSICS_STEP_S: f64 = 5e-4;

/// A complete run description (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name, used for output files.
    pub name: String,
    /// One line on what the run is.
    pub description: String,
    /// The nominal bowl (what the planner and controller know), mm.
    pub bowl: BowlDimensions,
    /// The true bowl.
    pub true_bowl: TrueBowlKind,
    /// Seed of the true bowl's draw.
    pub true_bowl_seed: u64,
    /// Bowl axis in the world, x, mm.
    pub bowl_x_mm: f64,
    /// Bowl axis in the world, y, mm.
    pub bowl_y_mm: f64,
    /// Chuck face height above the table (robot base level), mm.
    pub chuck_height_mm: f64,
    /// Bowl bottom thickness (inside bottom above the chuck face), mm.
    pub bottom_thickness_mm: f64,
    /// Which tool.
    pub tool: ToolKind,
    /// Which trajectory.
    pub trajectory: TrajectoryKind,
    /// Contact angle θ, degrees.
    pub angle_deg: f64,
    /// Tool orientation mode.
    pub orientation: OrientationMode,
    /// Joint speed limit of the plan, rad/s.
    pub joint_speed_rad_s: f64,
    /// Setpoint source.
    pub setpoint: SetpointMode,
    /// `F_N` for [`SetpointMode::Normal`], N.
    pub normal_force_n: f64,
    /// `S_f` per world axis for [`SetpointMode::World`], N.
    pub sf_n: [f64; 3],
    /// The controller.
    pub controller: ControllerSpec,
    /// The simulated cell's parameters nobody measured (fitted, issue 7).
    pub cell: CellParameters,
    /// Seed of the simulated cell's noise.
    pub sim_seed: u64,
    /// Physics step, s.
    pub physics_step_s: f64,
    /// Rings of the sander pad's contact sampling ([`cell::sander::PadModel::rings`]):
    /// `2n²` cells.
    pub pad_rings: usize,
    /// Injected fault.
    pub fault: FaultKind,
    /// When the fault begins, s.
    pub fault_at_s: f64,
    /// Spike size, N.
    pub fault_spike_n: f64,
}

impl Default for Scenario {
    /// The built-in scenario with the fitted cell parameters
    /// ([`CELL_CALIBRATION_TOML`]).
    fn default() -> Self {
        let mut s = Scenario::uncalibrated();
        // The compiled-in file is tested to read; were it not to, the presets stand.
        let _ = s.overlay(CELL_CALIBRATION_TOML);
        s
    }
}

impl Scenario {
    /// The built-in scenario with the `sim`/`cell` presets for the unmeasured
    /// parameters ([`CellParameters::PRESET`]).
    pub fn uncalibrated() -> Self {
        Scenario {
            name: "thesis-table-5.6-fo-pd".into(),
            description:
                "The thesis's best result (Table 5.6): FO/PD on the sander, Trajectory 2, 30°"
                    .into(),
            bowl: BowlDimensions::NOMINAL,
            true_bowl: TrueBowlKind::Generated,
            true_bowl_seed: 1,
            bowl_x_mm: plan::layout::DEFAULT_BOWL_X_MM,
            bowl_y_mm: plan::layout::DEFAULT_BOWL_Y_MM,
            chuck_height_mm: plan::layout::DEFAULT_CHUCK_HEIGHT_MM,
            bottom_thickness_mm: plan::layout::DEFAULT_BOTTOM_THICKNESS_MM,
            tool: ToolKind::Sander,
            trajectory: TrajectoryKind::Thesis2,
            angle_deg: 30.0,
            orientation: OrientationMode::World,
            joint_speed_rad_s: 0.62,
            setpoint: SetpointMode::World,
            normal_force_n: 10.0,
            sf_n: [5.0, 0.0, -8.7],
            controller: ControllerSpec {
                law: LawKind::Fo,
                tau_s: 2.45,
                fp: 12.6,
                fp_unit: FrequencyUnit::RadPerSecond,
                kp_db: HALF_POWER_DB,
                kp_f_x: 0.3,
                kp_f_z: 0.3,
                ki_f: 0.6,
                k_t: 0.25,
                kp_p: 7.5,
                kd_p: 0.02,
                kd_filter_hz: control::servo::DEFAULT_DERIVATIVE_FILTER_HZ,
                activation: Activation::FromStart,
                contact_threshold_n: 2.0,
                compensation: Compensation::Model,
                period_s: control::THESIS_PERIOD_S,
                frozen_reading_ticks: 25,
                stop_on_overrange: true,
            },
            cell: CellParameters::PRESET,
            sim_seed: 1,
            physics_step_s: DEFAULT_PHYSICS_STEP_S,
            pad_rings: cell::sander::PadModel::default().rings,
            fault: FaultKind::None,
            fault_at_s: 30.0,
            fault_spike_n: 300.0,
        }
    }
}

/// A value of a scenario key.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A real number.
    Number(f64),
    /// A whole number.
    Integer(i64),
    /// A string (also the choices).
    Text(String),
}

impl Value {
    fn number(&self) -> f64 {
        match self {
            Value::Number(x) => *x,
            Value::Integer(i) => *i as f64,
            Value::Text(_) => f64::NAN,
        }
    }

    fn integer(&self) -> i64 {
        match self {
            Value::Integer(i) => *i,
            Value::Number(x) => *x as i64,
            Value::Text(_) => 0,
        }
    }

    fn text(&self) -> &str {
        match self {
            Value::Text(s) => s,
            _ => "",
        }
    }

    /// The value as TOML source.
    fn to_toml(&self) -> String {
        match self {
            Value::Number(x) => {
                let s = format!("{x:?}");
                if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
                    s
                } else {
                    format!("{s}.0")
                }
            }
            Value::Integer(i) => i.to_string(),
            Value::Text(s) => format!("{s:?}"),
        }
    }
}

/// What values a key takes.
#[derive(Clone, Copy, Debug)]
pub enum KeyKind {
    /// A finite number in `[min, max]`, in `unit`.
    Number {
        /// Least allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
        /// Unit for messages ("s", "N/mm", "" for none).
        unit: &'static str,
    },
    /// A whole number in `[min, max]`.
    Integer {
        /// Least allowed value.
        min: i64,
        /// Largest allowed value.
        max: i64,
    },
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// Free text.
    Text,
    /// A name that is one path component (output directories are named by it): not
    /// empty, not `.` or `..`, without `/`, `\\` or control characters.
    FileName,
    /// A trajectory: `1`, `2`, `spiral`, `spiral:TURNS`, `passes:N`.
    Trajectory,
}

impl KeyKind {
    fn allowed(&self) -> String {
        match self {
            KeyKind::Number { min, max, unit } => {
                let u = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!("a number from {min} to {max}{u}")
            }
            KeyKind::Integer { min, max } => format!("a whole number from {min} to {max}"),
            KeyKind::Choice(c) => format!(
                "one of {}",
                c.iter()
                    .map(|s| format!("\"{s}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            KeyKind::Text => "a string".into(),
            KeyKind::FileName => {
                "a name usable as a directory name (not empty, not \".\" or \"..\", without '/', '\\' or control characters)".into()
            }
            KeyKind::Trajectory => {
                "\"1\", \"2\", \"spiral\", \"spiral:TURNS\" or \"passes:N\" (N from 1 to 64)".into()
            }
        }
    }

    /// Checks `v` against the kind; integers are accepted where numbers are.
    fn check(&self, v: &Value) -> bool {
        match (self, v) {
            (KeyKind::Number { min, max, .. }, Value::Number(_) | Value::Integer(_)) => {
                let x = v.number();
                x.is_finite() && (*min..=*max).contains(&x)
            }
            (KeyKind::Integer { min, max }, Value::Integer(i)) => (*min..=*max).contains(i),
            (KeyKind::Choice(c), Value::Text(s)) => c.contains(&s.as_str()),
            (KeyKind::Text, Value::Text(_)) => true,
            (KeyKind::FileName, Value::Text(s)) => {
                !s.is_empty()
                    && s != "."
                    && s != ".."
                    && !s.chars().any(|c| c == '/' || c == '\\' || c.is_control())
            }
            (KeyKind::Trajectory, Value::Text(s)) => parse_trajectory(s).is_some(),
            _ => false,
        }
    }
}

/// One key of the scenario file.
pub struct KeySpec {
    /// `section.name`.
    pub key: &'static str,
    /// What it means (the comment `scenario show` writes).
    pub doc: &'static str,
    /// Allowed values.
    pub kind: KeyKind,
    get: fn(&Scenario) -> Value,
    set: fn(&mut Scenario, &Value),
}

/// Parses a trajectory name: `1`, `2`, `spiral` (4 turns), `spiral:TURNS` (TURNS in
/// (0, 50]), `passes:N` (N in 1..=64).
pub fn parse_trajectory(s: &str) -> Option<TrajectoryKind> {
    match s {
        "1" => Some(TrajectoryKind::Thesis1),
        "2" => Some(TrajectoryKind::Thesis2),
        "spiral" => Some(TrajectoryKind::Spiral { turns: 4.0 }),
        _ => {
            if let Some(t) = s.strip_prefix("spiral:") {
                let turns: f64 = t.parse().ok()?;
                (turns > 0.0 && turns <= 50.0).then_some(TrajectoryKind::Spiral { turns })
            } else {
                let n: u32 = s.strip_prefix("passes:")?.parse().ok()?;
                (1..=64).contains(&n).then_some(TrajectoryKind::Passes(n))
            }
        }
    }
}

/// The name [`parse_trajectory`] reads back.
pub fn trajectory_name(t: &TrajectoryKind) -> String {
    match t {
        TrajectoryKind::Thesis1 => "1".into(),
        TrajectoryKind::Thesis2 => "2".into(),
        TrajectoryKind::Passes(n) => format!("passes:{n}"),
        TrajectoryKind::Spiral { turns } => format!("spiral:{turns}"),
    }
}

/// A choice's name by position in its list, and back.
macro_rules! choice {
    ($ty:ty, $names:expr, [$($variant:path),+]) => {
        impl $ty {
            /// The names of the choices, as written in scenario files.
            pub const NAMES: &'static [&'static str] = &$names;
            /// This choice's name.
            pub fn name(&self) -> &'static str {
                let all = [$($variant),+];
                let i = all.iter().position(|v| v == self).unwrap_or(0);
                Self::NAMES[i]
            }
            /// The choice of a name (the first one when unknown; keys are checked first).
            pub fn from_name(name: &str) -> Self {
                let all = [$($variant),+];
                let i = Self::NAMES.iter().position(|n| *n == name).unwrap_or(0);
                all[i]
            }
        }
    };
}

choice!(
    LawKind,
    ["FO", "BW", "PI", "FOPI"],
    [LawKind::Fo, LawKind::Bw, LawKind::Pi, LawKind::Fopi]
);
choice!(
    Compensation,
    ["tare", "model", "none"],
    [Compensation::Tare, Compensation::Model, Compensation::None]
);
choice!(
    ToolKind,
    ["sander", "btu", "none"],
    [ToolKind::Sander, ToolKind::Btu, ToolKind::None]
);
choice!(
    TrueBowlKind,
    ["generated", "nominal"],
    [TrueBowlKind::Generated, TrueBowlKind::Nominal]
);
choice!(
    Activation,
    ["from_start", "on_contact", "never"],
    [
        Activation::FromStart,
        Activation::OnContact,
        Activation::Never
    ]
);
choice!(
    FaultKind,
    ["none", "nan", "frozen", "spike"],
    [
        FaultKind::None,
        FaultKind::Nan,
        FaultKind::Frozen,
        FaultKind::Spike
    ]
);
choice!(
    SetpointMode,
    ["world", "normal"],
    [SetpointMode::World, SetpointMode::Normal]
);

const ORIENTATIONS: &[&str] = &["world", "normal"];
const FP_UNITS: &[&str] = &["rad/s", "Hz"];

fn orientation_name(o: OrientationMode) -> &'static str {
    match o {
        OrientationMode::World => "world",
        OrientationMode::Normal => "normal",
    }
}

const fn num(min: f64, max: f64, unit: &'static str) -> KeyKind {
    KeyKind::Number { min, max, unit }
}

/// Every key of a scenario file, in the order `scenario show` writes them.
pub static KEYS: &[KeySpec] = &[
    KeySpec {
        key: "scenario.name",
        doc: "short name, used in output file names",
        kind: KeyKind::FileName,
        get: |s| Value::Text(s.name.clone()),
        set: |s, v| s.name = v.text().into(),
    },
    KeySpec {
        key: "scenario.description",
        doc: "one line on what the run is",
        kind: KeyKind::Text,
        get: |s| Value::Text(s.description.clone()),
        set: |s, v| s.description = v.text().into(),
    },
    KeySpec {
        key: "bowl.rim_diameter_mm",
        doc: "nominal rim diameter D (what the planner knows), mm",
        kind: num(50.0, 1000.0, "mm"),
        get: |s| Value::Number(s.bowl.rim_diameter),
        set: |s, v| s.bowl.rim_diameter = v.number(),
    },
    KeySpec {
        key: "bowl.depth_mm",
        doc: "nominal depth H, mm",
        kind: num(5.0, 500.0, "mm"),
        get: |s| Value::Number(s.bowl.depth),
        set: |s, v| s.bowl.depth = v.number(),
    },
    KeySpec {
        key: "bowl.flat_diameter_mm",
        doc: "nominal flat diameter d_f (below the rim diameter), mm",
        kind: num(0.0, 1000.0, "mm"),
        get: |s| Value::Number(s.bowl.flat_diameter),
        set: |s, v| s.bowl.flat_diameter = v.number(),
    },
    KeySpec {
        key: "bowl.rim_width_mm",
        doc: "rim (wall top) width, mm",
        kind: num(1.0, 100.0, "mm"),
        get: |s| Value::Number(s.bowl.rim_width),
        set: |s, v| s.bowl.rim_width = v.number(),
    },
    KeySpec {
        key: "true_bowl.kind",
        doc: "the bowl on the chuck: drawn within the thesis's tolerances, or exactly nominal",
        kind: KeyKind::Choice(TrueBowlKind::NAMES),
        get: |s| Value::Text(s.true_bowl.name().into()),
        set: |s, v| s.true_bowl = TrueBowlKind::from_name(v.text()),
    },
    KeySpec {
        key: "true_bowl.seed",
        doc: "seed of the true bowl's draw",
        kind: KeyKind::Integer {
            min: 0,
            max: i64::MAX,
        },
        get: |s| Value::Integer(s.true_bowl_seed as i64),
        set: |s, v| s.true_bowl_seed = v.integer() as u64,
    },
    KeySpec {
        key: "placement.bowl_x_mm",
        doc: "bowl axis, world x, mm",
        kind: num(-2000.0, 2000.0, "mm"),
        get: |s| Value::Number(s.bowl_x_mm),
        set: |s, v| s.bowl_x_mm = v.number(),
    },
    KeySpec {
        key: "placement.bowl_y_mm",
        doc: "bowl axis, world y, mm",
        kind: num(-2000.0, 2000.0, "mm"),
        get: |s| Value::Number(s.bowl_y_mm),
        set: |s, v| s.bowl_y_mm = v.number(),
    },
    KeySpec {
        key: "placement.chuck_height_mm",
        doc: "chuck face above the table (robot base level), mm",
        kind: num(-1000.0, 2000.0, "mm"),
        get: |s| Value::Number(s.chuck_height_mm),
        set: |s, v| s.chuck_height_mm = v.number(),
    },
    KeySpec {
        key: "placement.bottom_thickness_mm",
        doc: "inside bottom of the bowl above the chuck face, mm",
        kind: num(0.0, 500.0, "mm"),
        get: |s| Value::Number(s.bottom_thickness_mm),
        set: |s, v| s.bottom_thickness_mm = v.number(),
    },
    KeySpec {
        key: "tool.kind",
        doc: "sander, btu (ball transfer unit), or none (sander on, no bowl: Table 5.4)",
        kind: KeyKind::Choice(ToolKind::NAMES),
        get: |s| Value::Text(s.tool.name().into()),
        set: |s, v| s.tool = ToolKind::from_name(v.text()),
    },
    KeySpec {
        key: "trajectory.kind",
        doc: "thesis trajectory 1 or 2, spiral[:TURNS] or passes:N",
        kind: KeyKind::Trajectory,
        get: |s| Value::Text(trajectory_name(&s.trajectory)),
        set: |s, v| {
            if let Some(t) = parse_trajectory(v.text()) {
                s.trajectory = t;
            }
        },
    },
    KeySpec {
        key: "trajectory.angle_deg",
        doc: "contact angle θ, degrees (thesis 30; 45 in Table 5.2)",
        kind: num(0.0, 80.0, "deg"),
        get: |s| Value::Number(s.angle_deg),
        set: |s, v| s.angle_deg = v.number(),
    },
    KeySpec {
        key: "trajectory.orientation",
        doc: "tool held fixed in the world (thesis) or at θ to the local normal",
        kind: KeyKind::Choice(ORIENTATIONS),
        get: |s| Value::Text(orientation_name(s.orientation).into()),
        set: |s, v| {
            s.orientation = if v.text() == "normal" {
                OrientationMode::Normal
            } else {
                OrientationMode::World
            }
        },
    },
    KeySpec {
        key: "trajectory.joint_speed_rad_s",
        doc: "joint speed limit of the plan, rad/s (thesis 0.62; arm 3.14)",
        kind: num(0.01, plan::request::ARM_MAX_JOINT_SPEED_RAD_S, "rad/s"),
        get: |s| Value::Number(s.joint_speed_rad_s),
        set: |s, v| s.joint_speed_rad_s = v.number(),
    },
    KeySpec {
        key: "setpoint.mode",
        doc: "world: S_f typed per axis as the thesis prints it; normal: Eq. 3.5 from F_N and θ",
        kind: KeyKind::Choice(SetpointMode::NAMES),
        get: |s| Value::Text(s.setpoint.name().into()),
        set: |s, v| s.setpoint = SetpointMode::from_name(v.text()),
    },
    KeySpec {
        key: "setpoint.sf_x_n",
        doc: "S_f x, N (world mode)",
        kind: num(-100.0, 100.0, "N"),
        get: |s| Value::Number(s.sf_n[0]),
        set: |s, v| s.sf_n[0] = v.number(),
    },
    KeySpec {
        key: "setpoint.sf_y_n",
        doc: "S_f y, N (world mode)",
        kind: num(-100.0, 100.0, "N"),
        get: |s| Value::Number(s.sf_n[1]),
        set: |s, v| s.sf_n[1] = v.number(),
    },
    KeySpec {
        key: "setpoint.sf_z_n",
        doc: "S_f z, N (world mode; pressing down is negative)",
        kind: num(-200.0, 200.0, "N"),
        get: |s| Value::Number(s.sf_n[2]),
        set: |s, v| s.sf_n[2] = v.number(),
    },
    KeySpec {
        key: "setpoint.normal_force_n",
        doc: "F_N, N (normal mode)",
        kind: num(0.0, 100.0, "N"),
        get: |s| Value::Number(s.normal_force_n),
        set: |s, v| s.normal_force_n = v.number(),
    },
    KeySpec {
        key: "controller.law",
        doc: "force law on every axis: FO (Eq. 3.8), BW (3.9), PI (3.7), FOPI (3.11)",
        kind: KeyKind::Choice(LawKind::NAMES),
        get: |s| Value::Text(s.controller.law.name().into()),
        set: |s, v| s.controller.law = LawKind::from_name(v.text()),
    },
    KeySpec {
        key: "controller.tau_s",
        doc: "τ of the FO filter, s (FO, FOPI)",
        kind: num(0.001, 100.0, "s"),
        get: |s| Value::Number(s.controller.tau_s),
        set: |s, v| s.controller.tau_s = v.number(),
    },
    KeySpec {
        key: "controller.fp",
        doc: "Butterworth pass-band edge f_p, in controller.fp_unit (BW; Table 5.8: 6.3, 12.6, 63)",
        kind: num(0.01, 1500.0, ""),
        get: |s| Value::Number(s.controller.fp),
        set: |s, v| s.controller.fp = v.number(),
    },
    KeySpec {
        key: "controller.fp_unit",
        doc: "unit of f_p: rad/s (what the thesis's Simulink block took) or Hz (its label)",
        kind: KeyKind::Choice(FP_UNITS),
        get: |s| {
            Value::Text(
                match s.controller.fp_unit {
                    FrequencyUnit::RadPerSecond => "rad/s",
                    FrequencyUnit::Hertz => "Hz",
                }
                .into(),
            )
        },
        set: |s, v| {
            s.controller.fp_unit = if v.text() == "Hz" {
                FrequencyUnit::Hertz
            } else {
                FrequencyUnit::RadPerSecond
            }
        },
    },
    KeySpec {
        key: "controller.kp_db",
        doc: "Butterworth gain at f_p, dB, negative (BW; -3.0103 puts the cut-off at f_p)",
        kind: num(-60.0, -0.01, "dB"),
        get: |s| Value::Number(s.controller.kp_db),
        set: |s, v| s.controller.kp_db = v.number(),
    },
    KeySpec {
        key: "controller.kp_f_x",
        doc: "KP_f on x (PI, FOPI)",
        kind: num(0.0, 100.0, ""),
        get: |s| Value::Number(s.controller.kp_f_x),
        set: |s, v| s.controller.kp_f_x = v.number(),
    },
    KeySpec {
        key: "controller.kp_f_z",
        doc: "KP_f on z and y (PI, FOPI)",
        kind: num(0.0, 100.0, ""),
        get: |s| Value::Number(s.controller.kp_f_z),
        set: |s, v| s.controller.kp_f_z = v.number(),
    },
    KeySpec {
        key: "controller.ki_f",
        doc: "KI_f, 1/s (PI, FOPI)",
        kind: num(0.0, 1000.0, "1/s"),
        get: |s| Value::Number(s.controller.ki_f),
        set: |s, v| s.controller.ki_f = v.number(),
    },
    KeySpec {
        key: "controller.k_t",
        doc: "impedance factor K_t, N/mm, every axis (thesis 0.125 … 3.33)",
        kind: num(0.001, 100.0, "N/mm"),
        get: |s| Value::Number(s.controller.k_t),
        set: |s, v| s.controller.k_t = v.number(),
    },
    KeySpec {
        key: "controller.kp_p",
        doc: "joint PD proportional gain KP_p, V/deg (Eq. 3.1)",
        kind: num(0.0, 100.0, "V/deg"),
        get: |s| Value::Number(s.controller.kp_p),
        set: |s, v| s.controller.kp_p = v.number(),
    },
    KeySpec {
        key: "controller.kd_p",
        doc: "joint PD derivative gain KD_p, V·s/deg (Eq. 3.1)",
        kind: num(0.0, 10.0, "V·s/deg"),
        get: |s| Value::Number(s.controller.kd_p),
        set: |s, v| s.controller.kd_p = v.number(),
    },
    KeySpec {
        key: "controller.kd_filter_hz",
        doc: "cut-off of the low-pass on the joint PD's derivative, Hz (the thesis does not give it; 20 is near Simulink's PID default, N = 100 rad/s); below 1/(2·period_s)",
        kind: num(0.1, 1000.0, "Hz"),
        get: |s| Value::Number(s.controller.kd_filter_hz),
        set: |s, v| s.controller.kd_filter_hz = v.number(),
    },
    KeySpec {
        key: "controller.activation",
        doc: "when the force loop acts: from_start (thesis), on_contact, never",
        kind: KeyKind::Choice(Activation::NAMES),
        get: |s| Value::Text(s.controller.activation.name().into()),
        set: |s, v| s.controller.activation = Activation::from_name(v.text()),
    },
    KeySpec {
        key: "controller.contact_threshold_n",
        doc: "|f| above which the tool counts as in contact, N",
        kind: num(0.0, 100.0, "N"),
        get: |s| Value::Number(s.controller.contact_threshold_n),
        set: |s, v| s.controller.contact_threshold_n = v.number(),
    },
    KeySpec {
        key: "controller.compensation",
        doc: "tool weight: model (mass and COM removed), tare (zeroed at ready only), none",
        kind: KeyKind::Choice(Compensation::NAMES),
        get: |s| Value::Text(s.controller.compensation.name().into()),
        set: |s, v| s.controller.compensation = Compensation::from_name(v.text()),
    },
    KeySpec {
        key: "controller.period_s",
        doc: "control period T, s (thesis 0.002)",
        kind: num(0.0005, 0.02, "s"),
        get: |s| Value::Number(s.controller.period_s),
        set: |s, v| s.controller.period_s = v.number(),
    },
    KeySpec {
        key: "controller.frozen_reading_ticks",
        doc: "identical sensor readings in a row that stop the pass (0 = off)",
        kind: KeyKind::Integer {
            min: 0,
            max: 100_000,
        },
        get: |s| Value::Integer(i64::from(s.controller.frozen_reading_ticks)),
        set: |s, v| s.controller.frozen_reading_ticks = v.integer() as u32,
    },
    KeySpec {
        key: "controller.overrange",
        doc: "a reading beyond the sensor's range: stop (safe stop) or continue with the saturated reading (the thesis's rig had no such stop)",
        kind: KeyKind::Choice(&["stop", "continue"]),
        get: |s| {
            Value::Text(
                if s.controller.stop_on_overrange {
                    "stop"
                } else {
                    "continue"
                }
                .into(),
            )
        },
        set: |s, v| s.controller.stop_on_overrange = v.text() != "continue",
    },
    KeySpec {
        key: "cell.torque_per_volt_scale",
        doc: "scale on the amplifiers' volts → motor torque gain (fitted)",
        kind: num(0.1, 20.0, ""),
        get: |s| Value::Number(s.cell.torque_per_volt_scale),
        set: |s, v| s.cell.torque_per_volt_scale = v.number(),
    },
    KeySpec {
        key: "cell.motor_back_emf_v_s_per_rad",
        doc: "back-EMF constant of the joint motors behind voltage amplifiers, V·s/rad of motor shaft; 0 for current amplifiers (fitted)",
        kind: num(0.0, 0.5, "V·s/rad"),
        get: |s| Value::Number(s.cell.motor_back_emf_v_s_per_rad),
        set: |s, v| s.cell.motor_back_emf_v_s_per_rad = v.number(),
    },
    KeySpec {
        key: "cell.gear_stiffness_scale",
        doc: "scale on the harmonic drives' stiffness (fitted)",
        kind: num(0.1, 10.0, ""),
        get: |s| Value::Number(s.cell.gear_stiffness_scale),
        set: |s, v| s.cell.gear_stiffness_scale = v.number(),
    },
    KeySpec {
        key: "cell.pad_foam_modulus_n_mm3",
        doc: "Winkler modulus of the sander's foam pad, N/mm³ (fitted)",
        kind: num(0.001, 0.2, "N/mm³"),
        get: |s| Value::Number(s.cell.pad_foam_modulus_n_mm3),
        set: |s, v| s.cell.pad_foam_modulus_n_mm3 = v.number(),
    },
    KeySpec {
        key: "cell.orbit_diameter_mm",
        doc: "the sander's orbit diameter, mm (fitted)",
        kind: num(0.5, 10.0, "mm"),
        get: |s| Value::Number(s.cell.orbit_diameter_mm),
        set: |s, v| s.cell.orbit_diameter_mm = v.number(),
    },
    KeySpec {
        key: "cell.sensor_filter_hz",
        doc: "the JR3 DSP's low-pass filter, Hz: the nearest of its choices 500, 125, 31.25, 7.8125, 1.953 (fitted)",
        kind: num(1.0, 500.0, "Hz"),
        get: |s| Value::Number(s.cell.sensor_filter_hz),
        set: |s, v| s.cell.sensor_filter_hz = v.number(),
    },
    KeySpec {
        key: "cell.bowl_deviation_scale",
        doc: "scale on every deviation of the true bowl from nominal (fitted)",
        kind: num(0.0, 3.0, ""),
        get: |s| Value::Number(s.cell.bowl_deviation_scale),
        set: |s, v| s.cell.bowl_deviation_scale = v.number(),
    },
    KeySpec {
        key: "sim.seed",
        doc: "seed of the simulated cell's noise",
        kind: KeyKind::Integer {
            min: 0,
            max: i64::MAX,
        },
        get: |s| Value::Integer(s.sim_seed as i64),
        set: |s, v| s.sim_seed = v.integer() as u64,
    },
    KeySpec {
        key: "sim.physics_step_s",
        doc: "physics step h, s; the control period must be a whole number of steps",
        kind: num(1e-5, 0.002, "s"),
        get: |s| Value::Number(s.physics_step_s),
        set: |s, v| s.physics_step_s = v.number(),
    },
    KeySpec {
        key: "sim.pad_rings",
        doc: "rings n of the sander pad's contact sampling, 2n² cells: 4 (32 cells) keeps the contact force within 3.6 % of a 13 824-cell reference on the wall and the flat with the fitted foam; 6 (72 cells) within 2.0 % at about 1.8 times the contact step's cost; 3 (18 cells) within 11 % at about 0.7 times",
        kind: KeyKind::Integer { min: 1, max: 24 },
        get: |s| Value::Integer(s.pad_rings as i64),
        set: |s, v| s.pad_rings = v.integer() as usize,
    },
    KeySpec {
        key: "fault.kind",
        doc: "sensor fault injected at fault.at_s: none, nan, frozen, spike",
        kind: KeyKind::Choice(FaultKind::NAMES),
        get: |s| Value::Text(s.fault.name().into()),
        set: |s, v| s.fault = FaultKind::from_name(v.text()),
    },
    KeySpec {
        key: "fault.at_s",
        doc: "when the fault begins, s",
        kind: num(0.0, 10_000.0, "s"),
        get: |s| Value::Number(s.fault_at_s),
        set: |s, v| s.fault_at_s = v.number(),
    },
    KeySpec {
        key: "fault.spike_n",
        doc: "what the sensor's z force reads during the spike, N",
        kind: num(-10_000.0, 10_000.0, "N"),
        get: |s| Value::Number(s.fault_spike_n),
        set: |s, v| s.fault_spike_n = v.number(),
    },
];

fn spec(key: &str) -> Option<&'static KeySpec> {
    KEYS.iter().find(|k| k.key == key)
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn value_of(v: &DeValue<'_>) -> Option<Value> {
    match v {
        DeValue::Float(f) => {
            let s = f.as_str().replace('_', "");
            let x = match s.as_str() {
                "inf" | "+inf" => f64::INFINITY,
                "-inf" => f64::NEG_INFINITY,
                "nan" | "+nan" | "-nan" => f64::NAN,
                _ => s.parse().ok()?,
            };
            Some(Value::Number(x))
        }
        DeValue::Integer(i) => {
            let s = i.as_str().replace('_', "");
            i64::from_str_radix(&s, i.radix()).ok().map(Value::Integer)
        }
        DeValue::String(s) => Some(Value::Text(s.to_string())),
        _ => None,
    }
}

fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::Float(f) => f.as_str().to_string(),
        DeValue::Integer(i) => i.as_str().to_string(),
        DeValue::String(s) => format!("{s:?}"),
        DeValue::Boolean(b) => b.to_string(),
        other => format!("a {}", other.type_str()),
    }
}

impl Scenario {
    /// A built-in scenario by name (`default`: the thesis's Table 5.6 best result).
    pub fn built_in(name: &str) -> Result<Scenario, ScenarioError> {
        match name {
            "default" => Ok(Scenario::default()),
            other => Err(ScenarioError::UnknownBuiltIn(other.into())),
        }
    }

    /// Reads a scenario from TOML text over the defaults (module docs).
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        let mut scenario = Scenario::default();
        scenario.overlay(text)?;
        Ok(scenario)
    }

    /// Applies the keys of TOML `text` to `self` (the rest stay).
    pub fn overlay(&mut self, text: &str) -> Result<(), ScenarioError> {
        let root = DeTable::parse(text).map_err(|e| ScenarioError::Syntax(e.to_string()))?;
        let scenario = self;
        for (section, body) in root.get_ref() {
            let line = || format!("line {}", line_of(text, section.span().start));
            let Some(table) = body.get_ref().as_table() else {
                return Err(ScenarioError::UnknownKey {
                    key: section.get_ref().to_string(),
                    origin: line(),
                });
            };
            for (name, value) in table {
                let key = format!("{}.{}", section.get_ref(), name.get_ref());
                let origin = format!("line {}", line_of(text, name.span().start));
                let v = value_of(value.get_ref());
                scenario.apply(&key, v, &describe(value.get_ref()), origin)?;
            }
        }
        Ok(())
    }

    /// Applies `--set key=value` overrides in order; the value is TOML (`1.5`, `"PI"`)
    /// or, for convenience, a bare word taken as a string (`controller.law=PI`).
    pub fn apply_overrides<S: AsRef<str>>(&mut self, overrides: &[S]) -> Result<(), ScenarioError> {
        for o in overrides {
            let o = o.as_ref();
            let Some((key, raw)) = o.split_once('=') else {
                return Err(ScenarioError::BadOverride(o.into()));
            };
            let (key, raw) = (key.trim(), raw.trim());
            let parsed = DeValue::parse(raw).ok();
            let value = match parsed.as_ref().map(|p| p.get_ref()) {
                Some(v) => value_of(v),
                None => Some(Value::Text(raw.into())),
            };
            // A bare word that happens to parse as a number stays a number; anything
            // that is not TOML is taken as text.
            self.apply(key, value, raw, "--set".into())?;
        }
        Ok(())
    }

    fn apply(
        &mut self,
        key: &str,
        value: Option<Value>,
        written: &str,
        origin: String,
    ) -> Result<(), ScenarioError> {
        let Some(spec) = spec(key) else {
            return Err(ScenarioError::UnknownKey {
                key: key.into(),
                origin,
            });
        };
        match value {
            Some(v) if spec.kind.check(&v) => {
                (spec.set)(self, &v);
                Ok(())
            }
            _ => Err(ScenarioError::BadValue {
                key: key.into(),
                origin,
                value: written.into(),
                allowed: spec.kind.allowed(),
            }),
        }
    }

    /// The value of a key, as [`KEYS`] describes it.
    pub fn get(&self, key: &str) -> Option<Value> {
        spec(key).map(|s| (s.get)(self))
    }

    /// The complete scenario as commented TOML: every key, its value, what it means
    /// and what it allows. [`Scenario::from_toml_str`] reads it back to `self`.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# bowlsand scenario: {}", self.description);
        let _ = writeln!(
            out,
            "# Every key is listed; a file may give any subset (the rest take these defaults)."
        );
        let mut section = "";
        for k in KEYS {
            let (sec, name) = k.key.split_once('.').unwrap_or(("", k.key));
            if sec != section {
                let _ = writeln!(out, "\n[{sec}]");
                section = sec;
            }
            let _ = writeln!(out, "# {} — {}", k.doc, k.kind.allowed());
            let _ = writeln!(out, "{name} = {}", (k.get)(self).to_toml());
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn show_then_parse_gives_the_same_scenario() {
        // Property: the file `scenario show` writes reads back to the same scenario,
        // for the default and for one with every kind of key changed.
        let d = Scenario::default();
        assert_eq!(Scenario::from_toml_str(&d.to_toml()).unwrap(), d);
        let mut s = d.clone();
        s.apply_overrides(&[
            "controller.law=FOPI",
            "controller.tau_s=1.5",
            "trajectory.kind=passes:3",
            "true_bowl.seed=42",
            "scenario.name=\"x y\"",
            "tool.kind=btu",
        ])
        .unwrap();
        assert_eq!(s.controller.law, LawKind::Fopi);
        assert_eq!(s.trajectory, TrajectoryKind::Passes(3));
        assert_eq!(Scenario::from_toml_str(&s.to_toml()).unwrap(), s);
    }

    #[test]
    fn errors_name_the_key_its_line_the_value_and_the_range() {
        // Property: unknown keys and out-of-range values are refused with where and why.
        let e = Scenario::from_toml_str("[controller]\ntau_s = 2.0\ncolour = 3\n").unwrap_err();
        assert_eq!(
            e,
            ScenarioError::UnknownKey {
                key: "controller.colour".into(),
                origin: "line 3".into()
            }
        );
        let e = Scenario::from_toml_str("[controller]\n\nk_t = -1.0\n").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("controller.k_t") && m.contains("line 3") && m.contains("-1.0"),
            "{m}"
        );
        assert!(m.contains("from 0.001 to 100 N/mm"), "{m}");
        let e = Scenario::from_toml_str("[controller]\nlaw = \"PID\"\n").unwrap_err();
        assert!(
            e.to_string().contains("\"FO\", \"BW\", \"PI\", \"FOPI\""),
            "{e}"
        );
        let e = Scenario::from_toml_str("[trajectory]\nkind = \"passes:0\"\n").unwrap_err();
        assert!(e.to_string().contains("trajectory.kind"), "{e}");
        let e = Scenario::from_toml_str("[sim]\nseed = 1.5\n").unwrap_err();
        assert!(e.to_string().contains("whole number"), "{e}");
        let e = Scenario::from_toml_str("name = 3\n").unwrap_err();
        assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
        assert!(matches!(
            Scenario::from_toml_str("[bowl\n"),
            Err(ScenarioError::Syntax(_))
        ));
        let mut s = Scenario::default();
        let e = s.apply_overrides(&["controller.kp_p"]).unwrap_err();
        assert!(matches!(e, ScenarioError::BadOverride(_)));
        let e = s.apply_overrides(&["controller.kp_p=nan"]).unwrap_err();
        assert!(e.to_string().contains("--set"), "{e}");
        // The name becomes a directory under runs/: a path is refused, not followed.
        for bad in ["../../etc", "a/b", "..", ""] {
            let e = Scenario::from_toml_str(&format!("[scenario]\nname = \"{bad}\"\n"))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("scenario.name") && e.contains("directory name"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn the_calibration_file_reads_and_changes_the_cell() {
        // Property: the compiled-in fit is a valid partial scenario of `[cell]` keys.
        let mut s = Scenario::uncalibrated();
        s.overlay(CELL_CALIBRATION_TOML).unwrap();
        assert_eq!(s.controller, Scenario::uncalibrated().controller);
        assert_eq!(s, Scenario::default());
    }

    #[test]
    fn every_key_is_unique_and_readable() {
        // Property: the key table has no duplicates and each default passes its own check.
        let d = Scenario::default();
        for (i, k) in KEYS.iter().enumerate() {
            assert!(KEYS[..i].iter().all(|o| o.key != k.key), "{}", k.key);
            assert!(k.kind.check(&(k.get)(&d)), "{} default", k.key);
        }
    }
}
