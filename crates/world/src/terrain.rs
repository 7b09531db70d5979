//! The sea floor on the CPU: the same function as `shaders/lib/terrain.wgsl`
//! (flat, or a base — the depth, or measured bathymetry ([`crate::heightmap`]) —
//! plus 4-octave fBM value noise plus smooth rock mounds), for the reference path
//! tracer, the AOVs and tests. The hash and noise are evaluated in f32 with the
//! shader's operations so both sides see the same floor.

use std::path::Path;
use std::sync::Arc;

use undersea_scene::scene::{Terrain, TerrainKind};

use crate::heightmap::Heightmap;
use crate::WorldError;

/// Slope bound of the fBM relief per unit `relief_m / feature_m`: each octave o
/// adds amp_o (2 n − 1) at frequency 2.03^o with amp_o = 2^−(o+1); value noise
/// with smoothstep weights and corner values in [0, 1] has |∇n| ≤ 1.5 (the
/// gradient is multilinear in the corners, so its largest norm is at a 0/1
/// corner set: 1.5 at a cell centre); the sum is normalised by 0.9375:
/// 1.5 · Σ_o 2 amp_o 2.03^o / 0.9375 = 6.545. (2.6 was used before: sampling
/// found slopes 1.8× above it.) The shader's `terrain_detail_slope`.
pub const DETAIL_RELIEF_SLOPE: f32 = 6.55;

/// Slope bound of a rock mound h = 0.8 R (1 − s²)², s = ρ/R: |dh/dρ| = 3.2 s (1 − s²),
/// largest at s = 1/√3: 3.2 · 2 / (3√3) = 1.2317.
pub const DETAIL_ROCK_SLOPE: f32 = 1.24;

/// The floor of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Floor {
    pub depth_m: f32,
    pub relief_m: f32,
    pub feature_m: f32,
    pub rock_density: f32,
    pub rock_radius_m: f32,
    pub seed: f32,
    /// Not flat: sphere-traced (the SDF reef or a heightmap).
    pub sdf: bool,
    /// Measured bathymetry under the relief (`terrain.kind = "heightmap"`).
    pub heightmap: Option<Arc<Heightmap>>,
}

fn fract(x: f32) -> f32 {
    x - x.floor()
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Floor {
    /// The floor of `t`, reading its heightmap file (through a cache) if it has one.
    pub fn new(t: &Terrain) -> Result<Self, WorldError> {
        let heightmap = match t.kind {
            TerrainKind::Heightmap => Some(crate::heightmap::load_cached(Path::new(&t.heightmap), t.heightmap_origin_m, t.heightmap_extent_m, t.heightmap_range_m).map_err(|message| WorldError { field: "terrain.heightmap".into(), message })?),
            _ => None,
        };
        Ok(Self { depth_m: t.depth_m as f32, relief_m: t.relief_m as f32, feature_m: t.feature_size_m as f32, rock_density: t.rock_density as f32, rock_radius_m: t.rock_radius_m as f32, seed: t.seed as f32, sdf: t.kind != TerrainKind::Flat, heightmap })
    }

    /// The floor's mean depth [m]: the heightmap's mean, else the base depth (where the caustic maps are placed).
    pub fn mean_depth_m(&self) -> f64 {
        match &self.heightmap {
            Some(h) => -(h.mean_m as f64),
            None => self.depth_m as f64,
        }
    }

    /// The depth of the light field's flat floor [m]: a heightmap's deepest point
    /// (so that the table holds the light at every depth the floor reaches: below
    /// its floor a table has no water), else the base depth.
    pub fn light_field_depth_m(&self) -> f64 {
        match &self.heightmap {
            Some(h) => -(h.min_m as f64),
            None => self.depth_m as f64,
        }
    }

    /// The band [y_min, y_max] [m] the floor lies in.
    pub fn band_m(&self) -> (f64, f64) {
        let rocks = if self.sdf && self.rock_density > 0.0 { 0.8 * 1.3 * self.rock_radius_m } else { 0.0 };
        let (lo, hi) = match &self.heightmap {
            Some(h) => (h.min_m.min(-self.depth_m), h.max_m.max(-self.depth_m)),
            None => (-self.depth_m, -self.depth_m),
        };
        let relief = if self.sdf { self.relief_m } else { 0.0 };
        ((lo - relief) as f64, (hi + relief + rocks) as f64)
    }

    fn hash2(&self, p: [f32; 2]) -> f32 {
        let q = [fract(p[0] * 0.1031 + self.seed * 0.0137), fract(p[1] * 0.1030 + self.seed * 0.0137)];
        let d = q[0] * (q[1] + 33.33) + q[1] * (q[0] + 33.33);
        let r = [q[0] + d, q[1] + d];
        fract((r[0] + r[1]) * r[0])
    }

    fn value_noise(&self, p: [f32; 2]) -> f32 {
        let i = [p[0].floor(), p[1].floor()];
        let f = [p[0] - i[0], p[1] - i[1]];
        let u = [f[0] * f[0] * (3.0 - 2.0 * f[0]), f[1] * f[1] * (3.0 - 2.0 * f[1])];
        let a = self.hash2(i);
        let b = self.hash2([i[0] + 1.0, i[1]]);
        let c = self.hash2([i[0], i[1] + 1.0]);
        let e = self.hash2([i[0] + 1.0, i[1] + 1.0]);
        let mix = |x: f32, y: f32, t: f32| x + (y - x) * t;
        mix(mix(a, b, u[0]), mix(c, e, u[0]), u[1])
    }

    /// Floor height y(x, z) [m] without the rocks.
    pub fn height(&self, x: f32, z: f32) -> f32 {
        if !self.sdf {
            return -self.depth_m;
        }
        let base = match &self.heightmap {
            Some(h) => h.height(x, z, -self.depth_m),
            None => -self.depth_m,
        };
        if self.relief_m == 0.0 {
            return base;
        }
        let mut p = [x / self.feature_m, z / self.feature_m];
        let (mut amp, mut h) = (0.5f32, 0.0f32);
        for _ in 0..4 {
            h += amp * (2.0 * self.value_noise(p) - 1.0);
            p = [p[0] * 2.03 + 17.1, p[1] * 2.03 + 3.7];
            amp *= 0.5;
        }
        base + self.relief_m * h / 0.9375
    }

    /// (mound height [m], rock weight 0..1) at (x, z).
    pub fn rock(&self, x: f32, z: f32) -> (f32, f32) {
        if !self.sdf || self.rock_density <= 0.0 {
            return (0.0, 0.0);
        }
        let r = self.rock_radius_m;
        let cell = 4.0 * r;
        let c = [(x / cell).floor(), (z / cell).floor()];
        if self.hash2([c[0] * 1.7 + 0.3, c[1] * 1.7 + 0.3]) >= self.rock_density {
            return (0.0, 0.0);
        }
        let jitter = [self.hash2([c[0] + 11.0, c[1] + 11.0]) - 0.5, self.hash2([c[0] + 23.0, c[1] + 23.0]) - 0.5];
        let centre = [(c[0] + 0.5 + 0.3 * jitter[0]) * cell, (c[1] + 0.5 + 0.3 * jitter[1]) * cell];
        let radius = r * (0.6 + 0.7 * self.hash2([c[0] + 5.0, c[1] + 5.0]));
        let s = ((x - centre[0]).powi(2) + (z - centre[1]).powi(2)).sqrt() / radius;
        if s >= 1.0 {
            return (0.0, 0.0);
        }
        let k = 1.0 - s * s;
        (0.8 * radius * k * k, smoothstep(0.0, 0.35, k))
    }

    /// Height of the floor including the rocks, and the rock weight.
    pub fn surface(&self, x: f64, z: f64) -> (f64, f64) {
        let (m, w) = self.rock(x as f32, z as f32);
        ((self.height(x as f32, z as f32) + m) as f64, w as f64)
    }

    /// Lipschitz bound of the height field (the shader's).
    fn grad_bound(&self) -> f64 {
        let mut g = (self.relief_m * DETAIL_RELIEF_SLOPE / self.feature_m) as f64;
        if let Some(h) = &self.heightmap {
            g += h.grad_bound_with_skirt(-self.depth_m) as f64;
        }
        if self.sdf && self.rock_density > 0.0 {
            g += DETAIL_ROCK_SLOPE as f64;
        }
        g
    }

    /// Signed-distance bound of the point to the floor (positive above).
    pub fn sdf(&self, p: [f64; 3]) -> f64 {
        let g = self.grad_bound();
        (p[1] - self.surface(p[0], p[2]).0) / (1.0 + g * g).sqrt()
    }

    /// First hit along o + t d for t ≤ t_max (sphere tracing, then bisection to 0.1 mm).
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<f64> {
        if !self.sdf {
            let y = -(self.depth_m as f64);
            if d[1] >= 0.0 || o[1] <= y {
                return None;
            }
            let t = (y - o[1]) / d[1];
            return (t <= t_max).then_some(t);
        }
        // The reef lies in the band [y0, y1] (relief and the tallest mound, 0.8 · 1.3 r):
        // trace only the part of the ray inside it.
        let (y0, y1) = self.band_m();
        let (y0, y1) = (y0 - 1e-3, y1 + 1e-3);
        let mut t_max = t_max;
        let mut t0 = 0.0;
        if d[1].abs() > 1e-12 {
            let (a, b) = ((y0 - o[1]) / d[1], (y1 - o[1]) / d[1]);
            t0 = a.min(b).max(0.0);
            t_max = t_max.min(a.max(b));
        } else if o[1] > y1 || o[1] < y0 {
            return None;
        }
        if t0 > t_max {
            return None;
        }
        self.trace(o, d, t0, t_max)
    }

    /// The relief floor (SDF reef or heightmap) between t0 and t_max (the shader's `trace_floor`):
    /// sphere tracing on the fastest the vertical gap can fall along the ray
    /// (−d_y + G |d_xz| per metre, G the global slope bound; the shader's uses
    /// its slope tiles) with the hit decided on the vertical gap (a grazing ray
    /// passing just over a crest goes on), a fixed march of the gap's sign with
    /// bisection for a ray that uses up its steps.
    fn trace(&self, o: [f64; 3], d: [f64; 3], t0: f64, t_max: f64) -> Option<f64> {
        let at = |t: f64| [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
        let fall = -d[1] + self.grad_bound() * (d[0] * d[0] + d[2] * d[2]).sqrt();
        let gap = |t: f64| {
            let p = at(t);
            p[1] - self.surface(p[0], p[2]).0
        };
        let bisect = |mut lo: f64, mut hi: f64| {
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if gap(mid) > 0.0 { lo = mid } else { hi = mid }
            }
            lo
        };
        let mut t = t0;
        for _ in 0..2048 {
            let g = gap(t);
            if g < 1e-4 {
                // Within 0.1 mm above the floor (or on it, in f32 heights).
                return Some(t);
            }
            if fall <= 0.0 {
                // Rising faster than the floor can: the gap only grows.
                return None;
            }
            t += g / fall;
            if t > t_max {
                return None;
            }
        }
        let n = 96;
        let dt = (t_max - t) / n as f64;
        (1..=n).map(|k| t + dt * k as f64).find(|&tb| gap(tb) <= 0.0).map(|tb| bisect(tb - dt, tb))
    }

    /// Unit normal (central differences of the height, as the shader's 2 cm step).
    pub fn normal(&self, p: [f64; 3]) -> [f64; 3] {
        let e = 0.02;
        let f = |dx: f64, dy: f64, dz: f64| self.sdf([p[0] + dx, p[1] + dy, p[2] + dz]);
        let n = [f(e, 0.0, 0.0) - f(-e, 0.0, 0.0), f(0.0, e, 0.0) - f(0.0, -e, 0.0), f(0.0, 0.0, e) - f(0.0, 0.0, -e)];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        [n[0] / l, n[1] / l, n[2] / l]
    }
}

#[cfg(test)]
mod tests {
    use super::{Floor, DETAIL_RELIEF_SLOPE, DETAIL_ROCK_SLOPE};

    #[test]
    fn the_detail_slope_bounds_hold_on_sampled_pairs() {
        // Relief alone (rocks off), then rocks alone (relief 0): over many short
        // random segments the height changes by at most bound · length, and the
        // largest seen is a good part of the bound (it is not loose by an order).
        let pairs = |f: &Floor, h: &dyn Fn(f32, f32) -> f32| {
            let mut seed = 0x2545f4914f6cdd1du64;
            let mut rnd = move || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64
            };
            let mut worst = 0.0f64;
            for _ in 0..400_000 {
                let (x, z, a) = (-60.0 + 120.0 * rnd(), -60.0 + 120.0 * rnd(), std::f64::consts::TAU * rnd());
                let r = 0.02 * f.feature_m as f64 * (0.05 + rnd());
                let dh = (h((x + r * a.cos()) as f32, (z + r * a.sin()) as f32) - h(x as f32, z as f32)).abs() as f64;
                worst = worst.max(dh / r);
            }
            worst
        };
        let t = undersea_scene::scene::Terrain { kind: undersea_scene::scene::TerrainKind::Sdf, relief_m: 0.15, feature_size_m: 2.0, rock_density: 0.0, ..Default::default() };
        let f = Floor::new(&t).unwrap();
        let seen = pairs(&f, &|x, z| f.height(x, z));
        let bound = (DETAIL_RELIEF_SLOPE * f.relief_m / f.feature_m) as f64;
        assert!(seen <= bound && seen > 0.5 * bound, "relief: slope {seen:.4} seen, bound {bound:.4}");
        let t = undersea_scene::scene::Terrain { kind: undersea_scene::scene::TerrainKind::Sdf, relief_m: 0.0, rock_density: 0.9, rock_radius_m: 1.0, ..Default::default() };
        let f = Floor::new(&t).unwrap();
        let seen = pairs(&f, &|x, z| f.rock(x, z).0);
        assert!(seen <= DETAIL_ROCK_SLOPE as f64 && seen > 0.9 * DETAIL_ROCK_SLOPE as f64, "rocks: slope {seen:.4} seen, bound {DETAIL_ROCK_SLOPE}");
    }

    #[test]
    fn sphere_tracing_lands_on_the_reef_and_misses_upward() {
        let t = undersea_scene::scene::Terrain { kind: undersea_scene::scene::TerrainKind::Sdf, rock_density: 0.5, ..Default::default() };
        let f = Floor::new(&t).unwrap();
        let mut hits = 0;
        for i in 0..200 {
            let a = i as f64 * 0.37;
            let d = [a.cos() * 0.6, -0.6, a.sin() * 0.6];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = [d[0] / l, d[1] / l, d[2] / l];
            let o = [i as f64 * 0.9, -2.0, -(i as f64) * 0.4];
            if let Some(t) = f.intersect(o, d, 500.0) {
                let p = [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
                assert!((p[1] - f.surface(p[0], p[2]).0).abs() < 1e-3, "the hit is on the floor");
                hits += 1;
            }
            assert!(f.intersect(o, [0.0, 1.0, 0.0], 500.0).is_none(), "an upward ray from above the reef misses it");
        }
        assert_eq!(hits, 200, "downward rays all reach the floor");
    }
}
