//! Caustics (thesis §6.2.1 steps 1–6).
//!
//! Inputs: the ocean textures of [`crate::passes::ocean_fft`] and a
//! [`CausticsSetup`] (from the scene) with this frame's [`FrameJitter`].
//! Outputs: the floor map C(x, z) over one period (mips for the footprint
//! filter) and the volume slices C_vol(x, z_k), 1 under a flat surface.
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
//! 6. The floor map's box-filtered mip chain (the water pass reads it at the
//!    pixel's footprint). The edge-aware screen-space filter is
//!    [`crate::passes::caustics_denoise`], the temporal accumulation
//!    [`crate::passes::temporal`]. Accumulating the maps themselves over frames
//!    with a jittered photon grid was tried and measured worse (docs/caustics.md):
//!    triangle splatting has no sampling noise, so jitter only blurs.


use crate::context::{GpuContext, GpuError};
use std::sync::Arc;

use crate::passes::bind_cache::{Bound, KeyedCache};
use crate::passes::layout;
use crate::shader::{compose_for, create_module};
use crate::timing::GpuTimer;

crate::gpu_struct! {
    /// A photon grid over one period of the light's wave patch.
    pub struct PhotonGrid {
        /// Its corner (x, z) [m].
        pub origin_xz_m: [f32; 2],
        /// The period L [m] it covers.
        pub period_m: f32,
        /// Photons per side G.
        pub cells: u32,
    }
}

crate::gpu_struct! {
    /// The photon and beam grids' uniforms (`photons.wgsl`).
    pub struct PhotonParams {
        /// Unit vector toward the sun (in air).
        pub toward_sun: [f32; 3],
        /// The water's refractive index.
        pub ior_water: f32,
        pub grid: PhotonGrid,
        /// Texels per side of the fine (light's) cascade's textures.
        pub ocean_n: u32,
        /// The coarse cascade added to the fine one (1: the near map's whole
        /// sea; 0: the fine cascade alone, periodic), its side [m] and texels.
        pub with_coarse: u32,
        pub coarse_patch_m: f32,
        pub coarse_n: u32,
        /// The fine cascade's side [m] (its period).
        pub fine_patch_m: f32,
        /// Index of the grid's first photon in the photon buffer.
        pub first_photon: u32,
        pub _pad1: u32,
        pub _pad2: u32,
        pub terrain: crate::gpu_types::Terrain,
    }
}

crate::gpu_struct! {
    /// The floor map's splat (`splat.wgsl`).
    pub struct SplatParams {
        /// Unit vector toward the sun (in air).
        pub toward_sun: [f32; 3],
        /// Fresnel transmittance of a flat surface for the sun.
        pub flat_transmittance: f32,
        pub grid: PhotonGrid,
        /// The map's corner (x, z) [m].
        pub map_origin_xz_m: [f32; 2],
        /// One map texel [m].
        pub map_texel_m: f32,
        /// Largest compression ratio splatted (a clamp).
        pub max_compression: f32,
        /// The map's side [m] (the period when periodic).
        pub map_size_m: f32,
        /// Periodic (1: the tiled map of the fine cascade) or not (0: the near map).
        pub periodic: u32,
        pub _pad0: u32,
        pub _pad1: u32,
    }
}

crate::gpu_struct! {
    /// WGSL `VolumeParams` of beams.wgsl (one per slice).
    pub struct VolumeParams {
        /// Unit vector toward the sun (in air).
        pub toward_sun: [f32; 3],
        /// Fresnel transmittance of a flat surface for the sun.
        pub flat_transmittance: f32,
        /// The coarse beam grid.
        pub grid: PhotonGrid,
        /// Most sub-beams per side K of one coarse beam.
        pub max_tessellation: u32,
        /// Largest compression ratio splatted (a clamp).
        pub max_compression: f32,
        /// This slice's depth [m].
        pub depth_m: f32,
        /// One slice texel [m].
        pub texel_m: f32,
        /// The slice map's corner (x, z) [m].
        pub map_origin_xz_m: [f32; 2],
        /// One pixel's angle [rad] (the beams' size on screen).
        pub pixel_angle_rad: f32,
        /// Room for sub-beams per slice [triangles].
        pub extra_capacity: u32,
        /// The camera's position [m].
        pub camera_m: [f32; 3],
        /// Most subdivisions per side in use (≤ max_tessellation).
        pub max_subdivisions: u32,
        /// This slice's first beam record (written by CausticsPass::prepare).
        pub first_record: u32,
        /// Index of the beam grid's first photon in the photon buffer.
        pub first_photon: u32,
        /// The slice map tiles the period (1: the finest cascade's periodic
        /// slices, 4 wrapped copies) or not (0: the camera-centred window).
        pub periodic: u32,
        pub _pad0: u32,
    }
}

crate::gpu_struct! {
    /// WGSL `SliceParams` of volume.wgsl.
    pub struct SliceParams {
        /// The slice map's corner (x, z) [m].
        pub map_origin_xz_m: [f32; 2],
        /// Its period L [m] (the window's side when not periodic).
        pub period_m: f32,
        /// This slice's first beam record.
        pub first_record: u32,
    }
}

/// Bytes of one beam record (WGSL `BeamTri`) and the most all slices' records
/// may take (the scene's validation refuses settings that cannot fit).
const BEAM_TRI_BYTES: u64 = undersea_scene::scene::BEAM_RECORD_BYTES;
pub use undersea_scene::scene::BEAM_BUDGET_BYTES;

/// Most subdivisions per side of each slice's beams, given each slice's base
/// records and whether it is periodic: `tessellation` for the window's slices
/// (and for the periodic ones when there is no window), half of it for the
/// periodic slices beside a window (they are seen only beyond it, where beams
/// are small on screen), all lowered by powers of two until every slice's
/// room for its beams at that subdivision fits in [`BEAM_BUDGET_BYTES`].
pub fn beam_subdivisions(slices: &[(u32, bool)], tessellation: u32) -> Vec<u32> {
    let window = slices.iter().any(|s| !s.1);
    let mut k = tessellation.max(1);
    loop {
        let ks: Vec<u32> = slices.iter().map(|&(_, periodic)| if periodic && window { (k / 2).max(1) } else { k }).collect();
        let records: u64 = slices.iter().zip(&ks).map(|(&(base, _), &k)| base as u64 * (1 + (k * k) as u64)).sum();
        if k == 1 || records * BEAM_TRI_BYTES <= BEAM_BUDGET_BYTES {
            return ks;
        }
        k /= 2;
    }
}

/// Format of the maps: blendable in core WebGPU.
pub const MAP_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// Where the photons start and where the maps lie (everything but the camera).
#[derive(Debug, Clone, PartialEq)]
pub struct CausticsSetup {
    pub photon_params: PhotonParams,
    /// The floor map.
    pub splat_params: SplatParams,
    /// The camera-centred near map (every cascade), when `caustics.near_map_m` > 0.
    pub near: Option<(PhotonParams, SplatParams)>,
    /// The fine beam grid's photons (grid.cells = coarse grid × tessellation).
    pub beam_params: PhotonParams,
    /// The camera-centred window's fine beam grid (every cascade), when
    /// `caustics.volume_window_m` > 0; its photons follow the periodic grid's.
    pub window_beam_params: Option<PhotonParams>,
    /// One per volume slice k = 1 … slices (depth k · spacing), then as many
    /// for the window when it is on (texture layers in the same order).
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

impl CausticsSetup {
    /// What sizes the pass's buffers and textures (a pass built for one shape serves every setup of that shape).
    pub fn shape(&self) -> [u32; 8] {
        [self.photon_grid, self.slices, self.volume_grid, self.tessellation, self.volume_resolution, self.map_resolution, self.near.as_ref().map_or(0, |n| n.0.grid.cells), self.window_beam_params.map_or(0, |w| w.grid.cells)]
    }
}

/// The sea's textures the photons are traced through: (displacement, normal,
/// slopes) of the fine cascade (the light's periodic patch) and of the coarse one
/// (the same textures when the sea has one cascade).
pub struct SeaViews<'a> {
    pub fine: [&'a wgpu::TextureView; 3],
    pub coarse: [&'a wgpu::TextureView; 3],
    /// The floor's heightmap (`lib/terrain.wgsl`, binding 30; 1×1 when it has none): where the photons land.
    pub heightmap: &'a wgpu::TextureView,
}

/// The camera, for the on-screen size of the beams.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamView {
    pub camera_m: [f64; 3],
    /// Angle of one pixel [rad].
    pub pixel_angle_rad: f64,
}

pub struct CausticsPass {
    /// The setup shape it was built for ([`CausticsSetup::shape`]).
    pub shape: [u32; 8],
    binds: KeyedCache<Arc<CausticsBinds>>,
    setup_grid: u32,
    /// Slice maps in all (the periodic ones, then the window's).
    slices: u32,
    /// Per slice map: its beam records in the base region and its wrapped copies (4 periodic, 1 window).
    slice_draws: Vec<(u32, u32)>,
    /// Fine beam photons per side of the periodic grid and of the window's (0: none).
    beam_sides: [u32; 2],
    trace: wgpu::ComputePipeline,
    trace_beams: wgpu::ComputePipeline,
    trace_layout: wgpu::BindGroupLayout,
    photons: wgpu::Buffer,
    targets: wgpu::Buffer,
    beam_photons: wgpu::Buffer,
    photon_params: wgpu::Buffer,
    beam_params: wgpu::Buffer,
    window_beam_params: wgpu::Buffer,
    /// The near map's photons (cells per side, photons, targets, photon and splat uniforms), when on.
    near: Option<NearBuffers>,
    splat: wgpu::RenderPipeline,
    splat_layout: wgpu::BindGroupLayout,
    splat_params: wgpu::Buffer,
    volume_pipeline: wgpu::RenderPipeline,
    volume_layout: wgpu::BindGroupLayout,
    /// Per slice: the beams' setup (storage, one per slice) and the splat's uniform.
    volume_params: wgpu::Buffer,
    slice_params: Vec<wgpu::Buffer>,
    build_beams: wgpu::ComputePipeline,
    finish_beams: wgpu::ComputePipeline,
    beams_layout: wgpu::BindGroupLayout,
    /// Per slice: base region (one record per coarse triangle) then the extra region.
    beam_tris: wgpu::Buffer,
    extra_used: wgpu::Buffer,
    draws: wgpu::Buffer,
    /// Base records of the larger grid (the beams' dispatch width).
    base_tris: u32,
    /// Per slice: its first record, its extra region's room [records] and its
    /// most subdivisions per side (≤ the setting, within [`BEAM_BUDGET_BYTES`]).
    slice_records: Vec<(u32, u32, u32)>,
    mip_pipeline: wgpu::RenderPipeline,
    mip_layout: wgpu::BindGroupLayout,
    /// The floor map (mip chain) and the volume slices (one layer each; a 1-layer dummy when off).
    pub map: wgpu::Texture,
    pub volume: wgpu::Texture,
    /// The camera-centred near map (mip chain; 1×1 when off).
    pub near_map: wgpu::Texture,
}

struct NearBuffers {
    cells: u32,
    photons: wgpu::Buffer,
    targets: wgpu::Buffer,
    photon_params: wgpu::Buffer,
    splat_params: wgpu::Buffer,
}

fn texture(ctx: &GpuContext, label: &str, size: u32, layers: u32, mips: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages) -> wgpu::Texture {
    ctx.create_texture(&wgpu::TextureDescriptor {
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
fn raster_pipeline(ctx: &GpuContext, label: &str, module: &wgpu::ShaderModule, layout: &wgpu::BindGroupLayout, format: wgpu::TextureFormat, additive: bool) -> wgpu::RenderPipeline {
    let pl = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some(label), bind_group_layouts: &[Some(layout)], immediate_size: 0 });
    let add = wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::One, operation: wgpu::BlendOperation::Add };
    ctx.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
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

fn layer_view(ctx: &GpuContext, t: &wgpu::Texture, level: u32, layer: u32) -> wgpu::TextureView {
    ctx.create_view(&t, &wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2), base_mip_level: level, mip_level_count: Some(1), base_array_layer: layer, array_layer_count: Some(1), ..Default::default() })
}

impl CausticsPass {
    pub fn new(ctx: &GpuContext, setup: &CausticsSetup) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let (grid, tess) = (setup.photon_grid, setup.tessellation);
        let slices = setup.volume_params.len() as u32;
        let trace_src = compose_for(include_str!("photons.wgsl"), "photons.wgsl")?;
        let splat_src = compose_for(include_str!("splat.wgsl"), "splat.wgsl")?;
        let volume_src = compose_for(include_str!("volume.wgsl"), "volume.wgsl")?;
        let beams_src = compose_for(include_str!("beams.wgsl"), "beams.wgsl")?;
        let mip_src = compose_for(include_str!("mips.wgsl"), "mips.wgsl")?;
        ctx.checked("caustics pipelines", || {
            let (c, v, d2) = (wgpu::ShaderStages::COMPUTE, wgpu::ShaderStages::VERTEX, wgpu::TextureViewDimension::D2);
            let tm = create_module(d, "photons.wgsl", trace_src);
            let trace_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics photons"), entries: &[layout::uniform(0, c), layout::texture(1, c, d2), layout::texture(2, c, d2), layout::storage(3, c, false), layout::storage(4, c, false), layout::texture(5, c, d2), layout::texture(6, c, d2), layout::texture(7, c, d2), layout::texture(8, c, d2), layout::texture(30, c, d2)] });
            let tpl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("caustics photons"), bind_group_layouts: &[Some(&trace_layout)], immediate_size: 0 });
            let compute = |label: &str, module: &wgpu::ShaderModule, entry: &str, pl: &wgpu::PipelineLayout| ctx.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some(label), layout: Some(pl), module, entry_point: Some(entry), compilation_options: Default::default(), cache: None });
            let trace = compute("caustics photons", &tm, "trace_photons", &tpl);
            let trace_beams = compute("caustics beam photons", &tm, "beam_photons", &tpl);
            let splat_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics splat"), entries: &[layout::uniform(0, v), layout::storage(1, v, true), layout::storage(2, v, true)] });
            let splat = raster_pipeline(ctx, "caustics splat", &create_module(d, "splat.wgsl", splat_src), &splat_layout, MAP_FORMAT, true);
            let volume_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics volume"), entries: &[layout::uniform(0, v), layout::storage(1, v, true)] });
            let beams_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics beams"), entries: &[layout::storage(0, c, true), layout::storage(1, c, true), layout::storage(2, c, false), layout::storage(3, c, false), layout::storage(4, c, false)] });
            let bpl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("caustics beams"), bind_group_layouts: &[Some(&beams_layout)], immediate_size: 0 });
            let bm = create_module(d, "beams.wgsl", beams_src);
            let build_beams = compute("caustics beams", &bm, "build_beams", &bpl);
            let finish_beams = compute("caustics beam draws", &bm, "finish_beams", &bpl);
            let volume_pipeline = raster_pipeline(ctx, "caustics volume", &create_module(d, "volume.wgsl", volume_src), &volume_layout, MAP_FORMAT, true);
            let mip_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("caustics mips"), entries: &[layout::texture(0, wgpu::ShaderStages::FRAGMENT, d2)] });
            let mip_pipeline = raster_pipeline(ctx, "caustics mips", &create_module(d, "mips.wgsl", mip_src), &mip_layout, MAP_FORMAT, false);
            let storage = |label: &str, size: u64| ctx.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
            let ub = |label: &str, size: usize| ctx.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size: size as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let window_side = setup.window_beam_params.map_or(0, |w| w.grid.cells);
            let beam_sides = if slices > 0 { [setup.volume_grid * tess, window_side] } else { [0, 0] };
            let beam_photon_count: u64 = beam_sides.iter().filter(|&&n| n > 0).map(|&n| ((n + 1) as u64).pow(2)).sum::<u64>().max(1);
            let slice_draws: Vec<(u32, u32)> = setup.volume_params.iter().map(|v| (2 * v.grid.cells * v.grid.cells, if v.periodic != 0 { 4 } else { 1 })).collect();
            let (vr, layers) = if slices > 0 { (setup.volume_resolution, slices) } else { (1, 1) };
            let res = setup.map_resolution;
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
            let mips = res.ilog2() + 1;
            let base_tris = slice_draws.iter().map(|d| d.0).max().unwrap_or(2);
            let ks = beam_subdivisions(&setup.volume_params.iter().map(|v| (2 * v.grid.cells * v.grid.cells, v.periodic != 0)).collect::<Vec<_>>(), tess);
            // Room for every beam at its slice's most subdivision: allocation
            // never fails, so the result does not depend on the order of the atomics.
            let mut slice_records = Vec::new();
            let mut total = 0u32;
            for (&(base, _), &k) in slice_draws.iter().zip(&ks) {
                let cap = (base * k * k).max(4);
                slice_records.push((total, cap, k));
                total += base + cap;
            }
            let near = setup.near.as_ref().map(|(p, _)| {
                let cells = p.grid.cells;
                NearBuffers {
                    cells,
                    photons: storage("near photons", ((cells + 1) as u64).pow(2) * 32),
                    targets: storage("near photon targets", ((cells + 1) as u64).pow(2) * 16),
                    photon_params: ub("near photon params", std::mem::size_of::<PhotonParams>()),
                    splat_params: ub("near splat params", std::mem::size_of::<SplatParams>()),
                }
            });
            let (near_res, near_mips) = if near.is_some() { (res, mips) } else { (1, 1) };
            let nslices = slices.max(1) as u64;
            let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| ctx.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
            Self {
                shape: setup.shape(),
                binds: KeyedCache::default(),
                setup_grid: grid,
                slices,
                slice_draws,
                beam_sides,
                trace,
                trace_beams,
                trace_layout,
                photons: storage("photons", ((grid + 1) as u64).pow(2) * 32),
                targets: storage("photon targets", ((grid + 1) as u64).pow(2) * 16),
                beam_photons: storage("beam photons", beam_photon_count * 32),
                photon_params: ub("photon params", std::mem::size_of::<PhotonParams>()),
                beam_params: ub("beam photon params", std::mem::size_of::<PhotonParams>()),
                window_beam_params: ub("window beam photon params", std::mem::size_of::<PhotonParams>()),
                near,
                splat,
                splat_layout,
                splat_params: ub("splat params", std::mem::size_of::<SplatParams>()),
                volume_pipeline,
                volume_layout,
                volume_params: buffer("volume params", nslices * std::mem::size_of::<VolumeParams>() as u64, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST),
                slice_params: (0..slices).map(|_| ub("slice params", std::mem::size_of::<SliceParams>())).collect(),
                build_beams,
                finish_beams,
                beams_layout,
                beam_tris: storage("beam triangles", total.max(1) as u64 * BEAM_TRI_BYTES),
                extra_used: buffer("beam allocation", nslices * 4, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST),
                draws: buffer("beam draws", nslices * 16, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT),
                base_tris,
                slice_records,
                mip_pipeline,
                mip_layout,
                map: texture(ctx, "caustics map", res, 1, mips, MAP_FORMAT, usage),
                volume: texture(ctx, "volume caustics", vr, layers, 1, MAP_FORMAT, usage),
                near_map: texture(ctx, "near caustics map", near_res, 1, near_mips, MAP_FORMAT, usage),
            }
        })
    }

    /// Uploads `setup` for the camera `view`.
    pub fn prepare(&self, ctx: &GpuContext, setup: &CausticsSetup, view: &BeamView) {
        let q = &ctx.queue;
        let l = setup.period_m;
        q.write_buffer(&self.photon_params, 0, bytemuck::bytes_of(&setup.photon_params));
        q.write_buffer(&self.splat_params, 0, bytemuck::bytes_of(&setup.splat_params));
        q.write_buffer(&self.beam_params, 0, bytemuck::bytes_of(&setup.beam_params));
        if let Some(w) = &setup.window_beam_params {
            q.write_buffer(&self.window_beam_params, 0, bytemuck::bytes_of(w));
        }
        if let (Some(b), Some((p, sp))) = (&self.near, &setup.near) {
            q.write_buffer(&b.photon_params, 0, bytemuck::bytes_of(p));
            q.write_buffer(&b.splat_params, 0, bytemuck::bytes_of(sp));
        }
        let cam = [view.camera_m[0] as f32, view.camera_m[1] as f32, view.camera_m[2] as f32];
        let volume: Vec<VolumeParams> = setup
            .volume_params
            .iter()
            .zip(&self.slice_records)
            .map(|(p, &(first_record, extra_capacity, max_subdivisions))| VolumeParams { pixel_angle_rad: view.pixel_angle_rad as f32, extra_capacity, camera_m: cam, max_subdivisions, first_record, ..*p })
            .collect();
        if !volume.is_empty() {
            q.write_buffer(&self.volume_params, 0, bytemuck::cast_slice(&volume));
        }
        for (k, (b, p)) in self.slice_params.iter().zip(&setup.volume_params).enumerate() {
            let side = if p.periodic != 0 { l as f32 } else { p.texel_m * setup.volume_resolution as f32 };
            q.write_buffer(b, 0, bytemuck::bytes_of(&SliceParams { map_origin_xz_m: p.map_origin_xz_m, period_m: side, first_record: self.slice_records[k].0 }));
        }
    }

    fn photon_bind(&self, ctx: &GpuContext, params: &wgpu::Buffer, photons: &wgpu::Buffer, targets: &wgpu::Buffer, sea: &SeaViews) -> wgpu::BindGroup {
        fn tex<'v>(binding: u32, v: &'v wgpu::TextureView) -> wgpu::BindGroupEntry<'v> {
            wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(v) }
        }
        ctx.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("caustics photons"),
            layout: &self.trace_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                tex(1, sea.fine[0]),
                tex(2, sea.fine[1]),
                wgpu::BindGroupEntry { binding: 3, resource: photons.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: targets.as_entire_binding() },
                tex(5, sea.coarse[0]),
                tex(6, sea.coarse[1]),
                tex(7, sea.fine[2]),
                tex(8, sea.coarse[2]),
                tex(30, sea.heightmap),
            ],
        })
    }

    fn splat_bind(&self, ctx: &GpuContext, params: &wgpu::Buffer, photons: &wgpu::Buffer, targets: &wgpu::Buffer) -> wgpu::BindGroup {
        ctx.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("caustics splat"),
            layout: &self.splat_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: photons.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: targets.as_entire_binding() },
            ],
        })
    }

    /// The mip chain's bind groups and target views of `map`.
    fn mip_binds(&self, ctx: &GpuContext, map: &wgpu::Texture) -> Vec<(wgpu::BindGroup, wgpu::TextureView)> {
        (1..map.mip_level_count())
            .map(|level| {
                let src = layer_view(ctx, map, level - 1, 0);
                let bind = ctx.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("caustics mips"), layout: &self.mip_layout, entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&src) }] });
                (bind, layer_view(ctx, map, level, 0))
            })
            .collect()
    }

    /// Every bind group and view of [`Self::encode`] (made once per set of ocean textures).
    fn binds(&self, ctx: &GpuContext, sea: &SeaViews) -> Arc<CausticsBinds> {
        let key = sea.fine.iter().chain(&sea.coarse).chain([&sea.heightmap]).map(|v| Bound::View((*v).clone())).collect();
        self.binds.get_or(key, || {
            let beams = ctx.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("caustics beams"),
                layout: &self.beams_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.volume_params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: self.beam_photons.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: self.beam_tris.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 3, resource: self.extra_used.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 4, resource: self.draws.as_entire_binding() },
                ],
            });
            let splat = self.splat_bind(ctx, &self.splat_params, &self.photons, &self.targets);
            let slices = self
                .slice_params
                .iter()
                .enumerate()
                .map(|(layer, params)| {
                    let bind = ctx.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("caustics volume"),
                        layout: &self.volume_layout,
                        entries: &[wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: self.beam_tris.as_entire_binding() }],
                    });
                    (bind, layer_view(ctx, &self.volume, 0, layer as u32))
                })
                .collect();
            let mut mips = self.mip_binds(ctx, &self.map);
            let near = self.near.as_ref().map(|b| {
                mips.extend(self.mip_binds(ctx, &self.near_map));
                NearBinds { trace: self.photon_bind(ctx, &b.photon_params, &b.photons, &b.targets, sea), splat: self.splat_bind(ctx, &b.splat_params, &b.photons, &b.targets), map_view: layer_view(ctx, &self.near_map, 0, 0) }
            });
            Arc::new(CausticsBinds {
                floor: self.photon_bind(ctx, &self.photon_params, &self.photons, &self.targets, sea),
                beam: self.photon_bind(ctx, &self.beam_params, &self.beam_photons, &self.targets, sea),
                window_beam: self.photon_bind(ctx, &self.window_beam_params, &self.beam_photons, &self.targets, sea),
                near,
                beams,
                splat,
                map_view: layer_view(ctx, &self.map, 0, 0),
                slices,
                mips,
            })
        })
    }

    /// Records steps 1–6 for one frame into [`Self::map`] and [`Self::volume`].
    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, sea: &SeaViews, timer: Option<&mut GpuTimer>) {
        let mut timer = timer;
        let binds = self.binds(ctx, sea);
        {
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.compute_scope("caustics_photons"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("caustics photons"), timestamp_writes });
            pass.set_pipeline(&self.trace);
            pass.set_bind_group(0, &binds.floor, &[]);
            let groups = (self.setup_grid + 1).div_ceil(8);
            pass.dispatch_workgroups(groups, groups, 1);
            if let (Some(b), Some(n)) = (&self.near, &binds.near) {
                pass.set_bind_group(0, &n.trace, &[]);
                let groups = (b.cells + 1).div_ceil(8);
                pass.dispatch_workgroups(groups, groups, 1);
            }
            if self.slices > 0 {
                pass.set_pipeline(&self.trace_beams);
                for (side, bind) in self.beam_sides.iter().zip([&binds.beam, &binds.window_beam]) {
                    if *side > 0 {
                        pass.set_bind_group(0, bind, &[]);
                        let groups = (side + 1).div_ceil(8);
                        pass.dispatch_workgroups(groups, groups, 1);
                    }
                }
            }
        }
        if self.slices > 0 {
            enc.clear_buffer(&self.extra_used, 0, None);
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.compute_scope("caustics_beams"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("caustics beams"), timestamp_writes });
            pass.set_bind_group(0, &binds.beams, &[]);
            pass.set_pipeline(&self.build_beams);
            pass.dispatch_workgroups(self.base_tris.div_ceil(64), self.slices, 1);
            pass.set_pipeline(&self.finish_beams);
            pass.dispatch_workgroups(self.slices.div_ceil(64), 1, 1);
        }
        {
            let timestamp_writes = timer.as_deref_mut().and_then(|t| t.render_scope("caustics_splat"));
            let mut pass = clear_pass(enc, "caustics splat", &binds.map_view, timestamp_writes);
            pass.set_pipeline(&self.splat);
            pass.set_bind_group(0, &binds.splat, &[]);
            pass.draw(0..6 * self.setup_grid * self.setup_grid, 0..4);
        }
        if let (Some(b), Some(n)) = (&self.near, &binds.near) {
            let mut pass = clear_pass(enc, "caustics near splat", &n.map_view, None);
            pass.set_pipeline(&self.splat);
            pass.set_bind_group(0, &n.splat, &[]);
            pass.draw(0..6 * b.cells * b.cells, 0..1);
        }
        // All volume slices are one timing scope (begin on the first slice's pass, end on the last's).
        let volume_scope = if self.slices > 0 { timer.as_deref_mut().and_then(|t| t.reserve("caustics_volume")).map(|(i, _)| i) } else { None };
        let query_set = timer.as_deref().and_then(|t| t.query_set());
        for (layer, (bind, view)) in binds.slices.iter().enumerate() {
            let layer = layer as u32;
            let (first, last) = (layer == 0, layer + 1 == self.slices);
            let timestamp_writes = match (query_set, volume_scope) {
                (Some(qs), Some(i)) if first || last => Some(wgpu::RenderPassTimestampWrites { query_set: qs, beginning_of_pass_write_index: first.then_some(2 * i), end_of_pass_write_index: last.then_some(2 * i + 1) }),
                _ => None,
            };
            let mut pass = clear_pass(enc, "caustics volume", view, timestamp_writes);
            pass.set_pipeline(&self.volume_pipeline);
            pass.set_bind_group(0, bind, &[]);
            let (records, copies) = self.slice_draws[layer as usize];
            pass.draw(0..3 * records, 0..copies);
            pass.draw_indirect(&self.draws, layer as u64 * 16);
        }
        // Prefilter: the mip chain the water pass picks by pixel footprint.
        for (bind, dst) in &binds.mips {
            let mut pass = clear_pass(enc, "caustics mips", dst, None);
            pass.set_pipeline(&self.mip_pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// The caustics pass's bind groups and views (made once per set of ocean textures).
struct CausticsBinds {
    floor: wgpu::BindGroup,
    beam: wgpu::BindGroup,
    window_beam: wgpu::BindGroup,
    near: Option<NearBinds>,
    beams: wgpu::BindGroup,
    splat: wgpu::BindGroup,
    map_view: wgpu::TextureView,
    /// Per volume slice: its bind group and target view.
    slices: Vec<(wgpu::BindGroup, wgpu::TextureView)>,
    /// Per mip level above 0 (the floor map's, then the near map's): the bind group of the level below and the target view.
    mips: Vec<(wgpu::BindGroup, wgpu::TextureView)>,
}

/// The near map's photon trace, splat and target.
struct NearBinds {
    trace: wgpu::BindGroup,
    splat: wgpu::BindGroup,
    map_view: wgpu::TextureView,
}

#[cfg(test)]
mod tests {
    #[test]
    fn beam_subdivisions_fit_the_budget() {
        use super::{beam_subdivisions, BEAM_BUDGET_BYTES, BEAM_TRI_BYTES};
        let bytes = |s: &[(u32, bool)], ks: &[u32]| s.iter().zip(ks).map(|(&(b, _), &k)| b as u64 * (1 + (k * k) as u64)).sum::<u64>() * BEAM_TRI_BYTES;
        // 16 periodic slices of a 64² coarse grid (8192 beams) at K = 4 fit.
        let periodic = vec![(8192u32, true); 16];
        assert_eq!(beam_subdivisions(&periodic, 4), vec![4; 16]);
        // The default: 16 periodic slices beside 16 window slices of 72² cells:
        // the window keeps K = 4, the periodic slices get 2, within the budget.
        let mut both = periodic.clone();
        both.extend(vec![(2 * 72 * 72, false); 16]);
        let ks = beam_subdivisions(&both, 4);
        assert!(ks[..16].iter().all(|&k| k == 2) && ks[16..].iter().all(|&k| k == 4), "{ks:?}");
        assert!(bytes(&both, &ks) <= BEAM_BUDGET_BYTES);
        // 64 slices at K = 8 would need 1 GiB: lowered to a power of two that fits.
        let many = vec![(8192u32, true); 64];
        let ks = beam_subdivisions(&many, 8);
        assert!(ks[0].is_power_of_two() && ks[0] < 8 && bytes(&many, &ks) <= BEAM_BUDGET_BYTES);
        assert_eq!(beam_subdivisions(&many, 1), vec![1; 64]);
    }
}
