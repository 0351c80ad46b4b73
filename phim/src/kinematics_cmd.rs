//! `phim fk` and `phim ik`: forward and inverse kinematics of a 7-joint arm from a URDF.

use crate::Failure;
use clap::Args;
use nalgebra::{Isometry3, Quaternion, SVector, Translation3, UnitQuaternion};
use robot::ik::IkOptions;
use robot::Chain;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Args)]
pub struct ArmArgs {
    /// The URDF; default: the Baxter URDF shipped in robot/urdf/.
    #[arg(long, value_name = "FILE")]
    pub urdf: Option<PathBuf>,
    /// The chain's base link.
    #[arg(long, default_value = "base", value_name = "LINK")]
    pub base: String,
    /// The chain's tip link, e.g. right_hand or left_gripper.
    #[arg(long, value_name = "LINK")]
    pub tip: String,
    /// A tool offset beyond the tip link along its z axis (m), e.g. 0.1577 for Baxter's
    /// electric gripper beyond `{side}_hand`.
    #[arg(long, default_value_t = 0.0, value_name = "M")]
    pub tool: f64,
}

#[derive(Args)]
#[command(after_help = "Example:\n  phim fk --tip right_gripper --joints 0,-0.55,0,0.75,0,1.26,0 --json")]
pub struct FkArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// The 7 joint values, comma-separated (rad).
    #[arg(long, value_name = "Q1,...,Q7", allow_hyphen_values = true)]
    pub joints: String,
    /// Print JSON: position [x,y,z], quaternion [x,y,z,w].
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
#[command(after_help = "Exit status: 0 with a solution, 1 when the pose is unreachable, 2 on bad input.\n\n\
    Example:\n  phim ik --tip right_gripper --pose 0.7,-0.4,0.1,0,1,0,0 --json")]
pub struct IkArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// The tip's target pose: position and unit quaternion.
    #[arg(long, value_name = "X,Y,Z,QX,QY,QZ,QW", allow_hyphen_values = true)]
    pub pose: String,
    /// Joints to start from (the current ones); default: the middle of each range.
    #[arg(long, value_name = "Q1,...,Q7", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Leave the rotation about the world z axis free.
    #[arg(long)]
    pub free_yaw: bool,
    /// Time budget (ms).
    #[arg(long, default_value_t = 5.0, value_name = "MS")]
    pub budget: f64,
    /// Print JSON: joints, position_error, rotation_error, iterations, attempts, micros.
    #[arg(long)]
    pub json: bool,
}

fn numbers<const K: usize>(text: &str, what: &str) -> Result<[f64; K], Failure> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| Failure(format!("{what}: `{text}` must be {K} finite numbers, comma-separated")))?;
    values.try_into().map_err(|v: Vec<f64>| Failure(format!("{what}: {} numbers given, {K} expected", v.len())))
}

fn load(arm: &ArmArgs) -> Result<Chain<7>, Failure> {
    if !arm.tool.is_finite() {
        return Err(Failure("--tool must be finite".into()));
    }
    let tool = Isometry3::from_parts(Translation3::new(0.0, 0.0, arm.tool), UnitQuaternion::identity());
    Ok(match &arm.urdf {
        Some(path) => Chain::from_urdf_file(path, &arm.base, &arm.tip, tool)?,
        None => Chain::from_urdf_str(robot::baxter::URDF, "robot/urdf/baxter.urdf", &arm.base, &arm.tip, tool)?,
    })
}

pub fn fk(args: &FkArgs) -> Result<(), Failure> {
    let chain = load(&args.arm)?;
    let q = SVector::from(numbers::<7>(&args.joints, "--joints")?);
    if let Some(j) = chain.joints.iter().zip(q.iter()).find(|(j, &v)| v < j.lower || v > j.upper) {
        eprintln!("warning: joint {} = {} is outside its limits [{}, {}]", j.0.name, j.1, j.0.lower, j.0.upper);
    }
    let pose = chain.pose(&q);
    let (p, r) = (pose.translation.vector, pose.rotation);
    if args.json {
        println!("{}", serde_json::json!({ "position": [p.x, p.y, p.z], "quaternion": [r.i, r.j, r.k, r.w] }));
    } else {
        println!(
            "{} in {}: position ({:.6}, {:.6}, {:.6}) m, quaternion (x {:.6}, y {:.6}, z {:.6}, w {:.6})",
            chain.tip, chain.base, p.x, p.y, p.z, r.i, r.j, r.k, r.w
        );
    }
    Ok(())
}

/// Ok(true) when solved.
pub fn ik(args: &IkArgs) -> Result<bool, Failure> {
    let chain = load(&args.arm)?;
    let [x, y, z, qx, qy, qz, qw] = numbers::<7>(&args.pose, "--pose")?;
    let quaternion = Quaternion::new(qw, qx, qy, qz);
    if quaternion.norm() < 1e-9 {
        return Err(Failure("--pose: the quaternion is zero".into()));
    }
    let target = Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_quaternion(quaternion));
    let seed = match &args.seed {
        Some(s) => SVector::from(numbers::<7>(s, "--seed")?),
        None => SVector::from_fn(|i, _| {
            let j = &chain.joints[i];
            if j.lower.is_finite() && j.upper.is_finite() {
                (j.lower + j.upper) / 2.0
            } else {
                0.0
            }
        }),
    };
    // At most an hour: a Duration holds no more than 2^64 s, and no IK needs more.
    if !(args.budget.is_finite() && args.budget > 0.0 && args.budget <= 3.6e6) {
        return Err(Failure(format!("--budget {:?} must be a positive number of ms, at most 3600000", args.budget)));
    }
    let options = IkOptions {
        free_yaw: args.free_yaw,
        time_budget: Duration::from_secs_f64(args.budget / 1e3),
        ..IkOptions::default()
    };
    match chain.inverse(&target, &chain.clamp_to_limits(seed), &options) {
        Ok(s) => {
            if args.json {
                println!(
                    "{}",
                    serde_json::json!({
                        "joints": s.joints.as_slice(), "position_error": s.position_error, "rotation_error": s.rotation_error,
                        "iterations": s.iterations, "attempts": s.attempts, "micros": s.elapsed.as_secs_f64() * 1e6,
                    })
                );
            } else {
                let names: Vec<String> =
                    chain.joints.iter().zip(s.joints.iter()).map(|(j, v)| format!("{} {v:.6}", j.name)).collect();
                println!("{}", names.join(", "));
                println!(
                    "residual {:.2e} m, {:.2e} rad; {} iterations, {} attempt(s), {:.1} µs",
                    s.position_error,
                    s.rotation_error,
                    s.iterations,
                    s.attempts,
                    s.elapsed.as_secs_f64() * 1e6
                );
            }
            Ok(true)
        }
        Err(e) => {
            eprintln!("unreachable: {e}");
            Ok(false)
        }
    }
}
