//! Seeded random problems and the reference implementations, shared by the tests and the
//! benchmark (`#[path]`-included there).

#![allow(dead_code)]

use otg::{Limits, Problem, State, Trajectory};

pub const DOF: usize = 7;

/// Both references' inputs have the same field names (Vec in one, an array-or-vec in the other).
macro_rules! fill_input {
    ($input:expr, $p:expr) => {
        for k in 0..DOF {
            let (s, t, l) = ($p.current[k], $p.target[k], &$p.limits[k]);
            $input.current_position[k] = s.p;
            $input.current_velocity[k] = s.v;
            $input.current_acceleration[k] = s.a;
            $input.target_position[k] = t.p;
            $input.target_velocity[k] = t.v;
            $input.target_acceleration[k] = t.a;
            $input.max_velocity[k] = l.v_max;
            $input.max_acceleration[k] = l.a_max;
            $input.max_jerk[k] = l.j_max;
        }
    };
}

/// SplitMix64: the same problems on every machine.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }
}

/// Kinds of problem the tests draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Start anywhere within the limits, target at rest.
    ToRest,
    /// Start and target anywhere within the limits (moving targets).
    StateToState,
    /// As `StateToState` with jerk limits 10–100 times lower (long, jerk-dominated motions).
    LowJerk,
    /// Start outside the velocity or acceleration limits: braked first.
    OutsideLimits,
    /// Zero distances, tiny limits, huge jerk, targets on a limit.
    Degenerate,
}

pub fn limits(rng: &mut Rng, kind: Kind, asymmetric: bool) -> Limits {
    let v = rng.uniform(0.3, 3.0);
    let a = rng.uniform(0.5, 8.0);
    let mut j = rng.uniform(2.0, 60.0);
    if kind == Kind::LowJerk {
        j = rng.uniform(0.05, 1.0);
    }
    if asymmetric {
        Limits { v_max: v, v_min: -rng.uniform(0.3, 3.0), a_max: a, a_min: -rng.uniform(0.5, 8.0), j_max: j }
    } else {
        Limits::symmetric(v, a, j)
    }
}

/// A start (`arriving` false) whose acceleration can still be turned around inside the
/// velocity limits, or a target (`arriving` true) that can be arrived at from inside them.
fn state_within(rng: &mut Rng, lim: &Limits, p: f64, arriving: bool) -> State {
    let a = rng.uniform(lim.a_min, lim.a_max) * 0.9;
    let reserve = a * a / (2.0 * lim.j_max);
    let (lo, hi) =
        if (a > 0.0) != arriving { (lim.v_min, lim.v_max - reserve) } else { (lim.v_min + reserve, lim.v_max) };
    let v = if lo < hi { rng.uniform(lo, hi) } else { 0.0 };
    let a = if lo < hi { a } else { 0.0 };
    State::new(p, v, a)
}

pub fn problem(rng: &mut Rng, kind: Kind) -> Problem<DOF> {
    // A quarter of the problems have asymmetric limits (the C++ wrapper compares the rest).
    let asymmetric = rng.chance(0.25);
    problem_with(rng, kind, asymmetric)
}

pub fn problem_with(rng: &mut Rng, kind: Kind, asymmetric: bool) -> Problem<DOF> {
    let mut current = [State::default(); DOF];
    let mut target = [State::default(); DOF];
    let mut lims = [Limits::symmetric(1.0, 1.0, 1.0); DOF];
    for d in 0..DOF {
        let lim = limits(rng, kind, asymmetric);
        lims[d] = lim;
        let (p0, pf) = (rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        match kind {
            Kind::ToRest => {
                current[d] = state_within(rng, &lim, p0, false);
                target[d] = State::new(pf, 0.0, 0.0);
            }
            Kind::StateToState | Kind::LowJerk => {
                current[d] = state_within(rng, &lim, p0, false);
                target[d] = state_within(rng, &lim, pf, true);
            }
            Kind::OutsideLimits => {
                let v = rng.uniform(1.0, 2.0) * if rng.chance(0.5) { lim.v_max } else { lim.v_min };
                let a = rng.uniform(-1.5, 1.5) * lim.a_max;
                current[d] = State::new(p0, v, a);
                target[d] = if rng.chance(0.5) { State::new(pf, 0.0, 0.0) } else { state_within(rng, &lim, pf, true) };
            }
            Kind::Degenerate => match rng.next_u64() % 5 {
                0 => {
                    current[d] = State::new(p0, 0.0, 0.0);
                    target[d] = current[d];
                }
                1 => {
                    lims[d] = Limits::symmetric(1e-3, 1e-3, 1e-3);
                    current[d] = State::new(p0, 0.0, 0.0);
                    target[d] = State::new(p0 + rng.uniform(-1e-3, 1e-3), 0.0, 0.0);
                }
                2 => {
                    lims[d].j_max = 1e6;
                    current[d] = state_within(rng, &lims[d], p0, false);
                    target[d] = State::new(pf, 0.0, 0.0);
                }
                3 => {
                    current[d] = State::new(p0, 0.0, 0.0);
                    target[d] = State::new(pf, lim.v_max, 0.0);
                }
                _ => {
                    current[d] = State::new(p0, 0.0, 0.0);
                    target[d] = State::new(p0 + rng.uniform(-1e-9, 1e-9), 0.0, 0.0);
                }
            },
        }
    }
    Problem::new(current, target, lims)
}

/// A seeded chain: start and target (moving in one of three), 1–6 waypoints, on a line
/// between them in every other chain, anywhere otherwise.
pub fn waypoint_chain(rng: &mut Rng, i: usize) -> ([State; DOF], Vec<[f64; DOF]>, [State; DOF], [Limits; DOF]) {
    let asymmetric = i % 4 == 3;
    let limits: [Limits; DOF] = std::array::from_fn(|_| limits(rng, Kind::StateToState, asymmetric));
    let a: [f64; DOF] = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
    let b: [f64; DOF] = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
    let count = 1 + (rng.next_u64() % 6) as usize;
    let waypoints = (1..=count)
        .map(|w| {
            if i.is_multiple_of(2) {
                let t = w as f64 / (count + 1) as f64;
                std::array::from_fn(|d| a[d] + t * (b[d] - a[d]))
            } else {
                std::array::from_fn(|_| rng.uniform(-2.0, 2.0))
            }
        })
        .collect();
    let moving = i.is_multiple_of(3);
    let current = std::array::from_fn(|d| {
        let v = if moving { 0.3 * limits[d].v_max } else { 0.0 };
        State::new(a[d], v, 0.0)
    });
    let target = b.map(|p| State::new(p, 0.0, 0.0));
    (current, waypoints, target, limits)
}

/// Ruckig, the official C++ library through its cxx wrapper (which has no asymmetric
/// limits: such problems return `None`).
pub struct CppRuckig {
    otg: ruckig::Ruckig,
    input: ruckig::InputParameter,
    trajectory: ruckig::Trajectory,
}

impl CppRuckig {
    pub fn new() -> Self {
        Self {
            otg: ruckig::Ruckig::new_direct_and_offline(DOF),
            input: ruckig::InputParameter::new(DOF),
            trajectory: ruckig::Trajectory::new_direct(DOF),
        }
    }

    /// Sets the problem (outside the timed call: the wrapper copies vectors).
    pub fn set(&mut self, p: &Problem<DOF>) -> bool {
        if p.limits.iter().any(|l| l.v_min != -l.v_max || l.a_min != -l.a_max) {
            return false;
        }
        fill_input!(self.input, p);
        true
    }

    /// The duration of the problem last set.
    pub fn calculate(&mut self) -> Option<f64> {
        let result = self.otg.calculate(&mut self.input, &mut self.trajectory);
        matches!(result, ruckig::Result::Working | ruckig::Result::Finished).then(|| self.trajectory.get_duration())
    }

    pub fn duration(&mut self, p: &Problem<DOF>) -> Option<f64> {
        if !self.set(p) {
            return None;
        }
        self.calculate()
    }
}

/// rsruckig's duration (the pure-Rust port).
pub struct RsRuckig {
    otg: rsruckig::prelude::Ruckig<DOF, rsruckig::prelude::ThrowErrorHandler>,
    input: rsruckig::prelude::InputParameter<DOF>,
    trajectory: rsruckig::prelude::Trajectory<DOF>,
}

impl RsRuckig {
    pub fn new() -> Self {
        use rsruckig::prelude::*;
        Self { otg: Ruckig::new(None, 0.001), input: InputParameter::new(None), trajectory: Trajectory::new(None) }
    }

    pub fn duration(&mut self, p: &Problem<DOF>) -> Option<f64> {
        fill_input!(self.input, p);
        let asymmetric = p.limits.iter().any(|l| l.v_min != -l.v_max || l.a_min != -l.a_max);
        if asymmetric {
            let mut vmin = rsruckig::prelude::DataArrayOrVec::<f64, DOF>::new(None, 0.0);
            let mut amin = rsruckig::prelude::DataArrayOrVec::<f64, DOF>::new(None, 0.0);
            for k in 0..DOF {
                vmin[k] = p.limits[k].v_min;
                amin[k] = p.limits[k].a_min;
            }
            self.input.min_velocity = Some(vmin);
            self.input.min_acceleration = Some(amin);
        } else {
            self.input.min_velocity = None;
            self.input.min_acceleration = None;
        }
        match self.otg.calculate(&self.input, &mut self.trajectory) {
            Ok(_) => Some(self.trajectory.get_duration()),
            Err(_) => None,
        }
    }
}

impl RsRuckig {
    pub fn error(&mut self, p: &Problem<DOF>) -> String {
        self.duration(p);
        format!("{:?}", self.otg.calculate(&self.input, &mut self.trajectory))
    }
}

pub fn ours(p: &Problem<DOF>) -> Result<Trajectory<DOF>, otg::OtgError> {
    Trajectory::calculate(p)
}
