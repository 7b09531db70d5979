//! Emission spectra of artificial lights (Planck's blackbody and the CIE LED
//! illuminants) and their photometric scale: a light given by its luminous
//! intensity [cd] becomes band radiant intensities [W/(sr·nm)] in the same
//! radiometric units as the renderer's sun and sky (whose Y has no 683 lm/W
//! factor, `colour`).

use serde::{Deserialize, Serialize};

use crate::colour::{cie1931_cmf, integrate_nm, SpectralBands, CMF_RANGE_NM};
use crate::interp;
use crate::tables::CIE_2018_LED;

/// Planck constant [J·s] (SI 2019 exact value, CODATA 2018).
pub const PLANCK_J_S: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum [m/s] (SI exact).
pub const LIGHT_SPEED_M_S: f64 = 299_792_458.0;
/// Boltzmann constant [J/K] (SI 2019 exact value, CODATA 2018).
pub const BOLTZMANN_J_K: f64 = 1.380_649e-23;
/// Luminous efficacy of 540 THz radiation [lm/W] (SI definition of the
/// candela; with the CIE 1931 ȳ = V(λ) it turns W into lm).
pub const LUMINOUS_EFFICACY_LM_W: f64 = 683.0;

/// The CIE LED illuminants (CIE 015:2018, Table 11.4; data in
/// `data/cie_2018_led_illuminants.csv`), in the table's column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CieLed {
    LedB1,
    LedB2,
    LedB3,
    LedB4,
    LedB5,
    LedBh1,
    LedRgb1,
    LedV1,
    LedV2,
}

impl CieLed {
    pub const ALL: [CieLed; 9] = [CieLed::LedB1, CieLed::LedB2, CieLed::LedB3, CieLed::LedB4, CieLed::LedB5, CieLed::LedBh1, CieLed::LedRgb1, CieLed::LedV1, CieLed::LedV2];

    fn column(self) -> usize {
        Self::ALL.iter().position(|&l| l == self).map_or(1, |i| i + 1)
    }

    /// The correlated colour temperature the CIE states for this illuminant [K]
    /// (CIE 015:2018, Table 11.5).
    pub fn nominal_cct_k(self) -> f64 {
        match self {
            CieLed::LedB1 => 2733.0,
            CieLed::LedB2 => 2998.0,
            CieLed::LedB3 => 4103.0,
            CieLed::LedB4 => 5109.0,
            CieLed::LedB5 => 6598.0,
            CieLed::LedBh1 => 2851.0,
            CieLed::LedRgb1 => 2840.0,
            CieLed::LedV1 => 2724.0,
            CieLed::LedV2 => 4070.0,
        }
    }
}

/// The spectral shape of a light's emission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Emission {
    /// Planck's law at this temperature [K].
    Blackbody { temperature_k: f64 },
    /// A CIE LED illuminant (380–780 nm, 0 outside).
    Led(CieLed),
}

/// Planck's spectral radiance B(λ, T) [W/(m²·sr·nm)].
pub fn planck_w_m2_sr_nm(wavelength_nm: f64, temperature_k: f64) -> f64 {
    let l = wavelength_nm * 1e-9;
    let (h, c, k) = (PLANCK_J_S, LIGHT_SPEED_M_S, BOLTZMANN_J_K);
    let x = h * c / (l * k * temperature_k);
    2.0 * h * c * c / l.powi(5) / x.exp_m1() * 1e-9
}

impl Emission {
    /// Relative spectral power at `wavelength_nm` (any scale: only the shape is used).
    pub fn shape(&self, wavelength_nm: f64) -> f64 {
        match *self {
            Emission::Blackbody { temperature_k } => planck_w_m2_sr_nm(wavelength_nm, temperature_k),
            Emission::Led(led) => interp::linear(&CIE_2018_LED, led.column(), wavelength_nm).unwrap_or(0.0),
        }
    }

    /// CIE 1931 chromaticity (x, y) of the emission.
    pub fn chromaticity_xy(&self) -> [f64; 2] {
        let xyz: Vec<f64> = (0..3).map(|c| integrate_nm(CMF_RANGE_NM.0, CMF_RANGE_NM.1, |l| self.shape(l) * cie1931_cmf(l)[c])).collect();
        let s = xyz[0] + xyz[1] + xyz[2];
        [xyz[0] / s, xyz[1] / s]
    }

    /// Band radiant intensities [W/(sr·nm)] of a light of luminous intensity
    /// `intensity_cd`: I_b = I_v s_b / (683 Σ_b s_b W_b,y), s_b the band
    /// average of the shape and W_b,y the band's ȳ weight [nm], so that
    /// 683 Σ_b I_b W_b,y = I_v (the same band quadrature as every XYZ).
    pub fn band_intensity_w_sr_nm(&self, bands: &SpectralBands, intensity_cd: f64) -> Vec<f64> {
        let s: Vec<f64> = (0..bands.count()).map(|b| bands.band_average(b, |l| self.shape(l))).collect();
        let w = bands.xyz_weights();
        let y: f64 = s.iter().zip(&w).map(|(s, w)| s * w[1]).sum();
        s.iter().map(|s| intensity_cd * s / (LUMINOUS_EFFICACY_LM_W * y.max(1e-300))).collect()
    }
}

/// Correlated colour temperature [K] from CIE 1931 (x, y) by McCamy's cubic
/// (McCamy 1992, Color Res. Appl. 17, 142; within a few kelvin of the exact
/// CCT from 2 856 K to 6 504 K).
pub fn cct_mccamy_k(xy: [f64; 2]) -> f64 {
    let n = (xy[0] - 0.3320) / (0.1858 - xy[1]);
    449.0 * n.powi(3) + 3525.0 * n * n + 6823.3 * n + 5520.33
}

/// A spot light's relative intensity at angle θ from its axis: 1 inside the
/// inner cone, 0 outside the outer, smoothstep in cos θ between.
pub fn spot_profile(cos_theta: f64, cos_inner: f64, cos_outer: f64) -> f64 {
    if cos_inner <= cos_outer {
        return if cos_theta >= cos_outer { 1.0 } else { 0.0 };
    }
    let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Solid angle of a spot's profile, ∫ profile dω [sr] (4π for a point light,
/// cos_inner = cos_outer = −1): the luminous flux is the axial intensity times it.
pub fn spot_solid_angle_sr(cos_inner: f64, cos_outer: f64) -> f64 {
    let n = 2000;
    let h = (1.0 - cos_outer) / n as f64;
    (0..n).map(|i| spot_profile(1.0 - (i as f64 + 0.5) * h, cos_inner, cos_outer)).sum::<f64>() * h * std::f64::consts::TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn led_illuminants_have_their_nominal_cct() {
        for led in CieLed::ALL {
            let cct = cct_mccamy_k(Emission::Led(led).chromaticity_xy());
            let rel = (cct - led.nominal_cct_k()).abs() / led.nominal_cct_k();
            assert!(rel < 0.01, "{led:?}: CCT {cct:.0} K vs nominal {} K", led.nominal_cct_k());
        }
    }

    #[test]
    fn blackbody_chromaticity_follows_the_planckian_locus() {
        // Illuminant A is a 2856 K blackbody: x = 0.44757, y = 0.40745 (CIE 015:2018).
        let xy = Emission::Blackbody { temperature_k: 2856.0 }.chromaticity_xy();
        assert!((xy[0] - 0.44757).abs() < 5e-4 && (xy[1] - 0.40745).abs() < 5e-4, "{xy:?}");
        for t in [3000.0, 4500.0, 6500.0] {
            let cct = cct_mccamy_k(Emission::Blackbody { temperature_k: t }.chromaticity_xy());
            assert!((cct - t).abs() < 0.005 * t, "{t} K → {cct:.0} K");
        }
        // Wien's displacement law: the peak at 2.897771955e-3 m·K / T.
        let t = 5000.0;
        let peak = (3000..9000).map(|i| i as f64 * 0.1).max_by(|a, b| planck_w_m2_sr_nm(*a, t).total_cmp(&planck_w_m2_sr_nm(*b, t))).unwrap();
        assert!((peak - 2.897771955e-3 / t * 1e9).abs() < 0.2, "{peak}");
    }

    #[test]
    fn band_intensities_carry_the_stated_luminous_intensity() {
        let bands = SpectralBands::uniform(16).unwrap();
        let w = bands.xyz_weights();
        for e in [Emission::Blackbody { temperature_k: 3200.0 }, Emission::Led(CieLed::LedB5)] {
            let i = e.band_intensity_w_sr_nm(&bands, 250.0);
            let cd: f64 = LUMINOUS_EFFICACY_LM_W * i.iter().zip(&w).map(|(i, w)| i * w[1]).sum::<f64>();
            assert!((cd - 250.0).abs() < 1e-9, "{cd}");
            assert!(i.iter().all(|v| *v >= 0.0));
        }
        // A warm light is redder than a cold one.
        let warm = Emission::Led(CieLed::LedB1).band_intensity_w_sr_nm(&bands, 1.0);
        let cold = Emission::Led(CieLed::LedB5).band_intensity_w_sr_nm(&bands, 1.0);
        assert!(warm[15] / warm[2] > cold[15] / cold[2]);
    }

    #[test]
    fn spot_solid_angles() {
        assert!((spot_solid_angle_sr(-1.0, -1.0) - 4.0 * std::f64::consts::PI).abs() < 1e-9);
        // A hard cone of half-angle a: 2π (1 − cos a).
        let c = 30f64.to_radians().cos();
        assert!((spot_solid_angle_sr(c, c) - std::f64::consts::TAU * (1.0 - c)).abs() < 1e-3);
        assert_eq!(spot_profile(0.5, 0.9, 0.8), 0.0);
        assert_eq!(spot_profile(0.95, 0.9, 0.8), 1.0);
        assert!((spot_profile(0.85, 0.9, 0.8) - 0.5).abs() < 1e-12);
    }
}
