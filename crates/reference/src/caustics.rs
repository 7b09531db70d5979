//! Ground truth for the caustics pass: the sun's flux through the exact wave
//! surface onto a horizontal plane, by light tracing (a photon histogram).
//!
//! The real-time pass splats photon-grid *triangles* (no sampling noise, a
//! finite grid); this is the independent estimator: many photons, each carrying
//! the flux of its own patch of sea surface, binned on the plane. It is
//! consistent — it converges to the true relative irradiance as the photons
//! grow and the bins shrink — and shares with the renderer only the surface
//! (the first FFT cascade at the scene's time) and the physics (Snell, Fresnel).
//!
//! For a photon at Lagrangian surface coordinates (x₀, z₀), p = (x₀ + D_x, D_y, z₀ + D_z)
//! with the unit normal n; the sun's beam (toward the sun: s) through that
//! patch carries E · |s · (∂p/∂x₀ × ∂p/∂z₀)| dx₀ dz₀, i.e. relative to a flat
//! sea (E s_y dx₀ dz₀) the weight |s · N| / s_y (N the tangents' cross
//! product, by central differences). Refracted by n with the transmittance
//! T(n · s) and traced to the plane y = −depth; C(bin) = Σ w T / T_flat over
//! the photons landing in it, divided by the count a flat sea would put there.

use rayon::prelude::*;
use undersea_ocean::cascade::OceanState;
use undersea_ocean::rng::Rng;
use undersea_optics::fresnel;

use crate::medium::uniform;

/// The relative irradiance C on a periodic square map of one surface period.
#[derive(Debug, Clone)]
pub struct CausticMap {
    pub resolution: usize,
    /// World (x, z) of texel (0, 0)'s corner [m] and the period [m].
    pub origin_xz: [f64; 2],
    pub period_m: f64,
    /// Row-major, row = z.
    pub factor: Vec<f64>,
}

/// Where to bin and how many photons.
#[derive(Debug, Clone, Copy)]
pub struct PhotonSetup {
    /// Toward the sun, in air (unit).
    pub sun_dir: [f64; 3],
    pub ior: f64,
    /// Depth of the plane below the mean surface [m].
    pub depth_m: f64,
    pub origin_xz: [f64; 2],
    pub period_m: f64,
    pub resolution: usize,
    /// Photons per side of the (jittered) lattice over one period (or over the window).
    pub photons_per_side: usize,
    pub seed: u64,
    /// None: a periodic map (photons over one period from the origin (0, 0),
    /// landing points wrapped into the map). Some((corner, side)): photons start
    /// over that square of the surface [m] and the map is a window (the
    /// renderer's near map): photons landing outside it are dropped.
    pub photon_window: Option<([f64; 2], f64)>,
}

/// Traces the photons of `setup` through `state` (its cascades summed; pass
/// the renderer's first cascade).
pub fn trace(state: &OceanState, setup: &PhotonSetup) -> CausticMap {
    let s = setup.sun_dir;
    let t_flat = 1.0 - fresnel::reflectance(s[1], 1.0, setup.ior);
    let (g, l, res) = (setup.photons_per_side, setup.period_m, setup.resolution);
    let (start, side) = setup.photon_window.unwrap_or(([0.0, 0.0], l));
    let cell = side / g as f64;
    let eps = cell * 0.25;
    let rows: Vec<Vec<f64>> = (0..g)
        .into_par_iter()
        .map(|j| {
            let mut bins = vec![0.0; res * res];
            let mut rng = Rng::new(setup.seed ^ (j as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
            for i in 0..g {
                let (x0, z0) = (start[0] + (i as f64 + uniform(&mut rng)) * cell, start[1] + (j as f64 + uniform(&mut rng)) * cell);
                let p = |x: f64, z: f64| {
                    let d = state.sample(x, z).displacement_m;
                    [x + d[0], d[1], z + d[2]]
                };
                let (px0, px1, pz0, pz1) = (p(x0 - eps, z0), p(x0 + eps, z0), p(x0, z0 - eps), p(x0, z0 + eps));
                let tx: [f64; 3] = std::array::from_fn(|k| (px1[k] - px0[k]) / (2.0 * eps));
                let tz: [f64; 3] = std::array::from_fn(|k| (pz1[k] - pz0[k]) / (2.0 * eps));
                let cross = [tz[1] * tx[2] - tz[2] * tx[1], tz[2] * tx[0] - tz[0] * tx[2], tz[0] * tx[1] - tz[1] * tx[0]];
                let area = (s[0] * cross[0] + s[1] * cross[1] + s[2] * cross[2]).abs() / s[1];
                let sample = state.sample(x0, z0);
                let n = sample.normal;
                let cos_i = n[0] * s[0] + n[1] * s[1] + n[2] * s[2];
                if cos_i <= 0.0 {
                    continue;
                }
                let t = 1.0 - fresnel::reflectance(cos_i, 1.0, setup.ior);
                // Refract the light's direction −s about n.
                let eta = 1.0 / setup.ior;
                let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
                let dir: [f64; 3] = std::array::from_fn(|k| -eta * s[k] + (eta * cos_i - cos_t) * n[k]);
                let q = p(x0, z0);
                let travel = (q[1] + setup.depth_m) / -dir[1];
                if travel <= 0.0 {
                    continue;
                }
                let (x, z) = (q[0] + dir[0] * travel, q[2] + dir[2] * travel);
                let (mut u, mut v) = ((x - setup.origin_xz[0]) / l, (z - setup.origin_xz[1]) / l);
                if setup.photon_window.is_none() {
                    (u, v) = (u.rem_euclid(1.0), v.rem_euclid(1.0));
                } else if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&v) {
                    continue;
                }
                let (bi, bj) = (((u * res as f64) as usize).min(res - 1), ((v * res as f64) as usize).min(res - 1));
                bins[bj * res + bi] += area * t / t_flat;
            }
            bins
        })
        .collect();
    let mut factor = vec![0.0; res * res];
    for r in rows {
        for (f, b) in factor.iter_mut().zip(r) {
            *f += b;
        }
    }
    // A flat sea puts (g / side)² (l / res)² photons of weight 1 in every bin.
    let per_bin = ((g as f64 / side) * (l / res as f64)).powi(2);
    factor.iter_mut().for_each(|f| *f /= per_bin);
    CausticMap { resolution: res, origin_xz: setup.origin_xz, period_m: l, factor }
}

/// Box-downsamples a square row-major map of side `res` to side `to` (`to` divides `res`).
pub fn downsample(map: &[f64], res: usize, to: usize) -> Vec<f64> {
    let k = res / to;
    let mut out = vec![0.0; to * to];
    for j in 0..res {
        for i in 0..res {
            out[(j / k) * to + i / k] += map[j * res + i] / (k * k) as f64;
        }
    }
    out
}

/// Statistics of a real-time map against the reference (same grid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapComparison {
    pub mean_rt: f64,
    pub mean_ref: f64,
    /// Standard deviation (the caustics' contrast).
    pub std_rt: f64,
    pub std_ref: f64,
    /// Pearson correlation of the two patterns.
    pub correlation: f64,
    /// RMS of the difference relative to the reference mean.
    pub rms_rel: f64,
}

pub fn compare_maps(rt: &[f64], reference: &[f64]) -> MapComparison {
    let n = rt.len() as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (ma, mb) = (mean(rt), mean(reference));
    let (mut saa, mut sbb, mut sab, mut dd) = (0.0, 0.0, 0.0, 0.0);
    for (a, b) in rt.iter().zip(reference) {
        saa += (a - ma) * (a - ma);
        sbb += (b - mb) * (b - mb);
        sab += (a - ma) * (b - mb);
        dd += (a - b) * (a - b);
    }
    MapComparison {
        mean_rt: ma,
        mean_ref: mb,
        std_rt: (saa / n).sqrt(),
        std_ref: (sbb / n).sqrt(),
        correlation: sab / (saa * sbb).sqrt().max(1e-300),
        rms_rel: (dd / n).sqrt() / mb.abs().max(1e-300),
    }
}
