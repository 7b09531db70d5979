//! The sea surface as a displaced mesh (raster): inputs the ocean textures
//! of [`crate::passes::ocean_fft`] and the camera; outputs a G-buffer of the
//! nearest surface point per pixel (world position, w = 1 where hit) and its
//! normal, read by the water pass for primary rays. The grid points of the
//! patch are displaced by (u·D_x, h, u·D_z) and the patch is tiled around the
//! camera: a 3×3 block at full resolution, an outer ring at 1/4 resolution
//! (where a crack between the two leaves no fragment, the water pass falls back
//! to its height-field intersection). GPU timing scope "surface_mesh".


use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::timing::GpuTimer;

crate::gpu_struct! {
    /// WGSL `MeshParams`.
    pub struct MeshParams {
        pub clip_from_world: crate::gpu_types::Mat4,
        /// The ocean patch's side [m].
        pub patch_m: f32,
        /// FFT grid points per side N.
        pub grid_n: u32,
        /// Tiles per side of the whole mesh (the instance index runs over their squares).
        pub tiles_per_side: u32,
        /// Vertex stride of this draw's level of detail (1: every grid point).
        pub vertex_stride: u32,
        /// The first tile's index along x and z (patch periods from the origin).
        pub first_tile_x: i32,
        pub first_tile_z: i32,
        /// The sea's fine cascade: its side [m] (0: none) and grid points per side.
        pub fine_cascade_m: f32,
        pub fine_cascade_n: u32,
    }
}

/// Tiles per side of the whole mesh and of its full-resolution centre.
pub const TILES_PER_SIDE: u32 = 9;
pub const FINE_TILES_PER_SIDE: u32 = 3;
/// Vertex stride of the outer ring.
pub const COARSE_STRIDE: u32 = 4;

pub struct SurfaceMeshPass {
    /// Views of position, normal, depth (the render targets).
    views: [wgpu::TextureView; 3],
    binds: [BindCache; 2],
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    fine: (wgpu::Buffer, u32),
    coarse: (wgpu::Buffer, u32),
    params: Vec<wgpu::Buffer>,
    pub position: wgpu::Texture,
    pub normal: wgpu::Texture,
    n: u32,
    slope_mips: SlopeMips,
}

/// Format of the fine cascade's slope mip chain (filterable, storage-writable in core WebGPU).
const SLOPE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The fine cascade's height gradient as a mip chain (`slope_mips.wgsl`), rebuilt each frame.
struct SlopeMips {
    first: wgpu::ComputePipeline,
    down_pipeline: wgpu::ComputePipeline,
    /// Level 0's bind group (keyed by the fine cascade's slopes view).
    first_bind: BindCache,
    level0: wgpu::TextureView,
    /// Levels 1…: bind group and size.
    down: Vec<(wgpu::BindGroup, u32)>,
    /// Every level, for the fragments' trilinear look-up.
    all: wgpu::TextureView,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    n: u32,
}

fn grid_indices(n: u32, stride: u32) -> Vec<u32> {
    let per_side = n / stride + 1;
    let mut v = Vec::with_capacity(((per_side - 1) * (per_side - 1) * 6) as usize);
    for z in 0..per_side - 1 {
        for x in 0..per_side - 1 {
            let i = z * per_side + x;
            v.extend_from_slice(&[i, i + per_side, i + 1, i + 1, i + per_side, i + per_side + 1]);
        }
    }
    v
}

/// Column-major clip_from_world of a perspective camera (wgpu depth range 0..1).
pub fn clip_from_world(pos: [f64; 3], basis: [[f64; 3]; 3], vfov_rad: f64, aspect: f64, near: f64, far: f64) -> [[f32; 4]; 4] {
    let [fwd, right, up] = basis;
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // view: rows right, up, −fwd; translation −R·pos.
    let view = [
        [right[0], right[1], right[2], -dot(right, pos)],
        [up[0], up[1], up[2], -dot(up, pos)],
        [-fwd[0], -fwd[1], -fwd[2], dot(fwd, pos)],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let f = 1.0 / (vfov_rad / 2.0).tan();
    let proj = [[f / aspect, 0.0, 0.0, 0.0], [0.0, f, 0.0, 0.0], [0.0, 0.0, far / (near - far), near * far / (near - far)], [0.0, 0.0, -1.0, 0.0]];
    let mut m = [[0.0f32; 4]; 4];
    for c in 0..4 {
        for r in 0..4 {
            m[c][r] = (0..4).map(|k| proj[r][k] * view[k][c]).sum::<f64>() as f32;
        }
    }
    m
}

impl SurfaceMeshPass {
    pub fn new(ctx: &GpuContext, n: u32, width: u32, height: u32) -> Result<Self, GpuError> {
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("surface_mesh.wgsl"), "surface_mesh.wgsl")?;
        let slope_src = crate::shader::compose_for(include_str!("slope_mips.wgsl"), "slope_mips.wgsl")?;
        ctx.checked("surface_mesh pipeline", || {
            let module = crate::shader::create_module(d, "surface_mesh.wgsl", src);
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("surface_mesh"),
                entries: &[
                    layout::uniform(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                    layout::texture(1, wgpu::ShaderStages::VERTEX, wgpu::TextureViewDimension::D2),
                    layout::texture(2, wgpu::ShaderStages::VERTEX, wgpu::TextureViewDimension::D2),
                    layout::texture(3, wgpu::ShaderStages::VERTEX, wgpu::TextureViewDimension::D2),
                    wgpu::BindGroupLayoutEntry { binding: 4, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None },
                    wgpu::BindGroupLayoutEntry { binding: 5, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
                ],
            });
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("surface_mesh"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
            let target = Some(wgpu::ColorTargetState { format: wgpu::TextureFormat::Rgba32Float, blend: None, write_mask: wgpu::ColorWrites::ALL });
            let pipeline = ctx.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("surface_mesh"),
                layout: Some(&pl),
                vertex: wgpu::VertexState { module: &module, entry_point: Some("vs"), compilation_options: Default::default(), buffers: &[] },
                primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: wgpu::TextureFormat::Depth32Float,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs"), compilation_options: Default::default(), targets: &[target.clone(), target] }),
                multiview_mask: None,
                cache: None,
            });
            let index_buffer = |stride| {
                let idx = grid_indices(n, stride);
                let b = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("surface grid"), size: (idx.len() * 4) as u64, usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
                ctx.queue.write_buffer(&b, 0, bytemuck::cast_slice(&idx));
                (b, idx.len() as u32)
            };
            let tex = |label: &str, format| layout::image_2d(ctx, label, width, height, format, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC);
            let params = (0..2)
                .map(|_| ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("mesh params"), size: std::mem::size_of::<MeshParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false }))
                .collect();
            let (position, normal, depth) = (tex("surface position", wgpu::TextureFormat::Rgba32Float), tex("surface normal", wgpu::TextureFormat::Rgba32Float), tex("surface depth", wgpu::TextureFormat::Depth32Float));
            let slope_module = crate::shader::create_module(d, "slope_mips.wgsl", slope_src);
            let mip_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("fine slope mips"),
                entries: &[layout::texture(0, wgpu::ShaderStages::COMPUTE, wgpu::TextureViewDimension::D2), layout::storage_texture(1, SLOPE_FORMAT, wgpu::TextureViewDimension::D2)],
            });
            let levels = n.ilog2() + 1;
            let slopes = ctx.create_texture(&wgpu::TextureDescriptor {
                label: Some("fine slope mips"),
                size: wgpu::Extent3d { width: n, height: n, depth_or_array_layers: 1 },
                mip_level_count: levels,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: SLOPE_FORMAT,
                usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let level = |l: u32| ctx.create_view(&slopes, &wgpu::TextureViewDescriptor { base_mip_level: l, mip_level_count: Some(1), ..Default::default() });
            let down = (1..levels).map(|l| (layout::bind_in_order(ctx, "fine slope mips", &mip_layout, &[wgpu::BindingResource::TextureView(&level(l - 1)), wgpu::BindingResource::TextureView(&level(l))]), n >> l)).collect();
            let sampler = d.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("fine slopes"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            });
            let slope_mips = SlopeMips {
                first: layout::compute_pipeline(ctx, "fine slope mips", &slope_module, "first", &mip_layout),
                down_pipeline: layout::compute_pipeline(ctx, "fine slope mips", &slope_module, "down", &mip_layout),
                first_bind: BindCache::default(),
                level0: level(0),
                down,
                all: ctx.create_view(&slopes, &Default::default()),
                layout: mip_layout,
                sampler,
                n,
            };
            let view = |t: &wgpu::Texture| ctx.create_view(t, &Default::default());
            Self {
                pipeline,
                layout,
                fine: index_buffer(1),
                coarse: index_buffer(COARSE_STRIDE),
                params,
                views: [view(&position), view(&normal), view(&depth)],
                binds: Default::default(),
                position,
                normal,
                n,
                slope_mips,
            }
        })
    }

    /// Writes the camera and tile placement: tiles centred on the camera's
    /// patch; `fine_cascade` the fine cascade's side [m] and grid (side 0: none).
    pub fn prepare(&self, ctx: &GpuContext, clip_from_world: [[f32; 4]; 4], camera_xz: [f64; 2], patch_m: f64, fine_cascade: (f64, u32)) {
        let k = TILES_PER_SIDE as f64;
        let cx = (camera_xz[0] / patch_m).floor() - (k - 1.0) / 2.0;
        let cz = (camera_xz[1] / patch_m).floor() - (k - 1.0) / 2.0;
        let base = MeshParams { clip_from_world: crate::gpu_types::Mat4(clip_from_world), patch_m: patch_m as f32, grid_n: self.n, tiles_per_side: TILES_PER_SIDE, vertex_stride: 1, first_tile_x: cx as i32, first_tile_z: cz as i32, fine_cascade_m: fine_cascade.0 as f32, fine_cascade_n: fine_cascade.1 };
        ctx.queue.write_buffer(&self.params[0], 0, bytemuck::bytes_of(&base));
        ctx.queue.write_buffer(&self.params[1], 0, bytemuck::bytes_of(&MeshParams { vertex_stride: COARSE_STRIDE, ..base }));
    }

    /// Draws the mesh of the coarse cascade `(displacement, normal)` with the
    /// fine cascade's `(displacement, slopes)` on it (None: the sea has one cascade).
    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, coarse: (&wgpu::TextureView, &wgpu::TextureView), fine: Option<(&wgpu::TextureView, &wgpu::TextureView)>, timer: Option<&mut GpuTimer>) {
        let m = &self.slope_mips;
        if let Some((_, slopes)) = fine {
            let first = m.first_bind.in_order(ctx, "fine slope mips", &m.layout, vec![Bound::View(slopes.clone()), Bound::View(m.level0.clone())]);
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("fine slope mips"), timestamp_writes: None });
            pass.set_pipeline(&m.first);
            pass.set_bind_group(0, &first, &[]);
            pass.dispatch_workgroups(m.n.div_ceil(8), m.n.div_ceil(8), 1);
            pass.set_pipeline(&m.down_pipeline);
            for (bind, size) in &m.down {
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(size.div_ceil(8), size.div_ceil(8), 1);
            }
        }
        let fine_disp = fine.map_or(coarse.0, |f| f.0);
        let views = [Bound::View(coarse.0.clone()), Bound::View(coarse.1.clone()), Bound::View(fine_disp.clone()), Bound::View(m.all.clone()), Bound::Sampler(m.sampler.clone())];
        let bind = |k: usize| self.binds[k].in_order(ctx, "surface_mesh", &self.layout, std::iter::once(Bound::Buffer(self.params[k].clone())).chain(views.iter().cloned()).collect());
        let (fine_bg, coarse_bg) = (bind(0), bind(1));
        let [pv, nv, dv] = &self.views;
        let clear = wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: 0.0 }), store: wgpu::StoreOp::Store };
        let timestamp_writes = timer.and_then(|t| t.render_scope("surface_mesh"));
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("surface_mesh"),
            color_attachments: &[
                Some(wgpu::RenderPassColorAttachment { view: pv, depth_slice: None, resolve_target: None, ops: clear }),
                Some(wgpu::RenderPassColorAttachment { view: nv, depth_slice: None, resolve_target: None, ops: clear }),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment { view: dv, depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }), stencil_ops: None }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        let k = TILES_PER_SIDE;
        let lo = (k - FINE_TILES_PER_SIDE) / 2;
        for tile in 0..k * k {
            let (tx, tz) = (tile % k, tile / k);
            let fine = (lo..lo + FINE_TILES_PER_SIDE).contains(&tx) && (lo..lo + FINE_TILES_PER_SIDE).contains(&tz);
            let (bg, (ib, count)) = if fine { (&fine_bg, &self.fine) } else { (&coarse_bg, &self.coarse) };
            pass.set_bind_group(0, bg, &[]);
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*count, 0, tile..tile + 1);
        }
    }
}
