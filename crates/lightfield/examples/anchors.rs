use undersea_lightfield::{phase_moments, sky_fourier, solve_band, Boundary, Column, Settings};
use undersea_optics::phase::ParticlePhase;
fn main() {
    let s = Settings::default();
    let (a, bw, bp) = (0.06, 0.004, 0.25);
    let n = 481;
    let col = Column { depth_m: (0..n).map(|k| k as f64 * 0.25).collect(), a_per_m: vec![a; n], b_water_per_m: vec![bw; n], b_particle_per_m: vec![bp; n] };
    let sky = sky_fourier(s.streams_per_hemisphere, s.modes, 1.34, 1, |_, _| vec![0.03]).remove(0);
    for cut in [3.0f64, 0.0] {
    let f = solve_band(&col, &phase_moments(ParticlePhase::Petzold, cut.to_radians(), s.streams_per_hemisphere), &Boundary { ior: 1.34, sun_cos: 30f64.to_radians().cos(), sun_beam: 1.0, sky: sky.clone(), floor_albedo: None }, &s);
    for z in [10.0, 32.0, 60.0, 100.0] {
        let k = (z / 0.25f64) as usize;
        let nad = f.radiance(k, -1.0, 0.0);
        let row: Vec<String> = [10.0f64, 20.0, 30.0, 40.0, 60.0].iter().map(|t| format!("{:.3}/{:.3}", f.radiance(k, -t.to_radians().cos(), 0.0) / nad, f.radiance(k, -t.to_radians().cos(), std::f64::consts::PI) / nad)).collect();
        println!("cut {cut} z {z}: nadir/zenith {:.4}; L_u(θ)/L_nadir φ=0/π at 10..60°: {}", nad / f.radiance(k, 1.0, 0.0), row.join(" "));
    }
    }
}
