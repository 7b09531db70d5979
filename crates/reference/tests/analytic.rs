//! The path tracer against cases with analytic answers: the white furnace
//! (energy conservation), Fresnel transmittance and the critical angle, an
//! absorbing slab over a Lambertian floor (with the floor–surface
//! interreflections as a geometric series), transmittance through the
//! stratified profile against the τ tables; determinism of the full scene.

use undersea_ocean::rng::Rng;
use undersea_optics::fresnel;
use undersea_optics::phase::ParticlePhase;
use undersea_reference::medium::{Coefficients, Medium};
use undersea_reference::surface::Surface;
use undersea_reference::tracer::World;

fn world(c: Coefficients, floor_depth_m: f64, albedo: f64, sky: f64) -> World<'static> {
    let terrain = undersea_scene::scene::Terrain { kind: undersea_scene::scene::TerrainKind::Flat, depth_m: floor_depth_m, ..Default::default() };
    World {
        surface: Surface::Flat,
        ior: 1.34,
        floor: undersea_world::Floor::new(&terrain).unwrap(),
        objects: Default::default(),
        object_albedo: Vec::new(),
        object_cube: None,
        albedo: vec![albedo],
        media: vec![Medium::Uniform { c, particle: ParticlePhase::HenyeyGreenstein { g: 0.9 } }],
        sky: Box::new(move |_, _| sky),
        sun_dir: [0.0, 1.0, 0.0],
        sun_cos_radius: 1.0,
        sun_radiance: vec![0.0],
        sun_nee: false,
        max_events: undersea_reference::tracer::MAX_BOUNCES,
        aureole_share: undersea_reference::tracer::AUREOLE_SHARE,
        lights: Vec::new(),
        light_traced_sun: undersea_reference::tracer::LightTracedSun::Off,
    }
}

/// Mean and standard error of `n` radiance samples.
fn estimate(w: &World, o: [f64; 3], d: [f64; 3], n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed);
    let v: Vec<f64> = (0..n).map(|_| w.radiance(0, o, d, &mut rng)).collect();
    let m = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    (m, (var / n as f64).sqrt())
}

fn dir(theta_deg: f64, up: bool) -> [f64; 3] {
    let t = theta_deg.to_radians();
    [t.sin(), if up { t.cos() } else { -t.cos() }, 0.0]
}

#[test]
fn white_furnace_conserves_energy() {
    // No absorption, a white floor, a uniform sky: in equilibrium the radiance
    // is the sky's in air and n² times it in water, in every direction.
    let w = world(Coefficients { sigma_s_per_m: 0.3, sigma_t_per_m: 0.3, water_fraction: 0.3 }, 4.0, 1.0, 1.0);
    let n2 = 1.34f64 * 1.34;
    for (o, d, expected, label) in [
        ([0.0, 2.0, 0.0], dir(30.0, false), 1.0, "above, looking down 30°"),
        ([0.0, 2.0, 0.0], dir(80.0, false), 1.0, "above, grazing"),
        ([0.0, -2.0, 0.0], dir(0.0, false), n2, "under, down"),
        ([0.0, -2.0, 0.0], dir(20.0, true), n2, "under, up inside the window"),
        ([0.0, -2.0, 0.0], dir(70.0, true), n2, "under, up outside the window"),
    ] {
        let (m, se) = estimate(&w, o, d, 20_000, 11);
        eprintln!("{label}: {m:.4} ± {se:.4} (expected {expected:.4})");
        assert!((m - expected).abs() < 4.0 * se + 0.01 * expected, "{label}: {m} ± {se} vs {expected}");
    }
}

#[test]
fn fresnel_transmittance_and_the_critical_angle() {
    // Clear water, black floor, uniform sky 1: looking up from 1 m the radiance
    // is (1 − R(θ)) n² inside Snell's window and 0 beyond the critical angle.
    let w = world(Coefficients { sigma_s_per_m: 0.0, sigma_t_per_m: 0.0, water_fraction: 1.0 }, 10.0, 0.0, 1.0);
    let n = 1.34f64;
    let critical = (1.0 / n).asin().to_degrees();
    for theta in [0.0, 30.0, 45.0, critical - 0.3, critical + 0.3, 60.0] {
        let expected = (1.0 - fresnel::reflectance(theta.to_radians().cos(), n, 1.0)) * n * n;
        let (m, se) = estimate(&w, [0.0, -1.0, 0.0], dir(theta, true), 8_000, 5);
        eprintln!("θ = {theta:.2}°: {m:.4} ± {se:.4} vs (1 − R) n² = {expected:.4}");
        assert!((m - expected).abs() < 4.0 * se + 1e-9, "θ = {theta}: {m} vs {expected}");
    }
}

#[test]
fn absorbing_slab_over_a_lambertian_floor() {
    // σ_s = 0, σ_a = 0.1/m, floor ρ = 0.6 at 5 m, uniform sky 1; the camera at 1 m looks down.
    let (sigma, depth, rho, n) = (0.1f64, 5.0f64, 0.6f64, 1.34f64);
    let w = world(Coefficients { sigma_s_per_m: 0.0, sigma_t_per_m: sigma, water_fraction: 1.0 }, depth, rho, 1.0);
    // Quadrature over the water-side polar angle θ.
    let quad = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
        let k = 20_000;
        (0..k).map(|i| a + (i as f64 + 0.5) * (b - a) / k as f64).map(f).sum::<f64>() * (b - a) / k as f64
    };
    let critical = (1.0 / n).asin();
    let r_w = |t: f64| fresnel::reflectance(t.cos(), n, 1.0);
    let e0 = quad(&|t| 2.0 * std::f64::consts::PI * (1.0 - r_w(t)) * n * n * (-sigma * depth / t.cos()).exp() * t.cos() * t.sin(), 0.0, critical);
    let back = quad(&|t| r_w(t) * (-2.0 * sigma * depth / t.cos()).exp() * 2.0 * t.cos() * t.sin(), 0.0, std::f64::consts::FRAC_PI_2);
    let e = e0 / (1.0 - rho * back);
    let expected = rho / std::f64::consts::PI * e * (-sigma * (depth - 1.0)).exp();
    let (m, se) = estimate(&w, [0.0, -1.0, 0.0], dir(0.0, false), 40_000, 9);
    eprintln!("floor radiance seen from 1 m: {m:.5} ± {se:.5}, analytic {expected:.5} (direct {:.5}, interreflection ×{:.4})", rho / std::f64::consts::PI * e0 * (-sigma * 4.0f64).exp(), 1.0 / (1.0 - rho * back));
    assert!((m - expected).abs() < 4.0 * se + 1e-3 * expected, "{m} vs {expected}");
}

#[test]
fn single_scattering_of_the_sky_is_one_event_and_equals_the_quadrature() {
    // `max_events = 1` means every path with at most one scattering event, the
    // sky reached after it included (before, the path stopped at its event and
    // single scattering held the sun's NEE alone: the real-time/reference split
    // read 1.36 for single scattering in clear water). Rays from depth z₀ in
    // homogeneous water under a uniform sky 1 (black floor far below): the
    // refracted sky n² T(θ_a) e^{−σ_t z/μ} scattered once into the ray,
    // L = ∫ σ_s e^{−σ_t t} S(z(t)) dt with S(z) = ∫∫ p(cos Θ) n² T e^{−σ_t z/μ} dμ dφ
    // over Snell's cone: a level ray (S constant: σ_s/σ_t S) and one looking 30°
    // down (the phase function's argument is not symmetric there).
    let (sigma_s, sigma_t, z0, n) = (0.2f64, 0.3f64, 3.0f64, 1.34f64);
    let mut w = world(Coefficients { sigma_s_per_m: sigma_s, sigma_t_per_m: sigma_t, water_fraction: 0.3 }, 1000.0, 0.0, 1.0);
    let phase = w.media[0].phase(z0);
    let mu_c = (1.0 - 1.0 / (n * n)).sqrt();
    let (nm, nphi) = (400, 240);
    let source = |d: [f64; 3], z: f64| {
        let mut s = 0.0;
        for i in 0..nm {
            let mu = mu_c + (i as f64 + 0.5) * (1.0 - mu_c) / nm as f64;
            let sin_w = (1.0 - mu * mu).sqrt();
            let cos_a = (1.0 - (n * sin_w).powi(2)).max(0.0).sqrt();
            let l_in = n * n * (1.0 - fresnel::reflectance(cos_a, 1.0, n)) * (-sigma_t * z / mu).exp();
            for j in 0..nphi {
                let phi = (j as f64 + 0.5) * std::f64::consts::TAU / nphi as f64;
                // The light travels along ω′ = (sin_w cos φ, −μ, sin_w sin φ); the ray's radiance comes from −d.
                let cos_theta = -(d[0] * sin_w * phi.cos() - d[1] * mu + d[2] * sin_w * phi.sin());
                s += phase.eval(cos_theta) * l_in;
            }
        }
        s * (1.0 - mu_c) / nm as f64 * std::f64::consts::TAU / nphi as f64
    };
    let down = 30f64.to_radians();
    for (d, label, samples, seed) in [([1.0, 0.0, 0.0], "level", 4_000_000, 29), ([down.cos(), -down.sin(), 0.0], "30° down", 4_000_000, 31)] {
        // t by the transmittance: u = 1 − e^{−σ_t t}, ∫ σ_s e^{−σ_t t} S dt = σ_s/σ_t ∫₀¹ S du.
        let nu = if d[1] == 0.0 { 1 } else { 160 };
        let expected = sigma_s / sigma_t * (0..nu).map(|k| source(d, z0 - d[1] * (-(1.0 - (k as f64 + 0.5) / nu as f64).ln() / sigma_t))).sum::<f64>() / nu as f64;
        w.max_events = 1;
        let (m, se) = estimate(&w, [0.0, -z0, 0.0], d, samples, seed);
        eprintln!("single-scattered sky into a ray {label} from {z0} m: {m:.5} ± {se:.5}, quadrature {expected:.5}");
        assert!(expected > 0.0 && (m - expected).abs() < 4.0 * se + 0.01 * expected, "{label}: {m} ± {se} vs {expected}");
        // And no more than one event: the full path tracer's answer is larger.
        w.max_events = undersea_reference::tracer::MAX_BOUNCES;
        let (full, se_full) = estimate(&w, [0.0, -z0, 0.0], d, 100_000, seed + 1);
        assert!(full > m + 4.0 * (se + se_full), "{label}: all orders {full} vs one event {m}");
    }
}

#[test]
fn transmittance_through_the_stratified_profile_equals_the_tau_tables() {
    use undersea_optics::settings::WaterOpticsSettings;
    let s = WaterOpticsSettings { preset: Some("deep-chlorophyll-maximum".into()), ..Default::default() };
    let water = s.water().unwrap();
    let bands = s.bands().unwrap();
    let cfg = undersea_optics::gpu_tables::TableConfig { max_depth_m: 60.0, ..Default::default() };
    let tables = undersea_optics::gpu_tables::OpticsTables::build(&water, &bands, ParticlePhase::Petzold, &cfg).unwrap();
    for band in [0usize, 7, 15] {
        let m = Medium::from_tables(&tables, band, ParticlePhase::Petzold, None);
        let mut rng = Rng::new(band as u64);
        let n = 20_000;
        let (o, d, len) = ([0.0, -2.0, 0.0], [0.0, -1.0, 0.0], 12.0);
        let ratio: f64 = (0..n).map(|_| m.transmittance(o, d, len, &mut rng)).sum::<f64>() / n as f64;
        let escaped = (0..n).filter(|_| matches!(m.fly(o, d, len, &mut rng), undersea_reference::medium::Flight::Through)).count() as f64 / n as f64;
        let expected = (-(tables.optical_depth(band, 14.0) - tables.optical_depth(band, 2.0))).exp();
        let se = (expected * (1.0 - expected) / n as f64).sqrt();
        eprintln!("band {band}: 2 → 14 m, ratio tracking {ratio:.5}, delta-tracking escape {escaped:.5}, tables {expected:.5}");
        assert!((ratio - expected).abs() < 4.0 * se + 2e-3 * expected, "ratio tracking {ratio} vs {expected}");
        assert!((escaped - expected).abs() < 4.0 * se + 2e-3 * expected, "delta tracking {escaped} vs {expected}");
    }
}

#[test]
fn the_scene_renders_deterministically_with_a_seed() {
    let scene = undersea_scene::load_scene(None, &["terrain.kind=flat".into(), "render.width=6".into(), "render.height=4".into(), "water.surface.resolution=32".into(), "water.surface.cascades=1".into()]).unwrap();
    let a = undersea_reference::Reference::render(&scene, 16, 1, &|_| {}).unwrap();
    let b = undersea_reference::Reference::render(&scene, 16, 1, &|_| {}).unwrap();
    let c = undersea_reference::Reference::render(&scene, 16, 2, &|_| {}).unwrap();
    assert_eq!(a.xyz, b.xyz, "same seed, same image");
    assert_ne!(a.xyz, c.xyz, "another seed, other samples");
    assert!(a.xyz.iter().all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
    // The SDF reef renders too (the shader's floor function on the CPU, tested against the GPU's hits).
    let sdf = undersea_scene::load_scene(None, &["terrain.kind=sdf".into(), "water.surface.wind_mps=0".into(), "render.width=6".into(), "render.height=4".into()]).unwrap();
    let img = undersea_reference::Reference::render(&sdf, 8, 1, &|_| {}).unwrap();
    assert!(img.xyz.iter().all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
}

/// A world lit by a sun disk of half-angle `radius_deg` at zenith `zenith_deg`, black sky.
fn sunlit(c: Coefficients, floor_depth_m: f64, albedo: f64, zenith_deg: f64, radius_deg: f64, nee: bool) -> World<'static> {
    let mut w = world(c, floor_depth_m, albedo, 0.0);
    let z = zenith_deg.to_radians();
    w.sun_dir = [z.sin(), z.cos(), 0.0];
    w.sun_cos_radius = radius_deg.to_radians().cos();
    w.sun_radiance = vec![1.0 / (std::f64::consts::TAU * (1.0 - w.sun_cos_radius))];
    w.sun_nee = nee;
    w
}

#[test]
fn sun_nee_with_mis_equals_paths_alone() {
    // Both estimators are unbiased: NEE of the refracted disk weighted by MIS
    // against phase / cosine sampling must give what paths that happen to hit
    // the disk give (a 6° disk so that they do often enough), in the water and
    // off the floor, for Henyey–Greenstein g = 0.9 (a strong forward peak).
    // The same at most 1 and 2 events per path: after its last allowed event a
    // path still meets the disk (MIS against that event's NEE), and at 2 the
    // aureole connections of the first vertex pair with the second's NEE.
    let c = Coefficients { sigma_s_per_m: 0.25, sigma_t_per_m: 0.35, water_fraction: 0.2 };
    for events in [undersea_reference::tracer::MAX_BOUNCES, 1, 2] {
        for (o, d, label) in [
            ([0.0, -3.0, 0.0], dir(60.0, false), "scattered light, looking down 60°"),
            ([0.0, -3.0, 0.0], dir(35.0, true), "toward the sun's side, up 35°"),
            ([0.0, -1.0, 0.0], dir(0.0, false), "the floor 2 m below"),
        ] {
            let (mut nee, mut paths) = (sunlit(c, 3.0, 0.5, 30.0, 6.0, true), sunlit(c, 3.0, 0.5, 30.0, 6.0, false));
            nee.max_events = events;
            paths.max_events = events;
            let (a, sa) = estimate(&nee, o, d, 200_000, 5);
            let (b, sb) = estimate(&paths, o, d, 1_000_000, 6);
            let se = (sa * sa + sb * sb).sqrt();
            eprintln!("{label}, at most {events} events: NEE+MIS {a:.5} ± {sa:.5}, paths {b:.5} ± {sb:.5}");
            assert!(b > 0.0 && (a - b).abs() < 4.0 * se, "{label}, {events} events: {a} vs {b} (σ {se})");
            assert!(sa < sb, "{label}: NEE must reduce the variance ({sa} vs {sb})");
        }
    }
}

#[test]
fn sunlit_floor_under_a_flat_surface_is_analytic() {
    // No water in the way (σ = 0), white floor at 5 m, sun at 40°, black sky: the
    // floor's radiance is ρ/π · E_d with E_d = (1 − R(40°)) E cos 40°, plus its
    // interreflection with the underside of the surface. Seen from 1 m straight
    // down, the camera radiance (in water) is that times... nothing: radiance
    // is measured in water. Interreflection: the floor's up-going light
    // returns with the surface's hemispherical reflectance r_w (internal, with
    // TIR), a geometric series 1 / (1 − ρ r_w).
    let c = Coefficients { sigma_s_per_m: 0.0, sigma_t_per_m: 0.0, water_fraction: 1.0 };
    let rho = 0.5;
    let w = sunlit(c, 5.0, rho, 40.0, 0.2666, true);
    let z = 40f64.to_radians();
    let e_d = (1.0 - fresnel::reflectance(z.cos(), 1.0, 1.34)) * z.cos();
    // Hemispherical reflectance of the underside for cosine-distributed light.
    let steps = 20_000;
    let r_w: f64 = (0..steps)
        .map(|i| {
            let mu = (i as f64 + 0.5) / steps as f64;
            fresnel::reflectance(mu, 1.34, 1.0) * 2.0 * mu / steps as f64
        })
        .sum();
    let expected = rho / std::f64::consts::PI * e_d / (1.0 - rho * r_w);
    let (m, se) = estimate(&w, [0.0, -1.0, 0.0], dir(0.0, false), 20_000, 3);
    eprintln!("floor radiance {m:.5} ± {se:.5}, expected {expected:.5} (r_w {r_w:.4})");
    assert!((m - expected).abs() < 4.0 * se + 2e-3 * expected, "{m} ± {se} vs {expected}");
}

#[test]
fn a_closed_white_box_of_water_returns_all_the_light_it_receives() {
    // No absorption, a white floor (the slab is closed sideways by symmetry),
    // a black sky, a 6° sun at 30°: every watt that enters through or reflects
    // off the surface must leave it upward. The up-going irradiance just above
    // the surface, E_up = π · mean L over cosine-distributed downward
    // directions, equals the incoming E_in = ∫_disk L cos θ dω
    // = cos 30° · (1 + cos 6°)/2 (the disk's mean direction), per band.
    let c = Coefficients { sigma_s_per_m: 0.3, sigma_t_per_m: 0.3, water_fraction: 0.3 };
    let w = sunlit(c, 4.0, 1.0, 30.0, 6.0, true);
    let e_in = 30f64.to_radians().cos() * (1.0 + 6f64.to_radians().cos()) / 2.0;
    let mut rng = Rng::new(17);
    let n = 200_000;
    let v: Vec<f64> = (0..n)
        .map(|_| {
            let (u1, u2) = (undersea_reference::medium::uniform(&mut rng), undersea_reference::medium::uniform(&mut rng));
            let (r, phi) = (u1.sqrt(), std::f64::consts::TAU * u2);
            let d = [r * phi.cos(), -(1.0 - u1).sqrt(), r * phi.sin()];
            std::f64::consts::PI * w.radiance(0, [0.0, 0.5, 0.0], d, &mut rng)
        })
        .collect();
    let m = v.iter().sum::<f64>() / n as f64;
    let se = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64 / n as f64).sqrt();
    eprintln!("E_up {m:.4} ± {se:.4}, E_in {e_in:.4}");
    assert!((m - e_in).abs() < 4.0 * se, "E_up {m} ± {se} vs E_in {e_in}");
    assert!(se < 0.02 * e_in, "too noisy to tell: {se}");
}
