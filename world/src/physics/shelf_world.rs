//! Building the rapier world from a scene, stepping it, and snapshots of its state.

use crate::config::{Config, PusherConfig};
use crate::footprint::Vec2;
use crate::scene::{Object, Scene, Shape, Shelf, Wall};
use rapier3d::prelude::*;
use std::f32::consts::FRAC_PI_2;

/// Why a world could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    #[error("config: {0}")]
    Config(#[from] crate::config::InvalidValue),
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
}

/// A kinematic body added by [`ShelfWorld::add_kinematic`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KinematicId(pub(crate) usize);

/// Shapes of kinematic parts.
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

fn pose_of(position: [f64; 3], rotation: [f64; 4]) -> Pose {
    let q =
        Rotation::from_xyzw(rotation[0] as f32, rotation[1] as f32, rotation[2] as f32, rotation[3] as f32).normalize();
    Pose::from_parts(v3(position[0], position[1], position[2]), q)
}

/// A body of the scene in the rapier world.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    pub id: u32,
    pub handle: RigidBodyHandle,
    /// The z of the centre when resting upright on the table.
    pub rest_z: f64,
    /// The largest distance of its footprint from its centre (a bounding radius).
    pub reach: f64,
}

/// A wall in the rapier world.
#[derive(Clone, Debug)]
pub(crate) struct WallBody {
    pub name: String,
    pub handle: RigidBodyHandle,
    pub half: [f64; 3],
}

/// The physics of one scene: rapier's state plus the handles that name its bodies.
pub struct ShelfWorld {
    pub(crate) physics: PhysicsWorld,
    /// The target first, then the obstacles in scene order.
    pub(crate) objects: Vec<Body>,
    pub(crate) walls: Vec<WallBody>,
    pub(crate) pusher: RigidBodyHandle,
    pub(crate) pusher_collider: ColliderHandle,
    /// The pusher's tip and heading; the stick's pose follows from them.
    pub(crate) tip: Vec2,
    pub(crate) yaw: f64,
    pub(crate) pusher_z: f64,
    pub(crate) tip_offset: f64,
    pub(crate) config: Config,
    /// Bodies the caller moves (the simulated arm's links), in the order added.
    pub(crate) kinematic: Vec<(RigidBodyHandle, ColliderHandle)>,
    pub(crate) table_x: [f64; 2],
    pub(crate) table_y: [f64; 2],
}

/// A copy of the whole simulation state, to restore later (one per search-tree node).
///
/// It holds rapier's sets, islands, broad and narrow phase (the narrow phase carries the
/// contact caches that warm-start the solver, so a restored world continues exactly as
/// the original), and the pusher's pose. The pipeline and CCD solver are workspaces only.
#[derive(Clone)]
pub struct Snapshot {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    tip: Vec2,
    yaw: f64,
}

impl ShelfWorld {
    /// Builds the world of a scene, the pusher at the scene's start. Checks the config and
    /// the scene first: a NaN or an overlap never reaches the solver.
    pub fn new(scene: &Scene, config: &Config) -> Result<ShelfWorld, WorldError> {
        config.validate().map_err(WorldError::Config)?;
        crate::scene::validate(scene, config, &scene.name)?;
        let pc = &config.physics;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -pc.gravity as f32);
        let ip = &mut physics.integration_parameters;
        ip.dt = pc.dt as f32;
        ip.num_solver_iterations = pc.solver_iterations.max(1);
        ip.length_unit = pc.length_unit as f32;

        let shelf = &scene.shelf;
        let top = shelf.table_top_z;
        insert_table(&mut physics, shelf);
        let walls = shelf.walls.iter().map(|w| insert_wall(&mut physics, w)).collect();
        let objects = scene.objects().map(|o| insert_object(&mut physics, o, top)).collect();
        let p = &config.pusher;
        let pusher_z = top + scene.pusher.height;
        let (pusher, pusher_collider) = insert_stick(&mut physics, p);

        let mut world = ShelfWorld {
            physics,
            objects,
            walls,
            pusher,
            pusher_collider,
            tip: scene.pusher.tip,
            yaw: scene.pusher.yaw,
            pusher_z,
            tip_offset: p.tip_offset,
            config: config.clone(),
            kinematic: Vec::new(),
            table_x: shelf.table_x,
            table_y: shelf.table_y,
        };
        // The stick starts at the scene's tip. With the arm it is not there: the arm waits
        // outside the shelf, and a can may stand where the stick would start (it is put
        // there when a stick push is asked for, [`ShelfWorld::push`]).
        if config.pusher.model == crate::config::PusherModel::Stick {
            world.place_pusher(scene.pusher.tip, scene.pusher.yaw);
        } else {
            world.park_pusher();
        }
        world.settle_at_start();
        Ok(world)
    }

    /// Steps the world, nothing moving it, until every object and wall sleeps (at most
    /// `physics.max_settle_time`): a world begins as a shelf that has stood still, its
    /// objects sunk into their contacts and asleep. Without this a world just built holds
    /// its objects still but awake, and they jitter on the table (some 5 mm/s, for half a
    /// second) at the first step, which in a planning world comes as the arm arrives, while
    /// the twin's objects have long settled: the same push then ends millimetres apart.
    ///
    /// The objects only sink (`physics.settle_in_place`, the default): their translation
    /// along the table and every rotation are locked while they settle, so that each stays where the scene put it. (Free, they
    /// slid 25–55 µm as they sank; a world built from the poses perception sees of such a
    /// world then slid them again, and was not the world it was seen in: on the
    /// 0.05-friction table that grew into centimetres where cans ended.)
    fn settle_at_start(&mut self) {
        let in_place = self.config.physics.settle_in_place;
        let only_sink =
            LockedAxes::TRANSLATION_LOCKED_X | LockedAxes::TRANSLATION_LOCKED_Y | LockedAxes::ROTATION_LOCKED;
        for o in self.objects.iter().filter(|_| in_place) {
            self.physics.bodies[o.handle].set_locked_axes(only_sink, false);
        }
        let max_steps = (self.config.physics.max_settle_time / self.dt()).ceil() as usize;
        for _ in 0..max_steps {
            if self.asleep() {
                break;
            }
            self.step();
        }
        for o in self.objects.iter().filter(|_| in_place) {
            self.physics.bodies[o.handle].set_locked_axes(LockedAxes::empty(), false);
        }
    }

    /// Whether every object and wall sleeps.
    pub(crate) fn asleep(&self) -> bool {
        let asleep = |h: RigidBodyHandle| self.physics.bodies[h].is_sleeping();
        self.objects.iter().all(|o| asleep(o.handle)) && self.walls.iter().all(|w| asleep(w.handle))
    }

    /// Moves the pusher to a tip position and heading at once, without simulating the way
    /// there (the arm travels outside the shelf between pushes).
    pub fn place_pusher(&mut self, tip: Vec2, yaw: f64) {
        self.tip = tip;
        self.yaw = yaw;
        let pose = self.stick_pose(tip);
        if let Some(body) = self.physics.bodies.get_mut(self.pusher) {
            body.set_position(pose, true);
        }
    }

    /// The pusher's tip now.
    pub fn pusher_tip(&self) -> Vec2 {
        self.tip
    }

    /// The stick's body pose for a tip position at the current heading.
    pub(crate) fn stick_pose(&self, tip: Vec2) -> Pose {
        let (s, c) = (libm::sin(self.yaw), libm::cos(self.yaw));
        let origin = v3(tip[0] - self.tip_offset * c, tip[1] - self.tip_offset * s, self.pusher_z);
        Pose::from_parts(origin, Rotation::from_rotation_z(self.yaw as f32))
    }

    /// Adds a kinematic body of the given shape at a pose (position, unit quaternion
    /// x, y, z, w): a link of a simulated arm, moved with [`ShelfWorld::move_kinematic`].
    pub fn add_kinematic(&mut self, shape: PartShape, position: [f64; 3], rotation: [f64; 4]) -> KinematicId {
        let collider = match shape {
            PartShape::Box { half } => ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32),
            // rapier's cylinders run along y: turn it onto the part's z axis.
            PartShape::Cylinder { radius, half_length } => ColliderBuilder::cylinder(half_length as f32, radius as f32)
                .position(Pose::from_rotation(Rotation::from_rotation_x(FRAC_PI_2))),
            PartShape::Ball { radius } => ColliderBuilder::ball(radius as f32),
        };
        let (handle, collider) = self.physics.insert(
            RigidBodyBuilder::kinematic_position_based().pose(pose_of(position, rotation)),
            collider.friction(self.config.pusher.friction as f32).friction_combine_rule(CoefficientCombineRule::Min),
        );
        self.kinematic.push((handle, collider));
        KinematicId(self.kinematic.len() - 1)
    }

    /// Where a kinematic body is to be after the next step.
    pub fn move_kinematic(&mut self, id: KinematicId, position: [f64; 3], rotation: [f64; 4]) {
        if let Some(body) = self.kinematic.get(id.0).and_then(|&(h, _)| self.physics.bodies.get_mut(h)) {
            body.set_next_kinematic_position(pose_of(position, rotation));
        }
    }

    /// Puts a kinematic body at a pose at once, without simulating the way there.
    pub fn place_kinematic(&mut self, id: KinematicId, position: [f64; 3], rotation: [f64; 4]) {
        if let Some(body) = self.kinematic.get(id.0).and_then(|&(h, _)| self.physics.bodies.get_mut(h)) {
            let pose = pose_of(position, rotation);
            body.set_position(pose, false);
            body.set_next_kinematic_position(pose);
        }
    }

    /// A kinematic body's pose now: position and unit quaternion (x, y, z, w).
    pub fn kinematic_pose(&self, id: KinematicId) -> Option<([f64; 3], [f64; 4])> {
        let b = self.physics.bodies.get(self.kinematic.get(id.0)?.0)?;
        let (t, r) = (b.translation(), b.rotation());
        Some(([t.x as f64, t.y as f64, t.z as f64], [r.x as f64, r.y as f64, r.z as f64, r.w as f64]))
    }

    /// The `k`-th object's pose (the target is 0): position and unit quaternion (x, y, z, w).
    pub fn object_pose(&self, k: usize) -> Option<([f64; 3], [f64; 4])> {
        let b = self.physics.bodies.get(self.objects.get(k)?.handle)?;
        let (t, r) = (b.translation(), b.rotation());
        Some(([t.x as f64, t.y as f64, t.z as f64], [r.x as f64, r.y as f64, r.z as f64, r.w as f64]))
    }

    /// Makes the `k`-th object a kinematic body that the caller carries (a grasp), moved
    /// with [`ShelfWorld::move_object`]; or, with `carried` false, a free body again.
    pub fn carry_object(&mut self, k: usize, carried: bool) {
        if let Some(b) = self.objects.get(k).and_then(|o| self.physics.bodies.get_mut(o.handle)) {
            let kind = if carried { RigidBodyType::KinematicPositionBased } else { RigidBodyType::Dynamic };
            b.set_body_type(kind, true);
        }
    }

    /// Where a carried object is to be after the next step.
    pub fn move_object(&mut self, k: usize, position: [f64; 3], rotation: [f64; 4]) {
        if let Some(b) = self.objects.get(k).and_then(|o| self.physics.bodies.get_mut(o.handle)) {
            b.set_next_kinematic_position(pose_of(position, rotation));
        }
    }

    /// Takes the pusher stick out of the world (when an arm does the pushing).
    pub fn park_pusher(&mut self) {
        if let Some(body) = self.physics.bodies.get_mut(self.pusher) {
            body.set_position(Pose::from_translation(Vector::new(PARKED, 0.0, PARKED)), false);
        }
    }

    /// Whether the stick is parked out of the world ([`ShelfWorld::park_pusher`]).
    pub(crate) fn pusher_parked(&self) -> bool {
        self.physics.bodies.get(self.pusher).is_some_and(|b| b.translation().z < PARKED / 2.0)
    }

    /// Moves every object by `offset` in the table plane at once (a disturbance), or by
    /// as much of it (to 0.1 %) as presses no object into a wall or into a body the
    /// caller moves (the arm): there the solver would fling it out and topple it, which
    /// no hand nudging cans does. Moving them all alike keeps them apart from each
    /// other. Returns the offset applied.
    pub fn displace_objects(&mut self, offset: Vec2) -> Vec2 {
        let scaled = |f: f64| [offset[0] * f, offset[1] * f];
        let fraction = if self.shift_overlaps(offset) {
            // Bisect the fraction that still fits: `lo` fits, `hi` does not.
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..10 {
                let mid = (lo + hi) / 2.0;
                if self.shift_overlaps(scaled(mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        } else {
            1.0
        };
        let applied = scaled(fraction);
        for o in &self.objects {
            if let Some(b) = self.physics.bodies.get_mut(o.handle) {
                let t = b.translation();
                b.set_translation(Vector::new(t.x + applied[0] as f32, t.y + applied[1] as f32, t.z), true);
            }
        }
        applied
    }

    /// Whether every object fits moved by `shift` (nothing it would overlap that it does
    /// not overlap now).
    pub fn shift_fits(&self, shift: Vec2) -> bool {
        !self.shift_overlaps(shift)
    }

    /// Whether some object moved by `shift` would overlap a wall or a moved body that it
    /// does not overlap now.
    fn shift_overlaps(&self, shift: Vec2) -> bool {
        use rapier3d::parry::query::intersection_test;
        let p = &self.physics;
        let colliders_of = |h: RigidBodyHandle| p.bodies.get(h).map(|b| b.colliders().to_vec()).unwrap_or_default();
        let fixed: Vec<ColliderHandle> = self
            .walls
            .iter()
            .flat_map(|w| colliders_of(w.handle))
            .chain(self.kinematic.iter().map(|&(_, c)| c))
            .collect();
        let by = Vector::new(shift[0] as f32, shift[1] as f32, 0.0);
        self.objects.iter().flat_map(|o| colliders_of(o.handle)).any(|c| {
            let object = &p.colliders[c];
            let mut moved = *object.position();
            moved.translation += by;
            fixed.iter().any(|&f| {
                let other = &p.colliders[f];
                let meets = |at: &Pose| {
                    intersection_test(at, object.shape(), other.position(), other.shape())
                        .map_or(true, |i| i.intersecting)
                };
                meets(&moved) && !meets(object.position())
            })
        })
    }

    /// One physics step.
    pub fn step(&mut self) {
        self.physics.step();
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.config.physics.dt
    }

    pub fn snapshot(&self) -> Snapshot {
        let p = &self.physics;
        Snapshot {
            bodies: p.bodies.clone(),
            colliders: p.colliders.clone(),
            islands: p.islands.clone(),
            broad_phase: p.broad_phase.clone(),
            narrow_phase: p.narrow_phase.clone(),
            impulse_joints: p.impulse_joints.clone(),
            multibody_joints: p.multibody_joints.clone(),
            tip: self.tip,
            yaw: self.yaw,
        }
    }

    /// Puts the world back to a snapshot taken from this world.
    pub fn restore(&mut self, s: &Snapshot) {
        let p = &mut self.physics;
        p.bodies.clone_from(&s.bodies);
        p.colliders.clone_from(&s.colliders);
        p.islands.clone_from(&s.islands);
        p.broad_phase.clone_from(&s.broad_phase);
        p.narrow_phase.clone_from(&s.narrow_phase);
        p.impulse_joints.clone_from(&s.impulse_joints);
        p.multibody_joints.clone_from(&s.multibody_joints);
        self.tip = s.tip;
        self.yaw = s.yaw;
    }
}

pub(crate) fn v3(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// The table: a fixed slab whose top face is the table top.
fn insert_table(physics: &mut PhysicsWorld, shelf: &Shelf) {
    let top = shelf.table_top_z;
    let table_half = [(shelf.table_x[1] - shelf.table_x[0]) / 2.0, (shelf.table_y[1] - shelf.table_y[0]) / 2.0, 0.025];
    physics.insert(
        RigidBodyBuilder::fixed().translation(v3(
            (shelf.table_x[0] + shelf.table_x[1]) / 2.0,
            (shelf.table_y[0] + shelf.table_y[1]) / 2.0,
            top - table_half[2],
        )),
        ColliderBuilder::cuboid(table_half[0] as f32, table_half[1] as f32, table_half[2] as f32)
            .friction(shelf.table_friction as f32)
            .friction_combine_rule(CoefficientCombineRule::Min),
    );
}

/// A wall: dynamic and heavy, so that a push that shoves it is seen (infeasible) rather
/// than silently resisted.
fn insert_wall(physics: &mut PhysicsWorld, w: &Wall) -> WallBody {
    let half = [w.size[0] / 2.0, w.size[1] / 2.0, w.size[2] / 2.0];
    let (handle, _) = physics.insert(
        RigidBodyBuilder::dynamic().translation(v3(w.center[0], w.center[1], w.center[2])),
        ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
            .mass(w.mass as f32)
            .friction(w.friction as f32)
            .friction_combine_rule(CoefficientCombineRule::Min),
    );
    WallBody { name: w.name.clone(), handle, half }
}

/// An object standing upright on the table top at `top`.
fn insert_object(physics: &mut PhysicsWorld, o: &Object, top: f64) -> Body {
    let rest_z = top + o.shape.height() / 2.0;
    let collider = match o.shape {
        Shape::Cylinder { radius, height } => ColliderBuilder::cylinder((height / 2.0) as f32, radius as f32)
            .position(Pose::from_rotation(Rotation::from_rotation_x(FRAC_PI_2))),
        Shape::Box { size } => {
            ColliderBuilder::cuboid((size[0] / 2.0) as f32, (size[1] / 2.0) as f32, (size[2] / 2.0) as f32)
        }
    };
    let (handle, _) = physics.insert(
        RigidBodyBuilder::dynamic()
            .translation(v3(o.position[0], o.position[1], rest_z))
            .rotation(Vector::new(0.0, 0.0, o.yaw as f32))
            .ccd_enabled(false),
        collider.mass(o.mass as f32).friction(o.friction as f32).friction_combine_rule(CoefficientCombineRule::Min),
    );
    Body { id: o.id, handle, rest_z, reach: o.shape.reach() }
}

/// The original's stick: back and middle cylinders along its axis and the finger box at
/// the tip, one kinematic compound body.
fn insert_stick(physics: &mut PhysicsWorld, p: &PusherConfig) -> (RigidBodyHandle, ColliderHandle) {
    let along_x = Rotation::from_rotation_z(-FRAC_PI_2);
    let cylinder = |radius: f64, [from, to]: [f64; 2]| {
        (
            Pose::from_parts(v3((from + to) / 2.0, 0.0, 0.0), along_x),
            SharedShape::cylinder(((to - from) / 2.0) as f32, radius as f32),
        )
    };
    let finger_from = p.middle_extent[1];
    let finger = (
        Pose::from_translation(v3((finger_from + p.tip_offset) / 2.0, 0.0, 0.0)),
        SharedShape::cuboid(
            ((p.tip_offset - finger_from) / 2.0) as f32,
            (p.finger_width / 2.0) as f32,
            (p.finger_height / 2.0) as f32,
        ),
    );
    physics.insert(
        RigidBodyBuilder::kinematic_position_based(),
        ColliderBuilder::compound(vec![
            cylinder(p.back_radius, p.back_extent),
            cylinder(p.middle_radius, p.middle_extent),
            finger,
        ])
        .friction(p.friction as f32)
        .friction_combine_rule(CoefficientCombineRule::Min),
    )
}

/// Where a parked stick waits: this far behind and below the world (m, base x and z).
const PARKED: f32 = -100.0;
