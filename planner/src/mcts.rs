//! PHIM: Monte-Carlo tree search over physics-simulated sweeps.
//!
//! Each node holds a physics snapshot. Expanding a node simulates every action it offers
//! (R(X) × {up, down}, see [`crate::actions`]) from its snapshot, in parallel over
//! `threads` physics worlds, which restore the same snapshot and so give the same result
//! whichever thread runs them. A child whose push was infeasible is a failure node: no
//! reward, never expanded. A child whose Π is empty is terminal: a plan.
//!
//! Reward of an action a from X to X': rwd(a) = b(a) + t(a)·m(a), where b is the number of
//! obstacles that left Π, m = max(#clusters(X') − #clusters(X), 0) counted on each node's
//! own obstacles in Π at a's radius, and t = 1 iff b > 0. A new child's value is its
//! reward; every ancestor adds the return from it down to the child. Selection descends by
//! UCT, Q/N + c·√(ln N_parent / N), natural log, c = √2, on rewards scaled by the number
//! of obstacles initially in Π so that values stay near [0, 1]; exact ties are broken by
//! the seeded generator.
//!
//! The result is the shortest successful sequence found, ties broken by the larger total
//! reward, then by the larger clearance its final state leaves around the true Π (the
//! slack against objects that are not quite where the plan thought), then by the order
//! of discovery. With `prune_longer` the search does not expand
//! nodes that could only lead to longer plans than the best one found, and stops as soon
//! as a one-action plan exists.

use crate::actions::{self, Action, Poses};
use crate::plan::{Plan, PlannedAction, Stop};
use crate::pusher::{planning_scene, SimSnapshot, SimWorld};
use std::time::Instant;
use world::config::Config;
use world::footprint::Vec2;
use world::physics::{Infeasibility, PushError, PushOutcome, WorldError};
use world::rng::Rng;
use world::Scene;

/// Why a plan or a replay could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error("action {action}: {source}")]
    Push { action: usize, source: PushError },
    #[error("the arm: {0}")]
    Arm(String),
}

struct Node {
    parent: Option<usize>,
    depth: usize,
    action: Option<Action>,
    outcome: Option<PushOutcome>,
    snapshot: SimSnapshot,
    poses: Poses,
    in_region: usize,
    reward: f64,
    removed: i64,
    clusters_created: i64,
    visits: f64,
    value: f64,
    children: Vec<usize>,
    expanded: bool,
    terminal: bool,
    failed: Option<Infeasibility>,
    exhausted: bool,
}

impl Node {
    /// A node just simulated: one visit, no reward yet, not expanded.
    fn new(parent: Option<usize>, depth: usize, snapshot: SimSnapshot, poses: Poses) -> Node {
        Node {
            parent,
            depth,
            action: None,
            outcome: None,
            snapshot,
            poses,
            in_region: 0,
            reward: 0.0,
            removed: 0,
            clusters_created: 0,
            visits: 1.0,
            value: 0.0,
            children: Vec::new(),
            expanded: false,
            terminal: false,
            failed: None,
            exhausted: false,
        }
    }
}

/// Plans with PHIM.
pub fn plan(scene: &Scene, config: &Config, seed: u64) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let scene = &*planning_scene(scene, config);
    let p = &config.planner;
    let tip = scene.pusher.tip;
    let threads = p.threads.max(1);
    let mut worlds: Vec<SimWorld> = (0..threads).map(|_| SimWorld::new(scene, config)).collect::<Result<_, _>>()?;
    let mut rng = Rng::new(seed);

    let root_poses = actions::scene_poses(scene);
    let root_view = actions::view(scene, &root_poses, tip, config);
    let initial_in_region = root_view.in_region.len();
    let scale = initial_in_region.max(1) as f64;
    let mut root = Node::new(None, 0, worlds[0].snapshot(), root_poses);
    root.in_region = initial_in_region;
    root.terminal = initial_in_region == 0;
    let mut nodes = vec![root];
    // (depth, worlds cleared under sampled noise, total reward, clearance left, node)
    let mut best: Option<(usize, usize, f64, f64, usize)> = None;
    let mut iterations = 0;
    let deadline = p.time_limit;
    let stop = loop {
        if nodes[0].terminal {
            break Stop::AlreadyClear;
        }
        if p.prune_longer && best.is_some_and(|(depth, ..)| depth == 1) {
            break Stop::Shortest;
        }
        if iterations >= p.iterations {
            break Stop::Iterations;
        }
        if started.elapsed().as_secs_f64() >= deadline {
            break Stop::TimeLimit;
        }
        let limit = match best {
            Some((depth, ..)) if p.prune_longer => depth - 1,
            _ => p.max_actions,
        };
        let Some(leaf) = select(&mut nodes, limit, p.uct_c, &mut rng) else { break Stop::Exhausted };

        let view = actions::view(scene, &nodes[leaf].poses, tip, config);
        let candidates = view.actions(scene, tip, config);
        nodes[leaf].expanded = true;
        if candidates.is_empty() {
            nodes[leaf].exhausted = true;
            continue;
        }
        let results = simulate(&mut worlds, &nodes[leaf].snapshot, &candidates, config.pusher.speed)
            .map_err(|(action, source)| PlanError::Push { action, source })?;
        iterations += candidates.len();
        for (action, (outcome, snapshot)) in candidates.into_iter().zip(results) {
            let id = nodes.len();
            let depth = nodes[leaf].depth + 1;
            let poses = outcome.objects.iter().map(|o| (o.position, o.yaw)).collect();
            let mut child = Node::new(Some(leaf), depth, snapshot, poses);
            child.action = Some(action);
            child.failed = outcome.infeasibility.clone();
            if child.failed.is_none() {
                let radius = child.action.as_ref().map_or(0.0, |a| a.radius);
                let after = actions::view(scene, &child.poses, tip, config);
                child.in_region = after.in_region.len();
                (child.removed, child.clusters_created, child.reward) = actions::reward(&view, &after, radius);
                child.terminal = child.in_region == 0;
                child.value = child.reward / scale;
                if child.terminal {
                    // A clear path is a plan only if the arm can then grasp the target.
                    let radius = scene.target.shape.grip_radius();
                    if let Some(why) = worlds[0].grasp_unreachable(&child.snapshot, child.poses[0].0, radius) {
                        child.terminal = false;
                        child.failed = Some(Infeasibility::Unreachable { why });
                    }
                }
            }
            child.outcome = Some(outcome);
            let (reward, terminal, failed) = (child.reward, child.terminal, child.failed.is_some());
            nodes.push(child);
            nodes[leaf].children.push(id);
            if failed {
                continue;
            }
            // Back up the return from each ancestor down to the new child.
            let mut ret = reward / scale;
            let mut at = Some(leaf);
            while let Some(a) = at {
                nodes[a].visits += 1.0;
                nodes[a].value += ret;
                ret += nodes[a].reward / scale;
                at = nodes[a].parent;
            }
            if terminal {
                let total = path(&nodes, id).iter().map(|&n| nodes[n].reward).sum::<f64>();
                let slack = actions::true_clearance(scene, &nodes[id].poses, config);
                let robust = if p.robust_trials > 0 && best.is_none_or(|(d, ..)| depth <= d) {
                    robustness(scene, config, &nodes, id, seed)?
                } else {
                    0
                };
                let key = (std::cmp::Reverse(depth), robust, total, slack);
                let better = match best {
                    None => true,
                    Some((d, w, r, c, _)) => key > (std::cmp::Reverse(d), w, r, c),
                };
                if better {
                    best = Some((depth, robust, total, slack, id));
                }
            }
        }
    };

    let actions = match best {
        Some((.., leaf)) => planned(scene, config, &nodes, leaf),
        None => Vec::new(),
    };
    Ok(Plan {
        method: "phim".into(),
        scene: scene.name.clone(),
        seed,
        success: best.is_some() || stop == Stop::AlreadyClear,
        actions,
        initial_in_region,
        iterations,
        nodes: nodes.len(),
        stop,
        planning_time_s: started.elapsed().as_secs_f64(),
    })
}

/// The plan that leads from the root to `leaf`.
fn planned(scene: &Scene, config: &Config, nodes: &[Node], leaf: usize) -> Vec<PlannedAction> {
    path(nodes, leaf)
        .into_iter()
        .map(|n| {
            let node = &nodes[n];
            let parent = node.parent.expect("a path below the root");
            let region = actions::view(scene, &nodes[parent].poses, scene.pusher.tip, config).region;
            PlannedAction {
                action: node.action.clone().expect("a child has an action"),
                region,
                removed: node.removed,
                clusters_created: node.clusters_created,
                reward: node.reward,
                objects: node.outcome.as_ref().map(|o| o.objects.clone()).unwrap_or_default(),
            }
        })
        .collect()
}

/// How many of `trials` noisy worlds (the config's `robust_noise`, seeded) the plan to
/// `leaf` clears open-loop.
fn robustness(scene: &Scene, config: &Config, nodes: &[Node], leaf: usize, seed: u64) -> Result<usize, PlanError> {
    let plan = planned(scene, config, nodes, leaf);
    let noise = crate::execute::Noise { magnitude: config.planner.robust_noise, ..Default::default() };
    let mut cleared = 0;
    for trial in 0..config.planner.robust_trials {
        let world_seed = crate::experiment::mix(&[seed, 0x7257, trial as u64]);
        let actual = crate::execute::displace(scene, config, &noise, world_seed);
        cleared += crate::execute::open_loop(&actual, config, &plan, &noise, world_seed)?.success as usize;
    }
    Ok(cleared)
}

/// The nodes from the root's child down to `leaf`.
fn path(nodes: &[Node], leaf: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut at = leaf;
    while let Some(parent) = nodes[at].parent {
        out.push(at);
        at = parent;
    }
    out.reverse();
    out
}

/// Descends by UCT to a node to expand whose depth is below `limit`; marks dead ends
/// exhausted on the way. None when the whole tree is exhausted.
fn select(nodes: &mut [Node], limit: usize, c: f64, rng: &mut Rng) -> Option<usize> {
    'restart: loop {
        let mut at = 0;
        loop {
            if nodes[at].exhausted {
                return None;
            }
            if !nodes[at].expanded {
                if nodes[at].depth < limit {
                    return Some(at);
                }
                nodes[at].exhausted = true;
                continue 'restart;
            }
            let open: Vec<usize> = nodes[at]
                .children
                .iter()
                .copied()
                .filter(|&k| {
                    nodes[k].failed.is_none() && !nodes[k].terminal && !nodes[k].exhausted && nodes[k].depth < limit
                })
                .collect();
            if open.is_empty() {
                nodes[at].exhausted = true;
                if at == 0 {
                    return None;
                }
                continue 'restart;
            }
            let ln_n = nodes[at].visits.ln();
            let uct = |k: usize| nodes[k].value / nodes[k].visits + c * (ln_n / nodes[k].visits).sqrt();
            let top = open.iter().map(|&k| uct(k)).fold(f64::NEG_INFINITY, f64::max);
            let tied: Vec<usize> = open.into_iter().filter(|&k| uct(k) == top).collect();
            at = tied[if tied.len() > 1 { rng.below(tied.len()) } else { 0 }];
        }
    }
}

type Simulated = Result<(PushOutcome, SimSnapshot), PushError>;

/// Simulates each action from `snapshot`, spread over the worlds (one thread each); the
/// results come back in the actions' order. An error names the action's index.
fn simulate(
    worlds: &mut [SimWorld],
    snapshot: &SimSnapshot,
    candidates: &[Action],
    speed: f64,
) -> Result<Vec<(PushOutcome, SimSnapshot)>, (usize, PushError)> {
    let threads = worlds.len().min(candidates.len()).max(1);
    let run = |world: &mut SimWorld, action: &Action| -> Simulated { world.try_action(snapshot, action, speed) };
    let collect =
        |results: Vec<Simulated>| results.into_iter().enumerate().map(|(i, r)| r.map_err(|e| (i, e))).collect();
    if threads == 1 {
        return collect(candidates.iter().map(|a| run(&mut worlds[0], a)).collect());
    }
    let mut slots: Vec<Option<Simulated>> = (0..candidates.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let mut handles = Vec::new();
        for (t, world) in worlds.iter_mut().take(threads).enumerate() {
            let run = &run;
            handles.push(scope.spawn(move || {
                candidates
                    .iter()
                    .enumerate()
                    .skip(t)
                    .step_by(threads)
                    .map(|(i, a)| (i, run(world, a)))
                    .collect::<Vec<_>>()
            }));
        }
        for h in handles {
            for (i, r) in h.join().expect("a simulation thread panicked") {
                slots[i] = Some(r);
            }
        }
    });
    collect(slots.into_iter().map(|s| s.expect("every action is given to one thread")).collect())
}

/// Replays a plan's actions in a fresh world of the scene; returns the final poses.
pub fn replay(scene: &Scene, config: &Config, actions: &[PlannedAction]) -> Result<Vec<PushOutcome>, PlanError> {
    let mut world = SimWorld::new(&planning_scene(scene, config), config)?;
    let mut outcomes = Vec::new();
    for (k, a) in actions.iter().enumerate() {
        let outcome = world
            .push(&a.action.waypoints, a.action.yaw, config.pusher.speed)
            .map_err(|source| PlanError::Push { action: k, source })?;
        outcomes.push(outcome);
    }
    Ok(outcomes)
}

/// The number of obstacles in the true Π (no robust margin) at the given poses (the target first).
pub fn in_region_after(scene: &Scene, config: &Config, poses: &[(Vec2, f64)]) -> usize {
    actions::in_true_region(scene, poses, config)
}
