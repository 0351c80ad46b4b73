//! Tags over frames: smoothed, a jump held back until confirmed, a tag unseen going stale.

use vision::tracker::{Sighting, Tracker, TrackerOptions};

fn at(id: u32, x: f64, y: f64, yaw: f64) -> Sighting {
    Sighting { id, position: [x, y, 0.235], yaw, quality: 0.9 }
}

#[test]
fn a_steady_tag_is_smoothed_toward_its_sightings() {
    let mut t = Tracker::new(TrackerOptions::default());
    t.update(0.0, &[at(1, 0.5, 0.0, 0.0)]);
    let tracks = t.update(0.033, &[at(1, 0.502, 0.0, 0.02)]);
    // Half way with the default weight of 0.5.
    assert!((tracks[0].position[0] - 0.501).abs() < 1e-12 && (tracks[0].yaw - 0.01).abs() < 1e-12);
    // Across ±π, yaw is averaged the short way round.
    let mut t = Tracker::new(TrackerOptions::default());
    t.update(0.0, &[at(2, 0.5, 0.0, 3.1)]);
    let tracks = t.update(0.033, &[at(2, 0.5, 0.0, -3.1)]);
    assert!((tracks[0].yaw.abs() - std::f64::consts::PI).abs() < 1e-9, "{}", tracks[0].yaw);
}

#[test]
fn a_single_jump_is_held_back_and_a_confirmed_one_accepted() {
    let mut t = Tracker::new(TrackerOptions::default());
    t.update(0.0, &[at(1, 0.5, 0.0, 0.0)]);
    // One misread 10 cm away: ignored.
    let tracks = t.update(0.033, &[at(1, 0.6, 0.0, 0.0)]);
    assert_eq!(tracks[0].position[0], 0.5);
    assert_eq!(tracks[0].held_back, 1);
    let tracks = t.update(0.066, &[at(1, 0.5, 0.0, 0.0)]);
    assert_eq!(tracks[0].position[0], 0.5);
    // The can truly moved (pushed while hidden): after three agreeing sightings it is there.
    for (k, x) in [0.70, 0.701, 0.702].iter().enumerate() {
        let tracks = t.update(0.1 + 0.033 * k as f64, &[at(1, *x, 0.0, 0.0)]);
        let expected = if k < 2 { 0.5 } else { 0.702 };
        assert_eq!(tracks[0].position[0], expected, "sighting {k}");
    }
    // Three jumps that disagree with each other are never accepted.
    let mut t = Tracker::new(TrackerOptions::default());
    t.update(0.0, &[at(1, 0.5, 0.0, 0.0)]);
    for (k, x) in [0.6, 0.4, 0.6, 0.4].iter().enumerate() {
        let tracks = t.update(0.033 * (k + 1) as f64, &[at(1, *x, 0.0, 0.0)]);
        assert_eq!(tracks[0].position[0], 0.5);
    }
    // A turn beyond `jump_yaw` is a jump too.
    let tracks = t.update(1.0, &[at(1, 0.5, 0.0, 1.0)]);
    assert_eq!(tracks[0].yaw, 0.0);
}

#[test]
fn a_tag_not_seen_goes_stale_and_keeps_its_pose() {
    let mut t = Tracker::new(TrackerOptions { stale_after: 0.5, ..TrackerOptions::default() });
    t.update(0.0, &[at(1, 0.5, 0.0, 0.0), at(2, 0.7, 0.1, 0.0)]);
    let tracks = t.update(0.4, &[at(2, 0.7, 0.1, 0.0)]);
    assert!(!tracks[0].stale);
    let tracks = t.update(0.6, &[at(2, 0.7, 0.1, 0.0)]);
    assert!(tracks[0].stale && !tracks[1].stale);
    assert_eq!(tracks[0].position, [0.5, 0.0, 0.235]);
    assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), [1, 2]);
    // Seen again: fresh.
    let tracks = t.update(0.7, &[at(1, 0.5, 0.0, 0.0)]);
    assert!(!tracks[0].stale);
}
