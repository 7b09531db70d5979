//! The scene settings tree and how files and `--set` overrides fill it.

use std::path::Path;

use serde::{Deserialize, Serialize};
use undersea_ocean::OceanSettings;
use undersea_optics::settings::WaterOpticsSettings;
use undersea_validate::{Limit, ValidationError};

use crate::albedo::Albedo;
use crate::devices::{Housing, Light, SensorSettings, MAX_LIGHTS};

pub const SCHEMA_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    pub schema_version: u32,
    pub camera: Camera,
    pub sun: Sun,
    pub sky: Sky,
    pub water: Water,
    pub terrain: Terrain,
    pub caustics: Caustics,
    pub render: Render,
    /// Artificial lights (`[[lights]]` tables; none by default).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<Light>,
    /// Mesh objects (`[[objects]]` tables: glTF 2.0 files placed in the world; none by default).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<Object>,
}

/// A mesh placed in the world (docs/scenes.md): a glTF 2.0 file (.gltf with
/// its buffers, or .glb), a Wavefront .obj (with its .mtl) or an STL whose own frame
/// (y up, the asset's front along +z, metres) is scaled, rotated and moved to `position_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Object {
    /// The glTF (.gltf, .glb) or OBJ file; a relative path in a scene file resolves against the scene file's folder.
    pub file: String,
    /// Where the asset's origin goes [m] (world: y up, depth = −y).
    pub position_m: [f64; 3],
    /// [yaw, pitch, roll] [deg], the camera's conventions: the asset's front
    /// (+z) turns to the direction a camera with this yaw and pitch looks
    /// (yaw 0 along +x, 90 along +z; pitch + up), then rolls about it (+ turns
    /// its up toward its right).
    pub rotation_deg: [f64; 3],
    /// Uniform scale of the asset (1 = its own metres).
    pub scale: f64,
    /// Semantic class (free text): the `semantic` AOV gives one id per distinct label.
    pub label: String,
}

impl Default for Object {
    fn default() -> Self {
        Self { file: String::new(), position_m: [0.0; 3], rotation_deg: [0.0; 3], scale: 1.0, label: String::new() }
    }
}

/// Most `[[objects]]` a scene may hold.
pub const MAX_OBJECTS: usize = 256;
pub const OBJECT_SCALE: Limit = Limit::above(0.0, 10_000.0, "");

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Caustics {
    /// Surface caustics on the floor (photon grid → caustics map).
    pub surface: bool,
    /// Photons per side of the photon grid over one surface period.
    pub photon_grid: u32,
    /// Texels per side of the caustics map (one floor period).
    pub map_resolution: u32,
    /// Largest compression ratio a caustic triangle may carry (focal points).
    pub max_compression: f64,
    /// Volumetric caustics (god rays): the beams' cross-sections at depth slices.
    pub volume: bool,
    /// Number of depth slices of the volumetric caustics.
    pub volume_slices: u32,
    /// Depth down to which the beams are sliced [m].
    pub volume_depth_m: f64,
    /// Texels per side of each slice.
    pub volume_map_resolution: u32,
    /// Photons per side of the coarse beam grid of the volumetric caustics
    /// (each beam is then tessellated adaptively, up to `volume_tessellation`).
    pub volume_photon_grid: u32,
    /// Most subdivisions per side of one beam (1 = no tessellation).
    pub volume_tessellation: u32,
    /// Edge-aware (depth/normal) spatial filter of the floor caustics on
    /// screen: radius in pixels (0 = off).
    pub denoise_radius_px: u32,
    /// Side of the camera-centred floor map traced through the whole sea
    /// (every cascade, not tiled) [m]; 0 = none. Its `map_resolution` texels
    /// resolve the caustic filaments a near camera sees (1.6 cm at 8 m); the
    /// periodic map of the finest cascade covers the floor beyond it.
    pub near_map_m: f64,
    /// Side of the camera-centred window of the volume slices traced through
    /// the whole sea (every cascade, not tiled) [m]; 0 = none. Its beams
    /// (`volume_photon_grid` per side, tessellated as the periodic ones) carry
    /// the shafts of the waves longer than the finest cascade; the periodic
    /// slices of the finest cascade fill the water beyond it.
    pub volume_window_m: f64,
}

impl Default for Caustics {
    fn default() -> Self {
        Self { surface: true, photon_grid: 256, map_resolution: 512, max_compression: 50.0, volume: true, volume_slices: 16, volume_depth_m: 32.0, volume_map_resolution: 256, volume_photon_grid: 64, volume_tessellation: 4, denoise_radius_px: 0, near_map_m: 8.0, volume_window_m: 16.0 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Camera {
    pub position_m: [f64; 3],
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    pub vfov_deg: f64,
    /// The housing's port in front of the lens.
    pub housing: Housing,
    /// Spectral response, vignetting and noise.
    pub sensor: SensorSettings,
    /// Optional camera path for `undersea video`: keys at wave times `time_s`
    /// (`[[camera.path]]` tables), Catmull–Rom in position, shortest-way linear in yaw, linear in pitch.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub path: Vec<CameraKey>,
}

/// One key of a camera path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraKey {
    /// Wave time at which the camera is here [s] (strictly increasing along the path).
    pub time_s: f64,
    pub position_m: [f64; 3],
    pub yaw_deg: f64,
    pub pitch_deg: f64,
}

impl Camera {
    /// The camera at wave time `t_s`: on its path when it has one (held at the
    /// ends), itself otherwise.
    pub fn at(&self, t_s: f64) -> Camera {
        let p = &self.path;
        let Some(first) = p.first() else { return self.clone() };
        let last = &p[p.len() - 1];
        let key = |k: &CameraKey| Camera { position_m: k.position_m, yaw_deg: k.yaw_deg, pitch_deg: k.pitch_deg, ..self.clone() };
        if p.len() == 1 || t_s <= first.time_s {
            return key(first);
        }
        if t_s >= last.time_s {
            return key(last);
        }
        let i = p.windows(2).position(|w| t_s < w[1].time_s).unwrap_or(p.len() - 2);
        let (a, b) = (&p[i], &p[i + 1]);
        let u = (t_s - a.time_s) / (b.time_s - a.time_s);
        // Catmull–Rom through the neighbours (the end keys are repeated).
        let p0 = if i > 0 { p[i - 1].position_m } else { a.position_m };
        let p3 = if i + 2 < p.len() { p[i + 2].position_m } else { b.position_m };
        let (p1, p2) = (a.position_m, b.position_m);
        let (u2, u3) = (u * u, u * u * u);
        let position_m = std::array::from_fn(|k| 0.5 * (2.0 * p1[k] + (p2[k] - p0[k]) * u + (2.0 * p0[k] - 5.0 * p1[k] + 4.0 * p2[k] - p3[k]) * u2 + (3.0 * p1[k] - p0[k] - 3.0 * p2[k] + p3[k]) * u3));
        let dyaw = (b.yaw_deg - a.yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
        Camera { position_m, yaw_deg: (a.yaw_deg + u * dyaw).rem_euclid(360.0), pitch_deg: a.pitch_deg + u * (b.pitch_deg - a.pitch_deg), ..self.clone() }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sun {
    pub zenith_deg: f64,
    pub azimuth_deg: f64,
    /// Beam-normal irradiance above the surface for `sky.model = "uniform"` (relative units).
    pub irradiance: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SkyModel {
    Preetham,
    Uniform,
    /// No daylight at all (night, the deep sea): only artificial lights.
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SkySpectrum {
    D65,
    Flat,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sky {
    pub model: SkyModel,
    pub turbidity: f64,
    /// Spectral shape of sun and sky for `model = "uniform"`.
    pub spectrum: SkySpectrum,
    /// Constant sky radiance for `model = "uniform"` (same relative units as `sun.irradiance`).
    pub radiance: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Water {
    pub ior: f64,
    pub surface: OceanSettings,
    pub optics: WaterOpticsSettings,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TerrainKind {
    Flat,
    Sdf,
    /// Measured bathymetry (`terrain.heightmap`), with the SDF's fBM detail and rocks on top.
    Heightmap,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Terrain {
    pub kind: TerrainKind,
    pub depth_m: f64,
    pub albedo: Albedo,
    pub relief_m: f64,
    pub feature_size_m: f64,
    pub rock_density: f64,
    pub rock_radius_m: f64,
    pub seed: u32,
    /// heightmap: the elevation grid (.npy float32/float64 2-D, 16-bit grey .png with
    /// `heightmap_range_m`, or a float GeoTIFF with its no-data value); a relative path
    /// in a scene file resolves against the scene file's folder.
    pub heightmap: String,
    /// heightmap: its size along x and z [m] (the first and last samples lie on the edges).
    pub heightmap_extent_m: [f64; 2],
    /// heightmap: its corner of smallest x and z [m] (row 0 lies at this z, column 0 at this x).
    pub heightmap_origin_m: [f64; 2],
    /// heightmap (.png only): the elevations [m] of grey 0 and 65535.
    pub heightmap_range_m: [f64; 2],
}

/// The display transform (docs/display.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tonemap {
    /// Sobotka's AgX: log2 encoding of an inset gamut, a sigmoid, the outset
    /// back; bright colours desaturate toward white.
    Agx,
    /// The Khronos PBR Neutral curve: linear below 0.76, then a compressing
    /// shoulder that desaturates toward white.
    PbrNeutral,
    /// Narkowicz's (2015) per-channel fit of the ACES filmic curve (the curve
    /// before AgX; bright saturated colours stay saturated).
    AcesFitted,
}

impl Tonemap {
    pub const ALL: [Tonemap; 3] = [Tonemap::Agx, Tonemap::PbrNeutral, Tonemap::AcesFitted];

    pub fn name(self) -> &'static str {
        match self {
            Tonemap::Agx => "agx",
            Tonemap::PbrNeutral => "pbr-neutral",
            Tonemap::AcesFitted => "aces-fitted",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Render {
    pub width: u32,
    pub height: u32,
    pub march_steps: u32,
    /// Exposure EV100 (manual): pixel = luminance / (1.2 · 2^EV).
    pub exposure_ev: f64,
    /// Meter the exposure from the image (its log-average luminance, as a
    /// camera's reflected-light meter does) instead of `exposure_ev`; off by
    /// default so that stills and datasets stay radiometric.
    pub auto_exposure: bool,
    /// With `auto_exposure`: stops brighter (+) or darker (−) than metered.
    pub exposure_compensation_ev: f64,
    /// With `auto_exposure`, in the viewer and videos: the time constant [s]
    /// with which the exposure follows the meter (EV_t moves 1 − e^(−Δt/τ) of
    /// the way to the metered EV per frame; 0 = at once, which flickers).
    pub exposure_adaptation_s: f64,
    /// The display transform from scene light to the screen (docs/display.md).
    pub tonemap: Tonemap,
    pub time_s: f64,
    /// Temporal accumulation (frames of history, 1 = off) of a running view
    /// (viewer, video): the view-ray march is jittered per frame and the
    /// history reprojected to the new camera and clamped to the new frame.
    pub temporal_frames: u32,
    /// Frames a still (`undersea render`) accumulates at a fixed camera and time.
    pub still_frames: u32,
    /// Internal resolution of the interactive viewer relative to its image area (0.1–1).
    pub viewer_scale: f64,
    /// On a device too slow for the full frame, the viewer shows a cheaper preview while the view changes.
    pub viewer_preview: bool,
    /// Particle scattering within this angle of a view ray is taken to stay on
    /// it (the view's attenuation is c − F·b_p, F the phase function's share
    /// within the angle); 0 = the thesis's beam attenuation c (docs/EVALUATION.md).
    pub forward_scatter_deg: f64,
    /// The multiple-scattering (diffuse light) term of the view-ray march; off
    /// leaves single scattering alone (for validation against the reference).
    pub multiple_scattering: bool,
    /// Spread the forward-scattered share of each pixel's direct signal (the
    /// particle scattering within `forward_scatter_deg`) by its small-angle
    /// blur (Jaffe–McGlamery's forward component); off by default.
    pub forward_scatter_blur: bool,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            camera: Camera::default(),
            sun: Sun::default(),
            sky: Sky::default(),
            water: Water::default(),
            terrain: Terrain::default(),
            caustics: Caustics::default(),
            render: Render::default(),
            lights: Vec::new(),
            objects: Vec::new(),
        }
    }
}

impl Default for Camera {
    fn default() -> Self {
        // Under water at 10 m, looking toward the sun (azimuth 0 = +x), 25° up, wide lens:
        // Snell's window at the top, the reef floor at the bottom.
        Self { position_m: [0.0, -10.0, 0.0], yaw_deg: 0.0, pitch_deg: 25.0, vfov_deg: 90.0, housing: Housing::default(), sensor: SensorSettings::default(), path: Vec::new() }
    }
}

impl Default for Sun {
    fn default() -> Self {
        Self { zenith_deg: 35.0, azimuth_deg: 0.0, irradiance: 1.0 }
    }
}

impl Default for Sky {
    fn default() -> Self {
        Self { model: SkyModel::Preetham, turbidity: 2.5, spectrum: SkySpectrum::D65, radiance: 0.05 }
    }
}

impl Default for Water {
    fn default() -> Self {
        Self {
            ior: undersea_optics::fresnel::SEAWATER_IOR,
            surface: OceanSettings { wind_mps: 4.0, patch_m: 120.0, resolution: 256, cascades: 2, cascade_ratio: 15.0, choppiness: 0.8, ..Default::default() },
            optics: WaterOpticsSettings { preset: Some("deep-chlorophyll-maximum".into()), ..Default::default() },
        }
    }
}

impl Default for Terrain {
    fn default() -> Self {
        Self { kind: TerrainKind::Sdf, depth_m: 14.0, albedo: Albedo::Named("sand".into()), relief_m: 4.0, feature_size_m: 30.0, rock_density: 0.25, rock_radius_m: 1.6, seed: 3, heightmap: String::new(), heightmap_extent_m: [100.0, 100.0], heightmap_origin_m: [-50.0, -50.0], heightmap_range_m: [0.0, 0.0] }
    }
}

impl Default for Render {
    fn default() -> Self {
        Self { width: 1280, height: 720, march_steps: 8, exposure_ev: 12.5, auto_exposure: false, exposure_compensation_ev: 0.0, exposure_adaptation_s: 0.5, tonemap: Tonemap::Agx, time_s: 0.0, temporal_frames: 8, still_frames: 1, viewer_scale: 1.0, viewer_preview: true, forward_scatter_deg: 3.0, multiple_scattering: true, forward_scatter_blur: false }
    }
}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{path}: cannot read the scene file: {message}")]
    Io { path: String, message: String },
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{0}")]
    Invalid(ValidationError),
    #[error("--set {0}")]
    Set(String),
}

pub const CAMERA_POSITION_M: Limit = Limit::closed(-11000.0, 100_000.0, "m");
pub const ANGLE_DEG: Limit = Limit::closed(-3600.0, 3600.0, "deg");
pub const PITCH_DEG: Limit = Limit::closed(-90.0, 90.0, "deg");
pub const VFOV_DEG: Limit = Limit::above(0.0, 170.0, "deg");
pub const SUN_ZENITH_DEG: Limit = Limit::closed(0.0, 89.0, "deg");
pub const TURBIDITY: Limit = Limit::closed(1.7, 10.0, "");
pub const RELATIVE: Limit = Limit::closed(0.0, 1e9, "(relative units)");
pub const IOR: Limit = Limit::closed(1.0, 2.0, "");
pub const TERRAIN_DEPTH_M: Limit = Limit::above(0.0, 11000.0, "m");
/// A heightmap's side [m].
pub const HEIGHTMAP_EXTENT_M: Limit = Limit::closed(0.1, 100_000.0, "m");
/// An elevation relative to the sea surface [m] (the deepest trench to a coast's cliffs).
pub const ELEVATION_M: Limit = Limit::closed(-11_000.0, 1_000.0, "m");
pub const RELIEF_M: Limit = Limit::closed(0.0, 1000.0, "m");
pub const FEATURE_M: Limit = Limit::above(0.0, 10000.0, "m");
pub const ROCK_DENSITY: Limit = Limit::closed(0.0, 1.0, "");
pub const ROCK_RADIUS_M: Limit = Limit::above(0.0, 100.0, "m");
pub const IMAGE_SIZE: Limit = Limit::closed(1.0, 65536.0, "pixels");
pub const MARCH_STEPS: Limit = Limit::closed(1.0, 1024.0, "steps");
pub const EXPOSURE_EV: Limit = Limit::closed(-20.0, 30.0, "EV");
pub const EXPOSURE_COMPENSATION_EV: Limit = Limit::closed(-10.0, 10.0, "EV");
pub const EXPOSURE_ADAPTATION_S: Limit = Limit::closed(0.0, 60.0, "s");
pub const TIME_S: Limit = Limit::closed(-1e7, 1e7, "s");
pub const PHOTON_GRID: Limit = Limit::closed(8.0, 2048.0, "photons per side");
/// Most memory the volume caustics' beam records may take: one GPU storage
/// binding, under WebGPU's default `maxStorageBufferBindingSize` (128 MiB).
pub const BEAM_BUDGET_BYTES: u64 = 120 << 20;
/// Bytes of one beam record (the renderer's WGSL `BeamTri`).
pub const BEAM_RECORD_BYTES: u64 = 32;
pub const NEAR_MAP_M: Limit = Limit::closed(0.0, 256.0, "m");
pub const MAP_RESOLUTION: Limit = Limit::closed(16.0, 4096.0, "texels per side");
pub const MAX_COMPRESSION: Limit = Limit::closed(1.0, 10000.0, "");
pub const VOLUME_TESSELLATION: Limit = Limit::closed(1.0, 8.0, "subdivisions per side");
pub const VIEWER_SCALE: Limit = Limit::closed(0.1, 1.0, "");
pub const FORWARD_SCATTER_DEG: Limit = Limit::closed(0.0, 20.0, "deg");
pub const TEMPORAL_FRAMES: Limit = Limit::closed(1.0, 256.0, "frames");
pub const DENOISE_RADIUS_PX: Limit = Limit::closed(0.0, 8.0, "pixels");
pub const VOLUME_SLICES: Limit = Limit::closed(1.0, 64.0, "slices");
pub const VOLUME_DEPTH_M: Limit = Limit::above(0.0, 1000.0, "m");

fn prefixed(prefix: &'static str) -> impl Fn(ValidationError) -> ValidationError {
    move |e| e.map_field(|f| format!("{prefix}.{f}"))
}

impl Scene {
    /// Checks every field; the error names its key path.
    pub fn validate(&self) -> Result<(), ValidationError> {
        if self.schema_version != SCHEMA_VERSION {
            return Err(ValidationError::Invalid { field: "schema_version".into(), message: format!("{} is not supported (this build reads version {SCHEMA_VERSION})", self.schema_version) });
        }
        let c = &self.camera;
        for (i, v) in c.position_m.iter().enumerate() {
            CAMERA_POSITION_M.check(&format!("camera.position_m[{i}]"), *v)?;
        }
        ANGLE_DEG.check("camera.yaw_deg", c.yaw_deg)?;
        PITCH_DEG.check("camera.pitch_deg", c.pitch_deg)?;
        VFOV_DEG.check("camera.vfov_deg", c.vfov_deg)?;
        c.housing.validate()?;
        c.sensor.validate()?;
        for (i, k) in c.path.iter().enumerate() {
            TIME_S.check(&format!("camera.path[{i}].time_s"), k.time_s)?;
            if i > 0 && k.time_s <= c.path[i - 1].time_s {
                return Err(ValidationError::Invalid { field: format!("camera.path[{i}].time_s"), message: format!("{} s must be later than the previous key's {} s", k.time_s, c.path[i - 1].time_s) });
            }
            for (j, v) in k.position_m.iter().enumerate() {
                CAMERA_POSITION_M.check(&format!("camera.path[{i}].position_m[{j}]"), *v)?;
            }
            ANGLE_DEG.check(&format!("camera.path[{i}].yaw_deg"), k.yaw_deg)?;
            PITCH_DEG.check(&format!("camera.path[{i}].pitch_deg"), k.pitch_deg)?;
        }
        SUN_ZENITH_DEG.check("sun.zenith_deg", self.sun.zenith_deg)?;
        ANGLE_DEG.check("sun.azimuth_deg", self.sun.azimuth_deg)?;
        RELATIVE.check("sun.irradiance", self.sun.irradiance)?;
        TURBIDITY.check("sky.turbidity", self.sky.turbidity)?;
        RELATIVE.check("sky.radiance", self.sky.radiance)?;
        IOR.check("water.ior", self.water.ior)?;
        self.water.surface.validate().map_err(prefixed("water.surface"))?;
        self.water.optics.validate().map_err(prefixed("water.optics"))?;
        let t = &self.terrain;
        TERRAIN_DEPTH_M.check("terrain.depth_m", t.depth_m)?;
        t.albedo.validate("terrain.albedo")?;
        RELIEF_M.check("terrain.relief_m", t.relief_m)?;
        FEATURE_M.check("terrain.feature_size_m", t.feature_size_m)?;
        ROCK_DENSITY.check("terrain.rock_density", t.rock_density)?;
        ROCK_RADIUS_M.check("terrain.rock_radius_m", t.rock_radius_m)?;
        if t.kind == TerrainKind::Heightmap {
            if t.heightmap.trim().is_empty() {
                return Err(ValidationError::Invalid { field: "terrain.heightmap".into(), message: "terrain.kind = \"heightmap\" needs a file: a .npy, a 16-bit .png or a GeoTIFF (.tif) of elevations [m]".into() });
            }
            for (i, v) in t.heightmap_extent_m.iter().enumerate() {
                HEIGHTMAP_EXTENT_M.check(&format!("terrain.heightmap_extent_m[{i}]"), *v)?;
            }
            for (i, v) in t.heightmap_origin_m.iter().enumerate() {
                CAMERA_POSITION_M.check(&format!("terrain.heightmap_origin_m[{i}]"), *v)?;
            }
            for (i, v) in t.heightmap_range_m.iter().enumerate() {
                ELEVATION_M.check(&format!("terrain.heightmap_range_m[{i}]"), *v)?;
            }
            let lower = t.heightmap.to_ascii_lowercase();
            if lower.ends_with(".png") && t.heightmap_range_m[1] <= t.heightmap_range_m[0] {
                return Err(ValidationError::Invalid { field: "terrain.heightmap_range_m".into(), message: format!("a 16-bit .png heightmap needs [min, max] elevations [m] with min < max (got {:?})", t.heightmap_range_m) });
            }
        }
        PHOTON_GRID.check("caustics.photon_grid", self.caustics.photon_grid as f64)?;
        MAP_RESOLUTION.check("caustics.map_resolution", self.caustics.map_resolution as f64)?;
        MAX_COMPRESSION.check("caustics.max_compression", self.caustics.max_compression)?;
        VOLUME_SLICES.check("caustics.volume_slices", self.caustics.volume_slices as f64)?;
        VOLUME_DEPTH_M.check("caustics.volume_depth_m", self.caustics.volume_depth_m)?;
        MAP_RESOLUTION.check("caustics.volume_map_resolution", self.caustics.volume_map_resolution as f64)?;
        PHOTON_GRID.check("caustics.volume_photon_grid", self.caustics.volume_photon_grid as f64)?;
        VOLUME_TESSELLATION.check("caustics.volume_tessellation", self.caustics.volume_tessellation as f64)?;
        if !self.caustics.volume_tessellation.is_power_of_two() {
            return Err(ValidationError::Invalid { field: "caustics.volume_tessellation".into(), message: format!("must be 1, 2, 4 or 8 (a power of two), got {}", self.caustics.volume_tessellation) });
        }
        DENOISE_RADIUS_PX.check("caustics.denoise_radius_px", self.caustics.denoise_radius_px as f64)?;
        NEAR_MAP_M.check("caustics.near_map_m", self.caustics.near_map_m)?;
        NEAR_MAP_M.check("caustics.volume_window_m", self.caustics.volume_window_m)?;
        let c = &self.caustics;
        if c.volume {
            // The beam records at the least (no tessellation: the base region and
            // room for one sub-beam each), periodic slices and the window's.
            let (g, slices) = (c.volume_photon_grid as u64, c.volume_slices as u64);
            let window = c.volume_window_m > 0.0 && self.water.surface.cascades > 1;
            let w = g + g / 8;
            let records = slices * 2 * (2 * g * g + if window { 2 * w * w } else { 0 });
            if records * BEAM_RECORD_BYTES > BEAM_BUDGET_BYTES {
                let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
                let with = if window { format!(" and its {}-slice window", slices) } else { String::new() };
                return Err(ValidationError::Invalid {
                    field: "caustics.volume_photon_grid".into(),
                    message: format!("{g} beams per side over {slices} slices{with} need at least {:.0} MiB of beam records, more than the {:.0} MiB one GPU binding may hold: lower caustics.volume_photon_grid or caustics.volume_slices, or set caustics.volume_window_m = 0", mib(records * BEAM_RECORD_BYTES), mib(BEAM_BUDGET_BYTES)),
                });
            }
        }
        let r = &self.render;
        IMAGE_SIZE.check("render.width", r.width as f64)?;
        IMAGE_SIZE.check("render.height", r.height as f64)?;
        MARCH_STEPS.check("render.march_steps", r.march_steps as f64)?;
        EXPOSURE_EV.check("render.exposure_ev", r.exposure_ev)?;
        EXPOSURE_COMPENSATION_EV.check("render.exposure_compensation_ev", r.exposure_compensation_ev)?;
        EXPOSURE_ADAPTATION_S.check("render.exposure_adaptation_s", r.exposure_adaptation_s)?;
        TIME_S.check("render.time_s", r.time_s)?;
        TEMPORAL_FRAMES.check("render.temporal_frames", r.temporal_frames as f64)?;
        TEMPORAL_FRAMES.check("render.still_frames", r.still_frames as f64)?;
        VIEWER_SCALE.check("render.viewer_scale", r.viewer_scale)?;
        FORWARD_SCATTER_DEG.check("render.forward_scatter_deg", r.forward_scatter_deg)?;
        if self.lights.len() > MAX_LIGHTS {
            return Err(ValidationError::Invalid { field: "lights".into(), message: format!("{} lights: the renderer carries at most {MAX_LIGHTS}", self.lights.len()) });
        }
        for (i, l) in self.lights.iter().enumerate() {
            l.validate(&format!("lights[{i}]"))?;
        }
        if self.objects.len() > MAX_OBJECTS {
            return Err(ValidationError::Invalid { field: "objects".into(), message: format!("{} objects: a scene holds at most {MAX_OBJECTS}", self.objects.len()) });
        }
        for (i, o) in self.objects.iter().enumerate() {
            let field = format!("objects[{i}]");
            let lower = o.file.trim().to_ascii_lowercase();
            if ![".gltf", ".glb", ".obj", ".stl"].iter().any(|e| lower.ends_with(e)) {
                return Err(ValidationError::Invalid { field: format!("{field}.file"), message: format!("a glTF 2.0 file (.gltf or .glb), a Wavefront .obj or an .stl is needed (got {:?})", o.file) });
            }
            for (j, v) in o.position_m.iter().enumerate() {
                CAMERA_POSITION_M.check(&format!("{field}.position_m[{j}]"), *v)?;
            }
            for (j, v) in o.rotation_deg.iter().enumerate() {
                ANGLE_DEG.check(&format!("{field}.rotation_deg[{j}]"), *v)?;
            }
            OBJECT_SCALE.check(&format!("{field}.scale"), o.scale)?;
        }
        Ok(())
    }

    /// The scene as TOML (all fields).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise the scene: {e}\n"))
    }
}

/// Parses a `--set` value: a TOML value, or a bare word taken as a string.
fn parse_value(text: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// Applies `KEY=VALUE` to a TOML tree (creating tables on the way).
pub fn apply_set(root: &mut toml::Table, assignment: &str) -> Result<(), SceneError> {
    let (key, value) = assignment.split_once('=').ok_or_else(|| SceneError::Set(format!("'{assignment}': expected KEY=VALUE")))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(SceneError::Set(format!("'{assignment}': the key '{key}' is not a dotted path like sun.zenith_deg")));
    }
    let mut table = root;
    let mut k = 0;
    while k < parts.len() - 1 {
        let p = parts[k];
        let entry = table.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        // `lights.1.luminous_flux_lm`: a number after an array of tables picks one (from 0).
        let entry = if entry.is_array() {
            let items = entry.as_array_mut().expect("checked: an array");
            let i: usize = parts[k + 1].parse().map_err(|_| SceneError::Set(format!("{key}: '{p}' is a list; follow it with an index, as {p}.0")))?;
            if k + 2 >= parts.len() {
                return Err(SceneError::Set(format!("{key}: name a key inside {p}.{i}")));
            }
            k += 1;
            let n = items.len();
            items.get_mut(i).ok_or_else(|| SceneError::Set(format!("{key}: {p} has {n} entries (indices 0 to {})", n.saturating_sub(1))))?
        } else {
            entry
        };
        table = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(SceneError::Set(format!("{key}: '{p}' is a value, not a section"))),
        };
        k += 1;
    }
    let leaf = parts[parts.len() - 1];
    // A preset and explicit chlorophyll values are exclusive: the later --set wins.
    if parts.len() == 3 && parts[0] == "water" && parts[1] == "optics" {
        if leaf == "preset" {
            table.retain(|k, _| !k.starts_with("chl_"));
        } else if leaf.starts_with("chl_") {
            table.remove("preset");
        }
    }
    table.insert(leaf.to_string(), parse_value(value.trim()));
    Ok(())
}

/// The largest scene or sweep file read [bytes]: a scene is a few kB; more is
/// not a scene (an endless device such as /dev/urandom, a wrong file).
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// The text of the scene or sweep file `path`: refused, without reading on,
/// past [`MAX_TEXT_FILE_BYTES`], and refused in one line when it is not UTF-8.
pub fn read_text_file(path: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let io = |message: String| SceneError::Io { path: path.display().to_string(), message };
    if path.is_dir() {
        return Err(io("is a folder, not a file".into()));
    }
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_TEXT_FILE_BYTES {
        return Err(io(format!("larger than {} MiB: not a scene or sweep file", MAX_TEXT_FILE_BYTES >> 20)));
    }
    String::from_utf8(bytes).map_err(|e| io(format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to())))
}

/// Loads a scene: the file (or the default), then each `--set` in order, then validation.
pub fn load_scene(path: Option<&Path>, sets: &[String]) -> Result<Scene, SceneError> {
    let (origin, text) = match path {
        Some(p) => (p.display().to_string(), read_text_file(p)?),
        None => ("default scene".to_string(), Scene::default().to_toml()),
    };
    let mut scene_from_file = parse_scene_text(&text, &origin)?;
    if let Some(p) = path {
        scene_from_file.resolve_paths(p.parent().unwrap_or(Path::new("")));
    }
    scene_from_file.with_sets(sets)
}

/// A scene from the TOML `text` of a scene file (`origin` names it in errors), on top of
/// the defaults (absent keys keep their default values); not yet validated
/// ([`Scene::with_sets`] validates). The web page's scene files come this way.
pub fn parse_scene_text(text: &str, origin: &str) -> Result<Scene, SceneError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| SceneError::Parse { origin: origin.to_string(), message: one_line(&e.to_string()) })?;
    toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| SceneError::Parse { origin: origin.to_string(), message: one_line(&e.to_string()) })
}

impl Scene {
    /// Makes the file paths in this scene (`terrain.heightmap`, `objects[i].file`) that are relative
    /// resolve against `folder` (a scene file's own folder), absolute where the file exists.
    pub fn resolve_paths(&mut self, folder: &Path) {
        let resolve = |h: &mut String| {
            if !h.trim().is_empty() && Path::new(h.as_str()).is_relative() {
                let joined = folder.join(h.as_str());
                *h = std::fs::canonicalize(&joined).unwrap_or(joined).display().to_string();
            }
        };
        resolve(&mut self.terrain.heightmap);
        for o in &mut self.objects {
            resolve(&mut o.file);
        }
    }

    /// This scene with each `KEY=VALUE` of `sets` applied in order (the CLI's
    /// `--set` rule, [`apply_set`]), validated: what `--set` does after a scene file.
    pub fn with_sets(&self, sets: &[String]) -> Result<Scene, SceneError> {
        let scene: Scene = if sets.is_empty() {
            self.clone()
        } else {
            let mut table: toml::Table = toml::from_str(&self.to_toml()).map_err(|e| SceneError::Parse { origin: "scene".into(), message: one_line(&e.to_string()) })?;
            for s in sets {
                apply_set(&mut table, s)?;
            }
            toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| SceneError::Set(one_line(&e.to_string())))?
        };
        scene.validate().map_err(SceneError::Invalid)?;
        Ok(scene)
    }
}

/// The `KEY=VALUE` assignments ([`apply_set`]'s rule) that turn `base` into `target`:
/// every leaf value that differs, lists of tables of the same length entry by
/// entry, a list of another length whole (an inline TOML array).
pub fn sets_between(base: &Scene, target: &Scene) -> Result<Vec<String>, String> {
    fn table(s: &Scene) -> Result<toml::Table, String> {
        toml::from_str(&s.to_toml()).map_err(|e| one_line(&e.to_string()))
    }
    fn walk(path: &str, a: &toml::Table, b: &toml::Table, out: &mut Vec<String>) {
        for (k, vb) in b {
            let key = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
            match (a.get(k), vb) {
                (Some(va), _) if va == vb => {}
                (Some(toml::Value::Table(ta)), toml::Value::Table(tb)) => walk(&key, ta, tb, out),
                // Lists of tables of the same length entry by entry (`lights.0.yaw_deg=…`).
                (Some(toml::Value::Array(xa)), toml::Value::Array(xb)) if xa.len() == xb.len() && xa.iter().chain(xb).all(|v| v.is_table()) && !xb.is_empty() => {
                    for (i, (ea, eb)) in xa.iter().zip(xb).enumerate() {
                        if let (toml::Value::Table(ta), toml::Value::Table(tb)) = (ea, eb) {
                            walk(&format!("{key}.{i}"), ta, tb, out);
                        }
                    }
                }
                // Anything else that differs as a whole value (a list of another length inline).
                (_, v) => out.push(format!("{key}={v}")),
            }
        }
    }
    let mut out = Vec::new();
    walk("", &table(base)?, &table(target)?, &mut out);
    Ok(out)
}

fn one_line(s: &str) -> String {
    s.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_between_two_scenes_rebuild_the_second_from_the_first() {
        let base = Scene::default();
        let target = base
            .with_sets(&["water.optics.chl_mg_m3=2".into(), "sun.zenith_deg=60".into(), "camera.position_m=[1.5, -3.25, 2]".into(), "sky.model=uniform".into(), "render.time_s=12.5".into()])
            .unwrap();
        let sets = sets_between(&base, &target).unwrap();
        assert!(sets.iter().any(|s| s == "sun.zenith_deg=60.0"), "{sets:?}");
        assert_eq!(base.with_sets(&sets).unwrap(), target, "{sets:?}");
        assert!(sets_between(&target, &target).unwrap().is_empty());
        // A light more than the base: the list whole; then one of two lights turned.
        let mut lit = target.clone();
        lit.lights.push(Default::default());
        let sets = sets_between(&target, &lit).unwrap();
        assert!(sets.len() == 1 && sets[0].starts_with("lights=["), "{sets:?}");
        assert_eq!(target.with_sets(&sets).unwrap(), lit);
        let mut two = lit.clone();
        two.lights.push(Default::default());
        let mut turned = two.clone();
        turned.lights[1].yaw_deg = 30.0;
        let sets = sets_between(&two, &turned).unwrap();
        assert_eq!(sets, vec!["lights.1.yaw_deg=30.0".to_string()]);
        assert_eq!(two.with_sets(&sets).unwrap(), turned);
    }

    #[test]
    fn default_is_valid_and_round_trips() {
        let s = Scene::default();
        s.validate().unwrap();
        let back: Scene = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(s, back);
    }

    #[test]
    fn set_overrides_with_toml_values_and_bare_words() {
        let sets = ["sun.zenith_deg=20", "camera.position_m=[0,-5,0]", "terrain.kind=\"flat\"", "terrain.albedo=white", "water.surface.wind_mps=0", "water.optics.preset=jerlov-ii"].map(String::from);
        let s = load_scene(None, &sets).unwrap();
        assert_eq!(s.sun.zenith_deg, 20.0);
        assert_eq!(s.camera.position_m, [0.0, -5.0, 0.0]);
        assert_eq!(s.terrain.kind, TerrainKind::Flat);
        assert_eq!(s.terrain.albedo, Albedo::Named("white".into()));
        assert_eq!(s.water.surface.wind_mps, 0.0);
        assert_eq!(s.water.optics.preset.as_deref(), Some("jerlov-ii"));
        // chl_* after a preset replaces it (and the reverse).
        let s = load_scene(None, &["water.optics.chl_mg_m3=0.3".to_string()]).unwrap();
        assert_eq!((s.water.optics.preset.clone(), s.water.optics.chl_mg_m3), (None, Some(0.3)));
        let s = load_scene(None, &["water.optics.chl_mg_m3=0.3".to_string(), "water.optics.preset=open-ocean".to_string()]).unwrap();
        assert_eq!((s.water.optics.preset.as_deref(), s.water.optics.chl_mg_m3), (Some("open-ocean"), None));
    }

    #[test]
    fn errors_name_the_key() {
        let err = |sets: &[&str]| load_scene(None, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap_err().to_string();
        assert!(err(&["sun.zenith_deg=95"]).contains("sun.zenith_deg"));
        assert!(err(&["water.optics.chl_mg_m3=-1", "water.optics.preset=\"\""]).contains("water.optics"));
        assert!(err(&["water.surface.resolution=100"]).contains("water.surface.resolution"));
        // Beam records beyond one GPU binding: refused, naming the grid and the way out.
        let e = err(&["caustics.volume_photon_grid=512", "caustics.volume_slices=32"]);
        assert!(e.contains("caustics.volume_photon_grid") && e.contains("MiB") && e.contains("volume_window_m"), "{e}");
        assert!(err(&["caustics.volume_photon_grid=256", "caustics.volume_slices=8", "caustics.volume_window_m=0", "caustics.volume_slices=64"]).contains("caustics.volume_photon_grid"));
        assert!(load_scene(None, &["caustics.volume_photon_grid=256".into(), "caustics.volume_slices=8".into(), "caustics.volume_window_m=0".into()]).is_ok());
        assert!(err(&["camera.fov=3"]).contains("fov"));
        assert!(err(&["camera.vfov_deg=\"wide\""]).contains("vfov_deg") || err(&["camera.vfov_deg=\"wide\""]).contains("invalid type"));
        assert!(err(&["nonsense"]).contains("KEY=VALUE"));
        assert!(err(&["terrain.albedo=mud"]).contains("terrain.albedo"));
        let missing = load_scene(Some(Path::new("/nonexistent/scene.toml")), &[]).unwrap_err().to_string();
        assert!(missing.contains("/nonexistent/scene.toml"));
    }
}

#[cfg(test)]
mod camera_path_tests {
    use super::*;

    fn key(t: f64, p: [f64; 3], yaw: f64, pitch: f64) -> CameraKey {
        CameraKey { time_s: t, position_m: p, yaw_deg: yaw, pitch_deg: pitch }
    }

    #[test]
    fn the_path_passes_through_its_keys_and_holds_at_the_ends() {
        let cam = Camera { path: vec![key(0.0, [0.0, 3.0, 0.0], 350.0, -10.0), key(2.0, [4.0, -1.0, 0.0], 10.0, -30.0), key(5.0, [8.0, -12.0, 2.0], 20.0, -60.0)], ..Camera::default() };
        for k in &cam.path {
            let c = cam.at(k.time_s);
            assert!(c.position_m.iter().zip(&k.position_m).all(|(a, b)| (a - b).abs() < 1e-12), "{:?}", c.position_m);
            assert!((c.pitch_deg - k.pitch_deg).abs() < 1e-12);
        }
        assert_eq!(cam.at(-3.0).position_m, [0.0, 3.0, 0.0]);
        assert_eq!(cam.at(99.0).position_m, [8.0, -12.0, 2.0]);
        // Yaw takes the short way through 0: 350 → 10 passes 0 at the midpoint.
        assert!(cam.at(1.0).yaw_deg.min(360.0 - cam.at(1.0).yaw_deg) < 1e-9, "{}", cam.at(1.0).yaw_deg);
        // Positions are continuous across a key.
        let (a, b) = (cam.at(2.0 - 1e-6), cam.at(2.0 + 1e-6));
        assert!((0..3).all(|k| (a.position_m[k] - b.position_m[k]).abs() < 1e-4));
        // The field of view is the camera's own.
        assert_eq!(cam.at(1.0).vfov_deg, cam.vfov_deg);
    }

    #[test]
    fn a_scene_file_path_round_trips_and_bad_keys_name_the_field() {
        let text = "[camera]\nyaw_deg = 0.0\n[[camera.path]]\ntime_s = 0.0\nposition_m = [0.0, 2.0, 0.0]\nyaw_deg = 0.0\npitch_deg = -20.0\n[[camera.path]]\ntime_s = 4.0\nposition_m = [0.0, -8.0, 0.0]\nyaw_deg = 0.0\npitch_deg = -40.0\n";
        let dir = std::env::temp_dir().join(format!("undersea-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.toml");
        std::fs::write(&f, text).unwrap();
        let s = load_scene(Some(&f), &[]).unwrap();
        assert_eq!(s.camera.path.len(), 2);
        let again: Scene = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(again, s);
        std::fs::write(&f, text.replace("time_s = 4.0", "time_s = 0.0")).unwrap();
        let e = load_scene(Some(&f), &[]).unwrap_err().to_string();
        assert!(e.contains("camera.path[1].time_s"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
