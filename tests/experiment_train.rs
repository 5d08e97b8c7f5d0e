//! A training run as a library call (`duet::experiment::train::train`): the progress callback hears the
//! start, every update and the end; a set stop flag ends the run at the next update with its files
//! written; a run directory that already holds checkpoints is refused unless resumed, as a typed error.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use duet::collective::Single;
use duet::experiment::train::{train, TrainRequest};
use duet::experiment::{Progress, UpdateFigures};
use duet::Error;

#[derive(Default)]
struct Heard {
    notes: Vec<String>,
    start: Option<(u64, u64)>,
    updates: Vec<UpdateFigures>,
    finished: bool,
}

impl Progress for Heard {
    fn note(&mut self, line: &str) {
        self.notes.push(line.to_string());
    }
    fn start(&mut self, total_samples: u64, samples: u64) {
        self.start = Some((total_samples, samples));
    }
    fn update(&mut self, f: &UpdateFigures) {
        self.updates.push(f.clone());
    }
    fn finish(&mut self) {
        self.finished = true;
    }
}

/// params/train.yaml with a checkpoint every 3 updates.
fn config() -> PathBuf {
    let path =
        std::env::temp_dir().join(format!("duet_experiment_train_{}.yaml", std::process::id()));
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("params/train.yaml"))
            .unwrap();
    assert!(text.contains("every_updates: 25"));
    std::fs::write(&path, text.replace("every_updates: 25", "every_updates: 3")).unwrap();
    path
}

fn request(out: &Path, samples: u64, resume: bool) -> TrainRequest {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    TrainRequest {
        config: config(),
        data: repo.join("data/manifest.yaml"),
        split: "train".into(),
        clips: Some(vec!["cmu_18_01_19_01_handshake".into()]),
        out: out.to_path_buf(),
        resume,
        init_policy: None,
        samples: Some(samples),
        arch: None,
        // 2 worlds x 2 characters x 32 steps: 128 samples per update.
        worlds: Some(2),
        sim: None,
        device: "cpu".into(),
    }
}

#[test]
fn progress_hears_every_update_and_a_second_start_is_refused() {
    let out = std::env::temp_dir().join(format!("duet_experiment_train_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let stop = Arc::new(AtomicBool::new(false));
    let mut heard = Heard::default();
    let o = train(
        &request(&out, 384, false),
        &stop,
        Arc::new(Single),
        &mut heard,
    )
    .unwrap();
    assert_eq!((o.updates, o.samples, o.stopped), (3, 384, false));
    assert_eq!(heard.start, Some((384, 0)));
    assert_eq!(
        heard.updates.iter().map(|u| u.samples).collect::<Vec<_>>(),
        [128, 256, 384]
    );
    assert!(heard
        .updates
        .iter()
        .all(|u| u.mean_reward.is_finite() && u.samples_per_s > 0.0));
    assert!(heard.finished);
    assert!(
        heard.notes.iter().any(|n| n.starts_with("data: 1 clips")),
        "{:?}",
        heard.notes
    );
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + 3);
    assert!(out.join("policy/policy.safetensors").exists() && out.join("policy/run.yaml").exists());

    // A stop flag set before the run: it ends after its first update, stopped, with its policy written.
    let stopped_out = out.with_extension("stopped");
    let _ = std::fs::remove_dir_all(&stopped_out);
    let set = Arc::new(AtomicBool::new(true));
    let o = train(
        &request(&stopped_out, 384, false),
        &set,
        Arc::new(Single),
        &mut Heard::default(),
    )
    .unwrap();
    assert!(o.stopped && o.updates < 3, "{o:?}");
    assert!(stopped_out.join("policy/policy.safetensors").exists());

    // The first run wrote a checkpoint at update 3; starting it again without resuming is refused.
    let err = train(
        &request(&out, 512, false),
        &stop,
        Arc::new(Single),
        &mut Heard::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::Resume { .. }) && err.to_string().contains("--resume"),
        "{err}"
    );
    let o = train(
        &request(&out, 512, true),
        &stop,
        Arc::new(Single),
        &mut Heard::default(),
    )
    .unwrap();
    assert_eq!((o.updates, o.session_updates), (4, 1));
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_dir_all(&stopped_out).ok();
}
