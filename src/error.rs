//! The library's error type. Every variant names the file, field or joint it is about.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{file}: {msg}")]
    Parse { file: String, msg: String },
    #[error("{file}: field `{field}`: {msg}")]
    Invalid { file: String, field: String, msg: String },
    /// A two-character reference whose bodies interpenetrate deeper than the simulator can follow.
    #[error(
        "{clip}: the characters interpenetrate {:.0} mm at frame {frame} (a's {body_a} inside b's {body_b}); \
         the bar is {:.0} mm: place them further apart (a larger --gap or --distance) or to the side (--offset)",
        1000.0 * depth_m, 1000.0 * max_m
    )]
    Implausible { clip: String, frame: usize, body_a: String, body_b: String, depth_m: f64, max_m: f64 },
    /// A failure inside candle (tensor shapes, devices, a back end not built in).
    #[error("tensor computation: {0}")]
    Tensor(#[from] candle_core::Error),
    #[error("{0}")]
    Other(String),
}

impl Error {
    pub fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io { path: path.display().to_string(), source }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
