//! duet-node's ROS 2 side (docs/design.md section 8). Data flow:
//! `/duet/reference` -> [`reference`] (validation, buffer) -> [`pose_stream`] (goals) -> [`tracker`] (world +
//! the task's agent and step)
//! -> [`outputs`] (wire messages) -> publishers and [`record`] (MCAP); [`diagnostics`] and
//! [`params`] (ROS 2 parameter file and services) around it; [`node`] is the run loop.
//! Wire types live in [`msgs`], apart from the domain types, topic names in [`topics`]. [`bag`] scores a
//! recording offline.

pub mod bag;
pub mod demo;
pub mod diagnostics;
pub mod msgs;
pub mod node;
pub mod outputs;
pub mod params;
pub mod pose_stream;
pub mod record;
pub mod reference;
pub mod topics;
pub mod tracker;

pub use node::{run, RunOptions, RunSummary};
pub use params::NodeParams;
