//! Display (compute, "display"): the accumulated XYZ image tone mapped to an
//! `Rgba8Unorm` texture of sRGB-encoded values for the screen, the GPU twin of
//! [`crate::tonemap::xyz_to_srgb8`] (its CPU reference). Input: an XYZ
//! `Rgba32Float` texture and `render.exposure_ev`; output: [`DisplayPass::output`].

use bytemuck::{Pod, Zeroable};
use undersea_optics::colour::linear_srgb_from_xyz_matrix;
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;

use crate::context::{GpuContext, GpuError};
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
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("display"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
            let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("display"), layout: Some(&pl), module: &module, entry_point: Some("display"), compilation_options: Default::default(), cache: None });
            let params = d.create_buffer(&wgpu::BufferDescriptor { label: Some("display params"), size: std::mem::size_of::<DisplayParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let output = d.create_texture(&wgpu::TextureDescriptor {
                label: Some("display"),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DISPLAY_FORMAT,
                usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            Self { pipeline, layout, params, output }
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
        let a = xyz.create_view(&Default::default());
        let o = self.output.create_view(&Default::default());
        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&a) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&o) },
            ],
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
