//! The worlds a search simulates every action in: the scene as given (particle 0, whose
//! outcomes are the plan's expectations) and `planner.particles` copies of it with every
//! object displaced by `planner.particle_noise` and the arm's motions begun at another
//! point within a physics step (seeded, drawn once per search, carried down the tree: a
//! node holds each particle's state after the actions that lead to it). The executor's
//! clock is not the planner's physics clock, and where within a step the arm meets a can
//! moves where some pushes end by as much as a millimetre of noise does.
//!
//! Two things are read from them. How far apart the particles' outcomes of one action
//! land — the *divergence*: each object's displacement by the action in a particle, less
//! its displacement in particle 0 — tells a push whose outcome a millimetre decides
//! (objects wedged, toppling over each other, a can hit on its rim) from one that lands
//! where it lands whatever the exact start; the executor's measured drift is that same
//! quantity, between the plan and the real world. And in how many particles a plan
//! clears Π estimates how likely it is to succeed open loop under that noise.

use crate::actions::Poses;
use crate::execute::{displace, Distribution, Noise};
use crate::mcts::PlanError;
use crate::pusher::{SimSnapshot, SimWorld};
use world::config::Config;
use world::footprint::Vec2;
use world::Scene;

/// One particle's state at a node.
#[derive(Clone)]
pub struct Particle {
    /// None once a push was infeasible in this particle: it is not simulated further.
    pub state: Option<SimSnapshot>,
    pub poses: Poses,
    /// A belief particle (`planner.belief_particles`): where perception's error may have
    /// put the objects, not a millimetre's difference.
    pub belief: bool,
}

/// The root's particles: the scene itself, the millimetre copies, then the belief
/// particles.
pub fn root(scene: &Scene, config: &Config, world: &SimWorld, seed: u64) -> Result<Vec<Particle>, PlanError> {
    let p = &config.planner;
    let poses = crate::actions::scene_poses(scene);
    let mut out = vec![Particle { state: Some(world.snapshot()), poses, belief: false }];
    // (count, noise, belief, the seed salts of the displacement and of the phase)
    let kinds = [
        (p.particles, p.particle_noise, false, 0x7061_7274, 0x7068_6173),
        (p.belief_particles, p.belief_noise, true, 0x6265_6c66, 0x6270_6861),
    ];
    for (count, magnitude, belief, salt, phase_salt) in kinds {
        let noise = Noise { magnitude, distribution: Distribution::Ring, ..Noise::default() };
        for k in 0..count {
            let perturbed = displace(scene, config, &noise, crate::experiment::mix(&[seed, salt, k as u64]));
            let mut w = SimWorld::new(&perturbed, config)?;
            let phase = crate::experiment::mix(&[seed, phase_salt, k as u64]);
            w.set_phase((phase >> 11) as f64 / (1u64 << 53) as f64);
            out.push(Particle { state: Some(w.snapshot()), poses: crate::actions::scene_poses(&perturbed), belief });
        }
    }
    Ok(out)
}

/// The divergence of one action in a particle from the same action in particle 0: the
/// largest, over the objects, distance between the object's displacement in the particle
/// (`before` → `after`) and in particle 0 (`before0` → `after0`), in metres.
pub fn divergence(before0: &Poses, after0: &Poses, before: &Poses, after: &Poses) -> f64 {
    let moved = |a: &(Vec2, f64), b: &(Vec2, f64)| [b.0[0] - a.0[0], b.0[1] - a.0[1]];
    before0
        .iter()
        .zip(after0)
        .zip(before.iter().zip(after))
        .map(|((b0, a0), (b, a))| {
            let (d0, d) = (moved(b0, a0), moved(b, a));
            (d[0] - d0[0]).hypot(d[1] - d0[1])
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divergence_is_the_largest_difference_of_displacements() {
        let before0 = vec![([0.0, 0.0], 0.0), ([1.0, 0.0], 0.0)];
        let after0 = vec![([0.0, 0.0], 0.0), ([1.0, 0.1], 0.0)];
        // The particle started 1 mm off and its second object moved 0.1 m along y plus
        // 3 cm along x: 3 cm of divergence, whatever the start's offset.
        let before = vec![([0.001, 0.0], 0.0), ([1.001, 0.0], 0.0)];
        let after = vec![([0.001, 0.0], 0.0), ([1.031, 0.1], 0.0)];
        assert!((divergence(&before0, &after0, &before, &after) - 0.03).abs() < 1e-12);
        assert_eq!(divergence(&before0, &after0, &before0, &after0), 0.0);
    }
}
