//! Fuzzing of every parser of outside input (docs/fuzzing.md): a seeded, structure-aware mutation
//! harness on the stable toolchain. Each target takes bytes as a user's file or a DDS peer would hand
//! them over and runs the same code the product runs on them (parse, validate, retarget where an
//! import would). The runner (`duet-fuzz`) watches for panics, hangs and oversized allocations; this
//! module also checks that every rejection names what it is about (the file, or the joint/field).

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::humanoid::Humanoid;
use crate::motion::fk::Skeleton;
use crate::motion::npz::{self, Array, UpAxis};
use crate::motion::{bvh, clip::Clip, deepmimic, retarget};
use crate::ros::msgs::{Header, MultiDOFJointState, Quaternion, Time, Transform, Vector3};
use crate::ros::params::NodeParams;
use crate::ros::reference::{joint_name, ReferenceBuffer};
use crate::{Error, Result};

/// One parser of outside input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Bvh,
    DeepMimic,
    Amass,
    InterHuman,
    Clip,
    HumanoidYaml,
    SimYaml,
    TrainYaml,
    NodeParamsYaml,
    /// The CDR payload of a `/duet/reference` message, then the node's validation of it.
    ReferenceCdr,
    /// The CDR payload of a `set_parameters` request, then the node's typed parameter change.
    ParametersCdr,
}

impl Target {
    pub const ALL: [Target; 11] = [
        Target::Bvh,
        Target::DeepMimic,
        Target::Amass,
        Target::InterHuman,
        Target::Clip,
        Target::HumanoidYaml,
        Target::SimYaml,
        Target::TrainYaml,
        Target::NodeParamsYaml,
        Target::ReferenceCdr,
        Target::ParametersCdr,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Target::Bvh => "bvh",
            Target::DeepMimic => "deepmimic",
            Target::Amass => "amass",
            Target::InterHuman => "interhuman",
            Target::Clip => "clip",
            Target::HumanoidYaml => "humanoid_yaml",
            Target::SimYaml => "sim_yaml",
            Target::TrainYaml => "train_yaml",
            Target::NodeParamsYaml => "node_params_yaml",
            Target::ReferenceCdr => "reference_cdr",
            Target::ParametersCdr => "parameters_cdr",
        }
    }

    pub fn from_name(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The file name the input is parsed under; a rejection must name it.
    fn file_name(self) -> &'static str {
        match self {
            Target::Bvh => "fuzz-input.bvh",
            Target::DeepMimic => "fuzz-input.txt",
            Target::Amass => "fuzz-input-amass.npz",
            Target::InterHuman => "fuzz-input-interhuman.npz",
            Target::Clip => "fuzz-input.safetensors",
            Target::HumanoidYaml => "fuzz-humanoid.yaml",
            Target::SimYaml => "fuzz-sim.yaml",
            Target::TrainYaml => "fuzz-train.yaml",
            Target::NodeParamsYaml => "fuzz-duet_node.yaml",
            Target::ReferenceCdr | Target::ParametersCdr => "",
        }
    }

    /// Text formats get token-level mutations besides byte-level ones.
    fn dictionary(self) -> Option<&'static [&'static str]> {
        match self {
            Target::Bvh => Some(&[
                "HIERARCHY",
                "ROOT",
                "JOINT",
                "End Site",
                "{",
                "}",
                "OFFSET",
                "CHANNELS 6",
                "CHANNELS 3",
                "Xrotation",
                "Yposition",
                "MOTION",
                "Frames:",
                "Frame Time:",
                "\n",
            ]),
            Target::DeepMimic => Some(&[
                "[",
                "]",
                "{",
                "}",
                ",",
                "null",
                "\"Frames\"",
                "\"Loop\"",
                "\"wrap\"",
                ":",
            ]),
            Target::HumanoidYaml | Target::SimYaml | Target::TrainYaml | Target::NodeParamsYaml => {
                Some(&[
                    ":", "- ", "[", "]", "{", "}", "null", "~", ".nan", ".inf", "&a ", "*a",
                    "!!str ", "\n  ", "'", "\"",
                ])
            }
            _ => None,
        }
    }
}

/// What a target made of one input.
#[derive(Debug, PartialEq)]
pub enum Verdict {
    Accepted,
    /// Refused with this message, which names what it is about.
    Rejected(String),
    /// Refused with a message that does not name the file, field or joint: a finding.
    Unclear(String),
}

/// Everything the targets need that is the same for every input.
pub struct Context {
    skeleton: Skeleton,
    initial_pose: [crate::sim::Pose3d; 2],
}

impl Default for Context {
    fn default() -> Self {
        Self::new()
    }
}

impl Context {
    pub fn new() -> Context {
        let skeleton = Skeleton::new(&Humanoid::default_description());
        let initial_pose = crate::ros::demo::DemoClip::embedded().frame_at(0.0).clone();
        Context {
            skeleton,
            initial_pose,
        }
    }

    /// Runs one input through a target.
    pub fn run(&self, target: Target, input: &[u8]) -> Verdict {
        let file = target.file_name();
        let outcome: std::result::Result<(), String> = match target {
            Target::ReferenceCdr => return self.reference(input),
            Target::ParametersCdr => return parameters(input),
            Target::Bvh => text(input, file)
                .and_then(|t| bvh::parse(&t, file, bvh::CMU_UNIT_M))
                .and_then(|m| self.retarget(&[m]))
                .map_err(|e| e.to_string()),
            Target::DeepMimic => text(input, file)
                .and_then(|t| deepmimic::parse(&t, file))
                .and_then(|m| self.retarget(&[m]))
                .map_err(|e| e.to_string()),
            Target::Amass => npz::read_npz_from(Cursor::new(input), file)
                .and_then(|a| npz::amass_motion(&a, file, &self.skeleton, UpAxis::Z))
                .and_then(|m| self.retarget(&[m]))
                .map_err(|e| e.to_string()),
            Target::InterHuman => npz::read_npz_from(Cursor::new(input), file)
                .and_then(|a| npz::interhuman_motions(&a, file, &self.skeleton, UpAxis::Y))
                .and_then(|m| self.retarget(&m))
                .map_err(|e| e.to_string()),
            Target::Clip => Clip::from_bytes(input, file)
                .map(drop)
                .map_err(|e| e.to_string()),
            Target::HumanoidYaml => text(input, file)
                .and_then(|t| Humanoid::from_yaml_str(&t, file))
                .map(drop)
                .map_err(|e| e.to_string()),
            Target::SimYaml => text(input, file)
                .and_then(|t| crate::sim::SimConfig::from_yaml_str(&t, file))
                .map(drop)
                .map_err(|e| e.to_string()),
            Target::TrainYaml => text(input, file)
                .and_then(|t| crate::train_config::TrainConfig::from_yaml_str(&t, file))
                .map(drop)
                .map_err(|e| e.to_string()),
            Target::NodeParamsYaml => text(input, file)
                .and_then(|t| NodeParams::from_yaml_str(&t, file))
                .map(drop)
                .map_err(|e| e.to_string()),
        };
        match outcome {
            Ok(()) => Verdict::Accepted,
            Err(msg) if msg.contains(file) => Verdict::Rejected(msg),
            Err(msg) => Verdict::Unclear(msg),
        }
    }

    /// What an import does after parsing: retarget onto our skeleton.
    fn retarget(&self, sources: &[crate::motion::source::SourceMotion]) -> Result<()> {
        retarget::retarget_all(sources, &self.skeleton).map(drop)
    }

    /// The node's reader: CDR (as RustDDS hands it over, without the encapsulation header) then the
    /// whole-message validation. A payload that does not decode is dropped by the DDS layer with a
    /// warning (never reaches the buffer); a decoded one must be accepted or rejected with a reason.
    fn reference(&self, input: &[u8]) -> Verdict {
        let msg =
            match cdr_encoding::from_bytes::<MultiDOFJointState, byteorder::LittleEndian>(input) {
                Ok((m, _)) => m,
                Err(e) => return Verdict::Rejected(format!("CDR: {e}")),
            };
        let mut buffer = ReferenceBuffer::new(self.initial_pose.clone());
        match buffer.offer(&msg, Instant::now()) {
            None => Verdict::Accepted,
            Some(r) if !r.detail.is_empty() => {
                Verdict::Rejected(format!("{}: {}", r.reason.key(), r.detail))
            }
            Some(r) => Verdict::Unclear(format!("{}: (no detail)", r.reason.key())),
        }
    }
}

/// The node's parameter services: a `set_parameters` request decoded as ros2-client decodes it, each
/// parameter applied as the node's validator applies it. A refusal must name the parameter.
fn parameters(input: &[u8]) -> Verdict {
    let req = match cdr_encoding::from_bytes::<
        ros2_client::rcl_interfaces::SetParametersRequest,
        byteorder::LittleEndian,
    >(input)
    {
        Ok((r, _)) => r,
        Err(e) => return Verdict::Rejected(format!("CDR: {e}")),
    };
    let mut params = NodeParams::default();
    let mut refused = Vec::new();
    for p in req.parameter {
        let value = ros2_client::ParameterValue::from(p.value);
        match params.with_change(&p.name, &value) {
            Ok(next) => params = next,
            Err(msg) if msg.contains(&p.name) || msg.contains("parameter `") => refused.push(msg),
            Err(msg) => return Verdict::Unclear(format!("{}: {msg}", p.name)),
        }
    }
    if refused.is_empty() {
        Verdict::Accepted
    } else {
        Verdict::Rejected(refused.join("; "))
    }
}

fn text(input: &[u8], file: &str) -> Result<String> {
    String::from_utf8(input.to_vec()).map_err(|e| Error::Parse {
        file: file.into(),
        msg: format!("not UTF-8: {e}"),
    })
}

/// The seeds of a target: real files of the repository, cut short where a whole file would make every
/// input slow, and messages built from the shipped demo. Plus whatever `corpus/<target>/` holds.
pub fn seeds(target: Target, root: &Path, ctx: &Context) -> Result<Vec<Vec<u8>>> {
    let read = |rel: &str| -> Result<Vec<u8>> {
        let p = root.join(rel);
        std::fs::read(&p).map_err(|e| Error::io(&p, e))
    };
    let mut out = match target {
        Target::Bvh => vec![first_bvh_frames(
            &read("data/fixtures/16_11_first40.bvh")?,
            4,
        )],
        Target::DeepMimic => vec![read("fuzz/seeds/deepmimic_backflip_first4.txt")?],
        Target::Amass => vec![npz_bytes(&amass_arrays(4))?],
        Target::InterHuman => vec![npz_bytes(&interhuman_arrays(4))?],
        Target::Clip => vec![read("data/deepmimic_run.safetensors")?],
        Target::HumanoidYaml => vec![read("params/humanoid.yaml")?],
        Target::SimYaml => vec![read("params/sim.yaml")?],
        Target::TrainYaml => vec![
            read("params/train.yaml")?,
            read("params/levers/termination-any-body.yaml")?,
        ],
        Target::NodeParamsYaml => vec![read("params/duet_node.yaml")?],
        Target::ReferenceCdr => vec![reference_cdr(ctx, 48), reference_cdr(ctx, 2)],
        Target::ParametersCdr => vec![parameters_cdr()],
    };
    let dir = root.join("fuzz/corpus").join(target.name());
    if let Ok(entries) = std::fs::read_dir(&dir) {
        let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths {
            out.push(std::fs::read(&p).map_err(|e| Error::io(&p, e))?);
        }
    }
    Ok(out)
}

/// A BVH cut to its hierarchy and first `n` frames.
fn first_bvh_frames(bvh: &[u8], n: usize) -> Vec<u8> {
    let text = String::from_utf8_lossy(bvh);
    let mut out = String::new();
    let mut frames_left = None;
    for line in text.lines() {
        match frames_left {
            Some(0) => break,
            Some(k) => {
                out.push_str(line);
                out.push('\n');
                frames_left = Some(k - 1);
            }
            None if line.starts_with("Frames:") => out.push_str(&format!("Frames: {n}\n")),
            None => {
                out.push_str(line);
                out.push('\n');
                if line.starts_with("Frame Time:") {
                    frames_left = Some(n);
                }
            }
        }
    }
    out.into_bytes()
}

fn npz_bytes(arrays: &[(&str, Array)]) -> Result<Vec<u8>> {
    let mut cur = Cursor::new(Vec::new());
    npz::write_npz_to(&mut cur, arrays, Path::new("seed.npz"))?;
    Ok(cur.into_inner())
}

/// A small, plausible SMPL pose sequence (arms a little out, a slow turn): values, not zeros, so that
/// mutations land on real numbers.
fn smpl_rows(frames: usize, cols: usize, scale: f64) -> Array {
    let data = (0..frames * cols)
        .map(|i| scale * (((i * 7919) % 1000) as f64 / 1000.0 - 0.5))
        .collect();
    Array {
        shape: vec![frames, cols],
        data,
    }
}

fn amass_arrays(frames: usize) -> Vec<(&'static str, Array)> {
    vec![
        ("poses", smpl_rows(frames, 156, 0.3)),
        ("trans", smpl_rows(frames, 3, 1.0)),
        (
            "mocap_framerate",
            Array {
                shape: vec![],
                data: vec![60.0],
            },
        ),
    ]
}

fn interhuman_arrays(frames: usize) -> Vec<(&'static str, Array)> {
    let mut out = Vec::new();
    for (t, r, b) in [
        ("person1/trans", "person1/root_orient", "person1/pose_body"),
        ("person2/trans", "person2/root_orient", "person2/pose_body"),
    ] {
        out.push((t, smpl_rows(frames, 3, 1.0)));
        out.push((r, smpl_rows(frames, 3, 0.5)));
        out.push((b, smpl_rows(frames, 63, 0.3)));
    }
    out.push((
        "mocap_framerate",
        Array {
            shape: vec![],
            data: vec![30.0],
        },
    ));
    out
}

/// A `/duet/reference` payload naming the first `joints` joints of the demo's first frame.
fn reference_cdr(ctx: &Context, joints: usize) -> Vec<u8> {
    let mut msg = MultiDOFJointState {
        header: Header {
            stamp: Time {
                sec: 12,
                nanosec: 500_000_000,
            },
            frame_id: "world".into(),
        },
        ..Default::default()
    };
    for (c, pose) in ctx.initial_pose.iter().enumerate() {
        for b in crate::humanoid::BodyId::all() {
            if msg.joint_names.len() == joints {
                break;
            }
            let (t, q) = if b == crate::humanoid::BodyId::ROOT {
                (pose.root_pos, pose.root_rot)
            } else {
                (nalgebra::Vector3::zeros(), pose.local_rot[b.0])
            };
            msg.joint_names.push(joint_name(c, b));
            msg.transforms.push(Transform {
                translation: Vector3 {
                    x: t.x,
                    y: t.y,
                    z: t.z,
                },
                rotation: Quaternion {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
            });
        }
    }
    cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&msg).expect("a message serialises")
}

fn parameters_cdr() -> Vec<u8> {
    use ros2_client::parameters::raw;
    let value = |ptype: u8, d: f64, s: &str| raw::ParameterValue {
        ptype,
        boolean_value: false,
        int_value: 0,
        double_value: d,
        string_value: s.into(),
        byte_array: vec![],
        bool_array: vec![],
        int_array: vec![],
        double_array: vec![],
        string_array: vec![],
    };
    let req = ros2_client::rcl_interfaces::SetParametersRequest {
        parameter: vec![
            raw::Parameter {
                name: "realtime_factor".into(),
                value: value(raw::ParameterType::DOUBLE, 0.5, ""),
            },
            raw::Parameter {
                name: "stepping".into(),
                value: value(raw::ParameterType::STRING, 0.0, "lockstep"),
            },
            raw::Parameter {
                name: "on_reference_loss".into(),
                value: value(raw::ParameterType::STRING, 0.0, "hold"),
            },
        ],
    };
    cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&req).expect("a request serialises")
}

/// xorshift64*: small, fast, and the same sequence for the same seed on every machine.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

/// Numbers that break parsers: signs, zero, overflow edges, non-finite spellings, huge counts.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "2",
    "0.5",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "NaN",
    ".nan",
    "inf",
    "-inf",
    ".inf",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "99999999999999999999",
    "-2147483649",
    "0x10",
    "1.",
    ".5",
    "1e",
    "3e9",
];

/// Little-endian integers that break binary formats (lengths, counts, offsets).
const INTEGERS: &[u64] = &[
    0,
    1,
    0x7f,
    0x80,
    0xff,
    0xffff,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
    0x1_0000_0000,
    u64::MAX,
    u64::MAX / 2,
];

/// Mutates `seed` 1 to 4 times (byte-level; token-level for text; splicing with `other`), at most `max_len`.
/// Containers are opened first most of the time, so that mutants get past their checksums and headers:
/// one `.npy` member of an `.npz` is mutated and the archive rebuilt; a safetensors header is mutated as
/// the JSON text it is and its length prefix rewritten.
pub fn mutate(target: Target, seed: &[u8], other: &[u8], rng: &mut Rng, max_len: usize) -> Vec<u8> {
    if matches!(target, Target::Amass | Target::InterHuman) && rng.below(5) != 0 {
        if let Some(out) = mutate_npz_member(seed, rng) {
            return out;
        }
    }
    if target == Target::Clip && rng.below(2) == 0 && seed.len() >= 8 {
        let n = u64::from_le_bytes(seed[..8].try_into().expect("8 bytes")) as usize;
        if let Some(header) = seed.get(8..8 + n) {
            let new_header = mutate_bytes(Target::NodeParamsYaml, header, &[], rng);
            let mut out = (new_header.len() as u64).to_le_bytes().to_vec();
            out.extend_from_slice(&new_header);
            out.extend_from_slice(&seed[8 + n..]);
            out.truncate(max_len);
            return out;
        }
    }
    let mut data = mutate_bytes(target, seed, other, rng);
    data.truncate(max_len);
    data
}

/// One member of an `.npz` mutated (byte-level), the archive rebuilt with correct checksums.
fn mutate_npz_member(npz: &[u8], rng: &mut Rng) -> Option<Vec<u8>> {
    use std::io::{Read, Write};
    let mut zip = zip::ZipArchive::new(Cursor::new(npz)).ok()?;
    let mut members = Vec::new();
    for i in 0..zip.len() {
        let mut m = zip.by_index(i).ok()?;
        let mut bytes = Vec::new();
        m.read_to_end(&mut bytes).ok()?;
        members.push((m.name().to_string(), bytes));
    }
    if members.is_empty() {
        return None;
    }
    let k = rng.below(members.len());
    match rng.below(8) {
        0 => {
            members.remove(k);
        }
        1 => {
            let dup = members[k].clone();
            members.push(dup);
        }
        _ => members[k].1 = mutate_bytes(Target::Amass, &members[k].1, &[], rng),
    }
    let mut out = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in members {
        out.start_file(name, opts).ok()?;
        out.write_all(&bytes).ok()?;
    }
    Some(out.finish().ok()?.into_inner())
}

fn mutate_bytes(target: Target, seed: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut data = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let text_ops = target.dictionary().is_some();
        let op = rng.below(if text_ops { 14 } else { 10 });
        let len = data.len();
        match op {
            0 if len > 0 => {
                let i = rng.below(len);
                data[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                data[i] = rng.next() as u8;
            }
            2 if len > 0 => {
                let i = rng.below(len);
                data[i] = [0u8, 1, 0x7f, 0x80, 0xff, b'-', b'.', b'9'][rng.below(8)];
            }
            3 if len >= 8 => {
                let width = [1usize, 2, 4, 8][rng.below(4)];
                let i = rng.below(len - width + 1);
                let v = INTEGERS[rng.below(INTEGERS.len())];
                data[i..i + width].copy_from_slice(&v.to_le_bytes()[..width]);
            }
            4 if len > 0 => {
                let (a, n) = span(rng, len);
                data.drain(a..a + n);
            }
            5 if len > 0 => {
                let (a, n) = span(rng, len);
                let chunk = data[a..a + n].to_vec();
                let at = rng.below(len + 1);
                for _ in 0..1 + rng.below(3) {
                    data.splice(at..at, chunk.iter().copied());
                }
            }
            6 => {
                let at = rng.below(len + 1);
                let n = 1 + rng.below(16);
                let bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
                data.splice(at..at, bytes);
            }
            7 if len > 0 => data.truncate(rng.below(len)),
            8 if !other.is_empty() => {
                let cut = rng.below(len + 1);
                let from = rng.below(other.len());
                data.truncate(cut);
                data.extend_from_slice(&other[from..]);
            }
            9 if len > 1 => {
                let (a, n) = span(rng, len);
                data[a..a + n].reverse();
            }
            10 => replace_number(&mut data, rng),
            11 => line_op(&mut data, rng),
            12 | 13 => {
                let dict = target.dictionary().expect("text target");
                let word = dict[rng.below(dict.len())].as_bytes();
                let at = rng.below(len + 1);
                data.splice(at..at, word.iter().copied());
            }
            _ => {}
        }
    }
    data
}

fn span(rng: &mut Rng, len: usize) -> (usize, usize) {
    let a = rng.below(len);
    let n = 1 + rng.below((len - a).min(64));
    (a, n)
}

/// Replaces one number of a text with one of [`NUMBERS`].
fn replace_number(data: &mut Vec<u8>, rng: &mut Rng) {
    let starts: Vec<usize> = (0..data.len())
        .filter(|&i| {
            data[i].is_ascii_digit()
                && (i == 0 || !(data[i - 1].is_ascii_digit() || data[i - 1] == b'.'))
        })
        .collect();
    if starts.is_empty() {
        return;
    }
    let mut a = starts[rng.below(starts.len())];
    if a > 0 && data[a - 1] == b'-' {
        a -= 1;
    }
    let mut b = a + 1;
    while b < data.len()
        && (data[b].is_ascii_digit() || matches!(data[b], b'.' | b'e' | b'E' | b'+' | b'-'))
    {
        b += 1;
    }
    let n = NUMBERS[rng.below(NUMBERS.len())];
    data.splice(a..b, n.bytes());
}

/// Deletes, repeats (up to 64 times) or swaps whole lines.
fn line_op(data: &mut Vec<u8>, rng: &mut Rng) {
    let text = String::from_utf8_lossy(data).to_string();
    let mut lines: Vec<&str> = text.split('\n').collect();
    if lines.is_empty() {
        return;
    }
    let i = rng.below(lines.len());
    match rng.below(3) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let line = lines[i];
            for _ in 0..1 + rng.below(64) {
                lines.insert(i, line);
            }
        }
        _ => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
    }
    *data = lines.join("\n").into_bytes();
}

/// Per-target figures of a run.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Figures {
    pub target: String,
    pub inputs: u64,
    pub accepted: u64,
    pub rejected: u64,
    pub panics: u64,
    pub unclear_errors: u64,
    /// Inputs whose peak allocation exceeded the runner's bound.
    pub large_allocations: u64,
    /// Longest single input, ms.
    pub slowest_ms: f64,
    pub seconds: f64,
}

impl Figures {
    pub fn findings(&self) -> u64 {
        self.panics + self.unclear_errors + self.large_allocations
    }
}

/// Every target's name (for the runner's help and errors).
pub fn target_names() -> Vec<&'static str> {
    Target::ALL.iter().map(|t| t.name()).collect()
}

/// Hex FNV-1a of an input: the file name a finding is saved under.
pub fn input_hash(input: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in input {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    format!("{h:016x}")
}
