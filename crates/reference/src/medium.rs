//! The water as a participating medium for one band: σ_s(z), σ_t(z) and the
//! water share of scattering f_w(z), depth-only (stratified), from the optics
//! tables (or given directly, for the analytic tests); delta tracking of free
//! flights and ratio tracking of transmittance against the majorant.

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
/// near-forward scatterings (Petzold reaches 10⁴ sr⁻¹ below 0.1°) no longer
/// makes fireflies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardCut {
    pub cos_cut: f64,
    /// F: the particle scattering within the cut.
    pub fraction: f64,
}

impl ForwardCut {
    /// The cut of `particle` at `angle_rad` (Petzold only: Henyey–Greenstein is left whole).
    pub fn new(particle: ParticlePhase, angle_rad: f64) -> Option<Self> {
        matches!(particle, ParticlePhase::Petzold).then(|| Self { cos_cut: angle_rad.cos(), fraction: PetzoldPhase::get().cdf_angle(angle_rad) })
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
            self.particle.sample(f + u * (1.0 - f)).min(self.cut.map_or(1.0, |c| c.cos_cut))
        }
    }
}

/// One band of the water column.
pub enum Medium<'a> {
    /// The renderer's tables (linear in depth between samples), with the forward cut.
    Tables { tables: &'a OpticsTables, band: usize, majorant_per_m: f64, particle: ParticlePhase, cut: Option<ForwardCut> },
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
        Self::Tables { tables, band, majorant_per_m: tables.max_sigma_t(band).max(1e-9) * 1.0001, particle, cut }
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

    /// Transmittance from `o` along `d` over `t_max` by ratio tracking (unbiased).
    pub fn transmittance(&self, o: [f64; 3], d: [f64; 3], t_max: f64, rng: &mut Rng) -> f64 {
        if let Self::Uniform { c, .. } = self {
            return (-c.sigma_t_per_m * t_max).exp();
        }
        let m = self.majorant();
        let (mut t, mut tr) = (0.0, 1.0);
        loop {
            t -= rng.uniform_open0().ln() / m;
            if t >= t_max {
                return tr;
            }
            tr *= 1.0 - self.at(-(o[1] + d[1] * t)).sigma_t_per_m / m;
            if tr < 1e-6 {
                return 0.0;
            }
        }
    }
}

/// Uniform in [0, 1).
pub fn uniform(rng: &mut Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}
