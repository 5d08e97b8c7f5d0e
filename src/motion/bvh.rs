//! BVH reader. Accepts CRLF and LF, any rotation channel order per joint (R = product of the channel
//! rotations in the listed order), positions on the root. Converts to our axes (BVH from CMU is y-up,
//! facing +z, +x left) and metres (1 CMU unit = 1/0.45 inch = 0.056444 m, CMU FAQ), and drops the fake
//! T-pose frame that the cgspeed converter put first.
//!
//! Every malformed input (truncated file, wrong channel count, non-numeric or non-finite number) is an
//! error naming the file and line.

use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::motion::source::{AxisMap, SourceMotion, SourceSkeleton};

/// Metres per CMU BVH unit (1/0.45 inch; data/README).
pub const CMU_UNIT_M: f64 = 0.056444;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Pos(usize),
    Rot(usize),
}

struct Joint {
    name: String,
    parent: Option<usize>,
    offset: Vector3<f64>,
    channels: Vec<Channel>,
    line: usize,
}

/// Tokens with their 1-based line numbers.
struct Tokens<'a> {
    items: Vec<(&'a str, usize)>,
    pos: usize,
    file: &'a str,
}

impl<'a> Tokens<'a> {
    fn err(&self, line: usize, msg: String) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            msg: format!("line {line}: {msg}"),
        }
    }

    fn last_line(&self) -> usize {
        self.items.last().map_or(1, |t| t.1)
    }

    fn next(&mut self, what: &str) -> Result<(&'a str, usize)> {
        let t = self.items.get(self.pos).copied();
        self.pos += 1;
        t.ok_or_else(|| {
            self.err(
                self.last_line(),
                format!("file ends early: expected {what}"),
            )
        })
    }

    fn expect(&mut self, word: &str) -> Result<usize> {
        let (t, line) = self.next(&format!("`{word}`"))?;
        if t.eq_ignore_ascii_case(word) {
            Ok(line)
        } else {
            Err(self.err(line, format!("expected `{word}`, found `{t}`")))
        }
    }

    fn number(&mut self, what: &str) -> Result<f64> {
        let (t, line) = self.next(what)?;
        parse_number(t).ok_or_else(|| {
            self.err(
                line,
                format!("expected {what} (a finite number), found `{t}`"),
            )
        })
    }
}

fn parse_number(t: &str) -> Option<f64> {
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parse BVH text. `unit_m` converts the file's length unit to metres.
pub fn parse(text: &str, file: &str, unit_m: f64) -> Result<SourceMotion> {
    let (hierarchy, motion_line) = match find_motion(text) {
        Some(v) => v,
        None => {
            return Err(Error::Parse {
                file: file.into(),
                msg: "no MOTION section (truncated file?)".into(),
            })
        }
    };
    let mut toks = Tokens {
        items: text[..hierarchy]
            .lines()
            .enumerate()
            .flat_map(|(i, l)| l.split_whitespace().map(move |w| (w, i + 1)))
            .collect(),
        pos: 0,
        file,
    };
    toks.expect("HIERARCHY")?;
    let mut joints: Vec<Joint> = Vec::new();
    let (kw, line) = toks.next("ROOT")?;
    if !kw.eq_ignore_ascii_case("ROOT") {
        return Err(toks.err(line, format!("expected `ROOT`, found `{kw}`")));
    }
    parse_joint(&mut toks, &mut joints, None, line)?;
    if toks.pos < toks.items.len() {
        let (t, line) = toks.items[toks.pos];
        return Err(toks.err(line, format!("unexpected `{t}` after the hierarchy")));
    }

    // MOTION section, line by line.
    let lines: Vec<&str> = text[hierarchy..].lines().collect();
    let line_no = |i: usize| motion_line + i;
    let mut it = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let perr = |line: usize, msg: String| Error::Parse {
        file: file.into(),
        msg: format!("line {line}: {msg}"),
    };
    // The MOTION keyword itself.
    it.next()
        .ok_or_else(|| perr(line_no(0), "file ends early: expected `MOTION`".into()))?;
    let (i, l) = it
        .next()
        .ok_or_else(|| perr(line_no(1), "file ends early: expected `Frames:`".into()))?;
    let frames: usize = l
        .trim()
        .strip_prefix("Frames:")
        .and_then(|v| v.trim().parse().ok())
        .ok_or_else(|| {
            perr(
                line_no(i),
                format!("expected `Frames: N`, found `{}`", l.trim()),
            )
        })?;
    let (i, l) = it.next().ok_or_else(|| {
        perr(
            line_no(i + 1),
            "file ends early: expected `Frame Time:`".into(),
        )
    })?;
    let dt = l
        .trim()
        .strip_prefix("Frame Time:")
        .and_then(|v| parse_number(v.trim()))
        .filter(|v| *v > 0.0)
        .ok_or_else(|| {
            perr(
                line_no(i),
                format!(
                    "expected `Frame Time: SECONDS` (positive), found `{}`",
                    l.trim()
                ),
            )
        })?;
    let n_channels: usize = joints.iter().map(|j| j.channels.len()).sum();
    // `Frames:` is the file's claim, checked against the rows below: never size memory by it alone.
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(frames.min(1 << 16));
    let mut last_line = line_no(i);
    for (i, l) in it {
        let line = line_no(i);
        last_line = line;
        if rows.len() == frames {
            return Err(perr(
                line,
                format!("more frame rows than `Frames: {frames}`"),
            ));
        }
        let mut row = Vec::with_capacity(n_channels);
        for (col, t) in l.split_whitespace().enumerate() {
            let v = parse_number(t).ok_or_else(|| {
                perr(
                    line,
                    format!(
                        "value {} of frame {}: expected a finite number, found `{t}`",
                        col + 1,
                        rows.len()
                    ),
                )
            })?;
            row.push(v);
        }
        if row.len() != n_channels {
            return Err(perr(
                line,
                format!(
                    "frame {} has {} values, the hierarchy declares {n_channels} channels",
                    rows.len(),
                    row.len()
                ),
            ));
        }
        rows.push(row);
    }
    if rows.len() != frames {
        return Err(perr(
            last_line,
            format!(
                "truncated: `Frames: {frames}` but the file ends after {} frame rows",
                rows.len()
            ),
        ));
    }
    if frames < 2 {
        return Err(perr(
            last_line,
            format!("need at least 2 frames, got {frames}"),
        ));
    }
    build_motion(file, &joints, &rows, dt, unit_m)
}

/// Byte index where the MOTION keyword's line starts, and its line number.
fn find_motion(text: &str) -> Option<(usize, usize)> {
    let mut offset = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if line.trim().eq_ignore_ascii_case("MOTION") {
            return Some((offset, i + 1));
        }
        offset += line.len();
    }
    None
}

fn parse_joint(
    toks: &mut Tokens,
    joints: &mut Vec<Joint>,
    parent: Option<usize>,
    line: usize,
) -> Result<()> {
    let (name, _) = toks.next("a joint name")?;
    toks.expect("{")?;
    toks.expect("OFFSET")?;
    let offset = Vector3::new(
        toks.number("OFFSET x")?,
        toks.number("OFFSET y")?,
        toks.number("OFFSET z")?,
    );
    let chan_line = toks.expect("CHANNELS")?;
    let (n_text, _) = toks.next("channel count")?;
    let n: usize = n_text.parse().map_err(|_| {
        toks.err(
            chan_line,
            format!("channel count `{n_text}` is not a number"),
        )
    })?;
    let expected = if parent.is_none() {
        "6 (3 positions + 3 rotations)"
    } else {
        "3 rotations"
    };
    // Checked before anything is sized by it (fuzzing found `CHANNELS 4294967295` allocating 64 GB).
    if n > 6 {
        return Err(toks.err(
            chan_line,
            format!("joint `{name}` declares {n} channels, expected {expected}"),
        ));
    }
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let (c, l) = toks.next("a channel name")?;
        let ch = match c.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Pos(0),
            "yposition" => Channel::Pos(1),
            "zposition" => Channel::Pos(2),
            "xrotation" => Channel::Rot(0),
            "yrotation" => Channel::Rot(1),
            "zrotation" => Channel::Rot(2),
            _ => {
                return Err(toks.err(
                    l,
                    format!("joint `{name}`: unknown channel `{c}` (declared {n} channels)"),
                ))
            }
        };
        if parent.is_some() && matches!(ch, Channel::Pos(_)) {
            return Err(toks.err(
                l,
                format!("joint `{name}`: position channels are supported on the root only"),
            ));
        }
        channels.push(ch);
    }
    let rot_count = channels
        .iter()
        .filter(|c| matches!(c, Channel::Rot(_)))
        .count();
    let pos_count = channels.len() - rot_count;
    if rot_count != 3 || (parent.is_none() && pos_count != 3) {
        return Err(toks.err(chan_line, format!("joint `{name}` declares {n} channels ({pos_count} positions, {rot_count} rotations), expected {expected}")));
    }
    let index = joints.len();
    joints.push(Joint {
        name: name.to_string(),
        parent,
        offset,
        channels,
        line,
    });
    loop {
        let (t, l) = toks.next("`JOINT`, `End Site` or `}`")?;
        match t.to_ascii_uppercase().as_str() {
            "JOINT" => parse_joint(toks, joints, Some(index), l)?,
            "END" => {
                toks.expect("Site")?;
                toks.expect("{")?;
                toks.expect("OFFSET")?;
                for a in ["x", "y", "z"] {
                    toks.number(&format!("End Site OFFSET {a}"))?;
                }
                toks.expect("}")?;
            }
            "}" => return Ok(()),
            _ => {
                return Err(toks.err(
                    l,
                    format!("expected `JOINT`, `End Site` or `}}`, found `{t}`"),
                ))
            }
        }
    }
}

fn axis_rotation(axis: usize, deg: f64) -> UnitQuaternion<f64> {
    let a = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()][axis];
    UnitQuaternion::from_axis_angle(&a, deg.to_radians())
}

fn build_motion(
    file: &str,
    joints: &[Joint],
    rows: &[Vec<f64>],
    dt: f64,
    unit_m: f64,
) -> Result<SourceMotion> {
    let axes = AxisMap::y_up_z_forward();
    let skeleton = SourceSkeleton {
        names: joints.iter().map(|j| j.name.clone()).collect(),
        parents: joints.iter().map(|j| j.parent).collect(),
        offsets: joints
            .iter()
            .map(|j| axes.vector(j.offset * unit_m))
            .collect(),
        decl_lines: joints.iter().map(|j| j.line).collect(),
    };
    let root_offset = joints[0].offset;
    let mut root_pos = Vec::with_capacity(rows.len());
    let mut local_rot = Vec::with_capacity(rows.len());
    for row in rows {
        let mut k = 0;
        let mut rots = Vec::with_capacity(joints.len());
        let mut root = root_offset;
        for j in joints {
            let mut q = UnitQuaternion::identity();
            for ch in &j.channels {
                match *ch {
                    Channel::Pos(a) => root[a] += row[k],
                    Channel::Rot(a) => q *= axis_rotation(a, row[k]),
                }
                k += 1;
            }
            rots.push(axes.rotation(q));
        }
        root_pos.push(axes.vector(root * unit_m));
        local_rot.push(rots);
    }
    // Frame rate: the files say 0.0083333 or 0.008333 for 120 Hz; snap to the nearest integer rate.
    let fps_raw = 1.0 / dt;
    let fps = if (fps_raw - fps_raw.round()).abs() < 0.01 * fps_raw {
        fps_raw.round()
    } else {
        fps_raw
    };
    let mut motion = SourceMotion {
        file: file.to_string(),
        skeleton,
        times: (0..rows.len()).map(|i| i as f64 / fps).collect(),
        root_pos,
        local_rot,
        notes: vec![format!(
            "BVH {fps} Hz, unit {unit_m} m, y-up converted to z-up"
        )],
    };
    if has_fake_tpose(&motion, joints, rows) {
        motion.root_pos.remove(0);
        motion.local_rot.remove(0);
        motion.times.pop();
        motion
            .notes
            .push("dropped the converter's T-pose frame 0".into());
    }
    motion.validate()?;
    Ok(motion)
}

/// The cgspeed converter inserted a synthetic T-pose as frame 0 at the frame-1 root position: the root
/// does not move between frames 0 and 1 while the pose jumps (tens of degrees at some joint), and the
/// converter wrote that pose in whole degrees (0, 8, 11, 16, 21 and their negatives) where captured
/// rows carry four decimals. The whole degrees are the tell, not the smoothness of the motion after
/// it: real motion can jump too, right after the T-pose (CMU 20_13 frame 1 -> 2: 14 deg at a captured
/// leg joint; 21_03: 12.7 deg at an uncaptured finger), and a test on that once kept one file's T-pose
/// while its partner lost its own, so the pair's two durations differed by a frame.
fn has_fake_tpose(m: &SourceMotion, joints: &[Joint], rows: &[Vec<f64>]) -> bool {
    if m.frames() < 2 || !rotations_in_whole_degrees(joints, &rows[0]) {
        return false;
    }
    let root_still = (m.root_pos[0] - m.root_pos[1]).norm() < 1e-6;
    let jump = (0..m.skeleton.len())
        .map(|j| m.local_rot[0][j].angle_to(&m.local_rot[1][j]))
        .fold(0.0, f64::max);
    root_still && jump > 20f64.to_radians()
}

/// Whether every rotation channel of a motion row is a whole number of degrees.
fn rotations_in_whole_degrees(joints: &[Joint], row: &[f64]) -> bool {
    joints
        .iter()
        .flat_map(|j| j.channels.iter())
        .zip(row)
        .filter(|(ch, _)| matches!(ch, Channel::Rot(_)))
        .all(|(_, v)| v.fract() == 0.0)
}

pub fn load(path: &Path, unit_m: f64) -> Result<SourceMotion> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &path.display().to_string(), unit_m)
}
