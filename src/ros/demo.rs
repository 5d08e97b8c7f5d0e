//! The embedded demo: the two-character reference the node tracks while nothing streams
//! `/duet/reference`, played in a loop on simulation time.

use std::path::Path;

use crate::motion::clip::Clip;
use crate::sim::{Character, Pose3d};
use crate::{Error, Result};

/// The shipped hand-shake pair (CMU subjects 18 and 19, trial 01; see data/manifest.yaml), embedded so
/// the binary shows it with nothing else around.
const HANDSHAKE: &[u8] = include_bytes!("../../data/cmu_18_01_19_01_handshake.safetensors");
const HANDSHAKE_NAME: &str = "cmu_18_01_19_01_handshake";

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

    /// The embedded hand-shake pair.
    pub fn embedded() -> DemoClip {
        let clip = Clip::from_bytes(HANDSHAKE, HANDSHAKE_NAME).expect("the embedded hand-shake clip is valid");
        DemoClip::from_clip(&clip, HANDSHAKE_NAME).expect("the embedded hand-shake clip is a pair")
    }

    /// A two-character clip file (docs/design.md section 7); a single-character clip is refused.
    pub fn load(path: &Path) -> Result<DemoClip> {
        let clip = Clip::load(path)?;
        DemoClip::from_clip(&clip, &path.display().to_string())
    }

    pub fn from_clip(clip: &Clip, label: &str) -> Result<DemoClip> {
        if !clip.is_pair() {
            return Err(Error::Invalid { file: label.into(), field: "b.root_pos".into(),
                msg: "the demo needs a two-character clip (a.* and b.*)".into() });
        }
        let frames = (0..clip.frames())
            .map(|t| {
                Character::ALL.map(|c| {
                    let m = &clip.characters[c.index()];
                    let rots = m.rots(t);
                    Pose3d { root_pos: m.root(t), root_rot: rots[0], local_rot: rots, velocities: None }
                })
            })
            .collect();
        Ok(DemoClip::new(label, clip.meta.fps, frames))
    }

    /// The frame shown `t` seconds into the loop.
    pub fn frame_at(&self, t: f64) -> &[Pose3d; 2] {
        &self.frames[self.index_at(t)]
    }

    /// Index of the frame shown at `t`: it drops back towards 0 when the loop starts over.
    pub fn index_at(&self, t: f64) -> usize {
        // (+1e-6: k periods of 1/30 s summed in floating point must land on frame k, not k - 1.)
        (t.max(0.0) * self.fps + 1e-6).floor() as usize % self.frames.len()
    }

    /// Frames in one loop.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    pub fn duration_s(&self) -> f64 {
        self.frames.len() as f64 / self.fps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_handshake_is_a_looping_pair() {
        let d = DemoClip::embedded();
        assert_eq!(d.fps, 30.0);
        assert!((d.duration_s() - 76.0 / 30.0).abs() < 1e-9);
        assert_eq!(d.frame_at(0.0), d.frame_at(d.duration_s()), "loops");
        assert_ne!(d.frame_at(0.0), d.frame_at(1.0), "moves");
    }

    #[test]
    fn single_character_clip_is_refused_with_the_file_named() {
        let mut clip = Clip::from_bytes(HANDSHAKE, "x").unwrap();
        clip.characters.pop();
        let e = DemoClip::from_clip(&clip, "one.safetensors").unwrap_err().to_string();
        assert!(e.contains("one.safetensors") && e.contains("two-character"), "{e}");
    }
}
