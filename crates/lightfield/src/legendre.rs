//! Normalised associated Legendre functions and the phase function's
//! Legendre moments.
//!
//! Λ_l^m(μ) = √((l − m)!/(l + m)!) P_l^m(μ), by the recurrences DISORT uses
//! (Stamnes et al. 1988; Wiscombe 1977): Λ_m^m = √((2m − 1)/(2m)) √(1 − μ²) Λ_{m−1}^{m−1},
//! Λ_{m+1}^m = √(2m + 1) μ Λ_m^m,
//! Λ_l^m = [(2l − 1) μ Λ_{l−1}^m − √((l − 1)² − m²) Λ_{l−2}^m] / √(l² − m²).
//! The addition theorem is then P_l(cos Θ) = Σ_m (2 − δ_{m0}) Λ_l^m(μ) Λ_l^m(μ′) cos m(φ − φ′).

/// Λ_l^m(μ) for l = 0 … `l_max` (zero for l < m).
pub fn normalized_legendre(m: usize, l_max: usize, mu: f64) -> Vec<f64> {
    let mut out = vec![0.0; l_max + 1];
    if m > l_max {
        return out;
    }
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    let mut pmm = 1.0;
    for k in 1..=m {
        pmm *= ((2 * k - 1) as f64 / (2 * k) as f64).sqrt() * s;
    }
    out[m] = pmm;
    if m < l_max {
        out[m + 1] = ((2 * m + 1) as f64).sqrt() * mu * pmm;
    }
    for l in m + 2..=l_max {
        let a = (2 * l - 1) as f64 * mu * out[l - 1];
        let b = (((l - 1) * (l - 1) - m * m) as f64).sqrt() * out[l - 2];
        out[l] = (a - b) / ((l * l - m * m) as f64).sqrt();
    }
    out
}

/// Legendre polynomials P_0 … P_{l_max} at x.
pub fn legendre(l_max: usize, x: f64) -> Vec<f64> {
    normalized_legendre(0, l_max, x)
}

/// Moments χ_l = 2π ∫ p(cos Θ) P_l(cos Θ) sin Θ dΘ over Θ ∈ [θ_cut, π] of a
/// phase function [1/sr], renormalised to χ_0 = 1 (the part of the function
/// beyond the cut as a phase function of its own), and the share of the
/// function inside the cut, 1 − ∫_{θ_cut}^π. Midpoint rule in u with
/// Θ = θ_cut + (π − θ_cut) u² (dense toward the forward peak).
pub fn truncated_moments(p: impl Fn(f64) -> f64, theta_cut_rad: f64, l_max: usize) -> (Vec<f64>, f64) {
    let n = 200_000;
    let span = std::f64::consts::PI - theta_cut_rad;
    let mut chi = vec![0.0; l_max + 1];
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        let theta = theta_cut_rad + span * u * u;
        let dtheta = 2.0 * span * u / n as f64;
        let c = theta.cos();
        let w = std::f64::consts::TAU * p(c) * theta.sin() * dtheta;
        let (mut p0, mut p1) = (1.0, c);
        chi[0] += w;
        if l_max >= 1 {
            chi[1] += w * c;
        }
        for (l, x) in chi.iter_mut().enumerate().skip(2) {
            let p2 = ((2 * l - 1) as f64 * c * p1 - (l - 1) as f64 * p0) / l as f64;
            *x += w * p2;
            p0 = p1;
            p1 = p2;
        }
    }
    let kept = chi[0];
    (chi.iter().map(|x| x / kept).collect(), 1.0 - kept)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    #[test]
    fn normalised_functions_are_orthonormal() {
        // ∫ Λ_l^m Λ_k^m dμ = 2/(2l + 1) δ_lk.
        let (x, w) = gauss_legendre(64);
        for m in [0, 1, 3, 7] {
            let vals: Vec<Vec<f64>> = x.iter().map(|&mu| normalized_legendre(m, 20, mu)).collect();
            for l in m..=20 {
                for k in m..=20 {
                    let s: f64 = vals.iter().zip(&w).map(|(v, w)| w * v[l] * v[k]).sum();
                    let want = if l == k { 2.0 / (2 * l + 1) as f64 } else { 0.0 };
                    assert!((s - want).abs() < 1e-12, "m {m} l {l} k {k}: {s}");
                }
            }
        }
    }

    #[test]
    fn addition_theorem_holds() {
        let (mu1, mu2, dphi) = (0.3f64, -0.7f64, 1.1f64);
        let cos_t = mu1 * mu2 + ((1.0 - mu1 * mu1) * (1.0 - mu2 * mu2)).sqrt() * dphi.cos();
        let p = legendre(12, cos_t);
        for l in 0..=12 {
            let mut s = 0.0;
            for m in 0..=l {
                let a = normalized_legendre(m, l, mu1)[l];
                let b = normalized_legendre(m, l, mu2)[l];
                s += if m == 0 { 1.0 } else { 2.0 } * a * b * (m as f64 * dphi).cos();
            }
            assert!((s - p[l]).abs() < 1e-12, "l {l}: {s} vs {}", p[l]);
        }
    }

    #[test]
    fn henyey_greenstein_moments_are_powers_of_g() {
        let g = 0.8;
        let (chi, cut) = truncated_moments(|c| undersea_optics::phase::henyey_greenstein(c, g), 0.0, 16);
        assert!(cut.abs() < 1e-6, "{cut}");
        for (l, x) in chi.iter().enumerate() {
            assert!((x - g.powi(l as i32)).abs() < 1e-5, "l {l}: {x}");
        }
    }
}
