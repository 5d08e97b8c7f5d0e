//! Training checkpoints: `DIR/ckpt-<update>.safetensors`, one file holding the policy, both Adam states
//! and (as JSON in the safetensors header) progress, the run's RNG state, the environment's saved state
//! and the config. Written atomically; the newest `checkpoint.keep` are kept. `--resume` loads the
//! newest one that reads back whole, reporting every newer one it had to refuse.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::adam::{Adam, Moments};
use super::config::TrainerConfig;
use super::trainer::{Progress, Trainer};
use super::RolloutEnv;
use crate::policy::{store, Policy, PolicySpec};
use crate::{Error, Result};

const FORMAT: &str = "duet-checkpoint-1";

/// The JSON header of a checkpoint.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    progress: Progress,
    /// ChaCha8 seed (hex), stream and word position: the exact position in the run's random stream.
    rng_seed: String,
    rng_stream: u64,
    rng_word_pos: String,
    adam_steps: BTreeMap<String, u64>,
    gating_adam_steps: BTreeMap<String, u64>,
    /// `RolloutEnv::save_state`, hex.
    env_state: String,
    config: TrainerConfig,
    spec: PolicySpec,
}

/// A checkpoint loaded by [`Trainer::resume`], with the newer files it refused and why.
pub struct Resumed {
    pub trainer: Trainer,
    pub path: PathBuf,
    pub refused: Vec<Error>,
}

/// Checkpoint files in `dir`, newest first.
pub fn list(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut found: Vec<(u64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some(n) = name
            .strip_prefix("ckpt-")
            .and_then(|s| s.strip_suffix(".safetensors"))
            .and_then(|s| s.parse().ok())
        {
            found.push((n, path));
        }
    }
    found.sort_by(|a, b| b.0.cmp(&a.0));
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str, file: &Path, field: &str) -> Result<Vec<u8>> {
    let bad = || Error::Invalid {
        file: file.display().to_string(),
        field: field.into(),
        msg: "not a hex string".into(),
    };
    if s.len() % 2 != 0 {
        return Err(bad());
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).map_err(|_| bad()))
        .collect()
}

fn adam_tensors(
    prefix: &str,
    adam: &Adam,
    out: &mut Vec<(String, Tensor)>,
) -> BTreeMap<String, u64> {
    let mut steps = BTreeMap::new();
    for (name, st) in &adam.state {
        out.push((format!("{prefix}.m.{name}"), st.m.clone()));
        out.push((format!("{prefix}.v.{name}"), st.v.clone()));
        steps.insert(name.clone(), st.steps);
    }
    steps
}

fn restore_adam(
    prefix: &str,
    adam: &mut Adam,
    steps: &BTreeMap<String, u64>,
    tensors: &mut HashMap<String, Tensor>,
    file: &Path,
    dev: &Device,
) -> Result<()> {
    for (name, &s) in steps {
        let m = store::take(tensors, &format!("{prefix}.m.{name}"), file)?.to_device(dev)?;
        let v = store::take(tensors, &format!("{prefix}.v.{name}"), file)?.to_device(dev)?;
        adam.state.insert(name.clone(), Moments { m, v, steps: s });
    }
    Ok(())
}

/// A checkpoint file's tensors and header, refused (naming the file and field) when it is not one.
fn read_file(path: &Path) -> Result<(HashMap<String, Tensor>, Header)> {
    let (tensors, meta) = store::read(path, &Device::Cpu)?;
    let bad = |field: &str, msg: String| Error::Invalid {
        file: path.display().to_string(),
        field: field.into(),
        msg,
    };
    if meta.get("format").map(String::as_str) != Some(FORMAT) {
        return Err(bad("format", format!("not a {FORMAT} file")));
    }
    let header: Header = serde_json::from_str(
        meta.get("header")
            .ok_or_else(|| bad("header", "missing".into()))?,
    )
    .map_err(|e| bad("header", e.to_string()))?;
    Ok((tensors, header))
}

/// The checkpoint's policy, its `policy.*` tensors taken out of `tensors`.
fn take_policy(
    header: &Header,
    seed: u64,
    tensors: &mut HashMap<String, Tensor>,
    path: &Path,
    device: &Device,
) -> Result<Policy> {
    let mut policy = Policy::new(header.spec.clone(), seed, device)?;
    let mut policy_tensors: HashMap<String, Tensor> = HashMap::new();
    let names: Vec<String> = tensors
        .keys()
        .filter(|k| k.starts_with("policy."))
        .cloned()
        .collect();
    for k in names {
        let t = tensors.remove(&k).expect("listed");
        policy_tensors.insert(k["policy.".len()..].to_string(), t);
    }
    policy.load_tensors(&mut policy_tensors, path)?;
    Ok(policy)
}

impl Trainer {
    /// Writes `dir/ckpt-<update>.safetensors` atomically and deletes all but the newest `keep`.
    pub(crate) fn write_checkpoint(&self, dir: &Path, env_state: &[u8]) -> Result<PathBuf> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let mut tensors: Vec<(String, Tensor)> = self
            .policy
            .named_tensors()?
            .into_iter()
            .map(|(k, t)| (format!("policy.{k}"), t))
            .collect();
        let adam_steps = adam_tensors("adam", &self.adam, &mut tensors);
        let gating_adam_steps = adam_tensors("gating_adam", &self.gating_adam, &mut tensors);
        let header = Header {
            progress: self.progress.clone(),
            rng_seed: hex(&self.rng.get_seed()),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos().to_string(),
            adam_steps,
            gating_adam_steps,
            env_state: hex(env_state),
            config: self.cfg.clone(),
            spec: self.policy.spec.clone(),
        };
        let json = serde_json::to_string(&header)?;
        let meta = HashMap::from([
            ("format".to_string(), FORMAT.to_string()),
            ("header".to_string(), json),
        ]);
        let path = dir.join(format!("ckpt-{:08}.safetensors", self.progress.updates));
        store::write_atomic(&path, &tensors, meta)?;
        for old in list(dir)?.into_iter().skip(self.cfg.checkpoint.keep) {
            std::fs::remove_file(&old).map_err(|e| Error::io(&old, e))?;
        }
        Ok(path)
    }

    /// The policy of the newest checkpoint in `dir` that reads back whole (with its update and path),
    /// without the run's config: what a running training has learned so far, for `export-policy`.
    pub fn newest_policy(dir: &Path, device: &Device) -> Result<(Policy, u64, PathBuf)> {
        let mut refused = Vec::new();
        for path in list(dir)? {
            match Trainer::policy_of(&path, device) {
                Ok((policy, updates)) => return Ok((policy, updates, path)),
                Err(e) => refused.push(e.to_string()),
            }
        }
        Err(Error::resume(
            dir.display().to_string(),
            format!(
                "no readable checkpoint{}",
                if refused.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", refused.join("; "))
                }
            ),
        ))
    }

    fn policy_of(path: &Path, device: &Device) -> Result<(Policy, u64)> {
        let (mut tensors, header) = read_file(path)?;
        let policy = take_policy(&header, header.config.seed, &mut tensors, path, device)?;
        Ok((policy, header.progress.updates))
    }

    /// Loads one checkpoint file. `cfg` is the config of the resumed run: its network sections must be
    /// the checkpoint's (the weights would not fit otherwise); PPO settings may differ on purpose.
    pub fn load_checkpoint(
        path: &Path,
        cfg: &TrainerConfig,
        device: &Device,
    ) -> Result<(Trainer, Vec<u8>)> {
        let (mut tensors, header) = read_file(path)?;
        let bad = |field: &str, msg: String| Error::Invalid {
            file: path.display().to_string(),
            field: field.into(),
            msg,
        };
        let saved = &header.config;
        for (field, same) in [
            ("network", saved.network == cfg.network),
            ("moe", saved.moe == cfg.moe),
            ("pnn", saved.pnn == cfg.pnn),
            ("progressive", saved.progressive == cfg.progressive),
        ] {
            if !same {
                return Err(bad(field, format!("section `{field}` of the config differs from the one this checkpoint was trained with")));
            }
        }
        let policy = take_policy(&header, cfg.seed, &mut tensors, path, device)?;

        let seed: [u8; 32] = unhex(&header.rng_seed, path, "rng_seed")?
            .try_into()
            .map_err(|_| bad("rng_seed", "must be 32 bytes".into()))?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(header.rng_stream);
        rng.set_word_pos(
            header
                .rng_word_pos
                .parse()
                .map_err(|_| bad("rng_word_pos", "not an integer".into()))?,
        );

        let mut trainer = Trainer::assemble(cfg.clone(), policy, header.progress.clone(), rng);
        restore_adam(
            "adam",
            &mut trainer.adam,
            &header.adam_steps,
            &mut tensors,
            path,
            device,
        )?;
        restore_adam(
            "gating_adam",
            &mut trainer.gating_adam,
            &header.gating_adam_steps,
            &mut tensors,
            path,
            device,
        )?;
        Ok((trainer, unhex(&header.env_state, path, "env_state")?))
    }

    /// `--resume`: continues from the newest checkpoint in `dir` that loads, restoring the environment's
    /// saved state and episodes. Refused (e.g. cut-off) newer files are returned with their errors so the
    /// caller can report them; an error if none loads.
    pub fn resume(
        dir: &Path,
        cfg: &TrainerConfig,
        device: &Device,
        env: &mut dyn RolloutEnv,
    ) -> Result<Resumed> {
        let mut refused = Vec::new();
        for path in list(dir)? {
            match Trainer::load_checkpoint(&path, cfg, device) {
                Ok((mut trainer, env_state)) => {
                    env.load_state(&env_state)?;
                    trainer.apply_env_seed(env)?;
                    return Ok(Resumed {
                        trainer,
                        path,
                        refused,
                    });
                }
                Err(e) => refused.push(e),
            }
        }
        let why: Vec<String> = refused.iter().map(|e| e.to_string()).collect();
        Err(Error::resume(
            dir.display().to_string(),
            format!(
                "no usable checkpoint to resume from{}",
                if why.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", why.join("; "))
                }
            ),
        ))
    }
}
