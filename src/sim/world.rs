//! Two PD-driven humanoids in one rapier world.
//!
//! One [`Humanoid`] description is inserted twice (characters `a` and `b`). Each body is a rapier
//! rigid body whose frame is the body's joint frame (origin at the joint, axes = the body's world
//! rotation; identity in the rest T-pose). Each non-root body hangs on an impulse joint with the three
//! linear axes locked and three force-based angular motors, one per hinge DoF.
//!
//! Hinge convention: the three hinges of a joint are intrinsic x, then y, then z (R = Rx Ry Rz), as for
//! three hinge joints in one MuJoCo body, so the exported MJCF means the same angles. Rapier's angular
//! motors instead steer each imaginary component of the relative quaternion (motor coordinate
//! 2 asin(q_i)); [`World::set_pd_targets`] converts a hinge-angle target to the target quaternion and
//! hands rapier its coordinates, so both reach the same rotation at rest.
//!
//! Rapier math is glam f32; everything public here is nalgebra f64, converted at this boundary only.

use nalgebra::{Point3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation as RRot, Vector as RVec};
use rapier3d::prelude::*;

use super::config::SimConfig;
use crate::humanoid::{
    hinge_angles, hinge_angles_within, hinge_rates, hinge_rotation, BodyId, Humanoid, NUM_BODIES,
    NUM_DOFS,
};

/// The two characters. Everything per character is indexed by this.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Character {
    A,
    B,
}

impl Character {
    pub const ALL: [Character; 2] = [Character::A, Character::B];

    pub fn name(self) -> &'static str {
        match self {
            Character::A => "a",
            Character::B => "b",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn partner(self) -> Character {
        match self {
            Character::A => Character::B,
            Character::B => Character::A,
        }
    }

    pub fn from_name(name: &str) -> Option<Character> {
        match name {
            "a" => Some(Character::A),
            "b" => Some(Character::B),
            _ => None,
        }
    }
}

/// A kinematic pose to teleport a character to (reference-state initialisation, resets).
#[derive(Clone, Debug, PartialEq)]
pub struct Pose3d {
    pub root_pos: Vector3<f64>,
    pub root_rot: UnitQuaternion<f64>,
    /// Rotation of each body relative to its parent, canonical order; entry 0 is ignored.
    pub local_rot: [UnitQuaternion<f64>; NUM_BODIES],
    /// World linear velocity of each body's joint origin and world angular velocity; zero if `None`.
    pub velocities: Option<BodyVelocities>,
}

/// World-frame velocities of every body (linear: of the body's joint origin).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyVelocities {
    pub linear: [Vector3<f64>; NUM_BODIES],
    pub angular: [Vector3<f64>; NUM_BODIES],
}

impl Pose3d {
    /// The rest T-pose with the root at `root_pos` and heading `yaw` (rad about z).
    pub fn rest(root_pos: Vector3<f64>, yaw: f64) -> Pose3d {
        Pose3d {
            root_pos,
            root_rot: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            local_rot: [UnitQuaternion::identity(); NUM_BODIES],
            velocities: None,
        }
    }

    /// World joint positions and rotations of every body (`humanoid::forward_kinematics`).
    pub fn world_frames(
        &self,
        humanoid: &Humanoid,
    ) -> ([Point3<f64>; NUM_BODIES], [UnitQuaternion<f64>; NUM_BODIES]) {
        crate::humanoid::forward_kinematics(
            &humanoid.offsets(),
            self.root_pos,
            self.root_rot,
            &self.local_rot,
        )
    }
}

/// Read-outs of one character after the last control step.
#[derive(Clone, Debug, PartialEq)]
pub struct CharacterState {
    /// World position of each body's joint origin.
    pub body_pos: [Point3<f64>; NUM_BODIES],
    pub body_rot: [UnitQuaternion<f64>; NUM_BODIES],
    /// World linear velocity of each body's joint origin.
    pub body_linvel: [Vector3<f64>; NUM_BODIES],
    pub body_angvel: [Vector3<f64>; NUM_BODIES],
    /// Hinge angles (intrinsic x-y-z of the relative rotation), rad.
    pub hinge_angle: [f64; NUM_DOFS],
    pub hinge_vel: [f64; NUM_DOFS],
    /// Torque applied by each hinge's motor in the last substep, N m (rapier motor impulse / substep dt).
    pub torque: [f64; NUM_DOFS],
    /// Current PD targets, rad.
    pub pd_target: [f64; NUM_DOFS],
    /// Sum of contact impulse magnitudes with the other character over the last control step, N s.
    pub partner_contact_impulse: f64,
    /// Sum of contact impulse magnitudes with thrown objects over the last control step, N s.
    pub object_contact_impulse: f64,
    /// Largest distance between a joint's anchor on the parent and on the child, m.
    pub joint_gap_max: f64,
}

impl CharacterState {
    fn zeroed() -> CharacterState {
        CharacterState {
            body_pos: [Point3::origin(); NUM_BODIES],
            body_rot: [UnitQuaternion::identity(); NUM_BODIES],
            body_linvel: [Vector3::zeros(); NUM_BODIES],
            body_angvel: [Vector3::zeros(); NUM_BODIES],
            hinge_angle: [0.0; NUM_DOFS],
            hinge_vel: [0.0; NUM_DOFS],
            torque: [0.0; NUM_DOFS],
            pd_target: [0.0; NUM_DOFS],
            partner_contact_impulse: 0.0,
            object_contact_impulse: 0.0,
            joint_gap_max: 0.0,
        }
    }

    /// Total linear momentum of the character (needs the masses and centres of mass).
    pub fn linear_momentum(&self, humanoid: &Humanoid) -> Vector3<f64> {
        (0..NUM_BODIES)
            .map(|i| {
                let mp = &humanoid.mass_props[i];
                let r = self.body_rot[i] * mp.com.coords;
                (self.body_linvel[i] + self.body_angvel[i].cross(&r)) * mp.mass
            })
            .sum()
    }
}

/// A thrown object's state.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectState {
    pub mass: f64,
    pub pos: Point3<f64>,
    pub linvel: Vector3<f64>,
}

/// What a collider belongs to, packed into its `user_data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Owner {
    Body(Character, BodyId),
    Ground,
    Object,
}

impl Owner {
    fn encode(self) -> u128 {
        match self {
            Owner::Body(c, b) => 1 << 16 | (c.index() as u128) << 8 | b.0 as u128,
            Owner::Ground => 2 << 16,
            Owner::Object => 3 << 16,
        }
    }

    fn decode(v: u128) -> Owner {
        match v >> 16 {
            1 => Owner::Body(
                if (v >> 8) & 0xff == 0 {
                    Character::A
                } else {
                    Character::B
                },
                BodyId((v & 0xff) as usize),
            ),
            2 => Owner::Ground,
            _ => Owner::Object,
        }
    }
}

struct CharacterHandles {
    bodies: [RigidBodyHandle; NUM_BODIES],
    /// Joint of each non-root body (index 0 unused).
    joints: [Option<ImpulseJointHandle>; NUM_BODIES],
}

struct Object {
    body: RigidBodyHandle,
    mass: f64,
    spawned_at: f64,
}

const GROUND: Group = Group::GROUP_3;
const OBJECTS: Group = Group::GROUP_4;

fn char_group(c: Character) -> Group {
    match c {
        Character::A => Group::GROUP_1,
        Character::B => Group::GROUP_2,
    }
}

fn rv(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x as f32, v.y as f32, v.z as f32)
}

fn rq(q: &UnitQuaternion<f64>) -> RRot {
    let c = q.quaternion().coords;
    RRot::from_xyzw(c.x as f32, c.y as f32, c.z as f32, c.w as f32).normalize()
}

fn nv(v: RVec) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

fn nq(q: RRot) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ))
}

const ANG_AXES: [JointAxis; 3] = [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ];

/// Two humanoids, the ground and any thrown objects, stepped at the control rate.
pub struct World {
    humanoid: Humanoid,
    cfg: SimConfig,
    physics: PhysicsWorld,
    chars: [CharacterHandles; 2],
    states: [CharacterState; 2],
    objects: Vec<Object>,
    time: f64,
    nonfinite: bool,
}

impl World {
    /// Both characters in the rest pose, `a` at x = -0.5 facing +x, `b` at x = +0.5 facing -x.
    pub fn new(humanoid: &Humanoid, cfg: &SimConfig) -> World {
        let mut physics = PhysicsWorld::new();
        physics.gravity = RVec::new(0.0, 0.0, -cfg.gravity as f32);
        let p = &mut physics.integration_parameters;
        p.dt = (1.0 / cfg.physics_hz) as f32;
        p.num_solver_iterations = cfg.substeps;
        p.num_internal_pgs_iterations = cfg.pgs_iterations;
        p.num_internal_stabilization_iterations = cfg.stabilization_iterations;
        // CCD substeps pull articulated links apart (docs/physics.md: 5.9 cm); objects use CCD anyway.
        p.max_ccd_substeps = 0;

        let ground =
            physics.insert_body(RigidBodyBuilder::fixed().translation(RVec::new(0.0, 0.0, -0.5)));
        physics.insert_collider(
            ColliderBuilder::cuboid(100.0, 100.0, 0.5)
                .friction(cfg.friction as f32)
                .restitution(0.0)
                .collision_groups(InteractionGroups::new(
                    GROUND,
                    Group::ALL,
                    InteractionTestMode::And,
                ))
                .user_data(Owner::Ground.encode()),
            Some(ground),
        );

        let rest = humanoid.rest_positions();
        let root_height = rest[0].z;
        let placements = [
            Pose3d::rest(Vector3::new(-0.5, 0.0, root_height), 0.0),
            Pose3d::rest(Vector3::new(0.5, 0.0, root_height), std::f64::consts::PI),
        ];
        let chars = Character::ALL
            .map(|c| insert_character(&mut physics, humanoid, cfg, c, &placements[c.index()]));
        let mut world = World {
            humanoid: humanoid.clone(),
            cfg: cfg.clone(),
            physics,
            chars,
            states: [CharacterState::zeroed(), CharacterState::zeroed()],
            objects: Vec::new(),
            time: 0.0,
            nonfinite: false,
        };
        for c in Character::ALL {
            world.set_pose(c, &placements[c.index()]);
        }
        world
    }

    pub fn humanoid(&self) -> &Humanoid {
        &self.humanoid
    }

    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// The control period, s (`1 / control_hz`).
    pub fn control_dt(&self) -> f64 {
        1.0 / self.cfg.control_hz
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// True once any body went non-finite (rapier quarantines such bodies); the world must be reset.
    pub fn nonfinite(&self) -> bool {
        self.nonfinite
    }

    pub fn state(&self, c: Character) -> &CharacterState {
        &self.states[c.index()]
    }

    /// Teleport a character to a pose; the PD targets are set to hold it.
    pub fn set_pose(&mut self, c: Character, pose: &Pose3d) {
        let (pos, rot) = pose.world_frames(&self.humanoid);
        let handles = &self.chars[c.index()];
        for b in BodyId::all() {
            let rb = self
                .physics
                .bodies
                .get_mut(handles.bodies[b.0])
                .expect("character body exists");
            // A body quarantined for non-finite state comes back with the new pose.
            rb.set_enabled(true);
            rb.set_position(Pose::from_parts(rv(&pos[b.0].coords), rq(&rot[b.0])), true);
            let (lin, ang) = match &pose.velocities {
                Some(v) => (v.linear[b.0], v.angular[b.0]),
                None => (Vector3::zeros(), Vector3::zeros()),
            };
            // Rapier's linear velocity is the centre of mass's.
            let com = rot[b.0] * self.humanoid.mass_props[b.0].com.coords;
            rb.set_linvel(rv(&(lin + ang.cross(&com))), true);
            rb.set_angvel(rv(&ang), true);
            rb.reset_forces(true);
        }
        let mut targets = [0.0; NUM_DOFS];
        for b in BodyId::all().skip(1) {
            let a = hinge_angles(&pose.local_rot[b.0]);
            let d = b.dofs().expect("non-root");
            for k in 0..3 {
                targets[d[k].0] = a[k];
            }
        }
        self.set_pd_targets(c, &targets);
        self.nonfinite = false;
        self.refresh_state(c, 0.0, 0.0);
    }

    /// PD targets (hinge angles, rad) for a character's 69 DoFs, clamped to the joint limits.
    pub fn set_pd_targets(&mut self, c: Character, targets: &[f64]) {
        assert_eq!(
            targets.len(),
            NUM_DOFS,
            "set_pd_targets needs {NUM_DOFS} hinge targets"
        );
        let handles = &self.chars[c.index()];
        let state = &mut self.states[c.index()];
        for b in BodyId::all().skip(1) {
            let d = b.dofs().expect("non-root");
            let limits = self.humanoid.joint(b).expect("non-root").limits();
            let mut a = [0.0; 3];
            for k in 0..3 {
                let t = if targets[d[k].0].is_finite() {
                    targets[d[k].0]
                } else {
                    0.0
                };
                a[k] = t.clamp(limits[k][0], limits[k][1]);
                state.pd_target[d[k].0] = a[k];
            }
            // The motors drive the joint frame on the parent, rotated to the target, onto the child's:
            // rapier's per-axis motor coordinate (2 asin(q_i) of the remaining rotation) is then the
            // rotation error itself, small near the target, where its jacobian (the frame's axes) is exact.
            let target = rq(&hinge_rotation(a));
            let joint = self
                .physics
                .impulse_joints
                .get_mut(handles.joints[b.0].expect("non-root"), true)
                .expect("joint exists");
            let anchor = joint.data.local_frame1.translation;
            joint
                .data
                .set_local_frame1(Pose::from_parts(anchor, target));
        }
    }

    /// Scale the PD gains of one body's joint (1 = the description's gains; 0 = limp).
    pub fn set_joint_gains(&mut self, c: Character, body: BodyId, kp: f64, kd: f64) {
        let Some(jh) = self.chars[c.index()].joints[body.0] else {
            return;
        };
        let joint = self
            .physics
            .impulse_joints
            .get_mut(jh, true)
            .expect("joint exists");
        for axis in ANG_AXES {
            let m = &mut joint.data.motors[axis as usize];
            m.stiffness = kp as f32;
            m.damping = kd as f32;
        }
    }

    /// Fix or free a character's pelvis in space (the "pinned" test scene).
    pub fn set_root_fixed(&mut self, c: Character, fixed: bool) {
        let h = self.chars[c.index()].bodies[0];
        let rb = self.physics.bodies.get_mut(h).expect("root exists");
        let kind = if fixed {
            RigidBodyType::Fixed
        } else {
            RigidBodyType::Dynamic
        };
        rb.set_body_type(kind, true);
        if !fixed {
            rb.set_linvel(RVec::ZERO, true);
            rb.set_angvel(RVec::ZERO, true);
        }
    }

    /// Throw a ball of `mass` kg at `speed` m/s from 2 m to the side of the target body (the
    /// character's left: the partner usually stands in front), aimed with gravity compensation to hit
    /// it. Returns the object's index for [`World::object`].
    pub fn throw_object(&mut self, mass: f64, speed: f64, c: Character, body: BodyId) -> usize {
        let state = &self.states[c.index()];
        let target = state.body_pos[body.0].coords;
        let left = state.body_rot[0] * Vector3::y();
        let side = Vector3::new(left.x, left.y, 0.0)
            .try_normalize(1e-9)
            .unwrap_or(Vector3::y());
        let start = target + side * 2.0;
        let flight = 2.0 / speed.max(0.1);
        // Straight-line aim plus the upward speed that cancels the drop over the flight time.
        let velocity = -side * speed + Vector3::z() * (0.5 * self.cfg.gravity * flight);
        // Density 1000 kg/m^3 (a water-filled ball): 3 kg -> r 0.089 m, 15 kg -> r 0.153 m.
        let radius = (mass / (1000.0 * 4.0 / 3.0 * std::f64::consts::PI)).cbrt();
        let rb = RigidBodyBuilder::dynamic()
            .translation(rv(&start))
            .linvel(rv(&velocity))
            .ccd_enabled(true)
            .can_sleep(false);
        let h = self.physics.insert_body(rb);
        self.physics.insert_collider(
            ColliderBuilder::ball(radius as f32)
                .mass(mass as f32)
                .friction(self.cfg.friction as f32)
                .restitution(0.0)
                .collision_groups(InteractionGroups::new(
                    OBJECTS,
                    Group::ALL,
                    InteractionTestMode::And,
                ))
                .user_data(Owner::Object.encode()),
            Some(h),
        );
        self.objects.push(Object {
            body: h,
            mass,
            spawned_at: self.time,
        });
        self.objects.len() - 1
    }

    /// State of a thrown object (`None` once removed: objects are removed 10 s after the throw).
    pub fn object(&self, index: usize) -> Option<ObjectState> {
        let o = self.objects.get(index)?;
        let rb = self.physics.bodies.get(o.body)?;
        Some(ObjectState {
            mass: o.mass,
            pos: Point3::from(nv(rb.translation())),
            linvel: nv(rb.linvel()),
        })
    }

    /// Removes every thrown object (a training episode restarts without the last one's objects). Indices
    /// from [`World::throw_object`] start again at 0.
    pub fn clear_objects(&mut self) {
        for o in self.objects.drain(..) {
            if self.physics.bodies.get(o.body).is_some() {
                self.physics.remove_body_with_colliders(o.body, true);
            }
        }
    }

    /// Number of objects thrown so far.
    pub fn objects_thrown(&self) -> usize {
        self.objects.len()
    }

    /// One control step: `physics_hz / control_hz` physics steps with the current PD targets.
    pub fn step_control(&mut self) {
        let mut partner = [0.0; 2];
        let mut object = [0.0; 2];
        let steps = self.cfg.steps_per_control();
        for _ in 0..steps {
            self.physics.step();
            if !self.physics.quarantine().is_empty() {
                self.nonfinite = true;
            }
            for pair in self.physics.narrow_phase.contact_pairs() {
                // The normal impulses of the pair's contact points (friction's tangential part is not in it).
                let impulse = pair.total_impulse_magnitude() as f64;
                if impulse == 0.0 {
                    continue;
                }
                let owner = |h: ColliderHandle| {
                    self.physics
                        .colliders
                        .get(h)
                        .map(|c| Owner::decode(c.user_data))
                };
                match (owner(pair.collider1), owner(pair.collider2)) {
                    (Some(Owner::Body(c1, _)), Some(Owner::Body(c2, _))) if c1 != c2 => {
                        partner[0] += impulse;
                        partner[1] += impulse;
                    }
                    (Some(Owner::Body(c, _)), Some(Owner::Object))
                    | (Some(Owner::Object), Some(Owner::Body(c, _))) => {
                        object[c.index()] += impulse;
                    }
                    _ => {}
                }
            }
        }
        self.time += 1.0 / self.cfg.control_hz;
        self.remove_old_objects();
        for c in Character::ALL {
            self.refresh_state(c, partner[c.index()], object[c.index()]);
        }
    }

    fn remove_old_objects(&mut self) {
        for o in &self.objects {
            if self.time - o.spawned_at > 10.0 && self.physics.bodies.get(o.body).is_some() {
                self.physics.remove_body_with_colliders(o.body, true);
            }
        }
    }

    fn refresh_state(&mut self, c: Character, partner: f64, object: f64) {
        let substep_dt = 1.0 / (self.cfg.physics_hz * self.cfg.substeps as f64);
        let handles = &self.chars[c.index()];
        let s = &mut self.states[c.index()];
        let mut finite = true;
        for b in BodyId::all() {
            let rb = &self.physics.bodies[handles.bodies[b.0]];
            let pose = rb.position();
            s.body_pos[b.0] = Point3::from(nv(pose.translation));
            s.body_rot[b.0] = nq(pose.rotation);
            let ang = nv(rb.angvel());
            // The centre of mass from our own description: rapier's world COM is stale after a teleport
            // until the next step.
            let com =
                s.body_pos[b.0].coords + s.body_rot[b.0] * self.humanoid.mass_props[b.0].com.coords;
            s.body_angvel[b.0] = ang;
            // Velocity of the joint origin from the centre of mass's.
            s.body_linvel[b.0] = nv(rb.linvel()) + ang.cross(&(s.body_pos[b.0].coords - com));
            finite &= s.body_pos[b.0]
                .coords
                .iter()
                .chain(ang.iter())
                .all(|v| v.is_finite());
        }
        let mut gap: f64 = 0.0;
        for b in BodyId::all().skip(1) {
            let p = b.parent().expect("non-root").0;
            let local = s.body_rot[p].inverse() * s.body_rot[b.0];
            let d = b.dofs().expect("non-root");
            let limits = self.humanoid.joint(b).expect("non-root").limits();
            let angles = hinge_angles_within(&local, &limits);
            let omega_child = s.body_rot[b.0].inverse() * (s.body_angvel[b.0] - s.body_angvel[p]);
            let rates = hinge_rates(angles, omega_child);
            let joint = &self
                .physics
                .impulse_joints
                .get(handles.joints[b.0].expect("non-root"))
                .expect("joint exists")
                .data;
            for k in 0..3 {
                s.hinge_angle[d[k].0] = angles[k];
                s.hinge_vel[d[k].0] = rates[k];
                let motor = &joint.motors[ANG_AXES[k] as usize];
                // A limp motor (no gains) is skipped by the solver and keeps its last impulse.
                let active = motor.stiffness != 0.0 || motor.damping != 0.0;
                s.torque[d[k].0] = if active {
                    motor.impulse as f64 / substep_dt
                } else {
                    0.0
                };
            }
            let anchor = s.body_pos[p] + s.body_rot[p] * self.humanoid.offset(b);
            gap = gap.max((anchor - s.body_pos[b.0]).norm());
        }
        s.joint_gap_max = gap;
        s.partner_contact_impulse = partner;
        s.object_contact_impulse = object;
        if !finite {
            self.nonfinite = true;
        }
    }
}

fn insert_character(
    physics: &mut PhysicsWorld,
    humanoid: &Humanoid,
    cfg: &SimConfig,
    c: Character,
    pose: &Pose3d,
) -> CharacterHandles {
    let (pos, rot) = pose.world_frames(humanoid);
    let own = char_group(c);
    let filter = if cfg.self_collision {
        Group::ALL
    } else {
        Group::ALL.difference(own)
    };
    let groups = InteractionGroups::new(own, filter, InteractionTestMode::And);
    let mut bodies = [RigidBodyHandle::invalid(); NUM_BODIES];
    let mut joints = [None; NUM_BODIES];
    for b in BodyId::all() {
        let mp = &humanoid.mass_props[b.0];
        let inertia = mp.inertia
            + nalgebra::Matrix3::identity() * if b.0 > 0 { cfg.armature_of(b) } else { 0.0 };
        let m = inertia.map(|v| v as f32);
        let mat = rapier3d::math::Matrix::from_cols_array(&[
            m[(0, 0)],
            m[(1, 0)],
            m[(2, 0)],
            m[(0, 1)],
            m[(1, 1)],
            m[(2, 1)],
            m[(0, 2)],
            m[(1, 2)],
            m[(2, 2)],
        ]);
        let props = MassProperties::with_inertia_matrix(rv(&mp.com.coords), mp.mass as f32, mat);
        let rb = RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(rv(&pos[b.0].coords), rq(&rot[b.0])))
            .additional_mass_properties(props)
            .can_sleep(false);
        let h = physics.insert_body(rb);
        bodies[b.0] = h;
        for shape in &humanoid.body(b).shapes {
            let (collision_shape, pose_in_body) = shape.collision_shape();
            let builder = ColliderBuilder::new(collision_shape).position(pose_in_body);
            physics.insert_collider(
                builder
                    .density(0.0)
                    .friction(cfg.friction as f32)
                    .restitution(0.0)
                    .collision_groups(groups)
                    .user_data(Owner::Body(c, b).encode()),
                Some(h),
            );
        }
        if let (Some(parent), Some(joint)) = (b.parent(), humanoid.joint(b)) {
            let mut builder = GenericJointBuilder::new(JointAxesMask::LIN_AXES)
                .local_anchor1(rv(&humanoid.offset(b)))
                .local_anchor2(RVec::ZERO)
                .contacts_enabled(false);
            for axis in ANG_AXES.iter() {
                builder = builder
                    .motor_model(*axis, MotorModel::ForceBased)
                    .set_motor(*axis, 0.0, 0.0, joint.kp as f32, joint.kd as f32)
                    .motor_max_force(*axis, joint.torque_limit as f32);
            }
            joints[b.0] = Some(physics.insert_impulse_joint(bodies[parent.0], h, builder.build()));
        }
    }
    CharacterHandles { bodies, joints }
}
