//! Experiments as a user runs them: a training run directory (`train`), a policy evaluated on a data set
//! (`evaluate`), a student distilled from teachers (`distillation`), learning curves side by side
//! (`learning_curves`), the paper's comparison (`compare`)
//! and a run shipped under `policies/` (`ship`). Each reads and writes the files docs/design.md
//! describes; the `duet-train` binary parses flags into these requests and prints what they return.
//!
//! The layer above `train_config` (the run's settings and record), `task`, `ppo` and `policy`; nothing
//! below imports it.

pub mod compare;
pub mod distillation;
pub mod evaluate;
pub mod learning_curves;
pub mod run_csv;
pub mod ship;
pub mod train;

/// What a long job tells its user while it works: one-line notes, and per training update the figures
/// of a progress display. The binary draws a bar; `Notes` writes the notes to stderr and nothing else.
pub trait Progress {
    fn note(&mut self, line: &str);
    /// A training run starts (or resumes) at `samples` of `total_samples`.
    fn start(&mut self, _total_samples: u64, _samples: u64) {}
    fn update(&mut self, _figures: &UpdateFigures) {}
    /// The run ended (finished or stopped).
    fn finish(&mut self) {}
}

/// One training update as a progress display shows it.
#[derive(Clone, Debug)]
pub struct UpdateFigures {
    pub samples: u64,
    pub mean_reward: f64,
    /// Over the episodes that ended since the last update.
    pub mpjpe_mm: f64,
    pub success: f64,
    /// This session's rate (a resumed run's earlier samples not counted).
    pub samples_per_s: f64,
    pub experts_in_use: usize,
}

/// Notes to stderr, no progress display.
pub struct Notes;

impl Progress for Notes {
    fn note(&mut self, line: &str) {
        eprintln!("{line}");
    }
}
