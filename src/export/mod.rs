//! The humanoid description written for other tools: MJCF (MuJoCo) and URDF (RViz).

pub mod mjcf;
pub mod urdf;
