//! The motion clip file (docs/design.md section 7): safetensors with `a.root_pos [T,3]` and `a.local_rot [T,24,4]`
//! (x, y, z, w; canonical body order; index 0 = the root's world rotation, the others relative to the
//! parent), f32, plus `b.*` for a pair; metadata (fps, source, licence, synthetic, ...) as strings in the
//! safetensors header, so Python's `safetensors` package reads it as it is.
//!
//! Values are kept as f32 in memory too, so clip -> file -> clip is exact by construction.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use safetensors::tensor::{Dtype, TensorView};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::humanoid::NUM_BODIES;

/// Rate of every processed clip: the control rate of the simulation.
pub const CLIP_FPS: f64 = 30.0;

/// Character names in file order.
pub const CHARACTER_NAMES: [&str; 2] = ["a", "b"];

/// Figures measured by the importer against the source skeleton (kept so `inspect` can show them later).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetargetStats {
    /// Mean over frames and mapped bones of the angle between source and retargeted bone direction, per character.
    pub bone_dir_err_deg_mean: Vec<f64>,
    /// Largest per-frame, per-bone angle, per character.
    pub bone_dir_err_deg_max: Vec<f64>,
    /// Root translation scale (our leg length / source leg length), per character.
    pub scale: Vec<f64>,
    /// Mean error per measured bone (`ours_from->ours_to`, degrees), per character.
    #[serde(default)]
    pub bone_dir_err_deg_per_bone: Vec<Vec<(String, f64)>>,
    /// Closest distance between a hand of `a` and a hand of `b` in the source (pairs only), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_hand_dist_min_m: Option<f64>,
    /// The same in the retargeted clip, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand_dist_min_m: Option<f64>,
}

/// Clip metadata, stored as string entries of the safetensors header.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipMeta {
    pub fps: f64,
    /// Where the motion came from (file names, data set, trial).
    pub source: String,
    pub licence: String,
    /// True for composed interactions (two single clips placed against each other), false for captured data.
    pub synthetic: bool,
    pub description: String,
    /// Absent for clips whose source has no skeleton to compare against.
    pub retarget: Option<RetargetStats>,
}

/// One character's motion: T frames of root position (m, world, z-up) and 24 local rotations.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CharacterMotion {
    pub root_pos: Vec<[f32; 3]>,
    pub local_rot: Vec<[[f32; 4]; NUM_BODIES]>,
}

impl CharacterMotion {
    pub fn frames(&self) -> usize {
        self.root_pos.len()
    }

    /// Append one frame; rotations are stored normalised.
    pub fn push(&mut self, root: Vector3<f64>, rots: &[UnitQuaternion<f64>; NUM_BODIES]) {
        self.root_pos
            .push([root.x as f32, root.y as f32, root.z as f32]);
        let mut r = [[0f32; 4]; NUM_BODIES];
        for (dst, q) in r.iter_mut().zip(rots) {
            let q = q.quaternion();
            *dst = [q.i as f32, q.j as f32, q.k as f32, q.w as f32];
        }
        self.local_rot.push(r);
    }

    pub fn root(&self, t: usize) -> Vector3<f64> {
        let p = self.root_pos[t];
        Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    }

    /// Local rotation of body `j` at frame `t` (index 0: the root's world rotation).
    pub fn rot(&self, t: usize, j: usize) -> UnitQuaternion<f64> {
        let [x, y, z, w] = self.local_rot[t][j];
        UnitQuaternion::new_normalize(Quaternion::new(w as f64, x as f64, y as f64, z as f64))
    }

    pub fn rots(&self, t: usize) -> [UnitQuaternion<f64>; NUM_BODIES] {
        std::array::from_fn(|j| self.rot(t, j))
    }
}

/// A single-character clip (`a` only) or a pair (`a`, `b`) sharing one clock and one world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    pub meta: ClipMeta,
    pub characters: Vec<CharacterMotion>,
}

impl Clip {
    pub fn frames(&self) -> usize {
        self.characters.first().map_or(0, |c| c.frames())
    }

    pub fn duration(&self) -> f64 {
        (self.frames().saturating_sub(1)) as f64 / self.meta.fps
    }

    pub fn is_pair(&self) -> bool {
        self.characters.len() == 2
    }

    /// Whether every frame repeats the first (a held pose: the reference stands still), so that any
    /// motion of a character tracking it is the policy's own sway.
    pub fn is_still(&self) -> bool {
        self.characters.iter().all(|m| {
            m.root_pos.iter().all(|p| *p == m.root_pos[0])
                && m.local_rot.iter().all(|r| *r == m.local_rot[0])
        })
    }

    /// Checks what the file format promises: 1 or 2 characters, equal frame counts, finite values,
    /// unit quaternions, positive fps. `file` names the clip in errors.
    pub fn validate(&self, file: &str) -> Result<()> {
        let invalid = |field: String, msg: String| Error::Invalid {
            file: file.to_string(),
            field,
            msg,
        };
        if !(self.meta.fps.is_finite() && self.meta.fps > 0.0) {
            return Err(invalid(
                "fps".into(),
                format!("must be a positive number, got {}", self.meta.fps),
            ));
        }
        if !(1..=2).contains(&self.characters.len()) {
            return Err(invalid(
                "characters".into(),
                format!("1 or 2 characters, got {}", self.characters.len()),
            ));
        }
        let t = self.frames();
        if t == 0 {
            return Err(invalid("a.root_pos".into(), "clip has no frames".into()));
        }
        for (c, ch) in self.characters.iter().enumerate() {
            let name = CHARACTER_NAMES[c];
            if ch.root_pos.len() != t || ch.local_rot.len() != t {
                return Err(invalid(
                    format!("{name}.local_rot"),
                    format!(
                        "{} root positions and {} rotation frames, expected {t} each",
                        ch.root_pos.len(),
                        ch.local_rot.len()
                    ),
                ));
            }
            for (f, p) in ch.root_pos.iter().enumerate() {
                if p.iter().any(|v| !v.is_finite()) {
                    return Err(invalid(
                        format!("{name}.root_pos[{f}]"),
                        format!("non-finite value {p:?}"),
                    ));
                }
            }
            for (f, frame) in ch.local_rot.iter().enumerate() {
                for (j, q) in frame.iter().enumerate() {
                    let norm = q
                        .iter()
                        .map(|v| (*v as f64) * (*v as f64))
                        .sum::<f64>()
                        .sqrt();
                    if !norm.is_finite() || (norm - 1.0).abs() > 1e-3 {
                        return Err(invalid(
                            format!("{name}.local_rot[{f}][{j}]"),
                            format!("not a unit quaternion (x, y, z, w) = {q:?}"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Serialise to safetensors bytes (after validation).
    pub fn to_bytes(&self, file: &str) -> Result<Vec<u8>> {
        self.validate(file)?;
        let t = self.frames();
        let mut buffers: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
        for (c, ch) in self.characters.iter().enumerate() {
            let name = CHARACTER_NAMES[c];
            let pos: Vec<u8> = ch
                .root_pos
                .iter()
                .flatten()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            let rot: Vec<u8> = ch
                .local_rot
                .iter()
                .flatten()
                .flatten()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            buffers.push((format!("{name}.root_pos"), vec![t, 3], pos));
            buffers.push((format!("{name}.local_rot"), vec![t, NUM_BODIES, 4], rot));
        }
        let views: Vec<(String, TensorView)> = buffers
            .iter()
            .map(|(n, shape, data)| {
                let view = TensorView::new(Dtype::F32, shape.clone(), data)
                    .expect("shape matches data length");
                (n.clone(), view)
            })
            .collect();
        let bytes =
            safetensors::serialize(views, Some(self.meta.to_map())).map_err(|e| Error::Encode {
                path: file.to_string(),
                format: "safetensors",
                msg: format!("cannot serialise clip: {e}"),
            })?;
        Ok(canonical_header(bytes))
    }

    /// Write atomically (temporary file in the same folder, then rename): a failed write leaves nothing.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes(&path.display().to_string())?;
        write_atomic(path, &bytes)
    }

    pub fn load(path: &Path) -> Result<Clip> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Clip::from_bytes(&bytes, &path.display().to_string())
    }

    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Clip> {
        let parse = |msg: String| Error::Parse {
            file: file.to_string(),
            msg,
        };
        let st = safetensors::SafeTensors::deserialize(bytes)
            .map_err(|e| parse(format!("not a safetensors file: {e}")))?;
        let (_, header) =
            safetensors::SafeTensors::read_metadata(bytes).map_err(|e| parse(e.to_string()))?;
        let map = header.metadata().clone().unwrap_or_default();
        let meta = ClipMeta::from_map(&map, file)?;
        let mut names: Vec<String> = st.names().into_iter().map(String::from).collect();
        names.sort();
        for n in &names {
            let known = CHARACTER_NAMES
                .iter()
                .any(|c| *n == format!("{c}.root_pos") || *n == format!("{c}.local_rot"));
            if !known {
                return Err(Error::Invalid {
                    file: file.into(),
                    field: n.clone(),
                    msg: "unknown tensor; expected a.root_pos, a.local_rot and optionally b.root_pos, b.local_rot".into(),
                });
            }
        }
        let mut characters = Vec::new();
        for name in CHARACTER_NAMES {
            let pos_name = format!("{name}.root_pos");
            if st.tensor(&pos_name).is_err() {
                if name == "a" {
                    return Err(Error::Invalid {
                        file: file.into(),
                        field: pos_name,
                        msg: "missing tensor".into(),
                    });
                }
                break;
            }
            let pos = read_f32(&st, &pos_name, &[None, Some(3)], file)?;
            let t = pos.1[0];
            let rot = read_f32(
                &st,
                &format!("{name}.local_rot"),
                &[Some(t), Some(NUM_BODIES), Some(4)],
                file,
            )?;
            let root_pos = pos.0.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            let local_rot = rot
                .0
                .chunks_exact(4 * NUM_BODIES)
                .map(|f| {
                    std::array::from_fn(|j| [f[4 * j], f[4 * j + 1], f[4 * j + 2], f[4 * j + 3]])
                })
                .collect();
            characters.push(CharacterMotion {
                root_pos,
                local_rot,
            });
        }
        let clip = Clip { meta, characters };
        clip.validate(file)?;
        Ok(clip)
    }
}

/// Rewrite the JSON header with sorted keys (the crate writes its metadata map in hash order), so the
/// same clip always gives the same bytes and `data rebuild` diffs cleanly.
fn canonical_header(bytes: Vec<u8>) -> Vec<u8> {
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8-byte length")) as usize;
    let header: serde_json::Value =
        serde_json::from_slice(&bytes[8..8 + n]).expect("the crate writes valid JSON");
    let mut text = serde_json::to_string(&header).expect("JSON value serialises");
    while !(8 + text.len()).is_multiple_of(8) {
        text.push(' ');
    }
    let mut out = Vec::with_capacity(bytes.len());
    out.extend((text.len() as u64).to_le_bytes());
    out.extend(text.as_bytes());
    out.extend(&bytes[8 + n..]);
    out
}

/// Read an f32 tensor and check its shape (`None` = any length).
fn read_f32(
    st: &safetensors::SafeTensors,
    name: &str,
    shape: &[Option<usize>],
    file: &str,
) -> Result<(Vec<f32>, Vec<usize>)> {
    let invalid = |msg: String| Error::Invalid {
        file: file.into(),
        field: name.into(),
        msg,
    };
    let view = st
        .tensor(name)
        .map_err(|_| invalid("missing tensor".into()))?;
    if view.dtype() != Dtype::F32 {
        return Err(invalid(format!("dtype {:?}, expected F32", view.dtype())));
    }
    let got = view.shape().to_vec();
    let ok = got.len() == shape.len()
        && got
            .iter()
            .zip(shape)
            .all(|(g, s)| s.is_none_or(|s| s == *g));
    if !ok {
        let want: Vec<String> = shape
            .iter()
            .map(|s| s.map_or("T".to_string(), |v| v.to_string()))
            .collect();
        return Err(invalid(format!(
            "shape {got:?}, expected [{}]",
            want.join(", ")
        )));
    }
    let data = view
        .data()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok((data, got))
}

impl ClipMeta {
    fn to_map(&self) -> HashMap<String, String> {
        let mut m = HashMap::new();
        m.insert("fps".into(), format!("{}", self.fps));
        m.insert("source".into(), self.source.clone());
        m.insert("licence".into(), self.licence.clone());
        m.insert("synthetic".into(), self.synthetic.to_string());
        m.insert("description".into(), self.description.clone());
        m.insert("format".into(), "duet-clip-1".into());
        if let Some(r) = &self.retarget {
            m.insert(
                "retarget".into(),
                serde_json::to_string(r).expect("plain data serialises"),
            );
        }
        m
    }

    fn from_map(m: &HashMap<String, String>, file: &str) -> Result<ClipMeta> {
        let invalid = |field: &str, msg: String| Error::Invalid {
            file: file.into(),
            field: format!("metadata.{field}"),
            msg,
        };
        const KNOWN: [&str; 7] = [
            "fps",
            "source",
            "licence",
            "synthetic",
            "description",
            "format",
            "retarget",
        ];
        if let Some(k) = m.keys().find(|k| !KNOWN.contains(&k.as_str())) {
            return Err(invalid(
                k,
                format!("unknown metadata key; known: {}", KNOWN.join(", ")),
            ));
        }
        let get = |k: &str| m.get(k).ok_or_else(|| invalid(k, "missing".into()));
        let fps_text = get("fps")?;
        let fps = fps_text
            .parse::<f64>()
            .map_err(|_| invalid("fps", format!("not a number: `{fps_text}`")))?;
        let synthetic = match get("synthetic")?.as_str() {
            "true" => true,
            "false" => false,
            other => {
                return Err(invalid(
                    "synthetic",
                    format!("expected true or false, got `{other}`"),
                ))
            }
        };
        let retarget = match m.get("retarget") {
            None => None,
            Some(s) => {
                Some(serde_json::from_str(s).map_err(|e| invalid("retarget", e.to_string()))?)
            }
        };
        Ok(ClipMeta {
            fps,
            source: get("source")?.clone(),
            licence: get("licence")?.clone(),
            synthetic,
            description: m.get("description").cloned().unwrap_or_default(),
            retarget,
        })
    }
}

/// Write `bytes` to `path` via a temporary sibling file and a rename, so readers never see a partial file
/// and a failure leaves any earlier file untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::write(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_clip(pair: bool) -> Clip {
        let mut chars = Vec::new();
        for c in 0..(1 + pair as usize) {
            let mut m = CharacterMotion::default();
            for f in 0..5 {
                let rots = std::array::from_fn(|j| {
                    UnitQuaternion::from_euler_angles(
                        0.1 * f as f64,
                        0.05 * j as f64,
                        0.3 * c as f64 - 0.01 * j as f64,
                    )
                });
                m.push(
                    Vector3::new(f as f64 * 0.1, c as f64, 0.9 + 0.001 * f as f64),
                    &rots,
                );
            }
            chars.push(m);
        }
        Clip {
            meta: ClipMeta {
                fps: 30.0,
                source: "unit test".into(),
                licence: "CC0".into(),
                synthetic: pair,
                description: "d".into(),
                retarget: Some(RetargetStats {
                    bone_dir_err_deg_mean: vec![1.5],
                    bone_dir_err_deg_max: vec![9.0],
                    scale: vec![0.97],
                    bone_dir_err_deg_per_bone: vec![vec![("L_Hip->L_Knee".into(), 0.5)]],
                    source_hand_dist_min_m: None,
                    hand_dist_min_m: None,
                }),
            },
            characters: chars,
        }
    }

    #[test]
    fn motion_clip_bytes_round_trip_exactly() {
        for pair in [false, true] {
            let clip = sample_clip(pair);
            let bytes = clip.to_bytes("mem").unwrap();
            assert_eq!(Clip::from_bytes(&bytes, "mem").unwrap(), clip);
        }
    }

    #[test]
    fn motion_clip_bad_files_name_the_field() {
        let bytes = sample_clip(false).to_bytes("mem").unwrap();
        // Unknown metadata key.
        let mut renamed = bytes.clone();
        let at = renamed
            .windows(9)
            .position(|w| w == b"\"licence\"")
            .expect("key in header");
        renamed[at + 1..at + 8].copy_from_slice(b"licensX");
        let e = Clip::from_bytes(&renamed, "k.safetensors")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("k.safetensors") && e.contains("metadata.licensX"),
            "{e}"
        );
        // Truncated data.
        let e = Clip::from_bytes(&bytes[..bytes.len() - 10], "t.safetensors")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.safetensors"), "{e}");
        // Not a clip at all.
        let e = Clip::from_bytes(b"HIERARCHY", "h.bvh")
            .unwrap_err()
            .to_string();
        assert!(e.contains("h.bvh") && e.contains("safetensors"), "{e}");
    }

    #[test]
    fn motion_clip_rejects_nan_and_bad_quaternions() {
        let mut clip = sample_clip(false);
        clip.characters[0].root_pos[3][1] = f32::NAN;
        let e = clip.to_bytes("x.safetensors").unwrap_err().to_string();
        assert!(
            e.contains("x.safetensors") && e.contains("a.root_pos[3]"),
            "{e}"
        );
        let mut clip = sample_clip(true);
        clip.characters[1].local_rot[2][7] = [0.0, 0.0, 0.0, 2.0];
        let e = clip.to_bytes("y").unwrap_err().to_string();
        assert!(e.contains("b.local_rot[2][7]"), "{e}");
    }
}
