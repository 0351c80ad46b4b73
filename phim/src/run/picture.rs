//! `run.svg` of a recording: what the run did, over the shelf. The objects where perception
//! first saw them (dashed) and last (filled), the path each took between; the sweeps each
//! accepted plan asked for (thin, dashed, in the action's colour) and the path the tool
//! really took among the objects (the commanded joints through FK, solid black); the drift
//! measured after each action in the caption.

use crate::svg::{TopView, ACTIONS};
use shm_types::{role, ExecutorStatus, JointCommand, Plan, TagPoses};
use std::collections::BTreeMap;
use world::footprint::Vec2;
use world::physics::ObjectPose;
use world::Scene;

/// A point is added to a path when it is this far from the last one (m).
const STEP: f64 = 0.002;

pub struct RunPicture {
    scene: Scene,
    chain: robot::Chain<7>,
    /// The tool counts as among the objects inside the shelf (past its front, x) and below
    /// the tallest object's top (z).
    among_below: f64,
    front_x: f64,
    first: Option<Vec<ObjectPose>>,
    last: Option<Vec<ObjectPose>>,
    paths: BTreeMap<u32, Vec<Vec2>>,
    /// Runs of the executed tool path among the objects.
    tool: Vec<Vec<Vec2>>,
    tool_among: bool,
    /// Each accepted plan's sweeps: (plan id, the waypoints of each action).
    plans: Vec<(u64, Vec<Vec<Vec2>>)>,
    /// Drift after each action: (plan id, action number from 1, drift in m).
    drifts: Vec<(u64, u32, f64)>,
    status: Option<ExecutorStatus>,
}

impl RunPicture {
    pub fn new(scene: &Scene, chain: robot::Chain<7>) -> RunPicture {
        let tallest = scene.objects().map(|o| o.shape.height()).fold(0.0, f64::max);
        RunPicture {
            scene: scene.clone(),
            chain,
            among_below: scene.shelf.table_top_z + tallest,
            front_x: scene.shelf.interior_x[0],
            first: None,
            last: None,
            paths: BTreeMap::new(),
            tool: Vec::new(),
            tool_among: false,
            plans: Vec::new(),
            drifts: Vec::new(),
            status: None,
        }
    }

    /// The scene's objects where the frame sees them (the scene's pose for one it misses).
    fn poses(&self, f: &TagPoses) -> Vec<ObjectPose> {
        self.scene
            .objects()
            .map(|o| {
                let seen = f.tags().iter().find(|t| t.id == o.id && t.role != role::WALL);
                let (position, yaw) = seen.map_or((o.position, o.yaw), |t| ([t.x, t.y], t.yaw));
                ObjectPose { id: o.id, position, z: 0.0, yaw, tilt_deg: 0.0 }
            })
            .collect()
    }

    pub fn frame(&mut self, f: &TagPoses) {
        let poses = self.poses(f);
        for p in &poses {
            let path = self.paths.entry(p.id).or_default();
            if path.last().is_none_or(|q| (q[0] - p.position[0]).hypot(q[1] - p.position[1]) > STEP) {
                path.push(p.position);
            }
        }
        self.first.get_or_insert_with(|| poses.clone());
        self.last = Some(poses);
    }

    pub fn command(&mut self, c: &JointCommand) {
        let t = self.chain.pose(&nalgebra::SVector::from(c.positions)).translation.vector;
        let among = t.z < self.among_below && t.x > self.front_x;
        if among && !self.tool_among {
            self.tool.push(Vec::new());
        }
        self.tool_among = among;
        if let Some(run) = self.tool.last_mut().filter(|_| among) {
            if run.last().is_none_or(|q: &Vec2| (q[0] - t.x).hypot(q[1] - t.y) > STEP) {
                run.push([t.x, t.y]);
            }
        }
    }

    pub fn plan(&mut self, p: &Plan) {
        if p.success == 1 {
            let actions = p.actions[..p.count as usize]
                .iter()
                .map(|a| a.waypoints[..a.waypoint_count as usize].to_vec())
                .collect();
            self.plans.push((p.id, actions));
        }
    }

    pub fn status(&mut self, s: &ExecutorStatus) {
        let before = self.status.unwrap_or_default();
        if s.action_index > before.action_index && s.plan_id == before.plan_id {
            self.drifts.push((s.plan_id, s.action_index, s.max_drift));
        }
        self.status = Some(*s);
    }

    /// The picture, its caption ending with `outcome`.
    pub fn svg(&self, outcome: &str) -> String {
        let mut v = TopView::new(&self.scene, 0.15);
        if let Some(first) = &self.first {
            v.objects(&self.scene, Some(first), false);
        }
        for path in self.paths.values().filter(|p| p.len() > 1) {
            v.body += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#555\" stroke-width=\"1.5\"/>\n",
                points(&v, path)
            );
        }
        for (_, actions) in &self.plans {
            for (k, w) in actions.iter().enumerate() {
                let colour = ACTIONS[k % ACTIONS.len()];
                v.body += &format!(
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" stroke-dasharray=\"6 4\" class=\"planned\"/>\n",
                    points(&v, w)
                );
            }
        }
        for run in self.tool.iter().filter(|r| r.len() > 1) {
            v.body += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"2\" class=\"executed\"/>\n",
                points(&v, run)
            );
        }
        if let Some(last) = &self.last {
            v.objects(&self.scene, Some(last), true);
        }
        let mut caption = vec![
            format!("{}: {outcome}", self.scene.name),
            "dashed outlines: the objects first seen; filled: last seen; grey: their paths;".to_string(),
            "dashed colours: each plan's sweeps, by action; black: the tool's path among the objects".to_string(),
        ];
        let drift = self
            .drifts
            .iter()
            .map(|(plan, k, d)| format!("plan {plan} action {k}: {:.1} cm", d * 100.0))
            .collect::<Vec<_>>();
        if !drift.is_empty() {
            caption.push(format!("drift after each action: {}", drift.join(", ")));
        }
        v.finish(&caption)
    }
}

fn points(v: &TopView, path: &[Vec2]) -> String {
    path.iter().map(|&p| v.page(p)).map(|(u, w)| format!("{u:.1},{w:.1}")).collect::<Vec<_>>().join(" ")
}
