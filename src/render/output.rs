//! Where rendered frames go: one PNG, a filmstrip PNG (N frames side by side), an animated GIF, or a
//! directory of numbered PNGs. Files are written to a `.partial` sibling and renamed when complete, so
//! an interrupted render never leaves a half-written file over an earlier good one.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::raster::Image;
use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// One frame as PNG.
    Png(PathBuf),
    /// `frames` frames spread evenly over the clip, side by side in one PNG.
    Filmstrip { path: PathBuf, frames: usize },
    /// Every frame, as an animated GIF at the clip's rate.
    Gif(PathBuf),
    /// Every frame as `frame_00000.png`, ... in a directory (created if missing).
    Dir(PathBuf),
}

impl Output {
    /// Decide the output kind from the path (`FILE.gif`, `FILE.png`, `DIR/`) and the filmstrip count.
    pub fn from_path(path: &Path, filmstrip: Option<usize>) -> Result<Output> {
        let text = path.to_string_lossy();
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        // `x.png` names a file even where a directory of that name is in the way (refused later).
        let is_dir = text.ends_with('/')
            || (path.is_dir() && !matches!(ext.as_deref(), Some("png" | "gif")));
        let out = match (is_dir, ext.as_deref(), filmstrip) {
            (_, _, Some(0)) => return Err(Error::usage("--filmstrip", "needs at least 1 frame")),
            (true, _, Some(_)) => {
                return Err(Error::usage(format!("--out {text}"), "a filmstrip is one PNG file; give --out FILE.png"))
            }
            (true, _, None) => Output::Dir(path.to_path_buf()),
            (false, Some("png"), Some(n)) => Output::Filmstrip { path: path.to_path_buf(), frames: n },
            (false, Some("png"), None) => Output::Png(path.to_path_buf()),
            (false, Some("gif"), None) => Output::Gif(path.to_path_buf()),
            (false, Some("gif"), Some(_)) => {
                return Err(Error::usage(format!("--out {text}"), "a filmstrip is a PNG; give --out FILE.png"))
            }
            _ => {
                return Err(Error::usage(
                    format!("--out {text}"),
                    "unknown output kind; expected FILE.gif (animation), FILE.png (frame or filmstrip) or DIR/ (one PNG per frame)",
                ))
            }
        };
        Ok(out)
    }

    /// Fail now, before any rendering, when the output cannot be written: probe the target directory
    /// with a file of our own and remove it again.
    pub fn check_writable(&self) -> Result<()> {
        let probe = match self {
            Output::Png(p) | Output::Filmstrip { path: p, .. } | Output::Gif(p) => {
                if p.is_dir() {
                    return Err(Error::usage(
                        format!("--out {}", p.display()),
                        "is a directory; expected a file to write",
                    ));
                }
                partial_path(p)
            }
            Output::Dir(d) => {
                std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
                d.join(".duet-render-probe")
            }
        };
        File::create(&probe).map_err(|e| Error::io(&probe, e))?;
        std::fs::remove_file(&probe).map_err(|e| Error::io(&probe, e))?;
        Ok(())
    }
}

/// `dir/.name.partial` beside `path`.
fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial"))
}

/// Create the `.partial` file, let `write` fill it, then rename it over `path`.
fn write_atomically(path: &Path, write: impl FnOnce(BufWriter<File>) -> Result<()>) -> Result<()> {
    let tmp = partial_path(path);
    let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
    if let Err(e) = write(BufWriter::new(file)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

pub fn write_png(path: &Path, img: &Image) -> Result<()> {
    write_atomically(path, |w| {
        let mut enc = png::Encoder::new(w, img.width as u32, img.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let err = |e: png::EncodingError| Error::encode(path, "PNG", e);
        let mut writer = enc.write_header().map_err(err)?;
        writer.write_image_data(&img.rgb).map_err(err)?;
        writer.finish().map_err(err)
    })
}

/// Panels side by side with a white gap, all of the first panel's size.
pub fn filmstrip(panels: &[Image], gap: usize) -> Image {
    let (w, h) = panels.first().map_or((0, 0), |p| (p.width, p.height));
    let n = panels.len();
    let mut out = Image::new(n * w + n.saturating_sub(1) * gap, h, [255, 255, 255]);
    for (k, p) in panels.iter().enumerate() {
        out.blit(p, k * (w + gap), 0);
    }
    out
}

/// Frame indices of an `n`-panel filmstrip over `len` frames: first and last included, evenly spaced.
pub fn filmstrip_indices(len: usize, n: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    if n <= 1 {
        return vec![0];
    }
    (0..n)
        .map(|k| ((k * (len - 1)) as f64 / (n - 1) as f64).round() as usize)
        .collect()
}

/// An animated GIF written frame by frame. The palette is learnt once, from the first frame (NeuQuant),
/// plus a few fixed colours the overlays use, so colours do not flicker between frames; pixels map to it
/// through a 15-bit lookup table filled on demand.
pub struct GifWriter {
    path: PathBuf,
    tmp: PathBuf,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    fps: f64,
    frames: usize,
    palette: Vec<[u8; 3]>,
    lut: Vec<u16>,
    indices: Vec<u8>,
    size: (u16, u16),
    finished: bool,
}

const LUT_EMPTY: u16 = u16::MAX;

impl GifWriter {
    pub fn create(path: &Path, fps: f64) -> Result<GifWriter> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(Error::encode(
                path,
                "GIF",
                format!("frame rate must be positive, got {fps}"),
            ));
        }
        let tmp = partial_path(path);
        File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        Ok(GifWriter {
            path: path.to_path_buf(),
            tmp,
            encoder: None,
            fps,
            frames: 0,
            palette: Vec::new(),
            lut: vec![LUT_EMPTY; 1 << 15],
            indices: Vec::new(),
            size: (0, 0),
            finished: false,
        })
    }

    pub fn push(&mut self, img: &Image, fixed_colours: &[[u8; 3]]) -> Result<()> {
        let err = |e: gif::EncodingError| Error::encode(&self.path, "GIF", e);
        if self.encoder.is_none() {
            self.size = (img.width as u16, img.height as u16);
            self.palette = learn_palette(img, fixed_colours);
            let flat: Vec<u8> = self.palette.iter().flatten().copied().collect();
            let file = File::create(&self.tmp).map_err(|e| Error::io(&self.tmp, e))?;
            let mut enc = gif::Encoder::new(BufWriter::new(file), self.size.0, self.size.1, &flat)
                .map_err(err)?;
            enc.set_repeat(gif::Repeat::Infinite).map_err(err)?;
            self.encoder = Some(enc);
        }
        if (img.width as u16, img.height as u16) != self.size {
            return Err(Error::encode(
                &self.path,
                "GIF",
                "frames of one GIF must share one size",
            ));
        }
        self.indices.clear();
        for px in img.rgb.chunks_exact(3) {
            let key = ((px[0] as usize >> 3) << 10)
                | ((px[1] as usize >> 3) << 5)
                | (px[2] as usize >> 3);
            if self.lut[key] == LUT_EMPTY {
                let c = [(px[0] & 0xf8) | 4, (px[1] & 0xf8) | 4, (px[2] & 0xf8) | 4];
                self.lut[key] = nearest(&self.palette, c) as u16;
            }
            self.indices.push(self.lut[key] as u8);
        }
        // Delays in centiseconds, rounded so their running sum stays on the clip's clock.
        let cs = |k: usize| (k as f64 * 100.0 / self.fps).round() as u16;
        let delay = cs(self.frames + 1) - cs(self.frames);
        let frame = gif::Frame {
            width: self.size.0,
            height: self.size.1,
            delay,
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..Default::default()
        };
        self.encoder
            .as_mut()
            .expect("created above")
            .write_frame(&frame)
            .map_err(err)?;
        self.frames += 1;
        Ok(())
    }

    /// Finish the file and move it into place; returns the number of frames written.
    pub fn finish(mut self) -> Result<usize> {
        let enc = self
            .encoder
            .take()
            .ok_or_else(|| Error::encode(&self.path, "GIF", "no frames to write"))?;
        let mut w = enc
            .into_inner()
            .map_err(|e| Error::encode(&self.path, "GIF", e))?;
        std::io::Write::flush(&mut w).map_err(|e| Error::io(&self.tmp, e))?;
        drop(w);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, e))?;
        self.finished = true;
        Ok(self.frames)
    }
}

impl Drop for GifWriter {
    fn drop(&mut self) {
        // Not finished (an error part-way): remove the partial file, keep any earlier good output.
        if !self.finished {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn learn_palette(img: &Image, fixed: &[[u8; 3]]) -> Vec<[u8; 3]> {
    let learnt = 256 - fixed.len().min(64);
    let rgba: Vec<u8> = img
        .rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let nq = color_quant::NeuQuant::new(10, learnt, &rgba);
    let mut palette: Vec<[u8; 3]> = nq
        .color_map_rgb()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    palette.extend(fixed.iter().take(64));
    palette
}

fn nearest(palette: &[[u8; 3]], c: [u8; 3]) -> usize {
    let d = |p: &[u8; 3]| {
        (0..3)
            .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
            .sum::<i32>()
    };
    (0..palette.len())
        .min_by_key(|&i| d(&palette[i]))
        .expect("palette is not empty")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_kind_follows_the_path() {
        assert_eq!(
            Output::from_path(Path::new("x.gif"), None).unwrap(),
            Output::Gif("x.gif".into())
        );
        assert_eq!(
            Output::from_path(Path::new("x.PNG"), None).unwrap(),
            Output::Png("x.PNG".into())
        );
        assert_eq!(
            Output::from_path(Path::new("x.png"), Some(6)).unwrap(),
            Output::Filmstrip {
                path: "x.png".into(),
                frames: 6
            }
        );
        assert_eq!(
            Output::from_path(Path::new("frames/"), None).unwrap(),
            Output::Dir("frames/".into())
        );
        for (p, n, want) in [
            ("x.mp4", None, "unknown output kind"),
            ("x.gif", Some(3), "filmstrip is a PNG"),
            ("d/", Some(3), "filmstrip is one PNG"),
            ("x.png", Some(0), "at least 1"),
        ] {
            let e = Output::from_path(Path::new(p), n).unwrap_err().to_string();
            assert!(e.contains(want), "{p}: {e}");
        }
    }

    #[test]
    fn filmstrip_indices_span_the_clip() {
        assert_eq!(filmstrip_indices(300, 4), vec![0, 100, 199, 299]);
        assert_eq!(filmstrip_indices(10, 1), vec![0]);
        assert_eq!(filmstrip_indices(3, 5), vec![0, 1, 1, 2, 2]);
    }
}
