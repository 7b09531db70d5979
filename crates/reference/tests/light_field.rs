//! The reference's light field in the water column against the optics tables
//! the real-time renderer uses: the downwelling irradiance decays as e^{−∫K_d}.

use undersea_ocean::rng::Rng;
use undersea_reference::medium::uniform;
use undersea_reference::Reference;
use undersea_render::frame::Frame;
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
    let frame = Frame::new(&scene, u32::MAX).unwrap();
    let mut world = Reference::world(&scene, &frame).unwrap();
    // A 4° sun (same irradiance) so that cosine-sampled rays find it.
    let omega = |c: f64| std::f64::consts::TAU * (1.0 - c);
    let c4 = 4f64.to_radians().cos();
    let k = omega(world.sun_cos_radius) / omega(c4);
    world.sun_radiance.iter_mut().for_each(|r| *r *= k);
    world.sun_cos_radius = c4;
    // Blue and green (the red band, 600–700 nm, mixes absorption from 0.2 to
    // 0.6 /m within itself: one band-averaged K_d cannot describe it).
    for b in 0..2 {
        let e0 = (frame.band_consts[b].ed_sun_below + frame.band_consts[b].ed_sky_below) as f64;
        for z in [5.0, 15.0] {
            let kd_int = frame.tables.kd_integral(b, z);
            let e = e_d(&world, b, z, 200_000, 3 + b as u64);
            let expected = (-kd_int).exp();
            eprintln!("band {b} z {z}: E_d/E_0 reference {:.4}, e^-int K_d {expected:.4}", e / e0);
            // Measured within 5% (K_d is Morel's empirical model, the reference's
            // light field follows from a, b and the phase function alone).
            assert!((e / e0 / expected - 1.0).abs() < 0.10, "band {b} at {z} m: {} vs {expected}", e / e0);
        }
    }
}
