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
//!    the target;
//! 3. across Π to its far edge (and `planner.sweep_overshoot` beyond), pushing the
//!    cluster out.
//!
//! "Up" sweeps toward +y, "down" toward −y. The waypoints are then held inside the shelf:
//! the stick keeps `wall_clearance` from the side walls with its widest part that reaches
//! into the shelf at the sweep's depth (the 6 cm back cylinder, once the tip is 18 cm
//! deep), and the sweep stops one obstacle diameter short of the wall it sweeps toward,
//! so a can is not crushed into it, and within the arm's reach (`planner.reach_x`).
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
    if depth > 0.158 {
        0.06
    } else if depth > 0.08 {
        0.045
    } else {
        0.012
    }
}

/// Half the width of the pusher's widest part inside the shelf at tip depth `tip_x`.
pub fn pusher_half_width_inside(config: &Config, tip_x: f64, front_x: f64) -> f64 {
    match config.pusher.model {
        world::config::PusherModel::Stick => stick_half_width_inside(&config.pusher, tip_x, front_x),
        world::config::PusherModel::Arm => arm_half_width_inside(tip_x, front_x),
    }
}

/// The arm behind the tool, at push height: the forearm's half width with its bend, and
/// how far in front of the shelf's front its parts still reach a side wall's front end (m).
const ARM_TRAIL_HALF_WIDTH: f64 = 0.07;
const ARM_TRAIL_FRONT: f64 = 0.06;
/// The headings tried for an arm sweep, as fractions of Π's turn: Π's own first.
const YAW_FRACTIONS: [f64; 5] = [1.0, 0.75, 0.5, 0.25, 0.0];

/// The heading of the tool along a sweep: Π's direction where the arm allows it. A turned
/// Π (a target by a side wall) turns the arm's wrist and forearm too, and they trail
/// behind the tool toward the other wall: swept near that wall they run into its front
/// end (planning with them did: every sweep of such scenes moved a wall). So the arm
/// sweeps at the largest turn, from Π's toward straight in (0), at which the line behind
/// the tool at every waypoint stays clear of the side walls up to just in front of the
/// shelf; straight in, the sweep's own wall margins hold. The stick keeps Π's direction
/// (the paper's).
pub fn sweep_yaw(region: &PathRegion, waypoints: &[Vec2], shelf: &Shelf, config: &Config) -> f64 {
    if config.pusher.model == world::config::PusherModel::Stick || region.angle == 0.0 {
        return region.angle;
    }
    let front = shelf.interior_x[0] - ARM_TRAIL_FRONT;
    let [right, left] = shelf.interior_y;
    let margin = ARM_TRAIL_HALF_WIDTH + config.planner.wall_clearance;
    let clear = |yaw: f64| {
        let (cos, sin) = (yaw.cos(), yaw.sin());
        waypoints.iter().filter(|w| w[0] > front).all(|w| {
            // Where the line back from the tool crosses the plane just in front of the shelf.
            let back = (w[0] - front) / cos;
            let y = w[1] - back * sin;
            y <= left - margin && y >= right + margin
        })
    };
    YAW_FRACTIONS.iter().map(|f| f * region.angle).find(|&yaw| clear(yaw)).unwrap_or(0.0)
}

/// The shortest sweep across Π worth simulating (m).
const MIN_SWEEP: f64 = 0.01;

/// The tip's waypoints in the base frame: the start, then the ends of the segments (a
/// retreat out of the shelf first when the sideways move runs outside it).
pub type Waypoints = Vec<Vec2>;

/// The sweep of cluster rectangle `rect` in `direction`, from the tip at `tip` (base
/// frame), or None when the cluster is not ahead of the tip.
pub fn sweep(
    region: &PathRegion,
    rect: Rect,
    direction: Direction,
    tip: Vec2,
    shelf: &Shelf,
    config: &Config,
) -> Option<Waypoints> {
    let p = &config.planner;
    let r = config.objects.radius;
    let half = p.path_width / 2.0;
    let start = region.to_local(tip);
    let reach = if rect.max[0] - rect.min[0] < p.sweep_reach { rect.max[0] + r } else { rect.min[0] + p.sweep_reach };
    let reach = reach.min(region.x[1]);
    if reach - start[0] < 1e-3 {
        return None;
    }
    let (side, end) = match direction {
        Direction::Up => (rect.min[1].max(region.y[0]) - half, region.y[1] + p.sweep_overshoot),
        Direction::Down => (rect.max[1].min(region.y[1]) + half, region.y[0] - p.sweep_overshoot),
        Direction::Line => return None,
    };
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
    local.extend([[depth, side], [reach, side], [reach, end]]);
    let mut world: Vec<Vec2> = local.iter().map(|&q| region.to_world(q)).collect();
    let (last, before) = (world.len() - 1, world.len() - 2);

    // Keep the stick off the walls: its widest part inside the shelf at the sweep's depth,
    // plus the clearance. The sweep itself stops a can's diameter before the wall it
    // sweeps toward, so a can ahead of the finger is not crushed into it.
    let deepest = world.iter().map(|w| w[0]).fold(f64::NEG_INFINITY, f64::max);
    let margin = pusher_half_width_inside(config, deepest, shelf.interior_x[0]) + p.wall_clearance;
    let finger = config.pusher.finger_width / 2.0;
    let room = (2.0 * r + finger + p.wall_clearance).max(margin);
    let [right, left] = shelf.interior_y;
    if left - right <= 2.0 * room {
        return None;
    }
    for w in &mut world[1..] {
        w[1] = w[1].clamp(right + margin, left - margin);
        w[0] = w[0].min(shelf.interior_x[1] - finger - p.wall_clearance).min(p.reach_at(w[1]));
    }
    let toward_left = world[last][1] > world[before][1];
    world[last][1] = if toward_left { world[last][1].min(left - room) } else { world[last][1].max(right + room) };
    // The walls may leave no room for the sweep (or turn it around): no action then.
    let across = region.to_local(world[last])[1] - region.to_local(world[before])[1];
    let wanted = if direction == Direction::Up { across } else { -across };
    if wanted < MIN_SWEEP {
        return None;
    }
    Some(world)
}
