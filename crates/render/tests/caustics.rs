//! Surface caustics: a flat surface gives C = 1, energy is conserved under
//! waves, contrast grows with wave slope and peaks at a focal depth, the
//! pattern moves with time.

mod common;
use common::renderer;
use undersea_scene::{load_scene, Scene};

fn scene(sets: &[String]) -> Scene {
    load_scene(None, sets).unwrap()
}

fn sets(depth: f64, wind: f64, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = vec![
        "terrain.kind=flat".into(),
        format!("terrain.depth_m={depth}"),
        format!("water.surface.wind_mps={wind}"),
        "water.surface.patch_m=40".into(),
        "water.surface.resolution=128".into(),
        "caustics.photon_grid=256".into(),
        "caustics.map_resolution=256".into(),
        "sun.zenith_deg=20".into(),
        "render.width=8".into(),
        "render.height=8".into(),
    ];
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn stats(m: &[f32]) -> (f64, f64) {
    let n = m.len() as f64;
    let mean = m.iter().map(|v| *v as f64).sum::<f64>() / n;
    let var = m.iter().map(|v| (*v as f64 - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt() / mean)
}

#[test]
fn calm_surface_gives_one_everywhere() {
    let Some(r) = renderer() else { return };
    // A "calm" sea: wind so low that the waves are millimetres (the pass runs; flat wind = 0 skips it).
    let s = scene(&sets(6.0, 0.05, &["water.surface.choppiness=0"]));
    let m = r.caustics_map(&s).unwrap().expect("caustics on");
    let worst = m.iter().map(|v| (*v as f64 - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("near-flat surface: worst |C - 1| = {worst:.4}");
    assert!(worst < 0.01, "C deviates from 1 by {worst}");
}

#[test]
fn floor_irradiance_is_conserved_under_waves() {
    let Some(r) = renderer() else { return };
    for (depth, wind) in [(4.0, 6.0), (10.0, 8.0)] {
        let m = r.caustics_map(&scene(&sets(depth, wind, &[]))).unwrap().unwrap();
        let (mean, contrast) = stats(&m);
        eprintln!("depth {depth} m, wind {wind} m/s: mean C = {mean:.4}, contrast {contrast:.3}");
        assert!((mean - 1.0).abs() < 0.02, "mean caustic factor {mean} (energy must be conserved within 2%)");
        assert!(contrast > 0.05, "waves must make caustics");
    }
}

#[test]
fn contrast_rises_with_slope_and_peaks_at_a_focal_depth() {
    let Some(r) = renderer() else { return };
    let contrast = |depth: f64, wind: f64| stats(&r.caustics_map(&scene(&sets(depth, wind, &[]))).unwrap().unwrap()).1;
    // Before the first focus the contrast grows as depth × the surface's
    // curvature, so steeper waves give stronger caustics. The light's wave
    // cascade (water.surface: 8 m, waves 2 m down to 6 cm) focuses within
    // tens of centimetres, so this holds at 0.1 m; by 3 m the pattern is fully
    // developed and its contrast nearly the same for 2, 4 and 8 m/s (measured
    // 1.235/1.241/1.231: the Phillips spectrum's short waves, which make it,
    // hardly depend on the wind; docs/caustics.md).
    let by_wind: Vec<f64> = [2.0, 4.0, 8.0].iter().map(|w| contrast(0.1, *w)).collect();
    eprintln!("contrast at 0.1 m vs wind 2/4/8 m/s: {by_wind:?}");
    assert!(by_wind.windows(2).all(|w| w[1] > w[0]), "steeper waves, stronger caustics");
    let depths = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
    let by_depth: Vec<f64> = depths.iter().map(|d| contrast(*d, 6.0)).collect();
    eprintln!("contrast at 6 m/s vs depth {depths:?}: {by_depth:?}");
    let peak = by_depth.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0;
    assert!(peak > 0 && peak < depths.len() - 1, "the contrast must peak at an intermediate (focal) depth");
    assert!(by_depth[0] < by_depth[peak] && *by_depth.last().unwrap() < by_depth[peak]);
}

#[test]
fn the_pattern_moves_with_the_waves() {
    let Some(r) = renderer() else { return };
    let a = r.caustics_map(&scene(&sets(4.0, 6.0, &["render.time_s=0"]))).unwrap().unwrap();
    let b = r.caustics_map(&scene(&sets(4.0, 6.0, &["render.time_s=0.5"]))).unwrap().unwrap();
    let c = r.caustics_map(&scene(&sets(4.0, 6.0, &["render.time_s=0"]))).unwrap().unwrap();
    let diff = a.iter().zip(&b).map(|(x, y)| (x - y).abs() as f64).sum::<f64>() / a.len() as f64;
    assert!(diff > 0.05, "the caustics did not move: mean |ΔC| = {diff}");
    assert_eq!(a, c, "the same time gives the same caustics");
}

#[test]
fn volume_caustics_under_a_calm_surface_equal_the_analytic_single_scattering() {
    let Some(r) = renderer() else { return };
    // Looking up toward the sun from 8 m under a near-flat sea: with the volume
    // caustics on, the beams are unfocused (C = 1) and the image must equal the
    // analytic single scattering (volume off) within 3%.
    let base = [
        "water.surface.wind_mps=0.05", "water.surface.choppiness=0", "terrain.kind=flat", "terrain.depth_m=30",
        "camera.position_m=[0,-8,0]", "camera.pitch_deg=20", "camera.vfov_deg=60", "render.width=32", "render.height=18",
    ];
    let with = |v: &str| {
        let mut s: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        s.push(format!("caustics.volume={v}"));
        r.render(&scene(&s)).unwrap()
    };
    let (on, off) = (with("true"), with("false"));
    let worst = on.xyz.iter().zip(&off.xyz).map(|(a, b)| ((a[1] - b[1]) / b[1]).abs() as f64).fold(0.0, f64::max);
    eprintln!("calm sea: volume caustics vs analytic single scattering, worst |ΔY|/Y = {worst:.4}");
    assert!(worst < 0.03, "{worst}");
    // Under waves the volume caustics change the picture (shafts), but not its mean brightness much.
    let wavy = |v: &str| {
        let mut s: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        s[0] = "water.surface.wind_mps=6".into();
        s[1] = "water.surface.choppiness=1".into();
        s.push(format!("caustics.volume={v}"));
        r.render(&scene(&s)).unwrap()
    };
    let (won, woff) = (wavy("true"), wavy("false"));
    let mean = |img: &undersea_render::renderer::RenderOutput| img.xyz.iter().map(|p| p[1] as f64).sum::<f64>() / img.xyz.len() as f64;
    let changed = won.xyz.iter().zip(&woff.xyz).filter(|(a, b)| ((a[1] - b[1]) / b[1]).abs() > 0.01).count();
    eprintln!("waves: {changed} of {} pixels changed by >1%, mean Y ratio {:.4}", won.xyz.len(), mean(&won) / mean(&woff));
    assert!(changed > 0, "volume caustics had no effect under waves");
    assert!((mean(&won) / mean(&woff) - 1.0).abs() < 0.05);
}

#[test]
fn prefiltered_levels_keep_the_mean() {
    let Some(r) = renderer() else { return };
    let s = scene(&sets(8.0, 7.0, &[]));
    let level0 = r.caustics_map_level(&s, 0).unwrap().unwrap();
    let (m0, c0) = stats(&level0);
    let mut last_contrast = c0;
    for level in [2u32, 4, 8] {
        let m = r.caustics_map_level(&s, level).unwrap().unwrap();
        assert_eq!(m.len(), ((256 >> level) * (256 >> level)) as usize);
        let (mean, contrast) = stats(&m);
        eprintln!("level {level}: mean {mean:.4} (level 0 {m0:.4}), contrast {contrast:.3}");
        // f16 storage rounds each level by ~2.4e-4; 8 levels stay within 5e-3.
        assert!((mean / m0 - 1.0).abs() < 5e-3, "the box filter must conserve the mean");
        assert!(contrast < last_contrast, "coarser levels are smoother");
        last_contrast = contrast;
    }
}

#[test]
fn light_shafts_run_along_the_refracted_sun() {
    let Some(r) = renderer() else { return };
    // Two neighbouring beam slices: the pattern of the deeper one is the shallower
    // one carried along the refracted sun direction (the shafts' axis).
    let s = scene(&sets(30.0, 6.0, &["sun.zenith_deg=40", "caustics.volume_slices=16", "caustics.volume_depth_m=16", "caustics.volume_map_resolution=128"]));
    let (k, n) = (5u32, 128usize);
    let a = r.caustics_volume_slice(&s, k).unwrap().unwrap();
    let b = r.caustics_volume_slice(&s, k + 1).unwrap().unwrap();
    // Slices are stored in their own map frames, each origin shifted along the
    // refracted direction, so the expected relative shift is zero: the best
    // correlation must be at (0, 0) among shifts of up to ±6 texels.
    let corr = |dx: i64, dz: i64| {
        let mut s = 0.0;
        for z in 0..n as i64 {
            for x in 0..n as i64 {
                let xa = ((x + dx).rem_euclid(n as i64)) as usize;
                let za = ((z + dz).rem_euclid(n as i64)) as usize;
                s += (a[za * n + xa] as f64 - 1.0) * (b[z as usize * n + x as usize] as f64 - 1.0);
            }
        }
        s
    };
    let mut best = (f64::MIN, 0, 0);
    for dz in -6..=6 {
        for dx in -6..=6 {
            let c = corr(dx, dz);
            if c > best.0 {
                best = (c, dx, dz);
            }
        }
    }
    eprintln!("best shift between slices {k} and {}: ({}, {}) texels", k + 1, best.1, best.2);
    assert!(best.1.abs() <= 1 && best.2.abs() <= 1, "shafts are not along the refracted sun: best shift ({}, {})", best.1, best.2);
}

#[test]
fn god_rays_fade_along_the_view_as_exp_minus_tau() {
    let Some(r) = renderer() else { return };
    // Shafts only in the top 9 m (8 slices of 1 m, fading to 1 over one more);
    // a camera below them looks straight up along one vertical line through
    // them, from 12 m and from 20 m (the centre pixel of a 9×9 image: the same
    // line from both depths; a 0.5° view, so that the pixel's footprint, over
    // which the fine pattern is averaged, is small from both). The god rays' signal there (volume caustics on −
    // off) seen from 20 m must be the one seen from 12 m times
    // e^{−(τ(20) − τ(12))}, per band. With 3 bands the XYZ pixel determines the
    // band radiances (XYZ = Wᵀ L, W invertible).
    let at = |x: f64, depth: f64, volume: bool| {
        scene(&sets(60.0, 6.0, &[
            &format!("camera.position_m=[{x},{},2]", -depth), "camera.pitch_deg=90", "camera.vfov_deg=0.5", "render.width=9", "render.height=9",
            "render.march_steps=256", "water.optics.band_count=3", "caustics.volume_slices=8", "caustics.volume_depth_m=8",
            // One 40 m cascade: shafts of metre-wide waves, wide against the pixel from both depths.
            "water.surface.cascades=1",
            &format!("caustics.volume={volume}"),
        ]))
    };
    let centre = |s: &Scene| {
        let p = r.render(s).unwrap().xyz[4 * 9 + 4];
        [p[0] as f64, p[1] as f64, p[2] as f64]
    };
    let (_, frame) = r.probe(&at(0.0, 12.0, true), &[]).unwrap();
    let w = frame.world.bands.xyz_weights();
    let wt = [[w[0][0], w[1][0], w[2][0]], [w[0][1], w[1][1], w[2][1]], [w[0][2], w[1][2], w[2][2]]];
    let inv = undersea_optics::colour::invert3(&wt);
    let signal = |x: f64, depth: f64| {
        let (on, off) = (centre(&at(x, depth, true)), centre(&at(x, depth, false)));
        (undersea_optics::colour::mul3(&inv, [on[0] - off[0], on[1] - off[1], on[2] - off[2]]), undersea_optics::colour::mul3(&inv, off))
    };
    // The line with the strongest shaft among a few (relative to the radiance there).
    let candidates: Vec<(f64, ([f64; 3], [f64; 3]))> = [0.3, 2.6, 4.2].into_iter().map(|x| (x, signal(x, 12.0))).collect();
    let (x, (near, near_l)) = candidates.into_iter().max_by(|a, b| (a.1 .0[1] / a.1 .1[1]).abs().total_cmp(&(b.1 .0[1] / b.1 .1[1]).abs())).unwrap();
    let (far, _) = signal(x, 20.0);
    for b in 0..3 {
        let t = &frame.world.tables;
        let f = frame.world.forward_share;
        let expected = (-(t.view_optical_depth(b, 20.0, f) - t.view_optical_depth(b, 12.0, f))).exp();
        let ratio = far[b] / near[b];
        eprintln!("x = {x} m, band {b} ({:.0} nm): shaft signal {:.3e} at 12 m ({:.1}% of the radiance), {:.3e} at 20 m; ratio {ratio:.4} vs e^-Δτ {expected:.4}", frame.world.bands.centre_nm(b), near[b], 100.0 * near[b] / near_l[b], far[b]);
        assert!((near[b] / near_l[b]).abs() > 1e-3, "no god rays in band {b}");
        assert!((ratio / expected - 1.0).abs() < 0.03, "band {b}: the shafts fade by {ratio}, e^-Δτ = {expected}");
    }
}
