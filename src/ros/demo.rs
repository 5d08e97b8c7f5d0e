//! The embedded demo: the two-character reference the node tracks while nothing streams
//! `/duet/reference`, played in a loop on simulation time.

use crate::sim::{Character, Pose3d, World};

/// A looping two-character reference.
#[derive(Clone, Debug)]
pub struct DemoClip {
    /// Shown in `/duet/status` and the start-up banner.
    pub label: String,
    pub fps: f64,
    frames: Vec<[Pose3d; 2]>,
}

impl DemoClip {
    /// From frames at `fps` (at least one frame).
    pub fn new(label: impl Into<String>, fps: f64, frames: Vec<[Pose3d; 2]>) -> DemoClip {
        assert!(!frames.is_empty() && fps > 0.0, "a demo clip needs a frame and a positive fps");
        DemoClip { label: label.into(), fps, frames }
    }

    /// Both characters standing in the rest pose where the world placed them, facing each other.
    pub fn standing(world: &World) -> DemoClip {
        let frame = Character::ALL.map(|c| {
            let s = world.state(c);
            Pose3d {
                root_pos: s.body_pos[0].coords,
                root_rot: s.body_rot[0],
                local_rot: [nalgebra::UnitQuaternion::identity(); crate::humanoid::NUM_BODIES],
                velocities: None,
            }
        });
        DemoClip::new("standing pair (rest pose)", 30.0, vec![frame])
    }

    /// The frame shown `t` seconds into the loop.
    pub fn frame_at(&self, t: f64) -> &[Pose3d; 2] {
        let i = (t.max(0.0) * self.fps).floor() as usize % self.frames.len();
        &self.frames[i]
    }

    pub fn duration_s(&self) -> f64 {
        self.frames.len() as f64 / self.fps
    }
}
