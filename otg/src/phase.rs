//! Phase synchronisation: when every degree of freedom's problem is the same problem scaled
//! (distance, start and target velocity and acceleration in one ratio), all follow scaled
//! copies of the slowest one's profile, so a straight line in joint space stays straight.

use crate::block::Block;
use crate::profile::{check, Brake, Profile, Segments};
use crate::state::Limits;
use crate::trajectory::{Problem, Trajectory};

/// The phase-synchronised trajectory, or `None` where it does not apply (not collinear,
/// braking needed, or a scaled copy would break a limit).
pub fn synchronise<const N: usize>(
    problem: &Problem<N>,
    brakes: &[Brake; N],
    blocks: &[Block; N],
    duration: f64,
) -> Option<Trajectory<N>> {
    if brakes.iter().any(|b| b.duration() > 0.0) {
        return None;
    }
    let vector = |d: usize| {
        let (s, t) = (problem.current[d], problem.target[d]);
        [t.p - s.p, s.v, s.a, t.v, t.a]
    };
    // The reference: the degree of freedom whose fastest profile is the synchronised one.
    let reference = (0..N).find(|&d| (blocks[d].t_min - duration).abs() <= 1e-12 * duration.max(1.0))?;
    let r = vector(reference);
    let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        return None;
    }
    let mut profiles = [Profile::default(); N];
    for d in 0..N {
        let v = vector(d);
        let scale = v.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>() / (norm * norm);
        if v.iter().zip(&r).any(|(a, b)| (a - scale * b).abs() > 1e-12 * norm.max(1.0)) {
            return None;
        }
        let fastest = &blocks[reference].fastest;
        let seg = Segments { t: fastest.t, j: fastest.j.map(|j| j * scale) };
        let lim: &Limits = &problem.limits[d];
        let seg = check(problem.current[d], seg, problem.target[d], lim)?;
        profiles[d] = Profile::assemble(problem.current[d], &brakes[d], &seg, problem.target[d]);
    }
    Some(Trajectory { profiles, duration })
}
