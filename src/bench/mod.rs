//! Benchmarks that print their figures (speed goals are measured here, never asserted in tests).

pub mod env;
pub mod physics;
pub mod render;
pub mod train;
pub mod update;
