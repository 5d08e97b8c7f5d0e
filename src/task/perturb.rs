//! Perturbations of the robustness runs (docs/design.md section 4, the paper's section 4 "Perturbations"):
//! objects thrown at a character and Gaussian observation noise. One implementation serves training
//! episodes and evaluation, so a policy is scored under the perturbations it was trained with.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::TaskConfig;
use crate::humanoid::{BodyId, BODY_NAMES};
use crate::sim::{Character, World};

/// Bodies a thrown object is aimed at: the upper body (an object aimed at a foot mostly hits the ground).
pub const THROW_TARGETS: [&str; 9] = [
    "Pelvis",
    "Torso",
    "Spine",
    "Chest",
    "Head",
    "L_Shoulder",
    "R_Shoulder",
    "L_Elbow",
    "R_Elbow",
];

/// Whether `task` perturbs anything.
pub fn perturbed(task: &TaskConfig) -> bool {
    task.obs_noise > 0.0 || !task.throw_masses.is_empty()
}

/// With probability `dt / throw_interval_s` (one throw per interval on average, per world), throws an
/// object of a mass drawn from `task.throw_masses` at a random upper body of a scored character (`a`
/// only on a single-character clip). Returns whether it threw.
pub fn maybe_throw(
    world: &mut World,
    task: &TaskConfig,
    pair: bool,
    dt: f64,
    rng: &mut impl Rng,
) -> bool {
    if task.throw_masses.is_empty() || rng.random::<f64>() >= dt / task.throw_interval_s {
        return false;
    }
    let mass = task.throw_masses[rng.random_range(0..task.throw_masses.len())];
    let character = if pair && rng.random::<bool>() {
        Character::B
    } else {
        Character::A
    };
    let name = THROW_TARGETS[rng.random_range(0..THROW_TARGETS.len())];
    let body = BodyId(
        BODY_NAMES
            .iter()
            .position(|n| *n == name)
            .expect("target bodies are canonical names"),
    );
    world.throw_object(mass, task.throw_speed, character, body);
    true
}

/// Adds N(0, task.obs_noise^2) to every observation entry (nothing when the scale is 0).
pub fn add_obs_noise(obs: &mut [f32], task: &TaskConfig, rng: &mut impl Rng) {
    if task.obs_noise > 0.0 {
        let normal =
            Normal::new(0.0, task.obs_noise as f32).expect("validated finite positive sigma");
        for v in obs.iter_mut() {
            *v += normal.sample(rng);
        }
    }
}
