//! Bad input to `duet-train render` and the renderer: each fails with an error that names what is
//! wrong, before any work is done.

use std::path::PathBuf;
use std::process::Command;

use duet::humanoid::Humanoid;
use duet::render::command::{RenderCommand, Source};
use duet::render::RenderOptions;
use duet::sim::SimConfig;

const HANDSHAKE_CLIP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/cmu_18_01_19_01_handshake.safetensors"
);

fn tmp(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("render_bad_input")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene_cmd(out: PathBuf) -> RenderCommand {
    RenderCommand {
        source: Source::Scene {
            name: "stand".into(),
            seconds: 0.2,
        },
        policy: None,
        pd: false,
        out,
        camera: "side".into(),
        filmstrip: None,
        at: 0.0,
        throws: vec![],
        options: RenderOptions {
            width: 160,
            height: 120,
            supersample: 1,
        },
    }
}

fn run_err(cmd: &RenderCommand, h: &Humanoid) -> String {
    cmd.run(h, &SimConfig::default())
        .expect_err("must fail")
        .to_string()
}

/// `duet-train render ARGS`: (exit success, stderr).
fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .arg("render")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn unknown_camera_names_the_choices() {
    let h = Humanoid::default_description();
    let d = tmp("camera");
    let mut cmd = scene_cmd(d.join("x.png"));
    cmd.camera = "overhead".into();
    let err = run_err(&cmd, &h);
    assert!(
        err.contains("unknown camera `overhead`; expected one of: side, front, follow"),
        "{err}"
    );
    assert!(!d.join("x.png").exists());

    let (ok, _, stderr) = cli(&[
        "--scene",
        "stand",
        "--seconds",
        "0.1",
        "--camera",
        "top",
        "--out",
        d.join("y.png").to_str().unwrap(),
    ]);
    assert!(!ok && stderr.contains("unknown camera `top`"), "{stderr}");
}

#[test]
fn unwritable_output_path_fails_before_rendering_and_names_the_path() {
    let h = Humanoid::default_description();
    let d = tmp("unwritable");
    // A directory that does not exist.
    let missing = d.join("no_such_dir").join("clip.gif");
    let err = run_err(&scene_cmd(missing.clone()), &h);
    assert!(
        err.contains("no_such_dir") && err.contains(".clip.gif.partial"),
        "{err}"
    );
    // A regular file where a directory should be.
    std::fs::write(d.join("a_file"), b"not a directory").unwrap();
    let under_file = d.join("a_file").join("frames/");
    let err = run_err(
        &scene_cmd(PathBuf::from(format!("{}/", under_file.display()))),
        &h,
    );
    assert!(err.contains("a_file"), "{err}");
    // A directory where the file should be.
    std::fs::create_dir_all(d.join("taken.png")).unwrap();
    let err = run_err(&scene_cmd(d.join("taken.png")), &h);
    assert!(
        err.contains("taken.png") && err.contains("is a directory"),
        "{err}"
    );
    // An output kind we do not write.
    let err = run_err(&scene_cmd(d.join("clip.mp4")), &h);
    assert!(
        err.contains("clip.mp4: unknown output kind; expected FILE.gif"),
        "{err}"
    );

    let (ok, stdout, stderr) = cli(&[
        "--scene",
        "stand",
        "--seconds",
        "0.1",
        "--out",
        missing.to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("no_such_dir") && stdout.is_empty(),
        "{stderr}"
    );
}

/// A humanoid other than the shipped one: a different height changes the description and its hash.
fn other_humanoid(d: &std::path::Path) -> (Humanoid, PathBuf) {
    let text = include_str!("../params/humanoid.yaml").replace("height: 1.70", "height: 1.60");
    let path = d.join("humanoid_160.yaml");
    std::fs::write(&path, text).unwrap();
    (Humanoid::from_file(&path).unwrap(), path)
}

/// A freshly initialised policy for `humanoid`, saved as a policy directory.
fn save_policy(dir: &std::path::Path, humanoid: &Humanoid) {
    use duet::policy::Policy;
    use duet::task::{ObsLayout, OBS_DIM};
    let spec = duet::train_config::TrainConfig::default().policy_spec(
        OBS_DIM,
        duet::humanoid::NUM_DOFS,
        &humanoid.hash(),
        &ObsLayout::hash(),
    );
    Policy::new(spec, 1, &candle_core::Device::Cpu)
        .unwrap()
        .save_dir(dir)
        .unwrap();
}

#[test]
fn clip_humanoid_that_does_not_match_the_policy_is_refused() {
    let d = tmp("policy");
    let shipped = Humanoid::default_description();
    let (other, other_path) = other_humanoid(&d);
    assert_ne!(shipped.hash(), other.hash());
    let policy = d.join("policy_shipped");
    save_policy(&policy, &shipped);

    let mut cmd = scene_cmd(d.join("x.gif"));
    cmd.source = Source::Motion(PathBuf::from(HANDSHAKE_CLIP));
    cmd.policy = Some(policy.clone());
    let err = run_err(&cmd, &other);
    assert!(err.contains("policy.yaml: field `humanoid_hash`"), "{err}");
    assert!(
        err.contains(&shipped.hash()) && err.contains(&other.hash()),
        "both hashes named: {err}"
    );
    assert!(!d.join("x.gif").exists());

    // A policy file that is not one, and a missing policy, are refused too, naming the file.
    let bare = d.join("policy_bare");
    std::fs::create_dir_all(&bare).unwrap();
    std::fs::write(bare.join("policy.yaml"), "experts: 1\n").unwrap();
    cmd.policy = Some(bare);
    let err = run_err(&cmd, &shipped);
    assert!(err.contains("policy_bare/policy.yaml"), "{err}");
    cmd.policy = Some(d.join("no_policy_here"));
    let err = run_err(&cmd, &shipped);
    assert!(err.contains("no_policy_here/policy.yaml"), "{err}");

    let (ok, _, stderr) = cli(&[
        "--motion",
        HANDSHAKE_CLIP,
        "--policy",
        policy.to_str().unwrap(),
        "--humanoid",
        other_path.to_str().unwrap(),
        "--out",
        d.join("y.gif").to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("humanoid_hash") && stderr.contains(&other.hash()),
        "{stderr}"
    );
}

#[test]
fn other_bad_flags_are_named() {
    let h = Humanoid::default_description();
    let d = tmp("flags");
    let mut cmd = scene_cmd(d.join("x.gif"));
    cmd.source = Source::Scene {
        name: "juggle".into(),
        seconds: 1.0,
    };
    assert!(run_err(&cmd, &h)
        .contains("unknown scene `juggle`; expected one of: stand, push, fall, swing, reaching"));
    let mut cmd = scene_cmd(d.join("x.gif"));
    cmd.filmstrip = Some(3);
    assert!(run_err(&cmd, &h).contains("a filmstrip is a PNG"));
    let mut cmd = scene_cmd(d.join("x.png"));
    cmd.options.supersample = 9;
    assert!(run_err(&cmd, &h).contains("field `supersample`: must be 1..=4, got 9"));
    let mut cmd = scene_cmd(d.join("x.png"));
    cmd.pd = true;
    assert!(run_err(&cmd, &h).contains("--policy and --pd need --motion"));
    let mut cmd = scene_cmd(d.join("x.png"));
    cmd.at = f64::NAN;
    assert!(run_err(&cmd, &h).contains("--at: must be a time"));
}

/// Errors are typed by what went wrong (src/error.rs): a bad option names the option as the user wrote
/// it, a failed encoding names the file and the format.
#[test]
fn errors_are_typed_by_what_went_wrong() {
    let e = "1,2".parse::<duet::render::rollout::Throw>().unwrap_err();
    assert!(
        matches!(&e, duet::Error::Usage { option, .. } if option == "--throw 1,2"),
        "{e:?}"
    );
    let e = duet::policy::device_named("tpu").unwrap_err();
    assert!(
        matches!(&e, duet::Error::Usage { option, msg } if option == "--device" && msg.contains("`tpu`")),
        "{e:?}"
    );
    let gif = std::env::temp_dir().join(format!("duet-typed-error-{}.gif", std::process::id()));
    let e = duet::render::output::GifWriter::create(&gif, 0.0)
        .err()
        .expect("a frame rate of 0 is refused");
    assert!(
        matches!(&e, duet::Error::Encode { format: "GIF", path, .. } if path.ends_with(".gif")),
        "{e:?}"
    );
}
