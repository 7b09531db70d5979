//! Caustics denoising, spatial half (step 6 of thesis §6.2.1; the temporal
//! half accumulates the maps, [`crate::passes::caustics`]): an edge-aware
//! cross-bilateral filter of the floor's caustic factor on screen, guided by
//! the floor's distance and normal. Inputs: the water pass's image, the
//! floor's sun term without caustics with the factor applied, and the floor
//! geometry ([`WaterPass`]); output: the final `Rgba32Float` XYZ image.
//! One GPU timing scope, "caustics_denoise". The CPU reference is [`reference`].

use undersea_scene::Scene;

use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::passes::water::WaterPass;
use crate::timing::GpuTimer;

/// Relative distance difference at which a neighbour's weight falls to 1/e.
pub const SIGMA_DEPTH: f32 = 0.02;
/// Exponent of the normal weight max(0, n_p · n_q)^p.
pub const NORMAL_POWER: f32 = 32.0;

crate::gpu_struct! {
    /// The filter settings (WGSL `DenoiseParams`).
    pub struct DenoiseParams {
        /// The kernel's radius [px].
        pub radius_px: u32,
        /// The Gaussian's σ [px].
        pub sigma_px: f32,
        /// Relative distance difference at which a neighbour's weight falls to 1/e.
        pub sigma_depth: f32,
        /// Exponent p of the normal weight max(0, n_p · n_q)^p.
        pub normal_power: f32,
    }
}

impl DenoiseParams {
    pub fn new(radius_px: u32) -> Self {
        Self { radius_px, sigma_px: (radius_px as f32 * 0.5).max(0.5), sigma_depth: SIGMA_DEPTH, normal_power: NORMAL_POWER }
    }
}

pub struct DenoisePass {
    bind: BindCache,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    output: wgpu::Texture,
}

impl DenoisePass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("denoise.wgsl"), "denoise.wgsl")?;
        ctx.checked("caustics denoise pipeline", || {
            let module = crate::shader::create_module(d, "denoise.wgsl", src);
            let (c, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2);
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("caustics denoise"),
                entries: &[layout::uniform(0, c), layout::texture(1, c, d2), layout::texture(2, c, d2), layout::texture(3, c, d2), layout::storage_texture_rgba32f(4)],
            });
            let pipeline = layout::compute_pipeline(ctx, "caustics denoise", &module, "denoise", &layout);
            let params = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("denoise params"), size: std::mem::size_of::<DenoiseParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let output = layout::image_2d(ctx, "denoised xyz", width, height, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE);
            Self { bind: BindCache::default(), pipeline, layout, params, output }
        })
    }

    /// The final image.
    pub fn output(&self) -> &wgpu::Texture {
        &self.output
    }

    pub fn prepare(&self, ctx: &GpuContext, scene: &Scene) {
        let radius = if scene.caustics.surface { scene.caustics.denoise_radius_px } else { 0 };
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&DenoiseParams::new(radius)));
    }

    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, water: &WaterPass, timer: Option<&mut GpuTimer>) {
        self.encode_textures(ctx, enc, [&water.output, &water.floor_sun, &water.floor_geometry], timer);
    }

    /// Filters given inputs (image, floor sun + C, floor normal + distance;
    /// row-major, this pass's size) with `params` and reads the result back:
    /// the GPU side of the test against [`reference`].
    pub fn filter(&self, ctx: &GpuContext, params: &DenoiseParams, inputs: [&[[f32; 4]]; 3]) -> Result<Vec<[f32; 4]>, GpuError> {
        let (w, h) = (self.output.width(), self.output.height());
        let textures: Vec<wgpu::Texture> = inputs.iter().map(|data| layout::upload_rgba32f(&ctx, "denoise input", w, h, data)).collect();
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
        ctx.checked("caustics denoise", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            self.encode_textures(ctx, &mut enc, [&textures[0], &textures[1], &textures[2]], None);
            ctx.queue.submit([enc.finish()]);
        })?;
        crate::readback::read_rgba32f_texture(ctx, &self.output)
    }

    fn encode_textures(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, inputs: [&wgpu::Texture; 3], timer: Option<&mut GpuTimer>) {
        let key = inputs.iter().map(|t| Bound::Texture((*t).clone())).collect();
        let bind = self.bind.get_or(key, || {
            let view = |t: &wgpu::Texture| ctx.create_view(t, &Default::default());
            let (a, b, c, o) = (view(inputs[0]), view(inputs[1]), view(inputs[2]), view(&self.output));
            let tv = wgpu::BindingResource::TextureView;
            layout::bind_in_order(ctx, "caustics denoise", &self.layout, &[self.params.as_entire_binding(), tv(&a), tv(&b), tv(&c), tv(&o)])
        });
        let timestamp_writes = timer.and_then(|t| t.compute_scope("caustics_denoise"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("caustics denoise"), timestamp_writes });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(self.output.width().div_ceil(8), self.output.height().div_ceil(8), 1);
    }
}

/// CPU reference of the filter: per pixel (image XYZW, floor sun XYZ + C,
/// floor normal + distance) → filtered XYZW, row-major `width` × `height`.
pub fn reference(params: &DenoiseParams, width: usize, height: usize, image: &[[f32; 4]], floor_sun: &[[f32; 4]], geometry: &[[f32; 4]]) -> Vec<[f32; 4]> {
    let DenoiseParams { radius_px, sigma_px: sigma, sigma_depth, normal_power: power } = *params;
    let r = radius_px as i64;
    let mut out = image.to_vec();
    for y in 0..height as i64 {
        for x in 0..width as i64 {
            let i = (y as usize) * width + x as usize;
            let gp = geometry[i];
            if gp[3] <= 0.0 || r == 0 {
                continue;
            }
            let (mut sum, mut wsum) = (0.0f64, 0.0f64);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (qx, qy) = (x + dx, y + dy);
                    if qx < 0 || qy < 0 || qx >= width as i64 || qy >= height as i64 {
                        continue;
                    }
                    let j = qy as usize * width + qx as usize;
                    let gq = geometry[j];
                    if gq[3] <= 0.0 {
                        continue;
                    }
                    let spatial = (-((dx * dx + dy * dy) as f64) / (2.0 * (sigma as f64).powi(2))).exp();
                    let depth = (-((gq[3] - gp[3]).abs() as f64) / (sigma_depth as f64 * gp[3] as f64)).exp();
                    let dot = (gp[0] * gq[0] + gp[1] * gq[1] + gp[2] * gq[2]).max(0.0) as f64;
                    let w = spatial * depth * dot.powf(power as f64);
                    sum += w * floor_sun[j][3] as f64;
                    wsum += w;
                }
            }
            let c = (sum / wsum) as f32;
            for k in 0..3 {
                out[i][k] = image[i][k] + floor_sun[i][k] * (c - floor_sun[i][3]);
            }
        }
    }
    out
}
