use planner::actions;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::{Config, ShelfWorld};
fn main() {
    let config = Config::default();
    for name in std::env::args().skip(1) {
        let path = PathBuf::from("scenes/paper").join(&name);
        let scene = scene::load(&path, &config, LoadOptions::default()).unwrap().scene;
        let poses = actions::scene_poses(&scene);
        let v = actions::view(&scene, &poses, scene.pusher.tip, &config);
        println!("{name}: region {:?} in {:?} radii_nu {:?} radii {:?}", v.region, v.in_region, v.radii_nu, v.radii);
        for a in v.actions(&scene, scene.pusher.tip, &config) {
            let mut w = ShelfWorld::new(&scene, &config).unwrap();
            w.place_pusher(a.waypoints[0], a.yaw);
            let o = w.push(&a.waypoints[1..], 0.1).unwrap();
            let after: Vec<_> = o.objects.iter().map(|o| (o.position, o.yaw)).collect();
            let v2 = actions::view(&scene, &after, scene.pusher.tip, &config);
            println!("  r {:.4} {:?} cluster {:?} wps {:?} -> {:?} in {:?}", a.radius, a.direction, a.cluster, a.waypoints.map(|p| [(p[0]*1e4).round()/1e4, (p[1]*1e4).round()/1e4]), o.infeasibility, v2.in_region);
        }
    }
}
