//! Producers of [`Frame`]s from motion: the reference alone (kinematic), the simulation tracking the
//! reference driven by an [`Agent`] with the reference drawn as a ghost, or one of the physics core's
//! scene plans. Contacts come from the characters' shapes ([`ContactFinder`]); with a simulation, the
//! partner contact impulse gives the arrows their force.

use super::contact::ContactFinder;
use super::scene::{Ball, BodyPoses, Caption, CaptionCharacter, Frame};
use crate::error::{Error, Result};
use crate::humanoid::{hinge_rotation, BodyId, Humanoid};
use crate::motion::clip::{CharacterMotion, Clip, ClipMeta};
use crate::motion::dataset::Split;
use crate::motion::library::MotionLibrary;
use crate::sim::scenes::ScenePlan;
use crate::sim::{Character, Pose3d, SimConfig, World};
use crate::task::{Agent, Goals};

/// Reference motion to show or track: per frame, one kinematic pose per character (`a`, then `b`),
/// and the clip they came from, which the simulation tracks through the task's clip player.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub clip: String,
    pub fps: f64,
    pub poses: Vec<Vec<Pose3d>>,
    source: Clip,
}

impl Reference {
    /// A clip's frames: each frame's root position, root rotation (local rotation 0) and local rotations.
    pub fn from_clip(name: &str, clip: Clip) -> Reference {
        let poses = (0..clip.frames())
            .map(|t| {
                clip.characters
                    .iter()
                    .map(|c| {
                        let local_rot = c.rots(t);
                        Pose3d {
                            root_pos: c.root(t),
                            root_rot: local_rot[0],
                            local_rot,
                            velocities: None,
                        }
                    })
                    .collect()
            })
            .collect();
        Reference {
            clip: name.to_string(),
            fps: clip.meta.fps,
            poses,
            source: clip,
        }
    }

    /// Made-up motion (a scene, a test) from poses at `fps`; stored as a clip (single precision) to
    /// be tracked like any clip.
    pub fn from_poses(name: &str, fps: f64, poses: Vec<Vec<Pose3d>>) -> Reference {
        let mut characters = vec![CharacterMotion::default(); poses.first().map_or(0, |f| f.len())];
        for frame in &poses {
            for (m, p) in characters.iter_mut().zip(frame) {
                let mut rots = p.local_rot;
                rots[0] = p.root_rot;
                m.push(p.root_pos, &rots);
            }
        }
        let meta = ClipMeta {
            fps,
            source: name.to_string(),
            licence: String::new(),
            synthetic: true,
            description: String::new(),
            retarget: None,
        };
        Reference {
            clip: name.to_string(),
            fps,
            poses,
            source: Clip { meta, characters },
        }
    }

    /// Frame count > 0, 1 or 2 characters in every frame, positive fps, finite poses.
    pub fn validate(&self) -> Result<()> {
        let err = |msg: String| Error::motion(&self.clip, msg);
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(err(format!(
                "frame rate must be positive, got {}",
                self.fps
            )));
        }
        let n = self.characters();
        if self.poses.is_empty() || !(1..=2).contains(&n) {
            return Err(err(format!(
                "needs at least one frame of 1 or 2 characters, got {} frames of {n}",
                self.poses.len()
            )));
        }
        for (t, frame) in self.poses.iter().enumerate() {
            if frame.len() != n {
                return Err(err(format!(
                    "frame {t} has {} characters, frame 0 has {n}",
                    frame.len()
                )));
            }
            for (c, p) in frame.iter().enumerate() {
                let finite = p.root_pos.iter().all(|v| v.is_finite())
                    && p.root_rot.coords.iter().all(|v| v.is_finite())
                    && p.local_rot
                        .iter()
                        .all(|q| q.coords.iter().all(|v| v.is_finite()));
                if !finite {
                    return Err(err(format!(
                        "frame {t}, character `{}`: non-finite pose",
                        Character::ALL[c].name()
                    )));
                }
            }
        }
        Ok(())
    }

    pub fn characters(&self) -> usize {
        self.poses.first().map_or(0, |f| f.len())
    }

    /// The reference as a one-clip motion library, so the simulation tracks it through the task's own
    /// clip player (interpolated frames with velocities) and goals, as evaluation does.
    pub fn library(&self, h: &Humanoid) -> MotionLibrary {
        let mut lib = MotionLibrary::new(h);
        lib.add(&self.clip, self.source.clone(), Split::Test, Vec::new());
        lib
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
        let err = |msg: String| {
            Error::usage(
                format!("--throw {s}"),
                format!("{msg} (expected TIME,MASS,SPEED,CHARACTER,BODY, e.g. 1.5,3,6,a,Chest)"),
            )
        };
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
        let character = Character::from_name(character)
            .ok_or_else(|| err(format!("unknown character `{character}`; expected a or b")))?;
        let body = BodyId::from_name(body).ok_or_else(|| err(format!("unknown body `{body}`")))?;
        Ok(Throw {
            time,
            mass,
            speed,
            character,
            body,
        })
    }
}

/// Radius of a thrown ball: the simulation makes them water-dense (1000 kg/m^3, `World::throw_object`).
pub fn ball_radius(mass: f64) -> f64 {
    (mass / (1000.0 * 4.0 / 3.0 * std::f64::consts::PI)).cbrt()
}

/// Throw what is due at control step `t`, and every object's ball after the step.
fn throw_due(world: &mut World, throws: &[Throw], t: usize, fps: f64) {
    for th in throws
        .iter()
        .filter(|th| (th.time * fps).round() as usize == t)
    {
        world.throw_object(th.mass, th.speed, th.character, th.body);
    }
}

fn balls(world: &World) -> Vec<Ball> {
    (0..world.objects_thrown())
        .filter_map(|i| world.object(i))
        .map(|o| Ball {
            center: o.pos,
            radius: ball_radius(o.mass),
        })
        .collect()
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
            p.local_rot[BodyId::from_name(body).expect("canonical body").0] =
                hinge_rotation(angles);
        }
        p
    };
    let poses = (0..n)
        .map(|i| {
            let t = i as f64 / fps;
            vec![pose(-0.45, 0.0, t), pose(0.45, std::f64::consts::PI, t)]
        })
        .collect();
    Reference::from_poses("reaching (synthetic)", fps, poses)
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
            let characters: Vec<BodyPoses> = poses
                .iter()
                .enumerate()
                .map(|(c, p)| BodyPoses::from_pose(Character::ALL[c].name(), h, p))
                .collect();
            let contacts = match characters.as_slice() {
                [a, b] => finder.find(a, b, 0.0),
                _ => Vec::new(),
            };
            let caption = caption(
                &reference.clip,
                t as f64 / reference.fps,
                &characters,
                |_| (None, None),
            );
            Frame {
                characters,
                ghosts: Vec::new(),
                contacts,
                objects: Vec::new(),
                caption,
            }
        })
        .collect())
}

/// The simulation tracking `reference` driven by `agent` (a policy, or the reference pose: PD servos
/// unaided) through the task's tracking step, starting on the reference's first frame with its
/// velocities as evaluation starts; the reference is the ghost, the caption carries per-character MPJPE
/// (simulation vs reference) and the routed expert. A single-character clip leaves `b` pinned far away,
/// out of the picture. `throws` are thrown at their times.
pub fn tracked_frames(
    h: &Humanoid,
    cfg: &SimConfig,
    reference: &Reference,
    agent: &mut Agent,
    throws: &[Throw],
) -> Result<Vec<Frame>> {
    reference.validate()?;
    let n = reference.characters();
    let library = reference.library(h);
    let mut world = World::new(h, cfg);
    for (c, frame) in Goals::of_clip(&library, 0, 0.0)
        .frames
        .iter()
        .take(n)
        .enumerate()
    {
        world.set_pose(Character::ALL[c], &frame.sim_pose());
    }
    if n == 1 {
        world.set_pose(
            Character::B,
            &Pose3d::rest(
                nalgebra::Vector3::new(0.0, 100.0, h.rest_positions()[0].z),
                0.0,
            ),
        );
        world.set_root_fixed(Character::B, true);
    }
    let finder = ContactFinder::new(h);
    let mut frames = Vec::with_capacity(reference.poses.len());
    for t in 0..reference.poses.len() {
        if t > 0 {
            throw_due(&mut world, throws, t, reference.fps);
            agent.step(
                &mut world,
                &Goals::of_clip(&library, 0, t as f64 / reference.fps),
            )?;
            if world.nonfinite() {
                return Err(Error::NonFinite {
                    what: reference.clip.clone(),
                    msg: format!(
                        "at frame {t} ({:.2} s); nothing was written",
                        t as f64 / reference.fps
                    ),
                });
            }
        }
        let characters: Vec<BodyPoses> = (0..n)
            .map(|c| {
                BodyPoses::from_state(Character::ALL[c].name(), world.state(Character::ALL[c]))
            })
            .collect();
        let ghosts: Vec<BodyPoses> = reference.poses[t]
            .iter()
            .enumerate()
            .map(|(c, p)| BodyPoses::from_pose(Character::ALL[c].name(), h, p))
            .collect();
        let contacts = match characters.as_slice() {
            [a, b] => finder.find(
                a,
                b,
                world.state(Character::A).partner_contact_impulse * cfg.control_hz,
            ),
            _ => Vec::new(),
        };
        // Routing is shown for progressive experts only (the other architectures have one network).
        let expert = |c: usize| {
            if agent.has_experts() && t > 0 {
                agent.routing(Character::ALL[c]).routed_expert
            } else {
                None
            }
        };
        let caption = caption(
            &reference.clip,
            t as f64 / reference.fps,
            &characters,
            |c| (Some(characters[c].mpjpe_mm(&ghosts[c])), expert(c)),
        );
        frames.push(Frame {
            characters,
            ghosts,
            contacts,
            objects: balls(&world),
            caption,
        });
    }
    Ok(frames)
}

/// One of the physics core's scene plans (`stand`, `push`, `fall`, ...) run in the simulation; the
/// pictures of what the physics alone does, with no reference.
pub fn scene_frames(
    h: &Humanoid,
    cfg: &SimConfig,
    plan: &ScenePlan,
    throws: &[Throw],
) -> Result<Vec<Frame>> {
    let mut world = World::new(h, cfg);
    for c in Character::ALL {
        world.set_pose(c, &plan.initial[c.index()].to_pose());
        world.set_root_fixed(c, plan.pinned);
    }
    for (c, body, kp, kd) in &plan.gains {
        let ch = Character::from_name(c).ok_or_else(|| {
            Error::motion(
                format!("scene `{}`", plan.name),
                format!("unknown character `{c}`"),
            )
        })?;
        let b = BodyId::from_name(body).ok_or_else(|| {
            Error::motion(
                format!("scene `{}`", plan.name),
                format!("unknown body `{body}`"),
            )
        })?;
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
                return Err(Error::NonFinite {
                    what: format!("scene `{}`", plan.name),
                    msg: format!("at step {t}"),
                });
            }
        }
        let characters: Vec<BodyPoses> = Character::ALL
            .iter()
            .map(|c| BodyPoses::from_state(c.name(), world.state(*c)))
            .collect();
        let contacts = finder.find(
            &characters[0],
            &characters[1],
            world.state(Character::A).partner_contact_impulse * cfg.control_hz,
        );
        let caption = caption(&plan.name, world.time(), &characters, |_| (None, None));
        frames.push(Frame {
            characters,
            ghosts: Vec::new(),
            contacts,
            objects: balls(&world),
            caption,
        });
    }
    Ok(frames)
}

fn caption(
    clip: &str,
    time: f64,
    characters: &[BodyPoses],
    figures: impl Fn(usize) -> (Option<f64>, Option<usize>),
) -> Caption {
    Caption {
        clip: clip.to_string(),
        time,
        characters: characters
            .iter()
            .enumerate()
            .map(|(c, ch)| {
                let (mpjpe_mm, expert) = figures(c);
                CaptionCharacter {
                    name: ch.name.clone(),
                    mpjpe_mm,
                    expert,
                }
            })
            .collect(),
    }
}
