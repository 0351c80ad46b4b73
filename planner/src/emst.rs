//! Euclidean minimum spanning trees of large planar point sets: Borůvka's algorithm with
//! nearest-foreign-neighbour queries in a k-d tree.
//!
//! Each round finds, for every component, its shortest edge to another component, and
//! adds them all; the number of components at least halves per round, so there are at
//! most log₂ N rounds of N tree queries each. A query skips subtrees that lie wholly in
//! the asking point's own component or farther than the component's best edge so far.
//! Edges are ordered by (length, smaller index, larger index), a strict total order, so
//! ties cannot close a cycle and the tree equals Kruskal's on the same order.

use crate::persistence::{distance, Edge, UnionFind};
use world::footprint::Vec2;

const LEAF: usize = 8;
const NONE: usize = usize::MAX;

struct Node {
    lo: Vec2,
    hi: Vec2,
    start: usize,
    end: usize,
    /// Children, or NONE for a leaf.
    left: usize,
    right: usize,
}

struct KdTree<'a> {
    points: &'a [Vec2],
    order: Vec<usize>,
    nodes: Vec<Node>,
}

impl<'a> KdTree<'a> {
    fn new(points: &'a [Vec2]) -> KdTree<'a> {
        let mut tree = KdTree {
            points,
            order: (0..points.len()).collect(),
            nodes: Vec::with_capacity(2 * points.len() / LEAF + 1),
        };
        tree.build(0, points.len());
        tree
    }

    fn build(&mut self, start: usize, end: usize) -> usize {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &i in &self.order[start..end] {
            let p = self.points[i];
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let id = self.nodes.len();
        self.nodes.push(Node { lo, hi, start, end, left: NONE, right: NONE });
        if end - start > LEAF {
            let axis = if hi[0] - lo[0] >= hi[1] - lo[1] { 0 } else { 1 };
            let mid = (start + end) / 2;
            let points = self.points;
            self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                points[a][axis].total_cmp(&points[b][axis]).then(a.cmp(&b))
            });
            let left = self.build(start, mid);
            let right = self.build(mid, end);
            self.nodes[id].left = left;
            self.nodes[id].right = right;
        }
        id
    }
}

fn box_distance(p: Vec2, lo: Vec2, hi: Vec2) -> f64 {
    let dx = (lo[0] - p[0]).max(0.0).max(p[0] - hi[0]);
    let dy = (lo[1] - p[1]).max(0.0).max(p[1] - hi[1]);
    (dx * dx + dy * dy).sqrt()
}

/// (length, smaller index, larger index): the strict order edges are compared in.
fn key(e: &Edge) -> (f64, usize, usize) {
    (e.length, e.a.min(e.b), e.a.max(e.b))
}

fn better(e: &Edge, than: &Edge) -> bool {
    let (a, b) = (key(e), key(than));
    a.0 < b.0 || (a.0 == b.0 && (a.1, a.2) < (b.1, b.2))
}

/// The minimum spanning tree's edges (unsorted).
pub fn boruvka(points: &[Vec2]) -> Vec<Edge> {
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    let tree = KdTree::new(points);
    let mut uf = UnionFind::new(n);
    let mut component = vec![0usize; n];
    // The component every point of a node belongs to, or NONE when mixed.
    let mut node_component = vec![NONE; tree.nodes.len()];
    let unset = Edge { a: NONE, b: NONE, length: f64::INFINITY };
    let mut best = vec![unset; n];
    let mut edges = Vec::with_capacity(n - 1);
    let mut stack = Vec::with_capacity(64);

    while edges.len() < n - 1 {
        for (i, c) in component.iter_mut().enumerate() {
            *c = uf.find(i);
        }
        // Nodes are stored parent before children: fill bottom-up by walking backwards.
        for id in (0..tree.nodes.len()).rev() {
            let node = &tree.nodes[id];
            node_component[id] = if node.left == NONE {
                let first = component[tree.order[node.start]];
                if tree.order[node.start..node.end].iter().all(|&i| component[i] == first) {
                    first
                } else {
                    NONE
                }
            } else if node_component[node.left] == node_component[node.right] {
                node_component[node.left]
            } else {
                NONE
            };
        }
        best.iter_mut().for_each(|b| *b = unset);
        for i in 0..n {
            let c = component[i];
            let p = points[i];
            stack.clear();
            stack.push(0usize);
            while let Some(id) = stack.pop() {
                let node = &tree.nodes[id];
                if node_component[id] == c || box_distance(p, node.lo, node.hi) > best[c].length {
                    continue;
                }
                if node.left == NONE {
                    for &j in &tree.order[node.start..node.end] {
                        if component[j] != c {
                            let e = Edge { a: i, b: j, length: distance(p, points[j]) };
                            if better(&e, &best[c]) {
                                best[c] = e;
                            }
                        }
                    }
                } else {
                    // Visit the nearer child first (pushed last) to tighten the bound early.
                    let (l, r) = (&tree.nodes[node.left], &tree.nodes[node.right]);
                    if box_distance(p, l.lo, l.hi) <= box_distance(p, r.lo, r.hi) {
                        stack.push(node.right);
                        stack.push(node.left);
                    } else {
                        stack.push(node.left);
                        stack.push(node.right);
                    }
                }
            }
        }
        for e in &best {
            if e.a != NONE && uf.union(e.a, e.b) {
                edges.push(*e);
            }
        }
    }
    edges
}
