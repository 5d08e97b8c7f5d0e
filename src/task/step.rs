//! One tracking step, the same everywhere a policy drives the characters: training's batched
//! environment, evaluation, the render rollout and the node's tracker (docs/design.md section 5).
//!
//! observe both characters against their goal frames -> act (a policy's forward pass, or none) -> PD
//! targets from the actions -> perturb -> step the world -> score each character.
//!
//! [`track_step`] is the whole step for one world. The batched environment runs its two halves,
//! [`observe_pair`] and [`advance`], with one forward pass over all its worlds between them.

use rand::Rng;

use super::{
    action_to_targets, mean_body_distance, observe, perturb, reward, RewardTerms, TaskConfig,
    OBS_DIM,
};
use crate::humanoid::NUM_DOFS;
use crate::motion::library::{MotionLibrary, RefFrame};
use crate::sim::{Character, World};
use crate::Result;

/// Lateral offset of `b` when both characters track the same single-character clip, m.
pub const SOLO_OFFSET: f64 = 5.0;

/// What both characters aim at in one step: their reference frames (at the time the step reaches), and
/// whether the two form an interacting pair. A single-character clip is tracked by both characters, `b`
/// on a copy [`SOLO_OFFSET`] to the side, and is not a pair: neither observes the other.
#[derive(Clone, Debug)]
pub struct Goals {
    pub frames: [RefFrame; 2],
    pub pair: bool,
}

impl Goals {
    /// Both characters' references of clip `clip` of `lib` at time `t` (interpolated).
    pub fn of_clip(lib: &MotionLibrary, clip: usize, t: f64) -> Goals {
        let a = lib.frame_at(clip, 0, t);
        let pair = lib.clips[clip].clip.is_pair();
        let b = if pair {
            lib.frame_at(clip, 1, t)
        } else {
            a.shifted(nalgebra::Vector3::new(0.0, SOLO_OFFSET, 0.0))
        };
        Goals {
            frames: [a, b],
            pair,
        }
    }

    pub fn of(&self, c: Character) -> &RefFrame {
        &self.frames[c.index()]
    }
}

/// The partner rule, the only one: a character observes its partner when its policy was trained to
/// (`task.partner_obs`) and the goals are a pair.
pub fn observes_partner(task: &TaskConfig, goals: &Goals) -> bool {
    task.partner_obs && goals.pair
}

/// Fills the two observation rows (`a`, then `b`) of `obs` (2 x [`OBS_DIM`]); with `noise`, adds the
/// task's observation noise (training and evaluation), drawn row `a` first.
pub fn observe_pair(
    world: &World,
    goals: &Goals,
    task: &TaskConfig,
    mut noise: Option<&mut impl Rng>,
    obs: &mut [f32],
) {
    let partner = observes_partner(task, goals);
    for c in Character::ALL {
        let row = &mut obs[c.index() * OBS_DIM..(c.index() + 1) * OBS_DIM];
        observe(
            world.state(c),
            goals.of(c),
            partner.then(|| world.state(c.partner())),
            row,
        );
        if let Some(rng) = noise.as_deref_mut() {
            perturb::add_obs_noise(row, task, rng);
        }
    }
}

/// The PD targets of both characters from their actions (2 x 69), by the task's action mapping.
pub fn targets_of(actions: &[f32], goals: &Goals, task: &TaskConfig) -> [[f64; NUM_DOFS]; 2] {
    let mut targets = [[0.0; NUM_DOFS]; 2];
    for c in Character::ALL {
        action_to_targets(
            &actions[c.index() * NUM_DOFS..(c.index() + 1) * NUM_DOFS],
            goals.of(c),
            task,
            &mut targets[c.index()],
        );
    }
    targets
}

/// One character's figures after a step, against the goal it aimed at.
#[derive(Clone, Copy, Debug)]
pub struct Score {
    /// Mean body distance to the goal, m (NaN if the world went non-finite).
    pub distance: f64,
    /// The task's reward terms (weights of `task.reward`).
    pub reward: RewardTerms,
}

/// The second half of a step: sets `targets` as both characters' PD targets, with `throws` may throw
/// an object as the task's perturbations say, steps the world one control period and scores both
/// characters against `goals`.
pub fn advance(
    world: &mut World,
    goals: &Goals,
    targets: &[[f64; NUM_DOFS]; 2],
    task: &TaskConfig,
    throws: Option<&mut impl Rng>,
) -> [Score; 2] {
    for c in Character::ALL {
        world.set_pd_targets(c, &targets[c.index()]);
    }
    if let Some(rng) = throws {
        perturb::maybe_throw(world, task, goals.pair, world.control_dt(), rng);
    }
    world.step_control();
    score(world, goals, task)
}

/// Both characters' figures against `goals` as the world stands.
pub fn score(world: &World, goals: &Goals, task: &TaskConfig) -> [Score; 2] {
    Character::ALL.map(|c| {
        let s = world.state(c);
        Score {
            distance: mean_body_distance(s, goals.of(c)),
            reward: reward(s, goals.of(c), &task.reward),
        }
    })
}

/// A whole step of one world: observe, `act` (2 observation rows -> 2 x 69 actions), PD targets,
/// perturb (with `perturbations`: observation noise and thrown objects from that generator), step,
/// score. `obs` is the caller's 2 x [`OBS_DIM`] buffer.
pub fn track_step(
    world: &mut World,
    goals: &Goals,
    task: &TaskConfig,
    act: &mut dyn FnMut(&[f32]) -> Result<Vec<f32>>,
    mut perturbations: Option<&mut impl Rng>,
    obs: &mut [f32],
) -> Result<[Score; 2]> {
    observe_pair(world, goals, task, perturbations.as_deref_mut(), obs);
    let actions = act(obs)?;
    let targets = targets_of(&actions, goals, task);
    Ok(advance(world, goals, &targets, task, perturbations))
}
