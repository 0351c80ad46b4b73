//! The Baxter URDF with numbers made NaN, infinite, huge or garbage, lines lost, doubled
//! or cut: reading a chain and the arm's body from it never panics, and what it accepts
//! has finite joint axes, origins and limits.

use fuzz_input::{cases, no_panic};
use nalgebra::Isometry3;
use robot::baxter::URDF;
use robot::body::{ArmBody, Gripper};
use robot::Chain;

#[test]
fn a_damaged_urdf_gives_a_chain_and_a_body_or_an_error_naming_the_file() {
    let accepted = no_panic(
        21,
        cases(1_500),
        |m| m.mutate(URDF),
        |text| match Chain::<7>::from_urdf_str(text, "fuzz.urdf", "base", "right_hand", Isometry3::identity()) {
            Ok(chain) => {
                for (k, j) in chain.joints.iter().enumerate() {
                    let (lo, hi) = (j.lower, j.upper);
                    assert!(lo <= hi, "joint {k}: [{lo}, {hi}]");
                    assert!(j.velocity.is_finite() && j.velocity > 0.0, "joint {k} velocity {}", j.velocity);
                }
                let q = nalgebra::SVector::<f64, 7>::zeros();
                let tip = chain.pose(&q).translation.vector;
                assert!(tip.iter().all(|v| v.is_finite()), "FK of an accepted chain is finite: {tip:?}");
                match ArmBody::from_urdf_str(text, "fuzz.urdf", &chain, 4, Gripper::electric()) {
                    Ok(body) => assert!(!body.parts.is_empty(), "a body has parts"),
                    Err(e) => assert!(e.to_string().contains("fuzz.urdf"), "the error names the file: {e}"),
                }
                true
            }
            Err(e) => {
                assert!(e.to_string().contains("fuzz.urdf"), "the error names the file: {e}");
                false
            }
        },
    );
    assert!(accepted > 100, "{accepted} accepted");
}
