//! The water as a participating medium for one band: σ_s(z), σ_t(z) and the
//! water share of scattering f_w(z), depth-only (stratified), from the optics
//! tables (or given directly, for the analytic tests); delta tracking of free
//! flights and ratio tracking of transmittance against the majorant.

use undersea_ocean::rng::Rng;
use undersea_optics::gpu_tables::OpticsTables;
use undersea_optics::phase::{MixturePhase, ParticlePhase};

/// The medium's coefficients at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub sigma_s_per_m: f64,
    pub sigma_t_per_m: f64,
    pub water_fraction: f64,
}

/// One band of the water column.
pub enum Medium<'a> {
    /// The renderer's tables (linear in depth between samples).
    Tables { tables: &'a OpticsTables, band: usize, majorant_per_m: f64, particle: ParticlePhase },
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
    pub fn from_tables(tables: &'a OpticsTables, band: usize, particle: ParticlePhase) -> Self {
        Self::Tables { tables, band, majorant_per_m: tables.max_sigma_t(band).max(1e-9) * 1.0001, particle }
    }

    pub fn at(&self, depth_m: f64) -> Coefficients {
        match self {
            Self::Tables { tables, band, .. } => {
                let i = tables.iop_at(*band, depth_m.max(0.0));
                Coefficients { sigma_s_per_m: i.sigma_s_per_m as f64, sigma_t_per_m: i.sigma_t_per_m as f64, water_fraction: i.water_scattering_fraction as f64 }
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
    pub fn phase(&self, depth_m: f64) -> MixturePhase {
        let particle = match self {
            Self::Tables { particle, .. } | Self::Uniform { particle, .. } => *particle,
        };
        MixturePhase { water_fraction: self.at(depth_m).water_fraction, particle }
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
