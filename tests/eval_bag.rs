//! `duet-train eval --bag`: a bag the real node recorded of its demo with the shipped policy scores as
//! `eval` scores the same clip and policy; bad bags (none of the node's topics, another robot's joints,
//! cut off mid-write, another storage) are refused naming the file and what is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

use duet::humanoid::Humanoid;
use duet::ros::msgs::{
    CharacterStatus, Header, MultiDOFJointState, StringMsg, Time, TrackingStatus, Transform,
};
use duet::ros::outputs::Outputs;
use duet::ros::record::Recorder;
use duet::sim::{Character, Pose3d, SimConfig, World};

const REPO: &str = env!("CARGO_MANIFEST_DIR");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-eval-bag-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs duet-train from the repository root: (success, stdout, stderr).
fn train_cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .current_dir(REPO)
        .args(args)
        .output()
        .expect("run duet-train");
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
fn a_bag_of_the_demo_scores_as_eval_scores_the_clip() {
    let dir = tmp("demo");
    let bag = dir.join("demo.mcap");
    // The node as shipped (params/duet_node.yaml: policies/progressive) on its embedded hand-shake demo, as
    // fast as it can, for two loops of the 75-step clip; its own MCAP recording. DDS stays on 127.0.0.1.
    let domain = 150 + (std::process::id() % 80) as u16 + 1;
    let node = Command::new(env!("CARGO_BIN_EXE_duet-node"))
        .current_dir(REPO)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("RUST_LOG", "warn")
        .args(["--realtime-factor", "0", "--duration", "5", "--record"])
        .arg(&bag)
        .output()
        .expect("run duet-node");
    assert!(
        node.status.success(),
        "{}",
        String::from_utf8_lossy(&node.stderr)
    );
    let summary: serde_json::Value = serde_json::from_str(
        String::from_utf8_lossy(&node.stdout)
            .lines()
            .last()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(summary["ticks"], 150, "{summary}");
    assert_eq!(summary["demo_loop_restarts"], 1, "{summary}");

    let (ok, out, err) = train_cli(&["eval", "--bag", bag.to_str().unwrap()]);
    assert!(ok, "{err}");
    let b = last_json(&out);
    let (ok, out, err) = train_cli(&[
        "eval",
        "--policy",
        "policies/progressive",
        "--split",
        "all",
        "--clips",
        "cmu_18_01_19_01_handshake",
    ]);
    assert!(ok, "{err}");
    let e = last_json(&out);

    // Every step scored, against the ghost the node drew (its own MCAP has no /duet/reference).
    assert_eq!(b["frames"], 150, "{b}");
    assert_eq!(b["reference"]["ghost"], 150, "{b}");
    assert_eq!(b["sources"]["demo"], 150, "{b}");
    assert_eq!(b["success"], e["success"], "bag {b}\neval {e}");
    assert_eq!(b["success"], 1.0);
    assert_eq!(b["falls"], 0);
    let (bag_mm, eval_mm, status_mm) = (
        b["mpjpe_mm"].as_f64().unwrap(),
        e["mpjpe_mm"].as_f64().unwrap(),
        b["status_mpjpe_mm"].as_f64().unwrap(),
    );
    // The bag's positions are forward kinematics of /duet/state's transforms; the node's status measures the
    // simulated bodies, which sit off those by the joint gaps (<= 1.45 mm per body, docs/physics.md).
    // Measured 2026-12-17: 53.536 against 53.553 mm (0.017 mm apart; 52.929 / 52.943 before the node's forward
    // pass took both characters in one batch, as eval's does).
    assert!(
        (bag_mm - status_mm).abs() < 0.1,
        "bag {bag_mm} mm, node's status {status_mm} mm"
    );
    // The node steps the same world with the same policy, each loop started moving on the clip's first
    // frame as eval starts it, towards the same goals (the demo's come from its clip as eval's do,
    // velocities differenced centrally). Measured 2026-12-18: bag 55.32 mm, eval 54.72 mm with the nine-pair
    // default (0.60 mm); bag 51.09, eval 50.31 with the eight-pair one (0.78 mm); bag 53.46, eval 53.84 with the six-pair one before it (0.38 mm; other students of that night 51.79 against 52.20 and 54.08 against 53.92; the default of 12-17,
    // policies/progressive-standing, 52.34 against 52.29;
    // policies/progressive-three-pairs 54.23 against 53.97; another standing student 58.34 against 59.10). Before the demo's goals were the clip's (differenced backward,
    // as a stream's) the standing student's bag was 7.8 mm off its eval. What is left is the dynamics'
    // sensitivity: an observation noise of 1e-7 moves eval itself by 0.5 mm on this clip (1.3 for the
    // student). The reference's bodies move 17.9 mm per frame on average, so a state paired with a
    // neighbouring frame would move the figure by a good part of that; 2 mm holds the measured gap with room.
    assert!(
        (bag_mm - eval_mm).abs() < 2.0,
        "bag {bag_mm} mm, eval {eval_mm} mm"
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn state_msg(names: Vec<String>, stamp: Time) -> MultiDOFJointState {
    let n = names.len();
    MultiDOFJointState {
        header: Header {
            stamp,
            frame_id: "world".into(),
        },
        joint_names: names,
        transforms: vec![
            Transform {
                rotation: duet::ros::msgs::Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0
                },
                ..Default::default()
            };
            n
        ],
        ..Default::default()
    }
}

fn status_msg(stamp: Time) -> TrackingStatus {
    TrackingStatus {
        header: Header {
            stamp,
            frame_id: "world".into(),
        },
        reference_source: "demo".into(),
        characters: Character::ALL
            .iter()
            .map(|c| CharacterStatus {
                name: c.name().into(),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    }
}

/// A recording in the node's layout written with the node's own recorder: `steps` of /duet/state,
/// /duet/status and /duet/markers of a standing pair whose reference is its own start pose.
fn write_node_like_bag(path: &Path, steps: usize) {
    let h = Humanoid::default_description();
    let world = World::new(&h, &SimConfig::default());
    let out = Outputs::new();
    let reference: [Pose3d; 2] = Character::ALL.map(|c| {
        let s = world.state(c);
        Pose3d::rest(
            s.body_pos[0].coords,
            if c == Character::A {
                0.0
            } else {
                std::f64::consts::PI
            },
        )
    });
    let mut rec = Recorder::create(path).unwrap();
    for k in 0..steps {
        let stamp = Time::from_secs((k + 1) as f64 / 30.0);
        let ns = (k as u64 + 1) * 33_333_333;
        rec.write("/duet/state", &out.state(stamp, &world), ns, ns)
            .unwrap();
        rec.write("/duet/status", &status_msg(stamp), ns, ns)
            .unwrap();
        rec.write(
            "/duet/markers",
            &out.markers(stamp, &world, &reference),
            ns,
            ns,
        )
        .unwrap();
    }
    rec.finish().unwrap();
}

fn refused(bag: &Path) -> String {
    let (ok, out, err) = train_cli(&["eval", "--bag", bag.to_str().unwrap()]);
    assert!(!ok, "accepted {}: {out}", bag.display());
    assert!(
        err.contains(&bag.display().to_string()),
        "the error names the file: {err}"
    );
    err
}

#[test]
fn bad_bags_are_refused_naming_the_file_and_what_is_missing() {
    let dir = tmp("bad");

    // The positive control: the node's layout reads, every step scored against the ghost.
    let good = dir.join("good.mcap");
    write_node_like_bag(&good, 40);
    let (ok, out, err) = train_cli(&["eval", "--bag", good.to_str().unwrap()]);
    assert!(ok, "{err}");
    let j = last_json(&out);
    assert_eq!(
        (j["frames"].as_u64(), j["reference"]["ghost"].as_u64()),
        (Some(40), Some(40)),
        "{j}"
    );
    assert!(
        j["mpjpe_mm"].as_f64().unwrap() < 5.0,
        "a pair standing on its own reference: {j}"
    );

    // Only the steps of one reference source: none of these is streamed.
    let (ok, _, err) = train_cli(&[
        "eval",
        "--bag",
        good.to_str().unwrap(),
        "--source",
        "stream",
    ]);
    assert!(
        !ok && err.contains(&good.display().to_string())
            && err.contains("of reference source `stream`"),
        "{err}"
    );

    // Cut off mid-write (a recorder killed before it closed the file): at two thirds, and just before the end.
    let bytes = std::fs::read(&good).unwrap();
    for (name, len) in [
        ("cut.mcap", bytes.len() * 2 / 3),
        ("cut_end.mcap", bytes.len() - 10),
    ] {
        let cut = dir.join(name);
        std::fs::write(&cut, &bytes[..len]).unwrap();
        let err = refused(&cut);
        assert!(err.contains("truncated"), "{err}");
    }

    // A bag without the node's topics.
    let chatter = dir.join("chatter.mcap");
    let mut rec = Recorder::create(&chatter).unwrap();
    rec.write(
        "/chatter",
        &StringMsg {
            data: "hello".into(),
        },
        1,
        1,
    )
    .unwrap();
    rec.finish().unwrap();
    let err = refused(&chatter);
    assert!(
        err.contains("no /duet/state messages") && err.contains("/chatter (std_msgs/msg/String)"),
        "{err}"
    );

    // States but no status: the stamps, impulses and falls come from it.
    let no_status = dir.join("no_status.mcap");
    let mut rec = Recorder::create(&no_status).unwrap();
    let h = Humanoid::default_description();
    rec.write(
        "/duet/state",
        &Outputs::new().state(Time::from_secs(1.0), &World::new(&h, &SimConfig::default())),
        1,
        1,
    )
    .unwrap();
    rec.finish().unwrap();
    let err = refused(&no_status);
    assert!(err.contains("no /duet/status messages"), "{err}");

    // Another robot's joints on /duet/state.
    let robot = dir.join("robot.mcap");
    let mut rec = Recorder::create(&robot).unwrap();
    let t = Time::from_secs(1.0);
    rec.write(
        "/duet/state",
        &state_msg(vec!["base_link".into(), "shoulder_pan_joint".into()], t),
        1,
        1,
    )
    .unwrap();
    rec.write("/duet/status", &status_msg(t), 1, 1).unwrap();
    rec.finish().unwrap();
    let err = refused(&robot);
    assert!(
        err.contains("joint `base_link`") && err.contains("another robot"),
        "{err}"
    );

    // duet's joint names, but only character a's: the first missing joint is named.
    let half = dir.join("half.mcap");
    let mut rec = Recorder::create(&half).unwrap();
    let names: Vec<String> = duet::humanoid::BodyId::all()
        .map(|b| format!("a/{}", b.name()))
        .collect();
    rec.write("/duet/state", &state_msg(names, t), 1, 1)
        .unwrap();
    rec.finish().unwrap();
    let err = refused(&half);
    assert!(
        err.contains("joint `b/Pelvis` missing (24 of 48 given)"),
        "{err}"
    );

    // A rosbag2 directory on SQLite storage: its metadata.yaml is named with the field.
    let sqlite = dir.join("sqlite_bag");
    std::fs::create_dir_all(&sqlite).unwrap();
    std::fs::write(sqlite.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: sqlite3\n  relative_file_paths: [sqlite_bag_0.db3]\n").unwrap();
    let (ok, _, err) = train_cli(&["eval", "--bag", sqlite.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("metadata.yaml")
            && err.contains("storage_identifier")
            && err.contains("sqlite3"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
