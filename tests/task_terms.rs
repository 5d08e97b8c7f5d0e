//! Reward terms against hand-computed values and the 0.5 m termination (issue 7).

use duet::humanoid::{Humanoid, NUM_BODIES, NUM_DOFS};
use duet::motion::library::RefFrame;
use duet::sim::CharacterState;
use duet::task::{reward, terminated, training_terminated, TaskConfig};
use nalgebra::{UnitQuaternion, Vector3};

fn rest_reference(h: &Humanoid) -> RefFrame {
    let pos = h.rest_positions();
    RefFrame {
        root_pos: pos[0].coords,
        local_rot: [UnitQuaternion::identity(); NUM_BODIES],
        body_pos: pos,
        body_rot: [UnitQuaternion::identity(); NUM_BODIES],
        body_linvel: [Vector3::zeros(); NUM_BODIES],
        body_angvel: [Vector3::zeros(); NUM_BODIES],
        hinge_angle: [0.0; NUM_DOFS],
        hinge_vel: [0.0; NUM_DOFS],
    }
}

fn state_at(r: &RefFrame) -> CharacterState {
    CharacterState {
        body_pos: r.body_pos,
        body_rot: r.body_rot,
        body_linvel: r.body_linvel,
        body_angvel: r.body_angvel,
        hinge_angle: r.hinge_angle,
        hinge_vel: r.hinge_vel,
        torque: [0.0; NUM_DOFS],
        pd_target: r.hinge_angle,
        partner_contact_impulse: 0.0,
        object_contact_impulse: 0.0,
        joint_gap_max: 0.0,
    }
}

#[test]
fn perfect_tracking_scores_one() {
    let h = Humanoid::default_description();
    let r = rest_reference(&h);
    let t = reward(&state_at(&r), &r, &TaskConfig::default().reward);
    assert!(
        (t.track - 1.0).abs() < 1e-12 && (t.total - 1.0).abs() < 1e-12,
        "{t:?}"
    );
}

#[test]
fn reward_terms_match_hand_computed_values() {
    let h = Humanoid::default_description();
    let r = rest_reference(&h);
    let mut s = state_at(&r);
    // Every body 0.1 m off in x: mean |dp|^2 = 0.01 -> r_pos = exp(-100 * 0.01) = e^-1.
    for p in s.body_pos.iter_mut() {
        p.x += 0.1;
    }
    // Every body rotated 0.2 rad about z: mean angle^2 = 0.04 -> r_rot = exp(-10 * 0.04) = e^-0.4.
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2);
    for b in s.body_rot.iter_mut() {
        *b = q * *b;
    }
    // Every body moving 1 m/s in y: mean |dv|^2 = 1 -> r_vel = exp(-0.1).
    for v in s.body_linvel.iter_mut() {
        v.y = 1.0;
    }
    // Angular velocity 2 rad/s on 12 of 24 bodies: mean |dw|^2 = 2 -> r_angvel = exp(-0.2).
    for w in s.body_angvel.iter_mut().take(12) {
        w.z = 2.0;
    }
    // Hinge 0 off by 0.69 rad: mean dq^2 = 0.4761 / 69 -> r_joint_pos = exp(-5 * 0.4761 / 69).
    s.hinge_angle[0] = 0.69;
    // Hinge 1 rate 3 rad/s: mean dqd^2 = 9 / 69 -> r_joint_vel = exp(-0.05 * 9 / 69).
    s.hinge_vel[1] = 3.0;
    // Power |10 N m * 3 rad/s| = 30 W -> r_energy = -0.0001 * 30 = -0.003.
    s.torque[1] = -10.0;
    let t = reward(&s, &r, &TaskConfig::default().reward);
    let e = |x: f64| x.exp();
    let expected = [
        (t.pos, e(-1.0)),
        (t.rot, e(-0.4)),
        (t.vel, e(-0.1)),
        (t.angvel, e(-0.2)),
        (t.joint_pos, e(-5.0 * 0.4761 / 69.0)),
        (t.joint_vel, e(-0.05 * 9.0 / 69.0)),
        (t.energy, -0.003),
    ];
    for (got, want) in expected {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    let track = 0.4 * e(-1.0)
        + 0.25 * e(-0.4)
        + 0.1 * e(-0.1)
        + 0.1 * e(-0.2)
        + 0.1 * e(-5.0 * 0.4761 / 69.0)
        + 0.05 * e(-0.05 * 9.0 / 69.0);
    assert!((t.track - track).abs() < 1e-9);
    assert!((t.total - (track - 0.5 * 0.003)).abs() < 1e-9);
}

#[test]
fn termination_at_half_a_metre_mean_body_distance() {
    let h = Humanoid::default_description();
    let r = rest_reference(&h);
    let mut s = state_at(&r);
    for p in s.body_pos.iter_mut() {
        p.z -= 0.49;
    }
    assert!(!terminated(&s, &r, 0.5));
    for p in s.body_pos.iter_mut() {
        p.z -= 0.02;
    }
    assert!(terminated(&s, &r, 0.5));
    // A non-finite state terminates.
    s.body_pos[3].x = f64::NAN;
    assert!(terminated(&s, &r, 0.5));
}

/// PHC's rule as an option of training: one hand 0.3 m off (mean 12.5 mm) ends the episode only when
/// `termination_any_body_m` (default 0.25) is below that; the mean rule still applies either way.
#[test]
fn training_termination_by_any_single_body_is_an_option() {
    let h = Humanoid::default_description();
    let r = rest_reference(&h);
    let mut s = state_at(&r);
    s.body_pos[18].x += 0.3;
    let phc = TaskConfig::default();
    assert_eq!(
        phc.termination_any_body_m, 0.25,
        "PHC's rule is the default (docs/learning.md)"
    );
    assert!(training_terminated(&s, &r, &phc));
    // A section written before the option existed keeps its meaning: off.
    let old: TaskConfig = serde_yaml::from_str("termination_distance: 0.5").unwrap();
    assert_eq!(old.termination_any_body_m, 0.0);
    assert!(!training_terminated(&s, &r, &old));
    let off = TaskConfig {
        termination_any_body_m: 0.0,
        ..TaskConfig::default()
    };
    assert!(!training_terminated(&s, &r, &off));
    let lax = TaskConfig {
        termination_any_body_m: 0.35,
        ..TaskConfig::default()
    };
    assert!(!training_terminated(&s, &r, &lax));
    for p in s.body_pos.iter_mut() {
        p.z -= 0.6;
    }
    assert!(
        training_terminated(&s, &r, &lax),
        "the mean rule still ends it"
    );
    assert!(TaskConfig {
        termination_any_body_m: -1.0,
        ..TaskConfig::default()
    }
    .validate("t.yaml")
    .unwrap_err()
    .to_string()
    .contains("task.termination_any_body_m"));
}
