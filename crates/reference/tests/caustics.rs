//! The caustics pass (triangle splatting of a photon grid, GPU) against the
//! light-tracing histogram of the same surface on the CPU (the periodic map,
//! the near map through every cascade, the volume slices), and the floor
//! caustics in the image against the light-traced reference path tracer.

use undersea_reference::caustics::{compare_maps, downsample, trace, PhotonSetup};
use undersea_render::frame::Frame;
mod common;
use common::renderer;
use undersea_reference::{Options, Reference};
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

#[test]
fn the_volume_window_matches_light_tracing_through_every_cascade() {
    let Some(r) = renderer() else { return };
    // The default sea (120 m and 8 m cascades) at 6 m/s; the camera-centred
    // window of the volume slices (16 m, 256² texels, the default 64² beam
    // grid over it) at 2 m and 6 m against photons traced on the CPU through
    // both cascades summed, started over the window's beam grid and binned
    // without wrapping, compared at 64² bins (25 cm). A 960×540 view from
    // 2 m, so that the beams are tessellated as in a real frame (at 8×8
    // pixels none is: correlation 0.67 / 0.70). Measured (2026-12-21):
    // mean 0.996 / 0.989 of the reference's, correlation 0.84 / 0.89,
    // contrast 1.00 / 1.12, rms 13% / 25%; beam grid 128: 0.84 / 0.87,
    // 1.00 / 1.15. Bars below those of the periodic slices (whose test uses a
    // beam grid 4× as fine per metre): the 25 cm beams far from the camera
    // are not tessellated, so the shallow slice's decimetre pattern is
    // smoothed there, and focused beams are too bright at 6 m.
    let grid = std::env::var("UNDERSEA_WINDOW_GRID").unwrap_or_else(|_| "64".into());
    let sets: Vec<String> = ["terrain.kind=flat", "terrain.depth_m=40", "water.surface.wind_mps=6", "sun.zenith_deg=25", "sun.azimuth_deg=30", "camera.position_m=[3.7,-2,-1.2]", "render.width=960", "render.height=540", "caustics.volume_slices=4", "caustics.volume_depth_m=8", "caustics.volume_map_resolution=256"]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("caustics.volume_photon_grid={grid}")])
        .collect();
    let scene = load_scene(None, &sets).unwrap();
    let setup = Frame::new(&scene, u32::MAX).unwrap().caustics.expect("caustics on");
    let beams = setup.window_beam_params.expect("the volume window is on by default");
    assert_eq!(setup.volume_params.len(), 8, "4 periodic slices, then the window's 4");
    let state = scene.water.surface.ocean().unwrap().update(scene.render.time_s);
    let sun = undersea_world::sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
    let res = scene.caustics.volume_map_resolution as usize;
    let window = ([beams.grid.origin_xz_m[0] as f64, beams.grid.origin_xz_m[1] as f64], beams.grid.period_m as f64);
    for layer in [4u32, 6] {
        let v = &setup.volume_params[layer as usize];
        assert_eq!(v.periodic, 0);
        let side = v.texel_m as f64 * res as f64;
        let origin = [v.map_origin_xz_m[0] as f64, v.map_origin_xz_m[1] as f64];
        let cpu = trace(&state, &PhotonSetup { sun_dir: sun, ior: scene.water.ior, depth_m: v.depth_m as f64, origin_xz: origin, period_m: side, resolution: res, photons_per_side: 2560, seed: 13, photon_window: Some(window) });
        let gpu = r.caustics_volume_slice(&scene, layer).unwrap().expect("volume slices");
        let m = compare_maps(&downsample(&gpu.iter().map(|v| *v as f64).collect::<Vec<_>>(), res, 64), &downsample(&cpu.factor, res, 64));
        eprintln!("window slice at {} m (grid {grid}) vs CPU light tracing through both cascades: {m:?}", v.depth_m);
        assert!((m.mean_rt - m.mean_ref).abs() < 0.01 * m.mean_ref, "mean {m:?}");
        assert!(m.correlation > 0.8, "pattern {m:?}");
        assert!((m.std_rt / m.std_ref - 1.0).abs() < 0.2, "contrast {m:?}");
        assert!(m.rms_rel < 0.3, "difference {m:?}");
    }
}

/// The coefficient of variation of `r` and its correlation with `q`, with the
/// Monte Carlo noise of `r` removed: r is the mean of two independent halves
/// r₁, r₂ (noise variance var(r₁ − r₂)/4; signal covariance cov(r₁, r₂)).
fn noise_free_cv_and_correlation(q: &[f64], r1: &[f64], r2: &[f64]) -> (f64, f64, f64) {
    let n = q.len() as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let cov = |a: &[f64], b: &[f64]| {
        let (ma, mb) = (mean(a), mean(b));
        a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum::<f64>() / n
    };
    let rm: Vec<f64> = r1.iter().zip(r2).map(|(a, b)| 0.5 * (a + b)).collect();
    let d: Vec<f64> = r1.iter().zip(r2).map(|(a, b)| a - b).collect();
    let cv_ref = (cov(&rm, &rm) - cov(&d, &d) / 4.0).max(0.0).sqrt() / mean(&rm);
    let cv_rt = cov(q, q).sqrt() / mean(q);
    let corr = cov(q, &rm) / (cov(q, q) * cov(r1, r2).max(1e-30)).sqrt();
    (cv_rt, cv_ref, corr)
}

#[test]
fn floor_caustics_match_the_light_traced_reference() {
    let Some(r) = renderer() else { return };
    // Issue 15's case at 2 m (bench/floor_caustics_grid.py runs all four
    // depths): a camera 1 m above a flat floor looking down, 5 m/s, sun 30°,
    // chlorophyll 0.05, the default sea (both cascades) in both renderers;
    // 32×18 pixels (6.4 cm on the floor), 4 bands. Real time: caustics on /
    // off; reference: waves (light-traced sun, two seeds) / flat sea. Bars
    // (the issue's): the CV within 20% of the reference's, the pattern's
    // correlation ≥ 0.8.
    let sets = |extra: &[&str]| {
        let base = ["terrain.kind=flat", "terrain.depth_m=2", "camera.position_m=[0,-1,0]", "camera.pitch_deg=-90", "camera.vfov_deg=60", "water.surface.wind_mps=5", "sun.zenith_deg=30", "water.optics.chl_mg_m3=0.05", "water.optics.band_count=4", "render.width=32", "render.height=18"];
        load_scene(None, &base.iter().chain(extra).map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
    };
    let y = |xyz: &[[f32; 3]]| xyz.iter().map(|p| p[1] as f64).collect::<Vec<_>>();
    let ratio = |a: Vec<f64>, b: &[f64]| a.iter().zip(b).map(|(x, y)| x / y).collect::<Vec<_>>();
    let rt_on = y(&r.render(&sets(&["caustics.surface=true"])).unwrap().xyz);
    let rt_off = y(&r.render(&sets(&["caustics.surface=false"])).unwrap().xyz);
    let q = ratio(rt_on, &rt_off);
    let flat = y(&Reference::render_options(&sets(&["water.surface.wind_mps=0"]), &Options { spp: 256, seed: 3, ..Options::default() }, &|_| {}, &|_| {}).unwrap().xyz);
    let wavy = |seed: u64| ratio(y(&Reference::render_options(&sets(&[]), &Options { spp: 16, seed, photons: Some(2_000_000), ..Options::default() }, &|_| {}, &|_| {}).unwrap().xyz), &flat);
    let (r1, r2) = (wavy(1), wavy(2));
    let (cv_rt, cv_ref, corr) = noise_free_cv_and_correlation(&q, &r1, &r2);
    eprintln!("floor at 2 m: CV real time {cv_rt:.3}, reference {cv_ref:.3} (ratio {:.2}), correlation {corr:.2}", cv_rt / cv_ref);
    assert!((cv_rt / cv_ref - 1.0).abs() < 0.2, "CV {cv_rt} vs the reference's {cv_ref}");
    assert!(corr >= 0.8, "pattern correlation {corr}");
}
