//! The embedded demo: the two-character reference the node tracks while nothing streams
//! `/duet/reference`, played in a loop on simulation time by the task's clip player
//! (`MotionLibrary::pose_at`, interpolated between frames), so a policy made for another control rate
//! than the clip's sees the motion between frames. Its goals are the clip player's too
//! (`Goals::of_clip`: velocities differenced centrally over the clip), what training and evaluation
//! give a policy; a live stream's are differenced backward (it has no next frame).

use std::path::Path;

use crate::humanoid::Humanoid;
use crate::motion::clip::Clip;
use crate::motion::dataset::Split;
use crate::motion::library::MotionLibrary;
use crate::sim::{Character, Pose3d};
use crate::task::step::Goals;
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
    /// The clip alone, played by its pose interpolation.
    player: MotionLibrary,
    frames: usize,
}

impl DemoClip {
    /// The embedded hand-shake pair.
    pub fn embedded() -> DemoClip {
        let clip = Clip::from_bytes(HANDSHAKE, HANDSHAKE_NAME)
            .expect("the embedded hand-shake clip is valid");
        DemoClip::from_clip(clip, HANDSHAKE_NAME).expect("the embedded hand-shake clip is a pair")
    }

    /// A two-character clip file (docs/design.md section 7); a single-character clip is refused.
    pub fn load(path: &Path) -> Result<DemoClip> {
        let clip = Clip::load(path)?;
        DemoClip::from_clip(clip, &path.display().to_string())
    }

    pub fn from_clip(clip: Clip, label: &str) -> Result<DemoClip> {
        if !clip.is_pair() {
            return Err(Error::Invalid {
                file: label.into(),
                field: "b.root_pos".into(),
                msg: "the demo needs a two-character clip (a.* and b.*)".into(),
            });
        }
        let (fps, frames) = (clip.meta.fps, clip.frames());
        // Poses only: the clip player's skeleton is the default humanoid's, which poses do not use.
        let mut player = MotionLibrary::new(&Humanoid::default_description());
        player.add(label, clip, Split::Test, Vec::new());
        Ok(DemoClip {
            label: label.into(),
            fps,
            player,
            frames,
        })
    }

    /// Both characters' poses `t` seconds into the loop. The loop lasts one period per frame: the last
    /// frame shows for one period, then frame 0 again.
    pub fn frame_at(&self, t: f64) -> [Pose3d; 2] {
        let x = self.loop_position(t);
        // A time within a millionth of a period of a frame is that frame exactly (k control periods
        // summed in floating point land a hair before frame k).
        let on_frame = (x - x.round()).abs() < 1e-6;
        Character::ALL.map(|c| {
            let (root_pos, local_rot) = match on_frame {
                true => {
                    self.player
                        .frame_pose(0, c.index(), (x.round() as usize).min(self.frames - 1))
                }
                false => self.player.pose_at(0, c.index(), x / self.fps),
            };
            Pose3d {
                root_pos,
                root_rot: local_rot[0],
                local_rot,
                velocities: None,
            }
        })
    }

    /// Both characters' goals `t` seconds into the loop, as evaluation makes them from the clip at the
    /// same point (the poses are `frame_at`'s).
    pub fn goals_at(&self, t: f64) -> Goals {
        let x = self.loop_position(t);
        let frame = if (x - x.round()).abs() < 1e-6 {
            x.round().min((self.frames - 1) as f64)
        } else {
            x
        };
        Goals::of_clip(&self.player, 0, frame / self.fps)
    }

    /// Position in the loop at `t`, in frames, in [0, frames).
    fn loop_position(&self, t: f64) -> f64 {
        let x = (t.max(0.0) * self.fps + 1e-6).rem_euclid(self.frames as f64) - 1e-6;
        x.max(0.0)
    }

    /// Index of the frame shown at `t`: it drops back towards 0 when the loop starts over.
    pub fn index_at(&self, t: f64) -> usize {
        // (+1e-6: k periods of 1/30 s summed in floating point must land on frame k, not k - 1.)
        (t.max(0.0) * self.fps + 1e-6).floor() as usize % self.frames
    }

    /// Frames in one loop.
    pub fn frames(&self) -> usize {
        self.frames
    }

    pub fn duration_s(&self) -> f64 {
        self.frames as f64 / self.fps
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

    /// On a frame time (as the node sums control periods) the demo shows that frame exactly; between
    /// frames (a policy at another control rate) the clip player interpolates; the last frame shows
    /// for one period before the loop starts over.
    #[test]
    fn on_frames_the_demo_is_exact_and_between_them_interpolated() {
        let d = DemoClip::embedded();
        let clip = Clip::from_bytes(HANDSHAKE, "x").unwrap();
        let m = &clip.characters[1];
        let t10 = (0..10).fold(0.0, |t, _| t + 1.0 / 30.0);
        assert_eq!(
            (d.frame_at(t10)[1].root_pos, d.frame_at(t10)[1].local_rot),
            (m.root(10), m.rots(10))
        );
        let mid = d.frame_at(10.5 / 30.0)[1].root_pos;
        assert!(
            (mid - (m.root(10) + m.root(11)) / 2.0).norm() < 1e-9,
            "{mid:?}"
        );
        assert!(m.root(10) != m.root(11));
        assert_eq!(d.frame_at(75.5 / 30.0)[1].root_pos, m.root(75));
        assert_eq!(d.frame_at(76.0 / 30.0)[1].root_pos, m.root(0));
    }

    /// The demo's goals are evaluation's for the same clip and time: poses as `frame_at` gives them,
    /// velocities differenced centrally over the clip (a backward difference would lag half a frame).
    #[test]
    fn the_demos_goals_are_the_clip_players() {
        let d = DemoClip::embedded();
        let mut lib = MotionLibrary::new(&Humanoid::default_description());
        lib.add(
            "x",
            Clip::from_bytes(HANDSHAKE, "x").unwrap(),
            Split::Test,
            Vec::new(),
        );
        for k in [0usize, 1, 10, 75] {
            let t = (0..k).fold(0.0, |t, _| t + 1.0 / 30.0);
            let g = d.goals_at(t);
            let e = Goals::of_clip(&lib, 0, k as f64 / 30.0);
            assert!(g.pair);
            for c in 0..2 {
                assert_eq!(g.frames[c], e.frames[c], "frame {k}, character {c}");
                assert_eq!(g.frames[c].root_pos, d.frame_at(t)[c].root_pos);
            }
        }
        let mid = d.goals_at(10.5 / 30.0).frames[0].body_linvel[0];
        assert_eq!(
            mid,
            Goals::of_clip(&lib, 0, 10.5 / 30.0).frames[0].body_linvel[0]
        );
        assert!(mid.norm() > 0.0, "the hand-shake pair walks in");
    }

    #[test]
    fn single_character_clip_is_refused_with_the_file_named() {
        let mut clip = Clip::from_bytes(HANDSHAKE, "x").unwrap();
        clip.characters.pop();
        let e = DemoClip::from_clip(clip, "one.safetensors")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("one.safetensors") && e.contains("two-character"),
            "{e}"
        );
    }
}
