use planner::actions;
use world::scene::{self, GeneratorOptions};
use world::{Config, ShelfWorld};
fn main() {
    let config = Config::default();
    let scene = scene::generate(&GeneratorOptions { seed: 1, obstacles: 32, min_in_path: 3, ..Default::default() }, &config).unwrap();
    let v = actions::view(&scene, &actions::scene_poses(&scene), scene.pusher.tip, &config);
    for a in v.actions(&scene, scene.pusher.tip, &config) {
        let mut w = ShelfWorld::new(&scene, &config).unwrap();
        w.place_pusher(a.waypoints[0], a.yaw);
        let o = w.push(&a.waypoints[1..], 0.1).unwrap();
        let after: Vec<_> = o.objects.iter().map(|o| (o.position, o.yaw)).collect();
        let v2 = actions::view(&scene, &after, scene.pusher.tip, &config);
        let acts = v2.actions(&scene, scene.pusher.tip, &config);
        println!("{:?}: in {} radii {:?} -> {} actions; pts {:?}", a.direction, v2.in_region.len(), v2.radii, acts.len(), v2.points.iter().map(|p| [(p[0]*1e3).round()/1e3, (p[1]*1e3).round()/1e3]).collect::<Vec<_>>());
        for b in &acts { println!("   {:?}", b.waypoints); }
    }
}
