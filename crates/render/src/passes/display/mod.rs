//! Display (compute, "display"): the accumulated XYZ image tone mapped to an
//! `Rgba8Unorm` texture of sRGB-encoded values for the screen, the GPU twin of
//! [`undersea_world::tonemap::xyz_to_srgb8`] (its CPU reference). Input: an XYZ
//! `Rgba32Float` texture and `render.exposure_ev`; output: [`DisplayPass::output`].

use bytemuck::{Pod, Zeroable};
use undersea_optics::colour::linear_srgb_from_xyz_matrix;
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;

use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::timing::GpuTimer;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
struct DisplayParams {
    m0: [f32; 4],
    m1: [f32; 4],
    m2: [f32; 4],
    exposure: [f32; 4],
}

pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct DisplayPass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    output: wgpu::Texture,
    bind: BindCache,
}

impl DisplayPass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("display.wgsl"), "display.wgsl")?;
        ctx.checked("display pipeline", || {
            let module = crate::shader::create_module(d, "display.wgsl", src);
            let c = wgpu::ShaderStages::COMPUTE;
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("display"),
                entries: &[layout::uniform(0, c), layout::texture(1, c, wgpu::TextureViewDimension::D2), layout::storage_texture(2, DISPLAY_FORMAT, wgpu::TextureViewDimension::D2)],
            });
            let pipeline = layout::compute_pipeline(ctx, "display", &module, "display", &layout);
            let params = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("display params"), size: std::mem::size_of::<DisplayParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let output = layout::image_2d(ctx, "display", width, height, DISPLAY_FORMAT, layout::STORAGE_IMAGE);
            Self { pipeline, layout, params, output, bind: BindCache::default() }
        })
    }

    /// The tone-mapped image (sRGB-encoded values in `Rgba8Unorm`).
    pub fn output(&self) -> &wgpu::Texture {
        &self.output
    }

    pub fn prepare(&self, ctx: &GpuContext, exposure_ev: f64) {
        let m = linear_srgb_from_xyz_matrix();
        let row = |r: [f64; 3]| [r[0] as f32, r[1] as f32, r[2] as f32, 0.0];
        let scale = LUMINOUS_EFFICACY_LM_W / (1.2 * 2f64.powf(exposure_ev));
        let p = DisplayParams { m0: row(m[0]), m1: row(m[1]), m2: row(m[2]), exposure: [scale as f32, 0.0, 0.0, 0.0] };
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, xyz: &wgpu::Texture, timer: Option<&mut GpuTimer>) {
        let bind = self.bind.get_or(vec![Bound::Texture(xyz.clone())], || {
            let a = ctx.create_view(xyz, &Default::default());
            let o = ctx.create_view(&self.output, &Default::default());
            layout::bind_in_order(ctx, "display", &self.layout, &[self.params.as_entire_binding(), wgpu::BindingResource::TextureView(&a), wgpu::BindingResource::TextureView(&o)])
        });
        let timestamp_writes = timer.and_then(|t| t.compute_scope("display"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("display"), timestamp_writes });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(self.output.width().div_ceil(8), self.output.height().div_ceil(8), 1);
    }

    /// Reads the output back as RGBA8 rows.
    pub fn read(&self, ctx: &GpuContext) -> Result<Vec<[u8; 4]>, GpuError> {
        crate::readback::read_rgba8_texture(ctx, &self.output)
    }
}
