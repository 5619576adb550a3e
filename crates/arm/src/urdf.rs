//! URDF export of an arm with its inertial model, for standard tools (RViz, Pinocchio,
//! MuJoCo's importer, `urdf-rs`).
//!
//! Kinematic tree: `world` →(Base) `base_link` →(Shoulder·DH₁) `link1` → … → `link6`
//! →(Flange) `flange`, with `payload` (the tool's mass, identity) and `tool` (the tool
//! point, Tool transform) fixed on the flange. Each revolute joint's origin is its Craig DH
//! constant part with the user→kinematic offset folded in,
//! `Rx(α_{i−1}) Tx(a_{i−1}) Rz(δᵢ) Tz(dᵢ)` (Rz and Tz commute), so that the URDF joint
//! angle *is* the user angle and link i's frame is DH frame i. Inertials are the model's
//! (centre of mass and inertia about it, in the link frame), the payload separately;
//! limits are the user-space limits, the speed limits and `K·|r|·V_max` as effort; viscous
//! and Coulomb friction go to `<dynamics damping friction>`.
//!
//! URDF units: metres, kilograms, kg·m², radians; our millimetres are converted.

use std::fmt::Write as _;

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::inertia::M_PER_MM;
use crate::dynamics::{DynamicModel, DynamicsError, LinkInertia};
use crate::model::{Frame, JOINT_COUNT, SerialArm};
use crate::pose::yaw_pitch_roll;

/// Characters safe in a URDF name: letters, digits, `_` and `-`; anything else
/// (spaces, quotes, `<`) becomes `_`, so names need no XML escaping.
fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "unnamed".into() } else { s }
}

fn origin(frame: &Frame) -> String {
    let t = frame.translation * M_PER_MM;
    let (yaw, pitch, roll) = yaw_pitch_roll(&frame.rotation);
    format!(
        r#"<origin xyz="{} {} {}" rpy="{} {} {}"/>"#,
        t.x, t.y, t.z, roll, pitch, yaw
    )
}

fn inertial(out: &mut String, body: &LinkInertia) {
    if body.mass_kg <= 0.0 {
        // URDF tools reject massless inertials; a massless link simply has none.
        return;
    }
    let c = body.com_mm * M_PER_MM;
    let i = &body.inertia_kg_m2;
    let _ = write!(
        out,
        "    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      \
         <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n",
        c.x,
        c.y,
        c.z,
        body.mass_kg,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    );
}

fn link(out: &mut String, name: &str, body: Option<&LinkInertia>) {
    let _ = writeln!(out, "  <link name=\"{name}\">");
    if let Some(b) = body {
        inertial(out, b);
    }
    let _ = writeln!(out, "  </link>");
}

fn fixed_joint(out: &mut String, name: &str, parent: &str, child: &str, frame: &Frame) {
    let _ = writeln!(
        out,
        "  <joint name=\"{name}\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    {}\n  </joint>",
        origin(frame)
    );
}

/// The joint origin of joint `i` (0-based) in its parent link's frame:
/// `Rx(α) Tx(a) Rz(δ) Tz(d)`, translation in mm.
pub fn joint_origin(arm: &SerialArm, i: usize) -> Frame {
    let l = &arm.links()[i];
    let (sa, ca) = l.alpha_rad.sin_cos();
    let (sd, cd) = arm.joint_offsets_rad()[i].sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
    let rz = Matrix3::new(cd, -sd, 0.0, sd, cd, 0.0, 0.0, 0.0, 1.0);
    Frame {
        rotation: rx * rz,
        translation: Vector3::new(l.a_mm, -sa * l.d_mm, ca * l.d_mm),
    }
}

/// The URDF document of `arm` with the inertial `model` (layout in the module docs).
pub fn to_urdf(arm: &SerialArm, model: &DynamicModel) -> Result<String, DynamicsError> {
    model.validate()?;
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- {} exported by bowlsand: joint angles are user angles; inertials are the model's (the A465 preset's are assumptions). -->",
        sanitize(arm.name())
    );
    let _ = writeln!(out, "<robot name=\"{}\">", sanitize(arm.name()));
    link(&mut out, "world", None);
    fixed_joint(
        &mut out,
        "base_mount",
        "world",
        "base_link",
        &Frame::from_pose(arm.base()),
    );
    link(&mut out, "base_link", None);
    let shoulder = Frame::from_pose(arm.shoulder());
    let t = arm.transmission();
    let mut parent = "base_link".to_string();
    let mut used = std::collections::HashSet::new();
    for i in 0..JOINT_COUNT {
        let child = format!("link{}", i + 1);
        let o = if i == 0 {
            shoulder.compose(&joint_origin(arm, 0))
        } else {
            joint_origin(arm, i)
        };
        let mut name = sanitize(&arm.joint_names()[i]);
        if !used.insert(name.clone())
            || ["base_mount", "flange_mount", "payload_mount", "tool_mount"]
                .contains(&name.as_str())
        {
            name = format!("joint{}", i + 1);
            used.insert(name.clone());
        }
        let lim = &arm.limits()[i];
        let drive = &model.joints[i];
        let effort =
            drive.torque_per_volt_nm_per_v.abs() * t.gear_ratio[i].abs() * drive.voltage_limit_v;
        let _ = writeln!(
            out,
            "  <joint name=\"{name}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    {}\n    \
             <axis xyz=\"0 0 1\"/>\n    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>\n    \
             <dynamics damping=\"{}\" friction=\"{}\"/>\n  </joint>",
            origin(&o),
            lim.min_rad,
            lim.max_rad,
            effort,
            arm.max_speed_rad_s()[i],
            drive.viscous_nm_s_per_rad,
            drive.coulomb_nm
        );
        link(&mut out, &child, Some(&model.links[i]));
        parent = child;
    }
    fixed_joint(
        &mut out,
        "flange_mount",
        "link6",
        "flange",
        &Frame::from_pose(arm.flange()),
    );
    link(&mut out, "flange", None);
    fixed_joint(
        &mut out,
        "payload_mount",
        "flange",
        "payload",
        &Frame::identity(),
    );
    link(&mut out, "payload", Some(&model.payload));
    fixed_joint(
        &mut out,
        "tool_mount",
        "flange",
        "tool",
        &Frame::from_pose(arm.tool()),
    );
    link(&mut out, "tool", None);
    let _ = writeln!(out, "</robot>");
    Ok(out)
}
