//! Problems from a state on a time-optimal brake to the point where it comes to rest: what
//! a hold asks of the generator in every cycle of its stop (the executor's brake along a
//! path, the Baxter bridge's brake when the executor falls silent). Each such state lies on
//! the switching curve, where every phase of the profile but one ramp vanishes; before
//! `step1`'s one-ramp shape, such problems found no profile (a Ctrl-C on the bridge hit one:
//! from v −0.004, a +0.29 rad/s²).

use otg::{Halt, Limits, Problem, State, Trajectory};

fn seeded(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// The state the bridge's brake met, exactly.
#[test]
fn the_state_a_ctrl_c_met_has_its_one_ramp_profile() {
    let from = State::new(1.683769402009163, -0.004134119218639959, 0.28754544749091926);
    let to = State::new(1.683729777103806, 0.0, 0.0);
    let t = Trajectory::calculate(&Problem::new([from], [to], [Limits::symmetric(0.75, 2.0, 10.0)])).unwrap();
    assert!((t.duration - 0.28754544749091926 / 10.0).abs() < 1e-12, "{}", t.duration);
}

/// From 2,000 seeded states within the limits, ten states along each one's brake: the
/// problem from each to the brake's rest has a profile, as long as what is left of the
/// brake (it is time-optimal: nothing reaches rest sooner), to 1 µs. (A state sampled off
/// the brake is off the switching curve by its rounding; the profile found then is another
/// shape's at its border, up to 0.1 µs longer.)
#[test]
fn every_state_of_a_brake_reaches_its_rest_in_what_is_left_of_the_brake() {
    let limits = Limits::symmetric(1.5, 2.0, 10.0);
    let mut seed = 0x006b_7261_6b65_u64;
    let mut solved = 0;
    let mut worst: f64 = 0.0;
    for _ in 0..2_000 {
        let start = State::new(
            seeded(&mut seed) * 2.0 - 1.0,
            (seeded(&mut seed) * 2.0 - 1.0) * 1.5,
            (seeded(&mut seed) * 2.0 - 1.0) * 2.0,
        );
        let halt = Halt::new(start, &limits);
        let rest = State::new(halt.rest(), 0.0, 0.0);
        for k in 0..10 {
            let t = halt.duration * k as f64 / 10.0;
            let at = halt.at(t);
            let problem = Problem::new([at], [rest], [limits]);
            let trajectory = Trajectory::calculate(&problem)
                .unwrap_or_else(|e| panic!("from {at:?} ({k}/10 into the brake of {start:?}): {e}"));
            let left = halt.duration - t;
            assert!(
                (trajectory.duration - left).abs() < 1e-6,
                "from {at:?}: {} s, the brake {left} s",
                trajectory.duration
            );
            worst = worst.max((trajectory.duration - left).abs());
            solved += 1;
        }
    }
    assert_eq!(solved, 20_000);
    println!("largest difference from the brake's time: {worst:.3e} s");
}
