//! The motion library: clips in memory, reference frames at arbitrary times (root lerp, joint slerp),
//! body and joint velocities by central finite differences in the simulator's frames, and the clip
//! sampling strategies of DESIGN section 5.

use std::path::Path;

use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::Rng;

use crate::error::{Error, Result};
use crate::humanoid::{hinge_angles, hinge_rates, Humanoid, NUM_BODIES, NUM_DOFS};
use crate::motion::clip::Clip;
use crate::motion::dataset::{Manifest, Split};
use crate::motion::fk::{angular_velocity, Skeleton};
use crate::motion::retarget::slerp;

/// One character's reference at one instant, everything in world frame (z-up) unless named local.
#[derive(Clone, Debug, PartialEq)]
pub struct RefFrame {
    pub root_pos: Vector3<f64>,
    /// Index 0: the root's world rotation; others relative to the parent (as in the clip file).
    pub local_rot: [UnitQuaternion<f64>; NUM_BODIES],
    pub body_pos: [Point3<f64>; NUM_BODIES],
    pub body_rot: [UnitQuaternion<f64>; NUM_BODIES],
    pub body_linvel: [Vector3<f64>; NUM_BODIES],
    pub body_angvel: [Vector3<f64>; NUM_BODIES],
    /// Intrinsic x-y-z hinge angles of each joint (DoF order, 69), rad, as the simulator's PD targets.
    pub hinge_angle: [f64; NUM_DOFS],
    /// Their rates, rad/s.
    pub hinge_vel: [f64; NUM_DOFS],
}

/// A clip in the library with its data-set entry.
#[derive(Clone, Debug)]
pub struct LibraryClip {
    pub name: String,
    pub clip: Clip,
    pub split: Split,
    pub tags: Vec<String>,
}

/// How to pick the next training clip (DESIGN section 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SamplingStrategy {
    /// Every clip equally likely.
    Uniform,
    /// Proportional to clip duration (every second of data equally likely).
    Duration,
    /// Proportional to the failure rate 1 - success (plus a floor so solved clips still come up).
    SuccessRate,
    /// p_m = softmax(-mean_tracking_reward_m / temperature).
    Softmax { temperature: f64 },
}

/// Per-clip training statistics the adaptive strategies read. `None`: not measured yet (treated as the
/// worst case, so new clips get tried).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClipStats {
    pub success_rate: Option<f64>,
    pub mean_reward: Option<f64>,
}

/// Floor of the failure weight in [`SamplingStrategy::SuccessRate`].
pub const SUCCESS_FLOOR: f64 = 0.01;

/// Probabilities of each clip under `strategy`. `durations` in s; `stats` per clip.
pub fn probabilities(strategy: SamplingStrategy, durations: &[f64], stats: &[ClipStats]) -> Result<Vec<f64>> {
    let n = durations.len();
    if n == 0 {
        return Err(Error::Other("cannot sample from an empty motion library".into()));
    }
    if stats.len() != n {
        return Err(Error::Other(format!("{} clip statistics for {n} clips", stats.len())));
    }
    let weights: Vec<f64> = match strategy {
        SamplingStrategy::Uniform => vec![1.0; n],
        SamplingStrategy::Duration => durations.iter().map(|d| d.max(0.0)).collect(),
        SamplingStrategy::SuccessRate => {
            stats.iter().map(|s| (1.0 - s.success_rate.unwrap_or(0.0).clamp(0.0, 1.0)).max(SUCCESS_FLOOR)).collect()
        }
        SamplingStrategy::Softmax { temperature } => {
            if !(temperature.is_finite() && temperature > 0.0) {
                return Err(Error::Invalid {
                    file: "sampling".into(),
                    field: "temperature".into(),
                    msg: format!("must be a positive finite number, got {temperature}"),
                });
            }
            // Unmeasured clips count as reward 0 (the lowest a tracking reward in [0, 1] can be).
            let logits: Vec<f64> = stats.iter().map(|s| -s.mean_reward.unwrap_or(0.0) / temperature).collect();
            let top = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            logits.iter().map(|l| (l - top).exp()).collect()
        }
    };
    let total: f64 = weights.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(Error::Other(format!("sampling weights sum to {total}; every clip has zero weight")));
    }
    Ok(weights.iter().map(|w| w / total).collect())
}

/// Draw an index from a probability vector.
pub fn draw(probs: &[f64], rng: &mut impl Rng) -> usize {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    for (i, p) in probs.iter().enumerate() {
        acc += p;
        if u < acc {
            return i;
        }
    }
    probs.len() - 1
}

pub struct MotionLibrary {
    pub skeleton: Skeleton,
    pub clips: Vec<LibraryClip>,
}

impl MotionLibrary {
    pub fn new(humanoid: &Humanoid) -> MotionLibrary {
        MotionLibrary { skeleton: Skeleton::new(humanoid), clips: Vec::new() }
    }

    /// Load every clip of a manifest (paths relative to the manifest's folder), optionally one split only.
    pub fn from_manifest(path: &Path, humanoid: &Humanoid, split: Option<Split>) -> Result<MotionLibrary> {
        let manifest = Manifest::load(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut lib = MotionLibrary::new(humanoid);
        for e in manifest.clips.iter().filter(|e| split.is_none_or(|s| s == e.split)) {
            let clip = Clip::load(&dir.join(&e.path))?;
            lib.add(&e.name, clip, e.split, e.tags.clone());
        }
        Ok(lib)
    }

    pub fn add(&mut self, name: &str, clip: Clip, split: Split, tags: Vec<String>) {
        self.clips.push(LibraryClip { name: name.to_string(), clip, split, tags });
    }

    pub fn durations(&self) -> Vec<f64> {
        self.clips.iter().map(|c| c.clip.duration()).collect()
    }

    /// Root position and local rotations of character `ch` of clip `clip` at time `t` s (clamped to the
    /// clip), interpolated between the neighbouring frames.
    pub fn pose_at(&self, clip: usize, ch: usize, t: f64) -> (Vector3<f64>, [UnitQuaternion<f64>; NUM_BODIES]) {
        let c = &self.clips[clip].clip;
        let m = &c.characters[ch];
        let x = (t * c.meta.fps).clamp(0.0, (m.frames() - 1) as f64);
        let f0 = (x.floor() as usize).min(m.frames() - 1);
        let f1 = (f0 + 1).min(m.frames() - 1);
        let u = x - f0 as f64;
        let root = m.root(f0).lerp(&m.root(f1), u);
        let (r0, r1) = (m.rots(f0), m.rots(f1));
        (root, std::array::from_fn(|j| slerp(&r0[j], &r1[j], u)))
    }

    /// The full reference of one character at time `t`: FK, and velocities by central differences over
    /// one frame period (one-sided at the clip's ends).
    pub fn frame_at(&self, clip: usize, ch: usize, t: f64) -> RefFrame {
        let c = &self.clips[clip].clip;
        let h = 0.5 / c.meta.fps;
        let (ta, tb) = ((t - h).max(0.0), (t + h).min(c.duration()));
        let (root, local) = self.pose_at(clip, ch, t);
        let pose = self.skeleton.forward(root, &local);
        let (ra, la) = self.pose_at(clip, ch, ta);
        let (rb, lb) = self.pose_at(clip, ch, tb);
        let (pa, pb) = (self.skeleton.forward(ra, &la), self.skeleton.forward(rb, &lb));
        let dt = tb - ta;
        let mut frame = RefFrame {
            root_pos: root,
            local_rot: local,
            body_pos: pose.pos,
            body_rot: pose.rot,
            body_linvel: [Vector3::zeros(); NUM_BODIES],
            body_angvel: [Vector3::zeros(); NUM_BODIES],
            hinge_angle: [0.0; NUM_DOFS],
            hinge_vel: [0.0; NUM_DOFS],
        };
        for j in 0..NUM_BODIES {
            if dt > 0.0 {
                frame.body_linvel[j] = (pb.pos[j] - pa.pos[j]) / dt;
                frame.body_angvel[j] = angular_velocity(&pa.rot[j], &pb.rot[j], dt);
            }
            if j > 0 {
                let angles = hinge_angles(&local[j]);
                // Relative angular velocity of the child, in the child frame.
                let omega = if dt > 0.0 { (la[j].inverse() * lb[j]).scaled_axis() / dt } else { Vector3::zeros() };
                let rates = hinge_rates(angles, omega);
                for a in 0..3 {
                    frame.hinge_angle[3 * (j - 1) + a] = angles[a];
                    frame.hinge_vel[3 * (j - 1) + a] = rates[a];
                }
            }
        }
        frame
    }

    /// Pick a clip under `strategy` and a start time uniform over its duration (reference state
    /// initialisation); both characters of a pair start from the same frame.
    pub fn sample(&self, strategy: SamplingStrategy, stats: &[ClipStats], rng: &mut impl Rng) -> Result<(usize, f64)> {
        let probs = probabilities(strategy, &self.durations(), stats)?;
        let i = draw(&probs, rng);
        let d = self.clips[i].clip.duration();
        let t = if d > 0.0 { rng.random_range(0.0..d) } else { 0.0 };
        Ok((i, t))
    }
}
