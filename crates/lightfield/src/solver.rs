//! Discrete ordinates in a plane-parallel, vertically layered water column,
//! one azimuthal Fourier mode and one band at a time.
//!
//! Directions are propagation directions: μ = cos of the angle from straight
//! down (μ > 0 travels down), φ the azimuth from the refracted sun's
//! propagation azimuth. The radiance L(z, μ, φ) = Σ_m L^m(z, μ) cos mφ of
//! everything but the unscattered sun beam obeys
//!
//!   μ dL/dz = −c̃ L + b̃ ∫ p̃ L dω′ + b̃ p̃(Θ₀) E_s e^{−τ̃(z)/μ₀}
//!
//! with the δ-M scaled medium (Wiscombe 1977): of the scattering b′ that the
//! renderer keeps off the ray (b_w + (1 − F) b_p, `render.forward_scatter_deg`)
//! the share f = χ_N (the first Legendre moment the N streams cannot carry) is
//! put back on the ray: c̃ = c′ − f b′, b̃ = (1 − f) b′, χ̃_l = (χ_l − f)/(1 − f).
//! The sun's beam is the δ-M beam e^{−τ̃/μ₀} (the renderer attenuates its sun
//! beam by the same τ̃).
//!
//! Depth: between nodes each layer is homogeneous (the mean of its ends);
//! along a stream the transfer across a layer is integrated exactly for a
//! source linear in path length ("linear characteristics": positive and stable
//! for any optical thickness), and exactly for the sun's exponential source.
//! The nodes' unknowns form a block-tridiagonal system (one block row per node:
//! the down-streams' equations of the layer above, the up-streams' of the layer
//! below, the boundary conditions at the ends), solved directly by block
//! elimination with LU blocks. Top: the sky transmitted through a flat surface
//! plus the up-welling light it reflects (Fresnel, total reflection outside
//! Snell's cone); bottom: a Lambertian floor, or deep water (the column
//! continued with the deepest layer's optics until it is opaque).

use crate::legendre::normalized_legendre;
use crate::linalg::Lu;
use crate::quadrature::Streams;

/// The water column of one band on its depth nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Node depths [m], increasing, the first at the surface (0).
    pub depth_m: Vec<f64>,
    /// Absorption a [1/m] per node.
    pub a_per_m: Vec<f64>,
    /// Water scattering b_w [1/m] per node.
    pub b_water_per_m: Vec<f64>,
    /// Particle scattering kept off the ray, (1 − F) b_p [1/m], per node.
    pub b_particle_per_m: Vec<f64>,
}

/// Legendre moments χ_0 … χ_N of the two phase functions (the particles' beyond the forward cut).
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMoments {
    pub particle: Vec<f64>,
    pub water: Vec<f64>,
    /// The functions themselves, for the exact single scattering of the sun
    /// (the exact single scattering of [`BandField::single_scatter_column`]).
    pub exact: std::sync::Arc<ExactPhase>,
}

/// The particle phase function beyond the forward cut (renormalised) and the
/// water's, tabulated at Θ = θ_cut + (π − θ_cut) u², u = i/(n − 1) [1/sr].
#[derive(Debug, Clone, PartialEq)]
pub struct ExactPhase {
    pub theta_cut_rad: f64,
    pub particle: Vec<f64>,
    pub water: Vec<f64>,
}

impl ExactPhase {
    /// (p_p′, p_w) at cos Θ (p_p′ = 0 inside the cut: that light stays on the ray).
    pub fn eval(&self, cos_theta: f64) -> (f64, f64) {
        let theta = cos_theta.clamp(-1.0, 1.0).acos();
        let n = self.particle.len();
        let lookup = |t: &[f64], th: f64| {
            let u = ((th - self.theta_cut_rad) / (std::f64::consts::PI - self.theta_cut_rad)).clamp(0.0, 1.0).sqrt() * (n - 1) as f64;
            let i = (u.floor() as usize).min(n - 2);
            let f = u - i as f64;
            t[i] + f * (t[i + 1] - t[i])
        };
        let pp = if theta < self.theta_cut_rad { 0.0 } else { lookup(&self.particle, theta) };
        // The water's function has no cut: its own table from Θ = 0.
        let nw = self.water.len();
        let uw = (theta / std::f64::consts::PI).sqrt() * (nw - 1) as f64;
        let iw = (uw.floor() as usize).min(nw - 2);
        let pw = self.water[iw] + (uw - iw as f64) * (self.water[iw + 1] - self.water[iw]);
        (pp, pw)
    }
}

/// The boundaries of one band.
pub struct Boundary {
    /// Water index (Snell's cone, the surface's reflectance from below).
    pub ior: f64,
    /// cos θ_w of the refracted sun beam (from straight down).
    pub sun_cos: f64,
    /// Its beam-normal irradiance just below a flat surface [W/(m²·nm)].
    pub sun_beam: f64,
    /// Fourier coefficients of the sky radiance just below the surface, `[mode][down stream]`
    /// (zero outside Snell's cone): see [`crate::sky_fourier`].
    pub sky: Vec<Vec<f64>>,
    /// Lambertian floor albedo at the last node, or `None` for deep water below it.
    pub floor_albedo: Option<f64>,
}

/// Solver resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Streams per hemisphere (N/2; half of them inside Snell's cone).
    pub streams_per_hemisphere: usize,
    /// Azimuthal Fourier modes m = 0 … modes − 1.
    pub modes: usize,
    /// Multiple scattering: false keeps the field to the unscattered sky (its
    /// single scattering still comes from [`BandField::source`]); the floor and the
    /// surface then reflect nothing back (that would be a second event).
    pub scattering: bool,
}

/// The default streams per hemisphere and azimuthal modes (docs/light_field.md:
/// resolution). Fewer modes than streams per hemisphere ring in azimuth near a
/// peaked phase function's beam (16 / 12: 4.8% off converged DISORT 43° from the
/// beam in turbid Petzold water; 32 / 24: 3.8%), and fewer streams miss the path
/// tracer near the horizon and the edge of Snell's cone (16 / 12 by +3% at 5 m
/// just below the horizon; 24 / 24 by −2.1…−2.5% at 10 m, 60° from straight down,
/// on two of three seeds). 32 / 32 is within 0.8% of DISORT beyond the aureole and
/// within the 2%-or-3σ bar of the path tracer on three seeds.
pub const DEFAULT_STREAMS_PER_HEMISPHERE: usize = 32;
pub const DEFAULT_MODES: usize = 32;

impl Default for Settings {
    fn default() -> Self {
        Self { streams_per_hemisphere: DEFAULT_STREAMS_PER_HEMISPHERE, modes: DEFAULT_MODES, scattering: true }
    }
}

/// The optics of one node or layer after δ-M scaling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scaled {
    pub(crate) c: f64,
    pub(crate) b: f64,
    /// f b′: the scattering put back on the ray [1/m].
    pub(crate) forward: f64,
}

/// The solution of one band: L^m at every node and stream.
#[derive(Debug, Clone)]
pub struct BandField {
    pub streams: Streams,
    pub depth_m: Vec<f64>,
    /// `radiance[m][node][s]`, s < n down-streams (μ = streams.mu[s]), s ≥ n up-streams (μ = −streams.mu[s − n]).
    pub radiance: Vec<Vec<Vec<f64>>>,
    /// δ-M scaled phase moments χ̃_l per node (l < N), b̃ and f b′ per node.
    chi: Vec<Vec<f64>>,
    b_scaled: Vec<f64>,
    forward: Vec<f64>,
    /// ∫₀^z f b′ dz′ per node: the δ-M beam's optical depth is τ′ − this.
    pub forward_depth: Vec<f64>,
    /// The δ-M sun beam's beam-normal irradiance per node [W/(m²·nm)].
    pub sun_beam: Vec<f64>,
    pub sun_cos: f64,
    scattering: bool,
    /// The streams' radiance below the column (the deep extension), `[m][node − column nodes][s]`.
    deep: Vec<Vec<Vec<f64>>>,
    /// Per layer the m = 0 kernel's balance (the radiance toward any direction uses it).
    pub(crate) balance: Vec<Balance>,
    /// The streams' Legendre projections, built on first use ([`crate::user_angles`]).
    pub(crate) projections: std::sync::OnceLock<crate::user_angles::Projections>,
    /// The boundaries as the solve had them: the sky's Fourier coefficients at
    /// the down streams `[m][s]`, the water's index, the floor's albedo (0 for
    /// deep water or without multiple scattering).
    sky: Vec<Vec<f64>>,
    ior: f64,
    albedo: f64,
    /// For the single-scattering correction: all nodes (with the deep extension)
    /// and per layer the exact (c′, b′, b_w) and δ-M (c̃, b̃, χ̃) optics; the exact
    /// beam per node; the phase functions; the number of Fourier modes solved.
    ss: std::sync::Arc<SingleScatter>,
}

/// The layers and the beam the solve used: what the radiance toward any direction
/// ([`crate::user_angles`]) and the sun's exact single scattering
/// ([`BandField::single_scatter_column`]) integrate through.
#[derive(Debug)]
struct SingleScatter {
    z: Vec<f64>,
    /// Per layer: c′, b′, b_w / b′ (b′ p is the TMS source).
    exact: Vec<[f64; 3]>,
    /// Per layer: c̃, b̃ and χ̃.
    scaled: Vec<(Scaled, Vec<f64>)>,
    /// Beam-normal irradiance of the δ-M beam per node.
    beam_scaled: Vec<f64>,
    phase: std::sync::Arc<ExactPhase>,
    active: bool,
}

fn scaled(a: f64, bw: f64, bp: f64, mom: &PhaseMoments, n_total: usize, delta_m: bool) -> (Scaled, Vec<f64>) {
    let b = bw + bp;
    let chi: Vec<f64> = (0..=n_total).map(|l| if b > 0.0 { (bw * mom.water[l] + bp * mom.particle[l]) / b } else { [1.0, 0.0][l.min(1)] }).collect();
    let f = if delta_m { chi[n_total].clamp(0.0, 0.999) } else { 0.0 };
    let chi_s = chi[..n_total].iter().map(|x| (x - f) / (1.0 - f)).collect();
    (Scaled { c: a + b - f * b, b: (1.0 - f) * b, forward: f * b }, chi_s)
}

/// e^{−x} and the linear-characteristic weights (w₀, w₁)·c of a layer of optical path x.
pub(crate) fn characteristic(x: f64) -> (f64, f64, f64) {
    let e = (-x).exp();
    if x < 1e-4 {
        // Series of (1 − e)/x = 1 − x/2 + x²/6.
        let w1 = x * (0.5 - x / 6.0);
        let w0 = x * (0.5 - x / 3.0);
        (e, w0, w1)
    } else {
        let q = (1.0 - e) / x;
        (e, q - e, 1.0 - q)
    }
}

/// ∫₀^T e^{−c(μ/μ₀) s} e^{−c(T − s)} ds for a stream of signed cosine μ, T = Δ/|μ|.
pub(crate) fn sun_path_integral(c: f64, delta: f64, mu: f64, mu0: f64) -> f64 {
    let t = delta / mu.abs();
    let alpha = c * (1.0 - mu / mu0);
    let decay = (-c * t).exp();
    if (alpha * t).abs() < 1e-8 {
        decay * t * (1.0 + 0.5 * alpha * t)
    } else {
        ((-c * t * mu / mu0).exp() - decay) / alpha
    }
}

/// Solves one band.
pub fn solve_band(column: &Column, moments: &PhaseMoments, boundary: &Boundary, settings: &Settings) -> BandField {
    let n = settings.streams_per_hemisphere;
    let nn = 2 * n;
    let mu_c = (1.0 - 1.0 / (boundary.ior * boundary.ior)).sqrt();
    let streams = Streams::new(n, mu_c);
    let mu0 = boundary.sun_cos;
    let delta_m = settings.scattering;

    // The nodes, continued below the column for deep water.
    let mut z = column.depth_m.clone();
    let mut a = column.a_per_m.clone();
    let mut bw = column.b_water_per_m.clone();
    let mut bp = column.b_particle_per_m.clone();
    let k_col = z.len();
    if boundary.floor_albedo.is_none() {
        let last = k_col - 1;
        let c_last = a[last] + bw[last] + bp[last];
        let mut dz = (z[last] - z[last.saturating_sub(1)]).max(1e-3);
        let mut extra = 0.0;
        while c_last * extra < 60.0 && z.len() < k_col + 60 {
            dz *= 1.5;
            extra += dz;
            z.push(z[last] + extra);
            a.push(a[last]);
            bw.push(bw[last]);
            bp.push(bp[last]);
        }
    }
    let k_all = z.len();

    // Per node and per layer, the scaled optics.
    // The nodes' optics are always δ-M scaled: the in-scattering of BandField::source
    // splits the phase function the same way whether or not the field scatters again.
    let node: Vec<(Scaled, Vec<f64>)> = (0..k_all).map(|k| scaled(a[k], bw[k], bp[k], moments, nn, true)).collect();
    let layer: Vec<(Scaled, Vec<f64>)> = (0..k_all - 1)
        .map(|k| scaled(0.5 * (a[k] + a[k + 1]), 0.5 * (bw[k] + bw[k + 1]), 0.5 * (bp[k] + bp[k + 1]), moments, nn, delta_m))
        .collect();
    // The δ-M beam: τ̃ at the nodes (trapezoid of the layers' c̃ = their mean).
    let mut tau_s = vec![0.0; k_all];
    let mut fwd_depth = vec![0.0; k_all];
    for k in 1..k_all {
        let d = z[k] - z[k - 1];
        tau_s[k] = tau_s[k - 1] + layer[k - 1].0.c * d;
        fwd_depth[k] = fwd_depth[k - 1] + layer[k - 1].0.forward * d;
    }
    let beam: Vec<f64> = tau_s.iter().map(|t| boundary.sun_beam * (-t / mu0).exp()).collect();
    // The exact medium (no δ-M) per layer.
    let exact: Vec<[f64; 3]> = (0..k_all - 1)
        .map(|k| {
            let (aa, w, p) = (0.5 * (a[k] + a[k + 1]), 0.5 * (bw[k] + bw[k + 1]), 0.5 * (bp[k] + bp[k + 1]));
            [aa + w + p, w + p, if w + p > 0.0 { w / (w + p) } else { 1.0 }]
        })
        .collect();
    let ss = std::sync::Arc::new(SingleScatter {
        z: z.clone(),
        exact,
        scaled: layer.clone(),
        beam_scaled: beam.clone(),
        phase: moments.exact.clone(),
        active: settings.scattering,
    });

    // Stream cosines, signed: down 0..n, up n..2n.
    let mu_s: Vec<f64> = (0..nn).map(|s| if s < n { streams.mu[s] } else { -streams.mu[s - n] }).collect();
    let w_s: Vec<f64> = (0..nn).map(|s| streams.weight[s % n]).collect();
    let refl: Vec<f64> = streams.mu.iter().map(|&m| if settings.scattering { undersea_optics::fresnel::reflectance(m, boundary.ior, 1.0) } else { 0.0 }).collect();
    let albedo = if settings.scattering { boundary.floor_albedo.unwrap_or(0.0) } else { 0.0 };

    let ctx = ModeContext { n, streams: &streams, mu_s: &mu_s, w_s: &w_s, refl: &refl, albedo, mu0, z: &z, layer: &layer, beam: &beam, sky: &boundary.sky, scattering: settings.scattering };
    let radiance: Vec<(Vec<Vec<f64>>, Vec<Balance>)> = {
        use rayon::prelude::*;
        (0..settings.modes).into_par_iter().map(|m| ctx.solve(m)).collect::<Vec<_>>()
    };
    let mut balance = Vec::new();
    let (radiance, deep): (Vec<_>, Vec<_>) = radiance.into_iter().map(|(mut x, b)| {
        if !b.is_empty() {
            balance = b;
        }
        let deep = x.split_off(k_col);
        (x, deep)
    }).unzip();
    BandField {
        streams: streams.clone(),
        depth_m: column.depth_m.clone(),
        radiance,
        chi: node[..k_col].iter().map(|(_, c)| c.clone()).collect(),
        b_scaled: node[..k_col].iter().map(|(s, _)| s.b).collect(),
        forward: node[..k_col].iter().map(|(s, _)| s.forward).collect(),
        forward_depth: fwd_depth[..k_col].to_vec(),
        sun_beam: beam[..k_col].to_vec(),
        sun_cos: mu0,
        scattering: settings.scattering,
        deep,
        balance,
        projections: std::sync::OnceLock::new(),
        sky: boundary.sky.clone(),
        ior: boundary.ior,
        albedo,
        ss,
    }
}

/// What every mode's solve shares.
struct ModeContext<'a> {
    n: usize,
    streams: &'a Streams,
    mu_s: &'a [f64],
    w_s: &'a [f64],
    refl: &'a [f64],
    albedo: f64,
    mu0: f64,
    z: &'a [f64],
    layer: &'a [(Scaled, Vec<f64>)],
    beam: &'a [f64],
    sky: &'a [Vec<f64>],
    scattering: bool,
}

/// b̃ K^m(μ_i, μ_j) w_j (row-major, N×N) and the sun's b̃ p̃^m(μ_i, μ₀) per stream for one layer.
/// The m = 0 kernel's balance of one layer: the Sinkhorn scales d_j and the sun source's
/// normalisation (ones and 1 where the layer does not scatter), for the radiance toward
/// any direction to use the same kernel ([`crate::user_angles`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Balance {
    pub(crate) d: Vec<f64>,
    pub(crate) sun_total: f64,
}

fn mode_kernel(m: usize, sc: &Scaled, chi: &[f64], lam: &[Vec<f64>], lam0: &[f64], w_s: &[f64], scattering: bool) -> (Vec<f64>, Vec<f64>, Balance) {
    let nn = lam.len();
    let mut k = vec![0.0; nn * nn];
    let mut sun = vec![0.0; nn];
    let mut balance = Balance { d: vec![1.0; nn], sun_total: 1.0 };
    if !scattering || sc.b <= 0.0 || m >= nn {
        return (k, sun, balance);
    }
    let coef: Vec<f64> = (0..nn).map(|l| if l < m { 0.0 } else { (2 * l + 1) as f64 * chi[l] }).collect();
    // Up stream n + i is down stream i mirrored, and Λ_l^m(−μ) = (−1)^{l+m} Λ_l^m(μ):
    // the sums over even and odd l + m of the down streams give all four quarters.
    let n = nn / 2;
    for i in 0..n {
        for j in 0..n {
            let (mut even, mut odd) = (0.0, 0.0);
            for l in m..nn {
                let t = coef[l] * lam[i][l] * lam[j][l];
                if (l + m) % 2 == 0 {
                    even += t;
                } else {
                    odd += t;
                }
            }
            let (same, mirrored) = (0.5 * (even + odd), 0.5 * (even - odd));
            k[i * nn + j] = same * w_s[j];
            k[(n + i) * nn + n + j] = same * w_s[n + j];
            k[i * nn + n + j] = mirrored * w_s[n + j];
            k[(n + i) * nn + j] = mirrored * w_s[j];
        }
    }
    for i in 0..nn {
        let mut s = 0.0;
        for l in m..nn {
            s += coef[l] * lam[i][l] * lam0[l];
        }
        sun[i] = if m == 0 { 1.0 } else { 2.0 } * s / (4.0 * std::f64::consts::PI) * sc.b;
    }
    if m == 0 {
        // The split quadrature is not exact for every P_l: balance the kernel
        // symmetrically (Sinkhorn) so that every row and column conserves energy,
        // Σ_j K_ij w_j = Σ_i w_i K_ij = χ̃_0 = 1, and scale the sun's source so that
        // all of the beam's scattered light enters the streams (2π Σ_i w_i p_i = 1).
        let mut d = vec![1.0; nn];
        for _ in 0..100 {
            let mut worst: f64 = 0.0;
            for i in 0..nn {
                let r: f64 = d[i] * (0..nn).map(|j| k[i * nn + j] * d[j]).sum::<f64>();
                if r > 0.0 {
                    d[i] /= r.sqrt();
                    worst = worst.max((r - 1.0).abs());
                }
            }
            if worst < 1e-13 {
                break;
            }
        }
        for i in 0..nn {
            for j in 0..nn {
                k[i * nn + j] *= d[i] * d[j];
            }
        }
        let total: f64 = (0..nn).map(|i| std::f64::consts::TAU * w_s[i] * sun[i]).sum::<f64>() / sc.b;
        if total > 0.0 {
            for v in sun.iter_mut() {
                *v /= total;
            }
            balance.sun_total = total;
        }
        balance.d = d;
    }
    for v in k.iter_mut() {
        *v *= sc.b;
    }
    (k, sun, balance)
}

impl ModeContext<'_> {
    /// L^m at every node and stream, and per layer the kernel's balance (m = 0; empty otherwise).
    fn solve(&self, m: usize) -> (Vec<Vec<f64>>, Vec<Balance>) {
        let n = self.n;
        let nn = 2 * n;
        let k_all = self.z.len();
        let lam: Vec<Vec<f64>> = self.mu_s.iter().map(|&u| normalized_legendre(m, nn - 1, u)).collect();
        let lam0 = normalized_legendre(m, nn - 1, self.mu0);
        // Block rows A_k x_{k−1} + B_k x_k + C_k x_{k+1} = r_k.
        let mut am = vec![vec![0.0; nn * nn]; k_all];
        let mut bm = vec![vec![0.0; nn * nn]; k_all];
        let mut cm = vec![vec![0.0; nn * nn]; k_all];
        let mut r = vec![vec![0.0; nn]; k_all];
        // Top: the transmitted sky plus the surface's reflection of the up-welling light.
        for i in 0..n {
            bm[0][i * nn + i] = 1.0;
            bm[0][i * nn + n + i] = -self.refl[i];
            r[0][i] = self.sky.get(m).map_or(0.0, |v| v[i]);
        }
        let mut kernel: Option<(usize, (Vec<f64>, Vec<f64>, Balance))> = None;
        let mut balances = Vec::new();
        for k in 0..k_all - 1 {
            let (sc, chi) = &self.layer[k];
            // Equal layers (a uniform column, the deep extension) share their kernel.
            if !matches!(&kernel, Some((prev, _)) if self.layer[*prev] == self.layer[k]) {
                kernel = Some((k, mode_kernel(m, sc, chi, &lam, &lam0, self.w_s, self.scattering)));
            }
            let (kw, sun, balance) = &kernel.as_ref().expect("the layer's kernel").1;
            if m == 0 {
                balances.push(balance.clone());
            }
            let d = self.z[k + 1] - self.z[k];
            for i in 0..n {
                let mu = self.streams.mu[i];
                let (e, w0, w1) = characteristic(sc.c * d / mu);
                let (w0, w1) = if sc.c > 0.0 { (w0 / sc.c, w1 / sc.c) } else { (0.5 * d / mu, 0.5 * d / mu) };
                // Down stream i (row i of block k + 1): x_{k+1} − e x_k − w0 S_k − w1 S_{k+1} = Q.
                let (a1, b1) = (&mut am[k + 1], &mut bm[k + 1]);
                a1[i * nn + i] -= e;
                b1[i * nn + i] += 1.0;
                for j in 0..nn {
                    a1[i * nn + j] -= w0 * kw[i * nn + j];
                    b1[i * nn + j] -= w1 * kw[i * nn + j];
                }
                r[k + 1][i] = sun[i] * self.beam[k] * sun_path_integral(sc.c, d, self.mu_s[i], self.mu0);
                // Up stream n + i (row n + i of block k): x_k − e x_{k+1} − w0 S_{k+1} − w1 S_k = Q.
                let row = n + i;
                let (b0, c0) = (&mut bm[k], &mut cm[k]);
                b0[row * nn + row] += 1.0;
                c0[row * nn + row] -= e;
                for j in 0..nn {
                    c0[row * nn + j] -= w0 * kw[row * nn + j];
                    b0[row * nn + j] -= w1 * kw[row * nn + j];
                }
                r[k][row] = sun[row] * self.beam[k + 1] * sun_path_integral(sc.c, d, self.mu_s[row], self.mu0);
            }
        }
        // Bottom: the Lambertian floor reflects the down-welling diffuse light and the beam.
        let kb = k_all - 1;
        for i in 0..n {
            let row = n + i;
            bm[kb][row * nn + row] = 1.0;
            if m == 0 && self.albedo > 0.0 {
                for j in 0..n {
                    bm[kb][row * nn + j] -= 2.0 * self.albedo * self.streams.mu[j] * self.streams.weight[j];
                }
                r[kb][row] = self.albedo / std::f64::consts::PI * self.mu0 * self.beam[kb];
            }
        }
        // Block elimination with the structure of the rows: A_k is non-zero in its
        // down rows only and C_k in its up rows only. Forward:
        //   B'_0 = B_0, r'_0 = r_0;  Y_{k+1} = A_{k+1} B'_k⁻¹ (n rows, solved from the left),
        //   B'_{k+1} = B_{k+1} − Y_{k+1} C_k,  r'_{k+1} = r_{k+1} − Y_{k+1} r'_k;
        // back: x_k = B'_k⁻¹ (r'_k − C_k x_{k+1}). Forming B'⁻¹ C (the textbook G_k)
        // would solve for 2n right-hand sides and multiply by all of A's 2n columns.
        let mut lus: Vec<Lu> = Vec::with_capacity(k_all);
        let mut b = std::mem::take(&mut bm[0]);
        for k in 0..k_all {
            let lu = Lu::new(b, nn);
            if k + 1 < k_all {
                let y = lu.solve_left(&am[k + 1][..n * nn], n);
                b = std::mem::take(&mut bm[k + 1]);
                let c = &cm[k];
                let (done, rest) = r.split_at_mut(k + 1);
                let (rk, rnext) = (&done[k], &mut rest[0]);
                for i in 0..n {
                    let yi = &y[i * nn..(i + 1) * nn];
                    rnext[i] -= yi.iter().zip(rk.iter()).map(|(a, b)| a * b).sum::<f64>();
                    let brow = &mut b[i * nn..(i + 1) * nn];
                    for l in n..nn {
                        let f = yi[l];
                        if f != 0.0 {
                            for (x, c) in brow.iter_mut().zip(&c[l * nn..(l + 1) * nn]) {
                                *x -= f * c;
                            }
                        }
                    }
                }
            } else {
                b = Vec::new();
            }
            lus.push(lu);
        }
        let mut x = vec![vec![0.0; nn]; k_all];
        for k in (0..k_all).rev() {
            let mut v = std::mem::take(&mut r[k]);
            if k + 1 < k_all {
                let (c, next) = (&cm[k], &x[k + 1]);
                for i in n..nn {
                    v[i] -= c[i * nn..(i + 1) * nn].iter().zip(next.iter()).map(|(a, b)| a * b).sum::<f64>();
                }
            }
            lus[k].solve(&mut v);
            x[k] = v;
        }
        (x, balances)
    }
}

/// Irradiances of the diffuse field at one node [W/(m²·nm)].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Irradiance {
    /// Planar down-welling irradiance of the diffuse light (without the sun beam).
    pub down: f64,
    /// Planar up-welling irradiance.
    pub up: f64,
    /// Scalar irradiance of the diffuse light.
    pub scalar: f64,
}

impl BandField {
    fn half(&self) -> usize {
        self.streams.len()
    }

    /// Column nodes and the nodes of the deep extension below them.
    pub(crate) fn node_count(&self) -> usize {
        self.ss.z.len()
    }

    /// Depths [m] of every node (with the deep extension).
    pub(crate) fn node_depths(&self) -> &[f64] {
        &self.ss.z
    }

    /// L^m at node k (column or deep extension) on the streams (down, then up).
    pub(crate) fn stream_values(&self, m: usize, k: usize) -> &[f64] {
        let k_col = self.depth_m.len();
        if k < k_col { &self.radiance[m][k] } else { &self.deep[m][k - k_col] }
    }

    /// Per layer the optics the solve used (c̃, b̃, χ̃), and the δ-M beam per node.
    pub(crate) fn layers(&self) -> (&[(Scaled, Vec<f64>)], &[f64]) {
        (&self.ss.scaled, &self.ss.beam_scaled)
    }

    /// The floor's albedo as the solve reflects it (0: deep water, or no multiple scattering).
    pub(crate) fn floor_albedo(&self) -> f64 {
        self.albedo
    }

    /// The flat surface's reflectance from below toward the down cosine μ (1
    /// beyond Snell's cone; 0 without multiple scattering, as in the solve).
    pub(crate) fn surface_reflectance(&self, mu: f64) -> f64 {
        if self.scattering { undersea_optics::fresnel::reflectance(mu, self.ior, 1.0) } else { 0.0 }
    }

    /// The transmitted sky's Fourier coefficient m at the down cosine μ: zero
    /// outside Snell's cone and at its edge (the transmittance vanishes there),
    /// linear in the air's zenith cosine between the in-cone streams; beyond
    /// the last, the last's for m = 0 and falling linearly to 0 at the zenith
    /// for m ≥ 1 (an azimuthal term vanishes at the pole).
    pub(crate) fn sky_at(&self, m: usize, mu: f64) -> f64 {
        let Some(coef) = self.sky.get(m) else { return 0.0 };
        let mu_c = self.streams.mu_cone;
        if mu <= mu_c {
            return 0.0;
        }
        let air = |u: f64| (1.0 - self.ior * self.ior * (1.0 - u * u)).max(0.0).sqrt();
        let x = air(mu);
        let (mut x0, mut v0) = (0.0, 0.0);
        for i in self.streams.first_in_cone..self.streams.mu.len() {
            let (x1, v1) = (air(self.streams.mu[i]), coef.get(i).copied().unwrap_or(0.0));
            if x <= x1 {
                return if x1 > x0 { v0 + (v1 - v0) * (x - x0) / (x1 - x0) } else { v1 };
            }
            (x0, v0) = (x1, v1);
        }
        if m == 0 || x0 >= 1.0 { v0 } else { v0 * (1.0 - x) / (1.0 - x0) }
    }

    /// E_d, E_u and E_o of the diffuse light at node k (the beam's planar
    /// irradiance is `sun_beam[k] · sun_cos`).
    pub fn irradiance(&self, k: usize) -> Irradiance {
        let n = self.half();
        let v = &self.radiance[0][k];
        let tau = std::f64::consts::TAU;
        let (mut down, mut up, mut scalar) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (mu, w) = (self.streams.mu[i], self.streams.weight[i]);
            down += tau * w * mu * v[i];
            up += tau * w * mu * v[n + i];
            scalar += tau * w * (v[i] + v[n + i]);
        }
        Irradiance { down, up, scalar }
    }

    /// The in-scattering of the diffuse light at node k into the propagation
    /// direction (μ, φ): J = ∫ b′ p′ L dω′ [W/(m³·sr·nm)], with the δ-M split
    /// p′ = f δ + (1 − f) p̃: b̃ ∫ p̃ L dω′ + f b′ L(μ, φ). The sun beam's own single
    /// scattering is not in it (the renderer adds it with the full phase function).
    pub fn source(&self, k: usize, mu: f64, phi: f64) -> f64 {
        let n = self.half();
        let nn = 2 * n;
        let chi = &self.chi[k];
        let b = self.b_scaled[k];
        let mut total = 0.0;
        for m in 0..self.radiance.len() {
            let lam_o = normalized_legendre(m, nn - 1, mu);
            let v = &self.radiance[m][k];
            let (mut s, mut norm) = (0.0, 0.0);
            for j in 0..nn {
                let mu_j = if j < n { self.streams.mu[j] } else { -self.streams.mu[j - n] };
                let w_j = self.streams.weight[j % n];
                let lam_j = normalized_legendre(m, nn - 1, mu_j);
                let mut kk = 0.0;
                for l in m..nn {
                    kk += (2 * l + 1) as f64 * chi[l] * lam_o[l] * lam_j[l];
                }
                let kk = 0.5 * kk * w_j;
                s += kk * v[j];
                norm += kk;
            }
            if m == 0 && norm > 0.0 {
                s /= norm;
            }
            total += (m as f64 * phi).cos() * b * s;
        }
        // The forward (δ) share scatters the radiance toward μ itself.
        total + self.forward[k] * self.radiance(k, mu, phi)
    }

    /// The sun's single scattering toward the signed cosine μ and azimuth φ at
    /// every node in the δ-M medium (the δ-M beam, attenuation c̃), with the whole
    /// phase function (b̃ p/(1 − f) = b′ p, Nakajima & Tanaka 1988's TMS). The
    /// first order of the δ-M problem is light scattered once at a wide angle
    /// after any number of scatterings within the forward peak (which stay on the
    /// beam); only its phase function is replaced. Along the direction across each
    /// layer the source is the layer's b′ p(Θ) times the exponential beam, integrated exactly.
    pub fn single_scatter_column(&self, mu: f64, phi: f64) -> Vec<f64> {
        let ss = &self.ss;
        let k_all = ss.z.len();
        let mut out = vec![0.0; k_all];
        if !ss.active || mu.abs() < 1e-6 {
            return out;
        }
        let mu0 = self.sun_cos;
        let cos_t = mu * mu0 + ((1.0 - mu * mu) * (1.0 - mu0 * mu0)).max(0.0).sqrt() * phi.cos();
        let (pp, pw) = ss.phase.eval(cos_t);
        let layer = |k: usize| -> (f64, f64) {
            let [_, b, fw] = ss.exact[k];
            (ss.scaled[k].0.c, b * (fw * pw + (1.0 - fw) * pp))
        };
        let beam = &ss.beam_scaled;
        if mu > 0.0 {
            for k in 1..k_all {
                let d = ss.z[k] - ss.z[k - 1];
                let (c, bp) = layer(k - 1);
                out[k] = out[k - 1] * (-c * d / mu).exp() + bp * beam[k - 1] * sun_path_integral(c, d, mu, mu0);
            }
        } else {
            for k in (0..k_all - 1).rev() {
                let d = ss.z[k + 1] - ss.z[k];
                let (c, bp) = layer(k);
                out[k] = out[k + 1] * (-c * d / mu.abs()).exp() + bp * beam[k + 1] * sun_path_integral(c, d, mu, mu0);
            }
        }
        out.truncate(self.depth_m.len());
        out
    }

    /// Whether the field was solved with multiple scattering.
    pub fn scattering(&self) -> bool {
        self.scattering
    }
}

/// [`BandField::source`] on a grid of directions (μ_o, φ_p) at once: the
/// Legendre functions are evaluated once, and L is projected on them once per node and mode.
pub struct SourceGrid {
    mu: Vec<f64>,
    phi: Vec<f64>,
    /// The diffuse radiance toward every grid direction at every column node, `[o * phi.len() + p][node]`.
    radiance: Vec<Vec<f64>>,
    /// `[m][o][l]` and `[m][j][l]` (streams in BandField order).
    lam_out: Vec<Vec<Vec<f64>>>,
    lam_streams: Vec<Vec<Vec<f64>>>,
    weights: Vec<f64>,
}

impl SourceGrid {
    pub fn new(field: &BandField, mu: Vec<f64>, phi: Vec<f64>) -> Self {
        let n = field.half();
        let nn = 2 * n;
        let modes = field.radiance.len();
        let mu_s: Vec<f64> = (0..nn).map(|j| if j < n { field.streams.mu[j] } else { -field.streams.mu[j - n] }).collect();
        let lam_out = (0..modes).map(|m| mu.iter().map(|&u| normalized_legendre(m, nn - 1, u)).collect()).collect();
        let lam_streams = (0..modes).map(|m| mu_s.iter().map(|&u| normalized_legendre(m, nn - 1, u)).collect()).collect();
        let weights = (0..nn).map(|j| field.streams.weight[j % n]).collect();
        let projections = field.projections();
        let sun = crate::user_angles::SunSource::Exact;
        let cosines: Vec<f64> = mu.iter().map(|&u| crate::user_angles::user_cosine(u)).collect();
        // The up directions first: a down direction whose mirror −μ is on the grid
        // (the table's symmetric zenith grid) reuses its up-welling columns.
        let mut columns: Vec<Option<Vec<Vec<f64>>>> = cosines.iter().map(|&u| (u <= 0.0).then(|| field.mode_columns(projections, u, sun))).collect();
        for o in 0..cosines.len() {
            if cosines[o] > 0.0 {
                let mirror = (0..cosines.len()).find(|&q| cosines[q] <= 0.0 && (cosines[q] + cosines[o]).abs() < 1e-12);
                let up = mirror.and_then(|q| columns[q].as_deref());
                columns[o] = Some(field.mode_columns_over(projections, cosines[o], sun, up));
            }
        }
        let radiance = cosines
            .iter()
            .zip(&columns)
            .flat_map(|(&u, c)| {
                let c = c.as_ref().expect("every direction's columns");
                phi.iter().map(|&p| field.assemble(c, u, p)).collect::<Vec<_>>()
            })
            .collect();
        Self { mu, phi, lam_out, lam_streams, weights, radiance }
    }

    /// The diffuse radiance L at node k, `[o * phi.len() + p]` ([`BandField::radiance`] on the grid).
    pub fn radiance(&self, k: usize) -> Vec<f64> {
        self.radiance.iter().map(|column| column[k]).collect()
    }

    /// J at node k, `[o * phi.len() + p]`.
    pub fn evaluate(&self, field: &BandField, k: usize) -> Vec<f64> {
        let nn = self.weights.len();
        let chi = &field.chi[k];
        let b = field.b_scaled[k];
        let (no, np) = (self.mu.len(), self.phi.len());
        // The forward (δ) share scatters the radiance toward the direction itself.
        let mut out: Vec<f64> = (0..no * np).map(|i| field.forward[k] * self.radiance[i][k]).collect();
        for m in 0..field.radiance.len() {
            let v = &field.radiance[m][k];
            let ls = &self.lam_streams[m];
            // Projections c_l = Σ_j w_j Λ_l(μ_j) L_j, and of 1 (m = 0: the normalisation).
            let mut c = vec![0.0; nn];
            let mut one = vec![0.0; nn];
            for j in 0..nn {
                for l in m..nn {
                    c[l] += self.weights[j] * ls[j][l] * v[j];
                    one[l] += self.weights[j] * ls[j][l];
                }
            }
            for o in 0..no {
                let lo = &self.lam_out[m][o];
                let (mut s, mut norm) = (0.0, 0.0);
                for l in m..nn {
                    let k2 = (2 * l + 1) as f64 * chi[l] * lo[l];
                    s += k2 * c[l];
                    norm += k2 * one[l];
                }
                let (s, norm) = (0.5 * s, 0.5 * norm);
                let s = if m == 0 && norm > 0.0 { s / norm } else { s };
                for (p, &phi) in self.phi.iter().enumerate() {
                    out[o * np + p] += (m as f64 * phi).cos() * b * s;
                }
            }
        }
        out
    }
}
