//! `undersea optics`: prints the spectral Case-1 model at one depth.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use serde::Serialize;

use undersea_optics::limits;
use undersea_optics::presets::PRESETS;
use undersea_optics::settings::WaterOpticsSettings;
use undersea_optics::{Case1Water, OpticsError, PhytoplanktonModel};

use crate::cli::CliError;

#[derive(Debug, Args)]
pub struct OpticsArgs {
    /// Background chlorophyll C0 [mg/m^3] (0 to 100); alone it means a uniform profile.
    #[arg(long, value_name = "MG_M3", allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::CHL_MG_M3))]
    pub chl_mg_m3: Option<f64>,
    /// Column amount h of the Gaussian chlorophyll peak [mg/m^2] (0 to 1000).
    #[arg(long, value_name = "MG_M2", allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::CHL_PEAK_MG_M2))]
    pub chl_peak_mg_m2: Option<f64>,
    /// Depth z_max of the chlorophyll peak [m] (0 to 1000).
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::CHL_PEAK_DEPTH_M))]
    pub chl_peak_depth_m: Option<f64>,
    /// Standard deviation sigma of the chlorophyll peak [m] (greater than 0 to 1000).
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::CHL_PEAK_WIDTH_M))]
    pub chl_peak_width_m: Option<f64>,
    /// A named water type instead of the --chl-* flags (see --list-presets).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Phytoplankton absorption: morel (default: 0.06 a*_c C^0.65) or bricaud (A C^(1-E)).
    #[arg(long, value_name = "MODEL")]
    pub phytoplankton: Option<String>,
    /// Depth below the surface [m] (0 to 11000).
    #[arg(long, value_name = "M", default_value_t = 0.0, allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::DEPTH_M))]
    pub depth_m: f64,
    /// Solar zenith angle above the surface, for K_d [deg] (0 to 90).
    #[arg(long, value_name = "DEG", default_value_t = 30.0, allow_hyphen_values = true, value_parser = crate::cli::number_parser(limits::SUN_ZENITH_DEG))]
    pub sun_zenith_deg: f64,
    /// Wavelengths [nm] within 400 to 700: START:STOP:STEP (inclusive), A,B,C or A.
    #[arg(long, value_name = "SPEC", default_value = "400:700:10", allow_hyphen_values = true)]
    pub wavelengths_nm: String,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also draw a, b, K_d against wavelength and C(z) against depth to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// List the named water presets and exit.
    #[arg(long)]
    pub list_presets: bool,
}

/// The model evaluated at one depth (the JSON document).
#[derive(Debug, Clone, Serialize)]
pub struct OpticsReport {
    pub depth_m: f64,
    pub chl_mg_m3: f64,
    pub sun_zenith_deg: f64,
    pub phytoplankton: &'static str,
    pub preset: Option<String>,
    pub wavelength_nm: Vec<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub bb: Vec<f64>,
    pub kd: Vec<f64>,
    pub c: Vec<f64>,
    pub a_water: Vec<f64>,
    pub a_phytoplankton: Vec<f64>,
    pub a_cdom: Vec<f64>,
}

fn usage(e: OpticsError) -> CliError {
    CliError::from_validation(e, |f| match f {
        "wavelength_nm" | "wavelength_nm step" => "--wavelengths-nm".into(),
        other => crate::cli::flag_for(other),
    })
}

impl OpticsArgs {
    /// The settings these flags describe (the same struct a scene file fills).
    pub fn settings(&self) -> Result<WaterOpticsSettings, CliError> {
        let phytoplankton = match &self.phytoplankton {
            None => PhytoplanktonModel::default(),
            Some(name) => PhytoplanktonModel::from_name(name).ok_or_else(|| {
                usage(OpticsError::UnknownName {
                    field: "phytoplankton".into(),
                    what: "model".into(),
                    name: name.clone(),
                    allowed: PhytoplanktonModel::NAMES.into(),
                })
            })?,
        };
        let s = WaterOpticsSettings {
            preset: self.preset.clone(),
            chl_mg_m3: self.chl_mg_m3,
            chl_peak_mg_m2: self.chl_peak_mg_m2,
            chl_peak_depth_m: self.chl_peak_depth_m,
            chl_peak_width_m: self.chl_peak_width_m,
            phytoplankton,
            ..Default::default()
        };
        s.validate().map_err(usage)?;
        Ok(s)
    }

    /// Validates everything and evaluates the model.
    pub fn report(&self) -> Result<(OpticsReport, Case1Water), CliError> {
        let settings = self.settings()?;
        let water = settings.water().map_err(usage)?;
        let depth_m = limits::DEPTH_M.check("depth_m", self.depth_m).map_err(usage)?;
        let zenith = limits::SUN_ZENITH_DEG.check("sun_zenith_deg", self.sun_zenith_deg).map_err(usage)?;
        let wl = crate::wavelengths::parse(&self.wavelengths_nm).map_err(usage)?;
        let mut r = OpticsReport {
            depth_m,
            chl_mg_m3: water.profile.concentration_mg_m3(depth_m),
            sun_zenith_deg: zenith,
            phytoplankton: water.phytoplankton.name(),
            preset: settings.preset.clone(),
            wavelength_nm: wl.clone(),
            a: vec![],
            b: vec![],
            bb: vec![],
            kd: vec![],
            c: vec![],
            a_water: vec![],
            a_phytoplankton: vec![],
            a_cdom: vec![],
        };
        for &l in &wl {
            let i = water.iops(l, depth_m).map_err(usage)?;
            r.a.push(i.a_per_m());
            r.b.push(i.b_per_m());
            r.bb.push(i.bb_per_m());
            r.kd.push(i.kd_per_m(zenith));
            r.c.push(i.c_per_m());
            r.a_water.push(i.a_water_per_m);
            r.a_phytoplankton.push(i.a_phytoplankton_per_m);
            r.a_cdom.push(i.a_cdom_per_m);
        }
        Ok((r, water))
    }
}

fn write_table(r: &OpticsReport, water: &Case1Water, out: &mut dyn Write) -> std::io::Result<()> {
    let p = &water.profile;
    match &r.preset {
        Some(name) => writeln!(out, "water: preset {name}")?,
        None => writeln!(out, "water: Case-1, chlorophyll profile")?,
    }
    if p.is_uniform() {
        writeln!(out, "  C(z) = {} mg/m^3 (uniform)", p.background_mg_m3())?;
    } else {
        writeln!(
            out,
            "  C(z) = {} + {}/({}*sqrt(2pi)) * exp(-((z-{})/{})^2/2) mg/m^3, max {:.4} at {} m",
            p.background_mg_m3(),
            p.peak_mg_m2(),
            p.peak_width_m(),
            p.peak_depth_m(),
            p.peak_width_m(),
            p.max_concentration_mg_m3(),
            p.peak_depth_m()
        )?;
    }
    writeln!(out, "  phytoplankton absorption: {}; sun zenith {} deg (for K_d)", r.phytoplankton, r.sun_zenith_deg)?;
    writeln!(out, "at depth {} m: C = {:.5} mg/m^3; coefficients in 1/m", r.depth_m, r.chl_mg_m3)?;
    writeln!(out, "{:>8} {:>10} {:>10} {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}", "lambda", "a", "b", "bb", "Kd", "c", "a_water", "a_phyto", "a_cdom")?;
    writeln!(out, "{:>8} {:>10} {:>10} {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}", "nm", "", "", "", "", "", "", "", "")?;
    for k in 0..r.wavelength_nm.len() {
        writeln!(
            out,
            "{:>8.1} {:>10.5} {:>10.5} {:>10.6} {:>10.5} {:>10.5}   {:>10.5} {:>10.5} {:>10.5}",
            r.wavelength_nm[k], r.a[k], r.b[k], r.bb[k], r.kd[k], r.c[k], r.a_water[k], r.a_phytoplankton[k], r.a_cdom[k]
        )?;
    }
    Ok(())
}

fn list_presets(out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "{:<26} {:>8} {:>8} {:>8} {:>8}  description", "name", "C0", "h", "z_max", "sigma")?;
    writeln!(out, "{:<26} {:>8} {:>8} {:>8} {:>8}", "", "mg/m^3", "mg/m^2", "m", "m")?;
    for p in PRESETS {
        writeln!(
            out,
            "{:<26} {:>8} {:>8} {:>8} {:>8}  {}",
            p.name, p.chl_mg_m3, p.chl_peak_mg_m2, p.chl_peak_depth_m, p.chl_peak_width_m, p.description
        )?;
    }
    Ok(())
}

pub fn run(args: &OpticsArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.list_presets {
        list_presets(out).context("write to stdout")?;
        return Ok(());
    }
    // Validate the plot path before doing any work.
    if let Some(path) = &args.plot {
        let ok = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !ok {
            return Err(CliError::Usage(format!("--plot: '{}' must end in .png (the only format written)", path.display())));
        }
    }
    let (report, water) = args.report()?;
    if args.json {
        serde_json::to_writer(&mut *out, &report).context("write JSON")?;
        writeln!(out).context("write to stdout")?;
    } else {
        write_table(&report, &water, out).context("write to stdout")?;
    }
    if let Some(path) = &args.plot {
        let img = crate::plot::optics_figure(&report, &water);
        crate::output::write_png(path, &img)?;
        if !args.json {
            writeln!(out, "plot written to {}", path.display()).context("write to stdout")?;
        }
    }
    Ok(())
}
