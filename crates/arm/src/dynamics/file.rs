//! Inertial models in TOML, a file of their own beside the robot file (the geometry
//! stays in [`crate::robot_file`]).
//!
//! ```toml
//! gravity_m_s2 = 9.80665          # optional, default standard gravity
//! [[link]]                        # exactly six, link 1 first, in its Craig DH frame
//! mass_kg = 8.0
//! com_mm = [0.0, 0.0, -90.0]      # centre of mass, mm
//! inertia_kg_m2 = { xx = 0.0578, yy = 0.0578, zz = 0.0324, xy = 0.0, xz = 0.0, yz = 0.0 }
//!                                 # about the centre of mass, frame axes; xy/xz/yz default 0
//! [[joint]]                       # exactly six
//! rotor_inertia_kg_m2 = 1.2e-5    # motor side
//! viscous_nm_s_per_rad = 2.0      # joint side
//! coulomb_nm = 3.0                # joint side
//! torque_per_volt_nm_per_v = 0.08 # K, motor side
//! voltage_limit_v = 10.0          # optional, default 10
//! [payload]                       # optional (default: none), in the flange frame
//! mass_kg = 1.03
//! com_mm = [80.0, 0.0, 0.0]
//! inertia_kg_m2 = { xx = 0.0008, yy = 0.003, zz = 0.003 }
//! ```
//! Lengths are mm (DESIGN §3), inertias kg·m². Unknown keys are errors; every error names
//! the line.

use serde::{Deserialize, Serialize};
use toml::Spanned;

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::{DynamicModel, DynamicsError, JointDrive, LinkInertia, STANDARD_GRAVITY};
use crate::model::JOINT_COUNT;

/// Why an inertial-model file was rejected; `line` is 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct DynamicsFileError {
    /// Line of the offending key or value, 1-based.
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileModel {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gravity_m_s2: Option<Spanned<f64>>,
    link: Spanned<Vec<FileBody>>,
    joint: Spanned<Vec<FileDrive>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    payload: Option<FileBody>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileBody {
    mass_kg: Spanned<f64>,
    com_mm: Spanned<[f64; 3]>,
    inertia_kg_m2: Spanned<FileInertia>,
}

#[derive(Deserialize, Serialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct FileInertia {
    xx: f64,
    yy: f64,
    zz: f64,
    #[serde(default)]
    xy: f64,
    #[serde(default)]
    xz: f64,
    #[serde(default)]
    yz: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileDrive {
    rotor_inertia_kg_m2: Spanned<f64>,
    viscous_nm_s_per_rad: Spanned<f64>,
    coulomb_nm: Spanned<f64>,
    torque_per_volt_nm_per_v: Spanned<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    voltage_limit_v: Option<Spanned<f64>>,
}

fn line_of(source: &str, offset: usize) -> usize {
    source[..offset.min(source.len())].matches('\n').count() + 1
}

impl FileBody {
    fn to_inertia(&self) -> LinkInertia {
        let i = self.inertia_kg_m2.get_ref();
        LinkInertia {
            mass_kg: *self.mass_kg.get_ref(),
            com_mm: Vector3::from(*self.com_mm.get_ref()),
            inertia_kg_m2: Matrix3::new(i.xx, i.xy, i.xz, i.xy, i.yy, i.yz, i.xz, i.yz, i.zz),
        }
    }

    fn from_inertia(l: &LinkInertia) -> Self {
        let s = |v| Spanned::new(0..0, v);
        let i = &l.inertia_kg_m2;
        FileBody {
            mass_kg: s(l.mass_kg),
            com_mm: Spanned::new(0..0, [l.com_mm.x, l.com_mm.y, l.com_mm.z]),
            inertia_kg_m2: Spanned::new(
                0..0,
                FileInertia {
                    xx: i[(0, 0)],
                    yy: i[(1, 1)],
                    zz: i[(2, 2)],
                    xy: i[(0, 1)],
                    xz: i[(0, 2)],
                    yz: i[(1, 2)],
                },
            ),
        }
    }

    fn span_of(&self, what: &str) -> std::ops::Range<usize> {
        if what == "mass_kg" {
            self.mass_kg.span()
        } else if what.starts_with("com_mm") {
            self.com_mm.span()
        } else {
            self.inertia_kg_m2.span()
        }
    }
}

/// Reads an inertial model from TOML text (format in the module docs). Values are
/// validated as by [`DynamicModel::validate`]; errors name the line.
pub fn dynamic_model_from_toml(source: &str) -> Result<DynamicModel, DynamicsFileError> {
    let file: FileModel = toml::from_str(source).map_err(|e| DynamicsFileError {
        line: e.span().map_or(1, |s| line_of(source, s.start)),
        message: e.message().to_string(),
    })?;
    for (what, n, span) in [
        ("[[link]]", file.link.get_ref().len(), file.link.span()),
        ("[[joint]]", file.joint.get_ref().len(), file.joint.span()),
    ] {
        if n != JOINT_COUNT {
            return Err(DynamicsFileError {
                line: line_of(source, span.start),
                message: format!("found {n} {what} tables; an arm needs exactly {JOINT_COUNT}"),
            });
        }
    }
    let links = file.link.get_ref();
    let joints = file.joint.get_ref();
    let model = DynamicModel {
        links: std::array::from_fn(|i| links[i].to_inertia()),
        joints: std::array::from_fn(|i| {
            let j = &joints[i];
            JointDrive {
                rotor_inertia_kg_m2: *j.rotor_inertia_kg_m2.get_ref(),
                viscous_nm_s_per_rad: *j.viscous_nm_s_per_rad.get_ref(),
                coulomb_nm: *j.coulomb_nm.get_ref(),
                torque_per_volt_nm_per_v: *j.torque_per_volt_nm_per_v.get_ref(),
                voltage_limit_v: j.voltage_limit_v.as_ref().map_or(10.0, |v| *v.get_ref()),
            }
        }),
        payload: file
            .payload
            .as_ref()
            .map_or(LinkInertia::zero(), FileBody::to_inertia),
        gravity_m_s2: file
            .gravity_m_s2
            .as_ref()
            .map_or(STANDARD_GRAVITY, |g| *g.get_ref()),
    };
    model.validate().map_err(|e| {
        let span = match &e {
            DynamicsError::InvalidParameter {
                body, index, what, ..
            } => match *body {
                "link" => Some(links[index - 1].span_of(what)),
                "payload" => file.payload.as_ref().map(|p| p.span_of(what)),
                "joint" => {
                    let j = &joints[index - 1];
                    Some(match *what {
                        "rotor_inertia_kg_m2" => j.rotor_inertia_kg_m2.span(),
                        "viscous_nm_s_per_rad" => j.viscous_nm_s_per_rad.span(),
                        "coulomb_nm" => j.coulomb_nm.span(),
                        "torque_per_volt_nm_per_v" => j.torque_per_volt_nm_per_v.span(),
                        _ => j
                            .voltage_limit_v
                            .as_ref()
                            .map_or(j.coulomb_nm.span(), |v| v.span()),
                    })
                }
                _ => file.gravity_m_s2.as_ref().map(|g| g.span()),
            },
            _ => None,
        };
        DynamicsFileError {
            line: span.map_or(1, |s| line_of(source, s.start)),
            message: e.to_string(),
        }
    })?;
    Ok(model)
}

/// Writes a model as TOML that [`dynamic_model_from_toml`] reads back to the same model
/// (numbers in shortest round-trip form).
pub fn dynamic_model_to_toml(model: &DynamicModel) -> String {
    let s = |v| Spanned::new(0..0, v);
    let file = FileModel {
        gravity_m_s2: Some(s(model.gravity_m_s2)),
        link: Spanned::new(
            0..0,
            model.links.iter().map(FileBody::from_inertia).collect(),
        ),
        joint: Spanned::new(
            0..0,
            model
                .joints
                .iter()
                .map(|j| FileDrive {
                    rotor_inertia_kg_m2: s(j.rotor_inertia_kg_m2),
                    viscous_nm_s_per_rad: s(j.viscous_nm_s_per_rad),
                    coulomb_nm: s(j.coulomb_nm),
                    torque_per_volt_nm_per_v: s(j.torque_per_volt_nm_per_v),
                    voltage_limit_v: Some(s(j.voltage_limit_v)),
                })
                .collect(),
        ),
        payload: Some(FileBody::from_inertia(&model.payload)),
    };
    toml::to_string(&file).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_round_trips_through_toml() {
        // Protects writer/reader agreement: the preset comes back bit for bit, except
        // that the symmetric inertia is stored by its six independent entries.
        let m = DynamicModel::crs_a465();
        let text = dynamic_model_to_toml(&m);
        let back = dynamic_model_from_toml(&text).unwrap();
        assert_eq!(back, m, "{text}");
    }

    #[test]
    fn errors_name_the_line_and_key() {
        // Protects error reporting: an unknown key and an impossible value each point at
        // their own line.
        let m = DynamicModel::crs_a465();
        let text = dynamic_model_to_toml(&m);
        let bad_key = text.replacen("coulomb_nm", "coulomb", 1);
        let e = dynamic_model_from_toml(&bad_key).unwrap_err();
        let line = bad_key
            .lines()
            .position(|l| l.starts_with("coulomb ="))
            .unwrap()
            + 1;
        assert_eq!(e.line, line, "{e}");
        assert!(e.message.contains("coulomb"), "{e}");

        let neg = text.replacen("mass_kg = 5.2", "mass_kg = -5.2", 1);
        let e = dynamic_model_from_toml(&neg).unwrap_err();
        let line = neg
            .lines()
            .position(|l| l.starts_with("mass_kg = -5.2"))
            .unwrap()
            + 1;
        assert_eq!(e.line, line, "{e}");
        assert!(e.message.contains("mass_kg of link 3"), "{e}");
    }
}
