//! Producers of [`Frame`]s from motion: the reference alone (kinematic), the simulation tracking the
//! reference under a [`Controller`] with the reference drawn as a ghost, or one of the physics core's
//! scene plans. Contacts come from the characters' shapes ([`ContactFinder`]); with a simulation, the
//! partner contact impulse gives the arrows their force.

use super::contact::ContactFinder;
use super::scene::{Ball, BodyPoses, Caption, CaptionCharacter, Frame};
use crate::error::{Error, Result};
use crate::humanoid::{hinge_angles, hinge_rotation, BodyId, Humanoid, NUM_DOFS};
use crate::sim::scenes::ScenePlan;
use crate::sim::{Character, Pose3d, SimConfig, World};

/// Reference motion to show or track: per frame, one kinematic pose per character (`a`, then `b`).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub clip: String,
    pub fps: f64,
    pub poses: Vec<Vec<Pose3d>>,
}

impl Reference {
    /// Frame count > 0, 1 or 2 characters in every frame, positive fps, finite poses.
    pub fn validate(&self) -> Result<()> {
        let err = |msg: String| Error::Other(format!("{}: {msg}", self.clip));
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(err(format!("frame rate must be positive, got {}", self.fps)));
        }
        let n = self.characters();
        if self.poses.is_empty() || !(1..=2).contains(&n) {
            return Err(err(format!("needs at least one frame of 1 or 2 characters, got {} frames of {n}", self.poses.len())));
        }
        for (t, frame) in self.poses.iter().enumerate() {
            if frame.len() != n {
                return Err(err(format!("frame {t} has {} characters, frame 0 has {n}", frame.len())));
            }
            for (c, p) in frame.iter().enumerate() {
                let finite = p.root_pos.iter().all(|v| v.is_finite())
                    && p.root_rot.coords.iter().all(|v| v.is_finite())
                    && p.local_rot.iter().all(|q| q.coords.iter().all(|v| v.is_finite()));
                if !finite {
                    return Err(err(format!("frame {t}, character `{}`: non-finite pose", Character::ALL[c].name())));
                }
            }
        }
        Ok(())
    }

    pub fn characters(&self) -> usize {
        self.poses.first().map_or(0, |f| f.len())
    }
}

/// A ball thrown at a character during a rollout: at `time` (s), `mass` (kg) at `speed` (m/s), aimed at
/// `body` of `character` (the simulation's `throw_object`). Written `TIME,MASS,SPEED,CHARACTER,BODY`,
/// for example `1.5,3,6,a,Chest`.
#[derive(Clone, Debug, PartialEq)]
pub struct Throw {
    pub time: f64,
    pub mass: f64,
    pub speed: f64,
    pub character: Character,
    pub body: BodyId,
}

impl std::str::FromStr for Throw {
    type Err = Error;
    fn from_str(s: &str) -> Result<Throw> {
        let err = |msg: String| Error::Other(format!("throw `{s}`: {msg} (expected TIME,MASS,SPEED,CHARACTER,BODY, e.g. 1.5,3,6,a,Chest)"));
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [time, mass, speed, character, body] = parts.as_slice() else {
            return Err(err(format!("{} fields", parts.len())));
        };
        let num = |v: &str, what: &str| -> Result<f64> {
            match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
                _ => Err(err(format!("{what} must be a number >= 0, got `{v}`"))),
            }
        };
        let (time, mass, speed) = (num(time, "time")?, num(mass, "mass")?, num(speed, "speed")?);
        if mass <= 0.0 || speed <= 0.0 {
            return Err(err("mass and speed must be positive".into()));
        }
        let character = Character::from_name(character).ok_or_else(|| err(format!("unknown character `{character}`; expected a or b")))?;
        let body = BodyId::from_name(body).ok_or_else(|| err(format!("unknown body `{body}`")))?;
        Ok(Throw { time, mass, speed, character, body })
    }
}

/// Radius of a thrown ball: the simulation makes them water-dense (1000 kg/m^3, `World::throw_object`).
pub fn ball_radius(mass: f64) -> f64 {
    (mass / (1000.0 * 4.0 / 3.0 * std::f64::consts::PI)).cbrt()
}

/// Throw what is due at control step `t`, and every object's ball after the step.
fn throw_due(world: &mut World, throws: &[Throw], t: usize, fps: f64) {
    for th in throws.iter().filter(|th| (th.time * fps).round() as usize == t) {
        world.throw_object(th.mass, th.speed, th.character, th.body);
    }
}

fn balls(world: &World) -> Vec<Ball> {
    (0..world.objects_thrown())
        .filter_map(|i| world.object(i))
        .map(|o| Ball { center: o.pos, radius: ball_radius(o.mass) })
        .collect()
}

/// Chooses PD targets each control step. [`ReferencePd`] is the no-policy baseline;
/// [`super::tracking::PolicyController`] runs a trained policy.
pub trait Controller {
    /// Targets (69 hinge angles per simulated character) for the step that should reach reference
    /// frame `frame`, and the expert routed per character (`None` where the controller has no experts).
    fn act(&mut self, world: &World, frame: usize, targets: &mut [[f64; NUM_DOFS]], experts: &mut [Option<usize>]) -> Result<()>;
    /// Where the characters start, with velocities, when the controller knows better than the
    /// reference's first pose (which has none): a policy starts as in training and evaluation.
    fn start_poses(&self) -> Option<Vec<Pose3d>> {
        None
    }
}

/// No policy: every hinge's PD target is the reference's own angle, i.e. what the servos do unaided.
pub struct ReferencePd {
    hinges: Vec<Vec<[f64; NUM_DOFS]>>,
}

impl ReferencePd {
    pub fn new(reference: &Reference) -> ReferencePd {
        ReferencePd { hinges: reference.poses.iter().map(|f| f.iter().map(pose_hinges).collect()).collect() }
    }
}

impl Controller for ReferencePd {
    fn act(&mut self, _world: &World, frame: usize, targets: &mut [[f64; NUM_DOFS]], experts: &mut [Option<usize>]) -> Result<()> {
        let goal = self.hinges.get(frame).ok_or_else(|| Error::Other(format!("no reference frame {frame}")))?;
        for (c, h) in goal.iter().enumerate() {
            targets[c] = *h;
            experts[c] = None;
        }
        Ok(())
    }
}

/// The 69 hinge angles of a pose's local rotations.
pub fn pose_hinges(pose: &Pose3d) -> [f64; NUM_DOFS] {
    let mut out = [0.0; NUM_DOFS];
    for b in BodyId::all().skip(1) {
        let a = hinge_angles(&pose.local_rot[b.0]);
        for (k, d) in b.dofs().expect("non-root bodies have joints").iter().enumerate() {
            out[d.0] = a[k];
        }
    }
    out
}

/// A reaching exchange: both characters 0.9 m apart swing the right arm forward and back (period 2 s)
/// and bend the knees a little; kinematic, at `fps`.
pub fn reaching_reference(h: &Humanoid, seconds: f64, fps: f64) -> Reference {
    let z = h.rest_positions()[0].z - 0.03;
    let n = (seconds * fps).round() as usize;
    let pose = |x: f64, yaw: f64, t: f64| {
        let s = (std::f64::consts::PI * t).sin();
        let mut p = Pose3d::rest(nalgebra::Vector3::new(x, 0.0, z), yaw);
        for (body, angles) in [
            ("R_Shoulder", [0.0, 0.2, 0.7 + 0.5 * s]),
            ("R_Elbow", [0.0, 0.0, 0.4 - 0.3 * s]),
            ("L_Shoulder", [-1.2, 0.0, 0.0]),
            ("L_Hip", [0.0, -0.15 - 0.05 * s, 0.0]),
            ("R_Hip", [0.0, -0.15 - 0.05 * s, 0.0]),
            ("L_Knee", [0.0, 0.3 + 0.1 * s, 0.0]),
            ("R_Knee", [0.0, 0.3 + 0.1 * s, 0.0]),
        ] {
            p.local_rot[BodyId::from_name(body).expect("canonical body").0] = hinge_rotation(angles);
        }
        p
    };
    let poses = (0..n)
        .map(|i| {
            let t = i as f64 / fps;
            vec![pose(-0.45, 0.0, t), pose(0.45, std::f64::consts::PI, t)]
        })
        .collect();
    Reference { clip: "reaching (synthetic)".into(), fps, poses }
}

/// The reference alone, drawn solid, with contacts where its characters touch.
pub fn reference_frames(h: &Humanoid, reference: &Reference) -> Result<Vec<Frame>> {
    reference.validate()?;
    let finder = ContactFinder::new(h);
    Ok(reference
        .poses
        .iter()
        .enumerate()
        .map(|(t, poses)| {
            let characters: Vec<BodyPoses> =
                poses.iter().enumerate().map(|(c, p)| BodyPoses::from_pose(Character::ALL[c].name(), h, p)).collect();
            let contacts = match characters.as_slice() {
                [a, b] => finder.find(a, b, 0.0),
                _ => Vec::new(),
            };
            let caption = caption(&reference.clip, t as f64 / reference.fps, &characters, |_| (None, None));
            Frame { characters, ghosts: Vec::new(), contacts, objects: Vec::new(), caption }
        })
        .collect())
}

/// The simulation tracking `reference` under `controller`, starting from the reference's first frame;
/// the reference is the ghost, the caption carries per-character MPJPE (simulation vs reference) and the
/// routed expert. A single-character clip leaves `b` pinned far away, out of the picture. `throws` are
/// thrown at their times.
pub fn tracked_frames(h: &Humanoid, cfg: &SimConfig, reference: &Reference, controller: &mut dyn Controller, throws: &[Throw]) -> Result<Vec<Frame>> {
    reference.validate()?;
    let n = reference.characters();
    let mut world = World::new(h, cfg);
    let start = controller.start_poses().unwrap_or_else(|| reference.poses[0].clone());
    for (c, pose) in start.iter().take(n).enumerate() {
        world.set_pose(Character::ALL[c], pose);
    }
    if n == 1 {
        world.set_pose(Character::B, &Pose3d::rest(nalgebra::Vector3::new(0.0, 100.0, h.rest_positions()[0].z), 0.0));
        world.set_root_fixed(Character::B, true);
    }
    let finder = ContactFinder::new(h);
    let mut targets = vec![[0.0; NUM_DOFS]; n];
    let mut experts = vec![None; n];
    let mut frames = Vec::with_capacity(reference.poses.len());
    for t in 0..reference.poses.len() {
        if t > 0 {
            controller.act(&world, t, &mut targets, &mut experts)?;
            for (ch, angles) in Character::ALL.iter().zip(&targets) {
                world.set_pd_targets(*ch, angles);
            }
            throw_due(&mut world, throws, t, reference.fps);
            world.step_control();
            if world.nonfinite() {
                return Err(Error::Other(format!(
                    "{}: the simulation went non-finite at frame {t} ({:.2} s); nothing was written",
                    reference.clip,
                    t as f64 / reference.fps
                )));
            }
        }
        let characters: Vec<BodyPoses> =
            (0..n).map(|c| BodyPoses::from_state(Character::ALL[c].name(), world.state(Character::ALL[c]))).collect();
        let ghosts: Vec<BodyPoses> =
            reference.poses[t].iter().enumerate().map(|(c, p)| BodyPoses::from_pose(Character::ALL[c].name(), h, p)).collect();
        let contacts = match characters.as_slice() {
            [a, b] => finder.find(a, b, world.state(Character::A).partner_contact_impulse * cfg.control_hz),
            _ => Vec::new(),
        };
        let caption = caption(&reference.clip, t as f64 / reference.fps, &characters, |c| {
            (Some(characters[c].mpjpe_mm(&ghosts[c])), experts[c])
        });
        frames.push(Frame { characters, ghosts, contacts, objects: balls(&world), caption });
    }
    Ok(frames)
}

/// One of the physics core's scene plans (`stand`, `push`, `fall`, ...) run in the simulation; the
/// pictures of what the physics alone does, with no reference.
pub fn scene_frames(h: &Humanoid, cfg: &SimConfig, plan: &ScenePlan, throws: &[Throw]) -> Result<Vec<Frame>> {
    let mut world = World::new(h, cfg);
    for c in Character::ALL {
        world.set_pose(c, &plan.initial[c.index()].to_pose());
        world.set_root_fixed(c, plan.pinned);
    }
    for (c, body, kp, kd) in &plan.gains {
        let ch = Character::from_name(c).ok_or_else(|| Error::Other(format!("scene `{}`: unknown character `{c}`", plan.name)))?;
        let b = BodyId::from_name(body).ok_or_else(|| Error::Other(format!("scene `{}`: unknown body `{body}`", plan.name)))?;
        world.set_joint_gains(ch, b, *kp, *kd);
    }
    let finder = ContactFinder::new(h);
    let mut frames = Vec::with_capacity(plan.targets.len() + 1);
    for t in 0..=plan.targets.len() {
        if t > 0 {
            for c in Character::ALL {
                world.set_pd_targets(c, &plan.targets[t - 1][c.index()]);
            }
            throw_due(&mut world, throws, t, cfg.control_hz);
            world.step_control();
            if world.nonfinite() {
                return Err(Error::Other(format!("scene `{}`: the simulation went non-finite at step {t}", plan.name)));
            }
        }
        let characters: Vec<BodyPoses> = Character::ALL.iter().map(|c| BodyPoses::from_state(c.name(), world.state(*c))).collect();
        let contacts = finder.find(&characters[0], &characters[1], world.state(Character::A).partner_contact_impulse * cfg.control_hz);
        let caption = caption(&plan.name, world.time(), &characters, |_| (None, None));
        frames.push(Frame { characters, ghosts: Vec::new(), contacts, objects: balls(&world), caption });
    }
    Ok(frames)
}

fn caption(clip: &str, time: f64, characters: &[BodyPoses], figures: impl Fn(usize) -> (Option<f64>, Option<usize>)) -> Caption {
    Caption {
        clip: clip.to_string(),
        time,
        characters: characters
            .iter()
            .enumerate()
            .map(|(c, ch)| {
                let (mpjpe_mm, expert) = figures(c);
                CaptionCharacter { name: ch.name.clone(), mpjpe_mm, expert }
            })
            .collect(),
    }
}
