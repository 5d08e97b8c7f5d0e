//! What the renderer draws, as plain data: per frame, per character, 24 world body poses; optional
//! reference ghosts; contacts; the caption. Any producer (the simulation, the motion library's forward
//! kinematics, a recorded bag) fills these; the renderer depends on none of them.

use nalgebra::{Point3, UnitQuaternion, Vector3};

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
    /// The humanoid's rest pose (T-pose facing +x) moved by `offset` and turned by `yaw` about z.
    pub fn rest(name: &str, humanoid: &Humanoid, offset: Vector3<f64>, yaw: f64) -> BodyPoses {
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let root = humanoid.rest_positions()[0];
        let pos = humanoid.rest_positions().map(|p| root + turn * (p - root) + offset);
        BodyPoses { name: name.to_string(), pos, rot: [turn; NUM_BODIES] }
    }

    /// An error naming the body when a position or rotation is not finite.
    pub fn validate(&self, what: &str) -> Result<()> {
        for b in 0..NUM_BODIES {
            let finite = self.pos[b].iter().all(|v| v.is_finite())
                && self.rot[b].coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(Error::Other(format!(
                    "{what}: character `{}` body {} has a non-finite pose",
                    self.name,
                    crate::humanoid::BODY_NAMES[b]
                )));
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
    pub caption: Caption,
}

impl Frame {
    /// Every body position of the frame (solid and ghost), for fitting cameras.
    pub fn body_positions(&self) -> impl Iterator<Item = &Point3<f64>> {
        self.characters.iter().chain(&self.ghosts).flat_map(|c| c.pos.iter())
    }
}
