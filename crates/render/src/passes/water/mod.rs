//! The water-scene pass (compute): inputs the frame uniforms and optics
//! tables ([`crate::frame::Frame`]) and the ocean textures of
//! [`crate::passes::ocean_fft`]; output an `Rgba32Float` image of linear CIE
//! XYZ (W/(m²·sr); ×683 for cd/m²). One GPU timing scope, "water".

use crate::context::{CompiledCompute, GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::frame::{Frame, FrameParams};
use crate::timing::GpuTimer;

/// The WGSL source after include expansion.
pub fn shader_source() -> Result<String, String> {
    crate::shader::compose(include_str!("water.wgsl"))
}

/// The probe shader's WGSL after include expansion.
pub fn probe_source() -> Result<String, String> {
    crate::shader::compose(include_str!("probe.wgsl"))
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
    /// The probe's pipeline (its own shader, probe.wgsl), made on first use.
    probe_pipeline: std::sync::OnceLock<wgpu::ComputePipeline>,
    probe_light_field_pipeline: std::sync::OnceLock<wgpu::ComputePipeline>,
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
    /// Views of output, floor_sun, floor_geometry, reproject.
    views: [wgpu::TextureView; 4],
    width: u32,
    height: u32,
    bind: BindCache,
}

/// What each binding of `water.wgsl` holds: the bind-group layout and the
/// bind group are both built from [`BINDINGS`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    Params,
    Iops,
    Integrals,
    Phase,
    OceanDisplacement,
    OceanNormal,
    FineDisplacement,
    FineNormal,
    OutXyz,
    Bands,
    SurfacePosition,
    SurfaceNormal,
    CausticsMap,
    CausticsNear,
    CausticsVolume,
    FloorSun,
    FloorGeometry,
    Reproject,
    Formation,
    Lights,
    LightField,
    LightFieldFacets,
    LightFieldSampler,
    LightFieldIrradiance,
    Heightmap,
    Objects,
}

/// (binding, slot) of the water pass, as declared in `water.wgsl`.
const BINDINGS: [(u32, Slot); 26] = [
    (0, Slot::Params),
    (1, Slot::Iops),
    (2, Slot::Integrals),
    (3, Slot::Phase),
    (4, Slot::OceanDisplacement),
    (5, Slot::OceanNormal),
    (6, Slot::OutXyz),
    (7, Slot::Bands),
    (8, Slot::FineDisplacement),
    (9, Slot::FineNormal),
    (10, Slot::SurfacePosition),
    (11, Slot::SurfaceNormal),
    (12, Slot::CausticsMap),
    (13, Slot::CausticsVolume),
    (14, Slot::FloorSun),
    (15, Slot::FloorGeometry),
    (16, Slot::Reproject),
    (17, Slot::Formation),
    (18, Slot::Lights),
    (19, Slot::LightField),
    (20, Slot::LightFieldSampler),
    (21, Slot::LightFieldIrradiance),
    (22, Slot::CausticsNear),
    (23, Slot::Objects),
    (24, Slot::LightFieldFacets),
    (30, Slot::Heightmap),
];

impl Slot {
    fn layout_entry(self, binding: u32) -> wgpu::BindGroupLayoutEntry {
        let (c, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2);
        match self {
            Slot::Params => layout::uniform(binding, c),
            Slot::Iops | Slot::Integrals | Slot::Phase | Slot::Bands | Slot::Lights | Slot::LightFieldIrradiance | Slot::Objects => layout::storage(binding, c, true),
            Slot::Formation => layout::storage(binding, c, false),
            Slot::OceanDisplacement | Slot::OceanNormal | Slot::FineDisplacement | Slot::FineNormal | Slot::SurfacePosition | Slot::SurfaceNormal | Slot::CausticsMap | Slot::CausticsNear | Slot::Heightmap => layout::texture(binding, c, d2),
            Slot::CausticsVolume => layout::texture(binding, c, wgpu::TextureViewDimension::D2Array),
            Slot::OutXyz | Slot::FloorSun | Slot::FloorGeometry | Slot::Reproject => layout::storage_texture_rgba32f(binding),
            Slot::LightField | Slot::LightFieldFacets => wgpu::BindGroupLayoutEntry { binding, visibility: c, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D3, multisampled: false }, count: None },
            Slot::LightFieldSampler => wgpu::BindGroupLayoutEntry { binding, visibility: c, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
        }
    }

    fn resource(self, pass: &WaterPass, inputs: &WaterInputs) -> Bound {
        let (v, b) = (|x: &wgpu::TextureView| Bound::View(x.clone()), |x: &wgpu::Buffer| Bound::Buffer(x.clone()));
        match self {
            Slot::Params => b(&pass.params),
            Slot::Iops => b(inputs.iops),
            Slot::Integrals => b(inputs.integrals),
            Slot::Phase => b(inputs.phase),
            Slot::OceanDisplacement => v(inputs.ocean_displacement),
            Slot::OceanNormal => v(inputs.ocean_normal),
            Slot::FineDisplacement => v(inputs.fine_displacement),
            Slot::FineNormal => v(inputs.fine_normal),
            Slot::OutXyz => v(&pass.views[0]),
            Slot::Bands => b(inputs.band_consts),
            Slot::SurfacePosition => v(inputs.surface_position),
            Slot::SurfaceNormal => v(inputs.surface_normal),
            Slot::CausticsMap => v(inputs.caustics_map),
            Slot::CausticsNear => v(inputs.caustics_near),
            Slot::CausticsVolume => v(inputs.caustics_volume),
            Slot::FloorSun => v(&pass.views[1]),
            Slot::FloorGeometry => v(&pass.views[2]),
            Slot::Reproject => v(&pass.views[3]),
            Slot::Formation => b(&pass.formation),
            Slot::Lights => b(inputs.lights),
            Slot::LightField => v(inputs.light_field),
            Slot::LightFieldFacets => v(inputs.light_field_facets),
            Slot::LightFieldSampler => Bound::Sampler(inputs.light_field_sampler.clone()),
            Slot::LightFieldIrradiance => b(inputs.light_field_irradiance),
            Slot::Heightmap => v(inputs.heightmap),
            Slot::Objects => b(inputs.objects),
        }
    }
}

/// The inputs of one dispatch.
pub struct WaterInputs<'a> {
    pub iops: &'a wgpu::Buffer,
    pub integrals: &'a wgpu::Buffer,
    pub phase: &'a wgpu::Buffer,
    pub ocean_displacement: &'a wgpu::TextureView,
    pub ocean_normal: &'a wgpu::TextureView,
    /// The sea's fine cascade (the coarse one's textures again when it has none).
    pub fine_displacement: &'a wgpu::TextureView,
    pub fine_normal: &'a wgpu::TextureView,
    pub band_consts: &'a wgpu::Buffer,
    /// The lights (`Frame::lights`, at least one entry; `FrameParams::devices[1]` of them are used).
    pub lights: &'a wgpu::Buffer,
    /// G-buffer of the surface mesh pass.
    pub surface_position: &'a wgpu::TextureView,
    pub surface_normal: &'a wgpu::TextureView,
    /// The caustics map (a 1×1 texture holding 1 when caustics are off).
    pub caustics_map: &'a wgpu::TextureView,
    /// The camera-centred near map (frame.caustics.near_enabled).
    pub caustics_near: &'a wgpu::TextureView,
    /// Volumetric caustics slices (2-D array view).
    pub caustics_volume: &'a wgpu::TextureView,
    /// The light field's in-scattering (3-D `Rgba16Float`), its linear sampler and the irradiances (`light_field.rs`).
    pub light_field: &'a wgpu::TextureView,
    /// The facet irradiances (3-D `Rgba16Float`, the same sampler).
    pub light_field_facets: &'a wgpu::TextureView,
    pub light_field_sampler: &'a wgpu::Sampler,
    /// The floor's heightmap (`R32Float`, 1×1 when the floor has none).
    pub heightmap: &'a wgpu::TextureView,
    pub light_field_irradiance: &'a wgpu::Buffer,
    /// The mesh objects (`crate::objects::pack`; with none, only the phase lobe table the correction for the water in front of an object reads).
    pub objects: &'a wgpu::Buffer,
}

impl WaterPass {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("water.wgsl"), "water.wgsl")?;
        let entries: Vec<wgpu::BindGroupLayoutEntry> = BINDINGS.iter().map(|(binding, slot)| slot.layout_entry(*binding)).collect();
        // Compiled once per device (seconds on a software device), shared by every session.
        let key = format!("water.wgsl render {entries:?}\n{src}");
        let compiled = ctx.compiled_compute(&key, || {
            ctx.checked("water pipeline", || {
                let module = crate::shader::create_module(d, "water.wgsl", src);
                let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("water"), entries: &entries });
                let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("water"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
                let pipeline = ctx.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("water render"),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some("render"),
                    compilation_options: Default::default(),
                    cache: None,
                });
                CompiledCompute { layout, pipeline }
            })
        })?;
        let CompiledCompute { layout: bind_layout, pipeline } = compiled;
        ctx.checked("water pass", || {
            let params = ctx.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame params"),
                size: std::mem::size_of::<FrameParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let image = |label: &str| layout::image_2d(ctx, label, width, height, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE);
            let formation = ctx.create_buffer(&wgpu::BufferDescriptor {
                label: Some("image formation"),
                size: (width as u64 * height as u64 * 3 * 16).max(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let (output, floor_sun, floor_geometry, reproject) = (image("water xyz"), image("floor sun"), image("floor geometry"), image("reprojection points"));
            let view = |t: &wgpu::Texture| ctx.create_view(t, &Default::default());
            let views = [view(&output), view(&floor_sun), view(&floor_geometry), view(&reproject)];
            Self { pipeline, probe_pipeline: std::sync::OnceLock::new(), probe_light_field_pipeline: std::sync::OnceLock::new(), layout: bind_layout, params, output, floor_sun, floor_geometry, reproject, views, formation, width, height, bind: BindCache::default() }
        })
    }

    pub fn prepare(&self, ctx: &GpuContext, frame: &Frame) {
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&frame.params));
    }

    /// Runs the shader's table look-ups for `probes` (the CPU reference is
    /// `OpticsTables`): per probe (τ(a), ∫K_d(a), σ_t(a), T(a → b over length)).
    pub fn probe(&self, ctx: &GpuContext, frame: &Frame, inputs: &WaterInputs, probes: &[Probe]) -> Result<Vec<[f32; 4]>, GpuError> {
        let entries = [
            wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: inputs.iops.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: inputs.integrals.as_entire_binding() },
        ];
        self.run_probe(ctx, frame, probes, "probe", &self.probe_pipeline, &entries)
    }

    /// Samples the light field as the pass does for `probes` read as (depth [m], propagation
    /// zenith from straight down [rad], azimuth from the refracted sun's [rad], band): per probe
    /// (J, L, 0, 0) of the band, normalised as the table stores them (the CPU reference is
    /// `LightFieldTable::values`).
    pub fn probe_light_field(&self, ctx: &GpuContext, frame: &Frame, inputs: &WaterInputs, probes: &[Probe]) -> Result<Vec<[f32; 4]>, GpuError> {
        let entries = [
            wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 19, resource: wgpu::BindingResource::TextureView(inputs.light_field) },
            wgpu::BindGroupEntry { binding: 20, resource: wgpu::BindingResource::Sampler(inputs.light_field_sampler) },
        ];
        self.run_probe(ctx, frame, probes, "probe_light_field", &self.probe_light_field_pipeline, &entries)
    }

    fn run_probe(&self, ctx: &GpuContext, frame: &Frame, probes: &[Probe], entry: &'static str, cell: &std::sync::OnceLock<wgpu::ComputePipeline>, inputs: &[wgpu::BindGroupEntry]) -> Result<Vec<[f32; 4]>, GpuError> {
        self.prepare(ctx, frame);
        let d = &ctx.device;
        let inb = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("probe in"), size: (probes.len().max(1) * 16) as u64, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        ctx.queue.write_buffer(&inb, 0, bytemuck::cast_slice(probes));
        let size = (probes.len().max(1) * 16) as u64;
        let outb = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
        let readb = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("probe read"), size, usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let src = crate::shader::compose_for(include_str!("probe.wgsl"), "probe.wgsl")?;
        ctx.checked("water probe", || {
            let pipeline = cell.get_or_init(|| {
                let module = crate::shader::create_module(d, "probe.wgsl", src);
                ctx.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("water probe"), layout: None, module: &module, entry_point: Some(entry), compilation_options: Default::default(), cache: None })
            });
            let layout = pipeline.get_bind_group_layout(0);
            let mut entries = inputs.to_vec();
            entries.push(wgpu::BindGroupEntry { binding: 8, resource: inb.as_entire_binding() });
            entries.push(wgpu::BindGroupEntry { binding: 9, resource: outb.as_entire_binding() });
            let bind = ctx.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("water probe"), layout: &layout, entries: &entries });
            let mut enc = d.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("water probe"), timestamp_writes: None });
                pass.set_pipeline(pipeline);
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
        let bind = self.bind.get(ctx, "water", &self.layout, BINDINGS.iter().map(|(binding, slot)| (*binding, slot.resource(self, inputs))).collect());
        let timestamp_writes = timer.and_then(|t| t.compute_scope("water"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("water"), timestamp_writes });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
    }
}
