//! Camera spectral sensitivities (Jiang et al. 2013, `data/jiang_2013_camera_sensitivities.csv`)
//! and how a renderer that carries XYZ weights per band uses them: each band's
//! weight becomes the camera's white-balanced response, expressed in XYZ so
//! that everything downstream (exposure, tone mapping, ground truth) is unchanged.
//!
//! With sensitivities S_c(λ), band weights S_b,c = ∫_band S_c dλ. White balance
//! to D65: k_c = (M⁻¹ XYZ_D65)_c / Σ_b D65_b S_b,c (a D65 white reaches the
//! linear-sRGB values of its own XYZ: equal channels). The balanced channels are read
//! as linear sRGB (the simplest display transform a raw converter offers
//! without a fitted colour matrix) and carried as XYZ = M_sRGB→XYZ · diag(k) · S_b.
//! A D65 white therefore keeps exactly its XYZ; other colours show the
//! camera's own colour rendering.

use serde::{Deserialize, Serialize};

use crate::colour::{cie_d65, integrate_nm, xyz_from_linear_srgb_matrix, SpectralBands};
use crate::interp;
use crate::tables::JIANG_2013_CAMERAS;

/// The spectral response of the rendered image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sensor {
    /// The CIE 1931 2° observer (a colorimetric camera): XYZ.
    #[default]
    CieXyz,
    /// Canon EOS 5D Mark II (DSLR).
    #[serde(rename = "canon-5d-mark-ii")]
    Canon5dMarkIi,
    /// Nikon D5100 (consumer DSLR).
    NikonD5100,
    /// Point Grey Grasshopper2 GS2-FW-14S5C (machine-vision camera).
    PointGreyGrasshopper2,
}

impl Sensor {
    /// Relative sensitivity of channel `c` (0 red, 1 green, 2 blue) at
    /// `wavelength_nm` (400–720 nm measured, 0 outside); None for CIE XYZ.
    pub fn sensitivity(self, c: usize, wavelength_nm: f64) -> Option<f64> {
        let first = match self {
            Sensor::CieXyz => return None,
            Sensor::Canon5dMarkIi => 1,
            Sensor::NikonD5100 => 4,
            Sensor::PointGreyGrasshopper2 => 7,
        };
        Some(interp::linear(&JIANG_2013_CAMERAS, first + c, wavelength_nm).unwrap_or(0.0))
    }

    /// Per band the raw camera weights S_b,c [nm] (None for CIE XYZ).
    pub fn raw_band_weights(self, bands: &SpectralBands) -> Option<Vec<[f64; 3]>> {
        self.sensitivity(0, 550.0)?;
        Some(
            (0..bands.count())
                .map(|b| {
                    let (lo, hi) = bands.band(b);
                    std::array::from_fn(|c| integrate_nm(lo, hi, |l| self.sensitivity(c, l).unwrap_or(0.0)))
                })
                .collect(),
        )
    }

    /// Per band the weights the renderer carries in its XYZ slots: the CIE
    /// weights for `CieXyz`, else the camera's white-balanced response in XYZ
    /// (module docs); and the matrix from those XYZ to raw camera RGB (identity for XYZ).
    pub fn band_weights(self, bands: &SpectralBands) -> (Vec<[f64; 3]>, [[f64; 3]; 3]) {
        let xyz = bands.xyz_weights();
        let Some(raw) = self.raw_band_weights(bands) else {
            return (xyz, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        };
        let d65: Vec<f64> = (0..bands.count()).map(|b| bands.band_average(b, cie_d65)).collect();
        // The band-quadrature D65 white in XYZ and in linear sRGB (equal channels up to the quadrature).
        let white_xyz: [f64; 3] = std::array::from_fn(|c| d65.iter().zip(&xyz).map(|(d, w)| d * w[c]).sum());
        let mi = crate::colour::linear_srgb_from_xyz_matrix();
        let white_rgb: [f64; 3] = std::array::from_fn(|c| (0..3).map(|j| mi[c][j] * white_xyz[j]).sum());
        let k: [f64; 3] = std::array::from_fn(|c| white_rgb[c] / d65.iter().zip(&raw).map(|(d, s)| d * s[c]).sum::<f64>());
        let m = xyz_from_linear_srgb_matrix();
        let weights = raw.iter().map(|s| std::array::from_fn(|r| (0..3).map(|c| m[r][c] * k[c] * s[c]).sum())).collect();
        // raw = diag(1/k) · M⁻¹ · XYZ.
        let to_raw = std::array::from_fn(|c| std::array::from_fn(|j| mi[c][j] / k[c]));
        (weights, to_raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cameras_keep_d65_white_and_differ_from_the_observer() {
        let bands = SpectralBands::uniform(16).unwrap();
        let d65: Vec<f64> = (0..16).map(|b| bands.band_average(b, cie_d65)).collect();
        let (xyz_w, id) = Sensor::CieXyz.band_weights(&bands);
        assert_eq!(id[0], [1.0, 0.0, 0.0]);
        let white = |w: &[[f64; 3]]| -> [f64; 3] { std::array::from_fn(|c| d65.iter().zip(w).map(|(d, w)| d * w[c]).sum()) };
        let reference = white(&xyz_w);
        for s in [Sensor::Canon5dMarkIi, Sensor::NikonD5100, Sensor::PointGreyGrasshopper2] {
            let (w, to_raw) = s.band_weights(&bands);
            let white_s = white(&w);
            for c in 0..3 {
                assert!((white_s[c] - reference[c]).abs() < 1e-9 * reference[c], "{s:?}: {white_s:?} vs {reference:?}");
            }
            // The matrix recovers the raw response: a narrow band at 450 nm is mostly blue, at 610 mostly red.
            let raw = s.raw_band_weights(&bands).unwrap();
            for b in [1usize, 11] {
                let back: [f64; 3] = std::array::from_fn(|c| (0..3).map(|j| to_raw[c][j] * w[b][j]).sum());
                for c in 0..3 {
                    assert!((back[c] - raw[b][c]).abs() < 1e-9 * raw[b].iter().cloned().fold(0.0, f64::max), "{s:?} band {b}");
                }
            }
            assert!(raw[1][2] > raw[1][0] && raw[11][0] > raw[11][2], "{s:?}");
            // A camera is not colorimetric: a monochromatic band's weights differ from the observer's.
            let diff: f64 = (0..16).map(|b| (0..3).map(|c| (w[b][c] - xyz_w[b][c]).abs()).sum::<f64>()).sum();
            assert!(diff > 0.05 * reference[1] / 100.0, "{s:?}");
        }
    }
}
