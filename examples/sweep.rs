//! Rapier-side sweep of simulation settings over the bench scenes (the rows of docs/physics.md).
//! Usage: sweep 'YAML SimConfig overrides' ...   (each argument is one setting, e.g. "{substeps: 8}")
use duet::bench::physics::{run_rapier, score, Plans};
use duet::humanoid::Humanoid;
use duet::sim::SimConfig;

fn main() {
    let h = Humanoid::default_description();
    let plans = Plans::new(&h, 10.0);
    println!("| setting | control steps/s | pinned hinge err rad | rot err rad | gap mm | swing period s | swing decay | fall s | stand up | push up | nonfinite |");
    for arg in std::env::args().skip(1) {
        let cfg = SimConfig::from_yaml_str(&arg, "arg").expect("valid setting");
        let trajs = run_rapier(&h, &cfg, &plans, 1);
        let s = score(&h, &plans, &trajs);
        let gap = trajs[..3]
            .iter()
            .map(|t| t.joint_gap_max)
            .fold(0.0, f64::max)
            * 1e3;
        if std::env::var("SWEEP_JOINTS").is_ok() {
            let mut per = vec![0.0; 69];
            let mut n = 0.0;
            for (t, tg) in plans.pinned.targets.iter().enumerate() {
                if t % 30 < 15 {
                    continue;
                }
                n += 2.0;
                for c in 0..2 {
                    for d in 0..69 {
                        per[d] += (trajs[0].hinges[t][c][d] - tg[c][d]).abs();
                    }
                }
            }
            let mut idx: Vec<usize> = (0..69).collect();
            idx.sort_by(|a, b| per[*b].total_cmp(&per[*a]));
            for d in &idx[..10] {
                println!("  {} {:.4}", duet::humanoid::DofId(*d).name(), per[*d] / n);
            }
        }
        println!(
            "| `{arg}` | {:.0} | {:.4} | {:.4} | {:.2} | {:.3} | {:.3} | {:.3} | {} | {} | {} |",
            s.control_steps_per_s,
            s.pd_err_rad,
            s.pd_rot_err_rad,
            gap,
            s.swing_period_s,
            s.swing_decay,
            s.fall_time_s,
            s.stand_up,
            s.push_up,
            s.nonfinite
        );
    }
}
