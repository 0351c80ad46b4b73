//! The planner's parameters: Π's geometry (read by `world::path_region` too, and by
//! the executor's end-of-plan check), the action set, the particles and the search's
//! budget.

use serde::{Deserialize, Serialize};

use super::check::{at_most, count_in, non_negative, positive, InvalidValue};

/// Which obstacles count as in the path region Π.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PathMembership {
    /// An obstacle whose footprint overlaps Π: anything the arm's swept band would touch.
    #[default]
    Footprint,
    /// An obstacle whose centre lies in Π (the original code's rule: it misses cans that
    /// stick into the band from beside it).
    Centre,
}

/// The planner's parameters (the paper's defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// ν: a death radius persists when the next death comes more than ν later (m).
    pub persistence_nu: f64,
    /// h: the gripper fits between clusters merging at more than h (m). The paper states
    /// 0.05 m; the original runs used 0.08 m for S1–S4 and 0.04 m for S5 and the M scenes.
    pub gripper_width_h: f64,
    /// w: the width of the path region around the target's y (m).
    pub path_width: f64,
    /// Which obstacles count as in the path region.
    pub path_membership: PathMembership,
    /// The path region ends this many obstacle radii before the target's centre (1.1).
    pub target_clearance_radii: f64,
    /// How far Π turns for a target by a side wall, as a fraction of the original's turn
    /// (`world::path_region`): 1 is the original's, the steepest band that still enters
    /// through the shelf's open front; 0 would run straight in along the wall. Half
    /// (the default) plans 139 of 140 generated near-wall scenes (92 at the original's
    /// turn), with fewer pushes, and 50 % of them survive the paper's 3 cm noise open
    /// loop against 14 % (docs/BENCHMARKS.md, "Targets by a wall: half the turn").
    /// `Config::paper()` and configs/stick.toml keep 1.
    pub wall_turn: f64,
    /// A sweep that crosses the target's line stops short of the target: its tip keeps
    /// `wall_clearance` from the target's outline. Π's end, 1.1 radii before the target's
    /// centre, is 4 mm before the outline of a 3.9 cm can (inside it where
    /// `robust_margin_end` moves it in), so a sweep as deep as Π touches the target with
    /// its finger's width. On, with stop 32's margins, the paper scenes executed 15/15 in
    /// both modes with no replan; but generated scenes lost plans (seed 211: 50 → 42
    /// planned, seed 91: 49 → 43), so it is off by default (docs/BENCHMARKS.md, "Sweeps
    /// that keep off the target").
    pub keep_off_target: bool,
    /// A sweep drives at most this far past the near edge of the cluster's rectangle (m):
    /// the original's arm length of 0.2 m.
    pub sweep_reach: f64,
    /// A sweep's last segment ends this far beyond Π's far edge (m). 0, the original's,
    /// leaves a pushed can just outside Π, where perception's error may put it back in:
    /// under 3 cm of noise 1 cm lifts PHIM's open-loop success from 59 % to 69 % and from
    /// 55 % to 61 % on generated scenes, 53 % to 55 % on the paper's (docs/BENCHMARKS.md,
    /// "Closed loop in the experiment"). 0 by default for now: with 1 cm the pipeline's
    /// S2 plan changes and its open-loop grasp no longer lifts the target, and the
    /// scenario tests built on today's plans would have to be found again.
    pub sweep_overshoot: f64,
    /// In a full shelf, a sweep's push across runs this much deeper per metre across
    /// (the tangent of its slant; 0 pushes straight across Π, the original's). A push
    /// across drives a row of cans into the next, and a full shelf's rows give way toward
    /// its only open side, the front, where the front row drops off the table; slanted,
    /// they give way into the shelf (docs/BENCHMARKS.md, "Dense clutter: slanted sweeps").
    pub sweep_slant: f64,
    /// A shelf is full when its objects cover at least this share of its floor (between
    /// the walls): sweeps slant there only. Where a can pushed has room, the straight push
    /// is as good or steadier: the generated 7-can scenes cover 12 %, 16 cans 26 % (39 of
    /// 40 planned straight, 38 slanted), 32 cans 35 % (13 of 30 straight, 20 slanted).
    pub slant_coverage: f64,
    /// Gap kept between the pusher's finger and the shelf's walls (m).
    pub wall_clearance: f64,
    /// The arm's reach: (y, largest tip x) samples, in increasing y, linearly interpolated
    /// (and held beyond the ends); no sweep goes deeper. Empty: no limit (the paper's
    /// stick). `phim planner --reach right` fills it from the Baxter arm's IK.
    pub reach_x: Vec<[f64; 2]>,
    /// Planning widens Π by this much on both sides (m), so that a plan still clears the
    /// true Π when the objects, the target among them, are not quite where perception put
    /// them: a target 3 cm off moves Π's sides 3 cm. Success is always judged on the true
    /// Π; 0 plans on the nominal Π alone. 3 cm, the paper's noise, with Π's end left where
    /// it is (`robust_margin_end`), lifts PHIM's open-loop success under that noise from
    /// 52 % to 65 % on the paper scenes and from 60 % and 49 % to 70 % and 65 % on two
    /// generated sets of 40 (docs/BENCHMARKS.md, "Π widened by the noise, its end where it
    /// was"); 4 cm leaves the sweeps too little room between Π and the walls.
    pub robust_margin: f64,
    /// `robust_margin` in a full shelf (`slant_coverage`), where it is smaller: there is no
    /// room beside Π to clear a band as wide as perception's error, and the wider band
    /// holds more cans. At 32 generated cans 3 cm plans 26 of 50 scenes, 1.5 cm 35; their
    /// plans do not survive the noise open loop either way (0–10 %).
    pub full_shelf_margin: f64,
    /// Where PHIM finds no plan on Π widened by `robust_margin`, it searches again on Π
    /// widened by this much on both sides and toward the target (m; not when it is not
    /// narrower): stop 37's Π. Generated 7-can scenes plan 2–3 in 40 fewer at 3 cm than
    /// there; with the fallback as many.
    pub fallback_margin: f64,
    /// Planning moves Π's end this much nearer the target's centre (m). 0: the end stays
    /// `target_clearance_radii` before it. Moved in, the sweeps that clear Π's end run
    /// deeper, into the target's outline, and under 3 cm of noise drag it (and Π with
    /// it): 1.5 cm, stop 37's default, executes 190 of the paper scenes' 300 noisy trials
    /// open loop where 0 executes 195. `Config::paper()` keeps 1.5 cm.
    pub robust_margin_end: f64,
    /// PHIM extension, off by default (0): score every plan found by executing it
    /// open-loop in this many worlds perturbed by `robust_noise` (seeded from the search's
    /// seed) and prefer, among the shortest, the one that clears Π in the most of them.
    pub robust_trials: usize,
    /// The perturbation of those worlds: each object moved this far (m).
    pub robust_noise: f64,
    /// PHIM simulates every action in the scene and in this many copies of it with every
    /// object moved by `particle_noise` (seeded); 0 is the paper's single-world search.
    pub particles: usize,
    /// How far each object of a particle is moved (m). A millimetre is less than any
    /// perception resolves, and more than the differences between a plan's simulation
    /// and its execution.
    pub particle_noise: f64,
    /// PHIM also simulates every action in this many *belief* particles: the scene with
    /// every object (the target too) moved `belief_noise` in a random direction (seeded),
    /// what perception's error may hide. They judge an action by how it fares where the
    /// objects may really be: its reward is averaged over them too, a plan's
    /// `expected_success` is the share of them whose Π (each around its own target) it
    /// clears, and among the shortest plans the search prefers the one that clears the
    /// most. Their outcomes differ by design, so they do not make a push fragile. 0: the
    /// search knows only the millimetre particles.
    pub belief_particles: usize,
    /// How far each object of a belief particle is moved (m): the paper's 3 cm.
    pub belief_noise: f64,
    /// An action whose outcomes in the particles diverge by more than this (m) is fragile:
    /// it counts as two actions in the plan's cost. Ties the plan to the executor's drift
    /// threshold: a fragile push is one the executor would find drifted and replan.
    pub max_divergence: f64,
    /// Run each sweep's first, sideways segment just outside the shelf's open front
    /// (`wall_clearance` in front of it) rather than at the tip's start depth, so that it
    /// cannot catch a can standing near the front. The original moved sideways at 0.72 m.
    pub sideways_outside: bool,
    /// Besides R(X) × {up, down}, offer the sweeps of the obstacle closest to the gripper
    /// alone (radius 0) at every node. R_ν,h keeps only radii the gripper fits between,
    /// so with its obstacles closer than h the paper's action set never moves one without
    /// the others, and where every cluster sweep is infeasible (a can pinned at the back
    /// wall, the target beside it) the tree dies although OOA's one-obstacle sweeps would
    /// clear Π. Off by default: `single_obstacle_fallback` offers them where they are
    /// needed for the same gain and a smaller tree.
    pub single_obstacle_actions: bool,
    /// Offer the closest obstacle's own sweeps only at a node none of whose cluster sweeps
    /// is steady (every one infeasible or fragile): the rescue of
    /// `single_obstacle_actions` where the paper's action set fails, without its larger
    /// tree everywhere else. On by default; off in `Config::paper()` (the paper's action
    /// set). It cuts the paper scenes' replans per run from 0.27 to 0.07 (docs/BENCHMARKS.md,
    /// "Sure plans and the single-obstacle fallback").
    pub single_obstacle_fallback: bool,
    /// Where the fallback offers the closest obstacle's own sweeps, offer too the
    /// clusters between it and R_ν,h's smallest: the closest cluster at every death
    /// radius below that, so that where the whole cluster is too much to push at once (a
    /// wall moved, a can off the front) part of it can go first. Generated 32-can shelves
    /// plan 41 of 50 with them, 35 without; the paper and 7-can scenes, where the fallback
    /// is rare, change little (docs/BENCHMARKS.md, "Part of a cluster first"). Offered at
    /// every node of a full shelf instead, they planned fewer (15 of 20 against 16) at
    /// twice the time.
    pub partial_clusters: bool,
    /// UCT exploration constant c (√2, with the natural log).
    pub uct_c: f64,
    /// Simulated pushes (expansions) the search may spend at most (PHIM's fallback search,
    /// `fallback_margin`, as many again). 512: with the arm's sweeps at their full speed S5
    /// needs 330 (seeds 0–4); a search that ends sooner (exhausted, or out of patience for
    /// a sure plan) does not spend it. 256 in `Config::paper()`.
    pub iterations: usize,
    /// Wall-time limit of one search (s), the paper's threshold.
    pub time_limit: f64,
    /// The longest plan searched (actions).
    pub max_actions: usize,
    /// Stop expanding nodes that could only give plans longer than the best found. With
    /// this off the search spends its whole budget.
    pub prune_longer: bool,
    /// Prefer a *sure* plan — one that clears Π in every particle with no fragile action
    /// — over any cheaper plan, and while the best plan found is not sure, keep searching
    /// deeper for one (within the budget). Off: the least-cost plan, whatever its
    /// particles say. A plan that is not sure is one open loop may well lose. On by
    /// default, bounded by `sure_patience`. With no particles (`Config::paper()`) every
    /// plan is sure, so it changes nothing there.
    pub sure_first: bool,
    /// With `sure_first`: once a plan is found, the search looks this many more simulated
    /// pushes for a sure one, then takes the best it has (0: the whole budget). Pushes,
    /// not seconds, so that a seed still gives one plan. Unbounded, a replan after a large
    /// disturbance in the live pipeline waited on a whole-budget search; 64 keeps most of
    /// what `sure_first` gains (docs/BENCHMARKS.md, "A patience for the sure search").
    pub sure_patience: usize,
    /// Threads simulating a node's children (1 or more; the plan is the same for any).
    pub threads: usize,
}

impl PlannerConfig {
    /// The deepest tip x the arm reaches at `y` (∞ without a reach table).
    pub fn reach_at(&self, y: f64) -> f64 {
        let r = &self.reach_x;
        match r.iter().position(|p| p[0] >= y) {
            None => r.last().map_or(f64::INFINITY, |p| p[1]),
            Some(0) => r[0][1],
            Some(k) => {
                let (a, b) = (r[k - 1], r[k]);
                a[1] + (b[1] - a[1]) * (y - a[0]) / (b[0] - a[0])
            }
        }
    }
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            persistence_nu: 0.015,
            gripper_width_h: 0.05,
            path_width: 0.16,
            path_membership: PathMembership::Footprint,
            target_clearance_radii: 1.1,
            wall_turn: 0.5,
            keep_off_target: false,
            sweep_reach: 0.2,
            sweep_overshoot: 0.0,
            sweep_slant: 0.5,
            slant_coverage: 0.3,
            wall_clearance: 0.005,
            reach_x: Vec::new(),
            robust_margin: 0.03,
            full_shelf_margin: 0.015,
            fallback_margin: 0.015,
            robust_margin_end: 0.0,
            robust_trials: 0,
            robust_noise: 0.03,
            particles: 2,
            particle_noise: 0.001,
            belief_particles: 0,
            belief_noise: 0.03,
            max_divergence: 0.01,
            sideways_outside: true,
            single_obstacle_actions: false,
            single_obstacle_fallback: true,
            partial_clusters: true,
            uct_c: std::f64::consts::SQRT_2,
            iterations: 512,
            time_limit: 500.0,
            max_actions: 8,
            prune_longer: true,
            sure_first: true,
            sure_patience: 64,
            threads: 2,
        }
    }
}

impl PlannerConfig {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        non_negative("planner.persistence_nu", self.persistence_nu)?;
        non_negative("planner.gripper_width_h", self.gripper_width_h)?;
        positive("planner.path_width", self.path_width)?;
        non_negative("planner.target_clearance_radii", self.target_clearance_radii)?;
        non_negative("planner.wall_turn", self.wall_turn)?;
        at_most("planner.wall_turn", self.wall_turn, 1.0)?;
        positive("planner.sweep_reach", self.sweep_reach)?;
        non_negative("planner.wall_clearance", self.wall_clearance)?;
        non_negative("planner.sweep_overshoot", self.sweep_overshoot)?;
        at_most("planner.sweep_overshoot", self.sweep_overshoot, 0.2)?;
        non_negative("planner.sweep_slant", self.sweep_slant)?;
        at_most("planner.sweep_slant", self.sweep_slant, 2.0)?;
        non_negative("planner.slant_coverage", self.slant_coverage)?;
        at_most("planner.slant_coverage", self.slant_coverage, 1.0)?;
        let reach = &self.reach_x;
        if let Some((index, r)) = reach.iter().enumerate().find(|(_, r)| !(r[0].is_finite() && r[1].is_finite())) {
            return Err(InvalidValue::Entry { key: "planner.reach_x", index, value: format!("{r:?}"), rule: "finite" });
        }
        if let Some(index) = (1..reach.len()).find(|&k| reach[k][0] <= reach[k - 1][0]) {
            return Err(InvalidValue::Order { key: "planner.reach_x", index, rule: "y must increase" });
        }
        non_negative("planner.robust_margin", self.robust_margin)?;
        at_most("planner.robust_margin", self.robust_margin, 0.2)?;
        non_negative("planner.fallback_margin", self.fallback_margin)?;
        at_most("planner.fallback_margin", self.fallback_margin, 0.2)?;
        non_negative("planner.full_shelf_margin", self.full_shelf_margin)?;
        at_most("planner.full_shelf_margin", self.full_shelf_margin, 0.2)?;
        non_negative("planner.robust_margin_end", self.robust_margin_end)?;
        at_most("planner.robust_margin_end", self.robust_margin_end, 0.2)?;
        non_negative("planner.robust_noise", self.robust_noise)?;
        at_most("planner.robust_noise", self.robust_noise, 0.2)?;
        non_negative("planner.particle_noise", self.particle_noise)?;
        at_most("planner.particle_noise", self.particle_noise, 0.2)?;
        non_negative("planner.max_divergence", self.max_divergence)?;
        count_in("planner.particles", self.particles, 0, 64)?;
        count_in("planner.belief_particles", self.belief_particles, 0, 64)?;
        non_negative("planner.belief_noise", self.belief_noise)?;
        at_most("planner.belief_noise", self.belief_noise, 0.2)?;
        count_in("planner.robust_trials", self.robust_trials, 0, 1000)?;
        positive("planner.time_limit", self.time_limit)?;
        count_in("planner.iterations", self.iterations, 1, usize::MAX)?;
        count_in("planner.max_actions", self.max_actions, 1, usize::MAX)?;
        count_in("planner.threads", self.threads, 1, 64)?;
        non_negative("planner.uct_c", self.uct_c)
    }
}
