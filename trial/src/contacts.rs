//! Which part of the arm touched which object, and when: a run's contacts gathered into
//! episodes, so that a push that went wrong can be read (the wrist pressing a can that
//! then rode up with it, a forearm brushing a can outside the sweep).

use serde::Serialize;
use sim::ArmContact;

/// A contact that pauses no longer than this (s) is one episode: contacts flicker from
/// step to step while a part pushes.
const GAP: f64 = 0.25;

/// A stretch of twin time in which one part of the arm touched one object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactEpisode {
    /// The part ([`sim::Twin::part_names`]: a URDF link, `gripper` or `finger`).
    pub part: String,
    pub object: u32,
    /// The plan and the action under way (the executor's status) when it began.
    pub plan: u64,
    pub action: u32,
    /// Twin time (s) of its first and last step.
    pub from: f64,
    pub to: f64,
    /// The deepest overlap (m).
    pub depth: f64,
    /// How far the object's centre rose above where it was when the episode began, at the
    /// most (m): a can the arm carried up by friction.
    pub rise: f64,
}

/// Episodes as the run goes.
#[derive(Debug, Default)]
pub struct ContactLog {
    pub episodes: Vec<ContactEpisode>,
    /// Per open episode: (part, object, index in `episodes`, the object's z when it began).
    open: Vec<(usize, u32, usize, f64)>,
}

impl ContactLog {
    /// Takes in the contacts of the step that ended at `now`, with the part names, the
    /// plan and the action under way.
    pub fn record(&mut self, now: f64, contacts: &[ArmContact], names: &[String], plan: u64, action: u32) {
        let episodes = &self.episodes;
        self.open.retain(|o| now - episodes[o.2].to <= GAP);
        for c in contacts {
            let open = self.open.iter().find(|o| o.0 == c.part && o.1 == c.object);
            match open {
                Some(&(_, _, k, z0)) => {
                    let e = &mut self.episodes[k];
                    e.to = now;
                    e.depth = e.depth.max(c.depth);
                    e.rise = e.rise.max(c.object_z - z0);
                }
                None => {
                    self.open.push((c.part, c.object, self.episodes.len(), c.object_z));
                    self.episodes.push(ContactEpisode {
                        part: names.get(c.part).map_or_else(|| format!("part {}", c.part), |n| n.to_string()),
                        object: c.object,
                        plan,
                        action,
                        from: now,
                        to: now,
                        depth: c.depth,
                        rise: 0.0,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(part: usize, object: u32, depth: f64, z: f64) -> ArmContact {
        ArmContact { part, object, depth, object_z: z }
    }

    #[test]
    fn a_contact_that_pauses_briefly_is_one_episode_and_a_long_pause_starts_another() {
        let mut log = ContactLog::default();
        let names = ["wrist".to_string(), "finger".to_string()];
        log.record(1.0, &[touch(1, 7, 0.002, 0.10)], &names, 1, 0);
        log.record(1.1, &[touch(1, 7, 0.004, 0.13), touch(0, 3, 0.001, 0.10)], &names, 1, 0);
        log.record(1.3, &[touch(1, 7, 0.001, 0.11)], &names, 1, 0);
        log.record(2.0, &[touch(1, 7, 0.001, 0.10)], &names, 1, 1);
        let e = &log.episodes;
        assert_eq!(e.len(), 3, "{e:?}");
        assert_eq!((e[0].part.as_str(), e[0].object, e[0].from, e[0].to), ("finger", 7, 1.0, 1.3));
        assert!((e[0].depth - 0.004).abs() < 1e-12 && (e[0].rise - 0.03).abs() < 1e-12, "{:?}", e[0]);
        assert_eq!((e[1].part.as_str(), e[1].object), ("wrist", 3));
        assert_eq!((e[2].from, e[2].action, e[2].rise), (2.0, 1, 0.0));
    }
}
