//! todo
use std::path::Path;
pub struct Manifest;
pub fn rebuild(_s: &Path, _o: &Path, _h: &crate::humanoid::Humanoid) -> crate::Result<Manifest> { todo!() }
pub fn table(_m: &Manifest) -> String { todo!() }
