//! `duet-train compare`: the paper's experiments (section 4) at one equal sample budget, from a plan
//! file (`params/compare.yaml`), into a directory holding every run, every evaluation and the results
//! page with the paper's numbers beside ours.
//!
//! The work is resumable and incremental: each run trains in `OUT/runs/NAME/` and is skipped once
//! `done.json` is there (a stopped run resumes from its checkpoint); each evaluation is cached as
//! `OUT/evals/KEY.json`. The tables are rebuilt from what exists after every run, so a partial
//! comparison shows what it has and names what is missing. A run whose resolved configuration no
//! longer matches the plan is refused by name rather than mixed into the tables.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::evaluate::{evaluate_policy, EvalRequest};
use super::run_csv::RunCsv;
use super::train::{train, TrainRequest};
use super::Progress;
use crate::policy::config::Arch;
use crate::task::config::Sampling;
use crate::train_config::TrainConfig;
use crate::{Error, Result};

mod report;

/// One invocation of the comparison.
#[derive(Clone, Debug)]
pub struct CompareRequest {
    /// The plan: data, budget, studies.
    pub plan: PathBuf,
    /// Directory of the comparison (runs/, evals/, results.md, results.json, rewards.png).
    pub out: PathBuf,
    /// Only these studies (default: the plan's).
    pub studies: Option<Vec<Study>>,
    /// Rebuild the tables from the runs and evaluations already there; train and evaluate nothing.
    pub tables_only: bool,
    /// Train and evaluate only the runs of these of the plan's seeds (default: all), so that each
    /// seed can run in its own process; the page covers every seed either way.
    pub seeds: Option<Vec<u64>>,
}

/// One of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Study {
    /// Table 1: success and MPJPE on the train and test sets per architecture.
    Tracking,
    /// Table 4: the progressive policy with its first k experts, and each expert's training time.
    Experts,
    /// Table 3: tracking under thrown objects and observation noise.
    Robustness,
    /// Table 5: without progressive sampling, without adapters, without the adapter loss.
    Ablation,
    /// Table 6: the four motion-sampling strategies.
    Sampling,
}

impl std::str::FromStr for Study {
    type Err = Error;
    fn from_str(s: &str) -> Result<Study> {
        serde_yaml::from_str(s).map_err(|_| Error::usage("--studies", format!("unknown study `{s}`, expected tracking | experts | robustness | ablation | sampling")))
    }
}

/// `params/compare.yaml`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Training configuration every run starts from.
    pub config: PathBuf,
    /// Data-set manifest.
    pub data: PathBuf,
    /// Training clips (absent: the manifest's train split).
    #[serde(default)]
    pub train_clips: Option<Vec<String>>,
    /// Test clips (absent: the manifest's test split).
    #[serde(default)]
    pub test_clips: Option<Vec<String>>,
    /// Every run's budget in samples (character-steps).
    pub samples: u64,
    /// Train every run once per seed (`NAME-seedN`; the tables give the mean and each seed's figure).
    /// Absent or empty: once, with the config's seed, under the run's plain name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<u64>,
    pub studies: Vec<Study>,
    #[serde(default)]
    pub robustness: RobustnessPlan,
}

/// How the robustness table is made.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobustnessPlan {
    /// Retrain every architecture with the perturbations, as the paper does; false evaluates the
    /// tracking study's policies under them instead (no extra training).
    pub retrain: bool,
    /// Thrown-object masses, kg: one training run throws all of them, each is evaluated on its own.
    pub throw_masses: Vec<f64>,
    /// Observation-noise scales evaluated.
    pub obs_noise: Vec<f64>,
    /// The noise scale the noise runs train with.
    pub train_obs_noise: f64,
}

impl Default for RobustnessPlan {
    fn default() -> RobustnessPlan {
        RobustnessPlan {
            retrain: true,
            throw_masses: vec![3.0, 7.0, 15.0],
            obs_noise: vec![0.1, 0.3, 0.7],
            train_obs_noise: 0.3,
        }
    }
}

impl Plan {
    pub fn from_file(path: &Path) -> Result<Plan> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let plan: Plan = serde_yaml::from_str(&text).map_err(|e| Error::Parse {
            file: file.clone(),
            msg: format!("not a comparison plan: {e}"),
        })?;
        let invalid = |field: &str, msg: &str| Error::Invalid {
            file: file.clone(),
            field: field.into(),
            msg: msg.into(),
        };
        if plan.samples == 0 {
            return Err(invalid("samples", "must be positive"));
        }
        if plan.studies.is_empty() {
            return Err(invalid("studies", "is empty"));
        }
        if plan
            .seeds
            .iter()
            .enumerate()
            .any(|(i, s)| plan.seeds[..i].contains(s))
        {
            return Err(invalid("seeds", "names a seed twice"));
        }
        let r = &plan.robustness;
        if r.throw_masses
            .iter()
            .chain(&r.obs_noise)
            .chain([&r.train_obs_noise])
            .any(|v| !(*v > 0.0 && v.is_finite()))
        {
            return Err(invalid(
                "robustness",
                "masses and noise scales must be positive numbers",
            ));
        }
        Ok(plan)
    }

    /// The seeds runs are trained with: `None` is the config's own seed under the plain run name.
    pub fn seed_list(&self) -> Vec<Option<u64>> {
        if self.seeds.is_empty() {
            vec![None]
        } else {
            self.seeds.iter().map(|s| Some(*s)).collect()
        }
    }
}

/// The directory name of run `name` trained with `seed` (the plain name without a plan seed).
pub fn seeded_name(name: &str, seed: Option<u64>) -> String {
    seed.map_or(name.to_string(), |s| format!("{name}-seed{s}"))
}

/// One training run of the comparison.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub name: String,
    pub cfg: TrainConfig,
}

const ARCHS: [Arch; 4] = [Arch::Mlp, Arch::Moe, Arch::Pnn, Arch::Progressive];

/// The order runs train in: the method first, then the baselines (a comparison stopped early still
/// has the pair that matters most).
const TRAINING_ORDER: [Arch; 4] = [Arch::Progressive, Arch::Mlp, Arch::Pnn, Arch::Moe];

fn arch_label(a: Arch) -> &'static str {
    match a {
        Arch::Mlp => "MLP",
        Arch::Moe => "MoE",
        Arch::Pnn => "PNN",
        Arch::Progressive => "Ours (progressive)",
    }
}

/// The runs the studies need, in order, each once per seed of the plan: all runs of the first seed
/// before any of the second (a comparison stopped early has one whole seed).
pub fn runs_of(plan: &Plan, base: &TrainConfig, studies: &[Study]) -> Vec<RunSpec> {
    let runs = unseeded_runs(plan, base, studies);
    plan.seed_list()
        .into_iter()
        .flat_map(|seed| {
            runs.iter().map(move |r| {
                let mut cfg = r.cfg.clone();
                if let Some(s) = seed {
                    cfg.seed = s;
                }
                RunSpec {
                    name: seeded_name(&r.name, seed),
                    cfg,
                }
            })
        })
        .collect()
}

/// The runs the studies need, by plain name, in order, each once.
fn unseeded_runs(plan: &Plan, base: &TrainConfig, studies: &[Study]) -> Vec<RunSpec> {
    let with = |f: &dyn Fn(&mut TrainConfig)| {
        let mut c = base.clone();
        c.ppo.total_samples = plan.samples;
        f(&mut c);
        c
    };
    let arch = |a: Arch| with(&|c: &mut TrainConfig| c.network.arch = a);
    let mut runs: Vec<RunSpec> = Vec::new();
    let mut add = |name: String, cfg: TrainConfig| {
        if !runs.iter().any(|r| r.name == name) {
            runs.push(RunSpec { name, cfg });
        }
    };
    for s in studies {
        match s {
            Study::Tracking => TRAINING_ORDER
                .iter()
                .for_each(|a| add(a.name().into(), arch(*a))),
            Study::Experts => add("progressive".into(), arch(Arch::Progressive)),
            Study::Robustness => {
                for a in TRAINING_ORDER {
                    if plan.robustness.retrain {
                        let masses = plan.robustness.throw_masses.clone();
                        add(
                            format!("{}-throws", a.name()),
                            with(&|c: &mut TrainConfig| {
                                c.network.arch = a;
                                c.task.throw_masses = masses.clone();
                            }),
                        );
                        let noise = plan.robustness.train_obs_noise;
                        add(
                            format!("{}-noise", a.name()),
                            with(&|c: &mut TrainConfig| {
                                c.network.arch = a;
                                c.task.obs_noise = noise;
                            }),
                        );
                    } else {
                        add(a.name().into(), arch(a));
                    }
                }
            }
            Study::Ablation => {
                add("progressive".into(), arch(Arch::Progressive));
                for (name, f) in ablations() {
                    add(
                        format!("progressive-{name}"),
                        with(&|c: &mut TrainConfig| {
                            c.network.arch = Arch::Progressive;
                            f(c);
                        }),
                    );
                }
            }
            Study::Sampling => {
                for (name, sampling) in SAMPLINGS {
                    add(
                        sampling_run(name, sampling, base),
                        with(&|c: &mut TrainConfig| {
                            c.network.arch = Arch::Progressive;
                            c.task.sampling = sampling;
                        }),
                    );
                }
            }
        }
    }
    runs
}

type Ablation = (&'static str, fn(&mut TrainConfig));

/// The paper's Table 5 rows after the full setup.
fn ablations() -> [Ablation; 3] {
    [
        ("no-pss", |c| c.progressive.progressive_sampling = false),
        ("no-adapters", |c| c.progressive.adapters = false),
        ("no-adapter-loss", |c| {
            c.progressive.adapter_loss_weight = 0.0
        }),
    ]
}

/// The run of a sampling strategy: the base config's own strategy is the `progressive` run itself.
fn sampling_run(name: &str, sampling: Sampling, base: &TrainConfig) -> String {
    if sampling == base.task.sampling {
        "progressive".into()
    } else {
        format!("progressive-{name}")
    }
}

const SAMPLINGS: [(&str, Sampling); 4] = [
    ("uniform", Sampling::Uniform),
    ("duration", Sampling::Duration),
    ("success-rate", Sampling::SuccessRate),
    ("tracking-reward", Sampling::Softmax),
];

/// An evaluation of a run's policy, cached under its key.
struct EvalJob {
    key: String,
    run: String,
    req: EvalRequest,
}

/// What `done.json` records of a finished run.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunDone {
    samples: u64,
    updates: u64,
}

/// Figures read back from a run's metrics.csv.
#[derive(Clone, Debug, Default, Serialize)]
struct RunFigures {
    samples: u64,
    updates: u64,
    /// Rollout plus update time over the run (resumes included), s.
    training_s: f64,
    /// Training time while each expert (column) was the newest, s.
    expert_training_s: Vec<f64>,
    /// Training success rate and episode length over the last tenth of the updates.
    late_success: f64,
    late_episode_s: f64,
    #[serde(skip)]
    curve: Vec<(f64, f64)>,
    #[serde(skip)]
    activations: Vec<f64>,
}

fn read_figures(csv: &Path) -> Result<RunFigures> {
    let table = RunCsv::read(csv)?;
    let (samples_c, track_c, success_c, experts_c, activated_c, rollout_c, update_c) = (
        table.column("samples")?,
        table.column("mean_track_reward")?,
        table.column("success")?,
        table.column("experts_in_use")?,
        table.column("activated")?,
        table.column("rollout_s")?,
        table.column("update_s")?,
    );
    let episode_c = table.optional_column("episode_s");
    let rows = table.rows();
    let mut f = RunFigures {
        updates: rows.len() as u64,
        ..RunFigures::default()
    };
    for r in rows {
        let dt = r[rollout_c] + r[update_c];
        f.training_s += dt;
        let k = (r[experts_c] as usize).max(1);
        if f.expert_training_s.len() < k {
            f.expert_training_s.resize(k, 0.0);
        }
        f.expert_training_s[k - 1] += dt;
        f.samples = r[samples_c] as u64;
        f.curve.push((r[samples_c], r[track_c]));
        if r[activated_c] == 1.0 {
            f.activations.push(r[samples_c]);
        }
    }
    let late = &rows[rows.len() - (rows.len() / 10).max(1).min(rows.len())..];
    let mean = |c: usize| {
        let v: Vec<f64> = late
            .iter()
            .map(|r| r[c])
            .filter(|v| v.is_finite())
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    f.late_success = mean(success_c);
    f.late_episode_s = episode_c.map_or(f64::NAN, mean);
    Ok(f)
}

/// Everything a comparison directory holds, as the tables read it.
struct Results {
    plan: Plan,
    /// The base config's sampling strategy (its run is `progressive` itself).
    base_sampling: Sampling,
    runs: BTreeMap<String, RunFigures>,
    evals: BTreeMap<String, serde_json::Value>,
    /// Runs the plan asks for that have not finished.
    missing_runs: Vec<String>,
}

impl Results {
    /// Evaluation `RUN--WHAT` of a run (by its plain name), one entry per seed of the plan.
    fn evals(&self, run: &str, what: &str) -> Vec<Option<&serde_json::Value>> {
        self.plan
            .seed_list()
            .into_iter()
            .map(|s| self.evals.get(&format!("{}--{what}", seeded_name(run, s))))
            .collect()
    }

    /// A run's figures (by its plain name), one entry per seed of the plan.
    fn figures(&self, run: &str) -> Vec<Option<&RunFigures>> {
        self.plan
            .seed_list()
            .into_iter()
            .map(|s| self.runs.get(&seeded_name(run, s)))
            .collect()
    }
}

/// The evaluations the studies need, for every seed of the plan.
fn eval_jobs(
    plan: &Plan,
    base: &TrainConfig,
    studies: &[Study],
    out: &Path,
    runs: &BTreeMap<String, RunFigures>,
) -> Vec<EvalJob> {
    let mut jobs: Vec<EvalJob> = Vec::new();
    for seed in plan.seed_list() {
        for job in seed_eval_jobs(plan, base, studies, out, runs, seed) {
            if !jobs.iter().any(|j| j.key == job.key) {
                jobs.push(job);
            }
        }
    }
    jobs
}

/// The evaluations of one seed's runs, keyed `RUN--WHAT` by the seeded run name.
fn seed_eval_jobs(
    plan: &Plan,
    base: &TrainConfig,
    studies: &[Study],
    out: &Path,
    runs: &BTreeMap<String, RunFigures>,
    seed: Option<u64>,
) -> Vec<EvalJob> {
    let name = |run: &str| seeded_name(run, seed);
    let policy = |run: &str| out.join("runs").join(name(run)).join("policy");
    let mut jobs: Vec<EvalJob> = Vec::new();
    let mut add = |run: &str, what: String, req: EvalRequest| {
        jobs.push(EvalJob {
            key: format!("{}--{what}", name(run)),
            run: name(run),
            req,
        })
    };
    let train = |run: &str| EvalRequest::of(&policy(run));
    let test = |run: &str| {
        let mut a = EvalRequest::of(&policy(run));
        a.split = Some("test".into());
        a.clips = plan.test_clips.clone();
        a
    };
    let train_and_test = |add: &mut dyn FnMut(&str, String, EvalRequest), run: &str| {
        add(run, "train".into(), train(run));
        add(run, "test".into(), test(run));
    };
    for s in studies {
        match s {
            Study::Tracking => ARCHS
                .iter()
                .for_each(|a| train_and_test(&mut add, a.name())),
            Study::Experts => {
                let experts = runs
                    .get(&name("progressive"))
                    .map_or(0, |f| f.expert_training_s.len());
                for k in 1..=experts {
                    let mut a = test("progressive");
                    a.experts = Some(k);
                    add("progressive", format!("test--experts{k}"), a);
                }
            }
            Study::Robustness => {
                let r = &plan.robustness;
                for a in ARCHS {
                    let (throws, noise) = if r.retrain {
                        (
                            format!("{}-throws", a.name()),
                            format!("{}-noise", a.name()),
                        )
                    } else {
                        (a.name().to_string(), a.name().to_string())
                    };
                    for m in &r.throw_masses {
                        let mut e = train(&throws);
                        e.throw_masses = vec![*m];
                        add(&throws, format!("train--throw{m}kg"), e);
                    }
                    for n in &r.obs_noise {
                        let mut e = train(&noise);
                        e.obs_noise = *n;
                        add(&noise, format!("train--noise{n}"), e);
                    }
                }
            }
            Study::Ablation => {
                train_and_test(&mut add, "progressive");
                for (name, _) in ablations() {
                    train_and_test(&mut add, &format!("progressive-{name}"));
                }
            }
            Study::Sampling => {
                for (name, sampling) in SAMPLINGS {
                    let run = sampling_run(name, sampling, base);
                    add(&run, "train".into(), train(&run));
                }
            }
        }
    }
    jobs
}

/// Trains the runs the request's studies need that are not finished (until `stop` is set), evaluates
/// them, and rebuilds the results page from everything the directory holds; returns the page's path.
/// With `tables_only` it trains and evaluates nothing.
pub fn compare(
    req: &CompareRequest,
    stop: &Arc<AtomicBool>,
    progress: &mut dyn Progress,
) -> Result<PathBuf> {
    let plan = Plan::from_file(&req.plan)?;
    let studies: Vec<Study> = req.studies.clone().unwrap_or_else(|| plan.studies.clone());
    let base = TrainConfig::from_file(&plan.config)?;
    let mut runs_plan = plan.clone();
    if let Some(only) = &req.seeds {
        if let Some(s) = only.iter().find(|s| !plan.seeds.contains(s)) {
            return Err(Error::usage(
                "--seeds",
                format!(
                    "seed {s} is not one of the plan's seeds {:?} ({})",
                    plan.seeds,
                    req.plan.display()
                ),
            ));
        }
        runs_plan.seeds = only.clone();
    }
    let runs = runs_of(&runs_plan, &base, &studies);
    // The page covers the whole plan (and any study named beyond it), whichever studies this
    // invocation trains: a run of one study must not drop the tables of another.
    let mut page_studies = plan.studies.clone();
    page_studies.extend(studies.iter().copied());
    page_studies.sort();
    page_studies.dedup();
    let page_runs = runs_of(&plan, &base, &page_studies);
    let evals_dir = req.out.join("evals");
    std::fs::create_dir_all(&evals_dir).map_err(|e| Error::io(&evals_dir, e))?;
    let plan_copy = req.out.join("plan.yaml");
    write_whole(&plan_copy, serde_yaml::to_string(&plan)?.as_bytes())?;
    let mut stopped = false;
    for run in &runs {
        let dir = req.out.join("runs").join(&run.name);
        check_run_config(&dir, run)?;
        if req.tables_only || dir.join("done.json").exists() {
            continue;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let config_path = dir.join("config.yaml");
        std::fs::write(&config_path, serde_yaml::to_string(&run.cfg)?)
            .map_err(|e| Error::io(&config_path, e))?;
        let resume = crate::ppo::checkpoint::list(&dir.join("checkpoints"))
            .map(|l| !l.is_empty())
            .unwrap_or(false);
        progress.note(&format!(
            "compare: run `{}` ({}){}",
            run.name,
            run.cfg.network.arch.name(),
            if resume { ", resuming" } else { "" }
        ));
        let t = TrainRequest {
            config: config_path.clone(),
            data: plan.data.clone(),
            split: "train".into(),
            clips: plan.train_clips.clone(),
            out: dir.clone(),
            resume,
            init_policy: None,
            samples: None,
            arch: None,
            worlds: None,
            sim: None,
            device: "cpu".into(),
        };
        let outcome = train(&t, stop, Arc::new(crate::collective::Single), progress)?;
        if outcome.stopped {
            progress.note(&format!(
                "compare: stopped during `{}`; run the same command again to resume",
                run.name
            ));
            stopped = true;
            break;
        }
        let done = RunDone {
            samples: outcome.samples,
            updates: outcome.updates,
        };
        let done_path = dir.join("done.json");
        std::fs::write(&done_path, serde_json::to_string_pretty(&done)?)
            .map_err(|e| Error::io(&done_path, e))?;
        // Evaluated at once: the evaluations are committed, the weights are not, so a comparison
        // carried to another machine keeps every figure of the runs it finished.
        run_pending_evals(
            &req.out,
            &runs_plan,
            &base,
            &studies,
            &runs,
            Some(&run.name),
            progress,
        )?;
        write_tables(&req.out, &req.plan, &plan, &base, &page_studies, &page_runs)?;
    }
    if !stopped && !req.tables_only {
        run_pending_evals(&req.out, &runs_plan, &base, &studies, &runs, None, progress)?;
    }
    write_tables(&req.out, &req.plan, &plan, &base, &page_studies, &page_runs)
}

/// A run directory trained with another configuration than the plan now gives is refused by name.
/// Compared as configurations, not text, and only in what the run's architecture reads: a field added
/// to the config since (with its default), or another architecture's section, leaves a finished run valid.
pub fn check_run_config(dir: &Path, run: &RunSpec) -> Result<()> {
    let config_path = dir.join("config.yaml");
    let Ok(existing) = std::fs::read_to_string(&config_path) else {
        return Ok(());
    };
    let same = TrainConfig::from_yaml_str(&existing, &config_path.display().to_string())
        .ok()
        .map(|c| c.effective());
    if same != Some(run.cfg.effective()) {
        return Err(Error::resume(config_path.display().to_string(), format!("run `{}` was trained with another configuration than the plan now gives; move it away to retrain", run.name)));
    }
    Ok(())
}

/// Runs the evaluations of finished runs (of `only` if given) that are not cached yet.
fn run_pending_evals(
    out: &Path,
    plan: &Plan,
    base: &TrainConfig,
    studies: &[Study],
    runs: &[RunSpec],
    only: Option<&str>,
    progress: &mut dyn Progress,
) -> Result<()> {
    let figures = finished_runs(out, runs)?;
    for job in eval_jobs(plan, base, studies, out, &figures) {
        let path = out.join("evals").join(format!("{}.json", job.key));
        if path.exists() || !figures.contains_key(&job.run) || only.is_some_and(|r| r != job.run) {
            continue;
        }
        if !job.req.policy.join("policy.safetensors").exists() {
            return Err(Error::resume(
                job.req.policy.display().to_string(),
                format!("run `{}` is finished but its weights are not here and evaluation `{}` was never cached; move {} away to retrain it", job.run, job.key, out.join("runs").join(&job.run).display()),
            ));
        }
        progress.note(&format!("compare: eval {}", job.key));
        let (_, summary) = evaluate_policy(&job.req)?;
        std::fs::write(&path, serde_json::to_string_pretty(&summary)?)
            .map_err(|e| Error::io(&path, e))?;
    }
    Ok(())
}

fn finished_runs(out: &Path, runs: &[RunSpec]) -> Result<BTreeMap<String, RunFigures>> {
    let mut figures = BTreeMap::new();
    for r in runs {
        let dir = out.join("runs").join(&r.name);
        if dir.join("done.json").exists() {
            figures.insert(r.name.clone(), read_figures(&dir.join("metrics.csv"))?);
        }
    }
    Ok(figures)
}

/// Rebuilds results.md, results.json and rewards.png from what the directory holds; returns the page.
fn write_tables(
    out: &Path,
    plan_path: &Path,
    plan: &Plan,
    base: &TrainConfig,
    studies: &[Study],
    runs: &[RunSpec],
) -> Result<PathBuf> {
    let figures = finished_runs(out, runs)?;
    let mut evals = BTreeMap::new();
    let evals_dir = out.join("evals");
    for entry in std::fs::read_dir(&evals_dir).map_err(|e| Error::io(&evals_dir, e))? {
        let path = entry.map_err(|e| Error::io(&evals_dir, e))?.path();
        if let (Some(stem), Some("json")) = (
            path.file_stem().and_then(|s| s.to_str()),
            path.extension().and_then(|s| s.to_str()),
        ) {
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let summary = serde_json::from_str(&text).map_err(|e| Error::Parse {
                file: path.display().to_string(),
                msg: format!("not an eval summary: {e}"),
            })?;
            evals.insert(stem.to_string(), summary);
        }
    }
    let missing_runs = runs
        .iter()
        .filter(|r| !figures.contains_key(&r.name))
        .map(|r| r.name.clone())
        .collect();
    let results = Results {
        plan: plan.clone(),
        base_sampling: base.task.sampling,
        runs: figures,
        evals,
        missing_runs,
    };
    let page = out.join("results.md");
    write_whole(
        &page,
        report::results_page(&results, studies, plan_path, out)?.as_bytes(),
    )?;
    let json = serde_json::json!({ "plan": plan, "runs": results.runs, "evals": results.evals, "missing_runs": results.missing_runs });
    write_whole(
        &out.join("results.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    Ok(page)
}

/// Writes a file by renaming a finished temporary one over it: a comparison run as one process per
/// seed rewrites the same pages, and a reader never sees half of one.
fn write_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}
