//! `undersea bench …`: timings printed as JSON or a line of text.

use std::io::Write;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use serde::Serialize;

use crate::cli::CliError;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Time a full ocean update (evolution, four packed IFFTs, normals, Jacobian).
    Ocean(BenchOceanArgs),
    /// Render a scene several times and report per-pass GPU times.
    Render(BenchRenderArgs),
}

#[derive(Debug, Args)]
pub struct BenchRenderArgs {
    #[command(flatten)]
    pub scene: crate::render_cmd::SceneArgs,
    /// Frames to time (after one warm-up frame that also compiles the shaders).
    #[arg(long, default_value_t = 5)]
    pub frames: usize,
    /// Also time the scene with these overrides (KEY=VALUE, repeatable) in the
    /// same run, as the baseline: e.g. `--baseline caustics.surface=false`.
    #[arg(long = "baseline", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub baseline: Vec<String>,
    /// Also time a scene change in the running session: switch to the scene
    /// with these overrides and back (KEY=VALUE, repeatable), e.g.
    /// `--scene-change water.optics.chl_mg_m3=2`; each switch is timed to the end of its first frame.
    #[arg(long = "scene-change", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub scene_change: Vec<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// A scene change in a running session, to the end of the first frame after it [ms].
#[derive(Debug, Serialize)]
pub struct SceneChangeReport {
    pub sets: Vec<String>,
    /// The first switch (the changed scene's light field is solved).
    pub first_ms: f64,
    /// Median of the later switches, back and forth (both light fields cached).
    pub cached_ms_median: f64,
    pub switches: usize,
}

fn time_scene_change(ctx: &std::sync::Arc<undersea_render::GpuContext>, scene: &undersea_scene::Scene, changed: &undersea_scene::Scene, switches: usize) -> Result<SceneChangeReport, CliError> {
    let mut session = undersea_render::renderer::RenderSession::new(ctx.clone(), scene).map_err(crate::render_cmd::gpu_error)?;
    session.render().map_err(crate::render_cmd::gpu_error)?;
    let mut times = Vec::new();
    for k in 0..switches {
        let target = if k % 2 == 0 { changed } else { scene };
        let t0 = Instant::now();
        session.set_scene(target).map_err(crate::render_cmd::gpu_error)?;
        session.render().map_err(crate::render_cmd::gpu_error)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let first_ms = times[0];
    Ok(SceneChangeReport { sets: Vec::new(), first_ms, cached_ms_median: percentiles(times[1..].to_vec()).0, switches })
}

/// Timings of one scene: frames of a running view (one [`RenderSession`], as in the viewer and videos).
#[derive(Debug, Serialize)]
pub struct BenchRenderReport {
    pub width: u32,
    pub height: u32,
    pub frames: usize,
    /// Median over frames of the summed GPU pass times (timestamps), or of the wall time without them.
    pub frame_ms_median: f64,
    pub frame_ms_p90: f64,
    /// Median wall-clock time per frame on the CPU side (submit to read-back).
    pub wall_ms_median: f64,
    /// Median GPU time per pass [ms].
    pub passes: std::collections::BTreeMap<String, f64>,
    pub adapter: String,
    pub clock: &'static str,
    /// The same for the baseline scene, when `--baseline` was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<Box<BenchRenderReport>>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub baseline_sets: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene_change: Option<SceneChangeReport>,
}

fn time_scene(ctx: &std::sync::Arc<undersea_render::GpuContext>, scene: &undersea_scene::Scene, frames: usize) -> Result<BenchRenderReport, CliError> {
    let mut session = undersea_render::renderer::RenderSession::new(ctx.clone(), scene).map_err(crate::render_cmd::gpu_error)?;
    session.render().map_err(crate::render_cmd::gpu_error)?;
    let mut frame_ms = Vec::new();
    let mut wall_ms = Vec::new();
    let mut per_pass: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    for _ in 0..frames {
        let t0 = Instant::now();
        let img = session.render().map_err(crate::render_cmd::gpu_error)?;
        let wall = t0.elapsed().as_secs_f64() * 1e3;
        for (name, ms) in &img.pass_ms {
            per_pass.entry(name.to_string()).or_default().push(*ms);
        }
        frame_ms.push(if img.pass_ms.is_empty() { wall } else { img.pass_ms.iter().map(|p| p.1).sum() });
        wall_ms.push(wall);
    }
    let (median, p90) = percentiles(frame_ms);
    Ok(BenchRenderReport {
        width: scene.render.width,
        height: scene.render.height,
        frames,
        frame_ms_median: median,
        frame_ms_p90: p90,
        wall_ms_median: percentiles(wall_ms).0,
        passes: per_pass.into_iter().map(|(k, v)| (k, percentiles(v).0)).collect(),
        adapter: ctx.describe(),
        clock: if ctx.timestamps { "gpu-timestamp" } else { "wall" },
        baseline: None,
        baseline_sets: Vec::new(),
        scene_change: None,
    })
}

fn bench_render(a: &BenchRenderArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !(1..=10_000).contains(&a.frames) {
        return Err(CliError::Usage(format!("--frames: {} is outside the allowed range 1 to 10000", a.frames)));
    }
    let scene = a.scene.load()?;
    let ctx = pollster::block_on(undersea_render::GpuContext::new_headless()).map_err(crate::render_cmd::gpu_error)?;
    let mut r = time_scene(&ctx, &scene, a.frames)?;
    if !a.baseline.is_empty() {
        let mut with = crate::render_cmd::SceneArgs { sets: a.scene.sets.clone(), ..a.scene.clone() };
        with.sets.extend(a.baseline.iter().cloned());
        let base = with.load()?;
        r.baseline = Some(Box::new(time_scene(&ctx, &base, a.frames)?));
        r.baseline_sets = a.baseline.clone();
    }
    if !a.scene_change.is_empty() {
        let mut with = crate::render_cmd::SceneArgs { sets: a.scene.sets.clone(), ..a.scene.clone() };
        with.sets.extend(a.scene_change.iter().cloned());
        let changed = with.load()?;
        let mut c = time_scene_change(&ctx, &scene, &changed, 1 + 2 * a.frames.max(2))?;
        c.sets = a.scene_change.clone();
        r.scene_change = Some(c);
    }
    if a.json {
        serde_json::to_writer(&mut *out, &r).context("write JSON")?;
        writeln!(out).context("write")?;
    } else {
        writeln!(out, "render {}x{} on {}: median {:.1} ms, p90 {:.1} ms (wall {:.1} ms); passes {:?}", r.width, r.height, r.adapter, r.frame_ms_median, r.frame_ms_p90, r.wall_ms_median, r.passes).context("write")?;
        if let Some(c) = &r.scene_change {
            writeln!(out, "scene change ({}) to the end of its first frame: first {:.1} ms (light field solved), then {:.1} ms median over {} switches back and forth (cached)", c.sets.join(" "), c.first_ms, c.cached_ms_median, c.switches - 1).context("write")?;
        }
        if let Some(b) = &r.baseline {
            writeln!(out, "baseline ({}): median {:.1} ms, p90 {:.1} ms (wall {:.1} ms); passes {:?}; the scene costs {:+.1} ms ({:.2}×) over it", r.baseline_sets.join(" "), b.frame_ms_median, b.frame_ms_p90, b.wall_ms_median, b.passes, r.frame_ms_median - b.frame_ms_median, r.frame_ms_median / b.frame_ms_median).context("write")?;
        }
    }
    Ok(())
}

#[derive(Debug, Args)]
pub struct BenchOceanArgs {
    /// Grid size N (a power of two, 16 to 2048).
    #[arg(long, default_value_t = 256)]
    pub resolution: usize,
    /// Timed updates (after 10 warm-up updates).
    #[arg(long, default_value_t = 200)]
    pub iterations: usize,
    /// Time the GPU compute pass instead of the CPU path.
    #[arg(long)]
    pub gpu: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub resolution: usize,
    pub update_ms_median: f64,
    pub update_ms_p90: f64,
    pub iterations: usize,
    pub path: &'static str,
    pub threads: usize,
    /// `wall` (CPU clock) or `gpu-timestamp` (timestamp queries around the pass).
    pub clock: &'static str,
}

/// Median and 90th percentile of `samples` (ms).
pub fn percentiles(mut samples: Vec<f64>) -> (f64, f64) {
    samples.sort_by(|a, b| a.total_cmp(b));
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.9))
}

pub fn run(cmd: &BenchCommand, out: &mut dyn Write) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Render(a) => bench_render(a, out),
        BenchCommand::Ocean(a) => {
            if !(1..=100_000).contains(&a.iterations) {
                return Err(CliError::Usage(format!("--iterations: {} is outside the allowed range 1 to 100000", a.iterations)));
            }
            let s = undersea_ocean::OceanSettings { resolution: a.resolution, wind_mps: 10.0, cascades: 1, ..Default::default() };
            s.validate().map_err(|e| CliError::from_validation(e, crate::cli::flag_for))?;
            let (samples, clock) = if a.gpu {
                crate::gpu::bench_ocean(&s, a.iterations)?
            } else {
                let patch = s.single_patch().map_err(|e| CliError::from_validation(e, crate::cli::flag_for))?;
                let mut buf = patch.buffers();
                let mut fields = patch.update(0.0);
                for i in 0..10 {
                    patch.update_into(i as f64 * 0.1, &mut buf, &mut fields);
                }
                let samples = (0..a.iterations)
                    .map(|i| {
                        let t0 = Instant::now();
                        patch.update_into(1.0 + i as f64 / 30.0, &mut buf, &mut fields);
                        t0.elapsed().as_secs_f64() * 1e3
                    })
                    .collect::<Vec<f64>>();
                (samples, "wall")
            };
            let (median, p90) = percentiles(samples);
            let r = BenchReport {
                resolution: a.resolution,
                update_ms_median: median,
                update_ms_p90: p90,
                iterations: a.iterations,
                path: if a.gpu { "gpu" } else { "cpu" },
                threads: rayon::current_num_threads(),
                clock,
            };
            if a.json {
                serde_json::to_writer(&mut *out, &r).context("write JSON")?;
                writeln!(out).context("write")?;
            } else {
                writeln!(out, "ocean update N={} ({}): median {:.3} ms, p90 {:.3} ms over {} runs, {} threads", r.resolution, r.path, median, p90, r.iterations, r.threads)
                    .context("write")?;
            }
            Ok(())
        }
    }
}

