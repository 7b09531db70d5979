//! GPU-ready look-up tables built on the CPU from the optics model.
//!
//! Shaders never evaluate the bio-optical model; they sample these tables
//! (one source of truth). All structs are `#[repr(C)]`, 16-byte multiples,
//! `bytemuck::Pod`, so a buffer upload is `bytemuck::cast_slice(&tables.iops)`.
//!
//! * `iops[depth_index * band_count + band]`: band-averaged σ_a, σ_s, σ_t
//!   [1/m] and b_w/b at depth `depth_index · depth_step_m`.
//! * `integrals[…]` (same indexing): τ(z) = ∫₀^z σ_t dz′ and ∫₀^z K_d dz′
//!   (dimensionless), K_d(z) and b_b(z) [1/m]. With σ_t depending on depth
//!   only, the optical depth of a straight segment from z₁ to z₂ is
//!   |τ(z₂) − τ(z₁)| / |cos θ| (SPEC correction 6) and the downwelling
//!   irradiance at z is E(0)·exp(−∫₀^z K_d) (SPEC correction 4).
//!   Below `max_depth_m` the deepest IOPs continue unchanged.
//! * `phase[i]`, i = 0…n−1, u = i/(n−1): the particle and water phase
//!   functions [1/sr] at the scattering angle θ = π u² (dense near forward,
//!   where the Petzold function lives), the particle inverse CDF θ(ξ = u)
//!   [rad] and the water inverse CDF cos θ(ξ = u).
//! * `bands[b]`: XYZ weights W_b [nm] and the band centre [nm].

use bytemuck::{Pod, Zeroable};

use crate::colour::SpectralBands;
use crate::error::Result;
use crate::limits::{self, Limit};
use crate::model::{Case1Water, Iops};
use crate::phase::{einstein_smoluchowski, ParticlePhase};

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBandIop {
    pub sigma_a_per_m: f32,
    pub sigma_s_per_m: f32,
    pub sigma_t_per_m: f32,
    pub water_scattering_fraction: f32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuDepthIntegral {
    /// τ(z) = ∫₀^z σ_t dz′ (dimensionless).
    pub optical_depth: f32,
    /// ∫₀^z K_d dz′ (dimensionless).
    pub kd_integral: f32,
    pub kd_per_m: f32,
    /// ∫₀^z b_p dz′, the particles' scattering optical depth (dimensionless): the
    /// renderer's view attenuation is τ − F ∫ b_p (`render.forward_scatter_deg`).
    pub particle_scattering_depth: f32,
}

/// The phase function p(θ) seen through the refracted sun's disk: its mean
/// over a disk of angular radius `radius_rad` whose centre is θ from the
/// forward direction [1/sr], `p` given the angle [rad]. The sun is not a point:
/// toward the disk itself a forward-peaked function (Petzold's grows like
/// θ^−1.3…−1.6 to the smallest measured angles) has no value at θ = 0, but its
/// mean over the disk is finite. The mean exceeds p(θ) by about a² r²/(8 θ²) for
/// p ∝ θ^−a (the disk's second moment times the curvature): beyond 20 radii that
/// is under 10⁻³ and p(θ) is returned.
///
/// Polar about the forward direction, p̄ = ∫ p(t) t α(t) dt / ∫ t α(t) dt, α(t)
/// the angle of the circle of radius t that lies inside the disk (small-angle
/// geometry: the disk is a fraction of a degree; the denominator is πr² up to
/// the quadrature's error, which it cancels for a constant). For θ ≤ r, t runs
/// over [0, θ + r] as (θ + r) s³ (bounded near t = 0); beyond, over
/// [θ − r, θ + r] as θ − r cos πx, whose dt ∝ sin πx takes the arc's
/// square-root ends.
pub fn sun_disk_phase(p: impl Fn(f64) -> f64, theta_rad: f64, radius_rad: f64) -> f64 {
    let r = radius_rad;
    let theta = theta_rad.max(0.0);
    if r <= 0.0 || theta >= 20.0 * r {
        return p(theta);
    }
    let arc = |t: f64| {
        if t <= r - theta {
            std::f64::consts::TAU
        } else if theta <= 0.0 || t <= 0.0 {
            0.0
        } else {
            2.0 * ((t * t + theta * theta - r * r) / (2.0 * t * theta)).clamp(-1.0, 1.0).acos()
        }
    };
    let n = 2000;
    let (mut sum, mut norm) = (0.0, 0.0);
    for i in 0..n {
        let x = (i as f64 + 0.5) / n as f64;
        let (t, dt) = if theta <= r {
            let outer = theta + r;
            (outer * x * x * x, 3.0 * outer * x * x / n as f64)
        } else {
            let q = std::f64::consts::PI * x;
            (theta - r * q.cos(), r * std::f64::consts::PI * q.sin() / n as f64)
        };
        let w = t * arc(t) * dt;
        sum += p(t) * w;
        norm += w;
    }
    if norm > 0.0 { sum / norm } else { p(theta) }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuPhaseEntry {
    /// The particle phase function seen through the refracted sun's disk
    /// ([`sun_disk_phase`]: p itself beyond 20 disk radii, 4° in water) [1/sr].
    pub particle_per_sr: f32,
    pub water_per_sr: f32,
    /// The phase functions averaged over the refracted sky ([`SkyCone`]) at the
    /// angle θ between its mean propagation (straight down) and the scattered
    /// direction, per unit of the sky's planar irradiance below the surface [1/sr].
    pub sky_particle_per_sr: f32,
    pub sky_water_per_sr: f32,
}

/// A uniform sky seen from under a flat surface: radiance n² T(θ_a) L inside
/// the cone θ < θ_c = asin(1/n) about the zenith. Its planar irradiance is
/// E = ∫_cone n² T L cos θ dω; `mean_cosine` = ∫ T cos² / ∫ T cos (the
/// attenuation of its unscattered light with depth is e^{−τ/μ̄}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyCone {
    pub ior: f64,
    pub mean_cosine: f64,
}

impl SkyCone {
    /// Quadrature nodes of the cone: (direction of propagation, weight n² T dω).
    fn nodes(ior: f64) -> Vec<([f64; 3], f64)> {
        let (nt, np) = (48usize, 48usize);
        let theta_c = (1.0 / ior).asin();
        let mut v = Vec::with_capacity(nt * np);
        for i in 0..nt {
            let t = (i as f64 + 0.5) / nt as f64 * theta_c;
            let sin_a = (ior * t.sin()).min(1.0);
            let trans = 1.0 - crate::fresnel::reflectance((1.0 - sin_a * sin_a).sqrt(), 1.0, ior);
            let w = ior * ior * trans * t.sin() * theta_c / nt as f64 * std::f64::consts::TAU / np as f64;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                v.push(([t.sin() * phi.cos(), -t.cos(), t.sin() * phi.sin()], w));
            }
        }
        v
    }

    pub fn new(ior: f64) -> Self {
        let nodes = Self::nodes(ior);
        let e: f64 = nodes.iter().map(|(d, w)| w * -d[1]).sum();
        let e2: f64 = nodes.iter().map(|(d, w)| w * d[1] * d[1]).sum();
        Self { ior, mean_cosine: e2 / e }
    }

    /// For each angle θ_k: ∫_cone n² T p(cos γ) dω / ∫_cone n² T cos θ dω, γ the angle
    /// between a cone direction and the direction at θ_k from straight down, for the
    /// particle and the water phase functions.
    pub fn averaged_phase(&self, particle: ParticlePhase, thetas: &[f64]) -> Vec<[f64; 2]> {
        let nodes = Self::nodes(self.ior);
        let e: f64 = nodes.iter().map(|(d, w)| w * -d[1]).sum();
        thetas
            .iter()
            .map(|&th| {
                let out = [th.sin(), -th.cos(), 0.0];
                let (mut p, mut q) = (0.0, 0.0);
                for (d, w) in &nodes {
                    let c = (d[0] * out[0] + d[1] * out[1] + d[2] * out[2]).clamp(-1.0, 1.0);
                    p += w * particle.eval(c);
                    q += w * einstein_smoluchowski(c);
                }
                [p / e, q / e]
            })
            .collect()
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBandColour {
    pub xyz_weight_nm: [f32; 3],
    pub centre_nm: f32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuOpticsHeader {
    pub band_count: u32,
    pub depth_count: u32,
    pub depth_step_m: f32,
    pub max_depth_m: f32,
    pub sun_zenith_deg: f32,
    pub phase_count: u32,
    pub _pad: [u32; 2],
}

/// Resolution of the tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableConfig {
    pub depth_step_m: f64,
    pub max_depth_m: f64,
    pub sun_zenith_deg: f64,
    pub phase_count: usize,
    /// Refractive index of the water (the refracted sky's cone).
    pub water_ior: f64,
}

impl Default for TableConfig {
    fn default() -> Self {
        Self { depth_step_m: 0.5, max_depth_m: 200.0, sun_zenith_deg: 30.0, phase_count: 256, water_ior: 1.34 }
    }
}

const DEPTH_STEP_M: Limit = Limit::above(0.0, 100.0, "m");
const MAX_DEPTH_M: Limit = Limit::above(0.0, 11000.0, "m");
const PHASE_COUNT: Limit = Limit::closed(16.0, 65536.0, "entries");
/// Most depth samples one table may hold.
const MAX_DEPTH_SAMPLES: f64 = 1_000_000.0;

/// Wavelength samples per nm when averaging a band.
const BAND_SAMPLES_PER_NM: f64 = 1.0;

/// The tables for one water column, band set and sun.
#[derive(Debug, Clone, PartialEq)]
pub struct OpticsTables {
    pub header: GpuOpticsHeader,
    pub bands: Vec<GpuBandColour>,
    pub iops: Vec<GpuBandIop>,
    pub integrals: Vec<GpuDepthIntegral>,
    pub phase: Vec<GpuPhaseEntry>,
}

/// σ_t − F σ_p: the attenuation of light whose scattering within the forward
/// share F of the particles' phase function stays on its ray.
fn view_sigma_t(i: &GpuBandIop, forward: f64) -> f64 {
    i.sigma_t_per_m as f64 - forward * i.sigma_s_per_m as f64 * (1.0 - i.water_scattering_fraction as f64)
}

/// Band-averaged IOPs (a, b, b_b, b_w) at one chlorophyll concentration.
fn band_iops(water: &Case1Water, bands: &SpectralBands, b: usize, chl: f64) -> Result<[f64; 4]> {
    let (lo, hi) = bands.band(b);
    let n = (((hi - lo) * BAND_SAMPLES_PER_NM).ceil() as usize).max(1);
    let mut acc = [0.0; 4];
    for i in 0..n {
        let l = lo + (i as f64 + 0.5) * (hi - lo) / n as f64;
        let iop: Iops = water.iops_at_concentration(l, chl)?;
        for (v, x) in acc.iter_mut().zip([iop.a_per_m(), iop.b_per_m(), iop.bb_per_m(), iop.b_water_per_m]) {
            *v += x / n as f64;
        }
    }
    Ok(acc)
}

impl OpticsTables {
    pub fn build(water: &Case1Water, bands: &SpectralBands, particle: ParticlePhase, cfg: &TableConfig) -> Result<Self> {
        DEPTH_STEP_M.check("depth_step_m", cfg.depth_step_m)?;
        MAX_DEPTH_M.check("max_depth_m", cfg.max_depth_m)?;
        limits::SUN_ZENITH_DEG.check("sun_zenith_deg", cfg.sun_zenith_deg)?;
        PHASE_COUNT.check("phase_count", cfg.phase_count as f64)?;
        let steps = (cfg.max_depth_m / cfg.depth_step_m).ceil();
        Limit::closed(1.0, MAX_DEPTH_SAMPLES, "samples").check("max_depth_m / depth_step_m", steps)?;
        let steps = steps as usize;
        let depth_count = steps + 1;
        let nb = bands.count();
        let dz = cfg.depth_step_m;

        // Evaluate at every half step so that each interval has Simpson's three points.
        let half: Vec<Vec<[f64; 4]>> = (0..=2 * steps)
            .map(|k| {
                let c = water.profile.concentration_mg_m3(0.5 * dz * k as f64);
                (0..nb).map(|b| band_iops(water, bands, b, c)).collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let kd_of = |v: &[f64; 4]| crate::kd::lee2005_kd_per_m(v[0], v[2], cfg.sun_zenith_deg);

        let mut iops = Vec::with_capacity(depth_count * nb);
        let mut integrals = Vec::with_capacity(depth_count * nb);
        let mut tau = vec![0.0f64; nb];
        let mut kdi = vec![0.0f64; nb];
        let mut bpi = vec![0.0f64; nb];
        for d in 0..depth_count {
            for b in 0..nb {
                if d > 0 {
                    let (v0, vm, v1) = (&half[2 * d - 2][b], &half[2 * d - 1][b], &half[2 * d][b]);
                    tau[b] += dz / 6.0 * ((v0[0] + v0[1]) + 4.0 * (vm[0] + vm[1]) + (v1[0] + v1[1]));
                    kdi[b] += dz / 6.0 * (kd_of(v0) + 4.0 * kd_of(vm) + kd_of(v1));
                    bpi[b] += dz / 6.0 * ((v0[1] - v0[3]) + 4.0 * (vm[1] - vm[3]) + (v1[1] - v1[3]));
                }
                let v = &half[2 * d][b];
                let sigma_t = v[0] + v[1];
                iops.push(GpuBandIop {
                    sigma_a_per_m: v[0] as f32,
                    sigma_s_per_m: v[1] as f32,
                    sigma_t_per_m: sigma_t as f32,
                    water_scattering_fraction: if v[1] > 0.0 { (v[3] / v[1]) as f32 } else { 1.0 },
                });
                integrals.push(GpuDepthIntegral {
                    optical_depth: tau[b] as f32,
                    kd_integral: kdi[b] as f32,
                    kd_per_m: kd_of(v) as f32,
                    particle_scattering_depth: bpi[b] as f32,
                });
            }
        }

        let n = cfg.phase_count;
        let thetas: Vec<f64> = (0..n).map(|i| std::f64::consts::PI * (i as f64 / (n - 1) as f64).powi(2)).collect();
        let sky = SkyCone::new(cfg.water_ior).averaged_phase(particle, &thetas);
        // By angle, not its cosine: within 10⁻⁸ rad of forward the cosine is 1.
        let particle_at_angle = |t: f64| match particle {
            ParticlePhase::Petzold => crate::phase::PetzoldPhase::get().eval_angle(t),
            other => other.eval(t.cos()),
        };
        let phase = thetas
            .iter()
            .zip(&sky)
            .map(|(theta, sky)| GpuPhaseEntry {
                particle_per_sr: sun_disk_phase(particle_at_angle, *theta, crate::sky::SUN_ANGULAR_RADIUS_RAD / cfg.water_ior) as f32,
                water_per_sr: einstein_smoluchowski(theta.cos()) as f32,
                sky_particle_per_sr: sky[0] as f32,
                sky_water_per_sr: sky[1] as f32,
            })
            .collect();

        let weights = bands.xyz_weights();
        let band_colours = (0..nb)
            .map(|b| GpuBandColour {
                xyz_weight_nm: weights[b].map(|w| w as f32),
                centre_nm: bands.centre_nm(b) as f32,
            })
            .collect();

        Ok(Self {
            header: GpuOpticsHeader {
                band_count: nb as u32,
                depth_count: depth_count as u32,
                depth_step_m: dz as f32,
                max_depth_m: (steps as f64 * dz) as f32,
                sun_zenith_deg: cfg.sun_zenith_deg as f32,
                phase_count: n as u32,
                _pad: [0; 2],
            },
            bands: band_colours,
            iops,
            integrals,
            phase,
        })
    }

    fn depth_lerp<T>(&self, band: usize, depth_m: f64, f: impl Fn(usize) -> T) -> (T, T, f64) {
        let h = &self.header;
        let x = (depth_m.max(0.0) / h.depth_step_m as f64).min((h.depth_count - 1) as f64);
        let i = (x.floor() as usize).min(h.depth_count as usize - 2);
        let nb = h.band_count as usize;
        (f(i * nb + band), f((i + 1) * nb + band), x - i as f64)
    }

    /// τ(z) for `band` (linear between samples; linear continuation below the
    /// deepest sample with its σ_t; 0 above the surface).
    pub fn optical_depth(&self, band: usize, depth_m: f64) -> f64 {
        self.view_optical_depth(band, depth_m, 0.0)
    }

    /// The renderer's view optical depth τ − F ∫ b_p for the particles' forward
    /// share `forward` (F of `render.forward_scatter_deg`; 0 gives τ).
    pub fn view_optical_depth(&self, band: usize, depth_m: f64, forward: f64) -> f64 {
        self.integral_at(band, depth_m, |g| g.optical_depth as f64 - forward * g.particle_scattering_depth as f64, |i| view_sigma_t(i, forward))
    }

    /// ∫₀^z K_d dz′ for `band` (same interpolation as [`Self::optical_depth`]).
    pub fn kd_integral(&self, band: usize, depth_m: f64) -> f64 {
        self.integral_at(band, depth_m, |g| g.kd_integral as f64, |_| f64::NAN)
            .max(0.0)
    }

    fn integral_at(&self, band: usize, depth_m: f64, value: impl Fn(&GpuDepthIntegral) -> f64, rate: impl Fn(&GpuBandIop) -> f64) -> f64 {
        let h = &self.header;
        let max = h.max_depth_m as f64;
        let nb = h.band_count as usize;
        if depth_m > max {
            let last = (h.depth_count as usize - 1) * nb + band;
            let r = rate(&self.iops[last]);
            let r = if r.is_nan() { self.integrals[last].kd_per_m as f64 } else { r };
            return value(&self.integrals[last]) + r * (depth_m - max);
        }
        let (a, b, t) = self.depth_lerp(band, depth_m, |k| value(&self.integrals[k]));
        a + t * (b - a)
    }

    /// Transmittance along a straight underwater segment from depth `z1_m`
    /// to `z2_m` of length `length_m` (SPEC correction 6: |Δτ|/|cos θ|, with
    /// σ_t(z)·length for near-horizontal segments).
    pub fn segment_transmittance(&self, band: usize, z1_m: f64, z2_m: f64, length_m: f64) -> f64 {
        self.view_segment_transmittance(band, z1_m, z2_m, length_m, 0.0)
    }

    /// [`Self::segment_transmittance`] with the view's attenuation c − F b_p.
    pub fn view_segment_transmittance(&self, band: usize, z1_m: f64, z2_m: f64, length_m: f64, forward: f64) -> f64 {
        let dz = (z2_m - z1_m).abs();
        let tau = if dz > 1e-4 * length_m.max(1e-9) {
            (self.view_optical_depth(band, z2_m, forward) - self.view_optical_depth(band, z1_m, forward)).abs() * length_m / dz
        } else {
            let (a, b, t) = self.depth_lerp(band, 0.5 * (z1_m + z2_m), |k| view_sigma_t(&self.iops[k], forward));
            (a + t * (b - a)) * length_m
        };
        (-tau).exp()
    }

    /// The band's IOPs at `depth_m`, linear between the table's depth samples
    /// (what the shaders read); clamped to the first and last sample.
    pub fn iop_at(&self, band: usize, depth_m: f64) -> GpuBandIop {
        let (a, b, t) = self.depth_lerp(band, depth_m, |k| self.iops[k]);
        let l = |x: f32, y: f32| (x as f64 + t * (y as f64 - x as f64)) as f32;
        GpuBandIop { sigma_a_per_m: l(a.sigma_a_per_m, b.sigma_a_per_m), sigma_s_per_m: l(a.sigma_s_per_m, b.sigma_s_per_m), sigma_t_per_m: l(a.sigma_t_per_m, b.sigma_t_per_m), water_scattering_fraction: l(a.water_scattering_fraction, b.water_scattering_fraction) }
    }

    /// The largest σ_t of the band over all depths [1/m] (a majorant for delta tracking).
    pub fn max_sigma_t(&self, band: usize) -> f64 {
        let nb = self.header.band_count as usize;
        self.iops.iter().skip(band).step_by(nb).map(|i| i.sigma_t_per_m as f64).fold(0.0, f64::max)
    }

    pub fn iop(&self, band: usize, depth_index: usize) -> &GpuBandIop {
        &self.iops[depth_index * self.header.band_count as usize + band]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ChlorophyllProfile, PhytoplanktonModel};

    fn tables(profile: ChlorophyllProfile) -> (Case1Water, SpectralBands, OpticsTables) {
        let w = Case1Water::new(profile, PhytoplanktonModel::Bricaud);
        let b = SpectralBands::default();
        let t = OpticsTables::build(&w, &b, ParticlePhase::Petzold, &TableConfig { max_depth_m: 100.0, ..Default::default() }).unwrap();
        (w, b, t)
    }

    #[test]
    fn layout_is_plain_and_16_byte_aligned() {
        assert_eq!(std::mem::size_of::<GpuBandIop>(), 16);
        assert_eq!(std::mem::size_of::<GpuDepthIntegral>(), 16);
        assert_eq!(std::mem::size_of::<GpuPhaseEntry>(), 16);
        assert_eq!(std::mem::size_of::<GpuBandColour>(), 16);
        assert_eq!(std::mem::size_of::<GpuOpticsHeader>(), 32);
        let (_, _, t) = tables(ChlorophyllProfile::uniform(0.2).unwrap());
        assert_eq!(bytemuck::cast_slice::<_, u8>(&t.iops).len(), t.iops.len() * 16);
        assert_eq!(t.iops.len(), (t.header.depth_count * t.header.band_count) as usize);
    }

    #[test]
    fn uniform_water_has_linear_optical_depth() {
        let (_, _, t) = tables(ChlorophyllProfile::uniform(0.3).unwrap());
        for b in 0..16 {
            let s = t.iop(b, 0).sigma_t_per_m as f64;
            for z in [1.0, 17.3, 99.0, 150.0] {
                assert!((t.optical_depth(b, z) / (s * z) - 1.0).abs() < 1e-5, "band {b} z {z}");
            }
            assert_eq!(t.optical_depth(b, -3.0), 0.0);
        }
    }

    #[test]
    fn integrals_match_a_fine_reference_quadrature() {
        let p = ChlorophyllProfile::new(0.05, 10.0, 25.0, 4.0).unwrap();
        let (w, bands, t) = tables(p);
        for b in [0, 5, 15] {
            let (lo, hi) = bands.band(b);
            // Reference: 1 mm steps of σ_t and K_d averaged over the band at 1 nm.
            let (mut tau, mut kd, dz) = (0.0, 0.0, 0.001);
            for k in 0..40_000 {
                let z = (k as f64 + 0.5) * dz;
                let c = p.concentration_mg_m3(z);
                let (mut st, mut kk) = (0.0, 0.0);
                let n = (hi - lo).ceil() as usize;
                let (mut a_avg, mut bb_avg) = (0.0, 0.0);
                for i in 0..n {
                    let l = lo + (i as f64 + 0.5) * (hi - lo) / n as f64;
                    let iop = w.iops_at_concentration(l, c).unwrap();
                    st += iop.c_per_m() / n as f64;
                    a_avg += iop.a_per_m() / n as f64;
                    bb_avg += iop.bb_per_m() / n as f64;
                }
                kk += crate::kd::lee2005_kd_per_m(a_avg, bb_avg, 30.0);
                tau += st * dz;
                kd += kk * dz;
            }
            assert!((t.optical_depth(b, 40.0) / tau - 1.0).abs() < 1e-4, "τ band {b}: {} vs {tau}", t.optical_depth(b, 40.0));
            assert!((t.kd_integral(b, 40.0) / kd - 1.0).abs() < 1e-4, "∫K_d band {b}");
        }
    }

    #[test]
    fn segment_transmittance_matches_ray_marching() {
        // CPU reference for the shader lookup: march the model's own band σ_t
        // along slanted segments through a layered (Gaussian-peak) column.
        let p = ChlorophyllProfile::new(0.1, 6.0, 15.0, 3.0).unwrap();
        let (w, bands, t) = tables(p);
        let b = 6;
        for (z1, z2, len) in [(2.0, 30.0, 40.0), (30.0, 2.0, 28.0), (10.0, 10.0, 25.0), (5.0, 12.0, 50.0)] {
            let n = 4000;
            let mut tau = 0.0;
            for k in 0..n {
                let s = (k as f64 + 0.5) / n as f64;
                let c = p.concentration_mg_m3(z1 + (z2 - z1) * s);
                let v = band_iops(&w, &bands, b, c).unwrap();
                tau += (v[0] + v[1]) * len / n as f64;
            }
            let got = -t.segment_transmittance(b, z1, z2, len).ln();
            assert!((got / tau - 1.0).abs() < 1e-3, "({z1},{z2},{len}): tau {got} vs {tau}");
        }
    }

    #[test]
    fn the_sky_cone_phase_integrates_to_one_over_its_mean_cosine() {
        // ∫ G dω over all directions = ∫_cone n² T dω / ∫_cone n² T cos dω, and an
        // isotropic function gives G = 1/(4π μ̄) everywhere.
        let cone = SkyCone::new(1.34);
        assert!(cone.mean_cosine > 0.8 && cone.mean_cosine < 0.9, "{}", cone.mean_cosine);
        let thetas: Vec<f64> = (0..400).map(|i| (i as f64 + 0.5) / 400.0 * std::f64::consts::PI).collect();
        for particle in [ParticlePhase::HenyeyGreenstein { g: 0.0 }, ParticlePhase::HenyeyGreenstein { g: 0.7 }] {
            let g = cone.averaged_phase(particle, &thetas);
            let total: f64 = thetas.iter().zip(&g).map(|(t, v)| std::f64::consts::TAU * t.sin() * v[0] * std::f64::consts::PI / 400.0).sum();
            let nodes = SkyCone::nodes(1.34);
            let ratio = nodes.iter().map(|(_, w)| w).sum::<f64>() / nodes.iter().map(|(d, w)| w * -d[1]).sum::<f64>();
            assert!((total / ratio - 1.0).abs() < 2e-3, "{particle:?}: {total} vs {ratio}");
            if let ParticlePhase::HenyeyGreenstein { g: 0.0 } = particle {
                assert!(g.iter().all(|v| (v[0] * 4.0 * std::f64::consts::PI * cone.mean_cosine - cone.mean_cosine * ratio).abs() < 1e-6));
            }
        }
        // Forward-peaked particles send the sky's light down, not sideways.
        let g = cone.averaged_phase(ParticlePhase::Petzold, &[0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI]);
        assert!(g[0][0] > 20.0 * g[1][0] && g[1][0] > g[2][0], "{g:?}");
    }

    #[test]
    fn phase_table_matches_the_functions() {
        use crate::phase::PetzoldPhase;
        let (_, _, t) = tables(ChlorophyllProfile::uniform(0.2).unwrap());
        let n = t.phase.len();
        let mid = &t.phase[n / 2];
        let u = (n / 2) as f64 / (n - 1) as f64;
        let theta = std::f64::consts::PI * u * u;
        assert!((mid.particle_per_sr as f64 / PetzoldPhase::get().eval_angle(theta) - 1.0).abs() < 1e-6);
        // Toward the sun itself the table holds the mean over the refracted disk:
        // finite, though Petzold's function itself has no value at θ = 0.
        let r = crate::sky::SUN_ANGULAR_RADIUS_RAD / 1.34;
        assert!(t.phase[0].particle_per_sr.is_finite() && (t.phase[0].particle_per_sr as f64) < PetzoldPhase::get().eval_angle(0.1 * r));
        assert!((t.phase[0].particle_per_sr as f64) > PetzoldPhase::get().eval_angle(r));
    }

    #[test]
    fn the_sun_disk_phase_is_the_disks_mean() {
        let r = 0.004;
        // The angle itself: its mean over a disk centred on the axis is 2r/3, and
        // elsewhere the mean distance of the disk's points from the axis (sampled);
        // and a power law like Petzold's, against the same sampling.
        let f = |t: f64| t;
        let g = |t: f64| t.max(1e-9).powf(-1.5);
        assert!((sun_disk_phase(f, 0.0, r) - 2.0 * r / 3.0).abs() < 1e-4 * r);
        // ∫₀^r t^−1.5 2πt dt / πr² = 4 r^−1.5.
        assert!((sun_disk_phase(g, 0.0, r) / (4.0 * r.powf(-1.5)) - 1.0).abs() < 1e-3);
        for theta in [0.0, 0.5 * r, r, 2.0 * r, 3.5 * r, 8.0 * r, 19.0 * r] {
            let k = 600;
            let (mut acc_f, mut acc_g, mut count) = (0.0, 0.0, 0usize);
            for i in 0..k {
                for j in 0..k {
                    let (x, y) = (-r + 2.0 * r * (i as f64 + 0.5) / k as f64, -r + 2.0 * r * (j as f64 + 0.5) / k as f64);
                    if x * x + y * y <= r * r {
                        let d = ((theta + x).powi(2) + y * y).sqrt();
                        acc_f += d;
                        acc_g += g(d);
                        count += 1;
                    }
                }
            }
            let (mf, mg) = (sun_disk_phase(f, theta, r), sun_disk_phase(g, theta, r));
            assert!((mf / (acc_f / count as f64) - 1.0).abs() < 1e-3, "theta {theta}: {mf} vs a sampled {}", acc_f / count as f64);
            // (The sampled mean of the singular power law is itself coarse near the axis.)
            let tol = if theta < 1.5 * r { 5e-2 } else { 2e-3 };
            assert!((mg / (acc_g / count as f64) - 1.0).abs() < tol, "theta {theta}: {mg} vs a sampled {}", acc_g / count as f64);
        }
        // A constant stays itself; beyond twenty radii p is returned as it is, and
        // there it is within 10⁻³ of the mean (no step at the switch).
        assert!((sun_disk_phase(|_| 2.5, 0.3 * r, r) - 2.5).abs() < 1e-9);
        assert_eq!(sun_disk_phase(f, 21.0 * r, r), 21.0 * r);
        assert!((sun_disk_phase(g, 19.9 * r, r) / g(19.9 * r) - 1.0).abs() < 1.5e-3);
    }

    #[test]
    fn bad_config_is_rejected_by_name() {
        let w = Case1Water::new(ChlorophyllProfile::uniform(0.2).unwrap(), PhytoplanktonModel::Bricaud);
        let b = SpectralBands::default();
        let bad = TableConfig { depth_step_m: 0.0, ..Default::default() };
        assert_eq!(OpticsTables::build(&w, &b, ParticlePhase::Petzold, &bad).unwrap_err().field(), "depth_step_m");
        let bad = TableConfig { max_depth_m: 11000.0, depth_step_m: 0.001, ..Default::default() };
        assert!(OpticsTables::build(&w, &b, ParticlePhase::Petzold, &bad).is_err());
    }
}
