//! How physically possible a two-character reference is, and what interaction it holds: per frame, how
//! deep the two characters' collision shapes interpenetrate and which bodies touch (shapes within
//! [`CONTACT_DISTANCE_M`]). The shapes are the simulator's own (`Shape::collision_shape`), placed by
//! the same forward kinematics the simulator's reset uses, so a reference that passes here is one the
//! simulation can follow without pushing the characters through each other.

use nalgebra::{Point3, UnitQuaternion};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::parry::query;
use rapier3d::prelude::SharedShape;
use serde::Serialize;

use crate::humanoid::{BodyId, Humanoid, NUM_BODIES};
use crate::motion::clip::Clip;
use crate::motion::fk::{BodyPoses, Skeleton};

/// Shapes closer than this count as touching, m (the 1 cm).
pub const CONTACT_DISTANCE_M: f64 = 0.01;

/// The deepest two-character penetration a reference may have, m. Measured on the eight real CMU pairs
/// (`duet-train inspect`, docs/motion.md "Plausibility", 2026-12-17): their largest depth is 60.6 mm
/// (20_02 + 21_02, linking arms: a's shoulder against b's elbow, where our upper arms are thicker than
/// the subjects'); the bar is that with a 25 % margin. A composed placement deeper than this is refused.
pub const MAX_PENETRATION_M: f64 = 0.075;

/// The characters' collision shapes, per body, in the body frame.
pub struct CollisionBodies {
    shapes: Vec<Vec<(SharedShape, Pose)>>,
    /// A sphere about each body's joint origin that holds all its shapes, m (a cheap first test).
    reach: [f64; NUM_BODIES],
}

impl CollisionBodies {
    pub fn new(humanoid: &Humanoid) -> CollisionBodies {
        let mut shapes = Vec::with_capacity(NUM_BODIES);
        let mut reach = [0.0f64; NUM_BODIES];
        for b in BodyId::all() {
            let body: Vec<(SharedShape, Pose)> = humanoid
                .body(b)
                .shapes
                .iter()
                .map(|s| s.collision_shape())
                .collect();
            for (shape, pose) in &body {
                let sphere = shape.compute_bounding_sphere(pose);
                reach[b.0] = reach[b.0].max((sphere.center().length() + sphere.radius()) as f64);
            }
            shapes.push(body);
        }
        CollisionBodies { shapes, reach }
    }
}

/// Two bodies of the two characters (a's, then b's) and their signed distance, m (negative: depth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyContact {
    pub a: BodyId,
    pub b: BodyId,
    pub distance_m: f64,
}

fn pose(p: &Point3<f64>, q: &UnitQuaternion<f64>) -> Pose {
    let c = q.quaternion().coords;
    Pose::from_parts(
        Vector::new(p.x as f32, p.y as f32, p.z as f32),
        Rotation::from_xyzw(c.x as f32, c.y as f32, c.z as f32, c.w as f32).normalize(),
    )
}

/// Every pair of bodies (a's, b's) whose shapes come within [`CONTACT_DISTANCE_M`] in one frame, with
/// the smallest signed distance between their shapes.
pub fn frame_contacts(bodies: &CollisionBodies, a: &BodyPoses, b: &BodyPoses) -> Vec<BodyContact> {
    let mut out = Vec::new();
    for i in 0..NUM_BODIES {
        let pi = pose(&a.pos[i], &a.rot[i]);
        for j in 0..NUM_BODIES {
            let far = (a.pos[i] - b.pos[j]).norm() - bodies.reach[i] - bodies.reach[j];
            if far > CONTACT_DISTANCE_M {
                continue;
            }
            let pj = pose(&b.pos[j], &b.rot[j]);
            let mut closest = f64::INFINITY;
            for (si, li) in &bodies.shapes[i] {
                for (sj, lj) in &bodies.shapes[j] {
                    let contact = query::contact(
                        &(pi * *li),
                        si.as_ref(),
                        &(pj * *lj),
                        sj.as_ref(),
                        CONTACT_DISTANCE_M as f32,
                    )
                    .expect("capsules, boxes and balls are supported by parry's contact query");
                    if let Some(c) = contact {
                        closest = closest.min(c.dist as f64);
                    }
                }
            }
            if closest <= CONTACT_DISTANCE_M {
                out.push(BodyContact {
                    a: BodyId(i),
                    b: BodyId(j),
                    distance_m: closest,
                });
            }
        }
    }
    out
}

/// One pair of touching bodies over a clip: in how many frames, first and last frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TouchingBodies {
    pub a: String,
    pub b: String,
    pub frames: usize,
    pub first: usize,
    pub last: usize,
}

/// Plausibility and contact of a two-character reference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairContact {
    /// Deepest interpenetration of the two characters' shapes over the clip, m (0: never inside).
    pub penetration_max_m: f64,
    /// Where that is: frame and the two bodies (a's, b's); `None` when the shapes never overlap.
    pub penetration_at: Option<(usize, String, String)>,
    /// Frames in which some shapes of the two characters are within [`CONTACT_DISTANCE_M`].
    pub contact_frames: Vec<usize>,
    /// `contact_frames` as a share of the clip's frames.
    pub contact_share: f64,
    /// Which bodies touch, most frames first.
    pub touching: Vec<TouchingBodies>,
}

impl PairContact {
    /// The kinds of contact the clip holds, from the bodies that touch: `hands` (wrist or hand on
    /// anything), `arm` (elbow or shoulder against the partner), `body` (trunk, head or legs against
    /// the partner); `none` if the characters never touch.
    pub fn kinds(&self) -> Vec<&'static str> {
        let kind = |name: &str| match name {
            "L_Wrist" | "L_Hand" | "R_Wrist" | "R_Hand" => "hands",
            "L_Elbow" | "R_Elbow" | "L_Shoulder" | "R_Shoulder" | "L_Thorax" | "R_Thorax" => "arm",
            _ => "body",
        };
        let mut kinds: Vec<&'static str> = Vec::new();
        for t in &self.touching {
            for k in [kind(&t.a), kind(&t.b)] {
                if !kinds.contains(&k) {
                    kinds.push(k);
                }
            }
        }
        if kinds.is_empty() {
            return vec!["none"];
        }
        kinds.sort_by_key(|k| ["hands", "arm", "body"].iter().position(|o| o == k));
        kinds
    }
}

/// The plausibility and contact report of a pair clip (`None` for a single character).
pub fn pair_contact(clip: &Clip, humanoid: &Humanoid) -> Option<PairContact> {
    if !clip.is_pair() {
        return None;
    }
    let sk = Skeleton::new(humanoid);
    let bodies = CollisionBodies::new(humanoid);
    let (ma, mb) = (&clip.characters[0], &clip.characters[1]);
    let mut report = PairContact {
        penetration_max_m: 0.0,
        penetration_at: None,
        contact_frames: Vec::new(),
        contact_share: 0.0,
        touching: Vec::new(),
    };
    for f in 0..clip.frames() {
        let contacts = frame_contacts(
            &bodies,
            &sk.forward(ma.root(f), &ma.rots(f)),
            &sk.forward(mb.root(f), &mb.rots(f)),
        );
        if contacts.is_empty() {
            continue;
        }
        report.contact_frames.push(f);
        for c in &contacts {
            if -c.distance_m > report.penetration_max_m {
                report.penetration_max_m = -c.distance_m;
                report.penetration_at = Some((f, c.a.name().to_string(), c.b.name().to_string()));
            }
            match report
                .touching
                .iter_mut()
                .find(|t| t.a == c.a.name() && t.b == c.b.name())
            {
                Some(t) => {
                    t.frames += 1;
                    t.last = f;
                }
                None => report.touching.push(TouchingBodies {
                    a: c.a.name().into(),
                    b: c.b.name().into(),
                    frames: 1,
                    first: f,
                    last: f,
                }),
            }
        }
    }
    report.contact_share = report.contact_frames.len() as f64 / clip.frames().max(1) as f64;
    report
        .touching
        .sort_by(|x, y| y.frames.cmp(&x.frames).then(x.first.cmp(&y.first)));
    Some(report)
}

/// Contact frames as ranges, `3-9, 14, 20-31`, for a person to read.
pub fn frame_ranges(frames: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let start = frames[i];
        while i + 1 < frames.len() && frames[i + 1] == frames[i] + 1 {
            i += 1;
        }
        parts.push(if frames[i] == start {
            start.to_string()
        } else {
            format!("{start}-{}", frames[i])
        });
        i += 1;
    }
    parts.join(", ")
}
