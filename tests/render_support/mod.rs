//! Shared by the `render_*` tests: poses computed independently of any producer, and image checks.
#![allow(dead_code)]

use duet::humanoid::{hinge_rotation, BodyId, Humanoid, NUM_BODIES};
use duet::render::{BodyPoses, Caption, CaptionCharacter, Frame, Image};
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// Forward kinematics written out for the tests: world joint frames from a root pose and per-body
/// hinge angles (x, y, z) relative to the parent.
pub fn pose(h: &Humanoid, name: &str, root_pos: Vector3<f64>, yaw: f64, hinges: &[(&str, [f64; 3])]) -> BodyPoses {
    let mut pos = [Point3::origin(); NUM_BODIES];
    let mut rot = [UnitQuaternion::identity(); NUM_BODIES];
    for b in BodyId::all() {
        let local = hinges
            .iter()
            .find(|(n, _)| *n == b.name())
            .map_or(UnitQuaternion::identity(), |(_, a)| hinge_rotation(*a));
        match b.parent() {
            None => {
                rot[0] = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * local;
                pos[0] = Point3::from(root_pos);
            }
            Some(p) => {
                rot[b.0] = rot[p.0] * local;
                pos[b.0] = pos[p.0] + rot[p.0] * h.offset(b);
            }
        }
    }
    BodyPoses { name: name.to_string(), pos, rot }
}

/// `a` at x = -0.5 facing +x, `b` at x = +0.5 facing -x, both in the rest pose.
pub fn facing_pair(h: &Humanoid) -> (BodyPoses, BodyPoses) {
    let z = h.rest_positions()[0].z;
    (pose(h, "a", Vector3::new(-0.5, 0.0, z), 0.0, &[]), pose(h, "b", Vector3::new(0.5, 0.0, z), std::f64::consts::PI, &[]))
}

/// A pair reaching for a hand-shake: right arms forward and down, a little knee bend.
pub fn handshake_pair(h: &Humanoid) -> (BodyPoses, BodyPoses) {
    let z = h.rest_positions()[0].z - 0.02;
    let arms: &[(&str, [f64; 3])] = &[
        ("R_Shoulder", [0.0, 0.3, 1.2]),
        ("R_Elbow", [0.0, 0.0, 0.5]),
        ("L_Shoulder", [-1.3, 0.0, 0.0]),
        ("L_Hip", [0.0, -0.2, 0.0]),
        ("L_Knee", [0.0, 0.3, 0.0]),
        ("R_Hip", [0.0, -0.1, 0.0]),
        ("R_Knee", [0.0, 0.15, 0.0]),
    ];
    (
        pose(h, "a", Vector3::new(-0.45, 0.1, z), 0.0, arms),
        pose(h, "b", Vector3::new(0.45, -0.1, z), std::f64::consts::PI, arms),
    )
}

pub fn caption(clip: &str, time: f64, names: &[&str]) -> Caption {
    Caption {
        clip: clip.into(),
        time,
        characters: names.iter().map(|n| CaptionCharacter { name: n.to_string(), mpjpe_mm: Some(23.4), expert: Some(1) }).collect(),
    }
}

pub fn frame(characters: Vec<BodyPoses>, ghosts: Vec<BodyPoses>, clip: &str) -> Frame {
    let names: Vec<String> = characters.iter().chain(&ghosts).map(|c| c.name.clone()).collect();
    let mut names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    names.sort();
    names.dedup();
    Frame { characters, ghosts, contacts: vec![], caption: caption(clip, 0.0, &names) }
}

/// Blue-dominant pixels are character `a`'s, red-dominant ones `b`'s (the ground and sky are grey).
pub fn is_a(p: [u8; 3]) -> bool {
    p[2] as i32 - p[0] as i32 > 40
}
pub fn is_b(p: [u8; 3]) -> bool {
    p[0] as i32 - p[2] as i32 > 40
}

pub fn count(img: &Image, y0: usize, pred: impl Fn([u8; 3]) -> bool) -> usize {
    let mut n = 0;
    for y in y0..img.height {
        for x in 0..img.width {
            n += pred(img.pixel(x, y)) as usize;
        }
    }
    n
}

/// Where the tests leave their pictures for a person to look at.
pub fn out_dir() -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&d).unwrap();
    d
}
