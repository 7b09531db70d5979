//! The `[water.surface]` settings (scene files, `undersea ocean` flags, GUI).

use serde::{Deserialize, Serialize};
use undersea_validate::{Limit, Result, ValidationError};

use crate::cascade::Ocean;
use crate::dispersion::Dispersion;
use crate::patch::{Band, Patch};
use crate::spectrum::{JonswapAlpha, SpectrumKind, WaveSpectrum};

pub const RESOLUTION: Limit = Limit::closed(16.0, 2048.0, "(a power of two)");
pub const PATCH_M: Limit = Limit::above(0.0, 100_000.0, "m");
pub const WIND_MPS: Limit = Limit::closed(0.0, 60.0, "m/s");
pub const WIND_DIR_DEG: Limit = Limit::closed(-360.0, 360.0, "deg");
pub const FETCH_KM: Limit = Limit::above(0.0, 100_000.0, "km");
pub const DEPTH_M: Limit = Limit::above(0.0, 11_000.0, "m");
pub const CHOPPINESS: Limit = Limit::closed(0.0, 4.0, "");
pub const SWELL: Limit = Limit::closed(0.0, 1.0, "");
pub const TIME_S: Limit = Limit::closed(-1.0e7, 1.0e7, "s");
pub const CASCADES: Limit = Limit::closed(1.0, 4.0, "cascades");
pub const CASCADE_RATIO: Limit = Limit::closed(2.0, 64.0, "");

/// Cycles per patch of the smaller cascade at the band boundary between two cascades.
pub const BOUNDARY_CYCLES: f64 = 4.0;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OceanSettings {
    /// Grid size N of each patch (a power of two, 16–2048).
    pub resolution: usize,
    /// Side L of the largest patch [m].
    pub patch_m: f64,
    /// Wind speed U₁₀ 10 m above the sea [m/s]; 0 gives a flat surface.
    pub wind_mps: f64,
    /// Direction the wind blows toward [deg]: 0 = +x, 90 = +z.
    pub wind_dir_deg: f64,
    /// `jonswap` (default, Horvath 2015) or `phillips` (Tessendorf, as in the thesis).
    pub spectrum: SpectrumKind,
    /// Fetch for JONSWAP [km] (growth stops at full development, ≈ 190 km at 10 m/s).
    pub fetch_km: f64,
    /// Water depth for finite-depth dispersion and TMA [m]; absent = deep water.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
    /// Choppiness u of the horizontal displacement (0 = none, 1 = Gerstner-like).
    pub choppiness: f64,
    /// Swell ξ of the Horvath spreading (0 = wind sea, 1 = long-crested swell).
    pub swell: f64,
    /// JONSWAP α: `growth-law` (default) or `hasselmann-regression`.
    pub jonswap_alpha: JonswapAlpha,
    /// Seed of the random phases (same seed, same sea).
    pub seed: u64,
    /// Number of cascades (patches of side L, L/r, L/r², …) for rendering.
    pub cascades: usize,
    /// Ratio r between successive cascade sizes (not an integer, so tiles do not align).
    pub cascade_ratio: f64,
}

impl Default for OceanSettings {
    fn default() -> Self {
        Self {
            resolution: 256,
            patch_m: 250.0,
            wind_mps: 6.0,
            wind_dir_deg: 0.0,
            spectrum: SpectrumKind::Jonswap,
            fetch_km: 100.0,
            depth_m: None,
            choppiness: 1.0,
            swell: 0.0,
            jonswap_alpha: JonswapAlpha::GrowthLaw,
            seed: 1,
            cascades: 2,
            cascade_ratio: 7.3,
        }
    }
}

impl OceanSettings {
    pub fn validate(&self) -> Result<()> {
        let n = self.resolution;
        RESOLUTION.check("resolution", n as f64)?;
        if !n.is_power_of_two() {
            return Err(ValidationError::OutOfRange { field: "resolution".into(), value: n.to_string(), range: RESOLUTION.describe() });
        }
        PATCH_M.check("patch_m", self.patch_m)?;
        WIND_MPS.check("wind_mps", self.wind_mps)?;
        WIND_DIR_DEG.check("wind_dir_deg", self.wind_dir_deg)?;
        FETCH_KM.check("fetch_km", self.fetch_km)?;
        if let Some(d) = self.depth_m {
            DEPTH_M.check("depth_m", d)?;
        }
        CHOPPINESS.check("choppiness", self.choppiness)?;
        SWELL.check("swell", self.swell)?;
        CASCADES.check("cascades", self.cascades as f64)?;
        CASCADE_RATIO.check("cascade_ratio", self.cascade_ratio)?;
        if self.cascades > 1 && 2.0 * BOUNDARY_CYCLES * self.cascade_ratio >= n as f64 {
            return Err(ValidationError::Invalid {
                field: "cascade_ratio".into(),
                message: format!(
                    "{} is too large for resolution {n}: the band boundary (4 cycles of the smaller patch) must lie below the larger patch's Nyquist, i.e. cascade_ratio < {} (or resolution > {}, or cascades = 1)",
                    self.cascade_ratio,
                    n as f64 / (2.0 * BOUNDARY_CYCLES),
                    2.0 * BOUNDARY_CYCLES * self.cascade_ratio
                ),
            });
        }
        Ok(())
    }

    pub fn dispersion(&self) -> Dispersion {
        match self.depth_m {
            Some(depth_m) => Dispersion::FiniteDepth { depth_m },
            None => Dispersion::Deep,
        }
    }

    pub fn spectrum(&self) -> WaveSpectrum {
        WaveSpectrum::new(
            self.spectrum,
            self.wind_mps,
            self.wind_dir_deg.to_radians(),
            self.fetch_km * 1000.0,
            self.swell,
            self.dispersion(),
            self.jonswap_alpha,
        )
    }

    /// A single full-band patch of side `patch_m` (what `undersea ocean` writes).
    pub fn single_patch(&self) -> Result<Patch> {
        self.validate()?;
        Ok(Patch::new(&self.spectrum(), self.resolution, self.patch_m, self.choppiness, self.seed, Band::ALL))
    }

    /// The cascades for rendering.
    pub fn ocean(&self) -> Result<Ocean> {
        self.validate()?;
        Ok(Ocean::new(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_fields() {
        let bad = |f: fn(&mut OceanSettings)| {
            let mut s = OceanSettings::default();
            f(&mut s);
            s.validate().unwrap_err().field().to_string()
        };
        assert_eq!(bad(|s| s.resolution = 100), "resolution");
        assert_eq!(bad(|s| s.resolution = 4096), "resolution");
        assert_eq!(bad(|s| s.patch_m = 0.0), "patch_m");
        assert_eq!(bad(|s| s.wind_mps = -1.0), "wind_mps");
        assert_eq!(bad(|s| s.wind_mps = f64::NAN), "wind_mps");
        assert_eq!(bad(|s| s.fetch_km = f64::INFINITY), "fetch_km");
        assert_eq!(bad(|s| s.depth_m = Some(-2.0)), "depth_m");
        assert_eq!(bad(|s| {
            s.resolution = 32;
            s.cascade_ratio = 7.3
        }), "cascade_ratio");
        OceanSettings::default().validate().unwrap();
        let t: OceanSettings = toml::from_str("wind_mps = 12.0\nspectrum = \"phillips\"").unwrap();
        assert_eq!(t.spectrum, SpectrumKind::Phillips);
        assert!(toml::from_str::<OceanSettings>("wind_kts = 3").is_err());
    }
}
