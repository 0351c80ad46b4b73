//! The sweep that pushes a cluster out of Π: three straight segments of the pusher's tip.
//!
//! In Π's local frame (x toward the target, y across), for a cluster rectangle R and the
//! tip starting at (x₀, y₀):
//!
//! 1. sideways to beside R (just outside the shelf's front with `sideways_outside`, after
//!    backing out to it): to y = R's near side − w/2 (Π's near edge when R sticks out
//!    beyond it), w/2 being the path region's half width, so the finger passes clear of
//!    the cluster's cans on the way in;
//! 2. forward alongside R to its far edge: one obstacle radius past R's last centre, or
//!    `sweep_reach` past R's near edge for a long cluster, never beyond Π's end before
//!    the target, nor (`keep_off_target`) to within `wall_clearance` of its outline;
//! 3. across Π to its far edge (and `planner.sweep_overshoot` beyond), pushing the
//!    cluster out; in a full shelf (`planner.slant_coverage`) slanted deeper by
//!    `planner.sweep_slant` per metre across, never past Π's end, so that the rows of
//!    cans it drives give way into the shelf, not over its open front.
//!
//! "Up" sweeps toward +y, "down" toward −y. The waypoints are then held inside the shelf:
//! the stick keeps `wall_clearance` from the side walls with its widest part that reaches
//! into the shelf at the sweep's depth (the 6 cm back cylinder, once the tip is 18 cm
//! deep), and the sweep stops one obstacle diameter short of the wall it sweeps toward,
//! so a can is not crushed into it, and within the arm's reach (`planner.reach_x`).
//! The arm sweeps a turned Π at a turn its forearm allows ([`sweep`]).
//! These are the original's choices (scenes/paper/plans: with its settings S2's
//! first sweep comes out to 0.1 mm).

use crate::cluster::Rect;
use crate::path_region::PathRegion;
use serde::Serialize;
use world::config::Config;
use world::footprint::Vec2;
use world::scene::Shelf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Toward +y of the path region's frame.
    Up,
    /// Toward −y.
    Down,
    /// A straight-line push toward a goal (GRTC-H).
    Line,
}

impl Direction {
    pub const BOTH: [Direction; 2] = [Direction::Up, Direction::Down];
}

/// Half the width of the stick's widest part that is inside the shelf (beyond the front
/// edge) when the tip is at depth `tip_x`.
pub fn stick_half_width_inside(pusher: &world::config::PusherConfig, tip_x: f64, front_x: f64) -> f64 {
    let origin = tip_x - pusher.tip_offset;
    let parts = [
        (pusher.back_extent[1], pusher.back_radius),
        (pusher.middle_extent[1], pusher.middle_radius),
        (pusher.tip_offset, pusher.finger_width / 2.0),
    ];
    parts.iter().filter(|(far_end, _)| origin + far_end > front_x).map(|&(_, half)| half).fold(0.0, f64::max)
}

/// Half the width of the arm's widest part inside the shelf when the tool is at depth
/// `tip_x`: the fingers (8 cm long, 2.4 cm wide together), then the electric gripper's
/// body (to 15.8 cm behind the tip, 9 cm wide), then the wrist (12 cm across), as
/// `robot::body::ArmBody::baxter` has them.
pub fn arm_half_width_inside(tip_x: f64, front_x: f64) -> f64 {
    let depth = tip_x - front_x;
    ARM_PARTS.iter().filter(|(d, _)| depth > *d).map(|&(_, w)| w).fold(ARM_PARTS[0].1, f64::max)
}

/// The arm's parts from the tool back: (distance behind the tip where a part begins, its
/// half width), as [`arm_half_width_inside`] describes them.
const ARM_PARTS: [(f64, f64); 3] = [(0.0, 0.012), (0.08, 0.045), (0.158, 0.06)];

/// The shortest sweep across Π worth simulating (m).
const MIN_SWEEP: f64 = 0.01;

/// The tip's waypoints in the base frame: the start, then the ends of the segments (a
/// retreat out of the shelf first when the sideways move runs outside it).
pub type Waypoints = Vec<Vec2>;

/// A sweep: where the tip goes, and the pusher's heading (rad) along the way.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub waypoints: Waypoints,
    pub yaw: f64,
}

/// The arm behind the tool, at push height: the forearm's half width with its bend, and
/// how far in front of the shelf's front its parts still reach a side wall's front end (m).
const ARM_TRAIL_HALF_WIDTH: f64 = world::ahead::ARM_HALF_WIDTH;
const ARM_TRAIL_FRONT: f64 = 0.06;
/// The headings tried for an arm sweep, as fractions of Π's turn: Π's own first.
const YAW_FRACTIONS: [f64; 5] = [1.0, 0.75, 0.5, 0.25, 0.0];

/// The target's centre (base frame) and the radius of its outline: what a sweep keeps
/// off (`planner.keep_off_target`).
pub type Target = (Vec2, f64);

/// What a sweep is asked for: the cluster rectangle `rect` of Π `region` pushed out in
/// `direction`, from the tip at `tip` (base frame), keeping off `target`; the push across
/// slanted deeper by `slant` per metre across Π (`planner.sweep_slant`, in a full shelf;
/// 0 is the original's straight push).
#[derive(Clone, Copy, Debug)]
pub struct SweepOf<'a> {
    pub region: &'a PathRegion,
    pub rect: Rect,
    pub direction: Direction,
    pub tip: Vec2,
    pub target: Target,
    pub slant: f64,
}

/// The sweep `of` asks for, or None when the cluster is not ahead of the tip or the walls
/// leave no room.
///
/// The heading is Π's direction for the stick (the paper's). A turned Π (a target by a
/// side wall) turns the arm's wrist and forearm too, and they trail behind the tool
/// toward the other wall: swept near that wall at Π's turn they run into its front end
/// (planning with them did, on 16 of 19 first sweeps of generated near-wall scenes). So
/// the arm sweeps at the largest turn, from Π's toward straight in, at which the line back
/// from the tool at every waypoint stays clear of the side walls to just in front of the
/// shelf. Toward the wall it heads to, its wider parts trail away from that wall, so the
/// tip may come as close to it as the fingers allow: between a can and that wall.
pub fn sweep(of: &SweepOf, shelf: &Shelf, config: &Config) -> Option<Sweep> {
    let unclamped = unclamped(of, shelf, config)?;
    let (region, direction) = (of.region, of.direction);
    let arm = config.pusher.model == world::config::PusherModel::Arm;
    if !arm || region.angle == 0.0 {
        let waypoints = within_walls(region, unclamped, direction, region.angle, shelf, config)?;
        return Some(Sweep { waypoints, yaw: region.angle });
    }
    for yaw in YAW_FRACTIONS.map(|f| f * region.angle) {
        let Some(waypoints) = within_walls(region, unclamped.clone(), direction, yaw, shelf, config) else { continue };
        // Straight in, the arm trails straight back: the wall margins are its own.
        if yaw == 0.0 || trail_clear(&waypoints, yaw, shelf, config) {
            return Some(Sweep { waypoints, yaw });
        }
    }
    None
}

/// The three segments in the base frame, before the walls are heeded, the push across
/// slanted by `of.slant`.
fn unclamped(of: &SweepOf, shelf: &Shelf, config: &Config) -> Option<Waypoints> {
    let &SweepOf { region, rect, direction, tip, target, slant } = of;
    let p = &config.planner;
    let r = config.objects.radius;
    let half = p.path_width / 2.0;
    let start = region.to_local(tip);
    let reach = if rect.max[0] - rect.min[0] < p.sweep_reach { rect.max[0] + r } else { rect.min[0] + p.sweep_reach };
    let reach = reach.min(region.x[1]);
    let (side, end) = match direction {
        Direction::Up => (rect.min[1].max(region.y[0]) - half, region.y[1] + p.sweep_overshoot),
        Direction::Down => (rect.max[1].min(region.y[1]) + half, region.y[0] - p.sweep_overshoot),
        Direction::Line => return None,
    };
    let reach = if p.keep_off_target {
        off_target(reach, [side, end], region.to_local(target.0), target.1, config)
    } else {
        reach
    };
    if reach - start[0] < 1e-3 {
        return None;
    }
    // The sideways move at the tip's depth, or just outside the shelf's front.
    let depth = if p.sideways_outside {
        let outside = region.to_local([shelf.interior_x[0] - p.wall_clearance, tip[1]])[0];
        start[0].min(outside)
    } else {
        start[0]
    };
    let mut local = vec![start];
    if depth < start[0] {
        local.push([depth, start[1]]);
    }
    // Slanted, the push across ends deeper (never past Π's end): the rows of cans it
    // drives into the next give way into the shelf, not over its open front.
    let deeper = (reach + slant * (end - side).abs()).min(region.x[1].max(reach));
    local.extend([[depth, side], [reach, side], [deeper, end]]);
    Some(local.iter().map(|&q| region.to_world(q)).collect())
}

/// The sweep's depth `reach` held off the target (centre `t` in Π's frame, outline
/// radius `radius`): where the finger's way in beside the cluster or across Π (local y
/// from `span[0]` to `span[1]`) passes within the finger's half width of the target's
/// outline, its front stops `wall_clearance` short of that outline. A sweep that runs
/// beside the target, clear of its line, keeps its depth.
fn off_target(reach: f64, span: [f64; 2], t: Vec2, radius: f64, config: &Config) -> f64 {
    let clearance = config.planner.wall_clearance;
    let lateral = radius + config.pusher.finger_width / 2.0 + clearance;
    let (low, high) = (span[0].min(span[1]), span[0].max(span[1]));
    if high < t[1] - lateral || low > t[1] + lateral {
        reach
    } else {
        reach.min(t[0] - radius - clearance)
    }
}

/// The pusher's widest part inside the shelf, when its deepest point is at `deepest`
/// heading `yaw`, measured from the right wall and from the left (half widths, m). For
/// the arm heading toward a wall, a part `d` behind the tip stands `d·|sin yaw|` further
/// from that wall than the tip.
fn half_widths(config: &Config, deepest: f64, front_x: f64, yaw: f64) -> (f64, f64) {
    match config.pusher.model {
        world::config::PusherModel::Stick => {
            let w = stick_half_width_inside(&config.pusher, deepest, front_x);
            (w, w)
        }
        world::config::PusherModel::Arm => {
            let straight = arm_half_width_inside(deepest, front_x);
            let (sin, cos) = yaw.sin_cos();
            let toward = ARM_PARTS
                .iter()
                .filter(|(d, _)| deepest - d * cos > front_x)
                .map(|(d, w)| w - d * sin.abs())
                .fold(ARM_PARTS[0].1, f64::max);
            // Straight in (sin 0) both are the same.
            if sin >= 0.0 {
                (straight, toward)
            } else {
                (toward, straight)
            }
        }
    }
}

/// The waypoints held inside the shelf for the pusher heading `yaw` (see the module).
fn within_walls(
    region: &PathRegion,
    mut world: Waypoints,
    direction: Direction,
    yaw: f64,
    shelf: &Shelf,
    config: &Config,
) -> Option<Waypoints> {
    let p = &config.planner;
    let r = config.objects.radius;
    let (last, before) = (world.len() - 1, world.len() - 2);
    // Keep the pusher off the walls: its widest part inside the shelf at the sweep's
    // depth, plus the clearance. The sweep itself stops a can's diameter before the wall
    // it sweeps toward, so a can ahead of the finger is not crushed into it.
    let deepest = world.iter().map(|w| w[0]).fold(f64::NEG_INFINITY, f64::max);
    let (w_right, w_left) = half_widths(config, deepest, shelf.interior_x[0], yaw);
    let (m_right, m_left) = (w_right + p.wall_clearance, w_left + p.wall_clearance);
    let finger = config.pusher.finger_width / 2.0;
    let stop = 2.0 * r + finger + p.wall_clearance;
    let [right, left] = shelf.interior_y;
    if left - right <= stop.max(m_right) + stop.max(m_left) {
        return None;
    }
    for w in &mut world[1..] {
        w[1] = w[1].clamp(right + m_right, left - m_left);
        w[0] = w[0].min(shelf.interior_x[1] - finger - p.wall_clearance).min(p.reach_at(w[1]));
    }
    let toward_left = world[last][1] > world[before][1];
    world[last][1] = if toward_left {
        world[last][1].min(left - stop.max(m_left))
    } else {
        world[last][1].max(right + stop.max(m_right))
    };
    // The walls may leave no room for the sweep (or turn it around): no action then.
    let across = region.to_local(world[last])[1] - region.to_local(world[before])[1];
    let wanted = if direction == Direction::Up { across } else { -across };
    if wanted < MIN_SWEEP {
        return None;
    }
    Some(world)
}

/// Whether the arm heading `yaw`, its tool at each of `waypoints`, keeps the line behind
/// the tool clear of the side walls up to just in front of the shelf.
fn trail_clear(waypoints: &[Vec2], yaw: f64, shelf: &Shelf, config: &Config) -> bool {
    let front = shelf.interior_x[0] - ARM_TRAIL_FRONT;
    let [right, left] = shelf.interior_y;
    let margin = ARM_TRAIL_HALF_WIDTH + config.planner.wall_clearance;
    let (sin, cos) = yaw.sin_cos();
    waypoints.iter().filter(|w| w[0] > front).all(|w| {
        // Where the line back from the tool crosses the plane just in front of the shelf.
        let y = w[1] - (w[0] - front) / cos * sin;
        y <= left - margin && y >= right + margin
    })
}
