//! The arm's pushing body: the parts of the arm that come down among the objects during a
//! push — the forearm, wrist and hand links' collision shapes from the URDF, the gripper's
//! body and its two fingers — as simple convex shapes, placed by forward kinematics.
//!
//! One definition serves the planner's world (which places the body along a planned
//! motion) and the twin (which places it where the commanded joints put the arm), so that
//! for the same joints both worlds hold the same bodies at the same poses.
//!
//! The links are those whose nearest moving ancestor is one of the chain's joints from
//! `first_joint` on (the Baxter's w0: the upper forearm and everything below it), with the
//! fixed joints in between folded in. Their `<collision>` cylinders, boxes and spheres are
//! taken as they are (meshes are skipped: Baxter's collision model has none). The gripper
//! is not in the shipped URDF: [`Gripper`] describes it in the tool frame.

use crate::chain::{origin_transform, Chain};
use crate::error::ModelError;
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion};

/// A convex part's shape in its own frame. (The physics world has a shape type of its
/// own, as it links no robot model; `motion::arm_world` maps one onto the other.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PartShape {
    /// A box of these half extents.
    Box {
        half: [f64; 3],
    },
    /// A cylinder along the part's z axis.
    Cylinder {
        radius: f64,
        half_length: f64,
    },
    Ball {
        radius: f64,
    },
}

impl PartShape {
    /// The radius of a sphere about the part's origin that holds it.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            PartShape::Box { half } => (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt(),
            PartShape::Cylinder { radius, half_length } => radius.hypot(half_length),
            PartShape::Ball { radius } => radius,
        }
    }
}

/// What a part moves with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mount {
    /// The child link of the chain's joint with this index.
    Joint(usize),
    /// The tool frame (the chain's tip with its tool offset).
    Tool,
    /// A finger: on the tool frame, off its axis along y by the opening (+1 or −1 side).
    Finger(i8),
}

/// One part: a shape at a fixed pose relative to its mount.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The URDF link it comes from, or `gripper` / `finger`.
    pub name: String,
    pub mount: Mount,
    pub local: Isometry3<f64>,
    pub shape: PartShape,
}

/// A parallel gripper in the tool frame (x down when the gripper is level, y the direction
/// in which the fingers open, z along the fingers): its body between the hand flange and
/// the fingers, and two fingers ending at the tool frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gripper {
    /// Half extents of one finger along the tool's x, y, z.
    pub finger_half: [f64; 3],
    /// Each finger's centre off the tool's axis along y when open; closed, the fingers touch.
    pub open_offset: f64,
    /// Half extents of the gripper's body, which spans from the hand flange (`flange`
    /// metres behind the tool frame along z) to the fingers' base.
    pub body_half_xy: [f64; 2],
    pub flange: f64,
}

impl Gripper {
    /// Rethink's electric gripper with its narrow extended fingers, 0.1577 m from the hand
    /// flange to the finger tips (`baxter::ELECTRIC_GRIPPER`).
    pub const fn electric() -> Gripper {
        Gripper {
            finger_half: [0.04, 0.006, 0.04],
            open_offset: 0.06,
            body_half_xy: [0.035, 0.045],
            flange: crate::baxter::ELECTRIC_GRIPPER,
        }
    }

    /// Whether closing grasps a target whose centre is at `c` in the tool frame: between
    /// the open fingers, along their length, level with them. The twin grasps by this
    /// rule, and the planner checks it before it calls a plan a plan.
    pub fn encloses(&self, c: [f64; 3]) -> bool {
        let between = c[1].abs() < self.open_offset - self.finger_half[1];
        let along = c[2] <= 0.0 && c[2] >= -2.0 * self.finger_half[2];
        let level = c[0].abs() < self.finger_half[0];
        between && along && level
    }

    /// Each finger's centre off the axis for an opening (true: open).
    pub fn finger_offset(&self, open: bool) -> f64 {
        if open {
            self.open_offset
        } else {
            self.finger_half[1]
        }
    }
}

/// The pushing body of one arm.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmBody {
    pub parts: Vec<Part>,
    pub gripper: Gripper,
}

/// Why a body cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BodyError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("{file}: link `{link}`: collision {what} is not finite or not positive")]
    BadGeometry { file: String, link: String, what: &'static str },
    #[error("joint index {first} is beyond the chain's {n} joints")]
    FirstJoint { first: usize, n: usize },
    #[error("gripper: {0}")]
    Gripper(&'static str),
}

impl ArmBody {
    /// The body of `chain` (read from the URDF `text`, named `file` in errors): the
    /// collision shapes of the links that move with joints `first_joint..`, and `gripper`.
    pub fn from_urdf_str<const N: usize>(
        text: &str,
        file: &str,
        chain: &Chain<N>,
        first_joint: usize,
        gripper: Gripper,
    ) -> Result<ArmBody, BodyError> {
        ArmBody::from_urdf(&crate::chain::parse_urdf(text, file)?, file, chain, first_joint, gripper)
    }

    /// The body of `chain` from an already parsed URDF (named `file` in errors), as
    /// [`ArmBody::from_urdf_str`].
    pub fn from_urdf<const N: usize>(
        robot: &urdf_rs::Robot,
        file: &str,
        chain: &Chain<N>,
        first_joint: usize,
        gripper: Gripper,
    ) -> Result<ArmBody, BodyError> {
        if first_joint >= N {
            return Err(BodyError::FirstJoint { first: first_joint, n: N });
        }
        let g = gripper;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(g.finger_half.iter().all(|&v| positive(v))
            && g.body_half_xy.iter().all(|&v| positive(v))
            && positive(g.open_offset)
            && g.flange.is_finite()
            && g.flange > 2.0 * g.finger_half[2])
        {
            return Err(BodyError::Gripper("sizes must be positive, the flange behind the fingers' base"));
        }
        let mut parts = Vec::new();
        for link in &robot.links {
            let Some((joint, fixed)) = mount_of(robot, &link.name, chain) else { continue };
            if joint < first_joint {
                continue;
            }
            for c in &link.collision {
                let bad = |what| BodyError::BadGeometry { file: file.into(), link: link.name.clone(), what };
                let (xyz, rpy) = (*c.origin.xyz, *c.origin.rpy);
                if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
                    return Err(bad("origin"));
                }
                let shape = match &c.geometry {
                    urdf_rs::Geometry::Cylinder { radius, length } if positive(*radius) && positive(*length) => {
                        PartShape::Cylinder { radius: *radius, half_length: length / 2.0 }
                    }
                    urdf_rs::Geometry::Box { size } if size.iter().all(|&v| positive(v)) => {
                        PartShape::Box { half: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0] }
                    }
                    urdf_rs::Geometry::Sphere { radius } if positive(*radius) => PartShape::Ball { radius: *radius },
                    urdf_rs::Geometry::Cylinder { .. } | urdf_rs::Geometry::Box { .. } => {
                        return Err(bad("size"));
                    }
                    urdf_rs::Geometry::Sphere { .. } => return Err(bad("radius")),
                    _ => continue,
                };
                parts.push(Part {
                    name: link.name.clone(),
                    mount: Mount::Joint(joint),
                    local: fixed * origin_transform(xyz, rpy),
                    shape,
                });
            }
        }
        // The gripper's body, from the flange to the fingers' base, and the fingers.
        let base = 2.0 * g.finger_half[2];
        let body_half_z = (g.flange - base) / 2.0;
        parts.push(Part {
            name: "gripper".into(),
            mount: Mount::Tool,
            local: Isometry3::translation(0.0, 0.0, -base - body_half_z),
            shape: PartShape::Box { half: [g.body_half_xy[0], g.body_half_xy[1], body_half_z] },
        });
        for side in [1i8, -1] {
            parts.push(Part {
                name: "finger".into(),
                mount: Mount::Finger(side),
                local: Isometry3::translation(0.0, 0.0, -g.finger_half[2]),
                shape: PartShape::Box { half: g.finger_half },
            });
        }
        Ok(ArmBody { parts, gripper })
    }

    /// The Baxter arm's body below the w0 joint, with the electric gripper.
    pub fn baxter<const N: usize>(chain: &Chain<N>) -> Result<ArmBody, BodyError> {
        ArmBody::from_urdf(crate::baxter::parsed()?, crate::baxter::URDF_FILE, chain, 4, Gripper::electric())
    }

    /// Every part's pose for the joints `q` and the gripper `open` or closed, into `out`
    /// (one per part, in order). Allocation-free.
    pub fn poses<const N: usize>(&self, chain: &Chain<N>, q: &SVector<f64, N>, open: bool, out: &mut [Isometry3<f64>]) {
        let frames = chain.frames(q);
        let tool = frames.last().map_or(chain.tip_offset, |f| f * chain.tip_offset);
        let offset = self.gripper.finger_offset(open);
        for (part, pose) in self.parts.iter().zip(out.iter_mut()) {
            *pose = match part.mount {
                Mount::Joint(k) => frames[k] * part.local,
                Mount::Tool => tool * part.local,
                Mount::Finger(side) => {
                    let across = Isometry3::from_parts(
                        Translation3::new(0.0, side as f64 * offset, 0.0),
                        UnitQuaternion::identity(),
                    );
                    tool * across * part.local
                }
            };
        }
    }
}

/// The chain joint a link moves with, and the link's frame in that joint's child frame
/// (the fixed joints between folded in); None for links that do not move with the chain.
fn mount_of<const N: usize>(robot: &urdf_rs::Robot, link: &str, chain: &Chain<N>) -> Option<(usize, Isometry3<f64>)> {
    let mut fixed = Isometry3::identity();
    let mut at = link.to_string();
    for _ in 0..=robot.joints.len() {
        let parent = robot.joints.iter().find(|j| j.child.link == at)?;
        if let Some(k) = chain.joints.iter().position(|j| j.name == parent.name) {
            return Some((k, fixed));
        }
        if !matches!(parent.joint_type, urdf_rs::JointType::Fixed) {
            return None;
        }
        fixed = origin_transform(*parent.origin.xyz, *parent.origin.rpy) * fixed;
        at = parent.parent.link.clone();
    }
    None
}
