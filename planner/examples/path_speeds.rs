//! How fast the arm moves along each path of a plan: each scene planned with the default
//! config, then each planned push's motion built with the speed set zone by zone and with
//! one speed per path (`[pusher] zoned_speed`). Per path: what it is, its length, the top
//! speed of the tool along it (the fastest zone's) and how long it takes.
//!
//! cargo run --release -p planner --example path_speeds -- scenes/paper/M8.txt scenes/paper/S2.txt

use motion::{Policy, Sampler, Segment};
use planner::mcts;
use world::scene::{self, LoadOptions};
use world::Config;

fn main() {
    let config = Config::default();
    for name in std::env::args().skip(1) {
        let s = match scene::load(std::path::Path::new(&name), &config, LoadOptions::default()) {
            Ok(l) => l.scene,
            Err(e) => fail(&e.to_string()),
        };
        let plan = mcts::plan(&s, &config, 0).unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        println!("{name}: {} action(s)", plan.actions.len());
        for zoned in [true, false] {
            let mut c = config.clone();
            c.pusher.zoned_speed = zoned;
            let policy = Policy::configured(&s, &c).unwrap_or_else(|e| fail(&e.to_string()));
            let mut q = policy.ready(s.pusher.tip[1]).unwrap_or_else(|e| fail(&e.to_string()));
            println!("  zoned_speed = {zoned}");
            for (k, planned) in plan.actions.iter().enumerate() {
                let (segments, end) = policy
                    .push(&q, &planned.action.waypoints, planned.action.yaw)
                    .unwrap_or_else(|e| fail(&format!("{name}, action {}: {e}", k + 1)));
                q = end;
                let seconds = duration(&segments, &policy, config.physics.dt);
                let paths: Vec<String> = segments
                    .iter()
                    .filter_map(|g| match g {
                        Segment::Path { path, push, .. } => {
                            let top = path.zones.iter().map(|z| z.limits.v).fold(0.0, f64::max);
                            let what = if *push { "sweep" } else { "path" };
                            Some(format!("{what} {:.2} m at ≤ {top:.3} m/s", path.length()))
                        }
                        _ => None,
                    })
                    .collect();
                println!("    action {}: {:.1} s; {}", k + 1, seconds, paths.join(", "));
            }
        }
    }
}

/// The motion's duration (s), sampled at `dt`.
fn duration(segments: &[Segment], policy: &Policy, dt: f64) -> f64 {
    let mut sampler = Sampler::new(segments, policy.otg_limits(), dt);
    let mut samples = 0usize;
    while sampler.next_sample().unwrap_or_else(|e| fail(&e.to_string())).is_some() {
        samples += 1;
    }
    samples as f64 * dt
}

fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    std::process::exit(2)
}
