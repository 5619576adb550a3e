//! Rigid-body dynamics of a six-joint arm: inverse and forward dynamics, the mass and
//! Coriolis matrices, the gravity vector, the parameter regressor, identification and
//! sensorless force estimation (thesis §4.5, DESIGN §4 "Dynamics").
//!
//! # Model
//!
//! The joint-space equation of motion follows thesis Eq. 4.31, written with the
//! physically consistent signs and the rotor term the right way up:
//!
//! ```text
//! (M(q) + M_r) q̈ + C(q, q̇) q̇ + g(q) + B q̇ + F_c sgn(q̇) = τ_motor + Jᵀ(q) F_ext
//! τ_motor = Gᵀ K V            (G = R·C_m, per joint K·r·V without couplings)
//! M_r     = Gᵀ diag(I_rotor) G (per joint I_rotor·r² without couplings)
//! ```
//!
//! `M` is the rigid-body mass matrix, `C` the Coriolis/centrifugal matrix in Christoffel
//! form (Eq. 4.41, so `Ṁ − 2C` is skew-symmetric), `g` the gravity torques, `B` and `F_c`
//! the viscous and Coulomb friction (Eq. 4.43–4.44), `K` the voltage → motor-torque gain,
//! `R` the gear ratios and `C_m` the arm's motor coupling (on the A465 joint 3's motor also
//! turns with joint 2), and `F_ext` the wrench the environment applies to the tool, at the
//! tool point, in the world frame. The thesis prints the rotor term as `I_m/r²` and the
//! voltage term as `KV/r`; with `r` = motor turns per joint turn both are `·r²` and `·r`
//! (a motor behind a 100:1 gear looks 10⁴ times heavier at the joint), which is what we
//! use. Rotor gyroscopic torques are neglected (the usual assumption for high ratios).
//!
//! The wrench the tool applies to the workpiece, the sign DESIGN §3 and the force sensor
//! use, is `−F_ext`; [`force_estimation`] reports both.
//!
//! # Units and frames
//!
//! The API keeps DESIGN §3's millimetres for lengths in the model ([`LinkInertia::com_mm`]);
//! the algorithms work in SI internally (metres, kg, kg·m², m/s²) and take user-space joint
//! angles in rad, speeds in rad/s, accelerations in rad/s², and return torques in N·m.
//! Forces are N, moments N·m. Link `i`'s inertia is given in Craig DH frame `i` (the frame
//! joint `i` turns about its z axis, after it turns), the payload's in the flange frame.
//! Gravity points along −z of the world (z up); the arm's Base transform is respected.
//!
//! # Algorithms
//!
//! Free functions over an [`ArmDynamics`] (model compiled to SI once) and stack-only
//! workspaces: nothing here allocates per call except identification. Inverse dynamics is
//! recursive Newton–Euler in link frames ([`mod@rnea`]), the mass matrix is composite rigid
//! body in link frames ([`mod@crba`]), forward dynamics a Cholesky solve of `M + M_r`
//! ([`forward`]).
//!
//! # The A465 inertial preset (README paragraph)
//!
//! CRS publishes no inertial data for the A465 in a usable form and the thesis's
//! Appendix B expressions are not reliable, so bowlsand ships *assumed* values
//! ([`DynamicModel::crs_a465`]): the arm totals 31 kg as the CRS datasheet states, of which
//! about 8 kg is the fixed base and 23 kg moves (link masses 8.0, 6.0, 5.2, 2.2, 1.2 and
//! 0.4 kg, chosen from the arm's proportions and where its motors sit); each link's centre
//! of mass and inertia come from solid cylinders and boxes of the arm's visible dimensions
//! (304.8 mm upper arm, 330.2 mm forearm, 76.2 mm wrist to flange); rotor inertias, friction
//! and the C500C amplifier gain are typical values for small DC servo motors behind 100:1
//! harmonic drives. The default tool is the thesis's: a JR3 force sensor (0.28 kg), an
//! adapter plate (assumed 0.15 kg) and a 3-inch pneumatic orbital sander (about 0.6 kg),
//! 1.03 kg in all against the arm's 2 kg rating. Every value is an assumption documented
//! where it is set (`dynamics/preset.rs`); replace them with a TOML file
//! ([`dynamic_model_from_toml`]) or by identification ([`identification`]).
//!
//! # Performance (README paragraph)
//!
//! Per call on the A465 preset, no heap allocation (a counting-allocator test proves it),
//! criterion medians on the project's 2-vCPU VM in a quiet phase (`cargo bench -p arm
//! --bench dynamics -- --warm-up-time 1 --measurement-time 3`), with instructions per call
//! from valgrind (`examples/dynamics_count.rs`, the peers' method) beside Pinocchio 4.1's
//! figures from `shared/peers/README.md`:
//!
//! | call | bowlsand | instructions | Pinocchio 4.1 C++ (peers README, another sitting) | instructions |
//! |---|---|---|---|---|
//! | inverse dynamics, RNEA | 0.25–0.29 µs | 3 165 | 0.70 µs | 5 973 |
//! | mass matrix, CRBA | 0.29 µs | 3 051 | 0.33 µs | 5 645 |
//! | forward dynamics (CRBA + RNEA + Cholesky; Pinocchio: ABA) | 0.60 µs | 6 301 | 1.58 µs | 13 808 |
//! | gravity vector | 0.26 µs | 3 205 | | |
//! | Coriolis matrix (Christoffel) | 1.6 µs | | | |
//! | regressor 6 × 78 | 1.7 µs | | | |
//! | force-estimator step (incl. Jacobian SVD check) | 3.2 µs | | | |
//!
//! Six libm `sin_cos` pairs, which every call needs, take 53 ns of that. Wall-clock figures
//! on this VM drift by up to 1.8× between minutes (other builds share the two cores);
//! the instruction counts do not.

pub mod crba;
pub mod file;
pub mod force_estimation;
pub mod forward;
pub mod identification;
pub mod inertia;
pub mod preset;
pub mod regressor;
pub mod rnea;

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::model::{Frame, JOINT_COUNT, JointVector, SerialArm};

pub use crba::{coriolis_matrix, mass_matrix, mass_matrix_derivatives};
pub use file::{DynamicsFileError, dynamic_model_from_toml, dynamic_model_to_toml};
pub use force_estimation::{ForceEstimate, ForceEstimator};
pub use forward::{forward_dynamics, inertia_and_bias, kinetic_energy, potential_energy};
pub use inertia::{Axis, BodyParameters, LinkInertia};
pub use regressor::{
    PARAMETER_COUNT, ParameterVector, Regressor, parameter_names, parameter_vector, regressor,
};
pub use rnea::{friction_torques, gravity_torques, inverse_dynamics, rnea};

/// Standard gravity, m/s² (the default of [`DynamicModel::gravity_m_s2`]).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Why a dynamics model or an input was rejected, or a computation could not answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A model parameter is out of its allowed range.
    #[error("{what} of {body} {index} is {value}, allowed {allowed}")]
    InvalidParameter {
        /// "link", "joint" or "payload".
        body: &'static str,
        /// 1-based link or joint number (1 for the payload).
        index: usize,
        /// Which parameter, e.g. "mass_kg".
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// An input value is NaN or infinite.
    #[error("{what} of joint {joint} is {value}, allowed a finite number")]
    NonFiniteInput {
        /// Which input, e.g. "joint angle".
        what: &'static str,
        /// 1-based joint number (or wrench component for wrenches).
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// An input list has the wrong length.
    #[error("{what}: expected {expected} numbers, found {found}")]
    WrongCount {
        /// Which input.
        what: &'static str,
        /// How many were expected.
        expected: usize,
        /// How many came.
        found: usize,
    },
    /// The result overflowed (inputs finite but so large that a torque is not).
    #[error("{what} is not finite (inputs too large)")]
    NonFiniteResult {
        /// Which result.
        what: &'static str,
    },
    /// A matrix that must be invertible is not (e.g. a massless chain's mass matrix,
    /// or the Jacobian at a singularity).
    #[error("{what} is singular: {detail}")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Where it failed.
        detail: String,
    },
    /// Identification could not produce an estimate.
    #[error("identification failed: {reason}")]
    Identification {
        /// Why.
        reason: String,
    },
}

/// True when every number is finite. `x·0` is ±0 for finite `x` and NaN otherwise, so
/// one sum of products answers for all of them without a branch per entry (the checks
/// run on every call of the real-time algorithms).
#[inline(always)]
pub(crate) fn all_finite(xs: &[f64]) -> bool {
    let mut probe = 0.0;
    for x in xs {
        probe += x * 0.0;
    }
    probe == 0.0
}

/// Checks that every entry of a joint vector is finite; `what` names it in the error.
#[inline]
pub fn check_finite(what: &'static str, v: &JointVector) -> Result<(), DynamicsError> {
    if all_finite(v.as_slice()) {
        return Ok(());
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(DynamicsError::NonFiniteInput {
                what,
                joint: i + 1,
                value: *x,
            });
        }
    }
    Ok(())
}

/// A joint vector from a slice of exactly six finite numbers.
pub fn joint_vector_from_slice(
    what: &'static str,
    values: &[f64],
) -> Result<JointVector, DynamicsError> {
    if values.len() != JOINT_COUNT {
        return Err(DynamicsError::WrongCount {
            what,
            expected: JOINT_COUNT,
            found: values.len(),
        });
    }
    let v = JointVector::from_column_slice(values);
    check_finite(what, &v)?;
    Ok(v)
}

/// A wrench at the tool point in the world frame: force in N, moment in N·m.
///
/// As an argument of [`inverse_dynamics`] and [`forward_dynamics`] it is the wrench the
/// *environment applies to the tool* (`F_ext`, so `τ −= Jᵀ F_ext`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wrench {
    /// Force, N, world frame.
    pub force_n: Vector3<f64>,
    /// Moment about the tool point, N·m, world frame.
    pub torque_nm: Vector3<f64>,
}

impl Wrench {
    /// No force, no moment.
    pub fn zero() -> Self {
        Self {
            force_n: Vector3::zeros(),
            torque_nm: Vector3::zeros(),
        }
    }

    /// A pure force at the tool point, N.
    pub fn force(force_n: Vector3<f64>) -> Self {
        Self {
            force_n,
            torque_nm: Vector3::zeros(),
        }
    }

    /// The six numbers `Fx Fy Fz Mx My Mz`.
    pub fn to_array(&self) -> [f64; 6] {
        let (f, m) = (&self.force_n, &self.torque_nm);
        [f.x, f.y, f.z, m.x, m.y, m.z]
    }

    /// Fails with the component number (1–6) of a non-finite entry.
    pub fn check_finite(&self) -> Result<(), DynamicsError> {
        for (i, x) in self.to_array().iter().enumerate() {
            if !x.is_finite() {
                return Err(DynamicsError::NonFiniteInput {
                    what: "external wrench component (Fx Fy Fz Mx My Mz)",
                    joint: i + 1,
                    value: *x,
                });
            }
        }
        Ok(())
    }
}

impl std::ops::Neg for Wrench {
    type Output = Wrench;
    fn neg(self) -> Wrench {
        Wrench {
            force_n: -self.force_n,
            torque_nm: -self.torque_nm,
        }
    }
}

/// Which terms of the equation of motion an algorithm includes besides the rigid
/// bodies' inertia and Coriolis terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Effects {
    /// Gravity `g(q)`.
    pub gravity: bool,
    /// Reflected rotor inertia `M_r q̈`.
    pub rotor_inertia: bool,
    /// Viscous and Coulomb friction `B q̇ + F_c sgn(q̇)`.
    pub friction: bool,
}

impl Effects {
    /// Rigid bodies with gravity: what `bowlsand dyn rnea` prints.
    pub const RIGID_BODY: Effects = Effects {
        gravity: true,
        rotor_inertia: false,
        friction: false,
    };
    /// Everything: the model of thesis Eq. 4.31.
    pub const ALL: Effects = Effects {
        gravity: true,
        rotor_inertia: true,
        friction: true,
    };
    /// Rigid bodies and rotors, no gravity, no friction: a conservative free system.
    pub const INERTIAL: Effects = Effects {
        gravity: false,
        rotor_inertia: true,
        friction: false,
    };
}

/// Motor and gear of one joint (thesis Eq. 4.31, 4.39, 4.43, 4.44). The gear ratio is
/// not repeated here: it is the arm's [`Transmission`](crate::model::Transmission).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointDrive {
    /// Inertia of the motor rotor (plus wave generator) about its own axis, kg·m²,
    /// motor side; the joint sees `I_rotor · r²`.
    pub rotor_inertia_kg_m2: f64,
    /// Viscous friction, joint side, N·m·s/rad.
    pub viscous_nm_s_per_rad: f64,
    /// Coulomb friction, joint side, N·m.
    pub coulomb_nm: f64,
    /// Motor torque per commanded volt `K`, N·m/V (the joint sees `K·r·V`).
    pub torque_per_volt_nm_per_v: f64,
    /// Largest commanded voltage magnitude, V (sets the URDF effort limit `K·|r|·V`).
    pub voltage_limit_v: f64,
}

impl JointDrive {
    fn validate(&self, joint: usize) -> Result<(), DynamicsError> {
        let bad = |what, value, allowed| DynamicsError::InvalidParameter {
            body: "joint",
            index: joint,
            what,
            value,
            allowed,
        };
        for (what, value) in [
            ("rotor_inertia_kg_m2", self.rotor_inertia_kg_m2),
            ("viscous_nm_s_per_rad", self.viscous_nm_s_per_rad),
            ("coulomb_nm", self.coulomb_nm),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(what, value, "a finite number ≥ 0"));
            }
        }
        let k = self.torque_per_volt_nm_per_v;
        if !(k.is_finite() && k != 0.0) {
            return Err(bad(
                "torque_per_volt_nm_per_v",
                k,
                "a finite non-zero number",
            ));
        }
        let v = self.voltage_limit_v;
        if !(v.is_finite() && v > 0.0) {
            return Err(bad("voltage_limit_v", v, "a finite number above 0"));
        }
        Ok(())
    }
}

/// The inertial description of an arm, kept apart from its geometry ([`SerialArm`]).
///
/// Link `i` (1-based) is the body that joint `i` turns, with its inertia in Craig DH
/// frame `i`; the payload (sensor, adapter, tool) is rigid on the flange, inertia in the
/// flange frame.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicModel {
    /// Links 1–6.
    pub links: [LinkInertia; JOINT_COUNT],
    /// Drives of joints 1–6.
    pub joints: [JointDrive; JOINT_COUNT],
    /// Rigid payload on the flange (flange frame).
    pub payload: LinkInertia,
    /// Magnitude of gravity, m/s² (world −z).
    pub gravity_m_s2: f64,
}

impl DynamicModel {
    /// Checks every parameter; the error names the body, its number and the value.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        for (i, l) in self.links.iter().enumerate() {
            l.validate("link", i + 1)?;
        }
        for (i, j) in self.joints.iter().enumerate() {
            j.validate(i + 1)?;
        }
        self.payload.validate("payload", 1)?;
        let g = self.gravity_m_s2;
        if !(g.is_finite() && g >= 0.0) {
            return Err(DynamicsError::InvalidParameter {
                body: "model",
                index: 1,
                what: "gravity_m_s2",
                value: g,
                allowed: "a finite number ≥ 0",
            });
        }
        Ok(())
    }

    /// The same model with another payload on the flange.
    pub fn with_payload(&self, payload: LinkInertia) -> Self {
        Self {
            payload,
            ..self.clone()
        }
    }

    /// Total moving mass (links and payload), kg.
    pub fn moving_mass_kg(&self) -> f64 {
        self.links.iter().map(|l| l.mass_kg).sum::<f64>() + self.payload.mass_kg
    }
}

/// Constant geometry of one joint in SI, from the arm's Craig DH link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointGeometry {
    pub(crate) cos_alpha: f64,
    pub(crate) sin_alpha: f64,
    /// Origin of frame i in frame i−1, m: `(a, −sin α · d, cos α · d)`, independent of θ.
    pub(crate) origin_m: Vector3<f64>,
    /// δ: kinematic = user + δ, rad.
    pub(crate) offset_rad: f64,
}

/// A [`DynamicModel`] compiled against its [`SerialArm`] into the SI quantities the
/// algorithms use (Pinocchio's "model"): build once, share freely, never changes.
#[derive(Clone, Debug)]
pub struct ArmDynamics {
    pub(crate) arm: SerialArm,
    pub(crate) model: DynamicModel,
    pub(crate) joints: [JointGeometry; JOINT_COUNT],
    /// Link parameters about their frame origins, SI; the payload is merged into link 6.
    pub(crate) bodies: [BodyParameters; JOINT_COUNT],
    /// `M_r = Gᵀ diag(I_rotor) G`, kg·m².
    pub(crate) rotor_matrix: Matrix6<f64>,
    /// `Gᵀ diag(K)`: joint torque per commanded volt.
    pub(crate) torque_per_volt: Matrix6<f64>,
    /// Its inverse.
    pub(crate) volt_per_torque: Matrix6<f64>,
    pub(crate) viscous: JointVector,
    pub(crate) coulomb: JointVector,
    /// Gravity acceleration vector in DH frame 0 (after Base·Shoulder), m/s².
    pub(crate) gravity_frame0: Vector3<f64>,
    /// World ← frame 0 rotation.
    pub(crate) world_from_frame0: Matrix3<f64>,
    /// Frame 0 origin in the world, m.
    pub(crate) frame0_origin_m: Vector3<f64>,
    /// The tool point in DH frame 6, m.
    pub(crate) tool_point_in_6_m: Vector3<f64>,
}

impl ArmDynamics {
    /// Validates `model` and compiles it for `arm`.
    pub fn new(arm: &SerialArm, model: &DynamicModel) -> Result<Self, DynamicsError> {
        model.validate()?;
        let joints = std::array::from_fn(|i| {
            let l = &arm.links()[i];
            let (sa, ca) = l.alpha_rad.sin_cos();
            let d = l.d_mm * inertia::M_PER_MM;
            JointGeometry {
                cos_alpha: ca,
                sin_alpha: sa,
                origin_m: Vector3::new(l.a_mm * inertia::M_PER_MM, -sa * d, ca * d),
                offset_rad: arm.joint_offsets_rad()[i],
            }
        });
        let flange = Frame::from_pose(arm.flange());
        let mut links = model.links;
        links[5] = links[5].combined(&model.payload.transformed(&flange));
        let bodies = links.map(|l| l.body_parameters());
        // G = diag(r)·C: motor shaft angle = r_i Σ_j C_ij q_j.
        let t = arm.transmission();
        let g = Matrix6::from_fn(|i, j| t.gear_ratio[i] * t.coupling[(i, j)]);
        let rotor = Matrix6::from_diagonal(&JointVector::from_fn(|i, _| {
            model.joints[i].rotor_inertia_kg_m2
        }));
        let rotor_matrix = g.transpose() * rotor * g;
        let k = Matrix6::from_diagonal(&JointVector::from_fn(|i, _| {
            model.joints[i].torque_per_volt_nm_per_v
        }));
        let torque_per_volt = g.transpose() * k;
        let volt_per_torque = torque_per_volt
            .try_inverse()
            .ok_or(DynamicsError::Singular {
                what: "voltage-to-torque map",
                detail: "gear ratios, coupling and gains give no inverse".into(),
            })?;
        let prefix = &arm.prefix;
        let gravity_world = Vector3::new(0.0, 0.0, -model.gravity_m_s2);
        let suffix = &arm.suffix;
        Ok(Self {
            arm: arm.clone(),
            model: model.clone(),
            joints,
            bodies,
            rotor_matrix,
            torque_per_volt,
            volt_per_torque,
            viscous: JointVector::from_fn(|i, _| model.joints[i].viscous_nm_s_per_rad),
            coulomb: JointVector::from_fn(|i, _| model.joints[i].coulomb_nm),
            gravity_frame0: prefix.rotation.tr_mul(&gravity_world),
            world_from_frame0: prefix.rotation,
            frame0_origin_m: prefix.translation * inertia::M_PER_MM,
            tool_point_in_6_m: suffix.translation * inertia::M_PER_MM,
        })
    }

    /// The CRS A465 (no tool frame) with the assumed inertial preset and its default
    /// payload ([`DynamicModel::crs_a465`]).
    pub fn crs_a465() -> Self {
        Self::new(&SerialArm::crs_a465(), &DynamicModel::crs_a465())
            .expect("the A465 preset is valid")
    }

    /// The arm geometry this model was compiled for.
    pub fn arm(&self) -> &SerialArm {
        &self.arm
    }

    /// The inertial model this was compiled from.
    pub fn model(&self) -> &DynamicModel {
        &self.model
    }

    /// Link parameters about their DH frame origins in SI (payload merged into link 6).
    pub fn body_parameters(&self) -> &[BodyParameters; JOINT_COUNT] {
        &self.bodies
    }

    /// Reflected rotor inertia `M_r = Gᵀ diag(I_rotor) G`, kg·m² (diagonal `I_rotor r²`
    /// when joints are uncoupled; the A465's joint-2/3 coupling adds off-diagonal terms).
    pub fn rotor_inertia_matrix(&self) -> &Matrix6<f64> {
        &self.rotor_matrix
    }

    /// Joint torques of commanded voltages, N·m: `τ = Gᵀ K V` (per joint `K·r·V`).
    pub fn joint_torque_from_voltage(&self, volts: &JointVector) -> JointVector {
        self.torque_per_volt * volts
    }

    /// Commanded voltages that produce joint torques `τ`, V (inverse of
    /// [`ArmDynamics::joint_torque_from_voltage`]).
    pub fn voltage_from_joint_torque(&self, torque_nm: &JointVector) -> JointVector {
        self.volt_per_torque * torque_nm
    }
}
