//! What the two interactive viewers share (the native window, `undersea view`,
//! and the web page, `crates/web`): the FPS camera, the size of the internal
//! image, the cheap preview shown while the view changes on a slow device, and
//! the data of the water-column plots (each viewer draws them its own way).

pub mod camera;
pub mod plots;

use undersea_scene::Scene;

/// A full frame slower than this [ms] makes a changing view show the preview.
pub const PREVIEW_BUDGET_MS: f64 = 100.0;

/// The cheap version of `scene` shown while the view changes on a slow device:
/// half the internal resolution, at most 8 bands and 4 march steps, no volume
/// caustics, a photon grid of at most 128². Everything else (waves, water,
/// floor caustics, camera, time) is the scene's.
pub fn preview_scene(scene: &Scene) -> Scene {
    let mut p = scene.clone();
    p.render.width = (scene.render.width / 2).max(8);
    p.render.height = (scene.render.height / 2).max(8);
    p.water.optics.band_count = scene.water.optics.band_count.min(8);
    p.render.march_steps = scene.render.march_steps.min(4);
    p.caustics.volume = false;
    p.caustics.photon_grid = scene.caustics.photon_grid.min(128);
    p
}

/// Size of the internal image for an image area of `area` pixels at `scale`
/// (`render.viewer_scale`), inside the scene's image-size range.
pub fn internal_size(area: (f32, f32), scale: f64) -> (u32, u32) {
    let s = |v: f32| ((v as f64 * scale).round() as u32).clamp(8, 8192);
    (s(area.0), s(area.1))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_preview_is_cheaper_and_keeps_the_view() {
        let s = undersea_scene::Scene::default();
        let p = super::preview_scene(&s);
        assert!(p.validate().is_ok());
        assert_eq!((p.render.width, p.render.height), (640, 360));
        assert!(p.water.optics.band_count <= 8 && p.render.march_steps <= 4 && !p.caustics.volume && p.caustics.photon_grid <= 128);
        assert_eq!((p.camera.clone(), p.render.time_s, p.water.surface.clone()), (s.camera.clone(), s.render.time_s, s.water.surface.clone()));
    }

    #[test]
    fn internal_size_follows_the_scale_and_stays_in_range() {
        assert_eq!(super::internal_size((1280.0, 720.0), 0.5), (640, 360));
        assert_eq!(super::internal_size((0.0, 0.0), 1.0), (8, 8));
        assert_eq!(super::internal_size((1e6, 10.0), 1.0), (8192, 10));
    }
}
