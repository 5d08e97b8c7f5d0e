//! From source files to clips: format detection, retargeting, metadata, and the `inspect` report.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::humanoid::Humanoid;
use crate::motion::clip::{Clip, ClipMeta, CLIP_FPS};
use crate::motion::contact::{pair_contact, PairContact};
use crate::motion::fk::Skeleton;
use crate::motion::npz::UpAxis;
use crate::motion::retarget::{closest_hand_distance, our_hands, retarget_all};
use crate::motion::source::SourceMotion;
use crate::motion::{bvh, deepmimic, npz};

/// Source formats the importer reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Bvh,
    DeepMimic,
    Amass,
    InterHuman,
    /// An already processed clip (`.safetensors`), e.g. as input to composition.
    Clip,
}

/// Options of an import.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Metres per BVH unit (CMU: 0.056444).
    pub bvh_unit_m: f64,
    /// Up axis of AMASS/InterHuman world frames.
    pub smpl_up: UpAxis,
    pub licence: Option<String>,
    pub description: Option<String>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            bvh_unit_m: bvh::CMU_UNIT_M,
            smpl_up: UpAxis::Z,
            licence: None,
            description: None,
        }
    }
}

/// Detect the format from the file's content (and its extension where the content is ambiguous).
pub fn detect(path: &Path) -> Result<Format> {
    let mut head = [0u8; 64];
    let n = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        f.read(&mut head).map_err(|e| Error::io(path, e))?
    };
    // safetensors: an 8-byte little-endian header length, then the JSON header.
    let header_len = (n >= 9).then(|| u64::from_le_bytes(head[..8].try_into().expect("8 bytes")));
    if head.get(8) == Some(&b'{') && header_len.is_some_and(|l| l > 1 && l < 100_000_000) {
        return Ok(Format::Clip);
    }
    let text = String::from_utf8_lossy(&head[..n]);
    let trimmed = text.trim_start_matches('\u{feff}').trim_start();
    if trimmed.to_ascii_uppercase().starts_with("HIERARCHY") {
        return Ok(Format::Bvh);
    }
    if trimmed.starts_with('{') {
        return Ok(Format::DeepMimic);
    }
    if head[..n].starts_with(b"PK") {
        let arrays = npz::read_npz(path)?;
        let interhuman = arrays.keys().any(|k| k.starts_with("person1"));
        return Ok(if interhuman {
            Format::InterHuman
        } else {
            Format::Amass
        });
    }
    Err(Error::Parse {
        file: path.display().to_string(),
        msg: "unknown format: expected BVH (HIERARCHY ...), DeepMimic JSON, AMASS/InterHuman .npz or a .safetensors clip".into(),
    })
}

/// Licence text for a source, from its path (the data README's terms), unless given.
fn default_licence(format: Format, path: &Path) -> String {
    let p = path.display().to_string().to_lowercase();
    match format {
        Format::Bvh if p.contains("cmu") || p.ends_with(".bvh") => {
            "CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)".into()
        }
        Format::DeepMimic => "MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap".into(),
        Format::Amass => "AMASS licence (research only, not redistributable)".into(),
        Format::InterHuman => "InterHuman licence (research only)".into(),
        _ => "unknown".into(),
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| p.display().to_string())
}

/// Read one source file into source motions (one, or two for an InterHuman record).
pub fn read_sources(
    path: &Path,
    skeleton: &Skeleton,
    opts: &ImportOptions,
) -> Result<(Format, Vec<SourceMotion>)> {
    let format = detect(path)?;
    let sources = match format {
        Format::Bvh => vec![bvh::load(path, opts.bvh_unit_m)?],
        Format::DeepMimic => vec![deepmimic::load(path)?],
        Format::Amass => vec![npz::load_amass(path, skeleton, opts.smpl_up)?],
        Format::InterHuman => npz::load_interhuman(path, skeleton, opts.smpl_up)?.into(),
        Format::Clip => {
            return Err(Error::Invalid {
                file: path.display().to_string(),
                field: "input".into(),
                msg: "already a processed clip; use it directly (or as an input to --compose)"
                    .into(),
            })
        }
    };
    Ok((format, sources))
}

/// Import one file (a single character, or an InterHuman pair) or two files (a pair, `a` then `b`,
/// in their shared world frame) into a clip. Nothing is written here.
pub fn import(inputs: &[&Path], humanoid: &Humanoid, opts: &ImportOptions) -> Result<Clip> {
    let skeleton = Skeleton::new(humanoid);
    let mut sources = Vec::new();
    let mut formats = Vec::new();
    for p in inputs {
        let (f, s) = read_sources(p, &skeleton, opts)?;
        formats.push(f);
        sources.extend(s);
    }
    if sources.is_empty() || sources.len() > 2 {
        return Err(Error::usage(
            "import",
            format!(
                "takes one or two characters, got {} from {} file(s)",
                sources.len(),
                inputs.len()
            ),
        ));
    }
    trim_empty_frames(&mut sources)?;
    let (characters, stats) = retarget_all(&sources, &skeleton)?;
    // Each note once, in first-seen order: the two files of a pair mostly carry the same notes.
    let mut notes: Vec<String> = Vec::new();
    for note in sources.iter().flat_map(|s| &s.notes) {
        if !notes.contains(note) {
            notes.push(note.clone());
        }
    }
    let source = inputs
        .iter()
        .map(|p| file_name(p))
        .collect::<Vec<_>>()
        .join(" + ");
    let licence = opts
        .licence
        .clone()
        .unwrap_or_else(|| default_licence(formats[0], inputs[0]));
    let description = match &opts.description {
        Some(d) => format!("{d}; {}", notes.join("; ")),
        None => notes.join("; "),
    };
    let retarget = (!stats.bone_dir_err_deg_mean.is_empty()
        || stats.source_hand_dist_min_m.is_some())
    .then_some(stats);
    let clip = Clip {
        meta: ClipMeta {
            fps: CLIP_FPS,
            source,
            licence,
            synthetic: false,
            description,
            retarget,
        },
        characters,
    };
    clip.validate(&inputs[0].display().to_string())?;
    Ok(clip)
}

/// Cuts the frames with no captured data ([`SourceMotion::is_empty_frame`]) from the start and the end
/// of each take. The two files of a pair lose the same frames, so the pair keeps one clock. Empty frames
/// between captured ones are refused, naming the file and the times: the capture has a gap there.
fn trim_empty_frames(sources: &mut [SourceMotion]) -> Result<()> {
    let mut spans = Vec::new();
    // The files whose own ends hold empty frames (named in the note of every file cut).
    let mut empty_in = Vec::new();
    for m in sources.iter() {
        let captured: Vec<usize> = (0..m.frames()).filter(|&f| !m.is_empty_frame(f)).collect();
        let (Some(&first), Some(&last)) = (captured.first(), captured.last()) else {
            return Err(Error::motion(
                &m.file,
                "no frame holds captured data (every frame has the root at the origin and every rotation 0)",
            ));
        };
        if let Some(w) = captured.windows(2).find(|w| w[1] > w[0] + 1) {
            return Err(Error::motion(
                &m.file,
                format!(
                    "the frames from {:.3} s to {:.3} s hold no captured data (root at the origin, every \
                     rotation 0) between captured ones: the capture has a gap there; cut the file at it",
                    m.times[w[0] + 1],
                    m.times[w[1] - 1]
                ),
            ));
        }
        if first > 0 || last + 1 < m.frames() {
            empty_in.push(file_name(Path::new(&m.file)));
        }
        spans.push((first, last));
    }
    let one_clock = sources.len() == 2 && sources[0].frames() == sources[1].frames();
    if one_clock {
        let span = (spans[0].0.max(spans[1].0), spans[0].1.min(spans[1].1));
        if span.0 >= span.1 {
            return Err(Error::motion(
                format!("{} and {}", sources[0].file, sources[1].file),
                "the two takes hold captured data at no common time",
            ));
        }
        spans = vec![span; 2];
    }
    for (m, &(first, last)) in sources.iter_mut().zip(&spans) {
        let (start, end) = (first, m.frames() - 1 - last);
        if start + end == 0 {
            continue;
        }
        m.keep_frames(first, last);
        m.notes.push(format!(
            "dropped {start} frame(s) at the start and {end} at the end with no captured data in {} (root at the origin, every rotation 0)",
            empty_in.join(" and ")
        ));
    }
    Ok(())
}

/// Load a clip, or import a source file as a single-character clip (inputs to composition).
pub fn load_or_import(path: &Path, humanoid: &Humanoid, opts: &ImportOptions) -> Result<Clip> {
    match detect(path)? {
        Format::Clip => Clip::load(path),
        _ => import(&[path], humanoid, opts),
    }
}

/// What `duet-train inspect` prints (its last line is this as JSON).
#[derive(Clone, Debug, Serialize)]
pub struct InspectReport {
    pub frames: usize,
    pub fps: f64,
    pub duration_s: f64,
    pub characters: usize,
    pub synthetic: bool,
    pub source: String,
    /// Per character [min, max] root height, m.
    pub root_height_range_m: Vec<[f64; 2]>,
    /// Largest depth of any sole point below z = 0 over frames and characters, cm.
    pub foot_penetration_cm_max: f64,
    /// Mean bone-direction error over characters (None: not measured for this source).
    pub bone_dir_err_deg_mean: Option<f64>,
    pub bone_dir_err_deg_max: Option<f64>,
    /// Pairs: closest hand distance in the clip, and in the source if known, m.
    pub hand_dist_min_m: Option<f64>,
    pub source_hand_dist_min_m: Option<f64>,
    /// Pairs: interpenetration of the two characters' collision shapes and where they touch.
    pub contact: Option<PairContact>,
}

pub fn inspect(clip: &Clip, humanoid: &Humanoid) -> InspectReport {
    let sk = Skeleton::new(humanoid);
    let mut heights = Vec::new();
    let mut penetration: f64 = 0.0;
    for ch in &clip.characters {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in 0..ch.frames() {
            let z = ch.root(f).z;
            lo = lo.min(z);
            hi = hi.max(z);
            let poses = sk.forward(ch.root(f), &ch.rots(f));
            penetration = penetration.max(-sk.lowest_foot_z(&poses));
        }
        heights.push([lo, hi]);
    }
    let stats = clip.meta.retarget.as_ref();
    let mean = |v: &Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let hand = clip.is_pair().then(|| {
        closest_hand_distance(
            &our_hands(&clip.characters[0], &sk),
            &our_hands(&clip.characters[1], &sk),
        )
    });
    InspectReport {
        frames: clip.frames(),
        fps: clip.meta.fps,
        duration_s: clip.duration(),
        characters: clip.characters.len(),
        synthetic: clip.meta.synthetic,
        source: clip.meta.source.clone(),
        root_height_range_m: heights,
        foot_penetration_cm_max: 100.0 * penetration.max(0.0),
        bone_dir_err_deg_mean: stats.and_then(|s| mean(&s.bone_dir_err_deg_mean)),
        bone_dir_err_deg_max: stats
            .and_then(|s| s.bone_dir_err_deg_max.iter().copied().reduce(f64::max)),
        hand_dist_min_m: hand,
        source_hand_dist_min_m: stats.and_then(|s| s.source_hand_dist_min_m),
        contact: pair_contact(clip, humanoid),
    }
}
