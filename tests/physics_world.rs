//! The physics core's defining properties (issue 6): determinism, PD tracking against MuJoCo's figure,
//! joint limits, contact impulses, momentum exchange with thrown objects, non-finite states as data.

use duet::humanoid::{BodyId, Humanoid, NUM_DOFS};
use duet::sim::{scenes, Character, Pose3d, SimConfig, World};
use nalgebra::Vector3;

fn body(name: &str) -> BodyId {
    BodyId::from_name(name).expect("canonical body")
}

#[test]
fn running_a_scene_twice_gives_bitwise_equal_states() {
    let h = Humanoid::default_description();
    let cfg = SimConfig::default();
    let plan = scenes::push(&h, 2.0);
    let first = scenes::run_rapier(&h, &cfg, &plan);
    let second = scenes::run_rapier(&h, &cfg, &plan);
    for (a, b) in first.hinges.iter().zip(&second.hinges) {
        for c in 0..2 {
            let (x, y): (Vec<u64>, Vec<u64>) = (
                a[c].iter().map(|v| v.to_bits()).collect(),
                b[c].iter().map(|v| v.to_bits()).collect(),
            );
            assert_eq!(x, y);
        }
    }
    assert_eq!(first.root_pos, second.root_pos);
    assert!(
        first.partner_impulse > 0.0,
        "the push scene must actually collide"
    );
}

/// MuJoCo 4.0.1 on the exported MJCF (240 Hz, armature 0.02, the same pinned scene) settles to a mean
/// hinge error of 0.0057 rad (`duet-train bench physics --mujoco-timestep 0.0041666666666666667`,
/// docs/physics.md). The bar of issue 6 is 1.5x that.
const MUJOCO_PINNED_ERR: f64 = 0.0057;

#[test]
fn a_pinned_character_reaches_held_pd_targets() {
    let h = Humanoid::default_description();
    let cfg = SimConfig::default();
    let plan = scenes::pinned(&h, 4, 11);
    let traj = scenes::run_rapier(&h, &cfg, &plan);
    let err = scenes::pd_error(&plan, &traj);
    assert!(
        err <= 1.5 * MUJOCO_PINNED_ERR,
        "mean settled hinge error {err} rad"
    );
    assert_eq!(traj.nonfinite, 0);
    assert!(
        traj.joint_gap_max < 0.005,
        "joint gap {} m",
        traj.joint_gap_max
    );
}

/// Limits are enforced on the PD targets (docs/physics.md: rapier's angular limit rows measure a
/// different coordinate than hinge angles and fought the motors), so a joint driven past its limit
/// stops at the limit up to its PD compliance under gravity (0.1 rad here).
#[test]
fn joint_limits_hold_when_targets_lie_beyond_them() {
    let h = Humanoid::default_description();
    let mut world = World::new(&h, &SimConfig::default());
    world.set_pose(
        Character::A,
        &Pose3d::rest(Vector3::new(0.0, 0.0, 1.3), 0.0),
    );
    world.set_root_fixed(Character::A, true);
    let limits = h.dof_limits();
    // Every target twice as far out as its limit (alternating sides).
    let targets: Vec<f64> = limits
        .iter()
        .enumerate()
        .map(|(d, [lo, hi])| if d % 2 == 0 { 2.0 * hi } else { 2.0 * lo })
        .collect();
    for _ in 0..60 {
        world.set_pd_targets(Character::A, &targets);
        world.step_control();
    }
    let s = world.state(Character::A);
    for d in 0..NUM_DOFS {
        let [lo, hi] = limits[d];
        let q = s.hinge_angle[d];
        assert!(
            q >= lo - 0.1 && q <= hi + 0.1,
            "{} = {q} outside [{lo}, {hi}]",
            duet::humanoid::DofId(d).name()
        );
        let t = s.pd_target[d];
        assert!(t >= lo && t <= hi, "target not clamped");
    }
}

#[test]
fn contact_impulse_is_positive_when_arms_collide_and_zero_when_apart() {
    let h = Humanoid::default_description();
    let cfg = SimConfig::default();
    let push = scenes::run_rapier(&h, &cfg, &scenes::push(&h, 1.5));
    assert!(
        push.partner_impulse > 1.0,
        "arms swung into the partner: {} N s",
        push.partner_impulse
    );
    let apart = scenes::run_rapier(&h, &cfg, &scenes::stand(&h, 1.5));
    assert_eq!(apart.partner_impulse, 0.0);
}

#[test]
fn a_thrown_object_exchanges_momentum_with_the_character() {
    let h = Humanoid::default_description();
    // No gravity and no ground contact: the ball and the character exchange momentum only with each other.
    let cfg = SimConfig {
        gravity: 0.0,
        ..SimConfig::default()
    };
    let mut world = World::new(&h, &cfg);
    world.set_pose(
        Character::A,
        &Pose3d::rest(Vector3::new(0.0, 0.0, 2.0), 0.0),
    );
    world.set_pose(
        Character::B,
        &Pose3d::rest(Vector3::new(20.0, 0.0, 2.0), 0.0),
    );
    world.step_control();
    let p_char0 = world.state(Character::A).linear_momentum(&h);
    let ball = world.throw_object(7.0, 6.0, Character::A, body("Chest"));
    let p_ball0 = world.object(ball).expect("ball").linvel * 7.0;
    let mut hit = 0.0;
    for _ in 0..45 {
        world.step_control();
        hit += world.state(Character::A).object_contact_impulse;
    }
    let p_ball1 = world.object(ball).expect("ball").linvel * 7.0;
    let p_char1 = world.state(Character::A).linear_momentum(&h);
    let d_ball = p_ball1 - p_ball0;
    let d_char = p_char1 - p_char0;
    assert!(
        hit > 0.0 && d_ball.norm() > 10.0,
        "the ball must hit: impulse {hit}, dp {}",
        d_ball.norm()
    );
    let residual = (d_ball + d_char).norm();
    assert!(
        residual < 0.03 * d_ball.norm(),
        "ball dp {d_ball:?} character dp {d_char:?}"
    );
}

#[test]
fn a_non_finite_state_is_reported_as_data() {
    let h = Humanoid::default_description();
    let mut world = World::new(&h, &SimConfig::default());
    let mut pose = Pose3d::rest(Vector3::new(0.0, 0.0, 1.0), 0.0);
    pose.root_pos.x = f64::NAN;
    world.set_pose(Character::A, &pose);
    world.step_control();
    assert!(world.nonfinite());
    // The world still answers; a reset to a finite pose clears the flag.
    world.set_pose(
        Character::A,
        &Pose3d::rest(Vector3::new(0.0, 0.0, 0.96), 0.0),
    );
    assert!(!world.nonfinite());
    for _ in 0..10 {
        world.step_control();
    }
    assert!(!world.nonfinite());
    let pelvis = world.state(Character::A).body_pos[0];
    assert!(
        pelvis.coords.iter().all(|v| v.is_finite()) && (pelvis.z - 0.96).abs() < 0.1,
        "{pelvis:?}"
    );
}
