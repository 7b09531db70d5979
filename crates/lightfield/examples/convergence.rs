//! Stream and mode convergence of the in-scattering J, the radiance L and E_d, E_u:
//! `cargo run --release -p undersea-lightfield --example convergence`.
//! A Petzold column (a 0.05, b_w 0.003, b_p 0.3 /m beyond a 3° cut), sun 30° in
//! air (22° in water), a uniform sky, a floor of albedo 0.2 at 30 m; J and L
//! toward 19 zenith angles (every 10°) × 3 azimuths at 5, 10 and 20 m, against
//! 48 streams per hemisphere and 48 modes.
use undersea_lightfield::{phase_moments, sky_fourier, solve_band, Boundary, Column, Settings, SourceGrid};
use undersea_optics::phase::ParticlePhase;

const ZENITHS: usize = 19;
const PHIS: [f64; 3] = [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI];

fn run(n: usize, modes: usize) -> (Vec<f64>, Vec<f64>, [f64; 2]) {
    let s = Settings { streams_per_hemisphere: n, modes, scattering: true };
    let nodes = 121;
    let col = Column { depth_m: (0..nodes).map(|k| k as f64 * 0.25).collect(), a_per_m: vec![0.05; nodes], b_water_per_m: vec![0.003; nodes], b_particle_per_m: vec![0.3; nodes] };
    let sky = sky_fourier(n, modes, 1.34, 1, |_, _| vec![0.05]).remove(0);
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), n), &Boundary { ior: 1.34, sun_cos: (22f64).to_radians().cos(), sun_beam: 1.0, sky, floor_albedo: Some(0.2) }, &s);
    let mus: Vec<f64> = (0..ZENITHS).map(|i| (std::f64::consts::PI * i as f64 / (ZENITHS - 1) as f64).cos()).collect();
    let g = SourceGrid::new(&f, mus, PHIS.to_vec());
    let (mut j, mut l) = (Vec::new(), Vec::new());
    for k in [20, 40, 80] {
        j.extend(g.evaluate(&f, k));
        l.extend(g.radiance(k));
    }
    let e = f.irradiance(40);
    (j, l, [e.down, e.up])
}

/// Max and mean |a/b − 1|, the max beyond 25° of the sun's refracted direction (its aureole, where
/// the δ-M split of the peak between beam and diffuse light moves with N), and where the max is.
fn compare(a: &[f64], b: &[f64]) -> (f64, f64, f64, String) {
    let mu0 = 22f64.to_radians().cos();
    let per_depth = ZENITHS * PHIS.len();
    let rel: Vec<f64> = a.iter().zip(b).map(|(a, b)| (a / b - 1.0).abs()).collect();
    let far = rel
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            let (o, p) = ((i % per_depth) / PHIS.len(), i % PHIS.len());
            let mu = (std::f64::consts::PI * o as f64 / (ZENITHS - 1) as f64).cos();
            mu * mu0 + ((1.0 - mu * mu) * (1.0 - mu0 * mu0)).sqrt() * PHIS[p].cos() < 25f64.to_radians().cos()
        })
        .map(|(_, r)| *r)
        .fold(0.0, f64::max);
    let (wi, worst) = rel.iter().enumerate().fold((0, 0.0), |m, (i, &r)| if r > m.1 { (i, r) } else { m });
    let at = format!("{} m, θ {}°, φ {}°", [5, 10, 20][wi / per_depth], 10 * ((wi % per_depth) / PHIS.len()), [0, 90, 180][wi % PHIS.len()]);
    (worst, rel.iter().sum::<f64>() / rel.len() as f64, far, at)
}

fn main() {
    let (best_j, best_l, eb) = run(48, 48);
    for (n, m) in [(8, 8), (12, 12), (16, 12), (16, 16), (24, 12), (24, 24), (32, 12), (32, 24), (32, 32), (40, 40)] {
        let t = std::time::Instant::now();
        let (j, l, e) = run(n, m);
        let secs = t.elapsed().as_secs_f64();
        let (jw, jm, jf, jat) = compare(&j, &best_j);
        let (lw, lm, lf, lat) = compare(&l, &best_l);
        println!(
            "{n:2} streams/hemisphere, {m:2} modes: J max {:.2}% (beyond 25° of the sun {:.2}%), mean {:.2}% [worst {jat}]; L max {:.2}% (beyond 25° {:.2}%), mean {:.2}% [worst {lat}]; E_d {:+.3}%, E_u {:+.3}% ({secs:.2} s)",
            100.0 * jw, 100.0 * jf, 100.0 * jm, 100.0 * lw, 100.0 * lf, 100.0 * lm, 100.0 * (e[0] / eb[0] - 1.0), 100.0 * (e[1] / eb[1] - 1.0)
        );
    }
}
