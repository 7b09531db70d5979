//! Stream and mode convergence of the in-scattering J and E_d, E_u:
//! `cargo run --release -p undersea-lightfield --example convergence`.
//! A Petzold column (a 0.05, b_w 0.003, b_p 0.3 /m beyond a 3° cut), sun 30° in
//! air (22° in water), a uniform sky, a floor of albedo 0.2 at 30 m.
use undersea_lightfield::{phase_moments, sky_fourier, solve_band, Boundary, Column, Settings, SourceGrid};
use undersea_optics::phase::ParticlePhase;

fn run(n: usize, modes: usize) -> (Vec<f64>, [f64; 2]) {
    let s = Settings { streams_per_hemisphere: n, modes, scattering: true };
    let nodes = 121;
    let col = Column { depth_m: (0..nodes).map(|k| k as f64 * 0.25).collect(), a_per_m: vec![0.05; nodes], b_water_per_m: vec![0.003; nodes], b_particle_per_m: vec![0.3; nodes] };
    let sky = sky_fourier(n, modes, 1.34, 1, |_, _| vec![0.05]).remove(0);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), n), &Boundary { ior: 1.34, sun_cos: (22f64).to_radians().cos(), sun_beam: 1.0, sky, floor_albedo: Some(0.2) }, &s);
    let mus: Vec<f64> = (0..9).map(|i| (std::f64::consts::PI * i as f64 / 8.0).cos()).collect();
    let phis = vec![0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI];
    let g = SourceGrid::new(&f, mus, phis);
    let mut j = Vec::new();
    for k in [20, 40, 80] {
        j.extend(g.evaluate(&f, k));
    }
    let e = f.irradiance(40);
    (j, [e.down, e.up])
}

fn main() {
    let (best, eb) = run(24, 24);
    for (n, m) in [(6, 6), (8, 8), (12, 12), (16, 8), (16, 12), (16, 16), (20, 20)] {
        let t = std::time::Instant::now();
        let (j, e) = run(n, m);
        let worst = j.iter().zip(&best).map(|(a, b)| (a / b - 1.0).abs()).fold(0.0, f64::max);
        let mean = j.iter().zip(&best).map(|(a, b)| (a / b - 1.0).abs()).sum::<f64>() / j.len() as f64;
        // Away from the sun's direction (more than 15°: outside its aureole).
        let mu0 = 22f64.to_radians().cos();
        let far = j.iter().zip(&best).enumerate().filter(|(i, _)| {
            let (o, p) = ((i % 27) / 3, i % 3);
            let mu = (std::f64::consts::PI * o as f64 / 8.0).cos();
            let phi = [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI][p];
            mu * mu0 + ((1.0 - mu * mu) * (1.0 - mu0 * mu0)).sqrt() * f64::cos(phi) < 15f64.to_radians().cos()
        }).map(|(_, (a, b))| (a / b - 1.0).abs()).fold(0.0, f64::max);
        let (wi, _) = j.iter().zip(&best).enumerate().map(|(i, (a, b))| (i, (a / b - 1.0).abs())).fold((0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
        println!("  worst: depth index {} zenith {}° phi index {}: {:.4e} vs {:.4e}", wi / 27, 180 * ((wi % 27) / 3) / 8, wi % 3, j[wi], best[wi]);
        println!("{n:2} streams/hemisphere, {m:2} modes: J max |Δ| {:.2}% (beyond 15° of the sun {:.2}%), mean {:.2}%; E_d {:+.2}%, E_u {:+.2}% vs 24/24 ({:.2} s)", 100.0 * worst, 100.0 * far, 100.0 * mean, 100.0 * (e[0] / eb[0] - 1.0), 100.0 * (e[1] / eb[1] - 1.0), t.elapsed().as_secs_f64());
    }
}
