use otg::{Limits, State};
#[test]
fn debug_one() {
    let s0 = State::new(-2.6042388411265414, -1.5395020753014816, -0.04905837588555073);
    let tg = State::new(-2.511512075979235, 0.0, 0.0);
    let lim = Limits::symmetric(2.0424035285926663, 6.615129375260748, 41.53888845607413);
    let ex = otg::step1::extremals(s0, tg, &lim);
    println!("{:?}", &ex.durations[..ex.len]);
    otg::step1::debug_candidates(s0, tg, &lim);
}
