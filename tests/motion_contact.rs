//! The plausibility measure of a two-character reference on poses whose answer is known: two T-poses
//! side by side, a's left hand pointing at b's right hand, at a chosen overlap.

use duet::humanoid::{BodyId, Humanoid, NUM_BODIES};
use duet::motion::clip::{CharacterMotion, Clip, ClipMeta};
use duet::motion::contact::{pair_contact, CONTACT_DISTANCE_M};
use duet::motion::fk::Skeleton;
use nalgebra::{UnitQuaternion, Vector3};

/// The hand capsules of params/humanoid.yaml: from 0.01 to 0.06 m along the hand (+y left, -y right),
/// radius 0.022 m.
const HAND_TIP: f64 = 0.06 + 0.022;

/// A 3-frame pair of rest T-poses, b beside a (on a's left) so that the hand capsules' tips are `gap` m
/// apart along y (negative: overlapping).
fn hands_at(gap: f64) -> Clip {
    let h = Humanoid::default_description();
    let rest = Skeleton::new(&h).rest_positions();
    let (l, r) = (
        BodyId::from_name("L_Hand").unwrap().0,
        BodyId::from_name("R_Hand").unwrap().0,
    );
    // a's left tip at y = rest[l].y + HAND_TIP; b's right tip at D + rest[r].y - HAND_TIP.
    let d = gap + rest[l].y + HAND_TIP - rest[r].y + HAND_TIP;
    let mut a = CharacterMotion::default();
    let mut b = CharacterMotion::default();
    let rots = [UnitQuaternion::identity(); NUM_BODIES];
    for _ in 0..3 {
        a.push(Vector3::new(0.0, 0.0, 1.0), &rots);
        b.push(Vector3::new(0.0, d, 1.0), &rots);
    }
    let meta = ClipMeta {
        fps: 30.0,
        source: "test".into(),
        licence: "test".into(),
        synthetic: true,
        description: String::new(),
        retarget: None,
    };
    Clip {
        meta,
        characters: vec![a, b],
    }
}

#[test]
fn overlapping_hands_give_their_depth_and_bodies() {
    let h = Humanoid::default_description();
    let c = pair_contact(&hands_at(-0.02), &h).expect("a pair");
    assert!(
        (c.penetration_max_m - 0.02).abs() < 2e-4,
        "depth {}",
        c.penetration_max_m
    );
    let (frame, a, b) = c.penetration_at.clone().unwrap();
    assert_eq!((frame, a.as_str(), b.as_str()), (0, "L_Hand", "R_Hand"));
    assert_eq!(c.contact_frames, vec![0, 1, 2]);
    assert_eq!(c.contact_share, 1.0);
    assert_eq!(c.kinds(), vec!["hands"]);
    assert_eq!(
        c.touching.len(),
        1,
        "only the hands touch: {:?}",
        c.touching
    );
}

#[test]
fn near_hands_touch_without_depth_and_far_hands_do_not_touch() {
    let h = Humanoid::default_description();
    let near = pair_contact(&hands_at(0.5 * CONTACT_DISTANCE_M), &h).unwrap();
    assert_eq!(near.penetration_max_m, 0.0);
    assert!(near.penetration_at.is_none());
    assert_eq!(near.contact_frames, vec![0, 1, 2], "within 1 cm is contact");
    let far = pair_contact(&hands_at(1.5 * CONTACT_DISTANCE_M), &h).unwrap();
    assert!(far.contact_frames.is_empty() && far.touching.is_empty());
    assert_eq!(far.kinds(), vec!["none"]);
    assert_eq!(far.contact_share, 0.0);
}

#[test]
fn a_single_character_has_no_contact_report() {
    let mut clip = hands_at(0.0);
    clip.characters.truncate(1);
    assert!(pair_contact(&clip, &Humanoid::default_description()).is_none());
}
