//! `phim run --record DIR`: the streams and the plans written as they come, and at the
//! end a picture of the run (`run.svg`, [`super::picture`]).

use super::picture::RunPicture;
use crate::Failure;
use perception_bridge::log;
use serde_json::json;
use shm_types::{state, ExecutorStatus, JointCommand, Plan, TagPoses};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The record's files.
pub struct Record {
    tags: BufWriter<std::fs::File>,
    joints: BufWriter<std::fs::File>,
    status: BufWriter<std::fs::File>,
    plans: Vec<serde_json::Value>,
    picture: RunPicture,
    dir: PathBuf,
}

impl Record {
    pub fn create(dir: &Path, picture: RunPicture) -> Result<Record, Failure> {
        std::fs::create_dir_all(dir).map_err(|e| Failure(format!("{}: {e}", dir.display())))?;
        let file = |name: &str| -> Result<BufWriter<std::fs::File>, Failure> {
            let p = dir.join(name);
            Ok(BufWriter::new(std::fs::File::create(&p).map_err(|e| Failure(format!("{}: {e}", p.display())))?))
        };
        let mut r = Record {
            tags: file("tags.log")?,
            joints: file("joints.csv")?,
            status: file("status.csv")?,
            plans: vec![],
            picture,
            dir: dir.into(),
        };
        writeln!(r.tags, "{}", log::HEADER)?;
        let names = |p: &str| (0..7).map(|k| format!("{p}{k}")).collect::<Vec<_>>().join(",");
        writeln!(r.joints, "seq,t,mode,gripper,{},{},{}", names("p"), names("v"), names("a"))?;
        writeln!(r.status, "t,state,plan_id,action_index,action_count,hold,replans,rejected,max_drift")?;
        Ok(r)
    }

    pub fn frame(&mut self, t: &TagPoses) -> std::io::Result<()> {
        self.picture.frame(t);
        self.tags.write_all(log::format_frame(t).as_bytes())
    }

    pub fn command(&mut self, c: &JointCommand) -> std::io::Result<()> {
        self.picture.command(c);
        let list = |v: &[f64; 7]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(",");
        let t = c.stamp_ns as f64 * 1e-9;
        writeln!(
            self.joints,
            "{},{t:.6},{},{},{},{},{}",
            c.seq,
            c.mode,
            c.gripper,
            list(&c.positions),
            list(&c.velocities),
            list(&c.accelerations)
        )
    }

    pub fn status(&mut self, s: &ExecutorStatus) -> std::io::Result<()> {
        self.picture.status(s);
        writeln!(
            self.status,
            "{:.6},{},{},{},{},{},{},{},{:.6}",
            s.stamp_ns as f64 * 1e-9,
            state::name(s.state),
            s.plan_id,
            s.action_index,
            s.action_count,
            s.hold,
            s.replans,
            s.rejected,
            s.max_drift
        )
    }

    pub fn plan(&mut self, p: &Plan) {
        self.picture.plan(p);
        let actions: Vec<_> = p.actions[..p.count as usize]
            .iter()
            .map(|a| {
                json!({
                    "yaw": a.yaw,
                    "waypoints": &a.waypoints[..a.waypoint_count as usize],
                    "expected": a.expected[..a.object_count as usize]
                        .iter()
                        .map(|e| json!({"id": e.id, "x": e.x, "y": e.y, "yaw": e.yaw}))
                        .collect::<Vec<_>>(),
                })
            })
            .collect();
        self.plans.push(json!({
            "id": p.id, "perception_seq": p.perception_seq, "replan_seq": p.replan_seq,
            "success": p.success == 1, "actions": actions,
        }));
    }

    pub fn finish(mut self, summary: &serde_json::Value) -> Result<(), Failure> {
        self.tags.flush()?;
        self.joints.flush()?;
        self.status.flush()?;
        std::fs::write(self.dir.join("plans.json"), serde_json::to_string_pretty(&self.plans)?)?;
        std::fs::write(self.dir.join("summary.json"), serde_json::to_string_pretty(summary)?)?;
        let outcome = summary["outcome"].as_str().unwrap_or("");
        std::fs::write(self.dir.join("run.svg"), self.picture.svg(outcome))?;
        Ok(())
    }
}
