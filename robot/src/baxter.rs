//! The Baxter robot's URDF as shipped in `robot/urdf/` (Rethink Robotics, BSD 3-Clause;
//! see robot/urdf/README.md), and its two 7-joint arms.

use crate::chain::Chain;
use crate::error::ModelError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// The URDF text, built into the binary.
pub const URDF: &str = include_str!("../urdf/baxter.urdf");
/// Its name in errors.
pub const URDF_FILE: &str = "robot/urdf/baxter.urdf";

/// [`URDF`] parsed, once per process: parsing it took a tenth of a short plan's time when
/// every planning world (one per thread and particle) parsed it twice.
pub fn parsed() -> Result<&'static urdf_rs::Robot, ModelError> {
    static PARSED: std::sync::OnceLock<Result<urdf_rs::Robot, ModelError>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| crate::chain::parse_urdf(URDF, URDF_FILE)).as_ref().map_err(Clone::clone)
}

/// Tool offsets beyond `{side}_hand` along its z axis: the shipped URDF's placeholder
/// gripper frame, and the electric gripper with its extended narrow fingers.
pub const SHIPPED_GRIPPER: f64 = 0.025;
pub const ELECTRIC_GRIPPER: f64 = 0.1577;

/// Which arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// The arm `base` → `{side}_hand`, with the tool `offset` metres further along the hand's
/// z axis (`SHIPPED_GRIPPER` gives the URDF's `{side}_gripper` frame).
pub fn arm(side: Side, offset: f64) -> Result<Chain<7>, ModelError> {
    let tool = Isometry3::from_parts(Translation3::new(0.0, 0.0, offset), UnitQuaternion::identity());
    Chain::from_urdf(parsed()?, URDF_FILE, "base", &format!("{}_hand", side.name()), tool)
}

/// The gripper level at height `z` with its fingers pointing along `yaw` (0: +x, into the
/// shelf) and opening sideways: the tool's z along the heading, its x pointing down. The
/// pose every push is made in.
pub fn level_pose(tip: [f64; 2], z: f64, yaw: f64) -> Isometry3<f64> {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let level = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[-Vector3::z(), Vector3::y(), Vector3::x()]));
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw) * level;
    Isometry3::from_parts(Translation3::new(tip[0], tip[1], z), UnitQuaternion::from_rotation_matrix(&r))
}

/// How far out (x) the arm reaches with the gripper level at height `z`, for each `y`:
/// the largest x in `[near, far]` (to 5 mm) whose pose IK solves, found by bisection from
/// `near` (which must be reachable, else the entry is `near`), each solve seeded with the
/// previous one's joints.
pub fn level_reach(chain: &Chain<7>, z: f64, ys: &[f64], near: f64, far: f64) -> Vec<[f64; 2]> {
    use crate::ik::IkOptions;
    let options = IkOptions { time_budget: std::time::Duration::from_millis(10), ..IkOptions::default() };
    let mut seed = nalgebra::SVector::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]);
    ys.iter()
        .map(|&y| {
            let (mut lo, mut hi) = (near, far);
            let solve = |x: f64, seed: &mut nalgebra::SVector<f64, 7>| match chain.inverse(
                &level_pose([x, y], z, 0.0),
                seed,
                &options,
            ) {
                Ok(s) => {
                    *seed = s.joints;
                    true
                }
                Err(_) => false,
            };
            if solve(hi, &mut seed) {
                return [y, hi];
            }
            if !solve(lo, &mut seed) {
                return [y, near];
            }
            while hi - lo > 0.005 {
                let mid = (lo + hi) / 2.0;
                if solve(mid, &mut seed) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            [y, lo]
        })
        .collect()
}
