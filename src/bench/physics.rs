//! `duet-train bench physics`: the same two-character scenes in our rapier world and in MuJoCo (the
//! exported MJCF, `mujoco` from PyPI in the repo's venv), one after the other, scored by the same
//! functions (`sim::scenes`). Last line of output: one JSON object.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use nalgebra::{UnitQuaternion, Vector3};
use serde_json::json;

use crate::export::mjcf::{self, MjcfOptions};
use crate::humanoid::{dof_names, Humanoid};
use crate::sim::scenes::{self, ScenePlan, Trajectory};
use crate::sim::SimConfig;

/// Options of one bench run.
#[derive(Clone, Debug)]
pub struct PhysicsBench {
    /// Timing repetitions per engine (the median wall time is used).
    pub repeat: usize,
    /// MuJoCo timestep, s. 1/240 s: with armature 0.02 MuJoCo diverges on this body at 1/60 and 1/120 s
    /// (docs/physics.md); 1/240 s is the cheapest stable rate, and the same substep length as ours.
    pub mujoco_timestep: f64,
    /// MuJoCo hinge armature, kg m^2.
    pub mujoco_armature: f64,
    /// Seconds of the stand and push scenes; holds of the pinned scene.
    pub seconds: f64,
    /// Where models, plans and trajectories are written.
    pub work_dir: PathBuf,
}

impl Default for PhysicsBench {
    fn default() -> Self {
        PhysicsBench {
            repeat: 3,
            mujoco_timestep: 1.0 / 240.0,
            mujoco_armature: 0.02,
            seconds: 10.0,
            work_dir: std::env::temp_dir().join("duet-bench-physics"),
        }
    }
}

/// Scores of one engine on the scene set.
#[derive(Clone, Debug, Default)]
pub struct EngineScores {
    pub control_steps_per_s: f64,
    pub pd_err_rad: f64,
    pub pd_err_max_rad: f64,
    pub pd_rot_err_rad: f64,
    pub stand_up: bool,
    pub push_up: bool,
    pub swing_period_s: f64,
    pub swing_decay: f64,
    pub fall_time_s: f64,
    pub nonfinite: usize,
}

pub struct Plans {
    pub pinned: ScenePlan,
    pub stand: ScenePlan,
    pub push: ScenePlan,
    pub swing: ScenePlan,
    pub fall: ScenePlan,
}

impl Plans {
    pub fn new(h: &Humanoid, seconds: f64) -> Plans {
        Plans {
            pinned: scenes::pinned(h, seconds as usize, 7),
            stand: scenes::stand(h, seconds),
            push: scenes::push(h, seconds),
            swing: scenes::swing(h),
            fall: scenes::fall(h),
        }
    }

    /// In order: pinned, stand, push (timed), swing, fall.
    pub fn all(&self) -> [&ScenePlan; 5] {
        [
            &self.pinned,
            &self.stand,
            &self.push,
            &self.swing,
            &self.fall,
        ]
    }
}

/// Score one engine's trajectories (in `Plans::all` order); `walls` are the timed scenes' wall times.
pub fn score(h: &Humanoid, plans: &Plans, trajs: &[Trajectory]) -> EngineScores {
    let timed_steps: usize = plans.all()[..3].iter().map(|p| p.targets.len()).sum();
    let timed_wall: f64 = trajs[..3].iter().map(|t| t.wall_s).sum();
    let (swing_period_s, swing_decay) = scenes::swing_figures(&plans.swing, &trajs[3]);
    EngineScores {
        control_steps_per_s: timed_steps as f64 / timed_wall,
        pd_err_rad: scenes::pd_error(&plans.pinned, &trajs[0]),
        pd_err_max_rad: scenes::pd_error_max(&plans.pinned, &trajs[0]),
        pd_rot_err_rad: scenes::pd_rotation_error(&plans.pinned, &trajs[0]),
        stand_up: scenes::both_up(&trajs[1]),
        push_up: scenes::both_up(&trajs[2]),
        swing_period_s,
        swing_decay,
        fall_time_s: scenes::fall_time(h, &plans.fall, &trajs[4]),
        nonfinite: trajs.iter().map(|t| t.nonfinite).sum(),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Run every plan in rapier `repeat` times; trajectories of the first run, median wall times.
pub fn run_rapier(h: &Humanoid, cfg: &SimConfig, plans: &Plans, repeat: usize) -> Vec<Trajectory> {
    plans
        .all()
        .iter()
        .map(|plan| {
            let mut runs: Vec<Trajectory> = (0..repeat.max(1))
                .map(|_| scenes::run_rapier(h, cfg, plan))
                .collect();
            let wall = median(runs.iter().map(|t| t.wall_s).collect());
            let mut first = runs.swap_remove(0);
            first.wall_s = wall;
            first
        })
        .collect()
}

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The repo's MuJoCo venv python, installed on first use by `scripts/setup_mujoco_venv.sh`.
pub fn mujoco_python() -> Result<PathBuf> {
    let root = repo_root();
    let status = Command::new("bash")
        .arg(root.join("scripts/setup_mujoco_venv.sh"))
        .status()
        .context("running scripts/setup_mujoco_venv.sh")?;
    if !status.success() {
        bail!("scripts/setup_mujoco_venv.sh failed ({status}); MuJoCo comes from PyPI (`pip install mujoco`)");
    }
    Ok(root.join(".venv-mujoco/bin/python"))
}

/// Run plans in MuJoCo. `models[i]` is the MJCF file for `plans[i]`.
pub fn run_mujoco(
    plans: &[&ScenePlan],
    models: &[PathBuf],
    steps_per_control: usize,
    repeat: usize,
    work_dir: &Path,
) -> Result<Vec<Trajectory>> {
    let python = mujoco_python()?;
    let script = repo_root().join("scripts/mujoco_scenes.py");
    let names = dof_names();
    let mut trajs: Vec<Trajectory> = Vec::new();
    let mut walls: Vec<Vec<f64>> = vec![Vec::new(); plans.len()];
    for rep in 0..repeat.max(1) {
        let jobs: Vec<_> = plans
            .iter()
            .zip(models)
            .map(|(plan, model)| {
                let mut p = serde_json::to_value(plan).expect("plain data");
                p["dof_names"] = json!(names);
                json!({"model": model, "plan": p})
            })
            .collect();
        let job_path = work_dir.join("mujoco_job.json");
        let out_path = work_dir.join("mujoco_out.json");
        std::fs::write(
            &job_path,
            serde_json::to_string(&json!({"plans": jobs, "steps_per_control": steps_per_control}))?,
        )
        .with_context(|| format!("writing {}", job_path.display()))?;
        let status = Command::new(&python)
            .arg(&script)
            .arg(&job_path)
            .arg(&out_path)
            .status()
            .context("running MuJoCo")?;
        if !status.success() {
            bail!("{} failed ({status})", script.display());
        }
        let text = std::fs::read_to_string(&out_path)
            .with_context(|| format!("reading {}", out_path.display()))?;
        let run: Vec<Trajectory> = serde_json::from_str(&text)
            .with_context(|| format!("parsing {}", out_path.display()))?;
        for (i, t) in run.iter().enumerate() {
            walls[i].push(t.wall_s);
        }
        if rep == 0 {
            trajs = run;
        }
    }
    for (t, w) in trajs.iter_mut().zip(walls) {
        t.wall_s = median(w);
    }
    Ok(trajs)
}

/// Write the MJCF models the plans need: free roots, and pinned roots at the pinned scenes' placements.
pub fn write_models(
    h: &Humanoid,
    opts: &MjcfOptions,
    plans: &Plans,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let roots = |plan: &ScenePlan| {
        [0, 1].map(|i| {
            let p = &plan.initial[i];
            let [x, y, z, w] = p.root_quat_xyzw;
            (
                Vector3::from(p.root_pos),
                UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z)),
            )
        })
    };
    let mut paths = Vec::new();
    for plan in plans.all() {
        let path = dir.join(format!("{}.xml", plan.name));
        std::fs::write(&path, mjcf::pair(h, opts, roots(plan), plan.pinned))
            .with_context(|| format!("writing {}", path.display()))?;
        paths.push(path);
    }
    Ok(paths)
}

/// The whole bench; prints a table and returns the JSON summary (printed last by the CLI).
pub fn run(h: &Humanoid, cfg: &SimConfig, bench: &PhysicsBench) -> Result<serde_json::Value> {
    let plans = Plans::new(h, bench.seconds);
    let steps_per_control = (1.0 / (bench.mujoco_timestep * cfg.control_hz)).round() as usize;
    let opts = MjcfOptions {
        timestep: bench.mujoco_timestep,
        armature: bench.mujoco_armature,
        friction: cfg.friction,
        gravity: cfg.gravity,
    };
    let models = write_models(h, &opts, &plans, &bench.work_dir)?;

    eprintln!(
        "rapier: {} scenes x {} runs ...",
        plans.all().len(),
        bench.repeat
    );
    let rapier_trajs = run_rapier(h, cfg, &plans, bench.repeat);
    let joint_gap_max = rapier_trajs[..3]
        .iter()
        .map(|t| t.joint_gap_max)
        .fold(0.0, f64::max);
    let contact_push = rapier_trajs[2].partner_impulse;
    let rapier = score(h, &plans, &rapier_trajs);
    eprintln!(
        "mujoco: {} scenes x {} runs ...",
        plans.all().len(),
        bench.repeat
    );
    let mujoco_trajs = run_mujoco(
        &plans.all(),
        &models,
        steps_per_control,
        bench.repeat,
        &bench.work_dir,
    )?;
    let mujoco = score(h, &plans, &mujoco_trajs);

    println!("| figure | rapier | MuJoCo |");
    println!("|---|---|---|");
    println!(
        "| control steps/s (pinned+stand+push, 2 characters) | {:.0} | {:.0} |",
        rapier.control_steps_per_s, mujoco.control_steps_per_s
    );
    println!(
        "| pinned mean hinge error, rad | {:.4} | {:.4} |",
        rapier.pd_err_rad, mujoco.pd_err_rad
    );
    println!(
        "| pinned max hinge error at hold end, rad | {:.3} | {:.3} |",
        rapier.pd_err_max_rad, mujoco.pd_err_max_rad
    );
    println!(
        "| pinned mean joint rotation error, rad | {:.4} | {:.4} |",
        rapier.pd_rot_err_rad, mujoco.pd_rot_err_rad
    );
    println!(
        "| stand: both up after {} s | {} | {} |",
        bench.seconds, rapier.stand_up, mujoco.stand_up
    );
    println!(
        "| push: both up after {} s | {} | {} |",
        bench.seconds, rapier.push_up, mujoco.push_up
    );
    println!(
        "| swing period, s | {:.3} | {:.3} |",
        rapier.swing_period_s, mujoco.swing_period_s
    );
    println!(
        "| swing decay (2nd / 1st swing) | {:.3} | {:.3} |",
        rapier.swing_decay, mujoco.swing_decay
    );
    println!(
        "| fall time (head below 0.8 m), s | {:.3} | {:.3} |",
        rapier.fall_time_s, mujoco.fall_time_s
    );
    println!(
        "| max joint gap (pinned, stand, push), mm | {:.2} | 0 |",
        joint_gap_max * 1e3
    );
    println!(
        "| partner contact impulse in push, N s | {:.1} | - |",
        contact_push
    );

    Ok(json!({
        "rapier_control_steps_per_s": rapier.control_steps_per_s,
        "mujoco_control_steps_per_s": mujoco.control_steps_per_s,
        "speed_ratio": rapier.control_steps_per_s / mujoco.control_steps_per_s,
        "pd_err_rad_rapier": rapier.pd_err_rad,
        "pd_err_rad_mujoco": mujoco.pd_err_rad,
        "pd_rot_err_rad_rapier": rapier.pd_rot_err_rad,
        "pd_rot_err_rad_mujoco": mujoco.pd_rot_err_rad,
        "joint_gap_mm_max": joint_gap_max * 1e3,
        "nonfinite": rapier.nonfinite,
        "nonfinite_mujoco": mujoco.nonfinite,
        "swing_period_ratio": rapier.swing_period_s / mujoco.swing_period_s,
        "swing_decay_ratio": rapier.swing_decay / mujoco.swing_decay,
        "fall_time_ratio": rapier.fall_time_s / mujoco.fall_time_s,
        "stand_up": [rapier.stand_up, mujoco.stand_up],
        "push_up": [rapier.push_up, mujoco.push_up],
        "push_contact_impulse_ns": contact_push,
        "mujoco_timestep": bench.mujoco_timestep,
        "mujoco_armature": bench.mujoco_armature,
        "rapier": {"physics_hz": cfg.physics_hz, "substeps": cfg.substeps, "pgs_iterations": cfg.pgs_iterations, "armature_default": cfg.armature_default, "armature": cfg.armature},
    }))
}
