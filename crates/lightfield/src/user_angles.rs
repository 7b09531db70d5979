//! The radiance toward any direction from the solved streams: integration of
//! the source function along that direction ("intensities at user angles",
//! Stamnes et al. 1988 §4; Chandrasekhar 1960's iteration of the discrete
//! solution).
//!
//! The streams give L^m at their own cosines only. Between them the radiance
//! is not linear in μ (it bends most near the horizon and the edge of Snell's
//! cone), so instead of interpolating, the transfer equation is integrated
//! along the wanted direction μ through the same layers the solve used:
//!
//!   |μ| dL^m/ds = −c̃ L^m + S^m(μ),  S^m(μ) = b̃ Σ_j K^m(μ, μ_j) w_j L^m_j,
//!
//! with the layer's δ-M optics and the source linear in path length across a
//! layer (the solve's own linear characteristics, so that at a stream's cosine
//! the result is the stream's value). The kernel row for μ is the phase
//! function's Legendre sum, K^m(μ, μ_j) = ½ Σ_{l≥m} (2l + 1) χ̃_l Λ_l^m(μ) Λ_l^m(μ_j);
//! for m = 0 it carries the layer's Sinkhorn scales d_j of the solve's balanced
//! kernel and is normalised to Σ_j d_j K w_j = 1 (all the light scattered toward
//! μ comes from some stream), so that toward a stream it is the solve's row.
//! The boundaries are the solve's:
//!
//! * bottom (μ < 0): the Lambertian floor's ρ/π (E_d + μ₀ E_s) for m = 0, or
//!   nothing at the bottom of the deep extension;
//! * top (μ > 0): the sky transmitted at μ (its Fourier coefficients at the
//!   in-cone streams, linear in the air's zenith cosine cos θ_a between them,
//!   zero at the cone's edge where the transmittance vanishes) plus R(μ) times
//!   the up-welling radiance at −μ from the same integration; beyond the cone
//!   R = 1 (total internal reflection).
//!
//! The sun's single scattering is not in S: it is added with the whole phase
//! function ([`BandField::single_scatter_column`]), also where the surface
//! reflects it back down, so that the δ-M phase function's N moments never
//! carry it (Nakajima & Tanaka 1988's TMS, here at every direction).

use crate::legendre::normalized_legendre;
use crate::solver::{characteristic, sun_path_integral, BandField};

/// Per mode and node the streams' projections on the Legendre functions,
/// c_l = Σ_j w_j Λ_l^m(μ_j) L^m_j, shared by every direction of one field.
#[derive(Debug, Clone)]
pub struct Projections {
    /// `[m][node][l]` over every node (with the deep extension); for m = 0 unused
    /// (the layers' balanced projections below).
    proj: Vec<Vec<Vec<f64>>>,
    /// m = 0 per layer, with the layer's Sinkhorn scales d_j (as the solve's kernel):
    /// Σ_j d_j w_j Λ_l(μ_j) L_j at the layer's top and bottom node, and Σ_j d_j w_j Λ_l(μ_j).
    balanced: Vec<[Vec<f64>; 3]>,
    /// Σ_j 2 μ_j w_j L^0_j at the last node: the floor's diffuse E_d/π.
    floor_ed_over_pi: f64,
}

impl Projections {
    pub fn new(field: &BandField) -> Self {
        let n = field.streams.mu.len();
        let nn = 2 * n;
        let mu_s: Vec<f64> = (0..nn).map(|j| if j < n { field.streams.mu[j] } else { -field.streams.mu[j - n] }).collect();
        let w_s: Vec<f64> = (0..nn).map(|j| field.streams.weight[j % n]).collect();
        let k_all = field.node_count();
        let proj = (0..field.radiance.len())
            .map(|m| {
                let lam: Vec<Vec<f64>> = mu_s.iter().map(|&u| normalized_legendre(m, nn - 1, u)).collect();
                if m == 0 {
                    return Vec::new();
                }
                (0..k_all)
                    .map(|k| {
                        let v = field.stream_values(m, k);
                        let mut c = vec![0.0; nn];
                        for j in 0..nn {
                            let wv = w_s[j] * v[j];
                            for l in m..nn {
                                c[l] += wv * lam[j][l];
                            }
                        }
                        c
                    })
                    .collect()
            })
            .collect();
        let lam0: Vec<Vec<f64>> = mu_s.iter().map(|&u| normalized_legendre(0, nn - 1, u)).collect();
        let balanced = (0..k_all - 1)
            .map(|k| {
                let d = field.balance.get(k).map_or(&[][..], |b| &b.d[..]);
                let (top, bottom) = (field.stream_values(0, k), field.stream_values(0, k + 1));
                let mut out = [vec![0.0; nn], vec![0.0; nn], vec![0.0; nn]];
                for j in 0..nn {
                    let dw = d.get(j).copied().unwrap_or(1.0) * w_s[j];
                    for l in 0..nn {
                        let v = dw * lam0[j][l];
                        out[0][l] += v * top[j];
                        out[1][l] += v * bottom[j];
                        out[2][l] += v;
                    }
                }
                out
            })
            .collect();
        let last = field.stream_values(0, k_all - 1);
        let floor_ed_over_pi = (0..n).map(|j| 2.0 * field.streams.mu[j] * field.streams.weight[j] * last[j]).sum();
        Self { proj, balanced, floor_ed_over_pi }
    }
}

/// Which single scattering of the sun the integration carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SunSource {
    /// None: the caller adds it with the whole phase function (the corrected radiance).
    Exact,
    /// The δ-M phase function's N moments and the solved modes, as the solve
    /// carries it (the uncorrected δ-M problem, what DISORT without its
    /// intensity correction computes).
    DeltaM,
}

impl BandField {
    /// L^m at every node (with the deep extension) toward the signed cosine μ
    /// (|μ| ≥ 10⁻⁴), `[m][node]`, without the sun's single scattering for
    /// [`SunSource::Exact`].
    pub(crate) fn mode_columns(&self, p: &Projections, mu: f64, sun_source: SunSource) -> Vec<Vec<f64>> {
        self.mode_columns_over(p, mu, sun_source, None)
    }

    /// [`Self::mode_columns`], a down direction given its up-welling columns at −μ
    /// (`up`, from an earlier call) instead of integrating them again.
    pub(crate) fn mode_columns_over(&self, p: &Projections, mu: f64, sun_source: SunSource, up: Option<&[Vec<f64>]>) -> Vec<Vec<f64>> {
        let own_up;
        let up = match (mu > 0.0, up) {
            (false, _) => None,
            (true, Some(up)) => Some(up),
            (true, None) => {
                own_up = self.mode_columns_over(p, -mu, sun_source, None);
                Some(&own_up[..])
            }
        };
        let nn = 2 * self.streams.mu.len();
        let z = self.node_depths();
        let k_all = z.len();
        let mu0 = self.sun_cos;
        let (layers, beam) = self.layers();
        let abs_mu = mu.abs();
        // Each layer's transfer along μ (the same for every mode).
        let transfers: Vec<(f64, f64, f64, f64)> = (0..k_all - 1)
            .map(|k| {
                let (sc, _) = &layers[k];
                let d = z[k + 1] - z[k];
                let (e, w0, w1) = characteristic(sc.c * d / abs_mu);
                let (w0, w1) = if sc.c > 0.0 { (w0 / sc.c, w1 / sc.c) } else { (0.5 * d / abs_mu, 0.5 * d / abs_mu) };
                (e, w0, w1, sun_path_integral(sc.c, d, mu, mu0))
            })
            .collect();
        (0..self.radiance.len())
            .map(|m| {
                let lam = normalized_legendre(m, nn - 1, mu);
                let lam0 = normalized_legendre(m, nn - 1, mu0);
                let proj = &p.proj[m];
                let mut out = vec![0.0; k_all];
                // Each layer's source at its two ends, S = b̃ K(μ, ·) L(node).
                let source = |k: usize| -> (f64, f64, f64) {
                    let (sc, chi) = &layers[k];
                    if !self.scattering() || sc.b <= 0.0 {
                        return (0.0, 0.0, 0.0);
                    }
                    let (mut top, mut bottom, mut norm, mut s_sun) = (0.0, 0.0, 0.0, 0.0);
                    // m = 0: the layer's balanced kernel, normalised as the solve's rows are
                    // (Σ_j d_j K(μ, μ_j) w_j → 1), so that toward a stream it is the solve's row.
                    let (c_top, c_bottom) = if m == 0 { (&p.balanced[k][0], &p.balanced[k][1]) } else { (&proj[k], &proj[k + 1]) };
                    for l in m..nn {
                        let coef = (2 * l + 1) as f64 * chi[l] * lam[l];
                        top += coef * c_top[l];
                        bottom += coef * c_bottom[l];
                        if m == 0 {
                            norm += coef * p.balanced[k][2][l];
                        }
                        s_sun += coef * lam0[l];
                    }
                    let scale = if m == 0 { if norm > 0.0 { sc.b / norm } else { 0.0 } } else { 0.5 * sc.b };
                    let s_sun = if sun_source == SunSource::DeltaM {
                        let total = if m == 0 { self.balance.get(k).map_or(1.0, |b| b.sun_total) } else { 1.0 };
                        (if m == 0 { 1.0 } else { 2.0 }) * s_sun / (4.0 * std::f64::consts::PI) * sc.b / total
                    } else {
                        0.0
                    };
                    (scale * top, scale * bottom, s_sun)
                };
                if mu < 0.0 {
                    if m == 0 {
                        out[k_all - 1] = self.floor_albedo() * (p.floor_ed_over_pi + mu0 * beam[k_all - 1] / std::f64::consts::PI);
                    }
                    for k in (0..k_all - 1).rev() {
                        let (s_top, s_bottom, sun) = source(k);
                        let (e, w0, w1, q) = transfers[k];
                        out[k] = e * out[k + 1] + w0 * s_bottom + w1 * s_top + sun * beam[k + 1] * q;
                    }
                } else {
                    let up = up.expect("the up-welling columns of a down direction");
                    out[0] = self.sky_at(m, mu) + self.surface_reflectance(mu) * up[m][0];
                    for k in 0..k_all - 1 {
                        let (s_top, s_bottom, sun) = source(k);
                        let (e, w0, w1, q) = transfers[k];
                        out[k + 1] = e * out[k] + w0 * s_top + w1 * s_bottom + sun * beam[k] * q;
                    }
                }
                out
            })
            .collect()
    }

    /// The diffuse radiance at every column node toward (μ, φ) from the mode
    /// columns of μ: Σ_m cos mφ L^m, plus the sun's single scattering with the
    /// whole phase function and, going down, its reflection by the surface.
    pub(crate) fn assemble(&self, columns: &[Vec<f64>], mu: f64, phi: f64) -> Vec<f64> {
        let k_col = self.depth_m.len();
        let cos_m: Vec<f64> = (0..columns.len()).map(|m| (m as f64 * phi).cos()).collect();
        let mut out: Vec<f64> = (0..k_col).map(|k| columns.iter().zip(&cos_m).map(|(c, w)| w * c[k]).sum()).collect();
        let ss = self.single_scatter_column(mu, phi);
        for (o, s) in out.iter_mut().zip(&ss) {
            *o += s;
        }
        if mu > 0.0 {
            let r = self.surface_reflectance(mu);
            if r > 0.0 {
                let top = r * self.single_scatter_column(-mu, phi)[0];
                let (layers, _) = self.layers();
                let z = self.node_depths();
                let mut t = 1.0;
                for k in 0..k_col {
                    if k > 0 {
                        t *= (-layers[k - 1].0.c * (z[k] - z[k - 1]) / mu).exp();
                    }
                    out[k] += top * t;
                }
            }
        }
        out
    }

    /// The diffuse radiance at every column node propagating toward (μ, φ):
    /// the streams' source integrated along the direction, the sun's single
    /// scattering exact.
    pub fn radiance_column(&self, mu: f64, phi: f64) -> Vec<f64> {
        self.radiance_columns(&[(mu, phi)]).remove(0)
    }

    /// [`Self::radiance_column`] for several directions (μ, φ), the streams'
    /// projections shared: `[direction][node]`.
    pub fn radiance_columns(&self, directions: &[(f64, f64)]) -> Vec<Vec<f64>> {
        let p = self.projections();
        directions
            .iter()
            .map(|&(mu, phi)| {
                let mu = user_cosine(mu);
                self.assemble(&self.mode_columns(p, mu, SunSource::Exact), mu, phi)
            })
            .collect()
    }

    /// The streams' projections, built once per field.
    pub(crate) fn projections(&self) -> &Projections {
        self.projections.get_or_init(|| Projections::new(self))
    }

    /// The diffuse radiance at node k propagating toward (μ, φ) ([`Self::radiance_column`]).
    pub fn radiance(&self, k: usize, mu: f64, phi: f64) -> f64 {
        self.radiance_column(mu, phi)[k]
    }

    /// The δ-M problem's own radiance at node k toward (μ, φ), the sun's single
    /// scattering as the solve carries it (no TMS correction): at a stream's
    /// cosine, the stream's solved value.
    pub fn uncorrected_radiance(&self, k: usize, mu: f64, phi: f64) -> f64 {
        let mu = user_cosine(mu);
        let columns = self.mode_columns(self.projections(), mu, SunSource::DeltaM);
        columns.iter().enumerate().map(|(m, c)| (m as f64 * phi).cos() * c[k]).sum()
    }
}

/// A direction's cosine kept off the horizon (|μ| ≥ 10⁻⁴: 0.006° from it), the sign kept (0 counts as down).
pub(crate) fn user_cosine(mu: f64) -> f64 {
    let mu = mu.clamp(-1.0, 1.0);
    if mu.abs() < 1e-4 {
        if mu < 0.0 { -1e-4 } else { 1e-4 }
    } else {
        mu
    }
}
