//! Scattering phase functions p(θ) [1/sr], normalised so that
//! ∫_{4π} p dΩ = 2π ∫₀^π p(θ) sin θ dθ = 1 (SPEC correction 9).
//!
//! * Water: Einstein–Smoluchowski, p_w = 0.06225 (1 + 0.835 cos²θ) (thesis
//!   eq. 6.11, after Gutierrez et al. 2008; Morel 1974).
//! * Particles: Petzold's "average particle" phase function (Petzold 1972;
//!   Mobley 1994, *Light and Water*, Table 3.10), or Henyey–Greenstein.
//! * The mixture of eq. 6.10: p = (b_w/b) p_w + (b_p/b) p_p.
//!
//! The Petzold table (55 angles, 0.1–180°) is interpolated by a monotone
//! cubic (Fritsch–Carlson) in (ln θ, ln p), extended below 0.1° by the
//! power law through its first two points, integrated numerically and
//! renormalised (the raw table integrates to ≈ 1.0025). Sampling inverts
//! the tabulated CDF.

use std::f64::consts::PI;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::tables::PETZOLD_AVERAGE_PARTICLE;

/// Einstein–Smoluchowski coefficient of eq. 6.11 [1/sr].
pub const EINSTEIN_SMOLUCHOWSKI_NORM_PER_SR: f64 = 0.06225;
/// Depolarisation term of eq. 6.11 (0.835 for water; Morel 1974).
pub const EINSTEIN_SMOLUCHOWSKI_ANISOTROPY: f64 = 0.835;

/// Backscattering fraction B = b_b/b of Petzold's average-particle phase
/// function as published with the table (Mobley 1994, *Light and Water*,
/// §3.8 and Table 3.10; Ocean Optics Web Book, "Petzold's measurements").
pub const PETZOLD_PUBLISHED_BACKSCATTER_FRACTION: f64 = 0.0183;
/// Mean cosine ⟨cos θ⟩ of the same function (same sources).
pub const PETZOLD_PUBLISHED_MEAN_COSINE: f64 = 0.924;

/// p_w(θ) [1/sr] (eq. 6.11).
pub fn einstein_smoluchowski(cos_theta: f64) -> f64 {
    EINSTEIN_SMOLUCHOWSKI_NORM_PER_SR * (1.0 + EINSTEIN_SMOLUCHOWSKI_ANISOTROPY * cos_theta * cos_theta)
}

/// Samples cos θ from p_w by inverting its CDF, F(μ) = ½ + 2π·0.06225·(μ + 0.835 μ³/3),
/// with Newton's method (monotone cubic; converges in a few steps).
pub fn sample_einstein_smoluchowski(u: f64) -> f64 {
    let k = 2.0 * PI * EINSTEIN_SMOLUCHOWSKI_NORM_PER_SR;
    let a = EINSTEIN_SMOLUCHOWSKI_ANISOTROPY;
    let target = u.clamp(0.0, 1.0) - 0.5;
    // Normalise so F(1) − F(−1) = 1 exactly despite the rounded 0.06225.
    let scale = 2.0 * k * (1.0 + a / 3.0);
    let mut mu = 2.0 * target;
    for _ in 0..30 {
        let f = k * (mu + a * mu * mu * mu / 3.0) / scale - target / 1.0;
        let df = k * (1.0 + a * mu * mu) / scale;
        let step = f / df;
        mu = (mu - step).clamp(-1.0, 1.0);
        if step.abs() < 1e-14 {
            break;
        }
    }
    mu
}

/// Henyey–Greenstein p(θ; g) [1/sr].
pub fn henyey_greenstein(cos_theta: f64, g: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * cos_theta;
    (1.0 - g * g) / (4.0 * PI * d * d.sqrt())
}

/// Samples cos θ from Henyey–Greenstein by its closed-form inverse CDF.
pub fn sample_henyey_greenstein(g: f64, u: f64) -> f64 {
    if g.abs() < 1e-6 {
        return 1.0 - 2.0 * u;
    }
    let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
}

/// Petzold's average-particle phase function, interpolated, normalised and sampleable.
#[derive(Debug, Clone)]
pub struct PetzoldPhase {
    ln_angle: Vec<f64>,
    ln_value: Vec<f64>,
    tangent: Vec<f64>,
    /// Power-law exponent below the first tabulated angle: p ∝ θ^m.
    small_angle_exponent: f64,
    /// Multiplies the raw interpolant so that the integral is 1.
    scale: f64,
    raw_integral: f64,
    /// Fine grid of angles [rad] and the CDF there (monotone, ends at 1).
    cdf_angle: Vec<f64>,
    cdf: Vec<f64>,
    mean_cosine: f64,
    backscatter_fraction: f64,
}

/// Sub-intervals per table interval in the quadrature (Simpson in ln θ).
const PETZOLD_SUBDIVISIONS: usize = 256;

impl PetzoldPhase {
    /// The shared instance, built once.
    pub fn get() -> &'static PetzoldPhase {
        static P: OnceLock<PetzoldPhase> = OnceLock::new();
        P.get_or_init(PetzoldPhase::build)
    }

    fn build() -> Self {
        let ln_angle: Vec<f64> = PETZOLD_AVERAGE_PARTICLE.iter().map(|r| r[0].to_radians().ln()).collect();
        let ln_value: Vec<f64> = PETZOLD_AVERAGE_PARTICLE.iter().map(|r| r[1].ln()).collect();
        let tangent = fritsch_carlson_tangents(&ln_angle, &ln_value);
        let small_angle_exponent = (ln_value[1] - ln_value[0]) / (ln_angle[1] - ln_angle[0]);
        let mut p = Self {
            ln_angle,
            ln_value,
            tangent,
            small_angle_exponent,
            scale: 1.0,
            raw_integral: 0.0,
            cdf_angle: Vec::new(),
            cdf: Vec::new(),
            mean_cosine: 0.0,
            backscatter_fraction: 0.0,
        };
        // Cumulative integral of 2π p sin θ on a fine grid: the analytic power-law
        // cap below θ₀, then Simpson in ln θ on each table interval.
        let theta0 = p.ln_angle[0].exp();
        let m = p.small_angle_exponent;
        let p0 = p.ln_value[0].exp();
        // 2π ∫₀^θ₀ p₀ (θ/θ₀)^m sin θ dθ with sin θ ≈ θ − θ³/6.
        let cap = 2.0 * PI * p0 * (theta0 * theta0 / (m + 2.0) - theta0.powi(4) / (6.0 * (m + 4.0)));
        let cap_cos = cap; // cos θ ≈ 1 − θ²/2 ≈ 1 within 1.5e-6 here
        let (mut angles, mut cum) = (vec![0.0, theta0], vec![0.0, cap]);
        let (mut total, mut first_moment, mut back) = (cap, cap_cos, 0.0);
        for i in 0..p.ln_angle.len() - 1 {
            let (a, b) = (p.ln_angle[i], p.ln_angle[i + 1]);
            let h = (b - a) / PETZOLD_SUBDIVISIONS as f64;
            for k in 0..PETZOLD_SUBDIVISIONS {
                let (x0, x1) = (a + h * k as f64, a + h * (k + 1) as f64);
                let xm = 0.5 * (x0 + x1);
                // d(solid angle) = 2π sin θ dθ = 2π sin θ · θ d(ln θ)
                let f = |x: f64| {
                    let t = x.exp();
                    2.0 * PI * p.raw_ln(x).exp() * t.sin() * t
                };
                let (f0, fm, f1) = (f(x0), f(xm), f(x1));
                let piece = h / 6.0 * (f0 + 4.0 * fm + f1);
                let c = |x: f64| x.exp().cos();
                first_moment += h / 6.0 * (f0 * c(x0) + 4.0 * fm * c(xm) + f1 * c(x1));
                if x0.exp() >= PI / 2.0 - 1e-12 {
                    back += piece;
                }
                total += piece;
                angles.push(x1.exp());
                cum.push(total);
            }
        }
        p.raw_integral = total;
        p.scale = 1.0 / total;
        p.cdf = cum.iter().map(|c| c / total).collect();
        if let Some(last) = p.cdf.last_mut() {
            *last = 1.0;
        }
        p.cdf_angle = angles;
        p.mean_cosine = first_moment / total;
        p.backscatter_fraction = back / total;
        p
    }

    /// Interpolated ln p_raw at ln θ (inside or beyond the table).
    fn raw_ln(&self, x: f64) -> f64 {
        let n = self.ln_angle.len();
        if x <= self.ln_angle[0] {
            return self.ln_value[0] + self.small_angle_exponent * (x - self.ln_angle[0]);
        }
        if x >= self.ln_angle[n - 1] {
            return self.ln_value[n - 1];
        }
        let i = self.ln_angle.partition_point(|&a| a <= x).saturating_sub(1).min(n - 2);
        let (x0, x1) = (self.ln_angle[i], self.ln_angle[i + 1]);
        let h = x1 - x0;
        let t = (x - x0) / h;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.ln_value[i]
            + (t3 - 2.0 * t2 + t) * h * self.tangent[i]
            + (-2.0 * t3 + 3.0 * t2) * self.ln_value[i + 1]
            + (t3 - t2) * h * self.tangent[i + 1]
    }

    /// p(θ) [1/sr] for a scattering angle in radians (0 ≤ θ ≤ π).
    pub fn eval_angle(&self, theta_rad: f64) -> f64 {
        let t = theta_rad.clamp(1e-9, PI);
        self.scale * self.raw_ln(t.ln()).exp()
    }

    /// p(θ) [1/sr] for cos θ.
    pub fn eval(&self, cos_theta: f64) -> f64 {
        self.eval_angle(cos_theta.clamp(-1.0, 1.0).acos())
    }

    /// The integral of the raw (interpolated, un-normalised) table over the sphere.
    pub fn raw_integral(&self) -> f64 {
        self.raw_integral
    }
    /// ⟨cos θ⟩ of the normalised function.
    pub fn mean_cosine(&self) -> f64 {
        self.mean_cosine
    }
    /// B = 2π ∫_{π/2}^{π} p sin θ dθ.
    pub fn backscatter_fraction(&self) -> f64 {
        self.backscatter_fraction
    }

    /// CDF of the scattering angle, P(Θ ≤ θ).
    pub fn cdf_angle(&self, theta_rad: f64) -> f64 {
        let t = theta_rad.clamp(0.0, PI);
        let theta0 = self.cdf_angle[1];
        if t <= theta0 {
            return self.cdf[1] * (t / theta0).powf(self.small_angle_exponent + 2.0);
        }
        let i = self.cdf_angle.partition_point(|&a| a <= t).saturating_sub(1).min(self.cdf_angle.len() - 2);
        let (a0, a1) = (self.cdf_angle[i], self.cdf_angle[i + 1]);
        self.cdf[i] + (t - a0) / (a1 - a0) * (self.cdf[i + 1] - self.cdf[i])
    }

    /// Samples a scattering angle [rad] from a uniform `u` ∈ [0, 1) by inverting the CDF.
    pub fn sample_angle(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u <= self.cdf[1] {
            return self.cdf_angle[1] * (u / self.cdf[1]).powf(1.0 / (self.small_angle_exponent + 2.0));
        }
        let i = self.cdf.partition_point(|&c| c <= u).saturating_sub(1).min(self.cdf.len() - 2);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        let t = if c1 > c0 { (u - c0) / (c1 - c0) } else { 0.0 };
        self.cdf_angle[i] + t * (self.cdf_angle[i + 1] - self.cdf_angle[i])
    }

    /// Samples cos θ.
    pub fn sample(&self, u: f64) -> f64 {
        self.sample_angle(u).cos()
    }
}

/// Fritsch–Carlson tangents: a C¹ cubic that does not overshoot the data.
fn fritsch_carlson_tangents(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i])).collect();
    let mut m = vec![0.0; n];
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for i in 1..n - 1 {
        m[i] = if d[i - 1] * d[i] <= 0.0 { 0.0 } else { 0.5 * (d[i - 1] + d[i]) };
    }
    for i in 0..n - 1 {
        if d[i] == 0.0 {
            m[i] = 0.0;
            m[i + 1] = 0.0;
            continue;
        }
        let (a, b) = (m[i] / d[i], m[i + 1] / d[i]);
        let s = a * a + b * b;
        if s > 9.0 {
            let t = 3.0 / s.sqrt();
            m[i] = t * a * d[i];
            m[i + 1] = t * b * d[i];
        }
    }
    m
}

/// Which particle phase function to use (a settings value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParticlePhaseKind {
    /// Petzold's average-particle function (thesis §6.1.3).
    #[default]
    Petzold,
    /// Henyey–Greenstein with the asymmetry `particle_g`.
    HenyeyGreenstein,
}

/// A particle phase function, ready to evaluate and sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParticlePhase {
    Petzold,
    HenyeyGreenstein { g: f64 },
}

impl ParticlePhase {
    /// p_p(θ) [1/sr].
    pub fn eval(&self, cos_theta: f64) -> f64 {
        match *self {
            Self::Petzold => PetzoldPhase::get().eval(cos_theta),
            Self::HenyeyGreenstein { g } => henyey_greenstein(cos_theta, g),
        }
    }
    /// Samples cos θ from a uniform `u`.
    pub fn sample(&self, u: f64) -> f64 {
        match *self {
            Self::Petzold => PetzoldPhase::get().sample(u),
            Self::HenyeyGreenstein { g } => sample_henyey_greenstein(g, u),
        }
    }
    /// P(Θ ≤ θ): the share of the scattering within `theta_rad` of the forward direction.
    pub fn cdf_angle(&self, theta_rad: f64) -> f64 {
        match *self {
            Self::Petzold => PetzoldPhase::get().cdf_angle(theta_rad),
            Self::HenyeyGreenstein { g } => {
                if g.abs() < 1e-9 {
                    return 0.5 * (1.0 - theta_rad.cos());
                }
                // 2π ∫_θ^π p sin θ' dθ' in closed form, subtracted from 1.
                let c = theta_rad.clamp(0.0, PI).cos();
                1.0 - (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 + g * g - 2.0 * g * c).sqrt() - 1.0 / (1.0 + g))
            }
        }
    }
    /// ⟨cos θ⟩.
    pub fn mean_cosine(&self) -> f64 {
        match *self {
            Self::Petzold => PetzoldPhase::get().mean_cosine(),
            Self::HenyeyGreenstein { g } => g,
        }
    }
}

/// The mixture of eq. 6.10: p = f_w p_w + (1 − f_w) p_p, f_w = b_w / b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixturePhase {
    pub water_fraction: f64,
    pub particle: ParticlePhase,
}

impl MixturePhase {
    pub fn eval(&self, cos_theta: f64) -> f64 {
        let f = self.water_fraction.clamp(0.0, 1.0);
        f * einstein_smoluchowski(cos_theta) + (1.0 - f) * self.particle.eval(cos_theta)
    }
    /// Samples cos θ: `u_select` picks the component, `u` samples it.
    pub fn sample(&self, u_select: f64, u: f64) -> f64 {
        if u_select < self.water_fraction {
            sample_einstein_smoluchowski(u)
        } else {
            self.particle.sample(u)
        }
    }
}

/// 2π ∫₀^π f(θ) sin θ dθ by Simpson in ln θ on [1e-7, π] (a check independent
/// of the Petzold construction, used by tests).
pub fn integrate_over_sphere(f: impl Fn(f64) -> f64, n: usize) -> f64 {
    let (a, b) = (1e-7f64.ln(), PI.ln());
    let n = n + n % 2;
    let h = (b - a) / n as f64;
    let g = |x: f64| {
        let t = x.exp();
        2.0 * PI * f(t) * t.sin() * t
    };
    let mut s = g(a) + g(b);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(a + h * i as f64);
    }
    s * h / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for the statistical tests.
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn every_phase_function_integrates_to_one() {
        let es = integrate_over_sphere(|t| einstein_smoluchowski(t.cos()), 20_000);
        assert!((es - 1.0).abs() < 1e-3, "Einstein–Smoluchowski {es}");
        for g in [-0.5, 0.0, 0.5, 0.9] {
            let hg = integrate_over_sphere(|t| henyey_greenstein(t.cos(), g), 20_000);
            assert!((hg - 1.0).abs() < 1e-3, "HG g={g}: {hg}");
        }
        let p = PetzoldPhase::get();
        let pz = integrate_over_sphere(|t| p.eval_angle(t), 200_000);
        assert!((pz - 1.0).abs() < 1e-3, "Petzold {pz}");
        let mix = MixturePhase { water_fraction: 0.3, particle: ParticlePhase::Petzold };
        let m = integrate_over_sphere(|t| mix.eval(t.cos()), 200_000);
        assert!((m - 1.0).abs() < 1e-3, "mixture {m}");
    }

    #[test]
    fn petzold_matches_published_moments() {
        let p = PetzoldPhase::get();
        // The published table is normalised: its smooth interpolant integrates
        // to 0.995 (trapezoids in θ overestimate this convex function: 1.0025,
        // data/README.md). Either way within 1% of 1.
        assert!((p.raw_integral() - 1.0).abs() < 0.01, "raw {}", p.raw_integral());
        eprintln!("Petzold: raw integral {:.5}, B {:.5}, g {:.5}", p.raw_integral(), p.backscatter_fraction(), p.mean_cosine());
        assert!((p.backscatter_fraction() - PETZOLD_PUBLISHED_BACKSCATTER_FRACTION).abs() < 0.0005, "B {}", p.backscatter_fraction());
        assert!((p.mean_cosine() - PETZOLD_PUBLISHED_MEAN_COSINE).abs() < 0.003, "g {}", p.mean_cosine());
    }

    #[test]
    fn petzold_interpolant_passes_through_the_table() {
        let p = PetzoldPhase::get();
        for row in PETZOLD_AVERAGE_PARTICLE.iter() {
            let v = p.eval_angle(row[0].to_radians()) / p.scale;
            assert!((v / row[1] - 1.0).abs() < 1e-9, "{} deg", row[0]);
        }
    }

    #[test]
    fn forward_shares_integrate_the_phase_functions() {
        for p in [ParticlePhase::Petzold, ParticlePhase::HenyeyGreenstein { g: 0.8 }, ParticlePhase::HenyeyGreenstein { g: 0.0 }] {
            for deg in [1.0f64, 3.0, 10.0, 60.0, 180.0] {
                let cut = deg.to_radians();
                let numeric = integrate_over_sphere(|t| if t <= cut { p.eval(t.cos()) } else { 0.0 }, 20_000);
                assert!((p.cdf_angle(cut) - numeric).abs() < 2e-3, "{p:?} at {deg}°: {} vs {numeric}", p.cdf_angle(cut));
            }
        }
    }

    #[test]
    fn petzold_sampler_draws_its_pdf() {
        // χ²-style test: histogram of 200k samples in 24 bins equiprobable under
        // the CDF; every bin within 5σ of its expectation, and the sample mean
        // cosine equal to the quadrature value.
        let p = PetzoldPhase::get();
        let n = 200_000usize;
        let bins = 24usize;
        let mut counts = vec![0usize; bins];
        let mut seed = 7u64;
        let mut sum_cos = 0.0;
        for _ in 0..n {
            let t = p.sample_angle(lcg(&mut seed));
            sum_cos += t.cos();
            let c = p.cdf_angle(t);
            counts[((c * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let expected = n as f64 / bins as f64;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - expected).powi(2) / expected).sum();
        // 23 degrees of freedom: P(χ² > 60) ≈ 4e-5.
        assert!(chi2 < 60.0, "chi2 {chi2}, counts {counts:?}");
        let g = sum_cos / n as f64;
        assert!((g - p.mean_cosine()).abs() < 0.003, "sampled g {g} vs {}", p.mean_cosine());
        // And the CDF is consistent with the pdf: P(θ ≥ 90°) equals B.
        assert!(((1.0 - p.cdf_angle(PI / 2.0)) - p.backscatter_fraction()).abs() < 1e-4);
    }

    #[test]
    fn analytic_samplers_match_their_moments() {
        let mut seed = 11u64;
        let n = 200_000;
        for g in [-0.3, 0.0, 0.8] {
            let mean: f64 = (0..n).map(|_| sample_henyey_greenstein(g, lcg(&mut seed))).sum::<f64>() / n as f64;
            assert!((mean - g).abs() < 0.005, "HG g={g}: {mean}");
        }
        // Einstein–Smoluchowski is symmetric (mean 0) with ⟨μ²⟩ = (1/3 + 0.835/5)/(1 + 0.835/3).
        let (mut m1, mut m2) = (0.0, 0.0);
        for _ in 0..n {
            let mu = sample_einstein_smoluchowski(lcg(&mut seed));
            m1 += mu;
            m2 += mu * mu;
        }
        let a = EINSTEIN_SMOLUCHOWSKI_ANISOTROPY;
        assert!((m1 / n as f64).abs() < 0.005);
        assert!((m2 / n as f64 - (1.0 / 3.0 + a / 5.0) / (1.0 + a / 3.0)).abs() < 0.003);
    }
}
