//! # undersea-world
//!
//! The scene resolved into what both renderers see, on the CPU, in f64 and
//! without a GPU: spectral bands and the optics tables, the sun and the sky
//! per band (above and just below the surface), the floor and its albedo,
//! the camera and its housing ([`housing`]), the lights for a camera pose
//! ([`lights`]), the sensor's band weights ([`sensor`]) and tone mapping
//! ([`tonemap`]). The real-time renderer (`undersea-render`) packs a
//! [`World`] into GPU constants; the reference path tracer
//! (`undersea-reference`) reads it directly.

pub mod files;
pub mod geometry;
pub mod heightmap;
pub mod housing;
pub mod light_field;
pub mod lights;
pub mod objects;
pub mod sensor;
pub mod sky;
pub mod terrain;
pub mod tonemap;
pub mod viewer;

use undersea_optics::colour::SpectralBands;
use undersea_optics::gpu_tables::{OpticsTables, TableConfig};
use undersea_optics::model::Case1Water;
use undersea_optics::phase::ParticlePhase;
use undersea_scene::Scene;

pub use geometry::{camera_basis, rig_to_world, sun_direction};
pub use lights::{Lights, PlacedLight};
pub use sky::{Sky, Sun};
pub use objects::Objects;
pub use terrain::Floor;

/// The camera's near plane [m]: both renderers start view rays here.
pub const NEAR_M: f64 = 0.05;

/// A rock's albedo relative to the floor's (the SDF reef's boulders).
pub const ROCK_ALBEDO_FACTOR: f64 = 0.45;

/// The view's optical depth beyond which the water is opaque: e^{−14} ≈ 8·10⁻⁷ of what lies behind arrives.
pub const OPAQUE_TAU: f64 = 14.0;

/// A setting the world cannot be built from (the field and why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct WorldError {
    pub field: String,
    pub message: String,
}

/// Everything about a scene that does not change per pixel or with the camera pose.
#[derive(Debug, Clone)]
pub struct World {
    pub bands: SpectralBands,
    pub water: Case1Water,
    pub particle: ParticlePhase,
    /// The water column's band IOPs and their depth integrals.
    pub tables: OpticsTables,
    /// Index of refraction of the water.
    pub ior: f64,
    pub sun: Sun,
    pub sky: Sky,
    /// The sky's light just below a flat surface, per band [W/(m²·nm)].
    pub sky_ed_below: Vec<f64>,
    /// The floor's band-averaged albedo.
    pub floor_albedo: Vec<f64>,
    pub floor: Floor,
    /// The scene's mesh objects (`[[objects]]`), placed, in one hierarchy.
    pub objects: std::sync::Arc<Objects>,
    /// Their materials' band albedos, row-major [material][band].
    pub object_albedo: Vec<f64>,
    /// The texels' uplift for these bands (`Some` when a material has a texture).
    pub object_cube: Option<std::sync::Arc<objects::uplift::BandCube>>,
    /// The sensor's band weights (X, Y, Z or the camera's raw response) [nm] and its XYZ → raw matrix.
    pub sensor_weights: Vec<[f64; 3]>,
    pub xyz_to_raw: [[f64; 3]; 3],
    /// CIE x̄ȳz̄ band weights [nm] (the sky's luminance, whatever the sensor).
    pub cie_weights: Vec<[f64; 3]>,
    /// The particle phase function's share within `render.forward_scatter_deg` (F: the view's attenuation is c − F b_p).
    pub forward_share: f64,
    /// The distance beyond which every band is opaque (the view's optical depth
    /// exceeds [`OPAQUE_TAU`] in the clearest band at its clearest depth) [m].
    pub opaque_distance_m: f64,
    pub lights: Lights,
}

impl World {
    pub fn new(scene: &Scene) -> Result<Self, WorldError> {
        let optics = &scene.water.optics;
        let invalid = |e: undersea_validate::ValidationError| WorldError { field: format!("water.optics.{}", e.field()), message: e.to_string() };
        let bands = optics.bands().map_err(invalid)?;
        let water = optics.water().map_err(invalid)?;
        let particle = optics.particle_phase().map_err(invalid)?;
        let t = &scene.terrain;
        let floor = Floor::new(t)?;
        let objects = Objects::load_cached(&scene.objects)?;
        let max_depth_m = (10.0 - floor.band_m().0).max(t.depth_m + t.relief_m + 10.0).max(60.0).max(-scene.camera.position_m[1] + 20.0);
        let cfg = TableConfig { depth_step_m: 0.25, max_depth_m, sun_zenith_deg: scene.sun.zenith_deg, phase_count: 512, water_ior: scene.water.ior };
        let tables = OpticsTables::build(&water, &bands, particle, &cfg).map_err(invalid)?;
        let sky = Sky::new(scene, &bands);
        let sun = Sun::new(scene, &bands, &sky.shape);
        let sky_ed_below = sky::sky_ed_below(&sky, scene.water.ior);
        let nb = bands.count();
        let floor_albedo = (0..nb).map(|b| bands.band_average(b, |l| t.albedo.at(l))).collect();
        let (sensor_weights, xyz_to_raw) = scene.camera.sensor.response.band_weights(&bands);
        let cie_weights = bands.xyz_weights();
        let forward_share = particle.cdf_angle(scene.render.forward_scatter_deg.to_radians());
        let c_min = tables
            .iops
            .iter()
            .map(|i| i.sigma_t_per_m as f64 - forward_share * i.sigma_s_per_m as f64 * (1.0 - i.water_scattering_fraction as f64))
            .fold(f64::INFINITY, f64::min);
        let opaque_distance_m = (OPAQUE_TAU / c_min.max(1e-6)).min(1e6);
        Ok(Self {
            lights: Lights::new(scene, &bands),
            water,
            particle,
            tables,
            ior: scene.water.ior,
            sun,
            sky,
            sky_ed_below,
            floor_albedo,
            floor,
            object_albedo: objects.band_albedos(&bands),
            object_cube: objects.has_textures().then(|| objects::uplift::BandCube::cached(&bands)),
            objects,
            sensor_weights,
            xyz_to_raw,
            cie_weights,
            forward_share,
            opaque_distance_m,
            bands,
        })
    }

    /// Downwelling irradiance just below a flat surface, sun and sky, per band [W/(m²·nm)].
    pub fn ed_below(&self) -> Vec<f64> {
        self.sun.ed_below.iter().zip(&self.sky_ed_below).map(|(a, b)| a + b).collect()
    }
}

/// The side [m] and grid size of the wave patch the caustics' periodic
/// (far-field) map traces the sun's light through: the sea's finest cascade,
/// `patch_m / cascade_ratio^(cascades − 1)`; None for a flat sea or with the
/// caustics off. Near the camera the caustics trace every cascade. Cheap (no
/// spectrum is synthesised): the renderer asks for it on every view change.
pub fn light_patch(scene: &Scene) -> Option<(f64, usize)> {
    let c = &scene.caustics;
    let s = &scene.water.surface;
    ((c.surface || c.volume) && s.wind_mps > 0.0).then(|| (s.patch_m / s.cascade_ratio.powi(s.cascades as i32 - 1), s.resolution))
}

/// How many of the sea's cascades the real-time renderer draws (surface
/// heights, normals, Snell's window, the mirror): both of two, else the first
/// alone (0 for a calm sea). The AOVs' CPU surface uses the same ones.
pub fn drawn_cascades(surface: &undersea_ocean::OceanSettings) -> usize {
    match (surface.wind_mps > 0.0, surface.cascades) {
        (false, _) => 0,
        (true, 2) => 2,
        (true, _) => 1,
    }
}

/// The finest cascade of [`light_patch`] alone, synthesised (for the CPU
/// light tracing the caustic maps are checked against).
pub fn light_ocean(scene: &Scene) -> Option<undersea_ocean::cascade::Ocean> {
    light_patch(scene)?;
    let mut ocean = scene.water.surface.ocean().ok()?;
    let last = ocean.patches.len() - 1;
    ocean.patches.swap(0, last);
    ocean.bands.swap(0, last);
    ocean.patches.truncate(1);
    ocean.bands.truncate(1);
    Some(ocean)
}
