//! Forward-scatter blur (compute, "forward_blur", `render.forward_scatter_blur`,
//! off by default): inputs the final XYZ image and the water pass's image
//! formation (T with τ_f = F ∫ b_p, J); output the image with the small-angle
//! forward-scattered share of each pixel's direct signal spread by a Gaussian
//! of σ² = τ_f ⟨θ²⟩_F / (6 (1 − e^{−τ_f})) (equations in `blur.wgsl` and
//! docs/rendering.md). [`reference`] is the CPU reference of the same filter.

use undersea_optics::phase::ParticlePhase;

use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::timing::GpuTimer;

/// Largest kernel radius [px] (3σ beyond it is truncated, and renormalised).
pub const MAX_RADIUS_PX: u32 = 16;

crate::gpu_struct! {
    pub struct BlurParams {
        /// The image's size [px].
        pub width: u32,
        pub height: u32,
        /// Largest kernel radius [px].
        pub max_radius_px: u32,
        pub _pad0: u32,
        /// ⟨θ²⟩ of the forward cone / 6 [rad²].
        pub theta2_over_6_rad2: f32,
        /// One pixel's angle [rad].
        pub pixel_angle_rad: f32,
        pub _pad1: f32,
        pub _pad2: f32,
    }
}

/// ⟨θ²⟩ [rad²] of the particle phase function's scattering within `forward_rad`
/// (∫ θ² p dω / ∫ p dω over the cone).
pub fn forward_mean_square_angle(particle: &ParticlePhase, forward_rad: f64) -> f64 {
    let n = 4000;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let th = (i as f64 + 0.5) / n as f64 * forward_rad;
        let w = particle.eval(th.cos()) * th.sin();
        num += th * th * w;
        den += w;
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// The filter's constants: ⟨θ²⟩_F / 6 [rad²] and the pixel angle [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlurSetup {
    pub theta2_over_6: f64,
    pub pixel_angle_rad: f64,
    pub max_radius_px: u32,
}

/// CPU reference of the pass on `image` (XYZ per pixel) and `formation`
/// (per pixel [T xyz + τ_f, B, J]), row-major `w` × `h`.
pub fn reference(w: usize, h: usize, image: &[[f32; 3]], formation: &[[[f32; 4]; 3]], s: &BlurSetup) -> Vec<[f64; 3]> {
    let n = w * h;
    let mut f = vec![[0.0f64; 3]; n];
    let mut sigma = vec![0.0f64; n];
    let mut radius = vec![0i64; n];
    let mut inv_norm = vec![0.0f64; n];
    let kernel = |dx: i64, dy: i64, s: f64| (-((dx * dx + dy * dy) as f64) / (2.0 * s * s)).exp();
    for i in 0..n {
        let tau = formation[i][0][3] as f64;
        if tau <= 1e-6 {
            continue;
        }
        let share = 1.0 - (-tau).exp();
        let sg = (tau * s.theta2_over_6 / share).sqrt() / s.pixel_angle_rad;
        if sg < 0.5 {
            continue;
        }
        f[i] = std::array::from_fn(|c| formation[i][2][c] as f64 * formation[i][0][c] as f64 * share);
        sigma[i] = sg;
        let r = ((3.0 * sg).ceil() as i64).min(s.max_radius_px as i64);
        radius[i] = r;
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        let mut norm = 0.0;
        for dy in -r..=r {
            for dx in -r..=r {
                if (0..w as i64).contains(&(x + dx)) && (0..h as i64).contains(&(y + dy)) {
                    norm += kernel(dx, dy, sg);
                }
            }
        }
        inv_norm[i] = 1.0 / norm;
    }
    let mut out: Vec<[f64; 3]> = (0..n).map(|i| std::array::from_fn(|c| image[i][c] as f64 - f[i][c])).collect();
    for q in 0..n {
        if sigma[q] <= 0.0 {
            continue;
        }
        let (x, y) = ((q % w) as i64, (q / w) as i64);
        let r = radius[q];
        for dy in -r..=r {
            for dx in -r..=r {
                let (px, py) = (x + dx, y + dy);
                if (0..w as i64).contains(&px) && (0..h as i64).contains(&py) {
                    let k = kernel(dx, dy, sigma[q]) * inv_norm[q];
                    let o = &mut out[py as usize * w + px as usize];
                    for c in 0..3 {
                        o[c] += f[q][c] * k;
                    }
                }
            }
        }
    }
    out
}

pub struct ForwardBlurPass {
    bind: BindCache,
    spread: wgpu::ComputePipeline,
    gather: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    sources: wgpu::Buffer,
    pub output: wgpu::Texture,
    width: u32,
    height: u32,
}

impl ForwardBlurPass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("blur.wgsl"), "blur.wgsl")?;
        ctx.checked("forward blur pipeline", || {
            let module = crate::shader::create_module(d, "blur.wgsl", src);
            let (c, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2);
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("forward blur"),
                entries: &[layout::uniform(0, c), layout::texture(1, c, d2), layout::storage(2, c, true), layout::storage(3, c, false), layout::storage_texture_rgba32f(4)],
            });
            let spread = layout::compute_pipeline(ctx, "forward blur sources", &module, "spread_sources", &layout);
            let gather = layout::compute_pipeline(ctx, "forward blur gather", &module, "gather", &layout);
            let params = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("forward blur params"), size: std::mem::size_of::<BlurParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let sources = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("forward blur sources"), size: (width as u64 * height as u64 * 32).max(32), usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
            let output = layout::image_2d(ctx, "forward blur", width, height, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE);
            Self { bind: BindCache::default(), spread, gather, layout, params, sources, output, width, height }
        })
    }

    pub fn prepare(&self, ctx: &GpuContext, s: &BlurSetup) {
        let p = BlurParams { width: self.width, height: self.height, max_radius_px: s.max_radius_px, _pad0: 0, theta2_over_6_rad2: s.theta2_over_6 as f32, pixel_angle_rad: s.pixel_angle_rad as f32, _pad1: 0.0, _pad2: 0.0 };
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    /// Filters `image` with the water pass's `formation` into [`Self::output`].
    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, image: &wgpu::Texture, formation: &wgpu::Buffer, timer: Option<&mut GpuTimer>) {
        let bind = self.bind.get_or(vec![Bound::Texture(image.clone()), Bound::Buffer(formation.clone())], || {
            let view = ctx.create_view(image, &Default::default());
            let out = ctx.create_view(&self.output, &Default::default());
            let tv = wgpu::BindingResource::TextureView;
            layout::bind_in_order(ctx, "forward blur", &self.layout, &[self.params.as_entire_binding(), tv(&view), formation.as_entire_binding(), self.sources.as_entire_binding(), tv(&out)])
        });
        let timestamp_writes = timer.and_then(|t| t.compute_scope("forward_blur"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("forward blur"), timestamp_writes });
        pass.set_bind_group(0, &bind, &[]);
        for p in [&self.spread, &self.gather] {
            pass.set_pipeline(p);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        }
    }

    /// Test access: runs the pass on uploaded `image` and `formation` and reads the result.
    pub fn run(&self, ctx: &GpuContext, s: &BlurSetup, image: &[[f32; 4]], formation: &[[[f32; 4]; 3]]) -> Result<Vec<[f32; 4]>, GpuError> {
        let tex = layout::upload_rgba32f(&ctx, "forward blur input", self.width, self.height, image);
        let buf = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("forward blur formation"), size: (formation.len() * 48).max(48) as u64, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        ctx.queue.write_buffer(&buf, 0, bytemuck::cast_slice(formation));
        self.prepare(ctx, s);
        ctx.checked("forward blur", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            self.encode(ctx, &mut enc, &tex, &buf, None);
            ctx.queue.submit([enc.finish()]);
        })?;
        crate::readback::read_rgba32f_texture(ctx, &self.output)
    }
}
