//! duet: physics-based tracking of two interacting characters.
//!
//! Data flow: `humanoid` (the body, parsed once) -> `sim` (two characters in one rapier world)
//! -> read-outs used by the task, the trainer and the node. `export` writes the same body as MJCF/URDF.

pub mod bench;
pub mod error;
pub mod export;
pub mod humanoid;
pub mod motion;
pub mod ros;
pub mod sim;

pub use error::{Error, Result};
