//! The speed along a joint path: stretches (zones) each with its own limits of the path
//! parameter s, and the speeds at their borders that a jerk-limited s(t) can meet.
//!
//! One scale of the tool's limits over a whole path lets its slowest place set the speed
//! everywhere. That place is usually a 2 cm corner, where the tool's curvature jumps and the
//! joints' jerk with it (q‴ of the spline there is 10–30 thousand rad/m³ against a few
//! hundred on the straights): sweeps planned at 0.1 m/s ran at 0.03–0.06 m/s from end to end.
//! Here each stretch gets the largest scale λ ≤ 1 of the tool's (v, a, j) — by λ, λ², λ³ —
//! that keeps every joint within its limits on that stretch, so the arm slows for the corner
//! and nowhere else.
//!
//! Zones are runs of knot intervals whose own λ falls in the same band (a factor of
//! [`BAND`]), each with the smallest λ of its intervals; a run shorter than [`MIN_ZONE`] joins
//! its slower neighbour, so s(t) has room to change speed. A border's speed is the smaller
//! of its zones' top speeds, lowered (a backward pass for braking, a forward one for
//! speeding up) until every zone's change of speed fits in its length with its own
//! acceleration and jerk. Within a zone s(t) is then the time-optimal jerk-limited motion
//! between its border states (at rest at the path's ends, with zero acceleration at every
//! border), so s never leaves the zone whose limits it keeps.

use crate::joint_path::Limits3;
use crate::spline::{DerivativeBounds, Spline};

/// Zones' λ differ by at least this factor (except where a short one was merged).
pub const BAND: f64 = 0.8;
/// The shortest zone (m) unless the whole path is shorter.
pub const MIN_ZONE: f64 = 0.03;
/// A zone's change of speed uses at most this share of its length.
pub const LENGTH_MARGIN: f64 = 0.9;

/// One stretch of a joint path and the motion of s along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zone {
    /// Where it begins and ends (m of path parameter).
    pub start: f64,
    pub end: f64,
    /// The limits of s here.
    pub limits: Limits3,
    /// The speed of s at its start and at its end (0 at the path's ends).
    pub entry_speed: f64,
    pub exit_speed: f64,
}

/// The zones of `spline` for the tool within `tool` and every joint within `joints`.
pub fn zones(spline: &Spline<7>, tool: Limits3, joints: &[Limits3; 7]) -> Vec<Zone> {
    let n = spline.intervals();
    let h = spline.spacing();
    if n == 0 {
        return vec![Zone { start: 0.0, end: 0.0, limits: tool, entry_speed: 0.0, exit_speed: 0.0 }];
    }
    let scales: Vec<f64> = (0..n).map(|i| scale(&spline.interval_bounds(i), tool, joints)).collect();
    // Runs of intervals in one band: (first interval, one past the last, λ).
    let band = |l: f64| if l >= 1.0 { 0 } else { (l.ln() / BAND.ln()).ceil() as i64 };
    let mut runs: Vec<(usize, usize, f64)> = Vec::new();
    for (i, &l) in scales.iter().enumerate() {
        match runs.last_mut() {
            Some(run) if band(scales[run.0]) == band(l) => {
                run.1 = i + 1;
                run.2 = run.2.min(l);
            }
            _ => runs.push((i, i + 1, l)),
        }
    }
    // The shortest run under MIN_ZONE joins its slower neighbour, until none is left.
    let min_intervals = (MIN_ZONE / h).ceil() as usize;
    while runs.len() > 1 {
        let Some((k, _)) =
            runs.iter().enumerate().filter(|(_, r)| r.1 - r.0 < min_intervals).min_by_key(|(_, r)| r.1 - r.0)
        else {
            break;
        };
        let other = match (k.checked_sub(1), runs.get(k + 1)) {
            (Some(before), Some(after)) => {
                if runs[before].2 <= after.2 {
                    before
                } else {
                    k + 1
                }
            }
            (Some(before), None) => before,
            (None, _) => k + 1,
        };
        let (a, b) = (k.min(other), k.max(other));
        runs[a] = (runs[a].0, runs[b].1, runs[a].2.min(runs[b].2));
        runs.remove(b);
    }
    let mut zones: Vec<Zone> = runs
        .iter()
        .map(|&(first, last, l)| Zone {
            start: first as f64 * h,
            end: last as f64 * h,
            limits: scaled(tool, l),
            entry_speed: 0.0,
            exit_speed: 0.0,
        })
        .collect();
    // Border speeds: border k is the start of zone k (0 and the path's end at rest).
    let m = zones.len();
    let mut speed: Vec<f64> =
        (0..=m).map(|k| if k == 0 || k == m { 0.0 } else { zones[k - 1].limits.v.min(zones[k].limits.v) }).collect();
    for k in (0..m).rev() {
        if speed[k] > speed[k + 1] {
            speed[k] = speed[k].min(reachable(speed[k + 1], &zones[k]));
        }
    }
    for k in 0..m {
        if speed[k + 1] > speed[k] {
            speed[k + 1] = speed[k + 1].min(reachable(speed[k], &zones[k]));
        }
    }
    for (k, zone) in zones.iter_mut().enumerate() {
        zone.entry_speed = speed[k];
        zone.exit_speed = speed[k + 1];
    }
    zones
}

/// One zone over the whole spline, at the scale its slowest place allows.
pub fn uniform(spline: &Spline<7>, tool: Limits3, joints: &[Limits3; 7]) -> Vec<Zone> {
    let limits = scaled(tool, scale(&spline.bounds(), tool, joints));
    vec![Zone { start: 0.0, end: spline.length(), limits, entry_speed: 0.0, exit_speed: 0.0 }]
}

/// The tool's limits scaled by λ, λ², λ³.
fn scaled(tool: Limits3, l: f64) -> Limits3 {
    Limits3 { v: tool.v * l, a: tool.a * l * l, j: tool.j * l * l * l }
}

/// The largest λ ≤ 1 (to 0.1 %) at which the tool's limits scaled by λ, λ², λ³ keep every
/// joint within its limits where the spline's derivatives are within `b`: with q̇ = q′ṡ,
/// q̈ = q″ṡ² + q′s̈ and q⃛ = q‴ṡ³ + 3q″ṡs̈ + q′s⃛.
pub fn scale(b: &DerivativeBounds<7>, tool: Limits3, joints: &[Limits3; 7]) -> f64 {
    let fits = |l: f64| {
        let Limits3 { v, a, j } = scaled(tool, l);
        (0..7).all(|k| {
            let (d1, d2, d3) = (b.first[k], b.second[k], b.third[k]);
            d1 * v <= joints[k].v
                && d2 * v * v + d1 * a <= joints[k].a
                && d3 * v * v * v + 3.0 * d2 * v * a + d1 * j <= joints[k].j
        })
    };
    if fits(1.0) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while hi - lo > 1e-3 * hi {
        let mid = (lo + hi) / 2.0;
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo.max(1e-6)
}

/// The distance a time-optimal jerk-limited change of speed from `v0` to `v1` covers, from
/// and to zero acceleration: the acceleration's profile is symmetric, so the distance is the
/// mean speed times the time.
pub fn speed_change_distance(v0: f64, v1: f64, a: f64, j: f64) -> f64 {
    let dv = (v1 - v0).abs();
    let time = if dv * j >= a * a { dv / a + a / j } else { 2.0 * (dv / j).sqrt() };
    (v0 + v1) / 2.0 * time
}

/// The highest speed ≤ the zone's top speed that s can change to from `from`, or from
/// which it can change to `from`, within [`LENGTH_MARGIN`] of the zone's length.
fn reachable(from: f64, zone: &Zone) -> f64 {
    reachable_within(from, LENGTH_MARGIN * (zone.end - zone.start), zone.limits)
}

/// The highest speed ≤ `limits.v` that s can change to from `from` (or from which it can
/// change to `from`) within `room` (m), from and to zero acceleration.
pub fn reachable_within(from: f64, room: f64, limits: Limits3) -> f64 {
    let Limits3 { v, a, j } = limits;
    if speed_change_distance(from, v, a, j) <= room {
        return v;
    }
    let (mut lo, mut hi) = (from.min(v), v);
    for _ in 0..60 {
        let mid = (lo + hi) / 2.0;
        if speed_change_distance(from, mid, a, j) <= room {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    /// A path whose joints all follow q = c·s on its first and last thirds and bend hard
    /// in the middle third.
    fn bent_spline() -> Spline<7> {
        let h = 0.01;
        let knots: Vec<SVector<f64, 7>> = (0..=60)
            .map(|i| {
                let s = i as f64 * h;
                let bend = if (0.2..0.4).contains(&s) {
                    40.0 * (s - 0.2).powi(2)
                } else if s >= 0.4 {
                    1.6 + 16.0 * (s - 0.4)
                } else {
                    0.0
                };
                SVector::from_element(s + bend)
            })
            .collect();
        Spline::new(knots, h)
    }

    fn joint_limits() -> [Limits3; 7] {
        [Limits3 { v: 2.0, a: 5.0, j: 10.0 }; 7]
    }

    #[test]
    fn the_straights_run_faster_than_the_bend_and_every_zone_fits_its_speeds() {
        let tool = Limits3 { v: 0.1, a: 0.5, j: 5.0 };
        let spline = bent_spline();
        let zones = zones(&spline, tool, &joint_limits());
        let uniform = scale(&spline.bounds(), tool, &joint_limits());
        assert!(zones.len() >= 2, "{zones:?}");
        let fastest = zones.iter().map(|z| z.limits.v).fold(0.0, f64::max);
        assert!(fastest > 1.5 * tool.v * uniform, "fastest {fastest}, uniform {}", tool.v * uniform);
        assert_eq!(zones[0].start, 0.0);
        assert!((zones.last().unwrap().end - spline.length()).abs() < 1e-12);
        assert_eq!((zones[0].entry_speed, zones.last().unwrap().exit_speed), (0.0, 0.0));
        for pair in zones.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
            assert_eq!(pair[0].exit_speed, pair[1].entry_speed);
        }
        for z in &zones {
            // Each zone keeps its own intervals' joints within their limits...
            let first = (z.start / spline.spacing()).round() as usize;
            let last = (z.end / spline.spacing()).round() as usize;
            let l = (first..last)
                .map(|i| scale(&spline.interval_bounds(i), tool, &joint_limits()))
                .fold(f64::INFINITY, f64::min);
            assert!(z.limits.v <= tool.v * l * (1.0 + 1e-9), "{z:?} against λ {l}");
            // ... and has room for its change of speed.
            assert!(z.entry_speed <= z.limits.v && z.exit_speed <= z.limits.v, "{z:?}");
            let d = speed_change_distance(z.entry_speed, z.exit_speed, z.limits.a, z.limits.j);
            assert!(d <= z.end - z.start, "{z:?} needs {d} m");
        }
    }

    #[test]
    fn a_straight_path_is_one_zone_at_the_tools_limits() {
        let h = 0.01;
        let knots: Vec<SVector<f64, 7>> = (0..=30).map(|i| SVector::from_element(i as f64 * h)).collect();
        let tool = Limits3 { v: 0.1, a: 0.5, j: 5.0 };
        let zones = zones(&Spline::new(knots, h), tool, &joint_limits());
        assert_eq!(zones.len(), 1, "{zones:?}");
        assert_eq!(zones[0].limits, tool);
    }

    #[test]
    fn the_distance_of_a_change_of_speed_is_the_jerk_limited_one() {
        // Jerk-limited throughout (Δv·j < a²): T = 2√(Δv/j).
        let d = speed_change_distance(0.0, 0.02, 0.5, 5.0);
        assert!((d - 0.01 * 2.0 * (0.02f64 / 5.0).sqrt()).abs() < 1e-15);
        // With a plateau of acceleration: T = Δv/a + a/j.
        let d = speed_change_distance(0.1, 0.0, 0.5, 5.0);
        assert!((d - 0.05 * (0.2 + 0.1)).abs() < 1e-15);
        assert_eq!(speed_change_distance(0.3, 0.0, 1.0, 4.0), speed_change_distance(0.0, 0.3, 1.0, 4.0));
    }
}
