//! The node's simulation side: the two-character world, the agent that drives it (a policy or the
//! reference pose) through the task's one tracking step, and the per-step figures of `/duet/status`
//! (MPJPE, fallen, contact impulses). Nothing here knows about ROS; the run loop in `node` feeds it
//! poses and publishes what it returns.

use crate::humanoid::{BodyId, Humanoid};
use crate::sim::{Character, Pose3d, SimConfig, World};
use crate::task::step::{score, Goals, Score};
use crate::task::{Agent, Routing};

use super::pose_stream::ReferenceFrames;

/// Figures of one character after one control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CharacterReport {
    /// Mean global body position error against the reference frame, mm.
    pub mpjpe_mm: f64,
    /// The task's tracking reward (weighted terms, in [0, 1]) against the reference frame.
    pub tracking_reward: f64,
    pub fallen: bool,
    /// How the agent chose the character's targets (no expert while limp or on the reference pose).
    pub routing: Routing,
    pub partner_contact_impulse: f64,
    pub object_contact_impulse: f64,
}

/// How the PD targets are made this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// Track the given reference with the controller.
    Track,
    /// Zero gains: the characters go limp (on_reference_loss = limp).
    Limp,
}

pub struct Tracker {
    humanoid: Humanoid,
    world: World,
    agent: Agent,
    frames: ReferenceFrames,
    limp: bool,
    /// Resets after a character fell (mean body distance above the agent's `fall_distance`, the
    /// termination test of docs/design.md section 5) while tracking.
    pub fall_resets: u64,
    /// Resets after the simulation went non-finite.
    pub nonfinite_resets: u64,
}

impl Tracker {
    pub fn new(humanoid: &Humanoid, sim: &SimConfig, agent: Agent) -> Tracker {
        Tracker {
            humanoid: humanoid.clone(),
            world: World::new(humanoid, sim),
            agent,
            frames: ReferenceFrames::new(humanoid, sim.control_hz),
            limp: false,
            fall_resets: 0,
            nonfinite_resets: 0,
        }
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn humanoid(&self) -> &Humanoid {
        &self.humanoid
    }

    pub fn controller_name(&self) -> &str {
        self.agent.name()
    }

    /// Replaces the world (e.g. a new control rate) keeping simulated time monotonic for `/clock`
    /// is the caller's job: it offsets its clock by the old world's time.
    pub fn rebuild(&mut self, sim: &SimConfig) {
        self.world = World::new(&self.humanoid, sim);
        self.frames = ReferenceFrames::new(&self.humanoid, sim.control_hz);
        self.limp = false;
    }

    /// Swaps the agent (a new `policy` parameter); the characters carry on from where they are.
    pub fn set_agent(&mut self, agent: Agent) {
        self.agent = agent;
    }

    /// Teleports both characters to the reference frame (reference-state initialisation).
    pub fn reset(&mut self, reference: &[Pose3d; 2]) {
        self.set_limp(false);
        self.frames.reset();
        for c in Character::ALL {
            self.world.set_pose(c, &reference[c.index()]);
        }
    }

    /// Teleports both characters onto a clip's goals (`poses` are the same frame's), moving as the clip
    /// moves: how a clip's playback starts (the demo and each of its loops), as training and evaluation
    /// start on a clip frame with its velocities. A character started at rest on a moving reference
    /// lags it and falls (the hand-shake pair walks in: `policies/mlp-handshake` fell at frame 34 that
    /// way, 57 mm MPJPE in eval).
    pub fn start_on_clip(&mut self, goals: &Goals, poses: &[Pose3d; 2]) {
        self.set_limp(false);
        self.frames.reset();
        for c in Character::ALL {
            self.frames.restart_at(c, &poses[c.index()]);
            self.world.set_pose(c, &goals.frames[c.index()].sim_pose());
        }
    }

    /// Teleports both characters onto reference frames, velocities included; the frame history stays.
    fn reset_onto(&mut self, goals: &[crate::motion::library::RefFrame; 2]) {
        self.set_limp(false);
        for c in Character::ALL {
            self.world.set_pose(c, &goals[c.index()].sim_pose());
        }
    }

    /// Throws a ball; returns its object index.
    pub fn throw(&mut self, mass: f64, speed: f64, c: Character, body: BodyId) -> usize {
        self.world.throw_object(mass, speed, c, body)
    }

    fn set_limp(&mut self, limp: bool) {
        if self.limp == limp {
            return;
        }
        for c in Character::ALL {
            for b in BodyId::all().skip(1) {
                let j = self.humanoid.joint(b).expect("non-root body has a joint");
                let (kp, kd) = if limp { (0.0, 0.0) } else { (j.kp, j.kd) };
                self.world.set_joint_gains(c, b, kp, kd);
            }
        }
        self.limp = limp;
    }

    /// One control step towards `reference`; returns both characters' figures against it. A clip played
    /// in full (the demo) passes its goals as `clip_goals`; a stream's are made from its poses. A
    /// character that fell, or a world that went non-finite, is reset to the reference after the
    /// figures are taken.
    pub fn step(
        &mut self,
        reference: &[Pose3d; 2],
        clip_goals: Option<&Goals>,
        drive: Drive,
    ) -> [CharacterReport; 2] {
        self.set_limp(drive == Drive::Limp);
        // The stream's goals, and the history a stream that follows the clip is differenced from. The
        // node's two streamed characters are always a pair (a solo clip has no stream).
        let streamed = Goals {
            frames: Character::ALL.map(|c| self.frames.next(c, &reference[c.index()])),
            pair: true,
        };
        let goals = clip_goals.cloned().unwrap_or(streamed);
        let scores = match drive {
            Drive::Track => self
                .agent
                .step(&mut self.world, &goals)
                .unwrap_or_else(|e| {
                    // A forward pass cannot fail on a loaded policy short of a bug; keep the node up on the
                    // reference pose and say so.
                    log::error!(
                        "{}: {e}; PD targets = reference pose this step",
                        self.agent.name()
                    );
                    self.agent.step_reference_pose(&mut self.world, &goals)
                }),
            Drive::Limp => {
                self.world.step_control();
                score(&self.world, &goals, self.agent.task())
            }
        };
        let nonfinite = self.world.nonfinite();
        let fall_distance = self.agent.fall_distance();
        let reports = Character::ALL.map(|c| {
            let s = self.world.state(c);
            let Score { distance, reward } = scores[c.index()];
            CharacterReport {
                mpjpe_mm: distance * 1000.0,
                tracking_reward: reward.track,
                fallen: !(distance <= fall_distance),
                routing: if drive == Drive::Track {
                    self.agent.routing(c).clone()
                } else {
                    Routing::default()
                },
                partner_contact_impulse: s.partner_contact_impulse,
                object_contact_impulse: s.object_contact_impulse,
            }
        });
        // Resets start from the reference frame with its velocities, as training and evaluation do (a
        // policy started from rest on a walking reference falls again at once).
        if nonfinite {
            self.nonfinite_resets += 1;
            self.reset_onto(&goals.frames);
        } else if drive == Drive::Track && reports.iter().any(|r| r.fallen) {
            self.fall_resets += 1;
            self.reset_onto(&goals.frames);
        }
        reports
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Agent;
    use nalgebra::Vector3;

    fn start_poses(world: &World) -> [Pose3d; 2] {
        Character::ALL.map(|c| {
            let s = world.state(c);
            Pose3d::rest(
                s.body_pos[0].coords,
                if c == Character::A {
                    0.0
                } else {
                    std::f64::consts::PI
                },
            )
        })
    }

    #[test]
    fn tracking_the_start_pose_keeps_a_small_error_and_applies_torque() {
        let h = Humanoid::default_description();
        let mut t = Tracker::new(&h, &SimConfig::default(), Agent::reference_pose());
        let reference = start_poses(t.world());
        let r = t.step(&reference, None, Drive::Track);
        assert!(r[0].mpjpe_mm < 50.0, "{:?}", r[0]);
        assert!(!r[0].fallen && !r[1].fallen);
        assert!(
            t.world()
                .state(Character::A)
                .torque
                .iter()
                .any(|x| x.abs() > 1e-3),
            "PD torques act"
        );
    }

    #[test]
    fn a_far_reference_counts_as_fallen_and_resets_onto_it() {
        let h = Humanoid::default_description();
        let mut t = Tracker::new(&h, &SimConfig::default(), Agent::reference_pose());
        let mut reference = start_poses(t.world());
        reference[0].root_pos += Vector3::new(0.0, 3.0, 0.0);
        let r = t.step(&reference, None, Drive::Track);
        assert!(r[0].fallen && r[0].mpjpe_mm > 2900.0, "{:?}", r[0]);
        assert_eq!(t.fall_resets, 1);
        // After the reset the character stands on the new reference.
        assert!((t.world().state(Character::A).body_pos[0].y - 3.0).abs() < 1e-6);
    }

    #[test]
    fn limp_lets_the_characters_collapse_where_tracking_holds_them_up() {
        let h = Humanoid::default_description();
        let mut held = Tracker::new(&h, &SimConfig::default(), Agent::reference_pose());
        let mut limp = Tracker::new(&h, &SimConfig::default(), Agent::reference_pose());
        // Knees bent: a straight limp T-pose balances by symmetry, a crouch cannot.
        let mut reference = start_poses(held.world());
        for r in reference.iter_mut() {
            for knee in ["L_Knee", "R_Knee"] {
                r.local_rot[BodyId::from_name(knee).unwrap().0] =
                    nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.6);
            }
        }
        held.reset(&reference);
        limp.reset(&reference);
        for _ in 0..60 {
            held.step(&reference, None, Drive::Track);
            limp.step(&reference, None, Drive::Limp);
        }
        let z = |t: &Tracker| {
            t.world().state(Character::A).body_pos[BodyId::from_name("Head").unwrap().0].z
        };
        assert!(z(&held) > 1.0, "tracked head height {}", z(&held));
        assert!(
            z(&limp) < z(&held) - 0.2,
            "limp head {} vs tracked {}",
            z(&limp),
            z(&held)
        );
    }

    /// A fall reset starts the characters on the reference with its velocities (differenced from the
    /// previous frame), as training does; a jump in the reference is not taken for motion.
    #[test]
    fn a_fall_reset_keeps_the_reference_velocity_and_ignores_jumps() {
        let h = Humanoid::default_description();
        let mut t = Tracker::new(&h, &SimConfig::default(), Agent::reference_pose());
        let mut reference = start_poses(t.world());
        t.step(&reference, None, Drive::Track);
        // Both references move 1 m/s along x while `a`'s also jumps 3 m away: `a` falls, both reset.
        for r in reference.iter_mut() {
            r.root_pos.x += 1.0 / 30.0;
        }
        reference[0].root_pos.y += 3.0;
        t.step(&reference, None, Drive::Track);
        assert_eq!(t.fall_resets, 1);
        let (a, b) = (t.world().state(Character::A), t.world().state(Character::B));
        assert!(
            a.body_linvel[0].norm() < 1e-6,
            "a jump gives no velocity: {:?}",
            a.body_linvel[0]
        );
        assert!(
            (b.body_linvel[0].x - 1.0).abs() < 1e-3,
            "b restarts at the reference's 1 m/s: {:?}",
            b.body_linvel[0]
        );
    }

    /// A policy's own termination distance is the node's fall test: the same 0.4 m error is a fall for a
    /// policy trained to end episodes at 0.3 m, and not for the default 0.5 m.
    #[test]
    fn the_fall_test_is_the_policys_termination_distance() {
        use crate::train_config::load_agent;
        let h = Humanoid::default_description();
        let shipped =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("policies/mlp-handshake");
        let strict =
            std::env::temp_dir().join(format!("duet-fall-distance-{}", std::process::id()));
        std::fs::create_dir_all(&strict).unwrap();
        for f in ["policy.safetensors", "policy.yaml"] {
            std::fs::copy(shipped.join(f), strict.join(f)).unwrap();
        }
        let run_yaml = std::fs::read_to_string(shipped.join("run.yaml")).unwrap();
        assert_eq!(run_yaml.matches("termination_distance: 0.5").count(), 1);
        std::fs::write(
            strict.join("run.yaml"),
            run_yaml.replace("termination_distance: 0.5", "termination_distance: 0.3"),
        )
        .unwrap();

        let falls = |agent: Agent| {
            let mut t = Tracker::new(&h, &SimConfig::default(), agent);
            let mut reference = start_poses(t.world());
            t.reset(&reference);
            // Every body of `a`'s reference 0.4 m to the side of where `a` stands.
            reference[0].root_pos.y += 0.4;
            let r = t.step(&reference, None, Drive::Track);
            assert!(
                (r[0].mpjpe_mm - 400.0).abs() < 30.0,
                "a is {:.0} mm off",
                r[0].mpjpe_mm
            );
            (r[0].fallen, t.fall_resets)
        };
        let strict_policy = load_agent(&strict, &h).unwrap();
        assert_eq!(strict_policy.fall_distance(), 0.3);
        assert_eq!(falls(strict_policy), (true, 1));
        let shipped_policy = load_agent(&shipped, &h).unwrap();
        assert_eq!(shipped_policy.fall_distance(), 0.5);
        assert_eq!(falls(shipped_policy), (false, 0));
        std::fs::remove_dir_all(&strict).unwrap();
    }

    /// The shipped hand-shake policy on the embedded demo: started moving with the clip (as evaluation
    /// starts it), it tracks the whole loop without a fall; started at rest it lags the walking pair
    /// and falls (measured: at frame ~34, 460 mm before the reset).
    #[test]
    fn a_playback_started_moving_tracks_the_demo_as_evaluation_does() {
        use super::super::demo::DemoClip;
        use crate::train_config::load_agent;
        let h = Humanoid::default_description();
        let demo = DemoClip::embedded();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("policies/mlp-handshake");
        let run = |moving: bool| {
            let mut t = Tracker::new(&h, &SimConfig::default(), load_agent(&dir, &h).unwrap());
            if moving {
                t.start_on_clip(&demo.goals_at(0.0), &demo.frame_at(0.0));
            } else {
                t.reset(&demo.frame_at(0.0));
            }
            let mut worst: f64 = 0.0;
            for k in 1..demo.frames() {
                let time = k as f64 / 30.0;
                let r = t.step(
                    &demo.frame_at(time),
                    Some(&demo.goals_at(time)),
                    Drive::Track,
                );
                worst = worst.max(r[0].mpjpe_mm).max(r[1].mpjpe_mm);
            }
            (t.fall_resets, worst)
        };
        let (falls, worst) = run(true);
        assert_eq!(falls, 0, "worst frame {worst:.0} mm");
        assert!(worst < 250.0, "worst frame {worst:.0} mm");
        let (falls_at_rest, _) = run(false);
        assert!(falls_at_rest >= 1, "started at rest on the walking pair");
    }
}
