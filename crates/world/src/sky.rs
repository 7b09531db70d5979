//! The sky and the sun above the water, per spectral band: the Preetham sky
//! (or a uniform one, or none), the sun's beam and disk radiance, and what a
//! flat surface lets through (exact Fresnel, SPEC conventions).

use undersea_optics::colour::SpectralBands;
use undersea_optics::fresnel;
use undersea_optics::sky::{sun_irradiance_w_m2_nm, DaylightBands, PreethamSky, SUN_ANGULAR_RADIUS_RAD};
use undersea_scene::scene::{SkyModel, SkySpectrum};
use undersea_scene::Scene;

use crate::geometry::{dot, sun_direction, V3};

/// Band-averaged spectral shape of the uniform sky and sun (`sky.spectrum`), and of the Preetham sky's scale.
pub fn sky_shape(scene: &Scene, bands: &SpectralBands) -> Vec<f64> {
    (0..bands.count())
        .map(|b| match scene.sky.spectrum {
            SkySpectrum::Flat => 1.0,
            SkySpectrum::D65 => bands.band_average(b, undersea_optics::colour::cie_d65) / 100.0,
        })
        .collect()
}

/// The sky of a scene in its bands (CPU reference of the shader's `sky_radiance`).
#[derive(Debug, Clone)]
pub struct Sky {
    pub model: SkyModel,
    /// The uniform sky's radiance scale (`sky.radiance`) [W/(m²·sr·nm)].
    pub uniform_radiance: f64,
    /// Band-averaged spectral shape (`sky_shape`).
    pub shape: Vec<f64>,
    pub daylight: DaylightBands,
    pub preetham: PreethamSky,
    /// Unit vector toward the sun.
    pub sun: V3,
}

impl Sky {
    pub fn new(scene: &Scene, bands: &SpectralBands) -> Self {
        Self {
            model: scene.sky.model,
            uniform_radiance: scene.sky.radiance,
            shape: sky_shape(scene, bands),
            daylight: DaylightBands::new(bands),
            preetham: PreethamSky::new(scene.sky.turbidity, scene.sun.zenith_deg.to_radians()),
            sun: sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg),
        }
    }

    /// The sky's band radiance [W/(m²·sr·nm)] seen in the world direction `dir` (unit, pointing at the sky).
    pub fn band_radiance(&self, dir: V3) -> Vec<f64> {
        match self.model {
            SkyModel::Uniform => self.shape.iter().map(|s| s * self.uniform_radiance).collect(),
            SkyModel::None => vec![0.0; self.shape.len()],
            SkyModel::Preetham => {
                let theta = dir[1].clamp(1e-3, 1.0).acos();
                let gamma = dot(dir, self.sun).clamp(-1.0, 1.0).acos();
                self.preetham.band_radiance(&self.daylight, theta, gamma)
            }
        }
    }

    /// The band-averaged CIE daylight basis S₀, S₁, S₂ the shader mixes (for the uniform sky S₀ is its shape).
    pub fn basis(&self) -> [Vec<f64>; 3] {
        let nb = self.shape.len();
        match self.model {
            SkyModel::Preetham => std::array::from_fn(|k| self.daylight.basis.iter().map(|b| b[k]).collect()),
            SkyModel::Uniform => [self.shape.clone(), vec![0.0; nb], vec![0.0; nb]],
            SkyModel::None => [vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]],
        }
    }
}

/// The sun: its direction above and in the water and its light per band.
#[derive(Debug, Clone)]
pub struct Sun {
    /// Unit vector toward the sun (above water).
    pub dir: V3,
    /// Propagation direction of the refracted sun in water (pointing down).
    pub dir_water: V3,
    /// cos θ_w of the refracted sun.
    pub cos_water: f64,
    /// Fresnel reflectance of a flat surface for the sun.
    pub fresnel_r: f64,
    /// Cosine of the sun's angular radius.
    pub cos_radius: f64,
    /// Beam-normal irradiance above the surface [W/(m²·nm)].
    pub beam: Vec<f64>,
    /// Radiance inside the disk [W/(m²·sr·nm)].
    pub radiance: Vec<f64>,
    /// Downwelling irradiance just below a flat surface [W/(m²·nm)].
    pub ed_below: Vec<f64>,
}

impl Sun {
    pub fn new(scene: &Scene, bands: &SpectralBands, shape: &[f64]) -> Self {
        let n_w = scene.water.ior;
        let dir = sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
        let cos_s = dir[1];
        let cos_water = fresnel::refracted_cos(cos_s, 1.0, n_w).unwrap_or(1.0);
        // Refracted propagation direction: horizontal part scaled by 1/n, pointing down.
        let dir_water = [-dir[0] / n_w, -cos_water, -dir[2] / n_w];
        let fresnel_r = fresnel::reflectance(cos_s, 1.0, n_w);
        let nb = bands.count();
        let beam: Vec<f64> = match scene.sky.model {
            SkyModel::Preetham => (0..nb).map(|b| bands.band_average(b, |l| sun_irradiance_w_m2_nm(l, scene.sky.turbidity, scene.sun.zenith_deg.to_radians()))).collect(),
            SkyModel::Uniform => shape.iter().map(|s| s * scene.sun.irradiance).collect(),
            SkyModel::None => vec![0.0; nb],
        };
        let solid_angle = 2.0 * std::f64::consts::PI * (1.0 - SUN_ANGULAR_RADIUS_RAD.cos());
        let radiance = beam.iter().map(|e| e / solid_angle).collect();
        let ed_below = beam.iter().map(|e| (1.0 - fresnel_r) * e * cos_s).collect();
        Self { dir, dir_water, cos_water, fresnel_r, cos_radius: SUN_ANGULAR_RADIUS_RAD.cos(), beam, radiance, ed_below }
    }
}

/// Sky light transmitted into the water through a flat surface:
/// ∫ (1 − R(θ)) L(θ, φ) cos θ dω over the upper hemisphere, per band [W/(m²·nm)].
pub fn sky_ed_below(sky: &Sky, ior: f64) -> Vec<f64> {
    let nb = sky.shape.len();
    let (nt, np) = (48usize, 96usize);
    let mut ed = vec![0.0; nb];
    for i in 0..nt {
        let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
        let trans = 1.0 - fresnel::reflectance(th.cos(), 1.0, ior);
        for j in 0..np {
            let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let dir = [th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()];
            let l = sky.band_radiance(dir);
            let w = trans * th.cos() * th.sin() * (std::f64::consts::FRAC_PI_2 / nt as f64) * (std::f64::consts::TAU / np as f64);
            for b in 0..nb {
                ed[b] += w * l[b];
            }
        }
    }
    ed
}
