//! duet: physics-based tracking of two interacting characters.
//!
//! Layers, lowest first (docs/design.md section 1): `humanoid` (the body, parsed once) -> `sim` (two
//! characters in one rapier world) -> `motion` (clips and the motion library) -> `task` (observation,
//! reward, the one tracking step, the agent) -> `policy`, `ppo`, `distill` (networks and their training)
//! -> `train_config` (a run's settings and record) -> `experiment` (training, evaluation, distillation,
//! the comparison, shipping: the runs the binaries start). Beside them: `render`, `ros` (the node),
//! `bench`, `export` (the same body as MJCF/URDF), `collective` (data-parallel sums), `curves`.

pub mod bench;
pub mod collective;
pub mod curves;
pub mod distill;
pub mod error;
pub mod experiment;
pub mod export;
pub mod fuzz;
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
