//! The CLI's GPU paths: the renderer's ocean compute pass.

use std::time::Instant;

use undersea_ocean::{OceanSettings, Patch, PatchFields};
use undersea_render::passes::ocean_fft::OceanFftPass;
use undersea_render::timing::GpuTimer;
use undersea_render::{GpuContext, GpuError};

use crate::cli::CliError;

fn gpu_error(e: GpuError) -> CliError {
    match e {
        GpuError::Unsupported { field, message } => CliError::Usage(format!("{}: {message}", crate::cli::flag_for(&field))),
        other => CliError::Runtime(anyhow::anyhow!("--gpu: {other}")),
    }
}

/// One update of `patch` at `time_s` on the GPU, read back.
pub fn ocean_update(patch: &Patch, time_s: f64) -> Result<PatchFields, CliError> {
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    let mut pass = OceanFftPass::new(&ctx, patch.n).map_err(gpu_error)?;
    pass.upload_spectrum(&ctx, patch).map_err(gpu_error)?;
    pass.run(&ctx, time_s, patch.choppiness).map_err(gpu_error)?;
    pass.read_fields(&ctx, patch.choppiness).map_err(gpu_error)
}

/// Per-update times [ms]: GPU timestamps of the pass when the adapter has
/// them, otherwise the wall time of submit + wait.
pub fn bench_ocean(s: &OceanSettings, iterations: usize) -> Result<(Vec<f64>, &'static str), CliError> {
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    let patch = s.single_patch().map_err(|e| CliError::from_validation(e, crate::cli::flag_for))?;
    let mut pass = OceanFftPass::new(&ctx, patch.n).map_err(gpu_error)?;
    pass.upload_spectrum(&ctx, &patch).map_err(gpu_error)?;
    let mut timer = GpuTimer::new(&ctx, 1);
    let mut samples = Vec::with_capacity(iterations);
    for i in 0..iterations + 5 {
        pass.prepare(&ctx, 1.0 + i as f64 / 30.0, s.choppiness);
        let t0 = Instant::now();
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        pass.encode(&mut enc, Some(&mut timer));
        timer.resolve(&mut enc);
        ctx.queue.submit([enc.finish()]);
        timer.submitted();
        ctx.wait().map_err(gpu_error)?;
        let wall = t0.elapsed().as_secs_f64() * 1e3;
        let gpu = timer.collect(&ctx).map_err(gpu_error)?;
        if i >= 5 {
            samples.push(gpu.first().map(|(_, ms)| *ms).unwrap_or(wall));
        }
    }
    Ok((samples, if timer.enabled() { "gpu-timestamp" } else { "wall" }))
}
