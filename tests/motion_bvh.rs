//! BVH reading: real CMU excerpts (data/fixtures), line endings, units and axes, channel order, the fake
//! T-pose frame, and every kind of malformed file.

use std::path::{Path, PathBuf};

use duet::motion::bvh::{self, CMU_UNIT_M};
use nalgebra::{UnitQuaternion, Vector3};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/fixtures")
        .join(name)
}

fn read(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).unwrap()
}

#[test]
fn crlf_and_lf_parse_identically() {
    let crlf = read("16_11_first40.bvh");
    assert!(crlf.contains("\r\n"));
    let lf = crlf.replace("\r\n", "\n");
    let a = bvh::parse(&crlf, "f", CMU_UNIT_M).unwrap();
    let b = bvh::parse(&lf, "f", CMU_UNIT_M).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.frames(), 40, "16_11 has no converter T-pose frame");
    assert_eq!(a.skeleton.len(), 31);
}

#[test]
fn converter_tpose_frame_is_dropped() {
    let m = bvh::load(&fixture("18_01_first150.bvh"), CMU_UNIT_M).unwrap();
    assert_eq!(m.frames(), 149);
    assert!(m.notes.iter().any(|n| n.contains("T-pose")));
    assert!((m.times[1] - 1.0 / 120.0).abs() < 1e-12);
}

/// A two-joint BVH written by hand: units, axes and a non-commuting channel order.
const TINY: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 0 0 0 30 40 50
1 2 3 0 0 0 30 40 50
";

#[test]
fn units_axes_and_channel_order() {
    let m = bvh::parse(TINY, "tiny.bvh", CMU_UNIT_M).unwrap();
    // y-up, +z forward, +x left  ->  ours: x forward, y left, z up.
    let u = CMU_UNIT_M;
    assert!((m.skeleton.offsets[1] - Vector3::new(0.0, 0.0, 10.0 * u)).norm() < 1e-12);
    assert!((m.root_pos[0] - Vector3::new(3.0 * u, 1.0 * u, 2.0 * u)).norm() < 1e-12);
    assert_eq!(m.times, vec![0.0, 1.0 / 30.0]);
    // Z then X then Y (intrinsic): R = Rz(30) Rx(40) Ry(50) in BVH axes; BVH x, y, z are our y, z, x.
    let d = f64::to_radians;
    let expected = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), d(30.0))
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), d(40.0))
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), d(50.0));
    assert!(
        m.local_rot[0][1].angle_to(&expected) < 1e-9,
        "{:?}",
        m.local_rot[0][1]
    );
}

fn expect_err(text: &str, needles: &[&str]) {
    let e = bvh::parse(text, "bad.bvh", CMU_UNIT_M)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.bvh"), "error should name the file: {e}");
    for n in needles {
        assert!(e.contains(n), "error should contain `{n}`: {e}");
    }
}

/// Line number (1-based) of the `k`-th frame row of a BVH text.
fn row_line(text: &str, k: usize) -> usize {
    let motion = text.lines().position(|l| l.trim() == "MOTION").unwrap();
    motion + 1 + 3 + k
}

#[test]
fn truncated_file_names_the_line() {
    let text = read("16_11_first40.bvh");
    let cut: Vec<&str> = text.split_inclusive('\n').collect();
    let truncated: String = cut[..cut.len() - 5].concat();
    expect_err(
        &truncated,
        &[
            "truncated",
            "Frames: 40",
            "35 frame rows",
            &format!("line {}", cut.len() - 5),
        ],
    );
    // Cut inside the hierarchy.
    let head: String = text.lines().take(20).collect::<Vec<_>>().join("\n");
    expect_err(&head, &["MOTION"]);
}

#[test]
fn wrong_channel_count_names_the_line() {
    let text = read("16_11_first40.bvh").replace("\r\n", "\n");
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let l = row_line(&text, 10);
    let mut values: Vec<&str> = lines[l - 1].split_whitespace().collect();
    values.pop();
    lines[l - 1] = values.join(" ");
    expect_err(
        &lines.join("\n"),
        &[&format!("line {l}"), "95 values", "96 channels"],
    );
    // A joint declaring the wrong number of channels in the hierarchy.
    let bad = text.replacen(
        "CHANNELS 3 Zrotation Yrotation Xrotation",
        "CHANNELS 2 Zrotation Yrotation",
        1,
    );
    expect_err(&bad, &["line", "2 channels"]);
}

#[test]
fn non_numeric_and_nan_name_the_line() {
    let text = read("16_11_first40.bvh").replace("\r\n", "\n");
    for bad_token in ["abc", "nan", "NaN", "inf"] {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let l = row_line(&text, 7);
        let mut values: Vec<String> = lines[l - 1].split_whitespace().map(String::from).collect();
        values[12] = bad_token.into();
        lines[l - 1] = values.join(" ");
        expect_err(
            &lines.join("\n"),
            &[&format!("line {l}"), &format!("`{bad_token}`"), "value 13"],
        );
    }
    let bad_offset = text.replacen("OFFSET", "OFFSET x", 2);
    expect_err(&bad_offset, &["line", "`x`"]);
}

/// `text` with `delta` degrees added to the first rotation channel of `joint` in frame row `row`
/// (0-based). The channel's column is found from the hierarchy (the root has 6 channels, others 3).
fn nudge_joint(text: &str, joint: &str, row: usize, delta: f64) -> String {
    let joints: Vec<&str> = text
        .lines()
        .filter_map(|l| {
            let t = l.trim();
            t.strip_prefix("ROOT ")
                .or_else(|| t.strip_prefix("JOINT "))
                .map(str::trim)
        })
        .collect();
    let j = joints
        .iter()
        .position(|n| *n == joint)
        .expect("joint in the hierarchy");
    let col = if j == 0 { 3 } else { 6 + 3 * (j - 1) };
    let line = row_line(text, row) - 1;
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut values: Vec<f64> = lines[line]
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    values[col] += delta;
    lines[line] = values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    lines.join("\n") + "\n"
}

/// Regression (CMU 21_03): the uncaptured finger joints jitter by more than 10 degrees between the
/// first two real frames; the T-pose frame before them is still the converter's and is dropped, so the
/// two files of a pair keep one clock. The same holds for a captured joint (CMU 20_13's first captured
/// frames, below): the tell is the converter's whole-degree pose, not the motion after it.
#[test]
fn the_converter_tpose_is_dropped_whatever_the_motion_after_it() {
    for joint in ["LeftFingerBase", "LeftForeArm"] {
        let text = nudge_joint(&read("19_01_first150.bvh"), joint, 2, 13.0);
        let m = bvh::parse(&text, "19_01_jump.bvh", CMU_UNIT_M).unwrap();
        assert_eq!(
            m.frames(),
            149,
            "the T-pose frame is dropped despite a 13 deg jump at {joint} after it"
        );
    }
    // A first row that is not in whole degrees is not the converter's T-pose: it stays a frame.
    let text = nudge_joint(&read("19_01_first150.bvh"), "LeftForeArm", 0, 0.5);
    let m = bvh::parse(&text, "19_01_first_row_captured.bvh", CMU_UNIT_M).unwrap();
    assert_eq!(m.frames(), 150);
    assert!(!m.notes.iter().any(|n| n.contains("T-pose")));
}

/// CMU 20_13 + 21_13 ("blind man's bluff"), the first 40 rows of each: 20_13's first captured frames
/// jump by 14 deg at a leg joint, which once kept its T-pose while 21_13 lost its own, and the pair was
/// refused for two durations.
#[test]
fn a_pair_whose_first_captured_frames_jump_imports_on_one_clock() {
    use duet::humanoid::Humanoid;
    use duet::motion::import::{import, ImportOptions};
    for name in ["20_13_first40.bvh", "21_13_first40.bvh"] {
        let m = bvh::load(&fixture(name), CMU_UNIT_M).unwrap();
        assert_eq!(m.frames(), 39, "{name}: the T-pose row dropped");
        assert!(m.notes.iter().any(|n| n.contains("T-pose")), "{name}");
    }
    let clip = import(
        &[&fixture("20_13_first40.bvh"), &fixture("21_13_first40.bvh")],
        &Humanoid::default_description(),
        &ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(clip.characters[0].frames(), clip.characters[1].frames());
    // Both files carry the same notes; the clip's description says each once.
    assert_eq!(
        clip.meta
            .description
            .matches("dropped the converter's T-pose frame 0")
            .count(),
        1,
        "{}",
        clip.meta.description
    );
}

/// Two takes of different lengths cannot share a clock: the error names both files and both lengths.
#[test]
fn a_pair_of_different_durations_is_refused_naming_both_files() {
    use duet::humanoid::Humanoid;
    use duet::motion::import::{import, ImportOptions};
    let dir = std::env::temp_dir().join(format!("duet-bvh-durations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = read("19_01_first150.bvh");
    let shorter: Vec<&str> = text.lines().collect();
    let shorter = shorter[..shorter.len() - 1]
        .join("\n")
        .replace("Frames: 150", "Frames: 149")
        + "\n";
    let b = dir.join("19_01_first149.bvh");
    std::fs::write(&b, shorter).unwrap();
    let err = import(
        &[&fixture("18_01_first150.bvh"), &b],
        &Humanoid::default_description(),
        &ImportOptions::default(),
    )
    .unwrap_err()
    .to_string();
    std::fs::remove_dir_all(&dir).ok();
    for part in [
        "18_01_first150.bvh",
        "19_01_first149.bvh",
        "durations differ",
        "149 frames",
        "148 frames",
    ] {
        assert!(err.contains(part), "`{part}` in: {err}");
    }
}

#[test]
fn a_pair_with_finger_jitter_in_one_file_imports_on_one_clock() {
    use duet::humanoid::Humanoid;
    use duet::motion::import::{import, ImportOptions};
    let dir = std::env::temp_dir().join(format!("duet-bvh-jitter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let b = dir.join("19_01_jitter.bvh");
    std::fs::write(
        &b,
        nudge_joint(&read("19_01_first150.bvh"), "LeftFingerBase", 2, 13.0),
    )
    .unwrap();
    let clip = import(
        &[&fixture("18_01_first150.bvh"), &b],
        &Humanoid::default_description(),
        &ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(clip.characters.len(), 2);
    assert_eq!(clip.characters[0].frames(), clip.characters[1].frames());
    std::fs::remove_dir_all(&dir).ok();
}

/// Fuzzing found a channel count of 4294967295 sizing a 64 GB allocation before anything was checked
/// (fuzz/corpus/bvh holds the input; docs/fuzzing.md).
#[test]
fn absurd_channel_count_is_refused_before_allocating() {
    let text = read("16_11_first40.bvh").replace("\r\n", "\n");
    let bad = text.replacen("CHANNELS 6", "CHANNELS 4294967295", 1);
    expect_err(&bad, &["line", "`Hips`", "4294967295 channels"]);
    // `Frames:` claims a billion rows over 40 real ones: the truncation error, not an allocation failure.
    let claim = text
        .lines()
        .map(|l| {
            if l.starts_with("Frames:") {
                "Frames: 1000000000"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    expect_err(&claim, &["truncated", "Frames: 1000000000"]);
}

/// CMU 20_10 (the "360-degree whip", subject A): after the converter's T-pose, 13 frames hold all 96
/// channels at 0, the capture's frames with no data. Read as poses they stood the character at the
/// origin, feet 0.9 m under the floor, and lifting the take onto the floor floated every real frame
/// to a 1.90 m root. They are cut, and the partner's take 21_10 (no such frames) loses the same ones.
#[test]
fn frames_without_captured_data_are_cut_from_both_takes_of_a_pair() {
    use duet::humanoid::Humanoid;
    use duet::motion::import::{import, inspect, ImportOptions};
    let humanoid = Humanoid::default_description();
    let a = bvh::load(&fixture("20_10_first60.bvh"), CMU_UNIT_M).unwrap();
    let empty: Vec<usize> = (0..a.frames()).filter(|&f| a.is_empty_frame(f)).collect();
    assert_eq!(
        empty,
        (0..13).collect::<Vec<_>>(),
        "frames 1-13 of the file, after its T-pose"
    );
    let single = import(
        &[&fixture("20_10_first60.bvh")],
        &humanoid,
        &ImportOptions::default(),
    )
    .unwrap();
    let pair = import(
        &[&fixture("20_10_first60.bvh"), &fixture("21_10_first60.bvh")],
        &humanoid,
        &ImportOptions::default(),
    )
    .unwrap();
    // 59 frames after the T-pose, 46 of them captured: 45/120 s at 30 fps.
    for clip in [&single, &pair] {
        assert_eq!(clip.characters[0].frames(), 12);
        let report = inspect(clip, &humanoid);
        for (c, [lo, hi]) in report.root_height_range_m.iter().enumerate() {
            assert!(
                (0.85..1.1).contains(lo) && (0.85..1.1).contains(hi),
                "character {c}: root {lo:.3}..{hi:.3} m (the source's hips: 0.94-0.96 m)"
            );
        }
        assert!(clip
            .meta
            .description
            .contains("dropped 13 frame(s) at the start"));
        assert!(clip.meta.description.contains("in 20_10_first60.bvh"));
    }
    assert_eq!(pair.characters[1].frames(), 12, "one clock");
    // The pair as if both files began at row 14 (the first captured row of 20_10): the same clip.
    let dir = std::env::temp_dir().join(format!("duet-bvh-empty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let from_row_14 = |name: &str| {
        let text = read(name);
        let first_row = row_line(&text, 0) - 1;
        let mut lines: Vec<&str> = text.lines().collect();
        lines.drain(first_row..first_row + 14);
        let path = dir.join(name.replace("first60", "rows14-59"));
        std::fs::write(
            &path,
            lines.join("\n").replace("Frames: 60", "Frames: 46") + "\n",
        )
        .unwrap();
        path
    };
    let (a_cut, b_cut) = (
        from_row_14("20_10_first60.bvh"),
        from_row_14("21_10_first60.bvh"),
    );
    let cut = import(&[&a_cut, &b_cut], &humanoid, &ImportOptions::default()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(!cut.meta.description.contains("no captured data"));
    // Equal to float rounding (f32 storage; the times were re-based by a subtraction).
    for (c, (ours, theirs)) in pair.characters.iter().zip(&cut.characters).enumerate() {
        assert_eq!(ours.frames(), theirs.frames());
        for f in 0..ours.frames() {
            let root = (ours.root(f) - theirs.root(f)).norm();
            let rot = ours
                .rots(f)
                .iter()
                .zip(theirs.rots(f))
                .map(|(a, b)| a.angle_to(&b))
                .fold(0.0, f64::max);
            assert!(
                root < 1e-5 && rot < 1e-4,
                "character {c} frame {f}: root {root} m, rotation {rot} rad apart"
            );
        }
    }
}

/// Empty frames between captured ones are a gap in the capture: refused, naming the file and times.
#[test]
fn a_gap_of_empty_frames_inside_a_take_is_refused() {
    use duet::humanoid::Humanoid;
    use duet::motion::import::{import, ImportOptions};
    let text = read("18_01_first150.bvh");
    let line = row_line(&text, 70) - 1;
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let channels = lines[line].split_whitespace().count();
    lines[line] = vec!["0.0000"; channels].join(" ");
    let dir = std::env::temp_dir().join(format!("duet-bvh-gap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("18_01_gap.bvh");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let err = import(
        &[&path],
        &Humanoid::default_description(),
        &ImportOptions::default(),
    )
    .unwrap_err()
    .to_string();
    std::fs::remove_dir_all(&dir).ok();
    // Row 70 of the file is frame 69 after the T-pose: 69/120 s.
    for needle in ["18_01_gap.bvh", "0.575 s", "no captured data", "gap"] {
        assert!(err.contains(needle), "`{needle}` in: {err}");
    }
}
