//! # undersea-render
//!
//! The wgpu 30 side of Undersea. Compute-first: every pass is a module under
//! `passes/` with a small interface (`new`, `prepare`, `encode`, typed
//! outputs) and its own GPU timing scope. Shared WGSL lives in
//! `shaders/lib/` and is pulled in by [`shader::compose`], never pasted.
//!
//! Device policy: [`context::GpuContext::new_headless`] picks a GPU adapter
//! (a real one if present, otherwise Mesa's software Vulkan, lavapipe);
//! failure to find one is a [`GpuError`] that says what to install, never a
//! panic. Validation errors are captured with error scopes and returned.

pub mod context;
pub mod frame;
pub mod gpu_types;
pub mod light_field;
pub mod objects;
pub mod renderer;
pub mod passes;
pub mod readback;
pub mod shader;
pub mod timing;

pub use context::{GpuContext, GpuError};
