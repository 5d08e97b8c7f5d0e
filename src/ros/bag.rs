//! A recorded bag of duet-node's topics, scored offline (`duet-train eval --bag`): per character the MPJPE
//! and success of evaluation (docs/design.md section 5), and the contact impulses and falls of
//! `/duet/status`. Reads MCAP: the node's own recording, or a rosbag2 directory with MCAP storage (what
//! `launch_scripts/record_bag.py` writes).
//!
//! A frame is a `/duet/state` with the `/duet/status` of the same stamp (the node publishes both once per
//! control step, stamped with the step's simulated time). Its reference, per character: the streamed
//! `/duet/reference` frame the status names (`reference_stamp`), when the bag holds the stream (the rclpy
//! recorder records it; replayed through the node's own [`ReferenceBuffer`], so partial frames merge and
//! bad ones are dropped as the node did); otherwise the reference ghost of `/duet/markers` with the state's
//! stamp, the pose that step aimed at (the node's own MCAP has no `/duet/reference`: the node subscribes to
//! it). States without both are not scored, and counted. The state's body positions come from its
//! transforms by forward kinematics on the joint offsets, as the reference's do; the node's status MPJPE
//! uses the simulated bodies, which sit up to the joint gaps (<= 1.45 mm, docs/physics.md) off those.
//! A step whose status marks a character fallen is scored with the status's figures: the node resets both
//! characters onto the reference before it publishes that step's state, so the state no longer shows the
//! fall (evaluation counts the frame as failed, and so does this).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::{Point3, Vector3};
use serde::de::DeserializeOwned;

use super::msgs::{MarkerArray, MultiDOFJointState, Time, TrackingStatus, MARKER_SPHERE_LIST};
use super::reference::{joint_name, parse_joint_name, ReferenceBuffer};
use super::topics::Topics;
use crate::error::parse_yaml;
use crate::humanoid::{BodyId, Humanoid, NUM_BODIES};
use crate::sim::{Character, Pose3d};
use crate::task::eval::SUCCESS_DISTANCE;
use crate::task::mean_position_distance;
use crate::{Error, Result};

type Positions = [Point3<f64>; NUM_BODIES];

const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Figures of one character over the scored frames of a bag.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct CharacterFigures {
    pub name: String,
    pub frames: usize,
    /// Evaluation's rule: the mean body distance stayed below 0.5 m at every frame.
    pub success: bool,
    pub mpjpe_mm: f64,
    /// The mean of the node's own `mpjpe_mm` (status) over the same frames.
    pub status_mpjpe_mm: f64,
    pub worst_frame_mm: f64,
    /// Frames whose status marks the character fallen (the node resets both onto the reference then).
    pub falls: usize,
    /// Contact impulse with the partner and with thrown objects, N s: summed over the frames, and the
    /// largest of one step.
    pub partner_impulse_ns: f64,
    pub partner_impulse_max_ns: f64,
    pub object_impulse_ns: f64,
    pub object_impulse_max_ns: f64,
}

/// What `evaluate_bag` found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BagReport {
    pub files: Vec<PathBuf>,
    /// `/duet/state` messages in the bag, and those scored.
    pub states: usize,
    pub frames: usize,
    /// Scored frames whose reference came from the recorded stream, and from the markers' ghost.
    pub reference_from_stream: usize,
    pub reference_from_ghost: usize,
    /// Scored frames per `reference_source` of their status (demo, stream, hold, limp).
    pub sources: BTreeMap<String, usize>,
    /// Scored frames whose status marks a character fallen, scored with the status's figures.
    pub fall_frames: usize,
    /// Simulated time from the first to the last scored frame, s.
    pub span_s: f64,
    pub characters: Vec<CharacterFigures>,
    /// 1 when every character succeeded, else 0 (a bag is one run of the pair, as one clip in `eval`).
    pub success: f64,
    /// Mean over scored frames and both characters, mm.
    pub mpjpe_mm: f64,
}

/// The MCAP files of a bag: the file itself, or the files a rosbag2 directory's metadata.yaml lists.
pub fn bag_files(path: &Path) -> Result<Vec<PathBuf>> {
    if !path.is_dir() {
        std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        return Ok(vec![path.to_path_buf()]);
    }
    let meta_path = path.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta_path).map_err(|e| Error::io(&meta_path, e))?;
    let file = meta_path.display().to_string();
    let meta: serde_yaml::Value = parse_yaml(&text, &file)?;
    let info = &meta["rosbag2_bagfile_information"];
    let field = |f: &str| format!("rosbag2_bagfile_information.{f}");
    let storage = info["storage_identifier"]
        .as_str()
        .ok_or_else(|| Error::Invalid {
            file: file.clone(),
            field: field("storage_identifier"),
            msg: "missing".into(),
        })?;
    if storage != "mcap" {
        return Err(Error::Invalid { file, field: field("storage_identifier"), msg: format!(
            "`{storage}`: only MCAP storage is read (record_bag.py's default; `ros2 bag convert` converts a bag)") });
    }
    let files: Vec<PathBuf> = info["relative_file_paths"]
        .as_sequence()
        .map(|s| {
            s.iter()
                .filter_map(|v| v.as_str())
                .map(|f| path.join(f))
                .collect()
        })
        .unwrap_or_default();
    if files.is_empty() {
        return Err(Error::Invalid {
            file,
            field: field("relative_file_paths"),
            msg: "no files listed".into(),
        });
    }
    Ok(files)
}

/// The schema a recording's topic must have, for the node's topics a score reads.
fn expected_schema(topics: &Topics, topic: &str) -> Option<&'static str> {
    if topic == topics.state || topic == topics.reference {
        Some("sensor_msgs/msg/MultiDOFJointState")
    } else if topic == topics.status {
        Some("duet_msgs/msg/TrackingStatus")
    } else if topic == topics.markers {
        Some("visualization_msgs/msg/MarkerArray")
    } else {
        None
    }
}

/// Everything read from the bag, keyed by header stamp.
struct Collected {
    states: BTreeMap<Time, [Positions; 2]>,
    statuses: BTreeMap<Time, TrackingStatus>,
    ghosts: BTreeMap<Time, [Option<Positions>; 2]>,
    /// Per accepted `/duet/reference` frame: the merged pose's positions and which characters it has named.
    stream: BTreeMap<Time, ([Positions; 2], [bool; 2])>,
    stream_buffer: ReferenceBuffer,
    /// Every topic of the bag with its schema name (for the errors).
    topics: BTreeMap<String, String>,
    state_count: usize,
}

fn rest_pair() -> [Pose3d; 2] {
    Character::ALL.map(|_| Pose3d::rest(Vector3::zeros(), 0.0))
}

fn decode<T: DeserializeOwned>(data: &[u8], file: &str, topic: &str, index: usize) -> Result<T> {
    // CDR little endian (what ROS 2 publishers and the node write); a big-endian payload is not read.
    if data.len() < 4 || data[..2] != [0x00, 0x01] {
        return Err(Error::Parse {
            file: file.into(),
            msg: format!(
                "{topic} message {index}: not a little-endian CDR payload (header {:02x?})",
                &data[..data.len().min(4)]
            ),
        });
    }
    cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&data[4..])
        .map(|(m, _)| m)
        .map_err(|e| Error::Parse {
            file: file.into(),
            msg: format!("{topic} message {index}: {e}"),
        })
}

/// Body positions of both characters from a `/duet/state`; refuses any joint set but duet's 48.
fn state_positions(
    msg: &MultiDOFJointState,
    h: &Humanoid,
    file: &str,
    topic: &str,
    index: usize,
) -> Result<[Positions; 2]> {
    let invalid = |msg: String| Error::Invalid {
        file: file.into(),
        field: format!("{topic} message {index}: joint_names"),
        msg,
    };
    if let Some(name) = msg
        .joint_names
        .iter()
        .find(|n| parse_joint_name(n).is_none())
    {
        return Err(invalid(format!(
            "joint `{name}` is not one of duet's humanoid: expected a/<Body> and b/<Body> for \
            the 24 SMPL bodies (Pelvis, L_Hip, ..., R_Hand); a bag of another robot?"
        )));
    }
    let mut buf = ReferenceBuffer::new(rest_pair());
    if let Some(r) = buf.offer(msg, Instant::now()) {
        return Err(invalid(r.detail));
    }
    // Accepted: every name known and none twice, so the set is complete exactly when all 48 are there.
    if msg.joint_names.len() != 2 * NUM_BODIES {
        let missing = Character::ALL
            .iter()
            .flat_map(|c| BodyId::all().map(move |b| joint_name(c.index(), b)))
            .find(|n| !msg.joint_names.contains(n))
            .unwrap_or_default();
        return Err(invalid(format!(
            "joint `{missing}` missing ({} of {} given)",
            msg.joint_names.len(),
            2 * NUM_BODIES
        )));
    }
    Ok(Character::ALL.map(|c| buf.pose[c.index()].world_frames(h).0))
}

/// The reference ghost of each character in a `/duet/markers` message (namespace `<c>/reference`).
fn ghost_positions(
    msg: &MarkerArray,
    file: &str,
    topic: &str,
    index: usize,
) -> Result<[Option<Positions>; 2]> {
    let mut out = [None, None];
    for c in Character::ALL {
        let ns = format!("{}/reference", c.name());
        let Some(m) = msg
            .markers
            .iter()
            .find(|m| m.ns == ns && m.kind == MARKER_SPHERE_LIST)
        else {
            continue;
        };
        if m.points.len() != NUM_BODIES {
            return Err(Error::Invalid {
                file: file.into(),
                field: format!("{topic} message {index}: marker `{ns}` points"),
                msg: format!(
                    "{} points, expected {NUM_BODIES} (one per body of duet's humanoid)",
                    m.points.len()
                ),
            });
        }
        let mut p = [Point3::origin(); NUM_BODIES];
        for (dst, src) in p.iter_mut().zip(&m.points) {
            *dst = Point3::new(src.x, src.y, src.z);
        }
        out[c.index()] = Some(p);
    }
    Ok(out)
}

fn read_file(path: &Path, topics: &Topics, h: &Humanoid, into: &mut Collected) -> Result<()> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if !bytes.starts_with(MCAP_MAGIC) {
        return Err(Error::Parse {
            file,
            msg: "not an MCAP file (no MCAP magic at the start)".into(),
        });
    }
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| Error::Parse {
        file: file.clone(),
        msg: e.to_string(),
    })?;
    let mut per_topic: BTreeMap<String, usize> = BTreeMap::new();
    let mut read = 0usize;
    for m in stream {
        let m = m.map_err(|e| Error::Parse { file: file.clone(), msg: format!(
            "truncated or damaged after {read} messages ({e}): a recording cut off before it was closed?") })?;
        read += 1;
        let topic = m.channel.topic.as_str();
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        into.topics
            .entry(topic.to_string())
            .or_insert_with(|| schema.to_string());
        let Some(expected) = expected_schema(topics, topic) else {
            continue;
        };
        if schema != expected {
            return Err(Error::Invalid {
                file,
                field: topic.into(),
                msg: format!("type `{schema}`, expected `{expected}`"),
            });
        }
        let index = *per_topic
            .entry(topic.to_string())
            .and_modify(|n| *n += 1)
            .or_insert(0);
        if topic == topics.state {
            let msg: MultiDOFJointState = decode(&m.data, &file, topic, index)?;
            let pos = state_positions(&msg, h, &file, topic, index)?;
            into.state_count += 1;
            into.states.entry(msg.header.stamp).or_insert(pos);
        } else if topic == topics.status {
            let msg: TrackingStatus = decode(&m.data, &file, topic, index)?;
            into.statuses.entry(msg.header.stamp).or_insert(msg);
        } else if topic == topics.markers {
            let msg: MarkerArray = decode(&m.data, &file, topic, index)?;
            let ghost = ghost_positions(&msg, &file, topic, index)?;
            let Some(stamp) = msg.markers.first().map(|m| m.header.stamp) else {
                continue;
            };
            into.ghosts.entry(stamp).or_insert(ghost);
        } else {
            let msg: MultiDOFJointState = decode(&m.data, &file, topic, index)?;
            // Frames the node refused (same validation) change nothing here either.
            if into.stream_buffer.offer(&msg, Instant::now()).is_none() {
                let b = &into.stream_buffer;
                let pos = Character::ALL.map(|c| b.pose[c.index()].world_frames(h).0);
                into.stream.insert(msg.header.stamp, (pos, b.streamed));
            }
        }
    }
    Ok(())
}

/// Reads the bag at `path` (an MCAP file or a rosbag2 directory) and scores it: every step, or with
/// `source` only those whose status names that reference source (`stream`, `demo`, `hold`, `limp`), and
/// with `from_stamp_s` only those tracking a reference frame stamped at or after it (a client's warm-up or
/// reset phase before its clip is left out).
pub fn evaluate_bag(
    path: &Path,
    namespace: &str,
    source: Option<&str>,
    from_stamp_s: Option<f64>,
    h: &Humanoid,
) -> Result<BagReport> {
    let files = bag_files(path)?;
    let topics = Topics::new(namespace);
    let mut c = Collected {
        states: BTreeMap::new(),
        statuses: BTreeMap::new(),
        ghosts: BTreeMap::new(),
        stream: BTreeMap::new(),
        stream_buffer: ReferenceBuffer::new(rest_pair()),
        topics: BTreeMap::new(),
        state_count: 0,
    };
    for f in &files {
        read_file(f, &topics, h, &mut c)?;
    }
    let file = path.display().to_string();
    let held = || {
        if c.topics.is_empty() {
            "no messages at all".to_string()
        } else {
            c.topics
                .iter()
                .map(|(t, s)| format!("{t} ({s})"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let hint = "record with `duet-node --record FILE.mcap` or launch_scripts/record_bag.py";
    if c.states.is_empty() {
        return Err(Error::Parse {
            file,
            msg: format!(
                "no {} messages: not a recording of duet-node's topics (the bag holds {}); {hint}",
                topics.state,
                held()
            ),
        });
    }
    if c.statuses.is_empty() {
        return Err(Error::Parse { file, msg: format!(
            "no {} messages (duet_msgs/msg/TrackingStatus: stamps, impulses, falls); the bag holds {}; {hint}",
            topics.status, held()) });
    }
    if c.ghosts.is_empty() && c.stream.is_empty() {
        return Err(Error::Parse {
            file,
            msg: format!(
                "no reference: neither {} nor the reference ghost in {}; the bag holds {}; {hint}",
                topics.reference,
                topics.markers,
                held()
            ),
        });
    }

    let mut figs: Vec<CharacterFigures> = Character::ALL
        .iter()
        .map(|ch| CharacterFigures {
            name: ch.name().into(),
            success: true,
            ..Default::default()
        })
        .collect();
    let (mut frames, mut from_stream, mut from_ghost, mut fall_frames) =
        (0usize, 0usize, 0usize, 0usize);
    let mut sources: BTreeMap<String, usize> = BTreeMap::new();
    let (mut first, mut last) = (None, 0.0);
    let mut dist_sum = [0.0f64; 2];
    let mut status_sum = [0.0f64; 2];
    for (stamp, pos) in &c.states {
        let Some(status) = c.statuses.get(stamp) else {
            continue;
        };
        if source.is_some_and(|src| status.reference_source != src) {
            continue;
        }
        if from_stamp_s.is_some_and(|from| {
            status.reference_stamp.is_zero() || status.reference_stamp.as_secs() < from
        }) {
            continue;
        }
        let streamed = (!status.reference_stamp.is_zero())
            .then(|| c.stream.get(&status.reference_stamp))
            .flatten();
        let ghost = c.ghosts.get(stamp);
        let mut used_stream = false;
        let mut refs = [None, None];
        for ch in Character::ALL {
            let i = ch.index();
            refs[i] = match streamed {
                Some((p, named)) if named[i] => {
                    used_stream = true;
                    Some(p[i])
                }
                _ => ghost.and_then(|g| g[i]),
            };
        }
        let [Some(ra), Some(rb)] = refs else { continue };
        let mut per_char = Vec::with_capacity(2);
        for ch in Character::ALL {
            let s = status
                .characters
                .iter()
                .find(|s| s.name == ch.name())
                .ok_or_else(|| Error::Invalid {
                    file: file.clone(),
                    field: format!("{} at {:.6} s: characters", topics.status, stamp.as_secs()),
                    msg: format!("no character `{}`", ch.name()),
                })?;
            per_char.push(s);
        }
        let fell = per_char.iter().any(|s| s.fallen);
        frames += 1;
        fall_frames += fell as usize;
        if used_stream {
            from_stream += 1
        } else {
            from_ghost += 1
        }
        *sources.entry(status.reference_source.clone()).or_insert(0) += 1;
        first.get_or_insert(stamp.as_secs());
        last = stamp.as_secs();
        for (i, r) in [ra, rb].iter().enumerate() {
            let s = per_char[i];
            let d = if fell {
                s.mpjpe_mm / 1000.0
            } else {
                mean_position_distance(&pos[i], r)
            };
            let f = &mut figs[i];
            f.frames += 1;
            f.success &= d < SUCCESS_DISTANCE && !s.fallen;
            dist_sum[i] += d;
            status_sum[i] += s.mpjpe_mm;
            f.worst_frame_mm = f.worst_frame_mm.max(1000.0 * d);
            f.falls += s.fallen as usize;
            f.partner_impulse_ns += s.partner_contact_impulse;
            f.partner_impulse_max_ns = f.partner_impulse_max_ns.max(s.partner_contact_impulse);
            f.object_impulse_ns += s.object_contact_impulse;
            f.object_impulse_max_ns = f.object_impulse_max_ns.max(s.object_contact_impulse);
        }
    }
    if frames == 0 {
        let of_source = source
            .map(|s| format!(" of reference source `{s}`"))
            .unwrap_or_default()
            + &from_stamp_s
                .map(|t| format!(" tracking a frame stamped from {t} s"))
                .unwrap_or_default();
        return Err(Error::Parse { file, msg: format!(
            "none of its {} {} messages has a {}{of_source} and a reference with the same stamp ({} statuses, {} ghosts, {} streamed frames)",
            c.state_count, topics.state, topics.status, c.statuses.len(), c.ghosts.len(), c.stream.len()) });
    }
    for (i, f) in figs.iter_mut().enumerate() {
        f.mpjpe_mm = 1000.0 * dist_sum[i] / f.frames as f64;
        f.status_mpjpe_mm = status_sum[i] / f.frames as f64;
    }
    let mpjpe_mm = 1000.0 * (dist_sum[0] + dist_sum[1]) / (2 * frames) as f64;
    let success = if figs.iter().all(|f| f.success) {
        1.0
    } else {
        0.0
    };
    Ok(BagReport {
        files,
        states: c.state_count,
        frames,
        reference_from_stream: from_stream,
        reference_from_ghost: from_ghost,
        sources,
        fall_frames,
        span_s: last - first.unwrap_or(last),
        characters: figs,
        success,
        mpjpe_mm,
    })
}
