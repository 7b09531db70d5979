//! The objects' surface reflection: glTF 2.0's metallic-roughness BRDF
//! (the specification's Appendix B), under water.
//!
//! f(v, l) = (1 − m) [(1 − F_d) ρ/π + F_d D V] + m F_m D V, with
//! - D the GGX (Trowbridge–Reitz) distribution of half vectors, α = r²
//!   (Walter, Marschner, Li & Torrance 2007, EGSR, eq. 33);
//! - V the height-correlated Smith visibility G₂ / (4 |n·l| |n·v|)
//!   (Heitz 2014, JCGT 3(2), eq. 99; the form the glTF specification gives);
//! - Schlick's Fresnel F = F₀ + (1 − F₀)(1 − |v·h|)⁵ (Schlick 1994), with F₀
//!   = ρ for the metal and, for the dielectric, the reflectance at normal
//!   incidence of glTF's default index 1.5 against the *water*:
//!   ((1.5 − n_w)/(1.5 + n_w))² = 0.0032 for n_w = 1.34 — a twelfth of the
//!   0.04 of the same surface in air. A plastic's gloss all but vanishes under
//!   water, a metal's stays.
//!
//! Both renderers evaluate this same f: the reference path tracer at every
//! vertex on an object (and samples it, [`Brdf::sample`]); the real-time
//! renderer for the sun and the lights, and through the directional albedos
//! of [`albedo_table`] for the diffuse light field (docs/rendering.md,
//! "Object materials").

use crate::geometry::{cross, dot, normalize, V3};
use std::f64::consts::PI;

/// glTF's default index of refraction of a dielectric material (its specification, and `KHR_materials_ior`'s default).
pub const DIELECTRIC_IOR: f64 = 1.5;

/// The smallest roughness both renderers use: a smoother surface is taken as
/// this rough (its lobe then stays wider than the refracted sun's disk, 0.4°,
/// which the real-time renderer treats as one direction), with a note.
pub const MIN_ROUGHNESS: f64 = 0.1;

/// The dielectric's Fresnel reflectance at normal incidence against water of
/// index `n_water`, for glTF's default index [`DIELECTRIC_IOR`].
pub fn dielectric_f0(n_water: f64) -> f64 {
    f0(DIELECTRIC_IOR, n_water)
}

/// The Fresnel reflectance at normal incidence of a dielectric of index `ior`
/// (`KHR_materials_ior`, in air's terms) against water of index `n_water`.
pub fn f0(ior: f64, n_water: f64) -> f64 {
    ((ior - n_water) / (ior + n_water)).powi(2)
}

/// One surface point's reflection in one band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brdf {
    /// The band's base colour (albedo of the diffuse part; F₀ of the metal).
    pub rho: f64,
    pub metallic: f64,
    /// GGX α = roughness² (roughness at least [`MIN_ROUGHNESS`]).
    pub alpha: f64,
    /// The dielectric's F₀ ([`dielectric_f0`]); 0 with metallic 0 makes a Lambertian surface.
    pub f0_dielectric: f64,
    /// Whether it has the specular lobe at all (the floor has not: it is Lambertian).
    pub specular: bool,
    /// The surface's own (geometric) normal on the viewer's side: a direction
    /// below its plane meets the surface's own body, so f is 0 there even
    /// where the shading normal (a normal texture's) leans toward it.
    pub geometric: Option<V3>,
}

/// A direction drawn from [`Brdf::sample`]: where it goes and its density [1/sr].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampled {
    pub l: V3,
    pub pdf: f64,
}

impl Brdf {
    /// A Lambertian surface of albedo ρ.
    pub fn lambert(rho: f64) -> Brdf {
        Brdf { rho, metallic: 0.0, alpha: 1.0, f0_dielectric: 0.0, specular: false, geometric: None }
    }

    /// glTF's material: base colour ρ (this band), metallic, roughness.
    pub fn gltf(rho: f64, metallic: f64, roughness: f64, f0_dielectric: f64) -> Brdf {
        let r = roughness.clamp(MIN_ROUGHNESS, 1.0);
        Brdf { rho, metallic: metallic.clamp(0.0, 1.0), alpha: r * r, f0_dielectric, specular: true, geometric: None }
    }

    /// The same, blocked below the plane of the geometric normal `g`.
    pub fn with_geometric(self, g: V3) -> Brdf {
        Brdf { geometric: Some(g), ..self }
    }

    /// f(v, l) [1/sr]: v toward the viewer, l toward the light, n the shading
    /// normal (all unit). A view just beyond the shading normal's horizon (an
    /// interpolated normal near a silhouette) is taken as grazing, n·v = 10⁻⁴,
    /// rather than black (WGSL `brdf_terms` likewise).
    pub fn eval(&self, n: V3, v: V3, l: V3) -> f64 {
        let nl = dot(n, l);
        if nl <= 0.0 || self.geometric.is_some_and(|g| dot(g, l) <= 0.0) {
            return 0.0;
        }
        if !self.specular {
            return self.rho / PI;
        }
        let nv = dot(n, v).max(1e-4);
        let h = normalize(std::array::from_fn(|k| v[k] + l[k]));
        let vh = dot(v, h).abs();
        let s = (1.0 - vh).powi(5);
        let fd = self.f0_dielectric + (1.0 - self.f0_dielectric) * s;
        let fm = self.rho + (1.0 - self.rho) * s;
        let dv = ggx_d(dot(n, h), self.alpha) * smith_v(nl, nv, self.alpha);
        (1.0 - self.metallic) * ((1.0 - fd) * self.rho / PI + fd * dv) + self.metallic * fm * dv
    }

    /// The probability of drawing the specular lobe in [`Brdf::sample`] (the rest cosine-weighted).
    fn specular_share(&self) -> f64 {
        if self.specular {
            0.15 + 0.7 * self.metallic
        } else {
            0.0
        }
    }

    /// The density [1/sr] with which [`Brdf::sample`] draws l.
    pub fn pdf(&self, n: V3, v: V3, l: V3) -> f64 {
        let nl = dot(n, l);
        if nl <= 0.0 {
            return 0.0;
        }
        let ps = self.specular_share();
        let mut p = (1.0 - ps) * nl / PI;
        if ps > 0.0 {
            let h = normalize(std::array::from_fn(|k| v[k] + l[k]));
            let vh = dot(v, h);
            if vh > 0.0 {
                p += ps * ggx_d(dot(n, h), self.alpha) * dot(n, h).max(0.0) / (4.0 * vh);
            }
        }
        p
    }

    /// Draws l by the mixture of the GGX half vectors (Walter et al. 2007,
    /// eqs. 35–36, reflected about h) and the cosine; `u` three uniforms.
    /// None where the drawn direction lies below the surface.
    pub fn sample(&self, n: V3, v: V3, u: [f64; 3]) -> Option<Sampled> {
        let ps = self.specular_share();
        let (t1, t2) = basis(n);
        let l = if u[0] < ps {
            let cos_h = ((1.0 - u[1]) / (1.0 + u[1] * (self.alpha * self.alpha - 1.0))).sqrt();
            let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
            let phi = 2.0 * PI * u[2];
            let h: V3 = std::array::from_fn(|k| t1[k] * sin_h * phi.cos() + t2[k] * sin_h * phi.sin() + n[k] * cos_h);
            let vh = dot(v, h);
            std::array::from_fn(|k| 2.0 * vh * h[k] - v[k])
        } else {
            let r = u[1].sqrt();
            let phi = 2.0 * PI * u[2];
            let z = (1.0 - u[1]).max(0.0).sqrt();
            std::array::from_fn(|k| t1[k] * r * phi.cos() + t2[k] * r * phi.sin() + n[k] * z)
        };
        let l = normalize(l);
        let pdf = self.pdf(n, v, l);
        (pdf > 0.0 && dot(n, l) > 0.0).then_some(Sampled { l, pdf })
    }
}

/// GGX's distribution of half vectors, D(n·h) [1/sr] (Walter et al. 2007, eq. 33).
pub fn ggx_d(nh: f64, alpha: f64) -> f64 {
    if nh <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let x = nh * nh * (a2 - 1.0) + 1.0;
    a2 / (PI * x * x)
}

/// Height-correlated Smith visibility V = G₂ / (4 n·l n·v) for GGX (Heitz 2014, eq. 99).
pub fn smith_v(nl: f64, nv: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let gv = nl * (nv * nv * (1.0 - a2) + a2).sqrt();
    let gl = nv * (nl * nl * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl)
}

/// Two unit tangents completing n to a right-handed frame.
fn basis(n: V3) -> (V3, V3) {
    let a = if n[0].abs() < 0.7 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let t1 = normalize(cross(a, n));
    (t1, cross(n, t1))
}

/// Sides of [`albedo_table`]: view cosines μ_k = (k + ½)/N … and roughnesses r_j = j/(N − 1).
pub const ALBEDO_TABLE_SIZE: usize = 32;

/// The specular lobe's directional albedo split as Karis (2013, "Real Shading
/// in Unreal Engine 4") does: ∫ F D V (n·l) dω = F₀ A + B with Schlick's F,
/// A = ∫ (1 − (1 − v·h)⁵) D V n·l dω and B = ∫ (1 − v·h)⁵ D V n·l dω, over
/// view cosines (rows, cell centres) × roughness (columns, 0 … 1, the
/// roughness clamped at [`MIN_ROUGHNESS`] as everywhere), interleaved (A, B).
/// Integrated by drawing half vectors from D (n·h) on a 64 × 64 stratified
/// grid. The real-time renderer weighs the light field's radiance in the
/// mirror direction by it, and the diffuse part by what is left.
pub fn albedo_table() -> &'static [[f32; 2]] {
    static TABLE: std::sync::OnceLock<Vec<[f32; 2]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(build_albedo_table)
}

fn build_albedo_table() -> Vec<[f32; 2]> {
    let n = ALBEDO_TABLE_SIZE;
    let mut out = Vec::with_capacity(n * n);
    for i in 0..n {
        let mu = (i as f64 + 0.5) / n as f64;
        for j in 0..n {
            let r = (j as f64 / (n - 1) as f64).max(MIN_ROUGHNESS);
            let ab = directional_albedo(mu, r * r);
            out.push([ab[0] as f32, ab[1] as f32]);
        }
    }
    out
}

/// (A, B) of [`albedo_table`] at one view cosine and α.
pub fn directional_albedo(mu: f64, alpha: f64) -> [f64; 2] {
    let v = [(1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu];
    let m = 64;
    let (mut a, mut b) = (0.0, 0.0);
    for p in 0..m {
        for q in 0..m {
            let (u1, u2) = ((p as f64 + 0.5) / m as f64, (q as f64 + 0.5) / m as f64);
            let cos_h = ((1.0 - u1) / (1.0 + u1 * (alpha * alpha - 1.0))).sqrt();
            let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
            let phi = 2.0 * PI * u2;
            let h = [sin_h * phi.cos(), sin_h * phi.sin(), cos_h];
            let vh = dot(v, h);
            if vh <= 0.0 {
                continue;
            }
            let l: V3 = std::array::from_fn(|k| 2.0 * vh * h[k] - v[k]);
            let nl = l[2];
            if nl <= 0.0 {
                continue;
            }
            // f cos / pdf with pdf = D cos_h / (4 v·h): the D cancels.
            let w = smith_v(nl, mu, alpha) * nl * 4.0 * vh / cos_h;
            let s = (1.0 - vh).powi(5);
            a += (1.0 - s) * w;
            b += s * w;
        }
    }
    let count = (m * m) as f64;
    [a / count, b / count]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hemisphere(n: usize, mut f: impl FnMut(V3, f64)) {
        // Midpoints in (cos θ, φ): dω = d(cos θ) dφ.
        for i in 0..n {
            let c = (i as f64 + 0.5) / n as f64;
            let s = (1.0 - c * c).sqrt();
            for j in 0..4 * n {
                let p = 2.0 * PI * (j as f64 + 0.5) / (4 * n) as f64;
                f([s * p.cos(), s * p.sin(), c], (1.0 / n as f64) * (2.0 * PI / (4 * n) as f64));
            }
        }
    }

    #[test]
    fn the_brdf_is_reciprocal_conserves_energy_and_its_sampling_density_integrates_to_one() {
        let n = [0.0, 0.0, 1.0];
        for &(rho, metallic, roughness) in &[(0.8, 0.0, 0.5), (0.9, 1.0, 0.3), (0.5, 0.5, 0.8), (1.0, 1.0, 0.1)] {
            let f = Brdf::gltf(rho, metallic, roughness, dielectric_f0(1.34));
            for &mu in &[0.2, 0.6, 0.95] {
                let v = [(1.0 - mu * mu as f64).sqrt(), 0.0, mu];
                let (mut albedo, mut density) = (0.0, 0.0);
                hemisphere(400, |l, dw| {
                    albedo += f.eval(n, v, l) * l[2] * dw;
                    density += f.pdf(n, v, l) * dw;
                    // Reciprocity.
                    let (a, b) = (f.eval(n, v, l), f.eval(n, l, v));
                    assert!((a - b).abs() <= 1e-9 * a.max(1.0), "{a} {b}");
                });
                assert!(albedo <= 1.0 + 1e-3, "{rho} {metallic} {roughness} mu {mu}: albedo {albedo}");
                // The density is normalised, less what its half-vector lobe sends below the
                // horizon (those draws are refused); the cosine part alone is whole.
                let ps = f.specular_share();
                assert!(density < 1.01 && density > (1.0 - ps) * 0.995 + ps * 0.5, "{rho} {metallic} {roughness} mu {mu}: density {density}");
            }
        }
        // A white rough dielectric under water reflects nearly all (its diffuse part is ρ(1 − F)).
        let white = Brdf::gltf(1.0, 0.0, 0.5, dielectric_f0(1.34));
        let mut a = 0.0;
        hemisphere(400, |l, dw| a += white.eval(n, [0.0, 0.0, 1.0], l) * l[2] * dw);
        assert!(a > 0.97 && a <= 1.0 + 1e-3, "{a}");
    }

    #[test]
    fn a_dielectric_glints_a_twelfth_as_much_under_water_as_in_air() {
        let f0w = dielectric_f0(1.34);
        assert!((f0w - 0.00317).abs() < 1e-5, "{f0w}");
        assert!((dielectric_f0(1.0) - 0.04).abs() < 1e-12);
        // A material of the water's own index reflects nothing at normal incidence; diamond still does.
        assert_eq!(f0(1.34, 1.34), 0.0);
        assert!((f0(2.42, 1.34) - 0.0824).abs() < 1e-3, "{}", f0(2.42, 1.34));
    }

    #[test]
    fn the_albedo_table_matches_a_quadrature_over_the_hemisphere() {
        let n = [0.0, 0.0, 1.0];
        for &(mu, r) in &[(0.9, 0.3), (0.5, 0.6), (0.2, 1.0), (0.7, 0.1)] {
            let alpha = r * r;
            let v = [(1.0 - mu * mu as f64).sqrt(), 0.0, mu];
            let (mut a, mut b) = (0.0, 0.0);
            // White metal (F0 = 1 gives A + B) and black (F0 = 0 gives B).
            let one = Brdf::gltf(1.0, 1.0, r, 0.0);
            let zero = Brdf::gltf(0.0, 1.0, r, 0.0);
            hemisphere(1200, |l, dw| {
                a += one.eval(n, v, l) * l[2] * dw;
                b += zero.eval(n, v, l) * l[2] * dw;
            });
            let ab = directional_albedo(mu, alpha);
            assert!((ab[0] + ab[1] - a).abs() < 0.01, "mu {mu} r {r}: table {} quadrature {a}", ab[0] + ab[1]);
            assert!((ab[1] - b).abs() < 0.005, "mu {mu} r {r}: table B {} quadrature {b}", ab[1]);
        }
        // Smooth and seen head-on, a white metal reflects nearly everything; rough, it loses
        // what the single-scattering model leaves out (Kulla & Conty 2017). At α = 1, D = 1/π and
        // head-on V = 1/(2 (1 + n·l)), so the albedo is ∫₀¹ c/(1 + c) dc = 1 − ln 2 exactly.
        let t = albedo_table();
        let at = |mu_i: usize, r_j: usize| t[mu_i * ALBEDO_TABLE_SIZE + r_j][0] + t[mu_i * ALBEDO_TABLE_SIZE + r_j][1];
        assert!(at(31, 3) > 0.97, "{}", at(31, 3));
        let exact = 1.0 - 2f64.ln();
        let head_on = directional_albedo(1.0, 1.0);
        assert!((head_on[0] + head_on[1] - exact).abs() < 2e-3, "{head_on:?} vs {exact}");
        assert!((at(31, 31) as f64 - exact).abs() < 0.01, "{}", at(31, 31));
        for j in 4..32 {
            assert!(at(31, j) <= at(31, j - 1) + 1e-3, "roughness column {j}");
        }
    }

    #[test]
    fn samples_follow_their_density() {
        // A histogram of drawn directions over 8 × 8 cells in (cos θ, φ) against the pdf's integral.
        let n = [0.0, 0.0, 1.0];
        let v = normalize([0.5, 0.0, 0.8]);
        let f = Brdf::gltf(0.7, 0.6, 0.35, dielectric_f0(1.34));
        let mut hist = vec![0.0; 64];
        let count = 400_000;
        for i in 0..count {
            // A Kronecker sequence (the steps' ratios irrational: equidistributed in the cube).
            let u = [(i as f64 * 0.6180339887498949) % 1.0, (i as f64 * 0.7548776662466927 + 0.3) % 1.0, (i as f64 * 0.5698402909980532 + 0.7) % 1.0];
            if let Some(s) = f.sample(n, v, u) {
                let ci = ((s.l[2] * 8.0) as usize).min(7);
                let phi = s.l[1].atan2(s.l[0]).rem_euclid(2.0 * PI);
                let cj = ((phi / (2.0 * PI) * 8.0) as usize).min(7);
                hist[ci * 8 + cj] += 1.0 / count as f64;
            }
        }
        let mut expect = vec![0.0; 64];
        hemisphere(400, |l, dw| {
            let ci = ((l[2] * 8.0) as usize).min(7);
            let phi = l[1].atan2(l[0]).rem_euclid(2.0 * PI);
            let cj = ((phi / (2.0 * PI) * 8.0) as usize).min(7);
            expect[ci * 8 + cj] += f.pdf(n, v, l) * dw;
        });
        for k in 0..64 {
            assert!((hist[k] - expect[k]).abs() < 0.003 + 0.03 * expect[k], "cell {k}: drawn {} pdf {}", hist[k], expect[k]);
        }
    }
}
