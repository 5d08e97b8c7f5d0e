//! The live reference stream as the task's goals: reference frames from a stream of poses, with
//! velocities differenced from the previous pose of each character, the quantities the motion library
//! gives training and evaluation (`MotionLibrary::frame_at`).

use crate::humanoid::Humanoid;
use crate::motion::fk::Skeleton;
use crate::motion::library::{RefFrame, RootAndLocal};
use crate::sim::{Character, Pose3d};

/// Root speed above which consecutive reference poses count as a jump, not motion, m/s (sprinting
/// humans reach ~10; mocap roots at 30 Hz rarely exceed 5).
const MAX_REFERENCE_SPEED: f64 = 12.0;

/// Reference frames from a stream of poses: FK, and velocities differenced from the previous pose of
/// the same character (zero on the first frame after a reset), the same quantities the motion library
/// gives the trainer.
pub struct ReferenceFrames {
    skeleton: Skeleton,
    /// Spacing of consecutive poses, s (the control period).
    dt: f64,
    previous: [Option<RootAndLocal>; 2],
}

impl ReferenceFrames {
    pub fn new(humanoid: &Humanoid, control_hz: f64) -> ReferenceFrames {
        ReferenceFrames {
            skeleton: Skeleton::new(humanoid),
            dt: 1.0 / control_hz,
            previous: [None, None],
        }
    }

    /// Forget the previous poses (the characters were teleported).
    pub fn reset(&mut self) {
        self.previous = [None, None];
    }

    pub fn next(&mut self, c: Character, pose: &Pose3d) -> RefFrame {
        let now = root_and_local(pose);
        let before = self.previous[c.index()].replace(now).unwrap_or(now);
        // A jump (a looping demo wrapping around, a new stream) is not motion: zero velocities there.
        let jumped = (now.0 - before.0).norm() > MAX_REFERENCE_SPEED * self.dt;
        let dt = if before == now || jumped {
            0.0
        } else {
            self.dt
        };
        RefFrame::from_poses(&self.skeleton, now, before, now, dt)
    }

    /// Restarts the history at `pose` (a playback started on it, its goals from elsewhere).
    pub fn restart_at(&mut self, c: Character, pose: &Pose3d) {
        self.previous[c.index()] = Some(root_and_local(pose));
    }
}

fn root_and_local(pose: &Pose3d) -> RootAndLocal {
    let mut local = pose.local_rot;
    local[0] = pose.root_rot;
    (pose.root_pos, local)
}
