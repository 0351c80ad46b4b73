//! Detection time per 1280×960 frame (median, p99), and how many tags each detector
//! setting finds: 40 rendered frames of 8 cans with tags on their tops, as the example
//! camera (configs/camera.toml) sees them, with noise and blur, at random poses.
//!
//! `cargo bench -p vision --bench detect` (release). Prints one line per setting.

use std::time::Instant;
use vision::locator::{Locator, ObjectTops};
use vision::render::{render, Exposure, Table};
use vision::{Camera, Detector, DetectorOptions, Family, GrayImage, Tags};

const FRAMES: usize = 40;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// A seeded uniform draw in [0, 1).
fn next(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let camera = Camera::load(&root.join("configs/camera.toml")).expect("configs/camera.toml");
    let tags = Tags::load(&root.join("configs/tags.toml")).expect("configs/tags.toml");
    let placed = camera.robot_from_camera.expect("placed");
    let detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).expect("detector");
    let mut state = 7u64;
    let mut truth: Vec<Vec<(u32, [f64; 2], f64)>> = Vec::new();
    let frames: Vec<GrayImage> = (0..FRAMES)
        .map(|k| {
            let mut cans = Vec::new();
            let mut table = Table::new(0.0, 110);
            // Cans on a 4 × 2 grid in the camera's view, jittered and turned.
            for id in 0..8u32 {
                let (row, col) = ((id / 4) as f64, (id % 4) as f64);
                let x = 0.58 + 0.16 * row + 0.04 * next(&mut state);
                let y = -0.50 + 0.15 * col + 0.04 * next(&mut state);
                let yaw = std::f64::consts::TAU * next(&mut state);
                table.add_can(detector.pattern(id).expect("id"), [x, y], yaw, 0.235, 0.039, 0.045);
                cans.push((id, [x, y], yaw));
            }
            truth.push(cans);
            let exposure = Exposure {
                noise: 3.0,
                blur: 0.7,
                gain: 0.8 + 0.3 * next(&mut state),
                seed: k as u64 + 1,
                ..Exposure::default()
            };
            render(&camera, &placed, &table, &exposure)
        })
        .collect();
    let tops = ObjectTops { target: 0.235, obstacle: 0.235 };
    println!("{FRAMES} frames of {}×{}, 8 tags each (tag36h11, 45 mm, ~35-45 px wide)", camera.width, camera.height);
    for (decimate, sigma, threads) in
        [(1.0, 0.0, 1), (1.0, 0.8, 1), (2.0, 0.0, 1), (2.0, 0.8, 1), (2.0, 0.8, 2), (3.0, 0.8, 1)]
    {
        let options =
            DetectorOptions { quad_decimate: decimate, quad_sigma: sigma, threads, ..DetectorOptions::default() };
        let mut locator = Locator::new(camera.clone(), tags.clone(), tops, options, Some(decimate)).expect("locator");
        let mut times = Vec::with_capacity(FRAMES);
        let mut found = 0;
        let (mut worst_xy, mut worst_yaw) = (0.0f64, 0.0f64);
        // One warm-up pass, then the timed one.
        for pass in 0..2 {
            for (k, f) in frames.iter().enumerate() {
                let start = Instant::now();
                let seen = locator.see(f, &format!("frame {k}")).expect("frame");
                if pass == 1 {
                    times.push(start.elapsed().as_secs_f64() * 1e3);
                    found += seen.tags.len();
                    for t in &seen.tags {
                        let (_, xy, yaw) = truth[k].iter().find(|c| c.0 == t.id).expect("a rendered id");
                        worst_xy = worst_xy.max((t.position[0] - xy[0]).hypot(t.position[1] - xy[1]));
                        let d = (t.yaw - yaw).rem_euclid(std::f64::consts::TAU);
                        worst_yaw = worst_yaw.max(d.min(std::f64::consts::TAU - d));
                    }
                }
            }
        }
        times.sort_by(f64::total_cmp);
        println!(
            "decimate {decimate}, blur σ {sigma}, {threads} thread(s): median {:.1} ms, p99 {:.1} ms; found {found} of {} tags, worst {:.2} mm, {:.2}°",
            percentile(&times, 0.5),
            percentile(&times, 0.99),
            8 * FRAMES,
            worst_xy * 1e3,
            worst_yaw.to_degrees()
        );
    }
}
