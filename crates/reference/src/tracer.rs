//! The path tracer: the world (surface, water per band, floor, sky, sun), one
//! path per sample and band, the image.

use rayon::prelude::*;
use undersea_ocean::rng::Rng;
use undersea_optics::colour::SpectralBands;
use undersea_optics::fresnel;
use undersea_optics::phase::ParticlePhase;
use undersea_scene::Scene;
use undersea_world::camera_basis;

use crate::medium::{uniform, Flight, ForwardCut, Medium};
use crate::surface::Surface;
use undersea_world::objects::brdf::{f0, Brdf};
use undersea_world::Floor;

#[derive(Debug)]
pub enum ReferenceError {
    /// A setting the reference cannot render (names the field).
    Unsupported { field: String, message: String },
}

impl std::error::Error for ReferenceError {}

impl std::fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unsupported { field, message } => write!(f, "{field}: {message}"),
        }
    }
}

/// Distance of the lens (near plane) from the pinhole [m], as the real-time renderer.
pub use undersea_world::NEAR_M;
/// Petzold's forward peak below this angle is treated as unscattered light
/// ([`ForwardCut`]; Henyey–Greenstein is sampled whole). Measured
/// (docs/reference.md, `examples/forward_peak.rs`): images change by < 0.5%
/// between cuts of 3°, 1° and 0.3° in turbid and clear water, and the whole
/// function agrees within its error, which is large — Petzold's ∝ θ^−1.34 peak
/// makes ∫ p² dω diverge, so the uncut estimator has a heavy tail; the cut
/// keeps the noise 2–4× lower. [`Reference::world_with_cut`] sets another cut.
pub const FORWARD_CUT_DEG: f64 = 3.0;
/// Paths longer than this many interactions stop (Russian roulette ends almost all far earlier).
pub const MAX_BOUNCES: u32 = 512;
/// Probability of an aureole connection at an underwater vertex ([`World::aureole_share`]).
pub const AUREOLE_SHARE: f64 = 0.5;

fn add(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [a[0] + b[0] * t, a[1] + b[1] * t, a[2] + b[2] * t]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The next direction at a solid vertex seen along −v (normal n) and its
/// weight: the floor's cosine-weighted bounce as it always was (two uniforms,
/// weight ρ), an object's drawn from its BRDF, weight `integrand(l)` / pdf
/// (`integrand` the BRDF × cosine, or the light tracer's adjoint form).
pub(crate) fn solid_bounce(brdf: &Brdf, n: [f64; 3], v: [f64; 3], rng: &mut Rng, integrand: impl Fn([f64; 3]) -> f64) -> Option<(undersea_world::objects::brdf::Sampled, f64)> {
    if !brdf.specular {
        let u = uniform(rng);
        let l = around(n, u.sqrt(), std::f64::consts::TAU * uniform(rng));
        return Some((undersea_world::objects::brdf::Sampled { l, pdf: u.sqrt() / std::f64::consts::PI }, brdf.rho));
    }
    let s = brdf.sample(n, v, [uniform(rng), uniform(rng), uniform(rng)])?;
    let w = integrand(s.l) / s.pdf;
    Some((s, w))
}

/// A unit vector with cosine `cos_t` to `axis` at azimuth `phi`.
pub(crate) fn around(axis: [f64; 3], cos_t: f64, phi: f64) -> [f64; 3] {
    let s = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let helper = if axis[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = normalize([axis[1] * helper[2] - axis[2] * helper[1], axis[2] * helper[0] - axis[0] * helper[2], axis[0] * helper[1] - axis[1] * helper[0]]);
    let v = [axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2], axis[0] * u[1] - axis[1] * u[0]];
    std::array::from_fn(|k| s * phi.cos() * u[k] + s * phi.sin() * v[k] + cos_t * axis[k])
}

/// Everything a path meets, for all bands.
pub struct World<'a> {
    pub surface: Surface,
    pub ior: f64,
    /// The floor (flat or the SDF reef, the shader's function on the CPU).
    pub floor: Floor,
    /// The mesh objects (the world's, shared with the real-time renderer) and their band albedos [material * band_count + band].
    pub objects: std::sync::Arc<undersea_world::Objects>,
    pub object_albedo: Vec<f64>,
    /// The textures' uplift (the world's; `Some` when a material has a texture).
    pub object_cube: Option<std::sync::Arc<undersea_world::objects::uplift::BandCube>>,
    /// Per band.
    pub albedo: Vec<f64>,
    pub media: Vec<Medium<'a>>,
    /// Sky band radiance in a world direction (upper hemisphere), per band.
    pub sky: Box<dyn Fn(usize, [f64; 3]) -> f64 + Sync + 'a>,
    /// Unit vector toward the sun, cos of its angular radius, its radiance per band.
    pub sun_dir: [f64; 3],
    pub sun_cos_radius: f64,
    pub sun_radiance: Vec<f64>,
    /// Next-event estimation of the refracted sun disk, possible under a flat
    /// surface only (each direction in the disk then refracts to one direction in
    /// water); combined with the paths that reach the disk by multiple importance
    /// sampling (balance heuristic).
    pub sun_nee: bool,
    /// Most scattering or floor events per path ([`MAX_BOUNCES`]; 1 = single scattering).
    pub max_events: u32,
    /// With the sun NEE on: the probability α with which a scattering or floor
    /// vertex also makes an aureole connection ([`World::aureole_connection`]): a
    /// direction drawn from the particle phase function about the refracted sun,
    /// a flight along it and the sun NEE where it ends, combined with the path's
    /// own next-vertex NEE by the balance heuristic. The next vertex's NEE
    /// evaluates the whole forward peak toward the sun (Petzold: ∝ θ^−1.34, so
    /// ∫ p² dω diverges), which the vertex's own sampling rarely reaches; the
    /// path itself keeps its own sampling (its weight stays the albedo). 0: off
    /// ([`AUREOLE_SHARE`]).
    pub aureole_share: f64,
    /// Artificial point and spot lights (world space), each met by next-event
    /// estimation only (a point light is a delta: no path reaches it by chance).
    pub lights: Vec<RefLight>,
    /// Which sunlit paths the light tracer makes ([`crate::light_tracer`]);
    /// this tracer then leaves exactly those out.
    pub light_traced_sun: LightTracedSun,
}

/// The share of the sun's light made by the light tracer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightTracedSun {
    /// None: the sun by next-event estimation through the flat mean surface.
    Off,
    /// The direct beam at the first vertex from the camera (a scattering or
    /// floor vertex lit straight through the surface: the caustics and the
    /// shafts). This tracer drops the sun's NEE at that vertex and the sun
    /// reached straight from it; from the second vertex on it keeps the
    /// flat-surface NEE (multiply scattered sunlight, in which the waves'
    /// focusing has averaged out).
    FirstEvent,
    /// Every path whose first vertex from the camera is a scattering or floor
    /// vertex (unbiased under any surface; this tracer's sun NEE is off and it
    /// drops the sun on those paths). The light tracer's estimate of the
    /// multiply scattered part is heavy-tailed near the camera (docs/reference.md).
    AllEvents,
}

/// An artificial light in the reference (from `undersea_world::Lights::placed`).
pub struct RefLight {
    pub position_m: [f64; 3],
    pub axis: [f64; 3],
    pub cos_inner: f64,
    pub cos_outer: f64,
    /// Axial radiant intensity per band [W/(sr·nm)].
    pub intensity: Vec<f64>,
}

/// Solid angle of a cone of half-angle acos(`cos_radius`) [sr].
fn cone_solid_angle(cos_radius: f64) -> f64 {
    std::f64::consts::TAU * (1.0 - cos_radius)
}

impl World<'_> {
    fn sun_in(&self, d: [f64; 3], band: usize) -> f64 {
        if dot(d, self.sun_dir) >= self.sun_cos_radius {
            self.sun_radiance[band]
        } else {
            0.0
        }
    }

    /// Density [1/sr, water solid angle] with which the sun NEE picks the water
    /// direction whose vertical cosine is `cos_w`, refracted from the air
    /// direction with vertical cosine `cos_a`: uniform over the disk in air, times
    /// dω_a/dω_w = n² cos_w / cos_a (Snell's law in solid angle).
    fn sun_nee_pdf(&self, cos_w: f64, cos_a: f64) -> f64 {
        self.ior * self.ior * cos_w / (cone_solid_angle(self.sun_cos_radius) * cos_a)
    }

    /// The refracted sun's contribution at an underwater point `p` for a
    /// direction-dependent factor `f(l)` (phase function or ρ/π cos) whose
    /// sampling density is `pdf(l)`, MIS-weighted against that sampling. A
    /// direction in the disk is picked uniformly in air and refracted:
    /// ∫ f L_w dω_w = ∫ f T L_a (cos_a / cos_w) dω_a (L_w = n² T L_a).
    fn sun_nee(&self, band: usize, p: [f64; 3], f: impl Fn([f64; 3]) -> f64, pdf: impl Fn([f64; 3]) -> f64, rng: &mut Rng) -> f64 {
        if !self.sun_nee {
            return 0.0;
        }
        let a = around(self.sun_dir, 1.0 - uniform(rng) * (1.0 - self.sun_cos_radius), std::f64::consts::TAU * uniform(rng));
        let cos_a = a[1];
        if cos_a <= 0.0 {
            return 0.0;
        }
        // Toward the light in water: refracted, same azimuth (unit vector).
        let sin_w = (1.0 - cos_a * cos_a).max(0.0).sqrt() / self.ior;
        let cos_w = (1.0 - sin_w * sin_w).sqrt();
        let h = (a[0] * a[0] + a[2] * a[2]).sqrt();
        let l = if h > 1e-12 { [a[0] / h * sin_w, cos_w, a[2] / h * sin_w] } else { [0.0, 1.0, 0.0] };
        let k = f(l);
        if k <= 0.0 {
            return 0.0;
        }
        // Straight up to the flat surface; the reef may shadow it.
        let t = (-p[1]).max(0.0) / l[1];
        if (self.floor.sdf && self.floor.intersect(add(p, l, 2e-3), l, t).is_some()) || self.objects.intersect(add(p, l, 2e-3), l, t).is_some() {
            return 0.0;
        }
        let p_nee = self.sun_nee_pdf(cos_w, cos_a);
        let weight = p_nee / (p_nee + pdf(l));
        let t_fresnel = 1.0 - fresnel::reflectance(cos_a, 1.0, self.ior);
        // L_w / p_nee with L_w = n² T L_a.
        weight * k * self.ior * self.ior * t_fresnel * self.sun_radiance[band] / p_nee * self.media[band].transmittance(p, l, t, rng)
    }

    /// The refracted sun's centre direction in water (toward the sun), the axis of
    /// the aureole sampling, when the sun NEE is on.
    fn aureole_axis(&self) -> Option<[f64; 3]> {
        let a = self.sun_dir;
        if !self.sun_nee || self.aureole_share <= 0.0 || a[1] <= 0.0 {
            return None;
        }
        let sin_w = (1.0 - a[1] * a[1]).max(0.0).sqrt() / self.ior;
        let h = (a[0] * a[0] + a[2] * a[2]).sqrt();
        Some(if h > 1e-12 { [a[0] / h * sin_w, (1.0 - sin_w * sin_w).sqrt(), a[2] / h * sin_w] } else { [0.0, 1.0, 0.0] })
    }

    /// The lights' contribution at an underwater point `p` for a direction
    /// factor `f(l)` (phase function or ρ/π cos): Σ f(l) I S / r² · T · V,
    /// with T the medium's transmittance (exact, [`Medium::transmittance`]) and V the floor's shadow.
    fn lights_nee(&self, band: usize, p: [f64; 3], f: impl Fn([f64; 3]) -> f64, rng: &mut Rng) -> f64 {
        let mut sum = 0.0;
        for light in &self.lights {
            let v: [f64; 3] = std::array::from_fn(|k| light.position_m[k] - p[k]);
            let r = dot(v, v).sqrt();
            if r < 1e-6 || !self.surface.below(light.position_m) {
                continue;
            }
            let l = v.map(|c| c / r);
            let s = undersea_optics::lights::spot_profile(-dot(l, light.axis), light.cos_inner, light.cos_outer);
            let k = f(l);
            if s <= 0.0 || k <= 0.0 {
                continue;
            }
            if self.blocked(add(p, l, 2e-3), l, r - 2e-3) {
                continue;
            }
            sum += k * light.intensity[band] * s / (r * r) * self.media[band].transmittance(p, l, r, rng);
        }
        sum
    }

    /// The first solid along p + t d before t_max: its distance and, for an object, the hit (None: the floor).
    pub(crate) fn solid(&self, p: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, Option<undersea_world::objects::ObjectHit>)> {
        let floor = self.floor.intersect(p, d, t_max);
        match self.objects.intersect(p, d, floor.unwrap_or(t_max)) {
            Some(h) => Some((h.t, Some(h))),
            None => floor.map(|t| (t, None)),
        }
    }

    /// Whether the floor or an object lies on p + t d, 0 < t < t_max.
    pub(crate) fn blocked(&self, p: [f64; 3], d: [f64; 3], t_max: f64) -> bool {
        self.objects.intersect(p, d, t_max).is_some() || self.floor.intersect(p, d, t_max).is_some()
    }

    /// The solid at `p` reached along `d`: its shading normal (facing −d) and
    /// its reflection in the band: the floor's Lambertian albedo, or the
    /// object's material (base colour, metallic, roughness and normal texture).
    pub(crate) fn solid_at(&self, band: usize, p: [f64; 3], d: [f64; 3], hit: Option<undersea_world::objects::ObjectHit>) -> ([f64; 3], Brdf) {
        match hit {
            Some(h) => {
                let albedo = match (self.objects.texture_rgb(&h), &self.object_cube) {
                    (Some(rgb), Some(cube)) => cube.at(rgb, band),
                    _ => self.object_albedo[self.objects.material[h.triangle as usize] as usize * self.media.len() + band],
                };
                let s = self.objects.surface(&h, d);
                (s.normal, Brdf::gltf(albedo, s.metallic, s.roughness, f0(s.ior, self.ior)).with_geometric(s.geometric))
            }
            None => {
                let (n, rho) = self.floor_at(band, p);
                (n, Brdf::lambert(rho))
            }
        }
    }

    /// The floor at `p`: its normal and band albedo (rocks `ROCK_ALBEDO_FACTOR`× the albedo, as in the renderer).
    pub(crate) fn floor_at(&self, band: usize, p: [f64; 3]) -> ([f64; 3], f64) {
        let n = if self.floor.sdf { self.floor.normal(p) } else { [0.0, 1.0, 0.0] };
        let rock = self.floor.surface(p[0], p[2]).1;
        (n, self.albedo[band] * (1.0 + (undersea_world::ROCK_ALBEDO_FACTOR - 1.0) * rock))
    }

    /// The aureole connection from an underwater vertex `p` whose integrand is
    /// `f(s)` (phase function, or BRDF × cosine) and whose own direction
    /// sampling has density `own(s)`: a direction s
    /// drawn from the particle phase function about the refracted sun's centre
    /// `axis` (density q(s)), a free flight along it, and the sun NEE at the
    /// vertex it reaches (a scattering or the floor), weighted by the balance
    /// heuristic against the path's own next vertex: own(s) / (own(s) + α q(s))
    /// (its NEE carries the complement, [`Self::aureole_weight`]). Without it
    /// the next vertex's sun NEE, which evaluates the whole forward peak toward
    /// the sun (Petzold ∝ θ^−1.34), sees the directions near the sun only when
    /// the vertex's own sampling happens to pick them.
    fn aureole_connection(&self, band: usize, p: [f64; 3], f: impl Fn([f64; 3]) -> f64, own: impl Fn([f64; 3]) -> f64, axis: [f64; 3], rng: &mut Rng) -> f64 {
        let medium = &self.media[band];
        let lobe = medium.particle_phase();
        let s = around(axis, lobe.sample(1.0, uniform(rng)), std::f64::consts::TAU * uniform(rng));
        let own_s = own(s);
        let f_s = f(s);
        if own_s <= 0.0 || f_s <= 0.0 {
            return 0.0;
        }
        // f / (own + α q) = (f / own) × the balance weight own / (own + α q).
        let weight = f_s / own_s * own_s / (own_s + self.aureole_share * lobe.eval(dot(axis, s)));
        let t_surf = self.surface.intersect(p, s, 1e5).unwrap_or(f64::INFINITY);
        let solid = self.solid(p, s, 1e5);
        let t_floor = solid.map_or(f64::INFINITY, |h| h.0);
        let t_max = t_surf.min(t_floor).min(1e5);
        match medium.fly(p, s, t_max, rng) {
            Flight::Collision(t) => {
                let c = add(p, s, t);
                let k = medium.at(-c[1]);
                let phase = medium.phase(-c[1]);
                let eval = |l: [f64; 3]| phase.eval(dot(s, l));
                weight * k.sigma_s_per_m / k.sigma_t_per_m * self.sun_nee(band, c, eval, eval, rng)
            }
            Flight::Through if t_max == t_floor => {
                let c = add(p, s, t_floor);
                let (n, brdf) = self.solid_at(band, c, s, solid.and_then(|h| h.1));
                let v = s.map(|x| -x);
                weight * self.sun_nee(band, c, |l| brdf.eval(n, v, l) * dot(n, l).max(0.0), |l| brdf.pdf(n, v, l), rng)
            }
            Flight::Through => 0.0,
        }
    }

    /// The share of the sun NEE at the vertex after one whose own sampling drew
    /// `s` with density `own`, the aureole connections being made about `axis`.
    fn aureole_weight(&self, medium: &Medium, own: f64, s: [f64; 3], axis: [f64; 3]) -> f64 {
        own / (own + self.aureole_share * medium.particle_phase().eval(dot(axis, s)))
    }

    /// Radiance [band units] arriving at `o` from direction −`d` (`d` the ray direction).
    pub fn radiance(&self, band: usize, o: [f64; 3], d: [f64; 3], rng: &mut Rng) -> f64 {
        let (mut p, mut d) = (o, d);
        let mut beta = 1.0;
        let mut l = 0.0;
        let mut in_water = self.surface.below(p);
        let mut specular_only = true;
        // Density [1/sr] of the last sampled (non-specular) direction, and the
        // vertical cosine of the path in water where it last left the water.
        let (mut last_pdf, mut exit_cos_w) = (0.0, 1.0);
        let mut events = 0;
        let medium = &self.media[band];
        let axis = self.aureole_axis();
        // The MIS share of the next vertex's sun NEE left by the last vertex's
        // aureole connections (1 after the camera or the surface).
        let mut nee_share = 1.0;
        // Whether the path's first vertex from the camera scattered (medium or floor): None before it.
        let mut first_diffuse: Option<bool> = None;
        // Whether the path runs straight from its first, diffuse vertex (the direct beam there, when the light tracer makes it).
        let mut straight_from_first = false;
        for bounce in 0..MAX_BOUNCES {
            let t_surf = self.surface.intersect(p, d, 1e5);
            if !in_water {
                match t_surf {
                    Some(t) => {
                        first_diffuse.get_or_insert(false);
                        straight_from_first = false;
                        p = add(p, d, t);
                        self.interface(&mut p, &mut d, &mut in_water, &mut beta, rng);
                    }
                    None => {
                        if d[1] > 0.0 {
                            let mut sun = self.sun_in(d, band);
                            let light_traced = match self.light_traced_sun {
                                LightTracedSun::Off => false,
                                LightTracedSun::FirstEvent => straight_from_first,
                                LightTracedSun::AllEvents => first_diffuse == Some(true),
                            };
                            if light_traced {
                                sun = 0.0;
                            }
                            if sun > 0.0 && !specular_only && self.sun_nee {
                                // MIS: the NEE would have picked this direction with p_nee.
                                let p_nee = self.sun_nee_pdf(exit_cos_w, d[1]);
                                sun *= last_pdf / (last_pdf + p_nee);
                            }
                            l += beta * ((self.sky)(band, d) + sun);
                        }
                        break;
                    }
                }
            } else {
                let solid = self.solid(p, d, 1e5);
                let t_floor = solid.map_or(f64::INFINITY, |h| h.0);
                let t_max = t_surf.unwrap_or(f64::INFINITY).min(t_floor).min(1e5);
                match medium.fly(p, d, t_max, rng) {
                    Flight::Collision(t) => {
                        if events >= self.max_events {
                            // Past the last allowed event the path only looks for the sky unscattered.
                            break;
                        }
                        let first = first_diffuse.is_none();
                        first_diffuse.get_or_insert(true);
                        straight_from_first = first && self.light_traced_sun == LightTracedSun::FirstEvent;
                        p = add(p, d, t);
                        let c = medium.at(-p[1]);
                        beta *= c.sigma_s_per_m / c.sigma_t_per_m;
                        let phase = medium.phase(-p[1]);
                        let dd = d;
                        let eval = |s: [f64; 3]| phase.eval(dot(dd, s));
                        let sun = if straight_from_first { 0.0 } else { nee_share * self.sun_nee(band, p, eval, eval, rng) };
                        l += beta * (sun + self.lights_nee(band, p, eval, rng));
                        events += 1;
                        // With probability α (the balance heuristic counts α samples of it; the
                        // next vertex's NEE keeps the complement whether or not one was drawn).
                        // After the last allowed event there is no next vertex: the path goes on
                        // only to meet the sky (and the sun's disk, MIS) without scattering again.
                        if let Some(a) = axis.filter(|_| events < self.max_events && uniform(rng) < self.aureole_share) {
                            l += beta * self.aureole_connection(band, p, eval, eval, a, rng);
                        }
                        let cos_t = phase.sample(uniform(rng), uniform(rng));
                        d = around(dd, cos_t, std::f64::consts::TAU * uniform(rng));
                        last_pdf = phase.eval(cos_t);
                        nee_share = axis.map_or(1.0, |a| self.aureole_weight(medium, last_pdf, d, a));
                        specular_only = false;
                    }
                    Flight::Through if t_max == t_floor => {
                        if events >= self.max_events {
                            break;
                        }
                        let first = first_diffuse.is_none();
                        first_diffuse.get_or_insert(true);
                        straight_from_first = first && self.light_traced_sun == LightTracedSun::FirstEvent;
                        p = add(p, d, t_floor);
                        let (n, brdf) = self.solid_at(band, p, d, solid.and_then(|h| h.1));
                        let v = d.map(|x| -x);
                        let f = |s: [f64; 3]| brdf.eval(n, v, s) * dot(n, s).max(0.0);
                        let own = |s: [f64; 3]| brdf.pdf(n, v, s);
                        let sun = if straight_from_first { 0.0 } else { nee_share * self.sun_nee(band, p, f, own, rng) };
                        l += beta * (sun + self.lights_nee(band, p, f, rng));
                        events += 1;
                        // With probability α (the balance heuristic counts α samples of it; the
                        // next vertex's NEE keeps the complement whether or not one was drawn).
                        // After the last allowed event there is no next vertex: the path goes on
                        // only to meet the sky (and the sun's disk, MIS) without scattering again.
                        if let Some(a) = axis.filter(|_| events < self.max_events && uniform(rng) < self.aureole_share) {
                            l += beta * self.aureole_connection(band, p, f, own, a, rng);
                        }
                        let Some((next, weight)) = solid_bounce(&brdf, n, v, rng, f) else { break };
                        beta *= weight;
                        d = next.l;
                        last_pdf = next.pdf;
                        nee_share = axis.map_or(1.0, |a| self.aureole_weight(medium, last_pdf, d, a));
                        // Off the face along its own normal (a normal texture's may lean below it).
                        p = add(p, brdf.geometric.unwrap_or(n), 2e-3);
                        specular_only = false;
                    }
                    Flight::Through if t_surf.is_some_and(|t| t == t_max) => {
                        first_diffuse.get_or_insert(false);
                        p = add(p, d, t_max);
                        exit_cos_w = d[1].abs();
                        // The aureole connection covers only vertices reached straight along its direction.
                        nee_share = 1.0;
                        self.interface(&mut p, &mut d, &mut in_water, &mut beta, rng);
                        // Reflected back down: no longer the direct beam's path.
                        straight_from_first &= !in_water;
                    }
                    Flight::Through => break,
                }
            }
            if beta <= 0.0 {
                break;
            }
            if bounce >= 3 {
                let q = beta.min(0.95);
                if uniform(rng) >= q {
                    break;
                }
                beta /= q;
            }
        }
        l
    }

    /// At a surface point: reflect with probability R (exact Fresnel, 1 under
    /// total internal reflection), else refract; radiance scales by (n₁/n₂)²
    /// for the camera-side index n₁.
    pub(crate) fn interface(&self, p: &mut [f64; 3], d: &mut [f64; 3], in_water: &mut bool, beta: &mut f64, rng: &mut Rng) {
        let n_up = self.surface.normal(p[0], p[2]);
        let (n1, n2) = if *in_water { (self.ior, 1.0) } else { (1.0, self.ior) };
        // Normal on the incident side.
        let mut n = if *in_water { [-n_up[0], -n_up[1], -n_up[2]] } else { n_up };
        let mut cos_i = -dot(*d, n);
        if cos_i < 0.0 {
            n = [-n[0], -n[1], -n[2]];
            cos_i = -cos_i;
        }
        let r = fresnel::reflectance(cos_i, n1, n2);
        if uniform(rng) < r {
            *d = normalize(add(*d, n, 2.0 * cos_i));
            *p = add(*p, n, 1e-6);
        } else {
            let eta = n1 / n2;
            let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
            let cos_t = k.max(0.0).sqrt();
            *d = normalize(std::array::from_fn(|c| eta * d[c] + (eta * cos_i - cos_t) * n[c]));
            *p = add(*p, n, -1e-6);
            *in_water = !*in_water;
            *beta *= (n1 / n2).powi(2);
        }
    }
}

/// Camera ray of pixel (x, y) at sub-pixel offset (jx, jy) ∈ [0, 1)²: origin on
/// the lens, direction; through the housing's port when there is one
/// (`undersea_world::housing`; `n_out` the outside medium's index). None where
/// the port's glass reflects the ray totally.
pub fn camera_ray_through(scene: &Scene, x: u32, y: u32, jx: f64, jy: f64, n_out: f64) -> Option<([f64; 3], [f64; 3])> {
    if scene.camera.housing.port == undersea_scene::devices::PortKind::None {
        return Some(camera_ray(scene, x, y, jx, jy));
    }
    undersea_world::housing::camera_ray_at(scene, x as f64 + jx, y as f64 + jy, n_out).map(|r| (r.origin_m, r.dir))
}

/// Camera ray of pixel (x, y) at sub-pixel offset (jx, jy) ∈ [0, 1)² of the bare pinhole: origin on the lens, direction.
pub fn camera_ray(scene: &Scene, x: u32, y: u32, jx: f64, jy: f64) -> ([f64; 3], [f64; 3]) {
    let c = &scene.camera;
    let [fwd, _, _] = camera_basis(c.yaw_deg, c.pitch_deg);
    let d = undersea_world::housing::pinhole_dir_at(scene, x as f64 + jx, y as f64 + jy);
    (add(c.position_m, d, NEAR_M / dot(d, fwd)), d)
}

/// The reference image: XYZ per pixel (row-major) and the sample count.
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    pub xyz: Vec<[f32; 3]>,
    pub spp: u32,
    /// How the sun's light was estimated.
    pub sun: SunMethod,
}

/// How the reference estimates the sun's light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SunMethod {
    /// No sun (below the horizon or dark).
    None,
    /// Next-event estimation of the refracted disk (a flat sea).
    FlatNee,
    /// Light tracing through the waves with this many photons ([`crate::light_tracer`]), of the direct beam or of every order.
    LightTraced { photons: u64, orders: LightTracedSun },
    /// Only the camera paths that reach the disk by chance (why light tracing is impossible).
    PathsOnly { why: &'static str },
}

impl std::fmt::Display for SunMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::None => write!(f, "no sun"),
            Self::FlatNee => write!(f, "sun by next-event estimation (flat sea)"),
            Self::LightTraced { photons, orders: LightTracedSun::AllEvents } => write!(f, "sun under the waves light-traced with {photons} photons, every order (unbiased; the multiply scattered part is noisy near the camera)"),
            Self::LightTraced { photons, .. } => write!(f, "sun under the waves: its direct beam light-traced with {photons} photons (caustics, shafts), multiply scattered sunlight by next-event estimation through the mean surface"),
            Self::PathsOnly { why } => write!(f, "sun under the waves reached by the camera paths alone (very noisy: {why})"),
        }
    }
}

/// Photons per camera sample (per pixel and spp) when [`Options::photons`] is not given.
pub const DEFAULT_PHOTONS_PER_SAMPLE: u64 = 4;

/// Everything [`Reference::render_options`] takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub spp: u32,
    pub seed: u64,
    /// Most scattering or floor events per path ([`MAX_BOUNCES`]).
    pub max_events: u32,
    /// Light-tracer photons (None: [`DEFAULT_PHOTONS_PER_SAMPLE`] × spp × pixels).
    pub photons: Option<u64>,
    /// Light-trace the sun under a flat sea too (the tests' check of the light tracer against the exact NEE).
    pub light_trace_flat: bool,
    /// Light-trace every order of the sun's light, not only its direct beam ([`LightTracedSun::AllEvents`]).
    pub light_trace_all: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self { spp: 64, seed: 1, max_events: MAX_BOUNCES, photons: None, light_trace_flat: false, light_trace_all: false }
    }
}

impl Options {
    /// The light tracer's photons for `scene`: `photons`, or
    /// [`DEFAULT_PHOTONS_PER_SAMPLE`] × spp × pixels.
    pub fn photons_for(&self, scene: &Scene) -> u64 {
        self.photons.unwrap_or((DEFAULT_PHOTONS_PER_SAMPLE * self.spp as u64).saturating_mul(scene.render.width as u64 * scene.render.height as u64))
    }
}

/// Half-size of the largest square the light tracer starts photons in: 12
/// attenuation lengths of the clearest band's surface water (e^−12 ≈ 6·10⁻⁶ of
/// the light entering further away reaches the view), between 20 and 400 m.
pub fn light_reach_m(world: &World) -> f64 {
    let c_min = world.media.iter().map(|m| m.at(0.0).sigma_t_per_m).fold(f64::INFINITY, f64::min);
    (12.0 / c_min.max(1e-6)).clamp(20.0, 400.0)
}

/// Renders `scene` with `spp` samples per pixel (the bands stratified over
/// them) and `seed`; `progress(rows_done)` is called as rows finish.
pub struct Reference;

impl Reference {
    pub fn render(scene: &Scene, spp: u32, seed: u64, progress: &(dyn Fn(u32) + Sync)) -> Result<ReferenceImage, ReferenceError> {
        Self::render_with(scene, spp, seed, MAX_BOUNCES, progress)
    }

    /// [`Reference::render`] with at most `max_events` scattering or floor events per path (1 = single scattering).
    pub fn render_with(scene: &Scene, spp: u32, seed: u64, max_events: u32, progress: &(dyn Fn(u32) + Sync)) -> Result<ReferenceImage, ReferenceError> {
        Self::render_options(scene, &Options { spp, seed, max_events, ..Options::default() }, progress, &|_| {})
    }

    /// The reference image with every option; `rows(done)` as the path tracer's
    /// rows finish, `photons(done)` as the light tracer's photons do.
    pub fn render_options(scene: &Scene, opts: &Options, rows: &(dyn Fn(u32) + Sync), photons: &(dyn Fn(u64) + Sync)) -> Result<ReferenceImage, ReferenceError> {
        let scene_world = undersea_world::World::new(scene).map_err(|e| ReferenceError::Unsupported { field: e.field, message: e.message })?;
        let mut world = Self::world(scene, &scene_world)?;
        world.max_events = opts.max_events;
        let sun = Self::sun_method(scene, &world, opts);
        if let SunMethod::LightTraced { orders, .. } = sun {
            world.sun_nee = orders == LightTracedSun::FirstEvent;
            world.light_traced_sun = orders;
        }
        let mut img = render_world(&world, scene, &scene_world.bands, opts.spp, opts.seed, rows);
        if let SunMethod::LightTraced { photons: n, .. } = sun {
            let reach = light_reach_m(&world);
            let setup = crate::light_tracer::LightSetup::for_scene(scene, &world, reach, n, opts.seed ^ 0x5eed_1e55);
            let light = crate::light_tracer::trace(&world, scene, &scene_world.bands, &setup, photons);
            for (p, l) in img.xyz.iter_mut().zip(light) {
                for k in 0..3 {
                    p[k] += l[k] as f32;
                }
            }
        }
        img.sun = sun;
        Ok(img)
    }

    /// How the sun's light is estimated for `scene` with `opts`.
    fn sun_method(scene: &Scene, world: &World, opts: &Options) -> SunMethod {
        let photons = opts.photons_for(scene);
        if world.sun_radiance.iter().all(|l| *l <= 0.0) || world.sun_dir[1] <= 0.0 {
            return SunMethod::None;
        }
        let flat = matches!(world.surface, Surface::Flat);
        if flat && !opts.light_trace_flat {
            return SunMethod::FlatNee;
        }
        match crate::light_tracer::unsupported(scene, &world.surface) {
            Some(why) => SunMethod::PathsOnly { why },
            None => SunMethod::LightTraced { photons, orders: if opts.light_trace_all { LightTracedSun::AllEvents } else { LightTracedSun::FirstEvent } },
        }
    }

    /// The path tracer's world of `scene` from its CPU world (`scene_world = undersea_world::World::new(scene)`).
    pub fn world<'a>(scene: &'a Scene, scene_world: &'a undersea_world::World) -> Result<World<'a>, ReferenceError> {
        Self::world_with_cut(scene, scene_world, None)
    }

    /// [`Reference::world`] with the forward cut at `cut_deg` degrees for either
    /// particle function (`Some(0.0)`: none, the whole phase function, exact
    /// but heavy-tailed with Petzold; `None`: the default, [`FORWARD_CUT_DEG`]
    /// for Petzold and none for Henyey–Greenstein).
    pub fn world_with_cut<'a>(scene: &'a Scene, scene_world: &'a undersea_world::World, cut_deg: Option<f64>) -> Result<World<'a>, ReferenceError> {
        let particle: ParticlePhase = scene_world.particle;
        let sky = &scene_world.sky;
        let surface = if scene.water.surface.wind_mps > 0.0 {
            let ocean = scene.water.surface.ocean().map_err(|e| ReferenceError::Unsupported { field: format!("water.surface.{}", e.field()), message: e.to_string() })?;
            Surface::waves(ocean.update(scene.render.time_s))
        } else {
            Surface::Flat
        };
        let flat = matches!(surface, Surface::Flat);
        let world = World {
            surface,
            ior: scene.water.ior,
            floor: scene_world.floor.clone(),
            objects: scene_world.objects.clone(),
            object_albedo: scene_world.object_albedo.clone(),
            object_cube: scene_world.object_cube.clone(),
            albedo: scene_world.floor_albedo.clone(),
            media: (0..scene_world.bands.count()).map(|b| Medium::from_tables(&scene_world.tables, b, particle, match cut_deg {
                None => ForwardCut::new(particle, FORWARD_CUT_DEG.to_radians()),
                Some(deg) => ForwardCut::any(particle, deg.to_radians()),
            })).collect(),
            sky: Box::new(move |b, d| sky.band_radiance(d)[b]),
            sun_dir: scene_world.sun.dir,
            sun_cos_radius: scene_world.sun.cos_radius,
            sun_radiance: scene_world.sun.radiance.clone(),
            sun_nee: flat,
            max_events: MAX_BOUNCES,
            aureole_share: AUREOLE_SHARE,
            lights: scene_world.lights.placed(&scene.camera).into_iter().map(|l| RefLight {
                position_m: l.position_m,
                axis: l.axis,
                cos_inner: l.cos_inner,
                cos_outer: l.cos_outer,
                intensity: l.intensity_w_sr_nm,
            }).collect(),
            light_traced_sun: LightTracedSun::Off,
        };
        Ok(world)
    }
}

/// Renders `world` as seen by `scene.camera` (the image loop; also used by the tests).
pub fn render_world(world: &World, scene: &Scene, bands: &SpectralBands, spp: u32, seed: u64, progress: &(dyn Fn(u32) + Sync)) -> ReferenceImage {
    let (w, h) = (scene.render.width, scene.render.height);
    let nb = bands.count() as u32;
    let weights = bands.xyz_weights();
    let done = std::sync::atomic::AtomicU32::new(0);
    // The medium outside a housing's port: the water's when the pinhole is under the surface.
    let n_out = if world.surface.below(scene.camera.position_m) { world.ior } else { 1.0 };
    let rows: Vec<Vec<[f32; 3]>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let row = (0..w)
                .map(|x| {
                    let mut xyz = [0.0f64; 3];
                    let mut rng = Rng::new(seed ^ ((y as u64) << 32 | x as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
                    let offset = (rng.next_u64() % nb as u64) as u32;
                    for s in 0..spp {
                        // Band stratified over the samples (each band gets spp/nb of them).
                        let b = ((s + offset) % nb) as usize;
                        let (jx, jy) = (uniform(&mut rng), uniform(&mut rng));
                        let Some((o, d)) = camera_ray_through(scene, x, y, jx, jy, n_out) else { continue };
                        let l = world.radiance(b, o, d, &mut rng) * nb as f64 / spp as f64;
                        for k in 0..3 {
                            xyz[k] += l * weights[b][k];
                        }
                    }
                    [xyz[0] as f32, xyz[1] as f32, xyz[2] as f32]
                })
                .collect();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            row
        })
        .collect();
    ReferenceImage { width: w, height: h, xyz: rows.into_iter().flatten().collect(), spp, sun: if world.sun_nee { SunMethod::FlatNee } else { SunMethod::PathsOnly { why: "the surface is not flat" } } }
}
