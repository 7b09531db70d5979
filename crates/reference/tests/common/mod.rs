//! Shared by the reference's GPU comparison tests.
#![allow(dead_code)]

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

/// The real-time renderer on a device of the test's own (its renders share the
/// compiled water pipeline), or a skip when no device exists outside CI (CI
/// installs lavapipe and must not skip).
pub fn renderer() -> Option<Renderer> {
    match pollster::block_on(GpuContext::new_headless()) {
        Ok(c) => Some(Renderer::new(c)),
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!("CI must have a GPU adapter: {e}"),
    }
}
