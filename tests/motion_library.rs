//! Forward kinematics against hand-computed positions, interpolation at arbitrary times, and body and
//! joint velocities by finite differences, on clips built here.

use duet::humanoid::{BodyId, Humanoid, NUM_BODIES};
use duet::motion::clip::{CharacterMotion, Clip, ClipMeta};
use duet::motion::dataset::Split;
use duet::motion::fk::Skeleton;
use duet::motion::library::MotionLibrary;
use nalgebra::{Point3, UnitQuaternion, Vector3};

fn id(name: &str) -> usize {
    BodyId::from_name(name).unwrap().0
}

fn rx(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
}
fn ry(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}
fn rz(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

#[test]
fn fk_of_a_two_joint_chain_matches_hand_computed_positions() {
    // Offsets from params/humanoid.yaml: L_Hip (0, 0.085, -0.07) from the pelvis, L_Knee and L_Ankle
    // (0, 0, -0.41) each. Hip turned +90 deg about x: the thigh (0, 0, -0.41) becomes (0, +0.41, 0).
    // Knee turned +90 deg about y (after the hip's x): the shin (0, 0, -0.41) -> Ry: (-0.41, 0, 0) -> Rx: same.
    let h = Humanoid::default_description();
    let sk = Skeleton::new(&h);
    let mut local = [UnitQuaternion::identity(); NUM_BODIES];
    local[id("L_Hip")] = rx(std::f64::consts::FRAC_PI_2);
    local[id("L_Knee")] = ry(std::f64::consts::FRAC_PI_2);
    let p = sk.forward(Vector3::new(0.0, 0.0, 1.0), &local);
    let close = |a: Point3<f64>, b: [f64; 3]| (a - Point3::from(b)).norm() < 1e-12;
    assert!(close(p.pos[id("L_Hip")], [0.0, 0.085, 0.93]));
    assert!(
        close(p.pos[id("L_Knee")], [0.0, 0.495, 0.93]),
        "{:?}",
        p.pos[id("L_Knee")]
    );
    assert!(
        close(p.pos[id("L_Ankle")], [-0.41, 0.495, 0.93]),
        "{:?}",
        p.pos[id("L_Ankle")]
    );
    // World rotation = parent's world rotation times the local one.
    assert!(p.rot[id("L_Ankle")].angle_to(&(local[id("L_Hip")] * local[id("L_Knee")])) < 1e-12);
    // The root rotation (index 0) turns everything: 90 deg about z maps +y to -x.
    local[0] = rz(std::f64::consts::FRAC_PI_2);
    let p = sk.forward(Vector3::zeros(), &local);
    assert!(
        close(p.pos[id("L_Hip")], [-0.085, 0.0, -0.07]),
        "{:?}",
        p.pos[id("L_Hip")]
    );
}

/// A clip where the root moves at `v` m/s and yaws at `w` rad/s, and the left elbow bends about z at
/// `e` rad/s (hinge L_Elbow_z).
fn moving_clip(v: f64, w: f64, e: f64) -> Clip {
    let mut m = CharacterMotion::default();
    for f in 0..31 {
        let t = f as f64 / 30.0;
        let mut rots = [UnitQuaternion::identity(); NUM_BODIES];
        rots[0] = rz(w * t);
        rots[id("L_Elbow")] = rz(-e * t);
        m.push(Vector3::new(v * t, 0.0, 0.96), &rots);
    }
    Clip {
        meta: ClipMeta {
            fps: 30.0,
            source: "test".into(),
            licence: "CC0".into(),
            synthetic: true,
            description: String::new(),
            retarget: None,
        },
        characters: vec![m],
    }
}

#[test]
fn interpolation_at_arbitrary_times() {
    let h = Humanoid::default_description();
    let mut lib = MotionLibrary::new(&h);
    lib.add("m", moving_clip(1.5, 0.9, 0.6), Split::Train, vec![]);
    let (root, local) = lib.pose_at(0, 0, 0.51);
    assert!(
        (root.x - 1.5 * 0.51).abs() < 1e-6,
        "lerp of the root: {}",
        root.x
    );
    assert!(
        (local[0].angle() - 0.9 * 0.51).abs() < 1e-6,
        "slerp of the rotation"
    );
    // Clamped outside the clip.
    assert!((lib.pose_at(0, 0, 5.0).0.x - 1.5).abs() < 1e-6);
    assert!(lib.pose_at(0, 0, -1.0).0.x.abs() < 1e-9);
}

#[test]
fn body_and_joint_velocities_by_finite_differences() {
    let h = Humanoid::default_description();
    let mut lib = MotionLibrary::new(&h);
    let (v, w, e) = (1.2, 0.8, 0.5);
    lib.add("m", moving_clip(v, w, e), Split::Train, vec![]);
    let f = lib.frame_at(0, 0, 0.5);
    // Root: linear velocity v along x, angular velocity w about z.
    assert!(
        (f.body_linvel[0] - Vector3::new(v, 0.0, 0.0)).norm() < 1e-5,
        "{:?}",
        f.body_linvel[0]
    );
    assert!(
        (f.body_angvel[0] - Vector3::new(0.0, 0.0, w)).norm() < 1e-5,
        "{:?}",
        f.body_angvel[0]
    );
    // A body off the root axis also moves with w x r (rigid rotation about the root).
    let hip = id("L_Hip");
    let r = f.body_pos[hip] - f.body_pos[0];
    let expected = Vector3::new(v, 0.0, 0.0) + Vector3::new(0.0, 0.0, w).cross(&r);
    assert!(
        (f.body_linvel[hip] - expected).norm() < 1e-3,
        "{:?} vs {expected:?}",
        f.body_linvel[hip]
    );
    // Joint: the elbow's z hinge moves at -e rad/s, the others rest.
    let dof = 3 * (id("L_Elbow") - 1);
    assert!(
        (f.hinge_angle[dof + 2] - (-e * 0.5)).abs() < 1e-6,
        "{}",
        f.hinge_angle[dof + 2]
    );
    assert!(
        (f.hinge_vel[dof + 2] + e).abs() < 1e-5,
        "{}",
        f.hinge_vel[dof + 2]
    );
    assert!(f.hinge_vel[dof].abs() < 1e-6 && f.hinge_vel[dof + 1].abs() < 1e-6);
    // World angular velocity of the forearm = root's + elbow's (about z too).
    assert!((f.body_angvel[id("L_Elbow")] - Vector3::new(0.0, 0.0, w - e)).norm() < 1e-5);
}

#[test]
fn reference_frames_match_the_simulator_frames() {
    // Teleport both characters onto reference frames and read the simulator's own read-outs back.
    // (Linear velocities are not compared here: right after `set_pose` the world reports them about a
    // stale centre of mass until the next step, a simulator matter.)
    use duet::sim::{Character, SimConfig, World};
    let h = Humanoid::default_description();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/manifest.yaml");
    let lib = MotionLibrary::from_manifest(&path, &h, None).unwrap();
    let pair = lib
        .clips
        .iter()
        .position(|c| c.name == "cmu_18_01_19_01_handshake")
        .unwrap();
    let mut world = World::new(&h, &SimConfig::default());
    for t in [0.0, 0.83, 1.2] {
        for (ch, c) in [(0, Character::A), (1, Character::B)] {
            let r = lib.frame_at(pair, ch, t);
            world.set_pose(c, &r.sim_pose());
            let s = world.state(c);
            for j in 0..NUM_BODIES {
                assert!(
                    (s.body_pos[j] - r.body_pos[j]).norm() < 1e-4,
                    "t {t} body {j}: position"
                );
                assert!(
                    s.body_rot[j].angle_to(&r.body_rot[j]) < 1e-4,
                    "t {t} body {j}: rotation"
                );
                assert!(
                    (s.body_angvel[j] - r.body_angvel[j]).norm() < 1e-3,
                    "t {t} body {j}: angular velocity"
                );
            }
            for d in 0..duet::humanoid::NUM_DOFS {
                assert!(
                    (s.hinge_angle[d] - r.hinge_angle[d]).abs() < 1e-3,
                    "t {t} dof {d}: hinge angle"
                );
                assert!(
                    (s.hinge_vel[d] - r.hinge_vel[d]).abs() < 1e-2,
                    "t {t} dof {d}: hinge rate {} vs {}",
                    s.hinge_vel[d],
                    r.hinge_vel[d]
                );
            }
        }
    }
}
