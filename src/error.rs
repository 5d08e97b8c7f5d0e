//! The library's error type. Every variant names the file, field or joint it is about.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{file}: {msg}")]
    Parse { file: String, msg: String },
    #[error("{file}: field `{field}`: {msg}")]
    Invalid {
        file: String,
        field: String,
        msg: String,
    },
    /// A two-character reference whose bodies interpenetrate deeper than the simulator can follow.
    #[error(
        "{clip}: the characters interpenetrate {:.0} mm at frame {frame} (a's {body_a} inside b's {body_b}); \
         the bar is {:.0} mm: place them further apart (a larger --gap or --distance) or to the side (--offset)",
        1000.0 * depth_m, 1000.0 * max_m
    )]
    Implausible {
        clip: String,
        frame: usize,
        body_a: String,
        body_b: String,
        depth_m: f64,
        max_m: f64,
    },
    /// A failure inside candle (tensor shapes, devices, a back end not built in).
    #[error("tensor computation: {0}")]
    Tensor(#[from] candle_core::Error),
    /// A command-line option or request that is out of range or conflicts with another; `option` names
    /// it as the user wrote it (`--at`, `throw`, `scene`).
    #[error("{option}: {msg}")]
    Usage { option: String, msg: String },
    /// Writing a file format failed (PNG, GIF, MCAP, npz, a serialised header).
    #[error("{path}: {format}: {msg}")]
    Encode {
        path: String,
        format: &'static str,
        msg: String,
    },
    /// The simulation went non-finite; `what` names the clip or scene and when.
    #[error("{what}: the simulation went non-finite {msg}")]
    NonFinite { what: String, msg: String },
    /// Saved run state (checkpoint, environment statistics, rank count) that does not fit this run.
    #[error("{what}: {msg}")]
    Resume { what: String, msg: String },
    /// Motion data that cannot serve the request (an empty library, a composition without contact).
    #[error("{what}: {msg}")]
    Motion { what: String, msg: String },
    /// Settings of one run that do not fit together (a PNN stage without a schedule, a student of
    /// another width, a device name).
    #[error("{what}: {msg}")]
    Setup { what: String, msg: String },
    /// ROS 2, DDS or the node's runtime.
    #[error("ROS 2: {0}")]
    Ros(String),
    /// The MPI library (data-parallel training).
    #[error("MPI: {0}")]
    Mpi(String),
    #[error("YAML: {0}")]
    Yaml(#[from] serde_yaml::Error),
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("safetensors: {0}")]
    Safetensors(#[from] safetensors::SafeTensorError),
}

/// Parses YAML `text` as a `T`; an error names `file` (a path, or where the text came from).
pub fn parse_yaml<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T> {
    serde_yaml::from_str(text).map_err(|e| Error::Parse {
        file: file.to_string(),
        msg: e.to_string(),
    })
}

impl Error {
    pub fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.display().to_string(),
            source,
        }
    }

    pub fn usage(option: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::Usage {
            option: option.into(),
            msg: msg.into(),
        }
    }

    pub fn encode(path: &Path, format: &'static str, msg: impl std::fmt::Display) -> Error {
        Error::Encode {
            path: path.display().to_string(),
            format,
            msg: msg.to_string(),
        }
    }

    pub fn resume(what: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::Resume {
            what: what.into(),
            msg: msg.into(),
        }
    }

    pub fn motion(what: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::Motion {
            what: what.into(),
            msg: msg.into(),
        }
    }

    pub fn setup(what: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::Setup {
            what: what.into(),
            msg: msg.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
