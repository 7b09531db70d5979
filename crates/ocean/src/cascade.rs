//! Several patches of different size with non-overlapping wavenumber bands,
//! summed, so the surface does not visibly tile. Cascade c has side
//! L_c = L / r^c; it carries |k| ∈ [k_c, k_{c+1}) with the boundary
//! k_{c+1} = 2π · 4 / L_{c+1} (4 cycles across the smaller patch); the first
//! starts at 0, the last ends at its Nyquist.

use crate::patch::{normal_and_jacobian, Band, Patch, PatchFields};
use crate::settings::{OceanSettings, BOUNDARY_CYCLES};

/// The cascades of one sea.
#[derive(Clone)]
pub struct Ocean {
    pub patches: Vec<Patch>,
    pub bands: Vec<Band>,
}

/// The surface at one horizontal position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample {
    /// (u·D_x, h, u·D_z) [m]: the grid point (x, 0, z) moves to (x, 0, z) + this.
    pub displacement_m: [f64; 3],
    pub normal: [f64; 3],
    pub jacobian: f64,
}

/// Seed of cascade `c` (decorrelated from the others).
pub fn cascade_seed(seed: u64, c: usize) -> u64 {
    seed ^ (c as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

impl Ocean {
    pub fn new(s: &OceanSettings) -> Self {
        let spectrum = s.spectrum();
        let sizes: Vec<f64> = (0..s.cascades).map(|c| s.patch_m / s.cascade_ratio.powi(c as i32)).collect();
        let bounds: Vec<f64> = (0..=s.cascades)
            .map(|c| match c {
                0 => 0.0,
                c if c == s.cascades => f64::INFINITY,
                c => 2.0 * std::f64::consts::PI * BOUNDARY_CYCLES / sizes[c],
            })
            .collect();
        let bands: Vec<Band> = (0..s.cascades).map(|c| Band { k_min: bounds[c], k_max: bounds[c + 1] }).collect();
        let patches = (0..s.cascades)
            .map(|c| Patch::new(&spectrum, s.resolution, sizes[c], s.choppiness, cascade_seed(s.seed, c), bands[c]))
            .collect();
        Self { patches, bands }
    }

    pub fn update(&self, time_s: f64) -> OceanState {
        OceanState { fields: self.patches.iter().map(|p| p.update(time_s)).collect() }
    }
}

/// All cascades at one time.
pub struct OceanState {
    pub fields: Vec<PatchFields>,
}

/// Bilinear, periodic sample of a field at world (x, z).
fn bilinear(f: &[f32], n: usize, patch_m: f64, x: f64, z: f64) -> f64 {
    let (u, v) = (x / patch_m * n as f64, z / patch_m * n as f64);
    let (u0, v0) = (u.floor(), v.floor());
    let (fu, fv) = (u - u0, v - v0);
    let wrap = |i: f64| (i.rem_euclid(n as f64)) as usize % n;
    let (i0, i1, j0, j1) = (wrap(u0), wrap(u0 + 1.0), wrap(v0), wrap(v0 + 1.0));
    let at = |i: usize, j: usize| f[j * n + i] as f64;
    (1.0 - fv) * ((1.0 - fu) * at(i0, j0) + fu * at(i1, j0)) + fv * ((1.0 - fu) * at(i0, j1) + fu * at(i1, j1))
}

impl OceanState {
    /// Displacement, normal and Jacobian at the undisplaced world position (x, z).
    pub fn sample(&self, x: f64, z: f64) -> SurfaceSample {
        let mut d = [0.0; 3];
        let mut s = [0.0; 5];
        for f in &self.fields {
            let b = |v: &[f32]| bilinear(v, f.n, f.patch_m, x, z);
            d[0] += b(&f.disp_x_m);
            d[1] += b(&f.height_m);
            d[2] += b(&f.disp_z_m);
            s[0] += b(&f.dh_dx);
            s[1] += b(&f.dh_dz);
            s[2] += b(&f.ddx_dx);
            s[3] += b(&f.ddz_dz);
            s[4] += b(&f.ddx_dz);
        }
        let (n, j) = normal_and_jacobian(s[0] as f32, s[1] as f32, s[2] as f32, s[3] as f32, s[4] as f32);
        SurfaceSample { displacement_m: d, normal: n.map(f64::from), jacobian: j as f64 }
    }

    /// Displacement [m] (x, y, z) at the undisplaced world position (x, z): the
    /// first three fields of [`OceanState::sample`], summed the same way.
    pub fn displacement(&self, x: f64, z: f64) -> [f64; 3] {
        let mut d = [0.0; 3];
        for f in &self.fields {
            let b = |v: &[f32]| bilinear(v, f.n, f.patch_m, x, z);
            d[0] += b(&f.disp_x_m);
            d[1] += b(&f.height_m);
            d[2] += b(&f.disp_z_m);
        }
        d
    }

    /// The undisplaced position (x₀, z₀) whose surface point lies above (or
    /// below) world (x, z): the horizontal displacement inverted by fixed-point
    /// iteration x₀ ← x − D(x₀) (converges where the surface is not folded, J > 0).
    pub fn undisplaced(&self, x: f64, z: f64) -> (f64, f64) {
        self.undisplaced_from(x, z, (x, z))
    }

    /// [`OceanState::undisplaced`] with the iteration started at `start` (a
    /// nearby point's answer converges in fewer steps).
    pub fn undisplaced_from(&self, x: f64, z: f64, start: (f64, f64)) -> (f64, f64) {
        let (mut x0, mut z0) = start;
        for _ in 0..16 {
            let d = self.displacement(x0, z0);
            let (nx, nz) = (x - d[0], z - d[2]);
            let done = (nx - x0).abs() + (nz - z0).abs() < 1e-6;
            x0 = nx;
            z0 = nz;
            if done {
                break;
            }
        }
        (x0, z0)
    }

    /// The surface point above (or below) world (x, z): the sample at
    /// [`OceanState::undisplaced`].
    pub fn sample_world(&self, x: f64, z: f64) -> SurfaceSample {
        let (x0, z0) = self.undisplaced(x, z);
        self.sample(x0, z0)
    }

    /// Height [m] of the surface above world (x, z) ([`OceanState::sample_world`]'s, without the slopes).
    pub fn height_world(&self, x: f64, z: f64) -> f64 {
        let (x0, z0) = self.undisplaced(x, z);
        self.displacement(x0, z0)[1]
    }
}
