//! Angular quadrature of the streams.
//!
//! Each hemisphere is split at Snell's cone μ_c = cos θ_c = √(1 − 1/n²): the
//! sky enters the water only inside the cone, and up-welling light outside it
//! is totally reflected by the surface, so the radiance at the surface jumps
//! there. A Gauss–Legendre rule on each side of the jump (as Jin & Stamnes
//! 1994 place streams inside and outside the cone) integrates both pieces
//! exactly to its polynomial degree instead of smearing the edge.

/// P_n(z) and its derivative P_n′(z) by the three-term recurrence.
fn legendre_and_derivative(n: usize, z: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, z);
    for k in 2..=n {
        let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    let (pn, pn1) = if n == 1 { (z, 1.0) } else { (p1, p0) };
    (pn, n as f64 * (z * pn - pn1) / (z * z - 1.0))
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n, Golub's
/// initial guesses; exact for polynomials of degree ≤ 2n − 1).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (pn, dp) = legendre_and_derivative(n, z);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        let (_, dp) = legendre_and_derivative(n, z);
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// The streams of one hemisphere: cosines μ_i ∈ (0, 1) from the vertical,
/// sorted ascending, with weights summing to 1 (∫₀¹ f dμ ≈ Σ w_i f(μ_i)).
#[derive(Debug, Clone, PartialEq)]
pub struct Streams {
    pub mu: Vec<f64>,
    pub weight: Vec<f64>,
    /// Index of the first stream inside Snell's cone (μ ≥ μ_c).
    pub first_in_cone: usize,
    pub mu_cone: f64,
}

impl Streams {
    /// `per_hemisphere` streams, half of them (rounded up) inside the cone of
    /// cosine `mu_cone`, the rest outside.
    pub fn new(per_hemisphere: usize, mu_cone: f64) -> Self {
        // Without a cone (n = 1: no interface) one rule spans the hemisphere.
        let n_in = if mu_cone > 1e-9 { per_hemisphere.div_ceil(2) } else { per_hemisphere };
        let n_out = per_hemisphere - n_in;
        let mut mu = Vec::with_capacity(per_hemisphere);
        let mut weight = Vec::with_capacity(per_hemisphere);
        let mut push = |lo: f64, hi: f64, n: usize| {
            let (x, w) = gauss_legendre(n);
            let mut pairs: Vec<(f64, f64)> = x.iter().zip(&w).map(|(x, w)| (lo + (hi - lo) * 0.5 * (x + 1.0), 0.5 * (hi - lo) * w)).collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (m, ww) in pairs {
                mu.push(m);
                weight.push(ww);
            }
        };
        if n_out > 0 {
            push(0.0, mu_cone, n_out);
        }
        push(if n_out > 0 { mu_cone } else { 0.0 }, 1.0, n_in);
        Self { mu, weight, first_in_cone: n_out, mu_cone }
    }

    pub fn len(&self) -> usize {
        self.mu.len()
    }

    pub fn is_empty(&self) -> bool {
        self.mu.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_to_degree_2n_minus_1() {
        for n in [1, 2, 5, 8, 16] {
            let (x, w) = gauss_legendre(n);
            for deg in 0..2 * n {
                let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let want = if deg % 2 == 0 { 2.0 / (deg as f64 + 1.0) } else { 0.0 };
                assert!((got - want).abs() < 1e-13, "n {n} degree {deg}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn split_streams_integrate_both_sides_of_the_cone() {
        let mu_c = (1.0f64 - 1.0 / (1.34 * 1.34)).sqrt();
        let s = Streams::new(16, mu_c);
        assert_eq!(s.len(), 16);
        assert!((s.weight.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(s.mu[s.first_in_cone - 1] < mu_c && s.mu[s.first_in_cone] > mu_c);
        // A step at the cone: ∫_{μ_c}^1 μ² dμ, exactly.
        let got: f64 = s.mu.iter().zip(&s.weight).filter(|(m, _)| **m > mu_c).map(|(m, w)| w * m * m).sum();
        assert!((got - (1.0 - mu_c.powi(3)) / 3.0).abs() < 1e-14);
    }
}
