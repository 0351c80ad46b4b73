//! A top view of a scene as SVG: the shelf, the objects, a pusher path, and where the
//! objects ended up after a push.
//!
//! The robot stands at the bottom of the picture looking up into the shelf: +x (into the
//! shelf) points up the page, +y (the robot's left) to the left.

use world::footprint::{rect_corners, Footprint, Vec2};
use world::physics::ObjectPose;
use world::config::PusherConfig;
use world::scene::stick_footprints;
use world::Scene;

const PX_PER_M: f64 = 1000.0;
const MARGIN: f64 = 0.03;

struct View {
    x_max: f64,
    y_max: f64,
}

impl View {
    /// Page coordinates of a point in the base frame.
    fn page(&self, p: Vec2) -> (f64, f64) {
        ((self.y_max - p[1]) * PX_PER_M, (self.x_max - p[0]) * PX_PER_M)
    }

    fn polygon(&self, points: &[Vec2]) -> String {
        points.iter().map(|&p| self.page(p)).map(|(u, v)| format!("{u:.1},{v:.1}")).collect::<Vec<_>>().join(" ")
    }

    fn footprint(&self, f: &Footprint, style: &str) -> String {
        match *f {
            Footprint::Circle { center, radius } => {
                let (u, v) = self.page(center);
                format!("<circle cx=\"{u:.1}\" cy=\"{v:.1}\" r=\"{:.1}\" {style}/>\n", radius * PX_PER_M)
            }
            Footprint::Rect { center, half, yaw } => {
                format!("<polygon points=\"{}\" {style}/>\n", self.polygon(&rect_corners(center, half, yaw)))
            }
        }
    }
}

/// The stick's outline seen from above, its tip at `tip`.
fn stick(view: &View, pusher: &PusherConfig, tip: Vec2, yaw: f64) -> String {
    stick_footprints(pusher, tip, yaw)
        .iter()
        .map(|part| view.footprint(part, "fill=\"#2ca02c\" fill-opacity=\"0.25\" stroke=\"#2ca02c\""))
        .collect()
}

/// The scene, with an optional pusher path (tip positions) and the objects' poses after.
pub fn render(scene: &Scene, pusher: &PusherConfig, path: &[Vec2], after: Option<&[ObjectPose]>) -> String {
    let s = &scene.shelf;
    let (x_min, x_max) = (s.table_x[0].min(scene.pusher.tip[0]) - 0.2, s.table_x[1] + MARGIN);
    let (y_min, y_max) = (s.table_y[0] - MARGIN, s.table_y[1] + MARGIN);
    let view = View { x_max, y_max };
    let (w, h) = ((y_max - y_min) * PX_PER_M, (x_max - x_min) * PX_PER_M);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{:.0}\" viewBox=\"0 0 {w:.0} {:.0}\" font-family=\"sans-serif\" font-size=\"14\">\n",
        h + 40.0,
        h + 40.0
    );
    out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    let table = [[s.table_x[0], s.table_y[0]], [s.table_x[1], s.table_y[0]], [s.table_x[1], s.table_y[1]], [s.table_x[0], s.table_y[1]]];
    out += &format!("<polygon points=\"{}\" fill=\"#f3efe6\" stroke=\"#b8ad94\"/>\n", view.polygon(&table));
    for wall in &s.walls {
        let f = Footprint::Rect { center: [wall.center[0], wall.center[1]], half: [wall.size[0] / 2.0, wall.size[1] / 2.0], yaw: 0.0 };
        out += &view.footprint(&f, "fill=\"#8c8c8c\"");
    }
    let colour = |i: usize| if i == 0 { "#d62728" } else { "#1f77b4" };
    for (i, o) in scene.objects().enumerate() {
        let style = match after {
            Some(_) => format!("fill=\"none\" stroke=\"{}\" stroke-dasharray=\"4 3\"", colour(i)),
            None => format!("fill=\"{}\" fill-opacity=\"0.75\" stroke=\"black\"", colour(i)),
        };
        out += &view.footprint(&o.footprint(), &style);
    }
    if let Some(poses) = after {
        for (i, (o, p)) in scene.objects().zip(poses).enumerate() {
            let moved = world::scene::Object { position: p.position, yaw: p.yaw, ..o.clone() };
            let style = format!("fill=\"{}\" fill-opacity=\"0.75\" stroke=\"black\"", colour(i));
            out += &view.footprint(&moved.footprint(), &style);
            let (u, v) = view.page(p.position);
            out += &format!("<text x=\"{u:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"white\">{}</text>\n", v + 5.0, o.id);
        }
    } else {
        for o in scene.objects() {
            let (u, v) = view.page(o.position);
            out += &format!("<text x=\"{u:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"white\">{}</text>\n", v + 5.0, o.id);
        }
    }
    let mut tip_path = vec![scene.pusher.tip];
    tip_path.extend_from_slice(path);
    if tip_path.len() > 1 {
        out += &format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#2ca02c\" stroke-width=\"3\" marker-end=\"url(#arrow)\"/>\n",
            view.polygon(&tip_path)
        );
        out = out.replacen(
            "<rect width",
            "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#2ca02c\"/></marker></defs>\n<rect width",
            1,
        );
    }
    out += &stick(&view, pusher, *tip_path.last().unwrap_or(&scene.pusher.tip), scene.pusher.yaw);
    let (u, v) = view.page(scene.pusher.tip);
    out += &format!("<circle cx=\"{u:.1}\" cy=\"{v:.1}\" r=\"5\" fill=\"#2ca02c\"/>\n");
    let legend = match after {
        Some(_) => "red: target, blue: obstacles; dashed: before, filled: after; green: pusher tip path and the stick at its end",
        None => "red: target, blue: obstacles; green: the pusher stick at its start",
    };
    out += &format!("<text x=\"10\" y=\"{:.0}\">{} — {legend}</text>\n", h + 28.0, scene.name);
    out += "</svg>\n";
    out
}
