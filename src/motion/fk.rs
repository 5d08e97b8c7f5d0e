//! Forward kinematics of our humanoid, in the simulator's frames: a body's position is its joint's world
//! position, its world rotation is the parent's world rotation times its local rotation (index 0 of a
//! clip frame is the root's world rotation), and every body frame is axis-aligned with the world in the
//! rest pose.

use nalgebra::{Point3, UnitQuaternion, Vector3};

use crate::humanoid::{BodyId, Humanoid, Shape, NUM_BODIES};

/// World pose of every body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPoses {
    pub pos: [Point3<f64>; NUM_BODIES],
    pub rot: [UnitQuaternion<f64>; NUM_BODIES],
}

/// The joint offsets FK needs, copied out of the description once.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    pub offsets: [Vector3<f64>; NUM_BODIES],
    /// Points on the sole of each foot (ankle and toe boxes' lower corners), body frame, for ground contact.
    pub foot_points: Vec<(usize, Point3<f64>)>,
    /// Thigh + shin length, m (mean of both legs), the scale of root translation in retargeting.
    pub leg_length: f64,
}

impl Skeleton {
    pub fn new(h: &Humanoid) -> Skeleton {
        let offsets = h.offsets();
        let mut foot_points = Vec::new();
        for name in ["L_Ankle", "L_Toe", "R_Ankle", "R_Toe"] {
            let id = BodyId::from_name(name).expect("canonical body");
            for shape in &h.body(id).shapes {
                match shape {
                    Shape::Box {
                        center,
                        half_extents,
                    } => {
                        for sx in [-1.0, 1.0] {
                            for sy in [-1.0, 1.0] {
                                let c = Vector3::from(*center);
                                let e = Vector3::from(*half_extents);
                                foot_points.push((
                                    id.0,
                                    Point3::from(c + Vector3::new(sx * e.x, sy * e.y, -e.z)),
                                ));
                            }
                        }
                    }
                    Shape::Capsule { from, to, radius } => {
                        for p in [from, to] {
                            foot_points.push((id.0, Point3::new(p[0], p[1], p[2] - radius)));
                        }
                    }
                    Shape::Sphere { center, radius } => {
                        foot_points
                            .push((id.0, Point3::new(center[0], center[1], center[2] - radius)));
                    }
                }
            }
        }
        // A bone's length is its child's offset: thigh = knee offset, shin = ankle offset.
        let len = |child: &str| offsets[BodyId::from_name(child).expect("canonical body").0].norm();
        let leg_length = 0.5 * (len("L_Knee") + len("L_Ankle") + len("R_Knee") + len("R_Ankle"));
        Skeleton {
            offsets,
            foot_points,
            leg_length,
        }
    }

    /// Rest-pose joint positions relative to the root joint.
    pub fn rest_positions(&self) -> [Point3<f64>; NUM_BODIES] {
        let rest = [UnitQuaternion::identity(); NUM_BODIES];
        self.forward(Vector3::zeros(), &rest).pos
    }

    /// Forward kinematics of a clip pose (`local[0]` is the root's world rotation).
    pub fn forward(
        &self,
        root: Vector3<f64>,
        local: &[UnitQuaternion<f64>; NUM_BODIES],
    ) -> BodyPoses {
        let (pos, rot) = crate::humanoid::forward_kinematics(&self.offsets, root, local[0], local);
        BodyPoses { pos, rot }
    }

    /// Height of the lowest sole point of either foot, m.
    pub fn lowest_foot_z(&self, poses: &BodyPoses) -> f64 {
        self.foot_points
            .iter()
            .map(|(b, p)| (poses.pos[*b] + poses.rot[*b] * p.coords).z)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Angular velocity (world frame) that turns `a` into `b` in `dt` seconds.
pub fn angular_velocity(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, dt: f64) -> Vector3<f64> {
    (b * a.inverse()).scaled_axis() / dt
}
