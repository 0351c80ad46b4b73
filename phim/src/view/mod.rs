//! `phim run --view-file FILE`: the run as an MCAP file a viewer opens — Foxglove's 3-D
//! panel shows the shelf, the objects as perception saw them and (on the twin) as they
//! truly were, each plan's sweeps and the poses it expected, and the arm at its commanded
//! and measured joints; a plot panel shows the executor's status (state, hold, drift,
//! replans) on the same timeline. Scene topics carry `foxglove.SceneUpdate` messages in
//! JSON, the status `phim.ExecutorStatus`.
//!
//! Written by `phim run`'s watcher, which sees every stream anyway: nothing in the
//! pipeline's processes changes, and a view costs the control loop nothing. The same
//! messages go to a file (`--view-file`) and live to Foxglove (`--view`, [`live`]).

pub mod live;
pub mod mcap;
pub mod sha1;

use live::LiveView;
use mcap::McapWriter;
use robot::body::{ArmBody, PartShape};
use serde_json::{json, Value};
use shm_types::{hold, role, state, ExecutorStatus, JointCommand, JointState, Plan, TagPoses};
use std::io::BufWriter;
use std::path::Path;
use world::scene::Shape;
use world::Scene;

/// Topics, by channel id (from 1).
pub const TOPICS: [&str; 7] =
    ["/shelf", "/objects/perceived", "/objects/truth", "/plan", "/arm/commanded", "/arm/measured", "/executor/status"];
const SCENE_SCHEMA: u16 = 1;
const STATUS_SCHEMA: u16 = 2;
/// The scene streams at most this often (ns of pipeline time): a viewer needs no more.
const EVERY_NS: u64 = 50_000_000;

fn point(x: f64, y: f64, z: f64) -> Value {
    json!({"x": x, "y": y, "z": z})
}

fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Value {
    json!({"position": point(x, y, z), "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()}})
}

fn colour(hex: &str, a: f64) -> Value {
    let c = |i: usize| u8::from_str_radix(&hex[1 + 2 * i..3 + 2 * i], 16).unwrap_or(0) as f64 / 255.0;
    json!({"r": c(0), "g": c(1), "b": c(2), "a": a})
}

fn time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// One entity of a scene update: its shapes by kind.
#[derive(Default)]
struct Entity {
    cubes: Vec<Value>,
    cylinders: Vec<Value>,
    spheres: Vec<Value>,
    lines: Vec<Value>,
    texts: Vec<Value>,
}

impl Entity {
    fn update(self, id: &str, ns: u64) -> Value {
        json!({"deletions": [], "entities": [{
            "timestamp": time(ns), "frame_id": "base", "id": id, "lifetime": time(0), "frame_locked": false,
            "metadata": [], "arrows": [], "triangles": [], "models": [], "spheres": self.spheres,
            "cubes": self.cubes, "cylinders": self.cylinders, "lines": self.lines, "texts": self.texts,
        }]})
    }

    /// An object of `shape` standing on the table at (x, y), turned by `yaw`.
    fn object(&mut self, shape: &Shape, table_z: f64, [x, y]: [f64; 2], yaw: f64, c: Value) {
        match *shape {
            Shape::Cylinder { radius, height } => self.cylinders.push(json!({
                "pose": pose(x, y, table_z + height / 2.0, yaw), "size": point(2.0 * radius, 2.0 * radius, height),
                "bottom_scale": 1.0, "top_scale": 1.0, "color": c,
            })),
            Shape::Box { size } => self.cubes.push(json!({
                "pose": pose(x, y, table_z + size[2] / 2.0, yaw), "size": point(size[0], size[1], size[2]), "color": c,
            })),
        }
    }

    /// A part of the arm's body at `at`.
    fn part(&mut self, shape: &PartShape, at: &nalgebra::Isometry3<f64>, c: Value) {
        let (t, q) = (at.translation.vector, at.rotation.into_inner());
        let pose = json!({"position": point(t.x, t.y, t.z), "orientation": {"x": q.i, "y": q.j, "z": q.k, "w": q.w}});
        match *shape {
            PartShape::Box { half } => self
                .cubes
                .push(json!({"pose": pose, "size": point(2.0 * half[0], 2.0 * half[1], 2.0 * half[2]), "color": c})),
            PartShape::Cylinder { radius, half_length } => self.cylinders.push(json!({
                "pose": pose, "size": point(2.0 * radius, 2.0 * radius, 2.0 * half_length),
                "bottom_scale": 1.0, "top_scale": 1.0, "color": c,
            })),
            PartShape::Ball { radius } => self
                .spheres
                .push(json!({"pose": pose, "size": point(2.0 * radius, 2.0 * radius, 2.0 * radius), "color": c})),
        }
    }

    fn line(&mut self, points: Vec<Value>, thickness: f64, c: Value) {
        self.lines.push(json!({
            "type": 0, "pose": pose(0.0, 0.0, 0.0, 0.0), "thickness": thickness, "scale_invariant": false,
            "points": points, "color": c, "colors": [], "indices": [],
        }));
    }
}

/// Where a view goes: a file, a live server, or both.
pub struct Outputs<'a> {
    pub file: Option<&'a Path>,
    /// The port to serve the live view on (0: any free one).
    pub live: Option<u16>,
}

/// A view being written.
pub struct View {
    out: Option<McapWriter<BufWriter<std::fs::File>>>,
    pub live: Option<LiveView>,
    scene: Scene,
    /// The shape of an object the scene does not list.
    default_shape: Shape,
    chain: robot::Chain<7>,
    /// The arm's pushing body (the URDF's collision shapes from the forearm on, the
    /// electric gripper), the one the planner and the twin push with.
    body: Option<ArmBody>,
    poses: Vec<nalgebra::Isometry3<f64>>,
    /// Whether the gripper was last commanded open.
    open: bool,
    sequence: [u32; TOPICS.len()],
    last: [Option<u64>; TOPICS.len()],
    status: Option<ExecutorStatus>,
}

impl View {
    /// A view of `scene` pushed by the arm `chain`, the shelf drawn at `ns`.
    pub fn create(
        to: Outputs,
        scene: &Scene,
        config: &world::Config,
        chain: robot::Chain<7>,
        ns: u64,
    ) -> std::io::Result<View> {
        let schema_of = |topic: &str| {
            if topic == "/executor/status" {
                (STATUS_SCHEMA, "phim.ExecutorStatus", status_schema().to_string())
            } else {
                // Viewers know this schema by name; the JSON Schema only says it is an object.
                (SCENE_SCHEMA, "foxglove.SceneUpdate", r#"{"type":"object"}"#.to_string())
            }
        };
        let out = match to.file {
            Some(path) => {
                let mut out = McapWriter::new(BufWriter::new(std::fs::File::create(path)?))?;
                for (id, topic) in [(SCENE_SCHEMA, "/shelf"), (STATUS_SCHEMA, "/executor/status")] {
                    let (_, name, text) = schema_of(topic);
                    out.schema(id, name, "jsonschema", &text)?;
                }
                for (k, topic) in TOPICS.iter().enumerate() {
                    out.channel(k as u16 + 1, schema_of(topic).0, topic, "json")?;
                }
                Some(out)
            }
            None => None,
        };
        let live = match to.live {
            Some(port) => {
                let channels: Vec<live::Channel> = TOPICS
                    .iter()
                    .enumerate()
                    .map(|(k, topic)| {
                        let (_, schema_name, schema) = schema_of(topic);
                        live::Channel { id: k as u16 + 1, topic, schema_name, schema }
                    })
                    .collect();
                Some(LiveView::start(port, &channels)?)
            }
            None => None,
        };
        let default_shape = Shape::default_cylinder(&config.objects);
        let body = ArmBody::baxter(&chain).ok();
        let poses = vec![nalgebra::Isometry3::identity(); body.as_ref().map_or(0, |b| b.parts.len())];
        let mut v = View {
            out,
            live,
            scene: scene.clone(),
            default_shape,
            body,
            poses,
            open: false,
            chain,
            sequence: [0; TOPICS.len()],
            last: [None; TOPICS.len()],
            status: None,
        };
        let shelf = v.shelf();
        v.send(0, ns, &shelf)?;
        Ok(v)
    }

    fn send(&mut self, topic: usize, ns: u64, value: &Value) -> std::io::Result<()> {
        self.sequence[topic] += 1;
        self.last[topic] = Some(ns);
        let bytes = value.to_string();
        if let Some(live) = &self.live {
            live.send(topic as u16 + 1, ns, bytes.as_bytes());
        }
        match self.out.as_mut() {
            Some(out) => out.message(topic as u16 + 1, self.sequence[topic], ns, bytes.as_bytes()),
            None => Ok(()),
        }
    }

    /// Whether `topic` is due at `ns` (at most every [`EVERY_NS`]).
    fn due(&self, topic: usize, ns: u64) -> bool {
        self.last[topic].is_none_or(|t| ns >= t + EVERY_NS)
    }

    fn shelf(&self) -> Value {
        let s = &self.scene.shelf;
        let mut e = Entity::default();
        let (cx, cy) = ((s.table_x[0] + s.table_x[1]) / 2.0, (s.table_y[0] + s.table_y[1]) / 2.0);
        e.cubes.push(json!({
            "pose": pose(cx, cy, s.table_top_z - 0.01, 0.0),
            "size": point(s.table_x[1] - s.table_x[0], s.table_y[1] - s.table_y[0], 0.02),
            "color": colour("#b8ad94", 1.0),
        }));
        for w in &s.walls {
            e.cubes.push(json!({
                "pose": pose(w.center[0], w.center[1], w.center[2], 0.0),
                "size": point(w.size[0], w.size[1], w.size[2]), "color": colour("#8c8c8c", 0.5),
            }));
        }
        e.update("shelf", 0)
    }

    fn objects(&self, f: &TagPoses, alpha: f64, grey: bool, id: &str, ns: u64) -> Value {
        let mut e = Entity::default();
        let z = self.scene.shelf.table_top_z;
        for t in f.tags().iter().filter(|t| t.role != role::WALL) {
            let shape = self.scene.objects().find(|o| o.id == t.id).map_or(self.default_shape, |o| o.shape);
            let hex = if grey {
                "#7f7f7f"
            } else if t.role == role::TARGET {
                crate::svg::TARGET
            } else {
                crate::svg::OBSTACLE
            };
            e.object(&shape, z, [t.x, t.y], t.yaw, colour(hex, alpha));
            e.texts.push(json!({
                "pose": pose(t.x, t.y, z + shape.height() + 0.03, 0.0), "billboard": true, "font_size": 14.0,
                "scale_invariant": true, "color": colour("#000000", 1.0), "text": t.id.to_string(),
            }));
        }
        e.update(id, ns)
    }

    /// A perception frame (`truth`: the twin's ground truth).
    pub fn frame(&mut self, f: &TagPoses, truth: bool, ns: u64) -> std::io::Result<()> {
        let topic = if truth { 2 } else { 1 };
        if !self.due(topic, ns) {
            return Ok(());
        }
        let value =
            if truth { self.objects(f, 0.35, true, "truth", ns) } else { self.objects(f, 0.9, false, "perceived", ns) };
        self.send(topic, ns, &value)
    }

    /// A plan: each action's sweep at push height, and the poses it expects after it.
    pub fn plan(&mut self, p: &Plan, ns: u64) -> std::io::Result<()> {
        let mut e = Entity::default();
        let (table, push) = (self.scene.shelf.table_top_z, self.scene.shelf.table_top_z + self.scene.pusher.height);
        for (k, a) in p.actions[..p.count as usize].iter().enumerate() {
            let hex = crate::svg::ACTIONS[k % crate::svg::ACTIONS.len()];
            let points = a.waypoints[..a.waypoint_count as usize].iter().map(|w| point(w[0], w[1], push)).collect();
            e.line(points, 0.01, colour(hex, 1.0));
            // Where the plan expects the objects after this action, in its colour; the
            // later actions' more opaque.
            let alpha = 0.15 + 0.25 * (k + 1) as f64 / p.count as f64;
            for o in &a.expected[..a.object_count as usize] {
                let shape = self.scene.objects().find(|s| s.id == o.id).map_or(self.default_shape, |s| s.shape);
                e.object(&shape, table, [o.x, o.y], o.yaw, colour(hex, alpha));
            }
        }
        let value = e.update(&format!("plan {}", p.id), ns);
        self.send(3, ns, &value)
    }

    fn arm(&mut self, topic: usize, q: &[f64; 7], hex: &str, ns: u64) -> std::io::Result<()> {
        if !self.due(topic, ns) {
            return Ok(());
        }
        let q = nalgebra::SVector::from(*q);
        let mut points: Vec<Value> = std::iter::once(point(0.0, 0.0, 0.0))
            .chain(self.chain.frames(&q).iter().map(|f| f.translation.vector).map(|t| point(t.x, t.y, t.z)))
            .collect();
        let tool = self.chain.pose(&q).translation.vector;
        points.push(point(tool.x, tool.y, tool.z));
        let mut e = Entity::default();
        e.line(points, 0.05, colour(hex, 0.8));
        if let Some(body) = &self.body {
            body.poses(&self.chain, &q, self.open, &mut self.poses);
            for (part, at) in body.parts.iter().zip(&self.poses) {
                e.part(&part.shape, at, colour(hex, 0.6));
            }
        }
        let value = e.update(TOPICS[topic], ns);
        self.send(topic, ns, &value)
    }

    pub fn command(&mut self, c: &JointCommand, ns: u64) -> std::io::Result<()> {
        self.open = c.gripper == shm_types::gripper::OPEN;
        self.arm(4, &c.positions, "#ff7f0e", ns)
    }

    pub fn joints(&mut self, js: &JointState, ns: u64) -> std::io::Result<()> {
        self.arm(5, &js.positions, "#555555", ns)
    }

    /// The executor's status: on every change of state, hold or action, else at most
    /// every [`EVERY_NS`].
    pub fn status(&mut self, s: &ExecutorStatus, ns: u64) -> std::io::Result<()> {
        let changed = self.status.is_none_or(|b| {
            (b.state, b.hold, b.action_index, b.plan_id) != (s.state, s.hold, s.action_index, s.plan_id)
        });
        self.status = Some(*s);
        if !changed && !self.due(6, ns) {
            return Ok(());
        }
        let value = json!({
            "state": state::name(s.state), "hold": hold::name(s.hold), "plan_id": s.plan_id,
            "action": s.action_index, "actions": s.action_count, "replans": s.replans,
            "rejected": s.rejected, "max_drift": s.max_drift,
        });
        self.send(6, ns, &value)
    }

    /// Messages written per topic.
    pub fn counts(&self) -> [u32; TOPICS.len()] {
        self.sequence
    }

    pub fn finish(self) -> std::io::Result<()> {
        match self.out {
            Some(out) => out.finish().map(|_| ()),
            None => Ok(()),
        }
    }
}

fn status_schema() -> Value {
    let number = json!({"type": "number"});
    let text = json!({"type": "string"});
    json!({"type": "object", "title": "phim.ExecutorStatus", "properties": {
        "state": text, "hold": text, "plan_id": number, "action": number, "actions": number,
        "replans": number, "rejected": number, "max_drift": number,
    }})
}
