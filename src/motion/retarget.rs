//! Retargeting a source skeleton's motion onto our humanoid.
//!
//! A [`Rig`] says, per body of ours, which source joint's world rotation drives it and which source
//! bones its own bones stand for. Per frame and body, the world rotation is the one that best maps our
//! rest-pose bone directions onto the source's current bone directions (Wahba's problem, solved by SVD),
//! regularised towards the driving joint's rotation composed with a fixed rest-pose alignment. So:
//! - a source T-pose (bones pointing as ours do in our T-pose) maps to our T-pose (all identity);
//! - a body with one bone gets that bone's direction exactly and its twist from the source joint;
//! - a body with several bones (pelvis) gets the best common fit.
//!
//! Then: root translation scaled by leg length (one scale for both characters of a pair, about the shared
//! world origin, so their relative placement is kept), resampling to 30 Hz with slerp, and ground
//! alignment (lowest sole point over the clip at z = 0, per character).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::humanoid::{BodyId, NUM_BODIES};
use crate::motion::clip::{CharacterMotion, RetargetStats, CLIP_FPS};
use crate::motion::fk::Skeleton;
use crate::motion::source::SourceMotion;

/// One source bone (from joint -> to joint) that our bone (from body -> to body) stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct BoneMap {
    pub ours: (usize, usize),
    pub source: (usize, usize),
    /// Fitted per frame (true) or only measured (false).
    pub fit: bool,
}

/// How one source skeleton maps onto ours (indices into the source skeleton).
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    /// Which skeleton was recognised (CMU MotionBuilder names, CMU 3dsMax names, DeepMimic, SMPL).
    pub kind: &'static str,
    /// Per body of ours, the source joint whose world rotation drives it (None: keeps its parent's).
    pub drive: [Option<usize>; NUM_BODIES],
    /// The bones that are fitted per frame and measured by the bone-direction error.
    pub bones: Vec<BoneMap>,
    /// Rest alignment of end bodies with no fitted bone of their own: (our body, bone standing for its
    /// direction). Used only to align the body's frame to its driving joint's frame at rest.
    pub leaf_align: Vec<(usize, BoneMap)>,
    /// Source joints at the thigh's top, knee and ankle of each leg, for the leg length.
    pub legs: [[usize; 3]; 2],
    /// Source joints standing for our L_Hand and R_Hand (for the pair's closest hand distance).
    pub hands: Option<[usize; 2]>,
}

/// Name tables: for each of our body names, the source joint driving it, and the source bone per our bone.
struct RigTable {
    kind: &'static str,
    /// Every joint name the skeleton may contain (others are an error).
    known: &'static [&'static str],
    drive: [(&'static str, Option<&'static str>); NUM_BODIES],
    /// (our from, our to, source from, source to, fitted or only measured).
    bones: &'static [(&'static str, &'static str, &'static str, &'static str, bool)],
    /// (our body, our from, our to, source from, source to): see [`Rig::leaf_align`].
    leaf_align: &'static [(
        &'static str,
        &'static str,
        &'static str,
        &'static str,
        &'static str,
    )],
    legs: [[&'static str; 3]; 2],
    hands: Option<[&'static str; 2]>,
}

/// A bone whose direction the retargeting fits (and measures).
const FIT: bool = true;
/// A bone that is only measured: it belongs to a body whose orientation is taken from the source joint
/// as it is (pelvis, chest), because our joints there sit elsewhere than the source's.
const MEASURE: bool = false;

/// CMU BVH, MotionBuilder-friendly names (18_01, 19_01, 16_11, 141_16; 01_01 uses LFingers/RFingers).
const CMU_MB: RigTable = RigTable {
    kind: "CMU BVH (MotionBuilder names)",
    known: &[
        "Hips",
        "LHipJoint",
        "LeftUpLeg",
        "LeftLeg",
        "LeftFoot",
        "LeftToeBase",
        "RHipJoint",
        "RightUpLeg",
        "RightLeg",
        "RightFoot",
        "RightToeBase",
        "LowerBack",
        "Spine",
        "Spine1",
        "Neck",
        "Neck1",
        "Head",
        "LeftShoulder",
        "LeftArm",
        "LeftForeArm",
        "LeftHand",
        "LeftFingerBase",
        "LeftHandIndex1",
        "LFingers",
        "LThumb",
        "RightShoulder",
        "RightArm",
        "RightForeArm",
        "RightHand",
        "RightFingerBase",
        "RightHandIndex1",
        "RFingers",
        "RThumb",
    ],
    drive: [
        ("Pelvis", Some("Hips")),
        ("L_Hip", Some("LeftUpLeg")),
        ("L_Knee", Some("LeftLeg")),
        ("L_Ankle", Some("LeftFoot")),
        ("L_Toe", Some("LeftToeBase")),
        ("R_Hip", Some("RightUpLeg")),
        ("R_Knee", Some("RightLeg")),
        ("R_Ankle", Some("RightFoot")),
        ("R_Toe", Some("RightToeBase")),
        ("Torso", Some("LowerBack")),
        ("Spine", Some("Spine")),
        ("Chest", Some("Spine1")),
        ("Neck", Some("Neck1")),
        ("Head", Some("Head")),
        ("L_Thorax", Some("LeftShoulder")),
        ("L_Shoulder", Some("LeftArm")),
        ("L_Elbow", Some("LeftForeArm")),
        ("L_Wrist", Some("LeftHand")),
        ("L_Hand", Some("LeftFingerBase")),
        ("R_Thorax", Some("RightShoulder")),
        ("R_Shoulder", Some("RightArm")),
        ("R_Elbow", Some("RightForeArm")),
        ("R_Wrist", Some("RightHand")),
        ("R_Hand", Some("RightFingerBase")),
    ],
    bones: &[
        ("L_Hip", "R_Hip", "LeftUpLeg", "RightUpLeg", MEASURE),
        ("L_Hip", "L_Knee", "LeftUpLeg", "LeftLeg", FIT),
        ("L_Knee", "L_Ankle", "LeftLeg", "LeftFoot", FIT),
        ("L_Ankle", "L_Toe", "LeftFoot", "LeftToeBase", FIT),
        ("R_Hip", "R_Knee", "RightUpLeg", "RightLeg", FIT),
        ("R_Knee", "R_Ankle", "RightLeg", "RightFoot", FIT),
        ("R_Ankle", "R_Toe", "RightFoot", "RightToeBase", FIT),
        ("Torso", "Spine", "Hips", "Spine", FIT),
        ("Spine", "Chest", "Spine", "Spine1", FIT),
        ("Chest", "Neck", "Spine1", "Neck1", MEASURE),
        ("Neck", "Head", "Neck1", "Head", FIT),
        ("L_Thorax", "L_Shoulder", "Spine1", "LeftArm", FIT),
        ("L_Shoulder", "L_Elbow", "LeftArm", "LeftForeArm", FIT),
        ("L_Elbow", "L_Wrist", "LeftForeArm", "LeftHand", FIT),
        ("L_Wrist", "L_Hand", "LeftHand", "LeftHandIndex1", FIT),
        ("R_Thorax", "R_Shoulder", "Spine1", "RightArm", FIT),
        ("R_Shoulder", "R_Elbow", "RightArm", "RightForeArm", FIT),
        ("R_Elbow", "R_Wrist", "RightForeArm", "RightHand", FIT),
        ("R_Wrist", "R_Hand", "RightHand", "RightHandIndex1", FIT),
    ],
    leaf_align: &[
        ("L_Hand", "L_Wrist", "L_Hand", "LeftHand", "LeftHandIndex1"),
        (
            "R_Hand",
            "R_Wrist",
            "R_Hand",
            "RightHand",
            "RightHandIndex1",
        ),
    ],
    legs: [
        ["LeftUpLeg", "LeftLeg", "LeftFoot"],
        ["RightUpLeg", "RightLeg", "RightFoot"],
    ],
    hands: Some(["LeftHandIndex1", "RightHandIndex1"]),
};

/// CMU BVH, 3dsMax-friendly names (131_xx): same topology, other names (and arms down in the rest pose).
const CMU_MAX: RigTable = RigTable {
    kind: "CMU BVH (3dsMax names)",
    known: &[
        "Hips",
        "LHipJoint",
        "LeftHip",
        "LeftKnee",
        "LeftAnkle",
        "LeftToe",
        "RHipJoint",
        "RightHip",
        "RightKnee",
        "RightAnkle",
        "RightToe",
        "lowerback",
        "Chest",
        "Chest2",
        "lowerneck",
        "Neck",
        "Head",
        "LeftCollar",
        "LeftShoulder",
        "LeftElbow",
        "LeftWrist",
        "lhand",
        "LFingers",
        "LThumb",
        "RightCollar",
        "RightShoulder",
        "RightElbow",
        "RightWrist",
        "rhand",
        "RFingers",
        "RThumb",
    ],
    drive: [
        ("Pelvis", Some("Hips")),
        ("L_Hip", Some("LeftHip")),
        ("L_Knee", Some("LeftKnee")),
        ("L_Ankle", Some("LeftAnkle")),
        ("L_Toe", Some("LeftToe")),
        ("R_Hip", Some("RightHip")),
        ("R_Knee", Some("RightKnee")),
        ("R_Ankle", Some("RightAnkle")),
        ("R_Toe", Some("RightToe")),
        ("Torso", Some("lowerback")),
        ("Spine", Some("Chest")),
        ("Chest", Some("Chest2")),
        ("Neck", Some("Neck")),
        ("Head", Some("Head")),
        ("L_Thorax", Some("LeftCollar")),
        ("L_Shoulder", Some("LeftShoulder")),
        ("L_Elbow", Some("LeftElbow")),
        ("L_Wrist", Some("LeftWrist")),
        ("L_Hand", Some("lhand")),
        ("R_Thorax", Some("RightCollar")),
        ("R_Shoulder", Some("RightShoulder")),
        ("R_Elbow", Some("RightElbow")),
        ("R_Wrist", Some("RightWrist")),
        ("R_Hand", Some("rhand")),
    ],
    bones: &[
        ("L_Hip", "R_Hip", "LeftHip", "RightHip", MEASURE),
        ("L_Hip", "L_Knee", "LeftHip", "LeftKnee", FIT),
        ("L_Knee", "L_Ankle", "LeftKnee", "LeftAnkle", FIT),
        ("L_Ankle", "L_Toe", "LeftAnkle", "LeftToe", FIT),
        ("R_Hip", "R_Knee", "RightHip", "RightKnee", FIT),
        ("R_Knee", "R_Ankle", "RightKnee", "RightAnkle", FIT),
        ("R_Ankle", "R_Toe", "RightAnkle", "RightToe", FIT),
        ("Torso", "Spine", "Hips", "Chest", FIT),
        ("Spine", "Chest", "Chest", "Chest2", FIT),
        ("Chest", "Neck", "Chest2", "Neck", MEASURE),
        ("Neck", "Head", "Neck", "Head", FIT),
        ("L_Thorax", "L_Shoulder", "Chest2", "LeftShoulder", FIT),
        ("L_Shoulder", "L_Elbow", "LeftShoulder", "LeftElbow", FIT),
        ("L_Elbow", "L_Wrist", "LeftElbow", "LeftWrist", FIT),
        ("L_Wrist", "L_Hand", "LeftWrist", "LFingers", FIT),
        ("R_Thorax", "R_Shoulder", "Chest2", "RightShoulder", FIT),
        ("R_Shoulder", "R_Elbow", "RightShoulder", "RightElbow", FIT),
        ("R_Elbow", "R_Wrist", "RightElbow", "RightWrist", FIT),
        ("R_Wrist", "R_Hand", "RightWrist", "RFingers", FIT),
    ],
    leaf_align: &[
        ("L_Hand", "L_Wrist", "L_Hand", "LeftWrist", "LFingers"),
        ("R_Hand", "R_Wrist", "R_Hand", "RightWrist", "RFingers"),
    ],
    legs: [
        ["LeftHip", "LeftKnee", "LeftAnkle"],
        ["RightHip", "RightKnee", "RightAnkle"],
    ],
    hands: Some(["LFingers", "RFingers"]),
};

/// DeepMimic's 15-link humanoid: one chest joint for the whole spine, the neck joint carries the head,
/// no toes and no hands (the wrist is fixed).
const DEEPMIMIC: RigTable = RigTable {
    kind: "DeepMimic humanoid3d",
    known: &[
        "root",
        "chest",
        "neck",
        "right_hip",
        "right_knee",
        "right_ankle",
        "right_shoulder",
        "right_elbow",
        "right_wrist",
        "left_hip",
        "left_knee",
        "left_ankle",
        "left_shoulder",
        "left_elbow",
        "left_wrist",
    ],
    drive: [
        ("Pelvis", Some("root")),
        ("L_Hip", Some("left_hip")),
        ("L_Knee", Some("left_knee")),
        ("L_Ankle", Some("left_ankle")),
        ("L_Toe", None),
        ("R_Hip", Some("right_hip")),
        ("R_Knee", Some("right_knee")),
        ("R_Ankle", Some("right_ankle")),
        ("R_Toe", None),
        ("Torso", None),
        ("Spine", None),
        ("Chest", Some("chest")),
        ("Neck", Some("neck")),
        ("Head", None),
        ("L_Thorax", None),
        ("L_Shoulder", Some("left_shoulder")),
        ("L_Elbow", Some("left_elbow")),
        ("L_Wrist", Some("left_wrist")),
        ("L_Hand", None),
        ("R_Thorax", None),
        ("R_Shoulder", Some("right_shoulder")),
        ("R_Elbow", Some("right_elbow")),
        ("R_Wrist", Some("right_wrist")),
        ("R_Hand", None),
    ],
    bones: &[
        ("L_Hip", "R_Hip", "left_hip", "right_hip", MEASURE),
        ("L_Hip", "L_Knee", "left_hip", "left_knee", FIT),
        ("L_Knee", "L_Ankle", "left_knee", "left_ankle", FIT),
        ("R_Hip", "R_Knee", "right_hip", "right_knee", FIT),
        ("R_Knee", "R_Ankle", "right_knee", "right_ankle", FIT),
        ("Chest", "Neck", "chest", "neck", FIT),
        ("Chest", "L_Shoulder", "chest", "left_shoulder", MEASURE),
        ("Chest", "R_Shoulder", "chest", "right_shoulder", MEASURE),
        ("L_Shoulder", "L_Elbow", "left_shoulder", "left_elbow", FIT),
        ("L_Elbow", "L_Wrist", "left_elbow", "left_wrist", FIT),
        (
            "R_Shoulder",
            "R_Elbow",
            "right_shoulder",
            "right_elbow",
            FIT,
        ),
        ("R_Elbow", "R_Wrist", "right_elbow", "right_wrist", FIT),
    ],
    leaf_align: &[
        ("L_Wrist", "L_Elbow", "L_Wrist", "left_elbow", "left_wrist"),
        (
            "R_Wrist",
            "R_Elbow",
            "R_Wrist",
            "right_elbow",
            "right_wrist",
        ),
    ],
    legs: [
        ["left_hip", "left_knee", "left_ankle"],
        ["right_hip", "right_knee", "right_ankle"],
    ],
    hands: Some(["left_wrist", "right_wrist"]),
};

impl Rig {
    /// Recognise the source skeleton by its joint names and build its rig. An unknown joint name is an
    /// error naming the joint and where it was declared.
    pub fn for_source(m: &SourceMotion) -> Result<Rig> {
        let sk = &m.skeleton;
        if sk.names.iter().all(|n| BodyId::from_name(n).is_some()) && sk.len() == NUM_BODIES {
            return Ok(Rig::smpl());
        }
        let table = if sk.index("LeftCollar").is_some() {
            &CMU_MAX
        } else if sk.index("root").is_some() && sk.index("chest").is_some() {
            &DEEPMIMIC
        } else {
            &CMU_MB
        };
        for (j, name) in sk.names.iter().enumerate() {
            if !table.known.contains(&name.as_str()) {
                let at = match sk.decl_lines[j] {
                    0 => String::new(),
                    l => format!(" (line {l})"),
                };
                return Err(Error::Invalid {
                    file: m.file.clone(),
                    field: format!("joint `{name}`{at}"),
                    msg: format!(
                        "unknown joint name for the {} skeleton; known joints: {}",
                        table.kind,
                        table.known.join(", ")
                    ),
                });
            }
        }
        let find = |name: &str| {
            sk.index(name)
                .or_else(|| match name {
                    // The 2008 cgspeed release calls the finger joints LFingers/RFingers.
                    "LeftHandIndex1" => sk.index("LFingers"),
                    "RightHandIndex1" => sk.index("RFingers"),
                    _ => None,
                })
                .ok_or_else(|| Error::Invalid {
                    file: m.file.clone(),
                    field: format!("joint `{name}`"),
                    msg: format!("missing: the {} skeleton needs it", table.kind),
                })
        };
        let body = |name: &str| {
            BodyId::from_name(name)
                .expect("rig tables use canonical body names")
                .0
        };
        let mut drive = [None; NUM_BODIES];
        for (i, (ours, src)) in table.drive.iter().enumerate() {
            debug_assert_eq!(body(ours), i);
            drive[i] = src.map(find).transpose()?;
        }
        let bones = table
            .bones
            .iter()
            .map(|(of, ot, sf, st, fit)| {
                Ok(BoneMap {
                    ours: (body(of), body(ot)),
                    source: (find(sf)?, find(st)?),
                    fit: *fit,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let leaf_align = table
            .leaf_align
            .iter()
            .map(|(j, of, ot, sf, st)| {
                Ok((
                    body(j),
                    BoneMap {
                        ours: (body(of), body(ot)),
                        source: (find(sf)?, find(st)?),
                        fit: false,
                    },
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        let leg =
            |l: &[&str; 3]| -> Result<[usize; 3]> { Ok([find(l[0])?, find(l[1])?, find(l[2])?]) };
        let legs = [leg(&table.legs[0])?, leg(&table.legs[1])?];
        let hands = table
            .hands
            .map(|h| Ok::<_, Error>([find(h[0])?, find(h[1])?]))
            .transpose()?;
        Ok(Rig {
            kind: table.kind,
            drive,
            bones,
            leaf_align,
            legs,
            hands,
        })
    }

    /// SMPL topology (AMASS, InterHuman): joint j drives body j, no bone fitting (the source's bone
    /// lengths come from the SMPL body model, which we do not ship; the source skeleton is ours).
    pub fn smpl() -> Rig {
        Rig {
            kind: "SMPL (rotations copied)",
            drive: std::array::from_fn(Some),
            bones: Vec::new(),
            leaf_align: Vec::new(),
            legs: [[1, 2, 3], [5, 6, 7]],
            hands: Some([18, 23]),
        }
    }
}

/// Resample a source motion at `fps` (root: linear, joints: slerp) over its whole duration.
pub fn resample(m: &SourceMotion, fps: f64) -> SourceMotion {
    let t0 = m.times[0];
    let duration = m.times[m.frames() - 1] - t0;
    let n = (duration * fps + 1e-6).floor() as usize + 1;
    let mut out = SourceMotion {
        times: Vec::with_capacity(n),
        root_pos: Vec::new(),
        local_rot: Vec::new(),
        ..m.clone()
    };
    let mut k = 0;
    for i in 0..n {
        let t = t0 + i as f64 / fps;
        while k + 2 < m.frames() && m.times[k + 1] <= t {
            k += 1;
        }
        let (ta, tb) = (m.times[k], m.times[k + 1]);
        let u = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        out.times.push(i as f64 / fps);
        out.root_pos.push(m.root_pos[k].lerp(&m.root_pos[k + 1], u));
        out.local_rot.push(
            m.local_rot[k]
                .iter()
                .zip(&m.local_rot[k + 1])
                .map(|(a, b)| slerp(a, b, u))
                .collect(),
        );
    }
    out
}

/// Shortest-path slerp (q and -q are the same rotation).
pub fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, u: f64) -> UnitQuaternion<f64> {
    let b = if a.coords.dot(&b.coords) < 0.0 {
        UnitQuaternion::new_unchecked(-b.into_inner())
    } else {
        *b
    };
    a.try_slerp(&b, u, 1e-9).unwrap_or_else(|| a.nlerp(&b, u))
}

/// Rotation R minimising sum w |R u - v|^2 (Wahba's problem) by SVD.
fn wahba(pairs: &[(Vector3<f64>, Vector3<f64>, f64)]) -> UnitQuaternion<f64> {
    let mut b = Matrix3::zeros();
    for (u, v, w) in pairs {
        b += *w * v * u.transpose();
    }
    let svd = b.svd(true, true);
    let (uu, vt) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    let d = (uu * vt).determinant().signum();
    let r = uu * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    UnitQuaternion::from_matrix(&r)
}

/// Weight of the pull towards the driving joint's rotation, relative to a fitted bone (weight 1): small,
/// so bone directions win, but enough to fix the twist about a single bone.
const DRIVE_WEIGHT: f64 = 1e-3;

/// Per-body rest alignment: the rotation taking our rest bone directions to the source's rest bone
/// directions (every source rotation at identity), relative to the driving joint. Identity for bodies
/// with no fitted bone (their source frame at rest already matches ours: upright, facing forward).
pub fn rest_alignment(
    rig: &Rig,
    m: &SourceMotion,
    ours: &Skeleton,
) -> [UnitQuaternion<f64>; NUM_BODIES] {
    let (src_pos, _) = rest_pose(m).fk(0);
    let our_rest = ours.rest_positions();
    std::array::from_fn(|j| {
        let mut pairs: Vec<_> = fitted_pairs(rig, j, &our_rest, &src_pos).collect();
        for (_, b) in rig.leaf_align.iter().filter(|(body, _)| *body == j) {
            if let (Some(u), Some(v)) = (
                (our_rest[b.ours.1] - our_rest[b.ours.0]).try_normalize(1e-9),
                (src_pos[b.source.1] - src_pos[b.source.0]).try_normalize(1e-9),
            ) {
                pairs.push((u, v, 1.0));
            }
        }
        fit(UnitQuaternion::identity(), pairs)
    })
}

/// The world rotation of a body: `base` (the driving joint's rotation with the rest alignment) turned so
/// our bones point along the source's. One bone: the smallest such turn, exact. Several: Wahba's best fit
/// with a weak pull towards `base`.
fn fit(
    base: UnitQuaternion<f64>,
    pairs: Vec<(Vector3<f64>, Vector3<f64>, f64)>,
) -> UnitQuaternion<f64> {
    match pairs.as_slice() {
        [] => base,
        [(u, v, _)] => {
            let swing = UnitQuaternion::rotation_between(&(base * u), v).unwrap_or_else(|| {
                // Opposite directions: half a turn about any axis perpendicular to the bone.
                let axis = (base * u)
                    .cross(&Vector3::x())
                    .try_normalize(1e-6)
                    .unwrap_or_else(Vector3::y);
                UnitQuaternion::from_axis_angle(
                    &nalgebra::Unit::new_unchecked(axis),
                    std::f64::consts::PI,
                )
            });
            swing * base
        }
        _ => {
            let prior =
                [Vector3::x(), Vector3::y(), Vector3::z()].map(|e| (e, base * e, DRIVE_WEIGHT));
            wahba(&pairs.into_iter().chain(prior).collect::<Vec<_>>())
        }
    }
}

/// (our rest direction, source direction, weight 1) for the fitted bones of body `j`.
fn fitted_pairs<'a>(
    rig: &'a Rig,
    j: usize,
    our_rest: &'a [nalgebra::Point3<f64>; NUM_BODIES],
    src_pos: &'a [nalgebra::Point3<f64>],
) -> impl Iterator<Item = (Vector3<f64>, Vector3<f64>, f64)> + 'a {
    rig.bones
        .iter()
        .filter(move |b| b.fit && b.ours.0 == j)
        .filter_map(|b| {
            let u = (our_rest[b.ours.1] - our_rest[b.ours.0]).try_normalize(1e-9)?;
            let v = (src_pos[b.source.1] - src_pos[b.source.0]).try_normalize(1e-9)?;
            Some((u, v, 1.0))
        })
}

/// The source skeleton with every rotation at identity, root at the origin.
fn rest_pose(m: &SourceMotion) -> SourceMotion {
    SourceMotion {
        times: vec![0.0],
        root_pos: vec![Vector3::zeros()],
        local_rot: vec![vec![UnitQuaternion::identity(); m.skeleton.len()]],
        ..m.clone()
    }
}

/// Leg length (thigh + shin, mean of both legs) of the source skeleton, m.
pub fn source_leg_length(rig: &Rig, m: &SourceMotion) -> f64 {
    let (p, _) = rest_pose(m).fk(0);
    rig.legs
        .iter()
        .map(|[h, k, a]| (p[*k] - p[*h]).norm() + (p[*a] - p[*k]).norm())
        .sum::<f64>()
        / 2.0
}

/// Retarget one character frame by frame. `m` must already be at the output rate (see [`resample`]);
/// `scale` multiplies source positions about the world origin. Not yet ground-aligned.
pub fn retarget(m: &SourceMotion, rig: &Rig, ours: &Skeleton, scale: f64) -> CharacterMotion {
    let align = rest_alignment(rig, m, ours);
    let our_rest = ours.rest_positions();
    let (l_hip, r_hip) = (body_index("L_Hip"), body_index("R_Hip"));
    let our_hip_mid = (our_rest[l_hip].coords + our_rest[r_hip].coords) / 2.0 - our_rest[0].coords;
    let mut motion = CharacterMotion::default();
    for f in 0..m.frames() {
        let (src_pos, src_rot) = m.fk(f);
        let mut world = [UnitQuaternion::identity(); NUM_BODIES];
        for j in 0..NUM_BODIES {
            let base = match (rig.drive[j], BodyId(j).parent()) {
                (Some(s), _) => src_rot[s] * align[j],
                (None, Some(p)) => world[p.0],
                (None, None) => UnitQuaternion::identity(),
            };
            world[j] = fit(base, fitted_pairs(rig, j, &our_rest, &src_pos).collect());
        }
        // Our root goes where the midpoint of our hip joints lands on the source's (scaled): the source's
        // root joint may sit elsewhere in the pelvis (CMU's is ~5 cm behind and ~10 cm above the hips).
        let src_hips = (src_pos[rig.legs[0][0]].coords + src_pos[rig.legs[1][0]].coords) / 2.0;
        let root = src_hips * scale - world[0] * our_hip_mid;
        motion.push(root, &to_local(&world));
    }
    motion
}

fn body_index(name: &str) -> usize {
    BodyId::from_name(name).expect("canonical body name").0
}

/// World rotations -> local rotations (index 0 stays the root's world rotation).
fn to_local(world: &[UnitQuaternion<f64>; NUM_BODIES]) -> [UnitQuaternion<f64>; NUM_BODIES] {
    std::array::from_fn(|j| match BodyId(j).parent() {
        None => world[0],
        Some(p) => world[p.0].inverse() * world[j],
    })
}

/// Bone-direction error of a retargeted character against its (same-rate) source: mean and max over
/// frames and measured bones, and the mean per bone, degrees. None when the rig measures no bone.
pub fn bone_errors(
    motion: &CharacterMotion,
    m: &SourceMotion,
    rig: &Rig,
    ours: &Skeleton,
) -> Option<(f64, f64, Vec<f64>)> {
    if rig.bones.is_empty() {
        return None;
    }
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    let mut per_bone = vec![0.0; rig.bones.len()];
    for f in 0..motion.frames() {
        let (src_pos, _) = m.fk(f);
        let poses = ours.forward(motion.root(f), &motion.rots(f));
        for (i, b) in rig.bones.iter().enumerate() {
            let d_ours = poses.pos[b.ours.1] - poses.pos[b.ours.0];
            let d_src = src_pos[b.source.1] - src_pos[b.source.0];
            let e = d_ours.angle(&d_src).to_degrees();
            sum += e;
            max = max.max(e);
            n += 1;
            per_bone[i] += e / motion.frames() as f64;
        }
    }
    Some((sum / n as f64, max, per_bone))
}

/// Root-translation scale for one character or a pair: our leg length over the source's (mean over the
/// characters of a pair, so both scale alike about the shared origin and keep their placement).
pub fn pair_scale(ours: &Skeleton, sources: &[(&SourceMotion, &Rig)]) -> f64 {
    let sum: f64 = sources
        .iter()
        .map(|(m, r)| ours.leg_length / source_leg_length(r, m))
        .sum();
    sum / sources.len() as f64
}

/// Shift the root so the lowest sole point over the whole clip is at z = 0; returns the shift, m.
pub fn ground_align(motion: &mut CharacterMotion, ours: &Skeleton) -> f64 {
    let lowest = (0..motion.frames())
        .map(|f| ours.lowest_foot_z(&ours.forward(motion.root(f), &motion.rots(f))))
        .fold(f64::INFINITY, f64::min);
    for p in &mut motion.root_pos {
        p[2] = (p[2] as f64 - lowest) as f32;
    }
    -lowest
}

/// Closest distance between any hand of `a` and any hand of `b` over the frames, m.
pub fn closest_hand_distance(a: &[[Vector3<f64>; 2]], b: &[[Vector3<f64>; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(ha, hb)| {
            ha.iter()
                .flat_map(move |x| hb.iter().map(move |y| (x - y).norm()))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Hand points (L_Hand, R_Hand joints) of our character over the frames.
pub fn our_hands(motion: &CharacterMotion, ours: &Skeleton) -> Vec<[Vector3<f64>; 2]> {
    let (l, r) = (body_index("L_Hand"), body_index("R_Hand"));
    (0..motion.frames())
        .map(|f| {
            let p = ours.forward(motion.root(f), &motion.rots(f));
            [p.pos[l].coords, p.pos[r].coords]
        })
        .collect()
}

/// Source hand points (L, R) per frame, scaled like the root translation.
fn source_hands(m: &SourceMotion, rig: &Rig, scale: f64) -> Option<Vec<[Vector3<f64>; 2]>> {
    let [l, r] = rig.hands?;
    Some(
        (0..m.frames())
            .map(|f| {
                let (p, _) = m.fk(f);
                [p[l].coords * scale, p[r].coords * scale]
            })
            .collect(),
    )
}

/// Hands of the two characters closer than this in the source are brought to the source's relative
/// placement in full; beyond [`CONTACT_FADE_M`] they are left as retargeted; linear in between.
pub const CONTACT_FULL_M: f64 = 0.35;
pub const CONTACT_FADE_M: f64 = 0.6;

/// Keep hand-to-hand interaction: where a hand of `a` and a hand of `b` are close in the source, move
/// both (half each, two-bone IK on shoulder and elbow, wrist orientation kept) so their relative position
/// is the source's (scaled). Our arms are longer than most mocap subjects', so without this a hand-shake
/// would end with the hands inside each other.
pub fn preserve_hand_contacts(
    motions: &mut [CharacterMotion; 2],
    src_hands: [&[[Vector3<f64>; 2]]; 2],
    ours: &Skeleton,
) {
    const ARMS: [[&str; 4]; 2] = [
        ["L_Shoulder", "L_Elbow", "L_Wrist", "L_Hand"],
        ["R_Shoulder", "R_Elbow", "R_Wrist", "R_Hand"],
    ];
    for f in 0..motions[0].frames() {
        let poses = [0, 1].map(|c| ours.forward(motions[c].root(f), &motions[c].rots(f)));
        let mut shift = [[Vector3::zeros(); 2]; 2];
        for (ha, hb) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let (sa, sb) = (src_hands[0][f][ha], src_hands[1][f][hb]);
            let w = ((CONTACT_FADE_M - (sb - sa).norm()) / (CONTACT_FADE_M - CONTACT_FULL_M))
                .clamp(0.0, 1.0);
            if w == 0.0 {
                continue;
            }
            let (pa, pb) = (
                poses[0].pos[body_index(ARMS[ha][3])],
                poses[1].pos[body_index(ARMS[hb][3])],
            );
            let correction = w * ((sb - sa) - (pb - pa));
            shift[0][ha] -= correction / 2.0;
            shift[1][hb] += correction / 2.0;
        }
        for c in 0..2 {
            let mut world = poses[c].rot;
            let mut changed = false;
            for (side, arm) in ARMS.iter().enumerate() {
                if shift[c][side].norm() < 1e-6 {
                    continue;
                }
                let [s, e, w, _] = arm.map(body_index);
                let target = poses[c].pos[w] + shift[c][side];
                let fallback_axis = if side == 0 {
                    Vector3::z()
                } else {
                    -Vector3::z()
                };
                let (r_shoulder, r_elbow) = two_bone_ik(
                    poses[c].pos[s].coords,
                    poses[c].pos[e].coords,
                    poses[c].pos[w].coords,
                    target.coords,
                    world[e] * fallback_axis,
                );
                world[s] = r_shoulder * world[s];
                world[e] = r_shoulder * r_elbow * world[e];
                changed = true;
            }
            if changed {
                let mut local = motions[c].rots(f);
                for arm in ARMS {
                    let [s, e, w, _] = arm.map(body_index);
                    for j in [s, e, w] {
                        let p = BodyId(j).parent().expect("arm bodies have parents").0;
                        local[j] = world[p].inverse() * world[j];
                    }
                }
                let root = motions[c].root(f);
                let q = local.map(|q| q.quaternion().coords);
                motions[c].local_rot[f] = std::array::from_fn(|j| {
                    [q[j].x as f32, q[j].y as f32, q[j].z as f32, q[j].w as f32]
                });
                motions[c].root_pos[f] = [root.x as f32, root.y as f32, root.z as f32];
            }
        }
    }
}

/// Two-bone IK: world rotations to apply at the shoulder (to everything below it) and at the elbow (to
/// the forearm, before the shoulder's) so the wrist reaches `target` (or as close as the arm allows).
/// `bend_axis` is used when the arm is straight.
pub fn two_bone_ik(
    s: Vector3<f64>,
    e: Vector3<f64>,
    w: Vector3<f64>,
    target: Vector3<f64>,
    bend_axis: Vector3<f64>,
) -> (UnitQuaternion<f64>, UnitQuaternion<f64>) {
    let (l1, l2) = ((e - s).norm(), (w - e).norm());
    // max/min, not clamp: clamp panics on a bone shorter than 0.05 mm (lower bound above the upper).
    let d = (target - s)
        .norm()
        .max((l1 - l2).abs() + 1e-4)
        .min(l1 + l2 - 1e-4);
    let (a, b) = (s - e, w - e);
    let current = a.angle(&b);
    let desired = ((l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2))
        .clamp(-1.0, 1.0)
        .acos();
    let axis = a
        .cross(&b)
        .try_normalize(1e-9)
        .unwrap_or_else(|| bend_axis.normalize());
    let r_elbow =
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), desired - current);
    let w_bent = e + r_elbow * b;
    let r_shoulder = UnitQuaternion::rotation_between(&(w_bent - s), &(target - s))
        .unwrap_or_else(UnitQuaternion::identity);
    (r_shoulder, r_elbow)
}

/// Longest source motion an import takes, s (3 h: longer than any AMASS or CMU take). A file's frame
/// rate or frame times are its claim: fuzzing found an InterHuman rate of 5e-6 Hz (4 frames over 6.6 days) that made resampling
/// run (and allocate) without end.
pub const MAX_SOURCE_S: f64 = 3.0 * 3600.0;

/// Longest gap between two source frames, s. Motion capture samples at 24-480 Hz; a file whose frames
/// lie seconds apart is not motion, and resampling it to 30 Hz would make a few bytes into hours of
/// frames (fuzzing: a 6 KB InterHuman record at 0.0004 Hz became 335 MB and 1.4 s of work).
pub const MAX_FRAME_GAP_S: f64 = 1.0;

/// Farthest a source root may be from its origin, m.
pub const MAX_ROOT_M: f64 = 1e5;

/// Retarget one or two source motions into clip characters at 30 Hz, with the stats for the metadata.
pub fn retarget_all(
    sources: &[SourceMotion],
    ours: &Skeleton,
) -> Result<(Vec<CharacterMotion>, RetargetStats)> {
    for m in sources {
        let duration =
            m.times.last().copied().unwrap_or(0.0) - m.times.first().copied().unwrap_or(0.0);
        if !(duration >= 0.0 && duration <= MAX_SOURCE_S) {
            return Err(Error::Invalid { file: m.file.clone(), field: "frame times".into(), msg: format!(
                "{} frames spanning {duration} s (from the file's frame rate or frame durations); an import takes 0 to {MAX_SOURCE_S} s",
                m.frames()) });
        }
        if let Some(f) = m
            .times
            .windows(2)
            .position(|w| !(w[1] - w[0] <= MAX_FRAME_GAP_S))
        {
            return Err(Error::Invalid { file: m.file.clone(), field: "frame times".into(), msg: format!(
                "frames {f} and {} lie {} s apart (from the file's frame rate or frame durations); at most {MAX_FRAME_GAP_S} s",
                f + 1, m.times[f + 1] - m.times[f]) });
        }
        // Finite numbers can still overflow into infinities on the way (1e308 m translations, 1e308 rad
        // axis-angles: fuzzing found NaN reaching the hand IK's clamp).
        let bad_frame = (0..m.frames()).find(|&f| {
            !m.root_pos[f].iter().all(|v| v.abs() <= MAX_ROOT_M)
                || m.local_rot[f]
                    .iter()
                    .any(|q| !q.coords.iter().all(|v| v.is_finite()))
        });
        if let Some(f) = bad_frame {
            return Err(Error::Invalid {
                file: m.file.clone(),
                field: format!("frame {f}"),
                msg: format!(
                    "root position {:?} m (more than {MAX_ROOT_M} m out) or a non-finite rotation",
                    m.root_pos[f].as_slice()
                ),
            });
        }
    }
    let rigs = sources
        .iter()
        .map(Rig::for_source)
        .collect::<Result<Vec<_>>>()?;
    if sources.len() == 2 {
        let (a, b) = (&sources[0], &sources[1]);
        if a.times.last() != b.times.last() {
            let duration = |m: &SourceMotion| m.times.last().copied().unwrap_or(0.0);
            return Err(Error::motion(
                format!("{} and {}", a.file, b.file),
                format!(
                    "a pair needs one clock, but the durations differ ({:.4} s in {} frames and {:.4} s in {} frames)",
                    duration(a),
                    a.frames(),
                    duration(b),
                    b.frames()
                ),
            ));
        }
    }
    let pairs: Vec<_> = sources.iter().zip(&rigs).collect();
    let scale = pair_scale(ours, &pairs);
    let resampled: Vec<SourceMotion> = sources.iter().map(|m| resample(m, CLIP_FPS)).collect();
    let mut motions: Vec<CharacterMotion> = resampled
        .iter()
        .zip(&rigs)
        .map(|(m, rig)| {
            let mut c = retarget(m, rig, ours, scale);
            ground_align(&mut c, ours);
            c
        })
        .collect();
    let mut stats = RetargetStats {
        bone_dir_err_deg_mean: Vec::new(),
        bone_dir_err_deg_max: Vec::new(),
        scale: vec![scale; sources.len()],
        bone_dir_err_deg_per_bone: Vec::new(),
        source_hand_dist_min_m: None,
        hand_dist_min_m: None,
    };
    if motions.len() == 2 {
        let hands: Vec<_> = resampled
            .iter()
            .zip(&rigs)
            .filter_map(|(m, r)| source_hands(m, r, scale))
            .collect();
        if hands.len() == 2 {
            let mut pair: [CharacterMotion; 2] = [motions[0].clone(), motions[1].clone()];
            preserve_hand_contacts(&mut pair, [&hands[0], &hands[1]], ours);
            motions = pair.to_vec();
            stats.source_hand_dist_min_m =
                Some(closest_hand_distance(&hands[0], &hands[1]) / scale);
            stats.hand_dist_min_m = Some(closest_hand_distance(
                &our_hands(&motions[0], ours),
                &our_hands(&motions[1], ours),
            ));
        }
    }
    for ((motion, m), rig) in motions.iter().zip(&resampled).zip(&rigs) {
        if let Some((mean, max, per_bone)) = bone_errors(motion, m, rig, ours) {
            stats.bone_dir_err_deg_mean.push(mean);
            stats.bone_dir_err_deg_max.push(max);
            let names = |b: &BoneMap| {
                format!(
                    "{}->{}",
                    crate::humanoid::BODY_NAMES[b.ours.0],
                    crate::humanoid::BODY_NAMES[b.ours.1]
                )
            };
            stats.bone_dir_err_deg_per_bone.push(
                rig.bones
                    .iter()
                    .zip(per_bone)
                    .map(|(b, e)| (names(b), e))
                    .collect(),
            );
        }
    }
    Ok((motions, stats))
}
