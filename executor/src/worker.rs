//! The motion worker: a thread that turns plans into motions (`motion::Policy`: IK along
//! the sweeps, which takes milliseconds and allocates), so that the control loop keeps its rate and allocates
//! nothing while a motion is prepared.
//!
//! The loop hands a job over with `try_send` on a one-slot channel (the slot allocated at
//! start-up) and picks the result up with `try_recv`: it never waits for the worker. What
//! the loop no longer needs (the motions a new plan replaces, a result that came too late)
//! goes to a thread of its own to be freed: the loop frees nothing either.

use motion::{Joints, Policy, Segment};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError, TrySendError};

/// What to prepare. The plan travels by value (85 KB) into the channel's one slot, made
/// at start-up: boxing it would allocate in the loop.
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum Job {
    /// Every push action of a plan, from the arm's joints `from`.
    Actions { plan: shm_types::Plan, from: [f64; 7] },
    /// The grasp of the target at `target` (of radius `radius`), from `from`, approached
    /// from the waiting point `home`.
    Grasp { target: [f64; 2], radius: f64, home: [f64; 2], from: [f64; 7] },
}

/// A finished job.
#[derive(Debug)]
pub enum Prepared {
    /// One motion per action, or why an action cannot be executed.
    Actions {
        plan_id: u64,
        result: Result<Vec<Vec<Segment>>, String>,
    },
    Grasp {
        result: Result<Vec<Segment>, String>,
    },
}

fn prepare(policy: &Policy, job: &Job) -> Prepared {
    match job {
        Job::Actions { plan, from } => {
            let mut q = Joints::from(*from);
            let mut actions = Vec::with_capacity(plan.count as usize);
            for (k, a) in plan.actions[..plan.count as usize].iter().enumerate() {
                match policy.push(&q, &a.waypoints[..a.waypoint_count as usize], a.yaw) {
                    Ok((segments, end)) => {
                        actions.push(segments);
                        q = end;
                    }
                    Err(e) => return Prepared::Actions { plan_id: plan.id, result: Err(format!("action {k}: {e}")) },
                }
            }
            Prepared::Actions { plan_id: plan.id, result: Ok(actions) }
        }
        Job::Grasp { target, radius, home, from } => Prepared::Grasp {
            result: policy
                .grasp(&Joints::from(*from), *home, *target, *radius)
                .map_err(|e| format!("the grasp of the target at ({:.3}, {:.3}): {e}", target[0], target[1])),
        },
    }
}

/// Where motions are prepared: on a thread of their own (the real-time loop), or inline
/// (a trial on the twin's clock: the result is there on the next cycle, whatever the
/// machine's load, so a seed gives the same run; the cycle that prepares takes
/// milliseconds and allocates).
pub enum Worker {
    Thread {
        jobs: SyncSender<Job>,
        results: Receiver<Prepared>,
        discards: SyncSender<Discard>,
    },
    Inline {
        policy: Box<Policy>,
        ready: Option<Prepared>,
    },
    /// A replay's: prepared inline, handed over only in the cycles a journal says the live
    /// worker's result was taken ([`Worker::release`]), so the replay takes each motion in
    /// the cycle the run did.
    Scripted {
        policy: Box<Policy>,
        ready: Option<Prepared>,
        release: bool,
    },
}

/// Something the loop lets go of, freed off the loop's thread.
#[derive(Debug)]
pub enum Discard {
    Actions(Vec<Vec<Segment>>),
    Grasp(Vec<Segment>),
    Prepared(Prepared),
}

/// Discards in flight before the loop would free one itself (a plan's motions are
/// replaced a few times a minute at most).
const DISCARDS: usize = 8;

impl Worker {
    /// Starts the thread; it ends when the `Worker` is dropped.
    pub fn spawn(policy: Policy) -> std::io::Result<Worker> {
        let (jobs, job_rx) = sync_channel::<Job>(1);
        let (result_tx, results) = sync_channel::<Prepared>(1);
        let (discards, discarded) = sync_channel::<Discard>(DISCARDS);
        std::thread::Builder::new().name("motion-worker".into()).spawn(move || {
            while let Ok(job) = job_rx.recv() {
                if result_tx.send(prepare(&policy, &job)).is_err() {
                    break;
                }
            }
        })?;
        // Frees what it is given; ends when the Worker is dropped.
        std::thread::Builder::new().name("motion-discards".into()).spawn(move || while discarded.recv().is_ok() {})?;
        Ok(Worker::Thread { jobs, results, discards })
    }

    /// Prepares on the caller's thread.
    pub fn inline(policy: Policy) -> Worker {
        Worker::Inline { policy: Box::new(policy), ready: None }
    }

    /// Prepares on the caller's thread, hands over when released.
    pub fn scripted(policy: Policy) -> Worker {
        Worker::Scripted { policy: Box::new(policy), ready: None, release: false }
    }

    /// A scripted worker hands its result over at the next poll (when `now`), or not.
    pub fn release(&mut self, now: bool) {
        if let Worker::Scripted { release, .. } = self {
            *release = now;
        }
    }

    /// Hands a job over; false when the worker is still busy with the last one.
    pub fn submit(&mut self, job: Job) -> bool {
        match self {
            Worker::Thread { jobs, .. } => match jobs.try_send(job) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => false,
            },
            Worker::Inline { policy, ready } | Worker::Scripted { policy, ready, .. } => {
                if ready.is_some() {
                    return false;
                }
                *ready = Some(prepare(policy, &job));
                true
            }
        }
    }

    /// Lets go of `what` without freeing it on this thread (a full channel, which the
    /// loop's pace never fills, frees it here after all).
    pub fn discard(&mut self, what: Discard) {
        if let Worker::Thread { discards, .. } = self {
            let _ = discards.try_send(what);
        }
    }

    /// A finished job, if one is ready.
    pub fn poll(&mut self) -> Option<Prepared> {
        match self {
            Worker::Thread { results, .. } => match results.try_recv() {
                Ok(p) => Some(p),
                Err(TryRecvError::Empty) | Err(TryRecvError::Disconnected) => None,
            },
            Worker::Inline { ready, .. } => ready.take(),
            Worker::Scripted { ready, release, .. } => {
                if *release {
                    ready.take()
                } else {
                    None
                }
            }
        }
    }
}
