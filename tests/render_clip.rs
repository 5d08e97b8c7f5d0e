//! Shipped motion clips through `duet-train render --motion`: loaded, drawn, and bad clip files refused.

mod render_support;

use std::path::Path;
use std::process::Command;

use duet::humanoid::Humanoid;
use duet::render::command::load_reference;
use duet::render::rollout::reference_frames;
use duet::render::{output, CameraKind, CameraRig, RenderOptions, Renderer};
use render_support::*;

const HANDSHAKE_CLIP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/cmu_18_01_19_01_handshake.safetensors"
);

#[test]
fn a_shipped_pair_clip_renders_both_characters_where_they_are() {
    let h = Humanoid::default_description();
    let reference = load_reference(Path::new(HANDSHAKE_CLIP)).unwrap();
    let clip = duet::motion::Clip::load(Path::new(HANDSHAKE_CLIP)).unwrap();
    assert_eq!(reference.poses.len(), clip.frames());
    assert_eq!(reference.characters(), 2);
    assert_eq!(reference.fps, clip.meta.fps);
    assert_eq!(reference.clip, "cmu_18_01_19_01_handshake");

    let frames = reference_frames(&h, &reference).unwrap();
    // The frames' bodies are the motion library's forward kinematics of the clip.
    let skeleton = duet::motion::Skeleton::new(&h);
    let t = frames.len() / 2;
    for (c, motion) in clip.characters.iter().enumerate() {
        let fk = skeleton.forward(motion.root(t), &motion.rots(t));
        for b in 0..24 {
            assert!((fk.pos[b] - frames[t].characters[c].pos[b]).norm() < 1e-9);
        }
    }

    let opts = RenderOptions::default();
    let rig = CameraRig::fit(
        CameraKind::Follow,
        &frames,
        opts.width,
        opts.height,
        opts.caption_height(3),
    )
    .unwrap();
    let mut r = Renderer::new(&h, opts).unwrap();
    let img = r.render(&frames[t], &rig.camera(t)).unwrap().clone();
    output::write_png(&out_dir().join("handshake_follow.png"), &img).unwrap();
    let cover = r.coverage(false);
    for (k, c) in frames[t].characters.iter().enumerate() {
        let [x, y, _] = rig.camera(t).project(&c.pos[9]).unwrap();
        assert_eq!(
            cover[y as usize * opts.width + x as usize],
            k as u8 + 1,
            "{}'s torso",
            c.name
        );
        assert!(count(&img, 0, if k == 0 { is_a } else { is_b }) > 1500);
    }
}

#[test]
fn cli_renders_a_clip_and_refuses_a_broken_one() {
    let dir = out_dir().join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let gif = dir.join("handshake.gif");
    let out = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .args([
            "render",
            "--motion",
            HANDSHAKE_CLIP,
            "--camera",
            "front",
            "--width",
            "160",
            "--height",
            "120",
            "--supersample",
            "1",
            "--out",
        ])
        .arg(&gif)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("rendered 76 of 76 frames") && stdout.contains("x real time"),
        "{stdout}"
    );
    assert!(std::fs::metadata(&gif).unwrap().len() > 10_000);

    let broken = dir.join("broken.safetensors");
    std::fs::write(&broken, b"this is not a clip").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .args(["render", "--motion"])
        .arg(&broken)
        .arg("--out")
        .arg(dir.join("broken.gif"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && stderr.contains("broken.safetensors")
            && stderr.contains("not a safetensors file"),
        "{stderr}"
    );
    assert!(!dir.join("broken.gif").exists());
}

#[test]
fn a_policy_tracks_the_clip_with_the_clip_as_ghost() {
    use duet::policy::config::Arch;
    use duet::policy::Policy;
    use duet::render::rollout::tracked_frames;
    use duet::task::{ObsLayout, OBS_DIM};
    use duet::train_config::TrainConfig;
    let h = Humanoid::default_description();
    let dir = out_dir().join("untrained_policy");
    let cfg = TrainConfig::default();
    let spec = cfg.policy_spec(
        OBS_DIM,
        duet::humanoid::NUM_DOFS,
        &h.hash(),
        &ObsLayout::hash(),
    );
    Policy::new(spec, 7, &candle_core::Device::Cpu)
        .unwrap()
        .save_dir(&dir)
        .unwrap();

    let reference = load_reference(Path::new(HANDSHAKE_CLIP)).unwrap();
    let mut agent = duet::train_config::load_agent(&dir, &h).unwrap();
    let frames = tracked_frames(
        &h,
        &duet::sim::SimConfig::default(),
        &reference,
        &mut agent,
        &[],
    )
    .unwrap();
    assert_eq!(frames.len(), reference.poses.len());
    assert_eq!((frames[0].characters.len(), frames[0].ghosts.len()), (2, 2));
    for f in &frames[1..] {
        for c in &f.caption.characters {
            let e = c.mpjpe_mm.expect("simulated vs reference");
            assert!(e.is_finite() && e >= 0.0, "{e}");
            // An untrained progressive policy has one expert, expert 0; other architectures route nothing.
            assert_eq!(
                c.expert,
                (cfg.network.arch == Arch::Progressive).then_some(0),
                "{:?}",
                cfg.network.arch
            );
        }
    }
    // The ghost is the clip itself.
    let t = frames.len() / 2;
    for (g, p) in frames[t].ghosts.iter().zip(&reference.poses[t]) {
        assert!((g.pos[0].coords - p.root_pos).norm() < 1e-9);
    }
    let opts = RenderOptions::default();
    let rig = CameraRig::fit(
        CameraKind::Side,
        &frames,
        opts.width,
        opts.height,
        opts.caption_height(3),
    )
    .unwrap();
    let mut r = Renderer::new(&h, opts).unwrap();
    let img = r.render(&frames[t], &rig.camera(t)).unwrap().clone();
    output::write_png(&out_dir().join("handshake_untrained_policy.png"), &img).unwrap();
}
