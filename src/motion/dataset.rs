//! The data-set manifest (YAML: clip paths, train/test split, tags) and the rebuild of the processed set
//! that ships in `data/` from the raw files of `../shared/data`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{parse_yaml, Error, Result};
use crate::humanoid::Humanoid;
use crate::motion::clip::{write_atomic, Clip};
use crate::motion::compose::{compose_at_gap, ComposeOptions};
use crate::motion::contact::{frame_ranges, pair_contact};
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
    /// e.g. interaction, single, real, synthetic, cmu, deepmimic; for an interaction also the contact it
    /// is described as having (`hands`, `arm`, `body`: the CMU description's, not measured).
    pub tags: Vec<String>,
    /// Pairs: the kinds of contact measured in the reference (`hands`, `arm`, `body`, or `none`), from
    /// the bodies whose shapes come within 1 cm (`motion::contact`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_kinds: Option<Vec<String>>,
    /// Pairs: deepest interpenetration of the two characters' collision shapes, mm (docs/motion.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub penetration_max_mm: Option<f64>,
    /// Pairs: frames in which the two characters' shapes are within 1 cm, as ranges (`12-30, 41`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_frames: Option<String>,
    /// Pairs: the contact frames' share of the clip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_share: Option<f64>,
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
        let m: Manifest = parse_yaml(&text, &path.display().to_string())?;
        m.validate(&path.display().to_string())?;
        Ok(m)
    }

    pub fn validate(&self, file: &str) -> Result<()> {
        for (i, e) in self.clips.iter().enumerate() {
            let invalid = |field: &str, msg: String| Error::Invalid {
                file: file.into(),
                field: format!("clips[{i}].{field}"),
                msg,
            };
            if e.name.is_empty() || self.clips[..i].iter().any(|o| o.name == e.name) {
                return Err(invalid(
                    "name",
                    format!("empty or duplicate clip name `{}`", e.name),
                ));
            }
            if !(1..=2).contains(&e.characters) {
                return Err(invalid(
                    "characters",
                    format!("1 or 2, got {}", e.characters),
                ));
            }
            if e.synthetic != e.tags.iter().any(|t| t == "synthetic") {
                return Err(invalid(
                    "tags",
                    "the `synthetic` tag must match the synthetic flag".into(),
                ));
            }
        }
        Ok(())
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_yaml::to_string(self).expect("plain data serialises");
        let header =
            "# duet motion data set (written by `duet-train data rebuild`; see docs/motion.md).\n";
        write_atomic(path, format!("{header}{text}").as_bytes())
    }
}

/// The hand-shake pair, embedded at build time so the node's demo needs no file at run time.
pub fn demo_clip() -> Clip {
    Clip::from_bytes(
        include_bytes!("../../data/cmu_18_01_19_01_handshake.safetensors"),
        "data/cmu_18_01_19_01_handshake.safetensors",
    )
    .expect("the shipped demo clip is valid (checked by tests)")
}

/// One clip to build: from one or two raw files, or composed from two built clips.
enum Recipe {
    Import {
        inputs: &'static [&'static str],
    },
    /// A CMU two-person trial: the two subjects' files of one take (`mocap/cmu/interaction/<a>.bvh`).
    Pair {
        a: &'static str,
        b: &'static str,
    },
    Compose {
        a: &'static str,
        b: &'static str,
        gap: f64,
        hold_b: bool,
        a_start: f64,
    },
}

struct Planned {
    name: &'static str,
    recipe: Recipe,
    split: Split,
    tags: Vec<&'static str>,
    description: &'static str,
}

const CMU_REWRITTEN: &str = "CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)";

/// The shipped set. The test split is two real pairs held out of every training run: the second takes
/// of two interactions whose first take is trained on (18_02 hand-shake, 20_03 linking arms), so the
/// test measures tracking of an unseen take while every kind of contact stays in training. Every
/// single clip and composed pair is training data (extra to the real pairs; the headline figures are
/// on the real pairs). Every CMU trial is kept whole: they last 1.9-13.5 s and their approach is part
/// of the interaction, so there is no lead-in to trim. Composed pairs are placed at the smallest gap
/// (from 0.12 m in 0.04 m steps) at which their reference is plausible (`contact::MAX_PENETRATION_M`).
fn plan() -> Vec<Planned> {
    use Recipe::*;
    use Split::*;
    let pair = |name: &'static str,
                a: &'static str,
                b: &'static str,
                split,
                what: &'static str,
                contact: &'static str,
                description| Planned {
        name,
        recipe: Pair { a, b },
        split,
        // `contact`: the kind of contact CMU's description gives, "" where it gives none.
        tags: ["interaction", "real", "cmu", what, contact]
            .into_iter()
            .filter(|t| !t.is_empty())
            .collect(),
        description,
    };
    let dm = |name: &'static str,
              file: &'static [&'static str],
              split,
              tags: &[&'static str],
              description| Planned {
        name,
        recipe: Import { inputs: file },
        split,
        tags: tags.to_vec(),
        description,
    };
    vec![
        pair("cmu_18_01_19_01_handshake", "18_01", "19_01", Train, "handshake", "hands", "CMU 18_01 + 19_01: walk up, shake hands (captured together)"),
        pair("cmu_18_02_19_02_handshake", "18_02", "19_02", Test, "handshake", "hands", "CMU 18_02 + 19_02: walk up, shake hands, second take (captured together)"),
        pair("cmu_18_04_19_04_pull", "18_04", "19_04", Train, "pull", "hands", "CMU 18_04 + 19_04: A pulls B, B resists (captured together)"),
        pair("cmu_18_05_19_05_pull_elbow", "18_05", "19_05", Train, "pull", "arm", "CMU 18_05 + 19_05: A pulls B by the elbow, B resists (captured together)"),
        pair("cmu_18_07_19_07_lead", "18_07", "19_07", Train, "lead", "arm", "CMU 18_07 + 19_07: navigate a busy sidewalk, A leads the way and takes B by the arm (captured together)"),
        pair("cmu_20_02_21_02_link_arms", "20_02", "21_02", Train, "link_arms", "arm", "CMU 20_02 + 21_02: link arms, walk (captured together)"),
        pair("cmu_20_03_21_03_link_arms", "20_03", "21_03", Test, "link_arms", "arm", "CMU 20_03 + 21_03: link arms, walk, second take (captured together)"),
        pair("cmu_20_09_21_09_ring_around", "20_09", "21_09", Train, "ring_around", "hands", "CMU 20_09 + 21_09: nursery rhyme, ring around the rosey (captured together)"),
        pair("cmu_20_11_21_11_high_five", "20_11", "21_11", Train, "high_five", "hands", "CMU 20_11 + 21_11: high five while walking past (captured together)"),
        pair("cmu_22_12_23_12_stumble", "22_12", "23_12", Train, "stumble", "body", "CMU 22_12 + 23_12: A stumbles into B (captured together)"),
        pair("cmu_20_13_21_13_blind_mans_bluff", "20_13", "21_13", Train, "tag_game", "", "CMU 20_13 + 21_13: blind man's bluff (captured together)"),
        pair("cmu_22_13_23_13_pass_soda", "22_13", "23_13", Train, "pass_object", "hands", "CMU 22_13 + 23_13: pass soda (captured together)"),
        pair("cmu_22_08_23_08_hold_hands", "22_08", "23_08", Train, "hold_hands", "hands", "CMU 22_08 + 23_08: hold hands, swing arms, walk (captured together)"),
        dm("cmu_16_11_walk", &["mocap/cmu/single/16_11.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 16_11: walk, veer left"),
        dm("cmu_01_01_jumps", &["mocap/cmu/single/01_01.bvh"], Train, &["single", "real", "cmu", "jump"], "CMU 01_01: playground, forward jumps, turn around"),
        dm("cmu_131_01_walk", &["mocap/cmu/single/131_01.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 131_01: start, walk, stop (styled)"),
        dm("cmu_131_02_walk", &["mocap/cmu/single/131_02.bvh"], Train, &["single", "real", "cmu", "walk"], "CMU 131_02: start, walk, stop (styled)"),
        dm("cmu_131_03_hop", &["mocap/cmu/single/131_03.bvh"], Train, &["single", "real", "cmu", "hop"], "CMU 131_03: start, hop, stop (styled)"),
        dm("cmu_141_16_wave", &["mocap/cmu/single/141_16.bvh"], Train, &["single", "real", "cmu", "wave"], "CMU 141_16: wave hello"),
        dm("deepmimic_walk", &["mocap/deepmimic/humanoid3d_walk.txt"], Train, &["single", "real", "deepmimic", "walk"], "DeepMimic walk cycle"),
        dm("deepmimic_run", &["mocap/deepmimic/humanoid3d_run.txt"], Train, &["single", "real", "deepmimic", "run"], "DeepMimic run cycle"),
        dm("deepmimic_jump", &["mocap/deepmimic/humanoid3d_jump.txt"], Train, &["single", "real", "deepmimic", "jump"], "DeepMimic forward jump"),
        dm("deepmimic_punch", &["mocap/deepmimic/humanoid3d_punch.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic punch"),
        dm("deepmimic_kick", &["mocap/deepmimic/humanoid3d_kick.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic front kick"),
        dm("deepmimic_spinkick", &["mocap/deepmimic/humanoid3d_spinkick.txt"], Train, &["single", "real", "deepmimic", "strike"], "DeepMimic spin kick"),
        dm("deepmimic_dance_a", &["mocap/deepmimic/humanoid3d_dance_a.txt"], Train, &["single", "real", "deepmimic", "dance"], "DeepMimic dance A"),
        dm("deepmimic_dance_b", &["mocap/deepmimic/humanoid3d_dance_b.txt"], Train, &["single", "real", "deepmimic", "dance"], "DeepMimic dance B"),
        dm("deepmimic_spin", &["mocap/deepmimic/humanoid3d_spin.txt"], Train, &["single", "real", "deepmimic", "turn"], "DeepMimic spin in place"),
        dm("deepmimic_backflip", &["mocap/deepmimic/humanoid3d_backflip.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic back flip"),
        dm("deepmimic_cartwheel", &["mocap/deepmimic/humanoid3d_cartwheel.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic cartwheel"),
        dm("deepmimic_roll", &["mocap/deepmimic/humanoid3d_roll.txt"], Train, &["single", "real", "deepmimic", "acrobatic"], "DeepMimic forward roll"),
        dm("deepmimic_crawl", &["mocap/deepmimic/humanoid3d_crawl.txt"], Train, &["single", "real", "deepmimic", "crawl"], "DeepMimic crawl"),
        dm("deepmimic_getup_facedown", &["mocap/deepmimic/humanoid3d_getup_facedown.txt"], Train, &["single", "real", "deepmimic", "getup"], "DeepMimic get up, face down"),
        dm("deepmimic_getup_faceup", &["mocap/deepmimic/humanoid3d_getup_faceup.txt"], Train, &["single", "real", "deepmimic", "getup"], "DeepMimic get up, face up"),
        Planned { name: "composed_punch_vs_wave", recipe: Compose { a: "deepmimic_punch", b: "cmu_141_16_wave", gap: 0.2, hold_b: false, a_start: 0.0 }, split: Train, tags: vec!["interaction", "synthetic", "strike", "body"], description: "DeepMimic punch against a CMU subject waving" },
        Planned { name: "composed_kick_vs_stand", recipe: Compose { a: "deepmimic_kick", b: "deepmimic_walk", gap: 0.16, hold_b: true, a_start: 0.0 }, split: Train, tags: vec!["interaction", "synthetic", "strike", "body"], description: "DeepMimic front kick against a standing partner (first walk frame held)" },
        Planned { name: "composed_kick_vs_wave", recipe: Compose { a: "deepmimic_kick", b: "cmu_141_16_wave", gap: 0.12, hold_b: false, a_start: 0.0 }, split: Train, tags: vec!["interaction", "synthetic", "strike", "body"], description: "DeepMimic front kick against a CMU subject waving" },
    ]
}

/// The raw folders a rebuild reads, in order: each raw file is taken from the first that has it
/// (the project's source folder `../shared/data`, then the trials the repository carries itself in
/// `data/raw`).
pub struct RawFolders(pub Vec<PathBuf>);

impl RawFolders {
    fn find(&self, relative: &str) -> Result<PathBuf> {
        self.0
            .iter()
            .map(|root| root.join(relative))
            .find(|p| p.is_file())
            .ok_or_else(|| Error::Invalid {
                file: relative.to_string(),
                field: "raw file".into(),
                msg: format!(
                    "in none of the raw folders {}",
                    self.0
                        .iter()
                        .map(|r| r.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }
}

/// Rebuild every clip and `manifest.yaml` in `out` from the raw data in `raw`.
pub fn rebuild(raw: &RawFolders, out: &Path, humanoid: &Humanoid) -> Result<Manifest> {
    for root in &raw.0 {
        if !root.join("mocap").is_dir() {
            return Err(Error::Invalid {
                file: root.display().to_string(),
                field: "mocap/".into(),
                msg: "not a raw data folder (no mocap/ inside)".into(),
            });
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut built: Vec<(String, Clip)> = Vec::new();
    let mut entries = Vec::new();
    for p in plan() {
        let clip = match &p.recipe {
            Recipe::Pair { a, b } => {
                let paths = [
                    raw.find(&format!("mocap/cmu/interaction/{a}.bvh"))?,
                    raw.find(&format!("mocap/cmu/interaction/{b}.bvh"))?,
                ];
                let opts = ImportOptions {
                    description: Some(p.description.to_string()),
                    ..Default::default()
                };
                import(&[&paths[0], &paths[1]], humanoid, &opts)?
            }
            Recipe::Import { inputs } => {
                let paths: Vec<PathBuf> =
                    inputs.iter().map(|i| raw.find(i)).collect::<Result<_>>()?;
                let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
                let licence = inputs[0].contains("16_11") || inputs[0].contains("141_16");
                let opts = ImportOptions {
                    licence: licence.then(|| CMU_REWRITTEN.to_string()),
                    description: Some(p.description.to_string()),
                    ..Default::default()
                };
                import(&refs, humanoid, &opts)?
            }
            Recipe::Compose {
                a,
                b,
                gap,
                hold_b,
                a_start,
            } => {
                let find = |n: &str| {
                    built
                        .iter()
                        .find(|(k, _)| k == n)
                        .map(|(_, c)| c)
                        .expect("plan composes earlier clips")
                };
                let opts = ComposeOptions {
                    hold_b: *hold_b,
                    a_start: *a_start,
                    ..Default::default()
                };
                let (mut clip, _) = compose_at_gap(find(a), find(b), &opts, *gap, humanoid)?;
                clip.meta.description = format!("{}; {}", p.description, clip.meta.description);
                clip
            }
        };
        let path = format!("{}.safetensors", p.name);
        clip.save(&out.join(&path))?;
        let contact = pair_contact(&clip, humanoid);
        entries.push(ManifestEntry {
            name: p.name.to_string(),
            path,
            split: p.split,
            tags: p.tags.iter().map(|t| t.to_string()).collect(),
            contact_kinds: contact
                .as_ref()
                .map(|c| c.kinds().iter().map(|k| k.to_string()).collect()),
            penetration_max_mm: contact
                .as_ref()
                .map(|c| (c.penetration_max_m * 10_000.0).round() / 10.0),
            contact_frames: contact.as_ref().map(|c| frame_ranges(&c.contact_frames)),
            contact_share: contact
                .as_ref()
                .map(|c| (c.contact_share * 1000.0).round() / 1000.0),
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
    let mut s = String::from(
        "| clip | characters | frames | duration (s) | contact (described) | touching (measured) | penetration max (mm) | contact frames | real / synthetic | split | source |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let groups: [fn(&ManifestEntry) -> bool; 3] = [
        |e| e.characters == 2 && !e.synthetic, // real pairs
        |e| e.characters == 2 && e.synthetic,  // composed pairs
        |e| e.characters == 1,                 // single clips
    ];
    for keep in groups {
        for e in m.clips.iter().filter(|e| keep(e)) {
            let described: Vec<&str> = e
                .tags
                .iter()
                .map(String::as_str)
                .filter(|t| ["hands", "arm", "body"].contains(t))
                .collect();
            let or_dash = |v: Option<String>| v.unwrap_or_else(|| "-".into());
            s += &format!(
                "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} |\n",
                e.name,
                e.characters,
                e.frames,
                e.duration_s,
                if described.is_empty() {
                    "-".to_string()
                } else {
                    described.join(", ")
                },
                or_dash(e.contact_kinds.as_ref().map(|k| k.join(", "))),
                or_dash(e.penetration_max_mm.map(|p| format!("{p:.1}"))),
                or_dash(e.contact_share.map(|c| format!("{:.0} %", 100.0 * c))),
                if e.synthetic { "synthetic" } else { "real" },
                e.split.name(),
                e.source
            );
        }
    }
    s
}
