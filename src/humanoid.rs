//! The humanoid description: `params/humanoid.yaml` parsed once into typed, validated plain data.
//!
//! The description is pure data; [`crate::sim`] inserts it into a rapier world (twice, for characters
//! `a` and `b`) and [`crate::export`] writes the same body as MJCF and URDF. Body order is the
//! canonical SMPL depth-first order of docs/design.md section 2 and is enforced at parse time, so a
//! [`BodyId`] means the same body in every module.

use std::path::Path;

use nalgebra::{Matrix3, Point3, SymmetricEigen, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{parse_yaml, Error, Result};

/// Number of bodies (SMPL topology).
pub const NUM_BODIES: usize = 24;
/// Number of PD-driven hinge DoFs: three per non-root body.
pub const NUM_DOFS: usize = 3 * (NUM_BODIES - 1);

/// Canonical body order (docs/design.md section 2), depth first.
pub const BODY_NAMES: [&str; NUM_BODIES] = [
    "Pelvis",
    "L_Hip",
    "L_Knee",
    "L_Ankle",
    "L_Toe",
    "R_Hip",
    "R_Knee",
    "R_Ankle",
    "R_Toe",
    "Torso",
    "Spine",
    "Chest",
    "Neck",
    "Head",
    "L_Thorax",
    "L_Shoulder",
    "L_Elbow",
    "L_Wrist",
    "L_Hand",
    "R_Thorax",
    "R_Shoulder",
    "R_Elbow",
    "R_Wrist",
    "R_Hand",
];

/// Parent of each body in canonical order (`None` for the root).
pub const BODY_PARENTS: [Option<usize>; NUM_BODIES] = [
    None,
    Some(0),
    Some(1),
    Some(2),
    Some(3),
    Some(0),
    Some(5),
    Some(6),
    Some(7),
    Some(0),
    Some(9),
    Some(10),
    Some(11),
    Some(12),
    Some(11),
    Some(14),
    Some(15),
    Some(16),
    Some(17),
    Some(11),
    Some(19),
    Some(20),
    Some(21),
    Some(22),
];

/// Index of a body in canonical order. A newtype so a body index cannot be used as a DoF index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// Index of a hinge DoF (0..69): DoF `3 * (body - 1) + axis` for axis x = 0, y = 1, z = 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DofId(pub usize);

impl BodyId {
    pub const ROOT: BodyId = BodyId(0);

    pub fn name(self) -> &'static str {
        BODY_NAMES[self.0]
    }

    pub fn parent(self) -> Option<BodyId> {
        BODY_PARENTS[self.0].map(BodyId)
    }

    pub fn from_name(name: &str) -> Option<BodyId> {
        BODY_NAMES.iter().position(|n| *n == name).map(BodyId)
    }

    /// The three hinge DoFs of this body's joint (none for the root).
    pub fn dofs(self) -> Option<[DofId; 3]> {
        (self.0 > 0).then(|| {
            let first = 3 * (self.0 - 1);
            [DofId(first), DofId(first + 1), DofId(first + 2)]
        })
    }

    pub fn all() -> impl Iterator<Item = BodyId> {
        (0..NUM_BODIES).map(BodyId)
    }
}

impl DofId {
    pub fn body(self) -> BodyId {
        BodyId(self.0 / 3 + 1)
    }

    pub fn axis(self) -> usize {
        self.0 % 3
    }

    /// `<Body>_x|y|z`, the name used in joint states and the exported models.
    pub fn name(self) -> String {
        format!("{}_{}", self.body().name(), ["x", "y", "z"][self.axis()])
    }
}

/// All 69 DoF names in order.
pub fn dof_names() -> Vec<String> {
    (0..NUM_DOFS).map(|i| DofId(i).name()).collect()
}

/// Collision and mass geometry in the body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ShapeEntry", into = "ShapeEntry")]
pub enum Shape {
    Capsule {
        from: [f64; 3],
        to: [f64; 3],
        radius: f64,
    },
    Box {
        center: [f64; 3],
        half_extents: [f64; 3],
    },
    Sphere {
        center: [f64; 3],
        radius: f64,
    },
}

impl Shape {
    /// This shape as the simulator collides it: a rapier shape and its pose in the body frame. The
    /// world's colliders and the reference plausibility check (`motion::contact`) both use it, so a
    /// reference is judged against the very geometry that will be simulated.
    pub fn collision_shape(&self) -> (rapier3d::prelude::SharedShape, rapier3d::math::Pose) {
        use rapier3d::math::{Pose, Vector};
        use rapier3d::prelude::SharedShape;
        let v = |p: &[f64; 3]| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32);
        match self {
            Shape::Capsule { from, to, radius } => (
                SharedShape::capsule(v(from), v(to), *radius as f32),
                Pose::IDENTITY,
            ),
            Shape::Box {
                center,
                half_extents: [x, y, z],
            } => (
                SharedShape::cuboid(*x as f32, *y as f32, *z as f32),
                Pose::from_translation(v(center)),
            ),
            Shape::Sphere { center, radius } => (
                SharedShape::ball(*radius as f32),
                Pose::from_translation(v(center)),
            ),
        }
    }
}

/// The YAML form of a shape: a one-key map (`capsule: {...}`), which serde_yaml 0.9 does not accept
/// for a plain enum.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeEntry {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    capsule: Option<CapsuleFields>,
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    cuboid: Option<BoxFields>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sphere: Option<SphereFields>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CapsuleFields {
    from: [f64; 3],
    to: [f64; 3],
    radius: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxFields {
    center: [f64; 3],
    half_extents: [f64; 3],
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFields {
    center: [f64; 3],
    radius: f64,
}

impl TryFrom<ShapeEntry> for Shape {
    type Error = String;
    fn try_from(e: ShapeEntry) -> std::result::Result<Shape, String> {
        match (e.capsule, e.cuboid, e.sphere) {
            (Some(c), None, None) => Ok(Shape::Capsule {
                from: c.from,
                to: c.to,
                radius: c.radius,
            }),
            (None, Some(b), None) => Ok(Shape::Box {
                center: b.center,
                half_extents: b.half_extents,
            }),
            (None, None, Some(s)) => Ok(Shape::Sphere {
                center: s.center,
                radius: s.radius,
            }),
            _ => Err("a shape is exactly one of `capsule`, `box`, `sphere`".into()),
        }
    }
}

impl From<Shape> for ShapeEntry {
    fn from(s: Shape) -> ShapeEntry {
        match s {
            Shape::Capsule { from, to, radius } => ShapeEntry {
                capsule: Some(CapsuleFields { from, to, radius }),
                ..Default::default()
            },
            Shape::Box {
                center,
                half_extents,
            } => ShapeEntry {
                cuboid: Some(BoxFields {
                    center,
                    half_extents,
                }),
                ..Default::default()
            },
            Shape::Sphere { center, radius } => ShapeEntry {
                sphere: Some(SphereFields { center, radius }),
                ..Default::default()
            },
        }
    }
}

/// A joint's three hinge DoFs: limits (rad) per axis, PD gains and torque limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
    /// Stiffness, N m/rad.
    pub kp: f64,
    /// Damping, N m s/rad.
    pub kd: f64,
    /// Largest torque per hinge, N m.
    pub torque_limit: f64,
}

impl Joint {
    pub fn limits(&self) -> [[f64; 2]; 3] {
        [self.x, self.y, self.z]
    }
}

/// One body as written in the YAML file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDesc {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// Joint position relative to the parent's joint in the rest pose (root: initial position).
    pub offset: [f64; 3],
    /// kg.
    pub mass: f64,
    /// [ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass, kg m^2; derived from the shapes if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[f64; 6]>,
    pub shapes: Vec<Shape>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<Joint>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanoidFile {
    name: String,
    /// Standing height, m (informational; the geometry defines the body).
    height: f64,
    bodies: Vec<BodyDesc>,
}

/// Mass properties of one body in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProps {
    pub mass: f64,
    pub com: Point3<f64>,
    /// Inertia tensor about the centre of mass, body axes.
    pub inertia: Matrix3<f64>,
}

impl MassProps {
    /// Principal moments and the rotation from the principal frame to the body frame.
    pub fn principal(&self) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let eig = SymmetricEigen::new(self.inertia);
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let rot = nalgebra::Rotation3::from_matrix_unchecked(axes);
        (eig.eigenvalues, UnitQuaternion::from_rotation_matrix(&rot))
    }
}

/// The validated humanoid: bodies in canonical order with their mass properties resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Humanoid {
    pub name: String,
    pub height: f64,
    pub bodies: Vec<BodyDesc>,
    pub mass_props: Vec<MassProps>,
}

impl Humanoid {
    /// The description shipped in the repo, embedded at build time so binaries work from any directory.
    pub fn default_description() -> Humanoid {
        Humanoid::from_yaml_str(
            include_str!("../params/humanoid.yaml"),
            "params/humanoid.yaml",
        )
        .expect("shipped params/humanoid.yaml is valid (checked by tests)")
    }

    pub fn from_file(path: &Path) -> Result<Humanoid> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Humanoid::from_yaml_str(&text, &path.display().to_string())
    }

    /// Parse and validate; `source` names the file in errors.
    pub fn from_yaml_str(text: &str, source: &str) -> Result<Humanoid> {
        let file: HumanoidFile = parse_yaml(text, source)?;
        let invalid = |field: String, msg: String| Error::Invalid {
            file: source.to_string(),
            field,
            msg,
        };
        if !(file.height.is_finite() && file.height > 0.0) {
            return Err(invalid(
                "height".into(),
                format!("must be a positive number, got {}", file.height),
            ));
        }
        // Every canonical body exactly once, in canonical order.
        for (i, expected) in BODY_NAMES.iter().enumerate() {
            match file.bodies.get(i) {
                Some(b) if b.name == *expected => {}
                Some(b) => {
                    let msg = if BodyId::from_name(&b.name).is_none() {
                        format!(
                            "unknown body `{}`; expected `{expected}` here (canonical order: {})",
                            b.name,
                            BODY_NAMES.join(", ")
                        )
                    } else {
                        format!(
                            "body `{}` out of order or duplicated; expected `{expected}`",
                            b.name
                        )
                    };
                    return Err(invalid(format!("bodies[{i}].name"), msg));
                }
                None => {
                    return Err(invalid(
                        format!("bodies[{i}]"),
                        format!("missing body `{expected}`"),
                    ));
                }
            }
        }
        if file.bodies.len() > NUM_BODIES {
            let extra = &file.bodies[NUM_BODIES];
            return Err(invalid(
                format!("bodies[{NUM_BODIES}].name"),
                format!("unknown extra body `{}`", extra.name),
            ));
        }
        let mut mass_props = Vec::with_capacity(NUM_BODIES);
        for (i, b) in file.bodies.iter().enumerate() {
            let f = |field: &str| format!("bodies[{i}] ({}).{field}", b.name);
            let expected_parent = BODY_PARENTS[i].map(|p| BODY_NAMES[p]);
            if b.parent.as_deref() != expected_parent {
                return Err(invalid(
                    f("parent"),
                    format!("expected {:?}, got {:?}", expected_parent, b.parent),
                ));
            }
            check_finite(&b.offset, &f("offset")).map_err(|m| invalid(f("offset"), m))?;
            if !(b.mass.is_finite() && b.mass > 0.0) {
                return Err(invalid(
                    f("mass"),
                    format!("must be a positive number of kg, got {}", b.mass),
                ));
            }
            if b.shapes.is_empty() {
                return Err(invalid(f("shapes"), "needs at least one shape".into()));
            }
            for (s, shape) in b.shapes.iter().enumerate() {
                validate_shape(shape).map_err(|m| invalid(format!("{}[{s}]", f("shapes")), m))?;
            }
            match (&b.joint, i) {
                (Some(_), 0) => {
                    return Err(invalid(
                        f("joint"),
                        "the root is free and has no joint".into(),
                    ))
                }
                (None, i) if i > 0 => return Err(invalid(f("joint"), "missing joint".into())),
                (Some(j), _) => validate_joint(j)
                    .map_err(|(field, m)| invalid(f(&format!("joint.{field}")), m))?,
                _ => {}
            }
            let mut props = shapes_mass_props(&b.shapes, b.mass);
            if let Some(inertia) = b.inertia {
                check_finite(&inertia, "inertia").map_err(|m| invalid(f("inertia"), m))?;
                let [xx, yy, zz, xy, xz, yz] = inertia;
                props.inertia = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
                if props
                    .inertia
                    .symmetric_eigenvalues()
                    .iter()
                    .any(|e| *e <= 0.0)
                {
                    return Err(invalid(f("inertia"), "must be positive definite".into()));
                }
            }
            mass_props.push(props);
        }
        Ok(Humanoid {
            name: file.name,
            height: file.height,
            bodies: file.bodies,
            mass_props,
        })
    }

    pub fn body(&self, id: BodyId) -> &BodyDesc {
        &self.bodies[id.0]
    }

    pub fn joint(&self, id: BodyId) -> Option<&Joint> {
        self.bodies[id.0].joint.as_ref()
    }

    pub fn total_mass(&self) -> f64 {
        self.mass_props.iter().map(|m| m.mass).sum()
    }

    pub fn offset(&self, id: BodyId) -> Vector3<f64> {
        Vector3::from(self.bodies[id.0].offset)
    }

    /// Every body's joint offset from its parent's joint (the root's: its rest position).
    pub fn offsets(&self) -> [Vector3<f64>; NUM_BODIES] {
        std::array::from_fn(|j| self.offset(BodyId(j)))
    }

    /// World positions of every joint in the rest pose (T-pose, root at its `offset`).
    pub fn rest_positions(&self) -> [Point3<f64>; NUM_BODIES] {
        let offsets = self.offsets();
        forward_kinematics(
            &offsets,
            offsets[0],
            UnitQuaternion::identity(),
            &[UnitQuaternion::identity(); NUM_BODIES],
        )
        .0
    }

    /// Per-DoF PD gains and torque limits, in DoF order.
    pub fn dof_gains(&self) -> Vec<(f64, f64, f64)> {
        (0..NUM_DOFS)
            .map(|d| {
                let j = self
                    .joint(DofId(d).body())
                    .expect("non-root bodies have joints");
                (j.kp, j.kd, j.torque_limit)
            })
            .collect()
    }

    /// Per-DoF limits [lo, hi] in radians.
    pub fn dof_limits(&self) -> Vec<[f64; 2]> {
        (0..NUM_DOFS)
            .map(|d| {
                let id = DofId(d);
                self.joint(id.body())
                    .expect("non-root bodies have joints")
                    .limits()[id.axis()]
            })
            .collect()
    }

    /// A stable hash of the description (FNV-1a over its canonical YAML), stored with policies so the node
    /// can refuse a policy trained on another body.
    pub fn hash(&self) -> String {
        let file = HumanoidFile {
            name: self.name.clone(),
            height: self.height,
            bodies: self.bodies.clone(),
        };
        let text = serde_yaml::to_string(&file).expect("plain data serialises");
        format!("{:016x}", fnv1a(text.as_bytes()))
    }
}

pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn check_finite(v: &[f64], what: &str) -> std::result::Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("{what} must be finite numbers, got {v:?}"))
    }
}

fn validate_shape(shape: &Shape) -> std::result::Result<(), String> {
    let positive = |x: f64, what: &str| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(format!(
                "{what} must be a positive number of metres, got {x}"
            ))
        }
    };
    match shape {
        Shape::Capsule { from, to, radius } => {
            check_finite(from, "capsule.from")?;
            check_finite(to, "capsule.to")?;
            positive(*radius, "capsule.radius")
        }
        Shape::Box {
            center,
            half_extents,
        } => {
            check_finite(center, "box.center")?;
            half_extents
                .iter()
                .try_for_each(|h| positive(*h, "box.half_extents"))
        }
        Shape::Sphere { center, radius } => {
            check_finite(center, "sphere.center")?;
            positive(*radius, "sphere.radius")
        }
    }
}

fn validate_joint(j: &Joint) -> std::result::Result<(), (String, String)> {
    for (axis, lim) in ["x", "y", "z"].iter().zip(j.limits()) {
        let ok = lim.iter().all(|v| v.is_finite())
            && lim[0] < lim[1]
            && lim[0] >= -std::f64::consts::PI
            && lim[1] <= std::f64::consts::PI;
        if !ok {
            return Err((
                axis.to_string(),
                format!("limits must satisfy -pi <= lo < hi <= pi (radians), got {lim:?}"),
            ));
        }
    }
    for (field, v) in [("kp", j.kp), ("kd", j.kd), ("torque_limit", j.torque_limit)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err((
                field.to_string(),
                format!("must be a non-negative number, got {v}"),
            ));
        }
    }
    if j.torque_limit == 0.0 {
        return Err(("torque_limit".into(), "must be positive".into()));
    }
    Ok(())
}

/// Mass properties of a union of shapes (overlaps ignored) scaled to `mass`, as a uniform solid.
pub fn shapes_mass_props(shapes: &[Shape], mass: f64) -> MassProps {
    // Per shape: volume, centroid, inertia about the centroid per unit density.
    let parts: Vec<(f64, Vector3<f64>, Matrix3<f64>)> =
        shapes.iter().map(shape_unit_props).collect();
    let volume: f64 = parts.iter().map(|p| p.0).sum();
    let density = mass / volume;
    let com = parts.iter().map(|(v, c, _)| c * *v).sum::<Vector3<f64>>() / volume;
    let mut inertia = Matrix3::zeros();
    for (v, c, i) in &parts {
        let m = v * density;
        let d = c - com;
        // Parallel axis theorem.
        inertia += i * density + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
    }
    MassProps {
        mass,
        com: Point3::from(com),
        inertia,
    }
}

fn shape_unit_props(shape: &Shape) -> (f64, Vector3<f64>, Matrix3<f64>) {
    use std::f64::consts::PI;
    match shape {
        Shape::Sphere { center, radius } => {
            let v = 4.0 / 3.0 * PI * radius.powi(3);
            (
                v,
                Vector3::from(*center),
                Matrix3::identity() * (0.4 * v * radius * radius),
            )
        }
        Shape::Box {
            center,
            half_extents: [a, b, c],
        } => {
            let v = 8.0 * a * b * c;
            let (x, y, z) = ((2.0 * a).powi(2), (2.0 * b).powi(2), (2.0 * c).powi(2));
            (
                v,
                Vector3::from(*center),
                Matrix3::from_diagonal(&Vector3::new(y + z, x + z, x + y)) * (v / 12.0),
            )
        }
        Shape::Capsule {
            from,
            to,
            radius: r,
        } => {
            let (p0, p1) = (Vector3::from(*from), Vector3::from(*to));
            let axis = p1 - p0;
            let h = axis.norm();
            let (r2, h2) = (r * r, h * h);
            let vc = PI * r2 * h; // cylinder
            let vs = 4.0 / 3.0 * PI * r2 * r; // two hemispheres
                                              // Standard solid-capsule moments per unit density about the centre (axis along local z).
            let i_axial = vc * r2 / 2.0 + vs * 2.0 * r2 / 5.0;
            let i_trans =
                vc * (h2 / 12.0 + r2 / 4.0) + vs * (2.0 * r2 / 5.0 + h2 / 4.0 + 3.0 * h * r / 8.0);
            let dir = if h > 1e-12 { axis / h } else { Vector3::z() };
            let inertia =
                Matrix3::identity() * i_trans + dir * dir.transpose() * (i_axial - i_trans);
            (vc + vs, (p0 + p1) / 2.0, inertia)
        }
    }
}

/// Rotation of three hinges x, y, z applied in that order (intrinsic): R = Rx(a) Ry(b) Rz(c).
pub fn hinge_rotation(angles: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angles[0])
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angles[1])
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angles[2])
}

/// Inverse of [`hinge_rotation`]: the intrinsic x-y-z angles of a rotation, y in [-pi/2, pi/2].
pub fn hinge_angles(q: &UnitQuaternion<f64>) -> [f64; 3] {
    // R = Rx Ry Rz has R[0][2] = sin b, R[1][2] = -sin a cos b, R[2][2] = cos a cos b,
    // R[0][1] = -cos b sin c, R[0][0] = cos b cos c.
    let m = q.to_rotation_matrix();
    let m = m.matrix();
    let b = m[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-m[(1, 2)]).atan2(m[(2, 2)]);
    let c = (-m[(0, 1)]).atan2(m[(0, 0)]);
    [a, b, c]
}

/// The hinge angles of `q` for a joint with `limits`. Every rotation has two x-y-z triples in (-pi, pi]:
/// the principal one (|y| <= pi/2) and (a + pi, pi - y, c + pi). Take the principal one unless it lies
/// outside the limits and the other does not (e.g. a knee bent past 90 degrees), else the one
/// violating the limits least. A rotation decides its hinge angles; no history is needed.
pub fn hinge_angles_within(q: &UnitQuaternion<f64>, limits: &[[f64; 2]; 3]) -> [f64; 3] {
    use std::f64::consts::{PI, TAU};
    let principal = hinge_angles(q);
    let wrap = |v: f64| v - TAU * (v / TAU).round();
    let [a, b, c] = principal;
    let other = [wrap(a + PI), wrap(PI - b), wrap(c + PI)];
    let outside = |t: &[f64; 3]| -> f64 {
        (0..3)
            .map(|k| (limits[k][0] - t[k]).max(0.0) + (t[k] - limits[k][1]).max(0.0))
            .sum()
    };
    if outside(&other) < outside(&principal) {
        other
    } else {
        principal
    }
}

/// Hinge velocities (x, y, z rates) from the child's angular velocity relative to the parent, expressed
/// in the child frame, at hinge angles `angles`.
pub fn hinge_rates(angles: [f64; 3], omega_child: Vector3<f64>) -> [f64; 3] {
    // omega_child = Rz^T Ry^T e_x * da + Rz^T e_y * db + e_z * dc.
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angles[2]);
    let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angles[1]);
    let cx = (rz.inverse() * ry.inverse()) * Vector3::x();
    let cy = rz.inverse() * Vector3::y();
    let jac = Matrix3::from_columns(&[cx, cy, Vector3::z()]);
    match jac.lu().solve(&omega_child) {
        Some(r) if r.iter().all(|v| v.is_finite()) => [r[0], r[1], r[2]],
        // Gimbal lock (y = +-pi/2): fall back to a least-norm answer.
        _ => {
            let svd = jac.svd(true, true);
            let r = svd
                .solve(&omega_child, 1e-9)
                .unwrap_or_else(|_| Vector3::zeros());
            [r[0], r[1], r[2]]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_description_parses_with_expected_mass() {
        let h = Humanoid::default_description();
        assert_eq!(h.bodies.len(), NUM_BODIES);
        assert!((h.total_mass() - 69.74).abs() < 1e-9, "{}", h.total_mass());
        let rest = h.rest_positions();
        // Head sphere top at ~1.70 m, feet on the ground.
        assert!((rest[13].z - 1.55).abs() < 1e-9);
        assert_eq!(dof_names()[0], "L_Hip_x");
        assert_eq!(dof_names()[68], "R_Hand_z");
    }

    #[test]
    fn hinge_angles_round_trip() {
        for a in [-1.2, -0.3, 0.0, 0.4, 1.1] {
            for b in [-1.4, -0.2, 0.0, 0.7] {
                for c in [-2.5, 0.0, 0.9, 3.0] {
                    let q = hinge_rotation([a, b, c]);
                    let back = hinge_angles(&q);
                    let q2 = hinge_rotation(back);
                    assert!(q.angle_to(&q2) < 1e-9, "{a} {b} {c} -> {back:?}");
                    assert!((back[0] - a).abs() < 1e-9 && (back[1] - b).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn hinge_angles_within_picks_the_triple_inside_the_limits() {
        // A knee bent past 90 degrees: the principal triple has |x|, |z| near pi, outside the limits.
        let knee = [[-0.3, 0.3], [-0.1, 2.6], [-0.4, 0.4]];
        let t = [0.1, 1.9, -0.2];
        let got = hinge_angles_within(&hinge_rotation(t), &knee);
        for k in 0..3 {
            assert!((got[k] - t[k]).abs() < 1e-9, "{got:?}");
        }
        // A wide joint keeps the principal triple; both describe the same rotation.
        let wide = [[-3.0, 3.0]; 3];
        let q = hinge_rotation([1.0, 1.9, 1.0]);
        let got = hinge_angles_within(&q, &wide);
        assert!(got[1].abs() <= std::f64::consts::FRAC_PI_2 + 1e-12);
        assert!(hinge_rotation(got).angle_to(&q) < 1e-9);
    }

    #[test]
    fn hinge_rates_match_finite_differences() {
        let angles = [0.3, -0.4, 0.8];
        let rates = [0.5, -1.1, 0.7];
        let dt = 1e-6;
        let q0 = hinge_rotation(angles);
        let next = [
            angles[0] + rates[0] * dt,
            angles[1] + rates[1] * dt,
            angles[2] + rates[2] * dt,
        ];
        let q1 = hinge_rotation(next);
        // Child-frame angular velocity: q0^-1 q1 = exp(omega dt).
        let omega = (q0.inverse() * q1).scaled_axis() / dt;
        let back = hinge_rates(angles, omega);
        for i in 0..3 {
            assert!((back[i] - rates[i]).abs() < 1e-4, "{back:?}");
        }
    }

    #[test]
    fn capsule_mass_props_match_closed_form_cylinder_limit() {
        // A capsule with a tiny radius approaches a thin rod: I = m L^2 / 12.
        let p = shapes_mass_props(
            &[Shape::Capsule {
                from: [0.0, 0.0, -0.5],
                to: [0.0, 0.0, 0.5],
                radius: 1e-4,
            }],
            2.0,
        );
        assert!((p.inertia[(0, 0)] - 2.0 / 12.0).abs() < 1e-3);
        assert!(p.inertia[(2, 2)] < 1e-6);
    }
}

/// Forward kinematics, the one implementation: world joint positions and rotations of every body from
/// the root's pose and each body's rotation relative to its parent (`local[0]` is not read).
pub fn forward_kinematics(
    offsets: &[Vector3<f64>; NUM_BODIES],
    root_pos: Vector3<f64>,
    root_rot: UnitQuaternion<f64>,
    local: &[UnitQuaternion<f64>; NUM_BODIES],
) -> ([Point3<f64>; NUM_BODIES], [UnitQuaternion<f64>; NUM_BODIES]) {
    let mut pos = [Point3::origin(); NUM_BODIES];
    let mut rot = [UnitQuaternion::identity(); NUM_BODIES];
    for j in 0..NUM_BODIES {
        match BODY_PARENTS[j] {
            None => {
                pos[j] = Point3::from(root_pos);
                rot[j] = root_rot;
            }
            Some(p) => {
                pos[j] = pos[p] + rot[p] * offsets[j];
                rot[j] = rot[p] * local[j];
            }
        }
    }
    (pos, rot)
}
