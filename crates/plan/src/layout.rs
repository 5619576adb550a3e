//! The cell layout the planner plans in (DESIGN §3, §5): where the bowl sits in the
//! world, which tool is on the flange, and how the robot is mounted.
//!
//! World frame: origin on the robot base at the table top, z up, x forward from the
//! robot. The bowl frame has its origin at the centre of the bowl's inside bottom
//! (cell's `profile` convention), z up along the bowl axis; its origin sits at
//! `(bowl_x_mm, bowl_y_mm, chuck_height_mm + bottom_thickness_mm)` in the world, since
//! the chuck stands on the table (top at z = 0) and the bowl's bottom on the chuck.
//!
//! The built-in default ([`Cell::default`]) was chosen by the placement search in
//! `examples/placement_search.rs`, which requires every trajectory/angle combination
//! the thesis ran on its one cell to plan — Trajectory 2 at 30° (most tables) and 45°
//! (Table 5.2), Trajectory 1 at 30° (Table 5.3) — plus Trajectory 1 at 45° and the ball
//! transfer unit on Trajectory 2 at 30° (world orientation, default timeline and
//! limits, one stance FUF), and scores a placement by the least over them of
//! min(joint-limit margin in rad, σ_min certified on every Cartesian sample).
//!
//! With the bowl axis in the arm's plane (y = 0) no placement plans them all: 0 of
//! 231 over x ∈ [420, 520] mm × chuck height ∈ [100, 300] mm (10 mm grid). Trajectory
//! 2 at 45° ends its pass with the wrist centre close to the shoulder and needs it at
//! least 342 mm away (closer, joint 3 folds past its −2.007 rad limit), which takes a
//! chuck ≥ 220–230 mm at x ≥ 470 mm (≥ 260–280 mm at x 450–460); Trajectory 1 at 30°
//! starts on the rim's top, S_p 33 mm outward of the touching point, and needs the
//! wrist centre within 635 mm (full stretch) of the shoulder there, which takes a
//! chuck 40–50 mm lower than Trajectory 2 at 45° allows at every x; lower chucks
//! further out, 45° meets the wrist singularity (the forearm along the tool axis,
//! joint 5 → 0). Moving the axis sideways by y adds y² to the
//! squared shoulder distance of both wrist positions, which lifts the near one
//! (centre) much more than the far one (rim), and takes the pass out of joint 1's
//! plane, so joint 5 stays off 0.
//!
//! Over x ∈ [425, 435] × y ∈ [200, 260] × chuck ∈ [120, 170] (5, 10, 10 mm; found
//! from coarser grids over x ∈ [300, 470], y ∈ [0, 400], chuck ∈ [60, 300]) the best is
//! x = 430 mm, y = 230 mm, chuck 140 mm (inside bottom at z = 155 mm), score 0.065;
//! closest joint limit (rad) / certified σ_min per combination: Trajectory 2 at 30°
//! 0.327 / 0.155, at 45° 0.153 / 0.082; Trajectory 1 at 30° 0.327 / 0.067, at 45°
//! 0.153 / 0.065; BTU 0.269 / 0.128 (the closest joint is joint 3, the elbow, at the
//! centre turn for the sander; Trajectory 1 at 30° has its least σ_min on the rim).
//! The grid was kept at x ≥ 425 and `--y0` also required Trajectory 2 at 30° to plan
//! with the axis moved to y = 0 (joint margin 0.056 rad there): the lab's built-in
//! scenario takes x and the chuck height from here but still sets y = 0, and
//! `bowlsand run` must keep planning until it reads [`DEFAULT_BOWL_Y_MM`]. Without that restriction the search prefers the bowl
//! further round (x 340, y 350, chuck 80 mm: score 0.132). Reproduce with
//! `cargo run --release -p plan --example placement_search 425 435 5 120 170 10 200 260 10 --y0`.

use std::f64::consts::PI;

use arm::{Pose, SerialArm};
use cell::{BowlDimensions, BowlProfile};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::error::{PlanError, in_range};
use crate::tool::{ContactShape, Tool};

/// Default bowl-axis distance from the robot base along world x, mm (chosen by the
/// placement search of the module docs).
pub const DEFAULT_BOWL_X_MM: f64 = 430.0;
/// Default bowl-axis offset from the robot base along world y, mm (chosen by the
/// placement search together with [`DEFAULT_BOWL_X_MM`]; why it is not 0: module docs).
pub const DEFAULT_BOWL_Y_MM: f64 = 230.0;
/// Default height of the chuck's top above the table top, mm (chuck + riser; chosen
/// by the placement search together with [`DEFAULT_BOWL_X_MM`]).
pub const DEFAULT_CHUCK_HEIGHT_MM: f64 = 140.0;
/// Wood between the chuck face and the bowl's inside bottom, mm (assumption).
pub const DEFAULT_BOTTOM_THICKNESS_MM: f64 = 15.0;
/// Height of the base of an inverted robot above the table, mm (with
/// [`DEFAULT_INVERTED_BASE_OFFSET_MM`], found by
/// `cargo run --release -p plan --example inverted_placement_search`).
pub const DEFAULT_INVERTED_BASE_Z_MM: f64 = 1250.0;
/// World (x, y) of an inverted robot's base from the bowl axis, mm. With joint 1 on
/// the bowl axis (at 1100–1450 mm high) no spiral of 0.5 turns or more plans: the
/// contact near the centre brings the wrist centre onto joint 1's axis (the shoulder
/// singularity) or past full stretch. 130 mm beyond the axis, 20 mm to the side and
/// 1250 mm high, a 0.9-turn spiral keeps certified σ_min ≥ 0.069 and every joint
/// 0.10 rad from its limit, and every neighbour of that placement on a 10 mm grid
/// plans too (a whole turn is refused there: σ_min 0.035 on its way to the rim).
pub const DEFAULT_INVERTED_BASE_OFFSET_MM: [f64; 2] = [130.0, -20.0];

/// The default inverted robot's base over a bowl axis at world (x, y), mm (world).
fn inverted_base_over(bowl_x_mm: f64, bowl_y_mm: f64) -> Vector3<f64> {
    let [dx, dy] = DEFAULT_INVERTED_BASE_OFFSET_MM;
    Vector3::new(bowl_x_mm + dx, bowl_y_mm + dy, DEFAULT_INVERTED_BASE_Z_MM)
}

/// How the robot is mounted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mounting {
    /// On the table, base at the world origin (the thesis).
    Upright,
    /// Hung above the bowl (thesis §6.3): the base at `base_mm` (world), rotated by π
    /// about world x, so the column points down.
    Inverted {
        /// Base origin in the world, mm.
        base_mm: Vector3<f64>,
    },
}

impl Mounting {
    /// World → robot base transform.
    pub fn base_pose(&self) -> Pose {
        match self {
            Mounting::Upright => Pose::identity(),
            Mounting::Inverted { base_mm } => Isometry3::from_parts(
                Translation3::from(*base_mm),
                UnitQuaternion::from_euler_angles(PI, 0.0, 0.0),
            ),
        }
    }

    /// The default inverted mounting over a bowl whose axis is at world (x, y), mm:
    /// the base [`DEFAULT_INVERTED_BASE_OFFSET_MM`] from the axis,
    /// [`DEFAULT_INVERTED_BASE_Z_MM`] above the table.
    pub fn inverted_over(bowl_x_mm: f64, bowl_y_mm: f64) -> Mounting {
        Mounting::Inverted {
            base_mm: inverted_base_over(bowl_x_mm, bowl_y_mm),
        }
    }

    /// "upright" or "inverted".
    pub fn name(&self) -> &'static str {
        match self {
            Mounting::Upright => "upright",
            Mounting::Inverted { .. } => "inverted",
        }
    }
}

/// A validated cell: bowl, its placement, the tool and the robot's mounting.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The bowl's nominal dimensions (all the controller knows).
    pub bowl: BowlDimensions,
    /// World x of the bowl axis, mm.
    pub bowl_x_mm: f64,
    /// World y of the bowl axis, mm (the pass runs in the plane y = bowl_y_mm).
    pub bowl_y_mm: f64,
    /// Chuck top above the table top, mm.
    pub chuck_height_mm: f64,
    /// Wood between the chuck and the inside bottom, mm.
    pub bottom_thickness_mm: f64,
    /// The end effector.
    pub tool: Tool,
    /// The robot's mounting.
    pub mounting: Mounting,
}

impl Default for Cell {
    fn default() -> Self {
        Cell {
            bowl: BowlDimensions::NOMINAL,
            bowl_x_mm: DEFAULT_BOWL_X_MM,
            bowl_y_mm: DEFAULT_BOWL_Y_MM,
            chuck_height_mm: DEFAULT_CHUCK_HEIGHT_MM,
            bottom_thickness_mm: DEFAULT_BOTTOM_THICKNESS_MM,
            tool: Tool::sander(),
            mounting: Mounting::Upright,
        }
    }
}

impl Cell {
    /// The default cell with the robot hung above the bowl
    /// ([`Mounting::inverted_over`] its axis).
    pub fn inverted() -> Cell {
        let c = Cell::default();
        Cell {
            mounting: Mounting::inverted_over(c.bowl_x_mm, c.bowl_y_mm),
            ..c
        }
    }

    /// World position of the bowl frame's origin (inside-bottom centre), mm.
    pub fn bowl_origin_mm(&self) -> Vector3<f64> {
        Vector3::new(
            self.bowl_x_mm,
            self.bowl_y_mm,
            self.chuck_height_mm + self.bottom_thickness_mm,
        )
    }

    /// The nominal profile of the bowl.
    pub fn profile(&self) -> Result<BowlProfile, PlanError> {
        Ok(BowlProfile::new(self.bowl)?)
    }

    /// The A465 carrying this cell's tool on this cell's mounting.
    pub fn arm(&self) -> SerialArm {
        SerialArm::crs_a465()
            .with_tool(self.tool.flange_to_tool())
            .with_base(self.mounting.base_pose())
    }

    /// Checks every number (bowl via the cell crate's validation).
    pub fn validated(self) -> Result<Cell, PlanError> {
        let bowl = self.bowl.validated()?;
        in_range("bowl x (mm)", self.bowl_x_mm, -2000.0, 2000.0, "mm")?;
        in_range("bowl y (mm)", self.bowl_y_mm, -2000.0, 2000.0, "mm")?;
        in_range(
            "chuck height (mm)",
            self.chuck_height_mm,
            -1000.0,
            2000.0,
            "mm",
        )?;
        in_range(
            "bottom thickness (mm)",
            self.bottom_thickness_mm,
            0.0,
            500.0,
            "mm",
        )?;
        if let Mounting::Inverted { base_mm } = self.mounting {
            for (name, v) in [
                ("inverted base x (mm)", base_mm.x),
                ("inverted base y (mm)", base_mm.y),
                ("inverted base z (mm)", base_mm.z),
            ] {
                in_range(name, v, -5000.0, 5000.0, "mm")?;
            }
        }
        let tool = self.tool.validated()?;
        Ok(Cell { bowl, tool, ..self })
    }

    /// Reads a cell from TOML text. Unknown keys are rejected; every error names the
    /// key and its line. Missing keys take the defaults. Layout:
    ///
    /// ```toml
    /// [bowl]            # mm
    /// rim_diameter_mm = 370.0
    /// depth_mm = 148.0
    /// flat_diameter_mm = 72.0
    /// rim_width_mm = 12.0
    /// [placement]       # mm, world frame
    /// bowl_x_mm = 560.0
    /// bowl_y_mm = 0.0
    /// chuck_height_mm = 60.0
    /// bottom_thickness_mm = 15.0
    /// [tool]
    /// kind = "sander"   # or "btu"
    /// offset_mm = 139.0 # flange face → tool point (pad centre / ball centre)
    /// contact_radius_mm = 38.0
    /// [mounting]
    /// kind = "upright"  # or "inverted"
    /// base_x_mm = 560.0 # inverted only: base origin in the world
    /// base_y_mm = 0.0
    /// base_z_mm = 1100.0
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Cell, PlanError> {
        let file: CellFile =
            toml::from_str(text).map_err(|e| PlanError::CellFile(e.to_string().trim().into()))?;
        let d = Cell::default();
        let b = file.bowl.unwrap_or_default();
        let p = file.placement.unwrap_or_default();
        let t = file.tool.unwrap_or_default();
        let m = file.mounting.unwrap_or_default();
        let mut tool = match t.kind.as_deref().unwrap_or("sander") {
            "sander" => Tool::sander(),
            "btu" => Tool::btu(),
            other => {
                return Err(PlanError::CellFile(format!(
                    "key `tool.kind` (line {}) = \"{other}\": must be \"sander\" or \"btu\"",
                    line_of(text, "kind")
                )));
            }
        };
        if let Some(o) = t.offset_mm {
            tool.offset_mm = o;
        }
        if let Some(r) = t.contact_radius_mm {
            tool.contact = match tool.contact {
                ContactShape::Pad { .. } => ContactShape::Pad { radius_mm: r },
                ContactShape::Ball { .. } => ContactShape::Ball { radius_mm: r },
            };
        }
        let bowl_x_mm = p.bowl_x_mm.unwrap_or(d.bowl_x_mm);
        let bowl_y_mm = p.bowl_y_mm.unwrap_or(d.bowl_y_mm);
        let mounting = match m.kind.as_deref().unwrap_or("upright") {
            "upright" => Mounting::Upright,
            "inverted" => {
                let base = inverted_base_over(bowl_x_mm, bowl_y_mm);
                Mounting::Inverted {
                    base_mm: Vector3::new(
                        m.base_x_mm.unwrap_or(base.x),
                        m.base_y_mm.unwrap_or(base.y),
                        m.base_z_mm.unwrap_or(base.z),
                    ),
                }
            }
            other => {
                return Err(PlanError::CellFile(format!(
                    "key `mounting.kind` (line {}) = \"{other}\": must be \"upright\" or \"inverted\"",
                    line_of(text, "kind")
                )));
            }
        };
        let cell = Cell {
            bowl: BowlDimensions {
                rim_diameter: b.rim_diameter_mm.unwrap_or(d.bowl.rim_diameter),
                depth: b.depth_mm.unwrap_or(d.bowl.depth),
                flat_diameter: b.flat_diameter_mm.unwrap_or(d.bowl.flat_diameter),
                rim_width: b.rim_width_mm.unwrap_or(d.bowl.rim_width),
            },
            bowl_x_mm,
            bowl_y_mm,
            chuck_height_mm: p.chuck_height_mm.unwrap_or(d.chuck_height_mm),
            bottom_thickness_mm: p.bottom_thickness_mm.unwrap_or(d.bottom_thickness_mm),
            tool,
            mounting,
        };
        cell.validated().map_err(|e| match e {
            PlanError::InvalidInput { name, .. }
            | PlanError::Bowl(cell::CellError::OutOfRange { name, .. })
            | PlanError::Bowl(cell::CellError::NotFinite { name, .. }) => {
                let key = key_for(name);
                PlanError::CellFile(format!(
                    "key `{key}` (line {}): {e}",
                    line_of(text, key.rsplit('.').next().unwrap_or(key))
                ))
            }
            PlanError::Bowl(cell::CellError::FlatWiderThanRim { .. }) => {
                PlanError::CellFile(format!(
                    "key `bowl.flat_diameter_mm` (line {}): {e}",
                    line_of(text, "flat_diameter_mm")
                ))
            }
            other => other,
        })
    }
}

/// The TOML key behind a validation name.
fn key_for(name: &str) -> &'static str {
    match name {
        n if n.starts_with("rim diameter") => "bowl.rim_diameter_mm",
        n if n.starts_with("depth") => "bowl.depth_mm",
        n if n.starts_with("flat diameter") => "bowl.flat_diameter_mm",
        n if n.starts_with("rim width") => "bowl.rim_width_mm",
        n if n.starts_with("bowl x") => "placement.bowl_x_mm",
        n if n.starts_with("bowl y") => "placement.bowl_y_mm",
        n if n.starts_with("chuck height") => "placement.chuck_height_mm",
        n if n.starts_with("bottom thickness") => "placement.bottom_thickness_mm",
        n if n.starts_with("tool offset") => "tool.offset_mm",
        n if n.contains("radius") => "tool.contact_radius_mm",
        n if n.starts_with("inverted base x") => "mounting.base_x_mm",
        n if n.starts_with("inverted base y") => "mounting.base_y_mm",
        n if n.starts_with("inverted base z") => "mounting.base_z_mm",
        _ => "?",
    }
}

/// 1-based line of the first `key =` in `text` (0 when absent: the default was used).
fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map_or(0, |i| i + 1)
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CellFile {
    bowl: Option<BowlSection>,
    placement: Option<PlacementSection>,
    tool: Option<ToolSection>,
    mounting: Option<MountingSection>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct BowlSection {
    rim_diameter_mm: Option<f64>,
    depth_mm: Option<f64>,
    flat_diameter_mm: Option<f64>,
    rim_width_mm: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlacementSection {
    bowl_x_mm: Option<f64>,
    bowl_y_mm: Option<f64>,
    chuck_height_mm: Option<f64>,
    bottom_thickness_mm: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToolSection {
    kind: Option<String>,
    offset_mm: Option<f64>,
    contact_radius_mm: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MountingSection {
    kind: Option<String>,
    base_x_mm: Option<f64>,
    base_y_mm: Option<f64>,
    base_z_mm: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a full file round-trips into the cell it describes.
    #[test]
    fn cell_file_is_read() {
        let c = Cell::from_toml_str(
            "[bowl]\nrim_diameter_mm = 300\ndepth_mm = 120\n[tool]\nkind = \"btu\"\n[mounting]\nkind = \"inverted\"\nbase_z_mm = 1200\n",
        )
        .unwrap();
        assert_eq!(c.bowl.rim_diameter, 300.0);
        assert_eq!(c.tool.name, "btu");
        assert!(matches!(c.mounting, Mounting::Inverted { base_mm } if base_mm.z == 1200.0));
        assert_eq!(Cell::from_toml_str("").unwrap(), Cell::default());
    }

    /// Property: unknown keys and bad values are refused, naming key and line.
    #[test]
    fn cell_file_errors_name_key_and_line() {
        let e = Cell::from_toml_str("[bowl]\ndepth_mm = 100\ncolour = 3\n").unwrap_err();
        let m = e.to_string();
        assert!(m.contains("colour") && m.contains("line 3"), "{m}");
        let e = Cell::from_toml_str("[bowl]\n\ndepth_mm = -4\n").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("bowl.depth_mm") && m.contains("line 3") && m.contains("-4"),
            "{m}"
        );
        let e = Cell::from_toml_str("[bowl]\nflat_diameter_mm = 400\n").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("flat_diameter_mm") && m.contains("line 2"),
            "{m}"
        );
        let e = Cell::from_toml_str("[tool]\nkind = \"drill\"\n").unwrap_err();
        assert!(e.to_string().contains("tool.kind"), "{e}");
    }
}
