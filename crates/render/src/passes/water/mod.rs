//! The water-scene pass (compute): inputs the frame uniforms and optics
//! tables ([`crate::frame::Frame`]) and the ocean textures of
//! [`crate::passes::ocean_fft`]; output an `Rgba32Float` image of linear CIE
//! XYZ (W/(m²·sr); ×683 for cd/m²). One GPU timing scope, "water".

use crate::context::{GpuContext, GpuError};
use crate::passes::layout;
use crate::frame::{Frame, FrameParams};
use crate::timing::GpuTimer;

/// The WGSL source after include expansion.
pub fn shader_source() -> Result<String, String> {
    crate::shader::compose(include_str!("water.wgsl"))
}

/// A look-up request for [`WaterPass::probe`] (WGSL `Probe`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Probe {
    pub depth_a_m: f32,
    pub depth_b_m: f32,
    pub length_m: f32,
    pub band: u32,
}

pub struct WaterPass {
    pipeline: wgpu::ComputePipeline,
    probe_pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    pub output: wgpu::Texture,
    /// The primary floor's sun term without caustics (XYZ) and the caustic factor applied (w).
    pub floor_sun: wgpu::Texture,
    /// The primary floor's normal (xyz) and distance from the camera along the path (w; 0 = no floor).
    pub floor_geometry: wgpu::Texture,
    /// The world point seen first in each pixel (w = 1) or the view direction (w = 0).
    pub reproject: wgpu::Texture,
    /// Per pixel 3 × vec4 (the primary segment's image formation I = J·T + B):
    /// transmission T per XYZ channel, backscatter B (XYZ), object radiance J (XYZ).
    pub formation: wgpu::Buffer,
    width: u32,
    height: u32,
}

/// The inputs of one dispatch.
pub struct WaterInputs<'a> {
    pub iops: &'a wgpu::Buffer,
    pub integrals: &'a wgpu::Buffer,
    pub phase: &'a wgpu::Buffer,
    pub ocean_displacement: &'a wgpu::TextureView,
    pub ocean_normal: &'a wgpu::TextureView,
    pub band_consts: &'a wgpu::Buffer,
    /// The lights (`Frame::lights`, at least one entry; `FrameParams::devices[1]` of them are used).
    pub lights: &'a wgpu::Buffer,
    /// G-buffer of the surface mesh pass.
    pub surface_position: &'a wgpu::TextureView,
    pub surface_normal: &'a wgpu::TextureView,
    /// The caustics map (a 1×1 texture holding 1 when caustics are off).
    pub caustics_map: &'a wgpu::TextureView,
    /// Volumetric caustics slices (2-D array view).
    pub caustics_volume: &'a wgpu::TextureView,
    /// The light field's in-scattering (3-D `Rgba16Float`), its linear sampler and the irradiances (`light_field.rs`).
    pub light_field: &'a wgpu::TextureView,
    pub light_field_sampler: &'a wgpu::Sampler,
    pub light_field_irradiance: &'a wgpu::Buffer,
}

impl WaterPass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("water.wgsl"), "water.wgsl")?;
        ctx.checked("water pipeline", || {
            let module = crate::shader::create_module(d, "water.wgsl", src);
            let (c, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2);
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("water"),
                entries: &[
                    layout::uniform(0, c),
                    layout::storage(1, c, true),
                    layout::storage(2, c, true),
                    layout::storage(3, c, true),
                    layout::texture(4, c, d2),
                    layout::texture(5, c, d2),
                    layout::storage_texture_rgba32f(6),
                    layout::storage(7, c, true),
                    layout::texture(10, c, d2),
                    layout::texture(11, c, d2),
                    layout::texture(12, c, d2),
                    layout::texture(13, c, wgpu::TextureViewDimension::D2Array),
                    layout::storage_texture_rgba32f(14),
                    layout::storage_texture_rgba32f(15),
                    layout::storage_texture_rgba32f(16),
                    layout::storage(17, c, false),
                    layout::storage(18, c, true),
                    wgpu::BindGroupLayoutEntry { binding: 19, visibility: c, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D3, multisampled: false }, count: None },
                    wgpu::BindGroupLayoutEntry { binding: 20, visibility: c, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
                    layout::storage(21, c, true),
                ],
            });
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("water"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
            let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("water render"),
                layout: Some(&pl),
                module: &module,
                entry_point: Some("render"),
                compilation_options: Default::default(),
                cache: None,
            });
            let probe_pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("water probe"),
                layout: None,
                module: &module,
                entry_point: Some("probe"),
                compilation_options: Default::default(),
                cache: None,
            });
            let params = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame params"),
                size: std::mem::size_of::<FrameParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let image = |label: &str| layout::image_2d(d, label, width, height, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE);
            let formation = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("image formation"),
                size: (width as u64 * height as u64 * 3 * 16).max(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            Self { pipeline, probe_pipeline, layout, params, output: image("water xyz"), floor_sun: image("floor sun"), floor_geometry: image("floor geometry"), reproject: image("reprojection points"), formation, width, height }
        })
    }

    pub fn prepare(&self, ctx: &GpuContext, frame: &Frame) {
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&frame.params));
    }

    /// Runs the shader's table look-ups for `probes` (the CPU reference is
    /// `OpticsTables`): per probe (τ(a), ∫K_d(a), σ_t(a), T(a → b over length)).
    pub fn probe(&self, ctx: &GpuContext, frame: &Frame, inputs: &WaterInputs, probes: &[Probe]) -> Result<Vec<[f32; 4]>, GpuError> {
        self.prepare(ctx, frame);
        let d = &ctx.device;
        let inb = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe in"), size: (probes.len().max(1) * 16) as u64, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        ctx.queue.write_buffer(&inb, 0, bytemuck::cast_slice(probes));
        let size = (probes.len().max(1) * 16) as u64;
        let outb = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
        let readb = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe read"), size, usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        ctx.checked("water probe", || {
            let layout = self.probe_pipeline.get_bind_group_layout(0);
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water probe"),
                layout: &layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: inputs.iops.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: inputs.integrals.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 8, resource: inb.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 9, resource: outb.as_entire_binding() },
                ],
            });
            let mut enc = d.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("water probe"), timestamp_writes: None });
                pass.set_pipeline(&self.probe_pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups((probes.len() as u32).div_ceil(64), 1, 1);
            }
            enc.copy_buffer_to_buffer(&outb, 0, &readb, 0, size);
            ctx.queue.submit([enc.finish()]);
        })?;
        let bytes = crate::readback::read_buffer(ctx, &readb)?;
        Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&bytes)[..probes.len()].to_vec())
    }

    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, inputs: &WaterInputs, timer: Option<&mut GpuTimer>) {
        let out_view = self.output.create_view(&Default::default());
        let sun_view = self.floor_sun.create_view(&Default::default());
        let geo_view = self.floor_geometry.create_view(&Default::default());
        let reproject_view = self.reproject.create_view(&Default::default());
        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: inputs.iops.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: inputs.integrals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: inputs.phase.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(inputs.ocean_displacement) },
                wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(inputs.ocean_normal) },
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&out_view) },
                wgpu::BindGroupEntry { binding: 7, resource: inputs.band_consts.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 10, resource: wgpu::BindingResource::TextureView(inputs.surface_position) },
                wgpu::BindGroupEntry { binding: 11, resource: wgpu::BindingResource::TextureView(inputs.surface_normal) },
                wgpu::BindGroupEntry { binding: 12, resource: wgpu::BindingResource::TextureView(inputs.caustics_map) },
                wgpu::BindGroupEntry { binding: 13, resource: wgpu::BindingResource::TextureView(inputs.caustics_volume) },
                wgpu::BindGroupEntry { binding: 14, resource: wgpu::BindingResource::TextureView(&sun_view) },
                wgpu::BindGroupEntry { binding: 15, resource: wgpu::BindingResource::TextureView(&geo_view) },
                wgpu::BindGroupEntry { binding: 16, resource: wgpu::BindingResource::TextureView(&reproject_view) },
                wgpu::BindGroupEntry { binding: 17, resource: self.formation.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 18, resource: inputs.lights.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 19, resource: wgpu::BindingResource::TextureView(inputs.light_field) },
                wgpu::BindGroupEntry { binding: 20, resource: wgpu::BindingResource::Sampler(inputs.light_field_sampler) },
                wgpu::BindGroupEntry { binding: 21, resource: inputs.light_field_irradiance.as_entire_binding() },
            ],
        });
        let timestamp_writes = timer.and_then(|t| t.compute_scope("water"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("water"), timestamp_writes });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
    }
}
