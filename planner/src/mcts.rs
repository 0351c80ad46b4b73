//! PHIM: Monte-Carlo tree search over physics-simulated sweeps.
//!
//! Each node holds physics snapshots. Expanding a node simulates every action it offers
//! (R(X) × {up, down}, see [`crate::actions`]) from its snapshots, in parallel over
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
//! Every action is simulated in each of the search's particles ([`crate::particles`]): the
//! scene as given, whose outcomes the plan expects and Π and the actions are read from,
//! and copies perturbed by `planner.particle_noise`. An action's reward is its mean over
//! the particles (0 where the push was infeasible); an action whose outcomes diverge by
//! more than `planner.max_divergence`, or that is infeasible in a particle where it was
//! not in the scene, is *fragile* — where it leaves the objects is decided by less than
//! the noise — and costs a plan as much as two actions, since the
//! executor will find the world elsewhere and replan. With no particles this is the
//! paper's single-world search. Belief particles (`planner.belief_particles`, objects
//! moved by perception's 3 cm) are simulated the same way and count in the mean reward,
//! but never make a push fragile: they rank equally short plans by how many of them each
//! clears on the true Π, and that share is the plan's `expected_success`.
//!
//! The result is, with `planner.sure_first` on, a *sure* plan if one is found (Π clear
//! in every particle but the belief ones, no action fragile), then the successful
//! sequence of the least cost (actions, fragile ones twice), ties broken by the shorter,
//! then by the more belief particles it clears, then by the more particles whose Π it
//! clears, then by the
//! larger total reward, then by the larger clearance its final state leaves around the
//! true Π (the slack against objects that are not quite where the plan thought), then by
//! the order of discovery. With `prune_longer` the search does not expand nodes that
//! could only lead to costlier plans than the best one found once that one is sure, and
//! stops as soon as a sure one-action plan exists (every plan is sure with the option
//! off). A plan that is not sure is usually
//! one push that a fraction of a millimetre decides: open loop loses it, closed loop
//! replans after it, and a longer plan of steady pushes beats it on both counts.

use crate::actions::{self, Action, Poses, View};
use crate::particles::{self, Particle};
use crate::plan::{Nearest, Plan, PlannedAction, Stop};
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
    /// A push the search tried could not be simulated: the one that would have been
    /// action `step` (from 0) of the plan.
    #[error("the push tried as action {} of the plan: {source}", .step + 1)]
    Search { step: usize, source: PushError },
    /// Action `step` (from 0) of a plan could not be simulated when it was replayed or
    /// executed.
    #[error("action {} of the plan: {source}", .step + 1)]
    Replay { step: usize, source: PushError },
    #[error("the arm: {0}")]
    Arm(String),
}

struct Node {
    parent: Option<usize>,
    depth: usize,
    action: Option<Action>,
    outcome: Option<PushOutcome>,
    /// Each particle's state, particle 0 first.
    particles: Vec<Particle>,
    in_region: usize,
    /// The paper's reward of this node's action in particle 0 (what the plan reports;
    /// the search's `reward` is its mean over the particles).
    nominal_reward: f64,
    /// The largest divergence of this node's action over the particles (m).
    divergence: f64,
    /// The plan's cost down to here: actions, fragile ones counted twice.
    cost: usize,
    /// Particles, 0 included, in which Π (each its own) is clear here; belief particles
    /// apart.
    cleared: usize,
    /// Belief particles in which Π (each its own) is clear here.
    belief_cleared: usize,
    /// Obstacles (ids) the grasp's approach ran into from here, outside Π: counted in Π.
    in_the_way: Vec<u32>,
    /// The action's reward, averaged over the particles (0 where infeasible).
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
    fn new(parent: Option<usize>, depth: usize, particles: Vec<Particle>) -> Node {
        Node {
            parent,
            depth,
            action: None,
            outcome: None,
            particles,
            in_region: 0,
            nominal_reward: 0.0,
            divergence: 0.0,
            cost: depth,
            cleared: 0,
            belief_cleared: 0,
            in_the_way: Vec::new(),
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

    /// Where particle 0 has the objects: the state the plan expects.
    fn poses(&self) -> &Poses {
        &self.particles[0].poses
    }

    /// The particles that are not belief particles (particle 0 among them), and the
    /// belief particles.
    fn kinds(&self) -> (usize, usize) {
        let belief = self.particles.iter().filter(|p| p.belief).count();
        (self.particles.len() - belief, belief)
    }

    fn state(&self) -> &SimSnapshot {
        self.particles[0].state.as_ref().expect("particle 0 of a node that is not a failure lives")
    }
}

/// Π in every particle of a node (None where the particle is dead).
fn views(scene: &Scene, node: &Node, tip: Vec2, config: &Config) -> Vec<Option<View>> {
    let view = |p: &Particle| actions::view_with(scene, &p.poses, tip, config, &node.in_the_way);
    node.particles.iter().map(|p| p.state.as_ref().map(|_| view(p))).collect()
}

/// Plans with PHIM: on Π widened by `planner.robust_margin`, and where that finds nothing,
/// again on Π widened by `planner.fallback_margin` (if narrower), its end moved as far
/// toward the target, which lets the sweeps reach behind a can just before it. A band as
/// wide as perception's error cannot always be cleared (cans pressed against the walls
/// beside it); a plan on the narrower band still executes where perception is right, and
/// closed loop asks for more. The plan reports the margin it was made with, and the
/// budget and time of both searches.
pub fn plan(scene: &Scene, config: &Config, seed: u64) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let scene = &*planning_scene(scene, config);
    let wide = search(scene, config, seed, started)?;
    let p = &config.planner;
    if wide.success || p.fallback_margin >= actions::side_margin(scene, config) {
        return Ok(wide);
    }
    let mut narrower = config.clone();
    (narrower.planner.robust_margin, narrower.planner.robust_margin_end) = (p.fallback_margin, p.fallback_margin);
    let plan = search(scene, &narrower, seed, started)?;
    Ok(Plan { iterations: wide.iterations + plan.iterations, nodes: wide.nodes + plan.nodes, ..plan })
}

/// One search on the Π `config` widens.
fn search(scene: &Scene, config: &Config, seed: u64, started: Instant) -> Result<Plan, PlanError> {
    let mut search = Search::new(scene, config, seed, started)?;
    let stop = loop {
        if let Some(stop) = search.spent() {
            break stop;
        }
        // A plan that is not sure leaves the search free to look deeper for one that is.
        let p = &config.planner;
        let limit = match &search.best {
            Some(b) if p.prune_longer && b.sure => b.cost - 1,
            _ => p.max_actions,
        };
        let Some(leaf) = select(&mut search.nodes, limit, p.uct_c, &mut search.rng) else { break Stop::Exhausted };
        search.expand(leaf)?;
    };
    Ok(search.finish(stop))
}

/// One search's state: the tree, the physics worlds it simulates in, and the best plan so
/// far.
struct Search<'a> {
    scene: &'a Scene,
    config: &'a Config,
    seed: u64,
    tip: Vec2,
    /// Rewards are divided by the obstacles initially in Π so that values stay near [0, 1].
    scale: f64,
    initial_in_region: usize,
    worlds: Vec<SimWorld>,
    rng: Rng,
    nodes: Vec<Node>,
    best: Option<Best>,
    /// Pushes simulated (in the scene; the particles' copies are not counted).
    iterations: usize,
    /// `iterations` when the first plan was found.
    first_plan_at: Option<usize>,
    started: Instant,
}

impl<'a> Search<'a> {
    /// The root: the scene and its particles, one physics world per thread.
    fn new(scene: &'a Scene, config: &'a Config, seed: u64, started: Instant) -> Result<Search<'a>, PlanError> {
        let tip = scene.pusher.tip;
        let threads = config.planner.threads.max(1);
        let worlds: Vec<SimWorld> = (0..threads).map(|_| SimWorld::new(scene, config)).collect::<Result<_, _>>()?;
        let mut root = Node::new(None, 0, particles::root(scene, config, &worlds[0], seed)?);
        let root_views = views(scene, &root, tip, config);
        let initial_in_region = root_views[0].as_ref().map_or(0, |v| v.in_region.len());
        root.in_region = initial_in_region;
        root.terminal = initial_in_region == 0;
        let fidelity = root.particles.iter().zip(&root_views).filter(|(p, _)| !p.belief);
        root.cleared = fidelity.filter(|(_, v)| v.as_ref().is_some_and(|v| v.in_region.is_empty())).count();
        let belief = root.particles.iter().filter(|p| p.belief);
        root.belief_cleared = belief.filter(|p| actions::in_true_region(scene, &p.poses, config) == 0).count();
        Ok(Search {
            scene,
            config,
            seed,
            tip,
            scale: initial_in_region.max(1) as f64,
            initial_in_region,
            worlds,
            rng: Rng::new(seed),
            nodes: vec![root],
            best: None,
            iterations: 0,
            first_plan_at: None,
            started,
        })
    }

    /// Why the search ends before its next expansion, if it does.
    fn spent(&self) -> Option<Stop> {
        let p = &self.config.planner;
        if self.nodes[0].terminal {
            Some(Stop::AlreadyClear)
        } else if p.prune_longer && self.best.as_ref().is_some_and(|b| b.cost == 1 && b.sure) {
            Some(Stop::Shortest)
        } else if self.iterations >= p.iterations {
            Some(Stop::Iterations)
        } else if p.sure_first
            && p.sure_patience > 0
            && self.best.as_ref().is_some_and(|b| !b.sure)
            && self.first_plan_at.is_some_and(|at| self.iterations >= at + p.sure_patience)
        {
            Some(Stop::NoSurePlan)
        } else if self.started.elapsed().as_secs_f64() >= p.time_limit {
            Some(Stop::TimeLimit)
        } else {
            None
        }
    }

    /// Simulates every action `leaf` offers in every particle; adds the children, backs up
    /// their rewards and keeps the best plan among them. With
    /// `planner.single_obstacle_fallback`, where no cluster sweep is steady the closest
    /// obstacle's own sweeps are tried too, and with `planner.partial_clusters` the
    /// clusters growing from it that are smaller than R_ν,h's.
    fn expand(&mut self, leaf: usize) -> Result<(), PlanError> {
        let (scene, config, tip) = (self.scene, self.config, self.tip);
        let before = views(scene, &self.nodes[leaf], tip, config);
        let view = before[0].as_ref().expect("a node expanded is alive in particle 0");
        let candidates = view.actions(scene, tip, config);
        self.nodes[leaf].expanded = true;
        let p = &config.planner;
        let fallback = (p.single_obstacle_fallback && !p.single_obstacle_actions)
            .then(|| view.fallback_actions(&candidates, scene, tip, config));
        let steady = self.add_children(leaf, &before, candidates)?;
        if let Some(single) = fallback.filter(|_| steady == 0) {
            self.add_children(leaf, &before, single)?;
        }
        if self.nodes[leaf].children.is_empty() {
            self.nodes[leaf].exhausted = true;
        }
        Ok(())
    }

    /// Simulates `actions` from `leaf` and adds their children; returns how many of them
    /// are steady (feasible, not fragile).
    fn add_children(&mut self, leaf: usize, before: &[Option<View>], actions: Vec<Action>) -> Result<usize, PlanError> {
        if actions.is_empty() {
            return Ok(0);
        }
        let results = simulate(&mut self.worlds, &self.nodes[leaf].particles, &actions, self.config.pusher.speed)
            .map_err(|source| PlanError::Search { step: self.nodes[leaf].depth, source })?;
        self.iterations += actions.len();
        let mut steady = 0;
        for (action, outcomes) in actions.into_iter().zip(results) {
            let mut child = self.child(leaf, before, action, outcomes);
            if child.terminal {
                self.check_grasp(&mut child);
            }
            let (reward, terminal, failed) = (child.reward, child.terminal, child.failed.is_some());
            steady += (!failed && child.cost == self.nodes[leaf].cost + 1) as usize;
            let id = self.nodes.len();
            self.nodes.push(child);
            self.nodes[leaf].children.push(id);
            if failed {
                continue;
            }
            self.back_up(leaf, reward);
            if terminal {
                self.consider(id)?;
            }
        }
        Ok(steady)
    }

    /// The child of `leaf` that `action` leads to, from its outcome in each particle
    /// (`before`: Π in each of `leaf`'s particles).
    fn child(&self, leaf: usize, before: &[Option<View>], action: Action, outcomes: Vec<Option<Pushed>>) -> Node {
        let (scene, config, tip) = (self.scene, self.config, self.tip);
        let parent = &self.nodes[leaf];
        let nominal = outcomes[0].as_ref().expect("particle 0 is simulated").0.clone();
        let mut children: Vec<Particle> = Vec::with_capacity(outcomes.len());
        let (mut reward_sum, mut divergence, mut cleared, mut belief_cleared) = (0.0, 0.0_f64, 0, 0);
        // Particles the action made infeasible (a can dropped or toppled, a wall moved)
        // while it was not in particle 0: what a millimetre decides.
        let mut lost = 0;
        let mut nominal_reward = (0, 0, 0.0);
        let mut after0: Option<View> = None;
        for (k, result) in outcomes.into_iter().enumerate() {
            let belief = parent.particles[k].belief;
            let Some((outcome, state)) = result.filter(|(o, _)| o.feasible) else {
                lost += (k > 0 && !belief && nominal.feasible && parent.particles[k].state.is_some()) as usize;
                children.push(Particle { state: None, poses: parent.particles[k].poses.clone(), belief });
                continue;
            };
            let poses = actions::outcome_poses(&outcome);
            let after = actions::view(scene, &poses, tip, config);
            let before_k = before[k].as_ref().expect("a particle simulated was alive");
            let r = actions::reward(before_k, &after, action.radius);
            reward_sum += r.2;
            if belief {
                // A belief particle is a hypothesis of the truth: judged as the truth is,
                // on the true Π, not on the margin that stands in for not knowing it.
                belief_cleared += (actions::in_true_region(scene, &poses, config) == 0) as usize;
            } else {
                cleared += after.in_region.is_empty() as usize;
            }
            if k == 0 {
                nominal_reward = r;
                after0 = Some(after);
            } else if !belief && children[0].state.is_some() {
                let p0 = &parent.particles[0].poses;
                divergence =
                    divergence.max(particles::divergence(p0, &children[0].poses, &parent.particles[k].poses, &poses));
            }
            children.push(Particle { state: Some(state), poses, belief });
        }
        let fragile = divergence > config.planner.max_divergence || lost > 0;
        let mut child = Node::new(Some(leaf), parent.depth + 1, children);
        child.cost = parent.cost + 1 + fragile as usize;
        child.action = Some(action);
        child.failed = nominal.infeasibility.clone();
        child.divergence = divergence;
        (child.cleared, child.belief_cleared) = (cleared, belief_cleared);
        if let Some(after) = after0 {
            child.in_region = after.in_region.len();
            (child.removed, child.clusters_created, child.nominal_reward) = nominal_reward;
            child.reward = reward_sum / child.particles.len() as f64;
            child.terminal = child.in_region == 0;
            child.value = child.reward / self.scale;
        }
        child.outcome = Some(nominal);
        child
    }

    /// A clear path is a plan only if the arm can then grasp the target: where its
    /// approach runs into obstacles beside Π, those are what the next push must move;
    /// with none to move, the grasp cannot be made from here.
    fn check_grasp(&mut self, child: &mut Node) {
        let radius = self.scene.target.shape.grip_radius();
        if let Some(failure) = self.worlds[0].grasp_fails(child.state(), child.poses()[0].0, radius) {
            child.terminal = false;
            if failure.in_the_way.is_empty() {
                child.failed = Some(Infeasibility::Unreachable { why: failure.why });
            }
            child.in_the_way = failure.in_the_way;
        }
    }

    /// Backs up the return from each ancestor of a new child of `leaf` down to it.
    fn back_up(&mut self, leaf: usize, reward: f64) {
        let mut ret = reward / self.scale;
        let mut at = Some(leaf);
        while let Some(a) = at {
            let node = &mut self.nodes[a];
            node.visits += 1.0;
            node.value += ret;
            ret += node.reward / self.scale;
            at = node.parent;
        }
    }

    /// The terminal node `id` is a plan: kept if it ranks above the best so far.
    fn consider(&mut self, id: usize) -> Result<(), PlanError> {
        let (scene, config, p) = (self.scene, self.config, &self.config.planner);
        let node = &self.nodes[id];
        let (cost, depth, cleared, belief_cleared) = (node.cost, node.depth, node.cleared, node.belief_cleared);
        let total = path(&self.nodes, id).iter().map(|&n| self.nodes[n].reward).sum::<f64>();
        let slack = actions::true_clearance(scene, node.poses(), config);
        let robust = if p.robust_trials > 0 && self.best.as_ref().is_none_or(|b| cost <= b.cost) {
            robustness(scene, config, &self.nodes, id, self.seed)?
        } else {
            0
        };
        let (fidelity, _) = node.kinds();
        // Sure is the millimetre particles' word: a belief particle left blocked is a world
        // the plan may lose, which ranks plans of one cost, not a push a millimetre decides.
        // (Requiring every belief particle too chose the same plans at twice the time.)
        let sure = !p.sure_first || (cleared == fidelity && cost == depth);
        let found = Best { sure, cost, depth, belief_cleared, cleared, robust, total, slack, node: id };
        self.first_plan_at.get_or_insert(self.iterations);
        if self.best.as_ref().is_none_or(|b| found.better_than(b)) {
            self.best = Some(found);
        }
        Ok(())
    }

    fn finish(self, stop: Stop) -> Plan {
        let mut infeasible = std::collections::BTreeMap::new();
        for why in self.nodes.iter().filter_map(|n| n.failed.as_ref()) {
            *infeasible.entry(why.kind()).or_insert(0) += 1;
        }
        let nearest = self
            .nodes
            .iter()
            .filter(|n| n.failed.is_none())
            .map(|n| Nearest { in_region: n.in_region, pushes: n.depth })
            .min_by_key(|n| (n.in_region, n.pushes));
        // The estimate under perception's error where there are belief particles, else
        // under the millimetre's.
        let share = |node: &Node| match node.kinds() {
            (_, 0) => node.cleared as f64 / node.particles.len() as f64,
            (_, belief) => node.belief_cleared as f64 / belief as f64,
        };
        let (actions, expected_success) = match &self.best {
            Some(b) => (planned(self.scene, self.config, &self.nodes, b.node), share(&self.nodes[b.node])),
            None if stop == Stop::AlreadyClear => (Vec::new(), share(&self.nodes[0])),
            None => (Vec::new(), 0.0),
        };
        Plan {
            method: "phim".into(),
            scene: self.scene.name.clone(),
            seed: self.seed,
            success: self.best.is_some() || stop == Stop::AlreadyClear,
            actions,
            initial_in_region: self.initial_in_region,
            iterations: self.iterations,
            nodes: self.nodes.len(),
            stop,
            expected_success: Some(expected_success),
            infeasible,
            nearest,
            robust_margin: actions::side_margin(self.scene, self.config),
            planning_time_s: self.started.elapsed().as_secs_f64(),
        }
    }
}

/// The best plan found so far, and what ranks it.
struct Best {
    /// Π is clear in every particle and no action on the way is fragile (every plan is,
    /// with `sure_first` off).
    sure: bool,
    cost: usize,
    depth: usize,
    belief_cleared: usize,
    cleared: usize,
    robust: usize,
    total: f64,
    slack: f64,
    node: usize,
}

impl Best {
    /// Sure before not, then less cost, then fewer actions, then more belief particles
    /// cleared, more particles cleared, more noisy worlds cleared, more reward, more
    /// slack; a tie keeps the first found.
    fn better_than(&self, other: &Best) -> bool {
        use std::cmp::Reverse;
        let key = |b: &Best| {
            (b.sure, Reverse(b.cost), Reverse(b.depth), b.belief_cleared, b.cleared, b.robust, b.total, b.slack)
        };
        key(self) > key(other)
    }
}

/// The plan that leads from the root to `leaf`.
fn planned(scene: &Scene, config: &Config, nodes: &[Node], leaf: usize) -> Vec<PlannedAction> {
    path(nodes, leaf)
        .into_iter()
        .map(|n| {
            let node = &nodes[n];
            let parent = node.parent.expect("a path below the root");
            let region = actions::view(scene, nodes[parent].poses(), scene.pusher.tip, config).region;
            PlannedAction {
                action: node.action.clone().expect("a child has an action"),
                region,
                removed: node.removed,
                clusters_created: node.clusters_created,
                reward: node.nominal_reward,
                objects: node.outcome.as_ref().map(|o| o.objects.clone()).unwrap_or_default(),
                settle_seconds: node.outcome.as_ref().map_or(0.0, |o| o.settle_seconds),
                divergence: (node.particles.len() > 1).then_some(node.divergence),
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

type Simulated = Result<Pushed, PushError>;

/// One push's outcome and the state after it.
type Pushed = (PushOutcome, SimSnapshot);

/// Per action, per particle: the outcome and the state after it (None: a dead particle).
type Outcomes = Vec<Vec<Option<Pushed>>>;

/// Simulates each action from each living particle's state, spread over the worlds (one
/// thread each); per action, per particle, the result (None for a dead particle, and for
/// every other particle of an action infeasible in the scene as given).
///
/// The scene's own outcomes come first: a child whose push is infeasible there is a
/// failure node whatever its particles say (no reward, never expanded), so its particles
/// are not simulated (a quarter of the paper scenes' pushes are infeasible there, a fifth
/// of their steps).
fn simulate(
    worlds: &mut [SimWorld],
    from: &[Particle],
    candidates: &[Action],
    speed: f64,
) -> Result<Outcomes, PushError> {
    let mut out: Outcomes = (0..candidates.len()).map(|_| (0..from.len()).map(|_| None).collect()).collect();
    let nominal: Vec<(usize, usize)> = (0..candidates.len()).map(|a| (a, 0)).collect();
    for (&(a, k), result) in nominal.iter().zip(run_jobs(worlds, from, candidates, speed, &nominal)) {
        out[a][k] = Some(result?);
    }
    // One job per (feasible action, living particle), in that order.
    let others: Vec<(usize, usize)> = (0..candidates.len())
        .filter(|&a| out[a][0].as_ref().is_some_and(|(o, _)| o.feasible))
        .flat_map(|a| from.iter().enumerate().skip(1).filter(|(_, p)| p.state.is_some()).map(move |(k, _)| (a, k)))
        .collect();
    for (&(a, k), result) in others.iter().zip(run_jobs(worlds, from, candidates, speed, &others)) {
        out[a][k] = Some(result?);
    }
    Ok(out)
}

/// Runs each (action, particle) job from that particle's state, one thread per world,
/// each taking the next job not yet taken; the results in the jobs' order. A job restores
/// its particle's snapshot, so its result does not depend on the world that runs it.
/// Taken as they come rather than dealt in turn, since pushes differ in length (an
/// infeasible one stops at its first step); on the paper scenes this measured no faster
/// than dealing them in turn (docs/BENCHMARKS.md, "Replanning on the drift that matters").
fn run_jobs(
    worlds: &mut [SimWorld],
    from: &[Particle],
    candidates: &[Action],
    speed: f64,
    jobs: &[(usize, usize)],
) -> Vec<Simulated> {
    let run = |world: &mut SimWorld, &(a, k): &(usize, usize)| -> Simulated {
        let state = from[k].state.as_ref().expect("a job's particle lives");
        world.try_action(state, &candidates[a], speed)
    };
    let threads = worlds.len().min(jobs.len()).max(1);
    if threads == 1 {
        return jobs.iter().map(|job| run(&mut worlds[0], job)).collect();
    }
    let mut slots: Vec<Option<Simulated>> = (0..jobs.len()).map(|_| None).collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let mut handles = Vec::new();
        for world in worlds.iter_mut().take(threads) {
            let (run, next) = (&run, &next);
            handles.push(scope.spawn(move || {
                let mut done = Vec::new();
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break done };
                    done.push((i, run(world, job)));
                }
            }));
        }
        for h in handles {
            for (i, r) in h.join().expect("a simulation thread panicked") {
                slots[i] = Some(r);
            }
        }
    });
    slots.into_iter().map(|s| s.expect("every job is given to one thread")).collect()
}

/// Replays a plan's actions in a fresh world of the scene; returns the final poses.
pub fn replay(scene: &Scene, config: &Config, actions: &[PlannedAction]) -> Result<Vec<PushOutcome>, PlanError> {
    let mut world = SimWorld::new(&planning_scene(scene, config), config)?;
    let mut outcomes = Vec::new();
    for (k, a) in actions.iter().enumerate() {
        let outcome = world
            .push(&a.action.waypoints, a.action.yaw, config.pusher.speed)
            .map_err(|source| PlanError::Replay { step: k, source })?;
        outcomes.push(outcome);
    }
    Ok(outcomes)
}

/// The number of obstacles in the true Π (no robust margin) at the given poses (the target first).
pub fn in_region_after(scene: &Scene, config: &Config, poses: &[(Vec2, f64)]) -> usize {
    actions::in_true_region(scene, poses, config)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps count from 0 in the error, from 1 in what people read (as plans print).
    #[test]
    fn a_push_error_says_which_action_of_the_plan_in_the_plans_numbering() {
        let e = PlanError::Replay { step: 2, source: PushError::BadSpeed(-1.0) };
        assert_eq!(e.to_string(), "action 3 of the plan: speed -1 m/s must be finite and positive");
        let e = PlanError::Search { step: 0, source: PushError::BadSpeed(f64::NAN) };
        assert_eq!(e.to_string(), "the push tried as action 1 of the plan: speed NaN m/s must be finite and positive");
    }

    /// An action infeasible in the scene as given is not simulated in the other
    /// particles; a feasible one is, and each of its outcomes is the one a world restoring
    /// that particle's state alone gives.
    #[test]
    fn particles_simulate_only_the_actions_feasible_in_the_scene() {
        let config = Config::default();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
        let loaded = world::scene::load(&path, &config, Default::default()).expect("S2 loads").scene;
        let scene = &*planning_scene(&loaded, &config);
        let mut worlds: Vec<SimWorld> = (0..2).map(|_| SimWorld::new(scene, &config).expect("a world")).collect();
        let root = particles::root(scene, &config, &worlds[0], 7).expect("particles");
        assert_eq!(root.len(), 1 + config.planner.particles);
        let poses = actions::scene_poses(scene);
        let feasible =
            actions::view(scene, &poses, scene.pusher.tip, &config).actions(scene, scene.pusher.tip, &config)[0]
                .clone();
        // The same sweep driven 2 m deep: out of the arm's reach.
        let mut unreachable = feasible.clone();
        unreachable.waypoints.last_mut().expect("a sweep has waypoints")[0] += 2.0;
        let speed = config.pusher.speed;
        let out = simulate(&mut worlds, &root, &[feasible.clone(), unreachable], speed).expect("simulated");
        assert!(out[0].iter().all(|o| o.as_ref().is_some_and(|(o, _)| o.feasible)));
        let (nominal, _) = out[1][0].as_ref().expect("the scene's own outcome is always simulated");
        assert!(
            matches!(nominal.infeasibility, Some(Infeasibility::Unreachable { .. })),
            "{:?}",
            nominal.infeasibility
        );
        assert!(out[1][1..].iter().all(Option::is_none));
        for (k, particle) in root.iter().enumerate() {
            let state = particle.state.as_ref().expect("the root's particles live");
            let (alone, _) = worlds[1].try_action(state, &feasible, speed).expect("simulated alone");
            assert_eq!(out[0][k].as_ref().expect("simulated").0, alone, "particle {k}");
        }
    }
}
