//! The obstacles in Π clustered at a radius: the components of H0 at r, the one closest
//! to the gripper, and its circumscribed rectangle.

use crate::persistence::{distance, Persistence};
use world::footprint::Vec2;

/// Thresholds are compared as r + EPS, so the pair merging exactly at a death radius r is
/// joined at r (deaths are computed distances and compare equal to themselves, but a
/// radius that went through JSON or arithmetic may not).
pub const EPS: f64 = 1e-9;

/// A rectangle [min, max] in the path region's local frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Rect {
    pub min: Vec2,
    pub max: Vec2,
}

/// The clusters of `points` at radius r: each a list of indices into `points`.
pub fn clusters(persistence: &Persistence, r: f64) -> Vec<Vec<usize>> {
    persistence.components(r + EPS)
}

/// The index of the cluster with the point nearest `tip` (ties: the earlier cluster).
pub fn closest(clusters: &[Vec<usize>], points: &[Vec2], tip: Vec2) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (k, c) in clusters.iter().enumerate() {
        let d = c.iter().map(|&i| distance(points[i], tip)).fold(f64::INFINITY, f64::min);
        if d < best.0 {
            best = (d, k);
        }
    }
    best.1
}

/// The rectangle circumscribing a cluster's centres.
pub fn rectangle(cluster: &[usize], points: &[Vec2]) -> Rect {
    let mut r = Rect { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] };
    for &i in cluster {
        let [x, y] = points[i];
        r.min = [r.min[0].min(x), r.min[1].min(y)];
        r.max = [r.max[0].max(x), r.max[1].max(y)];
    }
    r
}
