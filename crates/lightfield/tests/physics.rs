//! The light-field solver against analytic transfer results and conservation laws.

use undersea_lightfield::{phase_moments, sky_fourier, solve_band, Boundary, Column, Settings};
use undersea_optics::phase::ParticlePhase;

const IOR: f64 = 1.34;

fn column(depth_m: f64, step_m: f64, a: f64, bw: f64, bp: f64) -> Column {
    let n = (depth_m / step_m).round() as usize;
    Column {
        depth_m: (0..=n).map(|k| k as f64 * step_m).collect(),
        a_per_m: vec![a; n + 1],
        b_water_per_m: vec![bw; n + 1],
        b_particle_per_m: vec![bp; n + 1],
    }
}

fn uniform_sky(settings: &Settings, radiance: f64) -> Vec<Vec<f64>> {
    sky_fourier(settings.streams_per_hemisphere, settings.modes, IOR, 1, |_, _| vec![radiance]).remove(0)
}

#[test]
fn without_scattering_the_sky_is_attenuated_along_each_stream() {
    let s = Settings { streams_per_hemisphere: 8, modes: 2, scattering: true };
    let col = column(20.0, 0.5, 0.2, 0.0, 0.0);
    let sky = uniform_sky(&s, 1.0);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 0.0, 8), &Boundary { ior: IOR, sun_cos: 0.9, sun_beam: 1.0, sky: sky.clone(), floor_albedo: None }, &s);
    for (k, z) in col.depth_m.iter().enumerate() {
        for (i, mu) in f.streams.mu.iter().enumerate() {
            let want = sky[0][i] * (-0.2 * z / mu).exp();
            assert!((f.radiance[0][k][i] - want).abs() <= 1e-9 + 1e-6 * want, "z {z} mu {mu}: {} vs {want}", f.radiance[0][k][i]);
            assert!(f.radiance[0][k][8 + i].abs() < 1e-12);
        }
        assert!((f.sun_beam[k] - (-0.2 * z / 0.9f64).exp()).abs() < 1e-12);
    }
    // n² T L inside the cone only: E_d(0) = ∫_cone n² T cos dω (about 0.91 π of the sky's own ~π... well below n² π).
    let e0 = f.irradiance(0).down;
    assert!(e0 > 0.85 * std::f64::consts::PI && e0 < std::f64::consts::PI, "{e0}");
}

/// Gershun's law dE/dz = −a E_o for the net downward flux of diffuse light and beam.
fn check_gershun(f: &undersea_lightfield::BandField, a: f64, tol: f64) {
    let net = |k: usize| {
        let e = f.irradiance(k);
        e.down - e.up + f.sun_beam[k] * f.sun_cos
    };
    let scalar = |k: usize| f.irradiance(k).scalar + f.sun_beam[k];
    for k in 1..f.depth_m.len() - 1 {
        let dz = f.depth_m[k + 1] - f.depth_m[k - 1];
        let lhs = (net(k + 1) - net(k - 1)) / dz;
        let rhs = -a * scalar(k);
        assert!((lhs - rhs).abs() <= tol * rhs.abs().max(1e-12), "node {k}: dE/dz {lhs} vs -a E_o {rhs}");
    }
}

#[test]
fn gershun_law_holds_in_scattering_water() {
    for (particle, floor) in [(ParticlePhase::Petzold, None), (ParticlePhase::HenyeyGreenstein { g: 0.924 }, Some(0.3)), (ParticlePhase::HenyeyGreenstein { g: 0.0 }, Some(0.8))] {
        let s = Settings { streams_per_hemisphere: 8, modes: 8, scattering: true };
        let (a, bw, bp) = (0.05, 0.003, 0.4);
        let col = column(30.0, 0.1, a, bw, bp);
        let f = solve_band(&col, &phase_moments(particle, 0.0, 8), &Boundary { ior: IOR, sun_cos: 0.8, sun_beam: 1.0, sky: uniform_sky(&s, 0.05), floor_albedo: floor }, &s);
        // Second order in depth (Δτ = 0.04 here) and exact energy balance in angle: within 1.5e-3 of the local rate
        // (the centred difference of the check itself is most of it).
        check_gershun(&f, a, 1.5e-3);
    }
}

#[test]
fn conservative_scattering_conserves_the_net_flux() {
    // a = 0 over a white floor: nothing is absorbed, so everything that enters
    // leaves through the surface and the net flux is zero at every depth.
    let s = Settings { streams_per_hemisphere: 8, modes: 4, scattering: true };
    let col = column(10.0, 0.1, 0.0, 0.0, 0.3);
    let f = solve_band(&col, &phase_moments(ParticlePhase::HenyeyGreenstein { g: 0.7 }, 0.0, 8), &Boundary { ior: IOR, sun_cos: 0.9, sun_beam: 1.0, sky: uniform_sky(&s, 0.0), floor_albedo: Some(1.0) }, &s);
    for k in 0..f.depth_m.len() {
        let e = f.irradiance(k);
        let net = e.down - e.up + f.sun_beam[k] * f.sun_cos;
        assert!(net.abs() < 2e-3 * 0.9, "node {k}: net flux {net}");
    }
}

#[test]
fn isotropic_scattering_reaches_the_asymptotic_attenuation() {
    // Deep in homogeneous water the field decays as e^{−k c z} with k the root of
    // (ω / 2k) ln((1 + k)/(1 − k)) = 1 (Case's discrete eigenvalue; Mobley 1994 §9.4).
    let (c, omega) = (0.5f64, 0.8f64);
    let mut lo: f64 = 1e-9;
    let mut hi: f64 = 1.0 - 1e-12;
    for _ in 0..200 {
        let k = 0.5 * (lo + hi);
        let g = omega / (2.0 * k) * ((1.0 + k) / (1.0 - k)).ln() - 1.0;
        if g > 0.0 {
            hi = k;
        } else {
            lo = k;
        }
    }
    let k_inf = 0.5 * (lo + hi) * c;
    let s = Settings { streams_per_hemisphere: 16, modes: 1, scattering: true };
    let col = column(80.0, 0.1, c * (1.0 - omega), 0.0, c * omega);
    let f = solve_band(&col, &phase_moments(ParticlePhase::HenyeyGreenstein { g: 0.0 }, 0.0, 16), &Boundary { ior: IOR, sun_cos: 0.9, sun_beam: 1.0, sky: uniform_sky(&s, 0.0), floor_albedo: None }, &s);
    let ed = |z: f64| f.irradiance((z / 0.1f64).round() as usize).down;
    let k_d = (ed(50.0) / ed(60.0)).ln() / 10.0;
    assert!((k_d / k_inf - 1.0).abs() < 2e-3, "K_d {k_d} vs K_inf {k_inf}");
    // E_u / E_d is depth-independent there.
    let r = |z: f64| {
        let e = f.irradiance((z / 0.1f64).round() as usize);
        e.up / e.down
    };
    assert!((r(50.0) / r(60.0) - 1.0).abs() < 1e-3, "{} {}", r(50.0), r(60.0));
}
