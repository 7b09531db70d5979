//! Times one band's solve: `cargo run --release -p undersea-lightfield --example time_solve -- STREAMS MODES NODES`.
use undersea_lightfield::{phase_moments, sky_fourier, solve_band, Boundary, Column, Settings};
use undersea_optics::phase::ParticlePhase;

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("integer")).collect();
    let (n, m, nodes) = (args.first().copied().unwrap_or(16), args.get(1).copied().unwrap_or(16), args.get(2).copied().unwrap_or(241));
    let s = Settings { streams_per_hemisphere: n, modes: m, scattering: true };
    let dz = 60.0 / (nodes - 1) as f64;
    let col = Column { depth_m: (0..nodes).map(|k| k as f64 * dz).collect(), a_per_m: vec![0.05; nodes], b_water_per_m: vec![0.003; nodes], b_particle_per_m: vec![0.3; nodes] };
    let t0 = std::time::Instant::now();
    let mom = phase_moments(ParticlePhase::Petzold, 3f64.to_radians(), n);
    let t1 = std::time::Instant::now();
    let sky = sky_fourier(n, m, 1.34, 1, |_, _| vec![0.1]).remove(0);
    let f = solve_band(&col, &mom, &Boundary { ior: 1.34, sun_cos: 0.8, sun_beam: 1.0, sky, floor_albedo: Some(0.2) }, &s);
    let t2 = std::time::Instant::now();
    println!("moments {:.3} s, one band {:.3} s; E_d(10 m) {:.5}", (t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64(), f.irradiance(nodes / 6).down);
}
