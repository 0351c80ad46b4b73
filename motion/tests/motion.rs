//! The arm's moves on the Baxter's right arm: a sweep is one continuous motion at push
//! speed along its tool path (slower at its corners), within every joint limit at every
//! sample.

use motion::{MotionOptions, Policy, Sampler, Segment};
use robot::baxter::{self, Side};
use robot::body::{ArmBody, Mount};

fn policy() -> Policy {
    policy_with(MotionOptions::default())
}

fn policy_with(options: MotionOptions) -> Policy {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let limits: [[f64; 3]; 7] = std::array::from_fn(|k| [chain.joints[k].velocity, 2.0, 10.0]);
    Policy::new(chain, options, limits)
}

/// Pushes that end where their sweep ends (the arm leaves at the next action's start).
fn staying() -> MotionOptions {
    MotionOptions { leave_after_sweep: false, ..MotionOptions::default() }
}

/// Distance from p to the polyline through `points` (2-D).
fn off_polyline(p: [f64; 2], points: &[[f64; 2]]) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = [b[0] - a[0], b[1] - a[1]];
            let l2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = if l2 > 0.0 { (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
            (p[0] - a[0] - ab[0] * t).hypot(p[1] - a[1] - ab[1] * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// With `release` the arm lets go of what it pushed before it leaves: it backs off along
/// the sweep's last line by that much, at push height, after the sweep itself.
#[test]
fn a_release_backs_the_tool_off_along_the_sweeps_last_line() {
    let release = 0.015;
    let policy = policy_with(MotionOptions { release, ..staying() });
    let start = policy.ready(-0.3).unwrap();
    // The last line runs toward +y (up) and then toward +x (in).
    for (waypoints, end) in [
        (vec![[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.15]], [0.95, -0.15 - release]),
        (vec![[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.30]], [0.95, -0.30 - release]),
        (vec![[0.65, -0.30], [0.65, -0.20], [0.90, -0.20]], [0.90 - release, -0.20]),
    ] {
        let (segments, q) = policy.push(&start, &waypoints, 0.0).unwrap();
        let tip = policy.tool_pose(&q).translation.vector;
        assert!((tip.x - end[0]).abs() < 1e-4 && (tip.y - end[1]).abs() < 1e-4, "{waypoints:?}: ends at {tip:?}");
        assert!((tip.z - policy.push_z()).abs() < 1e-4, "at push height: {tip:?}");
        let n = segments.len();
        assert!(matches!(segments[n - 1], Segment::Path { push: false, open: false, .. }), "{:?}", segments[n - 1]);
        assert!(matches!(segments[n - 2], Segment::Path { push: true, .. }), "the sweep, then the release");
    }
}

#[test]
fn a_sweep_runs_continuously_at_push_speed_within_the_joint_limits() {
    let policy = policy_with(staying());
    let start = policy.ready(-0.3).unwrap();
    // An S2-like sweep: in beside the cluster, forward, across.
    let waypoints = [[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.15]];
    let (segments, end) = policy.push(&start, &waypoints, 0.0).unwrap();
    assert!(matches!(segments[0], Segment::Joints { .. }), "enters by a joint move from outside");
    let sweeps: Vec<usize> = segments
        .iter()
        .enumerate()
        .filter(|(_, s)| matches!(s, Segment::Path { push: true, .. }))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(sweeps.len(), 1, "the sweep's 90° corners are rounded, not stopped at");
    let tip = policy.tool_pose(&end).translation.vector;
    assert!((tip.x - 0.95).abs() < 1e-4 && (tip.y + 0.15).abs() < 1e-4, "ends at the last waypoint: {tip:?}");

    let dt = 0.001;
    let limits = policy.otg_limits();
    let mut sampler = Sampler::new(&segments, limits, dt);
    let mut q = Vec::new();
    let mut in_sweep = Vec::new();
    while let Some(s) = sampler.next_sample().unwrap() {
        q.push(s.q);
        in_sweep.push(s.push);
    }
    // Every joint within its velocity, acceleration and jerk limits (finite differences,
    // 1 % for the differencing).
    for k in 3..q.len() {
        for j in 0..7 {
            let v = (q[k][j] - q[k - 1][j]) / dt;
            let a = (q[k][j] - 2.0 * q[k - 1][j] + q[k - 2][j]) / (dt * dt);
            let jerk = (q[k][j] - 3.0 * q[k - 1][j] + 3.0 * q[k - 2][j] - q[k - 3][j]) / (dt * dt * dt);
            let l = &policy.joint_limits[j];
            assert!(v.abs() <= l.v * 1.01, "joint {j} velocity {v} at {k}");
            assert!(a.abs() <= l.a * 1.01, "joint {j} acceleration {a} at {k}");
            assert!(jerk.abs() <= l.j * 1.05, "joint {j} jerk {jerk} at {k}");
        }
    }
    // Inside the sweep the tool keeps to the waypoints' polyline (corners cut by the
    // rounding) and never stops between its first and last centimetre.
    let sweep: Vec<[f64; 3]> = q
        .iter()
        .zip(&in_sweep)
        .filter(|(_, &s)| s)
        .map(|(q, _)| {
            let t = policy.tool_pose(q).translation.vector;
            [t.x, t.y, t.z]
        })
        .collect();
    let first = sweep[0];
    let last = *sweep.last().unwrap();
    let mut slowest_inside = f64::INFINITY;
    let mut fastest = 0.0f64;
    for w in sweep.windows(2) {
        let speed = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / dt;
        fastest = fastest.max(speed);
        let from_ends =
            (w[0][0] - first[0]).hypot(w[0][1] - first[1]).min((w[0][0] - last[0]).hypot(w[0][1] - last[1]));
        if from_ends > 0.01 {
            slowest_inside = slowest_inside.min(speed);
        }
        assert!(off_polyline([w[0][0], w[0][1]], &waypoints) < 0.01, "off the sweep at {:?}", w[0]);
        assert!((w[0][2] - policy.push_z()).abs() < 1e-3, "the tool leaves the push height: {}", w[0][2]);
    }
    assert!(fastest <= 0.1 * 1.001, "faster than the push speed: {fastest}");
    // The corners slow the sweep, not the whole of it: its 30 cm straight runs as fast as
    // its own joints allow (0.086 m/s: the tool's 5 m/s³ of jerk scaled to the joints'),
    // where one speed per path ran all of it at the corners' 0.045 m/s.
    assert!(fastest >= 0.08, "the straight runs no faster than the corners: {fastest} m/s");
    assert!(slowest_inside > 0.02, "the tool nearly stops inside the sweep: {slowest_inside} m/s");
}

#[test]
fn the_way_out_rises_before_it_leaves_the_shelf() {
    let policy = policy_with(staying());
    let start = policy.ready(-0.3).unwrap();
    let (segments, end) = policy.push(&start, &[[0.65, -0.3], [1.0, -0.3]], 0.0).unwrap();
    let mut out = Vec::new();
    let outside = policy.retreat(&end, false, &mut out).unwrap();
    assert_eq!(out.len(), 2, "up, then out");
    let p = policy.tool_pose(&outside).translation.vector;
    // Out to the waiting line, or as far as a level gripper held high reaches, the
    // fingers (8 cm) at most past the front.
    assert!(p.x <= policy.options.front_x + 0.08 && p.z >= policy.options.transit_height - 1e-4, "{p:?}");
    // Up first: the first segment ends above where the sweep ended.
    let up = policy.tool_pose(&out[0].end()).translation.vector;
    assert!((up.x - 1.0).abs() < 1e-4 && up.z > 0.3, "{up:?}");
    assert!(!segments.is_empty());
    // Outside already: no retreat.
    let mut none = Vec::new();
    policy.retreat(&outside, false, &mut none).unwrap();
    assert!(none.is_empty());
}

/// By default a push ends out of the shelf: the sweep, then the way out, in one action,
/// to where the way out from the sweep's end would have taken the arm.
#[test]
fn a_push_leaves_the_shelf_after_its_sweep() {
    let (leaving, staying) = (policy(), policy_with(staying()));
    let start = leaving.ready(-0.3).unwrap();
    let waypoints = [[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.15]];
    let (segments, end) = leaving.push(&start, &waypoints, 0.0).unwrap();
    let (swept, at_sweep_end) = staying.push(&start, &waypoints, 0.0).unwrap();
    let mut out = Vec::new();
    let outside = staying.retreat(&at_sweep_end, false, &mut out).unwrap();
    assert_eq!(end, outside, "the same way out");
    assert_eq!(segments.len(), swept.len() + out.len(), "the sweep's segments, then the way out's");
    assert_eq!(segments[..swept.len()], swept[..]);
    let p = leaving.tool_pose(&end).translation.vector;
    assert!(p.x <= leaving.options.front_x + 0.08 + 1e-6 && p.z >= leaving.options.transit_height - 1e-4, "{p:?}");
    // The next push starts from there without another way out.
    let (next, _) = leaving.push(&end, &waypoints, 0.0).unwrap();
    assert!(matches!(next[0], Segment::Joints { .. }), "{:?}", next[0]);
}

#[test]
fn the_same_sweep_gives_the_same_joints_bit_for_bit() {
    let policy = policy();
    let start = policy.ready(-0.25).unwrap();
    let w = [[0.65, -0.25], [0.65, -0.45], [1.05, -0.45], [1.05, -0.1]];
    let a = policy.push(&start, &w, 0.0).unwrap();
    let b = policy.push(&start, &w, 0.0).unwrap();
    assert_eq!(a.1, b.1);
    assert_eq!(a.0, b.0);
}

#[test]
fn a_sweep_beyond_reach_is_refused_with_where() {
    let policy = policy();
    let start = policy.ready(-0.3).unwrap();
    let e = policy.push(&start, &[[0.65, -0.3], [1.6, -0.3]], 0.0).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("the sweep") && text.contains("unreachable"), "{text}");
}

#[test]
fn the_baxter_body_has_the_forearm_wrist_hand_and_gripper() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let body = ArmBody::baxter(&chain).unwrap();
    let names: Vec<&str> = body.parts.iter().map(|p| p.name.as_str()).collect();
    for link in ["right_upper_forearm", "right_lower_forearm", "right_wrist", "right_hand", "gripper", "finger"] {
        assert!(names.contains(&link), "{link} missing from {names:?}");
    }
    assert!(!names.iter().any(|n| n.starts_with("left_") || n.contains("elbow")), "{names:?}");
    // The fingers end at the tool frame.
    let q = nalgebra::SVector::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]);
    let mut poses = vec![nalgebra::Isometry3::identity(); body.parts.len()];
    body.poses(&chain, &q, false, &mut poses);
    let tool = chain.pose(&q);
    for (part, pose) in body.parts.iter().zip(&poses) {
        if let Mount::Finger(_) = part.mount {
            let tip = pose * nalgebra::Point3::new(0.0, 0.0, body.gripper.finger_half[2]);
            let along = tool.inverse() * tip;
            assert!(along.z.abs() < 1e-12, "finger tip {along:?}");
        }
    }
}

/// A motion begun half a step late is sampled half a step behind, every sample, and
/// still ends where it ends.
#[test]
fn a_phase_samples_the_same_motion_a_fraction_of_a_step_later() {
    let policy = policy();
    let start = policy.ready(-0.3).unwrap();
    let waypoints = [[0.65, -0.30], [0.65, -0.40], [0.95, -0.40]];
    let (segments, _) = policy.push(&start, &waypoints, 0.0).unwrap();
    let all = |dt: f64, phase: f64| {
        let mut sampler = Sampler::new(&segments, policy.otg_limits(), dt).with_phase(phase);
        std::iter::from_fn(move || sampler.next_sample().unwrap()).map(|s| s.q).collect::<Vec<_>>()
    };
    let dt = 0.01;
    // Sampled at dt/2, sample 2k−1 lies at (k − ½)·dt of its segment; one segment at a
    // time, so compare within the first (the joint move out of the shelf).
    let fine = all(dt / 2.0, 0.0);
    let late = all(dt, 0.5);
    let on_step = all(dt, 0.0);
    let first_len = {
        let mut sampler = Sampler::new(&segments[..1], policy.otg_limits(), dt);
        std::iter::from_fn(move || sampler.next_sample().unwrap()).count()
    };
    for k in 1..first_len - 1 {
        let off = (late[k - 1] - fine[2 * k - 2]).amax();
        assert!(off < 1e-12, "sample {k}: {off} rad from the motion at ({k} − ½)·dt");
    }
    assert!((late[3] - on_step[3]).amax() > 1e-6, "a phase moves the samples");
    assert!((late.last().unwrap() - on_step.last().unwrap()).amax() < 1e-12, "and not the end");
    // Out of range or not finite: clamped, never outside the step.
    let nan = all(dt, f64::NAN);
    assert_eq!(nan, on_step, "NaN is no phase");
}

/// The left arm works a shelf to the robot's left as the right arm works one to its right:
/// for mirrored tool positions its moves put the tool at the mirrored places (y negated).
/// Its joints are the right arm's mirrored (`motion::policy::mirror`) where the IK
/// converges from the mirrored seed; where it needs a random restart the posture may be
/// another of the arm's redundant ones, still within the limits.
#[test]
fn the_left_arm_moves_the_tool_as_the_right_arms_mirror_image() {
    // The sweeps, without the way out after them: backing out high near the shoulder each
    // arm goes as far as its IK follows, which for the mirrored arms ends 5 cm apart.
    let mut config = world::Config::default();
    config.pusher.leave_after_sweep = false;
    let scene = world::Scene::with_cylinders(&config, "one can", [1.15, -0.30], &[[0.90, -0.30]]);
    let right = Policy::baxter(Side::Right, &scene, &config).unwrap();
    let left = Policy::baxter(Side::Left, &scene, &config).unwrap();
    let tip = |p: &Policy, q: &motion::Joints| p.chain.pose(q).translation.vector;
    let mirrored_exactly = [-0.30, -0.10]
        .into_iter()
        .filter(|&y| {
            let (r, l) = (right.ready(y).unwrap(), left.ready(-y).unwrap());
            let (tr, tl) = (tip(&right, &r), tip(&left, &l));
            assert!((tr.x - tl.x).abs() < 1e-5 && (tr.y + tl.y).abs() < 1e-5 && (tr.z - tl.z).abs() < 1e-5);
            let m = motion::policy::mirror(&r.into());
            (0..7).all(|k| (l[k] - m[k]).abs() < 1e-6)
        })
        .count();
    assert!(mirrored_exactly > 0, "the mirrored seed gives the mirrored posture where no restart is needed");
    let waypoints = [[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.15]];
    let mirrored_waypoints = waypoints.map(|[x, y]| [x, -y]);
    let (rs, _) = right.push(&right.ready(-0.3).unwrap(), &waypoints, 0.0).unwrap();
    let (ls, _) = left.push(&left.ready(0.3).unwrap(), &mirrored_waypoints, 0.0).unwrap();
    assert_eq!(rs.len(), ls.len(), "the same segments");
    for (a, b) in rs.iter().zip(&ls) {
        let (ta, tb) = (tip(&right, &a.end()), tip(&left, &b.end()));
        assert!(
            (ta.x - tb.x).abs() < 1e-4 && (ta.y + tb.y).abs() < 1e-4 && (ta.z - tb.z).abs() < 1e-4,
            "{ta:?} vs {tb:?}"
        );
    }
}

/// At the edge of the arm's reach, whether the fingers get around a target depends on how
/// deep it stands, not on millimetres to the side: along each line across the shelf's
/// depth, the targets grasped are the shallower ones, up to one depth, and none beyond.
/// (A path IK that gave up on a slowly converging knot, with the arm stretched, grasped at
/// 1.165 m and not at 1.164 m; an approach from the first entry posture alone, whose wrist
/// turns fast near 1.18 m, grasped at 1.178 m and not at 1.175 m.)
#[test]
fn at_the_edge_of_reach_the_grasped_targets_are_the_shallower_ones() {
    let policy = policy();
    let start = policy.ready(-0.3).unwrap();
    let home = policy.home(-0.3);
    let radius = 0.038;
    let mut edges = Vec::new();
    for y in [-0.191, -0.189, -0.187] {
        let reached: Vec<bool> =
            (0..=25).map(|i| policy.grasp(&start, home, [1.160 + 0.002 * i as f64, y], radius).is_ok()).collect();
        let depth = reached.iter().take_while(|&&r| r).count();
        assert!(depth > 0, "no grasp at y = {y}: the scan starts beyond reach");
        assert!(
            reached[depth..].iter().all(|&r| !r),
            "at y = {y} a deeper target is grasped after a shallower one is not: {reached:?}"
        );
        // The figure docs/BENCHMARKS.md quotes ("Grasps at the edge of reach"), with
        // `-- --nocapture`.
        eprintln!("y = {y}: grasped up to {:.3} m deep", 1.160 + 0.002 * (depth as f64 - 1.0));
        edges.push(depth);
    }
    assert!(edges.iter().any(|&d| d < 26), "the scan never reaches the edge of reach: {edges:?}");
}
