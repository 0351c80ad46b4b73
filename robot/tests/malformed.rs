//! URDFs that cannot give a chain: each error names the problem and where.

use nalgebra::Isometry3;
use robot::{Chain, ModelError};

fn chain<const N: usize>(text: &str, base: &str, tip: &str) -> Result<Chain<N>, ModelError> {
    Chain::<N>::from_urdf_str(text, "test.urdf", base, tip, Isometry3::identity())
}

/// A two-joint arm; `limit` is the revolute joints' limit element.
fn arm(limit: &str, origin: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/><link name="upper"/><link name="tool"/><link name="side"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="{origin}" rpy="0 0 0"/><axis xyz="0 0 1"/>{limit}</joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>{limit}</joint>
  <joint name="side_mount" type="fixed"><parent link="base"/><child link="side"/></joint>
</robot>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="10" velocity="2"/>"#;

#[test]
fn a_good_arm_loads_with_its_limits() {
    let c = chain::<2>(&arm(LIMIT, "0 0 0.1"), "base", "tool").unwrap();
    assert_eq!(c.joints[0].name, "shoulder");
    assert_eq!((c.joints[1].lower, c.joints[1].upper, c.joints[1].velocity), (-1.0, 1.0, 2.0));
    let tip = c.pose(&nalgebra::SVector::from([0.0, 0.0]));
    assert!((tip.translation.vector - nalgebra::Vector3::new(0.3, 0.0, 0.1)).norm() < 1e-12);
}

#[test]
fn each_malformed_model_gets_its_error() {
    let good = arm(LIMIT, "0 0 0.1");
    assert!(matches!(chain::<2>("this is not xml", "base", "tool"), Err(ModelError::NotUrdf { .. })));
    assert!(matches!(chain::<2>("<html><body/></html>", "base", "tool"), Err(ModelError::NotUrdf { .. })));
    assert!(matches!(
        chain::<2>("<robot name=\"x\"><link name=\"a\"/><joint>", "base", "tool"),
        Err(ModelError::NotUrdf { .. })
    ));
    assert_eq!(
        chain::<2>(&good, "base", "hand"),
        Err(ModelError::MissingLink { file: "test.urdf".into(), link: "hand".into() })
    );
    assert!(
        matches!(chain::<2>(&good, "side", "tool"), Err(ModelError::NoChain { .. })),
        "tool does not descend from side"
    );
    assert!(
        matches!(chain::<2>(&arm("", "0 0 0.1"), "base", "tool"), Err(ModelError::JointWithoutLimits { joint, .. }) if joint == "shoulder")
    );
    assert!(
        matches!(chain::<2>(&arm(LIMIT, "0 NaN 0.1"), "base", "tool"), Err(ModelError::NotFinite { joint, field: "origin", .. }) if joint == "shoulder")
    );
    assert!(matches!(chain::<7>(&good, "base", "tool"), Err(ModelError::JointCount { expected: 7, found: 2, .. })));
    let floating = good.replace("type=\"revolute\"><parent link=\"upper\"", "type=\"floating\"><parent link=\"upper\"");
    assert!(
        matches!(chain::<2>(&floating, "base", "tool"), Err(ModelError::UnsupportedJoint { joint, .. }) if joint == "elbow")
    );
    let zero_axis = good.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>");
    assert!(matches!(chain::<2>(&zero_axis, "base", "tool"), Err(ModelError::ZeroAxis { .. })));
    let missing =
        Chain::<7>::from_urdf_file(std::path::Path::new("no/such.urdf"), "base", "tool", Isometry3::identity());
    assert!(matches!(missing, Err(ModelError::Io { ref file, .. }) if file == "no/such.urdf"));
    // Every message names the file.
    for e in
        [chain::<2>(&good, "base", "hand").unwrap_err(), chain::<2>(&arm("", "0 0 0"), "base", "tool").unwrap_err()]
    {
        assert!(e.to_string().starts_with("test.urdf: "), "{e}");
    }
}
