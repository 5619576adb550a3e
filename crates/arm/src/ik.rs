//! Closed-form inverse kinematics of the A465 geometry (thesis §4.3) with stance
//! selection (DESIGN §4).
//!
//! The solver applies to any [`SerialArm`] whose DH chain has the A465's shape: a
//! waist axis through the shoulder (α₀ = 0, α₁ = π/2), parallel shoulder and elbow
//! axes one upper arm `A2 = a₂` apart (α₂ = 0), a forearm offset `D4 = d₄` along the
//! wrist-roll axis (α₃ = −π/2) and a spherical wrist (α₄ = π/2, α₅ = −π/2), all
//! other lengths zero. Base, shoulder, flange and tool transforms are free.
//!
//! Derivation in kinematic angles θ, with the wrist centre `p` in the shoulder frame,
//! `r = c₁pₓ + s₁p_y` and `k₁ = A2 − D4 s₃`, `k₂ = D4 c₃`:
//! - θ₁ = atan2(p_y, pₓ) (Forward) or that + π (Back), Eq. 4.12–4.13;
//! - `r² + p_z² = A2² + D4² − 2 A2 D4 s₃` gives s₃, and c₃ = ±√(1 − s₃²);
//! - `r + i p_z = (c₂ + i s₂)(k₁ + i k₂)` gives θ₂ = atan2(p_z, r) − atan2(k₂, k₁);
//! - `R₃₆` pre-multiplied by `Rx(π/2)` is `Rz(θ₄)·Ry(−θ₅)·Rz(θ₆)`, a Z-Y-Z Euler
//!   product: its third column is (−c₄s₅, −s₄s₅, c₅) and third row (s₅c₆, −s₅s₆, c₅).
//!
//! The wrist centre and `R₃₆` come from the last DH frame `P⁻¹·T·S⁻¹` of the tool
//! pose `T = (R, t)` (P = base·shoulder, S = flange·tool). Its rotation and the
//! wrist centre's offset from `P⁻¹·t` depend on R alone: [`AnalyticIk::orient`]
//! computes them once per rotation ([`OrientedIk`]), and every solve — the whole-pose
//! [`AnalyticIk::solve`] included — goes through it, so there is one closed form.
//!
//! Labels: the elbow (at `A2(c₂, s₂)` in the arm plane) lies above the line from the
//! shoulder to the wrist centre when `r·c₃ < 0` (the signed distance of the elbow
//! from that line is `−A2 D4 c₃ r / |p|` in its vertical component), so Up takes
//! `c₃ = −sign(r)√(1 − s₃²)`. Flip means sin θ₅ < 0.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::math::{atan2, sin_cos};
use crate::model::{Frame, JOINT_COUNT, JointVector, SerialArm, wrap_angle};
use crate::pose::Pose;

/// A wrist centre within this distance of the joint-1 axis in both x and y (mm)
/// leaves joint 1 undetermined; the previous joint 1 is kept.
pub const SHOULDER_SINGULAR_MM: f64 = 0.001;
/// `|sin θ₅|` below this leaves θ₄ and θ₆ coupled; θ₅ is set to 0 (or π) and the
/// previous θ₄ is kept.
pub const WRIST_SINGULAR_SIN: f64 = 1e-10;
/// A wrist centre at most this far (mm) beyond full stretch (or inside the
/// innermost reach) is solved at the boundary; further is out of reach.
pub const REACH_TOLERANCE_MM: f64 = 0.05;

/// Which way the arm reaches: joint 1 towards the wrist centre or away from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reach {
    /// Kinematic θ₁ = atan2(p_y, pₓ) of the wrist centre.
    Forward,
    /// Kinematic θ₁ = atan2(p_y, pₓ) + π.
    Back,
}

/// Where the elbow sits relative to the shoulder–wrist line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// Above the line from the shoulder to the wrist centre.
    Up,
    /// Below it.
    Down,
}

/// Whether the wrist is flipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrist {
    /// sin(kinematic θ₅) ≥ 0.
    NoFlip,
    /// sin(kinematic θ₅) < 0.
    Flip,
}

/// One of the eight IK branches, written as three letters, e.g. `FUN`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Label {
    /// Forward or back.
    pub reach: Reach,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist not flipped or flipped.
    pub wrist: Wrist,
}

impl Label {
    /// The eight labels in the order solutions are reported:
    /// FUN, FUF, FDN, FDF, BUN, BUF, BDN, BDF.
    pub const ALL: [Label; 8] = {
        use Elbow::*;
        use Reach::*;
        use Wrist::*;
        const fn l(reach: Reach, elbow: Elbow, wrist: Wrist) -> Label {
            Label {
                reach,
                elbow,
                wrist,
            }
        }
        [
            l(Forward, Up, NoFlip),
            l(Forward, Up, Flip),
            l(Forward, Down, NoFlip),
            l(Forward, Down, Flip),
            l(Back, Up, NoFlip),
            l(Back, Up, Flip),
            l(Back, Down, NoFlip),
            l(Back, Down, Flip),
        ]
    };
}

impl Label {
    /// Position in [`Label::ALL`]: reach (Back 4), elbow (Down 2), wrist (Flip 1).
    #[inline]
    fn index(self) -> usize {
        4 * (self.reach == Reach::Back) as usize
            + 2 * (self.elbow == Elbow::Down) as usize
            + (self.wrist == Wrist::Flip) as usize
    }
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = if self.reach == Reach::Forward {
            'F'
        } else {
            'B'
        };
        let e = if self.elbow == Elbow::Up { 'U' } else { 'D' };
        let w = if self.wrist == Wrist::NoFlip {
            'N'
        } else {
            'F'
        };
        write!(f, "{r}{e}{w}")
    }
}

/// A choice of any subset of reach, elbow and wrist; `None` leaves that one free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Stance {
    /// Required reach, or free.
    pub reach: Option<Reach>,
    /// Required elbow, or free.
    pub elbow: Option<Elbow>,
    /// Required wrist, or free.
    pub wrist: Option<Wrist>,
}

impl Stance {
    /// Every choice free (`***`).
    pub const FREE: Stance = Stance {
        reach: None,
        elbow: None,
        wrist: None,
    };

    /// The stance that fixes all three choices to `label`'s.
    pub fn exactly(label: Label) -> Stance {
        Stance {
            reach: Some(label.reach),
            elbow: Some(label.elbow),
            wrist: Some(label.wrist),
        }
    }

    /// The first label of [`Label::ALL`] this stance admits: each free choice
    /// takes the first value (Forward, Up, NoFlip).
    fn first_admitted(&self) -> Label {
        Label {
            reach: self.reach.unwrap_or(Reach::Forward),
            elbow: self.elbow.unwrap_or(Elbow::Up),
            wrist: self.wrist.unwrap_or(Wrist::NoFlip),
        }
    }

    /// True when `label` satisfies every fixed choice.
    pub fn admits(&self, label: Label) -> bool {
        self.reach.is_none_or(|r| r == label.reach)
            && self.elbow.is_none_or(|e| e == label.elbow)
            && self.wrist.is_none_or(|w| w == label.wrist)
    }
}

impl fmt::Display for Stance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = match self.reach {
            Some(Reach::Forward) => 'F',
            Some(Reach::Back) => 'B',
            None => '*',
        };
        let e = match self.elbow {
            Some(Elbow::Up) => 'U',
            Some(Elbow::Down) => 'D',
            None => '*',
        };
        let w = match self.wrist {
            Some(Wrist::NoFlip) => 'N',
            Some(Wrist::Flip) => 'F',
            None => '*',
        };
        write!(f, "{r}{e}{w}")
    }
}

/// A stance string that is not three letters of `F|B|*`, `U|D|*`, `N|F|*`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("stance `{0}` is not three letters: reach F|B|*, elbow U|D|*, wrist N|F|*")]
pub struct StanceParseError(pub String);

impl FromStr for Stance {
    type Err = StanceParseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || StanceParseError(s.to_string());
        let &[c0, c1, c2] = s.as_bytes() else {
            return Err(bad());
        };
        let c = [c0 as char, c1 as char, c2 as char];
        let reach = match c[0].to_ascii_uppercase() {
            'F' => Some(Reach::Forward),
            'B' => Some(Reach::Back),
            '*' => None,
            _ => return Err(bad()),
        };
        let elbow = match c[1].to_ascii_uppercase() {
            'U' => Some(Elbow::Up),
            'D' => Some(Elbow::Down),
            '*' => None,
            _ => return Err(bad()),
        };
        let wrist = match c[2].to_ascii_uppercase() {
            'N' => Some(Wrist::NoFlip),
            'F' => Some(Wrist::Flip),
            '*' => None,
            _ => return Err(bad()),
        };
        Ok(Stance {
            reach,
            elbow,
            wrist,
        })
    }
}

/// One IK branch's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkCandidate {
    /// Which branch.
    pub label: Label,
    /// User joint angles, rad, each wrapped into (−π, π].
    pub joints_rad: JointVector,
    /// Per joint, how far it lies outside its limit (0 inside), rad.
    pub limit_excess_rad: JointVector,
}

impl IkCandidate {
    /// True when every joint lies within its limit.
    pub fn within_limits(&self) -> bool {
        self.limit_excess_rad.iter().all(|e| *e == 0.0)
    }
}

/// A selected IK solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// The branch it came from.
    pub label: Label,
    /// User joint angles, rad.
    pub joints_rad: JointVector,
}

/// Why inverse kinematics gave no answer.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IkError {
    /// A target or previous-joint value is NaN or infinite.
    #[error("{what} is {value}, which is not a finite number")]
    InvalidInput {
        /// Which input, e.g. "target x" or "previous joint 3".
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The wrist centre is farther than full stretch or nearer than the innermost reach.
    #[error(
        "wrist centre is {distance_mm} mm from the shoulder; reachable range is {min_mm} to {max_mm} mm"
    )]
    OutOfReach {
        /// Shoulder-to-wrist-centre distance, mm.
        distance_mm: f64,
        /// Innermost reachable distance |D4 − A2|, mm.
        min_mm: f64,
        /// Full stretch D4 + A2, mm.
        max_mm: f64,
    },
    /// The arm passed to the solver has other DH links than the one it was built for.
    #[error("the arm's DH links differ from those this solver was built for")]
    WrongArm,
    /// No branch admitted by the stance keeps every joint within its limits.
    #[error("no solution within joint limits for stance {stance}; nearest is {nearest}: {excess}")]
    JointLimits {
        /// The requested stance.
        stance: Stance,
        /// The stance-admitted branch nearest to the previous joints.
        nearest: Label,
        /// Which of its joints are out and by how much.
        excess: LimitExcess,
    },
}

impl IkError {
    /// The error's kind as the CLI prints it: `invalid-input`, `out-of-reach`, `joint-limits`.
    pub fn kind(&self) -> &'static str {
        match self {
            IkError::InvalidInput { .. } | IkError::WrongArm => "invalid-input",
            IkError::OutOfReach { .. } => "out-of-reach",
            IkError::JointLimits { .. } => "joint-limits",
        }
    }
}

/// Joint-limit excess of a candidate, printed as the out-of-range joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitExcess {
    /// User angles of the candidate, rad.
    pub joints_rad: JointVector,
    /// Excess per joint (positive above max, negative below min, 0 inside), rad.
    pub excess_rad: JointVector,
}

impl fmt::Display for LimitExcess {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for i in 0..JOINT_COUNT {
            let e = self.excess_rad[i];
            if e != 0.0 {
                if !first {
                    write!(f, ", ")?;
                }
                first = false;
                let side = if e > 0.0 { "above max" } else { "below min" };
                write!(
                    f,
                    "joint {} at {} rad is {} rad {side}",
                    i + 1,
                    self.joints_rad[i],
                    e.abs()
                )?;
            }
        }
        Ok(())
    }
}

/// Why an arm has no closed-form solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{arm} has no closed-form inverse kinematics: {reason}; use the numeric solver")]
pub struct NoClosedForm {
    /// The arm's name.
    pub arm: String,
    /// Which DH parameter breaks the A465 pattern.
    pub reason: String,
}

/// The closed-form solver for arms of the A465's shape (see the module docs).
#[derive(Clone, Copy, Debug)]
pub struct AnalyticIk {
    /// The DH links the solver was validated for; every call checks the arm it is
    /// given against them, so a solver is never applied to a different chain.
    links: [crate::model::DhLink; JOINT_COUNT],
    /// `|sin θ₅|` below which θ₄ is held at its previous value
    /// ([`AnalyticIk::with_wrist_hold`]).
    wrist_hold_sin: f64,
}

/// Angles closer than this to the A465 pattern's twists count as equal.
const PATTERN_TOLERANCE: f64 = 1e-9;

impl AnalyticIk {
    /// The solver for `arm`, or why its DH chain does not have the A465's shape.
    pub fn new(arm: &SerialArm) -> Result<Self, NoClosedForm> {
        let alphas = [0.0, FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2];
        let fail = |reason: String| NoClosedForm {
            arm: arm.name().to_string(),
            reason,
        };
        for (i, link) in arm.links().iter().enumerate() {
            if wrap_angle(link.alpha_rad - alphas[i]).abs() > PATTERN_TOLERANCE {
                return Err(fail(format!(
                    "alpha_rad of joint {} is {}, the pattern needs {}",
                    i + 1,
                    link.alpha_rad,
                    alphas[i]
                )));
            }
            let a_ok = if i == 2 {
                link.a_mm > 0.0
            } else {
                link.a_mm.abs() < PATTERN_TOLERANCE
            };
            let d_ok = if i == 3 {
                link.d_mm > 0.0
            } else {
                link.d_mm.abs() < PATTERN_TOLERANCE
            };
            if !a_ok || !d_ok {
                return Err(fail(format!(
                    "joint {} has a_mm {} and d_mm {}; the pattern needs only a_mm of joint 3 and d_mm of joint 4 (both positive)",
                    i + 1,
                    link.a_mm,
                    link.d_mm
                )));
            }
        }
        Ok(AnalyticIk {
            links: *arm.links(),
            wrist_hold_sin: WRIST_SINGULAR_SIN,
        })
    }

    /// The same solver, holding θ₄ at its previous value wherever `|sin θ₅|` is
    /// below `sin_theta5` (clamped to `[WRIST_SINGULAR_SIN, 0.1]`), as a servo
    /// controller must: near the wrist singularity the exact θ₄ turns through up
    /// to 180° for an arbitrarily small change of the pose, which no drive can
    /// follow. There θ₅ and θ₆ are fitted with θ₄ held: the wrist centre stays exact,
    /// the orientation errs by less than `sin_theta5` rad (about the axis joint 5
    /// cannot reach), the tool point by at most that times its distance from the
    /// wrist centre; elsewhere the solution is exact.
    pub fn with_wrist_hold(mut self, sin_theta5: f64) -> Self {
        self.wrist_hold_sin = if sin_theta5.is_finite() {
            sin_theta5.clamp(WRIST_SINGULAR_SIN, 0.1)
        } else {
            WRIST_SINGULAR_SIN
        };
        self
    }

    /// All eight solutions for the tool pose `target` (world), in the order of
    /// [`Label::ALL`], each flagged within or outside the limits.
    ///
    /// `arm` must have the DH links the solver was built from; its base, shoulder,
    /// flange and tool may differ (e.g. [`SerialArm::with_tool`]).
    ///
    /// `previous_rad` (user joints) resolves the singular cases: on the joint-1
    /// axis joint 1 is kept, at the wrist singularity joint 4 is kept.
    ///
    /// The same as [`Self::orient`]`(arm, &target.rotation)` followed by
    /// [`OrientedIk::solve_all`] at `target`'s translation.
    pub fn solve_all(
        &self,
        arm: &SerialArm,
        target: &Pose,
        previous_rad: &JointVector,
    ) -> Result<[IkCandidate; 8], IkError> {
        self.orient(arm, &target.rotation)
            .solve_all(&target.translation.vector, previous_rad)
    }

    /// The solution admitted by `stance`, within the limits and nearest to
    /// `previous_rad` (least sum of squared wrapped joint differences; on a tie
    /// the earlier label of [`Label::ALL`] wins).
    ///
    /// Only the branches `stance` admits are computed: a fixed reach and elbow
    /// leave one of the four arm branches (θ₁, θ₂, θ₃) and its two wrists, a fixed
    /// wrist one of those. Each branch is computed by the same operations as in
    /// [`Self::solve_all`], so the answer equals
    /// `select(&solve_all(..)?, stance, previous_rad)` bit for bit, errors included.
    ///
    /// The same as [`Self::orient`]`(arm, &target.rotation)` followed by
    /// [`OrientedIk::solve`] at `target`'s translation.
    pub fn solve(
        &self,
        arm: &SerialArm,
        target: &Pose,
        stance: Stance,
        previous_rad: &JointVector,
    ) -> Result<IkSolution, IkError> {
        self.orient(arm, &target.rotation)
            .solve(&target.translation.vector, stance, previous_rad)
    }

    /// The single branch `label`: [`Self::solve`] with [`Stance::exactly`]`(label)`,
    /// computing one θ₁, one (θ₂, θ₃) and one set of wrist angles. Errors as
    /// [`Self::solve`]: invalid input, out of reach, or joint limits with `label`
    /// as the nearest branch.
    pub fn solve_label(
        &self,
        arm: &SerialArm,
        target: &Pose,
        label: Label,
        previous_rad: &JointVector,
    ) -> Result<IkSolution, IkError> {
        self.solve(arm, target, Stance::exactly(label), previous_rad)
    }

    /// The rotation-dependent part of the closed form for the tool rotation
    /// `rotation` (world), to solve any number of tool positions at that rotation
    /// with [`OrientedIk::solve`] (e.g. every sample of a straight line at a fixed
    /// orientation).
    ///
    /// With `P = base·shoulder` and `S = flange·tool` (the arm's fixed transforms)
    /// and `R` the tool rotation, the last DH frame of a tool pose `(R, t)` is
    /// `P⁻¹·(R, t)·S⁻¹`: its rotation `R_w = P_R⁻¹·R·S_R⁻¹` and the wrist centre's
    /// offset from `P⁻¹·t`, `P_R⁻¹·R·S⁻¹_t` (shoulder frame, mm), depend on `R`
    /// alone and are computed here; everything else is per position. Both parts use
    /// the operations [`Self::solve`] always used, so the oriented solver's answers
    /// are [`Self::solve`]'s bit for bit (it is what [`Self::solve`] calls).
    ///
    /// Never fails: a non-finite rotation or an arm with other DH links than the
    /// solver's is reported by each [`OrientedIk::solve`], in [`Self::solve`]'s order
    /// of checks.
    pub fn orient<'a>(&self, arm: &'a SerialArm, rotation: &UnitQuaternion<f64>) -> OrientedIk<'a> {
        const ROTATION: [&str; 4] = [
            "target quaternion i",
            "target quaternion j",
            "target quaternion k",
            "target quaternion w",
        ];
        let invalid_rotation = ROTATION
            .iter()
            .zip(rotation.coords.iter())
            .find(|(_, v)| !v.is_finite())
            .map(|(&what, &value)| IkError::InvalidInput { what, value });
        // Base, shoulder, flange and tool are read from `arm`, so one solver serves
        // the arm with any tool or mounting. `Frame::compose` of `P⁻¹ ∘ T ∘ S⁻¹`,
        // split into its rotation-only terms.
        let prefix_inverse = arm.prefix.inverse();
        let suffix_inverse = arm.suffix.inverse();
        let shoulder_rotation = prefix_inverse.rotation * rotation.to_rotation_matrix().matrix();
        OrientedIk {
            arm,
            rotation: *rotation,
            invalid_rotation,
            wrong_arm: arm.links() != &self.links,
            a2: self.links[2].a_mm,
            d4: self.links[3].d_mm,
            wrist_hold_sin: self.wrist_hold_sin,
            prefix_inverse,
            wrist_rotation: shoulder_rotation * suffix_inverse.rotation,
            wrist_offset: shoulder_rotation * suffix_inverse.translation,
        }
    }
}

/// The closed form of [`AnalyticIk`] prepared for one tool rotation on one arm
/// ([`AnalyticIk::orient`]): solves tool positions at that rotation with only the
/// per-position work (the wrist centre, the arm triangle and the wrist angles).
#[derive(Clone, Copy, Debug)]
pub struct OrientedIk<'a> {
    /// The arm it was prepared on (its joint offsets and limits are read per solve).
    arm: &'a SerialArm,
    /// The tool rotation (world) it was prepared for.
    rotation: UnitQuaternion<f64>,
    /// The first non-finite quaternion component, reported by every solve.
    invalid_rotation: Option<IkError>,
    /// The arm's DH links differ from the solver's.
    wrong_arm: bool,
    /// `a₂` (upper arm) and `d₄` (forearm) of the DH chain, mm.
    a2: f64,
    d4: f64,
    /// The solver's wrist hold ([`AnalyticIk::with_wrist_hold`]).
    wrist_hold_sin: f64,
    /// `P⁻¹ = (base·shoulder)⁻¹`, world → shoulder frame.
    prefix_inverse: Frame,
    /// `P_R⁻¹·R·S_R⁻¹`: the last DH frame's rotation in the shoulder frame.
    wrist_rotation: Matrix3<f64>,
    /// `P_R⁻¹·R·S⁻¹_t`: the wrist centre minus `P⁻¹·t` for a tool point `t`, mm,
    /// shoulder frame.
    wrist_offset: Vector3<f64>,
}

impl OrientedIk<'_> {
    /// The tool rotation (world) this solver was prepared for.
    pub fn rotation(&self) -> &UnitQuaternion<f64> {
        &self.rotation
    }

    /// [`AnalyticIk::solve_all`] for the tool pose with this rotation and its tool
    /// point at `position_mm` (world, mm): the same answers bit for bit.
    pub fn solve_all(
        &self,
        position_mm: &Vector3<f64>,
        previous_rad: &JointVector,
    ) -> Result<[IkCandidate; 8], IkError> {
        let shared = self.shared(position_mm, previous_rad)?;
        let mut out = [IkCandidate {
            label: Label::ALL[0],
            joints_rad: JointVector::zeros(),
            limit_excess_rad: JointVector::zeros(),
        }; 8];
        for (k, pair) in out.chunks_exact_mut(2).enumerate() {
            let label = Label::ALL[2 * k];
            let kin = self.arm_branch(&shared, label.reach, label.elbow);
            for (w, c) in pair.iter_mut().enumerate() {
                *c = candidate(self.arm, Label::ALL[2 * k + w], &kin[w]);
            }
        }
        Ok(out)
    }

    /// [`AnalyticIk::solve`] for the tool pose with this rotation and its tool point
    /// at `position_mm` (world, mm): the same answers bit for bit, errors included.
    pub fn solve(
        &self,
        position_mm: &Vector3<f64>,
        stance: Stance,
        previous_rad: &JointVector,
    ) -> Result<IkSolution, IkError> {
        let shared = self.shared(position_mm, previous_rad)?;
        // The first admitted label in the order of Label::ALL seeds the choice, so
        // there is always a nearest candidate to report without an Option.
        let first = stance.first_admitted();
        let mut branch = first.index() / 2;
        let mut kin = self.arm_branch(&shared, first.reach, first.elbow);
        if stance == Stance::exactly(first) {
            // One admitted branch: it is the nearest of all and the only one within
            // limits, if it is, as `Pick` would find (the excess only on failure:
            // `within_limits` is `limit_excess` all zero).
            let user = self.arm.to_user(&kin[first.index() % 2]);
            if self.arm.within_limits(&user) {
                return Ok(IkSolution {
                    label: first,
                    joints_rad: user,
                });
            }
            return Err(IkError::JointLimits {
                stance,
                nearest: first,
                excess: LimitExcess {
                    joints_rad: user,
                    excess_rad: self.arm.limit_excess(&user),
                },
            });
        }
        let c = candidate(self.arm, first, &kin[first.index() % 2]);
        let mut pick = Pick::new(c, previous_rad);
        for k in first.index() + 1..Label::ALL.len() {
            let label = Label::ALL[k];
            if !stance.admits(label) {
                continue;
            }
            if k / 2 != branch {
                branch = k / 2;
                kin = self.arm_branch(&shared, label.reach, label.elbow);
            }
            pick.offer(candidate(self.arm, label, &kin[k % 2]), previous_rad);
        }
        pick.finish(stance)
    }

    /// [`Self::solve`] with [`Stance::exactly`]`(label)`.
    pub fn solve_label(
        &self,
        position_mm: &Vector3<f64>,
        label: Label,
        previous_rad: &JointVector,
    ) -> Result<IkSolution, IkError> {
        self.solve(position_mm, Stance::exactly(label), previous_rad)
    }

    /// Input checks and everything the branches of the tool point `t` share: the
    /// wrist centre in the shoulder frame, the reach test, θ₁ of the Forward reach
    /// and the atan2s of the elbow triangle.
    #[inline(always)]
    fn shared(&self, t: &Vector3<f64>, previous_rad: &JointVector) -> Result<Shared, IkError> {
        // The solver's order of checks: target x, y, z, the quaternion, the previous
        // joints, then the arm. A sum of finite numbers is finite or overflows to ±∞,
        // never NaN, and a NaN or ±∞ among them leaves it non-finite: one test passes
        // the usual all-finite case, anything else is checked one by one.
        if !(t.sum() + previous_rad.sum()).is_finite() {
            for (what, value) in ["target x", "target y", "target z"]
                .into_iter()
                .zip(t.iter())
            {
                if !value.is_finite() {
                    return Err(IkError::InvalidInput {
                        what,
                        value: *value,
                    });
                }
            }
        }
        if let Some(e) = self.invalid_rotation {
            return Err(e);
        }
        if !previous_rad.sum().is_finite() {
            check_previous(previous_rad)?;
        }
        if self.wrong_arm {
            return Err(IkError::WrongArm);
        }
        // The translation of `P⁻¹ ∘ T ∘ S⁻¹`, as `Frame::compose` computes it.
        let at = self.prefix_inverse.translation + self.prefix_inverse.rotation * t;
        let p = at + self.wrist_offset;
        let (a2, d4) = (self.a2, self.d4);
        let distance = p.norm();
        let (min_mm, max_mm) = ((d4 - a2).abs(), d4 + a2);
        // 1e-9 mm of slack absorbs the rounding of the wrist-centre distance itself.
        let tolerance = REACH_TOLERANCE_MM + 1e-9;
        if distance > max_mm + tolerance || distance < min_mm - tolerance {
            return Err(IkError::OutOfReach {
                distance_mm: distance,
                min_mm,
                max_mm,
            });
        }
        // Only kinematic θ₁ and θ₄ of the previous joints are used (the singular
        // cases, where they are wrapped); each is the element of
        // `arm.to_kinematic(previous_rad)`.
        let offsets = self.arm.joint_offsets_rad();
        let s3 = ((a2 * a2 + d4 * d4 - distance * distance) / (2.0 * a2 * d4)).clamp(-1.0, 1.0);
        let c3_abs = (1.0 - s3 * s3).max(0.0).sqrt();

        let theta1_forward = if p.x.abs() < SHOULDER_SINGULAR_MM && p.y.abs() < SHOULDER_SINGULAR_MM
        {
            wrap_angle(previous_rad[0] + offsets[0])
        } else {
            atan2(p.y, p.x)
        };
        let (s1f, c1f) = sin_cos(theta1_forward);
        let r_forward = c1f * p.x + s1f * p.y;
        // The four (reach, elbow) branches share their atan2s up to sign and π:
        // θ3(−|c3|) = π − θ3(+|c3|), atan2(−k2, k1) = −atan2(k2, k1) and
        // atan2(p_z, −r) = π − atan2(p_z, r); angles are wrapped on output.
        let theta3_plus = atan2(s3, c3_abs);
        let k1 = a2 - d4 * s3;
        let elbow_plus = atan2(d4 * c3_abs, k1);
        let phi_forward = atan2(p.z, r_forward);
        Ok(Shared {
            theta1_forward,
            s1f,
            c1f,
            r_forward,
            theta3_plus,
            elbow_plus,
            phi_forward,
            previous_theta4_unwrapped: previous_rad[3] + offsets[3],
        })
    }

    /// Kinematic joints of the arm branch (`reach`, `elbow`) with its (NoFlip,
    /// Flip) wrists.
    #[inline(always)]
    fn arm_branch(&self, sh: &Shared, reach: Reach, elbow: Elbow) -> [JointVector; 2] {
        let (theta1, s1, c1, r, phi) = if reach == Reach::Back {
            (
                sh.theta1_forward + PI,
                -sh.s1f,
                -sh.c1f,
                -sh.r_forward,
                PI - sh.phi_forward,
            )
        } else {
            (
                sh.theta1_forward,
                sh.s1f,
                sh.c1f,
                sh.r_forward,
                sh.phi_forward,
            )
        };
        // Up when r·c3 < 0; on the axis (r = 0) treat the reach as forward.
        let up_takes_plus = r < 0.0;
        let plus = (elbow == Elbow::Up) == up_takes_plus;
        let (theta3, theta2) = if plus {
            (sh.theta3_plus, phi - sh.elbow_plus)
        } else {
            (PI - sh.theta3_plus, phi + sh.elbow_plus)
        };
        let (s23, c23) = sin_cos(theta2 + theta3);
        // R03 = Rz(θ1)·Rx(π/2)·Rz(θ2+θ3), columns written out.
        let r03 = Matrix3::new(
            c1 * c23,
            -c1 * s23,
            s1, //
            s1 * c23,
            -s1 * s23,
            -c1, //
            s23,
            c23,
            0.0,
        );
        let m = r03.transpose() * self.wrist_rotation;
        // Q = Rx(π/2)·R36: rows (m0, −m2, m1).
        let q = Matrix3::new(
            m[(0, 0)],
            m[(0, 1)],
            m[(0, 2)], //
            -m[(2, 0)],
            -m[(2, 1)],
            -m[(2, 2)], //
            m[(1, 0)],
            m[(1, 1)],
            m[(1, 2)],
        );
        wrist_angles(&q, sh.previous_theta4_unwrapped, self.wrist_hold_sin).map(
            |(theta4, theta5, theta6)| {
                JointVector::from([theta1, theta2, theta3, theta4, theta5, theta6])
            },
        )
    }
}

/// What the branches of one target share (see [`OrientedIk::solve_all`]): angles
/// in rad (kinematic), lengths in mm, frames the shoulder frame.
struct Shared {
    /// θ₁ of the Forward reach, and its sine and cosine.
    theta1_forward: f64,
    s1f: f64,
    c1f: f64,
    /// `r = c₁pₓ + s₁p_y` of the Forward reach.
    r_forward: f64,
    /// θ₃ for `c₃ = +|c₃|`.
    theta3_plus: f64,
    /// `atan2(k₂, k₁)` for `c₃ = +|c₃|`.
    elbow_plus: f64,
    /// `atan2(p_z, r)` of the Forward reach.
    phi_forward: f64,
    /// Previous kinematic θ₄ before wrapping (wrapped where it is used: kept at the
    /// wrist singularity and held below the wrist hold).
    previous_theta4_unwrapped: f64,
}

/// The candidate of `label` with kinematic joints `kin`: user joints and limit excess.
#[inline]
fn candidate(arm: &SerialArm, label: Label, kin: &JointVector) -> IkCandidate {
    let user = arm.to_user(kin);
    IkCandidate {
        label,
        joints_rad: user,
        limit_excess_rad: arm.limit_excess(&user),
    }
}

/// The running choice of [`select`] over candidates offered in the order of
/// [`Label::ALL`]: the nearest within limits, and the nearest of all.
struct Pick {
    best: Option<(f64, IkCandidate)>,
    nearest: (f64, IkCandidate),
}

impl Pick {
    fn new(first: IkCandidate, previous_rad: &JointVector) -> Pick {
        let d = joint_distance_squared(&first.joints_rad, previous_rad);
        Pick {
            best: first.within_limits().then_some((d, first)),
            nearest: (d, first),
        }
    }

    #[inline]
    fn offer(&mut self, c: IkCandidate, previous_rad: &JointVector) {
        let d = joint_distance_squared(&c.joints_rad, previous_rad);
        // Strict `<`: on a tie the earlier label stays, as in `select`.
        if d < self.nearest.0 {
            self.nearest = (d, c);
        }
        if c.within_limits() && self.best.is_none_or(|(bd, _)| d < bd) {
            self.best = Some((d, c));
        }
    }

    fn finish(self, stance: Stance) -> Result<IkSolution, IkError> {
        match self.best {
            Some((_, c)) => Ok(IkSolution {
                label: c.label,
                joints_rad: c.joints_rad,
            }),
            None => Err(IkError::JointLimits {
                stance,
                nearest: self.nearest.1.label,
                excess: LimitExcess {
                    joints_rad: self.nearest.1.joints_rad,
                    excess_rad: self.nearest.1.limit_excess_rad,
                },
            }),
        }
    }
}

/// The (NoFlip, Flip) wrist angles θ₄, θ₅, θ₆ of `Q = Rz(θ₄)·Ry(−θ₅)·Rz(θ₆)`.
///
/// At the wrist singularity only θ₄ ± θ₆ is defined: θ₅ = 0 (or π when the
/// wrist is folded back) and θ₄ keeps the previous θ₄ (kinematic, given unwrapped). Below
/// `hold_sin` (above the singularity) θ₄ is held too and `Ry(−θ₅)·Rz(θ₆)` is fitted
/// to `M = Rz(−θ₄)·Q`: θ₅ from its third column, θ₆ from its second row.
#[inline(always)]
fn wrist_angles(
    q: &Matrix3<f64>,
    previous_theta4_unwrapped: f64,
    hold_sin: f64,
) -> [(f64, f64, f64); 2] {
    // |Q02|, |Q12| ≤ 1, so the plain root cannot overflow and is cheaper than hypot.
    let s5 = (q[(0, 2)] * q[(0, 2)] + q[(1, 2)] * q[(1, 2)]).sqrt();
    let previous_theta4 = || wrap_angle(previous_theta4_unwrapped);
    let (theta4, theta5, theta6) = if s5 > WRIST_SINGULAR_SIN && s5 <= hold_sin {
        let previous_theta4 = previous_theta4();
        let (s4, c4) = sin_cos(previous_theta4);
        // Rows 0 and 1 of Rz(−θ₄)·Q; row 2 is Q's own.
        let m02 = c4 * q[(0, 2)] + s4 * q[(1, 2)];
        let m10 = -s4 * q[(0, 0)] + c4 * q[(1, 0)];
        let m11 = -s4 * q[(0, 1)] + c4 * q[(1, 1)];
        (previous_theta4, atan2(-m02, q[(2, 2)]), atan2(m10, m11))
    } else if s5 > WRIST_SINGULAR_SIN {
        (
            atan2(-q[(1, 2)], -q[(0, 2)]),
            atan2(s5, q[(2, 2)]),
            atan2(-q[(2, 1)], q[(2, 0)]),
        )
    } else {
        // Rz(θ4)·Rz(θ6) = Rz(θ4+θ6) when θ5 = 0; Ry(π)·Rz(θ6−θ4) when θ5 = π.
        let phi = atan2(q[(1, 0)], q[(1, 1)]);
        let previous_theta4 = previous_theta4();
        if q[(2, 2)] > 0.0 {
            (previous_theta4, 0.0, phi - previous_theta4)
        } else {
            (previous_theta4, PI, phi + previous_theta4)
        }
    };
    [
        (theta4, theta5, theta6),
        (theta4 + PI, -theta5, theta6 + PI),
    ]
}

/// The previous joints' check of the solver's inputs (after the target's).
fn check_previous(previous_rad: &JointVector) -> Result<(), IkError> {
    const PREVIOUS: [&str; JOINT_COUNT] = [
        "previous joint 1",
        "previous joint 2",
        "previous joint 3",
        "previous joint 4",
        "previous joint 5",
        "previous joint 6",
    ];
    for (what, value) in PREVIOUS.iter().zip(previous_rad.iter()) {
        if !value.is_finite() {
            return Err(IkError::InvalidInput {
                what,
                value: *value,
            });
        }
    }
    Ok(())
}

/// Squared distance between two joint vectors with each difference wrapped into (−π, π].
#[inline]
pub fn joint_distance_squared(a: &JointVector, b: &JointVector) -> f64 {
    (0..JOINT_COUNT)
        .map(|i| wrap_angle(a[i] - b[i]).powi(2))
        .sum()
}

/// Picks from `candidates` the one `stance` admits, within limits, nearest to
/// `previous_rad`; on a tie the earlier label wins.
pub fn select(
    candidates: &[IkCandidate; 8],
    stance: Stance,
    previous_rad: &JointVector,
) -> Result<IkSolution, IkError> {
    let mut best: Option<(f64, &IkCandidate)> = None;
    // Every stance admits at least one label, so this is replaced below; the
    // initial value only spares the loop an Option.
    let mut nearest = (f64::INFINITY, &candidates[0]);
    for c in candidates.iter().filter(|c| stance.admits(c.label)) {
        let d = joint_distance_squared(&c.joints_rad, previous_rad);
        if d < nearest.0 {
            nearest = (d, c);
        }
        if c.within_limits() && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    match best {
        Some((_, c)) => Ok(IkSolution {
            label: c.label,
            joints_rad: c.joints_rad,
        }),
        None => Err(IkError::JointLimits {
            stance,
            nearest: nearest.1.label,
            excess: LimitExcess {
                joints_rad: nearest.1.joints_rad,
                excess_rad: nearest.1.limit_excess_rad,
            },
        }),
    }
}

/// The wrist centre (origin of the last DH frame) in the world for a tool pose, mm.
pub fn wrist_centre(arm: &SerialArm, target: &Pose) -> Vector3<f64> {
    Frame::from_pose(target)
        .compose(&arm.suffix.inverse())
        .translation
}
