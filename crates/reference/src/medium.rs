//! The water as a participating medium for one band: σ_s(z), σ_t(z) and the
//! water share of scattering f_w(z), depth-only (stratified), from the optics
//! tables (or given directly, for the analytic tests); delta tracking of free
//! flights against the majorant, transmittance along a segment exactly (the
//! optical depth of the piecewise-linear σ_t(z), integrated in closed form).

use undersea_ocean::rng::Rng;
use undersea_optics::gpu_tables::OpticsTables;
use undersea_optics::phase::{einstein_smoluchowski, sample_einstein_smoluchowski, ParticlePhase, PetzoldPhase};

/// The medium's coefficients at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub sigma_s_per_m: f64,
    pub sigma_t_per_m: f64,
    pub water_fraction: f64,
}

/// δ-truncation of the particle phase function's forward peak (the idea of
/// Wiscombe's δ-M method, J. Atmos. Sci. 34, 1977): light scattered by less
/// than the cut angle is treated as not scattered — σ_s and σ_t lose σ_p F
/// (F = P(Θ ≤ cut), σ_p the particle scattering) and the particle phase function
/// is the rest, p_p / (1 − F) beyond the cut. Radiance changes only within the
/// cut angle of a direction; the sun's forward aureole seen through two or more
/// near-forward scatterings (Petzold reaches 10⁴ sr⁻¹ below 0.1°, and ∫ p² dω
/// diverges) no longer makes fireflies. The images change by < 0.5% between
/// cuts of 0.3° and 3° (docs/reference.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardCut {
    pub cos_cut: f64,
    /// F: the particle scattering within the cut.
    pub fraction: f64,
}

impl ForwardCut {
    /// The reference's default: the cut of `particle` at `angle_rad`, for Petzold only (Henyey–Greenstein is left whole).
    pub fn new(particle: ParticlePhase, angle_rad: f64) -> Option<Self> {
        matches!(particle, ParticlePhase::Petzold).then(|| Self { cos_cut: angle_rad.cos(), fraction: PetzoldPhase::get().cdf_angle(angle_rad) })
    }

    /// The cut of any particle function at `angle_rad` (none for 0).
    pub fn any(particle: ParticlePhase, angle_rad: f64) -> Option<Self> {
        (angle_rad > 0.0).then(|| Self { cos_cut: angle_rad.cos(), fraction: particle.cdf_angle(angle_rad) })
    }
}

/// The (truncated) phase mixture f_w p_w + (1 − f_w) p_p' at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    pub water_fraction: f64,
    pub particle: ParticlePhase,
    pub cut: Option<ForwardCut>,
}

impl Phase {
    /// p(θ) [1/sr] (0 inside the cut for the particle part).
    pub fn eval(&self, cos_theta: f64) -> f64 {
        let f = self.water_fraction.clamp(0.0, 1.0);
        let particle = match self.cut {
            Some(c) if cos_theta > c.cos_cut => 0.0,
            Some(c) => self.particle.eval(cos_theta) / (1.0 - c.fraction),
            None => self.particle.eval(cos_theta),
        };
        f * einstein_smoluchowski(cos_theta) + (1.0 - f) * particle
    }

    /// Samples cos θ: `u_select` picks the component, `u` samples it.
    pub fn sample(&self, u_select: f64, u: f64) -> f64 {
        if u_select < self.water_fraction {
            sample_einstein_smoluchowski(u)
        } else {
            let f = self.cut.map_or(0.0, |c| c.fraction);
            // Petzold's u runs from the forward direction, Henyey–Greenstein's from the backward.
            let u = match self.particle {
                ParticlePhase::Petzold => f + u * (1.0 - f),
                ParticlePhase::HenyeyGreenstein { .. } => u * (1.0 - f),
            };
            self.particle.sample(u).min(self.cut.map_or(1.0, |c| c.cos_cut))
        }
    }
}

/// One band of the water column.
pub enum Medium<'a> {
    /// The renderer's tables (linear in depth between samples), with the forward cut.
    Tables {
        tables: &'a OpticsTables,
        band: usize,
        majorant_per_m: f64,
        particle: ParticlePhase,
        cut: Option<ForwardCut>,
        /// ∫₀^{z_k} σ_t dz at the tables' depth samples z_k = k Δz (exact: σ_t is
        /// linear between samples, or quadratic with a cut, and Simpson's rule integrates both).
        optical_depth: Vec<f64>,
    },
    /// Uniform coefficients (tests).
    Uniform { c: Coefficients, particle: ParticlePhase },
}

/// What a free flight met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Flight {
    /// A real collision at distance t: scatter there (weight σ_s/σ_t applied by the caller).
    Collision(f64),
    /// No collision before t_max.
    Through,
}

impl<'a> Medium<'a> {
    /// The band of `tables`, the particle phase truncated at `cut` (none: the whole function).
    pub fn from_tables(tables: &'a OpticsTables, band: usize, particle: ParticlePhase, cut: Option<ForwardCut>) -> Self {
        let mut m = Self::Tables { tables, band, majorant_per_m: tables.max_sigma_t(band).max(1e-9) * 1.0001, particle, cut, optical_depth: Vec::new() };
        let (dz, n) = (tables.header.depth_step_m as f64, tables.header.depth_count as usize);
        let mut cum = Vec::with_capacity(n);
        cum.push(0.0);
        for k in 1..n {
            let z0 = dz * (k - 1) as f64;
            cum.push(cum[k - 1] + m.simpson(z0, z0 + dz));
        }
        if let Self::Tables { optical_depth, .. } = &mut m {
            *optical_depth = cum;
        }
        m
    }

    /// ∫ σ_t dz from `z0` to `z1` by Simpson's rule (exact within one table interval).
    fn simpson(&self, z0: f64, z1: f64) -> f64 {
        let s = |z: f64| self.at(z).sigma_t_per_m;
        (z1 - z0) / 6.0 * (s(z0) + 4.0 * s(0.5 * (z0 + z1)) + s(z1))
    }

    /// ∫₀^z σ_t dz′ (σ_t of the surface above it, of the deepest sample below the tables).
    fn optical_depth_to(&self, z: f64) -> f64 {
        match self {
            Self::Tables { tables, optical_depth, .. } => {
                let dz = tables.header.depth_step_m as f64;
                let last = optical_depth.len() - 1;
                let max = dz * last as f64;
                if z <= 0.0 {
                    z * self.at(0.0).sigma_t_per_m
                } else if z >= max {
                    optical_depth[last] + (z - max) * self.at(max).sigma_t_per_m
                } else {
                    let k = ((z / dz).floor() as usize).min(last - 1);
                    optical_depth[k] + self.simpson(dz * k as f64, z)
                }
            }
            Self::Uniform { c, .. } => c.sigma_t_per_m * z,
        }
    }

    /// The particle phase function alone (with the cut if there is one; the same at every depth).
    pub fn particle_phase(&self) -> Phase {
        match self {
            Self::Tables { particle, cut, .. } => Phase { water_fraction: 0.0, particle: *particle, cut: *cut },
            Self::Uniform { particle, .. } => Phase { water_fraction: 0.0, particle: *particle, cut: None },
        }
    }

    pub fn at(&self, depth_m: f64) -> Coefficients {
        match self {
            Self::Tables { tables, band, cut, .. } => {
                let i = tables.iop_at(*band, depth_m.max(0.0));
                let (s, t, fw) = (i.sigma_s_per_m as f64, i.sigma_t_per_m as f64, i.water_scattering_fraction as f64);
                let removed = s * (1.0 - fw) * cut.map_or(0.0, |c| c.fraction);
                let s_cut = s - removed;
                Coefficients { sigma_s_per_m: s_cut, sigma_t_per_m: t - removed, water_fraction: if s_cut > 0.0 { s * fw / s_cut } else { 1.0 } }
            }
            Self::Uniform { c, .. } => *c,
        }
    }

    fn majorant(&self) -> f64 {
        match self {
            Self::Tables { majorant_per_m, .. } => *majorant_per_m,
            Self::Uniform { c, .. } => c.sigma_t_per_m.max(1e-12),
        }
    }

    /// The phase mixture at `depth_m`.
    pub fn phase(&self, depth_m: f64) -> Phase {
        let (particle, cut) = match self {
            Self::Tables { particle, cut, .. } => (*particle, *cut),
            Self::Uniform { particle, .. } => (*particle, None),
        };
        Phase { water_fraction: self.at(depth_m).water_fraction, particle, cut }
    }

    /// Delta tracking from `o` along `d` up to `t_max` (y up, depth = −y).
    pub fn fly(&self, o: [f64; 3], d: [f64; 3], t_max: f64, rng: &mut Rng) -> Flight {
        let m = self.majorant();
        if let Self::Uniform { c, .. } = self {
            if c.sigma_t_per_m <= 0.0 {
                return Flight::Through;
            }
        }
        let mut t = 0.0;
        loop {
            t -= rng.uniform_open0().ln() / m;
            if t >= t_max {
                return Flight::Through;
            }
            let depth = -(o[1] + d[1] * t);
            if uniform(rng) * m < self.at(depth).sigma_t_per_m {
                return Flight::Collision(t);
            }
        }
    }

    /// Transmittance from `o` along `d` over `t_max`: e^{−τ} with the optical
    /// depth τ of the straight segment integrated exactly (the medium is
    /// stratified: τ = |∫ σ_t dz| · t / |Δz|; σ_t at the mid-depth times t for
    /// a level segment). Deterministic: no noise in the next-event estimates
    /// (ratio tracking against a majorant close to σ_t, as in uniform water, is
    /// nearly a 0/1 estimate). `rng` is unused (kept for estimators that need it).
    pub fn transmittance(&self, o: [f64; 3], d: [f64; 3], t_max: f64, _rng: &mut Rng) -> f64 {
        if let Self::Uniform { c, .. } = self {
            return (-c.sigma_t_per_m * t_max).exp();
        }
        let (z0, z1) = (-o[1], -(o[1] + d[1] * t_max));
        let dz = (z1 - z0).abs();
        let tau = if dz > 1e-4 {
            (self.optical_depth_to(z1) - self.optical_depth_to(z0)).abs() * t_max / dz
        } else {
            let s = |z: f64| self.at(z).sigma_t_per_m;
            t_max * (s(z0) + 4.0 * s(0.5 * (z0 + z1)) + s(z1)) / 6.0
        };
        (-tau).exp()
    }
}

/// Uniform in [0, 1).
pub fn uniform(rng: &mut Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}
