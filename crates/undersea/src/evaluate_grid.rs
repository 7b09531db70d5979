//! The light-field grid of `undersea evaluate` (issue 14): the real-time
//! image against the reference over every combination of view, sun, water,
//! sky, particles and floor, written down here before measuring. Per case:
//! the mean luminance ratio, the ratio of each third of the rows (top, middle,
//! bottom) and the ΔE2000 of the mean colours; the bars are 5%, 8% and 1.5.

use std::io::Write;

use anyhow::Context;
use undersea_render::renderer::Renderer;
use undersea_scene::load_scene;

use crate::cli::CliError;
use crate::compare_cmd::XyzImage;
use crate::evaluate_cmd::mean_colour_delta_e;
use crate::render_cmd::gpu_error;

/// Camera pitch of the views [deg]: straight down, 45° down, level, 30° up.
pub const PITCHES_DEG: [f64; 4] = [-90.0, -45.0, 0.0, 30.0];
pub const SUN_ZENITHS_DEG: [f64; 3] = [0.0, 30.0, 60.0];
pub const CHLOROPHYLLS_MG_M3: [f64; 3] = [0.05, 0.5, 5.0];
pub const SKIES: [&str; 2] = ["preetham", "uniform"];
pub const PARTICLES: [&str; 2] = ["petzold", "henyey-greenstein"];
/// Floor depth [m]; "none" is a black floor at 200 m (no light comes back from there).
pub const FLOORS: [Option<f64>; 2] = [Some(12.0), None];
/// The camera's depth [m] and its azimuth from the sun's [deg].
pub const CAMERA_DEPTH_M: f64 = 5.0;
pub const CAMERA_AZIMUTH_FROM_SUN_DEG: f64 = 90.0;

/// One case of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridCase {
    pub pitch_deg: f64,
    pub sun_zenith_deg: f64,
    pub chl_mg_m3: f64,
    pub sky: &'static str,
    pub particles: &'static str,
    pub floor_m: Option<f64>,
}

impl GridCase {
    pub fn name(&self) -> String {
        format!(
            "pitch {:+} sun {} chl {} {} {} floor {}",
            self.pitch_deg, self.sun_zenith_deg, self.chl_mg_m3, self.sky, self.particles,
            self.floor_m.map_or("none".to_string(), |d| format!("{d} m"))
        )
    }

    /// The scene's `--set` list (without the image size).
    pub fn sets(&self) -> Vec<String> {
        let mut v: Vec<String> = vec![
            "water.surface.wind_mps=0".into(),
            "terrain.kind=flat".into(),
            format!("water.optics.chl_mg_m3={}", self.chl_mg_m3),
            "water.optics.chl_peak_mg_m2=0".into(),
            format!("water.optics.particle_phase=\"{}\"", self.particles),
            format!("sky.model=\"{}\"", self.sky),
            format!("camera.position_m=[0,{},0]", -CAMERA_DEPTH_M),
            format!("camera.yaw_deg={CAMERA_AZIMUTH_FROM_SUN_DEG}"),
            format!("camera.pitch_deg={}", self.pitch_deg),
            format!("sun.zenith_deg={}", self.sun_zenith_deg),
            "sun.azimuth_deg=0".into(),
            "caustics.surface=false".into(),
            "caustics.volume=false".into(),
        ];
        match self.floor_m {
            Some(d) => v.extend([format!("terrain.depth_m={d}"), "terrain.albedo=sand".into()]),
            None => v.extend(["terrain.depth_m=200".into(), "terrain.albedo=0".into()]),
        }
        v
    }
}

/// The whole grid (288 cases), or CI's subset: one case per view, the rest varied along the diagonal.
pub fn cases(ci: bool) -> Vec<GridCase> {
    let mut v = Vec::new();
    for &floor_m in &FLOORS {
        for &particles in &PARTICLES {
            for &sky in &SKIES {
                for &chl_mg_m3 in &CHLOROPHYLLS_MG_M3 {
                    for &sun_zenith_deg in &SUN_ZENITHS_DEG {
                        for &pitch_deg in &PITCHES_DEG {
                            v.push(GridCase { pitch_deg, sun_zenith_deg, chl_mg_m3, sky, particles, floor_m });
                        }
                    }
                }
            }
        }
    }
    if ci {
        let pick = [(0, 1, 1, 0, 0, 0), (1, 0, 2, 1, 1, 0), (2, 2, 0, 0, 1, 1), (3, 1, 1, 1, 0, 1)];
        return pick
            .iter()
            .map(|&(p, s, c, k, q, f)| GridCase { pitch_deg: PITCHES_DEG[p], sun_zenith_deg: SUN_ZENITHS_DEG[s], chl_mg_m3: CHLOROPHYLLS_MG_M3[c], sky: SKIES[k], particles: PARTICLES[q], floor_m: FLOORS[f] })
            .collect();
    }
    v
}

/// The measured figures of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct GridResult {
    pub case: GridCase,
    pub ratio: f64,
    pub thirds: [f64; 3],
    pub mean_colour_de: f64,
    /// The reference's Monte Carlo error: the standard error of the mean of its
    /// [`REFERENCE_BATCHES`] independent batches, relative, the largest of the whole
    /// image's and the thirds'.
    pub mc_error: f64,
    /// The reference's samples per pixel (the grid's, or more where it was noisy).
    pub reference_spp: u32,
}

impl GridResult {
    pub fn met(&self) -> bool {
        (self.ratio - 1.0).abs() <= 0.05 && self.thirds.iter().all(|t| (t - 1.0).abs() <= 0.08) && self.mean_colour_de <= 1.5
    }
}

fn mean_y_rows(img: &XyzImage, rows: std::ops::Range<usize>) -> f64 {
    let n = rows.len() * img.width;
    rows.flat_map(|y| (0..img.width).map(move |x| y * img.width + x)).map(|i| img.xyz[i][1]).sum::<f64>() / n as f64
}

/// Independent batches of the reference (different seeds): their scatter gives its Monte Carlo error.
pub const REFERENCE_BATCHES: usize = 8;
/// A case whose reference error is above this gets twice the samples, again and again
/// up to its `max_spp` (written down before the grid was re-measured with it, 2026-12-24).
pub const REFINE_ABOVE_ERROR: f64 = 0.02;

/// Measures one case: real-time (`renderer`) and reference (`spp`, doubled while its
/// Monte Carlo error exceeds [`REFINE_ABOVE_ERROR`], up to `max_spp`) at `width` × `height`.
pub fn measure(renderer: &Renderer, case: &GridCase, width: u32, height: u32, spp: u32, max_spp: u32) -> Result<GridResult, CliError> {
    let mut sets = case.sets();
    sets.extend([format!("render.width={width}"), format!("render.height={height}")]);
    let scene = load_scene(None, &sets).map_err(|e| CliError::Usage(e.to_string()))?;
    let rt = renderer.render(&scene).map_err(gpu_error)?;
    let img = |xyz: &[[f32; 3]]| XyzImage { width: width as usize, height: height as usize, xyz: xyz.iter().map(|p| [p[0] as f64, p[1] as f64, p[2] as f64]).collect() };
    let a = img(&rt.xyz);
    let h = height as usize;
    let third = |k: usize| k * h / 3..(k + 1) * h / 3;
    let batch_spp = (spp / REFERENCE_BATCHES as u32).max(1);
    let render_batch = |samples: u32, seed: u64| {
        undersea_reference::Reference::render_with(&scene, samples, seed, undersea_reference::tracer::MAX_BOUNCES, &|_| {})
            .map(|r| img(&r.xyz))
            .map_err(|e| CliError::Usage(e.to_string()))
    };
    let mut batches: Vec<XyzImage> = (0..REFERENCE_BATCHES).map(|j| render_batch(batch_spp, 1 + j as u64)).collect::<Result<_, _>>()?;
    let mc_error_of = |batches: &[XyzImage]| {
        // The standard error of the batches' mean, relative to it, the largest of the
        // whole image's and the thirds'.
        [0..h, third(0), third(1), third(2)]
            .into_iter()
            .map(|rows| {
                let y: Vec<f64> = batches.iter().map(|b| mean_y_rows(b, rows.clone())).collect();
                let n = y.len() as f64;
                let mean = y.iter().sum::<f64>() / n;
                let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
                (var / n).sqrt() / mean.max(1e-30)
            })
            .fold(0.0, f64::max)
    };
    let mut mc_error = mc_error_of(&batches);
    // Samples per batch; each doubling renders one more image per batch with as many
    // samples as the batch has (its own seed) and averages the two.
    let mut per_batch = batch_spp;
    let mut doublings = 0u64;
    while mc_error > REFINE_ABOVE_ERROR && 2 * per_batch * REFERENCE_BATCHES as u32 <= max_spp {
        doublings += 1;
        for (j, batch) in batches.iter_mut().enumerate() {
            let more = render_batch(per_batch, 1 + j as u64 + REFERENCE_BATCHES as u64 * doublings)?;
            for (p, q) in batch.xyz.iter_mut().zip(&more.xyz) {
                for k in 0..3 {
                    p[k] = 0.5 * (p[k] + q[k]);
                }
            }
        }
        per_batch *= 2;
        mc_error = mc_error_of(&batches);
    }
    let n = batches.len() as f64;
    let b = XyzImage { width: a.width, height: a.height, xyz: (0..a.xyz.len()).map(|i| std::array::from_fn(|k| batches.iter().map(|x| x.xyz[i][k]).sum::<f64>() / n)).collect() };
    let thirds = [0, 1, 2].map(|k| mean_y_rows(&a, third(k)) / mean_y_rows(&b, third(k)));
    Ok(GridResult {
        case: case.clone(),
        ratio: mean_y_rows(&a, 0..h) / mean_y_rows(&b, 0..h),
        thirds,
        mean_colour_de: mean_colour_delta_e(&b, &a),
        mc_error,
        reference_spp: per_batch * REFERENCE_BATCHES as u32,
    })
}

/// Runs `cases`, printing a line per case.
pub fn run(renderer: &Renderer, cases: &[GridCase], width: u32, height: u32, spp: u32, max_spp: u32, out: &mut dyn Write) -> Result<Vec<GridResult>, CliError> {
    let mut v = Vec::with_capacity(cases.len());
    for c in cases {
        let r = measure(renderer, c, width, height, spp, max_spp)?;
        writeln!(out, "{:<60} ratio {:.3}  thirds {:.3} {:.3} {:.3}  ΔE {:.2}  MC ±{:.1}% ({} spp)  {}", c.name(), r.ratio, r.thirds[0], r.thirds[1], r.thirds[2], r.mean_colour_de, 100.0 * r.mc_error, r.reference_spp, if r.met() { "met" } else { "NOT MET" }).context("write")?;
        v.push(r);
    }
    Ok(v)
}

/// The grid's section of docs/EVALUATION.md.
pub fn markdown(results: &[GridResult], width: u32, height: u32, spp: u32, max_spp: u32, seconds: f64) -> String {
    let met = results.iter().filter(|r| r.met()).count();
    let mut s = String::from("\n## The light field over a grid of views, suns, waters, skies, particles and floors\n\n");
    s += &format!(
        "Every combination of: camera pitch {:?}° ({} m deep, {}° in azimuth from the sun), sun zenith {:?}°, uniform chlorophyll {:?} mg/m³, sky {:?}, particles {:?} (Henyey–Greenstein g = 0.924), a sand floor at 12 m or none (a black floor at 200 m); flat sea, {}×{} pixels, reference {} spp in {} independent batches, doubled while the standard error of the batches' mean exceeds {}% (of the image or a third), up to {} spp (the rule written down before measuring; the samples each case got are in the table). Bars (issue 14): mean luminance within 5%, each third of the rows within 8%, ΔE2000 of the mean colour ≤ 1.5. **{met} of {} cases meet all three.** The grid took {:.0} min on this machine (`undersea evaluate`; CI runs four of its cases in `crates/undersea/tests/evaluate_grid.rs`).\n\n",
        PITCHES_DEG, CAMERA_DEPTH_M, CAMERA_AZIMUTH_FROM_SUN_DEG, SUN_ZENITHS_DEG, CHLOROPHYLLS_MG_M3, SKIES, PARTICLES, width, height, spp, REFERENCE_BATCHES, 100.0 * REFINE_ABOVE_ERROR, max_spp, results.len(), seconds / 60.0
    );
    let noisy = results.iter().filter(|r| r.mc_error > REFINE_ABOVE_ERROR).count();
    let noisy_misses = results.iter().filter(|r| !r.met() && r.mc_error > REFINE_ABOVE_ERROR).count();
    s += &format!(
        "The reference's Monte Carlo error (the standard error of the mean of its batches, the largest over the image and its thirds) is in the table. {noisy} cases keep an error above {}% at their last samples ({noisy_misses} of them miss a bar: a miss there is not resolved by this many samples). With Henyey–Greenstein particles in turbid water the reference's noise is heavy-tailed (rare paths of large weight), so that its batches' scatter can understate its error.\n\n",
        100.0 * REFINE_ABOVE_ERROR
    );
    let worst = |f: &dyn Fn(&GridResult) -> f64| results.iter().map(f).fold(0.0, f64::max);
    s += &format!(
        "Worst over the grid: mean luminance {:.1}%, a third {:.1}%, ΔE {:.2}.\n\n",
        100.0 * worst(&|r| (r.ratio - 1.0).abs()),
        100.0 * worst(&|r| r.thirds.iter().map(|t| (t - 1.0).abs()).fold(0.0, f64::max)),
        worst(&|r| r.mean_colour_de)
    );
    s += "| pitch | sun | chl | sky | particles | floor | ratio | top | middle | bottom | ΔE | reference MC error | reference spp | met |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in results {
        let c = &r.case;
        s += &format!(
            "| {:+} | {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.1}% | {} | {} |\n",
            c.pitch_deg, c.sun_zenith_deg, c.chl_mg_m3, c.sky, c.particles, c.floor_m.map_or("none".into(), |d| format!("{d} m")), r.ratio, r.thirds[0], r.thirds[1], r.thirds[2], r.mean_colour_de, 100.0 * r.mc_error, r.reference_spp, if r.met() { "yes" } else { "**no**" }
        );
    }
    s
}
