//! `duet-train distill`: one student policy from per-clip teachers by online distillation
//! (`duet::experiment::distillation`, docs/learning.md).

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use duet::distill::DistillConfig;
use duet::experiment::distillation::{run_distillation, DistillRequest};
use duet::policy::config::Arch;

use super::Bar;

#[derive(Args)]
pub struct DistillArgs {
    /// A teacher: `CLIP=POLICY_DIR` (repeat for each training clip; one policy may teach several).
    #[arg(long = "teacher", required = true)]
    teachers: Vec<String>,
    /// The student's network and task settings (its `network`, `task` and `seed`).
    #[arg(long, default_value = "params/train.yaml")]
    config: PathBuf,
    /// Override network.arch of the student.
    #[arg(long)]
    arch: Option<Arch>,
    #[arg(long, default_value = "data/manifest.yaml")]
    data: PathBuf,
    /// Run directory.
    #[arg(long)]
    out: PathBuf,
    /// Student rollout samples (character-steps).
    #[arg(long, default_value_t = DistillConfig::default().total_samples)]
    samples: u64,
    /// Worlds stepped together (two rows each).
    #[arg(long)]
    worlds: Option<usize>,
    #[arg(long, default_value_t = DistillConfig::default().learning_rate)]
    lr: f64,
    /// The learning rate at the end: it falls linearly from --lr to this (default: --lr, constant).
    #[arg(long)]
    lr_final: Option<f64>,
    #[arg(long, default_value_t = DistillConfig::default().minibatch)]
    minibatch: usize,
    #[arg(long, default_value_t = DistillConfig::default().steps_per_round)]
    steps_per_round: usize,
    #[arg(long, default_value_t = DistillConfig::default().buffer_samples)]
    buffer: usize,
    /// Samples over which the rows executing the teacher's action fall from all to none.
    #[arg(long, default_value_t = DistillConfig::default().teacher_steer_samples)]
    teacher_steer: u64,
    #[arg(long, default_value_t = DistillConfig::default().action_noise)]
    action_noise: f64,
    /// Evaluate and ship the Polyak average of the student's weights (average = D * average + (1 - D) *
    /// weights after every round); the training itself is unchanged. 0: off.
    #[arg(long, default_value_t = DistillConfig::default().average_decay)]
    average_decay: f64,
    /// Evaluate (eval_curve.csv) and save the student every this many rounds.
    #[arg(long, default_value_t = 25)]
    eval_every: u64,
    /// Also keep the students of the best N evaluations under OUT/candidates/ (figures in candidates.json).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    keep_best: u64,
}

pub fn run(a: DistillArgs) -> Result<()> {
    let mut teachers = Vec::new();
    for spec in &a.teachers {
        let Some((clip, dir)) = spec.split_once('=') else {
            bail!("--teacher `{spec}`: expected CLIP=POLICY_DIR")
        };
        teachers.push((clip.to_string(), PathBuf::from(dir)));
    }
    let req = DistillRequest {
        teachers,
        config: a.config,
        arch: a.arch,
        worlds: a.worlds,
        data: a.data,
        out: a.out,
        samples: a.samples,
        learning_rate: a.lr,
        final_learning_rate: a.lr_final.unwrap_or(a.lr),
        minibatch: a.minibatch,
        steps_per_round: a.steps_per_round,
        buffer_samples: a.buffer,
        teacher_steer_samples: a.teacher_steer,
        action_noise: a.action_noise,
        average_decay: a.average_decay,
        eval_every: a.eval_every,
        keep_best: a.keep_best as usize,
    };
    let o = run_distillation(&req, &mut Bar::default())?;
    println!(
        "{}",
        serde_json::json!({"samples": o.samples, "rows": o.rows, "wall_s": o.wall_s, "policy": o.policy_dir.display().to_string()})
    );
    Ok(())
}
