//! A small real control task for the trainer tests: point masses tracking a moving target (random
//! phase per episode, early termination when too far, a time limit). It exercises what training and
//! resuming must get right (episode randomness, termination and time-out bootstrapping, saved
//! environment state) while a PPO update on it takes milliseconds; the humanoid task would take minutes.

use duet::ppo::{RolloutEnv, StepOutput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DT: f32 = 0.1;
const LIMIT: u32 = 40;

/// Point masses in the plane following target(t) = (sin(w t + phase), cos(w t + phase)).
/// Observation: position error (2), velocity (2), target velocity (2). Action: acceleration (2).
pub struct PointMass {
    rows: usize,
    pos: Vec<[f32; 2]>,
    vel: Vec<[f32; 2]>,
    phase: Vec<f32>,
    t: Vec<u32>,
    rng: ChaCha8Rng,
    /// Episodes started since construction: long-lived state that checkpoints carry.
    pub episodes: u64,
}

impl PointMass {
    pub fn new(rows: usize) -> PointMass {
        PointMass {
            rows,
            pos: vec![[0.0; 2]; rows],
            vel: vec![[0.0; 2]; rows],
            phase: vec![0.0; rows],
            t: vec![0; rows],
            rng: ChaCha8Rng::seed_from_u64(0),
            episodes: 0,
        }
    }

    fn target(&self, r: usize) -> ([f32; 2], [f32; 2]) {
        let a = 0.5 * self.t[r] as f32 * DT + self.phase[r];
        ([a.sin(), a.cos()], [0.5 * a.cos(), -0.5 * a.sin()])
    }

    fn start(&mut self, r: usize) {
        self.phase[r] = self.rng.random_range(0.0..std::f32::consts::TAU);
        self.t[r] = 0;
        let (p, _) = self.target(r);
        self.pos[r] = [
            p[0] + self.rng.random_range(-0.2..0.2),
            p[1] + self.rng.random_range(-0.2..0.2),
        ];
        self.vel[r] = [0.0, 0.0];
        self.episodes += 1;
    }

    fn obs_row(&self, r: usize, out: &mut [f32]) {
        let (p, v) = self.target(r);
        out.copy_from_slice(&[
            self.pos[r][0] - p[0],
            self.pos[r][1] - p[1],
            self.vel[r][0],
            self.vel[r][1],
            v[0],
            v[1],
        ]);
    }
}

impl RolloutEnv for PointMass {
    fn obs_dim(&self) -> usize {
        6
    }
    fn act_dim(&self) -> usize {
        2
    }
    fn rows(&self) -> usize {
        self.rows
    }
    fn reset(&mut self, seed: u64) -> duet::Result<()> {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        for r in 0..self.rows {
            self.start(r);
        }
        Ok(())
    }
    fn observe(&mut self, obs: &mut [f32]) -> duet::Result<()> {
        for r in 0..self.rows {
            self.obs_row(r, &mut obs[r * 6..(r + 1) * 6]);
        }
        Ok(())
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> duet::Result<()> {
        for r in 0..self.rows {
            for d in 0..2 {
                self.vel[r][d] += actions[r * 2 + d].clamp(-3.0, 3.0) * DT;
                self.pos[r][d] += self.vel[r][d] * DT;
            }
            self.t[r] += 1;
            let (p, _) = self.target(r);
            let err2 = (self.pos[r][0] - p[0]).powi(2) + (self.pos[r][1] - p[1]).powi(2);
            out.reward[r] = (-4.0 * err2).exp();
            out.track_reward[r] = out.reward[r];
            out.terminated[r] = err2 > 1.0;
            out.truncated[r] = !out.terminated[r] && self.t[r] >= LIMIT;
            if out.terminated[r] || out.truncated[r] {
                let mut fin = [0.0; 6];
                self.obs_row(r, &mut fin);
                out.final_obs[r * 6..(r + 1) * 6].copy_from_slice(&fin);
                self.start(r);
            }
        }
        Ok(())
    }
    fn save_state(&self) -> Vec<u8> {
        self.episodes.to_le_bytes().to_vec()
    }
    fn load_state(&mut self, bytes: &[u8]) -> duet::Result<()> {
        self.episodes = u64::from_le_bytes(
            bytes
                .try_into()
                .map_err(|_| duet::Error::resume("point-mass state", "8 bytes"))?,
        );
        Ok(())
    }
}
