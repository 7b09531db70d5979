//! # undersea-optics
//!
//! The spectral ocean optics of Undersea, with no GPU dependency: the Case-1
//! bio-optical model of Smutný (2023) §6.1.3 as corrected in the project's
//! SPEC (absorption, scattering, backscattering, K_d), phase functions with a
//! Monte Carlo sampler, CIE colour and band discretisation, and the plain
//! `#[repr(C)]` tables the renderer uploads.
//!
//! Conventions: y up, depth z = −y in metres (positive below the surface),
//! wavelength in nanometres, coefficients in 1/m, angles in radians inside
//! code and degrees at the edges (settings, CLI). Every function that takes
//! user input validates it and returns [`OpticsError`] naming the field and
//! its allowed range.

pub mod camera;
pub mod colour;
pub mod error;
pub mod fresnel;
pub mod gpu_tables;
pub mod interp;
pub mod kd;
pub mod lights;
pub mod limits;
pub mod model;
pub mod phase;
pub mod phytoplankton;
pub mod presets;
pub mod profile;
pub mod scattering;
pub mod settings;
pub mod sky;
pub mod tables;
pub mod water;

pub use error::OpticsError;
pub use model::{Case1Water, Iops};
pub use phytoplankton::PhytoplanktonModel;
pub use profile::ChlorophyllProfile;
