//! The agent and the one tracking step (src/task/agent.rs, src/task/step.rs): the reference pose, a
//! saved policy as a residual on the reference, and the one partner rule.

use candle_core::Device;
use nalgebra::Vector3;

use duet::humanoid::{hinge_rotation, BodyId, Humanoid, NUM_DOFS};
use duet::motion::fk::Skeleton;
use duet::motion::library::RefFrame;
use duet::policy::Policy;
use duet::sim::{Character, Pose3d, SimConfig, World};
use duet::task::agent::reference_targets;
use duet::task::step::observe_pair;
use duet::task::{Agent, Goals, ObsLayout, TaskConfig, OBS_DIM};
use duet::train_config::{load_agent, TrainConfig};

/// A goal frame standing still on `pose`.
fn still(h: &Humanoid, pose: &Pose3d) -> RefFrame {
    let mut local = pose.local_rot;
    local[0] = pose.root_rot;
    let now = (pose.root_pos, local);
    RefFrame::from_poses(&Skeleton::new(h), now, now, now, 0.0)
}

/// Goals on where both characters of a new world stand.
fn standing_goals(h: &Humanoid, world: &World, pair: bool) -> Goals {
    let frames = Character::ALL.map(|c| {
        let s = world.state(c);
        still(
            h,
            &Pose3d::rest(
                s.body_pos[0].coords,
                if c == Character::A {
                    0.0
                } else {
                    std::f64::consts::PI
                },
            ),
        )
    });
    Goals { frames, pair }
}

#[test]
fn reference_pose_targets_are_the_goals_hinge_angles() {
    let h = Humanoid::default_description();
    let mut pose = Pose3d::rest(Vector3::new(0.0, 0.0, 1.0), 0.0);
    let knee = BodyId::from_name("L_Knee").unwrap();
    pose.local_rot[knee.0] = hinge_rotation([0.3, -0.2, 0.1]);
    let goals = Goals {
        frames: [still(&h, &pose), still(&h, &pose)],
        pair: true,
    };
    let t = reference_targets(&goals)[0];
    let d = knee.dofs().unwrap();
    assert!(
        (t[d[0].0] - 0.3).abs() < 1e-9
            && (t[d[1].0] + 0.2).abs() < 1e-9
            && (t[d[2].0] - 0.1).abs() < 1e-9
    );
    assert_eq!(t.iter().filter(|x| x.abs() > 1e-12).count(), 3);
    let agent = Agent::reference_pose();
    assert_eq!(
        (agent.name(), agent.fall_distance(), agent.control_hz()),
        ("reference-pose", 0.5, None)
    );
}

/// A saved untrained policy (actor output ~0) loads as an agent, steps the world as a small residual on
/// the reference pose, reports its expert, and a policy made for another humanoid is refused naming
/// the directory.
#[test]
fn a_saved_policy_steps_as_a_residual_on_the_reference_pose() {
    let h = Humanoid::default_description();
    let dir = std::env::temp_dir().join(format!("duet-agent-{}", std::process::id()));
    let spec = TrainConfig::default().policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
    Policy::new(spec.clone(), 3, &Device::Cpu)
        .unwrap()
        .save_dir(&dir)
        .unwrap();
    let mut policy = load_agent(&dir, &h).unwrap();
    assert!(
        policy.name().contains("mlp") && policy.name().contains(&dir.display().to_string()),
        "{}",
        policy.name()
    );

    let sim = SimConfig::default();
    let (mut with_policy, mut on_reference) = (World::new(&h, &sim), World::new(&h, &sim));
    let goals = standing_goals(&h, &with_policy, true);
    let scores = policy.step(&mut with_policy, &goals).unwrap();
    Agent::reference_pose()
        .step(&mut on_reference, &goals)
        .unwrap();
    assert!(
        scores
            .iter()
            .all(|s| s.distance.is_finite() && s.distance < 0.1),
        "{:?}",
        scores.map(|s| s.distance)
    );
    let r = policy.routing(Character::A);
    assert_eq!(
        (r.routed_expert, r.expert_predicted_reward.len()),
        (Some(0), 0)
    );
    let (p, q) = (
        &with_policy.state(Character::A).hinge_angle,
        &on_reference.state(Character::A).hinge_angle,
    );
    let dev = p
        .iter()
        .zip(q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        dev > 0.0 && dev < 0.05,
        "the policy's correction moves the hinges a little: max {dev} rad"
    );

    let other = duet::policy::PolicySpec {
        humanoid_hash: "another-body".into(),
        ..spec
    };
    Policy::new(other, 3, &Device::Cpu)
        .unwrap()
        .save_dir(&dir)
        .unwrap();
    let e = load_agent(&dir, &h).err().expect("refused").to_string();
    assert!(
        e.contains("humanoid") || e.contains(&dir.display().to_string()),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// One partner rule: the partner blocks of the observation are filled only for a pair of goals and a
/// task that observes partners.
#[test]
fn the_partner_is_observed_only_in_a_pair_by_a_task_that_observes_partners() {
    let h = Humanoid::default_description();
    let world = World::new(&h, &SimConfig::default());
    let (offset, size) = ObsLayout::block("partner_pos").unwrap();
    let partner_energy = |pair: bool, partner_obs: bool| {
        let task = TaskConfig {
            partner_obs,
            ..TaskConfig::default()
        };
        let mut obs = vec![0.0f32; 2 * OBS_DIM];
        observe_pair(
            &world,
            &standing_goals(&h, &world, pair),
            &task,
            None::<&mut rand_chacha::ChaCha8Rng>,
            &mut obs,
        );
        [0, 1].map(|row| {
            obs[row * OBS_DIM + offset..row * OBS_DIM + offset + size]
                .iter()
                .map(|v| v.abs())
                .sum::<f32>()
        })
    };
    assert!(
        partner_energy(true, true).iter().all(|e| *e > 1.0),
        "{:?}",
        partner_energy(true, true)
    );
    assert_eq!(partner_energy(false, true), [0.0, 0.0]);
    assert_eq!(partner_energy(true, false), [0.0, 0.0]);
}
