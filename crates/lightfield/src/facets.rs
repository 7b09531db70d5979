//! The diffuse light's irradiance on a tilted facet: E(n) = ∫ L(ω) max(0, −n·ω) dω
//! over the propagation directions ω, for facet normals n given by their
//! zenith θ_n (0 = facing up) and their azimuth φ_n from the direction toward
//! the sun's side (φ_n = 0: facing the sun's azimuth; the field is symmetric
//! about the sun's vertical plane, so 0 ≤ φ_n ≤ π).
//!
//! With the solved field's Fourier form L(μ, φ) = Σ_m L^m(μ) cos mφ (μ the
//! cosine of the propagation from straight down, φ its azimuth from the
//! sun's propagation) and −n·ω = a cos(φ + φ_n) + c, a = sin θ_n sin θ,
//! c = cos θ_n μ, the azimuthal integral is analytic per mode:
//! ∫₀^{2π} cos mφ max(0, a cos(φ + φ_n) + c) dφ = cos(mφ_n) G_m(a, c),
//! G_m = 2 ∫₀^{ψ₀} cos mψ (a cos ψ + c) dψ with cos ψ₀ = −c/a (ψ₀ = π where the
//! whole circle is lit, 0 where none is). The polar integral is the solve's
//! own quadrature over the streams, so that a facet facing straight up or
//! down gets exactly the solve's E_d or E_u ([`BandField::irradiance`]).

use crate::solver::BandField;

/// G_m(a, c) (see the module doc), a ≥ 0.
fn g_m(m: usize, a: f64, c: f64) -> f64 {
    let psi0 = if a <= c.abs() {
        if c > 0.0 {
            std::f64::consts::PI
        } else {
            return 0.0;
        }
    } else {
        (-c / a).clamp(-1.0, 1.0).acos()
    };
    match m {
        0 => 2.0 * (a * psi0.sin() + c * psi0),
        1 => 2.0 * (a * (psi0 / 2.0 + (2.0 * psi0).sin() / 4.0) + c * psi0.sin()),
        _ => {
            let mf = m as f64;
            2.0 * (a / 2.0 * (((mf - 1.0) * psi0).sin() / (mf - 1.0) + ((mf + 1.0) * psi0).sin() / (mf + 1.0)) + c * (mf * psi0).sin() / mf)
        }
    }
}

/// The facet weights of one field's streams and modes for a set of normals.
pub struct FacetKernel {
    /// `[normal][m][stream]` (streams in BandField order).
    weights: Vec<Vec<Vec<f64>>>,
}

impl FacetKernel {
    /// Weights for the normals `(θ_n, φ_n)` [rad] over `field`'s streams and modes.
    pub fn new(field: &BandField, normals: &[(f64, f64)]) -> Self {
        let n = field.streams.mu.len();
        let modes = field.radiance.len();
        let weights = normals
            .iter()
            .map(|&(theta_n, phi_n)| {
                (0..modes)
                    .map(|m| {
                        (0..2 * n)
                            .map(|j| {
                                let (mu, w) = if j < n { (field.streams.mu[j], field.streams.weight[j]) } else { (-field.streams.mu[j - n], field.streams.weight[j - n]) };
                                let a = theta_n.sin().abs() * (1.0 - mu * mu).max(0.0).sqrt();
                                let c = theta_n.cos() * mu;
                                w * (m as f64 * phi_n).cos() * g_m(m, a, c)
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Self { weights }
    }

    /// E(n) of the diffuse light at node k for every normal [W/(m²·nm)].
    pub fn evaluate(&self, field: &BandField, k: usize) -> Vec<f64> {
        self.weights
            .iter()
            .map(|per_mode| per_mode.iter().enumerate().map(|(m, w)| w.iter().zip(&field.radiance[m][k]).map(|(a, b)| a * b).sum::<f64>()).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_azimuthal_integrals_match_quadrature() {
        for m in 0..6 {
            for (a, c) in [(0.7, 0.2), (0.5, -0.3), (0.2, 0.6), (0.3, -0.6), (0.0, 0.4), (0.9, 0.0)] {
                // ∫₀^{2π} cos mψ max(0, a cos ψ + c) dψ by a fine midpoint rule.
                let n = 200_000;
                let q: f64 = (0..n)
                    .map(|i| {
                        let psi = std::f64::consts::TAU * (i as f64 + 0.5) / n as f64;
                        (m as f64 * psi).cos() * (a * psi.cos() + c).max(0.0)
                    })
                    .sum::<f64>()
                    * std::f64::consts::TAU
                    / n as f64;
                assert!((g_m(m, a, c) - q).abs() < 1e-6, "m {m} a {a} c {c}: {} vs {q}", g_m(m, a, c));
            }
        }
    }
}
