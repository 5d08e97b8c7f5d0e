//! Reference motion: importers (BVH, DeepMimic, AMASS/InterHuman `.npz`) -> a [`source::SourceMotion`]
//! in our axes -> [`retarget`] onto our humanoid -> a [`clip::Clip`] (safetensors, docs/design.md section 7)
//! -> the [`library::MotionLibrary`] that serves frames, velocities and clip sampling to training and
//! the node. [`compose`] builds synthetic interactions from two single clips, [`dataset`] the manifest
//! and the rebuild of the shipped set. See `docs/motion.md`.

pub mod bvh;
pub mod clip;
pub mod compose;
pub mod contact;
pub mod dataset;
pub mod deepmimic;
pub mod fk;
pub mod import;
pub mod library;
pub mod npz;
pub mod retarget;
pub mod source;

pub use clip::{CharacterMotion, Clip, ClipMeta, RetargetStats, CLIP_FPS};
pub use fk::{BodyPoses, Skeleton};
pub use library::{ClipStats, MotionLibrary, RefFrame, SamplingStrategy};
