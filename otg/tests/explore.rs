mod common;
use common::*;

#[test]
fn explore() {
    let mut rs = RsRuckig::new();
    let mut cpp = CppRuckig::new();
    for kind in [Kind::ToRest, Kind::StateToState, Kind::LowJerk, Kind::OutsideLimits, Kind::Degenerate] {
        let mut rng = Rng::new(1);
        let (mut ok, mut err, mut mismatch, mut ref_fail) = (0, 0, 0, 0);
        let mut shown = 0;
        for _ in 0..2000 {
            let p = problem(&mut rng, kind);
            let reference = cpp.duration(&p).or_else(|| rs.duration(&p));
            let mine = ours(&p);
            match (&mine, reference) {
                (Ok(t), Some(r)) => {
                    if (t.duration - r).abs() > 1e-6 * r.max(1e-3) {
                        mismatch += 1;
                        if shown < 3 { shown += 1; println!("{kind:?} mismatch ours {} ref {} {:?}", t.duration, r, p); }
                    } else { ok += 1; }
                }
                (Err(e), Some(_)) => { err += 1; if shown < 3 { shown += 1; if let otg::OtgError::NoProfile{dof,..} = e { println!("{kind:?} error {e} lim {:?}", p.limits[*dof]); } else { println!("{kind:?} error {e}"); } } }
                (_, None) => { ref_fail += 1; if ref_fail < 3 { println!("ref fail: {:?}", rs.error(&p)); } }
            }
        }
        println!("{kind:?}: ok {ok} mismatch {mismatch} ours-failed {err} reference-failed {ref_fail}");
    }
}
