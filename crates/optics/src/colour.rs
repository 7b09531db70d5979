//! Colour: CIE 1931 2° colour-matching functions, illuminant D65, spectral
//! bands, XYZ → linear sRGB, CIELAB and CIEDE2000.
//!
//! Spectral quantities are carried per band; a band's value is the band
//! average of the spectrum. XYZ = Σ_b L_b · W_b with W_b = ∫_band (x̄, ȳ, z̄) dλ
//! [nm]; the CMF tails outside the band range (360 nm to the first edge and
//! the last edge to 830 nm) are folded into the first and last band, so that
//! a flat spectrum keeps its full CMF-integrated colour. With these weights
//! Y is in radiance units × nm (no 683 lm/W factor: the renderer's exposure
//! sets the scale).

use crate::error::{OpticsError, Result};
use crate::interp;
use crate::limits;
use crate::tables::{CIE1931_2DEG_CMF, CIE_D65};

/// CIE 1931 2° x̄, ȳ, z̄ at `wavelength_nm` (0 outside 360–830 nm).
pub fn cie1931_cmf(wavelength_nm: f64) -> [f64; 3] {
    let f = |c| interp::linear(&CIE1931_2DEG_CMF, c, wavelength_nm).unwrap_or(0.0);
    [f(1), f(2), f(3)]
}

/// CIE D65 relative spectral power (100 at 560 nm), 300–780 nm (0 outside).
pub fn cie_d65(wavelength_nm: f64) -> f64 {
    interp::linear(&CIE_D65, 1, wavelength_nm).unwrap_or(0.0)
}

/// First and last wavelength of the CMF table [nm].
pub const CMF_RANGE_NM: (f64, f64) = (360.0, 830.0);
/// Quadrature step for band integrals [nm] (the CMF table is 1 nm).
const QUAD_STEP_NM: f64 = 0.25;

/// ∫_{lo}^{hi} f(λ) dλ by the midpoint rule on a `QUAD_STEP_NM` grid
/// (exact for the piecewise-linear tables up to O(h²)).
pub fn integrate_nm(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    let n = ((hi - lo) / QUAD_STEP_NM).ceil().max(1.0) as usize;
    let h = (hi - lo) / n as f64;
    (0..n).map(|i| f(lo + (i as f64 + 0.5) * h)).sum::<f64>() * h
}

/// The CMF-integrated XYZ of D65 (the reference white), relative units.
pub fn d65_white_xyz() -> [f64; 3] {
    let mut xyz = [0.0; 3];
    for (c, v) in xyz.iter_mut().enumerate() {
        *v = integrate_nm(CMF_RANGE_NM.0, CMF_RANGE_NM.1, |l| cie_d65(l) * cie1931_cmf(l)[c]);
    }
    xyz
}

/// A partition of a wavelength range into contiguous bands.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralBands {
    edges_nm: Vec<f64>,
}

/// Default band count (SPEC: ≥ 16 bands over 400–700 nm).
pub const DEFAULT_BAND_COUNT: usize = 16;
/// Default band range [nm].
pub const DEFAULT_BAND_RANGE_NM: (f64, f64) = (400.0, 700.0);

impl Default for SpectralBands {
    fn default() -> Self {
        let n = DEFAULT_BAND_COUNT;
        let (lo, hi) = DEFAULT_BAND_RANGE_NM;
        Self { edges_nm: (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect() }
    }
}

impl SpectralBands {
    /// `count` equal bands over 400–700 nm (the range of the Case-1 model).
    pub fn uniform(count: usize) -> Result<Self> {
        limits::BAND_COUNT.check("band_count", count as f64)?;
        let (lo, hi) = DEFAULT_BAND_RANGE_NM;
        Ok(Self { edges_nm: (0..=count).map(|i| lo + (hi - lo) * i as f64 / count as f64).collect() })
    }

    /// Bands from explicit increasing edges inside 400–700 nm.
    pub fn from_edges(edges_nm: Vec<f64>) -> Result<Self> {
        if edges_nm.len() < 2 || edges_nm.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater)) {
            return Err(OpticsError::Invalid { field: "band_edges_nm".into(), message: "needs at least two strictly increasing edges".into() });
        }
        for &e in &edges_nm {
            limits::MODEL_WAVELENGTH_NM.check("band_edges_nm", e)?;
        }
        Ok(Self { edges_nm })
    }

    pub fn count(&self) -> usize {
        self.edges_nm.len() - 1
    }
    pub fn edges_nm(&self) -> &[f64] {
        &self.edges_nm
    }
    /// (lower, upper) edge of band `b` [nm].
    pub fn band(&self, b: usize) -> (f64, f64) {
        (self.edges_nm[b], self.edges_nm[b + 1])
    }
    pub fn centre_nm(&self, b: usize) -> f64 {
        let (lo, hi) = self.band(b);
        0.5 * (lo + hi)
    }

    /// Band average (1/Δλ) ∫_band f dλ of a spectrum.
    pub fn band_average(&self, b: usize, f: impl Fn(f64) -> f64) -> f64 {
        let (lo, hi) = self.band(b);
        integrate_nm(lo, hi, f) / (hi - lo)
    }

    /// XYZ weights W_b [nm] per band, CMF tails folded into the end bands.
    pub fn xyz_weights(&self) -> Vec<[f64; 3]> {
        let n = self.count();
        (0..n)
            .map(|b| {
                let (mut lo, mut hi) = self.band(b);
                if b == 0 {
                    lo = CMF_RANGE_NM.0;
                }
                if b == n - 1 {
                    hi = CMF_RANGE_NM.1;
                }
                let mut w = [0.0; 3];
                for (c, v) in w.iter_mut().enumerate() {
                    *v = integrate_nm(lo, hi, |l| cie1931_cmf(l)[c]);
                }
                w
            })
            .collect()
    }

    /// XYZ of per-band values `bands` (one per band).
    pub fn xyz_from_bands(&self, bands: &[f64]) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for (w, v) in self.xyz_weights().iter().zip(bands) {
            for c in 0..3 {
                xyz[c] += w[c] * v;
            }
        }
        xyz
    }
}

/// Chromaticities of the sRGB primaries and white (IEC 61966-2-1:1999).
pub const SRGB_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];
/// D65 white point chromaticity used by sRGB (IEC 61966-2-1:1999).
pub const SRGB_WHITE_XY: [f64; 2] = [0.3127, 0.3290];

/// The matrix XYZ → linear sRGB, derived from the primaries and white point.
pub fn linear_srgb_from_xyz_matrix() -> [[f64; 3]; 3] {
    invert3(&xyz_from_linear_srgb_matrix())
}

/// The matrix linear sRGB → XYZ (white Y = 1).
pub fn xyz_from_linear_srgb_matrix() -> [[f64; 3]; 3] {
    let col = |xy: [f64; 2]| [xy[0] / xy[1], 1.0, (1.0 - xy[0] - xy[1]) / xy[1]];
    let (r, g, b) = (col(SRGB_PRIMARIES_XY[0]), col(SRGB_PRIMARIES_XY[1]), col(SRGB_PRIMARIES_XY[2]));
    let p = [[r[0], g[0], b[0]], [r[1], g[1], b[1]], [r[2], g[2], b[2]]];
    let w = col(SRGB_WHITE_XY);
    let s = mul3(&invert3(&p), w);
    let mut m = p;
    for row in m.iter_mut() {
        for (c, v) in row.iter_mut().enumerate() {
            *v *= s[c];
        }
    }
    m
}

/// XYZ → linear sRGB.
pub fn linear_srgb_from_xyz(xyz: [f64; 3]) -> [f64; 3] {
    mul3(&linear_srgb_from_xyz_matrix(), xyz)
}

/// The sRGB transfer function (linear → encoded), IEC 61966-2-1.
pub fn srgb_encode(linear: f64) -> f64 {
    let v = linear.clamp(0.0, 1.0);
    if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// The inverse sRGB transfer function (encoded → linear), IEC 61966-2-1.
pub fn srgb_decode(encoded: f64) -> f64 {
    let c = encoded.clamp(0.0, 1.0);
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

pub fn mul3(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

pub fn invert3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    // inverse = adjugate / det, adjugate[k][r] = cofactor(r, k)
    [0, 1, 2].map(|k| [0, 1, 2].map(|r| c(r, k) / det))
}

/// CIE 1976 L*a*b* of `xyz` relative to the white `white_xyz`.
pub fn lab_from_xyz(xyz: [f64; 3], white_xyz: [f64; 3]) -> [f64; 3] {
    let f = |t: f64| {
        let d = 6.0 / 29.0;
        if t > d * d * d { t.cbrt() } else { t / (3.0 * d * d) + 4.0 / 29.0 }
    };
    let (fx, fy, fz) = (f(xyz[0] / white_xyz[0]), f(xyz[1] / white_xyz[1]), f(xyz[2] / white_xyz[2]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIEDE2000 colour difference (k_L = k_C = k_H = 1), after Sharma, Wu &
/// Dalal (2005), Color Res. Appl. 30, 21.
pub fn delta_e_2000(lab1: [f64; 3], lab2: [f64; 3]) -> f64 {
    let [l1, a1, b1] = lab1;
    let [l2, a2, b2] = lab2;
    let c_bar = 0.5 * ((a1 * a1 + b1 * b1).sqrt() + (a2 * a2 + b2 * b2).sqrt());
    let c7 = c_bar.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = ((a1p * a1p + b1 * b1).sqrt(), (a2p * a2p + b2 * b2).sqrt());
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            let h = b.atan2(a).to_degrees();
            if h < 0.0 { h + 360.0 } else { h }
        }
    };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let dh = if c1p * c2p == 0.0 {
        0.0
    } else if (h2p - h1p).abs() <= 180.0 {
        h2p - h1p
    } else if h2p - h1p > 180.0 {
        h2p - h1p - 360.0
    } else {
        h2p - h1p + 360.0
    };
    let d_h = 2.0 * (c1p * c2p).sqrt() * (dh.to_radians() / 2.0).sin();
    let l_bar = 0.5 * (l1 + l2);
    let c_bar_p = 0.5 * (c1p + c2p);
    let h_bar = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    let t = 1.0 - 0.17 * (h_bar - 30.0).to_radians().cos() + 0.24 * (2.0 * h_bar).to_radians().cos()
        + 0.32 * (3.0 * h_bar + 6.0).to_radians().cos()
        - 0.20 * (4.0 * h_bar - 63.0).to_radians().cos();
    let d_theta = 30.0 * (-((h_bar - 275.0) / 25.0).powi(2)).exp();
    let cb7 = c_bar_p.powi(7);
    let r_c = 2.0 * (cb7 / (cb7 + 25f64.powi(7))).sqrt();
    let l50 = (l_bar - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * c_bar_p;
    let s_h = 1.0 + 0.015 * c_bar_p * t;
    let r_t = -(2.0 * d_theta.to_radians()).sin() * r_c;
    ((dl / s_l).powi(2) + (dc / s_c).powi(2) + (d_h / s_h).powi(2) + r_t * (dc / s_c) * (d_h / s_h)).sqrt()
}

/// ΔE2000 between the band-integrated D65 white of `bands` and the
/// CMF-integrated D65 white (same normalisation of Y).
pub fn band_white_delta_e_2000(bands: &SpectralBands) -> f64 {
    let reference = d65_white_xyz();
    let values: Vec<f64> = (0..bands.count()).map(|b| bands.band_average(b, cie_d65)).collect();
    let xyz = bands.xyz_from_bands(&values);
    delta_e_2000(lab_from_xyz(xyz, reference), lab_from_xyz(reference, reference))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ciede2000_reproduces_sharma_2005_test_data() {
        // Sharma, Wu & Dalal (2005), Table 1: pairs 1, 2, 7, 17, 25 and 34.
        let pairs: [([f64; 3], [f64; 3], f64); 6] = [
            ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
            ([50.0, 3.1571, -77.2803], [50.0, 0.0, -82.7485], 2.8615),
            ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
            ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
            ([60.2574, -34.0099, 36.2677], [60.4626, -34.1751, 39.4387], 1.2644),
            ([2.0776, 0.0795, -1.1350], [0.9033, -0.0636, -0.5514], 0.9082),
        ];
        for (a, b, de) in pairs {
            assert!((delta_e_2000(a, b) - de).abs() < 1e-4, "{a:?} {b:?}: {} vs {de}", delta_e_2000(a, b));
            assert!((delta_e_2000(b, a) - de).abs() < 1e-4, "symmetry");
        }
    }

    #[test]
    fn srgb_matrix_matches_the_standard() {
        // IEC 61966-2-1:1999 prints the matrix to 4 decimals (its derivation
        // rounds the white point differently, hence the 1e-3 tolerance).
        let m = linear_srgb_from_xyz_matrix();
        let expected = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
        for r in 0..3 {
            for c in 0..3 {
                assert!((m[r][c] - expected[r][c]).abs() < 1e-3, "{r},{c}: {}", m[r][c]);
            }
        }
        // White maps to (1, 1, 1).
        let w = SRGB_WHITE_XY;
        let rgb = linear_srgb_from_xyz([w[0] / w[1], 1.0, (1.0 - w[0] - w[1]) / w[1]]);
        assert!(rgb.iter().all(|v| (v - 1.0).abs() < 1e-12));
    }

    #[test]
    fn d65_white_has_the_standard_chromaticity() {
        // CIE 015: D65 with the 2° observer has x = 0.31272, y = 0.32903.
        let [x, y, z] = d65_white_xyz();
        let s = x + y + z;
        assert!((x / s - 0.31272).abs() < 5e-5 && (y / s - 0.32903).abs() < 5e-5, "{} {}", x / s, y / s);
    }

    #[test]
    fn band_integrated_white_matches_within_half_a_de2000() {
        let de = band_white_delta_e_2000(&SpectralBands::default());
        assert!(de < 0.5, "default 16 bands: ΔE2000 = {de}");
        for n in [12, 16, 24, 32, 64] {
            let de = band_white_delta_e_2000(&SpectralBands::uniform(n).unwrap());
            assert!(de < 0.5, "{n} bands: ΔE2000 = {de}");
        }
    }

    #[test]
    fn bands_partition_the_range() {
        let b = SpectralBands::uniform(16).unwrap();
        assert_eq!(b.count(), 16);
        assert_eq!(b.band(0).0, 400.0);
        assert_eq!(b.band(15).1, 700.0);
        assert!((b.centre_nm(0) - 409.375).abs() < 1e-12);
        // Folded weights integrate the whole CMF: Σ W_b = ∫ CMF.
        let total: f64 = b.xyz_weights().iter().map(|w| w[1]).sum();
        let full = integrate_nm(360.0, 830.0, |l| cie1931_cmf(l)[1]);
        assert!((total / full - 1.0).abs() < 1e-12);
        assert!(SpectralBands::uniform(2).is_err());
        assert!(SpectralBands::from_edges(vec![400.0, 390.0]).is_err());
    }
}
