//! Artificial lights and housings in the reference path tracer, and the
//! real-time renderer against it: single scattering of a rig spot light
//! (backscatter and the lit floor) agrees; the multiple scattering the
//! real-time renderer leaves out is measured; a flat port's image matches.

use undersea_reference::tracer::Reference;
mod common;
use common::renderer;
use undersea_scene::{load_scene, Scene};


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
fn behind_a_flat_port_snells_window_fills_the_view_in_both_renderers() {
    // Looking straight up: without a port the window's edge is at the critical
    // angle (48.3° for n = 1.34); behind a flat port the edge ray leaves the
    // glass into the housing's air at n sin 48.3° = 1, i.e. at 90°: the window
    // fills the whole image.
    let Some(r) = renderer() else { return };
    let (n, vfov) = (40u32, 130.0f64);
    let sets = |port: &str| load_scene(None, &["sky.model=uniform", "sky.radiance=1", "sun.irradiance=0", "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=60", "caustics.surface=false", "caustics.volume=false", "camera.position_m=[0,-5,0]", "camera.pitch_deg=90", &format!("camera.vfov_deg={vfov}"), &format!("render.width={n}"), &format!("render.height={n}"), "water.optics.chl_mg_m3=0.1", &format!("camera.housing.port=\"{port}\"")].map(String::from)).unwrap();
    let tan_half = (vfov.to_radians() / 2.0).tan();
    // Mean luminance (middle row) of the pixels 55–62° from the zenith, relative to the centre.
    let outer = |xyz: &[[f32; 3]]| {
        let row = &xyz[(n / 2) as usize * n as usize..(n / 2 + 1) as usize * n as usize];
        let angle = |x: usize| ((((x as f64 + 0.5) / n as f64) * 2.0 - 1.0) * tan_half).atan().to_degrees().abs();
        let sel: Vec<f64> = (0..n as usize).filter(|x| (55.0..62.0).contains(&angle(*x))).map(|x| row[x][1] as f64).collect();
        let centre = (row[n as usize / 2 - 1][1] + row[n as usize / 2][1]) as f64 / 2.0;
        sel.iter().sum::<f64>() / sel.len() as f64 / centre
    };
    let mut out = Vec::new();
    for port in ["none", "flat"] {
        let s = sets(port);
        let rt = outer(&r.render(&s).unwrap().xyz);
        let reference = outer(&Reference::render(&s, 256, 3, &|_| {}).unwrap().xyz);
        out.push((port, rt, reference));
    }
    eprintln!("luminance 55-62 deg from the zenith relative to the centre (real-time, reference): {out:?}");
    let (none, flat) = (out[0], out[1]);
    assert!(none.1 < 0.3 && none.2 < 0.3, "outside the window without a port: {none:?}");
    assert!(flat.1 > 0.5 && flat.2 > 0.5, "inside the window behind a flat port: {flat:?}");
}
