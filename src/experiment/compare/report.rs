//! The comparison's report: `results.md` from the runs' figures and evaluations, with the paper's own
//! numbers (`params/paper.yaml`) beside ours.

use std::path::Path;

use crate::curves::{self, RunCurve};
use crate::Result;
use serde::Deserialize;

use super::{ablations, arch_label, Results, Study, ARCHS, SAMPLINGS};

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
    serde_yaml::from_str(include_str!("../../../params/paper.yaml")).expect("params/paper.yaml is the shipped table of the paper's numbers")
}

fn pct(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite()).map_or("-".into(), |v| format!("{:.1}%", 100.0 * v))
}

fn mm(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite()).map_or("-".into(), |v| format!("{v:.1}"))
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

/// Mean success and frame-weighted MPJPE over several evaluations (e.g. the three masses).
fn pooled(evals: &[Option<&serde_json::Value>]) -> (Option<f64>, Option<f64>) {
    if evals.is_empty() || evals.iter().any(|e| e.is_none()) {
        return (None, None);
    }
    let n = evals.len() as f64;
    let success = evals.iter().map(|e| field(*e, "success").unwrap_or(f64::NAN)).sum::<f64>() / n;
    let frames: f64 = evals.iter().map(|e| field(*e, "frames").unwrap_or(0.0)).sum();
    let mpjpe = evals.iter().map(|e| field(*e, "mpjpe_mm").unwrap_or(f64::NAN) * field(*e, "frames").unwrap_or(0.0)).sum::<f64>() / frames;
    (Some(success), Some(mpjpe))
}

/// A run's cells of the train/test tables: train success, MPJPE, test success, MPJPE, training time.
fn train_test_cells(r: &Results, run: &str) -> String {
    let (tr, te) = (r.eval(&format!("{run}--train")), r.eval(&format!("{run}--test")));
    let time = r.runs.get(run).map_or("-".into(), |f| minutes(f.training_s));
    format!("{} | {} | {} | {} | {time}", pct(field(tr, "success")), mm(field(tr, "mpjpe_mm")), pct(field(te, "success")), mm(field(te, "mpjpe_mm")))
}

pub(super) fn results_page(r: &Results, studies: &[Study], plan_path: &Path, out: &Path) -> Result<String> {
    let p = &r.plan;
    let paper = paper();
    let clips = |c: &Option<Vec<String>>, split: &str| c.as_ref().map_or(format!("the manifest's {split} split"), |c| c.join(", "));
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
    if !r.missing_runs.is_empty() {
        s += &format!("Not finished yet: {}.\n\n", r.missing_runs.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", "));
    }
    s += "## Runs\n\n| run | samples | updates | training time | samples/s |\n|---|---|---|---|---|\n";
    for (name, f) in &r.runs {
        s += &format!("| {name} | {} | {} | {} | {:.0} |\n", f.samples, f.updates, minutes(f.training_s), f.samples as f64 / f.training_s);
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
                let times = r.runs.get("progressive").map(|f| f.expert_training_s.clone()).unwrap_or_default();
                for (k, t) in times.iter().enumerate() {
                    let e = r.eval(&format!("progressive--test--experts{}", k + 1));
                    let paper = paper.experts.get(k).map_or("-".into(), |p| format!("{:.1}% / {:.1} / {:.0}", p[0], p[1], p[2]));
                    s += &format!("| Expert {} | {} | {} | {} | {paper} |\n", k + 1, pct(field(e, "success")), mm(field(e, "mpjpe_mm")), minutes(*t));
                }
                if times.is_empty() {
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
                    let (throws, noise) = if rp.retrain { (format!("{arch}-throws"), format!("{arch}-noise")) } else { (arch.to_string(), arch.to_string()) };
                    let mut row = format!("| {} |", arch_label(arch.parse().expect("known arch")));
                    let objects: Vec<_> = rp.throw_masses.iter().map(|m| r.eval(&format!("{throws}--train--throw{m}kg"))).collect();
                    for e in &objects {
                        row += &format!(" {} / {} |", pct(field(*e, "success")), mm(field(*e, "mpjpe_mm")));
                    }
                    let (ps, pm) = pooled(&objects);
                    row += &format!(" {} / {} |", pct(ps), mm(pm));
                    let noisy: Vec<_> = rp.obs_noise.iter().map(|n| r.eval(&format!("{noise}--train--noise{n}"))).collect();
                    for e in &noisy {
                        row += &format!(" {} / {} |", pct(field(*e, "success")), mm(field(*e, "mpjpe_mm")));
                    }
                    let (ps, pm) = pooled(&noisy);
                    row += &format!(" {} / {} | {:.1}% / {:.1}, {:.1}% / {:.1} |\n", pct(ps), mm(pm), paper[0], paper[1], paper[2], paper[3]);
                    s += &row;
                }
            }
            Study::Ablation => {
                s += "## Ablation (the paper's Table 5)\n\n| | train success | train MPJPE mm | test success | test MPJPE mm | training time | paper: success / MPJPE / hours |\n|---|---|---|---|---|---|---|\n";
                let rows = [("Full setup", "progressive".to_string())].into_iter().chain(ablations().into_iter().zip(["w/o PSS", "w/o adapters", "w/o adapter loss"]).map(|((n, _), label)| (label, format!("progressive-{n}"))));
                for ((label, run), paper) in rows.zip(&paper.ablation) {
                    s += &format!("| {label} | {} | {:.1}% / {:.1} / {:.0} |\n", train_test_cells(r, &run), paper[0], paper[1], paper[2]);
                }
            }
            Study::Sampling => {
                s += "## Motion sampling (the paper's Table 6)\n\nThe progressive policy per strategy: success rate and mean length of the episodes ended in the last tenth of training (episodes end at the clip's end, so they are bounded by the clips' lengths), and `duet-train eval` on the training clips. Tracking reward is our `softmax` strategy.\n\n| | training success | episode s | eval success | eval MPJPE mm | paper: success / episode s |\n|---|---|---|---|---|---|\n";
                for ((name, sampling), paper) in SAMPLINGS.into_iter().zip(&paper.sampling) {
                    let run = if sampling == r.base_sampling { "progressive".to_string() } else { format!("progressive-{name}") };
                    let f = r.runs.get(&run);
                    let e = r.eval(&format!("{run}--train"));
                    s += &format!(
                        "| {name} | {} | {} | {} | {} | {:.1}% / {:.1} |\n",
                        pct(f.map(|f| f.late_success)),
                        f.map_or("-".into(), |f| format!("{:.2}", f.late_episode_s)),
                        pct(field(e, "success")),
                        mm(field(e, "mpjpe_mm")),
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
    let curves: Vec<RunCurve> = ARCHS
        .iter()
        .filter_map(|a| r.runs.get(a.name()).map(|f| RunCurve { name: arch_label(*a).to_string(), points: f.curve.clone(), activations: f.activations.clone() }))
        .collect();
    if curves.is_empty() {
        return Ok(None);
    }
    let warning = curves::plot_runs(&out.join("rewards.png"), "mean tracking reward per update (10-update moving average)", "tracking reward", &curves, 10)?;
    Ok(Some(format!(
        "Mean tracking reward of the rollout's rows per PPO update against samples; vertical ticks in a run's colour: an expert (column) activated.{}",
        warning.map_or(String::new(), |w| format!(" ({w})"))
    )))
}

/// The tracking table split into interactions and single clips, when a split holds both kinds (a
/// mixed data set's totals hide which kind a policy tracks). Empty otherwise.
fn tracking_by_kind(r: &Results) -> String {
    let group = |key: &str, kind: &str| r.eval(key).and_then(|e| e.get(kind)).filter(|g| !g.is_null());
    let mixed = ARCHS.iter().any(|a| ["train", "test"].iter().any(|split| {
        let key = format!("{}--{split}", a.name());
        group(&key, "pairs").is_some() && group(&key, "singles").is_some()
    }));
    if !mixed {
        return String::new();
    }
    let mut s = String::from(
        "\nBy kind of clip (success / MPJPE mm; a single clip scores its one character):\n\n\
         | | train interactions | train single clips | test interactions | test single clips |\n|---|---|---|---|---|\n",
    );
    for arch in ARCHS {
        let cell = |split: &str, kind: &str| {
            group(&format!("{}--{split}", arch.name()), kind)
                .map_or("-".into(), |g| format!("{} / {}", pct(field(Some(g), "success")), mm(field(Some(g), "mpjpe_mm"))))
        };
        s += &format!("| {} | {} | {} | {} | {} |\n", arch_label(arch), cell("train", "pairs"), cell("train", "singles"), cell("test", "pairs"), cell("test", "singles"));
    }
    s
}
