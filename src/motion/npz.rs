//! `.npy` / `.npz` arrays and the two SMPL-parameter layouts read from them:
//! - AMASS: `poses [T,156]` (SMPL-H axis-angle: root + 21 body joints + 30 hand joints), `trans [T,3]`,
//!   `mocap_framerate` (scalar), `betas`; world z-up.
//! - InterHuman records: `person1` and `person2`, each `trans [T,3]`, `root_orient [T,3]`,
//!   `pose_body [T,63]` (21 body joints), `betas`; 30 fps. In an `.npz` the arrays are named
//!   `person1/trans` (or `person1_trans`), and so on.
//!
//! SMPL's body frame is y-up, facing +z, +x left; joint order differs from ours (a table below). SMPL's
//! own joint offsets come from its body model, which is not ours to ship: the source skeleton is ours, so
//! retargeting copies rotations (and no bone-direction error is measured for these formats).

use std::collections::HashMap;
use std::io::{Read, Write};
use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::humanoid::{BODY_NAMES, BODY_PARENTS, NUM_BODIES};
use crate::motion::fk::Skeleton;
use crate::motion::source::{AxisMap, SourceMotion, SourceSkeleton};

/// A numeric array read from `.npy`, as f64, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

/// Parse one `.npy` file (format versions 1-3; little-endian f4, f8, i4, i8; C order). `name` is used in errors.
pub fn parse_npy(bytes: &[u8], name: &str) -> std::result::Result<Array, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(format!("{name}: not an .npy array (bad magic)"));
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(format!("{name}: unsupported .npy version {v}")),
    };
    let header = bytes
        .get(start..start + header_len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| format!("{name}: truncated .npy header"))?;
    let field = |key: &str| -> Option<&str> {
        let i = header.find(&format!("'{key}'"))? + key.len() + 2;
        let rest = header[i..].trim_start().strip_prefix(':')?.trim_start();
        Some(rest)
    };
    let descr = field("descr")
        .and_then(|r| r.strip_prefix('\''))
        .and_then(|r| r.split('\'').next());
    let descr = descr.ok_or_else(|| format!("{name}: .npy header without descr"))?;
    if field("fortran_order").is_some_and(|r| r.starts_with("True")) {
        return Err(format!("{name}: Fortran-ordered arrays are not supported"));
    }
    let shape_text = field("shape")
        .and_then(|r| r.strip_prefix('('))
        .and_then(|r| r.split(')').next());
    let shape_text = shape_text.ok_or_else(|| format!("{name}: .npy header without shape"))?;
    let shape = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("{name}: bad shape `{shape_text}`"))
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let body = &bytes[start + header_len..];
    let width = match descr {
        "<f8" | "<i8" => 8,
        "<f4" | "<i4" => 4,
        other => {
            return Err(format!(
                "{name}: unsupported dtype `{other}` (need little-endian f4, f8, i4 or i8)"
            ))
        }
    };
    // The shape is the header's claim: its product may overflow, and is checked against the bytes there.
    let count = shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .filter(|n| n.checked_mul(width).is_some());
    let count = count
        .ok_or_else(|| format!("{name}: shape `{shape_text}` holds more values than memory can"))?;
    if body.len() < count * width {
        return Err(format!(
            "{name}: truncated data ({} bytes for {count} values of {width} bytes)",
            body.len()
        ));
    }
    let data = body[..count * width]
        .chunks_exact(width)
        .map(|c| match descr {
            "<f8" => f64::from_le_bytes(c.try_into().expect("8 bytes")),
            "<i8" => i64::from_le_bytes(c.try_into().expect("8 bytes")) as f64,
            "<f4" => f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
            _ => i32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
        })
        .collect();
    Ok(Array { shape, data })
}

/// Serialise an f64 array as `.npy` version 1 (used to write test files and exports).
pub fn write_npy(a: &Array) -> Vec<u8> {
    let shape = match a.shape.len() {
        0 => "()".to_string(),
        1 => format!("({},)", a.shape[0]),
        _ => format!(
            "({})",
            a.shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(a.data.iter().flat_map(|v| v.to_le_bytes()));
    out
}

/// Write arrays as an `.npz` (a zip of `.npy` files, as `numpy.savez` does).
pub fn write_npz(path: &Path, arrays: &[(&str, Array)]) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    write_npz_to(file, arrays, path)
}

/// [`write_npz`] to any seekable writer (a file, or a `Cursor<Vec<u8>>`).
pub fn write_npz_to<W: Write + std::io::Seek>(
    writer: W,
    arrays: &[(&str, Array)],
    path: &Path,
) -> Result<()> {
    let mut zip = zip::ZipWriter::new(writer);
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, a) in arrays {
        zip.start_file(format!("{name}.npy"), opts)
            .map_err(|e| Error::encode(path, "npz", e))?;
        zip.write_all(&write_npy(a))
            .map_err(|e| Error::io(path, e))?;
    }
    zip.finish().map_err(|e| Error::encode(path, "npz", e))?;
    Ok(())
}

/// Read every array of an `.npz` (stored or deflated members), keyed by name without `.npy`.
pub fn read_npz(path: &Path) -> Result<HashMap<String, Array>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_npz_from(file, &path.display().to_string())
}

/// [`read_npz`] on any seekable reader (a file, or bytes in memory); `file` names it in errors.
pub fn read_npz_from<R: Read + std::io::Seek>(
    reader: R,
    file: &str,
) -> Result<HashMap<String, Array>> {
    let parse = |msg: String| Error::Parse {
        file: file.to_string(),
        msg,
    };
    let mut zip = zip::ZipArchive::new(reader)
        .map_err(|e| parse(format!("not an .npz (zip) archive: {e}")))?;
    let mut out = HashMap::new();
    for i in 0..zip.len() {
        let member = zip
            .by_index(i)
            .map_err(|e| parse(format!("member {i}: {e}")))?;
        let name = member.name().trim_end_matches(".npy").to_string();
        // A member's declared size is the archive's word, not a fact: read at most what an array of
        // MAX_NPY_BYTES can need, so a forged header cannot make us allocate without bound.
        let mut bytes = Vec::new();
        member
            .take(MAX_NPY_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| parse(format!("array `{name}`: {e}")))?;
        if bytes.len() as u64 > MAX_NPY_BYTES {
            return Err(parse(format!(
                "array `{name}`: larger than {} MB",
                MAX_NPY_BYTES >> 20
            )));
        }
        let array = parse_npy(&bytes, &format!("array `{name}`")).map_err(parse)?;
        out.insert(name, array);
    }
    Ok(out)
}

/// Largest `.npy` member read, bytes (1 GiB: hours of SMPL-H poses at 120 Hz).
const MAX_NPY_BYTES: u64 = 1 << 30;

/// SMPL joint feeding each of our bodies (canonical order). SMPL: 0 pelvis, 1 L hip, 2 R hip, 3 spine1,
/// 4 L knee, 5 R knee, 6 spine2, 7 L ankle, 8 R ankle, 9 spine3, 10 L foot, 11 R foot, 12 neck,
/// 13 L collar, 14 R collar, 15 head, 16 L shoulder, 17 R shoulder, 18 L elbow, 19 R elbow,
/// 20 L wrist, 21 R wrist, 22 L hand, 23 R hand.
pub const SMPL_OF_BODY: [usize; NUM_BODIES] = [
    0, 1, 4, 7, 10, 2, 5, 8, 11, 3, 6, 9, 12, 15, 13, 16, 18, 20, 22, 14, 17, 19, 21, 23,
];

/// Which way is up in the source's world frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    Y,
    Z,
}

/// One person's SMPL parameters: per frame, root axis-angle, 21 body joint axis-angles (SMPL joints
/// 1..=21), translation.
pub struct SmplSequence {
    pub root_orient: Vec<Vector3<f64>>,
    pub pose_body: Vec<[Vector3<f64>; 21]>,
    pub trans: Vec<Vector3<f64>>,
}

fn get<'a>(
    arrays: &'a HashMap<String, Array>,
    names: &[&str],
    file: &str,
    needs: &str,
) -> Result<&'a Array> {
    names
        .iter()
        .find_map(|n| arrays.get(*n))
        .ok_or_else(|| Error::Invalid {
            file: file.into(),
            field: format!("array `{}`", names[0]),
            msg: format!("missing ({needs})"),
        })
}

/// Check an array is [T, cols] with finite values, naming the field otherwise.
fn rows<'a>(a: &'a Array, name: &str, cols: usize, file: &str) -> Result<Vec<&'a [f64]>> {
    let bad = |msg: String| Error::Invalid {
        file: file.into(),
        field: format!("array `{name}`"),
        msg,
    };
    if a.shape.len() != 2 || a.shape[1] < cols {
        return Err(bad(format!("shape {:?}, expected [T, {cols}]", a.shape)));
    }
    if let Some(i) = a.data.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!(
            "non-finite value at row {}, column {}",
            i / a.shape[1],
            i % a.shape[1]
        )));
    }
    Ok(a.data.chunks_exact(a.shape[1]).collect())
}

fn aa(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// AMASS `.npz`.
pub fn load_amass(path: &Path, skeleton: &Skeleton, up: UpAxis) -> Result<SourceMotion> {
    amass_motion(&read_npz(path)?, &path.display().to_string(), skeleton, up)
}

/// An AMASS record from its arrays; `file` names it in errors.
pub fn amass_motion(
    arrays: &HashMap<String, Array>,
    file: &str,
    skeleton: &Skeleton,
    up: UpAxis,
) -> Result<SourceMotion> {
    let file = file.to_string();
    const NEEDS: &str = "AMASS needs poses, trans, mocap_framerate";
    let poses = rows(get(&arrays, &["poses"], &file, NEEDS)?, "poses", 66, &file)?;
    let trans = rows(get(&arrays, &["trans"], &file, NEEDS)?, "trans", 3, &file)?;
    let rate = get(
        &arrays,
        &["mocap_framerate", "mocap_frame_rate"],
        &file,
        NEEDS,
    )?;
    let fps = rate
        .data
        .first()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .ok_or_else(|| Error::Invalid {
            file: file.clone(),
            field: "array `mocap_framerate`".into(),
            msg: format!("expected one positive number, got {:?}", rate.data),
        })?;
    if poses.len() != trans.len() {
        return Err(Error::Invalid {
            file,
            field: "array `trans`".into(),
            msg: format!("{} rows, `poses` has {}", trans.len(), poses.len()),
        });
    }
    let seq = SmplSequence {
        root_orient: poses.iter().map(|r| aa(&r[0..3])).collect(),
        pose_body: poses
            .iter()
            .map(|r| std::array::from_fn(|j| aa(&r[3 + 3 * j..6 + 3 * j])))
            .collect(),
        trans: trans.iter().map(|r| aa(r)).collect(),
    };
    smpl_motion(
        &seq,
        fps,
        skeleton,
        up,
        &file,
        vec![format!("AMASS SMPL-H, {fps} Hz")],
    )
}

/// InterHuman record as `.npz`: both persons.
pub fn load_interhuman(path: &Path, skeleton: &Skeleton, up: UpAxis) -> Result<[SourceMotion; 2]> {
    interhuman_motions(&read_npz(path)?, &path.display().to_string(), skeleton, up)
}

/// Both persons of an InterHuman record from its arrays; `file` names it in errors.
pub fn interhuman_motions(
    arrays: &HashMap<String, Array>,
    file: &str,
    skeleton: &Skeleton,
    up: UpAxis,
) -> Result<[SourceMotion; 2]> {
    let file = file.to_string();
    let fps = match arrays.get("mocap_framerate") {
        None => 30.0,
        Some(rate) => rate
            .data
            .first()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .ok_or_else(|| Error::Invalid {
                file: file.clone(),
                field: "array `mocap_framerate`".into(),
                msg: format!("expected one positive number, got {:?}", rate.data),
            })?,
    };
    let person = |p: &str| -> Result<SourceMotion> {
        let needs = format!("an InterHuman record needs {p}/trans, {p}/root_orient, {p}/pose_body");
        let arr = |k: &str| {
            get(
                &arrays,
                &[&format!("{p}/{k}"), &format!("{p}_{k}")],
                &file,
                &needs,
            )
        };
        let trans = rows(arr("trans")?, &format!("{p}/trans"), 3, &file)?;
        let root = rows(arr("root_orient")?, &format!("{p}/root_orient"), 3, &file)?;
        let body = rows(arr("pose_body")?, &format!("{p}/pose_body"), 63, &file)?;
        if trans.len() != root.len() || trans.len() != body.len() {
            return Err(Error::Invalid {
                file: file.clone(),
                field: format!("array `{p}/trans`"),
                msg: format!(
                    "frame counts differ: trans {}, root_orient {}, pose_body {}",
                    trans.len(),
                    root.len(),
                    body.len()
                ),
            });
        }
        let seq = SmplSequence {
            root_orient: root.iter().map(|r| aa(r)).collect(),
            pose_body: body
                .iter()
                .map(|r| std::array::from_fn(|j| aa(&r[3 * j..3 * j + 3])))
                .collect(),
            trans: trans.iter().map(|r| aa(r)).collect(),
        };
        smpl_motion(
            &seq,
            fps,
            skeleton,
            up,
            &format!("{file}:{p}"),
            vec![format!("InterHuman {p}, {fps} Hz")],
        )
    };
    Ok([person("person1")?, person("person2")?])
}

/// SMPL parameters -> a source motion on our skeleton (rotations re-expressed in our axes).
pub fn smpl_motion(
    seq: &SmplSequence,
    fps: f64,
    skeleton: &Skeleton,
    up: UpAxis,
    file: &str,
    notes: Vec<String>,
) -> Result<SourceMotion> {
    let body_axes = AxisMap::y_up_z_forward();
    let world_axes = match up {
        UpAxis::Y => AxisMap::y_up_z_forward(),
        UpAxis::Z => AxisMap::identity(),
    };
    let n = seq.trans.len();
    let mut local_rot = Vec::with_capacity(n);
    for f in 0..n {
        let smpl_rot = |i: usize| -> UnitQuaternion<f64> {
            match i {
                0 => UnitQuaternion::from_scaled_axis(seq.root_orient[f]),
                1..=21 => UnitQuaternion::from_scaled_axis(seq.pose_body[f][i - 1]),
                _ => UnitQuaternion::identity(), // SMPL-H/InterHuman carry no SMPL hand joints 22, 23
            }
        };
        let rots: Vec<_> = (0..NUM_BODIES)
            .map(|j| {
                let r = smpl_rot(SMPL_OF_BODY[j]);
                if j == 0 {
                    world_axes.quat() * r * body_axes.quat().inverse()
                } else {
                    body_axes.rotation(r)
                }
            })
            .collect();
        local_rot.push(rots);
    }
    let motion = SourceMotion {
        file: file.to_string(),
        skeleton: SourceSkeleton {
            names: BODY_NAMES.iter().map(|s| s.to_string()).collect(),
            parents: BODY_PARENTS.to_vec(),
            offsets: skeleton.offsets.to_vec(),
            decl_lines: vec![0; NUM_BODIES],
        },
        times: (0..n).map(|i| i as f64 / fps).collect(),
        root_pos: seq.trans.iter().map(|t| world_axes.vector(*t)).collect(),
        local_rot,
        notes,
    };
    motion.validate()?;
    Ok(motion)
}
