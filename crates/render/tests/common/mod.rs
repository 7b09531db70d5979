//! Shared by the GPU integration tests.
#![allow(dead_code)]

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

/// The device for one test (each test its own: the renderer compiles the water
/// pipeline once per device, so a test's renders share it), or a skip when none
/// exists outside CI (CI installs lavapipe and must not skip).
pub fn context() -> Option<std::sync::Arc<GpuContext>> {
    fresh_context()
}

/// A device of the test's own (for counting what the renderer creates on it).
pub fn fresh_context() -> Option<std::sync::Arc<GpuContext>> {
    match pollster::block_on(GpuContext::new_headless()) {
        Ok(c) => Some(c),
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!("CI must have a GPU adapter: {e}"),
    }
}

pub fn renderer() -> Option<Renderer> {
    context().map(Renderer::new)
}

/// The default scene with `--set` style overrides (panics on a bad one: a test bug).
pub fn scene(sets: &[&str]) -> undersea_scene::Scene {
    undersea_scene::load_scene(None, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
}
