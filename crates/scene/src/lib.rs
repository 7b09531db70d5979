//! # undersea-scene
//!
//! The one settings tree of Undersea: scene files (TOML), `--set KEY=VALUE`
//! overrides and (later) the GUI all fill [`Scene`]. Unknown keys are
//! rejected, every value is validated, and every error names its key path
//! (`water.optics.chl_mg_m3`) and the allowed range.

pub mod albedo;
pub mod devices;
pub mod doc;
pub mod scene;

pub use scene::{load_scene, read_text_file, Object, Scene, SceneError};
