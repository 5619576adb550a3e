//! A plan (data): the 500 Hz samples the controller consumes, their event markers,
//! the check report, and the CSV form.

use std::fmt::Write as _;

use arm::{JOINT_COUNT, JointVector, Label, WorldCoordinates};
use nalgebra::Vector3;

/// Event markers of a run (thesis Fig. 5.1), plus the indexing-chuck turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Event {
    /// The arm leaves the ready position.
    LeaveReady,
    /// First planned contact with the bowl.
    ContactStart,
    /// The planned contact location reaches the flat (inbound).
    FlatReached,
    /// The turn at the bowl's centre.
    Centre,
    /// The planned contact location leaves the flat (outbound).
    FlatLeft,
    /// Last planned contact.
    ContactEnd,
    /// The indexing chuck turns the bowl (between radial passes).
    Index,
    /// The arm is back at the ready position.
    ReadyReached,
}

impl Event {
    /// All events, in CSV spelling order.
    pub const ALL: [Event; 8] = [
        Event::LeaveReady,
        Event::ContactStart,
        Event::FlatReached,
        Event::Centre,
        Event::FlatLeft,
        Event::ContactEnd,
        Event::Index,
        Event::ReadyReached,
    ];

    /// The marker's name as written in CSV files: `leave_ready`, `contact_start`, …
    pub fn name(&self) -> &'static str {
        match self {
            Event::LeaveReady => "leave_ready",
            Event::ContactStart => "contact_start",
            Event::FlatReached => "flat_reached",
            Event::Centre => "centre",
            Event::FlatLeft => "flat_left",
            Event::ContactEnd => "contact_end",
            Event::Index => "index",
            Event::ReadyReached => "ready_reached",
        }
    }

    /// The event of a CSV name.
    pub fn from_name(name: &str) -> Option<Event> {
        Event::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// How a sample's joints were produced, which decides the checks that apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Holding still (at ready, or while the chuck indexes).
    Hold,
    /// Interpolated in joint space (no Jacobian is inverted).
    JointSpace,
    /// A Cartesian target solved by inverse kinematics.
    Cartesian,
}

/// One sample of a plan, at the 500 Hz control rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Plan time, s.
    pub time_s: f64,
    /// S_p: the tool point target (pad or ball centre) in the world, mm.
    pub sp_mm: Vector3<f64>,
    /// Tool orientation, world: yaw, pitch, roll (rad) of `R = Rz·Ry·Rx`.
    pub yaw_pitch_roll: [f64; 3],
    /// The planned contact point on the nominal surface (world, mm), when in contact.
    pub contact_mm: Option<Vector3<f64>>,
    /// User joint angles solving the pose, rad.
    pub joints_rad: JointVector,
    /// True while the tool is planned to be in contact.
    pub expected_contact: bool,
    /// The event marker at this sample, if any.
    pub event: Option<Event>,
    /// Azimuth of the contact location about the bowl axis in the bowl's own frame,
    /// rad, during passes and the spiral.
    pub azimuth_rad: Option<f64>,
    /// How the joints were produced.
    pub motion: Motion,
    /// For the time-reversed return leg: the index of the outbound sample with the
    /// same pose and joints (checks reuse its results).
    pub mirror_of: Option<usize>,
}

impl Sample {
    /// The tool pose as world coordinates.
    pub fn pose(&self) -> WorldCoordinates {
        let [yaw, pitch, roll] = self.yaw_pitch_roll;
        WorldCoordinates {
            x: self.sp_mm.x,
            y: self.sp_mm.y,
            z: self.sp_mm.z,
            yaw,
            pitch,
            roll,
        }
    }
}

/// What the checks found on a plan that passed them (the closest approaches).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckReport {
    /// Peak finite-difference joint speed, rad/s, and its joint (0-based) and time.
    pub peak_joint_speed: (f64, usize, f64),
    /// Peak finite-difference joint acceleration, rad/s², joint, time.
    pub peak_joint_acceleration: (f64, usize, f64),
    /// Least distance of any joint to its limit, rad, joint, time.
    pub closest_joint_limit: (f64, usize, f64),
    /// Least σ_min of the normalised Jacobian evaluated on Cartesian samples, and time.
    pub closest_singularity: (f64, f64),
    /// Certified lower bound on σ_min over every Cartesian sample (see [`crate::check`]).
    pub singularity_lower_bound: f64,
    /// Least tool clearance (mm) of the bodies behind the contact shape, and time.
    pub least_body_clearance: (f64, f64),
    /// Worst gap of the contact shape over the contact samples, mm (≈ 0).
    pub worst_contact_gap_mm: f64,
}

/// A checked plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The samples, every `sample_period_s` from 0.
    pub samples: Vec<Sample>,
    /// Sample period, s.
    pub sample_period_s: f64,
    /// The IK branch every Cartesian sample uses.
    pub stance: Label,
    /// What the checks found.
    pub report: CheckReport,
}

/// The numbers `bowlsand plan` prints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Duration, s.
    pub duration_s: f64,
    /// First and last contact sample times, s.
    pub contact_window_s: Option<(f64, f64)>,
    /// Length of the contact point's path over the surface while in contact, mm.
    pub contact_path_mm: f64,
    /// Length of S_p's path while in contact, mm.
    pub sp_path_mm: f64,
}

impl Plan {
    /// Duration, contact window and path lengths.
    pub fn summary(&self) -> Summary {
        let contact: Vec<&Sample> = self.samples.iter().filter(|s| s.expected_contact).collect();
        let window = contact
            .first()
            .zip(contact.last())
            .map(|(a, b)| (a.time_s, b.time_s));
        let mut contact_path = 0.0;
        let mut sp_path = 0.0;
        for w in self.samples.windows(2) {
            if w[0].expected_contact && w[1].expected_contact {
                if let (Some(a), Some(b)) = (w[0].contact_mm, w[1].contact_mm) {
                    contact_path += (b - a).norm();
                }
                sp_path += (w[1].sp_mm - w[0].sp_mm).norm();
            }
        }
        Summary {
            duration_s: self.samples.last().map_or(0.0, |s| s.time_s),
            contact_window_s: window,
            contact_path_mm: contact_path,
            sp_path_mm: sp_path,
        }
    }

    /// Time of the first sample carrying `event`.
    pub fn event_time(&self, event: Event) -> Option<f64> {
        self.samples
            .iter()
            .find(|s| s.event == Some(event))
            .map(|s| s.time_s)
    }

    /// The CSV header of [`Plan::to_csv`].
    pub const CSV_HEADER: &'static str = "time_s,sp_x_mm,sp_y_mm,sp_z_mm,yaw_rad,pitch_rad,roll_rad,contact_x_mm,contact_y_mm,contact_z_mm,j1_rad,j2_rad,j3_rad,j4_rad,j5_rad,j6_rad,expected_contact,event";

    /// The samples as CSV: [`Plan::CSV_HEADER`] then one line per sample; contact
    /// columns empty when not in contact, `expected_contact` 0/1, `event` empty or a
    /// name of [`Event::name`]. Numbers are written with Rust's shortest round-trip
    /// formatting, so [`parse_csv`] gives back the same values.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.samples.len() * 200);
        out.push_str(Self::CSV_HEADER);
        out.push('\n');
        for s in &self.samples {
            let _ = write!(
                out,
                "{},{},{},{},{},{},{},",
                s.time_s,
                s.sp_mm.x,
                s.sp_mm.y,
                s.sp_mm.z,
                s.yaw_pitch_roll[0],
                s.yaw_pitch_roll[1],
                s.yaw_pitch_roll[2]
            );
            match s.contact_mm {
                Some(c) => {
                    let _ = write!(out, "{},{},{},", c.x, c.y, c.z);
                }
                None => out.push_str(",,,"),
            }
            for j in 0..JOINT_COUNT {
                let _ = write!(out, "{},", s.joints_rad[j]);
            }
            let _ = writeln!(
                out,
                "{},{}",
                u8::from(s.expected_contact),
                s.event.map_or("", |e| e.name())
            );
        }
        out
    }
}

/// One row of a plan CSV as read back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CsvRow {
    /// Time, s.
    pub time_s: f64,
    /// S_p, mm.
    pub sp_mm: Vector3<f64>,
    /// Yaw, pitch, roll, rad.
    pub yaw_pitch_roll: [f64; 3],
    /// Contact point, mm.
    pub contact_mm: Option<Vector3<f64>>,
    /// Joints, rad.
    pub joints_rad: JointVector,
    /// Expected contact.
    pub expected_contact: bool,
    /// Event marker.
    pub event: Option<Event>,
}

/// Parses a CSV written by [`Plan::to_csv`]; errors name the line and the column.
pub fn parse_csv(text: &str) -> Result<Vec<CsvRow>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == Plan::CSV_HEADER => {}
        _ => return Err("line 1: not a plan CSV header".into()),
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 18 {
            return Err(format!("line {}: {} fields, expected 18", i + 1, f.len()));
        }
        let num = |k: usize| -> Result<f64, String> {
            f[k].parse::<f64>()
                .map_err(|e| format!("line {} column {}: `{}`: {e}", i + 1, k + 1, f[k]))
        };
        let contact = if f[7].is_empty() {
            None
        } else {
            Some(Vector3::new(num(7)?, num(8)?, num(9)?))
        };
        let mut joints = JointVector::zeros();
        for j in 0..JOINT_COUNT {
            joints[j] = num(10 + j)?;
        }
        let event = if f[17].is_empty() {
            None
        } else {
            Some(
                Event::from_name(f[17])
                    .ok_or_else(|| format!("line {}: unknown event `{}`", i + 1, f[17]))?,
            )
        };
        rows.push(CsvRow {
            time_s: num(0)?,
            sp_mm: Vector3::new(num(1)?, num(2)?, num(3)?),
            yaw_pitch_roll: [num(4)?, num(5)?, num(6)?],
            contact_mm: contact,
            joints_rad: joints,
            expected_contact: match f[16] {
                "1" => true,
                "0" => false,
                other => return Err(format!("line {} column 17: `{other}` is not 0 or 1", i + 1)),
            },
            event,
        });
    }
    Ok(rows)
}
