//! Retargeting real CMU excerpts (data/fixtures) and DeepMimic-style input onto our humanoid: bone
//! directions, T-pose to T-pose, the pair's shared frame and hand distance, ground contact.

use std::path::{Path, PathBuf};

use duet::humanoid::{BodyId, Humanoid, NUM_BODIES};
use duet::motion::bvh::{self, CMU_UNIT_M};
use duet::motion::fk::Skeleton;
use duet::motion::import::{import, inspect, ImportOptions};
use duet::motion::retarget::{rest_alignment, retarget, Rig};
use duet::motion::source::SourceMotion;
use nalgebra::UnitQuaternion;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/fixtures")
        .join(name)
}

#[test]
fn cmu_pair_excerpt_meets_the_retargeting_goals() {
    let h = Humanoid::default_description();
    let (a, b) = (fixture("18_01_first150.bvh"), fixture("19_01_first150.bvh"));
    let clip = import(&[&a, &b], &h, &ImportOptions::default()).unwrap();
    assert_eq!(clip.characters.len(), 2);
    // 149 frames at 120 Hz (T-pose frame dropped) = 1.233 s -> 38 frames at 30 Hz.
    assert_eq!(clip.frames(), 38);
    let r = inspect(&clip, &h);
    let stats = clip.meta.retarget.as_ref().unwrap();
    for e in &stats.bone_dir_err_deg_mean {
        assert!(*e <= 3.0, "bone direction error {e} deg");
    }
    assert!(
        r.foot_penetration_cm_max <= 1.0,
        "{}",
        r.foot_penetration_cm_max
    );
    // data/README: closest RightHandIndex1 approach 0.29 m at frame 124 (inside the excerpt).
    let src = r.source_hand_dist_min_m.unwrap();
    assert!((src - 0.29).abs() < 0.02, "source hand distance {src}");
    let ours = r.hand_dist_min_m.unwrap();
    assert!(
        (ours - src).abs() <= 0.05,
        "hand distance {ours} vs source {src}"
    );
    // Shared world frame: data/README gives 1.98 m horizontal pelvis separation at the start.
    let (pa, pb) = (clip.characters[0].root(0), clip.characters[1].root(0));
    let sep = ((pa - pb).xy()).norm() / stats.scale[0];
    assert!(
        (sep - 1.98).abs() < 0.1,
        "start separation {sep} m (unscaled)"
    );
}

#[test]
fn cmu_3dsmax_names_retarget_too() {
    let h = Humanoid::default_description();
    let clip = import(
        &[&fixture("131_01_first40.bvh")],
        &h,
        &ImportOptions::default(),
    )
    .unwrap();
    let e = clip.meta.retarget.as_ref().unwrap().bone_dir_err_deg_mean[0];
    assert!(e <= 3.0, "{e}");
    assert_eq!(
        clip.frames(),
        10,
        "40 frames at 120 Hz = 0.325 s -> 10 frames at 30 Hz"
    );
}

/// A source pose whose bones point as ours do in our T-pose must give every local rotation = identity.
fn assert_tpose_maps_to_tpose(m: &SourceMotion) {
    let h = Humanoid::default_description();
    let sk = Skeleton::new(&h);
    let rig = Rig::for_source(m).unwrap();
    let align = rest_alignment(&rig, m, &sk);
    // World rotation wanted per source joint: the inverse alignment where it drives a body of ours,
    // else its parent's (no rotation of its own).
    let n = m.skeleton.len();
    let mut world = vec![UnitQuaternion::identity(); n];
    for s in 0..n {
        let driven = (0..NUM_BODIES).find(|j| rig.drive[*j] == Some(s));
        world[s] = match (driven, m.skeleton.parents[s]) {
            (Some(j), _) => align[j].inverse(),
            (None, Some(p)) => world[p],
            (None, None) => UnitQuaternion::identity(),
        };
    }
    let local: Vec<_> = (0..n)
        .map(|s| match m.skeleton.parents[s] {
            None => world[s],
            Some(p) => world[p].inverse() * world[s],
        })
        .collect();
    let tpose = SourceMotion {
        times: vec![0.0, 1.0],
        root_pos: vec![m.root_pos[0]; 2],
        local_rot: vec![local.clone(), local],
        ..m.clone()
    };
    let out = retarget(&tpose, &rig, &sk, 1.0);
    for j in 0..NUM_BODIES {
        let angle = out.rot(0, j).angle().to_degrees();
        assert!(
            angle < 0.01,
            "{}: {} deg off our T-pose ({})",
            BodyId(j).name(),
            angle,
            m.file
        );
    }
}

#[test]
fn source_tpose_maps_to_our_tpose() {
    assert_tpose_maps_to_tpose(&bvh::load(&fixture("18_01_first150.bvh"), CMU_UNIT_M).unwrap());
    assert_tpose_maps_to_tpose(&bvh::load(&fixture("131_01_first40.bvh"), CMU_UNIT_M).unwrap());
    let dm = duet::motion::deepmimic::parse(&deepmimic_text(3), "walk.txt").unwrap();
    assert_tpose_maps_to_tpose(&dm);
    // The DeepMimic rest pose itself is not a T-pose (arms down): covered below.
}

/// A DeepMimic motion file with `n` frames of its rest pose (arms down), gliding forward at 1 m/s.
fn deepmimic_text(n: usize) -> String {
    let frames: Vec<String> = (0..n)
        .map(|i| {
            let mut v = vec![
                if i + 1 < n { 1.0 / 30.0 } else { 0.0 },
                i as f64 / 30.0,
                0.85,
                0.0,
                1.0,
                0.0,
                0.0,
                0.0,
            ];
            for dofs in [4, 4, 4, 1, 4, 4, 1, 4, 1, 4, 4, 1] {
                if dofs == 4 {
                    v.extend([1.0, 0.0, 0.0, 0.0]);
                } else {
                    v.push(0.0);
                }
            }
            format!(
                "[{}]",
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    format!(
        "{{\"Loop\": \"wrap\", \"Frames\": [\n{}\n]}}",
        frames.join(",\n")
    )
}

#[test]
fn deepmimic_rest_pose_stands_on_the_ground() {
    let dir = std::env::temp_dir().join(format!("duet_dm_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("walk.txt");
    std::fs::write(&p, deepmimic_text(31)).unwrap();
    let h = Humanoid::default_description();
    let clip = import(&[&p], &h, &ImportOptions::default()).unwrap();
    assert_eq!(clip.frames(), 31);
    let sk = Skeleton::new(&h);
    let m = &clip.characters[0];
    // Upright, facing +x, moving +x at 1 m/s scaled by our leg length over DeepMimic's.
    let scale = sk.leg_length / (0.421546 + 0.40987);
    assert!(
        ((m.root(30).x - m.root(0).x) - scale).abs() < 1e-4,
        "{}",
        m.root(30).x
    );
    for f in [0, 15, 30] {
        let lowest = sk.lowest_foot_z(&sk.forward(m.root(f), &m.rots(f)));
        assert!(lowest.abs() < 1e-5, "frame {f}: lowest sole point {lowest}");
        // DeepMimic's rest pose has the arms hanging: our shoulders turn 90 degrees down, nothing else moves.
        let poses = sk.forward(m.root(f), &m.rots(f));
        for (j, q) in m.rots(f).iter().enumerate() {
            let name = BodyId(j).name();
            if name.ends_with("_Shoulder") {
                let elbow = BodyId::from_name(&name.replace("Shoulder", "Elbow"))
                    .unwrap()
                    .0;
                let dir = (poses.pos[elbow] - poses.pos[j]).normalize();
                assert!(
                    (dir.z + 1.0).abs() < 1e-6,
                    "{name}: upper arm {dir:?}, expected straight down"
                );
            } else {
                assert!(q.angle() < 1e-6, "frame {f} {name}: {}", q.angle());
            }
        }
    }
    // Bad DeepMimic input names the frame.
    let bad = deepmimic_text(3).replacen(
        "[0.03333333333333333, 0, 0.85",
        "[0.03333333333333333, 0.85",
        1,
    );
    let e = duet::motion::deepmimic::parse(&bad, "dm.txt")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("dm.txt") && e.contains("Frames[0]") && e.contains("43 values"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unknown_joint_name_is_an_error_naming_joint_and_line() {
    let text = std::fs::read_to_string(fixture("16_11_first40.bvh")).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("JOINT LeftLeg"))
        .unwrap()
        + 1;
    let bad = text.replacen("JOINT LeftLeg", "JOINT LeftShin", 1);
    let m = bvh::parse(&bad, "shin.bvh", CMU_UNIT_M).unwrap();
    let e = Rig::for_source(&m).unwrap_err().to_string();
    assert!(
        e.contains("shin.bvh") && e.contains("LeftShin") && e.contains(&format!("line {line}")),
        "{e}"
    );
}
