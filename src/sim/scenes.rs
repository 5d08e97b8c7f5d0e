//! Test and benchmark scenes, as data: the same [`ScenePlan`] runs in our rapier world and (through
//! `scripts/mujoco_scenes.py`) in MuJoCo on the exported MJCF, and both trajectories are scored by the
//! same functions here.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Character, Pose3d, SimConfig, World};
use crate::humanoid::{hinge_rotation, BodyId, Humanoid, NUM_BODIES, NUM_DOFS};

/// A scene: initial poses, gain overrides and a PD-target sequence for both characters.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScenePlan {
    pub name: String,
    /// Both pelvises fixed in space.
    pub pinned: bool,
    /// Per character: root position, root rotation (x, y, z, w), 69 initial hinge angles.
    pub initial: [InitialPose; 2],
    /// (character, body name, kp, kd): joints whose gains differ from the description's.
    pub gains: Vec<(String, String, f64, f64)>,
    /// PD targets per control step: `targets[t][c]` has 69 angles.
    pub targets: Vec<[Vec<f64>; 2]>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct InitialPose {
    pub root_pos: [f64; 3],
    pub root_quat_xyzw: [f64; 4],
    pub hinges: Vec<f64>,
}

/// What one engine did with a plan, sampled after every control step.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Trajectory {
    /// `hinges[t][c]`: 69 hinge angles.
    pub hinges: Vec<[Vec<f64>; 2]>,
    /// `root_pos[t][c]`.
    pub root_pos: Vec<[[f64; 3]; 2]>,
    /// `head_z[t][c]`: height of the head joint.
    pub head_z: Vec<[f64; 2]>,
    /// Wall time of the stepping loop, s (targets in, step, state out).
    pub wall_s: f64,
    /// Rapier only: largest joint gap seen, m.
    #[serde(default)]
    pub joint_gap_max: f64,
    /// Rapier only: sum of partner contact impulses, N s.
    #[serde(default)]
    pub partner_impulse: f64,
    /// Count of control steps with a non-finite state.
    #[serde(default)]
    pub nonfinite: usize,
}

const CONTROL_HZ: f64 = 30.0;

fn rest_initial(humanoid: &Humanoid, x: f64, yaw: f64, z: Option<f64>) -> InitialPose {
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        .into_inner()
        .coords;
    let root_z = z.unwrap_or(humanoid.rest_positions()[0].z);
    InitialPose {
        root_pos: [x, 0.0, root_z],
        root_quat_xyzw: [q.x, q.y, q.z, q.w],
        hinges: vec![0.0; NUM_DOFS],
    }
}

fn facing_pair(humanoid: &Humanoid, separation: f64, z: Option<f64>) -> [InitialPose; 2] {
    [
        rest_initial(humanoid, -separation / 2.0, 0.0, z),
        rest_initial(humanoid, separation / 2.0, std::f64::consts::PI, z),
    ]
}

/// Largest |y| hinge target in the pinned scene, rad: near y = +-pi/2 the x and z hinges of a rotation
/// are not separable (gimbal lock), so a hinge error read back from a rapier rotation would be
/// ill-defined there, while MuJoCo keeps hinge coordinates. Rotation-angle errors have no such issue.
pub const PINNED_Y_MAX: f64 = 1.2;

/// Pelvis fixed 1.3 m up (feet clear of the ground), random PD targets inside the joint limits
/// (uniform over the middle 60% of each range, |y| <= [`PINNED_Y_MAX`]) held for 1 s each.
pub fn pinned(humanoid: &Humanoid, holds: usize, seed: u64) -> ScenePlan {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let limits = humanoid.dof_limits();
    let steps_per_hold = CONTROL_HZ as usize;
    let mut targets = Vec::new();
    for _ in 0..holds {
        let mut both: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        for t in both.iter_mut() {
            *t = limits
                .iter()
                .enumerate()
                .map(|(d, [lo, hi])| {
                    let v = lo + (hi - lo) * rng.random_range(0.2..0.8);
                    if d % 3 == 1 {
                        v.clamp(-PINNED_Y_MAX, PINNED_Y_MAX)
                    } else {
                        v
                    }
                })
                .collect();
        }
        for _ in 0..steps_per_hold {
            targets.push(both.clone());
        }
    }
    ScenePlan {
        name: "pinned".into(),
        pinned: true,
        initial: facing_pair(humanoid, 2.0, Some(1.3)),
        gains: vec![],
        targets,
    }
}

/// Both characters standing 1 m apart with PD targets at the rest pose (no balance controller).
pub fn stand(humanoid: &Humanoid, seconds: f64) -> ScenePlan {
    let n = (seconds * CONTROL_HZ) as usize;
    ScenePlan {
        name: "stand".into(),
        pinned: false,
        initial: facing_pair(humanoid, 1.0, None),
        gains: vec![],
        targets: vec![[vec![0.0; NUM_DOFS], vec![0.0; NUM_DOFS]]; n],
    }
}

/// 0.5 m apart, facing; after 0.2 s both swing their arms forward (shoulder z to +-80 degrees), so the
/// arms collide and push on the partner.
pub fn push(humanoid: &Humanoid, seconds: f64) -> ScenePlan {
    let n = (seconds * CONTROL_HZ) as usize;
    let mut forward = vec![0.0; NUM_DOFS];
    let l = BodyId::from_name("L_Shoulder")
        .and_then(|b| b.dofs())
        .expect("canonical body");
    let r = BodyId::from_name("R_Shoulder")
        .and_then(|b| b.dofs())
        .expect("canonical body");
    forward[l[2].0] = -1.4;
    forward[r[2].0] = 1.4;
    let targets = (0..n)
        .map(|t| {
            if t < 6 {
                [vec![0.0; NUM_DOFS], vec![0.0; NUM_DOFS]]
            } else {
                [forward.clone(), forward.clone()]
            }
        })
        .collect();
    ScenePlan {
        name: "push".into(),
        pinned: false,
        initial: facing_pair(humanoid, 0.5, None),
        gains: vec![],
        targets,
    }
}

/// Damping of the free shoulder in the swing scene, N m s/rad: small, so the swing decays measurably.
pub const SWING_DAMPING: f64 = 0.3;

/// Start of the swing, rad of R_Shoulder_x: 0.6 rad short of hanging straight down (pi/2), so the arm
/// swings 0.6 rad either side of vertical, clear of the joint limits.
pub const SWING_START: f64 = std::f64::consts::FRAC_PI_2 - 0.6;

/// Pelvis pinned, every joint held at the T-pose except the right shoulder, which is free (kp = 0,
/// light damping): the arm, released at [`SWING_START`], swings as a pendulum for 6 s.
pub fn swing(humanoid: &Humanoid) -> ScenePlan {
    let n = (6.0 * CONTROL_HZ) as usize;
    let gains = Character::ALL
        .iter()
        .map(|c| {
            (
                c.name().to_string(),
                "R_Shoulder".to_string(),
                0.0,
                SWING_DAMPING,
            )
        })
        .collect();
    let mut initial = facing_pair(humanoid, 2.0, Some(1.3));
    let dof = swing_dof();
    let mut targets = vec![0.0; NUM_DOFS];
    targets[dof] = SWING_START;
    for pose in initial.iter_mut() {
        pose.hinges[dof] = SWING_START;
    }
    ScenePlan {
        name: "swing".into(),
        pinned: true,
        initial,
        gains,
        targets: vec![[targets.clone(), targets]; n],
    }
}

fn swing_dof() -> usize {
    BodyId::from_name("R_Shoulder")
        .and_then(|b| b.dofs())
        .expect("canonical body")[0]
        .0
}

/// Tilt of the falling character, rad: pitched forward about the toe tips (past the ~0.2 rad at which
/// the centre of mass is over them) and released with PD holding the rest pose, it falls like a stiff body.
pub const FALL_TILT: f64 = 0.5;

/// Both characters, 3 m apart, start pitched forward by [`FALL_TILT`] about their toe tips and fall.
pub fn fall(humanoid: &Humanoid) -> ScenePlan {
    let n = (4.0 * CONTROL_HZ) as usize;
    let initial = [0usize, 1].map(|i| {
        let (x, yaw) = if i == 0 {
            (-1.5, 0.0)
        } else {
            (1.5, std::f64::consts::PI)
        };
        let yaw_q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FALL_TILT);
        let rot = yaw_q * tilt;
        // Pivot: the front bottom edge of the toes in the rest pose.
        let rest = humanoid.rest_positions();
        let toe = BodyId::from_name("L_Toe").expect("canonical body").0;
        let pivot = Vector3::new(rest[toe].x + 0.06, 0.0, 0.0);
        let root_rest = rest[0].coords;
        let root = yaw_q * (pivot + tilt * (root_rest - pivot)) + Vector3::new(x, 0.0, 0.0);
        let q = rot.into_inner().coords;
        InitialPose {
            root_pos: [root.x, root.y, root.z],
            root_quat_xyzw: [q.x, q.y, q.z, q.w],
            hinges: vec![0.0; NUM_DOFS],
        }
    });
    ScenePlan {
        name: "fall".into(),
        pinned: false,
        initial,
        gains: vec![],
        targets: vec![[vec![0.0; NUM_DOFS], vec![0.0; NUM_DOFS]]; n],
    }
}

impl InitialPose {
    pub fn to_pose(&self) -> Pose3d {
        let [x, y, z, w] = self.root_quat_xyzw;
        let mut local_rot = [UnitQuaternion::identity(); NUM_BODIES];
        for b in BodyId::all().skip(1) {
            let d = b.dofs().expect("non-root");
            local_rot[b.0] = hinge_rotation([
                self.hinges[d[0].0],
                self.hinges[d[1].0],
                self.hinges[d[2].0],
            ]);
        }
        Pose3d {
            root_pos: Vector3::from(self.root_pos),
            root_rot: UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z)),
            local_rot,
            velocities: None,
        }
    }
}

/// Run a plan in our rapier world.
pub fn run_rapier(humanoid: &Humanoid, cfg: &SimConfig, plan: &ScenePlan) -> Trajectory {
    let mut world = World::new(humanoid, cfg);
    for c in Character::ALL {
        world.set_pose(c, &plan.initial[c.index()].to_pose());
        world.set_root_fixed(c, plan.pinned);
    }
    for (c, body, kp, kd) in &plan.gains {
        let c = Character::from_name(c).expect("plan names a character");
        world.set_joint_gains(
            c,
            BodyId::from_name(body).expect("plan names a body"),
            *kp,
            *kd,
        );
    }
    let head = BodyId::from_name("Head").expect("canonical body").0;
    let mut traj = Trajectory::default();
    let start = Instant::now();
    for targets in &plan.targets {
        for c in Character::ALL {
            world.set_pd_targets(c, &targets[c.index()]);
        }
        world.step_control();
        let s = [world.state(Character::A), world.state(Character::B)];
        traj.hinges
            .push([s[0].hinge_angle.to_vec(), s[1].hinge_angle.to_vec()]);
        traj.root_pos
            .push([0, 1].map(|i| s[i].body_pos[0].coords.into()));
        traj.head_z
            .push([s[0].body_pos[head].z, s[1].body_pos[head].z]);
        traj.joint_gap_max = traj
            .joint_gap_max
            .max(s[0].joint_gap_max)
            .max(s[1].joint_gap_max);
        traj.partner_impulse += s[0].partner_contact_impulse;
        traj.nonfinite += world.nonfinite() as usize;
    }
    traj.wall_s = start.elapsed().as_secs_f64();
    traj
}

/// The settled samples of a pinned plan: (step, targets) in the second half of every 1 s hold.
fn settled(plan: &ScenePlan) -> impl Iterator<Item = (usize, &[Vec<f64>; 2])> {
    let hold = CONTROL_HZ as usize;
    plan.targets
        .iter()
        .enumerate()
        .filter(move |(t, _)| t % hold >= hold / 2)
}

/// Mean |hinge - target| over both characters and all DoFs, over the second half of every 1 s hold
/// (the settled part), rad.
pub fn pd_error(plan: &ScenePlan, traj: &Trajectory) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (t, targets) in settled(plan) {
        for c in 0..2 {
            for (q, target) in traj.hinges[t][c].iter().zip(&targets[c]) {
                sum += (q - target).abs();
                n += 1;
            }
        }
    }
    sum / n.max(1) as f64
}

/// Mean rotation angle between each joint's actual and target local rotation, over the same samples
/// as [`pd_error`], rad. Independent of how a rotation is split into hinge angles.
pub fn pd_rotation_error(plan: &ScenePlan, traj: &Trajectory) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (t, targets) in settled(plan) {
        for c in 0..2 {
            for j in 0..NUM_BODIES - 1 {
                let q = &traj.hinges[t][c][3 * j..3 * j + 3];
                let target = &targets[c][3 * j..3 * j + 3];
                let actual = hinge_rotation([q[0], q[1], q[2]]);
                let wanted = hinge_rotation([target[0], target[1], target[2]]);
                sum += actual.angle_to(&wanted);
                n += 1;
            }
        }
    }
    sum / n.max(1) as f64
}

/// Largest hinge error at the last step of any hold, rad.
pub fn pd_error_max(plan: &ScenePlan, traj: &Trajectory) -> f64 {
    let hold = CONTROL_HZ as usize;
    let mut worst: f64 = 0.0;
    for (t, targets) in plan.targets.iter().enumerate() {
        if t % hold == hold - 1 {
            for c in 0..2 {
                for (q, target) in traj.hinges[t][c].iter().zip(&targets[c]) {
                    worst = worst.max((q - target).abs());
                }
            }
        }
    }
    worst
}

/// Swing figures of character `a`'s right shoulder x hinge: (period s, decay = second swing amplitude /
/// first swing amplitude).
pub fn swing_figures(plan: &ScenePlan, traj: &Trajectory) -> (f64, f64) {
    let dof = swing_dof();
    // The release (zero velocity) is the first extremum; samples follow every control step.
    let x: Vec<f64> = std::iter::once(plan.initial[0].hinges[dof])
        .chain(traj.hinges.iter().map(|h| h[0][dof]))
        .collect();
    // Extrema by sign change of the finite difference, refined with a parabola through 3 samples.
    let mut extrema: Vec<(f64, f64)> = vec![(0.0, x[0])];
    for t in 1..x.len().saturating_sub(1) {
        let (a, b, c) = (x[t - 1], x[t], x[t + 1]);
        if (b - a) * (c - b) < 0.0 || (b - a != 0.0 && c == b) {
            let denom = a - 2.0 * b + c;
            let off = if denom.abs() > 1e-12 {
                0.5 * (a - c) / denom
            } else {
                0.0
            };
            extrema.push(((t as f64 + off) / CONTROL_HZ, b - 0.25 * (a - c) * off));
        }
    }
    // Extrema alternate sides: release, far turn, back turn. One period spans three of them.
    if extrema.len() < 3 {
        return (f64::NAN, f64::NAN);
    }
    let period = extrema[2].0 - extrema[0].0;
    let swing1 = (extrema[1].1 - extrema[0].1).abs();
    let swing2 = (extrema[2].1 - extrema[1].1).abs();
    (period, swing2 / swing1)
}

/// Time until character `a`'s head joint is below 0.8 m, s, linearly interpolated between control
/// steps (NaN if it never is).
pub fn fall_time(humanoid: &Humanoid, plan: &ScenePlan, traj: &Trajectory) -> f64 {
    const LEVEL: f64 = 0.8;
    let head = BodyId::from_name("Head").expect("canonical body").0;
    let head0 = plan.initial[0].to_pose().world_frames(humanoid).0[head].z;
    let z: Vec<f64> = std::iter::once(head0)
        .chain(traj.head_z.iter().map(|z| z[0]))
        .collect();
    for t in 1..z.len() {
        if z[t] < LEVEL {
            let frac = (z[t - 1] - LEVEL) / (z[t - 1] - z[t]);
            return (t as f64 - 1.0 + frac) / CONTROL_HZ;
        }
    }
    f64::NAN
}

/// Whether both pelvises are above 0.8 m at the end.
pub fn both_up(traj: &Trajectory) -> bool {
    traj.root_pos
        .last()
        .map(|p| p[0][2] > 0.8 && p[1][2] > 0.8)
        .unwrap_or(false)
}
