//! What a state offers the planner: Π, the obstacles in it, their persistence, and the
//! sweeps R(X) × {up, down}.

use crate::cluster::{self, Rect};
use crate::path_region::PathRegion;
use crate::persistence::{gripper_radii, persistent_radii, Persistence};
use crate::sweep::{sweep, Direction, SweepOf};
use serde::Serialize;
use world::config::Config;
use world::footprint::{Footprint, Vec2};
use world::scene::{Object, Scene};

/// Where the objects are: (position, yaw) per object, the target first, in scene order.
pub type Poses = Vec<(Vec2, f64)>;

/// The objects' poses a push left.
pub fn outcome_poses(outcome: &world::PushOutcome) -> Poses {
    outcome.objects.iter().map(|o| (o.position, o.yaw)).collect()
}

/// The objects' poses as the scene gives them.
pub fn scene_poses(scene: &Scene) -> Poses {
    scene.objects().map(|o| (o.position, o.yaw)).collect()
}

fn footprint_at(o: &Object, pose: (Vec2, f64)) -> Footprint {
    o.shape.footprint_at(pose.0, pose.1)
}

/// Π and its obstacles in one state.
#[derive(Clone, Debug)]
pub struct View {
    pub region: PathRegion,
    /// Indices into `scene.obstacles` of the obstacles in Π, in scene order.
    pub in_region: Vec<usize>,
    /// Their centres in Π's local frame.
    pub points: Vec<Vec2>,
    pub persistence: Persistence,
    /// R_ν.
    pub radii_nu: Vec<f64>,
    /// R_ν,h (or the fallback, the path width).
    pub radii: Vec<f64>,
    /// The pusher's home tip in Π's local frame.
    pub tip_local: Vec2,
    /// The target's centre (base frame) and the radius of its outline.
    pub target: crate::sweep::Target,
    /// How much the sweeps' pushes across slant deeper: `planner.sweep_slant` in a full
    /// shelf (`planner.slant_coverage`), else 0.
    pub slant: f64,
}

/// One push action: a radius, a direction, the cluster's rectangle and the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Action {
    pub radius: f64,
    pub direction: Direction,
    /// The closest cluster's rectangle in Π's local frame.
    pub rectangle: Rect,
    /// Ids of the obstacles in that cluster.
    pub cluster: Vec<u32>,
    /// The tip's start, then the end of each straight segment, base frame (a sweep has
    /// three segments, a straight-line push one).
    pub waypoints: Vec<Vec2>,
    /// The pusher's heading (rad): Π's direction, or for the arm a smaller turn where Π's
    /// would run its forearm into a side wall (`sweep::sweep`).
    pub yaw: f64,
}

/// Looks at a state: `poses` of every object, the pusher's home `tip`.
pub fn view(scene: &Scene, poses: &[(Vec2, f64)], tip: Vec2, config: &Config) -> View {
    view_with(scene, poses, tip, config, &[])
}

/// [`view`], with the obstacles of ids `in_the_way` counted in Π wherever they stand:
/// what the arm's grasp found in its way, outside Π (the arm is wider than Π behind the
/// hand).
pub fn view_with(scene: &Scene, poses: &[(Vec2, f64)], tip: Vec2, config: &Config, in_the_way: &[u32]) -> View {
    let p = &config.planner;
    let full = scene.coverage() >= p.slant_coverage;
    let side = side_margin(scene, config);
    let region = PathRegion::with_margin(poses[0].0, tip, &scene.shelf, config, side, p.robust_margin_end);
    let rule = p.path_membership;
    let in_region: Vec<usize> = scene
        .obstacles
        .iter()
        .enumerate()
        .filter(|&(i, o)| in_the_way.contains(&o.id) || region.holds(&footprint_at(o, poses[i + 1]), rule))
        .map(|(i, _)| i)
        .collect();
    let points: Vec<Vec2> = in_region.iter().map(|&i| region.to_local(poses[i + 1].0)).collect();
    let persistence = Persistence::of(&points);
    let radii_nu = persistent_radii(&persistence.deaths(), config.planner.persistence_nu);
    let radii = gripper_radii(&radii_nu, config.planner.gripper_width_h, config.planner.path_width);
    let tip_local = region.to_local(tip);
    let target = (poses[0].0, scene.target.shape.reach());
    let slant = if full { p.sweep_slant } else { 0.0 };
    View { region, in_region, points, persistence, radii_nu, radii, tip_local, target, slant }
}

/// How far planning widens Π's sides in `scene` (m): `planner.robust_margin`, or in a full
/// shelf (`planner.slant_coverage`) the smaller `planner.full_shelf_margin`, since a full
/// shelf has no room beside Π to clear a band as wide as perception's error.
pub fn side_margin(scene: &Scene, config: &Config) -> f64 {
    let p = &config.planner;
    if scene.coverage() >= p.slant_coverage {
        p.full_shelf_margin.min(p.robust_margin)
    } else {
        p.robust_margin
    }
}

impl View {
    /// The position in `in_region` of the obstacle nearest the pusher's tip (ties: the
    /// first); 0 when Π is empty.
    pub fn closest_to_tip(&self) -> usize {
        let d = |k: usize| crate::persistence::distance(self.points[k], self.tip_local);
        (0..self.points.len()).fold(0, |best, k| if d(k) < d(best) { k } else { best })
    }

    /// The smallest radius of R_ν,h (infinite when there is none).
    pub fn smallest_radius(&self) -> f64 {
        self.radii.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Clusters of Π's obstacles at radius r.
    pub fn cluster_count(&self, r: f64) -> usize {
        cluster::clusters(&self.persistence, r).len()
    }

    /// The actions R(X) × {up, down} (and the closest obstacle alone, with
    /// `planner.single_obstacle_actions`), without duplicates (two radii can pick the same
    /// cluster, hence the same sweep), in order of radius then direction, the single
    /// obstacle last.
    pub fn actions(&self, scene: &Scene, tip: Vec2, config: &Config) -> Vec<Action> {
        let mut actions = Vec::new();
        for &r in &self.radii {
            self.push_sweeps(&mut actions, r, scene, tip, config);
        }
        if config.planner.single_obstacle_actions {
            self.push_sweeps(&mut actions, 0.0, scene, tip, config);
        }
        actions
    }

    /// The closest obstacle's own sweeps (the cluster at radius 0) that are not among
    /// `offered`: what `planner.single_obstacle_fallback` adds where no cluster sweep is
    /// steady. With `planner.partial_clusters`, the clusters between follow: the closest
    /// cluster at each death radius below R_ν,h's smallest, growing from that obstacle
    /// one merge at a time.
    pub fn fallback_actions(&self, offered: &[Action], scene: &Scene, tip: Vec2, config: &Config) -> Vec<Action> {
        let mut actions = offered.to_vec();
        self.push_sweeps(&mut actions, 0.0, scene, tip, config);
        if config.planner.partial_clusters {
            let smallest = self.smallest_radius();
            for death in self.persistence.deaths().into_iter().filter(|&d| d < smallest) {
                self.push_sweeps(&mut actions, death, scene, tip, config);
            }
        }
        actions.split_off(offered.len())
    }

    /// Adds the up and down sweeps of the cluster closest to the tip at radius `r`, unless
    /// `actions` already holds the same sweep.
    fn push_sweeps(&self, actions: &mut Vec<Action>, r: f64, scene: &Scene, tip: Vec2, config: &Config) {
        if self.in_region.is_empty() {
            return;
        }
        let clusters = cluster::clusters(&self.persistence, r);
        let k = cluster::closest(&clusters, &self.points, self.tip_local);
        let rect = cluster::rectangle(&clusters[k], &self.points);
        let ids: Vec<u32> = clusters[k].iter().map(|&j| scene.obstacles[self.in_region[j]].id).collect();
        for direction in Direction::BOTH {
            let of = SweepOf { region: &self.region, rect, direction, tip, target: self.target, slant: self.slant };
            let Some(swept) = sweep(&of, &scene.shelf, config) else { continue };
            if actions.iter().any(|a| a.waypoints[..] == swept.waypoints[..]) {
                continue;
            }
            actions.push(Action {
                radius: r,
                direction,
                rectangle: rect,
                cluster: ids.clone(),
                waypoints: swept.waypoints,
                yaw: swept.yaw,
            });
        }
    }
}

/// Obstacles in the true Π (no robust margin): how success is judged.
pub fn in_true_region(scene: &Scene, poses: &[(Vec2, f64)], config: &Config) -> usize {
    let region = PathRegion::exact(poses[0].0, scene.pusher.tip, &scene.shelf, config);
    let rule = config.planner.path_membership;
    scene.obstacles.iter().zip(&poses[1..]).filter(|&(o, &pose)| region.holds(&footprint_at(o, pose), rule)).count()
}

/// How far the obstacles stand clear of the true Π (no robust margin): the smallest gap
/// between an obstacle's footprint and Π (negative: one is in it). The slack a plan
/// leaves against objects that are not quite where it thought.
pub fn true_clearance(scene: &Scene, poses: &[(Vec2, f64)], config: &Config) -> f64 {
    let region = PathRegion::exact(poses[0].0, scene.pusher.tip, &scene.shelf, config).footprint();
    scene
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| region.distance(&footprint_at(o, poses[i + 1])))
        .fold(f64::INFINITY, f64::min)
}

/// The paper's reward of an action from the state seen in `before` to the one in `after`:
/// (b, m, rwd) with b the obstacles that left Π, m = max(#clusters(after) − #clusters(before),
/// 0) at the action's radius, each counted on its own state's obstacles, and
/// rwd = b + t·m, t = 1 iff b > 0.
pub fn reward(before: &View, after: &View, radius: f64) -> (i64, i64, f64) {
    let removed = before.in_region.len() as i64 - after.in_region.len() as i64;
    let created = (after.cluster_count(radius) as i64 - before.cluster_count(radius) as i64).max(0);
    let t = if removed > 0 { 1.0 } else { 0.0 };
    (removed, created, removed as f64 + t * created as f64)
}

/// Whether the stick, its tip at `tip` heading `yaw`, stands clear (by `gap`) of every
/// object at `poses` and of the walls.
pub fn stick_clear(scene: &Scene, poses: &[(Vec2, f64)], tip: Vec2, yaw: f64, gap: f64, config: &Config) -> bool {
    let stick = world::scene::stick_footprints(&config.pusher, tip, yaw);
    let walls = scene.shelf.walls.iter().map(world::scene::Wall::footprint);
    let objects = scene.objects().zip(poses).map(|(o, &pose)| footprint_at(o, pose));
    walls.chain(objects).all(|f| stick.iter().all(|part| part.distance(&f) >= gap))
}
