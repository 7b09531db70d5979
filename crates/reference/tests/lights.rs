//! Artificial lights and housings in the reference path tracer, and the
//! real-time renderer against it: single scattering of a rig spot light
//! (backscatter and the lit floor) agrees; the multiple scattering the
//! real-time renderer leaves out is measured; a flat port's image matches.

use undersea_reference::tracer::Reference;
use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;
use undersea_scene::{load_scene, Scene};

fn renderer() -> Option<Renderer> {
    match GpuContext::new_headless() {
        Ok(c) => Some(Renderer::new(c)),
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!("CI must have a GPU adapter: {e}"),
    }
}

fn scene(extra: &[&str]) -> Scene {
    let base = ["sky.model=none", "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=16", "terrain.albedo=0.5", "caustics.surface=false", "caustics.volume=false", "camera.position_m=[0,-10,0]", "camera.pitch_deg=-50", "camera.vfov_deg=60", "render.width=24", "render.height=16", "water.optics.chl_mg_m3=0.5", "render.march_steps=32",
        "lights=[{kind=\"spot\", mount=\"rig\", position_m=[0.6,0.2,0], yaw_deg=-5, pitch_deg=-5, inner_cone_deg=20, outer_cone_deg=30, luminous_flux_lm=3000, spectrum=\"led-b4\"}]"];
    load_scene(None, &base.iter().chain(extra).map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
}

fn mean_y(xyz: &[[f32; 3]], rows: std::ops::Range<usize>, w: usize) -> f64 {
    let v: Vec<f64> = rows.flat_map(|y| (0..w).map(move |x| (y, x))).map(|(y, x)| xyz[y * w + x][1] as f64).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn a_rig_spot_lights_the_same_in_real_time_as_in_the_single_scattering_reference() {
    let Some(r) = renderer() else { return };
    let s = scene(&[]);
    let rt = r.render(&s).unwrap();
    let single = Reference::render_with(&s, 512, 11, 1, &|_| {}).unwrap();
    let full = Reference::render_with(&s, 512, 11, undersea_reference::tracer::MAX_BOUNCES, &|_| {}).unwrap();
    let w = s.render.width as usize;
    // Upper rows: open water (backscatter only); lower rows: the lit floor.
    let (water, floor) = (0..5, 9..16);
    let ratio = |img: &[[f32; 3]], rows: std::ops::Range<usize>| mean_y(&rt.xyz, rows.clone(), w) / mean_y(img, rows, w);
    let (rw, rf) = (ratio(&single.xyz, water.clone()), ratio(&single.xyz, floor.clone()));
    let (mw, mf) = (mean_y(&full.xyz, water.clone(), w) / mean_y(&single.xyz, water, w), mean_y(&full.xyz, floor.clone(), w) / mean_y(&single.xyz, floor, w));
    eprintln!("real-time / single-scattering reference: water {rw:.3}, floor {rf:.3}; reference multiple / single: water {mw:.3}, floor {mf:.3}");
    assert!((rw - 1.0).abs() < 0.08, "backscatter {rw}");
    assert!((rf - 1.0).abs() < 0.05, "floor {rf}");
    assert!(mw > 1.0 && mf > 1.0, "multiple scattering adds light");
}

#[test]
fn a_flat_port_images_the_same_in_real_time_and_in_the_reference() {
    let Some(r) = renderer() else { return };
    // Daylight through a flat surface onto a flat floor seen through a flat port, no lights.
    let s = load_scene(None, &["sky.model=uniform", "sky.radiance=0.2", "sun.irradiance=1", "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=12", "caustics.surface=false", "caustics.volume=false", "camera.position_m=[0,-4,0]", "camera.pitch_deg=-30", "camera.vfov_deg=80", "render.width=24", "render.height=16", "camera.housing.port=\"flat\"", "water.optics.chl_mg_m3=0.2"].map(String::from)).unwrap();
    let rt = r.render(&s).unwrap();
    let reference = Reference::render(&s, 256, 5, &|_| {}).unwrap();
    let w = 24;
    // The horizon of the floor moves with the port: compare row means top to bottom.
    let rows: Vec<(f64, f64)> = (0..16).map(|y| (mean_y(&rt.xyz, y..y + 1, w), mean_y(&reference.xyz, y..y + 1, w))).collect();
    let worst = rows.iter().map(|(a, b)| (a - b).abs() / b).fold(0.0, f64::max);
    eprintln!("flat port, row means real-time / reference: {:?}", rows.iter().map(|(a, b)| format!("{:.3}", a / b)).collect::<Vec<_>>());
    assert!(worst < 0.15, "{worst}");
}
