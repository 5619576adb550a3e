//! The run log as MCAP, openable in Foxglove: four topics with JSON messages and
//! JSON Schemas, one message per control sample each, stamped with the run's
//! simulated time (ns from the start):
//!
//! - `/force`: `f`, `s_f` and the simulator's true contact force, N (world);
//! - `/position`: `s_p`, `p`, `p_o` and the error `s_p − p`, mm (world);
//! - `/joints`: joint set-points and encoder angles (rad) and motor volts;
//! - `/status`: expected and measured contact, controller status, event marker.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use mcap::records::MessageHeader;
use mcap::{WriteOptions, Writer};
use nalgebra::Vector3;

use crate::error::LabError;
use crate::log::{LogRow, status_name};

const VEC3: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;

fn vec3(out: &mut String, name: &str, v: &Vector3<f64>) {
    let _ = write!(out, r#""{name}":{{"x":{},"y":{},"z":{}}}"#, v.x, v.y, v.z);
}

fn array(out: &mut String, name: &str, v: &[f64]) {
    let _ = write!(out, r#""{name}":["#);
    for (i, x) in v.iter().enumerate() {
        let _ = write!(out, "{}{x}", if i == 0 { "" } else { "," });
    }
    out.push(']');
}

fn schema(properties: &[(&str, &str)]) -> String {
    let props: Vec<String> = properties
        .iter()
        .map(|(k, v)| format!(r#""{k}":{v}"#))
        .collect();
    format!(
        r#"{{"type":"object","properties":{{"time_s":{{"type":"number"}},{}}}}}"#,
        props.join(",")
    )
}

/// Writes `rows` to `path` as MCAP (module docs).
pub fn write_mcap(path: &Path, rows: &[LogRow]) -> Result<(), LabError> {
    let fail = |e: mcap::McapError| LabError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let file = File::create(path).map_err(LabError::io(path))?;
    let mut w: Writer<BufWriter<File>> = WriteOptions::new()
        .compression(None)
        .profile("")
        .library("bowlsand")
        .create(BufWriter::new(file))
        .map_err(fail)?;
    let numbers = r#"{"type":"array","items":{"type":"number"}}"#;
    let topics = [
        (
            "/force",
            schema(&[("f", VEC3), ("s_f", VEC3), ("true_f", VEC3)]),
        ),
        (
            "/position",
            schema(&[("s_p", VEC3), ("p", VEC3), ("p_o", VEC3), ("error", VEC3)]),
        ),
        (
            "/joints",
            schema(&[
                ("setpoints_rad", numbers),
                ("measured_rad", numbers),
                ("volts", numbers),
            ]),
        ),
        (
            "/status",
            schema(&[
                ("expected_contact", r#"{"type":"boolean"}"#),
                ("contact", r#"{"type":"boolean"}"#),
                ("status", r#"{"type":"string"}"#),
                ("event", r#"{"type":"string"}"#),
            ]),
        ),
    ];
    let mut channels = [0u16; 4];
    for (i, (topic, s)) in topics.iter().enumerate() {
        let name = format!("bowlsand{}", topic.replace('/', "."));
        let schema_id = w
            .add_schema(&name, "jsonschema", s.as_bytes())
            .map_err(fail)?;
        channels[i] = w
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(fail)?;
    }
    let mut msg = String::with_capacity(512);
    for (seq, r) in rows.iter().enumerate() {
        let t_ns = (r.time_s * 1e9).round().max(0.0) as u64;
        for (k, channel) in channels.iter().enumerate() {
            msg.clear();
            let _ = write!(msg, r#"{{"time_s":{},"#, r.time_s);
            match k {
                0 => {
                    vec3(&mut msg, "f", &r.f);
                    msg.push(',');
                    vec3(&mut msg, "s_f", &r.s_f);
                    msg.push(',');
                    vec3(&mut msg, "true_f", &r.true_f);
                }
                1 => {
                    vec3(&mut msg, "s_p", &r.s_p);
                    msg.push(',');
                    vec3(&mut msg, "p", &r.p);
                    msg.push(',');
                    vec3(&mut msg, "p_o", &r.p_o);
                    msg.push(',');
                    vec3(&mut msg, "error", &r.position_error());
                }
                2 => {
                    array(&mut msg, "setpoints_rad", &r.joint_setpoints_rad);
                    msg.push(',');
                    array(&mut msg, "measured_rad", &r.joints_rad);
                    msg.push(',');
                    array(&mut msg, "volts", &r.volts);
                }
                _ => {
                    let _ = write!(
                        msg,
                        r#""expected_contact":{},"contact":{},"status":"{}","event":"{}""#,
                        r.expected_contact,
                        r.contact,
                        status_name(&r.status),
                        r.event.map_or("", |e| e.name())
                    );
                }
            }
            msg.push('}');
            let header = MessageHeader {
                channel_id: *channel,
                sequence: seq as u32,
                log_time: t_ns,
                publish_time: t_ns,
            };
            w.write_to_known_channel(&header, msg.as_bytes())
                .map_err(fail)?;
        }
    }
    w.finish().map_err(fail)?;
    Ok(())
}
