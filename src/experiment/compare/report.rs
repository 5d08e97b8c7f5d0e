//! The comparison's report: `results.md` from the runs' figures and evaluations, with the paper's own
//! numbers (`params/paper.yaml`) beside ours.

use std::path::Path;

use crate::curves::{self, RunCurve};
use crate::Result;
use serde::Deserialize;

use super::{ablations, arch_label, seeded_name, Results, Study, ARCHS, SAMPLINGS};

/// The paper's figures (InterHuman), by table; `params/paper.yaml` says which column is which.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PaperNumbers {
    tracking: Vec<(String, [f64; 4])>,
    robustness: Vec<(String, [f64; 4])>,
    experts: Vec<[f64; 3]>,
    ablation: Vec<[f64; 3]>,
    sampling: Vec<[f64; 2]>,
}

fn paper() -> PaperNumbers {
    serde_yaml::from_str(include_str!("../../../params/paper.yaml"))
        .expect("params/paper.yaml is the shipped table of the paper's numbers")
}

fn pct(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or("-".into(), |v| format!("{:.1}%", 100.0 * v))
}

fn mm(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or("-".into(), |v| format!("{v:.1}"))
}

fn minutes(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else {
        format!("{:.1} min", s / 60.0)
    }
}

fn field(v: Option<&serde_json::Value>, name: &str) -> Option<f64> {
    v.and_then(|v| v.get(name)).and_then(|x| x.as_f64())
}

/// One figure over the plan's seeds: the figure itself with one seed; with several, their mean and
/// each seed's in brackets, the mean left out (`-`) while a seed's figure is missing.
fn over_seeds(values: &[Option<f64>], show: fn(Option<f64>) -> String) -> String {
    let values: Vec<Option<f64>> = values.iter().map(|v| v.filter(|v| v.is_finite())).collect();
    if values.len() == 1 {
        return show(values[0]);
    }
    let mean = values
        .iter()
        .all(|v| v.is_some())
        .then(|| values.iter().flatten().sum::<f64>() / values.len() as f64);
    format!(
        "{} ({})",
        show(mean),
        values
            .iter()
            .map(|v| show(*v))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn fields(evals: &[Option<&serde_json::Value>], name: &str) -> Vec<Option<f64>> {
    evals.iter().map(|e| field(*e, name)).collect()
}

/// Success / MPJPE cells of one evaluation over the seeds.
fn success_cell(evals: &[Option<&serde_json::Value>]) -> String {
    over_seeds(&fields(evals, "success"), pct)
}

fn mpjpe_cell(evals: &[Option<&serde_json::Value>]) -> String {
    over_seeds(&fields(evals, "mpjpe_mm"), mm)
}

fn minutes_cell(seconds: &[Option<f64>]) -> String {
    over_seeds(seconds, |s| s.map_or("-".into(), minutes))
}

/// Mean success and frame-weighted MPJPE over several evaluations (e.g. the three masses).
fn pooled(evals: &[Option<&serde_json::Value>]) -> (Option<f64>, Option<f64>) {
    if evals.is_empty() || evals.iter().any(|e| e.is_none()) {
        return (None, None);
    }
    let n = evals.len() as f64;
    let success = evals
        .iter()
        .map(|e| field(*e, "success").unwrap_or(f64::NAN))
        .sum::<f64>()
        / n;
    let frames: f64 = evals
        .iter()
        .map(|e| field(*e, "frames").unwrap_or(0.0))
        .sum();
    let mpjpe = evals
        .iter()
        .map(|e| field(*e, "mpjpe_mm").unwrap_or(f64::NAN) * field(*e, "frames").unwrap_or(0.0))
        .sum::<f64>()
        / frames;
    (Some(success), Some(mpjpe))
}

/// A run's cells of the train/test tables: train success, MPJPE, test success, MPJPE, training time.
fn train_test_cells(r: &Results, run: &str) -> String {
    let (tr, te) = (r.evals(run, "train"), r.evals(run, "test"));
    let time = minutes_cell(
        &r.figures(run)
            .iter()
            .map(|f| f.map(|f| f.training_s))
            .collect::<Vec<_>>(),
    );
    format!(
        "{} | {} | {} | {} | {time}",
        success_cell(&tr),
        mpjpe_cell(&tr),
        success_cell(&te),
        mpjpe_cell(&te)
    )
}

pub(super) fn results_page(
    r: &Results,
    studies: &[Study],
    plan_path: &Path,
    out: &Path,
) -> Result<String> {
    let p = &r.plan;
    let paper = paper();
    let clips = |c: &Option<Vec<String>>, split: &str| {
        c.as_ref()
            .map_or(format!("the manifest's {split} split"), |c| c.join(", "))
    };
    let mut s = format!(
        "# Comparison: the paper's experiments on our data\n\n\
         Written by `duet-train compare --plan {plan} --out {out}` (rebuilt after every run; the command resumes \
         where it stopped). Every run trains from `{config}` with a budget of **{samples} samples** \
         (character-steps) on {train} from `{data}`; the test set is {test}. Times are rollout plus update time \
         on the machine that ran it. The paper's numbers (InterHuman, ~70 h on an A100) are beside ours for \
         reference: different data, scale and budget.\n\n",
        plan = plan_path.display(),
        out = out.display(),
        config = p.config.display(),
        samples = p.samples,
        train = clips(&p.train_clips, "train"),
        data = p.data.display(),
        test = clips(&p.test_clips, "test"),
    );
    if !p.seeds.is_empty() {
        s += &format!(
            "Every run is trained once per seed ({}): a cell gives the mean over the seeds and each seed's figure in brackets (`-` while one is missing).\n\n",
            p.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")
        );
    }
    if !r.missing_runs.is_empty() {
        s += &format!(
            "Not finished yet: {}.\n\n",
            r.missing_runs
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    s += "## Runs\n\n| run | samples | updates | training time | samples/s |\n|---|---|---|---|---|\n";
    for (name, f) in &r.runs {
        s += &format!(
            "| {name} | {} | {} | {} | {:.0} |\n",
            f.samples,
            f.updates,
            minutes(f.training_s),
            f.samples as f64 / f.training_s
        );
    }
    for study in studies {
        s += "\n";
        match study {
            Study::Tracking => {
                s += "## Tracking (the paper's Table 1)\n\n| | train success | train MPJPE mm | test success | test MPJPE mm | training time | paper: train success / MPJPE, test success / MPJPE |\n|---|---|---|---|---|---|---|\n";
                for (arch, paper) in &paper.tracking {
                    s += &format!(
                        "| {} | {} | {:.1}% / {:.1}, {:.1}% / {:.1} |\n",
                        arch_label(arch.parse().expect("known arch")),
                        train_test_cells(r, arch),
                        paper[0],
                        paper[1],
                        paper[2],
                        paper[3]
                    );
                }
                s += &tracking_by_kind(r);
                if let Some(png) = reward_figure(r, out)? {
                    s += &format!("\n![tracking reward per update](rewards.png)\n\n{png}\n");
                }
            }
            Study::Experts => {
                s += "## Expert contribution (the paper's Table 4)\n\nThe progressive policy acting with its first k experts (as it was when expert k+1 was activated: earlier experts are frozen from then on), on the test set; training time is the time while expert k was the newest.\n\n| | test success | test MPJPE mm | training time | paper: success / MPJPE / hours |\n|---|---|---|---|---|\n";
                let runs = r.figures("progressive");
                let experts = runs
                    .iter()
                    .flatten()
                    .map(|f| f.expert_training_s.len())
                    .max()
                    .unwrap_or(0);
                for k in 0..experts {
                    let e = r.evals("progressive", &format!("test--experts{}", k + 1));
                    let times: Vec<Option<f64>> = runs
                        .iter()
                        .map(|f| f.and_then(|f| f.expert_training_s.get(k).copied()))
                        .collect();
                    let paper = paper.experts.get(k).map_or("-".into(), |p| {
                        format!("{:.1}% / {:.1} / {:.0}", p[0], p[1], p[2])
                    });
                    s += &format!(
                        "| Expert {} | {} | {} | {} | {paper} |\n",
                        k + 1,
                        success_cell(&e),
                        mpjpe_cell(&e),
                        minutes_cell(&times)
                    );
                }
                if experts == 0 {
                    s += "| (the progressive run has not finished) | | | | |\n";
                }
            }
            Study::Robustness => {
                let rp = &p.robustness;
                let how = if rp.retrain {
                    format!("each architecture retrained with the perturbation (objects of {:?} kg thrown at random; observation noise {}), as the paper does", rp.throw_masses, rp.train_obs_noise)
                } else {
                    "the tracking study's policies, trained without perturbations".to_string()
                };
                s += &format!("## Robustness (the paper's Table 3)\n\nOn the training clips, {how}; one object per second on average at a random upper body, 5 m/s; noise N(0, scale^2) on every observation entry. \"all\" pools the levels.\n\n");
                let mut head = String::from("| |");
                let mut rule = String::from("|---|");
                for m in &rp.throw_masses {
                    head += &format!(" {m} kg success / MPJPE |");
                    rule += "---|";
                }
                head += " objects, all |";
                rule += "---|";
                for n in &rp.obs_noise {
                    head += &format!(" noise {n} success / MPJPE |");
                    rule += "---|";
                }
                head += " noise, all | paper: objects, noise (success / MPJPE) |\n";
                rule += "---|---|\n";
                s += &head;
                s += &rule;
                for (arch, paper) in &paper.robustness {
                    let (throws, noise) = if rp.retrain {
                        (format!("{arch}-throws"), format!("{arch}-noise"))
                    } else {
                        (arch.to_string(), arch.to_string())
                    };
                    let mut row = format!("| {} |", arch_label(arch.parse().expect("known arch")));
                    // Per level, then pooled over the levels (each seed on its own, then over the seeds).
                    let mut levels = |run: &str, whats: Vec<String>| {
                        let evals: Vec<Vec<Option<&serde_json::Value>>> =
                            whats.iter().map(|w| r.evals(run, w)).collect();
                        for e in &evals {
                            row += &format!(" {} / {} |", success_cell(e), mpjpe_cell(e));
                        }
                        let per_seed: Vec<(Option<f64>, Option<f64>)> =
                            (0..r.plan.seed_list().len())
                                .map(|i| pooled(&evals.iter().map(|e| e[i]).collect::<Vec<_>>()))
                                .collect();
                        row += &format!(
                            " {} / {} |",
                            over_seeds(&per_seed.iter().map(|p| p.0).collect::<Vec<_>>(), pct),
                            over_seeds(&per_seed.iter().map(|p| p.1).collect::<Vec<_>>(), mm)
                        );
                    };
                    levels(
                        &throws,
                        rp.throw_masses
                            .iter()
                            .map(|m| format!("train--throw{m}kg"))
                            .collect(),
                    );
                    levels(
                        &noise,
                        rp.obs_noise
                            .iter()
                            .map(|n| format!("train--noise{n}"))
                            .collect(),
                    );
                    row += &format!(
                        " {:.1}% / {:.1}, {:.1}% / {:.1} |\n",
                        paper[0], paper[1], paper[2], paper[3]
                    );
                    s += &row;
                }
            }
            Study::Ablation => {
                s += "## Ablation (the paper's Table 5)\n\n| | train success | train MPJPE mm | test success | test MPJPE mm | training time | paper: success / MPJPE / hours |\n|---|---|---|---|---|---|---|\n";
                let rows = [("Full setup", "progressive".to_string())]
                    .into_iter()
                    .chain(
                        ablations()
                            .into_iter()
                            .zip(["w/o PSS", "w/o adapters", "w/o adapter loss"])
                            .map(|((n, _), label)| (label, format!("progressive-{n}"))),
                    );
                for ((label, run), paper) in rows.zip(&paper.ablation) {
                    s += &format!(
                        "| {label} | {} | {:.1}% / {:.1} / {:.0} |\n",
                        train_test_cells(r, &run),
                        paper[0],
                        paper[1],
                        paper[2]
                    );
                }
            }
            Study::Sampling => {
                s += "## Motion sampling (the paper's Table 6)\n\nThe progressive policy per strategy: success rate and mean length of the episodes ended in the last tenth of training (episodes end at the clip's end, so they are bounded by the clips' lengths), and `duet-train eval` on the training clips. Tracking reward is our `softmax` strategy.\n\n| | training success | episode s | eval success | eval MPJPE mm | paper: success / episode s |\n|---|---|---|---|---|---|\n";
                for ((name, sampling), paper) in SAMPLINGS.into_iter().zip(&paper.sampling) {
                    let run = if sampling == r.base_sampling {
                        "progressive".to_string()
                    } else {
                        format!("progressive-{name}")
                    };
                    let f = r.figures(&run);
                    let e = r.evals(&run, "train");
                    s += &format!(
                        "| {name} | {} | {} | {} | {} | {:.1}% / {:.1} |\n",
                        over_seeds(
                            &f.iter()
                                .map(|f| f.map(|f| f.late_success))
                                .collect::<Vec<_>>(),
                            pct
                        ),
                        over_seeds(
                            &f.iter()
                                .map(|f| f.map(|f| f.late_episode_s))
                                .collect::<Vec<_>>(),
                            |v| v.map_or("-".into(), |v| format!("{v:.2}"))
                        ),
                        success_cell(&e),
                        mpjpe_cell(&e),
                        paper[0],
                        paper[1]
                    );
                }
            }
        }
    }
    Ok(s)
}

/// rewards.png: the tracking study's mean tracking reward per update, expert activations marked.
fn reward_figure(r: &Results, out: &Path) -> Result<Option<String>> {
    let seeds = r.plan.seed_list();
    let curves: Vec<RunCurve> = ARCHS
        .iter()
        .flat_map(|a| seeds.iter().map(move |s| (a, *s)))
        .filter_map(|(a, seed)| {
            let name = seed.map_or(arch_label(*a).to_string(), |s| {
                format!("{} seed {s}", arch_label(*a))
            });
            r.runs.get(&seeded_name(a.name(), seed)).map(|f| RunCurve {
                name,
                points: f.curve.clone(),
                activations: f.activations.clone(),
            })
        })
        .collect();
    if curves.is_empty() {
        return Ok(None);
    }
    let warning = curves::plot_runs(
        &out.join("rewards.png"),
        "mean tracking reward per update (10-update moving average)",
        "tracking reward",
        &curves,
        10,
    )?;
    Ok(Some(format!(
        "Mean tracking reward of the rollout's rows per PPO update against samples; vertical ticks in a run's colour: an expert (column) activated.{}",
        warning.map_or(String::new(), |w| format!(" ({w})"))
    )))
}

/// The tracking table split into interactions and single clips, when a split holds both kinds (a
/// mixed data set's totals hide which kind a policy tracks). Empty otherwise.
fn tracking_by_kind(r: &Results) -> String {
    // One kind's summary within a split's evaluation, per seed.
    let groups = |run: &str, split: &str, kind: &str| -> Vec<Option<&serde_json::Value>> {
        r.evals(run, split)
            .into_iter()
            .map(|e| e.and_then(|e| e.get(kind)).filter(|g| !g.is_null()))
            .collect()
    };
    let has = |g: Vec<Option<&serde_json::Value>>| g.iter().any(|g| g.is_some());
    let mixed = ARCHS.iter().any(|a| {
        ["train", "test"].iter().any(|split| {
            has(groups(a.name(), split, "pairs")) && has(groups(a.name(), split, "singles"))
        })
    });
    if !mixed {
        return String::new();
    }
    let mut s = String::from(
        "\nBy kind of clip (success / MPJPE mm; a single clip scores its one character):\n\n\
         | | train interactions | train single clips | test interactions | test single clips |\n|---|---|---|---|---|\n",
    );
    for arch in ARCHS {
        let cell = |split: &str, kind: &str| {
            let g = groups(arch.name(), split, kind);
            format!("{} / {}", success_cell(&g), mpjpe_cell(&g))
        };
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            arch_label(arch),
            cell("train", "pairs"),
            cell("train", "singles"),
            cell("test", "pairs"),
            cell("test", "singles")
        );
    }
    s
}
