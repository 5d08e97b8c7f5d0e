//! Quick rapier-side probe of the scenes (development aid; the real comparison is `duet-train bench physics`).
use duet::humanoid::Humanoid;
use duet::sim::{scenes, SimConfig};

fn main() {
    let h = Humanoid::default_description();
    let cfg = SimConfig::default();
    let p = scenes::pinned(&h, 5, 1);
    let t = scenes::run_rapier(&h, &cfg, &p);
    println!("pinned: rot err {:.4} err {:.4} max {:.3} gap {:.1} mm, {:.0} control steps/s, nonfinite {}", scenes::pd_rotation_error(&p, &t), scenes::pd_error(&p, &t), scenes::pd_error_max(&p, &t), t.joint_gap_max*1e3, p.targets.len() as f64 / t.wall_s, t.nonfinite);
    for (ti, targets) in p.targets.iter().enumerate() {
        if ti % 30 == 29 {
            for c in 0..2 { for d in 0..69 { let e = (t.hinges[ti][c][d]-targets[c][d]).abs(); if e > 0.3 { let b = d/3*3; println!("t {ti} c {c} dof {} err {e:.3} target {:?} got {:?}", duet::humanoid::DofId(d).name(), &targets[c][b..b+3], &t.hinges[ti][c][b..b+3]); } } }
        }
    }
    let p = scenes::stand(&h, 5.0);
    let t = scenes::run_rapier(&h, &cfg, &p);
    println!("stand: up {} gap {:.1} mm {:.0} steps/s", scenes::both_up(&t), t.joint_gap_max*1e3, p.targets.len() as f64 / t.wall_s);
    let p = scenes::push(&h, 5.0);
    let t = scenes::run_rapier(&h, &cfg, &p);
    println!("push: up {} gap {:.1} mm impulse {:.1} {:.0} steps/s", scenes::both_up(&t), t.joint_gap_max*1e3, t.partner_impulse, p.targets.len() as f64 / t.wall_s);
    let p = scenes::swing(&h);
    let t = scenes::run_rapier(&h, &cfg, &p);
    println!("swing: {:?}", scenes::swing_figures(&p, &t));
    let p = scenes::fall(&h);
    let t = scenes::run_rapier(&h, &cfg, &p);
    println!("fall: {:.3}", scenes::fall_time(&t));
}

#[allow(dead_code)]
pub fn debug_worst() {}
