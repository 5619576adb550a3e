//! The end-effector stack as the planner sees it: where the tool point is, what
//! touches the bowl, and the bodies behind it that must stay clear of the wood.
//!
//! Frame: the tool frame has the flange frame's axes (identity rotation) and sits
//! `offset_mm` along the flange's +x axis, which on the A465 is the wrist's approach
//! direction (out of the flange face). The pressing direction `u` (from the tool into
//! the work) is tool +x. At the ready position the tool frame is aligned with the
//! world, so the tool faces world +x.

use arm::Pose;
use nalgebra::Vector3;

use crate::error::{PlanError, positive};

/// What touches the bowl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactShape {
    /// The orbital sander's flat, round pad: a disc of this radius (mm) whose centre
    /// is the tool point and whose normal is tool +x.
    Pad {
        /// Pad radius, mm (3-inch pad: 38 mm).
        radius_mm: f64,
    },
    /// The ball transfer unit's ball: a sphere of this radius (mm) centred on the
    /// tool point.
    Ball {
        /// Ball radius, mm (≈ 12.7 mm for a 1-inch ball).
        radius_mm: f64,
    },
}

/// A solid cylinder on the tool axis, from `from_mm` to `to_mm` behind the tool point
/// (along −u), used by the clearance check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolBody {
    /// What it is ("JR3 sensor", "adapter plate", "sander body").
    pub name: &'static str,
    /// Start, mm behind the tool point along the tool axis.
    pub from_mm: f64,
    /// End, mm behind the tool point (towards the flange).
    pub to_mm: f64,
    /// Radius, mm.
    pub radius_mm: f64,
}

/// The end-effector stack: flange → tool point offset, contact shape, bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct Tool {
    /// Which tool, for messages: "sander" or "btu".
    pub name: &'static str,
    /// Flange face to tool point along the flange's +x axis, mm.
    pub offset_mm: f64,
    /// What touches the bowl.
    pub contact: ContactShape,
    /// Cylinders behind the tool point checked for clearance.
    pub bodies: Vec<ToolBody>,
}

/// JR3 force sensor thickness, mm (assumption: a 67/100-series JR3 is 25–39 mm
/// thick; the thesis's stack used 39 mm).
pub const JR3_THICKNESS_MM: f64 = 39.0;
/// JR3 body radius, mm (assumption: Ø 100 mm housing).
pub const JR3_RADIUS_MM: f64 = 50.0;
/// Aluminium adapter plate between sensor and tool (thesis Fig. 3.14), mm (assumption).
pub const ADAPTER_THICKNESS_MM: f64 = 10.0;
/// Adapter plate radius, mm (assumption).
pub const ADAPTER_RADIUS_MM: f64 = 45.0;
/// 3M 3-inch orbital sander, adapter face to pad face, mm (assumption: ≈ 90 mm for a
/// low-profile 3-inch pneumatic sander).
pub const SANDER_LENGTH_MM: f64 = 90.0;
/// Sander pad radius, mm (3 inch = 76.2 mm diameter).
pub const SANDER_PAD_RADIUS_MM: f64 = 38.0;
/// Sander pad thickness (backing + foam) before the body starts, mm (assumption).
pub const SANDER_PAD_THICKNESS_MM: f64 = 12.0;
/// Sander body radius behind the pad, mm (assumption; slightly inside the pad).
pub const SANDER_BODY_RADIUS_MM: f64 = 34.0;
/// Ball transfer unit, adapter face to ball centre, mm (assumption).
pub const BTU_LENGTH_MM: f64 = 55.0;
/// BTU ball radius, mm (1-inch ball).
pub const BTU_BALL_RADIUS_MM: f64 = 12.7;
/// BTU housing radius, mm (assumption).
pub const BTU_HOUSING_RADIUS_MM: f64 = 20.0;

impl Tool {
    /// The thesis's sander stack: JR3 39 mm + adapter 10 mm + 3M 3-inch sander 90 mm
    /// → tool point 139 mm from the flange; pad radius 38 mm.
    pub fn sander() -> Tool {
        let s = SANDER_LENGTH_MM;
        Tool {
            name: "sander",
            offset_mm: JR3_THICKNESS_MM + ADAPTER_THICKNESS_MM + s,
            contact: ContactShape::Pad {
                radius_mm: SANDER_PAD_RADIUS_MM,
            },
            bodies: vec![
                ToolBody {
                    name: "sander body",
                    from_mm: SANDER_PAD_THICKNESS_MM,
                    to_mm: s,
                    radius_mm: SANDER_BODY_RADIUS_MM,
                },
                ToolBody {
                    name: "adapter plate",
                    from_mm: s,
                    to_mm: s + ADAPTER_THICKNESS_MM,
                    radius_mm: ADAPTER_RADIUS_MM,
                },
                ToolBody {
                    name: "JR3 sensor",
                    from_mm: s + ADAPTER_THICKNESS_MM,
                    to_mm: s + ADAPTER_THICKNESS_MM + JR3_THICKNESS_MM,
                    radius_mm: JR3_RADIUS_MM,
                },
            ],
        }
    }

    /// The ball transfer unit in the sander's place: JR3 39 mm + adapter 10 mm + BTU
    /// 55 mm → tool point (ball centre) 104 mm from the flange; ball radius 12.7 mm.
    pub fn btu() -> Tool {
        let b = BTU_LENGTH_MM;
        Tool {
            name: "btu",
            offset_mm: JR3_THICKNESS_MM + ADAPTER_THICKNESS_MM + b,
            contact: ContactShape::Ball {
                radius_mm: BTU_BALL_RADIUS_MM,
            },
            bodies: vec![
                ToolBody {
                    name: "BTU housing",
                    from_mm: BTU_BALL_RADIUS_MM + 2.0,
                    to_mm: b,
                    radius_mm: BTU_HOUSING_RADIUS_MM,
                },
                ToolBody {
                    name: "adapter plate",
                    from_mm: b,
                    to_mm: b + ADAPTER_THICKNESS_MM,
                    radius_mm: ADAPTER_RADIUS_MM,
                },
                ToolBody {
                    name: "JR3 sensor",
                    from_mm: b + ADAPTER_THICKNESS_MM,
                    to_mm: b + ADAPTER_THICKNESS_MM + JR3_THICKNESS_MM,
                    radius_mm: JR3_RADIUS_MM,
                },
            ],
        }
    }

    /// Checks the numbers: offset, radii and body extents positive and finite.
    pub fn validated(self) -> Result<Tool, PlanError> {
        positive("tool offset (mm)", self.offset_mm, "mm")?;
        match self.contact {
            ContactShape::Pad { radius_mm } => positive("pad radius (mm)", radius_mm, "mm")?,
            ContactShape::Ball { radius_mm } => positive("ball radius (mm)", radius_mm, "mm")?,
        };
        for b in &self.bodies {
            positive("tool body radius (mm)", b.radius_mm, "mm")?;
            positive("tool body length (mm)", b.to_mm - b.from_mm, "mm")?;
        }
        Ok(self)
    }

    /// The flange → tool point transform: `offset_mm` along flange +x, no rotation.
    pub fn flange_to_tool(&self) -> Pose {
        Pose::translation(self.offset_mm, 0.0, 0.0)
    }

    /// Radius of the contact shape, mm.
    pub fn contact_radius_mm(&self) -> f64 {
        match self.contact {
            ContactShape::Pad { radius_mm } | ContactShape::Ball { radius_mm } => radius_mm,
        }
    }

    /// Clearance sample points of the bodies for a tool point `tcp` and pressing
    /// direction `u` with in-plane unit axes `e1`, `e2` (all in one frame, mm):
    /// `rings` points on each end circle of every body. Appends to `out`.
    pub fn body_points(
        &self,
        tcp: &Vector3<f64>,
        u: &Vector3<f64>,
        e1: &Vector3<f64>,
        e2: &Vector3<f64>,
        rings: usize,
        out: &mut Vec<(usize, Vector3<f64>)>,
    ) {
        let ring = crate::contact::unit_ring(rings);
        self.for_each_body_point(tcp, u, e1, e2, &ring, |k, p| out.push((k, p)));
    }

    /// Calls `visit(body index, point)` for the points of [`Tool::body_points`], in
    /// the same order, with the end circles' directions given as `(cos, sin)` pairs
    /// from [`crate::contact::unit_ring`]; allocation-free for the per-sample checks.
    #[inline]
    pub fn for_each_body_point(
        &self,
        tcp: &Vector3<f64>,
        u: &Vector3<f64>,
        e1: &Vector3<f64>,
        e2: &Vector3<f64>,
        ring: &[(f64, f64)],
        mut visit: impl FnMut(usize, Vector3<f64>),
    ) {
        for (k, b) in self.bodies.iter().enumerate() {
            for along in [b.from_mm, b.to_mm] {
                let c = tcp - u * along;
                for &(co, s) in ring {
                    visit(k, c + (e1 * co + e2 * s) * b.radius_mm);
                }
            }
        }
    }
}
