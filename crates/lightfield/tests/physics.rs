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

#[test]
fn the_source_grid_equals_the_pointwise_source() {
    let s = Settings { streams_per_hemisphere: 8, modes: 6, scattering: true };
    let col = column(10.0, 0.5, 0.1, 0.004, 0.3);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), 8), &Boundary { ior: IOR, sun_cos: 0.85, sun_beam: 1.0, sky: uniform_sky(&s, 0.05), floor_albedo: Some(0.2) }, &s);
    let mus = vec![-0.95, -0.3, 0.0, 0.4, 0.7, 0.99];
    let phis = vec![0.0, 1.0, 3.0];
    let grid = undersea_lightfield::SourceGrid::new(&f, mus.clone(), phis.clone());
    for k in [0, 7, 20] {
        let g = grid.evaluate(&f, k);
        for (o, mu) in mus.iter().enumerate() {
            for (p, phi) in phis.iter().enumerate() {
                let want = f.source(k, *mu, *phi);
                assert!((g[o * 3 + p] - want).abs() < 1e-12 * want.abs().max(1e-9), "{k} {mu} {phi}: {} vs {want}", g[o * 3 + p]);
                assert!(want > 0.0);
            }
        }
    }
}

/// A Petzold ocean column (a 0.06, b_w 0.004, b_p 0.25 /m beyond a 3° cut; single-scattering
/// albedo ≈ 0.8, like green light in mesotrophic water), sun 30° from the zenith in water,
/// a uniform sky, deep water.
fn ocean() -> (undersea_lightfield::BandField, f64) {
    let s = Settings { streams_per_hemisphere: 16, modes: 12, scattering: true };
    let (a, bw, bp) = (0.06, 0.004, 0.25);
    let col = column(120.0, 0.25, a, bw, bp);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), 16), &Boundary { ior: IOR, sun_cos: 30f64.to_radians().cos(), sun_beam: 1.0, sky: uniform_sky(&s, 0.03), floor_albedo: None }, &s);
    (f, a + bw + bp)
}

#[test]
fn measured_light_field_anchors_hold() {
    let (f, c) = ocean();
    let node = |z: f64| (z / 0.25f64).round() as usize;
    // Ten optical depths down: the nadir (up-welling) radiance is a few per cent of the
    // zenith radiance (Tyler 1960, Lake Pend Oreille; Mobley 1994 §9: 0.01–0.03).
    let z10 = 10.0 / c;
    let (zenith, nadir) = (f.radiance(node(z10), 1.0, 0.0), f.radiance(node(z10), -1.0, 0.0));
    let ratio = nadir / zenith;
    assert!(ratio > 0.005 && ratio < 0.04, "nadir/zenith at τ = 10: {ratio}");
    // The up-welling radiance is nearly Lambertian around nadir: within ±8% out to 20°
    // from it (it rises away from nadir: +14% at 30°, +27% at 40°, docs/light_field.md).
    for theta in [5.0f64, 10.0, 15.0, 20.0] {
        for phi in [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI] {
            let l = f.radiance(node(z10), -theta.to_radians().cos(), phi);
            assert!((l / nadir - 1.0).abs() < 0.08, "{theta}° from nadir, φ {phi}: {}", l / nadir);
        }
    }
    // Deep down every quantity decays with the same asymptotic K (Preisendorfer's
    // hypothesis, proved for homogeneous water): K of E_d, E_u and of the radiance
    // at nadir and zenith agree.
    let k = |g: &dyn Fn(usize) -> f64| (g(node(80.0)) / g(node(100.0))).ln() / 20.0;
    let k_ed = k(&|n| f.irradiance(n).down + f.sun_beam[n] * f.sun_cos);
    let k_eu = k(&|n| f.irradiance(n).up);
    let k_zen = k(&|n| f.radiance(n, 1.0, 0.0));
    let k_nad = k(&|n| f.radiance(n, -1.0, 0.0));
    for (name, v) in [("E_u", k_eu), ("L zenith", k_zen), ("L nadir", k_nad)] {
        assert!((v / k_ed - 1.0).abs() < 0.01, "{name}: K {v} vs K_d {k_ed}");
    }
    // K_d at depth lies between a and c.
    assert!(k_ed > 0.06 && k_ed < c, "{k_ed}");
}

#[test]
fn the_single_scattering_correction_cancels_the_solves_own_first_order() {
    // A thin, weakly scattering slab: the field is all single scattering, so the
    // corrected radiance must equal the exact single scattering of the sun
    // (computed here by brute-force quadrature along the stream), also between streams.
    let s = Settings { streams_per_hemisphere: 8, modes: 8, scattering: true };
    // Single-scattering albedo 5e-4: the second order is under 0.3% of the first even
    // where the first is weak (79° from the sun, light forward-scattered once comes in).
    let (a, bw, bp) = (1.0, 0.0, 0.0005);
    let col = column(5.0, 0.05, a, bw, bp);
    let particle = ParticlePhase::HenyeyGreenstein { g: 0.8 };
    let f = solve_band(&col, &phase_moments(particle, 0.0, 8), &Boundary { ior: 1.0, sun_cos: 0.8, sun_beam: 1.0, sky: vec![vec![0.0; 8]; 8], floor_albedo: None }, &s);
    let (mu0, c) = (0.8f64, a + bw + bp);
    for (mu, phi) in [(0.9f64, 0.3f64), (0.5, 2.0), (-0.7, 1.0), (-0.95, 3.0), (0.79, 0.05)] {
        let cos_t = mu * mu0 + ((1.0 - mu * mu) * (1.0 - mu0 * mu0)).sqrt() * phi.cos();
        let p = undersea_optics::phase::henyey_greenstein(cos_t, 0.8);
        let k = 60; // 3 m
        let z = 3.0;
        // ∫ b p E e^{−c z′/μ₀} e^{−c |z − z′|/|μ|} dz′/|μ| over the column above (down) or below (up).
        let (lo, hi) = if mu > 0.0 { (0.0, z) } else { (z, 60.0) };
        let n = 200_000;
        let mut want = 0.0;
        for i in 0..n {
            let zp = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
            want += bp * p * (-c * zp / mu0).exp() * (-c * (z - zp).abs() / mu.abs()).exp() / mu.abs() * (hi - lo) / n as f64;
        }
        let got = f.radiance(k, mu, phi);
        assert!((got / want - 1.0).abs() < 0.005, "μ {mu} φ {phi}: {got} vs {want} (uncorrected {})", f.uncorrected_radiance(k, mu, phi));
    }
}

#[test]
fn facet_irradiance_is_the_solves_own_up_and_down_and_a_direct_integral_between() {
    // A scattering column under a low sun: a strongly anisotropic diffuse field.
    let s = Settings { streams_per_hemisphere: 16, modes: 12, scattering: true };
    let col = column(30.0, 0.5, 0.06, 0.003, 0.3);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 0.0, 16), &Boundary { ior: IOR, sun_cos: 0.75, sun_beam: 1.0, sky: uniform_sky(&s, 0.05), floor_albedo: Some(0.3) }, &s);
    let pi = std::f64::consts::PI;
    let normals: Vec<(f64, f64)> = vec![(0.0, 0.0), (pi, 0.0), (pi / 2.0, 0.0), (pi / 2.0, pi), (pi / 3.0, pi / 2.0), (2.0 * pi / 3.0, 1.0)];
    let kernel = undersea_lightfield::FacetKernel::new(&f, &normals);
    for k in [0, 10, 40, 60] {
        let e = kernel.evaluate(&f, k);
        let irr = f.irradiance(k);
        assert!((e[0] - irr.down).abs() < 1e-9 * irr.down, "node {k}: up-facing {} vs E_d {}", e[0], irr.down);
        assert!((e[1] - irr.up).abs() < 1e-9 * irr.up.max(1e-12), "node {k}: down-facing {} vs E_u {}", e[1], irr.up);
        // Facing the sun's side gets more than facing away (the diffuse light is forward-peaked along the beam).
        assert!(e[2] > 1.2 * e[3], "node {k}: toward the sun {} vs away {}", e[2], e[3]);
        // Against a direct integral over the solved radiance (streams in μ, fine midpoint in φ).
        for (i, &(tn, pn)) in normals.iter().enumerate() {
            let n_stream = f.streams.mu.len();
            let mut direct = 0.0;
            for j in 0..2 * n_stream {
                let (mu, w) = if j < n_stream { (f.streams.mu[j], f.streams.weight[j]) } else { (-f.streams.mu[j - n_stream], f.streams.weight[j - n_stream]) };
                let st = (1.0 - mu * mu).sqrt();
                let steps = 4000;
                for p in 0..steps {
                    let phi = std::f64::consts::TAU * (p as f64 + 0.5) / steps as f64;
                    let l: f64 = (0..f.radiance.len()).map(|m| (m as f64 * phi).cos() * f.radiance[m][k][j]).sum();
                    let cos_in = tn.sin() * st * (phi + pn).cos() + tn.cos() * mu;
                    direct += w * l * cos_in.max(0.0) * std::f64::consts::TAU / steps as f64;
                }
            }
            assert!((e[i] - direct).abs() < 1e-4 * direct.abs().max(1e-9), "node {k} normal {i}: {} vs {direct}", e[i]);
        }
    }
}

#[test]
fn the_radiance_toward_a_stream_is_the_streams_and_at_the_poles_has_no_azimuth() {
    // A scattering column with the interface, a sky and a floor: the source-function
    // integration toward a stream's own cosine reproduces the solved stream (the same
    // layers, the same linear characteristics); straight up or down, the azimuth cannot matter.
    let s = Settings { streams_per_hemisphere: 8, modes: 6, scattering: true };
    let col = column(20.0, 0.25, 0.06, 0.003, 0.3);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), 8), &Boundary { ior: IOR, sun_cos: 0.8, sun_beam: 1.0, sky: sky_fourier(8, 6, IOR, 1, |c, p| vec![0.05 * (1.0 + c) * (1.0 + 0.5 * p.cos())]).remove(0), floor_albedo: Some(0.3) }, &s);
    let n = f.streams.mu.len();
    let mut worst: f64 = 0.0;
    for k in [0, 20, 40, 79] {
        for i in 0..2 * n {
            let mu = if i < n { f.streams.mu[i] } else { -f.streams.mu[i - n] };
            for phi in [0.0, 1.0, 3.0] {
                let solved: f64 = (0..s.modes).map(|m| (m as f64 * phi).cos() * f.radiance[m][k][i]).sum();
                let got = f.uncorrected_radiance(k, mu, phi);
                let rel = (got / solved - 1.0).abs();
                worst = worst.max(rel);
                // The same kernel rows (the m = 0 one with the solve's balance), the same transfer: to rounding.
                assert!(rel < 1e-9, "node {k}, μ {mu:.4}, φ {phi}: integrated {got:e} vs solved {solved:e}");
            }
        }
    }
    eprintln!("toward the streams: worst {:.2e}", worst);
    for k in [0, 20, 79] {
        for mu in [1.0, -1.0] {
            let (a, b) = (f.radiance(k, mu, 0.0), f.radiance(k, mu, 2.5));
            assert!((a / b - 1.0).abs() < 1e-9, "node {k}, μ {mu}: φ 0 gives {a:e}, φ 2.5 {b:e}");
        }
    }
}
