//! The reference's treatment of the particle forward peak, measured (docs/reference.md):
//!
//! `cargo run --release -p undersea-reference --example forward_peak -- [--spp N] [--seeds K] [--aureole A] [--bands B] [--cases LIST] [CUT_DEG …]`
//! `… --example forward_peak -- --band B --samples N [--sun-deg D] [--cases LIST] [CUT_DEG …]`
//!
//! Renders 48×27 images of the water looking 45° down from 5 m over a flat
//! floor at 12 m, uniform sky, sun at 35°, flat sea, with Henyey–Greenstein
//! (g = 0.924) or Petzold particles in turbid (chl 2 mg/m³) or clear (0.05)
//! water (`--cases turbid-hg,turbid-petzold,clear-hg,clear-petzold`, the
//! default all four), for each forward cut angle (degrees; 0 = the whole phase
//! function; `default` = what `Reference::world` does: 3° for Petzold, none for
//! Henyey–Greenstein), `K` seeds each; prints the mean Y of the top half of the
//! image (the water above the floor) and of the whole image with the standard
//! error over the seeds, the per-pixel noise (RMS of two seeds' difference / √2,
//! relative to the mean), the time per path, and the spread of one image's
//! top-half mean (1σ) with the median of the images against their mean (a
//! heavy-tailed estimator's median lies below its mean). `--aureole A` sets the aureole
//! connection probability (`World::aureole_share`; 0 = off), `--bands B` the
//! spectral bands (`water.optics.band_count`, 16 by default).
//!
//! The second form samples band `B` alone over the top half, `N` paths, and
//! prints their mean ± standard error, σ per sample, the largest sample over the
//! mean and the time per path (`--sun-deg D`: a sun disk of radius D with the
//! same irradiance): a heavy tail shows as a mean that still grows with `N`.

use undersea_reference::tracer::{render_world, Reference};
use undersea_world::World;
use undersea_scene::load_scene;

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut spp, mut seeds, mut aureole, mut cases, mut cuts, mut bands) = (1024u32, 4u64, None::<f64>, "turbid-hg,turbid-petzold,clear-hg,clear-petzold".to_string(), Vec::new(), 16u32);
    let (mut one_band, mut samples, mut sun_deg) = (None::<usize>, 1_000_000usize, None::<f64>);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--spp" => spp = value().parse().expect("--spp N"),
            "--seeds" => seeds = value().parse().expect("--seeds K"),
            "--aureole" => aureole = Some(value().parse().expect("--aureole A")),
            "--cases" => cases = value(),
            "--bands" => bands = value().parse().expect("--bands N"),
            "--band" => one_band = Some(value().parse().expect("--band B")),
            "--samples" => samples = value().parse().expect("--samples N"),
            "--sun-deg" => sun_deg = Some(value().parse().expect("--sun-deg D")),
            "default" => cuts.push(None),
            c => cuts.push(Some(c.parse::<f64>().expect("a cut angle in degrees"))),
        }
    }
    if cuts.is_empty() {
        cuts = vec![Some(3.0), Some(1.0), Some(0.3), Some(0.0)];
    }
    let seeds = seeds.max(2);
    let (w, h) = (48usize, 27usize);
    if one_band.is_none() {
        println!("{w}x{h}, {bands} bands, {spp} spp, {seeds} seeds, aureole share {}; mean Y ± standard error over the seeds", aureole.map_or("default".into(), |a| a.to_string()));
        println!("{:<16} {:>7} {:>20} {:>20} {:>10} {:>9}   one image's top half", "case", "cut", "top half", "whole", "px noise", "µs/path");
    }
    for case in cases.split(',') {
        let (chl, phase) = match case {
            "turbid-hg" => (2.0, "henyey-greenstein"),
            "turbid-petzold" => (2.0, "petzold"),
            "clear-hg" => (0.05, "henyey-greenstein"),
            "clear-petzold" => (0.05, "petzold"),
            other => panic!("unknown case {other}"),
        };
        let sets: Vec<String> = [
            "water.surface.wind_mps=0".to_string(),
            "terrain.kind=flat".into(),
            "terrain.depth_m=12".into(),
            "camera.position_m=[0,-5,0]".into(),
            "camera.pitch_deg=-45".into(),
            "sky.model=uniform".into(),
            format!("water.optics.particle_phase={phase}"),
            "water.optics.particle_g=0.924".into(),
            "caustics.surface=false".into(),
            "caustics.volume=false".into(),
            format!("render.width={w}"),
            format!("render.height={h}"),
            format!("water.optics.band_count={bands}"),
        ]
        .to_vec();
        let mut scene = load_scene(None, &sets).unwrap();
        scene.water.optics.preset = None;
        scene.water.optics.chl_mg_m3 = Some(chl);
        let scene_world = World::new(&scene).unwrap();
        for &cut in &cuts {
            let mut world = Reference::world_with_cut(&scene, &scene_world, cut).unwrap();
            if let Some(a) = aureole {
                world.aureole_share = a;
            }
            if let Some(deg) = sun_deg {
                let omega = |c: f64| std::f64::consts::TAU * (1.0 - c);
                let c = deg.to_radians().cos();
                let k = omega(world.sun_cos_radius) / omega(c);
                world.sun_radiance.iter_mut().for_each(|r| *r *= k);
                world.sun_cos_radius = c;
            }
            if let Some(band) = one_band {
                one_band_tail(&world, &scene, band, samples, (w, h), &format!("{case} cut {}", cut.map_or("default".to_string(), |c| format!("{c}°"))));
                continue;
            }
            let (mut top, mut whole, mut images) = (Vec::new(), Vec::new(), Vec::new());
            let t0 = std::time::Instant::now();
            for seed in 1..=seeds {
                let img = render_world(&world, &scene, &scene_world.bands, spp, seed * 7919, &|_| {});
                let y: Vec<f64> = img.xyz.iter().map(|p| p[1] as f64).collect();
                top.push(y[..(h / 2) * w].iter().sum::<f64>() / ((h / 2) * w) as f64);
                whole.push(y.iter().sum::<f64>() / y.len() as f64);
                if images.len() < 2 {
                    images.push(y);
                }
            }
            let us = t0.elapsed().as_secs_f64() * 1e6 / (seeds as f64 * spp as f64 * (w * h) as f64);
            let stat = |v: &[f64]| {
                let m = v.iter().sum::<f64>() / v.len() as f64;
                let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0);
                (m, (var / v.len() as f64).sqrt())
            };
            let ((mt, st), (mw, sw)) = (stat(&top), stat(&whole));
            // One image's top-half mean: its spread and the median against the mean (skew).
            let mut sorted = top.clone();
            sorted.sort_by(f64::total_cmp);
            let median = 0.5 * (sorted[(sorted.len() - 1) / 2] + sorted[sorted.len() / 2]);
            let one = format!("±{:.1}%, median {:+.1}%", 100.0 * st * (top.len() as f64).sqrt() / mt, 100.0 * (median / mt - 1.0));
            let noise = (images[0].iter().zip(&images[1]).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / (2.0 * (w * h) as f64)).sqrt() / mw;
            let cut_s = cut.map_or("default".to_string(), |c| format!("{c}°"));
            println!("{case:<16} {cut_s:>7} {:>20} {:>20} {:>9.1}% {us:>9.2}   {one}", format!("{mt:.4} ± {st:.4}"), format!("{mw:.4} ± {sw:.4}"), 100.0 * noise);
        }
    }
}

/// `n` paths of band `band` through random points of the top half's pixels: mean, error, tail.
fn one_band_tail(world: &undersea_reference::tracer::World, scene: &undersea_scene::Scene, band: usize, n: usize, (w, h): (usize, usize), label: &str) {
    use rayon::prelude::*;
    use undersea_ocean::rng::Rng;
    use undersea_reference::medium::uniform;
    let chunks = 64;
    let t0 = std::time::Instant::now();
    let v: Vec<f64> = (0..chunks)
        .into_par_iter()
        .flat_map_iter(|c| {
            let mut rng = Rng::new(777 + c as u64 * 1_000_003);
            (0..n / chunks)
                .map(move |_| {
                    let (x, y) = ((uniform(&mut rng) * w as f64) as u32, (uniform(&mut rng) * (h / 2) as f64) as u32);
                    let (o, d) = undersea_reference::tracer::camera_ray(scene, x, y, uniform(&mut rng), uniform(&mut rng));
                    world.radiance(band, o, d, &mut rng)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let us = t0.elapsed().as_secs_f64() * 1e6 / v.len() as f64;
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
    let max = v.iter().copied().fold(0.0, f64::max);
    println!("{label}, band {band}, {} paths: mean {mean:.5} ± {:.5}, σ/sample {:.1}, max {:.0}× the mean, {us:.2} µs/path", v.len(), (var / v.len() as f64).sqrt(), var.sqrt() / mean, max / mean);
}
