//! `duet-train render`: pick the producer (a clip, a physics scene; kinematic, PD-tracked or under a
//! policy), check everything that can be checked before the work starts, then render.

use std::path::PathBuf;
use std::time::Instant;

use super::rollout::{
    reaching_reference, reference_frames, scene_frames, tracked_frames, Reference, Throw,
};
use super::{render_clip, CameraKind, Output, RenderOptions, RenderReport};
use crate::error::{Error, Result};
use crate::humanoid::Humanoid;
use crate::motion::Clip;
use crate::sim::{scenes, SimConfig};
use crate::task::Agent;

/// What to show.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A motion clip (safetensors, docs/design.md section 7).
    Motion(PathBuf),
    /// A built-in scene, `seconds` long where the scene takes a length: the physics core's `stand`,
    /// `push`, `fall`, `swing` (simulation only, no reference), or `reaching`, a synthetic reference
    /// (shown kinematic, or tracked with `--pd`).
    Scene { name: String, seconds: f64 },
}

/// Scene names `--scene` accepts.
pub const SCENES: [&str; 5] = ["stand", "push", "fall", "swing", "reaching"];

#[derive(Clone, Debug, PartialEq)]
pub struct RenderCommand {
    pub source: Source,
    /// A trained policy directory tracking the clip in the simulation (the reference becomes the ghost).
    pub policy: Option<PathBuf>,
    /// Track the clip in the simulation with plain PD servos on the reference angles (no policy).
    pub pd: bool,
    pub out: PathBuf,
    pub camera: String,
    pub filmstrip: Option<usize>,
    /// Time of the frame a single PNG shows, s.
    pub at: f64,
    /// Balls thrown at the characters (needs the simulation: a physics scene, `--pd` or `--policy`).
    pub throws: Vec<Throw>,
    pub options: RenderOptions,
}

/// The report of a render, plus how long producing the frames took.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandReport {
    pub produce_s: f64,
    pub render: RenderReport,
}

impl RenderCommand {
    pub fn run(&self, humanoid: &Humanoid, sim: &SimConfig) -> Result<CommandReport> {
        // Everything cheap first, so a bad flag never costs a rollout.
        let camera: CameraKind = self.camera.parse()?;
        let output = Output::from_path(&self.out, self.filmstrip)?;
        output.check_writable()?;
        self.options.validate()?;
        if !(self.at.is_finite() && self.at >= 0.0) {
            return Err(Error::usage(
                "--at",
                format!("must be a time >= 0 s, got {}", self.at),
            ));
        }
        let t = Instant::now();
        let (frames, fps) = match &self.source {
            Source::Scene { name, seconds } if name == "reaching" => {
                let reference = reaching_reference(humanoid, *seconds, sim.control_hz);
                (self.frames_of(humanoid, sim, &reference)?, reference.fps)
            }
            Source::Scene { name, seconds } => {
                if self.policy.is_some() || self.pd {
                    return Err(Error::usage(
                        "--scene",
                        format!(
                            "`{name}` has no reference to track; --policy and --pd need --motion"
                        ),
                    ));
                }
                let plan = match name.as_str() {
                    "stand" => scenes::stand(humanoid, *seconds),
                    "push" => scenes::push(humanoid, *seconds),
                    "fall" => scenes::fall(humanoid),
                    "swing" => scenes::swing(humanoid),
                    other => {
                        return Err(Error::usage(
                            "--scene",
                            format!(
                                "unknown scene `{other}`; expected one of: {}",
                                SCENES.join(", ")
                            ),
                        ))
                    }
                };
                (
                    scene_frames(humanoid, sim, &plan, &self.throws)?,
                    sim.control_hz,
                )
            }
            Source::Motion(path) => {
                let reference = load_reference(path)?;
                if let Some(dir) = &self.policy {
                    if self.pd {
                        return Err(Error::usage(
                            "--policy",
                            "give either --policy or --pd, not both",
                        ));
                    }
                    // The policy is refused here, before any simulation, when its humanoid is not the
                    // one the clip is rendered and simulated with.
                    let mut agent = crate::train_config::load_agent(dir, humanoid)?;
                    (
                        tracked_frames(humanoid, sim, &reference, &mut agent, &self.throws)?,
                        reference.fps,
                    )
                } else {
                    (self.frames_of(humanoid, sim, &reference)?, reference.fps)
                }
            }
        };
        let produce_s = t.elapsed().as_secs_f64();
        let single = ((self.at * fps).round() as usize).min(frames.len().saturating_sub(1));
        let render = render_clip(
            humanoid,
            &frames,
            fps,
            camera,
            self.options,
            &output,
            single,
        )?;
        Ok(CommandReport { produce_s, render })
    }

    /// A reference shown kinematic or tracked by PD servos.
    fn frames_of(
        &self,
        humanoid: &Humanoid,
        sim: &SimConfig,
        reference: &Reference,
    ) -> Result<Vec<super::Frame>> {
        if self.policy.is_some() {
            return Err(Error::usage(
                "--policy",
                format!("needs a clip (--motion), not {}", reference.clip),
            ));
        }
        match self.pd {
            true => tracked_frames(
                humanoid,
                sim,
                reference,
                &mut Agent::reference_pose(),
                &self.throws,
            ),
            false if !self.throws.is_empty() => Err(Error::usage(
                "--throw",
                format!(
                    "{}: throws need the simulation; add --pd or --policy",
                    reference.clip
                ),
            )),
            false => reference_frames(humanoid, reference),
        }
    }
}

/// A motion clip file as a [`Reference`] named after the file: each frame's root position, root
/// rotation (local rotation 0 of a clip frame) and local rotations.
pub fn load_reference(path: &std::path::Path) -> Result<Reference> {
    let clip = Clip::load(path)?;
    clip.validate(&path.display().to_string())?;
    let name = path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().to_string(),
    );
    Ok(Reference::from_clip(&name, clip))
}
