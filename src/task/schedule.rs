//! The PNN baseline's manual data schedule (issue 3; PHC's progressive scheme): the training data cut
//! into subsets, one per column, trained in turn. The paper splits two-person data by the mean distance
//! between the characters and single-character data by mean joint speed.
//!
//! Our data sets hold few clips (three interaction clips in the comparison, four columns), so the split
//! is over windows of [`WINDOW_S`] seconds rather than whole clips: every clip is cut into windows, each
//! window is scored, and the windows, in schedule order, are grouped into `columns` subsets of about
//! equal duration. Schedule order: single-character windows first (no partner, no contact) by rising
//! joint speed, then two-person windows by falling distance between the characters (apart before close,
//! so contact-heavy data comes last). An episode of stage k starts at a random time of a window of
//! subset k and runs on from there as any episode does.

use rand::Rng;

use crate::motion::library::MotionLibrary;
use crate::{Error, Result};

/// Length of the windows the data is cut into, s.
pub const WINDOW_S: f64 = 1.0;

/// A stretch of one clip.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    pub clip: usize,
    pub start: f64,
    pub end: f64,
    /// Two-person windows: mean pelvis distance between the characters, m; single: mean |hinge
    /// velocity|, rad/s.
    pub score: f64,
    pub pair: bool,
}

impl Window {
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// Cuts `lib` into windows and groups them into `columns` subsets of about equal duration, in schedule
/// order. Refused when there are fewer windows than columns (a subset would be empty).
pub fn pnn_subsets(lib: &MotionLibrary, columns: usize) -> Result<Vec<Vec<Window>>> {
    let mut windows = Vec::new();
    for (ci, entry) in lib.clips.iter().enumerate() {
        let (duration, pair) = (entry.clip.duration(), entry.clip.is_pair());
        let mut start = 0.0;
        while start < duration - 1e-9 {
            let end = (start + WINDOW_S).min(duration);
            let frames = (((end - start) * entry.clip.meta.fps).round() as usize).max(1);
            let times = (0..frames).map(|k| start + (end - start) * k as f64 / frames as f64);
            let score = times
                .map(|t| {
                    if pair {
                        (lib.frame_at(ci, 0, t).root_pos - lib.frame_at(ci, 1, t).root_pos).norm()
                    } else {
                        let f = lib.frame_at(ci, 0, t);
                        f.hinge_vel.iter().map(|v| v.abs()).sum::<f64>() / f.hinge_vel.len() as f64
                    }
                })
                .sum::<f64>()
                / frames as f64;
            windows.push(Window {
                clip: ci,
                start,
                end,
                score,
                pair,
            });
            start = end;
        }
    }
    if windows.len() < columns {
        return Err(Error::setup(
            format!("pnn.columns {columns}"),
            format!("the training data has only {} windows of {WINDOW_S} s to split between the columns", windows.len()),
        ));
    }
    // Singles (rising speed), then pairs (falling distance).
    windows.sort_by(|a, b| {
        a.pair.cmp(&b.pair).then(if a.pair {
            b.score.total_cmp(&a.score)
        } else {
            a.score.total_cmp(&b.score)
        })
    });
    // Contiguous groups in schedule order: group k starts at the first window whose preceding
    // duration reaches k/columns of the total, moved if needed so that every group has a window.
    let total: f64 = windows.iter().map(Window::duration).sum();
    let n = windows.len();
    let mut before = vec![0.0; n + 1];
    for (i, w) in windows.iter().enumerate() {
        before[i + 1] = before[i] + w.duration();
    }
    let mut cuts = vec![0usize; columns + 1];
    cuts[columns] = n;
    for k in 1..columns {
        let share = (0..n)
            .find(|&i| before[i] >= total * k as f64 / columns as f64 - 1e-9)
            .unwrap_or(n);
        cuts[k] = share.clamp(cuts[k - 1] + 1, n - (columns - k));
    }
    let subsets = (0..columns)
        .map(|k| windows[cuts[k]..cuts[k + 1]].to_vec())
        .collect();
    Ok(subsets)
}

/// An episode start in `subset`: a window drawn by duration, then a time in it.
pub fn sample_start(subset: &[Window], rng: &mut impl Rng) -> (usize, f64) {
    let total: f64 = subset.iter().map(Window::duration).sum();
    let mut x = rng.random_range(0.0..total);
    for w in subset {
        if x < w.duration() {
            return (w.clip, w.start + x);
        }
        x -= w.duration();
    }
    let last = subset.last().expect("subsets are non-empty");
    (last.clip, last.start)
}
