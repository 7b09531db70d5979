//! `undersea evaluate`: the real-time renderer against the reference path
//! tracer on scenes that isolate one effect each, and the caustics pass against
//! CPU light tracing; writes the pictures and docs/EVALUATION.md.
//!
//! Image cases (flat sea, so that the reference is exact; the default renderer
//! settings): the water-column colour looking horizontally at 5 m for three
//! chlorophyll concentrations, Snell's window looking up from 4 m, a sand floor
//! at 5, 10 and 20 m looking down from 1 m. Figures per case (undersea compare's
//! normalisation, white = mean Y of the reference / 0.18): ΔE2000 of the mean
//! colours, mean per-pixel ΔE2000, relative error of the mean luminance.
//! Caustics: the floor map and two volume slices against `undersea_reference::caustics`.
//! Headline: the reference's time to reach the real-time image's error, over
//! the real-time frame time, on this machine.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use undersea_reference::caustics::{compare_maps, downsample, trace, MapComparison, PhotonSetup};
use undersea_render::frame::Frame;
use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;
use undersea_scene::{load_scene, Scene};

use crate::cli::CliError;
use crate::compare_cmd::{compare, delta_e_map, false_colour, XyzImage};
use crate::render_cmd::gpu_error;

#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// Folder for the pictures (created).
    #[arg(long, default_value = "docs/evaluation")]
    pub out_dir: PathBuf,
    /// The report (Markdown).
    #[arg(long, default_value = "docs/EVALUATION.md")]
    pub report: PathBuf,
    /// Image size of the cases.
    #[arg(long, default_value_t = 96)]
    pub width: u32,
    #[arg(long, default_value_t = 54)]
    pub height: u32,
    /// Reference samples per pixel.
    #[arg(long, default_value_t = 1024)]
    pub spp: u32,
    /// Light-traced photons per side for the caustics reference.
    #[arg(long, default_value_t = 2048)]
    pub photons: usize,
    /// The light-field grid (crate::evaluate_grid): all 288 cases, CI's 4, or none.
    #[arg(long, default_value = "full", value_parser = ["full", "ci", "none"])]
    pub grid: String,
    /// Image size of the grid's cases.
    #[arg(long, default_value_t = 32)]
    pub grid_width: u32,
    #[arg(long, default_value_t = 18)]
    pub grid_height: u32,
    /// Reference samples per pixel of the grid's cases.
    #[arg(long, default_value_t = 1024)]
    pub grid_spp: u32,
    /// The most reference samples per pixel of a grid case whose reference is noisy
    /// (its samples are doubled while its Monte Carlo error exceeds 2%; below --grid-spp: none added).
    #[arg(long, default_value_t = 8192)]
    pub grid_max_spp: u32,
}

/// One image case: name, what it isolates, the scene's --set list.
struct Case {
    name: String,
    effect: String,
    sets: Vec<String>,
    /// Whether the bar is on colour (water) or on luminance (floor).
    floor: bool,
}

fn flat_sea() -> Vec<String> {
    ["water.surface.wind_mps=0", "terrain.kind=flat"].iter().map(|s| s.to_string()).collect()
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    for chl in ["0.05", "0.5", "5"] {
        let mut sets = flat_sea();
        sets.extend(["terrain.depth_m=150".to_string(), format!("water.optics.chl_mg_m3={chl}"), "water.optics.chl_peak_mg_m2=0".into(), "camera.position_m=[0,-5,0]".into(), "camera.pitch_deg=0".into(), "camera.vfov_deg=40".into()]);
        v.push(Case { name: format!("water_chl_{chl}"), effect: format!("water colour, chlorophyll {chl} mg/m³, horizontal view at 5 m"), sets, floor: false });
    }
    let mut sets = flat_sea();
    sets.extend(["terrain.depth_m=150", "camera.position_m=[0,-4,0]", "camera.pitch_deg=90", "camera.vfov_deg=100"].iter().map(|s| s.to_string()));
    v.push(Case { name: "snell_window".into(), effect: "Snell's window, looking up from 4 m (default water)".into(), sets, floor: false });
    for depth in ["5", "10", "20"] {
        let mut sets = flat_sea();
        sets.extend([format!("terrain.depth_m={depth}"), "terrain.albedo=sand".into(), "camera.position_m=[0,-1,0]".into(), "camera.pitch_deg=-90".into(), "camera.vfov_deg=60".into()]);
        v.push(Case { name: format!("floor_{depth}m"), effect: format!("sand floor at {depth} m seen from 1 m (default water)"), sets, floor: true });
    }
    // An artificial light alone (issue 8): a rig spot over a sand floor, no daylight.
    let mut sets = flat_sea();
    sets.extend(["sky.model=none", "caustics.surface=false", "caustics.volume=false", "terrain.depth_m=16", "terrain.albedo=sand", "camera.position_m=[0,-10,0]", "camera.pitch_deg=-50", "camera.vfov_deg=60", "water.optics.chl_mg_m3=0.5", "water.optics.chl_peak_mg_m2=0", "render.exposure_ev=3",
        "lights=[{kind=\"spot\", mount=\"rig\", position_m=[0.6,0.2,0], yaw_deg=-5, pitch_deg=-5, inner_cone_deg=20, outer_cone_deg=30, luminous_flux_lm=3000, spectrum=\"led-b4\"}]"].iter().map(|s| s.to_string()));
    v.push(Case { name: "rig_light".into(), effect: "a 3000 lm LED-B4 rig spot over a sand floor 6 m below, no daylight, chlorophyll 0.5 mg/m³".into(), sets, floor: true });
    v
}

struct CaseResult {
    name: String,
    effect: String,
    floor: bool,
    mean_colour_de: f64,
    pixel_de: f64,
    luminance_err: f64,
    rt_ms: f64,
    ref_s: f64,
}

fn image(w: u32, h: u32, xyz: &[[f32; 3]]) -> XyzImage {
    XyzImage { width: w as usize, height: h as usize, xyz: xyz.iter().map(|p| [p[0] as f64, p[1] as f64, p[2] as f64]).collect() }
}

fn mean(img: &XyzImage) -> [f64; 3] {
    let n = img.xyz.len() as f64;
    std::array::from_fn(|k| img.xyz.iter().map(|p| p[k]).sum::<f64>() / n)
}

/// ΔE2000 between the mean colours of two images (white: mean Y of `reference` / 0.18).
pub fn mean_colour_delta_e(reference: &XyzImage, image: &XyzImage) -> f64 {
    let (a, b) = (mean(reference), mean(image));
    let one = |c: [f64; 3]| XyzImage { width: 1, height: 1, xyz: vec![c] };
    delta_e_map(&one(a), &one(b), (a[1] / 0.18).max(1e-30))[0]
}

/// rt | reference | ΔE false colour, each scaled ×2, as one PNG.
fn write_triptych(path: &Path, rt: &XyzImage, reference: &XyzImage, render: &undersea_scene::scene::Render) -> Result<(), CliError> {
    let (w, h) = (rt.width, rt.height);
    let f32s = |img: &XyzImage| img.xyz.iter().map(|p| [p[0] as f32, p[1] as f32, p[2] as f32]).collect::<Vec<_>>();
    // Both halves at one exposure (the reference's, when metered).
    let display = undersea_world::tonemap::Display::for_image(render, &f32s(reference));
    let tone = |img: &XyzImage| undersea_world::tonemap::xyz_to_srgb8(&f32s(img), &display);
    let (a, b) = (tone(rt), tone(reference));
    let (_, de) = compare(reference, rt);
    let mut out = image::RgbImage::new((3 * w * 2) as u32, (h * 2) as u32);
    for y in 0..h * 2 {
        for x in 0..w * 2 {
            let i = (y / 2) * w + x / 2;
            out.put_pixel(x as u32, y as u32, image::Rgb(a[i]));
            out.put_pixel((x + 2 * w) as u32, y as u32, image::Rgb(b[i]));
            out.put_pixel((x + 4 * w) as u32, y as u32, image::Rgb(false_colour(de[i])));
        }
    }
    crate::output::write_png(path, &out)?;
    Ok(())
}

fn reference(scene: &Scene, spp: u32, seed: u64) -> Result<(XyzImage, f64), CliError> {
    reference_with(scene, spp, seed, undersea_reference::tracer::MAX_BOUNCES)
}

fn reference_with(scene: &Scene, spp: u32, seed: u64, max_events: u32) -> Result<(XyzImage, f64), CliError> {
    let t = Instant::now();
    let r = undersea_reference::Reference::render_with(scene, spp, seed, max_events, &|_| {}).map_err(|e| CliError::Usage(e.to_string()))?;
    Ok((image(r.width, r.height, &r.xyz), t.elapsed().as_secs_f64()))
}

/// The real-time still and its frame time (the second of two renders) [ms].
fn realtime(r: &Renderer, scene: &Scene) -> Result<(XyzImage, f64), CliError> {
    r.render(scene).map_err(gpu_error)?;
    let t = Instant::now();
    let out = r.render(scene).map_err(gpu_error)?;
    Ok((image(out.width, out.height, &out.xyz), t.elapsed().as_secs_f64() * 1e3))
}

struct Headline {
    rt_error: f64,
    steps: Vec<(u32, f64, f64)>,
    spp_needed: f64,
    ref_s_needed: f64,
    rt_ms: f64,
}

pub fn run(args: &EvaluateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    undersea_validate::Limit::closed(8.0, 1024.0, "pixels").check("--width", args.width as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(8.0, 1024.0, "pixels").check("--height", args.height as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(16.0, 1e6, "samples").check("--spp", args.spp as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(8.0, 1024.0, "pixels").check("--grid-width", args.grid_width as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(6.0, 1024.0, "pixels").check("--grid-height", args.grid_height as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(16.0, 1e6, "samples").check("--grid-spp", args.grid_spp as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(16.0, 1e6, "samples").check("--grid-max-spp", args.grid_max_spp as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    undersea_validate::Limit::closed(64.0, 16384.0, "photons").check("--photons", args.photons as f64).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::output::check_dir_target("--out-dir", &args.out_dir)?;
    crate::output::check_file_target_in("--report", &args.report, &[args.out_dir.as_path()])?;
    std::fs::create_dir_all(&args.out_dir).with_context(|| format!("create {}", args.out_dir.display()))?;
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    let device = ctx.describe();
    let renderer = Renderer::new(ctx);
    let size = [format!("render.width={}", args.width), format!("render.height={}", args.height)];
    let mut results = Vec::new();
    let mut headline = None;
    let mut diagnosis = Vec::new();
    for case in cases() {
        let mut sets = case.sets.clone();
        sets.extend(size.iter().cloned());
        let scene = load_scene(None, &sets).map_err(|e| CliError::Usage(e.to_string()))?;
        let (rt, rt_ms) = realtime(&renderer, &scene)?;
        let (rf, ref_s) = reference(&scene, args.spp, 1)?;
        let (report, _) = compare(&rf, &rt);
        let r = CaseResult { name: case.name.clone(), effect: case.effect.clone(), floor: case.floor, mean_colour_de: mean_colour_delta_e(&rf, &rt), pixel_de: report.image.delta_e_mean, luminance_err: report.image.luminance_rel_error, rt_ms, ref_s };
        writeln!(out, "{:<16} ΔE(mean colour) {:5.2}  ΔE(pixels) {:5.2}  luminance {:+6.1}%  real-time {:7.1} ms  reference {:6.1} s", r.name, r.mean_colour_de, r.pixel_de, 100.0 * r.luminance_err, r.rt_ms, r.ref_s).context("write")?;
        write_triptych(&args.out_dir.join(format!("{}.png", case.name)), &rt, &rf, &scene.render)?;
        if case.name == "floor_10m" {
            // Time to the real-time error: independent low-spp references against this one.
            let mut steps = Vec::new();
            for spp in [4u32, 16, 64] {
                let (lo, s) = reference(&scene, spp, 99)?;
                steps.push((spp, compare(&rf, &lo).0.image.delta_e_mean, s));
            }
            // Monte Carlo error ∝ spp^(−1/2): the spp at which the reference's error equals the real-time one's.
            let (s0, e0, t0) = steps[steps.len() - 1];
            let rt_error = r.pixel_de;
            let spp_needed = s0 as f64 * (e0 / rt_error).powi(2);
            headline = Some(Headline { rt_error, spp_needed, ref_s_needed: t0 * spp_needed / s0 as f64, rt_ms, steps });
        }
        if (!case.floor && case.name.starts_with("water")) || case.name == "rig_light" {
            // Single scattering alone in both: the real-time march without its
            // diffuse term, the reference with one event per path.
            let mut single = scene.clone();
            single.render.multiple_scattering = false;
            let (rt_s, _) = realtime(&renderer, &single)?;
            let (rf_s, _) = reference_with(&scene, args.spp / 2, 3, 1)?;
            let y = |i: &XyzImage| mean(i)[1];
            diagnosis.push(Diagnosis { name: case.name.clone(), single_ratio: y(&rt_s) / y(&rf_s), multiple_ratio: (y(&rt) - y(&rt_s)) / (y(&rf) - y(&rf_s)), single_share: y(&rf_s) / y(&rf) });
        }
        results.push(r);
    }
    let grid = if args.grid == "none" {
        None
    } else {
        let t = Instant::now();
        let cases = crate::evaluate_grid::cases(args.grid == "ci");
        let results = crate::evaluate_grid::run(&renderer, &cases, args.grid_width, args.grid_height, args.grid_spp, args.grid_max_spp, out)?;
        Some(crate::evaluate_grid::markdown(&results, args.grid_width, args.grid_height, args.grid_spp, args.grid_max_spp, t.elapsed().as_secs_f64()))
    };
    let caustics = caustics_cases(&renderer, args.photons)?;
    for (label, m) in &caustics {
        writeln!(out, "{label:<26} correlation {:.3}  contrast {:.3} vs {:.3}  rms {:.1}%  mean {:.4} vs {:.4}", m.correlation, m.std_rt, m.std_ref, 100.0 * m.rms_rel, m.mean_rt, m.mean_ref).context("write")?;
    }
    let mut report = markdown(args, &device, &results, &diagnosis, &caustics, headline.as_ref());
    if let Some(g) = grid {
        report += &g;
    }
    crate::output::write_atomically(&args.report, |w| Ok(w.write_all(report.as_bytes())?))?;
    writeln!(out, "wrote {} and {}", args.report.display(), args.out_dir.display()).context("write")?;
    Ok(())
}

/// The floor map at 8 m and the periodic volume slices at 4 and 12 m of the default sea, default and finer beam grids.
fn caustics_cases(r: &Renderer, photons: usize) -> Result<Vec<(String, MapComparison)>, CliError> {
    let mut out = Vec::new();
    for grid in [64u32, 128] {
        let sets: Vec<String> = ["terrain.kind=flat", "terrain.depth_m=8", "render.width=8", "render.height=8", "caustics.volume_slices=4", "caustics.volume_depth_m=16", "caustics.volume_map_resolution=256", "caustics.volume_window_m=0"].iter().map(|s| s.to_string()).chain([format!("caustics.volume_photon_grid={grid}")]).collect();
        // The periodic slices of the finest cascade, which light_ocean traces (the
        // window's through every cascade: crates/reference/tests/caustics.rs).
        let scene = load_scene(None, &sets).map_err(|e| CliError::Usage(e.to_string()))?;
        let frame = Frame::new(&scene, u32::MAX).map_err(gpu_error)?;
        let setup = frame.caustics.clone().ok_or_else(|| CliError::Usage("caustics are off in the evaluation scene".into()))?;
        let light = undersea_world::light_ocean(&scene).ok_or_else(|| CliError::Usage("caustics are off in the evaluation scene".into()))?;
        let state = light.update(scene.render.time_s);
        let sun = undersea_world::sun_direction(scene.sun.zenith_deg, scene.sun.azimuth_deg);
        let cpu = |depth_m: f64, origin_xz: [f64; 2], res: usize| {
            let m = trace(&state, &PhotonSetup { sun_dir: sun, ior: scene.water.ior, depth_m, origin_xz, period_m: setup.period_m, resolution: res, photons_per_side: photons, seed: 5, photon_window: None });
            downsample(&m.factor, res, 64)
        };
        let gpu = |m: Vec<f32>, res: usize| downsample(&m.iter().map(|v| *v as f64).collect::<Vec<_>>(), res, 64);
        if grid == 64 {
            let res = scene.caustics.map_resolution as usize;
            out.push(("floor map, 8 m".to_string(), compare_maps(&gpu(r.caustics_map(&scene).map_err(gpu_error)?.unwrap_or_default(), res), &cpu(8.0, setup.map_origin_xz, res))));
        }
        for layer in [0u32, 2] {
            let v = &setup.volume_params[layer as usize];
            let map = r.caustics_volume_slice(&scene, layer).map_err(gpu_error)?.unwrap_or_default();
            out.push((format!("slice {} m, beam grid {grid}", v.depth_m), compare_maps(&gpu(map, 256), &cpu(v.depth_m as f64, [v.map_origin_xz_m[0] as f64, v.map_origin_xz_m[1] as f64], 256))));
        }
    }
    Ok(out)
}

/// Single and multiple scattering of the real-time renderer relative to the reference's (mean Y).
struct Diagnosis {
    name: String,
    single_ratio: f64,
    multiple_ratio: f64,
    /// The reference's single scattering as a share of its whole image.
    single_share: f64,
}

fn markdown(args: &EvaluateArgs, device: &str, results: &[CaseResult], diagnosis: &[Diagnosis], caustics: &[(String, MapComparison)], headline: Option<&Headline>) -> String {
    let mut s = String::new();
    let date = std::process::Command::new("date").arg("+%Y-%m-%d").output().ok().and_then(|o| String::from_utf8(o.stdout).ok()).unwrap_or_default();
    s += "# Evaluation: the real-time renderer against ground truth\n\n";
    s += &format!("Regenerated by `undersea evaluate` (this page and `{}/`) on {} with {} CPU threads and {device}; {}×{} pixels, reference {} spp, caustics reference {}² photons.\n\n", args.out_dir.display(), date.trim(), rayon::current_num_threads(), args.width, args.height, args.spp, args.photons);
    s += "Every case renders the same scene description twice: `undersea render` (default settings) and `undersea reference` (the spectral path tracer, docs/reference.md). The sea is flat in the image cases, where the reference is exact (refracted-sun NEE with MIS); the wavy sea is evaluated through the caustics maps, against CPU light tracing through the same surface. Colour figures use `undersea compare`'s normalisation (white = mean Y of the reference / 0.18).\n\n";
    s += "Bars (issue 7): water-column colour ΔE2000 ≤ 3, floor luminance within 10%.\n\n";
    s += "| case | what it isolates | ΔE2000 of the mean colour | mean per-pixel ΔE2000 | luminance error | bar | real-time frame | reference |\n|---|---|---|---|---|---|---|---|\n";
    for r in results {
        let pass = if r.floor { r.luminance_err.abs() <= 0.10 } else { r.mean_colour_de <= 3.0 };
        s += &format!("| {} | {} | {:.2} | {:.2} | {:+.1}% | {} | {:.0} ms | {:.1} s |\n", r.name, r.effect, r.mean_colour_de, r.pixel_de, 100.0 * r.luminance_err, if pass { "met" } else { "**not met**" }, r.rt_ms, r.ref_s);
    }
    s += "\nPictures (`docs/evaluation/<case>.png`): real-time | reference | per-pixel ΔE2000 (black 0, blue 1, green 3, yellow 6, red ≥ 10).\n\n";
    for r in results {
        s += &format!("![{}](evaluation/{}.png)\n", r.name, r.name);
    }
    s += "\n## Single and multiple scattering, separately\n\nThe water cases (and the rig light) again, the real-time march with `render.multiple_scattering = false` against the reference with one scattering event per path (`undersea reference --max-events 1`, δ-truncated: forward scattering within 3° does not count as an event); mean luminance ratios, real-time / reference:\n\n| case | single scattering | multiple scattering (the rest) | the reference's single-scattering share |\n|---|---|---|---|\n";
    for d in diagnosis {
        s += &format!("| {} | {:.3} | {:.3} | {:.0}% |\n", d.name, d.single_ratio, d.multiple_ratio, 100.0 * d.single_share);
    }
    s += "\n## Caustics and god rays: the maps against light tracing\n\n";
    s += "The relative irradiance C(x, z) of the default sea (4 m/s) on a floor at 8 m and in the volume slices, GPU triangle splatting against a photon histogram through the same surface on the CPU (`undersea_reference::caustics`), compared at 64² bins of the period.\n\n| map | correlation | contrast (std) real-time / reference | rms difference | mean real-time / reference |\n|---|---|---|---|---|\n";
    for (label, m) in caustics {
        s += &format!("| {label} | {:.3} | {:.3} / {:.3} | {:.1}% | {:.4} / {:.4} |\n", m.correlation, m.std_rt, m.std_ref, 100.0 * m.rms_rel, m.mean_rt, m.mean_ref);
    }
    if let Some(h) = headline {
        s += "\n## Headline: time to the real-time renderer's error\n\n";
        s += &format!("On floor_10m the real-time image is {:.2} mean ΔE2000 from the {}-spp reference. Independent reference renders reach (mean ΔE2000 against the same reference, seconds): ", h.rt_error, args.spp);
        s += &h.steps.iter().map(|(spp, e, t)| format!("{spp} spp {e:.2} in {t:.2} s")).collect::<Vec<_>>().join(", ");
        s += &format!(". With the Monte Carlo error falling as spp^(−1/2), the reference matches the real-time error at {:.1} spp, in {:.2} s: **{:.0}× the real-time frame ({:.0} ms on {device})**. ", h.spp_needed, h.ref_s_needed, h.ref_s_needed * 1e3 / h.rt_ms, h.rt_ms);
        s += "Both are CPU figures on this machine (the real-time renderer on the software Vulkan device); on a GPU the real-time frame is two to three orders of magnitude faster (BENCHMARKS.md), the reference is not.\n";
    }
    s += ANALYSIS;
    s
}

/// What the numbers mean (measured while building this page; the figures above are regenerated).
const ANALYSIS: &str = r#"
## What the real-time approximation got wrong, what was changed, what is left

The first run of this evaluation (thesis model: beam attenuation c along the view, the diffuse light σ_s E/(4π) isotropic) measured water colour ΔE 12.4 / 6.2 / 4.5 (chlorophyll 0.05 / 0.5 / 5), floor luminance −21% / −25% / +15% (5 / 10 / 20 m). Split into single and multiple scattering (table above), with the sun alone, in clear water the real-time single scattering was 27–35% too dark and its multiple scattering 2.7× too bright; in turbid water (chlorophyll 5) the single scattering was 10× too dark. Four changes, each an approximation of ours, not the method's, each measured here:

1. **Forward scattering stays on the ray** (`render.forward_scatter_deg`, 3°): light scattered by less than a few degrees continues, in effect, along its ray (the reference's δ-truncation of Petzold's peak is the same statement, and its image changes by < 1% between cuts of 0.25° and 5°). Every attenuation in the march — the view, the sun's beam, the sky's light — is by c − F·b_p, F the particle phase function's share within the angle (the tables carry ∫b_p dz). With the sun alone, single scattering went from 0.09–0.73 of the reference's (turbid to clear) to 0.91–0.98.
2. **The sky's light is scattered with the phase function averaged over Snell's cone** (`SkyCone` in the optics tables: the refracted uniform sky, n² T(θ) inside the critical angle, its unscattered part attenuated along the cone's mean cosine 0.85), not isotropically: forward-peaked particles send the sky's light down, not sideways. A horizontal view under the sky alone (sun off, after changes 1 and 3) went from 3.2 / 2.6 / 1.7× the reference's luminance (chlorophyll 0.05 / 0.5 / 5) to 1.09 / 1.51 / 1.61×: turbid water under a sky alone is still too bright.
3. **The diffuse light** is scattered again only by the wide share of σ_s (σ_s − F σ_p), at its scalar irradiance (planar over the mean cosine a/K_d, Gershun's law), plus the **up-welling** light E_u = R E_d with the shallow-water reflectance R = R_∞ + (ρ − R_∞) e^{−2K_d(H−z)} (Maritorena et al. 1994; R_∞ = 0.33 b_b/a, Gordon et al. 1975). *Replaced* (issue 14) by the radiative-transfer solve of the water column, whose diffuse radiance and in-scattering the march reads from a table (docs/light_field.md); the grid at the end of this page measures it.
4. **The floor's interreflection with the surface**: its up-welling light returns with the underside's diffuse reflectance 0.48 (mostly total internal reflection; `fresnel::diffuse_reflectance`): E/(1 − ρ r e^{−2∫K_d}). The floor at 5 m went from −13% to −5%.

Tried and not kept: Henyey–Greenstein lobes for the diffuse light with the field's mean cosine (clear water +41%, turbid −30%): with single scattering still wrong, the multiple-scattering model could not be judged.

Left:
- The single/multiple split above was misread until 2026-12-24: the reference's `--max-events 1` stopped a path at its event, so its "single scattering" held the sun's next-event estimate alone and left out the sky scattered once, which the real-time single scattering (rightly) has; the split then read the real-time single scattering as 1.22–1.36× the reference's and the multiple as 0.74–0.99×, errors that cancelled in the total. A path now goes on after its last allowed event to meet the sky unscattered (`crates/reference/tests/analytic.rs` checks the single-scattered uniform sky against a quadrature); measured at 48×27 for water_chl_0.05: single 1.001, multiple 0.997, sky alone single 1.001.
- Per-pixel ΔE in the water cases is larger than the mean-colour ΔE: mostly the reference's noise at 1024 spp (the grid at the end of this page gives each case's reference error).
- Snell's window: the edge sits where the reference has it (per-pixel ΔE ≈ 3 inside the window); the mean luminance is dominated by the sun's refracted image, two pixels at this resolution (the red pixels of the ΔE map). Until 2026-12-25 the real-time renderer point-sampled the disk at pixel centres and missed it (the −61% of the table's 2026-12-24 run); it now adds the disk's share of each pixel's footprint (docs/rendering.md, sky), measured that day outside this report: mean Y 0.505 → 1.075 of an 8192-spp reference (outside a 5×6-pixel box about the sun 0.996 → 0.996, within it 0.115 → 1.138). The reference's own sun pixels are noisy here (its camera rays meet the disk by chance: the box's light differs by 1.54× between 1024 spp and 8192 spp with another seed); resolved (33 px over 4°, straight up at the sun) the two agree to 1.2%.
- Caustics: the maps trace the sea's fine cascade (8 m, waves 2 m – 6 cm, since 2026-12-21; the 120 m cascade before). The floor map agrees with light tracing (correlation 0.99, contrast within 3%) since focused sub-texel caustic triangles snap to one texel; before, point-sampled slivers made the map's contrast 1.4× too high (correlation 0.73). The volume slices do not resolve the decimetre waves' shafts at the default beam grid (64 beams over 8 m: correlation 0.74, contrast 14–47% high, rms 50%); grid 128 gives correlation 0.89–0.92, contrast 9–15% high — the god rays' beams are issue 15's open item 4. The floor caustics in the image against the light-traced reference (every cascade, docs/caustics.md): CV within 7%, correlation 0.95–0.98 at 2–10 m.
- Artificial light (rig_light): the real-time renderer has the lights' single scattering only (within a few % of the reference's, the split table) and no multiple scattering of them, which the reference puts at about 40% of the image here (the lit water's glow, the floor lit by the lit water); docs/robotics.md.
- Not evaluated here: full images under waves (the reference light-traces the sun through the waves, docs/reference.md, but an image converges in minutes, not in this report's budget; the caustic maps are compared instead, and docs/caustics.md has the floor-caustic grid against the light-traced reference) and the SDF reef.
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_colour_delta_e_is_zero_for_equal_means_and_grows_with_a_tint() {
        let img = |c: [f64; 3]| XyzImage { width: 2, height: 1, xyz: vec![c, [c[0] * 0.5, c[1] * 0.5, c[2] * 0.5]] };
        let a = img([0.3, 0.3, 0.4]);
        assert!(mean_colour_delta_e(&a, &a) < 1e-9);
        let small = mean_colour_delta_e(&a, &img([0.31, 0.3, 0.4]));
        let large = mean_colour_delta_e(&a, &img([0.36, 0.3, 0.4]));
        assert!(small > 0.1 && large > 2.0 * small, "{small} {large}");
    }
}
