//! Every constant of the system in one place, with the paper's defaults.
//!
//! [`Config`] is the single source of truth: the shelf geometry of the original simulation
//! (`scenes/paper/README.md`), the default objects, the pusher stick, the physics tuning,
//! the feasibility thresholds and the planner's parameters. It deserialises from TOML
//! where every key is optional (missing keys keep the defaults) and unknown keys are
//! rejected, so a typo in a config file is an error rather than a silently ignored value.

use serde::{Deserialize, Serialize};

/// All tunable constants.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub shelf: ShelfConfig,
    pub objects: ObjectDefaults,
    pub pusher: PusherConfig,
    pub physics: PhysicsConfig,
    pub feasibility: FeasibilityConfig,
    pub planner: PlannerConfig,
    pub executor: ExecutorConfig,
}

/// The shelf of the original simulation, in Baxter's base frame (metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShelfConfig {
    /// Height of the table top. The original simulator had it at 0.96 in its world frame;
    /// in the base frame the real table top sat about 1 cm below the origin, so 0 here.
    pub table_top_z: f64,
    /// Table friction (the original's 0.05: objects slide almost freely).
    pub table_friction: f64,
    /// The open front edge of the shelf, where the table ends.
    pub front_x: f64,
    /// Inner face of the back wall.
    pub back_x: f64,
    /// Inner face of the right wall (−y side).
    pub right_y: f64,
    /// Inner face of the left wall (+y side).
    pub left_y: f64,
    /// Wall thickness (the original's 0.09 m boxes).
    pub wall_thickness: f64,
    /// Wall height above the table top. The original's walls spanned 0.03 to 0.125 m above
    /// the table, held by the shelf frame; here they stand on the table up to the same top.
    pub wall_height: f64,
    /// Each wall's mass (the original's 500 kg: heavy, but movable, so that a push that
    /// shoves a wall is detected as infeasible rather than silently resisted).
    pub wall_mass: f64,
    /// Wall friction.
    pub wall_friction: f64,
}

impl Default for ShelfConfig {
    fn default() -> Self {
        ShelfConfig {
            table_top_z: 0.0,
            table_friction: 0.05,
            front_x: 0.68,
            back_x: 1.21,
            right_y: -0.555,
            left_y: 0.025,
            wall_thickness: 0.09,
            wall_height: 0.125,
            wall_mass: 500.0,
            wall_friction: 0.5,
        }
    }
}

/// Shape, mass and friction of objects a scene does not describe in full.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectDefaults {
    /// Radius of the S scenes' cylinders.
    pub radius: f64,
    /// Height of the S scenes' cylinders.
    pub height: f64,
    /// Mass of an object. The original used 330 kg, far from real cans (0.2 to 0.5 kg), to
    /// make them hard to tip. With a kinematic pusher the pusher's motion does not depend
    /// on masses at all, and tipping depends on friction and contact height, not mass; what
    /// mass changes is how objects share momentum and how they compare with the 500 kg
    /// walls. A real full can's 0.35 kg keeps object-on-object pushes realistic.
    pub mass: f64,
    /// Obstacle friction (the original's 1.4).
    pub obstacle_friction: f64,
    /// Target friction (the original's 0.2).
    pub target_friction: f64,
}

impl Default for ObjectDefaults {
    fn default() -> Self {
        ObjectDefaults { radius: 0.039, height: 0.235, mass: 0.35, obstacle_friction: 1.4, target_friction: 0.2 }
    }
}

/// What the planner pushes with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PusherModel {
    /// The original's stick (the paper's reproduction).
    Stick,
    /// The arm that executes: its forearm, wrist, hand and gripper, moved as the
    /// executor moves them (crate `motion`).
    #[default]
    Arm,
}

/// The pusher: the original's kinematic stick, its axis horizontal, or the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PusherConfig {
    /// `arm` (the Baxter arm that executes the plan, the default) or `stick` (the
    /// original's, for the paper's reproduction: configs/stick.toml).
    pub model: PusherModel,
    /// Where the tip starts when a scene does not say (the original's (0.72, −0.30)).
    pub start: [f64; 2],
    /// Height of the stick's axis above the table top: the S objects' mid-height (0.117 m).
    pub height: f64,
    /// Distance from the stick's origin to its tip, along its axis.
    pub tip_offset: f64,
    /// Wide back cylinder: radius, and its extent [from, to] along the axis from the origin.
    pub back_radius: f64,
    pub back_extent: [f64; 2],
    /// Narrow middle cylinder.
    pub middle_radius: f64,
    pub middle_extent: [f64; 2],
    /// The finger box at the tip: width (y) and height (z); it spans [middle_extent[1], tip_offset].
    pub finger_width: f64,
    pub finger_height: f64,
    /// Pusher friction (the original engine's default of 0.5).
    pub friction: f64,
    /// Pushing speed of the tip.
    pub speed: f64,
}

impl Default for PusherConfig {
    fn default() -> Self {
        PusherConfig {
            model: PusherModel::Arm,
            start: [0.72, -0.30],
            height: 0.117,
            tip_offset: 0.3575,
            back_radius: 0.06,
            back_extent: [-0.05, 0.18],
            middle_radius: 0.04,
            middle_extent: [0.18, 0.262],
            finger_width: 0.025,
            finger_height: 0.04,
            friction: 0.5,
            speed: PhysicsConfig::DEFAULT_PUSH_SPEED,
        }
    }
}

/// Physics tuning. The values are chosen for speed at a stable outcome; see
/// docs/BENCHMARKS.md for the measurements behind them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Time step (s).
    pub dt: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// rapier's length unit: the size of a typical object, which scales its allowed
    /// penetration and prediction distance (the default 1 m is too coarse for 4 cm cans).
    pub length_unit: f64,
    /// A scene has settled when every object moves slower than this (m/s)...
    pub settle_linear_speed: f64,
    /// ... and turns slower than this (rad/s).
    pub settle_angular_speed: f64,
    /// Longest settling after the pusher stops (s).
    pub max_settle_time: f64,
    /// Gravity (m/s², pointing −z).
    pub gravity: f64,
}

impl PhysicsConfig {
    pub const DEFAULT_PUSH_SPEED: f64 = 0.1;
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            dt: 1.0 / 60.0,
            solver_iterations: 4,
            length_unit: 0.1,
            settle_linear_speed: 2e-3,
            settle_angular_speed: 2e-2,
            max_settle_time: 2.0,
            gravity: 9.81,
        }
    }
}

/// When a push is infeasible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeasibilityConfig {
    /// A wall moved by more than this (m) during a push.
    pub wall_displacement: f64,
    /// An object whose axis tilts more than this (degrees) has toppled.
    pub topple_angle_deg: f64,
    /// An object whose centre sinks this far (m) below its resting height has fallen.
    pub fall_depth: f64,
    /// The pusher overlaps an object by more than this (m): the object is jammed and the
    /// stick cannot go on, so the push is blocked.
    pub blocked_penetration: f64,
}

impl Default for FeasibilityConfig {
    fn default() -> Self {
        FeasibilityConfig {
            wall_displacement: 0.01,
            topple_angle_deg: 30.0,
            fall_depth: 0.05,
            blocked_penetration: 0.01,
        }
    }
}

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
    /// A sweep drives at most this far past the near edge of the cluster's rectangle (m):
    /// the original's arm length of 0.2 m.
    pub sweep_reach: f64,
    /// Gap kept between the pusher's finger and the shelf's walls (m).
    pub wall_clearance: f64,
    /// The arm's reach: (y, largest tip x) samples, in increasing y, linearly interpolated
    /// (and held beyond the ends); no sweep goes deeper. Empty: no limit (the paper's
    /// stick). `phim planner --reach right` fills it from the Baxter arm's IK.
    pub reach_x: Vec<[f64; 2]>,
    /// Planning widens Π by this much on every side but the gripper's (m), so that a plan
    /// still clears the true Π when the objects, the target among them, are not quite where
    /// perception put them. Success is always judged on the true Π; 0 plans on the nominal
    /// Π alone. 1.5 cm measured best under the paper's 3 cm noise (docs/BENCHMARKS.md):
    /// a wider margin makes plans longer and some scenes unplannable.
    pub robust_margin: f64,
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
    /// An action whose outcomes in the particles diverge by more than this (m) is fragile:
    /// it counts as two actions in the plan's cost. Ties the plan to the executor's drift
    /// threshold: a fragile push is one the executor would find drifted and replan.
    pub max_divergence: f64,
    /// Run each sweep's first, sideways segment just outside the shelf's open front
    /// (`wall_clearance` in front of it) rather than at the tip's start depth, so that it
    /// cannot catch a can standing near the front. The original moved sideways at 0.72 m.
    pub sideways_outside: bool,
    /// Besides R(X) × {up, down}, offer the sweeps of the obstacle closest to the gripper
    /// alone (radius 0). R_ν,h keeps only radii the gripper fits between, so with its
    /// obstacles closer than h the paper's action set never moves one without the others,
    /// and where every cluster sweep is infeasible (a can pinned at the back wall, the
    /// target beside it) the tree dies although OOA's one-obstacle sweeps would clear Π.
    /// Off by default for now: it cuts the paper scenes' replans per run from 0.27 to
    /// 0.07, but the larger tree raises the median planning time from 0.37 s to 0.66 s
    /// (docs/BENCHMARKS.md, "The closest obstacle alone").
    pub single_obstacle_actions: bool,
    /// UCT exploration constant c (√2, with the natural log).
    pub uct_c: f64,
    /// Simulated pushes (expansions) the search may spend at most.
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
    /// particles say. A plan that is not sure is one open loop may well lose. Off by
    /// default for now: where no sure plan exists the search spends its whole budget
    /// (S2: 1.1 s instead of 0.3 s), and in `phim run` that delay moves when the arm
    /// does what (docs/BENCHMARKS.md, "Sure plans first").
    pub sure_first: bool,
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
            sweep_reach: 0.2,
            wall_clearance: 0.005,
            reach_x: Vec::new(),
            robust_margin: 0.015,
            robust_trials: 0,
            robust_noise: 0.03,
            particles: 2,
            particle_noise: 0.001,
            max_divergence: 0.01,
            sideways_outside: true,
            single_obstacle_actions: false,
            uct_c: std::f64::consts::SQRT_2,
            iterations: 256,
            time_limit: 500.0,
            max_actions: 8,
            prune_longer: true,
            sure_first: false,
            threads: 2,
        }
    }
}

/// The executor's joint limits for the trajectory generator (Baxter's 7 joints, s0 … w2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecutorConfig {
    /// Velocity limits (rad/s) per joint; empty: the URDF's, times `velocity_scale`.
    pub velocity_limits: Vec<f64>,
    /// Fraction of the URDF's velocity limits used when `velocity_limits` is empty.
    pub velocity_scale: f64,
    /// Acceleration limits (rad/s²) per joint: 2.0, baxter_moveit_config's joint_limits.yaml.
    pub acceleration_limits: Vec<f64>,
    /// Jerk limits (rad/s³) per joint. Baxter publishes none; 10 rad/s³ reaches the full
    /// acceleration in 0.2 s, smooth at the 100 Hz command rate.
    pub jerk_limits: Vec<f64>,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            velocity_limits: Vec::new(),
            velocity_scale: 1.0,
            acceleration_limits: vec![2.0; 7],
            jerk_limits: vec![10.0; 7],
        }
    }
}

impl ExecutorConfig {
    /// Per joint (velocity, acceleration, jerk) limits, given the URDF's velocity limits.
    pub fn joint_limits(&self, urdf_velocity: &[f64; 7]) -> [[f64; 3]; 7] {
        std::array::from_fn(|k| {
            let v = self.velocity_limits.get(k).copied().unwrap_or(urdf_velocity[k] * self.velocity_scale);
            [v, self.acceleration_limits[k], self.jerk_limits[k]]
        })
    }

    fn validate(&self) -> Result<(), String> {
        let lists = [
            ("executor.velocity_limits", &self.velocity_limits, true),
            ("executor.acceleration_limits", &self.acceleration_limits, false),
            ("executor.jerk_limits", &self.jerk_limits, false),
        ];
        for (key, list, may_be_empty) in lists {
            if !(list.len() == 7 || (may_be_empty && list.is_empty())) {
                let allowed = if may_be_empty { "7 values (or none: the URDF's)" } else { "7 values" };
                return Err(format!("{key} has {} values; it needs {allowed}, one per joint s0 … w2", list.len()));
            }
            if let Some((k, v)) = list.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                return Err(format!("{key}[{k}] = {v} must be positive"));
            }
        }
        if !(self.velocity_scale > 0.0 && self.velocity_scale <= 1.0) {
            return Err(format!("executor.velocity_scale = {} must be in (0, 1]", self.velocity_scale));
        }
        Ok(())
    }
}

/// A config file that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ConfigError {
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl Config {
    /// The paper's planner as the original code ran it: the stick, one world (no
    /// particles). What configs/stick.toml gives; the reproduction tests and the
    /// `phim bench` figures use it.
    pub fn paper() -> Config {
        let mut c = Config::default();
        c.pusher.model = PusherModel::Stick;
        c.planner.particles = 0;
        c
    }

    /// Parses a TOML config: every key optional, unknown keys rejected, numbers finite.
    pub fn from_toml(text: &str, file: &str) -> Result<Config, ConfigError> {
        let config: Config = toml::from_str(text).map_err(|e| ConfigError {
            file: file.to_string(),
            line: e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
            message: e.message().trim().to_string(),
        })?;
        // Every number in the config is a float, an integer or an array of them: walk the
        // TOML value to find one that is not finite, and name its key.
        let value = toml::Value::try_from(&config).map_err(|e| ConfigError {
            file: file.into(),
            line: None,
            message: e.to_string(),
        })?;
        if let Some(key) = first_non_finite(&value, String::new()) {
            return Err(ConfigError {
                file: file.to_string(),
                line: None,
                message: format!("{key} is not a finite number"),
            });
        }
        config.validate().map_err(|message| ConfigError { file: file.to_string(), line: None, message })?;
        Ok(config)
    }

    /// Checks that every constant is usable: positive sizes and rates, ordered ranges.
    /// The message names the key and the value.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{key} = {v} must be positive"))
            }
        };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{key} = {v} must be zero or more"))
            }
        };
        let below = |key: &str, v: f64, max: f64| {
            if v <= max {
                Ok(())
            } else {
                Err(format!("{key} = {v} must be at most {max}"))
            }
        };
        let (sh, o, p, ph, f, pl) =
            (&self.shelf, &self.objects, &self.pusher, &self.physics, &self.feasibility, &self.planner);
        non_negative("shelf.table_friction", sh.table_friction)?;
        positive("shelf.back_x - shelf.front_x", sh.back_x - sh.front_x)?;
        positive("shelf.left_y - shelf.right_y", sh.left_y - sh.right_y)?;
        positive("shelf.wall_thickness", sh.wall_thickness)?;
        positive("shelf.wall_height", sh.wall_height)?;
        positive("shelf.wall_mass", sh.wall_mass)?;
        non_negative("shelf.wall_friction", sh.wall_friction)?;
        positive("objects.radius", o.radius)?;
        positive("objects.height", o.height)?;
        positive("objects.mass", o.mass)?;
        non_negative("objects.obstacle_friction", o.obstacle_friction)?;
        non_negative("objects.target_friction", o.target_friction)?;
        positive("pusher.height", p.height)?;
        positive("pusher.back_radius", p.back_radius)?;
        positive("pusher.middle_radius", p.middle_radius)?;
        positive("pusher.finger_width", p.finger_width)?;
        positive("pusher.finger_height", p.finger_height)?;
        positive("pusher.back_extent length", p.back_extent[1] - p.back_extent[0])?;
        positive("pusher.middle_extent length", p.middle_extent[1] - p.middle_extent[0])?;
        positive("pusher.tip_offset beyond middle_extent", p.tip_offset - p.middle_extent[1])?;
        non_negative("pusher.friction", p.friction)?;
        positive("pusher.speed", p.speed)?;
        positive("physics.dt", ph.dt)?;
        below("physics.dt", ph.dt, 0.1)?;
        if !(1..=64).contains(&ph.solver_iterations) {
            return Err(format!("physics.solver_iterations = {} must be 1 to 64", ph.solver_iterations));
        }
        positive("physics.length_unit", ph.length_unit)?;
        positive("physics.settle_linear_speed", ph.settle_linear_speed)?;
        positive("physics.settle_angular_speed", ph.settle_angular_speed)?;
        positive("physics.max_settle_time", ph.max_settle_time)?;
        below("physics.max_settle_time", ph.max_settle_time, 60.0)?;
        non_negative("physics.gravity", ph.gravity)?;
        positive("feasibility.wall_displacement", f.wall_displacement)?;
        positive("feasibility.topple_angle_deg", f.topple_angle_deg)?;
        below("feasibility.topple_angle_deg", f.topple_angle_deg, 90.0)?;
        positive("feasibility.fall_depth", f.fall_depth)?;
        positive("feasibility.blocked_penetration", f.blocked_penetration)?;
        non_negative("planner.persistence_nu", pl.persistence_nu)?;
        non_negative("planner.gripper_width_h", pl.gripper_width_h)?;
        positive("planner.path_width", pl.path_width)?;
        non_negative("planner.target_clearance_radii", pl.target_clearance_radii)?;
        positive("planner.sweep_reach", pl.sweep_reach)?;
        non_negative("planner.wall_clearance", pl.wall_clearance)?;
        if let Some((k, r)) = pl.reach_x.iter().enumerate().find(|(_, r)| !(r[0].is_finite() && r[1].is_finite())) {
            return Err(format!("planner.reach_x[{k}] = {r:?} must be finite"));
        }
        if let Some(k) = (1..pl.reach_x.len()).find(|&k| pl.reach_x[k][0] <= pl.reach_x[k - 1][0]) {
            return Err(format!("planner.reach_x[{k}]: y must increase"));
        }
        non_negative("planner.robust_margin", pl.robust_margin)?;
        below("planner.robust_margin", pl.robust_margin, 0.2)?;
        non_negative("planner.robust_noise", pl.robust_noise)?;
        below("planner.robust_noise", pl.robust_noise, 0.2)?;
        non_negative("planner.particle_noise", pl.particle_noise)?;
        below("planner.particle_noise", pl.particle_noise, 0.2)?;
        non_negative("planner.max_divergence", pl.max_divergence)?;
        if pl.particles > 64 {
            return Err(format!("planner.particles = {} must be at most 64", pl.particles));
        }
        if pl.robust_trials > 1000 {
            return Err(format!("planner.robust_trials = {} must be at most 1000", pl.robust_trials));
        }
        positive("planner.time_limit", pl.time_limit)?;
        if pl.iterations == 0 || pl.max_actions == 0 || pl.threads == 0 || pl.threads > 64 {
            return Err(format!(
                "planner.iterations ({}), planner.max_actions ({}) and planner.threads ({}, at most 64) must be at least 1",
                pl.iterations, pl.max_actions, pl.threads
            ));
        }
        non_negative("planner.uct_c", pl.uct_c)?;
        self.executor.validate()
    }

    /// Reads a TOML config file.
    /// The whole config as TOML, every key written: what [`Config::from_toml`] reads
    /// back to the same config (how `phim run` hands one config to every process).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a config of finite numbers serialises")
    }

    /// What a process says about its config at start-up: the file, or the defaults.
    pub fn source_line(path: Option<&std::path::Path>) -> String {
        match path {
            Some(p) => format!("config {}", p.display()),
            None => "config: the defaults (no --config)".into(),
        }
    }

    /// A process's `--config`: the file's config, or the defaults without one.
    pub fn load_or_default(path: Option<&std::path::Path>) -> Result<Config, ConfigError> {
        path.map_or_else(|| Ok(Config::default()), Config::load)
    }

    pub fn load(path: &std::path::Path) -> Result<Config, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            file: file.clone(),
            line: None,
            message: e.to_string(),
        })?;
        Config::from_toml(&text, &file)
    }
}

fn first_non_finite(value: &toml::Value, key: String) -> Option<String> {
    match value {
        toml::Value::Float(f) if !f.is_finite() => Some(key),
        toml::Value::Table(t) => t
            .iter()
            .find_map(|(k, v)| first_non_finite(v, if key.is_empty() { k.clone() } else { format!("{key}.{k}") })),
        toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, v)| first_non_finite(v, format!("{key}[{i}]"))),
        _ => None,
    }
}
