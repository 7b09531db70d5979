//! Artificial lights, the camera's housing and its sensor: the scene keys of
//! `[[lights]]`, `[camera.housing]` and `[camera.sensor]` (docs/robotics.md).

use serde::{Deserialize, Serialize};
use undersea_optics::camera::Sensor;
use undersea_optics::lights::{CieLed, Emission};
use undersea_validate::{Limit, ValidationError};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightKind {
    /// Isotropic.
    Point,
    /// A cone around its aim with a smooth edge between `inner_cone_deg` and `outer_cone_deg`.
    Spot,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightMount {
    /// Position and aim in world coordinates (yaw/pitch as the camera's).
    World,
    /// On the camera rig: position [right, up, forward] from the camera's pinhole,
    /// aim yaw/pitch relative to the camera's view (0, 0 = along it).
    Rig,
}

/// A light's emission spectrum: "blackbody" or a CIE LED illuminant by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum LightSpectrum {
    /// Planck's law at `temperature_k`.
    Blackbody,
    /// A CIE LED illuminant ("led-b1" … "led-v2").
    Led(CieLed),
}

impl LightSpectrum {
    fn name(self) -> String {
        match self {
            LightSpectrum::Blackbody => "blackbody".into(),
            // The serde name of the illuminant (one list of names: `CieLed`'s).
            LightSpectrum::Led(l) => toml::Value::try_from(l).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
        }
    }
}

impl From<LightSpectrum> for String {
    fn from(s: LightSpectrum) -> String {
        s.name()
    }
}

impl TryFrom<String> for LightSpectrum {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        let all: Vec<LightSpectrum> = std::iter::once(LightSpectrum::Blackbody).chain(CieLed::ALL.iter().map(|l| LightSpectrum::Led(*l))).collect();
        all.iter().find(|x| x.name() == s).copied().ok_or_else(|| format!("unknown spectrum '{s}': expected one of {}", all.iter().map(|x| x.name()).collect::<Vec<_>>().join(", ")))
    }
}

/// One artificial light (`[[lights]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Light {
    pub kind: LightKind,
    pub mount: LightMount,
    pub position_m: [f64; 3],
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    /// Spot: half-angle of full intensity [deg].
    pub inner_cone_deg: f64,
    /// Spot: half-angle beyond which it is dark [deg].
    pub outer_cone_deg: f64,
    /// Total luminous flux [lm] (dive lights are rated so).
    pub luminous_flux_lm: f64,
    pub spectrum: LightSpectrum,
    /// Blackbody temperature [K] (spectrum = "blackbody").
    pub temperature_k: f64,
}

impl Default for Light {
    fn default() -> Self {
        Self { kind: LightKind::Spot, mount: LightMount::Rig, position_m: [0.0, 0.3, 0.0], yaw_deg: 0.0, pitch_deg: 0.0, inner_cone_deg: 25.0, outer_cone_deg: 35.0, luminous_flux_lm: 5000.0, spectrum: LightSpectrum::Led(CieLed::LedB4), temperature_k: 5000.0 }
    }
}

impl Light {
    pub fn emission(&self) -> Emission {
        match self.spectrum {
            LightSpectrum::Blackbody => Emission::Blackbody { temperature_k: self.temperature_k },
            LightSpectrum::Led(led) => Emission::Led(led),
        }
    }

    /// cos of the inner and outer half-angles (−1, −1 for a point light: everywhere full).
    pub fn cone_cos(&self) -> (f64, f64) {
        match self.kind {
            LightKind::Point => (-1.0, -1.0),
            LightKind::Spot => (self.inner_cone_deg.to_radians().cos(), self.outer_cone_deg.to_radians().cos()),
        }
    }

    /// Axial luminous intensity [cd]: the flux over the profile's solid angle.
    pub fn intensity_cd(&self) -> f64 {
        let (ci, co) = self.cone_cos();
        self.luminous_flux_lm / undersea_optics::lights::spot_solid_angle_sr(ci, co)
    }

    pub fn validate(&self, field: &str) -> Result<(), ValidationError> {
        let f = |k: &str| format!("{field}.{k}");
        for (i, v) in self.position_m.iter().enumerate() {
            LIGHT_POSITION_M.check(&format!("{field}.position_m[{i}]"), *v)?;
        }
        if self.mount == LightMount::World && self.position_m[1] >= 0.0 {
            return Err(ValidationError::Invalid { field: f("position_m[1]"), message: format!("{} m: a world-mounted light must be under water (y < 0; the renderer lights the water only)", self.position_m[1]) });
        }
        crate::scene::ANGLE_DEG.check(&f("yaw_deg"), self.yaw_deg)?;
        crate::scene::PITCH_DEG.check(&f("pitch_deg"), self.pitch_deg)?;
        CONE_DEG.check(&f("inner_cone_deg"), self.inner_cone_deg)?;
        CONE_DEG.check(&f("outer_cone_deg"), self.outer_cone_deg)?;
        if self.kind == LightKind::Spot && self.inner_cone_deg > self.outer_cone_deg {
            return Err(ValidationError::Invalid { field: f("inner_cone_deg"), message: format!("{} deg must not exceed outer_cone_deg ({} deg)", self.inner_cone_deg, self.outer_cone_deg) });
        }
        FLUX_LM.check(&f("luminous_flux_lm"), self.luminous_flux_lm)?;
        TEMPERATURE_K.check(&f("temperature_k"), self.temperature_k)?;
        Ok(())
    }
}

pub const LIGHT_POSITION_M: Limit = Limit::closed(-11000.0, 100_000.0, "m");
pub const CONE_DEG: Limit = Limit::above(0.0, 89.0, "deg");
pub const FLUX_LM: Limit = Limit::closed(0.0, 1e7, "lm");
pub const TEMPERATURE_K: Limit = Limit::closed(1000.0, 40000.0, "K");
/// Most lights the renderer carries.
pub const MAX_LIGHTS: usize = 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PortKind {
    /// A bare pinhole (the lens in the water).
    None,
    /// A plane-parallel window perpendicular to the view: air, glass, water.
    Flat,
    /// A spherical shell; centred on the pinhole it does not refract.
    Dome,
}

/// The camera's housing (`[camera.housing]`): air inside, the port's glass, the medium outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Housing {
    pub port: PortKind,
    /// Flat port: distance from the pinhole to the glass's inner face along the view [m].
    pub port_distance_m: f64,
    /// Glass thickness [m].
    pub glass_thickness_m: f64,
    /// Glass refractive index (BK7 1.517 at 589 nm; acrylic 1.49).
    pub glass_ior: f64,
    /// Dome port: inner radius of the shell [m].
    pub dome_radius_m: f64,
    /// Dome port: the dome's centre relative to the pinhole, [right, up, forward] [m].
    pub dome_offset_m: [f64; 3],
}

impl Default for Housing {
    fn default() -> Self {
        Self { port: PortKind::None, port_distance_m: 0.02, glass_thickness_m: 0.01, glass_ior: 1.517, dome_radius_m: 0.05, dome_offset_m: [0.0, 0.0, 0.0] }
    }
}

pub const PORT_DISTANCE_M: Limit = Limit::above(0.0, 1.0, "m");
pub const GLASS_THICKNESS_M: Limit = Limit::closed(0.0, 0.2, "m");
pub const GLASS_IOR: Limit = Limit::closed(1.0, 2.5, "");
pub const DOME_RADIUS_M: Limit = Limit::above(0.0, 1.0, "m");

impl Housing {
    pub fn validate(&self) -> Result<(), ValidationError> {
        PORT_DISTANCE_M.check("camera.housing.port_distance_m", self.port_distance_m)?;
        GLASS_THICKNESS_M.check("camera.housing.glass_thickness_m", self.glass_thickness_m)?;
        GLASS_IOR.check("camera.housing.glass_ior", self.glass_ior)?;
        DOME_RADIUS_M.check("camera.housing.dome_radius_m", self.dome_radius_m)?;
        let off = self.dome_offset_m;
        for (i, v) in off.iter().enumerate() {
            Limit::closed(-1.0, 1.0, "m").check(&format!("camera.housing.dome_offset_m[{i}]"), *v)?;
        }
        let r = (off[0] * off[0] + off[1] * off[1] + off[2] * off[2]).sqrt();
        if self.port == PortKind::Dome && r >= 0.9 * self.dome_radius_m {
            return Err(ValidationError::Invalid { field: "camera.housing.dome_offset_m".into(), message: format!("|offset| {r:.4} m must be below 0.9 × dome_radius_m ({:.4} m): the pinhole must sit inside the dome", 0.9 * self.dome_radius_m) });
        }
        Ok(())
    }
}

/// The sensor (`[camera.sensor]`): spectral response, vignetting and noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSettings {
    /// "cie-xyz" (colorimetric) or a measured camera (Jiang et al. 2013).
    pub response: Sensor,
    /// Share of the natural cos⁴ falloff applied (0 = none, 1 = full cos⁴ of the field angle).
    pub vignetting: f64,
    /// Shot (Poisson) and read (Gaussian) noise on the exposed image.
    pub noise: bool,
    /// Electrons at the exposure's white (a value of 1 after exposure).
    pub full_well_e: f64,
    /// Read noise [electrons rms].
    pub read_noise_e: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self { response: Sensor::CieXyz, vignetting: 0.0, noise: false, full_well_e: 10000.0, read_noise_e: 3.0, seed: 1 }
    }
}

impl SensorSettings {
    pub fn validate(&self) -> Result<(), ValidationError> {
        Limit::closed(0.0, 1.0, "").check("camera.sensor.vignetting", self.vignetting)?;
        Limit::closed(1.0, 1e7, "electrons").check("camera.sensor.full_well_e", self.full_well_e)?;
        Limit::closed(0.0, 1e4, "electrons").check("camera.sensor.read_noise_e", self.read_noise_e)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::load_scene;

    fn err(sets: &[&str]) -> String {
        load_scene(None, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap_err().to_string()
    }

    #[test]
    fn lights_housing_and_sensor_read_and_errors_name_the_field() {
        let dir = std::env::temp_dir().join(format!("undersea-lights-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("l.toml");
        std::fs::write(&f, "[camera.housing]\nport = \"flat\"\n[camera.sensor]\nresponse = \"canon-5d-mark-ii\"\nnoise = true\n[[lights]]\nkind = \"point\"\nmount = \"world\"\nposition_m = [0.0, -5.0, 0.0]\n[[lights]]\nspectrum = \"blackbody\"\ntemperature_k = 3200.0\n").unwrap();
        let s = load_scene(Some(&f), &[]).unwrap();
        assert_eq!(s.lights.len(), 2);
        assert_eq!(s.camera.housing.port, super::PortKind::Flat);
        assert_eq!(s.camera.sensor.response, undersea_optics::camera::Sensor::Canon5dMarkIi);
        let back: crate::Scene = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        // --set reaches into the list by index.
        let s2 = load_scene(Some(&f), &["lights.1.luminous_flux_lm=1200".to_string()]).unwrap();
        assert_eq!(s2.lights[1].luminous_flux_lm, 1200.0);
        let e = load_scene(Some(&f), &["lights.5.luminous_flux_lm=1".to_string()]).unwrap_err().to_string();
        assert!(e.contains("lights has 2 entries"), "{e}");
        let e = load_scene(Some(&f), &["lights.1.outer_cone_deg=10".to_string()]).unwrap_err().to_string();
        assert!(e.contains("lights[1].inner_cone_deg"), "{e}");
        let e = load_scene(Some(&f), &["lights.0.position_m=[0, 2, 0]".to_string()]).unwrap_err().to_string();
        assert!(e.contains("lights[0].position_m[1]"), "{e}");
        let e = load_scene(Some(&f), &["lights.1.luminous_flux_lm=-3".to_string()]).unwrap_err().to_string();
        assert!(e.contains("lights[1].luminous_flux_lm"), "{e}");
        let e = load_scene(Some(&f), &["lights.1.temperature_k=nan".to_string()]).unwrap_err().to_string();
        assert!(e.contains("lights[1].temperature_k"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
        assert!(err(&["camera.housing.glass_ior=0.5"]).contains("camera.housing.glass_ior"));
        assert!(err(&["camera.housing.port=\"dome\"", "camera.housing.dome_offset_m=[0, 0, 0.2]"]).contains("camera.housing.dome_offset_m"));
        assert!(err(&["camera.sensor.vignetting=2"]).contains("camera.sensor.vignetting"));
        assert!(err(&["camera.sensor.response=\"leica\""]).contains("leica"));
        let e = err(&["lights=[{spectrum=\"led-x\"}]"]);
        assert!(e.contains("lights") && e.contains("led-x") && e.contains("led-b1") && e.contains("blackbody"), "{e}");
    }

    #[test]
    fn a_spot_carries_its_flux() {
        let l = super::Light { kind: super::LightKind::Spot, inner_cone_deg: 30.0, outer_cone_deg: 30.0, luminous_flux_lm: 1000.0, ..Default::default() };
        let omega = std::f64::consts::TAU * (1.0 - 30f64.to_radians().cos());
        assert!((l.intensity_cd() * omega - 1000.0).abs() < 1.0, "{}", l.intensity_cd());
        let p = super::Light { kind: super::LightKind::Point, ..l };
        assert!((p.intensity_cd() - 1000.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-9);
    }
}

#[cfg(test)]
mod shipped_scenes {
    #[test]
    fn every_shipped_scene_file_loads_and_validates() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "toml") {
                crate::load_scene(Some(&p), &[]).unwrap_or_else(|err| panic!("{}: {err}", p.display()));
                n += 1;
            }
        }
        assert!(n >= 8, "{n} scene files");
        let deep = crate::load_scene(Some(&dir.join("deep_sea.toml")), &[]).unwrap();
        assert_eq!((deep.lights.len(), deep.sky.model), (2, crate::scene::SkyModel::None));
        // A heightmap path in a scene file resolves against the file's folder.
        let bathy = crate::load_scene(Some(&dir.join("bathymetry.toml")), &[]).unwrap();
        let hm = std::path::Path::new(&bathy.terrain.heightmap);
        assert!(hm.is_absolute() && hm.is_file(), "{}", hm.display());
        assert!(hm.ends_with("scenes/bathymetry/reef_channel.npy"));
    }
}
