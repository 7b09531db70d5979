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
//! * the diffuse radiance L(z, θ, φ) itself on the same grid, stacked after J in
//!   the same texture (z = (groups + group) · depth_count + depth): what the objects
//!   hide from a facet (the light field is peaked around the refracted sun);
//! * the diffuse irradiances E_d, E_u, E_o and the δ-M beam's optical-depth
//!   deficit ∫ f b′ dz (`irradiance[depth · bands + band]`);
//! * the diffuse irradiance E(n) on a facet of every orientation
//!   ([`undersea_lightfield::FacetKernel`]: θ_n from facing up, φ_n from facing
//!   the sun's side), a second 3-D `Rgba16Float` texture laid out as the first
//!   (x = φ_n, y = θ_n): what lights the floor's slopes and the objects' sides.
//!
//! Everything is divided by E₀ e^{−∫K_d} (E₀ = E_d just below the surface, the
//! tables' ∫K_d) so that it varies slowly with depth (linear interpolation
//! between depth samples) and fits half floats; the shader multiplies back.

use std::sync::{Arc, Mutex};

use undersea_lightfield::SourceGrid;
use undersea_scene::Scene;

use crate::context::GpuError;
use crate::frame::Frame;
use undersea_world::World;

/// Propagation zenith samples over [0, π] and azimuth samples over [0, π] (the field is symmetric about the sun's plane).
pub const THETA_COUNT: usize = 48;
pub const PHI_COUNT: usize = 17;
/// Facet normal samples: zenith over [0, π] (facing up … down), azimuth over [0, π] (facing the sun's side … away).
pub const FACET_THETA_COUNT: usize = 13;
pub const FACET_PHI_COUNT: usize = 9;
pub use undersea_world::light_field::{solve_fields, ColumnPlan, SolvedColumn, DARK_KD_INTEGRAL, MAX_DEPTH_SAMPLES, MAX_LAYER_OPTICAL_DEPTH, MIN_DEPTH_STEP_M, MODES, STREAMS_PER_HEMISPHERE};

/// The tabulated light field of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct LightFieldTable {
    pub band_count: usize,
    pub depth_step_m: f64,
    pub depth_count: usize,
    /// 4 bands per texel.
    pub groups: usize,
    /// `Rgba16Float` texels (f16 bits), x = φ, y = θ, z = group · depth_count + depth for J,
    /// (groups + group) · depth_count + depth for L.
    pub texels: Vec<[u16; 4]>,
    /// The same values in f32 (`[((group · depth_count + depth) · THETA_COUNT + θ) · PHI_COUNT + φ][band % 4]`,
    /// L from group index `groups` on), for CPU checks.
    pub values: Vec<[f32; 4]>,
    /// Per depth and band: E_d, E_u, E_o of the diffuse light (normalised), ∫₀^z f b′ dz′.
    pub irradiance: Vec<[f32; 4]>,
    /// The facet irradiances (normalised), `Rgba16Float` texels: x = φ_n, y = θ_n, z = group · depth_count + depth.
    pub facet_texels: Vec<[u16; 4]>,
    /// The same in f32 (`[((group · depth_count + depth) · FACET_THETA_COUNT + θ_n) · FACET_PHI_COUNT + φ_n][band % 4]`).
    pub facet_values: Vec<[f32; 4]>,
    /// Time of the solve [s]: its wall time, or in a browser's stepped solve the time of its steps
    /// summed over the frames (0 when it came from the cache).
    pub solve_s: f64,
}

/// What the solve reads: the scene and its world (owned, so that the solve can run on another thread).
#[derive(Debug, Clone)]
pub struct LightFieldInputs {
    pub scene: Scene,
    pub world: World,
}

impl LightFieldInputs {
    pub fn new(scene: &Scene, frame: &Frame) -> Self {
        Self { scene: scene.clone(), world: frame.world.clone() }
    }

    /// The solver's inputs that the table depends on (the cache key).
    pub fn key(&self) -> String {
        key(&self.scene, &self.world)
    }
}

/// The cache key of the light field of `scene` with `world` ([`LightFieldInputs::key`]).
pub fn key(scene: &Scene, world: &undersea_world::World) -> String {
    let (t, bands) = (&world.tables.header, &world.bands);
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
        world.floor.light_field_depth_m(),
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
    Ok(cache_table(inputs.key(), LightFieldTable::build_from(inputs)?))
}

/// Keeps `table` as the cached table of `key`.
fn cache_table(key: String, table: LightFieldTable) -> Arc<LightFieldTable> {
    let table = Arc::new(table);
    if let Ok(mut guard) = CACHE.lock() {
        guard.retain(|(k, _)| *k != key);
        guard.insert(0, (key, table.clone()));
        guard.truncate(CACHE_TABLES);
    }
    table
}

/// The scene's table, from the last one built when the solver's inputs are unchanged.
pub fn table_for(scene: &Scene, frame: &Frame) -> Result<Arc<LightFieldTable>, GpuError> {
    let inputs = LightFieldInputs::new(scene, frame);
    match cached(&inputs.key()) {
        Some(t) => Ok(t),
        None => solve_and_cache(&inputs),
    }
}

/// A solve running beside the frames (the viewer keeps drawing with the previous table
/// meanwhile): natively on its own thread; in a browser, which gives the page no thread,
/// one band per [`PendingSolve::poll`] (one per frame), so that the page stays responsive.
pub struct PendingSolve {
    pub key: String,
    #[cfg(not(target_arch = "wasm32"))]
    rx: std::sync::mpsc::Receiver<Result<Arc<LightFieldTable>, GpuError>>,
    #[cfg(target_arch = "wasm32")]
    steps: SteppedSolve,
}

/// A solve done a band at a time ([`PendingSolve`] in a browser; natively only in tests).
pub struct SteppedSolve {
    inputs: LightFieldInputs,
    build: TableBuild,
    rows: Vec<BandRows>,
    busy_s: f64,
}

impl SteppedSolve {
    pub fn new(inputs: LightFieldInputs) -> Self {
        let start = web_time::Instant::now();
        let build = TableBuild::new(&inputs);
        Self { inputs, build, rows: Vec::new(), busy_s: start.elapsed().as_secs_f64() }
    }

    /// Does the next band (or, after the last, assembles the table): the table once done.
    pub fn step(&mut self) -> Option<LightFieldTable> {
        let start = web_time::Instant::now();
        let nb = self.inputs.world.bands.count();
        if self.rows.len() < nb {
            let b = self.rows.len();
            self.rows.push(self.build.band(&self.inputs.world, b));
            self.busy_s += start.elapsed().as_secs_f64();
            return None;
        }
        let rows = std::mem::take(&mut self.rows);
        let mut table = self.build.assemble(rows);
        table.solve_s = self.busy_s + start.elapsed().as_secs_f64();
        Some(table)
    }

    /// The steps in all: one per band and the assembly.
    pub fn steps(&self) -> usize {
        self.inputs.world.bands.count() + 1
    }
}

impl PendingSolve {
    pub fn start(inputs: LightFieldInputs) -> Self {
        let key = inputs.key();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let _ = tx.send(solve_and_cache(&inputs));
            });
            Self { key, rx }
        }
        #[cfg(target_arch = "wasm32")]
        Self { key, steps: SteppedSolve::new(inputs) }
    }

    /// The table once the solve has finished (`None` while it runs; in a browser each call
    /// solves one more band).
    pub fn poll(&mut self) -> Option<Result<Arc<LightFieldTable>, GpuError>> {
        #[cfg(not(target_arch = "wasm32"))]
        return match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(std::sync::mpsc::TryRecvError::Empty) => None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => Some(Err(GpuError::Unsupported { field: "light field".into(), message: "the solver thread ended without a result".into() })),
        };
        #[cfg(target_arch = "wasm32")]
        return self.steps.step().map(|t| Ok(cache_table(self.key.clone(), t)));
    }
}

/// One band's rows of the table, per depth sample: J and L over the table's
/// directions, the irradiances, the facets' irradiances (normalised).
pub struct BandRows {
    j: Vec<Vec<f64>>,
    irradiance: Vec<[f32; 4]>,
    facets: Vec<Vec<f64>>,
    radiance: Vec<Vec<f64>>,
}

/// What the bands of one table share: the column's plan and the table's directions.
struct TableBuild {
    plan: ColumnPlan,
    band_count: usize,
    mus: Vec<f64>,
    phis: Vec<f64>,
    /// Facet normals (θ_n, φ_n).
    normals: Vec<(f64, f64)>,
}

impl TableBuild {
    fn new(inputs: &LightFieldInputs) -> Self {
        let pi = std::f64::consts::PI;
        let thetas: Vec<f64> = (0..THETA_COUNT).map(|i| pi * i as f64 / (THETA_COUNT - 1) as f64).collect();
        Self {
            plan: ColumnPlan::new(&inputs.scene, &inputs.world),
            band_count: inputs.world.bands.count(),
            mus: thetas.iter().map(|t| t.cos()).collect(),
            phis: (0..PHI_COUNT).map(|j| pi * j as f64 / (PHI_COUNT - 1) as f64).collect(),
            normals: (0..FACET_THETA_COUNT).flat_map(|i| (0..FACET_PHI_COUNT).map(move |j| (pi * i as f64 / (FACET_THETA_COUNT - 1) as f64, pi * j as f64 / (FACET_PHI_COUNT - 1) as f64))).collect(),
        }
    }

    /// Solves band `b` and tabulates it.
    fn band(&self, world: &World, b: usize) -> BandRows {
        let plan = &self.plan;
        let depth_count = plan.depth_count;
        let Some(field) = plan.solve(world, b) else {
            return BandRows {
                j: vec![vec![0.0; THETA_COUNT * PHI_COUNT]; depth_count],
                irradiance: vec![[0.0; 4]; depth_count],
                facets: vec![vec![0.0; self.normals.len()]; depth_count],
                radiance: vec![vec![0.0; THETA_COUNT * PHI_COUNT]; depth_count],
            };
        };
        let grid = SourceGrid::new(&field, self.mus.clone(), self.phis.clone());
        let kernel = undersea_lightfield::FacetKernel::new(&field, &self.normals);
        let mut rows = BandRows { j: Vec::with_capacity(depth_count), irradiance: Vec::with_capacity(depth_count), facets: Vec::with_capacity(depth_count), radiance: Vec::with_capacity(depth_count) };
        for t in 0..depth_count {
            let k = plan.node(b, t);
            let z = t.min(plan.solved_count[b] - 1) as f64 * plan.depth_step_m;
            let n = plan.e0[b] * (-world.tables.kd_integral(b, z)).exp();
            let n = if n > 0.0 { 1.0 / n } else { 0.0 };
            rows.j.push(grid.evaluate(&field, k).iter().map(|v| v.max(0.0) * n).collect());
            rows.radiance.push(grid.radiance(k).iter().map(|v| v.max(0.0) * n).collect());
            let e = field.irradiance(k);
            rows.irradiance.push([(e.down * n) as f32, (e.up * n) as f32, (e.scalar * n) as f32, field.forward_depth[k] as f32]);
            rows.facets.push(kernel.evaluate(&field, k).iter().map(|v| v.max(0.0) * n).collect());
        }
        rows
    }

    /// The table of every band's rows (in band order; `solve_s` left 0).
    fn assemble(&self, per_band: Vec<BandRows>) -> LightFieldTable {
        let (nb, depth_count, normals) = (self.band_count, self.plan.depth_count, self.normals.len());
        let groups = nb.div_ceil(4);
        let mut values = vec![[0.0f32; 4]; 2 * groups * depth_count * THETA_COUNT * PHI_COUNT];
        for (b, rows) in per_band.iter().enumerate() {
            for (block, rows) in [(b / 4, &rows.j), (groups + b / 4, &rows.radiance)] {
                for (t, row) in rows.iter().enumerate() {
                    for (o, v) in row.iter().enumerate() {
                        values[(block * depth_count + t) * THETA_COUNT * PHI_COUNT + o][b % 4] = *v as f32;
                    }
                }
            }
        }
        let texels = values.iter().map(|v| v.map(|x| half::f16::from_f32(x).to_bits())).collect();
        let mut irradiance = vec![[0.0f32; 4]; depth_count * nb];
        let mut facet_values = vec![[0.0f32; 4]; groups * depth_count * normals];
        for (b, rows) in per_band.iter().enumerate() {
            for (t, e) in rows.irradiance.iter().enumerate() {
                irradiance[t * nb + b] = *e;
            }
            for (t, row) in rows.facets.iter().enumerate() {
                for (o, v) in row.iter().enumerate() {
                    facet_values[((b / 4) * depth_count + t) * normals + o][b % 4] = *v as f32;
                }
            }
        }
        let facet_texels = facet_values.iter().map(|v| v.map(|x| half::f16::from_f32(x).to_bits())).collect();
        LightFieldTable { band_count: nb, depth_step_m: self.plan.depth_step_m, depth_count, groups, texels, values, irradiance, facet_texels, facet_values, solve_s: 0.0 }
    }
}

impl LightFieldTable {
    /// Solves every band of `scene` (in parallel) and tabulates the result.
    pub fn build(scene: &Scene, frame: &Frame) -> Result<Self, GpuError> {
        Self::build_from(&LightFieldInputs::new(scene, frame))
    }

    pub fn build_from(inputs: &LightFieldInputs) -> Result<Self, GpuError> {
        let start = web_time::Instant::now();
        let build = TableBuild::new(inputs);
        use rayon::prelude::*;
        let rows: Vec<BandRows> = (0..build.band_count).into_par_iter().map(|b| build.band(&inputs.world, b)).collect();
        let mut table = build.assemble(rows);
        table.solve_s = start.elapsed().as_secs_f64();
        Ok(table)
    }

    /// J [W/(m³·sr·nm)] at a table sample as the shader reads it, without the normalisation (CPU checks).
    pub fn normalised_source(&self, band: usize, depth: usize, theta: usize, phi: usize) -> f32 {
        self.values[((band / 4 * self.depth_count + depth) * THETA_COUNT + theta) * PHI_COUNT + phi][band % 4]
    }

    /// L [W/(m²·sr·nm)] at a table sample as the shader reads it, without the normalisation (CPU checks).
    pub fn normalised_radiance(&self, band: usize, depth: usize, theta: usize, phi: usize) -> f32 {
        self.values[(((self.groups + band / 4) * self.depth_count + depth) * THETA_COUNT + theta) * PHI_COUNT + phi][band % 4]
    }

    /// Texture size (x, y, z): J's band groups, then L's.
    pub fn extent(&self) -> [u32; 3] {
        [PHI_COUNT as u32, THETA_COUNT as u32, (2 * self.groups * self.depth_count) as u32]
    }

    /// The facet texture's size (x, y, z).
    pub fn facet_extent(&self) -> [u32; 3] {
        [FACET_PHI_COUNT as u32, FACET_THETA_COUNT as u32, (self.groups * self.depth_count) as u32]
    }
}
