//! AMASS and InterHuman `.npz` files, written here in their layouts: axes, joint order, frame rate,
//! and bad input (missing array, NaN) failing with the file and field named.

use std::path::PathBuf;

use duet::humanoid::{BodyId, Humanoid};
use duet::motion::fk::Skeleton;
use duet::motion::import::{detect, import, Format, ImportOptions};
use duet::motion::npz::{read_npz, write_npz, Array};
use nalgebra::Vector3;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("duet_npz_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn arr(shape: &[usize], data: Vec<f64>) -> Array {
    assert_eq!(shape.iter().product::<usize>(), data.len());
    Array {
        shape: shape.to_vec(),
        data,
    }
}

/// `t` frames of SMPL-H parameters: standing upright in a z-up world (root_orient = +90 deg about x,
/// SMPL's y-up body to z-up), left knee (SMPL joint 4) bent by `knee` rad about SMPL's x axis,
/// walking +y at 1 m/s.
fn amass_arrays(t: usize, fps: f64, knee: f64) -> Vec<(&'static str, Array)> {
    let mut poses = vec![0.0; t * 156];
    let mut trans = vec![0.0; t * 3];
    for f in 0..t {
        poses[f * 156] = std::f64::consts::FRAC_PI_2;
        poses[f * 156 + 3 * 4] = knee;
        trans[f * 3 + 1] = f as f64 / fps;
        trans[f * 3 + 2] = 0.95;
    }
    vec![
        ("poses", arr(&[t, 156], poses)),
        ("trans", arr(&[t, 3], trans)),
        ("betas", arr(&[16], vec![0.0; 16])),
        ("mocap_framerate", arr(&[], vec![fps])),
    ]
}

#[test]
fn npz_round_trip_of_arrays() {
    let p = tmp("rt.npz");
    write_npz(&p, &amass_arrays(3, 60.0, 0.3)).unwrap();
    let back = read_npz(&p).unwrap();
    assert_eq!(back["poses"].shape, vec![3, 156]);
    assert_eq!(back["mocap_framerate"].data, vec![60.0]);
    assert_eq!(back["trans"].data[4], 1.0 / 60.0);
}

#[test]
fn amass_axes_joint_order_and_rate() {
    let p = tmp("walk.npz");
    write_npz(&p, &amass_arrays(61, 60.0, 0.5)).unwrap();
    assert_eq!(detect(&p).unwrap(), Format::Amass);
    let h = Humanoid::default_description();
    let clip = import(&[&p], &h, &ImportOptions::default()).unwrap();
    assert_eq!(clip.frames(), 31, "1 s at 60 Hz resampled to 30 Hz");
    assert!(
        clip.meta.retarget.is_none(),
        "no source skeleton to measure against"
    );
    let m = &clip.characters[0];
    let sk = Skeleton::new(&h);
    let poses = sk.forward(m.root(0), &m.rots(0));
    // Upright: the head above the pelvis; SMPL faces +z in its body frame, which the root turns to -y.
    let up = poses.pos[BodyId::from_name("Head").unwrap().0] - poses.pos[0];
    assert!(up.normalize().z > 0.99, "{up:?}");
    let forward = m.rot(0, 0) * Vector3::x();
    assert!(
        (forward - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-6,
        "{forward:?}"
    );
    // SMPL joint 4 (left knee) about SMPL x (the body's left) = our L_Knee about our y.
    let knee = m.rot(0, BodyId::from_name("L_Knee").unwrap().0);
    let axis = knee.axis().unwrap();
    assert!(
        (knee.angle() - 0.5).abs() < 1e-6 && (axis.y - 1.0).abs() < 1e-6,
        "{knee:?}"
    );
    assert!(m.rot(0, BodyId::from_name("R_Knee").unwrap().0).angle() < 1e-6);
    // Walking +y at 1 m/s (scale 1: SMPL bone lengths are not known without its body model).
    assert!(((m.root(30) - m.root(0)).y - 1.0).abs() < 1e-4);
    // Ground alignment: the lowest sole point over the clip is at z = 0.
    let lowest = (0..m.frames())
        .map(|f| sk.lowest_foot_z(&sk.forward(m.root(f), &m.rots(f))))
        .fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() < 1e-5, "{lowest}");
}

#[test]
fn interhuman_record_is_a_pair() {
    let p = tmp("ih.npz");
    let t = 30;
    let mut arrays = Vec::new();
    for (person, x) in [("person1", 0.0), ("person2", 1.5)] {
        let mut trans = vec![0.0; t * 3];
        let mut root = vec![0.0; t * 3];
        for f in 0..t {
            trans[f * 3] = x;
            trans[f * 3 + 2] = 0.95;
            root[f * 3] = std::f64::consts::FRAC_PI_2;
        }
        let names: [&'static str; 4] = if person == "person1" {
            [
                "person1/trans",
                "person1/root_orient",
                "person1/pose_body",
                "person1/betas",
            ]
        } else {
            [
                "person2_trans",
                "person2_root_orient",
                "person2_pose_body",
                "person2_betas",
            ]
        };
        arrays.push((names[0], arr(&[t, 3], trans)));
        arrays.push((names[1], arr(&[t, 3], root)));
        arrays.push((names[2], arr(&[t, 63], vec![0.0; t * 63])));
        arrays.push((names[3], arr(&[10], vec![0.0; 10])));
    }
    write_npz(&p, &arrays).unwrap();
    assert_eq!(detect(&p).unwrap(), Format::InterHuman);
    let clip = import(
        &[&p],
        &Humanoid::default_description(),
        &ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(clip.characters.len(), 2);
    assert_eq!(clip.frames(), 30);
    let d = clip.characters[1].root(0) - clip.characters[0].root(0);
    assert!(
        (d.x - 1.5).abs() < 1e-6 && d.y.abs() < 1e-6,
        "relative placement kept: {d:?}"
    );
}

#[test]
fn missing_array_and_nan_name_file_and_field() {
    let h = Humanoid::default_description();
    let p = tmp("missing.npz");
    let arrays: Vec<_> = amass_arrays(10, 30.0, 0.0)
        .into_iter()
        .filter(|(n, _)| *n != "trans")
        .collect();
    write_npz(&p, &arrays).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing.npz") && e.contains("`trans`") && e.contains("missing"),
        "{e}"
    );

    let p = tmp("nan.npz");
    let mut arrays = amass_arrays(10, 30.0, 0.0);
    arrays[0].1.data[3 * 156 + 7] = f64::NAN;
    write_npz(&p, &arrays).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nan.npz") && e.contains("`poses`") && e.contains("row 3, column 7"),
        "{e}"
    );

    let p = tmp("ih_missing.npz");
    write_npz(&p, &[("person1/trans", arr(&[2, 3], vec![0.0; 6]))]).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ih_missing.npz") && e.contains("person1/root_orient"),
        "{e}"
    );
}

/// Fuzzing findings (docs/fuzzing.md): a rate of 5e-6 Hz made 4 frames span 6.6 days and resampling run
/// without end; 0.0004 Hz made a 6 KB file 335 MB of frames; a bone shorter than 0.05 mm or a 1e308 m root made the hand IK panic; a shape whose
/// product overflows.
#[test]
fn fuzzing_findings_are_refused_with_the_field() {
    let h = Humanoid::default_description();
    let p = tmp("slow_rate.npz");
    write_npz(&p, &amass_arrays(4, 5e-6, 0.0)).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("slow_rate.npz") && e.contains("frame times") && e.contains("10800 s"),
        "{e}"
    );

    // Within 3 h, but frames seconds apart (a 6 KB record at 0.0004 Hz became 335 MB of frames).
    let p = tmp("sparse_frames.npz");
    write_npz(&p, &amass_arrays(4, 0.5, 0.0)).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sparse_frames.npz") && e.contains("frame times") && e.contains("2 s apart"),
        "{e}"
    );

    for (rate, name) in [(0.0, "zero_rate.npz"), (-30.0, "negative_rate.npz")] {
        let p = tmp(name);
        let mut arrays = amass_arrays(4, 30.0, 0.0);
        arrays.retain(|(n, _)| *n != "mocap_framerate");
        arrays.push(("mocap_framerate", arr(&[], vec![rate])));
        write_npz(&p, &arrays).unwrap();
        let e = import(&[&p], &h, &ImportOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(name) && e.contains("mocap_framerate"), "{e}");
    }

    let p = tmp("far_root.npz");
    let mut arrays = amass_arrays(4, 30.0, 0.0);
    arrays[1].1.data[2 * 3] = 1e308;
    write_npz(&p, &arrays).unwrap();
    let e = import(&[&p], &h, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("far_root.npz") && e.contains("frame 2"), "{e}");

    let mut npy = duet::motion::npz::write_npy(&arr(&[2, 3], vec![0.0; 6]));
    let header = String::from_utf8_lossy(&npy[10..]).to_string();
    let forged = header.replacen("(2, 3)", "(4294967296, 4294967297)", 1);
    npy.truncate(10);
    npy.extend(forged.as_bytes());
    let e = duet::motion::npz::parse_npy(&npy, "array `poses`").unwrap_err();
    assert!(e.contains("`poses`") && e.contains("shape"), "{e}");
}
