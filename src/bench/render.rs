//! `duet-train bench render`: how long rendering a clip takes against how long the clip lasts.
//!
//! Two workloads of the same length (default 10 s = 300 frames at 30 Hz), both two characters in the
//! real simulation: the physics core's `push` scene (two solid figures with contacts), and a synthetic
//! reaching motion tracked by PD servos with the reference drawn as ghosts (four figures: the load of
//! `render --motion ... --policy`). Each is rendered to an animated GIF; drawing and encoding are timed
//! apart from producing the frames.

use std::path::Path;
use std::time::Instant;

use crate::error::Result;
use crate::humanoid::Humanoid;
use crate::render::rollout::{reaching_reference, scene_frames, tracked_frames};
use crate::render::{render_clip, CameraKind, Frame, Output, RenderOptions};
use crate::sim::{scenes, SimConfig};

/// One workload's figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BenchRow {
    pub workload: String,
    pub frames: usize,
    pub figures_per_frame: usize,
    pub clip_s: f64,
    pub produce_s: f64,
    pub draw_s: f64,
    pub encode_s: f64,
    /// Clip seconds per second of drawing plus encoding (> 1: faster than real time).
    pub realtime_factor: f64,
    /// CPU seconds this thread spent drawing and encoding (Linux; `None` elsewhere): on a shared
    /// machine the wall clock also counts the time other processes had the core.
    pub cpu_s: Option<f64>,
    /// Clip seconds per CPU second.
    pub cpu_realtime_factor: Option<f64>,
}

/// CPU time of the calling thread, s (the first field of `/proc/thread-self/schedstat`, ns).
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Run both workloads, writing the GIFs under `dir`.
pub fn run(
    h: &Humanoid,
    cfg: &SimConfig,
    seconds: f64,
    camera: CameraKind,
    opts: RenderOptions,
    dir: &Path,
) -> Result<Vec<BenchRow>> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::io(dir, e))?;
    let mut rows = Vec::new();
    let t = Instant::now();
    let push = scene_frames(h, cfg, &scenes::push(h, seconds), &[])?;
    // The plan's frames are its steps plus the initial state; keep the clip's own length.
    let push: Vec<Frame> = push
        .into_iter()
        .take((seconds * cfg.control_hz).round() as usize)
        .collect();
    let produce = t.elapsed().as_secs_f64();
    rows.push(row(
        "push scene",
        &push,
        produce,
        h,
        cfg.control_hz,
        camera,
        opts,
        &dir.join("bench_push.gif"),
    )?);
    let t = Instant::now();
    let reference = reaching_reference(h, seconds, cfg.control_hz);
    let tracked = tracked_frames(
        h,
        cfg,
        &reference,
        &mut crate::task::Agent::reference_pose(),
        &[],
    )?;
    let produce = t.elapsed().as_secs_f64();
    rows.push(row(
        "tracked + ghosts",
        &tracked,
        produce,
        h,
        reference.fps,
        camera,
        opts,
        &dir.join("bench_tracked.gif"),
    )?);
    Ok(rows)
}

#[allow(clippy::too_many_arguments)]
fn row(
    name: &str,
    frames: &[Frame],
    produce_s: f64,
    h: &Humanoid,
    fps: f64,
    camera: CameraKind,
    opts: RenderOptions,
    path: &Path,
) -> Result<BenchRow> {
    let cpu0 = thread_cpu_seconds();
    let r = render_clip(
        h,
        frames,
        fps,
        camera,
        opts,
        &Output::Gif(path.to_path_buf()),
        0,
    )?;
    let cpu_s = cpu0.zip(thread_cpu_seconds()).map(|(a, b)| b - a);
    let figures = frames
        .first()
        .map_or(0, |f| f.characters.len() + f.ghosts.len());
    Ok(BenchRow {
        workload: name.into(),
        frames: r.frames_rendered,
        figures_per_frame: figures,
        clip_s: r.clip_s,
        produce_s,
        draw_s: r.render_s,
        encode_s: r.encode_s,
        realtime_factor: r.clip_s / (r.render_s + r.encode_s).max(1e-9),
        cpu_s,
        cpu_realtime_factor: cpu_s.map(|c| r.clip_s / c.max(1e-9)),
    })
}
