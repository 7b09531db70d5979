//! sRGB colours as smooth reflectance spectra (Jakob & Hanika 2019, "A
//! Low-Dimensional Function Space for Efficient Spectral Upsampling",
//! Computer Graphics Forum 38(2)): r(λ) = S(c₀ t² + c₁ t + c₂), t the
//! wavelength mapped to [0, 1] over 360–830 nm, S(x) = ½ + x / (2 √(1 + x²)),
//! with the three coefficients fitted (Gauss–Newton, Levenberg damping) so
//! that the spectrum lit by D65 has the colour's linear sRGB. A scene holds a
//! handful of materials, so each material's colour is fitted at load; a
//! texture's texels are looked up in a cube of fitted spectra ([`cube`],
//! [`BandCube`]: pbrt-v4's and Mitsuba 3's way), generated here, not copied.

use undersea_optics::colour::{cie1931_cmf, cie_d65, linear_srgb_from_xyz_matrix, mul3, srgb_encode, SpectralBands, CMF_RANGE_NM};

/// Quadrature step of the fit [nm].
const STEP_NM: f64 = 5.0;

/// The sigmoid S(x) of the function space (0 < S < 1).
fn sigmoid(x: f64) -> f64 {
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// A fitted reflectance spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uplifted {
    pub coefficients: [f64; 3],
}

impl Uplifted {
    /// ρ(λ), 0–1.
    pub fn at(&self, wavelength_nm: f64) -> f64 {
        let t = (wavelength_nm - CMF_RANGE_NM.0) / (CMF_RANGE_NM.1 - CMF_RANGE_NM.0);
        let [a, b, c] = self.coefficients;
        sigmoid((a * t + b) * t + c)
    }

    /// The linear sRGB of this spectrum under D65 (white = 1).
    pub fn linear_srgb(&self) -> [f64; 3] {
        srgb_of(|l| self.at(l))
    }
}

/// The quadrature of [`srgb_of`]: per wavelength [nm] its weights D65 · x̄ȳz̄ / ∫ D65 ȳ.
fn quadrature() -> &'static [(f64, [f64; 3])] {
    static Q: std::sync::OnceLock<Vec<(f64, [f64; 3])>> = std::sync::OnceLock::new();
    Q.get_or_init(|| {
        let n = ((CMF_RANGE_NM.1 - CMF_RANGE_NM.0) / STEP_NM).round() as usize;
        let nodes: Vec<(f64, [f64; 3])> = (0..n)
            .map(|i| {
                let l = CMF_RANGE_NM.0 + (i as f64 + 0.5) * STEP_NM;
                let e = cie_d65(l);
                (l, cie1931_cmf(l).map(|c| e * c))
            })
            .collect();
        let white_y: f64 = nodes.iter().map(|(_, w)| w[1]).sum();
        nodes.into_iter().map(|(l, w)| (l, w.map(|v| v / white_y))).collect()
    })
}

/// Linear sRGB (D65 white = [1, 1, 1]) of a reflectance spectrum lit by D65.
pub fn srgb_of(r: impl Fn(f64) -> f64) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    for &(l, w) in quadrature() {
        let rl = r(l);
        for c in 0..3 {
            xyz[c] += rl * w[c];
        }
    }
    mul3(&linear_srgb_from_xyz_matrix(), xyz)
}

/// The smooth spectrum whose D65-lit colour is the linear sRGB `rgb`
/// (each channel clamped to [0.001, 0.999]: the function space reaches 0 and
/// 1 only in the limit). Converges to ~1e-6 in linear RGB for colours inside
/// the space's gamut (all physically meaningful reflectances of sRGB).
pub fn uplift(rgb: [f64; 3]) -> Uplifted {
    uplift_from(rgb, None)
}

/// [`uplift`] starting from `start`'s coefficients (a neighbouring colour's
/// fit: fewer iterations) instead of the grey of the same luminance.
pub fn uplift_from(rgb: [f64; 3], start: Option<Uplifted>) -> Uplifted {
    let target = rgb.map(|v| v.clamp(1e-3, 0.999));
    let residual = |c: [f64; 3]| {
        let s = Uplifted { coefficients: c }.linear_srgb();
        [s[0] - target[0], s[1] - target[1], s[2] - target[2]]
    };
    let norm = |r: [f64; 3]| r.iter().map(|v| v * v).sum::<f64>();
    // Start from the grey of the same luminance: S(c₂) = Y.
    let y = 0.2126 * target[0] + 0.7152 * target[1] + 0.0722 * target[2];
    let x = 2.0 * y - 1.0;
    let mut c = start.map_or([0.0, 0.0, x / (1.0 - x * x).max(1e-9).sqrt()], |s| s.coefficients);
    let mut r = residual(c);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        if norm(r) < 1e-14 {
            break;
        }
        // Jacobian by central differences.
        let mut j = [[0.0; 3]; 3];
        for k in 0..3 {
            let h = 1e-5 * (1.0 + c[k].abs());
            let (mut cp, mut cm) = (c, c);
            cp[k] += h;
            cm[k] -= h;
            let (rp, rm) = (residual(cp), residual(cm));
            for i in 0..3 {
                j[i][k] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        // (JᵀJ + λ diag) δ = −Jᵀ r.
        let mut a = [[0.0; 3]; 3];
        let mut g = [0.0; 3];
        for p in 0..3 {
            for q in 0..3 {
                a[p][q] = (0..3).map(|i| j[i][p] * j[i][q]).sum();
            }
            g[p] = -(0..3).map(|i| j[i][p] * r[i]).sum::<f64>();
        }
        let mut improved = false;
        for _ in 0..20 {
            let mut m = a;
            for (p, row) in m.iter_mut().enumerate() {
                row[p] *= 1.0 + lambda;
                row[p] += 1e-12;
            }
            let delta = mul3(&undersea_optics::colour::invert3(&m), g);
            let next = [c[0] + delta[0], c[1] + delta[1], c[2] + delta[2]];
            let rn = residual(next);
            if norm(rn) < norm(r) {
                c = next;
                r = rn;
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    Uplifted { coefficients: c }
}

/// Nodes per axis of the uplift cube ([`cube`]).
pub const CUBE_RES: usize = 32;

/// The uplift of every colour a texture can hold, as pbrt-v4 and Mitsuba 3 do
/// for textures (Jakob & Hanika 2019, §4): the fitted spectra at the nodes of a
/// [`CUBE_RES`]³ grid over the sRGB-encoded unit cube (node (i, j, k) the
/// colour encoded (i, j, k) / (RES − 1): finer toward black, where the
/// spectra change fastest), index (i · RES + j) · RES + k. Fitted once per
/// process, the first time a scene has a texture.
pub fn cube() -> &'static [Uplifted] {
    static CUBE: std::sync::OnceLock<Vec<Uplifted>> = std::sync::OnceLock::new();
    CUBE.get_or_init(|| {
        use rayon::prelude::*;
        let node = |i: usize| undersea_optics::colour::srgb_decode(i as f64 / (CUBE_RES - 1) as f64);
        // Rows of constant (i, j) in parallel; along a row each fit starts from the previous one's
        // (Jakob & Hanika's walk from a converged neighbour), the row's first from the fit of its grey.
        (0..CUBE_RES * CUBE_RES)
            .into_par_iter()
            .flat_map_iter(|row| {
                let (i, j) = (row / CUBE_RES, row % CUBE_RES);
                let mut prev: Option<Uplifted> = None;
                (0..CUBE_RES).map(move |k| {
                    let u = uplift_from([node(i), node(j), node(k)], prev);
                    prev = Some(u);
                    u
                })
            })
            .collect()
    })
}

/// The cube's spectra as band albedos for one set of bands: what both
/// renderers read for a textured surface (trilinear between nodes).
#[derive(Debug, Clone, PartialEq)]
pub struct BandCube {
    pub bands: usize,
    /// [node][band], nodes in [`cube`]'s order.
    pub table: Vec<f32>,
}

impl BandCube {
    /// [`BandCube::new`] through a cache of the last two band sets (the same
    /// `Arc` for the same bands): a scene change that keeps the bands (a viewer
    /// slider) does not average the cube again.
    pub fn cached(bands: &SpectralBands) -> std::sync::Arc<BandCube> {
        type Cache = std::sync::Mutex<Vec<(SpectralBands, std::sync::Arc<BandCube>)>>;
        static CACHE: std::sync::OnceLock<Cache> = std::sync::OnceLock::new();
        let cache = CACHE.get_or_init(|| std::sync::Mutex::new(Vec::new()));
        if let Some((_, c)) = cache.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(b, _)| b == bands) {
            return c.clone();
        }
        let made = std::sync::Arc::new(BandCube::new(bands));
        let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
        if c.len() >= 2 {
            c.remove(0);
        }
        c.push((bands.clone(), made.clone()));
        made
    }

    pub fn new(bands: &SpectralBands) -> BandCube {
        let nb = bands.count();
        let table = cube().iter().flat_map(|u| (0..nb).map(move |b| bands.band_average(b, |l| u.at(l)) as f32)).collect();
        BandCube { bands: nb, table }
    }

    /// Band `band`'s albedo of the linear sRGB colour `rgb` (each channel
    /// clamped to [0, 1]): trilinear in the encoded cube, the arithmetic of
    /// WGSL `object_band_albedo` (lib/objects.wgsl).
    pub fn at(&self, rgb: [f64; 3], band: usize) -> f64 {
        let r = (CUBE_RES - 1) as f64;
        let e = rgb.map(|c| srgb_encode(c) * r);
        let i0 = e.map(|v| (v.floor() as usize).min(CUBE_RES - 2));
        let f: [f64; 3] = std::array::from_fn(|k| e[k] - i0[k] as f64);
        let mut sum = 0.0;
        for corner in 0..8 {
            let o = [corner >> 2 & 1, corner >> 1 & 1, corner & 1];
            let w: f64 = (0..3).map(|k| if o[k] == 1 { f[k] } else { 1.0 - f[k] }).product();
            let n = ((i0[0] + o[0]) * CUBE_RES + i0[1] + o[1]) * CUBE_RES + i0[2] + o[2];
            sum += w * self.table[n * self.bands + band] as f64;
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uplifted_spectra_reproduce_their_colour_and_stay_reflectances() {
        // A grid of colours written before the fit: greys, primaries at 0.8, the Macbeth-like skin, sea green, rust.
        let cases = [[0.5, 0.5, 0.5], [0.05, 0.05, 0.05], [0.9, 0.9, 0.9], [0.8, 0.1, 0.1], [0.1, 0.6, 0.1], [0.1, 0.1, 0.7], [0.45, 0.31, 0.23], [0.2, 0.45, 0.4], [0.35, 0.12, 0.04]];
        for rgb in cases {
            let u = uplift(rgb);
            let got = u.linear_srgb();
            for c in 0..3 {
                assert!((got[c] - rgb[c]).abs() < 2e-4, "{rgb:?}: got {got:?} ({u:?})");
            }
            for l in (360..=830).step_by(10) {
                let r = u.at(l as f64);
                assert!((0.0..=1.0).contains(&r), "{rgb:?} at {l} nm: {r}");
            }
        }
    }

    #[test]
    fn the_band_cube_matches_the_direct_fit_between_its_nodes() {
        // Colours spread over the cube (not its nodes): the trilinear
        // cube against the colour's own fit, band by band, and the cube at a
        // node equal to that node's fit.
        let bands = SpectralBands::uniform(12).unwrap();
        let cube = BandCube::new(&bands);
        // Colours of an additive recurrence (Weyl sequence per channel): spread, not nodes.
        let weyl = |i: usize, a: f64| (0.5 + i as f64 * a).fract();
        let (mut worst, mut sum, mut n) = (0.0f64, 0.0, 0.0);
        for i in 0..200 {
            let rgb = [weyl(i, 0.754877666), weyl(i, 0.569840291), weyl(i, 0.430159709)].map(|v| 0.02 + 0.9 * v);
            let u = uplift(rgb);
            for b in 0..bands.count() {
                let e = (cube.at(rgb, b) - bands.band_average(b, |l| u.at(l))).abs();
                worst = worst.max(e);
                sum += e;
                n += 1.0;
            }
        }
        // Measured at 32³: mean 0.0005, worst 0.023 (saturated colours near the
        // space's edge, where the fitted spectra bend fastest; at 16³ 60 colours
        // already gave a worst 0.044). Bars: mean 0.003, worst 0.03 of albedo.
        eprintln!("band albedo against the colour's own fit: mean {:.4}, worst {worst:.4}", sum / n);
        assert!(sum / n < 0.003 && worst < 0.03, "mean {} worst {worst}", sum / n);
        let node = [3usize, 9, 14];
        let rgb = node.map(|i| undersea_optics::colour::srgb_decode(i as f64 / (CUBE_RES - 1) as f64));
        let u = uplift(rgb);
        for b in 0..bands.count() {
            assert!((cube.at(rgb, b) - bands.band_average(b, |l| u.at(l))).abs() < 1e-5);
        }
    }

    #[test]
    fn a_grey_is_a_flat_spectrum() {
        let u = uplift([0.3, 0.3, 0.3]);
        let (lo, hi) = (u.at(400.0), u.at(700.0));
        assert!((lo - hi).abs() < 2e-3 && (lo - 0.3).abs() < 5e-3, "{lo} {hi} {u:?}");
    }

    #[test]
    fn a_red_reflects_long_wavelengths() {
        let u = uplift([0.8, 0.1, 0.1]);
        assert!(u.at(650.0) > 0.6 && u.at(450.0) < 0.15, "{} {}", u.at(650.0), u.at(450.0));
    }
}
