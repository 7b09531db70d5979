//! Render and compute passes, one module each.
pub mod bind_cache;
pub mod caustics;
pub mod caustics_denoise;
pub mod display;
pub mod forward_blur;
pub mod layout;
pub mod ocean_fft;
pub mod present;
pub mod surface_mesh;
pub mod temporal;
pub mod water;
