//! # undersea-reference
//!
//! Ground truth for the real-time renderer: a spectral Monte Carlo path tracer
//! on the CPU (rayon) of the *same* scene description, built from the same
//! CPU world ([`undersea_world::World`]: bands, optics tables, sun and sky per
//! band, floor, lights) as the real-time renderer packs for the GPU — without
//! wgpu, in f64.
//!
//! Light transport, per spectral band (each sample traces one band, the bands
//! stratified over the samples):
//! - the water: depth-varying σ_s, σ_t from the optics tables, free flights by
//!   delta tracking against the band's majorant (unbiased), transmittance of a
//!   segment exactly (the optical depth in closed form), scattering by the
//!   phase mixture f_w p_w + (1 − f_w) p_p sampled exactly (Einstein–Smoluchowski
//!   and Petzold by its inverse CDF, or Henyey–Greenstein; Petzold's scattering
//!   within 3° treated as unscattered, [`medium::ForwardCut`]), multiple
//!   scattering to any order with Russian roulette;
//! - the surface: flat, or every FFT cascade at `render.time_s` summed as a
//!   height field, exact unpolarised Fresnel chosen
//!   stochastically (reflect with probability R), refraction, total internal
//!   reflection, radiance scaled by n² across the interface;
//! - the floor: Lambertian with the band albedo (flat terrain);
//! - the sky: uniform or Preetham, reached by the paths; the sun: a disk of
//!   0.2666° with its band radiance, plus next-event estimation of the refracted
//!   sun at every underwater vertex when the surface is flat (its refracted
//!   direction is then unique and the estimate exact), with aureole connections
//!   (the sun NEE one vertex further along a direction drawn from the particle
//!   peak about the sun, MIS against the path's own); over waves the sun is
//!   light-traced from its disk through the exact surface and connected to
//!   the camera ([`light_tracer`]: its direct beam, or every order).
//!
//! Deterministic: pixel (x, y), sample s and the seed fix every random number.

pub mod caustics;
pub mod light_tracer;
pub mod medium;
pub mod surface;
pub mod tracer;

pub use tracer::{LightTracedSun, Options, Reference, ReferenceError, SunMethod};
