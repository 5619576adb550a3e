//! Arms described in TOML: reading a [`SerialArm`] from a file and writing one back.
//!
//! ```toml
//! name = "CRS A465"
//! [[joint]]                 # exactly six, joint 1 first
//! name = "waist"
//! alpha_rad = 0.0           # Craig DH: twist before the joint
//! a_mm = 0.0                #           length before the joint
//! d_mm = 0.0                #           offset along the joint axis
//! offset_rad = 0.0          # kinematic = wrap(user + offset)
//! min_rad = -3.0            # user-space limits
//! max_rad = 3.0
//! max_speed_rad_s = 3.14
//! ready_rad = 0.0
//! gear_ratio = 100.0
//! encoder_pulses_per_rev = 1000.0
//! coupling = { joint = 2, factor = -0.01 }   # optional: this motor also turns with joint 2
//! [shoulder]                # optional transforms base, shoulder, flange, tool
//! translation_mm = [0.0, 0.0, 330.2]
//! yaw_pitch_roll_rad = [0.0, 0.0, 0.0]
//! ```
//! Unknown keys are errors; every error names the line.

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::model::{
    ArmDescription, DhLink, JOINT_COUNT, JointLimit, JointVector, ModelError, SerialArm,
};
use crate::pose::{Pose, WorldCoordinates};

/// Why a robot file was rejected; `line` is 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct RobotFileError {
    /// Line of the offending key or value, 1-based.
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileArm {
    name: String,
    joint: Spanned<Vec<FileJoint>>,
    base: Option<FileTransform>,
    shoulder: Option<FileTransform>,
    flange: Option<FileTransform>,
    tool: Option<FileTransform>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileJoint {
    name: String,
    alpha_rad: Spanned<f64>,
    a_mm: Spanned<f64>,
    d_mm: Spanned<f64>,
    offset_rad: Spanned<f64>,
    min_rad: Spanned<f64>,
    max_rad: Spanned<f64>,
    max_speed_rad_s: Spanned<f64>,
    ready_rad: Spanned<f64>,
    gear_ratio: Spanned<f64>,
    encoder_pulses_per_rev: Spanned<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    coupling: Option<Spanned<FileCoupling>>,
}

#[derive(Deserialize, Serialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct FileCoupling {
    joint: usize,
    factor: f64,
}

#[derive(Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct FileTransform {
    #[serde(default)]
    translation_mm: [f64; 3],
    #[serde(default)]
    yaw_pitch_roll_rad: [f64; 3],
}

impl FileTransform {
    fn to_pose(&self) -> Pose {
        let [x, y, z] = self.translation_mm;
        let [yaw, pitch, roll] = self.yaw_pitch_roll_rad;
        WorldCoordinates::from_array([x, y, z, yaw, pitch, roll]).to_pose()
    }

    fn from_pose(pose: &Pose) -> Self {
        let w = WorldCoordinates::from_pose(pose);
        FileTransform {
            translation_mm: [w.x, w.y, w.z],
            yaw_pitch_roll_rad: [w.yaw, w.pitch, w.roll],
        }
    }
}

fn line_of(source: &str, offset: usize) -> usize {
    source[..offset.min(source.len())].matches('\n').count() + 1
}

/// Reads an arm from TOML text (see the module docs for the format).
pub fn arm_from_toml(source: &str) -> Result<SerialArm, RobotFileError> {
    let file: FileArm = toml::from_str(source).map_err(|e| RobotFileError {
        line: e.span().map_or(1, |s| line_of(source, s.start)),
        message: e.message().to_string(),
    })?;
    let joints = file.joint.get_ref();
    if joints.len() != JOINT_COUNT {
        return Err(RobotFileError {
            line: line_of(source, file.joint.span().start),
            message: format!(
                "found {} [[joint]] tables; an arm needs exactly {JOINT_COUNT}",
                joints.len()
            ),
        });
    }
    let get =
        |f: fn(&FileJoint) -> &Spanned<f64>| JointVector::from_fn(|i, _| *f(&joints[i]).get_ref());
    let mut couplings = Vec::new();
    for (i, j) in joints.iter().enumerate() {
        if let Some(c) = &j.coupling {
            let c = c.get_ref();
            // Files number joints from 1; a 0 would wrap, so map it out of range instead.
            couplings.push((i, c.joint.checked_sub(1).unwrap_or(usize::MAX), c.factor));
        }
    }
    let transform =
        |t: &Option<FileTransform>| t.as_ref().map_or(Pose::identity(), FileTransform::to_pose);
    let description = ArmDescription {
        name: file.name.clone(),
        joint_names: std::array::from_fn(|i| joints[i].name.clone()),
        links: std::array::from_fn(|i| DhLink {
            alpha_rad: *joints[i].alpha_rad.get_ref(),
            a_mm: *joints[i].a_mm.get_ref(),
            d_mm: *joints[i].d_mm.get_ref(),
        }),
        joint_offsets_rad: get(|j| &j.offset_rad),
        limits: std::array::from_fn(|i| JointLimit {
            min_rad: *joints[i].min_rad.get_ref(),
            max_rad: *joints[i].max_rad.get_ref(),
        }),
        max_speed_rad_s: get(|j| &j.max_speed_rad_s),
        base: transform(&file.base),
        shoulder: transform(&file.shoulder),
        flange: transform(&file.flange),
        tool: transform(&file.tool),
        ready_user_rad: get(|j| &j.ready_rad),
        gear_ratio: get(|j| &j.gear_ratio),
        encoder_pulses_per_rev: get(|j| &j.encoder_pulses_per_rev),
        couplings,
    };
    SerialArm::new(description).map_err(|e| {
        let line = match &e {
            ModelError::InvalidJointValue { joint, what, .. } => {
                let j = &joints[joint - 1];
                let span = match *what {
                    "alpha_rad" => j.alpha_rad.span(),
                    "a_mm" => j.a_mm.span(),
                    "d_mm" => j.d_mm.span(),
                    "offset_rad" => j.offset_rad.span(),
                    "min_rad" => j.min_rad.span(),
                    "max_rad" => j.max_rad.span(),
                    "max_speed_rad_s" => j.max_speed_rad_s.span(),
                    "ready_rad" => j.ready_rad.span(),
                    "gear_ratio" => j.gear_ratio.span(),
                    _ => j.encoder_pulses_per_rev.span(),
                };
                line_of(source, span.start)
            }
            ModelError::InvalidTransform { .. } => joints
                .iter()
                .find_map(|j| j.coupling.as_ref())
                .map_or(1, |c| line_of(source, c.span().start)),
        };
        RobotFileError {
            line,
            message: e.to_string(),
        }
    })
}

/// Writes an arm as TOML that [`arm_from_toml`] reads back to the same model.
pub fn arm_to_toml(arm: &SerialArm) -> String {
    let t = arm.transmission();
    let s = |v: f64| Spanned::new(0..0, v);
    let joints: Vec<FileJoint> = (0..JOINT_COUNT)
        .map(|i| {
            let coupling = (0..JOINT_COUNT)
                .find(|&k| k != i && t.coupling[(i, k)] != 0.0)
                .map(|k| {
                    Spanned::new(
                        0..0,
                        FileCoupling {
                            joint: k + 1,
                            factor: t.coupling[(i, k)],
                        },
                    )
                });
            FileJoint {
                name: arm.joint_names()[i].clone(),
                alpha_rad: s(arm.links()[i].alpha_rad),
                a_mm: s(arm.links()[i].a_mm),
                d_mm: s(arm.links()[i].d_mm),
                offset_rad: s(arm.joint_offsets_rad()[i]),
                min_rad: s(arm.limits()[i].min_rad),
                max_rad: s(arm.limits()[i].max_rad),
                max_speed_rad_s: s(arm.max_speed_rad_s()[i]),
                ready_rad: s(arm.ready_position()[i]),
                gear_ratio: s(t.gear_ratio[i]),
                encoder_pulses_per_rev: s(t.encoder_pulses_per_rev[i]),
                coupling,
            }
        })
        .collect();
    #[derive(Serialize)]
    struct Out<'a> {
        name: &'a str,
        base: FileTransform,
        shoulder: FileTransform,
        flange: FileTransform,
        tool: FileTransform,
        joint: Vec<FileJoint>,
    }
    let out = Out {
        name: arm.name(),
        base: FileTransform::from_pose(arm.base()),
        shoulder: FileTransform::from_pose(arm.shoulder()),
        flange: FileTransform::from_pose(arm.flange()),
        tool: FileTransform::from_pose(arm.tool()),
        joint: joints,
    };
    toml::to_string(&out).unwrap_or_default()
}
