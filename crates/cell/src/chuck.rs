//! The vacuum chuck that holds the bowl (thesis §3.5: Ø120 mm, 62 kPa, three soft
//! rubber rings) and the slip event when the sanding loads exceed what it holds.
//!
//! # Holding model (chuck frame: origin at the chuck face's centre, z up)
//!
//! With the load on the bowl reduced to a force `F` and a moment `M` about the chuck
//! centre (bowl weight included), the rings carry the normal load
//! `N = p_v·π·D²/4 − F_z` (vacuum force minus pull; F_z > 0 pulls the bowl off). Then
//!
//! ```text
//! lift-off   N ≤ 0                        (pull exceeds the vacuum force)
//! sliding    |F_xy| > μ_r·N               (friction of the rubber rings)
//! tipping    |M_xy| > N·r_o               (pivot on the outer ring, r_o its radius)
//! twisting   |M_z|  > μ_r·N·r̄             (r̄ = mean ring radius)
//! ```
//!
//! The first mode exceeded (in that order) is reported as a [`SlipEvent`]; a
//! [`ChuckMonitor`] latches the first event of a run with its time. Units: N, N·mm, mm,
//! N/mm² (62 kPa = 0.062 N/mm²).

use arm::Pose;
use nalgebra::{Point3, Vector3};

use crate::error::{CellError, in_range, positive};
use crate::sander::ContactWrench;

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

/// The vacuum chuck's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VacuumChuck {
    /// Pose of the chuck frame (face centre, z up) in the world, mm.
    pub pose: Pose,
    /// Sealed diameter, mm (thesis: 120).
    pub diameter: f64,
    /// Vacuum (gauge) pressure, N/mm² (thesis: 62 kPa = 0.062).
    pub vacuum: f64,
    /// Friction coefficient of the soft rubber rings on wood (0.6).
    pub ring_friction: f64,
    /// Radii of the three rubber rings, mm (20, 38, 56 on a Ø120 face).
    pub ring_radii: [f64; 3],
    /// Mass of the bowl, kg (a Ø370 mm turned bowl: ≈ 1.5 kg).
    pub bowl_mass: f64,
}

impl Default for VacuumChuck {
    fn default() -> Self {
        Self {
            pose: Pose::identity(),
            diameter: 120.0,
            vacuum: 0.062,
            ring_friction: 0.6,
            ring_radii: [20.0, 38.0, 56.0],
            bowl_mass: 1.5,
        }
    }
}

/// How the bowl gave way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SlipMode {
    /// Pulled off the chuck.
    LiftOff,
    /// Slid sideways on the rings.
    Sliding,
    /// Tipped over the outer ring.
    Tipping,
    /// Turned about the chuck axis.
    Twisting,
}

/// A slip: which mode, the load that caused it and the capacity it exceeded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipEvent {
    /// The mode that gave way.
    pub mode: SlipMode,
    /// The load in that mode (N or N·mm).
    pub load: f64,
    /// The capacity in that mode at this load (N or N·mm).
    pub capacity: f64,
}

/// A load on the bowl, chuck frame: force (N) and moment about the chuck centre (N·mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BowlLoad {
    /// Force on the bowl, chuck frame, N.
    pub force: Vector3<f64>,
    /// Moment on the bowl about the chuck face centre, chuck frame, N·mm.
    pub moment: Vector3<f64>,
}

/// Capacities of the chuck at a given load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldingCapacity {
    /// Vacuum force `p_v·πD²/4`, N.
    pub vacuum_force: f64,
    /// Normal load on the rings `N`, N.
    pub ring_load: f64,
    /// Sliding capacity `μ_r·N`, N.
    pub sliding: f64,
    /// Tipping capacity `N·r_o`, N·mm.
    pub tipping: f64,
    /// Twisting capacity `μ_r·N·r̄`, N·mm.
    pub twisting: f64,
}

impl VacuumChuck {
    /// Checks every parameter; errors name the value and the allowed range.
    pub fn validated(self) -> Result<Self, CellError> {
        in_range("chuck diameter (mm)", self.diameter, 1.0, 2000.0, "mm")?;
        in_range(
            "vacuum (N/mm²)",
            self.vacuum,
            0.0,
            0.101325,
            "N/mm² (≤ 1 atm)",
        )?;
        in_range("ring friction", self.ring_friction, 0.0, 5.0, "")?;
        for r in self.ring_radii {
            in_range(
                "ring radius (mm)",
                r,
                0.0,
                0.5 * self.diameter,
                "mm (inside the chuck)",
            )?;
        }
        positive("bowl mass (kg)", self.bowl_mass, "kg")?;
        Ok(self)
    }

    /// Vacuum force `p_v·π·D²/4`, N (thesis values: 701 N).
    pub fn vacuum_force(&self) -> f64 {
        self.vacuum * std::f64::consts::PI * 0.25 * self.diameter * self.diameter
    }

    /// Capacities under `load` (see the module docs).
    pub fn capacity(&self, load: &BowlLoad) -> HoldingCapacity {
        let fv = self.vacuum_force();
        let n = fv - load.force.z;
        let r_out = self.ring_radii.iter().cloned().fold(0.0, f64::max);
        let r_mean = self.ring_radii.iter().sum::<f64>() / 3.0;
        let nn = n.max(0.0);
        HoldingCapacity {
            vacuum_force: fv,
            ring_load: n,
            sliding: self.ring_friction * nn,
            tipping: nn * r_out,
            twisting: self.ring_friction * nn * r_mean,
        }
    }

    /// The load on the bowl from a tool contact: the reaction of `contact` (the wrench on
    /// the tool, world frame, moment about `tool_point`), plus the bowl's weight acting at
    /// `bowl_com` (world, mm), in the chuck frame about its centre.
    pub fn load_from_contact(
        &self,
        contact: &ContactWrench,
        tool_point: &Point3<f64>,
        bowl_com: &Point3<f64>,
    ) -> BowlLoad {
        let centre = Point3::from(self.pose.translation.vector);
        let f_tool = -contact.force;
        let m_tool = -contact.moment + (tool_point - centre).cross(&f_tool);
        let weight = Vector3::new(0.0, 0.0, -self.bowl_mass * GRAVITY);
        let f = f_tool + weight;
        let m = m_tool + (bowl_com - centre).cross(&weight);
        BowlLoad {
            force: self.pose.inverse_transform_vector(&f),
            moment: self.pose.inverse_transform_vector(&m),
        }
    }

    /// The first mode in which `load` exceeds the chuck's capacity, if any.
    pub fn check(&self, load: &BowlLoad) -> Option<SlipEvent> {
        let c = self.capacity(load);
        let f_xy = load.force.x.hypot(load.force.y);
        let m_xy = load.moment.x.hypot(load.moment.y);
        let m_z = load.moment.z.abs();
        if c.ring_load <= 0.0 {
            return Some(SlipEvent {
                mode: SlipMode::LiftOff,
                load: load.force.z,
                capacity: c.vacuum_force,
            });
        }
        [
            (SlipMode::Sliding, f_xy, c.sliding),
            (SlipMode::Tipping, m_xy, c.tipping),
            (SlipMode::Twisting, m_z, c.twisting),
        ]
        .into_iter()
        .find(|&(_, l, cap)| l > cap)
        .map(|(mode, load, capacity)| SlipEvent {
            mode,
            load,
            capacity,
        })
    }
}

/// Watches a run for the first slip and remembers when it happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChuckMonitor {
    chuck: VacuumChuck,
    first_slip: Option<(f64, SlipEvent)>,
}

impl ChuckMonitor {
    /// A monitor of a validated chuck.
    pub fn new(chuck: VacuumChuck) -> Result<Self, CellError> {
        Ok(Self {
            chuck: chuck.validated()?,
            first_slip: None,
        })
    }

    /// The chuck.
    pub fn chuck(&self) -> &VacuumChuck {
        &self.chuck
    }

    /// Checks `load` at time `t` (s); returns the event the first time the chuck gives way.
    pub fn update(&mut self, t: f64, load: &BowlLoad) -> Option<SlipEvent> {
        if self.first_slip.is_some() {
            return None;
        }
        let e = self.chuck.check(load)?;
        self.first_slip = Some((t, e));
        Some(e)
    }

    /// The first slip of the run and its time (s), if any.
    pub fn first_slip(&self) -> Option<(f64, SlipEvent)> {
        self.first_slip
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(fx: f64, fz: f64, mx: f64, mz: f64) -> BowlLoad {
        BowlLoad {
            force: Vector3::new(fx, 0.0, fz),
            moment: Vector3::new(mx, 0.0, mz),
        }
    }

    /// Property: the thesis chuck holds with 62 kPa × π·60² mm² = 701 N of vacuum.
    #[test]
    fn vacuum_force_of_the_thesis_chuck() {
        let c = VacuumChuck::default();
        assert!((c.vacuum_force() - 0.062 * std::f64::consts::PI * 3600.0).abs() < 1e-9);
        assert!((c.vacuum_force() - 701.0).abs() < 1.0);
    }

    /// Property: slip triggers at the computed holding force, in each mode, and not below.
    #[test]
    fn slip_triggers_at_the_computed_holding_force() {
        let c = VacuumChuck::default();
        let press = -14.7; // the bowl's weight alone
        let cap = c.capacity(&load(0.0, press, 0.0, 0.0));
        assert!((cap.sliding - 0.6 * (c.vacuum_force() + 14.7)).abs() < 1e-9);
        assert_eq!(c.check(&load(cap.sliding * 0.999, press, 0.0, 0.0)), None);
        let e = c
            .check(&load(cap.sliding * 1.001, press, 0.0, 0.0))
            .unwrap();
        assert_eq!(e.mode, SlipMode::Sliding);
        assert!((e.capacity - cap.sliding).abs() < 1e-9);
        // Tipping about the outer ring.
        assert_eq!(c.check(&load(0.0, press, cap.tipping * 0.999, 0.0)), None);
        assert_eq!(
            c.check(&load(0.0, press, cap.tipping * 1.001, 0.0))
                .unwrap()
                .mode,
            SlipMode::Tipping
        );
        // Twisting.
        assert_eq!(
            c.check(&load(0.0, press, 0.0, cap.twisting * 1.001))
                .unwrap()
                .mode,
            SlipMode::Twisting
        );
        // Lift-off when pulling harder than the vacuum.
        assert_eq!(
            c.check(&load(0.0, c.vacuum_force() + 1.0, 0.0, 0.0))
                .unwrap()
                .mode,
            SlipMode::LiftOff
        );
        // Pressing down raises the sliding capacity.
        let hard = c.capacity(&load(0.0, -100.0, 0.0, 0.0));
        assert!(hard.sliding > cap.sliding);
    }

    /// Property: a monitor reports the first slip once, with its time.
    #[test]
    fn monitor_latches_first_slip() {
        let mut m = ChuckMonitor::new(VacuumChuck::default()).unwrap();
        assert!(m.update(0.1, &load(10.0, -10.0, 0.0, 0.0)).is_none());
        assert!(m.update(0.2, &load(1e4, -10.0, 0.0, 0.0)).is_some());
        assert!(m.update(0.3, &load(1e4, -10.0, 0.0, 0.0)).is_none());
        assert_eq!(m.first_slip().unwrap().0, 0.2);
    }

    /// Property: a sanding contact's reaction reaches the chuck with its lever arm.
    #[test]
    fn contact_load_includes_lever_arm() {
        let c = VacuumChuck::default();
        let w = ContactWrench {
            force: Vector3::new(0.0, 0.0, 10.0), // wood pushes the tool up
            ..ContactWrench::NONE
        };
        let l = c.load_from_contact(
            &w,
            &Point3::new(100.0, 0.0, 150.0),
            &Point3::new(0.0, 0.0, 80.0),
        );
        assert!((l.force.z - (-10.0 - 1.5 * GRAVITY)).abs() < 1e-9);
        // −10 N (down) at x = 100 mm: moment about y = x·F_z... (r × F)_y = z·Fx − x·Fz = 1000.
        assert!((l.moment.y - 1000.0).abs() < 1e-9);
        assert!(c.validated().is_ok());
        assert!(VacuumChuck { vacuum: 0.2, ..c }.validated().is_err());
    }
}
