//! Shared by the reference's GPU comparison tests.
#![allow(dead_code)]

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

/// The real-time renderer on the device shared by this test binary's tests (a
/// pipeline compiles once per device: the water shader takes seconds on
/// lavapipe), or a skip when no device exists outside CI (CI installs lavapipe
/// and must not skip).
pub fn renderer() -> Option<Renderer> {
    static SHARED: std::sync::OnceLock<Option<std::sync::Arc<GpuContext>>> = std::sync::OnceLock::new();
    SHARED
        .get_or_init(|| match pollster::block_on(GpuContext::new_headless()) {
            Ok(c) => Some(c),
            Err(e) if std::env::var_os("CI").is_none() => {
                eprintln!("skipping GPU test: {e}");
                None
            }
            Err(e) => panic!("CI must have a GPU adapter: {e}"),
        })
        .clone()
        .map(Renderer::new)
}
