//! Temporal accumulation of the final image (compute, "temporal"): inputs this
//! frame's XYZ image, the world point (or direction) seen in each pixel from
//! the water pass, the previous camera and the history; output the new
//! history, which is the displayed image. The water pass jitters its view-ray
//! march per frame ([`march_offset`]), so a still view converges to the
//! continuous volume integral; reprojection and the neighbourhood clamp keep a
//! moving camera and moving caustics from ghosting.


use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::timing::GpuTimer;

crate::gpu_struct! {
    pub struct TemporalParams {
        /// previous frame: clip from world (column-major)
        pub prev_clip_from_world: crate::gpu_types::Mat4,
        /// Weight α of this frame (1: no history).
        pub alpha: f32,
        /// 1 when the history is valid (same image, camera known), else 0.
        pub history_valid: u32,
        pub _pad0: u32,
        pub _pad1: u32,
    }
}

/// The march offset of frame `k` in [0, 1): the golden-ratio (Weyl) sequence,
/// k = 0 → 0, so a single frame marches exactly as without accumulation.
pub fn march_offset(k: u32) -> f64 {
    (k as f64 * 0.618_033_988_749_894_9).fract()
}

/// Blend weight of frame `k` (0-based since the last reset) with history length `n`.
pub fn blend_weight(k: u32, n: u32) -> f64 {
    1.0 / (k + 1).min(n.max(1)) as f64
}

pub struct TemporalPass {
    binds: [BindCache; 2],
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    /// Ping-pong: `latest` is the newest output.
    images: [wgpu::Texture; 2],
    latest: usize,
}

impl TemporalPass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("temporal.wgsl"), "temporal.wgsl")?;
        ctx.checked("temporal pipeline", || {
            let module = crate::shader::create_module(d, "temporal.wgsl", src);
            let (c, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2);
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("temporal"), entries: &[layout::uniform(0, c), layout::texture(1, c, d2), layout::texture(2, c, d2), layout::texture(3, c, d2), layout::storage_texture_rgba32f(4)] });
            let pipeline = layout::compute_pipeline(ctx, "temporal", &module, "temporal", &layout);
            let params = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("temporal params"), size: std::mem::size_of::<TemporalParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let image = || layout::image_2d(ctx, "temporal history", width, height, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE | wgpu::TextureUsages::COPY_DST);
            Self { binds: Default::default(), pipeline, layout, params, images: [image(), image()], latest: 0 }
        })
    }

    /// The newest accumulated image.
    pub fn output(&self) -> &wgpu::Texture {
        &self.images[self.latest]
    }

    /// `alpha`: this frame's weight (1 = no history); `prev_clip_from_world`: the previous frame's camera.
    pub fn prepare(&self, ctx: &GpuContext, alpha: f64, prev_clip_from_world: [[f32; 4]; 4]) {
        let p = TemporalParams { prev_clip_from_world: crate::gpu_types::Mat4(prev_clip_from_world), alpha: alpha as f32, history_valid: (alpha < 1.0) as u32, _pad0: 0, _pad1: 0 };
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    /// Test access: uploads `history` as the newest output, then blends
    /// `current` with its `reproject` points (row-major, this pass's size)
    /// into it with weight `alpha` and the previous camera, and reads the result.
    pub fn run(&mut self, ctx: &GpuContext, alpha: f64, prev_clip_from_world: [[f32; 4]; 4], history: &[[f32; 4]], current: &[[f32; 4]], reproject: &[[f32; 4]]) -> Result<Vec<[f32; 4]>, GpuError> {
        let (w, h) = (self.images[0].width(), self.images[0].height());
        let (cur, rep) = (layout::upload_rgba32f(&ctx, "temporal current", w, h, current), layout::upload_rgba32f(&ctx, "temporal reprojection", w, h, reproject));
        // The history textures are storage outputs; the test history is copied in.
        let staging = layout::upload_rgba32f(&ctx, "temporal history in", w, h, history);
        ctx.checked("temporal", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            enc.copy_texture_to_texture(staging.as_image_copy(), self.images[self.latest].as_image_copy(), wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 });
            ctx.queue.submit([enc.finish()]);
        })?;
        self.prepare(ctx, alpha, prev_clip_from_world);
        ctx.checked("temporal", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            self.encode(ctx, &mut enc, &cur, &rep, None);
            ctx.queue.submit([enc.finish()]);
        })?;
        crate::readback::read_rgba32f_texture(ctx, self.output())
    }

    /// Blends `current` (with its `reproject` points) into the history; afterwards [`Self::output`] is the result.
    pub fn encode(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, current: &wgpu::Texture, reproject: &wgpu::Texture, timer: Option<&mut GpuTimer>) {
        let next = 1 - self.latest;
        let key = vec![Bound::Texture(current.clone()), Bound::Texture(reproject.clone())];
        let bind = self.binds[next].get_or(key, || {
            let view = |t: &wgpu::Texture| ctx.create_view(t, &Default::default());
            let (a, b, c, o) = (view(current), view(&self.images[self.latest]), view(reproject), view(&self.images[next]));
            let tv = wgpu::BindingResource::TextureView;
            layout::bind_in_order(ctx, "temporal", &self.layout, &[self.params.as_entire_binding(), tv(&a), tv(&b), tv(&c), tv(&o)])
        });
        {
            let timestamp_writes = timer.and_then(|t| t.compute_scope("temporal"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("temporal"), timestamp_writes });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(current.width().div_ceil(8), current.height().div_ceil(8), 1);
        }
        self.latest = next;
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn march_offsets_are_stratified_and_weights_form_a_running_mean() {
        assert_eq!(super::march_offset(0), 0.0);
        // Any 8 consecutive offsets put at most 2 in each eighth of [0, 1).
        let mut count = [0u32; 8];
        for k in 3..11 {
            count[(super::march_offset(k) * 8.0) as usize] += 1;
        }
        assert!(count.iter().all(|&c| c <= 2), "{count:?}");
        // 1, 1/2, 1/3 … is the running mean; capped at 1/n.
        assert_eq!(super::blend_weight(0, 8), 1.0);
        assert_eq!(super::blend_weight(2, 8), 1.0 / 3.0);
        assert_eq!(super::blend_weight(20, 8), 1.0 / 8.0);
    }
}
