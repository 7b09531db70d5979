//! The light tracer (the sun under waves) against what is known exactly.

use undersea_reference::{LightTracedSun, Options, Reference, SunMethod};
use undersea_scene::{load_scene, Scene};

fn mean_y(xyz: &[[f32; 3]], rows: std::ops::Range<usize>, w: usize) -> f64 {
    let n = rows.len() * w;
    rows.flat_map(|r| (0..w).map(move |x| r * w + x)).map(|i| xyz[i][1] as f64).sum::<f64>() / n as f64
}

/// Rows 0–2, 3–5 and 6–8 of a 16×9 image, each averaged.
fn thirds(xyz: &[[f32; 3]]) -> [f64; 3] {
    [mean_y(xyz, 0..3, 16), mean_y(xyz, 3..6, 16), mean_y(xyz, 6..9, 16)]
}

/// A flat sea with no sky (the sun is all the light), Henyey–Greenstein
/// particles with g = 0.7: the same estimators as with Petzold, whose forward
/// peak toward the camera (p(3°) ≈ 10² sr⁻¹) needs many more photons.
fn scene(pitch_deg: f64, floor_m: f64, chl: f64, sun_deg: f64) -> Scene {
    let sets = [
        "terrain.kind=flat".to_string(),
        "camera.position_m=[0,-5,0]".into(),
        "camera.yaw_deg=90".into(),
        "sky.model=uniform".into(),
        "sky.radiance=0".into(),
        "sun.irradiance=1".into(),
        "water.optics.band_count=4".into(),
        "render.width=16".into(),
        "render.height=9".into(),
        "water.surface.wind_mps=0".into(),
        format!("terrain.depth_m={floor_m}"),
        format!("camera.pitch_deg={pitch_deg}"),
        format!("sun.zenith_deg={sun_deg}"),
    ];
    let mut s = load_scene(None, &sets).unwrap();
    s.water.optics.preset = None;
    s.water.optics.chl_mg_m3 = Some(chl);
    s.water.optics.particle_phase = undersea_optics::phase::ParticlePhaseKind::HenyeyGreenstein;
    s.water.optics.particle_g = 0.7;
    s
}

/// Under a flat sea the light-traced direct beam plus the path tracer's
/// remaining sun equals the exact next-event estimate, for the whole image and
/// each third of its rows: looking down at a floor and level into open water.
#[test]
fn under_a_flat_sea_the_light_traced_direct_beam_equals_the_sun_nee() {
    let mut failures = Vec::new();
    for (pitch, floor_m, chl, sun) in [(-45.0, 12.0, 0.5, 30.0), (0.0, 60.0, 2.0, 50.0)] {
        let s = scene(pitch, floor_m, chl, sun);
        let nee = Reference::render_options(&s, &Options { spp: 4096, seed: 22, ..Options::default() }, &|_| {}, &|_| {}).unwrap();
        assert_eq!(nee.sun, SunMethod::FlatNee);
        let lt = Reference::render_options(&s, &Options { spp: 4096, seed: 22, photons: Some(20_000_000), light_trace_flat: true, ..Options::default() }, &|_| {}, &|_| {}).unwrap();
        assert_eq!(lt.sun, SunMethod::LightTraced { photons: 20_000_000, orders: LightTracedSun::FirstEvent });
        let whole = mean_y(&lt.xyz, 0..9, 16) / mean_y(&nee.xyz, 0..9, 16);
        let (a, b) = (thirds(&lt.xyz), thirds(&nee.xyz));
        let ratios: Vec<f64> = (0..3).map(|k| a[k] / b[k]).collect();
        eprintln!("pitch {pitch}: light-traced / NEE {whole:.4}, thirds {ratios:.4?}");
        failures.extend(((whole - 1.0).abs() >= 0.02).then(|| format!("pitch {pitch}: whole {whole}")));
        failures.extend(ratios.iter().any(|t| (t - 1.0).abs() >= 0.05).then(|| format!("pitch {pitch}: thirds {ratios:?}")));
    }
    assert!(failures.is_empty(), "{failures:?}");
}


/// Single scattering of the sun's beam under a flat sea, level view into
/// turbid open water: the light tracer (one event, so the direct beam alone)
/// and the path tracer's NEE against a quadrature of
/// L = ∫ E_b T_sun(x) σ_s(x) p(θ) T_cam(x) ds along each pixel's rays, with
/// E_b = T_F L_☉ Ω_☉ cos θ_a / cos θ_w the refracted beam's irradiance.
#[test]
fn single_scattering_equals_the_quadrature() {
    let s = scene(0.0, 60.0, 2.0, 50.0);
    let sw = undersea_world::World::new(&s).unwrap();
    let world = Reference::world(&s, &sw).unwrap();
    let weights = sw.bands.xyz_weights();
    let a = world.sun_dir;
    let sin_w = (1.0 - a[1] * a[1]).sqrt() / world.ior;
    let cos_w = (1.0 - sin_w * sin_w).sqrt();
    let h = (a[0] * a[0] + a[2] * a[2]).sqrt();
    let beam = [-a[0] / h * sin_w, -cos_w, -a[2] / h * sin_w];
    let t_fresnel = 1.0 - undersea_optics::fresnel::reflectance(a[1], 1.0, world.ior);
    let omega = std::f64::consts::TAU * (1.0 - world.sun_cos_radius);
    let mut rng = undersea_ocean::rng::Rng::new(5);
    let mut quad = vec![[0.0f32; 3]; 16 * 9];
    for (i, px) in quad.iter_mut().enumerate() {
        let n = 6;
        for j in 0..n * n {
            let (jx, jy) = ((j % n) as f64 / n as f64 + 0.5 / n as f64, (j / n) as f64 / n as f64 + 0.5 / n as f64);
            let (o, v) = undersea_reference::tracer::camera_ray(&s, (i % 16) as u32, (i / 16) as u32, jx, jy);
            for (band, m) in world.media.iter().enumerate() {
                let e_b = t_fresnel * world.sun_radiance[band] * omega * a[1] / cos_w;
                let ds = 30.0 / m.at(5.0).sigma_t_per_m / 1000.0;
                let mut l = 0.0;
                for k in 0..1000 {
                    let sv = (k as f64 + 0.5) * ds;
                    let p: [f64; 3] = std::array::from_fn(|c| o[c] + v[c] * sv);
                    if p[1] > 0.0 {
                        break;
                    }
                    let t_sun = m.transmittance(p, [-beam[0], -beam[1], -beam[2]], -p[1] / cos_w, &mut rng);
                    let phase = m.phase(-p[1]).eval(-(beam[0] * v[0] + beam[1] * v[1] + beam[2] * v[2]));
                    l += e_b * t_sun * m.at(-p[1]).sigma_s_per_m * phase * m.transmittance(o, v, sv, &mut rng) * ds;
                }
                for c in 0..3 {
                    px[c] += (l * weights[band][c] / (n * n) as f64) as f32;
                }
            }
        }
    }
    let q = thirds(&quad);
    let nee = Reference::render_options(&s, &Options { spp: 256, seed: 3, max_events: 1, ..Options::default() }, &|_| {}, &|_| {}).unwrap();
    let lt = Reference::render_options(&s, &Options { spp: 16, seed: 3, max_events: 1, photons: Some(8_000_000), light_trace_flat: true, ..Options::default() }, &|_| {}, &|_| {}).unwrap();
    for (name, img) in [("NEE", &nee), ("light tracer", &lt)] {
        let t = thirds(&img.xyz);
        let r: Vec<f64> = (0..3).map(|k| t[k] / q[k]).collect();
        eprintln!("{name} / quadrature, thirds: {r:.4?}");
        assert!(r.iter().all(|r| (r - 1.0).abs() < 0.03), "{name}: {r:?}");
    }
}
