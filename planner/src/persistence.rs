//! 0-dimensional persistent homology of planar point sets.
//!
//! In the Vietoris–Rips filtration of a point set every point is born at 0 and two
//! components merge when the distance between them reaches the length of the shortest
//! edge joining them, the convention of ripser's H0 (a "radius" here is a pairwise centre
//! distance, not half of one). The finite deaths are therefore exactly the edge lengths of
//! a minimum spanning tree, and the components at a threshold r are those of the MST's
//! edges of length ≤ r. One component never dies (death ∞).
//!
//! Small sets use Prim's algorithm on the complete graph (O(N²), no allocation beyond
//! O(N)); large sets use Borůvka's algorithm with nearest-foreign-neighbour queries in a
//! k-d tree ([`crate::emst`]), O(N log² N).

use crate::emst;
use world::footprint::Vec2;

/// Above this many points the k-d tree MST beats Prim's O(N²).
const PRIM_MAX: usize = 1500;

/// An edge of the minimum spanning tree: the two point indices and their distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    pub a: usize,
    pub b: usize,
    pub length: f64,
}

/// The H0 persistence of a point set.
#[derive(Clone, Debug, PartialEq)]
pub struct Persistence {
    /// The MST's edges, sorted by length (ties by point indices): edge k kills the
    /// (k+1)-th component to merge.
    pub edges: Vec<Edge>,
    pub points: usize,
}

/// Euclidean distance, computed one way everywhere so equal pairs give equal bits.
#[inline]
pub fn distance(p: Vec2, q: Vec2) -> f64 {
    let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
    (dx * dx + dy * dy).sqrt()
}

impl Persistence {
    /// The persistence of `points` (any count, duplicates allowed).
    pub fn of(points: &[Vec2]) -> Persistence {
        let mut edges = if points.len() <= PRIM_MAX { prim(points) } else { emst::boruvka(points) };
        edges.sort_by(|e, f| {
            e.length.total_cmp(&f.length).then((e.a.min(e.b), e.a.max(e.b)).cmp(&(f.a.min(f.b), f.a.max(f.b))))
        });
        Persistence { edges, points: points.len() }
    }

    /// The finite deaths in increasing order (births are all 0).
    pub fn deaths(&self) -> Vec<f64> {
        self.edges.iter().map(|e| e.length).collect()
    }

    /// The diagram as (birth, death) pairs, the infinite one last (None), empty for no points.
    pub fn pairs(&self) -> Vec<(f64, Option<f64>)> {
        let mut pairs: Vec<(f64, Option<f64>)> = self.edges.iter().map(|e| (0.0, Some(e.length))).collect();
        if self.points > 0 {
            pairs.push((0.0, None));
        }
        pairs
    }

    /// The components at threshold `r`: points joined by chains of distances ≤ r. Each
    /// component lists its points in increasing order; components are ordered by their
    /// smallest point.
    pub fn components(&self, r: f64) -> Vec<Vec<usize>> {
        let mut uf = UnionFind::new(self.points);
        for e in self.edges.iter().take_while(|e| e.length <= r) {
            uf.union(e.a, e.b);
        }
        uf.groups()
    }
}

/// Prim's algorithm on the complete graph: O(N²) time, O(N) memory.
fn prim(points: &[Vec2]) -> Vec<Edge> {
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    let mut in_tree = vec![false; n];
    let mut best = vec![f64::INFINITY; n];
    let mut from = vec![0usize; n];
    let mut edges = Vec::with_capacity(n - 1);
    let mut current = 0;
    in_tree[0] = true;
    for _ in 1..n {
        let mut next = usize::MAX;
        let mut next_d = f64::INFINITY;
        for j in 0..n {
            if in_tree[j] {
                continue;
            }
            let d = distance(points[current], points[j]);
            if d < best[j] {
                best[j] = d;
                from[j] = current;
            }
            // (The first candidate is taken whatever its distance, so a NaN cannot leave
            // `next` unset.)
            if next == usize::MAX || best[j] < next_d || (best[j] == next_d && j < next) {
                next_d = best[j];
                next = j;
            }
        }
        in_tree[next] = true;
        edges.push(Edge { a: from[next], b: next, length: next_d });
        current = next;
    }
    edges
}

/// Union-find with path halving and union by size.
pub struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    pub fn new(n: usize) -> UnionFind {
        UnionFind { parent: (0..n).collect(), size: vec![1; n] }
    }

    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Joins the sets of a and b; false when they were already one.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
        true
    }

    /// The sets, each sorted, ordered by their smallest member.
    pub fn groups(&mut self) -> Vec<Vec<usize>> {
        let n = self.parent.len();
        let mut index_of_root = vec![usize::MAX; n];
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for i in 0..n {
            let root = self.find(i);
            if index_of_root[root] == usize::MAX {
                index_of_root[root] = groups.len();
                groups.push(Vec::new());
            }
            groups[index_of_root[root]].push(i);
        }
        groups
    }
}

/// The persistent radii of a diagram's finite deaths (sorted ascending): the deaths whose
/// next death comes more than `nu` later, plus the last finite death.
pub fn persistent_radii(deaths: &[f64], nu: f64) -> Vec<f64> {
    let mut radii: Vec<f64> = deaths.windows(2).filter(|w| w[1] - w[0] > nu).map(|w| w[0]).collect();
    if let Some(&last) = deaths.last() {
        radii.push(last);
    }
    radii
}

/// R_ν,h: the persistent radii the gripper fits between (greater than `h`), or the
/// fallback (the path region's width) when none is.
pub fn gripper_radii(radii_nu: &[f64], h: f64, fallback: f64) -> Vec<f64> {
    let radii: Vec<f64> = radii_nu.iter().copied().filter(|&r| r > h).collect();
    if radii.is_empty() {
        vec![fallback]
    } else {
        radii
    }
}
