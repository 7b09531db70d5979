//! The caustics pass (triangle splatting of a photon grid, GPU) against the
//! light-tracing histogram of the same surface on the CPU: the floor map and
//! the volume slices (the god rays' source) agree in mean, contrast and pattern.

use undersea_reference::caustics::{compare_maps, downsample, trace, PhotonSetup};
use undersea_render::frame::Frame;
mod common;
use common::renderer;
use undersea_scene::load_scene;


#[test]
fn gpu_caustics_match_cpu_light_tracing() {
    let Some(r) = renderer() else { return };
    let sets: Vec<String> = ["terrain.kind=flat", "terrain.depth_m=8", "water.surface.wind_mps=6", "water.surface.patch_m=40", "water.surface.resolution=128", "water.surface.cascades=1", "sun.zenith_deg=25", "sun.azimuth_deg=30", "render.width=8", "render.height=8", "caustics.map_resolution=256", "caustics.volume_map_resolution=256", "caustics.volume_slices=4", "caustics.volume_depth_m=8", "caustics.volume_photon_grid=128"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scene = load_scene(None, &sets).unwrap();
    let frame = Frame::new(&scene, u32::MAX).unwrap();
    let setup = frame.caustics.clone().expect("caustics on");
    let state = undersea_world::light_ocean(&scene).unwrap().update(scene.render.time_s);
    let sun = undersea_world::sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
    let cpu = |depth_m: f64, origin_xz: [f64; 2]| {
        let m = trace(&state, &PhotonSetup { sun_dir: sun, ior: scene.water.ior, depth_m, origin_xz, period_m: setup.period_m, resolution: 256, photons_per_side: 2048, seed: 7, photon_window: None });
        downsample(&m.factor, 256, 64)
    };
    let gpu = |m: Vec<f32>| downsample(&m.iter().map(|v| *v as f64).collect::<Vec<_>>(), 256, 64);
    // The floor at 8 m, and volume slices at 2 m and 6 m.
    let mut cases = vec![("floor 8 m", gpu(r.caustics_map(&scene).unwrap().unwrap()), cpu(8.0, setup.map_origin_xz))];
    for layer in [0u32, 2] {
        let v = &setup.volume_params[layer as usize];
        let depth = v.depth_m as f64;
        cases.push((if layer == 0 { "slice 2 m" } else { "slice 6 m" }, gpu(r.caustics_volume_slice(&scene, layer).unwrap().unwrap()), cpu(depth, [v.map_origin_xz_m[0] as f64, v.map_origin_xz_m[1] as f64])));
    }
    for (label, g, c) in cases {
        let m = compare_maps(&g, &c);
        eprintln!("{label}: {m:?}");
        // Flux is conserved by both; the pattern and its contrast agree at 0.625 m bins
        // (1024 reference photons per bin: ~3% noise). Measured: floor 0.990 / 1.004 / 5.0%,
        // slices 0.954 / 1.057 / 2.9% (2 m) and 0.966 / 1.048 / 7.2% (6 m).
        assert!((m.mean_rt - m.mean_ref).abs() < 0.01 * m.mean_ref, "{label}: mean {m:?}");
        assert!(m.correlation > 0.93, "{label}: pattern {m:?}");
        assert!((m.std_rt / m.std_ref - 1.0).abs() < 0.1, "{label}: contrast {m:?}");
        assert!(m.rms_rel < 0.12, "{label}: difference {m:?}");
    }
}

#[test]
fn the_floor_map_converges_to_light_tracing_with_the_photon_grid() {
    let Some(r) = renderer() else { return };
    // A flat floor 5 m below a 6 m/s sea, the 512² map at photon grids 64 … 512
    // against 2048² light-traced photons, compared at 0.625 m bins.
    let base: Vec<String> = ["terrain.kind=flat", "terrain.depth_m=5", "water.surface.wind_mps=6", "water.surface.patch_m=40", "water.surface.resolution=128", "water.surface.cascades=1", "sun.zenith_deg=20", "render.width=8", "render.height=8", "caustics.map_resolution=512", "caustics.volume=false"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scene = load_scene(None, &base).unwrap();
    let setup = Frame::new(&scene, u32::MAX).unwrap().caustics.unwrap();
    let state = undersea_world::light_ocean(&scene).unwrap().update(0.0);
    let sun = undersea_world::sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
    let cpu = trace(&state, &PhotonSetup { sun_dir: sun, ior: scene.water.ior, depth_m: 5.0, origin_xz: setup.map_origin_xz, period_m: setup.period_m, resolution: 512, photons_per_side: 2048, seed: 3, photon_window: None });
    let cpu = downsample(&cpu.factor, 512, 64);
    let mut last = f64::INFINITY;
    for g in [64u32, 128, 256, 512] {
        let mut sets = base.clone();
        sets.push(format!("caustics.photon_grid={g}"));
        let map = r.caustics_map(&load_scene(None, &sets).unwrap()).unwrap().unwrap();
        let m = compare_maps(&downsample(&map.iter().map(|v| *v as f64).collect::<Vec<_>>(), 512, 64), &cpu);
        eprintln!("photon grid {g}: {m:?}");
        assert!((m.mean_rt / m.mean_ref - 1.0).abs() < 0.01, "grid {g}: flux {m:?}");
        assert!(m.rms_rel < last * 1.02, "grid {g}: the error must shrink with the grid ({} after {last})", m.rms_rel);
        last = m.rms_rel;
        if g == 256 {
            // The default grid: stated bound 5% at 0.625 m bins (measured 2.4%;
            // grids 64 / 128 / 512: 9.9% / 3.3% / 2.2%, the last near the reference's noise).
            assert!(m.rms_rel < 0.05 && m.correlation > 0.98, "default grid: {m:?}");
        }
    }
}

#[test]
fn the_near_map_matches_light_tracing_through_every_cascade() {
    let Some(r) = renderer() else { return };
    // The default sea (120 m and 8 m cascades) at 6 m/s over a flat floor at
    // 5 m; the camera-centred near map (8 m, 512²) against photons traced on
    // the CPU through both cascades summed (OceanState::sample), started over
    // the same window and binned without wrapping, compared at 64² bins
    // (12.5 cm). Bars as for the periodic map above.
    let sets: Vec<String> = ["terrain.kind=flat", "terrain.depth_m=5", "water.surface.wind_mps=6", "sun.zenith_deg=25", "sun.azimuth_deg=30", "camera.position_m=[3.7,-2,-1.2]", "render.width=8", "render.height=8", "caustics.volume=false"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scene = load_scene(None, &sets).unwrap();
    let frame = Frame::new(&scene, u32::MAX).unwrap();
    let (photons, splat) = frame.caustics.clone().expect("caustics on").near.expect("the near map is on by default");
    let state = scene.water.surface.ocean().unwrap().update(scene.render.time_s);
    assert_eq!(state.fields.len(), 2, "the default sea has two cascades");
    let sun = undersea_world::sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
    let res = scene.caustics.map_resolution as usize;
    let window = ([photons.grid.origin_xz_m[0] as f64, photons.grid.origin_xz_m[1] as f64], photons.grid.period_m as f64);
    let origin = [splat.map_origin_xz_m[0] as f64, splat.map_origin_xz_m[1] as f64];
    let cpu = trace(&state, &PhotonSetup { sun_dir: sun, ior: scene.water.ior, depth_m: 5.0, origin_xz: origin, period_m: splat.map_size_m as f64, resolution: res, photons_per_side: 2560, seed: 11, photon_window: Some(window) });
    let gpu = r.caustics_near_map(&scene).unwrap().expect("near map");
    let m = compare_maps(&downsample(&gpu.iter().map(|v| *v as f64).collect::<Vec<_>>(), res, 64), &downsample(&cpu.factor, res, 64));
    eprintln!("near map vs CPU light tracing through both cascades: {m:?}");
    assert!((m.mean_rt - m.mean_ref).abs() < 0.01 * m.mean_ref, "mean {m:?}");
    assert!(m.correlation > 0.93, "pattern {m:?}");
    assert!((m.std_rt / m.std_ref - 1.0).abs() < 0.1, "contrast {m:?}");
    assert!(m.rms_rel < 0.12, "difference {m:?}");
}
