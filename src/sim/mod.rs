//! The two-character simulation (docs/design.md section 4): rapier world, PD-driven hinges, read-outs.

pub mod config;
pub mod scenes;
pub mod world;

pub use config::SimConfig;
pub use world::{BodyVelocities, Character, CharacterState, ObjectState, Pose3d, World};
