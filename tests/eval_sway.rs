//! The evaluation's sway figure (`eval::ClipResult::sway_ns`, docs/learning.md): measured on still
//! clips only, small for the default standing on a held pose, large for a policy that jerks.

use std::path::{Path, PathBuf};

use duet::experiment::evaluate::{evaluate_policy, EvalRequest};
use duet::humanoid::{Humanoid, NUM_DOFS};
use duet::motion::library::MotionLibrary;
use duet::sim::SimConfig;
use duet::task::{eval, TaskConfig, OBS_DIM};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STANDING: &str = "experiments/standing/manifest.yaml";
/// The pose the node's throw test holds (experiments/standing/make_held.py `raised_arm_pair`).
const THROW_POSE: &str = "raised_arm_pair_100cm";
/// The line between the two groups of students the node's throw test told apart (docs/learning.md):
/// offline 0.04-0.35 N s for those that moved 0.00-0.01 N s there, 0.68-0.73 for those that moved 1.0-4.8.
const STILL_ENOUGH_NS: f64 = 0.5;

#[test]
fn held_frames_are_still_and_real_motion_is_not() {
    let h = Humanoid::default_description();
    let lib = MotionLibrary::from_manifest(Path::new(STANDING), &h, None).expect("standing data");
    let clip = |name: &str| &lib.clips.iter().find(|c| c.name == name).unwrap().clip;
    assert!(clip(THROW_POSE).is_still());
    assert!(clip("held_first_cmu_18_01_19_01_handshake").is_still());
    assert!(!clip("cmu_18_01_19_01_handshake").is_still());
    assert!(!clip("cmu_141_16_wave").is_still());
}

#[test]
fn the_default_policy_stands_still_where_a_jerking_policy_does_not() {
    let req = EvalRequest {
        data: Some(PathBuf::from(STANDING)),
        clips: Some(vec![THROW_POSE.into()]),
        ..EvalRequest::of(Path::new("policies/progressive"))
    };
    let (report, summary) = evaluate_policy(&req).unwrap();
    let sway = report.clips[0]
        .sway_ns
        .expect("a still clip has a sway figure");
    assert!(
        report.clips[0].success,
        "the default holds the throw test's pose"
    );
    assert!(
        sway < STILL_ENOUGH_NS,
        "the default sways {sway:.2} N s per step standing still"
    );
    assert_eq!(summary["still"]["clips"], 1);
    assert_eq!(summary["per_clip"][0]["sway_ns"].as_f64(), Some(sway));

    // A policy that jerks: random residual actions (0.2 rad, seeded) on top of the held pose.
    let h = Humanoid::default_description();
    let mut lib = MotionLibrary::from_manifest(Path::new(STANDING), &h, None).unwrap();
    lib.clips.retain(|c| c.name == THROW_POSE);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut jerky = |obs: &[f32]| -> duet::Result<Vec<f32>> {
        Ok((0..obs.len() / OBS_DIM * NUM_DOFS)
            .map(|_| rng.random_range(-0.2f32..0.2))
            .collect())
    };
    let unbalanced = eval::evaluate(
        &lib,
        &h,
        &SimConfig::default(),
        &TaskConfig::default(),
        &mut jerky,
    )
    .unwrap();
    let tipped = unbalanced.clips[0].sway_ns.unwrap();
    eprintln!("sway on {THROW_POSE}: the default {sway:.2} N s, random actions {tipped:.2} N s");
    assert!(
        tipped > STILL_ENOUGH_NS,
        "random actions move the characters {tipped:.2} N s per step"
    );
}
