//! The water column's diffuse light field, as the water pass reads it.
//!
//! Per band, [`undersea_lightfield::solve_band`] solves radiative transfer
//! in the scene's water column (the optics tables' IOPs with the renderer's
//! forward cut F, the refracted sun, the scene's sky through a flat surface,
//! the floor at the terrain's base depth with its albedo, or deep water). The
//! pass then needs two things per depth (docs/light_field.md):
//! * the in-scattering J(z, θ, φ) of all light but the sun beam [W/(m³·sr·nm)]
//!   toward every propagation direction (θ from straight down, φ from the
//!   refracted sun's azimuth), a 3-D `Rgba16Float` texture (x = φ, y = θ,
//!   z = depth, 4 bands per texel, the band groups stacked in z), filtered by the
//!   sampler;
//! * the diffuse irradiances E_d, E_u, E_o and the δ-M beam's optical-depth
//!   deficit ∫ f b′ dz (`irradiance[depth · bands + band]`).
//!
//! Everything is divided by E₀ e^{−∫K_d} (E₀ = E_d just below the surface, the
//! tables' ∫K_d) so that it varies slowly with depth (linear interpolation
//! between depth samples) and fits half floats; the shader multiplies back.

use std::sync::{Arc, Mutex};

use undersea_lightfield::{phase_moments, sky_fourier, solve_band, BandField, Boundary, Column, Settings, SourceGrid};
use undersea_optics::sky::{DaylightBands, PreethamSky};
use undersea_scene::scene::SkyModel;
use undersea_scene::Scene;

use crate::context::GpuError;
use crate::frame::{sky_band_radiance, sky_shape, sun_direction, Frame};

/// Propagation zenith samples over [0, π] and azimuth samples over [0, π] (the field is symmetric about the sun's plane).
pub const THETA_COUNT: usize = 48;
pub const PHI_COUNT: usize = 17;
/// Streams per hemisphere and azimuthal modes of the solve (docs/light_field.md: convergence).
pub const STREAMS_PER_HEMISPHERE: usize = 16;
pub const MODES: usize = 12;
/// Most depth samples of the table (the texture's depth is this × band groups ≤ 2048, WebGPU's 3-D limit).
pub const MAX_DEPTH_SAMPLES: usize = 257;
/// The table's finest depth step [m].
pub const MIN_DEPTH_STEP_M: f64 = 0.5;
/// The solver's layers are at most this optically thick (c′ Δz).
pub const MAX_LAYER_OPTICAL_DEPTH: f64 = 0.4;
/// Below the depth where every band's ∫K_d exceeds this, the light is < e^{−16} of the surface's: the solve stops there.
pub const DARK_KD_INTEGRAL: f64 = 16.0;

/// The tabulated light field of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct LightFieldTable {
    pub band_count: usize,
    pub depth_step_m: f64,
    pub depth_count: usize,
    /// 4 bands per texel.
    pub groups: usize,
    /// `Rgba16Float` texels (f16 bits), x = φ, y = θ, z = group · depth_count + depth.
    pub texels: Vec<[u16; 4]>,
    /// The same values in f32 (`[((group · depth_count + depth) · THETA_COUNT + θ) · PHI_COUNT + φ][band % 4]`), for CPU checks.
    pub values: Vec<[f32; 4]>,
    /// Per depth and band: E_d, E_u, E_o of the diffuse light (normalised), ∫₀^z f b′ dz′.
    pub irradiance: Vec<[f32; 4]>,
    /// Wall time of the solve [s] (0 when it came from the cache).
    pub solve_s: f64,
}

/// What the solve reads: the scene and the frame's optics tables, bands and
/// band constants (owned, so that the solve can run on another thread).
#[derive(Debug, Clone)]
pub struct LightFieldInputs {
    pub scene: Scene,
    pub tables: undersea_optics::gpu_tables::OpticsTables,
    pub bands: undersea_optics::colour::SpectralBands,
    pub band_consts: Vec<crate::frame::BandConst>,
    /// cos θ_w of the refracted sun.
    pub sun_cos_w: f64,
}

impl LightFieldInputs {
    pub fn new(scene: &Scene, frame: &Frame) -> Self {
        Self { scene: scene.clone(), tables: frame.tables.clone(), bands: frame.bands.clone(), band_consts: frame.band_consts.clone(), sun_cos_w: frame.params.sun_dir_water[3] as f64 }
    }

    /// The solver's inputs that the table depends on (the cache key).
    pub fn key(&self) -> String {
        key(&self.scene, &self.tables, &self.bands)
    }
}

fn key(scene: &Scene, tables: &undersea_optics::gpu_tables::OpticsTables, bands: &undersea_optics::colour::SpectralBands) -> String {
    let t = &tables.header;
    format!(
        "{:?}|{:?}|{:?}|{:?}|{}|{}|{}|{:?}|{}|{}|{}|{:?}",
        scene.water.optics,
        scene.sun,
        scene.sky,
        bands.edges_nm(),
        scene.water.ior,
        scene.render.forward_scatter_deg,
        scene.render.multiple_scattering,
        scene.terrain.albedo,
        scene.terrain.depth_m,
        t.max_depth_m,
        t.depth_step_m,
        scene.camera.sensor.response,
    )
}

/// The last tables built, most recent first (a viewer going back and forth between settings finds them).
static CACHE: Mutex<Vec<(String, Arc<LightFieldTable>)>> = Mutex::new(Vec::new());
/// How many tables the cache keeps (a few MiB each).
pub const CACHE_TABLES: usize = 6;

/// The cached table for `key`, if one of the last built had it.
pub fn cached(key: &str) -> Option<Arc<LightFieldTable>> {
    let guard = CACHE.lock().ok()?;
    guard.iter().find(|(k, _)| k == key).map(|(_, t)| t.clone())
}

/// Solves `inputs` and keeps the result as the cached table.
pub fn solve_and_cache(inputs: &LightFieldInputs) -> Result<Arc<LightFieldTable>, GpuError> {
    let table = Arc::new(LightFieldTable::build_from(inputs)?);
    if let Ok(mut guard) = CACHE.lock() {
        let key = inputs.key();
        guard.retain(|(k, _)| *k != key);
        guard.insert(0, (key, table.clone()));
        guard.truncate(CACHE_TABLES);
    }
    Ok(table)
}

/// The scene's table, from the last one built when the solver's inputs are unchanged.
pub fn table_for(scene: &Scene, frame: &Frame) -> Result<Arc<LightFieldTable>, GpuError> {
    let inputs = LightFieldInputs::new(scene, frame);
    match cached(&inputs.key()) {
        Some(t) => Ok(t),
        None => solve_and_cache(&inputs),
    }
}

/// A solve running on its own thread (the viewer keeps drawing with the previous table meanwhile).
pub struct PendingSolve {
    pub key: String,
    rx: std::sync::mpsc::Receiver<Result<Arc<LightFieldTable>, GpuError>>,
}

impl PendingSolve {
    pub fn start(inputs: LightFieldInputs) -> Self {
        let key = inputs.key();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(solve_and_cache(&inputs));
        });
        Self { key, rx }
    }

    /// The table once the solve has finished (`None` while it runs).
    pub fn poll(&self) -> Option<Result<Arc<LightFieldTable>, GpuError>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(std::sync::mpsc::TryRecvError::Empty) => None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => Some(Err(GpuError::Unsupported { field: "light field".into(), message: "the solver thread ended without a result".into() })),
        }
    }
}

/// The band's water column for the solver on `depth_m` from the optics tables.
fn band_column(frame: &LightFieldInputs, band: usize, depth_m: &[f64], forward: f64) -> Column {
    let iop = |z: f64| frame.tables.iop_at(band, z);
    Column {
        depth_m: depth_m.to_vec(),
        a_per_m: depth_m.iter().map(|&z| iop(z).sigma_a_per_m as f64).collect(),
        b_water_per_m: depth_m.iter().map(|&z| (iop(z).sigma_s_per_m * iop(z).water_scattering_fraction) as f64).collect(),
        b_particle_per_m: depth_m.iter().map(|&z| (iop(z).sigma_s_per_m * (1.0 - iop(z).water_scattering_fraction)) as f64 * (1.0 - forward)).collect(),
    }
}

/// The solved column of every band on the table's depth grid.
pub struct SolvedColumn {
    /// Per band (`None`: the band has no daylight).
    pub fields: Vec<Option<BandField>>,
    /// The table's depth samples: step [m] and count; band b's solve ends at sample
    /// `solved_count[b] − 1` (below, the band is darker than e^{−DARK_KD_INTEGRAL}).
    pub depth_step_m: f64,
    pub depth_count: usize,
    pub solved_count: Vec<usize>,
    /// Solver nodes per table step (table sample t is node t · sub).
    pub sub: usize,
    /// E_d just below the surface per band (sun and sky) [W/(m²·nm)].
    pub e0: Vec<f64>,
}

impl SolvedColumn {
    /// The solver node of band b's table sample t (clamped to the solved part).
    pub fn node(&self, b: usize, t: usize) -> usize {
        t.min(self.solved_count[b] - 1) * self.sub
    }
}

/// Solves every band of the scene's water column (in parallel).
pub fn solve_fields(inputs: &LightFieldInputs) -> Result<SolvedColumn, GpuError> {
    let (scene, frame) = (&inputs.scene, inputs);
    let nb = frame.bands.count();
    let groups = nb.div_ceil(4);
    let invalid = |e: undersea_validate::ValidationError| GpuError::Unsupported { field: format!("water.optics.{}", e.field()), message: e.to_string() };
    let particle = scene.water.optics.particle_phase().map_err(invalid)?;
    let header = &frame.tables.header;
    // The column: to the floor's base depth, or the tables' depth (deep water below).
    let floor = (scene.terrain.depth_m < header.max_depth_m as f64).then_some(scene.terrain.depth_m);
    let bottom = floor.unwrap_or(header.max_depth_m as f64);
    let max_samples = MAX_DEPTH_SAMPLES.min(2048 / groups.max(1));
    let depth_step_m = (bottom / (max_samples - 1) as f64).max(MIN_DEPTH_STEP_M);
    let depth_count = ((bottom / depth_step_m).ceil() as usize + 1).max(2);
    let depth_step_m = bottom / (depth_count - 1) as f64;
    // Where a band is dark its solve can stop (its table continues with its last values).
    let solved_count: Vec<usize> = (0..nb)
        .map(|b| (0..depth_count).find(|&t| frame.tables.kd_integral(b, t as f64 * depth_step_m) > DARK_KD_INTEGRAL).map_or(depth_count, |t| (t + 1).max(2)))
        .collect();
    // The solver's nodes: each table step split into equal layers of c′Δz ≤ MAX_LAYER_OPTICAL_DEPTH.
    let forward = particle.cdf_angle(scene.render.forward_scatter_deg.to_radians());
    let c_max = (0..nb).map(|b| frame.tables.max_sigma_t(b)).fold(0.0, f64::max);
    let sub = ((c_max * depth_step_m / MAX_LAYER_OPTICAL_DEPTH).ceil() as usize).max(1);

    let settings = Settings { streams_per_hemisphere: STREAMS_PER_HEMISPHERE, modes: MODES, scattering: scene.render.multiple_scattering };
    let moments = phase_moments(particle, scene.render.forward_scatter_deg.to_radians(), STREAMS_PER_HEMISPHERE);
    let e0: Vec<f64> = frame.band_consts.iter().map(|c| (c.ed_sun_below + c.ed_sky_below) as f64).collect();
    let cos_w = inputs.sun_cos_w;
    let sky = LightFieldTable::sky(scene, frame);
    let albedo: Vec<f64> = frame.band_consts.iter().map(|c| c.albedo as f64).collect();
    use rayon::prelude::*;
    let fields = (0..nb)
        .into_par_iter()
        .map(|b| {
            if e0[b] <= 0.0 {
                return None;
            }
            let nodes: Vec<f64> = (0..=(solved_count[b] - 1) * sub).map(|k| k as f64 * depth_step_m / sub as f64).collect();
            let cut = solved_count[b] < depth_count;
            let column = band_column(frame, b, &nodes, forward);
            let boundary = Boundary {
                ior: scene.water.ior,
                sun_cos: cos_w,
                sun_beam: frame.band_consts[b].ed_sun_below as f64 / cos_w,
                sky: sky[b].clone(),
                floor_albedo: if cut { None } else { floor.map(|_| albedo[b]) },
            };
            Some(solve_band(&column, &moments, &boundary, &settings))
        })
        .collect();
    Ok(SolvedColumn { fields, depth_step_m, depth_count, solved_count, sub, e0 })
}

impl LightFieldTable {
    /// Solves every band of `scene` (in parallel) and tabulates the result.
    pub fn build(scene: &Scene, frame: &Frame) -> Result<Self, GpuError> {
        Self::build_from(&LightFieldInputs::new(scene, frame))
    }

    pub fn build_from(inputs: &LightFieldInputs) -> Result<Self, GpuError> {
        let start = std::time::Instant::now();
        let frame = inputs;
        let nb = frame.bands.count();
        let groups = nb.div_ceil(4);
        let solved = solve_fields(inputs)?;
        let (depth_step_m, depth_count) = (solved.depth_step_m, solved.depth_count);
        let thetas: Vec<f64> = (0..THETA_COUNT).map(|i| std::f64::consts::PI * i as f64 / (THETA_COUNT - 1) as f64).collect();
        let phis: Vec<f64> = (0..PHI_COUNT).map(|j| std::f64::consts::PI * j as f64 / (PHI_COUNT - 1) as f64).collect();
        let mus: Vec<f64> = thetas.iter().map(|t| t.cos()).collect();
        use rayon::prelude::*;
        let per_band: Vec<(Vec<Vec<f64>>, Vec<[f32; 4]>)> = (0..nb)
            .into_par_iter()
            .map(|b| {
                let Some(field) = &solved.fields[b] else {
                    return (vec![vec![0.0; THETA_COUNT * PHI_COUNT]; depth_count], vec![[0.0; 4]; depth_count]);
                };
                let grid = SourceGrid::new(field, mus.clone(), phis.clone());
                let mut j = Vec::with_capacity(depth_count);
                let mut irr = Vec::with_capacity(depth_count);
                for t in 0..depth_count {
                    let k = solved.node(b, t);
                    let z = t.min(solved.solved_count[b] - 1) as f64 * depth_step_m;
                    let n = solved.e0[b] * (-frame.tables.kd_integral(b, z)).exp();
                    let n = if n > 0.0 { 1.0 / n } else { 0.0 };
                    j.push(grid.evaluate(field, k).iter().map(|v| v.max(0.0) * n).collect());
                    let e = field.irradiance(k);
                    irr.push([(e.down * n) as f32, (e.up * n) as f32, (e.scalar * n) as f32, field.forward_depth[k] as f32]);
                }
                (j, irr)
            })
            .collect();

        let mut values = vec![[0.0f32; 4]; groups * depth_count * THETA_COUNT * PHI_COUNT];
        for (b, (j, _)) in per_band.iter().enumerate() {
            let g = b / 4;
            for (t, row) in j.iter().enumerate() {
                for (o, v) in row.iter().enumerate() {
                    values[(g * depth_count + t) * THETA_COUNT * PHI_COUNT + o][b % 4] = *v as f32;
                }
            }
        }
        let texels = values.iter().map(|v| v.map(|x| half::f16::from_f32(x).to_bits())).collect();
        let mut irradiance = vec![[0.0f32; 4]; depth_count * nb];
        for (b, (_, irr)) in per_band.iter().enumerate() {
            for (t, e) in irr.iter().enumerate() {
                irradiance[t * nb + b] = *e;
            }
        }
        Ok(Self { band_count: nb, depth_step_m, depth_count, groups, texels, values, irradiance, solve_s: start.elapsed().as_secs_f64() })
    }

    /// The sky's Fourier coefficients below the surface per band (`[band][mode][stream]`).
    fn sky(scene: &Scene, frame: &LightFieldInputs) -> Vec<Vec<Vec<f64>>> {
        let nb = frame.bands.count();
        if scene.sky.model == SkyModel::None {
            return vec![vec![vec![0.0; STREAMS_PER_HEMISPHERE]; MODES]; nb];
        }
        let daylight = DaylightBands::new(&frame.bands);
        let preetham = PreethamSky::new(scene.sky.turbidity, scene.sun.zenith_deg.to_radians());
        let shape = sky_shape(scene, &frame.bands);
        let sun = sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
        let az = sun[2].atan2(sun[0]);
        sky_fourier(STREAMS_PER_HEMISPHERE, MODES, scene.water.ior, nb, |cos_a, phi| {
            let s = (1.0 - cos_a * cos_a).max(0.0).sqrt();
            sky_band_radiance(scene, &daylight, &preetham, &shape, [s * (az + phi).cos(), cos_a, s * (az + phi).sin()])
        })
    }

    /// J [W/(m³·sr·nm)] at a table sample as the shader reads it, without the normalisation (CPU checks).
    pub fn normalised_source(&self, band: usize, depth: usize, theta: usize, phi: usize) -> f32 {
        self.values[((band / 4 * self.depth_count + depth) * THETA_COUNT + theta) * PHI_COUNT + phi][band % 4]
    }

    /// Texture size (x, y, z).
    pub fn extent(&self) -> [u32; 3] {
        [PHI_COUNT as u32, THETA_COUNT as u32, (self.groups * self.depth_count) as u32]
    }
}
