//! H0 persistence against a brute-force reference (every edge sorted, union-find), with
//! ties, duplicates and tiny sets; the persistent radii of S2.

use planner::persistence::{distance, gripper_radii, persistent_radii, Persistence, UnionFind};
use world::footprint::Vec2;
use world::rng::Rng;

/// All pairwise edges sorted, merged by union-find: the definition, O(N² log N).
fn reference_deaths(points: &[Vec2]) -> Vec<f64> {
    let mut edges = Vec::new();
    for i in 0..points.len() {
        for j in 0..i {
            edges.push((distance(points[i], points[j]), j, i));
        }
    }
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut uf = UnionFind::new(points.len());
    edges.into_iter().filter(|&(_, a, b)| uf.union(a, b)).map(|(d, _, _)| d).collect()
}

/// Components at r by the definition: every pair within r joined.
fn reference_components(points: &[Vec2], r: f64) -> Vec<Vec<usize>> {
    let mut uf = UnionFind::new(points.len());
    for i in 0..points.len() {
        for j in 0..i {
            if distance(points[i], points[j]) <= r {
                uf.union(i, j);
            }
        }
    }
    uf.groups()
}

fn random_points(rng: &mut Rng, n: usize, grid: Option<f64>) -> Vec<Vec2> {
    (0..n)
        .map(|_| {
            let p = [rng.range(0.0, 1.0), rng.range(0.0, 1.0)];
            // On a coarse grid many distances tie and points coincide.
            match grid {
                Some(g) => [(p[0] / g).floor() * g, (p[1] / g).floor() * g],
                None => p,
            }
        })
        .collect()
}

fn check(points: &[Vec2], what: &str) {
    let p = Persistence::of(points);
    let expected = reference_deaths(points);
    let got = p.deaths();
    assert_eq!(got.len(), expected.len(), "{what}");
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        assert!((a - b).abs() <= 1e-12, "{what}: death {k}: {a} vs {b}");
    }
    for &r in expected.iter().step_by(3) {
        assert_eq!(p.components(r), reference_components(points, r), "{what}: components at {r}");
    }
}

#[test]
fn deaths_and_components_match_the_reference_on_random_sets() {
    let mut rng = Rng::new(7);
    for trial in 0..300 {
        let n = 1 + rng.below(60);
        check(&random_points(&mut rng, n, None), &format!("trial {trial}, {n} points"));
    }
}

#[test]
fn ties_and_duplicate_points_match_the_reference() {
    let mut rng = Rng::new(8);
    for trial in 0..200 {
        let n = 2 + rng.below(80);
        let points = random_points(&mut rng, n, Some(0.2));
        check(&points, &format!("grid trial {trial}, {n} points"));
    }
    // Three identical points and a square: deaths 0, 0 then three unit edges.
    let square = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    assert_eq!(Persistence::of(&square).deaths(), vec![0.0, 0.0, 1.0, 1.0, 1.0]);
}

#[test]
fn one_and_two_points() {
    assert!(Persistence::of(&[]).pairs().is_empty());
    let one = Persistence::of(&[[0.3, 0.4]]);
    assert_eq!(one.pairs(), vec![(0.0, None)]);
    assert_eq!(one.components(1.0), vec![vec![0]]);
    let two = Persistence::of(&[[0.0, 0.0], [0.3, 0.4]]);
    assert_eq!(two.pairs(), vec![(0.0, Some(0.5)), (0.0, None)]);
    assert_eq!(two.components(0.4999), vec![vec![0], vec![1]]);
    assert_eq!(two.components(0.5), vec![vec![0, 1]]);
}

#[test]
fn the_kd_tree_mst_of_large_sets_matches_prim_and_the_reference() {
    let mut rng = Rng::new(9);
    // Above the Prim threshold the k-d tree Borůvka runs; compare with the definition.
    for (n, grid) in [(1600, None), (2000, Some(0.01)), (1800, Some(0.05))] {
        let points = random_points(&mut rng, n, grid);
        let got = Persistence::of(&points).deaths();
        let expected = reference_deaths(&points);
        assert_eq!(got.len(), expected.len());
        let worst = got.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-12, "{n} points: worst {worst}");
    }
}

#[test]
fn s2_obstacles_have_the_papers_deaths_and_persistent_radii() {
    // S2's seven obstacles as recorded (scenes/paper/S2.txt), before any reconciliation.
    let s2 = [
        [0.7745727599500357, -0.1670751744471029],
        [0.8905475471578027, -0.36996462871359403],
        [0.9177019808786934, -0.19027847551145177],
        [0.7603937683224957, -0.26684427126450544],
        [1.0049256895064855, -0.3024430297684209],
        [0.9555324908529162, -0.1411790477298553],
        [1.0193230083916733, -0.4177836608315527],
    ];
    let deaths = Persistence::of(&s2).deaths();
    let paper = [0.0620, 0.1008, 0.1162, 0.1328, 0.1421, 0.1450];
    for (d, p) in deaths.iter().zip(paper) {
        assert!((d - p).abs() < 5e-5, "{deaths:?}");
    }
    let radii = persistent_radii(&deaths, 0.015);
    let expected = [0.062, 0.101, 0.116, 0.145];
    assert_eq!(radii.len(), 4, "{radii:?}");
    for (r, e) in radii.iter().zip(expected) {
        assert!((r - e).abs() < 1e-3, "{radii:?}");
    }
    assert_eq!(gripper_radii(&radii, 0.05, 0.16).len(), 4);
    assert_eq!(gripper_radii(&radii, 0.11, 0.16).len(), 2);
    assert_eq!(gripper_radii(&radii, 0.2, 0.16), vec![0.16], "falls back to the path width");
}

#[test]
fn non_finite_points_do_not_panic() {
    let p = Persistence::of(&[[0.0, 0.0], [f64::NAN, 1.0], [1.0, 0.0]]);
    assert_eq!(p.deaths().len(), 2);
    // A NaN point is infinitely far from everything: it joins last, at an infinite death.
    assert_eq!(p.deaths()[1], f64::INFINITY);
}
