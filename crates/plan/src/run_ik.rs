//! Inverse kinematics of one branch along a Cartesian run (algorithm): the answers of
//! [`arm::AnalyticIk::solve_label`], bit for bit, for a fraction of the work.
//!
//! A run (the approach and departure lines, the contact leg) solves thousands of poses
//! in the one stance chosen at the pre-approach pose, and in world orientation every
//! one of them has the same tool rotation. The closed form splits into a part that
//! depends on the rotation only — `R_w = P⁻¹·R·S⁻¹` (P = base·shoulder, S =
//! flange·tool, R the tool rotation) and `R_w·t_S⁻¹`, the wrist centre's offset from
//! the tool point — and a part per position (the wrist centre, the arm triangle, the
//! wrist angles). [`RunIk`] keeps the first while the rotation stays the same and
//! computes the second by the same operations, in the same order, as
//! [`arm::AnalyticIk`] (DH pattern of the A465: only `a₃` and `d₄` non-zero), so its
//! joints are the same numbers. Where the closed form takes a special turn — out of
//! reach, the wrist centre on the joint-1 axis (θ₁ kept), the wrist singularity (θ₄
//! kept), a joint outside its limits (an error naming the nearest branch) — or an
//! input is not finite, it hands the pose to [`arm::AnalyticIk::solve_label`] itself,
//! so the error paths are the solver's own.
//!
//! Units: mm, rad; frames: the world (poses) and the arm's shoulder frame (the wrist
//! centre `p`).

use std::f64::consts::PI;

use arm::ik::{REACH_TOLERANCE_MM, SHOULDER_SINGULAR_MM, WRIST_SINGULAR_SIN};
use arm::math::{atan2, sin_cos};
use arm::model::Frame;
use arm::{
    AnalyticIk, Elbow, IkError, IkSolution, JointVector, Label, Pose, Reach, SerialArm, Wrist,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The rotation-only part of the closed form for one tool rotation.
#[derive(Clone, Copy, Debug)]
struct RotationPart {
    /// The tool rotation it was computed for (the pose's unit quaternion).
    quaternion: UnitQuaternion<f64>,
    /// `P⁻¹·R`: the tool rotation in the shoulder frame.
    shoulder_rotation: Matrix3<f64>,
    /// `P⁻¹·R·S⁻¹`: the last DH frame's rotation in the shoulder frame.
    wrist_rotation: Matrix3<f64>,
}

/// One IK branch solved along a run of poses (module docs): the answers of
/// [`AnalyticIk::solve_label`] for the same arm, pose, label and previous joints.
#[derive(Clone, Debug)]
pub struct RunIk {
    ik: AnalyticIk,
    /// `(base·shoulder)⁻¹`, world → shoulder frame.
    prefix_inverse: Frame,
    /// `(flange·tool)⁻¹`, tool → last DH frame.
    suffix_inverse: Frame,
    /// `a₃` and `d₄` of the DH chain, mm.
    a2: f64,
    d4: f64,
    rotation: Option<RotationPart>,
}

impl RunIk {
    /// The run solver for `arm`, which `ik` must have been built for
    /// ([`AnalyticIk::new`]: the A465's DH pattern) with its default wrist hold.
    pub fn new(arm: &SerialArm, ik: AnalyticIk) -> RunIk {
        // The frames the arm caches, composed from its public poses by the same calls.
        let prefix =
            Frame::from_pose_snapped(arm.base()).compose(&Frame::from_pose_snapped(arm.shoulder()));
        let suffix =
            Frame::from_pose_snapped(arm.flange()).compose(&Frame::from_pose_snapped(arm.tool()));
        let links = arm.links();
        RunIk {
            ik,
            prefix_inverse: prefix.inverse(),
            suffix_inverse: suffix.inverse(),
            a2: links[2].a_mm,
            d4: links[3].d_mm,
            rotation: None,
        }
    }

    /// The solution of branch `label` for the tool pose `target` (world) nearest to
    /// `previous_rad` (user joints): exactly [`AnalyticIk::solve_label`]`(arm, target,
    /// label, previous_rad)`, errors included. `arm` must be the arm the solver was
    /// built for.
    pub fn solve(
        &mut self,
        arm: &SerialArm,
        target: &Pose,
        label: Label,
        previous_rad: &JointVector,
    ) -> Result<IkSolution, IkError> {
        match self.regular(arm, target, label, previous_rad) {
            Some(q) => Ok(IkSolution {
                label,
                joints_rad: q,
            }),
            None => self.ik.solve_label(arm, target, label, previous_rad),
        }
    }

    /// The rotation part for `q`, from the cache when the rotation is the same.
    fn rotation_part(&mut self, q: &UnitQuaternion<f64>) -> RotationPart {
        if let Some(r) = self.rotation {
            if r.quaternion == *q {
                return r;
            }
        }
        // `Frame::from_pose` of the target, composed as the solver composes it.
        let tool = Frame {
            rotation: *q.to_rotation_matrix().matrix(),
            translation: Vector3::zeros(),
        };
        let shoulder_rotation = self.prefix_inverse.rotation * tool.rotation;
        let r = RotationPart {
            quaternion: *q,
            shoulder_rotation,
            wrist_rotation: shoulder_rotation * self.suffix_inverse.rotation,
        };
        self.rotation = Some(r);
        r
    }

    /// The user joints of the regular case, or `None` where the solver must decide
    /// (module docs).
    fn regular(
        &mut self,
        arm: &SerialArm,
        target: &Pose,
        label: Label,
        previous_rad: &JointVector,
    ) -> Option<JointVector> {
        let t = target.translation.vector;
        let qc = target.rotation.coords;
        // A sum of finite numbers is finite or overflows to ±∞, never NaN; any NaN or
        // ±∞ among them makes it non-finite or NaN: one test for the thirteen inputs
        // (a false alarm on overflow only hands the pose to the solver).
        let sum = t.x + t.y + t.z + qc.x + qc.y + qc.z + qc.w + previous_rad.sum();
        if !sum.is_finite() {
            return None;
        }
        let rot = self.rotation_part(&target.rotation);
        // Wrist centre in the shoulder frame: the translation of
        // `P⁻¹ ∘ T ∘ S⁻¹`, as `Frame::compose` computes it.
        let at = self.prefix_inverse.translation + self.prefix_inverse.rotation * t;
        let p = at + rot.shoulder_rotation * self.suffix_inverse.translation;
        let (a2, d4) = (self.a2, self.d4);
        let distance = p.norm();
        let (min_mm, max_mm) = ((d4 - a2).abs(), d4 + a2);
        let tolerance = REACH_TOLERANCE_MM + 1e-9;
        if distance > max_mm + tolerance || distance < min_mm - tolerance {
            return None;
        }
        if p.x.abs() < SHOULDER_SINGULAR_MM && p.y.abs() < SHOULDER_SINGULAR_MM {
            return None;
        }
        let s3 = ((a2 * a2 + d4 * d4 - distance * distance) / (2.0 * a2 * d4)).clamp(-1.0, 1.0);
        let c3_abs = (1.0 - s3 * s3).max(0.0).sqrt();
        let theta1_forward = atan2(p.y, p.x);
        let (s1f, c1f) = sin_cos(theta1_forward);
        let r_forward = c1f * p.x + s1f * p.y;
        let theta3_plus = atan2(s3, c3_abs);
        let k1 = a2 - d4 * s3;
        let elbow_plus = atan2(d4 * c3_abs, k1);
        let phi_forward = atan2(p.z, r_forward);

        let (theta1, s1, c1, r, phi) = if label.reach == Reach::Back {
            (
                theta1_forward + PI,
                -s1f,
                -c1f,
                -r_forward,
                PI - phi_forward,
            )
        } else {
            (theta1_forward, s1f, c1f, r_forward, phi_forward)
        };
        let plus = (label.elbow == Elbow::Up) == (r < 0.0);
        let (theta3, theta2) = if plus {
            (theta3_plus, phi - elbow_plus)
        } else {
            (PI - theta3_plus, phi + elbow_plus)
        };
        let (s23, c23) = sin_cos(theta2 + theta3);
        // R03 = Rz(θ1)·Rx(π/2)·Rz(θ2+θ3).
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
        let m = r03.transpose() * rot.wrist_rotation;
        // Q = Rx(π/2)·R36 has rows (m0, −m2, m1); the regular wrist reads five of its
        // entries.
        let (q02, q12, q22) = (m[(0, 2)], -m[(2, 2)], m[(1, 2)]);
        let (q20, q21) = (m[(1, 0)], m[(1, 1)]);
        let s5 = (q02 * q02 + q12 * q12).sqrt();
        // The default solver holds θ₄ only at the singularity itself (hold = the
        // singular sine), where it keeps the previous θ₄: the solver's case.
        if s5.is_nan() || s5 <= WRIST_SINGULAR_SIN {
            return None;
        }
        let (theta4, theta5, theta6) = (atan2(-q12, -q02), atan2(s5, q22), atan2(-q21, q20));
        let kin = if label.wrist == Wrist::NoFlip {
            JointVector::from([theta1, theta2, theta3, theta4, theta5, theta6])
        } else {
            JointVector::from([theta1, theta2, theta3, theta4 + PI, -theta5, theta6 + PI])
        };
        let user = arm.to_user(&kin);
        arm.within_limits(&user).then_some(user)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::Cell;
    use arm::WorldCoordinates;
    use proptest::prelude::*;

    proptest! {
        /// Property: the run solver gives exactly (bit for bit, errors included) what
        /// the arm's closed-form solver gives, for every label, on the default and the
        /// inverted cell, over poses around the bowl (in reach, out of reach, near the
        /// wrist singularity) with the rotation kept between calls or changed, from
        /// random previous joints.
        #[test]
        fn the_run_solver_is_the_closed_form_solver(
            x in 200.0f64..900.0, y in -400.0f64..400.0, z in -100.0f64..700.0,
            yaw in -3.2f64..3.2, pitch in -1.6f64..1.6, roll in prop_oneof![Just(0.0), -3.2f64..3.2],
            q in proptest::array::uniform6(-3.0f64..3.0),
            steps in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0), 1..6),
            inverted in any::<bool>(),
        ) {
            let cell = if inverted { Cell::inverted() } else { Cell::default() };
            let arm = cell.arm();
            let ik = AnalyticIk::new(&arm).unwrap();
            for label in Label::ALL {
                let mut run = RunIk::new(&arm, ik);
                let mut prev = JointVector::from(q);
                let (mut px, mut py, mut pz) = (x, y, z);
                for &(dx, dy, dz) in &steps {
                    let pose = WorldCoordinates { x: px, y: py, z: pz, yaw, pitch, roll }.to_pose();
                    let a = run.solve(&arm, &pose, label, &prev);
                    let b = ik.solve_label(&arm, &pose, label, &prev);
                    prop_assert_eq!(&a, &b, "{} at {} {} {}", label, px, py, pz);
                    if let Ok(s) = a {
                        prev = s.joints_rad;
                    }
                    px += dx;
                    py += dy;
                    pz += dz;
                }
            }
        }
    }

    /// Property: every Cartesian sample of the default plans (Trajectory 2 in world
    /// and normal orientation, Trajectory 1) has the joints the arm's closed-form
    /// solver gives for its pose in the plan's stance from the sample before.
    #[test]
    fn plan_joints_are_the_closed_form_solvers() {
        let cell = Cell::default();
        let arm = cell.arm();
        let ik = AnalyticIk::new(&arm).unwrap();
        for (kind, orientation) in [
            (
                crate::TrajectoryKind::Thesis2,
                crate::OrientationMode::World,
            ),
            (
                crate::TrajectoryKind::Thesis2,
                crate::OrientationMode::Normal,
            ),
            (
                crate::TrajectoryKind::Thesis1,
                crate::OrientationMode::World,
            ),
        ] {
            let req = crate::PlanRequest {
                kind,
                orientation,
                ..crate::PlanRequest::default()
            };
            let p = crate::plan(&cell, &req).unwrap();
            let label = p.stance;
            let mut checked = 0;
            for w in p.samples.windows(2) {
                let s = &w[1];
                if s.motion != crate::Motion::Cartesian || s.mirror_of.is_some() {
                    continue;
                }
                let pose = s.pose().to_pose();
                let q = ik
                    .solve_label(&arm, &pose, label, &w[0].joints_rad)
                    .unwrap();
                assert_eq!(q.joints_rad, s.joints_rad, "{kind:?} t {}", s.time_s);
                checked += 1;
            }
            assert!(checked > 5000, "{checked}");
        }
    }

    /// Property: at the wrist singularity (joint 5 at 0) and with the wrist centre on
    /// the joint-1 axis the run solver hands over to the closed-form solver, which
    /// keeps the previous joint 4 (joint 1): the same answers.
    #[test]
    fn singular_poses_get_the_solvers_answer() {
        let arm = Cell::default().arm();
        let ik = AnalyticIk::new(&arm).unwrap();
        let mut run = RunIk::new(&arm, ik);
        let prev = JointVector::from([0.1, 0.2, -0.3, 0.7, 0.0, 0.4]);
        let mut q = prev;
        q[4] = 0.0;
        let at_wrist = arm::forward_kinematics(&arm, &q);
        // Joint 1's axis: straight above the base, the wrist folded over it.
        let above = WorldCoordinates {
            x: 0.0,
            y: 0.0,
            z: 700.0,
            yaw: 0.0,
            pitch: 0.0,
            roll: 0.0,
        }
        .to_pose();
        for pose in [at_wrist, above] {
            for label in Label::ALL {
                assert_eq!(
                    run.solve(&arm, &pose, label, &prev),
                    ik.solve_label(&arm, &pose, label, &prev),
                    "{label}"
                );
            }
        }
    }
}
