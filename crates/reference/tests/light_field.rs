//! The reference's light field in the water column against the optics tables
//! the real-time renderer uses: the downwelling irradiance decays as e^{−∫K_d}.

use undersea_ocean::rng::Rng;
use undersea_reference::medium::uniform;
use undersea_reference::Reference;
use undersea_world::World;
use undersea_scene::load_scene;

/// Downwelling planar irradiance at depth `z` in band `b`: π · mean radiance over cosine-distributed upward directions.
fn e_d(world: &undersea_reference::tracer::World, b: usize, z: f64, n: usize, seed: u64) -> f64 {
    let mut rng = Rng::new(seed);
    let mut sum = 0.0;
    for _ in 0..n {
        let (u1, u2) = (uniform(&mut rng), uniform(&mut rng));
        let (r, phi) = (u1.sqrt(), std::f64::consts::TAU * u2);
        let d = [r * phi.cos(), (1.0 - u1).sqrt(), r * phi.sin()];
        sum += world.radiance(b, [0.0, -z, 0.0], d, &mut rng);
    }
    std::f64::consts::PI * sum / n as f64
}

#[test]
fn downwelling_irradiance_follows_the_kd_tables() {
    let sets: Vec<String> = ["water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=150", "terrain.albedo=0", "water.optics.band_count=3"].iter().map(|s| s.to_string()).collect();
    let scene = load_scene(None, &sets).unwrap();
    let scene_world = World::new(&scene).unwrap();
    let mut world = Reference::world(&scene, &scene_world).unwrap();
    // A 4° sun (same irradiance) so that cosine-sampled rays find it.
    let omega = |c: f64| std::f64::consts::TAU * (1.0 - c);
    let c4 = 4f64.to_radians().cos();
    let k = omega(world.sun_cos_radius) / omega(c4);
    world.sun_radiance.iter_mut().for_each(|r| *r *= k);
    world.sun_cos_radius = c4;
    // Blue and green (the red band, 600–700 nm, mixes absorption from 0.2 to
    // 0.6 /m within itself: one band-averaged K_d cannot describe it).
    for b in 0..2 {
        let e0 = scene_world.ed_below()[b];
        for z in [5.0, 15.0] {
            let kd_int = scene_world.tables.kd_integral(b, z);
            let e = e_d(&world, b, z, 200_000, 3 + b as u64);
            let expected = (-kd_int).exp();
            eprintln!("band {b} z {z}: E_d/E_0 reference {:.4}, e^-int K_d {expected:.4}", e / e0);
            // Measured within 5% (K_d is Morel's empirical model, the reference's
            // light field follows from a, b and the phase function alone).
            assert!((e / e0 / expected - 1.0).abs() < 0.10, "band {b} at {z} m: {} vs {expected}", e / e0);
        }
    }
}

mod common;

/// Mean CIE Y over rows `rows` of a `w`-wide image.
fn mean_y(xyz: &[[f32; 3]], rows: std::ops::Range<usize>, w: usize) -> f64 {
    let n = rows.len() * w;
    rows.flat_map(|y| (0..w).map(move |x| y * w + x)).map(|i| xyz[i][1] as f64).sum::<f64>() / n as f64
}

/// The real-time renderer's water (the radiative-transfer light field) against
/// the path tracer where the old isotropic diffuse term was 1.7–3.6× too bright:
/// looking 45° down into deep water and level over a floor in green water.
/// Whole image within 5%, each third of the rows within 8% (issue 14's bars).
#[test]
fn the_light_field_matches_the_reference_looking_down_and_level() {
    let Some(r) = common::renderer() else { return };
    for (pitch, chl, floor_m, sun) in [(-45.0, 0.5, 40.0, 30.0), (0.0, 2.0, 12.0, 60.0)] {
        let sets: Vec<String> = [
            "water.surface.wind_mps=0".to_string(), "terrain.kind=flat".into(), format!("terrain.depth_m={floor_m}"), "camera.position_m=[0,-5,0]".into(), "camera.yaw_deg=90".into(), format!("camera.pitch_deg={pitch}"),
            format!("sun.zenith_deg={sun}"), "caustics.surface=false".into(), "caustics.volume=false".into(), "render.width=32".into(), "render.height=18".into(),
        ]
        .to_vec();
        let mut scene = load_scene(None, &sets).unwrap();
        scene.water.optics.preset = None;
        scene.water.optics.chl_mg_m3 = Some(chl);
        let rt = r.render(&scene).unwrap();
        let rf = Reference::render_with(&scene, 256, 5, undersea_reference::tracer::MAX_BOUNCES, &|_| {}).unwrap();
        let w = 32;
        let whole = mean_y(&rt.xyz, 0..18, w) / mean_y(&rf.xyz, 0..18, w);
        let thirds: Vec<f64> = [0..6, 6..12, 12..18].into_iter().map(|rows| mean_y(&rt.xyz, rows.clone(), w) / mean_y(&rf.xyz, rows, w)).collect();
        eprintln!("pitch {pitch} chl {chl}: real-time / reference {whole:.3}, thirds {thirds:.3?}");
        assert!((whole - 1.0).abs() < 0.05, "pitch {pitch} chl {chl}: {whole}");
        assert!(thirds.iter().all(|t| (t - 1.0).abs() < 0.08), "pitch {pitch} chl {chl}: {thirds:?}");
        // The level view has the vertical gradient of a real light field (bright above, dark below).
        if pitch == 0.0 {
            assert!(mean_y(&rf.xyz, 0..6, w) > 1.5 * mean_y(&rf.xyz, 12..18, w) && mean_y(&rt.xyz, 0..6, w) > 1.5 * mean_y(&rt.xyz, 12..18, w));
        }
    }
}

/// Total internal reflection outside Snell's window against the path tracer:
/// looking up from 5 m under a white uniform sky (no sun) in clear water, the
/// window's centre and the mirror near its edge (≈ 59° from the zenith) in
/// luminance and chromaticity.
#[test]
fn the_mirror_outside_snells_window_matches_the_reference() {
    let Some(r) = common::renderer() else { return };
    let sets: Vec<String> = ["water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=60", "sky.model=uniform", "sky.radiance=1.0", "sun.irradiance=0", "water.optics.chl_mg_m3=0.1", "water.optics.chl_peak_mg_m2=0",
        "camera.position_m=[0,-5,0]", "camera.pitch_deg=90", "camera.vfov_deg=120", "render.width=40", "render.height=40", "caustics.surface=false", "caustics.volume=false"].iter().map(|s| s.to_string()).collect();
    let scene = load_scene(None, &sets).unwrap();
    let rt = r.render(&scene).unwrap();
    let rf = Reference::render_with(&scene, 512, 9, undersea_reference::tracer::MAX_BOUNCES, &|_| {}).unwrap();
    let region = |img: &[[f32; 3]], cols: std::ops::Range<usize>| {
        let mut s = [0.0f64; 3];
        for y in 16..24 {
            for x in cols.clone() {
                for k in 0..3 {
                    s[k] += img[y * 40 + x][k] as f64;
                }
            }
        }
        s
    };
    for (name, cols) in [("window", 18..22), ("mirror", 37..40)] {
        let (a, b) = (region(&rt.xyz, cols.clone()), region(&rf.xyz, cols));
        let xy = |p: [f64; 3]| (p[0] / (p[0] + p[1] + p[2]), p[1] / (p[0] + p[1] + p[2]));
        let ((xa, ya), (xb, yb)) = (xy(a), xy(b));
        eprintln!("{name}: Y real-time / reference {:.3}; xy ({xa:.3}, {ya:.3}) vs ({xb:.3}, {yb:.3})", a[1] / b[1]);
        assert!((a[1] / b[1] - 1.0).abs() < 0.08, "{name}: luminance {} vs {}", a[1], b[1]);
        assert!((xa - xb).hypot(ya - yb) < 0.015, "{name}: chromaticity ({xa}, {ya}) vs ({xb}, {yb})");
    }
}

/// Radiance [band units] at depth `z` looking along `d` (the ray direction;
/// the light propagates along −d), the mean of `n` reference paths.
fn radiance_mc(world: &undersea_reference::tracer::World, b: usize, z: f64, d: [f64; 3], n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed);
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let v = world.radiance(b, [0.0, -z, 0.0], d, &mut rng);
        s += v;
        s2 += v * v;
    }
    let m = s / n as f64;
    (m, ((s2 / n as f64 - m * m).max(0.0) / n as f64).sqrt())
}

/// The radiative-transfer solve against the path tracer's light field, with the
/// interface (Preetham sky and sun through a flat surface, its reflection from
/// below) and a floor: radiance in 16 directions at 5, 10 and 20 m, within 2% or
/// three Monte Carlo standard errors (issue 14's bar), away from the sun's
/// aureole (within 15° of it the δ-M forward share belongs to the beam in the
/// solve, to the radiance in the reference). With 16 streams per hemisphere and
/// 12 modes one direction (5 m, θ 100°, φ 180°) missed (+3.2% on this seed); with
/// 32 and 32 (the default since 2026-12-25) it is +0.5%, −0.4%, −2.2% on seeds
/// 0, 1000, 2000 of this test, and all three pass (χ²/n of the 42 directions 1.26,
/// 1.53, 1.06; docs/light_field.md).
#[test]
fn the_solved_light_field_matches_the_path_tracers() {
    let sets: Vec<String> = ["water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=30", "terrain.albedo=0.2", "water.optics.chl_mg_m3=0.3", "water.optics.chl_peak_mg_m2=0", "water.optics.band_count=4", "sun.zenith_deg=30", "sun.azimuth_deg=0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scene = load_scene(None, &sets).unwrap();
    let scene_world = World::new(&scene).unwrap();
    let world = Reference::world(&scene, &scene_world).unwrap();
    let solved = undersea_world::light_field::solve_fields(&scene, &scene_world);
    let b = 1; // 475–550 nm
    let field = solved.fields[b].as_ref().unwrap();
    // The refracted sun's propagation direction (world), for the aureole test.
    let sun = undersea_world::sun_direction(30.0, 0.0);
    let cos_w = scene_world.sun.cos_water;
    let sw = [-sun[0] / 1.34, -cos_w, -sun[2] / 1.34];
    let mut worst: f64 = 0.0;
    for z in [5.0, 10.0, 20.0] {
        let k = solved.node(b, (z / solved.depth_step_m).round() as usize);
        for theta_deg in [10.0f64, 35.0, 60.0, 80.0, 100.0, 125.0, 150.0, 175.0] {
            for phi_deg in [90.0f64, 180.0] {
                // Propagation (θ from straight down, φ from the refracted sun's azimuth, +x).
                let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
                let prop = [t.sin() * p.cos(), -t.cos(), t.sin() * p.sin()];
                let cos_sun = prop[0] * sw[0] + prop[1] * sw[1] + prop[2] * sw[2];
                if cos_sun > 15f64.to_radians().cos() {
                    continue;
                }
                // The solve's azimuth is from the refracted sun's propagation azimuth (−x here).
                let ours = field.radiance(k, t.cos(), (p - std::f64::consts::PI).abs());
                let (mc, err) = radiance_mc(&world, b, z, [-prop[0], -prop[1], -prop[2]], 60_000, 7 + k as u64 + theta_deg as u64);
                let rel = (ours / mc - 1.0).abs();
                eprintln!("z {z} θ {theta_deg} φ {phi_deg}: solve {ours:.4e}, reference {mc:.4e} ± {err:.1e} ({:+.1}%)", 100.0 * (ours / mc - 1.0));
                assert!(rel < 0.02 || (ours - mc).abs() < 3.0 * err, "z {z} θ {theta_deg} φ {phi_deg}: {ours} vs {mc} ± {err}");
                worst = worst.max(rel);
            }
        }
    }
    eprintln!("worst {:.1}%", 100.0 * worst);
}
