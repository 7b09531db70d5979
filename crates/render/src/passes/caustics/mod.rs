//! Caustics (thesis §6.2.1 steps 1–6).
//!
//! Inputs: the ocean textures of [`crate::passes::ocean_fft`] and a
//! [`CausticsSetup`] (from the scene) with this frame's [`FrameJitter`].
//! Outputs: the accumulated floor map C(x, z) over one period (mips for the
//! footprint filter) and the accumulated volume slices C_vol(x, z_k), all
//! `R32Float`, 1 under a flat surface.
//!
//! 1–2. "caustics_photons" (compute): a photon grid over one period of the sea
//!    surface, independent of the water mesh; each photon refracted by the exact
//!    surface normal and traced to the terrain; a second, fine grid of beam
//!    photons for the volume (surface only).
//! 3–4. "caustics_splat" (raster): per photon-grid triangle the compression
//!    ratio A_specular/A_caustic with the Fresnel transmittance, relative to a
//!    flat surface, splatted over its caustic triangle with additive blending.
//!    Triangle splatting rather than point splatting: each triangle's flux
//!    lands exactly on its footprint, so the map conserves the flux by
//!    construction and has no point-sampling noise (docs/caustics.md).
//! 5. "caustics_volume" (raster): the beams between specular and caustic
//!    triangles, adaptively tessellated (compression ratio, size on screen),
//!    cut at depth slices and splatted the same way.
//! 6. "caustics_temporal" (compute): accumulation over frames in map space
//!    with a jittered photon grid and a neighbourhood clamp when the waves move;
//!    then the floor map's box-filtered mip chain. The screen-space, edge-aware
//!    half of the denoiser is [`crate::passes::caustics_denoise`].

use bytemuck::{Pod, Zeroable};

use crate::context::{GpuContext, GpuError};
use crate::passes::layout;
use crate::shader::{compose_for, create_module};
use crate::timing::GpuTimer;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct PhotonParams {
    pub sun_dir: [f32; 4],
    pub grid: [f32; 4],
    pub ocean: [f32; 4],
    pub terrain_a: [f32; 4],
    pub terrain_b: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SplatParams {
    pub sun_dir: [f32; 4],
    pub grid: [f32; 4],
    pub limits: [f32; 4],
}

/// WGSL `VolumeParams` of volume.wgsl (one per slice).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VolumeParams {
    pub sun_dir: [f32; 4],
    /// photon origin x, z, period, coarse grid
    pub grid: [f32; 4],
    /// most tessellation K, max compression, slice depth [m], slice texel [m]
    pub tess: [f32; 4],
    /// slice map origin x, z, pixel angle [rad], unused
    pub map: [f32; 4],
    /// camera position [m], unused
    pub camera: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
struct AccumulateParams {
    blend: [f32; 4],
}

/// Format the photons are splatted into: blendable in core WebGPU.
pub const MAP_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// Format of the accumulated maps the water pass reads (storage-writable).
pub const HISTORY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Where the photons start and where the maps lie (everything but the per-frame jitter and camera).
#[derive(Debug, Clone, PartialEq)]
pub struct CausticsSetup {
    pub photon_params: PhotonParams,
    /// The floor map.
    pub splat_params: SplatParams,
    /// The fine beam grid's photons (grid.w = coarse grid × tessellation).
    pub beam_params: PhotonParams,
    /// One per volume slice k = 1 … slices (depth k · spacing).
    pub volume_params: Vec<VolumeParams>,
    /// Floor origin of the map (x, z) and its period [m].
    pub map_origin_xz: [f64; 2],
    pub period_m: f64,
    /// Volumetric caustics: number of depth slices (0 = off) and their spacing [m].
    pub slices: u32,
    pub slice_spacing_m: f64,
    pub volume_resolution: u32,
    pub photon_grid: u32,
    pub map_resolution: u32,
    pub volume_grid: u32,
    pub tessellation: u32,
}

/// What changes from frame to frame without invalidating the history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameJitter {
    /// Photon-grid offset as a fraction of a cell, in [0, 1)².
    pub offset: [f64; 2],
    /// Blend weight of this frame (1: replace the history).
    pub alpha: f64,
    /// Clamp the history to the current frame's neighbourhood (the waves moved).
    pub clamp: bool,
    pub camera_m: [f64; 3],
    /// Angle of one pixel [rad] (on-screen size of the beams).
    pub pixel_angle_rad: f64,
}

impl FrameJitter {
    /// No jitter, no history: a single frame.
    pub fn single(camera_m: [f64; 3], pixel_angle_rad: f64) -> Self {
        Self { offset: [0.0; 2], alpha: 1.0, clamp: false, camera_m, pixel_angle_rad }
    }
}

/// Offset k of the R2 low-discrepancy sequence (Roberts 2018), k = 0 → (0, 0).
pub fn r2_offset(k: u32) -> [f64; 2] {
    const A1: f64 = 0.754_877_666_246_692_8; // 1/φ₂, φ₂ the plastic number
    const A2: f64 = 0.569_840_290_998_053_3; // 1/φ₂²
    [(k as f64 * A1).fract(), (k as f64 * A2).fract()]
}

pub struct CausticsPass {
    setup_grid: u32,
    slices: u32,
    volume_grid: u32,
    tessellation: u32,
    trace: wgpu::ComputePipeline,
    trace_beams: wgpu::ComputePipeline,
    trace_layout: wgpu::BindGroupLayout,
    photons: wgpu::Buffer,
    targets: wgpu::Buffer,
    beam_photons: wgpu::Buffer,
    photon_params: wgpu::Buffer,
    beam_params: wgpu::Buffer,
    splat: wgpu::RenderPipeline,
    splat_layout: wgpu::BindGroupLayout,
    splat_params: wgpu::Buffer,
    volume_pipeline: wgpu::RenderPipeline,
    volume_layout: wgpu::BindGroupLayout,
    volume_params: Vec<wgpu::Buffer>,
    accumulate: wgpu::ComputePipeline,
    accumulate_layout: wgpu::BindGroupLayout,
    accumulate_params: wgpu::Buffer,
    mip_pipeline: wgpu::RenderPipeline,
    mip_layout: wgpu::BindGroupLayout,
    /// This frame's splats (before accumulation).
    current_map: wgpu::Texture,
    current_volume: wgpu::Texture,
    /// Accumulated maps, ping-pong; `latest` holds the newest.
    history: [wgpu::Texture; 2],
    volume_history: [wgpu::Texture; 2],
    latest: usize,
}

fn texture(d: &wgpu::Device, label: &str, size: u32, layers: u32, mips: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages) -> wgpu::Texture {
    d.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: layers },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A full-viewport raster pipeline writing one channel of `format`, additive or not.
fn raster_pipeline(d: &wgpu::Device, label: &str, module: &wgpu::ShaderModule, layout: &wgpu::BindGroupLayout, format: wgpu::TextureFormat, additive: bool) -> wgpu::RenderPipeline {
    let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some(label), bind_group_layouts: &[Some(layout)], immediate_size: 0 });
    let add = wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::One, operation: wgpu::BlendOperation::Add };
    d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&pl),
        vertex: wgpu::VertexState { module, entry_point: Some("vs"), compilation_options: Default::default(), buffers: &[] },
        primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState { format, blend: additive.then_some(wgpu::BlendState { color: add, alpha: add }), write_mask: wgpu::ColorWrites::ALL })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn clear_pass<'e>(enc: &'e mut wgpu::CommandEncoder, label: &str, view: &wgpu::TextureView, timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'e>>) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store } })],
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

fn layer_view(t: &wgpu::Texture, level: u32, layer: u32) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2), base_mip_level: level, mip_level_count: Some(1), base_array_layer: layer, array_layer_count: Some(1), ..Default::default() })
}

fn array_view(t: &wgpu::Texture, level: u32) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), base_mip_level: level, mip_level_count: Some(1), ..Default::default() })
}

impl CausticsPass {
    pub fn new(ctx: &GpuContext, setup: &CausticsSetup) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let (grid, slices, vgrid, tess) = (setup.photon_grid, setup.slices, setup.volume_grid, setup.tessellation);
        let trace_src = compose_for(include_str!("photons.wgsl"), "photons.wgsl")?;
        let splat_src = compose_for(include_str!("splat.wgsl"), "splat.wgsl")?;
        let volume_src = compose_for(include_str!("volume.wgsl"), "volume.wgsl")?;
        let mip_src = compose_for(include_str!("mips.wgsl"), "mips.wgsl")?;
        let acc_src = compose_for(include_str!("accumulate.wgsl"), "accumulate.wgsl")?;
        ctx.checked("caustics pipelines", || {
            let (c, v, d2, da) = (wgpu::ShaderStages::COMPUTE, wgpu::ShaderStages::VERTEX, wgpu::TextureViewDimension::D2, wgpu::TextureViewDimension::D2Array);
            let tm = create_module(d, "photons.wgsl", trace_src);
            let trace_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics photons"), entries: &[layout::uniform(0, c), layout::texture(1, c, d2), layout::texture(2, c, d2), layout::storage(3, c, false), layout::storage(4, c, false)] });
            let tpl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("caustics photons"), bind_group_layouts: &[Some(&trace_layout)], immediate_size: 0 });
            let compute = |label: &str, module: &wgpu::ShaderModule, entry: &str, pl: &wgpu::PipelineLayout| d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some(label), layout: Some(pl), module, entry_point: Some(entry), compilation_options: Default::default(), cache: None });
            let trace = compute("caustics photons", &tm, "trace_photons", &tpl);
            let trace_beams = compute("caustics beam photons", &tm, "beam_photons", &tpl);
            let splat_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics splat"), entries: &[layout::uniform(0, v), layout::storage(1, v, true), layout::storage(2, v, true)] });
            let splat = raster_pipeline(d, "caustics splat", &create_module(d, "splat.wgsl", splat_src), &splat_layout, MAP_FORMAT, true);
            let volume_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics volume"), entries: &[layout::uniform(0, v), layout::storage(1, v, true)] });
            let volume_pipeline = raster_pipeline(d, "caustics volume", &create_module(d, "volume.wgsl", volume_src), &volume_layout, MAP_FORMAT, true);
            let mip_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics mips"), entries: &[layout::texture(0, wgpu::ShaderStages::FRAGMENT, d2)] });
            let mip_pipeline = raster_pipeline(d, "caustics mips", &create_module(d, "mips.wgsl", mip_src), &mip_layout, HISTORY_FORMAT, false);
            let accumulate_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics temporal"), entries: &[layout::uniform(0, c), layout::texture(1, c, da), layout::texture(2, c, da), layout::storage_texture(3, HISTORY_FORMAT, da)] });
            let apl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("caustics temporal"), bind_group_layouts: &[Some(&accumulate_layout)], immediate_size: 0 });
            let accumulate = compute("caustics temporal", &create_module(d, "accumulate.wgsl", acc_src), "accumulate", &apl);
            let storage = |label: &str, size: u64| d.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
            let ub = |label: &str, size: usize| d.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size: size as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let fine = if slices > 0 { vgrid * tess } else { 1 };
            let (vr, layers) = if slices > 0 { (setup.volume_resolution, slices) } else { (1, 1) };
            let res = setup.map_resolution;
            let splat_usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
            let history_usage = splat_usage | wgpu::TextureUsages::STORAGE_BINDING;
            let mips = res.ilog2() + 1;
            Self {
                setup_grid: grid,
                slices,
                volume_grid: vgrid,
                tessellation: tess,
                trace,
                trace_beams,
                trace_layout,
                photons: storage("photons", ((grid + 1) as u64).pow(2) * 32),
                targets: storage("photon targets", ((grid + 1) as u64).pow(2) * 16),
                beam_photons: storage("beam photons", ((fine + 1) as u64).pow(2) * 32),
                photon_params: ub("photon params", std::mem::size_of::<PhotonParams>()),
                beam_params: ub("beam photon params", std::mem::size_of::<PhotonParams>()),
                splat,
                splat_layout,
                splat_params: ub("splat params", std::mem::size_of::<SplatParams>()),
                volume_pipeline,
                volume_layout,
                volume_params: (0..slices).map(|_| ub("volume params", std::mem::size_of::<VolumeParams>())).collect(),
                accumulate,
                accumulate_layout,
                accumulate_params: ub("temporal params", std::mem::size_of::<AccumulateParams>()),
                mip_pipeline,
                mip_layout,
                current_map: texture(d, "caustics splat", res, 1, 1, MAP_FORMAT, splat_usage),
                current_volume: texture(d, "volume caustics splat", vr, layers, 1, MAP_FORMAT, splat_usage),
                history: [0, 1].map(|_| texture(d, "caustics map", res, 1, mips, HISTORY_FORMAT, history_usage)),
                volume_history: [0, 1].map(|_| texture(d, "volume caustics", vr, layers, 1, HISTORY_FORMAT, history_usage)),
                latest: 0,
            }
        })
    }

    /// The accumulated floor map (mip chain).
    pub fn map(&self) -> &wgpu::Texture {
        &self.history[self.latest]
    }

    /// The accumulated volume slices (one layer per slice; a 1-layer dummy when off).
    pub fn volume(&self) -> &wgpu::Texture {
        &self.volume_history[self.latest]
    }

    /// This frame's floor splat before accumulation (R16Float).
    pub fn current_map(&self) -> &wgpu::Texture {
        &self.current_map
    }

    /// Uploads `setup` with this frame's jitter and blend.
    pub fn prepare(&self, ctx: &GpuContext, setup: &CausticsSetup, jitter: &FrameJitter) {
        let q = &ctx.queue;
        let l = setup.period_m;
        let shifted = |grid: [f32; 4], cells: u32| {
            let cell = l / cells as f64;
            [(grid[0] as f64 + jitter.offset[0] * cell) as f32, (grid[1] as f64 + jitter.offset[1] * cell) as f32, grid[2], grid[3]]
        };
        let photon = PhotonParams { grid: shifted(setup.photon_params.grid, setup.photon_grid), ..setup.photon_params };
        q.write_buffer(&self.photon_params, 0, bytemuck::bytes_of(&photon));
        q.write_buffer(&self.splat_params, 0, bytemuck::bytes_of(&setup.splat_params));
        let beam = PhotonParams { grid: shifted(setup.beam_params.grid, setup.volume_grid), ..setup.beam_params };
        q.write_buffer(&self.beam_params, 0, bytemuck::bytes_of(&beam));
        let cam = [jitter.camera_m[0] as f32, jitter.camera_m[1] as f32, jitter.camera_m[2] as f32, 0.0];
        for (b, p) in self.volume_params.iter().zip(&setup.volume_params) {
            let v = VolumeParams { grid: shifted(p.grid, setup.volume_grid), map: [p.map[0], p.map[1], jitter.pixel_angle_rad as f32, 0.0], camera: cam, ..*p };
            q.write_buffer(b, 0, bytemuck::bytes_of(&v));
        }
        let acc = AccumulateParams { blend: [jitter.alpha as f32, if jitter.clamp { 1.0 } else { 0.0 }, 0.0, 0.0] };
        q.write_buffer(&self.accumulate_params, 0, bytemuck::bytes_of(&acc));
    }

    fn photon_bind(&self, d: &wgpu::Device, params: &wgpu::Buffer, photons: &wgpu::Buffer, ocean_disp: &wgpu::TextureView, ocean_normal: &wgpu::TextureView) -> wgpu::BindGroup {
        d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("caustics photons"),
            layout: &self.trace_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(ocean_disp) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(ocean_normal) },
                wgpu::BindGroupEntry { binding: 3, resource: photons.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: self.targets.as_entire_binding() },
            ],
        })
    }

    /// Records steps 1–6 for one frame; afterwards [`Self::map`] and
    /// [`Self::volume`] are the newly accumulated maps.
    pub fn encode(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, ocean_disp: &wgpu::TextureView, ocean_normal: &wgpu::TextureView, timer: Option<&mut GpuTimer>) {
        let d = &ctx.device;
        let mut timer = timer;
        let floor_bind = self.photon_bind(d, &self.photon_params, &self.photons, ocean_disp, ocean_normal);
        let beam_bind = self.photon_bind(d, &self.beam_params, &self.beam_photons, ocean_disp, ocean_normal);
        {
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.compute_scope("caustics_photons"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("caustics photons"), timestamp_writes });
            pass.set_pipeline(&self.trace);
            pass.set_bind_group(0, &floor_bind, &[]);
            let groups = (self.setup_grid + 1).div_ceil(8);
            pass.dispatch_workgroups(groups, groups, 1);
            if self.slices > 0 {
                pass.set_pipeline(&self.trace_beams);
                pass.set_bind_group(0, &beam_bind, &[]);
                let groups = (self.volume_grid * self.tessellation + 1).div_ceil(8);
                pass.dispatch_workgroups(groups, groups, 1);
            }
        }
        let sb = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("caustics splat"),
            layout: &self.splat_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.splat_params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: self.photons.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: self.targets.as_entire_binding() },
            ],
        });
        {
            let view = layer_view(&self.current_map, 0, 0);
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.render_scope("caustics_splat"));
            let mut pass = clear_pass(enc, "caustics splat", &view, timestamp_writes);
            pass.set_pipeline(&self.splat);
            pass.set_bind_group(0, &sb, &[]);
            pass.draw(0..6 * self.setup_grid * self.setup_grid, 0..4);
        }
        // All volume slices are one timing scope (begin on the first slice's pass, end on the last's).
        let volume_scope = if self.slices > 0 { timer.as_deref_mut().and_then(|t| t.reserve("caustics_volume")).map(|(i, _)| i) } else { None };
        let query_set = timer.as_deref().and_then(|t| t.query_set());
        let k2 = self.tessellation * self.tessellation;
        for (layer, params) in self.volume_params.iter().enumerate() {
            let layer = layer as u32;
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("caustics volume"),
                layout: &self.volume_layout,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: self.beam_photons.as_entire_binding() }],
            });
            let (first, last) = (layer == 0, layer + 1 == self.slices);
            let timestamp_writes = match (query_set, volume_scope) {
                (Some(qs), Some(i)) if first || last => Some(wgpu::RenderPassTimestampWrites { query_set: qs, beginning_of_pass_write_index: first.then_some(2 * i), end_of_pass_write_index: last.then_some(2 * i + 1) }),
                _ => None,
            };
            let view = layer_view(&self.current_volume, 0, layer);
            let mut pass = clear_pass(enc, "caustics volume", &view, timestamp_writes);
            pass.set_pipeline(&self.volume_pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..6 * self.volume_grid * self.volume_grid * k2, 0..4);
        }
        // Step 6 (temporal): current + history[latest] → history[next].
        let next = 1 - self.latest;
        {
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.compute_scope("caustics_temporal"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("caustics temporal"), timestamp_writes });
            pass.set_pipeline(&self.accumulate);
            let mut jobs = vec![(&self.current_map, &self.history[self.latest], &self.history[next], 1u32)];
            if self.slices > 0 {
                jobs.push((&self.current_volume, &self.volume_history[self.latest], &self.volume_history[next], self.slices));
            }
            for (cur, hist, out, layers) in jobs {
                let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("caustics temporal"),
                    layout: &self.accumulate_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: self.accumulate_params.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&array_view(cur, 0)) },
                        wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&array_view(hist, 0)) },
                        wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&array_view(out, 0)) },
                    ],
                });
                pass.set_bind_group(0, &bind, &[]);
                let g = cur.width().div_ceil(8);
                pass.dispatch_workgroups(g, g, layers);
            }
        }
        self.latest = next;
        // Prefilter: the mip chain the water pass picks by pixel footprint.
        let map = &self.history[self.latest];
        for level in 1..map.mip_level_count() {
            let src = layer_view(map, level - 1, 0);
            let dst = layer_view(map, level, 0);
            let bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("caustics mips"), layout: &self.mip_layout, entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&src) }] });
            let mut pass = clear_pass(enc, "caustics mips", &dst, None);
            pass.set_pipeline(&self.mip_pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn r2_offsets_fill_the_cell_evenly() {
        assert_eq!(super::r2_offset(0), [0.0, 0.0]);
        // 64 offsets: every 4×4 sub-cell gets 4 ± 2.
        let mut count = [0u32; 16];
        for k in 0..64 {
            let [u, v] = super::r2_offset(k);
            assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
            count[(u * 4.0) as usize + 4 * (v * 4.0) as usize] += 1;
        }
        assert!(count.iter().all(|&c| (2..=6).contains(&c)), "{count:?}");
    }
}
