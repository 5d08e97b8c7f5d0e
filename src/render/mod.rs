//! Headless rendering of simulated versus reference motion: a small software rasteriser with a
//! z-buffer, pure Rust, no display needed.
//!
//! Data flow: a producer fills plain [`Frame`]s (`scene`; `rollout` makes them from a reference, from
//! the simulation tracking it driven by a `task::Agent`, or from a physics scene; `contact` marks touches) -> a [`CameraRig`] is fitted to the clip (`camera`) -> the [`Renderer`] draws each
//! frame from the humanoid's shapes (`mesh`, `raster`, `font`) -> [`Output`] writes a PNG, a filmstrip,
//! an animated GIF or a directory of PNGs (`output`). [`render_clip`] runs the whole chain.
//! See `docs/render.md`.

pub mod camera;
pub mod command;
pub mod contact;
pub mod font;
pub mod mesh;
pub mod output;
pub mod raster;
pub mod renderer;
pub mod rollout;
pub mod scene;

use std::path::PathBuf;
use std::time::Instant;

pub use camera::{Camera, CameraKind, CameraRig};
pub use output::Output;
pub use raster::Image;
pub use renderer::{character_colour, RenderOptions, Renderer};
pub use rollout::Reference;
pub use scene::{BodyPoses, Caption, CaptionCharacter, Contact, Frame};

use crate::error::{Error, Result};
use crate::humanoid::Humanoid;

/// What a clip render did and how long it took.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderReport {
    pub frames_rendered: usize,
    /// Seconds spent drawing frames, and encoding and writing files.
    pub render_s: f64,
    pub encode_s: f64,
    /// Duration of the clip (frames / fps), to compare with the time taken.
    pub clip_s: f64,
    pub frames_in_clip: usize,
    pub files: Vec<PathBuf>,
}

/// Render `frames` (a clip at `fps`) to `output`. `single` picks the frame of a single-PNG output.
/// The output is checked to be writable before anything is drawn.
pub fn render_clip(
    humanoid: &Humanoid,
    frames: &[Frame],
    fps: f64,
    camera: CameraKind,
    opts: RenderOptions,
    output: &Output,
    single: usize,
) -> Result<RenderReport> {
    if frames.is_empty() {
        return Err(Error::motion(
            "render",
            "nothing to render: the clip has no frames",
        ));
    }
    if !(fps.is_finite() && fps > 0.0) {
        return Err(Error::motion(
            "render",
            format!("frame rate must be positive, got {fps}"),
        ));
    }
    for f in frames {
        for c in f.characters.iter().chain(&f.ghosts) {
            c.validate(&f.caption.clip)?;
        }
    }
    output.check_writable()?;
    let mut renderer = Renderer::new(humanoid, opts)?;
    let lines = frames[0].caption.lines().len();
    let rig = CameraRig::fit(
        camera,
        frames,
        opts.width,
        opts.height,
        opts.caption_height(lines),
    )?;
    let (mut render_s, mut encode_s) = (0.0, 0.0);
    let mut files = Vec::new();
    let mut timed_render = |renderer: &mut Renderer, i: usize| -> Result<Image> {
        let t = Instant::now();
        let img = renderer.render(&frames[i], &rig.camera(i))?.clone();
        render_s += t.elapsed().as_secs_f64();
        Ok(img)
    };
    let frames_rendered = match output {
        Output::Png(path) => {
            let img = timed_render(&mut renderer, single.min(frames.len() - 1))?;
            let t = Instant::now();
            output::write_png(path, &img)?;
            encode_s += t.elapsed().as_secs_f64();
            files.push(path.clone());
            1
        }
        Output::Filmstrip { path, frames: n } => {
            let mut panels = Vec::with_capacity(*n);
            for i in output::filmstrip_indices(frames.len(), *n) {
                panels.push(timed_render(&mut renderer, i)?);
            }
            let t = Instant::now();
            output::write_png(path, &output::filmstrip(&panels, 4))?;
            encode_s += t.elapsed().as_secs_f64();
            files.push(path.clone());
            panels.len()
        }
        Output::Gif(path) => {
            let mut gif = output::GifWriter::create(path, fps)?;
            let fixed = [
                renderer::CONTACT,
                [255, 255, 255],
                [0, 0, 0],
                renderer::COLOUR_A,
                renderer::COLOUR_B,
            ];
            for i in 0..frames.len() {
                let img = timed_render(&mut renderer, i)?;
                let t = Instant::now();
                gif.push(&img, &fixed)?;
                encode_s += t.elapsed().as_secs_f64();
            }
            let t = Instant::now();
            let n = gif.finish()?;
            encode_s += t.elapsed().as_secs_f64();
            files.push(path.clone());
            n
        }
        Output::Dir(dir) => {
            for i in 0..frames.len() {
                let img = timed_render(&mut renderer, i)?;
                let t = Instant::now();
                let path = dir.join(format!("frame_{i:05}.png"));
                output::write_png(&path, &img)?;
                encode_s += t.elapsed().as_secs_f64();
                files.push(path);
            }
            frames.len()
        }
    };
    Ok(RenderReport {
        frames_rendered,
        render_s,
        encode_s,
        clip_s: frames.len() as f64 / fps,
        frames_in_clip: frames.len(),
        files,
    })
}
