//! The tracking policy: observation normalisation, the actor of the chosen architecture with its
//! Gaussian (learnable log sigma, one per expert), the critic and, for the progressive mixture, the
//! gating network. Everything the node needs to act travels in one policy directory:
//! `policy.safetensors` (weights and normaliser) + `policy.yaml` ([`PolicySpec`], the resolved config).
//!
//! Parameter names: `actor.experts.{i}.l{0,1,2}.{weight,bias}`, `actor.experts.{i}.adapters.{layer}.{j}.*`,
//! `actor.log_std.{i}`, `actor.gate.*` (MoE), `actor.composer.*` (PNN), `critic.*`, `gating.*`,
//! `obs_norm.{mean,var,count}` (f64).

pub mod config;
pub mod experts;
pub mod layers;
pub mod normalizer;
pub mod store;

use std::collections::HashMap;
use std::path::Path;

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::VarMap;
use serde::{Deserialize, Serialize};

use crate::error::parse_yaml;
use crate::{Error, Result};
use config::{Arch, MoeConfig, NetworkConfig, PnnConfig, ProgressiveConfig};
use experts::{route_lowest, routed_fraction, Combine, Composer, ExpertStack, Gating, SoftMoe};
use layers::{seeded_builder, Grad, Mlp};
use normalizer::ObsNormalizer;

/// The resolved configuration saved as `policy.yaml` beside the weights: everything about the networks,
/// each setting once (the architecture is `network.arch`; the run's own settings are in run.yaml).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, try_from = "SpecFile")]
pub struct PolicySpec {
    pub obs_dim: usize,
    pub act_dim: usize,
    pub network: NetworkConfig,
    pub moe: MoeConfig,
    pub pnn: PnnConfig,
    pub progressive: ProgressiveConfig,
    /// Expert (column) slots allocated: 1 for the MLP.
    pub expert_slots: usize,
    /// Experts in use (progressive: experts 0..active; PNN: columns trained so far).
    pub experts_in_use: usize,
    /// `Humanoid::hash()` of the body it was trained on.
    pub humanoid_hash: String,
    /// Hash of the observation layout (term order and sizes) the task produced in training.
    pub obs_layout_hash: String,
    /// PNN: the composer acts (and trains) instead of the newest column, once every column is trained.
    #[serde(default)]
    pub composing: bool,
}

impl PolicySpec {
    pub fn arch(&self) -> Arch {
        self.network.arch
    }

    /// The first setting that shapes the networks in which `other` differs from this spec, as (name,
    /// this spec's value, other's): where one differs, weights trained under one do not act the same
    /// under the other. Training settings (sigma's start, stagnation, loss weights) are not compared.
    pub fn network_difference(&self, other: &PolicySpec) -> Option<(String, String, String)> {
        let (a, b) = (self, other);
        let mut fields = vec![
            ("obs_dim", a.obs_dim.to_string(), b.obs_dim.to_string()),
            ("act_dim", a.act_dim.to_string(), b.act_dim.to_string()),
            (
                "network.arch",
                a.arch().name().to_string(),
                b.arch().name().to_string(),
            ),
            (
                "network.hidden",
                format!("{:?}", a.network.hidden),
                format!("{:?}", b.network.hidden),
            ),
            (
                "network.critic_hidden",
                format!("{:?}", a.network.critic_hidden),
                format!("{:?}", b.network.critic_hidden),
            ),
            (
                "network.leaky_slope",
                a.network.leaky_slope.to_string(),
                b.network.leaky_slope.to_string(),
            ),
            (
                "network.obs_clip",
                a.network.obs_clip.to_string(),
                b.network.obs_clip.to_string(),
            ),
            (
                "network.actor_out_scale",
                a.network.actor_out_scale.to_string(),
                b.network.actor_out_scale.to_string(),
            ),
            (
                "expert_slots",
                a.expert_slots.to_string(),
                b.expert_slots.to_string(),
            ),
        ];
        match a.arch() {
            Arch::Moe => fields.push((
                "moe.gate_hidden",
                format!("{:?}", a.moe.gate_hidden),
                format!("{:?}", b.moe.gate_hidden),
            )),
            Arch::Pnn => fields.push((
                "pnn.composer_hidden",
                format!("{:?}", a.pnn.composer_hidden),
                format!("{:?}", b.pnn.composer_hidden),
            )),
            Arch::Progressive => {
                fields.push((
                    "progressive.adapters",
                    a.progressive.adapters.to_string(),
                    b.progressive.adapters.to_string(),
                ));
                fields.push((
                    "progressive.gating_hidden",
                    format!("{:?}", a.progressive.gating_hidden),
                    format!("{:?}", b.progressive.gating_hidden),
                ));
            }
            Arch::Mlp => {}
        }
        fields
            .into_iter()
            .find(|(_, x, y)| x != y)
            .map(|(name, x, y)| (name.to_string(), x, y))
    }
}

/// `policy.yaml` as read: the spec, and the keys files written before 2026-12-17 repeated (a top-level
/// `arch`, which must equal `network.arch`, and `dataset`, which run.yaml's `manifest` holds).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    #[serde(default)]
    arch: Option<Arch>,
    obs_dim: usize,
    act_dim: usize,
    network: NetworkConfig,
    moe: MoeConfig,
    pnn: PnnConfig,
    progressive: ProgressiveConfig,
    expert_slots: usize,
    experts_in_use: usize,
    humanoid_hash: String,
    obs_layout_hash: String,
    #[serde(default)]
    #[allow(dead_code)]
    dataset: Option<String>,
    #[serde(default)]
    composing: bool,
}

impl TryFrom<SpecFile> for PolicySpec {
    type Error = String;
    fn try_from(f: SpecFile) -> std::result::Result<PolicySpec, String> {
        if let Some(arch) = f.arch.filter(|a| *a != f.network.arch) {
            return Err(format!(
                "arch `{}` differs from network.arch `{}`",
                arch.name(),
                f.network.arch.name()
            ));
        }
        Ok(PolicySpec {
            obs_dim: f.obs_dim,
            act_dim: f.act_dim,
            network: f.network,
            moe: f.moe,
            pnn: f.pnn,
            progressive: f.progressive,
            expert_slots: f.expert_slots,
            experts_in_use: f.experts_in_use,
            humanoid_hash: f.humanoid_hash,
            obs_layout_hash: f.obs_layout_hash,
            composing: f.composing,
        })
    }
}

/// The actor network of each architecture.
#[derive(Clone, Debug)]
pub enum Actor {
    Mlp(Mlp),
    Moe(SoftMoe),
    /// PNN columns or progressive experts.
    Stack(ExpertStack),
}

/// The device a network runs on, by name: `cpu`, `cuda` (GPU 0) or `cuda:N`. CUDA needs the `cuda`
/// cargo feature (candle's error says so otherwise).
pub fn device_named(name: &str) -> Result<Device> {
    let bad = || {
        crate::Error::usage(
            "--device",
            format!("`{name}`: expected cpu, cuda or cuda:N"),
        )
    };
    match name {
        "cpu" => Ok(Device::Cpu),
        "cuda" => Ok(Device::new_cuda(0)?),
        other => match other.strip_prefix("cuda:").map(str::parse::<usize>) {
            Some(Ok(n)) => Ok(Device::new_cuda(n)?),
            _ => Err(bad()),
        },
    }
}

/// Which samples the active expert serves this step (progressive mixture; all rows otherwise).
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// 1 where the sample goes through the active expert, 0 where only the earlier ones act.
    pub mask: Vec<f32>,
    /// The routed fraction beta_k.
    pub beta: f64,
    /// Batch mean of the gating network's predicted reward for the active expert (progressive only).
    pub predicted_active: Option<f64>,
}

/// How one row of a deterministic action was routed.
#[derive(Clone, Debug, PartialEq)]
pub struct RowRouting {
    /// The gating network's predicted tracking reward of each expert in use (empty without one).
    pub predicted: Vec<f64>,
    /// The newest expert whose residual the row received (0 for a single network).
    pub expert: usize,
}

pub struct Policy {
    pub spec: PolicySpec,
    device: Device,
    varmap: VarMap,
    pub normalizer: ObsNormalizer,
    norm_tensors: (Tensor, Tensor),
    actor: Actor,
    log_std: Vec<Var>,
    critic: Mlp,
    gating: Option<Gating>,
    composer: Option<Composer>,
}

impl Policy {
    /// Builds a freshly initialised policy; the same `seed` gives the same parameters.
    pub fn new(spec: PolicySpec, seed: u64, device: &Device) -> Result<Policy> {
        let varmap = VarMap::new();
        let vb = seeded_builder(&varmap, seed, device);
        let n = &spec.network;
        let (obs, act, slope) = (spec.obs_dim, spec.act_dim, n.leaky_slope);
        let actor_vb = vb.pp("actor");
        let actor = match spec.arch() {
            Arch::Mlp => Actor::Mlp(Mlp::new(
                obs,
                n.hidden,
                act,
                slope,
                n.actor_out_scale,
                actor_vb.pp("experts").pp(0),
            )?),
            Arch::Moe => Actor::Moe(SoftMoe::new(
                spec.expert_slots,
                obs,
                n.hidden,
                spec.moe.gate_hidden,
                act,
                slope,
                n.actor_out_scale,
                actor_vb.clone(),
            )?),
            Arch::Pnn => Actor::Stack(ExpertStack::new(
                spec.expert_slots,
                obs,
                n.hidden,
                act,
                slope,
                n.actor_out_scale,
                Combine::Last,
                true,
                actor_vb.clone(),
            )?),
            Arch::Progressive => Actor::Stack(ExpertStack::new(
                spec.expert_slots,
                obs,
                n.hidden,
                act,
                slope,
                n.actor_out_scale,
                Combine::Sum,
                spec.progressive.adapters,
                actor_vb.clone(),
            )?),
        };
        let composer = match spec.arch() {
            Arch::Pnn if spec.pnn.composer => Some(Composer::new(
                obs,
                spec.pnn.composer_hidden,
                spec.expert_slots,
                slope,
                actor_vb.pp("composer"),
            )?),
            _ => None,
        };
        // One log sigma per expert (column), and the composer's own after them.
        let sigma_slots = match spec.arch() {
            Arch::Pnn | Arch::Progressive => spec.expert_slots + composer.is_some() as usize,
            Arch::Mlp | Arch::Moe => 1,
        };
        let log_std = (0..sigma_slots)
            .map(|i| {
                layers::var_of(actor_vb.pp("log_std").get_with_hints(
                    act,
                    &i.to_string(),
                    candle_nn::Init::Const(n.init_log_std),
                )?)
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        let critic = Mlp::new(obs, n.critic_hidden, 1, slope, 1.0, vb.pp("critic"))?;
        let gating = match spec.arch() {
            Arch::Progressive => Some(Gating::new(
                obs,
                spec.progressive.gating_hidden,
                spec.expert_slots,
                slope,
                vb.pp("gating"),
            )?),
            _ => None,
        };
        let normalizer = ObsNormalizer::new(obs, n.obs_clip);
        let norm_tensors = normalizer.tensors(device)?;
        Ok(Policy {
            spec,
            device: device.clone(),
            varmap,
            normalizer,
            norm_tensors,
            actor,
            log_std,
            critic,
            gating,
            composer,
        })
    }

    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Index of the expert (column) being trained; 0 for MLP and MoE.
    pub fn active(&self) -> usize {
        self.spec.experts_in_use - 1
    }

    /// Uses the fused LeakyReLU (default) or candle_nn's, for the benchmark's stock configuration.
    pub fn set_fused_activation(&mut self, fused: bool) {
        let mut mlps: Vec<&mut Mlp> = vec![&mut self.critic];
        match &mut self.actor {
            Actor::Mlp(m) => mlps.push(m),
            Actor::Moe(m) => {
                mlps.extend(m.experts.iter_mut());
                mlps.push(&mut m.gate);
            }
            Actor::Stack(s) => mlps.extend(s.experts.iter_mut().map(|e| &mut e.mlp)),
        }
        if let Some(g) = &mut self.gating {
            mlps.push(&mut g.mlp);
        }
        if let Some(c) = &mut self.composer {
            mlps.push(&mut c.mlp);
        }
        for m in mlps {
            m.fused = fused;
        }
    }

    /// Merges raw observations (`rows x obs_dim`) into the running statistics.
    pub fn update_normalizer(&mut self, obs: &[f32]) -> Result<()> {
        self.normalizer.update(obs);
        self.norm_tensors = self.normalizer.tensors(&self.device)?;
        Ok(())
    }

    /// Merges moments combined across the ranks of a data-parallel run (src/ppo/shard.rs).
    pub fn merge_normalizer(&mut self, batch: &normalizer::BatchMoments) -> Result<()> {
        self.normalizer.merge(batch);
        self.norm_tensors = self.normalizer.tensors(&self.device)?;
        Ok(())
    }

    /// Raw observations [N, obs_dim] -> normalised and clipped.
    pub fn normalize(&self, obs: &Tensor) -> Result<Tensor> {
        let (mean, inv_std) = &self.norm_tensors;
        let c = self.normalizer.clip;
        Ok(obs
            .broadcast_sub(mean)?
            .broadcast_mul(inv_std)?
            .clamp(-c, c)?)
    }

    /// The action mean [N, act_dim] for normalised observations. `route` [N, 1] selects the rows the
    /// active progressive expert serves (ignored by other architectures). With `Grad::Track` gradients
    /// reach only what is trained now; frozen experts are constants.
    pub fn mean(&self, obs_n: &Tensor, route: &Tensor, grad: Grad) -> Result<Tensor> {
        let active = self.active();
        Ok(match (&self.actor, self.composing()) {
            (Actor::Stack(s), Some(c)) => c.mean(s, obs_n, grad)?,
            (Actor::Mlp(m), _) => m.forward(obs_n, grad)?,
            (Actor::Moe(m), _) => m.mean(obs_n, grad)?,
            (Actor::Stack(s), None) => s.mean(
                obs_n,
                active,
                route,
                if grad == Grad::Track {
                    active
                } else {
                    usize::MAX
                },
            )?,
        })
    }

    /// The PNN composer, while it is the one acting.
    fn composing(&self) -> Option<&Composer> {
        self.composer.as_ref().filter(|_| self.spec.composing)
    }

    /// The composer's weights over the columns [N, columns] for normalised observations, while it acts.
    pub fn composer_weights(&self, obs_n: &Tensor) -> Result<Option<Tensor>> {
        Ok(match self.composing() {
            Some(c) => Some(c.weights(obs_n, Grad::Frozen)?),
            None => None,
        })
    }

    /// The log sigma in the Gaussian now: the active expert's, or the composer's while it trains.
    fn sigma_slot(&self) -> usize {
        if self.composing().is_some() {
            self.log_std.len() - 1
        } else {
            self.active().min(self.log_std.len() - 1)
        }
    }

    /// The active expert's (or the composer's) log sigma [act_dim]; only it enters the Gaussian.
    pub fn log_std(&self, grad: Grad) -> Tensor {
        let v = &self.log_std[self.sigma_slot()];
        match grad {
            Grad::Track => v.as_tensor().clone(),
            Grad::Frozen => v.as_detached_tensor(),
        }
    }

    /// State values [N] for normalised observations.
    pub fn value(&self, obs_n: &Tensor, grad: Grad) -> Result<Tensor> {
        Ok(self.critic.forward(obs_n, grad)?.squeeze(1)?)
    }

    pub fn gating(&self) -> Option<&Gating> {
        self.gating.as_ref()
    }

    /// Chooses the rows the active expert serves (docs/design.md section 6, progressive sampling).
    pub fn route(&self, obs_n: &Tensor) -> Result<Route> {
        let n = obs_n.dim(0)?;
        match self.gating_predictions(obs_n)? {
            Some(pred) => Ok(self.route_predicted(&pred)),
            None => Ok(Route {
                mask: vec![1.0; n],
                beta: 1.0,
                predicted_active: None,
            }),
        }
    }

    /// The gating network's predicted rewards per row and expert slot, for a progressive policy.
    pub fn gating_predictions(&self, obs_n: &Tensor) -> Result<Option<Vec<Vec<f32>>>> {
        match (&self.gating, self.spec.arch()) {
            (Some(g), Arch::Progressive) => Ok(Some(g.predict(obs_n, Grad::Frozen)?.to_vec2()?)),
            _ => Ok(None),
        }
    }

    /// The routing of a batch from its predicted rewards ([`Policy::gating_predictions`]): the rows of
    /// every rank of a data-parallel run together, so each routes as one process would.
    pub fn route_predicted(&self, pred: &[Vec<f32>]) -> Route {
        let n = pred.len();
        let k = self.active();
        let column_mean =
            |c: usize| pred.iter().map(|r| r[c] as f64).sum::<f64>() / n.max(1) as f64;
        let predicted_active = Some(column_mean(k));
        if k == 0 || !self.spec.progressive.progressive_sampling {
            return Route {
                mask: vec![1.0; n],
                beta: 1.0,
                predicted_active,
            };
        }
        let beta = routed_fraction(
            column_mean(k),
            column_mean(k - 1),
            self.spec.progressive.ratio_rule,
        );
        let prev: Vec<f32> = pred.iter().map(|r| r[k - 1]).collect();
        Route {
            mask: route_lowest(&prev, beta),
            beta,
            predicted_active,
        }
    }

    /// Deterministic action (the mean) for raw observations, `rows x obs_dim`.
    pub fn act(&self, obs: &[f32]) -> Result<Vec<f32>> {
        Ok(self.act_with_routing(obs)?.0)
    }

    /// [`Policy::act`] and, per row, how it was routed: what the node runs and reports in `/duet/status`.
    pub fn act_with_routing(&self, obs: &[f32]) -> Result<(Vec<f32>, Vec<RowRouting>)> {
        let rows = obs.len() / self.spec.obs_dim;
        let x = self.normalize(&Tensor::from_slice(
            obs,
            (rows, self.spec.obs_dim),
            &self.device,
        )?)?;
        let route = self.route(&x)?;
        let k = self.active();
        let predicted: Vec<Vec<f64>> = match (&self.gating, self.spec.arch()) {
            (Some(g), Arch::Progressive) => g
                .predict(&x, Grad::Frozen)?
                .to_vec2::<f32>()?
                .into_iter()
                .map(|r| {
                    r.into_iter()
                        .take(self.spec.experts_in_use)
                        .map(f64::from)
                        .collect()
                })
                .collect(),
            _ => vec![Vec::new(); rows],
        };
        // Under the PNN composer, a row's expert is the column it weights most.
        let heaviest: Option<Vec<usize>> = match self.composer_weights(&x)? {
            Some(w) => Some(
                w.argmax(1)?
                    .to_vec1::<u32>()?
                    .into_iter()
                    .map(|i| i as usize)
                    .collect(),
            ),
            None => None,
        };
        let routing = predicted
            .into_iter()
            .zip(&route.mask)
            .enumerate()
            .map(|(row, (predicted, &m))| {
                let expert = match &heaviest {
                    Some(h) => h[row],
                    None if m > 0.5 || k == 0 => k,
                    None => k - 1,
                };
                RowRouting { predicted, expert }
            })
            .collect();
        let mask = Tensor::from_vec(route.mask, (rows, 1), &self.device)?;
        Ok((
            self.mean(&x, &mask, Grad::Frozen)?
                .flatten_all()?
                .to_vec1()?,
            routing,
        ))
    }

    /// Parameters the PPO step updates now, as two groups clipped separately: the actor's trained part
    /// with the active log sigma, and the critic (so the value loss's scale cannot shrink the policy step).
    pub fn trainable_groups(&self) -> [Vec<(String, Var)>; 2] {
        let k = self.active();
        let mut actor = match (&self.actor, self.composing()) {
            (Actor::Stack(_), Some(c)) => c.mlp.vars(),
            (Actor::Mlp(m), _) => m.vars(),
            (Actor::Moe(m), _) => m.vars(),
            (Actor::Stack(s), None) => s.trained_vars(k),
        };
        actor.push(self.log_std[self.sigma_slot()].clone());
        [self.named(actor), self.named(self.critic.vars())]
    }

    /// The parameter called `name` (see the module doc for the naming scheme).
    pub fn var(&self, name: &str) -> Option<Var> {
        self.varmap
            .data()
            .lock()
            .expect("var map lock")
            .get(name)
            .cloned()
    }

    /// Attaches each variable's name in the var map (names key the optimiser state in checkpoints).
    pub fn named(&self, vars: Vec<Var>) -> Vec<(String, Var)> {
        let data = self.varmap.data().lock().expect("var map lock");
        let names: HashMap<candle_core::TensorId, &String> =
            data.iter().map(|(k, v)| (v.as_tensor().id(), k)).collect();
        vars.into_iter()
            .map(|v| {
                (
                    names
                        .get(&v.as_tensor().id())
                        .map(|s| s.to_string())
                        .unwrap_or_default(),
                    v,
                )
            })
            .collect()
    }

    /// Parameters of the gating network (its own optimiser and loss).
    pub fn gating_vars(&self) -> Vec<(String, Var)> {
        self.named(
            self.gating
                .as_ref()
                .map(|g| g.mlp.vars())
                .unwrap_or_default(),
        )
    }

    /// The adapter-usage loss of the active expert, if the architecture and config use it.
    pub fn adapter_loss(&self) -> Result<Option<Tensor>> {
        match (&self.actor, self.spec.arch()) {
            (Actor::Stack(s), Arch::Progressive)
                if self.spec.progressive.adapter_loss_weight > 0.0 =>
            {
                Ok(s.adapter_loss(self.active())?)
            }
            _ => Ok(None),
        }
    }

    /// Starts training the next expert (progressive: copy-and-zero activation, so the action is
    /// unchanged; PNN: the next column, freshly initialised). The new log sigma starts from the
    /// previous one. Returns false when all slots are in use or the architecture has no experts to add.
    pub fn activate_next_expert(&mut self) -> Result<bool> {
        let k = self.spec.experts_in_use;
        let Actor::Stack(stack) = &self.actor else {
            return Ok(false);
        };
        if k >= self.spec.expert_slots {
            return Ok(false);
        }
        if self.spec.arch() == Arch::Progressive {
            stack.activate_progressive(k)?;
        }
        self.log_std[k].set(&self.log_std[k - 1].as_tensor().copy()?)?;
        self.spec.experts_in_use = k + 1;
        Ok(true)
    }

    /// PNN: the last column is trained; the composer takes over (acting and training, every column
    /// frozen), its log sigma starting from the last column's. Returns false without a composer, or
    /// before every column is in use.
    pub fn start_composer(&mut self) -> Result<bool> {
        if self.composer.is_none()
            || self.spec.composing
            || self.spec.experts_in_use < self.spec.expert_slots
        {
            return Ok(false);
        }
        let last = self.log_std.len() - 1;
        self.log_std[last].set(&self.log_std[last - 1].as_tensor().copy()?)?;
        self.spec.composing = true;
        Ok(true)
    }

    /// Acts with the first `k` experts (columns) only: as the policy was when expert `k + 1` was
    /// activated, since earlier experts are frozen from then on (the normaliser and gating network
    /// have trained since). The expert-contribution table evaluates each `k` this way.
    pub fn limit_experts(&mut self, k: usize) -> Result<()> {
        if !matches!(self.actor, Actor::Stack(_)) {
            return Err(Error::usage(
                "--experts",
                format!(
                    "a {} policy has no experts to leave out",
                    self.spec.arch().name()
                ),
            ));
        }
        if k == 0 || k > self.spec.experts_in_use {
            return Err(Error::usage(
                format!("--experts {k}"),
                format!(
                    "the policy has {} expert(s) in use",
                    self.spec.experts_in_use
                ),
            ));
        }
        self.spec.experts_in_use = k;
        // As the policy was before the next stage began: for the PNN, before its composer took over
        // (with every column kept, the last column alone acts).
        self.spec.composing = false;
        Ok(())
    }

    /// Every tensor of the policy by name, sorted (the parameters, then the normaliser in f64).
    pub fn named_tensors(&self) -> Result<Vec<(String, Tensor)>> {
        let mut out: Vec<(String, Tensor)> = self
            .varmap
            .data()
            .lock()
            .expect("var map lock")
            .iter()
            .map(|(k, v)| (k.clone(), v.as_tensor().copy()))
            .map(|(k, t)| t.map(|t| (k, t)))
            .collect::<candle_core::Result<_>>()?;
        let d = self.normalizer.dim();
        out.push((
            "obs_norm.mean".into(),
            Tensor::from_slice(&self.normalizer.mean, d, &Device::Cpu)?,
        ));
        out.push((
            "obs_norm.var".into(),
            Tensor::from_slice(&self.normalizer.var, d, &Device::Cpu)?,
        ));
        out.push((
            "obs_norm.count".into(),
            Tensor::from_slice(&[self.normalizer.count], 1, &Device::Cpu)?,
        ));
        out.sort_by(|a, b| a.0.cmp(&b.0));
        Ok(out)
    }

    /// Sets every tensor from `tensors` (as written by [`Policy::named_tensors`]); `file` names the
    /// source in errors. Missing or mis-shaped tensors are refused.
    pub fn load_tensors(
        &mut self,
        tensors: &mut HashMap<String, Tensor>,
        file: &Path,
    ) -> Result<()> {
        let bad = |name: &str, msg: String| Error::Invalid {
            file: file.display().to_string(),
            field: name.to_string(),
            msg,
        };
        {
            let data = self.varmap.data().lock().expect("var map lock");
            for (name, var) in data.iter() {
                let t = store::take(tensors, name, file)?;
                if t.shape() != var.shape() || t.dtype() != DType::F32 {
                    return Err(bad(
                        name,
                        format!(
                            "shape {:?} {:?}, expected {:?} f32",
                            t.shape(),
                            t.dtype(),
                            var.shape()
                        ),
                    ));
                }
                var.set(&t.to_device(&self.device)?)?;
            }
        }
        let d = self.normalizer.dim();
        let mut vec64 = |name: &str, len: usize| -> Result<Vec<f64>> {
            let t = store::take(tensors, name, file)?;
            let v: Vec<f64> = t.to_dtype(DType::F64)?.flatten_all()?.to_vec1()?;
            if v.len() != len {
                return Err(bad(name, format!("{} values, expected {len}", v.len())));
            }
            Ok(v)
        };
        self.normalizer.mean = vec64("obs_norm.mean", d)?;
        self.normalizer.var = vec64("obs_norm.var", d)?;
        self.normalizer.count = vec64("obs_norm.count", 1)?[0];
        self.norm_tensors = self.normalizer.tensors(&self.device)?;
        Ok(())
    }

    /// Writes `dir/policy.safetensors` and `dir/policy.yaml` (each atomically).
    pub fn save_dir(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let meta = HashMap::from([("format".to_string(), "duet-policy-1".to_string())]);
        store::write_atomic(
            &dir.join("policy.safetensors"),
            &self.named_tensors()?,
            meta,
        )?;
        let yaml = serde_yaml::to_string(&self.spec)?;
        store::write_bytes_atomic(&dir.join("policy.yaml"), yaml.as_bytes())
    }

    /// Loads a policy directory and checks it fits: the humanoid and the observation layout the caller
    /// runs must be the ones it was trained with, else an error says which differs.
    pub fn load_dir(
        dir: &Path,
        humanoid_hash: &str,
        obs_layout_hash: &str,
        device: &Device,
    ) -> Result<Policy> {
        let yaml_path = dir.join("policy.yaml");
        let text = std::fs::read_to_string(&yaml_path).map_err(|e| Error::io(&yaml_path, e))?;
        let spec: PolicySpec = parse_yaml(&text, &yaml_path.display().to_string())?;
        let mismatch = |field: &str, have: &str, want: &str, what: &str| Error::Invalid {
            file: yaml_path.display().to_string(),
            field: field.to_string(),
            msg: format!("policy was trained for {what} {have}, this run uses {want}"),
        };
        if spec.humanoid_hash != humanoid_hash {
            return Err(mismatch(
                "humanoid_hash",
                &spec.humanoid_hash,
                humanoid_hash,
                "humanoid",
            ));
        }
        if spec.obs_layout_hash != obs_layout_hash {
            return Err(mismatch(
                "obs_layout_hash",
                &spec.obs_layout_hash,
                obs_layout_hash,
                "observation layout",
            ));
        }
        if spec.composing
            && !(spec.arch() == Arch::Pnn
                && spec.pnn.composer
                && spec.experts_in_use == spec.expert_slots)
        {
            return Err(Error::Invalid {
                file: yaml_path.display().to_string(),
                field: "composing".into(),
                msg: "only a PNN with pnn.composer and every column in use has a composer acting"
                    .into(),
            });
        }
        if spec.experts_in_use == 0 || spec.experts_in_use > spec.expert_slots {
            return Err(Error::Invalid {
                file: yaml_path.display().to_string(),
                field: "experts_in_use".into(),
                msg: format!(
                    "must be in 1..={}, got {}",
                    spec.expert_slots, spec.experts_in_use
                ),
            });
        }
        let mut policy = Policy::new(spec, 0, device)?;
        let weights = dir.join("policy.safetensors");
        let (mut tensors, _) = store::read(&weights, &Device::Cpu)?;
        policy.load_tensors(&mut tensors, &weights)?;
        Ok(policy)
    }
}
