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
    /// Solve the radiative transfer of the water column (16 bands, flat calm sea, the default
    /// scene's Preetham sky, sun at --sun-zenith-deg) and print the light field at --depths-m
    /// instead of the IOPs (--depth-m and --wavelengths-nm are not used).
    #[arg(long)]
    pub light_field: bool,
    /// With --light-field: a Lambertian floor (the default scene's sand) at this depth [m]
    /// (greater than 0 to 1000); without it, deep water.
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = crate::cli::number_parser(FLOOR_DEPTH_M))]
    pub floor_depth_m: Option<f64>,
    /// With --light-field: the depths to report [m], a comma list within 0 and the column's
    /// depth (the floor's, or 200 m of deep water) [default: 0,5,10,20,40].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub depths_m: Option<String>,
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
    if args.light_field {
        return run_light_field(args, out);
    }
    for (given, flag) in [(args.floor_depth_m.is_some(), "--floor-depth-m"), (args.depths_m.is_some(), "--depths-m")] {
        if given {
            return Err(CliError::Usage(format!("{flag}: only used with --light-field")));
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

// --- `--light-field`: the column's radiative transfer (docs/light_field.md) ---

/// The deep-water column without `--floor-depth-m` [m]: the optics tables reach this depth,
/// the solver continues below with the deepest optics (deep water, no floor).
pub const DEEP_COLUMN_M: f64 = 200.0;
/// `--floor-depth-m` (below ~950 m even the clearest water's blue is under e^−16 of the surface's).
pub const FLOOR_DEPTH_M: undersea_validate::Limit = undersea_validate::Limit::above(0.0, 1000.0, "m");
/// `--depths-m` when not given.
pub const DEFAULT_DEPTHS_M: &str = "0,5,10,20,40";
/// Most depths in `--depths-m`.
pub const MAX_DEPTHS: usize = 64;
/// The sun's-plane radiance is reported every this many degrees of viewing zenith angle.
pub const SUN_PLANE_STEP_DEG: f64 = 15.0;
/// ... and drawn every this many.
const PLOT_STEP_DEG: f64 = 2.5;
/// Samples of the plotted depth profiles.
const PROFILE_POINTS: usize = 161;
/// Photopic luminous efficacy [lm/W]: broadband = 683 Σ_b ȳ_b · value_b (lux, cd/m²).
pub const PHOTOPIC_LM_PER_W: f64 = 683.0;

/// One depth's light field, for one band [W/(m²·nm), W/(m²·sr·nm)] or broadband
/// (photopic: lux, cd/m²). Radiances are of the diffuse light (the unscattered sun
/// beam is a δ toward the refracted sun and is not in them); E_d includes the beam.
#[derive(Debug, Clone, Serialize)]
pub struct LightFieldValues {
    /// Planar down-welling irradiance, diffuse + sun beam · μ₀.
    pub ed: f64,
    /// Its diffuse part.
    pub ed_diffuse: f64,
    pub eu: f64,
    /// Scalar irradiance of the diffuse light plus the sun beam.
    pub eo: f64,
    /// Irradiance reflectance E_u / E_d.
    pub r: f64,
    /// −d ln E_d/dz at this depth from the solver's nodes around it [1/m].
    pub kd: f64,
    /// The same from the optics tables' ∫K_d (the model the renderer's attenuation uses).
    pub kd_tables: f64,
    /// ln(E_d(previous depth) / E_d(this depth)) / Δz over the layer from the previous listed depth (null for the first).
    pub kd_layer: Option<f64>,
    /// Radiance seen looking straight up (propagating down, μ = +1).
    pub l_zenith: f64,
    /// Radiance seen looking straight down (the up-welling radiance, μ = −1).
    pub l_nadir: f64,
    pub nadir_zenith: f64,
    /// Radiance in the sun's plane at the report's `view_zenith_deg`.
    pub sun_plane: Vec<f64>,
}

/// One listed depth: broadband values at the top level, per band in `bands`.
#[derive(Debug, Clone, Serialize)]
pub struct LightFieldDepth {
    pub depth_m: f64,
    #[serde(flatten)]
    pub broadband: LightFieldValues,
    /// Per band, in the order of `band_nm`.
    pub bands: Vec<LightFieldValues>,
}

/// Dense curves for `--plot` (not in the JSON).
#[derive(Debug, Clone, Default)]
pub struct LightFieldPlot {
    pub view_zenith_deg: Vec<f64>,
    /// `[depth][angle]`: broadband sun's-plane radiance / E_d [1/sr].
    pub sun_plane_per_ed: Vec<Vec<f64>>,
    pub depth_m: Vec<f64>,
    /// Broadband profiles on `depth_m` (lux; 1/m).
    pub ed: Vec<f64>,
    pub eu: Vec<f64>,
    pub eo: Vec<f64>,
    pub kd: Vec<f64>,
    pub kd_tables: Vec<f64>,
}

/// `undersea optics --light-field` (the JSON document).
#[derive(Debug, Clone, Serialize)]
pub struct LightFieldReport {
    pub preset: Option<String>,
    pub chl_surface_mg_m3: f64,
    pub phytoplankton: &'static str,
    pub sun_zenith_deg: f64,
    /// The refracted sun's zenith angle below the flat surface.
    pub sun_zenith_water_deg: f64,
    /// Half-angle of Snell's window below the surface, asin(1/n) [deg].
    pub snell_window_deg: f64,
    /// The floor's depth, or null for deep water.
    pub floor_depth_m: Option<f64>,
    /// The depths `--depths-m` may list: 0 to this.
    pub column_depth_m: f64,
    /// The solve's deepest node. Each band's solve stops where it is darker than e^−16 of the
    /// surface; below, its values continue with the optics tables' K_d.
    pub solved_depth_m: f64,
    /// Wall time of the optics tables, the solve and the read-out [s].
    pub solve_s: f64,
    /// What the broadband values are.
    pub broadband: &'static str,
    pub band_nm: Vec<f64>,
    /// Viewing zenith angles of `sun_plane` [deg]: 0 looking straight up, positive toward the sun, ±180 straight down.
    pub view_zenith_deg: Vec<f64>,
    pub depths: Vec<LightFieldDepth>,
    #[serde(skip)]
    pub plot: LightFieldPlot,
}

/// Scene keys → the flags that set them.
fn scene_flag(key: &str) -> String {
    match key {
        "sun.zenith_deg" => "--sun-zenith-deg".into(),
        "terrain.depth_m" => "--floor-depth-m".into(),
        other => other.strip_prefix("water.optics.").map(crate::cli::flag_for).unwrap_or_else(|| other.to_string()),
    }
}

/// The `--depths-m` list: numbers within 0 and `column_m`, sorted, duplicates dropped.
pub fn parse_depths(spec: &str, column_m: f64) -> Result<Vec<f64>, CliError> {
    let limit = undersea_validate::Limit::closed(0.0, column_m, "m");
    let bad = |what: String| CliError::Usage(format!("--depths-m: {what} (a comma list of depths, allowed range {})", limit.describe()));
    if spec.trim().is_empty() {
        return Err(bad("the list is empty".into()));
    }
    let mut v = Vec::new();
    for part in spec.split(',') {
        let x: f64 = part.trim().parse().map_err(|_| bad(format!("'{}' is not a number", part.trim())))?;
        v.push(limit.check("--depths-m", x).map_err(|e| CliError::Usage(e.to_string()))?);
    }
    if v.len() > MAX_DEPTHS {
        return Err(bad(format!("{} depths given, at most {MAX_DEPTHS} are allowed", v.len())));
    }
    v.sort_by(f64::total_cmp);
    v.dedup();
    Ok(v)
}

/// The viewing zenith angles from −180° to 180° every `step` degrees.
fn view_angles(step: f64) -> Vec<f64> {
    let n = (180.0 / step).round() as i64;
    (-n..=n).map(|i| i as f64 * step).collect()
}

/// Per band and depth: [E_d, E_d diffuse, E_u, E_o, L_zenith, L_nadir, sun's plane at `angles`…].
const ED: usize = 0;
const ED_DIFFUSE: usize = 1;
const EU: usize = 2;
const EO: usize = 3;
const L_ZENITH: usize = 4;
const L_NADIR: usize = 5;
const PLANE: usize = 6;

impl OpticsArgs {
    /// The scene of `--light-field`: the default scene with these flags' water and sun, a flat calm
    /// sea, a flat floor at `--floor-depth-m` or deep water; and the column's depth.
    pub fn light_field_scene(&self) -> Result<(undersea_scene::Scene, Option<f64>, f64), CliError> {
        let settings = self.settings()?;
        let mut scene = undersea_scene::Scene::default();
        let o = &mut scene.water.optics;
        o.preset = settings.preset;
        o.chl_mg_m3 = settings.chl_mg_m3;
        o.chl_peak_mg_m2 = settings.chl_peak_mg_m2;
        o.chl_peak_depth_m = settings.chl_peak_depth_m;
        o.chl_peak_width_m = settings.chl_peak_width_m;
        o.phytoplankton = settings.phytoplankton;
        scene.sun.zenith_deg = self.sun_zenith_deg;
        scene.water.surface.wind_mps = 0.0;
        scene.terrain.kind = undersea_scene::scene::TerrainKind::Flat;
        scene.terrain.relief_m = 0.0;
        let floor = match self.floor_depth_m {
            Some(m) => Some(FLOOR_DEPTH_M.check("floor_depth_m", m).map_err(usage)?),
            None => None,
        };
        // The frame's tables reach the floor + 10 m; deep water's column is the tables' depth.
        scene.terrain.depth_m = floor.unwrap_or(DEEP_COLUMN_M - 10.0);
        scene.validate().map_err(|e| CliError::from_validation(e, scene_flag))?;
        Ok((scene, floor, floor.unwrap_or(DEEP_COLUMN_M)))
    }

    /// Solves the column and evaluates the light field at `--depths-m`.
    pub fn light_field_report(&self) -> Result<LightFieldReport, CliError> {
        let (scene, floor, column_m) = self.light_field_scene()?;
        let depths = parse_depths(self.depths_m.as_deref().unwrap_or(DEFAULT_DEPTHS_M), column_m)?;
        let water = scene.water.optics.water().map_err(usage)?;
        let start = std::time::Instant::now();
        let world = undersea_world::World::new(&scene).map_err(|e| CliError::Usage(e.to_string()))?;
        let mut column_scene = scene.clone();
        if floor.is_none() {
            // Below the tables' depth: `solve_fields` treats the column as deep water.
            column_scene.terrain.depth_m = 10_000.0;
        }
        let solved = undersea_world::light_field::solve_fields(&column_scene, &world);
        let tables = &world.tables;
        let bands = &world.bands;
        let nb = bands.count();
        let wy: Vec<f64> = bands.xyz_weights().iter().map(|w| PHOTOPIC_LM_PER_W * w[1]).collect();
        let fine = view_angles(PLOT_STEP_DEG);
        let every = (SUN_PLANE_STEP_DEG / PLOT_STEP_DEG).round() as usize;
        let coarse: Vec<usize> = (0..fine.len()).filter(|i| (i % every) == 0).collect();
        // Each band's nodes are spaced h apart, to the depth where that band is darker than e^-16.
        let solved_depth_m = solved.fields.iter().flatten().map(|f| f.depth_m.last().copied().unwrap_or(0.0)).reduce(f64::max).ok_or_else(|| CliError::Runtime(anyhow::anyhow!("light field: no band has daylight")))?;
        let h = solved.depth_step_m / solved.sub as f64;
        let z_plot = depths.last().copied().filter(|z| *z > 0.0).unwrap_or(column_m.min(40.0));
        let profile: Vec<f64> = (0..PROFILE_POINTS).map(|i| z_plot * i as f64 / (PROFILE_POINTS - 1) as f64).collect();
        // The depths around z for K_d.
        let around = |z: f64| ((z - h).max(0.0), (z + h).min(column_m));
        let width = PLANE + fine.len();

        // Per band: the values at the listed depths, at the profile's depths, and E_d around each.
        struct BandSamples {
            at: Vec<Vec<f64>>,
            ed_around: Vec<(f64, f64)>,
            profile: Vec<Vec<f64>>,
            profile_around: Vec<(f64, f64)>,
        }
        use rayon::prelude::*;
        let per_band: Vec<BandSamples> = (0..nb)
            .into_par_iter()
            .map(|b| {
                let Some(f) = &solved.fields[b] else {
                    let zero = |n: usize| vec![vec![0.0; width]; n];
                    return BandSamples { at: zero(depths.len()), ed_around: vec![(0.0, 0.0); depths.len()], profile: zero(profile.len()), profile_around: vec![(0.0, 0.0); profile.len()] };
                };
                let nodes = &f.depth_m;
                let last = nodes.len() - 1;
                // The radiance at every node toward the zenith, the nadir and the sun's plane's angles.
                let directions: Vec<(f64, f64)> = [(1.0, 0.0), (-1.0, 0.0)]
                    .into_iter()
                    .chain(fine.iter().map(|&deg: &f64| (deg.to_radians().cos(), if deg > 0.0 { 0.0 } else { std::f64::consts::PI })))
                    .collect();
                let columns = f.radiance_columns(&directions);
                let node = |k: usize, plane: bool| -> Vec<f64> {
                    let e = f.irradiance(k);
                    let beam = f.sun_beam[k];
                    let mut v = vec![e.down + beam * f.sun_cos, e.down, e.up, e.scalar + beam, columns[0][k], columns[1][k]];
                    if plane {
                        v.extend(columns[2..].iter().map(|c| c[k]));
                    }
                    v
                };
                let sample = |z: f64, plane: bool| -> Vec<f64> {
                    if z >= nodes[last] {
                        let s = (-(tables.kd_integral(b, z) - tables.kd_integral(b, nodes[last]))).exp();
                        return node(last, plane).iter().map(|v| v * s).collect();
                    }
                    let k = nodes.partition_point(|&n| n <= z).clamp(1, last) - 1;
                    let t = (z - nodes[k]) / (nodes[k + 1] - nodes[k]);
                    node(k, plane).iter().zip(node(k + 1, plane)).map(|(a, b)| a + t * (b - a)).collect()
                };
                let ed_around = |z: f64| {
                    let (lo, hi) = around(z);
                    (sample(lo, false)[ED], sample(hi, false)[ED])
                };
                BandSamples {
                    at: depths.iter().map(|&z| sample(z, true)).collect(),
                    ed_around: depths.iter().map(|&z| ed_around(z)).collect(),
                    profile: profile.iter().map(|&z| sample(z, true)).collect(),
                    profile_around: profile.iter().map(|&z| ed_around(z)).collect(),
                }
            })
            .collect();

        let kd_of = |(lo, hi): (f64, f64), z: f64| {
            let (a, b) = around(z);
            (lo / hi).ln() / (b - a)
        };
        let table_ed = |b: usize, z: f64| solved.e0[b] * (-tables.kd_integral(b, z)).exp();
        let kd_table_band = |b: usize, z: f64| {
            let (lo, hi) = around(z);
            (tables.kd_integral(b, hi) - tables.kd_integral(b, lo)) / (hi - lo)
        };
        let kd_table_broad = |z: f64| {
            let (lo, hi) = around(z);
            let (e_lo, e_hi) = (0..nb).fold((0.0, 0.0), |(p, q), b| (p + wy[b] * table_ed(b, lo), q + wy[b] * table_ed(b, hi)));
            (e_lo / e_hi).ln() / (hi - lo)
        };
        let values = |v: &[f64], around: (f64, f64), z: f64, kd_tables: f64, kd_layer: Option<f64>| LightFieldValues {
            ed: v[ED],
            ed_diffuse: v[ED_DIFFUSE],
            eu: v[EU],
            eo: v[EO],
            r: v[EU] / v[ED],
            kd: kd_of(around, z),
            kd_tables,
            kd_layer,
            l_zenith: v[L_ZENITH],
            l_nadir: v[L_NADIR],
            nadir_zenith: v[L_NADIR] / v[L_ZENITH],
            sun_plane: coarse.iter().map(|&i| v[PLANE + i]).collect(),
        };
        let broad = |rows: &dyn Fn(usize) -> (Vec<f64>, (f64, f64))| -> (Vec<f64>, (f64, f64)) {
            let mut sum = vec![0.0; width];
            let (mut lo, mut hi) = (0.0, 0.0);
            for (b, w) in wy.iter().enumerate() {
                let (v, (l, h)) = rows(b);
                for (s, x) in sum.iter_mut().zip(&v) {
                    *s += w * x;
                }
                lo += w * l;
                hi += w * h;
            }
            (sum, (lo, hi))
        };
        let layer = |ed: &dyn Fn(usize) -> f64, i: usize| (i > 0).then(|| (ed(i - 1) / ed(i)).ln() / (depths[i] - depths[i - 1]));

        let mut out = Vec::with_capacity(depths.len());
        let mut plane_per_ed = Vec::with_capacity(depths.len());
        for (i, &z) in depths.iter().enumerate() {
            let bands_v: Vec<LightFieldValues> = (0..nb)
                .map(|b| {
                    let s = &per_band[b];
                    values(&s.at[i], s.ed_around[i], z, kd_table_band(b, z), layer(&|j| s.at[j][ED], i))
                })
                .collect();
            let (v, around_b) = broad(&|b| (per_band[b].at[i].clone(), per_band[b].ed_around[i]));
            let ed_broad = |j: usize| (0..nb).map(|b| wy[b] * per_band[b].at[j][ED]).sum::<f64>();
            plane_per_ed.push(v[PLANE..].iter().map(|l| l / v[ED]).collect());
            out.push(LightFieldDepth { depth_m: z, broadband: values(&v, around_b, z, kd_table_broad(z), layer(&ed_broad, i)), bands: bands_v });
        }
        let mut plot = LightFieldPlot { view_zenith_deg: fine.clone(), sun_plane_per_ed: plane_per_ed, depth_m: profile.clone(), ..Default::default() };
        for (i, &z) in profile.iter().enumerate() {
            let (v, around_b) = broad(&|b| (per_band[b].profile[i].clone(), per_band[b].profile_around[i]));
            plot.ed.push(v[ED]);
            plot.eu.push(v[EU]);
            plot.eo.push(v[EO]);
            plot.kd.push(kd_of(around_b, z));
            plot.kd_tables.push(kd_table_broad(z));
        }
        Ok(LightFieldReport {
            preset: scene.water.optics.preset.clone(),
            chl_surface_mg_m3: water.profile.concentration_mg_m3(0.0),
            phytoplankton: water.phytoplankton.name(),
            sun_zenith_deg: scene.sun.zenith_deg,
            sun_zenith_water_deg: world.sun.cos_water.clamp(-1.0, 1.0).acos().to_degrees(),
            snell_window_deg: (1.0 / scene.water.ior).asin().to_degrees(),
            floor_depth_m: floor,
            column_depth_m: column_m,
            solved_depth_m,
            solve_s: start.elapsed().as_secs_f64(),
            broadband: "photopic: 683 lm/W x sum over bands of the CIE 1931 y-bar weight x the band's value (E in lux, L in cd/m^2)",
            band_nm: (0..nb).map(|b| bands.centre_nm(b)).collect(),
            view_zenith_deg: coarse.iter().map(|&i| fine[i]).collect(),
            depths: out,
            plot,
        })
    }
}

fn write_light_field(r: &LightFieldReport, out: &mut dyn Write) -> std::io::Result<()> {
    match &r.preset {
        Some(p) => writeln!(out, "light field (radiative transfer): water preset {p}, {} phytoplankton", r.phytoplankton)?,
        None => writeln!(out, "light field (radiative transfer): Case-1 water, C(0) = {} mg/m^3, {} phytoplankton", r.chl_surface_mg_m3, r.phytoplankton)?,
    }
    let bottom = match r.floor_depth_m {
        Some(m) => format!("a sand floor at {m} m"),
        None => format!("deep water (the tables to {} m, their deepest optics below)", r.column_depth_m),
    };
    writeln!(out, "  sun zenith {} deg ({:.1} deg below the surface), Preetham sky, flat calm sea, {bottom}", r.sun_zenith_deg, r.sun_zenith_water_deg)?;
    writeln!(out, "  {} bands {:.0}-{:.0} nm; solved to {:.1} m in {:.2} s", r.band_nm.len(), r.band_nm.first().unwrap_or(&0.0), r.band_nm.last().unwrap_or(&0.0), r.solved_depth_m, r.solve_s)?;
    writeln!(out, "  E_d = diffuse + sun beam; L = the diffuse radiance (the sun beam excluded); K_d = -d ln E_d/dz (solver; optics tables)")?;
    writeln!(out)?;
    writeln!(out, "broadband, photopic (683 lm/W x CIE y-bar): E in lux, L in cd/m^2")?;
    let head = |out: &mut dyn Write, first: &str, unit: &str, e: &str, l: &str| -> std::io::Result<()> {
        writeln!(out, "{first:>7} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} {:>9}", "E_d", "E_d,diff", "E_u", "E_o", "R", "K_d", "K_d,tab", "K_d,lay", "L_zenith", "L_nadir", "nadir/zen")?;
        writeln!(out, "{unit:>7} {e:>10} {e:>10} {e:>10} {e:>10} {:>8} {:>8} {:>8} {:>8} {l:>10} {l:>10} {:>9}", "", "1/m", "1/m", "1/m", "")
    };
    let row = |out: &mut dyn Write, first: String, v: &LightFieldValues| -> std::io::Result<()> {
        let lay = v.kd_layer.map_or("-".to_string(), |k| format!("{k:.4}"));
        writeln!(
            out,
            "{first:>7} {:>10.4e} {:>10.4e} {:>10.4e} {:>10.4e} {:>8.5} {:>8.4} {:>8.4} {lay:>8} {:>10.4e} {:>10.4e} {:>9.5}",
            v.ed, v.ed_diffuse, v.eu, v.eo, v.r, v.kd, v.kd_tables, v.l_zenith, v.l_nadir, v.nadir_zenith
        )
    };
    head(out, "depth", "m", "lux", "cd/m^2")?;
    for d in &r.depths {
        row(out, format!("{}", d.depth_m), &d.broadband)?;
    }
    writeln!(out)?;
    writeln!(out, "radiance in the sun's plane, broadband [cd/m^2]; viewing zenith angle: 0 looking up, + toward the sun, 180 looking down")?;
    write!(out, "{:>7}", "angle")?;
    for d in &r.depths {
        write!(out, " {:>10}", format!("{} m", d.depth_m))?;
    }
    writeln!(out)?;
    for (a, deg) in r.view_zenith_deg.iter().enumerate() {
        write!(out, "{deg:>7}")?;
        for d in &r.depths {
            write!(out, " {:>10.4e}", d.broadband.sun_plane[a])?;
        }
        writeln!(out)?;
    }
    for d in &r.depths {
        writeln!(out)?;
        writeln!(out, "per band at {} m: E in W/(m^2 nm), L in W/(m^2 sr nm)", d.depth_m)?;
        head(out, "lambda", "nm", "", "")?;
        for (b, v) in d.bands.iter().enumerate() {
            row(out, format!("{:.1}", r.band_nm[b]), v)?;
        }
    }
    Ok(())
}

fn run_light_field(args: &OpticsArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let report = args.light_field_report()?;
    if args.json {
        serde_json::to_writer(&mut *out, &report).context("write JSON")?;
        writeln!(out).context("write to stdout")?;
    } else {
        write_light_field(&report, out).context("write to stdout")?;
    }
    if let Some(path) = &args.plot {
        let img = crate::plot::light_field_figure(&report);
        crate::output::write_png(path, &img)?;
        if !args.json {
            writeln!(out, "plot written to {}", path.display()).context("write to stdout")?;
        }
    }
    Ok(())
}
