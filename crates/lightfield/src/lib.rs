//! The diffuse light field of the water column from radiative transfer.
//!
//! The water is plane-parallel (its optics vary with depth only), so the
//! light field under a flat sea is a 1-D transfer problem per spectral band.
//! [`solve_band`] solves it by discrete ordinates (streams split at Snell's
//! cone, azimuthal Fourier modes, δ-M scaling of the forward peak, the sun's
//! δ-M beam as the source, sky and surface reflection at the top, a Lambertian
//! floor or deep water at the bottom). The renderer reads the in-scattering
//! [`BandField::source`] from a table instead of an isotropic diffuse term;
//! [`BandField::irradiance`] gives E_d, E_u and E_o. Equations and
//! measurements: docs/light_field.md.

pub mod facets;
pub mod legendre;
pub mod linalg;
pub mod quadrature;
pub mod solver;
pub mod user_angles;

pub use facets::FacetKernel;
pub use solver::{solve_band, BandField, DEFAULT_MODES, DEFAULT_STREAMS_PER_HEMISPHERE, Boundary, Column, ExactPhase, Irradiance, PhaseMoments, Settings, SourceGrid};

use undersea_optics::phase::{einstein_smoluchowski, ParticlePhase};
use quadrature::Streams;

/// Legendre moments χ_0 … χ_{2n} of the water (Einstein–Smoluchowski) and of the
/// particles beyond the renderer's forward cut `forward_cut_rad`, for `n` streams per hemisphere.
pub fn phase_moments(particle: ParticlePhase, forward_cut_rad: f64, streams_per_hemisphere: usize) -> PhaseMoments {
    let l_max = 2 * streams_per_hemisphere;
    let ((p, _), (w, _)) = rayon::join(
        || legendre::truncated_moments(|c| particle.eval(c), forward_cut_rad, l_max),
        || legendre::truncated_moments(einstein_smoluchowski, 0.0, l_max),
    );
    // The functions themselves, beyond the cut and renormalised like the moments.
    let n = 4097;
    let span = std::f64::consts::PI - forward_cut_rad;
    let kept = 1.0 - particle.cdf_angle(forward_cut_rad);
    let particle_table = (0..n).map(|i| particle.eval((forward_cut_rad + span * (i as f64 / (n - 1) as f64).powi(2)).cos()) / kept).collect();
    let water_table = (0..n).map(|i| einstein_smoluchowski((std::f64::consts::PI * (i as f64 / (n - 1) as f64).powi(2)).cos())).collect();
    let exact = std::sync::Arc::new(solver::ExactPhase { theta_cut_rad: forward_cut_rad, particle: particle_table, water: water_table });
    PhaseMoments { particle: p, water: w, exact }
}

/// Fourier coefficients `[band][mode][down stream]` of the sky radiance just
/// below a flat surface, n² T(θ_a) L_sky(θ_a, φ) inside Snell's cone (zero
/// outside), from `sky(cos θ_a, φ)`: the sky's band radiances toward the air
/// direction of zenith cosine cos θ_a at azimuth φ from the sun.
pub fn sky_fourier(streams_per_hemisphere: usize, modes: usize, ior: f64, bands: usize, sky: impl Fn(f64, f64) -> Vec<f64>) -> Vec<Vec<Vec<f64>>> {
    let mu_c = (1.0 - 1.0 / (ior * ior)).sqrt();
    let streams = Streams::new(streams_per_hemisphere, mu_c);
    let n_phi = 128;
    let mut out = vec![vec![vec![0.0; streams.len()]; modes]; bands];
    for (i, &mu) in streams.mu.iter().enumerate() {
        if mu <= mu_c {
            continue;
        }
        let cos_a = (1.0 - ior * ior * (1.0 - mu * mu)).max(0.0).sqrt();
        let t = 1.0 - undersea_optics::fresnel::reflectance(cos_a, 1.0, ior);
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) / n_phi as f64 * std::f64::consts::TAU;
            let l = sky(cos_a, phi);
            for (b, lb) in l.iter().enumerate().take(bands) {
                for m in 0..modes {
                    let norm = if m == 0 { 1.0 / n_phi as f64 } else { 2.0 / n_phi as f64 };
                    out[b][m][i] += ior * ior * t * lb * (m as f64 * phi).cos() * norm;
                }
            }
        }
    }
    out
}
