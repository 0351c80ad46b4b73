//! Stretching a moving target's profile that never passes zero acceleration: no cruise
//! can stretch it and a lower jerk cannot reach it (its target's acceleration needs the
//! full jerk), so step 2's plateau family must.

use otg::{Limits, State};

/// A degree of freedom from the seeded low-jerk set (#1783, dof 6) that had no
/// synchronised profile before the plateau family: fastest 12.61 s, synchronised 13.46 s.
fn case() -> (State, State, Limits, f64) {
    let s0 = State::new(-0.054658303307145495, 2.7136200090242477, -2.5963815751598105);
    let target = State::new(-1.603030336600906, -0.8551252746634082, -1.8724311281194703);
    let v = 2.777209416305347;
    let a = 2.984506963717736;
    let lim = Limits { v_max: v, v_min: -v, a_max: a, a_min: -a, j_max: 0.6320303977137918 };
    (s0, target, lim, 13.459348736274858)
}

#[test]
fn a_profile_never_at_zero_acceleration_is_stretched_by_a_plateau() {
    let (s0, target, lim, duration) = case();
    let fastest = otg::step1::extremals(s0, target, &lim);
    assert!((fastest.durations[0] - 12.614726503018135).abs() < 1e-9);
    // Slower extremals (blocked intervals) would make 13.46 s unreachable: there are none.
    assert_eq!(fastest.len, 1);
    let seg = otg::step2::fixed_duration(s0, target, duration, &lim).expect("a profile of the synchronised duration");
    assert!((seg.duration() - duration).abs() < 1e-9 * duration, "{}", seg.duration());
    // It ends at the target and keeps every limit, sampled.
    let mut s = s0;
    for k in 0..7 {
        let steps = 200;
        for _ in 0..steps {
            s = s.integrate(seg.t[k] / steps as f64, seg.j[k]);
            assert!(s.v <= lim.v_max + 1e-9 && s.v >= lim.v_min - 1e-9, "{s:?}");
            assert!(s.a <= lim.a_max + 1e-9 && s.a >= lim.a_min - 1e-9, "{s:?}");
        }
        assert!(seg.j[k].abs() <= lim.j_max * (1.0 + 1e-12));
    }
    assert!((s.p - target.p).abs() < 1e-8 && (s.v - target.v).abs() < 1e-8 && (s.a - target.a).abs() < 1e-9, "{s:?}");
}

#[test]
fn longer_stretches_of_the_same_state_are_found_too() {
    let (s0, target, lim, duration) = case();
    for extra in [0.0, 0.2, 0.5, 1.0, 2.0, 4.0] {
        let t = duration + extra;
        let seg = otg::step2::fixed_duration(s0, target, t, &lim).unwrap_or_else(|| panic!("no profile of {t} s"));
        assert!((seg.duration() - t).abs() < 1e-9 * t);
    }
}
