//! The reference stream: validation of `/duet/reference` messages and the buffer the control loop reads.
//!
//! Every message is checked whole before any of it is used (docs/design.md section 9): a rejected message changes
//! nothing and is counted under its reason; an accepted one overwrites the joints it names (any subset)
//! in the current reference pose of each character.

use std::time::Instant;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::msgs::MultiDOFJointState;
use crate::humanoid::{BodyId, NUM_BODIES};
use crate::sim::Pose3d;

/// Index of character `a` (0) or `b` (1) in per-character arrays.
pub const CHARACTER_NAMES: [&str; 2] = ["a", "b"];

/// Why a reference message was rejected; each has its own counter in `/diagnostics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RejectReason {
    /// No joint names at all.
    Empty,
    /// `transforms` (or a non-empty `twist`) not as long as `joint_names`.
    LengthMismatch,
    /// A joint name that is not `a/<Body>` or `b/<Body>` of the canonical body list.
    UnknownJoint,
    /// The same joint twice in one message.
    DuplicateJoint,
    /// NaN or infinity in a transform or twist.
    NonFinite,
    /// A rotation whose quaternion norm is not 1 (within 1 %), e.g. all zeros.
    BadQuaternion,
    /// header.stamp earlier than the last accepted frame's.
    TimestampBackwards,
}

impl RejectReason {
    pub const ALL: [RejectReason; 7] = [
        RejectReason::Empty,
        RejectReason::LengthMismatch,
        RejectReason::UnknownJoint,
        RejectReason::DuplicateJoint,
        RejectReason::NonFinite,
        RejectReason::BadQuaternion,
        RejectReason::TimestampBackwards,
    ];
    /// The key used in `/diagnostics` (`rejected_<key>`).
    pub fn key(self) -> &'static str {
        match self {
            RejectReason::Empty => "empty",
            RejectReason::LengthMismatch => "length_mismatch",
            RejectReason::UnknownJoint => "unknown_joint",
            RejectReason::DuplicateJoint => "duplicate_joint",
            RejectReason::NonFinite => "non_finite",
            RejectReason::BadQuaternion => "bad_quaternion",
            RejectReason::TimestampBackwards => "timestamp_backwards",
        }
    }
    fn index(self) -> usize {
        RejectReason::ALL.iter().position(|r| *r == self).unwrap()
    }
}

/// A rejection: the reason and a message naming the joint or field.
#[derive(Clone, Debug, PartialEq)]
pub struct Rejection {
    pub reason: RejectReason,
    pub detail: String,
}

/// One validated update: for each named joint, which character and body, and its values.
#[derive(Clone, Debug)]
struct JointUpdate {
    character: usize,
    body: BodyId,
    translation: Vector3<f64>,
    rotation: UnitQuaternion<f64>,
    twist: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// Parses `a/L_Knee` into (character index, body).
pub fn parse_joint_name(name: &str) -> Option<(usize, BodyId)> {
    let (ch, body) = name.split_once('/')?;
    let c = CHARACTER_NAMES.iter().position(|n| *n == ch)?;
    Some((c, BodyId::from_name(body)?))
}

/// The joint name of a body of a character in the `/duet/reference` layout.
pub fn joint_name(character: usize, body: BodyId) -> String {
    format!("{}/{}", CHARACTER_NAMES[character], body.name())
}

fn finite3(v: &super::msgs::Vector3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// Checks a whole message; on success returns the per-joint updates and the frame time (seconds).
fn validate(
    msg: &MultiDOFJointState,
    last_stamp: Option<f64>,
) -> Result<(Vec<JointUpdate>, f64), Rejection> {
    let reject = |reason, detail: String| Err(Rejection { reason, detail });
    let n = msg.joint_names.len();
    if n == 0 {
        return reject(RejectReason::Empty, "no joint_names".into());
    }
    if msg.transforms.len() != n {
        return reject(
            RejectReason::LengthMismatch,
            format!("{} joint_names but {} transforms", n, msg.transforms.len()),
        );
    }
    if !msg.twist.is_empty() && msg.twist.len() != n {
        return reject(
            RejectReason::LengthMismatch,
            format!("{} joint_names but {} twists", n, msg.twist.len()),
        );
    }
    let mut seen = [[false; NUM_BODIES]; 2];
    let mut updates = Vec::with_capacity(n);
    for (i, name) in msg.joint_names.iter().enumerate() {
        let Some((c, body)) = parse_joint_name(name) else {
            return reject(
                RejectReason::UnknownJoint,
                format!("joint `{name}`: expected a/<Body> or b/<Body> with a canonical body name"),
            );
        };
        if std::mem::replace(&mut seen[c][body.0], true) {
            return reject(
                RejectReason::DuplicateJoint,
                format!("joint `{name}` given twice"),
            );
        }
        let t = &msg.transforms[i];
        let q = &t.rotation;
        let tw = msg.twist.get(i);
        if !finite3(&t.translation)
            || ![q.x, q.y, q.z, q.w].iter().all(|x| x.is_finite())
            || tw.is_some_and(|tw| !finite3(&tw.linear) || !finite3(&tw.angular))
        {
            return reject(
                RejectReason::NonFinite,
                format!("joint `{name}`: non-finite transform or twist"),
            );
        }
        let quat = Quaternion::new(q.w, q.x, q.y, q.z);
        let norm = quat.norm();
        if !((norm - 1.0).abs() <= 0.01) {
            return reject(
                RejectReason::BadQuaternion,
                format!("joint `{name}`: rotation quaternion norm {norm:.4}, expected 1"),
            );
        }
        let v = |v: &super::msgs::Vector3| Vector3::new(v.x, v.y, v.z);
        updates.push(JointUpdate {
            character: c,
            body,
            translation: v(&t.translation),
            rotation: UnitQuaternion::new_normalize(quat),
            twist: tw.map(|tw| (v(&tw.linear), v(&tw.angular))),
        });
    }
    let stamp = msg.header.stamp.as_secs();
    if let Some(last) = last_stamp {
        if stamp < last {
            return reject(RejectReason::TimestampBackwards,
                format!("header.stamp {stamp:.6} s is earlier than the last accepted frame's {last:.6} s"));
        }
    }
    Ok((updates, stamp))
}

/// What the reader task shares with the control loop: the current reference pose and the counters.
#[derive(Clone, Debug)]
pub struct ReferenceBuffer {
    /// Current reference pose of `a` and `b`: every accepted message overwrites the joints it names.
    pub pose: [Pose3d; 2],
    /// Pelvis linear and angular velocity (world) of each character, when the stream gave a twist.
    pub root_twist: [Option<(Vector3<f64>, Vector3<f64>)>; 2],
    /// Which characters the stream has ever named (a character never streamed keeps its demo/held pose).
    pub streamed: [bool; 2],
    /// header.stamp of the last accepted frame, seconds.
    pub last_stamp: Option<f64>,
    /// The raw stamp of the last accepted frame, echoed in `/duet/status`.
    pub last_stamp_raw: super::msgs::Time,
    /// Wall-clock time the last accepted frame arrived.
    pub last_received: Option<Instant>,
    /// Number of accepted messages since start.
    pub accepted: u64,
    rejected: [u64; RejectReason::ALL.len()],
    /// The latest rejection, for the diagnostics message text.
    pub last_rejection: Option<Rejection>,
}

impl ReferenceBuffer {
    pub fn new(initial: [Pose3d; 2]) -> ReferenceBuffer {
        ReferenceBuffer {
            pose: initial,
            root_twist: [None; 2],
            streamed: [false; 2],
            last_stamp: None,
            last_stamp_raw: Default::default(),
            last_received: None,
            accepted: 0,
            rejected: [0; RejectReason::ALL.len()],
            last_rejection: None,
        }
    }

    /// Validates one message and applies it, or counts its rejection. Returns the rejection, if any.
    pub fn offer(&mut self, msg: &MultiDOFJointState, now: Instant) -> Option<Rejection> {
        match validate(msg, self.last_stamp) {
            Ok((updates, stamp)) => {
                for u in updates {
                    let pose = &mut self.pose[u.character];
                    self.streamed[u.character] = true;
                    if u.body == BodyId::ROOT {
                        pose.root_pos = u.translation;
                        pose.root_rot = u.rotation;
                        self.root_twist[u.character] = u.twist;
                    } else {
                        pose.local_rot[u.body.0] = u.rotation;
                    }
                }
                self.last_stamp = Some(stamp);
                self.last_stamp_raw = msg.header.stamp;
                self.last_received = Some(now);
                self.accepted += 1;
                None
            }
            Err(r) => {
                self.rejected[r.reason.index()] += 1;
                self.last_rejection = Some(r.clone());
                Some(r)
            }
        }
    }

    pub fn rejected(&self, reason: RejectReason) -> u64 {
        self.rejected[reason.index()]
    }

    pub fn rejected_total(&self) -> u64 {
        self.rejected.iter().sum()
    }

    /// True while the last accepted frame is younger than `timeout_s`.
    pub fn is_live(&self, now: Instant, timeout_s: f64) -> bool {
        self.last_received
            .is_some_and(|t| now.duration_since(t).as_secs_f64() < timeout_s)
    }

    /// Seconds since the last accepted frame; -1 if none ever arrived.
    pub fn age_s(&self, now: Instant) -> f64 {
        self.last_received
            .map_or(-1.0, |t| now.duration_since(t).as_secs_f64())
    }

    /// Forgets the stream (after `/duet/reset` or a demo restart) but keeps the counters.
    pub fn forget_stamp(&mut self) {
        self.last_stamp = None;
    }
}

#[cfg(test)]
mod tests {
    use super::super::msgs::{Header, Quaternion as Q, Time, Transform, Twist, Vector3 as V};
    use super::*;

    fn msg(stamp: f64, joints: &[(&str, [f64; 3], [f64; 4])]) -> MultiDOFJointState {
        MultiDOFJointState {
            header: Header {
                stamp: Time::from_secs(stamp),
                frame_id: "world".into(),
            },
            joint_names: joints.iter().map(|j| j.0.to_string()).collect(),
            transforms: joints
                .iter()
                .map(|j| Transform {
                    translation: V {
                        x: j.1[0],
                        y: j.1[1],
                        z: j.1[2],
                    },
                    rotation: Q {
                        x: j.2[0],
                        y: j.2[1],
                        z: j.2[2],
                        w: j.2[3],
                    },
                })
                .collect(),
            twist: vec![],
            wrench: vec![],
        }
    }

    fn buffer() -> ReferenceBuffer {
        ReferenceBuffer::new([
            Pose3d::rest(Vector3::new(-0.5, 0.0, 0.96), 0.0),
            Pose3d::rest(Vector3::new(0.5, 0.0, 0.96), std::f64::consts::PI),
        ])
    }

    const ID: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

    #[test]
    fn accepted_subset_overwrites_only_named_joints() {
        let mut b = buffer();
        let s = (0.5f64).sqrt();
        let before = b.pose[1].clone();
        assert!(b
            .offer(
                &msg(
                    1.0,
                    &[
                        ("a/Pelvis", [1.0, 2.0, 0.9], ID),
                        ("a/L_Knee", [9.0, 9.0, 9.0], [s, 0.0, 0.0, s])
                    ]
                ),
                Instant::now()
            )
            .is_none());
        assert_eq!(b.pose[0].root_pos, Vector3::new(1.0, 2.0, 0.9));
        let knee = BodyId::from_name("L_Knee").unwrap().0;
        assert!((b.pose[0].local_rot[knee].angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(b.pose[0].local_rot[knee + 1], UnitQuaternion::identity());
        assert_eq!(b.pose[1], before, "character b untouched");
        assert_eq!(b.streamed, [true, false]);
        assert_eq!(b.accepted, 1);
    }

    #[test]
    fn every_bad_input_is_rejected_whole_and_counted_by_reason() {
        let mut b = buffer();
        let now = Instant::now();
        b.offer(&msg(2.0, &[("a/Pelvis", [0.0, 0.0, 1.0], ID)]), now);
        let good = b.pose.clone();
        let mut nan = msg(
            3.0,
            &[
                ("a/Pelvis", [0.5, 0.0, 1.0], ID),
                ("a/Head", [0.0; 3], [f64::NAN, 0.0, 0.0, 1.0]),
            ],
        );
        let cases: Vec<(MultiDOFJointState, RejectReason, &str)> = vec![
            (msg(3.0, &[]), RejectReason::Empty, "no joint_names"),
            (
                msg(
                    3.0,
                    &[("a/Pelvis", [0.5, 0.0, 1.0], ID), ("c/Head", [0.0; 3], ID)],
                ),
                RejectReason::UnknownJoint,
                "c/Head",
            ),
            (
                msg(3.0, &[("a/Hed", [0.0; 3], ID)]),
                RejectReason::UnknownJoint,
                "a/Hed",
            ),
            (
                msg(3.0, &[("a/Head", [0.0; 3], ID), ("a/Head", [0.0; 3], ID)]),
                RejectReason::DuplicateJoint,
                "a/Head",
            ),
            (nan.clone(), RejectReason::NonFinite, "a/Head"),
            (
                msg(3.0, &[("b/Head", [0.0; 3], [0.0; 4])]),
                RejectReason::BadQuaternion,
                "b/Head",
            ),
            (
                msg(1.0, &[("a/Pelvis", [0.5, 0.0, 1.0], ID)]),
                RejectReason::TimestampBackwards,
                "earlier",
            ),
        ];
        nan.transforms.pop();
        let mut all = cases;
        all.push((nan, RejectReason::LengthMismatch, "transforms"));
        for (m, reason, needle) in &all {
            let r = b.offer(m, now).expect("must be rejected");
            assert_eq!(r.reason, *reason, "{:?}", r);
            assert!(
                r.detail.contains(needle),
                "{:?} should name {needle}",
                r.detail
            );
            assert_eq!(
                b.pose, good,
                "a rejected message changes nothing ({reason:?})"
            );
        }
        assert_eq!(b.rejected(RejectReason::UnknownJoint), 2);
        assert_eq!(b.rejected_total(), all.len() as u64);
        assert_eq!(b.accepted, 1);
        // A good frame after all that is used.
        assert!(b
            .offer(&msg(3.0, &[("a/Pelvis", [0.7, 0.0, 1.0], ID)]), now)
            .is_none());
        assert_eq!(b.pose[0].root_pos.x, 0.7);
    }

    #[test]
    fn twist_must_match_and_be_finite() {
        let mut b = buffer();
        let mut m = msg(1.0, &[("a/Pelvis", [0.0, 0.0, 1.0], ID)]);
        m.twist = vec![Twist::default(), Twist::default()];
        assert_eq!(
            b.offer(&m, Instant::now()).unwrap().reason,
            RejectReason::LengthMismatch
        );
        m.twist = vec![Twist {
            linear: V {
                x: f64::INFINITY,
                y: 0.0,
                z: 0.0,
            },
            angular: V::default(),
        }];
        assert_eq!(
            b.offer(&m, Instant::now()).unwrap().reason,
            RejectReason::NonFinite
        );
        m.twist = vec![Twist {
            linear: V {
                x: 1.0,
                y: 0.0,
                z: 0.0,
            },
            angular: V::default(),
        }];
        assert!(b.offer(&m, Instant::now()).is_none());
        assert_eq!(b.root_twist[0].unwrap().0.x, 1.0);
    }

    #[test]
    fn joint_names_round_trip() {
        for c in 0..2 {
            for body in BodyId::all() {
                assert_eq!(parse_joint_name(&joint_name(c, body)), Some((c, body)));
            }
        }
    }
}
