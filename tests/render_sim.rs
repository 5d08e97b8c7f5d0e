//! The renderer against the real simulation: the ghost and the simulated body coincide when the
//! simulation is set to the reference pose; a tracked rollout carries MPJPE; a pushing scene shows
//! contacts.

mod render_support;

use duet::humanoid::Humanoid;
use duet::render::rollout::{reference_frames, scene_frames, tracked_frames};
use duet::render::{
    output, BodyPoses, CameraKind, CameraRig, Frame, Reference, RenderOptions, Renderer,
};
use duet::sim::{Character, SimConfig, World};
use nalgebra::Vector3;
use render_support::*;

#[test]
fn ghost_and_simulated_body_coincide_when_the_simulation_is_set_to_the_reference_pose() {
    let h = Humanoid::default_description();
    let mut world = World::new(&h, &SimConfig::default());
    let z = h.rest_positions()[0].z;
    let refs = [
        kinematic(Vector3::new(-0.45, 0.1, z), 0.3, HANDSHAKE),
        kinematic(
            Vector3::new(0.45, -0.1, z),
            std::f64::consts::PI - 0.2,
            HANDSHAKE,
        ),
    ];
    for c in Character::ALL {
        world.set_pose(c, &refs[c.index()]);
    }
    let sim: Vec<BodyPoses> = Character::ALL
        .iter()
        .map(|c| BodyPoses::from_state(c.name(), world.state(*c)))
        .collect();
    let ghost: Vec<BodyPoses> = Character::ALL
        .iter()
        .map(|c| BodyPoses::from_pose(c.name(), &h, &refs[c.index()]))
        .collect();
    for c in 0..2 {
        assert!(
            sim[c].mpjpe_mm(&ghost[c]) < 0.5,
            "set_pose vs forward kinematics: {} mm",
            sim[c].mpjpe_mm(&ghost[c])
        );
    }

    let opts = RenderOptions::default();
    let mut r = Renderer::new(&h, opts).unwrap();
    let both = frame(sim.clone(), ghost.clone(), "coincide");
    let band = opts.caption_height(both.caption.lines().len());
    for kind in CameraKind::ALL {
        let cam = CameraRig::fit(
            kind,
            std::slice::from_ref(&both),
            opts.width,
            opts.height,
            band,
        )
        .unwrap()
        .camera(0);
        let img = r.render(&both, &cam).unwrap().clone();
        output::write_png(
            &out_dir().join(format!("coincide_{}.png", kind.name())),
            &img,
        )
        .unwrap();
        // The same character covers the same pixels as its ghost.
        let (solid, ghosts) = (r.coverage(false), r.coverage(true));
        let (mut inter, mut union) = (0usize, 0usize);
        for i in band * opts.width..solid.len() {
            inter += (solid[i] != 0 && solid[i] == ghosts[i]) as usize;
            union += (solid[i] != 0 || ghosts[i] != 0) as usize;
        }
        let iou = inter as f64 / union as f64;
        assert!(
            union > 5000 && iou > 0.99,
            "{}: intersection {inter}, union {union}, IoU {iou:.4}",
            kind.name()
        );

        // And the ghost is not hidden behind its body: every simulated pixel is tinted by it.
        let sim_only = Frame {
            ghosts: vec![],
            ..both.clone()
        };
        let plain = r.render(&sim_only, &cam).unwrap().clone();
        let (mut tinted, mut body) = (0usize, 0usize);
        for i in (band * opts.width..solid.len()).filter(|i| solid[*i] != 0) {
            body += 1;
            let (p, q) = (&img.rgb[3 * i..3 * i + 3], &plain.rgb[3 * i..3 * i + 3]);
            tinted += p.iter().zip(q).any(|(a, b)| a.abs_diff(*b) > 8) as usize;
        }
        assert!(
            tinted as f64 > 0.97 * body as f64,
            "{}: {tinted} of {body} body pixels show the ghost",
            kind.name()
        );
    }

    // A ghost one step of tracking error away (5 cm to the side) does not coincide.
    let mut off = ghost.clone();
    for g in off.iter_mut() {
        for p in g.pos.iter_mut() {
            p.y += 0.05;
        }
    }
    let shifted = frame(sim, off, "offset");
    let cam = CameraRig::fit(
        CameraKind::Front,
        std::slice::from_ref(&shifted),
        opts.width,
        opts.height,
        band,
    )
    .unwrap()
    .camera(0);
    r.render(&shifted, &cam).unwrap();
    let (solid, ghosts) = (r.coverage(false), r.coverage(true));
    let inter = (0..solid.len())
        .filter(|&i| solid[i] != 0 && solid[i] == ghosts[i])
        .count();
    let union = (0..solid.len())
        .filter(|&i| solid[i] != 0 || ghosts[i] != 0)
        .count();
    assert!(
        (inter as f64) < 0.9 * union as f64,
        "a 5 cm offset must show: IoU {}",
        inter as f64 / union as f64
    );
}

#[test]
fn tracked_rollout_puts_the_reference_as_ghost_and_measures_mpjpe() {
    let h = Humanoid::default_description();
    let cfg = SimConfig::default();
    let z = h.rest_positions()[0].z;
    // One second of both characters raising the right arm forward from the rest pose.
    let poses: Vec<Vec<duet::sim::Pose3d>> = (0..30)
        .map(|t| {
            let u = t as f64 / 29.0;
            let arm: &[(&str, [f64; 3])] = &[
                ("R_Shoulder", [0.0, 0.0, 1.2 * u]),
                ("L_Shoulder", [-1.2 * u, 0.0, 0.0]),
            ];
            vec![
                kinematic(Vector3::new(-0.6, 0.0, z), 0.0, arm),
                kinematic(Vector3::new(0.6, 0.0, z), std::f64::consts::PI, arm),
            ]
        })
        .collect();
    let reference = Reference::from_poses("raise_arm", 30.0, poses);
    let frames = tracked_frames(
        &h,
        &cfg,
        &reference,
        &mut duet::task::Agent::reference_pose(),
        &[],
    )
    .unwrap();
    assert_eq!(frames.len(), 30);
    let first = &frames[0];
    assert_eq!((first.characters.len(), first.ghosts.len()), (2, 2));
    for c in &first.caption.characters {
        assert!(
            c.mpjpe_mm.unwrap() < 1.0,
            "frame 0 starts on the reference: {:?}",
            c.mpjpe_mm
        );
        assert_eq!(c.expert, None);
    }
    // Later the PD servos lag the reference and the bodies sag: a positive error, finite, and below the
    // 0.5 m termination distance.
    let last = &frames[29].caption.characters;
    for c in last {
        let e = c.mpjpe_mm.unwrap();
        assert!(e > 1.0 && e < 500.0, "{}: {e} mm", c.name);
    }
    let kinematic_only = reference_frames(&h, &reference).unwrap();
    assert!(kinematic_only
        .iter()
        .all(|f| f.ghosts.is_empty() && f.caption.characters.iter().all(|c| c.mpjpe_mm.is_none())));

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
    let img = r.render(&frames[29], &rig.camera(29)).unwrap().clone();
    output::write_png(&out_dir().join("tracked_side.png"), &img).unwrap();
}

#[test]
fn pushing_scene_has_contacts_with_force() {
    let h = Humanoid::default_description();
    let plan = duet::sim::scenes::push(&h, 1.0);
    let frames = scene_frames(&h, &SimConfig::default(), &plan, &[]).unwrap();
    assert_eq!(frames.len(), plan.targets.len() + 1);
    let with_contacts: Vec<&Frame> = frames.iter().filter(|f| !f.contacts.is_empty()).collect();
    assert!(!with_contacts.is_empty(), "the arms swing into the partner");
    assert!(
        with_contacts
            .iter()
            .any(|f| f.contacts.iter().any(|c| c.force.norm() > 1.0)),
        "some contact carries force"
    );
    // Contacts lie between the characters, and near both bodies.
    for f in &with_contacts {
        for c in &f.contacts {
            let near = |ch: &BodyPoses| {
                ch.pos
                    .iter()
                    .map(|p| (p - c.point).norm())
                    .fold(f64::INFINITY, f64::min)
            };
            assert!(
                near(&f.characters[0]) < 0.5 && near(&f.characters[1]) < 0.5,
                "{:?}",
                c.point
            );
        }
    }
    let opts = RenderOptions::default();
    let i = frames.iter().position(|f| !f.contacts.is_empty()).unwrap();
    let rig = CameraRig::fit(
        CameraKind::Side,
        &frames,
        opts.width,
        opts.height,
        opts.caption_height(3),
    )
    .unwrap();
    let mut r = Renderer::new(&h, opts).unwrap();
    let img = r.render(&frames[i], &rig.camera(i)).unwrap().clone();
    output::write_png(&out_dir().join("push_contact_side.png"), &img).unwrap();
}

#[test]
fn thrown_balls_are_simulated_and_drawn() {
    use duet::render::rollout::{ball_radius, Throw};
    let h = Humanoid::default_description();
    let plan = duet::sim::scenes::stand(&h, 1.0);
    let throw: Throw = "0.2,5,6,a,Chest".parse().unwrap();
    assert_eq!(
        (throw.character, throw.body.name()),
        (Character::A, "Chest")
    );
    let frames = scene_frames(&h, &SimConfig::default(), &plan, &[throw]).unwrap();
    assert!(
        frames[5].objects.is_empty() && frames[7].objects.len() == 1,
        "thrown at step 6 (0.2 s)"
    );
    let ball = frames[7].objects[0];
    assert!((ball.radius - ball_radius(5.0)).abs() < 1e-12 && (ball.radius - 0.106).abs() < 0.001);
    // Flying towards a's chest from 2 m in front of it (+x).
    let chest = frames[7].characters[0].pos[11];
    assert!(ball.center.x > chest.x && (ball.center - chest).norm() < 2.0);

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
    r.render(&frames[7], &rig.camera(7)).unwrap();
    let cam = rig.camera(7);
    let [x, y, _] = cam.project(&ball.center).unwrap();
    assert_eq!(
        r.coverage(false)[y as usize * opts.width + x as usize],
        duet::render::renderer::OBJECT_TAG
    );

    for (bad, want) in [
        ("1,2,3,c,Chest", "unknown character `c`"),
        ("1,2,3,a,Tail", "unknown body `Tail`"),
        ("1,2,a,Chest", "4 fields"),
        ("1,-2,3,a,Chest", "mass must be"),
    ] {
        let e = bad.parse::<Throw>().unwrap_err().to_string();
        assert!(e.contains(want), "{bad}: {e}");
    }
}

/// A policy rendered with `--policy` is the rollout `duet-train eval` scores: same start (the reference
/// with its velocities), same observations and targets, so the per-frame errors agree.
#[test]
fn policy_rollout_matches_what_eval_scores() {
    use candle_core::Device;
    use duet::humanoid::NUM_DOFS;
    use duet::motion::dataset::Split;
    use duet::motion::library::MotionLibrary;
    use duet::policy::Policy;
    use duet::render::command::load_reference;
    use duet::task::{eval, ObsLayout, TaskConfig, OBS_DIM};
    use duet::train_config::TrainConfig;

    let h = Humanoid::default_description();
    let sim = SimConfig::default();
    let dir = std::env::temp_dir().join(format!("duet-render-policy-{}", std::process::id()));
    let spec = TrainConfig::default().policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
    let policy = Policy::new(spec, 5, &Device::Cpu).unwrap();
    policy.save_dir(&dir).unwrap();

    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cmu_16_11_walk.safetensors");
    let reference = load_reference(&path).unwrap();
    let clip = duet::motion::Clip::load(&path).unwrap();
    let mut lib = MotionLibrary::new(&h);
    lib.add("walk", clip.clone(), Split::Train, Vec::new());
    let report = eval::evaluate(
        &lib,
        &h,
        &sim,
        &TaskConfig::default(),
        &mut |obs: &[f32]| policy.act(obs),
    )
    .unwrap();

    let mut agent = duet::train_config::load_agent(&dir, &h).unwrap();
    let frames = tracked_frames(&h, &sim, &reference, &mut agent, &[]).unwrap();
    let eval_errors = &report.clips[0].frame_error_mm;
    // Eval's k-th error is after step k + 1, the renderer's frame k + 1.
    let compared = eval_errors.len().min(frames.len() - 1).min(60);
    for k in 0..compared {
        let rendered = frames[k + 1].caption.characters[0].mpjpe_mm.unwrap();
        assert!(
            (rendered - eval_errors[k]).abs() < 1.0,
            "frame {}: rendered {rendered:.2} mm, eval {:.2} mm",
            k + 1,
            eval_errors[k]
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
