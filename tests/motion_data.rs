//! The shipped data set (data/manifest.yaml and its clips), clip files on disk, and the motion
//! subcommands of duet-train end to end (import, inspect, compose; bad input writes nothing).

use std::path::{Path, PathBuf};
use std::process::Command;

use duet::humanoid::Humanoid;
use duet::motion::clip::Clip;
use duet::motion::contact::{frame_ranges, MAX_PENETRATION_M};
use duet::motion::dataset::{Manifest, Split};
use duet::motion::import::inspect;
use duet::motion::library::MotionLibrary;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet_data_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn train(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn last_json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout.lines().last().expect("output")).expect("last line is JSON")
}

#[test]
fn shipped_manifest_and_clips_load_and_meet_the_goals() {
    let h = Humanoid::default_description();
    let m = Manifest::load(&repo("data/manifest.yaml")).unwrap();
    assert!(
        m.clips.iter().any(|e| e.split == Split::Test)
            && m.clips.iter().any(|e| e.split == Split::Train)
    );
    let real_pairs: Vec<_> = m
        .clips
        .iter()
        .filter(|e| e.characters == 2 && !e.synthetic)
        .collect();
    assert_eq!(
        real_pairs.len(),
        13,
        "every CMU two-person trial of the raw folders (../shared/data and data/raw)"
    );
    // The test split is the held-out real pairs, and nothing else.
    for e in m.clips.iter().filter(|e| e.split == Split::Test) {
        assert!(
            e.characters == 2 && !e.synthetic,
            "{} is in the test split",
            e.name
        );
    }
    assert_eq!(m.clips.iter().filter(|e| e.split == Split::Test).count(), 2);
    assert!(
        m.clips.iter().filter(|e| e.synthetic).count() >= 1,
        "at least one composed interaction"
    );
    for e in &m.clips {
        let clip = Clip::load(&repo("data").join(&e.path)).unwrap();
        assert_eq!(clip.frames(), e.frames, "{}", e.name);
        assert_eq!(clip.characters.len(), e.characters, "{}", e.name);
        assert_eq!(clip.meta.synthetic, e.synthetic, "{}", e.name);
        assert_eq!(clip.meta.fps, 30.0);
        let r = inspect(&clip, &h);
        assert!(
            r.foot_penetration_cm_max <= 1.0,
            "{}: {}",
            e.name,
            r.foot_penetration_cm_max
        );
        if e.tags.iter().any(|t| t == "cmu") {
            let err = r.bone_dir_err_deg_mean.expect("measured for CMU clips");
            assert!(err <= 3.0, "{}: bone direction error {err}", e.name);
        }
        if e.characters == 2 && !e.synthetic {
            let (ours, src) = (
                r.hand_dist_min_m.unwrap(),
                r.source_hand_dist_min_m.unwrap(),
            );
            assert!(
                (ours - src).abs() <= 0.05,
                "{}: hand distance {ours} vs source {src}",
                e.name
            );
        }
        // Pairs: the manifest's plausibility figures are the clip's, and no shipped pair is deeper
        // than the bar composition is held to.
        match &r.contact {
            Some(c) => {
                assert!(
                    c.penetration_max_m <= MAX_PENETRATION_M,
                    "{}: {} m deep",
                    e.name,
                    c.penetration_max_m
                );
                assert_eq!(
                    e.penetration_max_mm,
                    Some((c.penetration_max_m * 10_000.0).round() / 10.0),
                    "{}",
                    e.name
                );
                assert_eq!(
                    e.contact_frames.as_deref(),
                    Some(frame_ranges(&c.contact_frames).as_str()),
                    "{}",
                    e.name
                );
                let kinds: Vec<String> = c.kinds().iter().map(|k| k.to_string()).collect();
                assert_eq!(e.contact_kinds.as_ref(), Some(&kinds), "{}", e.name);
            }
            None => assert!(
                e.penetration_max_mm.is_none() && e.contact_frames.is_none(),
                "{}",
                e.name
            ),
        }
    }
    let demo = duet::motion::dataset::demo_clip();
    assert!(demo.is_pair() && !demo.meta.synthetic);
    let lib =
        MotionLibrary::from_manifest(&repo("data/manifest.yaml"), &h, Some(Split::Test)).unwrap();
    assert_eq!(
        lib.clips.len(),
        m.clips.iter().filter(|e| e.split == Split::Test).count()
    );
}

#[test]
fn clip_file_round_trip_is_exact_and_writes_are_atomic() {
    let src = Clip::load(&repo("data/cmu_18_01_19_01_handshake.safetensors")).unwrap();
    let dir = tmp_dir("rt");
    let p = dir.join("copy.safetensors");
    src.save(&p).unwrap();
    assert_eq!(Clip::load(&p).unwrap(), src);
    // Saving is deterministic: the same clip gives the same bytes (so `data rebuild` diffs cleanly).
    let p2 = dir.join("copy2.safetensors");
    src.save(&p2).unwrap();
    assert!(
        std::fs::read(&p).unwrap() == std::fs::read(&p2).unwrap(),
        "two saves of one clip differ"
    );
    std::fs::remove_file(&p2).unwrap();
    // A clip that fails validation leaves the earlier file untouched and no temporary behind.
    let mut bad = src.clone();
    bad.characters[1].root_pos[5][0] = f32::NAN;
    let e = bad.save(&p).unwrap_err().to_string();
    assert!(
        e.contains("copy.safetensors") && e.contains("b.root_pos[5]"),
        "{e}"
    );
    assert_eq!(Clip::load(&p).unwrap(), src);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    // A damaged file is an error naming it.
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(dir.join("cut.safetensors"), &bytes[..bytes.len() / 2]).unwrap();
    let e = Clip::load(&dir.join("cut.safetensors"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cut.safetensors"), "{e}");
}

#[test]
fn import_and_inspect_commands_print_json() {
    let dir = tmp_dir("cli");
    let out = dir.join("pair.safetensors");
    let (a, b) = (
        repo("data/fixtures/18_01_first150.bvh"),
        repo("data/fixtures/19_01_first150.bvh"),
    );
    let (ok, stdout, stderr) = train(&[
        "import",
        "--out",
        out.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let j = last_json(&stdout);
    assert_eq!(j["characters"], 2);
    let (ok, stdout, stderr) = train(&["inspect", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let j = last_json(&stdout);
    for key in [
        "frames",
        "fps",
        "characters",
        "bone_dir_err_deg_mean",
        "foot_penetration_cm_max",
    ] {
        assert!(j.get(key).is_some(), "missing {key}: {j}");
    }
    assert_eq!(j["frames"], 38);
    assert_eq!(j["fps"], 30.0);
    assert!(j["bone_dir_err_deg_mean"].as_f64().unwrap() <= 3.0);
    assert!(stdout.contains("closest hand distance"));
}

#[test]
fn compose_command_marks_the_clip_synthetic() {
    let dir = tmp_dir("compose");
    let out = dir.join("c.safetensors");
    let (a, b) = (
        repo("data/deepmimic_punch.safetensors"),
        repo("data/cmu_141_16_wave.safetensors"),
    );
    let (ok, stdout, stderr) = train(&[
        "import",
        "--compose",
        "--gap",
        "0.2",
        "--out",
        out.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("within 0.200 m"), "{stdout}");
    let clip = Clip::load(&out).unwrap();
    assert!(clip.meta.synthetic && clip.is_pair());
    let (ok, stdout, _) = train(&[
        "import",
        "--compose",
        "--distance",
        "1.5",
        "--hold-b",
        "--out",
        out.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(ok);
    assert_eq!(last_json(&stdout)["synthetic"], true);
}

/// The punch placed 0.12 m from the waving partner's trunk (the placement shipped until 2026-12-17) puts
/// a's elbow 102 mm deep in b's chest: refused, naming the frame and the bodies, and nothing written.
#[test]
fn a_composed_fist_inside_the_partner_is_refused_naming_frame_and_bodies() {
    let dir = tmp_dir("implausible");
    let out = dir.join("fist_inside.safetensors");
    let (a, b) = (
        repo("data/deepmimic_punch.safetensors"),
        repo("data/cmu_141_16_wave.safetensors"),
    );
    let (ok, _, stderr) = train(&[
        "import",
        "--compose",
        "--gap",
        "0.12",
        "--out",
        out.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(!ok, "an interpenetrating placement must be refused");
    for needle in [
        "interpenetrate",
        "frame 49",
        "a's R_Elbow",
        "b's Chest",
        "humanoid3d_punch.txt",
        "141_16.bvh",
        "the bar is 75 mm",
    ] {
        assert!(stderr.contains(needle), "missing `{needle}`: {stderr}");
    }
    assert!(!out.exists(), "nothing may be written");
    // The library call gives the typed error with the same facts.
    let h = Humanoid::default_description();
    let (ca, cb) = (Clip::load(&a).unwrap(), Clip::load(&b).unwrap());
    let e =
        duet::motion::compose::compose_at_gap(&ca, &cb, &Default::default(), 0.12, &h).unwrap_err();
    match e {
        duet::Error::Implausible {
            frame,
            body_a,
            body_b,
            depth_m,
            max_m,
            ..
        } => {
            assert_eq!(
                (frame, body_a.as_str(), body_b.as_str()),
                (49, "R_Elbow", "Chest")
            );
            assert!(
                depth_m > max_m && max_m == MAX_PENETRATION_M,
                "{depth_m} vs {max_m}"
            );
        }
        other => panic!("expected Implausible, got {other}"),
    }
}

#[test]
fn inspect_of_a_pair_prints_its_contact() {
    let (ok, stdout, stderr) = train(&[
        "inspect",
        repo("data/cmu_22_12_23_12_stumble.safetensors")
            .to_str()
            .unwrap(),
    ]);
    assert!(ok, "{stderr}");
    for needle in [
        "penetration max",
        "contact frames",
        "contact kinds   hands, arm, body",
        "a R_Wrist    b L_Shoulder",
    ] {
        assert!(stdout.contains(needle), "missing `{needle}`: {stdout}");
    }
    let j = last_json(&stdout);
    assert!(j["contact"]["penetration_max_m"].as_f64().unwrap() > 0.0);
    assert!(!j["contact"]["contact_frames"]
        .as_array()
        .unwrap()
        .is_empty());
}

#[test]
fn bad_input_fails_naming_file_and_line_and_writes_nothing() {
    let dir = tmp_dir("bad");
    let text = std::fs::read_to_string(repo("data/fixtures/16_11_first40.bvh"))
        .unwrap()
        .replace("\r\n", "\n");
    let mut lines: Vec<&str> = text.lines().collect();
    lines.truncate(lines.len() - 3);
    let cases = [
        ("truncated.bvh", lines.join("\n"), "truncated"),
        (
            "unknown.bvh",
            text.replacen("JOINT LeftLeg", "JOINT LeftShin", 1),
            "LeftShin",
        ),
        (
            "nan.bvh",
            text.replacen("\n-", "\nnan ", 1).replacen(" -", " nan", 1),
            "nan",
        ),
    ];
    for (name, content, needle) in cases {
        let input = dir.join(name);
        std::fs::write(&input, content).unwrap();
        let out = dir.join(format!("{name}.safetensors"));
        let (ok, _, stderr) = train(&[
            "import",
            "--out",
            out.to_str().unwrap(),
            input.to_str().unwrap(),
        ]);
        assert!(!ok, "{name} should fail");
        assert!(
            stderr.contains(name) && stderr.contains("line") && stderr.contains(needle),
            "{name}: {stderr}"
        );
        assert!(!out.exists(), "{name}: nothing may be written");
    }
    // An .npz missing an array.
    let npz = dir.join("poses_only.npz");
    duet::motion::npz::write_npz(
        &npz,
        &[(
            "poses",
            duet::motion::npz::Array {
                shape: vec![2, 156],
                data: vec![0.0; 312],
            },
        )],
    )
    .unwrap();
    let out = dir.join("npz.safetensors");
    let (ok, _, stderr) = train(&[
        "import",
        "--out",
        out.to_str().unwrap(),
        npz.to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("poses_only.npz") && stderr.contains("`trans`"),
        "{stderr}"
    );
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e
                .as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "safetensors"))
            .count(),
        0
    );
}

/// The raw trial the repository carries (data/raw) rebuilds into the shipped clip with no `../shared`,
/// and a rebuild whose folders lack a raw file is refused naming the file and the folders, writing nothing.
#[test]
fn the_carried_raw_trial_gives_the_shipped_clip_and_a_missing_raw_file_is_named() {
    let h = Humanoid::default_description();
    let raw = |t: &str| repo(&format!("data/raw/mocap/cmu/interaction/{t}.bvh"));
    let shipped = Clip::load(&repo("data/cmu_22_08_23_08_hold_hands.safetensors")).unwrap();
    let opts = duet::motion::import::ImportOptions {
        description: Some(
            shipped
                .meta
                .description
                .split("; BVH")
                .next()
                .unwrap()
                .to_string(),
        ),
        ..Default::default()
    };
    let built = duet::motion::import::import(&[&raw("22_08"), &raw("23_08")], &h, &opts).unwrap();
    assert_eq!(
        built.characters, shipped.characters,
        "the same motion, bit for bit"
    );
    assert_eq!(built.frames(), 57);

    let out = tmp_dir("raw_missing");
    let (ok, _, err) = train(&[
        "data",
        "rebuild",
        "--shared",
        repo("data/raw").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("mocap/cmu/interaction/18_01.bvh")
            && err.contains("in none of the raw folders")
            && err.contains("data/raw"),
        "{err}"
    );
    assert!(
        !out.join("manifest.yaml").exists() && std::fs::read_dir(&out).unwrap().next().is_none(),
        "nothing written"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
