//! Contact of the ball transfer unit (BTU): a spring-loaded ball that rolls over the
//! bowl — the thesis's "benign" disturbance (§5.1.4, Fig. 5.17).
//!
//! # Model
//!
//! The tool frame's origin is the ball's centre with the ball fully extended; its z
//! axis points out of the housing towards the work. With `d` the signed distance of the
//! centre to the surface, the ball is pressed in by `δ = r_b − d`. The ball's spring
//! (rate `k_s`, stroke `s_max`, then a hard stop `k_h`) and the ball–wood contact
//! (`k_c`) act in series:
//!
//! ```text
//! spring deflection s = k_c δ/(k_s + k_c)                           while s ≤ s_max
//!                   s = (k_c δ − (k_s − k_h) s_max)/(k_h + k_c)     beyond (hard stop)
//! N = k_c (δ − s) + c·δ̇            (≥ 0), along the surface normal n
//! T = −μ_r·N·v_t/√(|v_t|² + v_ε²)  rolling resistance, μ_r ≈ 0.01
//! ```
//!
//! The force acts at the contact point `x_c = centre − r_b·n`; the wrench is reported on
//! the tool, world frame, N, moment about the ball centre, N·mm.

use nalgebra::{Point3, Vector3};

use crate::bowl::BowlSurface;
use crate::error::{CellError, in_range, non_negative, positive};
use crate::sander::{ContactWrench, ToolState};

/// Parameters of the ball transfer unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BtuModel {
    /// Ball radius r_b, mm (1" ball: 12.7 mm).
    pub ball_radius: f64,
    /// Spring rate k_s, N/mm (2 N/mm: 10 N at 5 mm of an 8 mm stroke).
    pub spring_rate: f64,
    /// Spring stroke s_max before the hard stop, mm.
    pub stroke: f64,
    /// Stiffness of the hard stop k_h, N/mm.
    pub hard_stop_rate: f64,
    /// Ball–wood contact stiffness k_c, N/mm (steel ball on wood, linearised Hertz).
    pub contact_stiffness: f64,
    /// Damping c of the ball's travel, N·s/mm.
    pub damping: f64,
    /// Rolling-resistance coefficient μ_r (issue 4: ~1 % of the load).
    pub rolling_resistance: f64,
    /// Regularisation speed v_ε, mm/s.
    pub rolling_velocity: f64,
}

impl Default for BtuModel {
    fn default() -> Self {
        Self {
            ball_radius: 12.7,
            spring_rate: 2.0,
            stroke: 8.0,
            hard_stop_rate: 2000.0,
            contact_stiffness: 2000.0,
            damping: 0.01,
            rolling_resistance: 0.01,
            rolling_velocity: 5.0,
        }
    }
}

impl BtuModel {
    /// Checks every parameter; errors name the value and the allowed range.
    pub fn validated(self) -> Result<Self, CellError> {
        in_range("ball radius (mm)", self.ball_radius, 0.5, 100.0, "mm")?;
        positive("spring rate (N/mm)", self.spring_rate, "N/mm")?;
        positive("stroke (mm)", self.stroke, "mm")?;
        positive("hard-stop rate (N/mm)", self.hard_stop_rate, "N/mm")?;
        positive("contact stiffness (N/mm)", self.contact_stiffness, "N/mm")?;
        non_negative("damping (N·s/mm)", self.damping, "N·s/mm")?;
        in_range("rolling resistance", self.rolling_resistance, 0.0, 1.0, "")?;
        positive("rolling velocity (mm/s)", self.rolling_velocity, "mm/s")?;
        Ok(self)
    }

    /// Elastic normal force at press-in `δ` (mm), N (series spring/stop and contact).
    pub fn elastic_force(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let (ks, kc, kh, smax) = (
            self.spring_rate,
            self.contact_stiffness,
            self.hard_stop_rate,
            self.stroke,
        );
        let mut s = kc * delta / (ks + kc);
        if s > smax {
            s = (kc * delta - (ks - kh) * smax) / (kh + kc);
        }
        kc * (delta - s)
    }
}

/// The BTU's contact evaluator.
#[derive(Clone, Debug, PartialEq)]
pub struct BtuContact {
    model: BtuModel,
    wrench: ContactWrench,
}

impl BtuContact {
    /// An evaluator for a validated model.
    pub fn new(model: BtuModel) -> Result<Self, CellError> {
        Ok(Self {
            model: model.validated()?,
            wrench: ContactWrench::NONE,
        })
    }

    /// The model.
    pub fn model(&self) -> &BtuModel {
        &self.model
    }

    /// The last evaluation's wrench.
    pub fn wrench(&self) -> &ContactWrench {
        &self.wrench
    }

    /// Evaluates the ball's contact with `bowl` (see the module docs). Allocation-free.
    pub fn evaluate<S: BowlSurface + ?Sized>(
        &mut self,
        bowl: &S,
        tool: &ToolState,
    ) -> &ContactWrench {
        let m = &self.model;
        let wb = bowl.world_from_bowl();
        let c = wb.inverse_transform_point(&Point3::from(tool.pose.translation.vector));
        self.wrench = ContactWrench::NONE;
        let Some(s) = bowl.query_within(&c, m.ball_radius) else {
            return &self.wrench;
        };
        let delta = m.ball_radius - s.signed_distance;
        if delta <= 0.0 {
            return &self.wrench;
        }
        let n = s.normal;
        let v = wb.inverse_transform_vector(&tool.linear_velocity);
        let vn = v.dot(&n);
        let normal = (m.elastic_force(delta) - m.damping * vn).max(0.0);
        if normal <= 0.0 {
            return &self.wrench;
        }
        let vt = v - n * vn;
        let speed = vt.norm();
        let f_t = vt
            * (-m.rolling_resistance * normal
                / (speed * speed + m.rolling_velocity * m.rolling_velocity).sqrt());
        let f_n = n * normal;
        let f = f_n + f_t;
        let arm: Vector3<f64> = -n * m.ball_radius;
        self.wrench = ContactWrench {
            force: wb.transform_vector(&f),
            moment: wb.transform_vector(&arm.cross(&f)),
            normal_force: normal,
            tangential_force: f_t.norm(),
            contact_area: 0.0,
            contact_fraction: 1.0,
            max_penetration: delta,
        };
        &self.wrench
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bowl::NominalBowl;
    use crate::profile::BowlDimensions;
    use arm::Pose;
    use nalgebra::{Translation3, UnitQuaternion};

    /// Property: the ball's spring and the ball–wood contact act in series, and the hard
    /// stop takes over after the stroke.
    #[test]
    fn spring_and_contact_in_series() {
        let m = BtuModel::default();
        let k = 1.0 / (1.0 / m.spring_rate + 1.0 / m.contact_stiffness);
        assert!((m.elastic_force(3.0) - k * 3.0).abs() < 1e-9);
        let at_stroke = m.stroke * (m.spring_rate + m.contact_stiffness) / m.contact_stiffness;
        let beyond = m.elastic_force(at_stroke + 1.0) - m.elastic_force(at_stroke);
        assert!(beyond > 100.0 * k, "hard stop {beyond} N/mm");
        assert_eq!(m.elastic_force(-1.0), 0.0);
    }

    /// Property: rolling resistance is 1 % of the load and opposes the motion.
    #[test]
    fn rolling_resistance_opposes_motion() {
        let bowl = NominalBowl::new(BowlDimensions::NOMINAL, Pose::identity()).unwrap();
        let mut b = BtuContact::new(BtuModel::default()).unwrap();
        let pose = Pose::from_parts(
            Translation3::new(0.0, 0.0, 12.7 - 5.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        let tool = ToolState {
            linear_velocity: Vector3::new(0.0, 100.0, 0.0),
            ..ToolState::at_rest(pose, 0.0)
        };
        let w = *b.evaluate(&bowl, &tool);
        assert!((w.normal_force - b.model().elastic_force(5.0)).abs() < 1e-9);
        let expect = 0.01 * w.normal_force * 100.0 / (100.0f64.powi(2) + 25.0).sqrt();
        assert!((w.force.y + expect).abs() < 1e-12, "{:?}", w.force);
    }
}
