//! `undersea ocean`: one FFT ocean patch at one time, as .npy, statistics or a preview.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use undersea_ocean::patch::PatchFields;
use undersea_ocean::settings::{self as limits, OceanSettings};
use undersea_ocean::spectrum::SpectrumKind;
use undersea_ocean::stats::surface_stats;
use undersea_validate::ValidationError;

use crate::cli::{number_parser, CliError};

#[derive(Debug, Args, Clone)]
pub struct OceanArgs {
    /// Grid size N (a power of two, 16 to 2048).
    #[arg(long, default_value_t = OceanSettings::default().resolution)]
    pub resolution: usize,
    /// Side L of the periodic patch [m] (greater than 0 to 100000).
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = number_parser(limits::PATCH_M))]
    pub patch_m: Option<f64>,
    /// Wind speed U10, 10 m above the sea [m/s] (0 to 60; 0 = flat).
    #[arg(long, value_name = "MPS", allow_hyphen_values = true, value_parser = number_parser(limits::WIND_MPS))]
    pub wind_mps: Option<f64>,
    /// Direction the wind blows toward [deg] (0 = +x, 90 = +z).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = number_parser(limits::WIND_DIR_DEG))]
    pub wind_dir_deg: Option<f64>,
    /// Spectrum: jonswap (default) or phillips.
    #[arg(long, value_name = "NAME")]
    pub spectrum: Option<String>,
    /// JONSWAP fetch [km].
    #[arg(long, value_name = "KM", allow_hyphen_values = true, value_parser = number_parser(limits::FETCH_KM))]
    pub fetch_km: Option<f64>,
    /// Water depth for finite-depth dispersion and TMA [m] (default: deep water).
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = number_parser(limits::DEPTH_M))]
    pub depth_m: Option<f64>,
    /// Choppiness u of the horizontal displacement (0 to 4).
    #[arg(long, value_name = "U", allow_hyphen_values = true, value_parser = number_parser(limits::CHOPPINESS))]
    pub choppiness: Option<f64>,
    /// Swell (0 = wind sea to 1 = long-crested swell).
    #[arg(long, value_name = "XI", allow_hyphen_values = true, value_parser = number_parser(limits::SWELL))]
    pub swell: Option<f64>,
    /// Time [s].
    #[arg(long, value_name = "S", default_value_t = 0.0, allow_hyphen_values = true, value_parser = number_parser(limits::TIME_S))]
    pub time_s: f64,
    /// Seed of the random phases.
    #[arg(long, default_value_t = OceanSettings::default().seed)]
    pub seed: u64,
    /// Write a float32 .npy of shape [N, N, 7]: Dx, h, Dz [m], nx, ny, nz, J.
    #[arg(long, value_name = "FILE.npy")]
    pub out: Option<PathBuf>,
    /// Print JSON statistics: hs_m, mean_h_m, min_jacobian, folded_fraction.
    #[arg(long)]
    pub stats: bool,
    /// Write a PNG of the height map and the foam mask (J < 0) side by side.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
    /// Run the update on the GPU (the renderer's compute pass) instead of the CPU.
    #[arg(long)]
    pub gpu: bool,
}

fn usage(e: ValidationError) -> CliError {
    CliError::from_validation(e, crate::cli::flag_for)
}

impl OceanArgs {
    /// The settings these flags describe (single patch).
    pub fn settings(&self) -> Result<OceanSettings, CliError> {
        let d = OceanSettings::default();
        let spectrum = match &self.spectrum {
            None => d.spectrum,
            Some(s) => SpectrumKind::from_name(s).ok_or_else(|| {
                usage(ValidationError::UnknownName { field: "spectrum".into(), what: "spectrum".into(), name: s.clone(), allowed: SpectrumKind::NAMES.into() })
            })?,
        };
        let s = OceanSettings {
            resolution: self.resolution,
            patch_m: self.patch_m.unwrap_or(d.patch_m),
            wind_mps: self.wind_mps.unwrap_or(d.wind_mps),
            wind_dir_deg: self.wind_dir_deg.unwrap_or(d.wind_dir_deg),
            spectrum,
            fetch_km: self.fetch_km.unwrap_or(d.fetch_km),
            depth_m: self.depth_m,
            choppiness: self.choppiness.unwrap_or(d.choppiness),
            swell: self.swell.unwrap_or(d.swell),
            seed: self.seed,
            cascades: 1,
            ..d
        };
        s.validate().map_err(usage)?;
        Ok(s)
    }
}

/// Interleaves the fields as [N, N, 7]: Dx, h, Dz, nx, ny, nz, J.
pub fn interleave(f: &PatchFields) -> Vec<f32> {
    let mut v = Vec::with_capacity(f.height_m.len() * 7);
    for i in 0..f.height_m.len() {
        let n = f.normal[i];
        v.extend_from_slice(&[f.disp_x_m[i], f.height_m[i], f.disp_z_m[i], n[0], n[1], n[2], f.jacobian[i]]);
    }
    v
}

/// Computes the fields on the CPU or, with `gpu`, on the renderer's compute pass.
pub fn simulate(s: &OceanSettings, time_s: f64, gpu: bool) -> Result<PatchFields, CliError> {
    let patch = s.single_patch().map_err(usage)?;
    if gpu {
        crate::gpu::ocean_update(&patch, time_s)
    } else {
        Ok(patch.update(time_s))
    }
}

pub fn run(args: &OceanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let s = args.settings()?;
    limits::TIME_S.check("time_s", args.time_s).map_err(usage)?;
    for (flag, path, ext) in [("--out", &args.out, "npy"), ("--preview", &args.preview, "png")] {
        if let Some(p) = path {
            if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
                return Err(CliError::Usage(format!("{flag}: '{}' must end in .{ext}", p.display())));
            }
        }
    }
    if args.out.is_none() && !args.stats && args.preview.is_none() {
        return Err(CliError::Usage("nothing to do: give --out FILE.npy, --stats or --preview FILE.png".into()));
    }
    let f = simulate(&s, args.time_s, args.gpu)?;
    if let Some(path) = &args.out {
        let data = interleave(&f);
        crate::output::write_atomically(path, |w| Ok(crate::npy::write_f32(w, &[f.n, f.n, 7], &data)?))?;
    }
    if let Some(path) = &args.preview {
        let img = crate::plot::ocean_preview(&f);
        crate::output::write_png(path, &img)?;
    }
    if args.stats {
        serde_json::to_writer(&mut *out, &surface_stats(&f)).context("write JSON")?;
        writeln!(out).context("write to stdout")?;
    }
    Ok(())
}
