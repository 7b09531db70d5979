//! Light tracing from the sun through the wave surface, connected to the
//! camera: the sun's light under waves, unbiased, for the reference image.
//!
//! Under a wavy sea the refracted sun has no single direction, so the path
//! tracer's sun next-event estimation (exact under a flat sea) is impossible,
//! and a camera path reaches the 0.53° disk through a moving surface only by
//! chance: the caustics on the floor and the shafts in the water would need
//! billions of samples. Light tracing turns it round (the t = 1 strategy of
//! bidirectional path tracing, Veach 1997 §10.2): photons leave the sun disk,
//! cross the exact surface (Snell and Fresnel), fly through the water (the same
//! delta tracking, phase functions and floor as the path tracer) and, at every
//! scattering and floor vertex, are connected to the pinhole — the camera is
//! under the water, so the connection never crosses the specular surface.
//!
//! **Photon flux.** The sun disk's radiance L_☉ (band units) through a
//! horizontal plane above the waves carries, per unit area, L_☉ ∫ cos θ dω over
//! the disk. A photon picks a point x on that plane with density p(x) and a
//! direction a uniformly in the disk (density 1/Ω_☉): its flux is
//! Φ = L_☉ a_y Ω_☉ / (N p(x)) for N photons. The points are drawn from a
//! mixture of nested squares about the camera (half-sizes r₀, 4r₀, 16r₀, …,
//! each chosen with equal probability, p(x) the mixture's density), so the few
//! square metres under the camera get as many photons as the wide field around
//! it that lights the water by multiple scattering; nothing outside the largest
//! square is traced (its half-size is many attenuation lengths, see
//! [`LightSetup::for_scene`]).
//!
//! **Connection.** Along each free flight of a photon (flux Φ β, β the path's
//! throughput) from p in direction d, the water scatters toward the camera
//! ∫ T(p → x) σ_s(x) p(d · ω_c) dx: the flight, clipped to the frustum, is
//! cut into steps of about a quarter of a pixel on the image, and one jittered
//! point x per step ([`connect_flight`]) gives the intensity
//! J = Φ β T σ_s p(d · ω_c) Δs — unbiased pixel by pixel; at a floor vertex
//! J = Φ β ρ/π (n · ω_c). The pinhole receives the irradiance J T / r² (T the
//! water's transmittance over the distance r), and a pixel of solid angle
//! a cos³θ (a the pixel's area on the image plane at unit distance, θ from the
//! optical axis) reads the radiance J T / (r² a cos³θ) — the box filter of the
//! path tracer's jittered pixel samples.
//!
//! **Partition with the path tracer.** The light tracer makes every path whose
//! first vertex from the camera is a scattering or floor vertex and whose last
//! is the sun; the path tracer ([`crate::tracer::World::light_traced_sun`])
//! then drops the sun for exactly those paths and keeps the rest (the sky, the
//! sun seen straight through the surface or in its mirror, and paths whose first
//! vertex is the surface). Connections that would cross a wave crest between
//! the vertex and the camera are not made (the camera is under water; a crest
//! between them happens only for a camera within the waves' height of the
//! surface).

use rayon::prelude::*;
use undersea_ocean::rng::Rng;
use undersea_optics::colour::SpectralBands;
use undersea_optics::fresnel;
use undersea_scene::Scene;
use undersea_world::camera_basis;

use crate::medium::{uniform, Flight};
use crate::surface::Surface;
use crate::tracer::{around, LightTracedSun, World, MAX_BOUNCES, NEAR_M};

fn add(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [a[0] + b[0] * t, a[1] + b[1] * t, a[2] + b[2] * t]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A square of start points on the plane above the waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Square {
    /// Centre (x, z) [m].
    pub centre_xz_m: [f64; 2],
    pub half_size_m: f64,
}

impl Square {
    fn contains(&self, x: f64, z: f64) -> bool {
        (x - self.centre_xz_m[0]).abs() <= self.half_size_m && (z - self.centre_xz_m[1]).abs() <= self.half_size_m
    }
}

/// How many photons and where they start: a mixture of squares, each picked
/// with equal probability, then a uniform point in it.
#[derive(Debug, Clone, PartialEq)]
pub struct LightSetup {
    pub photons: u64,
    pub seed: u64,
    pub squares: Vec<Square>,
}

impl LightSetup {
    /// The squares for `scene` seen by its camera, `world` its path tracer's
    /// world.
    /// - Nested squares about where the sunlight lighting the view entered the
    ///   water: the smallest bounds the entry points (moved up to the surface
    ///   against the refracted sun) of the camera and of the ends of the view's
    ///   centre and four corner rays, each ray ending at the mean surface, the
    ///   floor or two attenuation lengths of the clearest band (at most 40 m),
    ///   widened by the spread of the refracted sun disk and of the waves'
    ///   slopes over each end's depth (0.15 × depth, 1 m at least); each next
    ///   one 4× larger, up to a half-size of `reach_m` (photons entering
    ///   further away reach the view only across that much water). Until
    ///   2026-12-21 the squares were centred on the optical axis's end alone,
    ///   which for a view up toward the surface lay above the water: from 6 m
    ///   looking 45° up the smallest was 82 m wide, and the shafts near the
    ///   camera got a few photons per square metre.
    /// - One small square over the camera, moved the same way (half-size
    ///   0.5 m + 0.15 × its depth): the refracted beams through it pass close to
    ///   the lens. A beam at a distance ρ from the pinhole adds ∝ 1/ρ to the
    ///   image, so without it a few photons passing within centimetres of the
    ///   camera would carry much of the image (a heavy-tailed estimate, biased
    ///   low at any practical photon count).
    pub fn for_scene(scene: &Scene, world: &World, reach_m: f64, photons: u64, seed: u64) -> Self {
        let cam = &scene.camera;
        let c = cam.position_m;
        let [fwd, right, up] = camera_basis(cam.yaw_deg, cam.pitch_deg);
        let c_min = world.media.iter().map(|m| m.at(0.0).sigma_t_per_m).fold(f64::INFINITY, f64::min);
        let reach_view = (2.0 / c_min.max(1e-6)).min(40.0);
        let s = world.sun_dir;
        let h = (s[0] * s[0] + s[2] * s[2]).sqrt();
        let sin_w = h / world.ior;
        let tan_w = sin_w / (1.0 - sin_w * sin_w).max(1e-12).sqrt();
        // Where the refracted sun beam through a point at depth `depth` entered the water.
        let entry = |p: [f64; 3]| {
            let depth = (-p[1]).max(0.0);
            if h > 1e-12 { [p[0] + s[0] / h * tan_w * depth, p[2] + s[2] / h * tan_w * depth] } else { [p[0], p[2]] }
        };
        // The end of a view ray: the mean surface, the floor or `reach_view`.
        let end = |d: [f64; 3]| {
            let mut t = reach_view;
            if d[1] > 1e-9 {
                t = t.min(-c[1] / d[1]);
            }
            if let Some((f, _)) = world.solid(c, d, t) {
                t = f;
            }
            add(c, d, t.max(0.0))
        };
        let tan_v = (cam.vfov_deg.to_radians() / 2.0).tan();
        let tan_h = tan_v * scene.render.width as f64 / scene.render.height as f64;
        let mut ends = vec![end(fwd)];
        for (a, b) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            ends.push(end(undersea_world::geometry::normalize(std::array::from_fn(|k| fwd[k] + a * tan_h * right[k] + b * tan_v * up[k]))));
        }
        let (mut lo, mut hi) = (entry(c), entry(c));
        for p in &ends {
            let e = entry(*p);
            let m = (0.15 * (-p[1]).max(0.0)).max(1.0);
            for k in 0..2 {
                lo[k] = lo[k].min(e[k] - m);
                hi[k] = hi[k].max(e[k] + m);
            }
        }
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let mut half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let mut squares = vec![Square { centre_xz_m: entry(c), half_size_m: 0.5 + 0.15 * (-c[1]).max(0.0) }];
        loop {
            squares.push(Square { centre_xz_m: centre, half_size_m: half.min(reach_m) });
            if half >= reach_m {
                break;
            }
            half *= 4.0;
        }
        Self { photons, seed, squares }
    }

    /// The mixture's density at (x, z) [1/m²].
    fn density(&self, x: f64, z: f64) -> f64 {
        let k = self.squares.len() as f64;
        self.squares.iter().filter(|q| q.contains(x, z)).map(|q| 1.0 / (k * 4.0 * q.half_size_m * q.half_size_m)).sum()
    }

    /// A start point from the mixture.
    fn sample(&self, rng: &mut Rng) -> [f64; 2] {
        let k = ((uniform(rng) * self.squares.len() as f64) as usize).min(self.squares.len() - 1);
        let q = self.squares[k];
        [q.centre_xz_m[0] + (2.0 * uniform(rng) - 1.0) * q.half_size_m, q.centre_xz_m[1] + (2.0 * uniform(rng) - 1.0) * q.half_size_m]
    }
}

/// Projects world points onto the pinhole camera's pixels (no housing).
struct Pinhole {
    position: [f64; 3],
    basis: [[f64; 3]; 3],
    tan_half: f64,
    aspect: f64,
    width: u32,
    height: u32,
    /// Area of one pixel on the image plane at unit distance.
    pixel_area: f64,
}

impl Pinhole {
    fn new(scene: &Scene) -> Self {
        let c = &scene.camera;
        let (w, h) = (scene.render.width, scene.render.height);
        let tan_half = (c.vfov_deg.to_radians() / 2.0).tan();
        let aspect = w as f64 / h as f64;
        let pixel_area = (2.0 * tan_half * aspect / w as f64) * (2.0 * tan_half / h as f64);
        Self { position: c.position_m, basis: camera_basis(c.yaw_deg, c.pitch_deg), tan_half, aspect, width: w, height: h, pixel_area }
    }

    /// The part [s₀, s₁] of the segment p + s d, 0 ≤ s ≤ `t_max`, inside the
    /// frustum (beyond the near plane, within the image's four planes).
    fn clip(&self, p: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, f64)> {
        let [fwd, right, up] = self.basis;
        let rel: [f64; 3] = std::array::from_fn(|k| p[k] - self.position[k]);
        let (f0, f1) = (dot(rel, fwd), dot(d, fwd));
        let (x0, x1) = (dot(rel, right), dot(d, right));
        let (y0, y1) = (dot(rel, up), dot(d, up));
        let (tx, ty) = (self.tan_half * self.aspect, self.tan_half);
        // Each plane as g₀ + g₁ s ≥ 0.
        let planes = [(f0 - NEAR_M, f1), (tx * f0 - x0, tx * f1 - x1), (tx * f0 + x0, tx * f1 + x1), (ty * f0 - y0, ty * f1 - y1), (ty * f0 + y0, ty * f1 + y1)];
        let (mut lo, mut hi) = (0.0f64, t_max);
        for (g0, g1) in planes {
            if g1.abs() < 1e-15 {
                if g0 < 0.0 {
                    return None;
                }
            } else if g1 > 0.0 {
                lo = lo.max(-g0 / g1);
            } else {
                hi = hi.min(-g0 / g1);
            }
        }
        (lo < hi).then_some((lo, hi))
    }

    /// The pixel index, the factor 1 / (a cos³θ) and the distance from the
    /// near plane to the point for a direction `d` from the pinhole, at distance
    /// `r` (None in front of the near plane or outside the image). The path
    /// tracer's rays start on the near plane, so the water between it and the
    /// pinhole does not attenuate.
    fn project(&self, d: [f64; 3], r: f64) -> Option<(usize, f64, f64)> {
        let [fwd, right, up] = self.basis;
        let cos = dot(d, fwd);
        if cos <= 1e-6 || r * cos < NEAR_M {
            return None;
        }
        let (nx, ny) = (dot(d, right) / (cos * self.tan_half * self.aspect), dot(d, up) / (cos * self.tan_half));
        let (u, v) = ((nx + 1.0) * 0.5 * self.width as f64, (1.0 - ny) * 0.5 * self.height as f64);
        if !(0.0..self.width as f64).contains(&u) || !(0.0..self.height as f64).contains(&v) {
            return None;
        }
        Some(((v as usize) * self.width as usize + u as usize, 1.0 / (self.pixel_area * cos * cos * cos), r - NEAR_M / cos))
    }
}

/// Why the light tracer cannot render a scene (the path tracer then reaches the sun alone).
pub fn unsupported(scene: &Scene, surface: &Surface) -> Option<&'static str> {
    if scene.camera.housing.port != undersea_scene::devices::PortKind::None {
        "the camera has a housing port (connections through its glass are not traced)".into()
    } else if !surface.below(scene.camera.position_m) {
        "the camera is above the water (connections would cross the surface)".into()
    } else {
        None
    }
}

/// The light-traced image of the sun under `world.surface` (band radiance
/// summed into XYZ per pixel, row-major), to add to the path tracer's image
/// made with [`World::light_traced_sun`] on.
pub fn trace(world: &World, scene: &Scene, bands: &SpectralBands, setup: &LightSetup, progress: &(dyn Fn(u64) + Sync)) -> Vec<[f64; 3]> {
    let camera = Pinhole::new(scene);
    let n_px = (camera.width * camera.height) as usize;
    let nb = bands.count();
    let weights = bands.xyz_weights();
    let omega = std::f64::consts::TAU * (1.0 - world.sun_cos_radius);
    let top = world.surface.y_range_m()[1];
    // Chunks of photons, each with its own image (merged at the end) and random stream.
    const CHUNK: u64 = 1 << 14;
    let chunks = setup.photons.div_ceil(CHUNK);
    let done = std::sync::atomic::AtomicU64::new(0);
    let scale = nb as f64 / setup.photons as f64;
    let images: Vec<Vec<[f64; 3]>> = (0..chunks)
        .into_par_iter()
        .fold(
            || vec![[0.0; 3]; n_px],
            |mut img, chunk| {
                let mut rng = Rng::new(setup.seed ^ (chunk + 1).wrapping_mul(0xd1b5_4a32_d192_ed03));
                let count = CHUNK.min(setup.photons - chunk * CHUNK);
                for i in 0..count {
                    let band = ((chunk * CHUNK + i) % nb as u64) as usize;
                    let [x, z] = setup.sample(&mut rng);
                    let a = around(world.sun_dir, 1.0 - uniform(&mut rng) * (1.0 - world.sun_cos_radius), std::f64::consts::TAU * uniform(&mut rng));
                    if a[1] <= 0.0 {
                        continue;
                    }
                    let flux = world.sun_radiance[band] * a[1] * omega / setup.density(x, z) * scale;
                    let w = weights[band];
                    photon(world, &camera, band, [x, top + 1e-3, z], [-a[0], -a[1], -a[2]], flux, &mut rng, &mut |px, v| {
                        for k in 0..3 {
                            img[px][k] += v * w[k];
                        }
                    });
                }
                progress(done.fetch_add(count, std::sync::atomic::Ordering::Relaxed) + count);
                img
            },
        )
        .collect();
    let mut out = vec![[0.0; 3]; n_px];
    for img in images {
        for (o, v) in out.iter_mut().zip(img) {
            for k in 0..3 {
                o[k] += v[k];
            }
        }
    }
    out
}

/// One photon from `o` (above the surface) along `d` with `flux`; `splat(pixel, band radiance)` for every connection.
#[allow(clippy::too_many_arguments)]
fn photon(world: &World, camera: &Pinhole, band: usize, o: [f64; 3], d: [f64; 3], flux: f64, rng: &mut Rng, splat: &mut dyn FnMut(usize, f64)) {
    let medium = &world.media[band];
    let Some(t) = world.surface.intersect(o, d, 1e5) else { return };
    let (mut p, mut d) = (add(o, d, t), d);
    // Into the water: transmitted with the weight T (the reflected share leaves the water).
    let n = world.surface.normal(p[0], p[2]);
    let cos_i = -dot(d, n);
    if cos_i <= 0.0 {
        return;
    }
    let mut beta = flux * (1.0 - fresnel::reflectance(cos_i, 1.0, world.ior));
    let eta = 1.0 / world.ior;
    let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).max(0.0).sqrt();
    d = std::array::from_fn(|k| eta * d[k] + (eta * cos_i - cos_t) * n[k]);
    p = add(p, n, -1e-6);
    let mut in_water = true;
    // Only the direct beam: the first flight from the surface and the floor at its end.
    let first_only = world.light_traced_sun == LightTracedSun::FirstEvent;
    // Scattering and floor events so far: a connection from the next flight or floor vertex makes a path of events + 1.
    let mut events = 0;
    for bounce in 0..MAX_BOUNCES {
        let t_surf = world.surface.intersect(p, d, 1e5);
        {
            let solid = world.solid(p, d, 1e5);
            let t_floor = solid.map_or(f64::INFINITY, |h| h.0);
            let t_max = t_surf.unwrap_or(f64::INFINITY).min(t_floor).min(1e5);
            connect_flight(world, camera, band, p, d, t_max, beta, rng, splat);
            match medium.fly(p, d, t_max, rng) {
                Flight::Collision(t) => {
                    if first_only {
                        return;
                    }
                    events += 1;
                    if events >= world.max_events {
                        return;
                    }
                    p = add(p, d, t);
                    let c = medium.at(-p[1]);
                    beta *= c.sigma_s_per_m / c.sigma_t_per_m;
                    let phase = medium.phase(-p[1]);
                    let cos = phase.sample(uniform(rng), uniform(rng));
                    d = around(d, cos, std::f64::consts::TAU * uniform(rng));
                }
                Flight::Through if t_max == t_floor => {
                    p = add(p, d, t_floor);
                    let (n, brdf) = world.solid_at(band, p, d, solid.and_then(|h| h.1));
                    // (The BRDF is reciprocal: the light arrives from −d, leaves toward l.) With a
                    // shading normal n off the face's own g, light carried this way takes the adjoint
                    // form f |wᵢ·n| |l·g| / |wᵢ·g| in place of f |l·n| (Veach 1997, §5.3).
                    let wi = d.map(|x| -x);
                    let g = brdf.geometric.unwrap_or(n);
                    let adjoint = |l: [f64; 3]| if dot(n, l) > 0.0 { brdf.eval(n, wi, l) * dot(wi, n).abs() * dot(l, g).abs() / dot(wi, g).abs().max(1e-9) } else { 0.0 };
                    connect(world, camera, band, p, adjoint, beta, rng, splat);
                    events += 1;
                    if first_only {
                        return;
                    }
                    if events >= world.max_events {
                        return;
                    }
                    let Some((next, weight)) = crate::tracer::solid_bounce(&brdf, n, wi, rng, adjoint) else { return };
                    beta *= weight;
                    d = next.l;
                    p = add(p, g, 2e-3);
                }
                Flight::Through if t_surf.is_some_and(|t| t == t_max) => {
                    p = add(p, d, t_max);
                    // Reflected back (the weight unchanged) or out of the water for good.
                    world.interface(&mut p, &mut d, &mut in_water, &mut beta, rng);
                    if !in_water || first_only {
                        return;
                    }
                }
                Flight::Through => return,
            }
        }
        if beta <= 0.0 {
            return;
        }
        if bounce >= 3 {
            let q = (beta / flux).min(0.95);
            if uniform(rng) >= q {
                return;
            }
            beta /= q;
        }
    }
}

/// The in-scattering toward the camera along the photon's free flight from
/// `p` along `d` over `t_max` (to the surface, the floor or infinity):
/// ∫ T(p → x) σ_s(x) p(d · ω_c) · (the connection of x) ds, integrated along
/// the flight pixel by pixel. The flight is clipped to the camera's frustum and
/// cut into steps that each project onto about a quarter of a pixel (and are
/// no longer than a tenth of the distance to the camera, nor than 1 m); one
/// jittered point per step carries the integrand times the step into the pixel
/// it projects to. Each step's expectation is exactly its share of the
/// integral, pixel by pixel, so the estimate stays unbiased, while a photon now
/// lights every pixel its flight crosses instead of one (a photon beam,
/// Jarosz et al. 2011, whose kernel is the pixel itself: no blur). One point
/// per flight (equiangular sampling, Kulla & Fajardo 2012) left the shafts of a
/// god-ray view at a per-pixel noise of 160% at 2·10⁶ photons. Steps stop where
/// the beam's transmittance falls below 10⁻¹⁰.
#[allow(clippy::too_many_arguments)]
fn connect_flight(world: &World, camera: &Pinhole, band: usize, p: [f64; 3], d: [f64; 3], t_max: f64, beta: f64, rng: &mut Rng, splat: &mut dyn FnMut(usize, f64)) {
    let Some((s0, s1)) = camera.clip(p, d, t_max.min(1e5)) else { return };
    let medium = &world.media[band];
    let pixel = 2.0 * camera.tan_half / camera.height as f64;
    let mut s = s0;
    while s < s1 {
        let x = add(p, d, s);
        let v: [f64; 3] = std::array::from_fn(|k| camera.position[k] - x[k]);
        let r = dot(v, v).sqrt().max(1e-9);
        let along = dot(v, d) / r;
        let rate = (1.0 - along * along).max(0.0).sqrt() / r;
        let step = (0.25 * pixel / rate.max(1e-12)).min(0.1 * r + 0.02).clamp(1e-3, 1.0).min(s1 - s);
        let u = s + uniform(rng) * step;
        let t_beam = medium.transmittance(p, d, u, rng);
        if t_beam < 1e-10 {
            return;
        }
        let y = add(p, d, u);
        let c = medium.at(-y[1]);
        let phase = medium.phase(-y[1]);
        connect(world, camera, band, y, |l| phase.eval(dot(d, l)), beta * t_beam * c.sigma_s_per_m * step, rng, splat);
        s += step;
    }
}

/// Connects the vertex `p` (direction factor `f(ω_c)` toward the camera) to the pinhole.
#[allow(clippy::too_many_arguments)]
fn connect(world: &World, camera: &Pinhole, band: usize, p: [f64; 3], f: impl Fn([f64; 3]) -> f64, beta: f64, rng: &mut Rng, splat: &mut dyn FnMut(usize, f64)) {
    let v: [f64; 3] = std::array::from_fn(|k| camera.position[k] - p[k]);
    let r = dot(v, v).sqrt();
    if r < 1e-6 {
        return;
    }
    let l = v.map(|c| c / r);
    let Some((px, importance, r_water)) = camera.project(l.map(|c| -c), r) else { return };
    let k = f(l);
    if k <= 0.0 {
        return;
    }
    if world.blocked(add(p, l, 2e-3), l, r - 2e-3) || world.surface.intersect(p, l, r).is_some() {
        return;
    }
    let t = world.media[band].transmittance(p, l, r_water, rng);
    let v = beta * k * t * importance / (r * r);
    splat(px, v);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The start points' density is the mixture's: E[1/p(x)] over its samples is the largest square's area.
    #[test]
    fn the_start_density_matches_its_sampling() {
        let square = |x: f64, z: f64, h: f64| Square { centre_xz_m: [x, z], half_size_m: h };
        let setup = LightSetup { photons: 0, seed: 0, squares: vec![square(1.0, 0.5, 0.8), square(3.0, -2.0, 1.5), square(3.0, -2.0, 6.0), square(3.0, -2.0, 20.0)] };
        let mut rng = Rng::new(4);
        let n = 400_000;
        let mean = (0..n).map(|_| {
            let [x, z] = setup.sample(&mut rng);
            1.0 / setup.density(x, z)
        }).sum::<f64>() / n as f64;
        let area = 4.0 * 20.0 * 20.0;
        assert!((mean / area - 1.0).abs() < 0.01, "{mean} vs {area}");
    }
}
