//! The scene generator: seeded, never overlapping, with obstacles in the path band.

use world::scene::{self, GenerateError, GeneratorOptions, Shape, ShapeMix};
use world::Config;

fn options(seed: u64, obstacles: usize) -> GeneratorOptions {
    GeneratorOptions { seed, obstacles, ..GeneratorOptions::default() }
}

#[test]
fn the_same_seed_gives_the_same_scene_and_another_seed_another() {
    let c = Config::default();
    let a = scene::generate(&options(11, 9), &c).unwrap();
    let b = scene::generate(&options(11, 9), &c).unwrap();
    assert_eq!(scene::to_toml(&a).unwrap(), scene::to_toml(&b).unwrap());
    let other = scene::generate(&options(12, 9), &c).unwrap();
    assert_ne!(a.obstacles, other.obstacles);
}

#[test]
fn a_seed_gives_the_same_bits_on_every_machine() {
    // Pinned values: a change here means scenes generated elsewhere no longer match.
    let s = scene::generate(&options(1, 7), &Config::default()).unwrap();
    let bits: Vec<u64> = s.objects().flat_map(|o| [o.position[0].to_bits(), o.position[1].to_bits()]).collect();
    let digest = bits.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b).wrapping_mul(0x100_0000_01b3));
    assert_eq!(digest, PINNED_DIGEST_SEED_1, "positions: {:?}", s.objects().map(|o| o.position).collect::<Vec<_>>());
}
const PINNED_DIGEST_SEED_1: u64 = 14555145044159893782;

#[test]
fn generated_scenes_never_overlap_and_fill_the_path_band() {
    let c = Config::default();
    let half_w = c.planner.path_width / 2.0;
    for n in [1, 2, 7, 14, 32, 64] {
        let mut boxes = 0;
        for seed in 0..12 {
            for shapes in [ShapeMix::Cylinders, ShapeMix::Mixed] {
                let o = GeneratorOptions { shapes, min_in_path: n.min(3), min_gap: 0.004, ..options(seed, n) };
                let s = scene::generate(&o, &c).unwrap_or_else(|e| panic!("n {n} seed {seed}: {e}"));
                assert_eq!(s.obstacles.len(), n);
                scene::validate(&s, &c, "generated").unwrap();
                let objects: Vec<_> = s.objects().collect();
                for (i, a) in objects.iter().enumerate() {
                    for b in &objects[..i] {
                        let d = a.footprint().distance(&b.footprint());
                        assert!(d >= o.min_gap - 1e-12, "n {n} seed {seed}: gap {d}");
                    }
                }
                let ty = s.target.position[1];
                let in_band = s
                    .obstacles
                    .iter()
                    .filter(|ob| {
                        let (lo, hi) = ob.footprint().aabb();
                        lo[1] <= ty + half_w && hi[1] >= ty - half_w && lo[0] < s.target.position[0]
                    })
                    .count();
                assert!(in_band >= o.min_in_path, "n {n} seed {seed}: {in_band} in the band");
                boxes += s.obstacles.iter().filter(|ob| matches!(ob.shape, Shape::Box { .. })).count();
            }
        }
        assert!(n < 7 || boxes > 0, "n {n}: mixed scenes hold boxes too");
    }
}

#[test]
fn a_near_wall_target_stands_within_3_cm_of_a_side_wall() {
    let c = Config::default();
    let mut sides = [0, 0];
    for seed in 0..20 {
        let s = scene::generate(&GeneratorOptions { near_wall: true, ..options(seed, 7) }, &c).unwrap();
        let r = c.objects.radius;
        let to_left = c.shelf.left_y - (s.target.position[1] + r);
        let to_right = (s.target.position[1] - r) - c.shelf.right_y;
        let gap = to_left.min(to_right);
        assert!((0.0..=0.03 + 1e-12).contains(&gap), "seed {seed}: {gap}");
        sides[(to_left < to_right) as usize] += 1;
    }
    assert!(sides[0] > 0 && sides[1] > 0, "both walls are drawn: {sides:?}");
}

#[test]
fn impossible_requests_are_errors() {
    let c = Config::default();
    assert_eq!(scene::generate(&options(0, 0), &c).unwrap_err(), GenerateError::ObstacleCount(0));
    assert_eq!(scene::generate(&options(0, 65), &c).unwrap_err(), GenerateError::ObstacleCount(65));
    let o = GeneratorOptions { min_in_path: 8, ..options(0, 7) };
    assert!(matches!(scene::generate(&o, &c), Err(GenerateError::InPathCount { .. })));
    let o = GeneratorOptions { min_gap: f64::NAN, ..options(0, 7) };
    assert!(matches!(scene::generate(&o, &c), Err(GenerateError::Gap(_))));
    let o = GeneratorOptions { min_gap: 0.1, ..options(0, 64) };
    assert!(matches!(scene::generate(&o, &c), Err(GenerateError::Crowded { .. })));
}
