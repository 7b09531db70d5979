//! The water column's light field by radiative transfer (`undersea-lightfield`)
//! for a scene's world: per band the optics tables' IOPs with the view's
//! forward cut F, the refracted sun, the scene's sky through a flat surface,
//! the floor at the terrain's base depth with its albedo (or deep water).
//! Both renderers read it: the real-time one tabulates it for the GPU, the
//! reference's tests compare it with the path tracer (docs/light_field.md).

use undersea_lightfield::{phase_moments, sky_fourier, solve_band, BandField, Boundary, Column, PhaseMoments, Settings};
use undersea_scene::scene::SkyModel;
use undersea_scene::Scene;

use crate::World;

/// Streams per hemisphere and azimuthal modes of the solve (docs/light_field.md: convergence).
pub const STREAMS_PER_HEMISPHERE: usize = undersea_lightfield::DEFAULT_STREAMS_PER_HEMISPHERE;
pub const MODES: usize = undersea_lightfield::DEFAULT_MODES;
/// Most depth samples of the table (the texture's depth is this × band groups × 2, the in-scattering
/// and the radiance, ≤ 2048, WebGPU's 3-D limit).
pub const MAX_DEPTH_SAMPLES: usize = 257;
/// The table's finest depth step [m].
pub const MIN_DEPTH_STEP_M: f64 = 0.5;
/// The solver's layers are at most this optically thick (c′ Δz).
pub const MAX_LAYER_OPTICAL_DEPTH: f64 = 0.4;
/// Below the depth where every band's ∫K_d exceeds this, the light is < e^{−16} of the surface's: the solve stops there.
pub const DARK_KD_INTEGRAL: f64 = 16.0;

/// The band's water column for the solver on `depth_m` from the optics tables.
fn band_column(world: &World, band: usize, depth_m: &[f64], forward: f64) -> Column {
    let iop = |z: f64| world.tables.iop_at(band, z);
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

/// What every band's solve shares: the depth grid, the phase moments, the sky
/// and the boundaries. [`ColumnPlan::solve`] then solves one band, so that a
/// caller can spread the bands over threads ([`solve_fields`]) or over the
/// frames of a page that has no threads.
pub struct ColumnPlan {
    pub depth_step_m: f64,
    pub depth_count: usize,
    pub solved_count: Vec<usize>,
    pub sub: usize,
    pub e0: Vec<f64>,
    /// The floor's depth [m] (`None`: deep water below the column).
    floor_m: Option<f64>,
    forward: f64,
    settings: Settings,
    moments: PhaseMoments,
    sky: Vec<Vec<Vec<f64>>>,
    ior: f64,
}

impl ColumnPlan {
    pub fn new(scene: &Scene, world: &World) -> Self {
        let nb = world.bands.count();
        let groups = nb.div_ceil(4);
        let header = &world.tables.header;
        // The column: to the floor (a heightmap's deepest point), or the tables' depth (deep water below).
        let mean_floor_m = world.floor.light_field_depth_m();
        let floor_m = (mean_floor_m > 0.0 && mean_floor_m < header.max_depth_m as f64).then_some(mean_floor_m);
        let bottom = floor_m.unwrap_or(header.max_depth_m as f64);
        let max_samples = MAX_DEPTH_SAMPLES.min(2048 / (2 * groups.max(1)));
        let depth_step_m = (bottom / (max_samples - 1) as f64).max(MIN_DEPTH_STEP_M);
        // (bottom / step can land a rounding above an integer: clamped, so the texture stays within its limit.)
        let depth_count = ((bottom / depth_step_m - 1e-9).ceil() as usize + 1).clamp(2, max_samples.max(2));
        let depth_step_m = bottom / (depth_count - 1) as f64;
        // Where a band is dark its solve can stop (its table continues with its last values).
        let solved_count: Vec<usize> = (0..nb)
            .map(|b| (0..depth_count).find(|&t| world.tables.kd_integral(b, t as f64 * depth_step_m) > DARK_KD_INTEGRAL).map_or(depth_count, |t| (t + 1).max(2)))
            .collect();
        // The solver's nodes: each table step split into equal layers of c′Δz ≤ MAX_LAYER_OPTICAL_DEPTH.
        let c_max = (0..nb).map(|b| world.tables.max_sigma_t(b)).fold(0.0, f64::max);
        let sub = ((c_max * depth_step_m / MAX_LAYER_OPTICAL_DEPTH).ceil() as usize).max(1);
        Self {
            depth_step_m,
            depth_count,
            solved_count,
            sub,
            e0: world.ed_below(),
            floor_m,
            forward: world.forward_share,
            settings: Settings { streams_per_hemisphere: STREAMS_PER_HEMISPHERE, modes: MODES, scattering: scene.render.multiple_scattering },
            moments: phase_moments(world.particle, scene.render.forward_scatter_deg.to_radians(), STREAMS_PER_HEMISPHERE),
            sky: sky_fourier_bands(world),
            ior: scene.water.ior,
        }
    }

    /// The solver node of band b's table sample t (clamped to the solved part).
    pub fn node(&self, b: usize, t: usize) -> usize {
        t.min(self.solved_count[b] - 1) * self.sub
    }

    /// Solves band `b` of `world` (the world the plan was made for); `None` where it has no daylight.
    pub fn solve(&self, world: &World, b: usize) -> Option<BandField> {
        if self.e0[b] <= 0.0 {
            return None;
        }
        let (sub, n) = (self.sub, self.solved_count[b]);
        let nodes: Vec<f64> = (0..=(n - 1) * sub).map(|k| k as f64 * self.depth_step_m / sub as f64).collect();
        let cut = n < self.depth_count;
        let column = band_column(world, b, &nodes, self.forward);
        let cos_w = world.sun.cos_water;
        let boundary = Boundary {
            ior: self.ior,
            sun_cos: cos_w,
            sun_beam: world.sun.ed_below[b] / cos_w,
            sky: self.sky[b].clone(),
            floor_albedo: if cut { None } else { self.floor_m.map(|_| world.floor_albedo[b]) },
        };
        Some(solve_band(&column, &self.moments, &boundary, &self.settings))
    }

    /// The column of `fields` (one per band, from [`Self::solve`]).
    pub fn with_fields(self, fields: Vec<Option<BandField>>) -> SolvedColumn {
        SolvedColumn { fields, depth_step_m: self.depth_step_m, depth_count: self.depth_count, solved_count: self.solved_count, sub: self.sub, e0: self.e0 }
    }
}

/// Solves every band of the scene's water column (in parallel).
pub fn solve_fields(scene: &Scene, world: &World) -> SolvedColumn {
    let plan = ColumnPlan::new(scene, world);
    use rayon::prelude::*;
    let fields = (0..world.bands.count()).into_par_iter().map(|b| plan.solve(world, b)).collect();
    plan.with_fields(fields)
}

/// The sky's Fourier coefficients below the surface per band (`[band][mode][stream]`).
pub fn sky_fourier_bands(world: &World) -> Vec<Vec<Vec<f64>>> {
    let nb = world.bands.count();
    if world.sky.model == SkyModel::None {
        return vec![vec![vec![0.0; STREAMS_PER_HEMISPHERE]; MODES]; nb];
    }
    let sun = world.sun.dir;
    let az = sun[2].atan2(sun[0]);
    sky_fourier(STREAMS_PER_HEMISPHERE, MODES, world.ior, nb, |cos_a, phi| {
        let s = (1.0 - cos_a * cos_a).max(0.0).sqrt();
        world.sky.band_radiance([s * (az + phi).cos(), cos_a, s * (az + phi).sin()])
    })
}

