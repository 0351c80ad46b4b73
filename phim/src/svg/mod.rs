//! Pictures as SVG: top views of scenes, pushes and plans ([`TopView`]), and persistence
//! diagrams ([`diagram`]).
//!
//! In a top view the robot stands at the bottom of the picture looking up into the shelf:
//! +x (into the shelf) points up the page, +y (the robot's left) to the left.

pub mod chart;
pub mod diagram;
pub mod frame;
pub mod lines;

use world::config::PusherConfig;
use world::footprint::{rect_corners, Footprint, Vec2};
use world::physics::ObjectPose;
use world::scene::{stick_footprints, Object};
use world::Scene;

const PX_PER_M: f64 = 1000.0;
const MARGIN: f64 = 0.03;
pub const TARGET: &str = "#d62728";
pub const OBSTACLE: &str = "#1f77b4";
/// Colours of successive actions.
pub const ACTIONS: [&str; 6] = ["#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// A top view being drawn.
pub struct TopView {
    x_max: f64,
    y_max: f64,
    width: f64,
    height: f64,
    pub(crate) body: String,
}

impl TopView {
    /// A view of the scene's shelf, the table and the walls, with `front` metres of room
    /// in front of the shelf (for the stick).
    pub fn new(scene: &Scene, front: f64) -> TopView {
        let s = &scene.shelf;
        let (x_min, x_max) = (s.table_x[0].min(scene.pusher.tip[0]) - front, s.table_x[1] + MARGIN);
        let (y_min, y_max) = (s.table_y[0] - MARGIN, s.table_y[1] + MARGIN);
        let mut v = TopView {
            x_max,
            y_max,
            width: (y_max - y_min) * PX_PER_M,
            height: (x_max - x_min) * PX_PER_M,
            body: String::new(),
        };
        let table = [
            [s.table_x[0], s.table_y[0]],
            [s.table_x[1], s.table_y[0]],
            [s.table_x[1], s.table_y[1]],
            [s.table_x[0], s.table_y[1]],
        ];
        v.body += &format!("<polygon points=\"{}\" fill=\"#f3efe6\" stroke=\"#b8ad94\"/>\n", v.polygon(&table));
        for wall in &s.walls {
            v.shape(&wall.footprint(), "fill=\"#8c8c8c\"");
        }
        v
    }

    /// Page coordinates of a point in the base frame.
    pub fn page(&self, p: Vec2) -> (f64, f64) {
        ((self.y_max - p[1]) * PX_PER_M, (self.x_max - p[0]) * PX_PER_M)
    }

    fn polygon(&self, points: &[Vec2]) -> String {
        points.iter().map(|&p| self.page(p)).map(|(u, v)| format!("{u:.1},{v:.1}")).collect::<Vec<_>>().join(" ")
    }

    /// Any footprint, with SVG style attributes.
    pub fn shape(&mut self, f: &Footprint, style: &str) {
        self.body += &match *f {
            Footprint::Circle { center, radius } => {
                let (u, v) = self.page(center);
                format!("<circle cx=\"{u:.1}\" cy=\"{v:.1}\" r=\"{:.1}\" {style}/>\n", radius * PX_PER_M)
            }
            Footprint::Rect { center, half, yaw } => {
                format!("<polygon points=\"{}\" {style}/>\n", self.polygon(&rect_corners(center, half, yaw)))
            }
        };
    }

    /// The objects: filled where they are (`poses`, or the scene's), or dashed outlines.
    pub fn objects(&mut self, scene: &Scene, poses: Option<&[ObjectPose]>, filled: bool) {
        for (i, o) in scene.objects().enumerate() {
            let o = match poses {
                Some(p) => Object { position: p[i].position, yaw: p[i].yaw, ..o.clone() },
                None => o.clone(),
            };
            let colour = if i == 0 { TARGET } else { OBSTACLE };
            let style = if filled {
                format!("fill=\"{colour}\" fill-opacity=\"0.75\" stroke=\"black\"")
            } else {
                format!("fill=\"none\" stroke=\"{colour}\" stroke-dasharray=\"4 3\"")
            };
            self.shape(&o.footprint(), &style);
            if filled {
                self.text(o.position, &o.id.to_string(), "white", "middle");
            }
        }
    }

    /// A path of the pusher's tip, with an arrow head.
    pub fn path(&mut self, points: &[Vec2], colour: &str) {
        if points.len() < 2 {
            return;
        }
        let id = format!("arrow{}", self.body.len());
        self.body += &format!(
            "<defs><marker id=\"{id}\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{colour}\"/></marker></defs>\n"
        );
        self.body += &format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"3\" marker-end=\"url(#{id})\"/>\n",
            self.polygon(points)
        );
    }

    /// A dot.
    pub fn dot(&mut self, p: Vec2, colour: &str) {
        let (u, v) = self.page(p);
        self.body += &format!("<circle cx=\"{u:.1}\" cy=\"{v:.1}\" r=\"5\" fill=\"{colour}\"/>\n");
    }

    /// The pusher stick's outline with its tip at `tip`.
    pub fn stick(&mut self, pusher: &PusherConfig, tip: Vec2, yaw: f64, colour: &str) {
        for part in stick_footprints(pusher, tip, yaw) {
            self.shape(&part, &format!("fill=\"{colour}\" fill-opacity=\"0.2\" stroke=\"{colour}\""));
        }
    }

    /// Text at a point; `anchor` is SVG's text-anchor.
    pub fn text(&mut self, p: Vec2, text: &str, colour: &str, anchor: &str) {
        let (u, v) = self.page(p);
        self.body += &format!(
            "<text x=\"{u:.1}\" y=\"{:.1}\" text-anchor=\"{anchor}\" fill=\"{colour}\">{text}</text>\n",
            v + 5.0
        );
    }

    /// The finished picture, with a caption under it (one line per entry).
    pub fn finish(self, caption: &[String]) -> String {
        let w = self.width;
        let h = self.height + 12.0 + 20.0 * caption.len() as f64;
        let mut out = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        );
        out += &self.body;
        for (k, line) in caption.iter().enumerate() {
            out += &format!(
                "<text x=\"10\" y=\"{:.0}\">{}</text>\n",
                self.height + 8.0 + 20.0 * (k + 1) as f64,
                escape(line)
            );
        }
        out += "</svg>\n";
        out
    }
}

/// Text made safe for SVG.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// A scene, or a push: the tip's path from the scene's start, and the objects after it.
pub fn push_picture(scene: &Scene, pusher: &PusherConfig, path: &[Vec2], after: Option<&[ObjectPose]>) -> String {
    let mut v = TopView::new(scene, 0.2);
    let mut tip_path = vec![scene.pusher.tip];
    tip_path.extend_from_slice(path);
    match after {
        Some(poses) => {
            v.objects(scene, None, false);
            v.objects(scene, Some(poses), true);
        }
        None => v.objects(scene, None, true),
    }
    v.path(&tip_path, ACTIONS[0]);
    v.stick(pusher, *tip_path.last().unwrap_or(&scene.pusher.tip), scene.pusher.yaw, ACTIONS[0]);
    v.dot(scene.pusher.tip, ACTIONS[0]);
    let legend = match after {
        Some(_) => "red: target, blue: obstacles; dashed: before, filled: after; green: the tip's path and the stick at its end",
        None => "red: target, blue: obstacles; green: the pusher stick at its start",
    };
    v.finish(&[format!("{} — {legend}", scene.name)])
}

/// A plan: Π, the objects at the start (filled) and at the end (dashed), and each
/// action's cluster rectangle and sweep, numbered in order.
pub fn plan_picture(scene: &Scene, config: &world::Config, plan: &planner::plan::Plan) -> String {
    let mut v = TopView::new(scene, 0.05);
    // The true Π filled, and the widened Π the planner works on outlined.
    let poses = planner::actions::scene_poses(scene);
    let truth = world::path_region::PathRegion::exact(poses[0].0, scene.pusher.tip, &scene.shelf, config);
    // The band the plan was made on: its first action's, or for none the config's.
    let widened = match plan.actions.first() {
        Some(a) => a.region.clone(),
        None => planner::actions::view(scene, &poses, scene.pusher.tip, config).region,
    };
    v.shape(&truth.footprint(), "fill=\"#ffd92f\" fill-opacity=\"0.35\" stroke=\"none\"");
    v.shape(&widened.footprint(), "fill=\"none\" stroke=\"#c9a100\" stroke-dasharray=\"6 3\"");
    v.objects(scene, None, true);
    if let Some(last) = plan.actions.last() {
        v.objects(scene, Some(&last.objects), false);
    }
    let mut caption = vec![
        format!(
            "{}: {} — {} action(s), {}",
            scene.name,
            plan.method.to_uppercase(),
            plan.actions.len(),
            if plan.success { "clears Π" } else { "no plan found" }
        ),
        format!(
            "yellow: the path region Π at the start (dashed: widened by {:.1} cm for planning);",
            plan.robust_margin * 100.0
        ),
        "filled: the objects at the start; dashed circles: where they end;".to_string(),
        "dashed boxes: the cluster each action sweeps; arrows: the tip's path, numbered in order".to_string(),
    ];
    for (k, a) in plan.actions.iter().enumerate() {
        let colour = ACTIONS[k % ACTIONS.len()];
        // The cluster: its rectangle of centres R(X, r), grown by a can's radius so that
        // it encloses the cans themselves.
        let (r, grow) = (&a.action.rectangle, config.objects.radius);
        let rect = [
            [r.min[0] - grow, r.min[1] - grow],
            [r.max[0] + grow, r.min[1] - grow],
            [r.max[0] + grow, r.max[1] + grow],
            [r.min[0] - grow, r.max[1] + grow],
        ];
        let corners = rect.map(|q| a.region.to_world(q));
        let poly =
            corners.iter().map(|&p| v.page(p)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect::<Vec<_>>().join(" ");
        v.body += &format!("<polygon points=\"{poly}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" stroke-dasharray=\"3 3\"/>\n");
        v.path(&a.action.waypoints, colour);
        v.dot(a.action.waypoints[0], colour);
        // The action's number on the middle of its last segment (the sweep across Π).
        let w = &a.action.waypoints;
        let (w2, w3) = (w[w.len().saturating_sub(2)], w[w.len() - 1]);
        let (u, y) = v.page([(w2[0] + w3[0]) / 2.0, (w2[1] + w3[1]) / 2.0]);
        v.body += &format!(
            "<circle cx=\"{u:.1}\" cy=\"{y:.1}\" r=\"11\" fill=\"{colour}\" stroke=\"white\" stroke-width=\"2\"/><text x=\"{u:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"white\" font-weight=\"bold\">{}</text>\n",
            y + 5.0,
            k + 1
        );
        caption.push(format!("{}: {}", k + 1, a.summary()));
    }
    v.finish(&caption)
}
