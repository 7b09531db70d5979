//! `undersea reference`: the ground-truth path tracer (undersea-reference) on
//! the CPU for the same scene flags as `undersea render`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use undersea_render::renderer::RenderOutput;

use crate::cli::CliError;
use crate::render_cmd::{write_png, SceneArgs};

#[derive(Debug, Args)]
pub struct ReferenceArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Samples per pixel (the spectral bands are stratified over them).
    #[arg(long)]
    pub spp: u32,
    /// The linear CIE XYZ image [H, W, 3] (W/(m²·sr)): float32 .npy, or OpenEXR for a .exr name.
    #[arg(long, value_name = "FILE.npy|FILE.exr")]
    pub xyz: PathBuf,
    /// Also a PNG (the scene's exposure and tone mapping, as `undersea render`).
    #[arg(long, value_name = "FILE.png")]
    pub out: Option<PathBuf>,
    /// Seed of the random numbers (same seed, same image).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Most scattering or floor events per path (1 = single scattering, for diagnosis; default: unlimited).
    #[arg(long)]
    pub max_events: Option<u32>,
    /// Photons of the light tracer that carries the sun under waves (default: 4 per pixel sample; 1 to 10^11).
    #[arg(long)]
    pub photons: Option<u64>,
    /// Under waves, which of the sun's light the light tracer carries: `direct` (its direct beam: the caustics and
    /// shafts; multiply scattered sunlight by next-event estimation through the mean surface) or `all` (every
    /// order, unbiased, noisy near the camera).
    #[arg(long, value_enum, default_value_t = LightTrace::Direct)]
    pub light_trace: LightTrace,
}

/// `--light-trace`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LightTrace {
    Direct,
    All,
}

pub fn run(args: &ReferenceArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !(1..=1_000_000).contains(&args.spp) {
        return Err(CliError::Usage(format!("--spp: {} is outside the allowed range 1 to 1000000", args.spp)));
    }
    crate::exr_io::check_xyz_name("--xyz", &args.xyz)?;
    crate::output::check_file_target("--xyz", &args.xyz)?;
    if let Some(p) = &args.out {
        if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
            return Err(CliError::Usage(format!("--out: '{}' must end in .png", p.display())));
        }
        crate::output::check_file_target("--out", p)?;
    }
    let scene = args.scene.load()?;
    let t0 = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(scene.render.height as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows, {elapsed} elapsed, ETA {eta}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
    if let Some(n) = args.max_events {
        if !(1..=undersea_reference::tracer::MAX_BOUNCES).contains(&n) {
            return Err(CliError::Usage(format!("--max-events: {n} is outside the allowed range 1 to {}", undersea_reference::tracer::MAX_BOUNCES)));
        }
    }
    if let Some(n) = args.photons {
        if !(1..=100_000_000_000).contains(&n) {
            return Err(CliError::Usage(format!("--photons: {n} is outside the allowed range 1 to 100000000000")));
        }
    }
    let opts = undersea_reference::Options {
        spp: args.spp,
        seed: args.seed,
        max_events: args.max_events.unwrap_or(undersea_reference::tracer::MAX_BOUNCES),
        photons: args.photons,
        light_trace_flat: false,
        light_trace_all: args.light_trace == LightTrace::All,
    };
    let total_photons = opts.photons_for(&scene);
    let light_bar = std::sync::OnceLock::new();
    let img = undersea_reference::Reference::render_options(&scene, &opts, &|rows| bar.set_position(rows as u64), &|done| {
        let b = light_bar.get_or_init(|| {
            bar.finish_and_clear();
            let b = indicatif::ProgressBar::new(total_photons);
            b.set_style(indicatif::ProgressStyle::with_template("light tracing {bar:40} {human_pos}/{human_len} photons, {elapsed} elapsed, ETA {eta}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
            b
        });
        b.set_position(done);
    })
    .map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();
    if let Some(b) = light_bar.get() {
        b.finish_and_clear();
    }
    crate::exr_io::write_xyz(&args.xyz, img.width, img.height, &img.xyz)?;
    if let Some(p) = &args.out {
        write_png(p, &RenderOutput { width: img.width, height: img.height, xyz: img.xyz.clone(), pass_ms: Vec::new() }, &scene.render)?;
    }
    writeln!(out, "{}", img.sun).context("write")?;
    writeln!(out, "reference {}x{} at {} spp (seed {}) on {} CPU threads in {:.1} s -> {}", img.width, img.height, img.spp, args.seed, rayon::current_num_threads(), t0.elapsed().as_secs_f64(), args.xyz.display()).context("write")?;
    Ok(())
}
