//! The motion library: clips in memory, reference frames at arbitrary times (root lerp, joint slerp),
//! body and joint velocities by central finite differences in the simulator's frames, and the clip
//! sampling strategies of docs/design.md section 5.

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

impl RefFrame {
    /// The simulator pose of this frame, with the reference's body velocities (to teleport a character
    /// onto its reference, e.g. at the start of an episode).
    pub fn sim_pose(&self) -> crate::sim::Pose3d {
        crate::sim::Pose3d {
            root_pos: self.root_pos,
            root_rot: self.local_rot[0],
            local_rot: self.local_rot,
            velocities: Some(crate::sim::BodyVelocities {
                linear: self.body_linvel,
                angular: self.body_angvel,
            }),
        }
    }

    /// This frame moved by `offset` (the solo copy a single-character clip gives character `b`).
    pub fn shifted(&self, offset: Vector3<f64>) -> RefFrame {
        let mut f = self.clone();
        f.root_pos += offset;
        for p in f.body_pos.iter_mut() {
            *p += offset;
        }
        f
    }
}

/// A clip in the library with its data-set entry.
#[derive(Clone, Debug)]
pub struct LibraryClip {
    pub name: String,
    pub clip: Clip,
    pub split: Split,
    pub tags: Vec<String>,
}

/// How to pick the next training clip (docs/design.md section 5).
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
pub fn probabilities(
    strategy: SamplingStrategy,
    durations: &[f64],
    stats: &[ClipStats],
) -> Result<Vec<f64>> {
    let n = durations.len();
    if n == 0 {
        return Err(Error::motion(
            "motion library",
            "cannot sample from an empty motion library",
        ));
    }
    if stats.len() != n {
        return Err(Error::motion(
            "motion library",
            format!("{} clip statistics for {n} clips", stats.len()),
        ));
    }
    let weights: Vec<f64> = match strategy {
        SamplingStrategy::Uniform => vec![1.0; n],
        SamplingStrategy::Duration => durations.iter().map(|d| d.max(0.0)).collect(),
        SamplingStrategy::SuccessRate => stats
            .iter()
            .map(|s| (1.0 - s.success_rate.unwrap_or(0.0).clamp(0.0, 1.0)).max(SUCCESS_FLOOR))
            .collect(),
        SamplingStrategy::Softmax { temperature } => {
            if !(temperature.is_finite() && temperature > 0.0) {
                return Err(Error::Invalid {
                    file: "sampling".into(),
                    field: "temperature".into(),
                    msg: format!("must be a positive finite number, got {temperature}"),
                });
            }
            // Unmeasured clips count as reward 0 (the lowest a tracking reward in [0, 1] can be).
            let logits: Vec<f64> = stats
                .iter()
                .map(|s| -s.mean_reward.unwrap_or(0.0) / temperature)
                .collect();
            let top = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            logits.iter().map(|l| (l - top).exp()).collect()
        }
    };
    let total: f64 = weights.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(Error::motion(
            "motion library",
            format!("sampling weights sum to {total}; every clip has zero weight"),
        ));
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

#[derive(Clone, Debug)]
pub struct MotionLibrary {
    pub skeleton: Skeleton,
    pub clips: Vec<LibraryClip>,
}

impl MotionLibrary {
    pub fn new(humanoid: &Humanoid) -> MotionLibrary {
        MotionLibrary {
            skeleton: Skeleton::new(humanoid),
            clips: Vec::new(),
        }
    }

    /// Load every clip of a manifest (paths relative to the manifest's folder), optionally one split only.
    pub fn from_manifest(
        path: &Path,
        humanoid: &Humanoid,
        split: Option<Split>,
    ) -> Result<MotionLibrary> {
        let manifest = Manifest::load(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut lib = MotionLibrary::new(humanoid);
        for e in manifest
            .clips
            .iter()
            .filter(|e| split.is_none_or(|s| s == e.split))
        {
            let clip = Clip::load(&dir.join(&e.path))?;
            lib.add(&e.name, clip, e.split, e.tags.clone());
        }
        Ok(lib)
    }

    pub fn add(&mut self, name: &str, clip: Clip, split: Split, tags: Vec<String>) {
        self.clips.push(LibraryClip {
            name: name.to_string(),
            clip,
            split,
            tags,
        });
    }

    pub fn durations(&self) -> Vec<f64> {
        self.clips.iter().map(|c| c.clip.duration()).collect()
    }

    /// Root position and local rotations of character `ch` of clip `clip` at frame `frame` exactly.
    pub fn frame_pose(
        &self,
        clip: usize,
        ch: usize,
        frame: usize,
    ) -> (Vector3<f64>, [UnitQuaternion<f64>; NUM_BODIES]) {
        let m = &self.clips[clip].clip.characters[ch];
        (m.root(frame), m.rots(frame))
    }

    /// Root position and local rotations of character `ch` of clip `clip` at time `t` s (clamped to the
    /// clip), interpolated between the neighbouring frames.
    pub fn pose_at(
        &self,
        clip: usize,
        ch: usize,
        t: f64,
    ) -> (Vector3<f64>, [UnitQuaternion<f64>; NUM_BODIES]) {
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
        RefFrame::from_poses(
            &self.skeleton,
            self.pose_at(clip, ch, t),
            self.pose_at(clip, ch, ta),
            self.pose_at(clip, ch, tb),
            tb - ta,
        )
    }
}

/// A pose as root position and local rotations (index 0: the root's world rotation).
pub type RootAndLocal = (Vector3<f64>, [UnitQuaternion<f64>; NUM_BODIES]);

impl RefFrame {
    /// The reference frame of pose `now`, with velocities differenced between `before` and `after`,
    /// `dt` s apart (zero velocities when `dt` is 0). Used for clip frames and for the node's streamed
    /// reference (previous and current frame), so both feed the policy the same quantities.
    pub fn from_poses(
        skeleton: &Skeleton,
        now: RootAndLocal,
        before: RootAndLocal,
        after: RootAndLocal,
        dt: f64,
    ) -> RefFrame {
        let (root, local) = now;
        let pose = skeleton.forward(root, &local);
        let (pa, pb) = (
            skeleton.forward(before.0, &before.1),
            skeleton.forward(after.0, &after.1),
        );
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
        }
        // Hinge angles and rates as the simulator defines them: the joint's relative angular velocity
        // in the child frame, mapped through the x-y-z hinge Jacobian.
        for j in 1..NUM_BODIES {
            let p = crate::humanoid::BODY_PARENTS[j].expect("non-root bodies have parents");
            let angles = hinge_angles(&local[j]);
            let omega = frame.body_rot[j].inverse() * (frame.body_angvel[j] - frame.body_angvel[p]);
            let rates = hinge_rates(angles, omega);
            for a in 0..3 {
                frame.hinge_angle[3 * (j - 1) + a] = angles[a];
                frame.hinge_vel[3 * (j - 1) + a] = rates[a];
            }
        }
        frame
    }
}

impl MotionLibrary {
    /// Pick a clip under `strategy` and a start time uniform over its duration (reference state
    /// initialisation); both characters of a pair start from the same frame.
    pub fn sample(
        &self,
        strategy: SamplingStrategy,
        stats: &[ClipStats],
        rng: &mut impl Rng,
    ) -> Result<(usize, f64)> {
        let probs = probabilities(strategy, &self.durations(), stats)?;
        let i = draw(&probs, rng);
        let d = self.clips[i].clip.duration();
        let t = if d > 0.0 {
            rng.random_range(0.0..d)
        } else {
            0.0
        };
        Ok((i, t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn stats(rewards: &[f64]) -> Vec<ClipStats> {
        rewards
            .iter()
            .map(|r| ClipStats {
                success_rate: None,
                mean_reward: Some(*r),
            })
            .collect()
    }

    #[test]
    fn uniform_and_duration_probabilities() {
        let d = [1.0, 2.0, 5.0];
        let s = vec![ClipStats::default(); 3];
        let p = probabilities(SamplingStrategy::Uniform, &d, &s).unwrap();
        assert!(p.iter().all(|x| (x - 1.0 / 3.0).abs() < 1e-12));
        let p = probabilities(SamplingStrategy::Duration, &d, &s).unwrap();
        assert_eq!(p, vec![0.125, 0.25, 0.625]);
    }

    #[test]
    fn success_rate_weights_failures_with_a_floor() {
        let d = [1.0; 4];
        let s: Vec<ClipStats> = [Some(0.0), Some(0.5), Some(1.0), None]
            .iter()
            .map(|r| ClipStats {
                success_rate: *r,
                mean_reward: None,
            })
            .collect();
        let p = probabilities(SamplingStrategy::SuccessRate, &d, &s).unwrap();
        // weights 1, 0.5, 0.01 (floor), 1 (unmeasured = never succeeded)
        let total = 2.51;
        for (got, w) in p.iter().zip([1.0, 0.5, 0.01, 1.0]) {
            assert!((got - w / total).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn softmax_matches_formula_and_temperature_limits() {
        let d = [1.0; 3];
        let r = [0.2, 0.5, 0.9];
        let p = probabilities(
            SamplingStrategy::Softmax { temperature: 0.5 },
            &d,
            &stats(&r),
        )
        .unwrap();
        let e: Vec<f64> = r.iter().map(|x| (-x / 0.5f64).exp()).collect();
        let z: f64 = e.iter().sum();
        for (a, b) in p.iter().zip(&e) {
            assert!((a - b / z).abs() < 1e-12);
        }
        // T -> 0: all mass on the worst-tracked clip (lowest reward), no NaN from overflow.
        let p = probabilities(
            SamplingStrategy::Softmax { temperature: 1e-6 },
            &d,
            &stats(&r),
        )
        .unwrap();
        assert!(
            (p[0] - 1.0).abs() < 1e-12 && p[1] < 1e-12 && p[2] < 1e-12,
            "{p:?}"
        );
        // T -> inf: uniform.
        let p = probabilities(
            SamplingStrategy::Softmax { temperature: 1e9 },
            &d,
            &stats(&r),
        )
        .unwrap();
        assert!(p.iter().all(|x| (x - 1.0 / 3.0).abs() < 1e-8), "{p:?}");
        // Lower reward always more likely at finite T.
        let p = probabilities(
            SamplingStrategy::Softmax { temperature: 0.1 },
            &d,
            &stats(&r),
        )
        .unwrap();
        assert!(p[0] > p[1] && p[1] > p[2]);
    }

    #[test]
    fn bad_temperature_and_empty_library_are_errors() {
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = probabilities(
                SamplingStrategy::Softmax { temperature: t },
                &[1.0],
                &stats(&[0.5]),
            )
            .unwrap_err();
            assert!(e.to_string().contains("temperature"), "{e}");
        }
        assert!(probabilities(SamplingStrategy::Uniform, &[], &[]).is_err());
    }

    #[test]
    fn draws_follow_the_probabilities() {
        let p = [0.1, 0.6, 0.3];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut counts = [0usize; 3];
        let n = 20000;
        for _ in 0..n {
            counts[draw(&p, &mut rng)] += 1;
        }
        for (c, q) in counts.iter().zip(p) {
            let freq = *c as f64 / n as f64;
            // 5 standard deviations of a binomial frequency.
            assert!(
                (freq - q).abs() < 5.0 * (q * (1.0 - q) / n as f64).sqrt(),
                "{counts:?}"
            );
        }
    }
}
