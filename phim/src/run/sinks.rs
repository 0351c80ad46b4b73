//! Where the watched streams go besides the screen: the recording (`--record`) and the
//! view file (`--view-file`), each message stamped with the pipeline's time.

use super::record::Record;
use crate::view::View;
use crate::Failure;
use shm_types::{ExecutorStatus, JointCommand, JointState, Plan, TagPoses};
use std::time::Instant;

pub struct Sinks {
    pub record: Option<Record>,
    pub view: Option<View>,
    /// The wall clock at the start (ns since the epoch): a viewer's timeline shows the day.
    epoch_ns: u64,
    started: Instant,
    time_scale: f64,
}

impl Sinks {
    pub fn new(record: Option<Record>, view: Option<View>, epoch_ns: u64, started: Instant, time_scale: f64) -> Sinks {
        Sinks { record, view, epoch_ns, started, time_scale }
    }

    /// Now on the pipeline's clock, from the wall clock at the start.
    fn ns(&self) -> u64 {
        self.epoch_ns + (self.started.elapsed().as_secs_f64() * self.time_scale * 1e9) as u64
    }

    pub fn plan(&mut self, p: &Plan) -> Result<(), Failure> {
        let ns = self.ns();
        if let Some(r) = self.record.as_mut() {
            r.plan(p);
        }
        self.view.as_mut().map(|v| v.plan(p, ns)).transpose()?;
        Ok(())
    }

    pub fn frame(&mut self, t: &TagPoses) -> Result<(), Failure> {
        let ns = self.ns();
        self.record.as_mut().map(|r| r.frame(t)).transpose()?;
        self.view.as_mut().map(|v| v.frame(t, false, ns)).transpose()?;
        Ok(())
    }

    pub fn truth(&mut self, t: &TagPoses) -> Result<(), Failure> {
        let ns = self.ns();
        self.view.as_mut().map(|v| v.frame(t, true, ns)).transpose()?;
        Ok(())
    }

    pub fn command(&mut self, c: &JointCommand) -> Result<(), Failure> {
        let ns = self.ns();
        self.record.as_mut().map(|r| r.command(c)).transpose()?;
        self.view.as_mut().map(|v| v.command(c, ns)).transpose()?;
        Ok(())
    }

    pub fn joints(&mut self, js: &JointState) -> Result<(), Failure> {
        let ns = self.ns();
        self.view.as_mut().map(|v| v.joints(js, ns)).transpose()?;
        Ok(())
    }

    pub fn status(&mut self, s: &ExecutorStatus) -> Result<(), Failure> {
        let ns = self.ns();
        self.record.as_mut().map(|r| r.status(s)).transpose()?;
        self.view.as_mut().map(|v| v.status(s, ns)).transpose()?;
        Ok(())
    }
}
