//! Domain -> wire: what the node publishes after a control step, built from the world's read-outs.
//! One function per topic; the run loop decides when each is published.

use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::msgs::{
    self, ColorRGBA, Header, JointState, Marker, MarkerArray, MultiDOFJointState, Pose, TFMessage,
    Time, Transform, TransformStamped, Twist,
};
use super::reference::joint_name;
use crate::humanoid::{dof_names, BodyId, Humanoid, Shape, NUM_BODIES};
use crate::sim::{Character, CharacterState, Pose3d, World};

/// The fixed frame everything is expressed in.
pub const WORLD_FRAME: &str = "world";

fn v3(v: &Vector3<f64>) -> msgs::Vector3 {
    msgs::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn pt(p: &Point3<f64>) -> msgs::Point {
    msgs::Point {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

fn quat(q: &UnitQuaternion<f64>) -> msgs::Quaternion {
    msgs::Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn header(stamp: Time) -> Header {
    Header {
        stamp,
        frame_id: WORLD_FRAME.into(),
    }
}

/// Names and buffers reused for every step (the hot loop allocates only the messages it hands over).
pub struct Outputs {
    dof_names: Vec<String>,
    joint_names: Vec<String>,
    /// `a/<Body>` frame names, per character.
    frames: [Vec<String>; 2],
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs::new()
    }
}

impl Outputs {
    pub fn new() -> Outputs {
        let frames = [0, 1].map(|c| BodyId::all().map(|b| joint_name(c, b)).collect::<Vec<_>>());
        Outputs {
            dof_names: dof_names(),
            joint_names: frames.concat(),
            frames,
        }
    }

    /// `/duet/<c>/joint_states`: 69 hinges, effort = applied motor torque (N m).
    pub fn joint_state(&self, stamp: Time, s: &CharacterState) -> JointState {
        JointState {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            name: self.dof_names.clone(),
            position: s.hinge_angle.to_vec(),
            velocity: s.hinge_vel.to_vec(),
            effort: s.torque.to_vec(),
        }
    }

    /// `/duet/state`: the simulated pose in the layout of `/duet/reference` (pelvis world pose, other
    /// bodies' rotation relative to the parent with the joint offset as translation), twist = world
    /// velocities of each body.
    pub fn state(&self, stamp: Time, world: &World) -> MultiDOFJointState {
        let h = world.humanoid();
        let mut m = MultiDOFJointState {
            header: header(stamp),
            joint_names: self.joint_names.clone(),
            transforms: Vec::with_capacity(2 * NUM_BODIES),
            twist: Vec::with_capacity(2 * NUM_BODIES),
            wrench: Vec::new(),
        };
        for c in Character::ALL {
            let s = world.state(c);
            for b in BodyId::all() {
                m.transforms.push(local_transform(h, s, b));
                m.twist.push(Twist {
                    linear: v3(&s.body_linvel[b.0]),
                    angular: v3(&s.body_angvel[b.0]),
                });
            }
        }
        m
    }

    /// `/tf`: world -> `c/Pelvis`, then each body relative to its parent (`c/<Parent>` -> `c/<Body>`).
    pub fn tf(&self, stamp: Time, world: &World) -> TFMessage {
        let h = world.humanoid();
        let mut transforms = Vec::with_capacity(2 * NUM_BODIES);
        for c in Character::ALL {
            let s = world.state(c);
            let names = &self.frames[c.index()];
            for b in BodyId::all() {
                let parent = b
                    .parent()
                    .map_or(WORLD_FRAME.to_string(), |p| names[p.0].clone());
                transforms.push(TransformStamped {
                    header: Header {
                        stamp,
                        frame_id: parent,
                    },
                    child_frame_id: names[b.0].clone(),
                    transform: local_transform(h, s, b),
                });
            }
        }
        TFMessage { transforms }
    }

    /// `/duet/markers`: every collision shape of both characters (a blue, b orange), the reference as a
    /// translucent ghost of spheres at the body joints, and an arrow at each chest pointing at the
    /// partner whose length is the partner contact impulse of the step (0.1 m per N s).
    pub fn markers(&self, stamp: Time, world: &World, reference: &[Pose3d; 2]) -> MarkerArray {
        let h = world.humanoid();
        let colors = [
            ColorRGBA {
                r: 0.2,
                g: 0.45,
                b: 0.9,
                a: 1.0,
            },
            ColorRGBA {
                r: 0.95,
                g: 0.55,
                b: 0.15,
                a: 1.0,
            },
        ];
        let mut markers = Vec::with_capacity(128);
        for c in Character::ALL {
            let s = world.state(c);
            let ns = format!("{}/bodies", c.name());
            let mut id = 0;
            for b in BodyId::all() {
                for shape in &h.body(b).shapes {
                    markers.push(shape_marker(
                        stamp,
                        &ns,
                        id,
                        shape,
                        &s.body_pos[b.0],
                        &s.body_rot[b.0],
                        colors[c.index()],
                    ));
                    id += 1;
                }
            }
            let (ref_pos, _) = reference[c.index()].world_frames(h);
            let mut ghost = base_marker(
                stamp,
                &format!("{}/reference", c.name()),
                0,
                msgs::MARKER_SPHERE_LIST,
            );
            ghost.scale = msgs::Vector3 {
                x: 0.06,
                y: 0.06,
                z: 0.06,
            };
            ghost.color = ColorRGBA {
                a: 0.35,
                ..colors[c.index()]
            };
            ghost.points = ref_pos.iter().map(pt).collect();
            markers.push(ghost);

            let chest = BodyId::from_name("Chest").expect("canonical body").0;
            let from = s.body_pos[chest];
            let to_partner = world.state(c.partner()).body_pos[chest] - from;
            let dir = to_partner.try_normalize(1e-9).unwrap_or(Vector3::x());
            let mut arrow = base_marker(
                stamp,
                &format!("{}/contact", c.name()),
                0,
                msgs::MARKER_ARROW,
            );
            arrow.scale = msgs::Vector3 {
                x: 0.02,
                y: 0.04,
                z: 0.05,
            };
            arrow.color = ColorRGBA {
                r: 0.9,
                g: 0.1,
                b: 0.1,
                a: 1.0,
            };
            arrow.points = vec![
                pt(&from),
                pt(&(from + dir * (0.1 * s.partner_contact_impulse))),
            ];
            markers.push(arrow);
        }
        MarkerArray { markers }
    }
}

/// A body's transform in the `/duet/reference` layout.
fn local_transform(h: &Humanoid, s: &CharacterState, b: BodyId) -> Transform {
    match b.parent() {
        None => Transform {
            translation: v3(&s.body_pos[0].coords),
            rotation: quat(&s.body_rot[0]),
        },
        Some(p) => Transform {
            translation: v3(&h.offset(b)),
            rotation: quat(&(s.body_rot[p.0].inverse() * s.body_rot[b.0])),
        },
    }
}

fn base_marker(stamp: Time, ns: &str, id: i32, kind: i32) -> Marker {
    Marker {
        header: header(stamp),
        ns: ns.into(),
        id,
        kind,
        action: msgs::MARKER_ADD,
        pose: Pose::default(),
        scale: msgs::Vector3 {
            x: 1.0,
            y: 1.0,
            z: 1.0,
        },
        color: ColorRGBA {
            r: 1.0,
            g: 1.0,
            b: 1.0,
            a: 1.0,
        },
        ..Default::default()
    }
}

fn shape_marker(
    stamp: Time,
    ns: &str,
    id: i32,
    shape: &Shape,
    pos: &Point3<f64>,
    rot: &UnitQuaternion<f64>,
    color: ColorRGBA,
) -> Marker {
    let at = |p: &[f64; 3]| pos + rot * Vector3::new(p[0], p[1], p[2]);
    match shape {
        Shape::Capsule { from, to, radius } => {
            let (a, b) = (at(from), at(to));
            let axis = b - a;
            let len = axis.norm();
            let orient =
                UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                    // axis anti-parallel to z (or zero length): a half turn about x
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                });
            let mut m = base_marker(stamp, ns, id, msgs::MARKER_CYLINDER);
            m.pose = Pose {
                position: pt(&nalgebra::center(&a, &b)),
                orientation: quat(&orient),
            };
            m.scale = msgs::Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: len + 2.0 * radius,
            };
            m.color = color;
            m
        }
        Shape::Box {
            center,
            half_extents,
        } => {
            let mut m = base_marker(stamp, ns, id, 1);
            m.pose = Pose {
                position: pt(&at(center)),
                orientation: quat(rot),
            };
            m.scale = msgs::Vector3 {
                x: 2.0 * half_extents[0],
                y: 2.0 * half_extents[1],
                z: 2.0 * half_extents[2],
            };
            m.color = color;
            m
        }
        Shape::Sphere { center, radius } => {
            let mut m = base_marker(stamp, ns, id, msgs::MARKER_SPHERE);
            m.pose = Pose {
                position: pt(&at(center)),
                orientation: quat(rot),
            };
            m.scale = msgs::Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: 2.0 * radius,
            };
            m.color = color;
            m
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::reference::{parse_joint_name, ReferenceBuffer};
    use crate::sim::SimConfig;

    #[test]
    fn state_message_reads_back_as_a_reference_with_the_same_body_positions() {
        // /duet/state uses the /duet/reference layout: feeding it back must reproduce the world's pose.
        let h = Humanoid::default_description();
        let world = World::new(&h, &SimConfig::default());
        let out = Outputs::new();
        let mut m = out.state(Time::from_secs(1.0), &world);
        m.twist.clear();
        let mut buf =
            ReferenceBuffer::new(Character::ALL.map(|_| Pose3d::rest(Vector3::zeros(), 0.0)));
        assert!(buf.offer(&m, std::time::Instant::now()).is_none());
        for c in Character::ALL {
            let (pos, _) = buf.pose[c.index()].world_frames(&h);
            for b in BodyId::all() {
                assert!(
                    (pos[b.0] - world.state(c).body_pos[b.0]).norm() < 1e-6,
                    "{} {}",
                    c.name(),
                    b.name()
                );
            }
        }
        assert!(m.joint_names.iter().all(|n| parse_joint_name(n).is_some()));
    }

    #[test]
    fn joint_states_have_69_names_and_equal_length_arrays() {
        let h = Humanoid::default_description();
        let world = World::new(&h, &SimConfig::default());
        let js = Outputs::new().joint_state(Time::default(), world.state(Character::A));
        assert_eq!(js.name.len(), 69);
        assert_eq!(js.name[0], "L_Hip_x");
        assert!(js.position.len() == 69 && js.velocity.len() == 69 && js.effort.len() == 69);
    }

    #[test]
    fn tf_tree_is_rooted_in_world_and_names_every_body_once() {
        let h = Humanoid::default_description();
        let world = World::new(&h, &SimConfig::default());
        let tf = Outputs::new().tf(Time::default(), &world);
        assert_eq!(tf.transforms.len(), 48);
        let roots: Vec<_> = tf
            .transforms
            .iter()
            .filter(|t| t.header.frame_id == WORLD_FRAME)
            .collect();
        assert_eq!(roots.len(), 2);
        assert_eq!(roots[0].child_frame_id, "a/Pelvis");
    }
}
