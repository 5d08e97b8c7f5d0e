//! The data-set manifest (YAML: clip paths, train/test split, tags) and the rebuild of the processed set
//! that ships in `data/` from the raw files of `../shared/data`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::humanoid::Humanoid;
use crate::motion::clip::{write_atomic, Clip};
use crate::motion::compose::{compose_at_gap, ComposeOptions};
use crate::motion::import::{import, ImportOptions};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    Train,
    Test,
}

impl Split {
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
        }
    }
}

/// One clip of the data set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestEntry {
    pub name: String,
    /// Relative to the manifest's folder.
    pub path: String,
    pub split: Split,
    /// e.g. interaction, single, real, synthetic, cmu, deepmimic.
    pub tags: Vec<String>,
    pub characters: usize,
    pub frames: usize,
    pub duration_s: f64,
    pub synthetic: bool,
    pub source: String,
    pub licence: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub clips: Vec<ManifestEntry>,
}

impl Manifest {
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let m: Manifest = serde_yaml::from_str(&text).map_err(|e| Error::Parse { file: path.display().to_string(), msg: e.to_string() })?;
        m.validate(&path.display().to_string())?;
        Ok(m)
    }

    pub fn validate(&self, file: &str) -> Result<()> {
        for (i, e) in self.clips.iter().enumerate() {
            let invalid = |field: &str, msg: String| Error::Invalid { file: file.into(), field: format!("clips[{i}].{field}"), msg };
            if e.name.is_empty() || self.clips[..i].iter().any(|o| o.name == e.name) {
                return Err(invalid("name", format!("empty or duplicate clip name `{}`", e.name)));
            }
            if !(1..=2).contains(&e.characters) {
                return Err(invalid("characters", format!("1 or 2, got {}", e.characters)));
            }
            if e.synthetic != e.tags.iter().any(|t| t == "synthetic") {
                return Err(invalid("tags", "the `synthetic` tag must match the synthetic flag".into()));
            }
        }
        Ok(())
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_yaml::to_string(self).expect("plain data serialises");
        let header = "# duet motion data set (written by `duet-train data rebuild`; see docs/motion.md).\n";
        write_atomic(path, format!("{header}{text}").as_bytes())
    }
}

/// One clip to build: from one or two raw files, or composed from two built clips.
enum Recipe {
    Import { inputs: &'static [&'static str] },
    Compose { a: &'static str, b: &'static str, gap: f64, hold_b: bool, a_start: f64 },
}

struct Planned {
    name: &'static str,
    recipe: Recipe,
    split: Split,
    tags: &'static [&'static str],
    description: &'static str,
}

const CMU_REWRITTEN: &str = "CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)";

/// The shipped set. Test clips are held out of training; the one real pair is in train (it is also the
/// node's demo).
fn plan() -> Vec<Planned> {
    use Recipe::*;
    use Split::*;
    let dm = |name: &'static str, file: &'static [&'static str], split, tags, description| Planned { name, recipe: Import { inputs: file }, split, tags, description };
    vec![
        Planned { name: "cmu_18_01_19_01_handshake", recipe: Import { inputs: &["mocap/cmu/interaction/18_01.bvh", "mocap/cmu/interaction/19_01.bvh"] }, split: Train, tags: &["interaction", "real", "cmu", "handshake"], description: "CMU 18_01 + 19_01: walk up, shake hands (captured together)" },
        dm("cmu_16_11_walk", &["mocap/cmu/single/16_11.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 16_11: walk, veer left"),
        dm("cmu_01_01_jumps", &["mocap/cmu/single/01_01.bvh"], Train, &["single", "real", "cmu", "jump"], "CMU 01_01: playground, forward jumps, turn around"),
        dm("cmu_131_01_walk", &["mocap/cmu/single/131_01.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 131_01: start, walk, stop (styled)"),
        dm("cmu_131_02_walk", &["mocap/cmu/single/131_02.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 131_02: start, walk, stop (styled)"),
        dm("cmu_131_03_hop", &["mocap/cmu/single/131_03.bvh"], Test, &["single", "real", "cmu", "hop"], "CMU 131_03: start, hop, stop (styled)"),
        dm("cmu_141_16_wave", &["mocap/cmu/single/141_16.bvh"], Test, &["single", "real", "cmu", "wave"], "CMU 141_16: wave hello"),
        dm("deepmimic_walk", &["mocap/deepmimic/humanoid3d_walk.txt"], Train, &["single", "real", "deepmimic", "walk"], "DeepMimic walk cycle"),
        dm("deepmimic_run", &["mocap/deepmimic/humanoid3d_run.txt"], Test, &["single", "real", "deepmimic", "run"], "DeepMimic run cycle"),
        dm("deepmimic_jump", &["mocap/deepmimic/humanoid3d_jump.txt"], Train, &["single", "real", "deepmimic", "jump"], "DeepMimic forward jump"),
        dm("deepmimic_punch", &["mocap/deepmimic/humanoid3d_punch.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic punch"),
        dm("deepmimic_kick", &["mocap/deepmimic/humanoid3d_kick.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic front kick"),
        dm("deepmimic_spinkick", &["mocap/deepmimic/humanoid3d_spinkick.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic spin kick"),
        dm("deepmimic_dance_a", &["mocap/deepmimic/humanoid3d_dance_a.txt"], Train, &["single", "real", "deepmimic", "dance"], "DeepMimic dance A"),
        dm("deepmimic_dance_b", &["mocap/deepmimic/humanoid3d_dance_b.txt"], Test, &["single", "real", "deepmimic", "dance"], "DeepMimic dance B"),
        dm("deepmimic_spin", &["mocap/deepmimic/humanoid3d_spin.txt"], Train, &["single", "real", "deepmimic", "turn"], "DeepMimic spin in place"),
        dm("deepmimic_backflip", &["mocap/deepmimic/humanoid3d_backflip.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic back flip"),
        dm("deepmimic_cartwheel", &["mocap/deepmimic/humanoid3d_cartwheel.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic cartwheel"),
        dm("deepmimic_roll", &["mocap/deepmimic/humanoid3d_roll.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic forward roll"),
        dm("deepmimic_crawl", &["mocap/deepmimic/humanoid3d_crawl.txt"], Train, &["single", "real", "deepmimic", "crawl"], "DeepMimic crawl"),
        dm("deepmimic_getup_facedown", &["mocap/deepmimic/humanoid3d_getup_facedown.txt"], Train, &["single", "real", "deepmimic", "getup"], "DeepMimic get up, face down"),
        dm("deepmimic_getup_faceup", &["mocap/deepmimic/humanoid3d_getup_faceup.txt"], Test, &["single", "real", "deepmimic", "getup"], "DeepMimic get up, face up"),
        Planned { name: "composed_punch_vs_wave", recipe: Compose { a: "deepmimic_punch", b: "cmu_141_16_wave", gap: 0.12, hold_b: false, a_start: 0.0 }, split: Train, tags: &["interaction", "synthetic", "strike"], description: "DeepMimic punch against a CMU subject waving" },
        Planned { name: "composed_kick_vs_stand", recipe: Compose { a: "deepmimic_kick", b: "deepmimic_walk", gap: 0.12, hold_b: true, a_start: 0.0 }, split: Train, tags: &["interaction", "synthetic", "strike"], description: "DeepMimic front kick against a standing partner (first walk frame held)" },
        Planned { name: "composed_kick_vs_wave", recipe: Compose { a: "deepmimic_kick", b: "cmu_141_16_wave", gap: 0.12, hold_b: false, a_start: 0.0 }, split: Test, tags: &["interaction", "synthetic", "strike"], description: "DeepMimic front kick against a CMU subject waving" },
    ]
}

/// Rebuild every clip and `manifest.yaml` in `out` from the raw data in `shared`.
pub fn rebuild(shared: &Path, out: &Path, humanoid: &Humanoid) -> Result<Manifest> {
    if !shared.join("mocap").is_dir() {
        return Err(Error::Invalid { file: shared.display().to_string(), field: "mocap/".into(), msg: "not the raw data folder (no mocap/ inside)".into() });
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut built: Vec<(String, Clip)> = Vec::new();
    let mut entries = Vec::new();
    for p in plan() {
        let clip = match &p.recipe {
            Recipe::Import { inputs } => {
                let paths: Vec<PathBuf> = inputs.iter().map(|i| shared.join(i)).collect();
                let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
                let licence = inputs[0].contains("16_11") || inputs[0].contains("141_16");
                let opts = ImportOptions {
                    licence: licence.then(|| CMU_REWRITTEN.to_string()),
                    description: Some(p.description.to_string()),
                    ..Default::default()
                };
                import(&refs, humanoid, &opts)?
            }
            Recipe::Compose { a, b, gap, hold_b, a_start } => {
                let find = |n: &str| built.iter().find(|(k, _)| k == n).map(|(_, c)| c).expect("plan composes earlier clips");
                let opts = ComposeOptions { hold_b: *hold_b, a_start: *a_start, ..Default::default() };
                let (mut clip, _) = compose_at_gap(find(a), find(b), &opts, *gap, humanoid)?;
                clip.meta.description = format!("{}; {}", p.description, clip.meta.description);
                clip
            }
        };
        let path = format!("{}.safetensors", p.name);
        clip.save(&out.join(&path))?;
        entries.push(ManifestEntry {
            name: p.name.to_string(),
            path,
            split: p.split,
            tags: p.tags.iter().map(|t| t.to_string()).collect(),
            characters: clip.characters.len(),
            frames: clip.frames(),
            duration_s: (clip.duration() * 1000.0).round() / 1000.0,
            synthetic: clip.meta.synthetic,
            source: clip.meta.source.clone(),
            licence: clip.meta.licence.clone(),
        });
        built.push((p.name.to_string(), clip));
    }
    let manifest = Manifest { clips: entries };
    manifest.validate("manifest")?;
    manifest.save(&out.join("manifest.yaml"))?;
    Ok(manifest)
}

/// The data-set table (Markdown), real pairs, composed pairs and single clips apart.
pub fn table(m: &Manifest) -> String {
    let mut s = String::from("| clip | characters | frames | duration (s) | real / synthetic | split | source |\n|---|---|---|---|---|---|---|\n");
    let groups: [(&str, fn(&ManifestEntry) -> bool); 3] = [
        ("real pair", |e| e.characters == 2 && !e.synthetic),
        ("composed pair", |e| e.characters == 2 && e.synthetic),
        ("single", |e| e.characters == 1),
    ];
    for (_, keep) in groups {
        for e in m.clips.iter().filter(|e| keep(e)) {
            s += &format!(
                "| {} | {} | {} | {:.2} | {} | {} | {} |\n",
                e.name,
                e.characters,
                e.frames,
                e.duration_s,
                if e.synthetic { "synthetic" } else { "real" },
                e.split.name(),
                e.source
            );
        }
    }
    s
}
