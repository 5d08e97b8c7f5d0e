//! Shared by the `render_*` tests: poses computed independently of any producer, and image checks.
#![allow(dead_code)]

use duet::humanoid::{hinge_rotation, BodyId, Humanoid};
use duet::render::{BodyPoses, Caption, CaptionCharacter, Frame, Image};
use duet::sim::Pose3d;
use nalgebra::Vector3;

/// A kinematic pose: root position and heading, and hinge angles (x, y, z) for some bodies.
pub fn kinematic(root_pos: Vector3<f64>, yaw: f64, hinges: &[(&str, [f64; 3])]) -> Pose3d {
    let mut p = Pose3d::rest(root_pos, yaw);
    for (name, angles) in hinges {
        p.local_rot[BodyId::from_name(name).expect("canonical body").0] = hinge_rotation(*angles);
    }
    p
}

pub fn pose(
    h: &Humanoid,
    name: &str,
    root_pos: Vector3<f64>,
    yaw: f64,
    hinges: &[(&str, [f64; 3])],
) -> BodyPoses {
    BodyPoses::from_pose(name, h, &kinematic(root_pos, yaw, hinges))
}

/// Hinge angles of a hand-shake: right arm forward and down, left arm down, a little knee bend.
pub const HANDSHAKE: &[(&str, [f64; 3])] = &[
    ("R_Shoulder", [0.0, 0.3, 1.2]),
    ("R_Elbow", [0.0, 0.0, 0.5]),
    ("L_Shoulder", [-1.3, 0.0, 0.0]),
    ("L_Hip", [0.0, -0.2, 0.0]),
    ("L_Knee", [0.0, 0.3, 0.0]),
    ("R_Hip", [0.0, -0.1, 0.0]),
    ("R_Knee", [0.0, 0.15, 0.0]),
];

/// `a` at x = -0.5 facing +x, `b` at x = +0.5 facing -x, both in the rest pose.
pub fn facing_pair(h: &Humanoid) -> (BodyPoses, BodyPoses) {
    let z = h.rest_positions()[0].z;
    (
        pose(h, "a", Vector3::new(-0.5, 0.0, z), 0.0, &[]),
        pose(h, "b", Vector3::new(0.5, 0.0, z), std::f64::consts::PI, &[]),
    )
}

/// A pair reaching for a hand-shake.
pub fn handshake_pair(h: &Humanoid) -> (BodyPoses, BodyPoses) {
    let z = h.rest_positions()[0].z - 0.02;
    (
        pose(h, "a", Vector3::new(-0.45, 0.1, z), 0.0, HANDSHAKE),
        pose(
            h,
            "b",
            Vector3::new(0.45, -0.1, z),
            std::f64::consts::PI,
            HANDSHAKE,
        ),
    )
}

pub fn caption(clip: &str, time: f64, names: &[&str]) -> Caption {
    Caption {
        clip: clip.into(),
        time,
        characters: names
            .iter()
            .map(|n| CaptionCharacter {
                name: n.to_string(),
                mpjpe_mm: Some(23.4),
                expert: Some(1),
            })
            .collect(),
    }
}

pub fn frame(characters: Vec<BodyPoses>, ghosts: Vec<BodyPoses>, clip: &str) -> Frame {
    let names: Vec<String> = characters
        .iter()
        .chain(&ghosts)
        .map(|c| c.name.clone())
        .collect();
    let mut names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    names.sort();
    names.dedup();
    Frame {
        characters,
        ghosts,
        contacts: vec![],
        objects: vec![],
        caption: caption(clip, 0.0, &names),
    }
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
