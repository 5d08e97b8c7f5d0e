//! What the renderer draws, as plain data: per frame, per character, 24 world body poses; optional
//! reference ghosts; contacts; the caption. Any producer (the simulation, the motion library's forward
//! kinematics, a recorded bag) fills these; the renderer depends on none of them.

use nalgebra::{Point3, UnitQuaternion, Vector3};

use crate::sim::{CharacterState, Pose3d};

use crate::error::{Error, Result};
use crate::humanoid::{Humanoid, NUM_BODIES};

/// One character's bodies in the world: joint-frame positions and rotations in canonical body order
/// (the frames the humanoid's shapes are written in).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPoses {
    /// Character name (`a` or `b`): picks the colour and labels the caption.
    pub name: String,
    pub pos: [Point3<f64>; NUM_BODIES],
    pub rot: [UnitQuaternion<f64>; NUM_BODIES],
}

impl BodyPoses {
    /// A kinematic pose (a reference frame) through the humanoid's forward kinematics.
    pub fn from_pose(name: &str, humanoid: &Humanoid, pose: &Pose3d) -> BodyPoses {
        let (pos, rot) = pose.world_frames(humanoid);
        BodyPoses {
            name: name.to_string(),
            pos,
            rot,
        }
    }

    /// A simulated character's read-outs.
    pub fn from_state(name: &str, state: &CharacterState) -> BodyPoses {
        BodyPoses {
            name: name.to_string(),
            pos: state.body_pos,
            rot: state.body_rot,
        }
    }

    /// Mean distance between the bodies of two poses, in millimetres (MPJPE of one frame).
    pub fn mpjpe_mm(&self, other: &BodyPoses) -> f64 {
        let sum: f64 = (0..NUM_BODIES)
            .map(|b| (self.pos[b] - other.pos[b]).norm())
            .sum();
        1000.0 * sum / NUM_BODIES as f64
    }

    /// An error naming the body when a position or rotation is not finite.
    pub fn validate(&self, what: &str) -> Result<()> {
        for b in 0..NUM_BODIES {
            let finite = self.pos[b].iter().all(|v| v.is_finite())
                && self.rot[b].coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(Error::motion(
                    what,
                    format!(
                        "character `{}` body {} has a non-finite pose",
                        self.name,
                        crate::humanoid::BODY_NAMES[b]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A contact between the characters: where, and the force on character `b` (N; zero draws a point only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub point: Point3<f64>,
    pub force: Vector3<f64>,
}

/// A thrown object: a ball of `radius` (m) at `center`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    pub center: Point3<f64>,
    pub radius: f64,
}

/// One character's figures for the caption; `None` prints as `-` (for example MPJPE without a policy).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaptionCharacter {
    pub name: String,
    pub mpjpe_mm: Option<f64>,
    pub expert: Option<usize>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Caption {
    pub clip: String,
    pub time: f64,
    pub characters: Vec<CaptionCharacter>,
}

impl Caption {
    /// The caption's lines, first the clip and time, then one per character.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = vec![format!("{}  t = {:.2} s", self.clip, self.time)];
        for c in &self.characters {
            let mpjpe = c.mpjpe_mm.map_or("-".to_string(), |m| format!("{m:.1} mm"));
            let expert = c.expert.map_or("-".to_string(), |e| e.to_string());
            lines.push(format!("{}  MPJPE {mpjpe}  expert {expert}", c.name));
        }
        lines
    }
}

/// Everything drawn in one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Solid characters: the simulation, or the reference itself when there is no policy.
    pub characters: Vec<BodyPoses>,
    /// Translucent reference ghosts.
    pub ghosts: Vec<BodyPoses>,
    pub contacts: Vec<Contact>,
    /// Thrown objects in flight or on the ground.
    pub objects: Vec<Ball>,
    pub caption: Caption,
}

impl Frame {
    /// Every body position of the frame (solid and ghost), for fitting cameras.
    pub fn body_positions(&self) -> impl Iterator<Item = &Point3<f64>> {
        self.characters
            .iter()
            .chain(&self.ghosts)
            .flat_map(|c| c.pos.iter())
    }
}
