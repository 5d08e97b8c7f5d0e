//! duet: physics-based tracking of two interacting characters.
//!
//! Data flow: `humanoid` (the body, parsed once) -> `sim` (two characters in one rapier world)
//! -> read-outs used by the task, the trainer and the node. `export` writes the same body as MJCF/URDF.

pub mod bench;
pub mod collective;
pub mod curves;
pub mod distill;
pub mod error;
pub mod fuzz;
pub mod export;
pub mod humanoid;
pub mod motion;
pub mod policy;
pub mod ppo;
pub mod render;
pub mod ros;
pub mod sim;
pub mod task;
pub mod train_config;

pub use error::{Error, Result};
