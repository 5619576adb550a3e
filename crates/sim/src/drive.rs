//! The joint drives between the amplifiers and the links: motor rotor, harmonic-drive
//! compliance, friction, amplifier, and the arm's own position servo (a model; the
//! state lives in [`crate::plant::PlantState`]).
//!
//! # Model (per joint i, all quantities in *joint units*)
//!
//! The motor angle is written in joint units, `ψᵢ = (motor shaft angle)ᵢ / rᵢ`, so a
//! rigid gear would give `ψ = C q` (C: the arm's motor coupling, identity except
//! `C₃₂ = 1/r₃` on the A465, [`arm::model::Transmission`]). The harmonic drive's
//! flexspline is a torsional spring and damper between motor and link:
//!
//! ```text
//! δ   = ψ − C q                                   gear deflection, rad
//! τ_s = k ∘ δ + d ∘ (ψ̇ − C q̇)                     torque the gear passes to the link side, N·m
//! J_m ψ̈ = u − τ_s − f(ψ̇)                          motor side, J_m = I_rotor·r², u = K·r·V
//! M(q) q̈ + c(q, q̇) + g(q) = Cᵀ τ_s + Jᵀ F_ext     link side (arm::dynamics, rigid links + tool)
//! f(ω) = B ω + F_c · ω/√(ω² + ω_ε²)               viscous + regularised Coulomb friction
//! ```
//!
//! In the rigid limit (k → ∞) this is thesis Eq. 4.31 as the `arm` crate writes it:
//! `Cᵀ diag(J_m) C = Gᵀ diag(I_rotor) G = M_r` and `Cᵀ (K r V) = Gᵀ K V`
//! ([`arm::dynamics::ArmDynamics::joint_torque_from_voltage`]). Friction sits on the motor
//! side, where a harmonic drive's wave-generator bearing and tooth mesh put most of it;
//! it uses the `arm` preset's viscous and Coulomb values (given joint side), which differ
//! from the rigid model's joint-side friction only through the 1 % coupling of joint 3.
//!
//! **Regularised Coulomb friction.** `ω/√(ω² + ω_ε²)` is smooth, odd and bounded, and it
//! tends to sgn(ω) for |ω| ≫ ω_ε. Its slope `F_c/ω_ε` at rest is stiff, so the
//! integrator treats friction *linearly implicitly* (its tangent enters the step's
//! matrix), which keeps a small ω_ε (10⁻³ rad/s at the joint, 0.1 rad/s at the motor)
//! stable at any step. Below ω_ε a joint under a load `τ < F_c` creeps at
//! `ω ≈ ω_ε·τ/√(F_c² − τ²)` instead of sticking: under a servo this is invisible.
//!
//! **Amplifiers**: `u = K·r·V` with `V` saturated at ±10 V ([`hw::MAX_MOTOR_VOLTAGE`]).
//!
//! **Position mode** (what a modern arm's own controller does): a motor-side PD with
//! gravity feed-forward, `u = K_p (C q_ref − ψ) − K_d ψ̇ + C⁻ᵀ g(C⁻¹ψ)`, saturated at
//! the amplifier limit `|K r|·10 V`. Gains from a bandwidth and damping ratio over the
//! joint's inertia at the ready position: `K_p = J ω²`, `K_d = 2 ζ ω J`,
//! `J = M_ii(q_ready) + J_m,i`.
//!
//! # Parameter choice (A465: CSF-20-class gears on joints 1–3, CSF-14-class on 4–6)
//!
//! Harmonic Drive catalogues give the torsional stiffness of a cup-type gear in three
//! load ranges (K₁ < K₂ < K₃); for size 20 at ratio ≥ 80 they are of order
//! 1.3–2.5·10⁴ N·m/rad, for size 14 about 0.3–0.6·10⁴ N·m/rad. The A465's shoulder
//! joints carry up to 80 N·m (10 V × 0.08 N·m/V × 100) and its wrist 20 N·m, which is
//! what sizes 20 and 14 are rated for. We take the mid-range values
//! **k = 2.0·10⁴ N·m/rad (joints 1–3) and 5.0·10³ N·m/rad (joints 4–6)**: 50 N·m of
//! gravity at the shoulder deflects the gear by 2.5 mrad, 1.5 mm at the tool.
//! Damping: flexspline structural damping gives loss factors of a few percent; we take
//! `d = 2·ζ_g·k/ω_lock` with `ζ_g = 0.05` and `ω_lock = √(k/J_m)` the mode of the motor
//! against a locked link (about 410 rad/s, 65 Hz, on every joint of the preset), i.e.
//! **d = 4.9 N·m·s/rad (joints 1–3) and 1.2 N·m·s/rad (joints 4–6)**.
//! The stiffest mode is the tool-roll joint's motor against the light tool
//! (`√(k(1/J_link + 1/J_m))` ≈ 2300 rad/s, 360 Hz); the step treats the gear springs
//! implicitly, so it stays stable and accurate in the band that matters (see
//! [`crate::plant`]).

use arm::dynamics::ArmDynamics;
use arm::model::{JOINT_COUNT, JointVector};
use nalgebra::Matrix6;

use crate::error::{SimError, check_range};

/// One joint's harmonic-drive compliance and friction regularisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearCompliance {
    /// Torsional stiffness k between motor (joint units) and link, N·m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Torsional damping d in parallel with it, N·m·s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Regularisation speed ω_ε of the Coulomb friction, joint units, rad/s.
    pub coulomb_velocity_rad_s: f64,
}

/// Gear compliance of the A465 (module docs: CSF-20-class on joints 1–3, CSF-14-class on
/// joints 4–6, ζ_g = 0.05 against the locked link, ω_ε = 10⁻³ rad/s).
pub fn a465_gears() -> [GearCompliance; JOINT_COUNT] {
    let g = |k: f64, d: f64| GearCompliance {
        stiffness_nm_per_rad: k,
        damping_nm_s_per_rad: d,
        coulomb_velocity_rad_s: 1e-3,
    };
    [
        g(2.0e4, 4.9),
        g(2.0e4, 4.9),
        g(2.0e4, 4.9),
        g(5.0e3, 1.2),
        g(5.0e3, 1.2),
        g(5.0e3, 1.2),
    ]
}

/// The arm's own joint-position servo (used by [`hw::ArmCommand::Position`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionServo {
    /// Closed-loop natural frequency per joint, Hz.
    pub bandwidth_hz: f64,
    /// Damping ratio (1 = critically damped).
    pub damping_ratio: f64,
}

impl Default for PositionServo {
    /// 15 Hz, critically damped: a stiff industrial joint servo, well below the gears'
    /// 65 Hz locked-link mode.
    fn default() -> Self {
        Self {
            bandwidth_hz: 15.0,
            damping_ratio: 1.0,
        }
    }
}

/// The drives of all six joints compiled against the arm (constant during a run).
#[derive(Clone, Debug)]
pub struct DriveModel {
    /// Motor coupling `C` (ψ = C q for a rigid gear).
    pub(crate) coupling: Matrix6<f64>,
    /// `C`'s non-zero entries, for the plant's products with it every step.
    pub(crate) coupling_rows: SparseRows,
    /// `C⁻¹`.
    pub(crate) coupling_inverse: Matrix6<f64>,
    /// Motor inertia in joint units `J_m = I_rotor r²`, kg·m².
    pub(crate) motor_inertia: JointVector,
    /// Joint-unit torque per volt `K r`, N·m/V (signed by the gear ratio).
    pub(crate) torque_per_volt: JointVector,
    /// Largest commanded voltage, V.
    pub(crate) voltage_limit: JointVector,
    pub(crate) viscous: JointVector,
    pub(crate) coulomb: JointVector,
    pub(crate) coulomb_velocity: JointVector,
    pub(crate) stiffness: JointVector,
    pub(crate) damping: JointVector,
    /// Position-servo gains, N·m/rad and N·m·s/rad (joint units, motor side).
    pub(crate) servo_kp: JointVector,
    pub(crate) servo_kd: JointVector,
}

/// A 6×6 matrix by rows, only its non-zero entries, each row's in column order. The
/// motor coupling `C` is the identity plus one entry on the A465, and the plant's four
/// products with it run every physics step; over the non-zero entries, in the order a
/// dense product adds them, each product gives the dense one's bits (the skipped terms
/// are exact zeros).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SparseRows {
    /// Row i's entries `(column, value)`, the first `len[i]` used.
    entries: [[(usize, f64); JOINT_COUNT]; JOINT_COUNT],
    len: [usize; JOINT_COUNT],
}

impl SparseRows {
    fn new(m: &Matrix6<f64>) -> Self {
        let mut rows = Self {
            entries: [[(0, 0.0); JOINT_COUNT]; JOINT_COUNT],
            len: [0; JOINT_COUNT],
        };
        for i in 0..JOINT_COUNT {
            for j in 0..JOINT_COUNT {
                if m[(i, j)] != 0.0 {
                    rows.entries[i][rows.len[i]] = (j, m[(i, j)]);
                    rows.len[i] += 1;
                }
            }
        }
        rows
    }

    #[inline]
    fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.entries[i][..self.len[i]]
    }

    /// `C x`.
    #[inline]
    pub(crate) fn mul(&self, x: &JointVector) -> JointVector {
        JointVector::from_fn(|i, _| self.row(i).iter().fold(0.0, |s, &(j, c)| s + c * x[j]))
    }

    /// `Cᵀ x`.
    #[inline]
    pub(crate) fn tr_mul(&self, x: &JointVector) -> JointVector {
        let mut y = JointVector::zeros();
        for k in 0..JOINT_COUNT {
            for &(i, c) in self.row(k) {
                y[i] += c * x[k];
            }
        }
        y
    }

    /// `Cᵀ diag(λ) C`.
    #[inline]
    pub(crate) fn congruence(&self, lambda: &JointVector) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        for k in 0..JOINT_COUNT {
            for &(i, ci) in self.row(k) {
                for &(j, cj) in self.row(k) {
                    m[(i, j)] += ci * (cj * lambda[k]);
                }
            }
        }
        m
    }
}

impl DriveModel {
    /// Compiles the drives: motor data from `dynamics`' model, compliance from `gears`,
    /// servo gains from `servo` at the arm's ready position. Every value is validated.
    pub fn new(
        dynamics: &ArmDynamics,
        gears: &[GearCompliance; JOINT_COUNT],
        servo: &PositionServo,
    ) -> Result<Self, SimError> {
        let arm = dynamics.arm();
        let t = arm.transmission();
        let coupling = t.coupling;
        let coupling_inverse = coupling.try_inverse().ok_or(SimError::InvalidParameter {
            name: "motor coupling matrix".into(),
            value: f64::NAN,
            allowed: "an invertible matrix",
        })?;
        for (i, g) in gears.iter().enumerate() {
            let j = i + 1;
            check_range(
                || format!("gear stiffness of joint {j} (N·m/rad)"),
                g.stiffness_nm_per_rad,
                1.0,
                1e9,
                "a finite number in [1, 1e9] N·m/rad",
            )?;
            check_range(
                || format!("gear damping of joint {j} (N·m·s/rad)"),
                g.damping_nm_s_per_rad,
                0.0,
                1e6,
                "a finite number in [0, 1e6] N·m·s/rad",
            )?;
            check_range(
                || format!("Coulomb regularisation speed of joint {j} (rad/s)"),
                g.coulomb_velocity_rad_s,
                1e-9,
                10.0,
                "a finite number in [1e-9, 10] rad/s",
            )?;
        }
        check_range(
            || "servo bandwidth (Hz)".into(),
            servo.bandwidth_hz,
            0.01,
            500.0,
            "a finite number in [0.01, 500] Hz",
        )?;
        check_range(
            || "servo damping ratio".into(),
            servo.damping_ratio,
            0.0,
            10.0,
            "a finite number in [0, 10]",
        )?;
        let model = dynamics.model();
        let ratio = t.gear_ratio;
        let motor_inertia =
            JointVector::from_fn(|i, _| model.joints[i].rotor_inertia_kg_m2 * ratio[i] * ratio[i]);
        let ready = arm::dynamics::mass_matrix(dynamics, arm.ready_position())?;
        let w = std::f64::consts::TAU * servo.bandwidth_hz;
        let total = JointVector::from_fn(|i, _| ready[(i, i)] + motor_inertia[i]);
        Ok(Self {
            coupling,
            coupling_rows: SparseRows::new(&coupling),
            coupling_inverse,
            motor_inertia,
            torque_per_volt: JointVector::from_fn(|i, _| {
                model.joints[i].torque_per_volt_nm_per_v * ratio[i]
            }),
            voltage_limit: JointVector::from_fn(|i, _| {
                model.joints[i].voltage_limit_v.min(hw::MAX_MOTOR_VOLTAGE)
            }),
            viscous: JointVector::from_fn(|i, _| model.joints[i].viscous_nm_s_per_rad),
            coulomb: JointVector::from_fn(|i, _| model.joints[i].coulomb_nm),
            coulomb_velocity: JointVector::from_fn(|i, _| gears[i].coulomb_velocity_rad_s),
            stiffness: JointVector::from_fn(|i, _| gears[i].stiffness_nm_per_rad),
            damping: JointVector::from_fn(|i, _| gears[i].damping_nm_s_per_rad),
            servo_kp: total.map(|j| j * w * w),
            servo_kd: total.map(|j| 2.0 * servo.damping_ratio * w * j),
        })
    }

    /// Motor inertia per joint in joint units, `I_rotor·r²`, kg·m².
    pub fn motor_inertia(&self) -> &JointVector {
        &self.motor_inertia
    }

    /// Joint-unit torque per volt `K·r`, N·m/V, signed by the gear ratio.
    pub fn torque_per_volt(&self) -> &JointVector {
        &self.torque_per_volt
    }

    /// Gear stiffness per joint, N·m/rad.
    pub fn stiffness(&self) -> &JointVector {
        &self.stiffness
    }

    /// Gear damping per joint, N·m·s/rad.
    pub fn damping(&self) -> &JointVector {
        &self.damping
    }

    /// Viscous friction per joint (motor side, joint units), N·m·s/rad.
    pub fn viscous(&self) -> &JointVector {
        &self.viscous
    }

    /// Coulomb friction per joint (motor side, joint units), N·m.
    pub fn coulomb(&self) -> &JointVector {
        &self.coulomb
    }

    /// Position-servo proportional gains, N·m/rad (joint units).
    pub fn servo_kp(&self) -> &JointVector {
        &self.servo_kp
    }

    /// Position-servo derivative gains, N·m·s/rad (joint units).
    pub fn servo_kd(&self) -> &JointVector {
        &self.servo_kd
    }

    /// The motor coupling `C` (ψ = C q for a rigid gear).
    pub fn coupling(&self) -> &Matrix6<f64> {
        &self.coupling
    }

    /// Friction torque `f(ω)` and its slope `f'(ω)` at motor speed `ω` (joint units) of
    /// joint `i` (module docs), N·m and N·m·s/rad.
    #[inline(always)]
    pub(crate) fn friction(&self, i: usize, omega: f64) -> (f64, f64) {
        let eps = self.coulomb_velocity[i];
        let s2 = omega * omega + eps * eps;
        let inv = 1.0 / s2.sqrt();
        let f = self.viscous[i] * omega + self.coulomb[i] * omega * inv;
        let slope = self.viscous[i] + self.coulomb[i] * eps * eps * inv / s2;
        (f, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_limit_reproduces_the_arm_crates_drive_terms() {
        // Protects the joint-unit motor model against thesis Eq. 4.31 as `arm` writes
        // it: Cᵀ diag(I r²) C = M_r and Cᵀ (K r ∘ V) = Gᵀ K V.
        let d = ArmDynamics::crs_a465();
        let m = DriveModel::new(&d, &a465_gears(), &PositionServo::default()).unwrap();
        let c = m.coupling();
        let rotor = c.transpose() * Matrix6::from_diagonal(m.motor_inertia()) * c;
        assert!((rotor - d.rotor_inertia_matrix()).amax() < 1e-12);
        let v = JointVector::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0);
        let ours = c.transpose() * m.torque_per_volt().component_mul(&v);
        assert!((ours - d.joint_torque_from_voltage(&v)).amax() < 1e-12);
    }

    #[test]
    fn regularised_coulomb_friction_is_odd_bounded_and_its_slope_is_exact() {
        // Protects the friction law and the tangent the implicit step uses.
        let d = ArmDynamics::crs_a465();
        let m = DriveModel::new(&d, &a465_gears(), &PositionServo::default()).unwrap();
        for w in [-1.0, -1e-3, -1e-5, 0.0, 2e-4, 0.5] {
            let (f, df) = m.friction(0, w);
            let (fm, _) = m.friction(0, -w);
            assert_eq!(f, -fm);
            assert!(f.abs() <= m.coulomb[0] + m.viscous[0] * w.abs() + 1e-12);
            let e = 1e-9;
            let numeric = (m.friction(0, w + e).0 - m.friction(0, w - e).0) / (2.0 * e);
            assert!(
                (numeric - df).abs() < 1e-4 * df.abs().max(1.0),
                "{w}: {numeric} vs {df}"
            );
        }
    }

    /// Property: the sparse products equal the dense ones bit for bit, on the A465's
    /// coupling and on sparse matrices with arbitrary entries.
    #[test]
    fn sparse_coupling_products_equal_the_dense_ones() {
        let d = ArmDynamics::crs_a465();
        let a465 = *DriveModel::new(&d, &a465_gears(), &PositionServo::default())
            .unwrap()
            .coupling();
        let mut g = arm::rng::SplitMix64::new(3);
        let mut cases = vec![a465];
        for _ in 0..50 {
            cases.push(Matrix6::from_fn(|_, _| {
                if g.next_f64() < 0.6 {
                    0.0
                } else {
                    g.uniform(-2.0, 2.0)
                }
            }));
        }
        for c in cases {
            let rows = SparseRows::new(&c);
            let x = JointVector::from_fn(|_, _| g.uniform(-3.0, 3.0));
            let lambda = JointVector::from_fn(|_, _| g.uniform(0.0, 5.0));
            assert_eq!(rows.mul(&x), c * x);
            assert_eq!(rows.tr_mul(&x), c.tr_mul(&x));
            let mut lc = c;
            for i in 0..JOINT_COUNT {
                for j in 0..JOINT_COUNT {
                    lc[(i, j)] *= lambda[i];
                }
            }
            assert_eq!(rows.congruence(&lambda), c.tr_mul(&lc));
        }
    }
}
