//! A serial kinematic chain read from a URDF: the moving joints between a base link and a
//! tip link, with the fixed joints folded into their neighbours' transforms.
//!
//! The chain has exactly `N` moving joints (revolute, continuous or prismatic), so that
//! forward kinematics, Jacobians and IK work on fixed-size nalgebra types and allocate
//! nothing. Frames follow the URDF: joint k's frame is its parent link's frame moved by
//! its `<origin>` (rpy applied as Rz·Ry·Rx), then by the joint's motion about its axis.

use crate::error::ModelError;
use nalgebra::{Isometry3, SVector, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

/// How a moving joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Revolute,
    /// A revolute joint without position limits.
    Continuous,
    Prismatic,
}

/// One moving joint of the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// From the previous moving joint's frame (or the base) to this joint's frame at zero,
    /// with every fixed joint in between folded in.
    pub origin: Isometry3<f64>,
    pub axis: Unit<Vector3<f64>>,
    /// Position limits (rad or m); ±∞ for a continuous joint.
    pub lower: f64,
    pub upper: f64,
    /// Velocity limit (rad/s or m/s) and effort limit.
    pub velocity: f64,
    pub effort: f64,
}

/// A serial chain of `N` moving joints from a base link to a tip frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain<const N: usize> {
    pub base: String,
    pub tip: String,
    pub joints: [Joint; N],
    /// From the last moving joint's frame to the tip frame: the fixed joints after it and
    /// the tool offset.
    pub tip_offset: Isometry3<f64>,
}

/// The URDF rule for an `<origin>`: translate by xyz, rotate by roll, pitch, yaw about
/// the fixed x, y, z axes (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
pub fn origin_transform(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl<const N: usize> Chain<N> {
    /// Reads the chain `base` → `tip` from a URDF file; `tool` is appended after the tip
    /// link (e.g. the gripper's finger length beyond `right_hand`).
    pub fn from_urdf_file(
        path: &std::path::Path,
        base: &str,
        tip: &str,
        tool: Isometry3<f64>,
    ) -> Result<Chain<N>, ModelError> {
        let file = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| ModelError::Io { file: file.clone(), message: e.to_string() })?;
        Chain::from_urdf_str(&text, &file, base, tip, tool)
    }

    /// Reads the chain from URDF text; `file` names it in errors.
    pub fn from_urdf_str(
        text: &str,
        file: &str,
        base: &str,
        tip: &str,
        tool: Isometry3<f64>,
    ) -> Result<Chain<N>, ModelError> {
        Chain::from_urdf(&parse_urdf(text, file)?, file, base, tip, tool)
    }

    /// The chain `base` → `tip` of an already parsed URDF (named `file` in errors), as
    /// [`Chain::from_urdf_str`]: for a robot whose text is read once and its chains and
    /// bodies built many times (every planning world builds one).
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        file: &str,
        base: &str,
        tip: &str,
        tool: Isometry3<f64>,
    ) -> Result<Chain<N>, ModelError> {
        let f = || file.to_string();
        for link in [base, tip] {
            if !robot.links.iter().any(|l| l.name == link) {
                return Err(ModelError::MissingLink { file: f(), link: link.to_string() });
            }
        }
        let path = joint_path(robot, file, base, tip)?;

        let mut joints: Vec<Joint> = Vec::with_capacity(N);
        let mut pending = Isometry3::identity();
        for j in path {
            let (xyz, rpy) = (*j.origin.xyz, *j.origin.rpy);
            if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
                return Err(ModelError::NotFinite { file: f(), joint: j.name.clone(), field: "origin" });
            }
            let origin = pending * origin_transform(xyz, rpy);
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending = origin;
                    continue;
                }
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        file: f(),
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            joints.push(moving_joint(j, kind, origin, file)?);
            pending = Isometry3::identity();
        }
        let found = joints.len();
        let joints: [Joint; N] = joints.try_into().map_err(|_| ModelError::JointCount {
            file: f(),
            base: base.into(),
            tip: tip.into(),
            expected: N,
            found,
        })?;
        Ok(Chain { base: base.into(), tip: tip.into(), joints, tip_offset: pending * tool })
    }

    /// The joints' limits as vectors.
    pub fn limits(&self) -> (nalgebra::SVector<f64, N>, nalgebra::SVector<f64, N>) {
        (
            nalgebra::SVector::from_fn(|i, _| self.joints[i].lower),
            nalgebra::SVector::from_fn(|i, _| self.joints[i].upper),
        )
    }

    /// Whether every joint value is within its limits (to `tolerance`).
    pub fn within_limits(&self, q: &nalgebra::SVector<f64, N>, tolerance: f64) -> bool {
        self.joints.iter().zip(q.iter()).all(|(j, &v)| v >= j.lower - tolerance && v <= j.upper + tolerance)
    }
}

impl<const N: usize> Chain<N> {
    /// `q` with every joint clamped into its limits.
    pub fn clamp_to_limits(&self, q: SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| q[i].clamp(self.joints[i].lower, self.joints[i].upper))
    }
}

/// The URDF `text` (named `file` in errors), parsed.
pub fn parse_urdf(text: &str, file: &str) -> Result<urdf_rs::Robot, ModelError> {
    // urdf-rs accepts some non-URDF XML silently: require a <robot> root first.
    if !text.contains("<robot") {
        return Err(ModelError::NotUrdf { file: file.to_string(), message: "no <robot> element".into() });
    }
    urdf_rs::read_from_string(text).map_err(|e| ModelError::NotUrdf { file: file.to_string(), message: e.to_string() })
}

/// The joints from `base` down to `tip`: walks up from the tip through each link's one
/// parent joint.
fn joint_path<'a>(
    robot: &'a urdf_rs::Robot,
    file: &str,
    base: &str,
    tip: &str,
) -> Result<Vec<&'a urdf_rs::Joint>, ModelError> {
    let f = || file.to_string();
    let mut path = Vec::new();
    let mut at = tip.to_string();
    while at != base {
        let parents: Vec<&urdf_rs::Joint> = robot.joints.iter().filter(|j| j.child.link == at).collect();
        match parents.len() {
            0 => return Err(ModelError::NoChain { file: f(), base: base.into(), tip: tip.into() }),
            1 => {}
            n => return Err(ModelError::NotATree { file: f(), link: at, parents: n }),
        }
        path.push(parents[0]);
        at = parents[0].parent.link.clone();
        if path.len() > robot.joints.len() {
            return Err(ModelError::NotATree { file: f(), link: at, parents: 1 });
        }
    }
    path.reverse();
    Ok(path)
}

/// A moving joint of the chain: its axis (finite, not zero) and its limits (finite and
/// ordered; a continuous joint has none).
fn moving_joint(j: &urdf_rs::Joint, kind: JointKind, origin: Isometry3<f64>, file: &str) -> Result<Joint, ModelError> {
    let f = || file.to_string();
    let axis = *j.axis.xyz;
    if axis.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::NotFinite { file: f(), joint: j.name.clone(), field: "axis" });
    }
    let axis = Unit::try_new(Vector3::from(axis), 1e-12).ok_or(ModelError::ZeroAxis {
        file: f(),
        joint: j.name.clone(),
        axis,
    })?;
    let l = &j.limit;
    let (lower, upper) = match kind {
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (l.lower, l.upper),
    };
    let missing =
        (l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0) || !lower.is_finite() && kind != JointKind::Continuous;
    if missing || !(l.velocity.is_finite() && l.velocity > 0.0) || lower > upper {
        if [l.lower, l.upper, l.velocity].iter().any(|v| v.is_nan()) {
            return Err(ModelError::NotFinite { file: f(), joint: j.name.clone(), field: "limit" });
        }
        return Err(ModelError::JointWithoutLimits { file: f(), joint: j.name.clone() });
    }
    Ok(Joint { name: j.name.clone(), kind, origin, axis, lower, upper, velocity: l.velocity, effort: l.effort })
}
