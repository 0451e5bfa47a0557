//! `log.mcap`: the run in the robotics ecosystem's own format, MCAP with ROS 2 messages
//! (CDR encoded, `ros2msg` schemas, profile `ros2`), so Foxglove, `ros2 bag` and Python's
//! `mcap` + `mcap-ros2-support` read it without our code (docs/guide/mcap.md).
//!
//! Written tick by tick from the simulation's [`sim::TickRecord`] as the run goes, every
//! control tick (whatever `simulation.log_every`), into zstd-compressed chunks of about
//! 1 MiB; memory stays bounded (one chunk, one message buffer, one index entry per chunk).
//! Each chunk is built in memory and written whole. The file is `log.mcap.partial` until
//! [`McapLog::finish`] has written its summary and renames it `log.mcap`: a reader that
//! seeks (Python's `make_reader`, Foxglove) reads the footer first and rejects a file cut
//! short whole, so a run killed mid-way leaves only the `.partial` one (in the staging
//! folder, never in the output), which a streaming reader (`mcap.stream_reader`,
//! `mcap recover`) still decodes up to the cut.
//!
//! Every time in the file (`log_time`, `publish_time`, each `header.stamp`) is the
//! *simulation* time from t = 0, in ns; the metadata record `safetrack` says so and holds
//! the scenario's text and the version that wrote it. Positions are metres and radians,
//! forces newtons, torques newton-metres; every 3-vector is in the world frame `world`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use sim::collision::ShapeDesc;
use sim::iso::Region;
use sim::Simulation;

use crate::cdr::Cdr;
use crate::ros2msg::schema;
use crate::ReportError;

/// The frame every pose and vector is given in: the URDF's world (the base is fixed in it).
pub const WORLD: &str = "world";

/// The loop's own signals, one `safetrack_msgs/msg/Signals` a tick (one message rather
/// than a `Float64` topic each: a message costs as much to write as its bytes, and six a
/// tick were a third of what `log.mcap` cost). Its fields, with what they carry:
pub const SIGNALS_TOPIC: &str = "/safetrack/signals";
pub const SIGNAL_FIELDS: [(&str, &str); 6] = [
    ("s", "time stamp s (s)"),
    ("fs", "time-stamp rate fs = ds/dt (1)"),
    ("normal_force", "the run's contact force (N)"),
    (
        "tau_ext_norm",
        "‖τ̂ext‖, the estimate the scaling used (N·m)",
    ),
    ("tau_low", "scaling threshold tau_low (N·m)"),
    ("tau_stop", "scaling threshold tau_stop (N·m)"),
];

/// The verdict topic, and how often it is written (s of simulated time): a verdict changes
/// rarely and a viewer needs no 1 kHz of it; the last tick's is written too.
pub const VERDICT_TOPIC: &str = "/safetrack/verdicts";
const VERDICT_PERIOD: f64 = 0.01;

/// The thin box drawn for the `[obstacle]` plane: its edges and thickness (m). The plane
/// is unbounded; this much of it around its point shows where the wall is.
const PLANE_PATCH: [f64; 3] = [1.0, 1.0, 0.002];

/// `visualization_msgs/Marker` types.
const CUBE: i32 = 1;
const SPHERE: i32 = 2;
const CYLINDER: i32 = 3;

/// Channel ids, one per topic.
struct Channels {
    joint_states: u16,
    joint_states_desired: u16,
    tf: u16,
    tf_static: u16,
    robot_description: u16,
    verdicts: u16,
    contacts: u16,
    obstacles: u16,
    signals: u16,
}

/// How one obstacle is drawn: a marker of this type and scale (m), in the shape's frame
/// moved by `offset` (m, the centre of a hull's box), coloured by its region.
struct ObstacleMarker {
    name: String,
    kind: i32,
    scale: [f64; 3],
    offset: Vector3<f64>,
    color: [f32; 4],
}

/// A `log.mcap` being written; [`McapLog::finish`] writes its summary (the index readers
/// seek with). Without it (an error, a kill) the chunks written so far still read.
pub struct McapLog {
    writer: Writer<BufWriter<File>>,
    /// The file being written, and its name once finished.
    path: PathBuf,
    done: PathBuf,
    cdr: Cdr,
    channels: Channels,
    /// Each channel's next sequence number, indexed by channel id.
    sequence: Vec<u32>,
    joint_names: Vec<String>,
    /// The frames `/tf` carries every tick, one per moving body (the first frame riding on
    /// it, its link): indices into the model's frames. The others are fixed to one of
    /// these or to the world, and are in `/tf_static` once.
    moving: Vec<usize>,
    kinematics: dynamics::Data,
    /// `/safetrack/verdicts` every this many ticks (10 ms of simulated time), and the
    /// time (ns) of the last one written.
    verdict_every: usize,
    verdict_ns: Option<u64>,
    /// The time of the last tick recorded (ns).
    last_ns: u64,
    /// The collision world's links by index (a contact point names one) and the hand
    /// sphere's frame.
    links: Vec<String>,
    hand: String,
    /// The `[obstacle]` plane's colour when it is on, then the `[[obstacles]]`.
    plane: Option<[f32; 4]>,
    obstacles: Vec<ObstacleMarker>,
}

/// An obstacle's colour by what it stands for, as the GUI draws it: a rigid object opaque
/// wood, a body region translucent skin, the face and skull (no contact permissible) red.
fn region_color(region: Region) -> [f32; 4] {
    match region {
        Region::Object => [0.70, 0.50, 0.30, 1.0],
        Region::Face | Region::SkullForehead => [0.95, 0.30, 0.30, 0.55],
        _ => [0.96, 0.72, 0.60, 0.55],
    }
}

/// The marker drawing `shape`: primitives as themselves, a capsule as the cylinder that
/// holds it, a mesh hull as its bounding box.
fn marker_shape(shape: &ShapeDesc) -> (i32, [f64; 3], Vector3<f64>) {
    let zero = Vector3::zeros();
    match shape {
        ShapeDesc::Plane => (
            CUBE,
            PLANE_PATCH,
            Vector3::new(0.0, 0.0, -PLANE_PATCH[2] / 2.0),
        ),
        ShapeDesc::Box(size) => (CUBE, *size, zero),
        ShapeDesc::Sphere(r) => (SPHERE, [2.0 * r; 3], zero),
        ShapeDesc::Cylinder(r, l) => (CYLINDER, [2.0 * r, 2.0 * r, *l], zero),
        ShapeDesc::Capsule(r, l) => (CYLINDER, [2.0 * r, 2.0 * r, l + 2.0 * r], zero),
        ShapeDesc::Hull(points) => {
            let lo = points
                .iter()
                .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(p));
            let hi = points
                .iter()
                .fold(Vector3::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
            if points.is_empty() {
                return (CUBE, [0.0; 3], zero);
            }
            let size = hi - lo;
            (CUBE, [size.x, size.y, size.z], (lo + hi) / 2.0)
        }
    }
}

/// A rotation as a unit quaternion `[x, y, z, w]` (the ROS order).
fn quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    [q.i, q.j, q.k, q.w]
}

/// The rotation taking local z onto the unit vector `n` (a plane's normal).
fn z_onto(n: &Vector3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::rotation_between(&Vector3::z(), n).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    [q.i, q.j, q.k, q.w]
}

/// The frames `/tf` carries: for each moving body, the first of the model's frames riding
/// on it (its link, whose frame is the joint's).
fn moving_frames(model: &dynamics::Model) -> Vec<usize> {
    let frames = model.frames();
    let mut moving: Vec<usize> = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        if f.body.is_some() && !moving.iter().any(|&m| frames[m].body == f.body) {
            moving.push(i);
        }
    }
    moving
}

/// One `geometry_msgs/TransformStamped`: `child` in `parent` (m, unit quaternion).
fn transform(c: &mut Cdr, ns: u64, parent: &str, child: &str, pose: &dynamics::Pose) {
    let t = pose.translation;
    c.header(ns, parent)
        .string(child)
        .f64s(&[t.x, t.y, t.z])
        .f64s(&quaternion(&pose.rotation));
}

/// Simulation time (s) as the file's nanoseconds.
fn stamp(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// The URDF text the run loaded (the embedded one for `builtin:NAME`, else the file's),
/// as `robot_description` edits it to the model that ran.
fn urdf_text(sim: &Simulation) -> Result<String, ReportError> {
    let location = sim.scenario().urdf_location();
    let text = match location.strip_prefix("builtin:") {
        Some(name) => dynamics::builtin_urdf(name).unwrap_or_default().to_string(),
        None => {
            let path = Path::new(&location);
            dynamics::read_regular_text(path, dynamics::MAX_URDF_BYTES, "URDF file").map_err(
                |e| ReportError::Read {
                    path: path.to_path_buf(),
                    problem: format!("{e} (the URDF, read again for /robot_description)"),
                },
            )?
        }
    };
    Ok(crate::robot_description::robot_description(
        &text,
        sim.model(),
    ))
}

impl McapLog {
    /// Creates `done` (as `done.partial` until finished) for `sim`'s run: the schemas, the channels, the `safetrack` metadata
    /// and `/robot_description` at t = 0. Call [`McapLog::record`] after every tick.
    pub fn create(done: &Path, sim: &Simulation) -> Result<McapLog, ReportError> {
        let partial = done.with_extension("mcap.partial");
        let path = partial.as_path();
        let err = |e| ReportError::mcap(path, e);
        let file = File::create(path).map_err(|e| ReportError::io(path, e))?;
        let version = env!("CARGO_PKG_VERSION");
        let options = WriteOptions::new()
            .profile("ros2")
            .library(format!("safetrack {version} (mcap crate)"))
            .compression(Some(Compression::Zstd))
            .compression_level(1)
            // The run's own thread compresses: the simulation is single-threaded and its
            // machines are shared, so no worker threads of ours.
            .compression_threads(0)
            .chunk_size(Some(WriteOptions::DEFAULT_CHUNK_SIZE))
            // Chunks built in memory and written whole (see the module's comment).
            .disable_seeking(true);
        let mut writer = options
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(err)?;

        let sc = sim.scenario();
        let mut meta = BTreeMap::new();
        meta.insert("safetrack_version".into(), version.into());
        meta.insert(
            "time".into(),
            "log_time, publish_time and every header.stamp are the simulation time from \
             t = 0 in ns (not wall-clock time); one message per topic per control tick"
                .into(),
        );
        meta.insert("control_period_s".into(), sim.period().to_string());
        meta.insert("scenario_source".into(), sc.source_name().into());
        meta.insert("scenario_toml".into(), sc.to_toml_string());
        meta.insert(
            "units".into(),
            "m, rad, s, N, N·m; every vector in the world frame \"world\"".into(),
        );
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "safetrack".into(),
                metadata: meta,
            })
            .map_err(err)?;

        let mut channel = |topic: &str, ty: &str| -> Result<u16, ReportError> {
            let schema_id = writer
                .add_schema(ty, "ros2msg", schema(ty).as_bytes())
                .map_err(err)?;
            writer
                .add_channel(schema_id, topic, "cdr", &BTreeMap::new())
                .map_err(err)
        };
        let channels = Channels {
            joint_states: channel("/joint_states", "sensor_msgs/msg/JointState")?,
            joint_states_desired: channel("/joint_states_desired", "sensor_msgs/msg/JointState")?,
            tf: channel("/tf", "tf2_msgs/msg/TFMessage")?,
            tf_static: channel("/tf_static", "tf2_msgs/msg/TFMessage")?,
            robot_description: channel("/robot_description", "std_msgs/msg/String")?,
            verdicts: channel(VERDICT_TOPIC, "safetrack_msgs/msg/Verdicts")?,
            contacts: channel("/contacts", "geometry_msgs/msg/WrenchStamped")?,
            obstacles: channel("/obstacles", "visualization_msgs/msg/MarkerArray")?,
            signals: channel(SIGNALS_TOPIC, "safetrack_msgs/msg/Signals")?,
        };

        let model = sim.model();
        let world = sim.collision_world();
        let obstacles = world
            .map(|w| {
                w.obstacles
                    .iter()
                    .map(|o| {
                        let (kind, scale, offset) = marker_shape(&o.geom.desc);
                        ObstacleMarker {
                            name: o.name.clone(),
                            kind,
                            scale,
                            offset,
                            color: region_color(o.region),
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut log = McapLog {
            writer,
            path: path.to_path_buf(),
            done: done.to_path_buf(),
            cdr: Cdr::new(),
            sequence: Vec::new(),
            joint_names: model.joint_names().iter().map(|s| s.to_string()).collect(),
            moving: moving_frames(model),
            kinematics: dynamics::Data::new(model),
            verdict_every: ((VERDICT_PERIOD / sim.period()).round() as usize).max(1),
            verdict_ns: None,
            last_ns: 0,
            links: world
                .map(|w| w.links.iter().map(|l| l.link.clone()).collect())
                .unwrap_or_default(),
            hand: sc.contact.frame.clone(),
            plane: sc
                .obstacle
                .enabled
                .then(|| region_color(sc.obstacle.region)),
            obstacles,
            channels,
        };
        log.cdr.start().string(&urdf_text(sim)?);
        log.put(log.channels.robot_description, 0)?;
        log.write_tf_static(sim)?;
        let (verdicts, overall) = sim.verdicts();
        log.write_verdicts(stamp(sim.time()), &verdicts, overall)?;
        Ok(log)
    }

    /// Writes the message in the buffer on `channel` at `ns`.
    fn put(&mut self, channel: u16, ns: u64) -> Result<(), ReportError> {
        let i = usize::from(channel);
        if self.sequence.len() <= i {
            self.sequence.resize(i + 1, 0);
        }
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence[i],
            log_time: ns,
            publish_time: ns,
        };
        self.sequence[i] = self.sequence[i].wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, self.cdr.bytes())
            .map_err(|e| ReportError::mcap(&self.path, e))
    }

    /// Writes the last tick of `sim` (its [`Simulation::record`]) on every topic.
    pub fn record(&mut self, sim: &Simulation) -> Result<(), ReportError> {
        let r = sim.record();
        let ns = stamp(r.t);

        // The measured state is the true one here: q, q̇ of the plant at t_i; the effort is
        // the torque u held over the tick.
        self.cdr
            .start()
            .header(ns, "")
            .string_seq(&self.joint_names)
            .f64_seq(&r.q)
            .f64_seq(&r.qdot)
            .f64_seq(&r.u);
        self.put(self.channels.joint_states, ns)?;
        self.cdr
            .start()
            .header(ns, "")
            .string_seq(&self.joint_names)
            .f64_seq(&r.q_desired)
            .f64_seq(&r.qdot_desired)
            .f64_seq(&[]);
        self.put(self.channels.joint_states_desired, ns)?;

        self.write_tf(sim, ns)?;
        self.write_contacts(sim, ns)?;
        self.write_obstacles(sim, ns)?;
        self.last_ns = ns;
        if sim.ticks_done().is_multiple_of(self.verdict_every) {
            let (verdicts, overall) = sim.verdicts();
            self.write_verdicts(ns, &verdicts, overall)?;
        }

        let norm = r.tau_ext.iter().map(|x| x * x).sum::<f64>().sqrt();
        let values = [
            r.s,
            r.fs,
            r.normal_force,
            norm,
            r.live.tau_low,
            r.live.tau_stop,
        ];
        self.cdr.start().header(ns, "").f64s(&values);
        self.put(self.channels.signals, ns)?;
        Ok(())
    }

    /// `/tf`: the world pose of each moving body's frame at the record's q (the frames
    /// fixed to them or to the world are in `/tf_static`).
    fn write_tf(&mut self, sim: &Simulation, ns: u64) -> Result<(), ReportError> {
        let model = sim.model();
        dynamics::forward_kinematics(model, &mut self.kinematics, &sim.record().q);
        self.cdr.start().seq_len(self.moving.len());
        for &f in &self.moving {
            transform(
                &mut self.cdr,
                ns,
                WORLD,
                &model.frames()[f].name,
                &self.kinematics.frame_pose[f],
            );
        }
        self.put(self.channels.tf, ns)
    }

    /// `/tf_static`, once at t = 0: every other frame from the moving frame of its body,
    /// or from `world` for those on the fixed base, so that `/tf` and it make the whole
    /// tree of the model's link frames (as `robot_state_publisher` splits them).
    fn write_tf_static(&mut self, sim: &Simulation) -> Result<(), ReportError> {
        let frames = sim.model().frames();
        let parent_of = |body: Option<usize>| {
            body.and_then(|b| {
                self.moving
                    .iter()
                    .find(|&&m| frames[m].body == Some(b))
                    .copied()
            })
        };
        let fixed: Vec<(Option<usize>, usize)> = (0..frames.len())
            .filter(|f| !self.moving.contains(f) && frames[*f].name != WORLD)
            .map(|f| (parent_of(frames[f].body), f))
            .collect();
        self.cdr.start().seq_len(fixed.len());
        for (parent, f) in fixed {
            // A frame on a body is placed in the body's frame, as its moving frame is:
            // from that one it is m⁻¹ · p.
            let (name, pose) = match parent {
                Some(m) => (
                    frames[m].name.as_str(),
                    frames[m].placement.inverse().compose(&frames[f].placement),
                ),
                None => (WORLD, frames[f].placement),
            };
            transform(&mut self.cdr, 0, name, &frames[f].name, &pose);
        }
        self.put(self.channels.tf_static, 0)
    }

    /// `/safetrack/verdicts`: the ISO/TS 15066 verdict so far of the run and of each
    /// judged obstacle, with the figures it rests on.
    fn write_verdicts(
        &mut self,
        ns: u64,
        verdicts: &[sim::iso::Verdict],
        overall: &str,
    ) -> Result<(), ReportError> {
        let c = self.cdr.start();
        c.header(ns, "").string(overall).seq_len(verdicts.len());
        for v in verdicts {
            c.string(&v.name)
                .string(v.region)
                .string(v.verdict)
                .f64(v.peak_contact_force)
                .f64(v.max_mean_contact_force_0_5s)
                .f64(v.transient_limit.unwrap_or(f64::NAN))
                .f64(v.quasi_static_limit.unwrap_or(f64::NAN));
        }
        self.verdict_ns = Some(ns);
        self.put(self.channels.verdicts, ns)
    }

    /// `/contacts`: one `WrenchStamped` per contact point, `frame_id` the link pressed
    /// (the hand sphere's frame for its contact with the `[obstacle]` plane): the force on
    /// the link (N) in world axes, and as torque its moment about the world origin
    /// (N·m, `p × F`, p the contact point), which places the force's line of action.
    /// No message at a tick without contact.
    fn write_contacts(&mut self, sim: &Simulation, ns: u64) -> Result<(), ReportError> {
        let r = sim.record();
        // The record's force is the hand sphere's plus every whole-arm point's.
        let arm: Vector3<f64> = r.contacts.iter().map(|c| c.force).sum();
        // The wall's sample is the hand sphere's contact (its point, not the deepest of all).
        let wall = r
            .obstacles
            .first()
            .filter(|o| self.plane.is_some() && o.force > 0.0);
        if let Some(wall) = wall {
            self.wrench(ns, None, &wall.point, &(r.force - arm))?;
        }
        for c in &r.contacts {
            self.wrench(ns, Some(c.link), &c.point, &c.force)?;
        }
        Ok(())
    }

    fn wrench(
        &mut self,
        ns: u64,
        link: Option<usize>,
        p: &Vector3<f64>,
        f: &Vector3<f64>,
    ) -> Result<(), ReportError> {
        let name = match link {
            Some(l) => self.links.get(l).map_or("", String::as_str),
            None => &self.hand,
        };
        let m = p.cross(f);
        self.cdr
            .start()
            .header(ns, name)
            .f64s(&[f.x, f.y, f.z])
            .f64s(&[m.x, m.y, m.z]);
        self.put(self.channels.contacts, ns)
    }

    /// `/obstacles`: each obstacle's marker (namespace its name, id 0) where it is now:
    /// the `[obstacle]` plane (`wall`) as a thin box, then each `[[obstacles]]` entry.
    fn write_obstacles(&mut self, sim: &Simulation, ns: u64) -> Result<(), ReportError> {
        let r = sim.record();
        let count = usize::from(self.plane.is_some()) + self.obstacles.len();
        if count == 0 {
            return Ok(());
        }
        self.cdr.start().seq_len(count);
        if let Some(color) = self.plane {
            // The patch's top face on the plane, centred on its point.
            let n = r.plane_normal;
            let centre = r.plane_point - n * (PLANE_PATCH[2] / 2.0);
            marker(
                &mut self.cdr,
                ns,
                "wall",
                CUBE,
                &centre,
                &z_onto(&n),
                &PLANE_PATCH,
                color,
            );
        }
        if let Some(world) = sim.collision_world() {
            for (i, m) in self
                .obstacles
                .iter()
                .enumerate()
                .take(world.obstacles.len())
            {
                let (rot, pos) = world.obstacle_pose(i);
                let centre = pos + rot * m.offset;
                marker(
                    &mut self.cdr,
                    ns,
                    &m.name,
                    m.kind,
                    &centre,
                    &quaternion(&rot),
                    &m.scale,
                    m.color,
                );
            }
        }
        self.put(self.channels.obstacles, ns)
    }

    /// Writes the summary section (and `summary` metadata: the run's summary.json), flushes
    /// the file and gives it its name.
    pub fn finish(mut self, summary: &sim::Summary) -> Result<(), ReportError> {
        if self.verdict_ns != Some(self.last_ns) {
            self.write_verdicts(self.last_ns, &summary.obstacles, summary.iso_verdict)?;
        }
        let err = |e| ReportError::mcap(&self.path, e);
        let json = serde_json::to_string(summary).expect("a summary serialises");
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: "summary".into(),
                metadata: BTreeMap::from([("summary_json".to_string(), json)]),
            })
            .map_err(err)?;
        self.writer.finish().map_err(err)?;
        self.writer
            .into_inner()
            .flush()
            .map_err(|e| ReportError::io(&self.path, e))?;
        std::fs::rename(&self.path, &self.done)
            .map_err(|e| ReportError::moving(&self.path, &self.done, false, e))
    }

    /// Closes the file without giving it its name and removes it: for a recording that
    /// must not be kept (an export whose replay did not reproduce the run).
    pub fn discard(self) -> Result<(), ReportError> {
        let path = self.path.clone();
        // The writer's drop ends the `.partial` file; it is removed whole after.
        drop(self);
        std::fs::remove_file(&path).map_err(|e| ReportError::io(&path, e))
    }
}

/// One `visualization_msgs/Marker` (ADD, lasting until replaced) into `c`.
#[allow(clippy::too_many_arguments)]
fn marker(
    c: &mut Cdr,
    ns: u64,
    name: &str,
    kind: i32,
    position: &Vector3<f64>,
    orientation: &[f64; 4],
    scale: &[f64; 3],
    color: [f32; 4],
) {
    c.header(ns, WORLD)
        .string(name)
        .i32(0) // id
        .i32(kind)
        .i32(0) // ADD
        .f64s(&[position.x, position.y, position.z])
        .f64s(orientation)
        .f64s(scale);
    for x in color {
        c.f32(x);
    }
    c.time(0) // lifetime: forever
        .bool(false) // frame_locked
        .seq_len(0) // points
        .seq_len(0) // colors
        .string("") // texture_resource
        .header(0, "") // texture: CompressedImage header, format, data
        .string("")
        .seq_len(0)
        .seq_len(0) // uv_coordinates
        .string(name) // text
        .string("") // mesh_resource
        .string("") // mesh_file: filename, data
        .seq_len(0)
        .bool(false); // mesh_use_embedded_materials
}
