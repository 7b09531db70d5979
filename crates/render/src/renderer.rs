//! The frame: one function that lists the passes in order, and the session
//! that keeps them (and the caustics history) from frame to frame.
//!
//! 1. `ocean_fft` — the surface at `render.time_s` (the coarse cascade and the fine one).
//! 2. `caustics` — photons traced to the floor and the beams' slices, splatted.
//! 3. `surface_mesh` — the displaced surface rasterised into a G-buffer.
//! 4. `water` — camera rays through surface, water volume, terrain and sky → XYZ
//!    (and the floor's sun term, depth and normal for the next pass).
//! 5. `caustics_denoise` — edge-aware spatial filter of the floor caustics.
//! 6. `temporal` — accumulation over frames (jittered march, reprojected, clamped).
//!
//! Tone mapping to sRGB is done on the CPU after readback ([`undersea_world::tonemap`]).

use std::sync::Arc;

use undersea_ocean::OceanSettings;
use undersea_scene::Scene;

use crate::context::{GpuContext, GpuError};
use crate::frame::Frame;
use crate::passes::caustics::{BeamView, CausticsPass};
use crate::passes::caustics_denoise::DenoisePass;
use crate::passes::forward_blur::{BlurSetup, ForwardBlurPass};
use crate::passes::ocean_fft::OceanFftPass;
use crate::passes::surface_mesh::{clip_from_world, SurfaceMeshPass};
use crate::passes::temporal::{blend_weight, march_offset, TemporalPass};
use crate::passes::water::{Probe, WaterInputs, WaterPass};
use crate::timing::GpuTimer;

/// The rendered image: linear CIE XYZ per pixel (row-major) and pass timings.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub xyz: Vec<[f32; 3]>,
    /// (pass, GPU milliseconds) when the adapter has timestamp queries.
    pub pass_ms: Vec<(&'static str, f64)>,
}

/// One-shot rendering of a scene (each call builds a [`RenderSession`]).
pub struct Renderer {
    pub ctx: Arc<GpuContext>,
}

fn buffer_with(ctx: &GpuContext, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    let b = ctx.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.len().max(16) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&b, 0, bytes);
    b
}

impl Renderer {
    pub fn new(ctx: Arc<GpuContext>) -> Self {
        Self { ctx }
    }

    /// Renders `scene` as a still (`render.still_frames` frames accumulated).
    pub fn render(&self, scene: &Scene) -> Result<RenderOutput, GpuError> {
        RenderSession::new(self.ctx.clone(), scene)?.render_still()
    }

    /// Runs the ocean and caustics passes only and reads the caustics map back (row-major, `caustics.map_resolution`²);
    /// `None` when caustics are off.
    pub fn caustics_map(&self, scene: &Scene) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_map_level(scene, 0)
    }

    /// As [`Self::caustics_map`], for mip level `level` of the prefiltered map.
    pub fn caustics_map_level(&self, scene: &Scene, level: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_texture(scene, |s| s.read_caustics_map(level))
    }

    /// Slice `layer` (0-based, depth (layer + 1) · spacing) of the volumetric caustics.
    pub fn caustics_volume_slice(&self, scene: &Scene, layer: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_texture(scene, |s| s.read_volume_slice(layer))
    }

    /// The camera-centred near map (level 0, row-major; `None` when caustics or the near map are off).
    pub fn caustics_near_map(&self, scene: &Scene) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_texture(scene, |s| s.read_near_map())
    }

    fn caustics_texture(&self, scene: &Scene, read: impl Fn(&RenderSession) -> Result<Option<Vec<f32>>, GpuError>) -> Result<Option<Vec<f32>>, GpuError> {
        let mut s = RenderSession::new(self.ctx.clone(), scene)?;
        if s.caustics().is_none() {
            return Ok(None);
        }
        s.step_caustics()?;
        read(&s)
    }

    /// The water shader's table look-ups for `probes` (see [`WaterPass::probe`]).
    pub fn probe(&self, scene: &Scene, probes: &[Probe]) -> Result<(Vec<[f32; 4]>, Frame), GpuError> {
        let ctx = &*self.ctx;
        let res = FrameResources::new(ctx, scene)?;
        let water = WaterPass::new(ctx, 8, 8)?;
        let out = water.probe(ctx, &res.frame, &res.inputs(), probes)?;
        Ok((out, res.frame))
    }

    /// The water shader's light-field samples for `probes` (see [`WaterPass::probe_light_field`]).
    pub fn probe_light_field(&self, scene: &Scene, probes: &[Probe]) -> Result<(Vec<[f32; 4]>, Frame), GpuError> {
        let ctx = &*self.ctx;
        let res = FrameResources::new(ctx, scene)?;
        let water = WaterPass::new(ctx, 8, 8)?;
        let out = water.probe_light_field(ctx, &res.frame, &res.inputs(), probes)?;
        Ok((out, res.frame))
    }
}

/// The light-field table on the GPU: the in-scattering texture's view, its linear sampler, the irradiance buffer.
/// The floor's heightmap as an `R32Float` texture (elevations [m], column = x, row = z); 1×1 when there is none.
fn upload_heightmap(ctx: &GpuContext, h: Option<&undersea_world::heightmap::Heightmap>) -> wgpu::TextureView {
    // Level 0: the elevations; level 1 (half the size, always large enough): the
    // slope tiles in its corner (`heightmap_slope` in lib/terrain.wgsl).
    let Some(h) = h else {
        let t = crate::passes::layout::image_2d(ctx, "heightmap", 1, 1, wgpu::TextureFormat::R32Float, wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST);
        write_r32(ctx, &t, 0, 1, 1, &[0.0]);
        return ctx.create_view(&t, &Default::default());
    };
    let (w, ht) = (h.nx as u32, h.nz as u32);
    let t = ctx.create_texture(&wgpu::TextureDescriptor {
        label: Some("heightmap"),
        size: wgpu::Extent3d { width: w, height: ht, depth_or_array_layers: 1 },
        mip_level_count: 2,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    write_r32(ctx, &t, 0, w, ht, &h.y_m);
    let [tw, th] = h.tiles;
    debug_assert!(tw as u32 <= (w / 2).max(1) && th as u32 <= (ht / 2).max(1));
    write_r32(ctx, &t, 1, tw as u32, th as u32, &h.tile_grad_bound);
    ctx.create_view(&t, &Default::default())
}

fn write_r32(ctx: &GpuContext, t: &wgpu::Texture, mip_level: u32, w: u32, h: u32, data: &[f32]) {
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo { texture: t, mip_level, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
        bytemuck::cast_slice(data),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(w * 4), rows_per_image: Some(h) },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
}

fn upload_light_field(ctx: &GpuContext, table: &crate::light_field::LightFieldTable) -> LightFieldGpu {
    let texture_3d = |label: &str, [ex, ey, ez]: [u32; 3], texels: &[[u16; 4]]| {
        let texture = ctx.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: ex, height: ey, depth_or_array_layers: ez },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            bytemuck::cast_slice(texels),
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(ex * 8), rows_per_image: Some(ey) },
            wgpu::Extent3d { width: ex, height: ey, depth_or_array_layers: ez },
        );
        ctx.create_view(&texture, &Default::default())
    };
    let sampler = ctx.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("light field"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    LightFieldGpu {
        view: texture_3d("light field", table.extent(), &table.texels),
        facets: texture_3d("light field facets", table.facet_extent(), &table.facet_texels),
        sampler,
        irradiance: buffer_with(ctx, "light field irradiance", bytemuck::cast_slice(&table.irradiance)),
    }
}

/// The light-field table on the GPU: the in-scattering and facet-irradiance textures, their linear sampler, the irradiances.
struct LightFieldGpu {
    view: wgpu::TextureView,
    facets: wgpu::TextureView,
    sampler: wgpu::Sampler,
    irradiance: wgpu::Buffer,
}

/// What a scene uploads once: the frame constants, optics tables and passes.
pub struct FrameResources {
    pub frame: Frame,
    pub ocean_pass: Arc<OceanFftPass>,
    /// The sea's fine cascade (its second, `water.surface.cascades = 2`): drawn on the
    /// coarse one and the patch the caustics' periodic map traces the light through.
    fine: Option<FineCascade>,
    pub mesh: Arc<SurfaceMeshPass>,
    pub caustics: Option<Arc<CausticsPass>>,
    patch_m: f64,
    /// This frame's camera (clip from world).
    clip: [[f32; 4]; 4],
    iops: wgpu::Buffer,
    integrals: wgpu::Buffer,
    phase: wgpu::Buffer,
    band_consts: wgpu::Buffer,
    /// The view's lights (`Frame::lights`), rewritten when the camera moves (rig lights move with it).
    lights: wgpu::Buffer,
    disp_view: wgpu::TextureView,
    normal_view: wgpu::TextureView,
    slopes_view: wgpu::TextureView,
    gpos: wgpu::TextureView,
    gnrm: wgpu::TextureView,
    /// The floor's heightmap (`R32Float`; 1×1 when it has none).
    heightmap: wgpu::TextureView,
    /// The mesh objects' nodes, triangles and albedos (`crate::objects`).
    objects: wgpu::Buffer,
    /// A 1×1 map read by the water pass when caustics are off (its factor is not applied).
    /// Views of the caustics map, of its volume slices (2-D array) and of the near map; of `no_caustics` when off.
    caustics_views: [wgpu::TextureView; 3],
    beam_view: BeamView,
    /// The light field (`light_field.rs`): the in-scattering texture, its sampler and the irradiances.
    pub light_field: std::sync::Arc<crate::light_field::LightFieldTable>,
    light_field_gpu: LightFieldGpu,
    /// What the ocean pass, the mesh and the caustics pass were built for (reused while unchanged).
    ocean_key: OceanSettings,
    mesh_key: (u32, u32, u32),
    /// The items of the last build: made or taken over, and their time.
    pub rebuilt: Vec<RebuiltItem>,
}

/// The sea's fine cascade on the GPU: its FFT pass and the views the surface and the caustics read.
#[derive(Clone)]
struct FineCascade {
    pass: Arc<OceanFftPass>,
    displacement: wgpu::TextureView,
    normal: wgpu::TextureView,
    slopes: wgpu::TextureView,
    patch_m: f64,
}

impl FineCascade {
    fn new(ctx: &GpuContext, patch: &undersea_ocean::patch::Patch) -> Result<Self, GpuError> {
        let mut pass = OceanFftPass::new(ctx, patch.n)?;
        pass.upload_spectrum(ctx, patch)?;
        let displacement = ctx.create_view(&pass.textures.displacement, &Default::default());
        let normal = ctx.create_view(&pass.textures.normal, &Default::default());
        let slopes = ctx.create_view(&pass.textures.slopes, &Default::default());
        Ok(Self { pass: Arc::new(pass), displacement, normal, slopes, patch_m: patch.patch_m })
    }
}

/// One item of a scene's GPU resources in a (re)build.
#[derive(Debug, Clone, PartialEq)]
pub struct RebuiltItem {
    pub item: &'static str,
    /// Wall time [ms] (≈ 0 when reused).
    pub ms: f64,
    /// Taken over from the previous scene (its inputs did not change).
    pub reused: bool,
}

impl FrameResources {
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        Self::with_light_field(ctx, scene, |frame| crate::light_field::table_for(scene, frame))
    }

    /// [`Self::new`] with the light-field table chosen by `light_field` from the new frame.
    pub fn with_light_field(ctx: &GpuContext, scene: &Scene, light_field: impl FnOnce(&Frame) -> Result<std::sync::Arc<crate::light_field::LightFieldTable>, GpuError>) -> Result<Self, GpuError> {
        Self::build(ctx, scene, light_field, None)
    }

    /// The resources of `scene`, taking over from `previous` every item whose
    /// own inputs did not change (the ocean spectrum and its FFT pass, the
    /// surface mesh, the caustics pass); [`Self::rebuilt`] says what was made and how long it took.
    pub fn build(ctx: &GpuContext, scene: &Scene, light_field: impl FnOnce(&Frame) -> Result<std::sync::Arc<crate::light_field::LightFieldTable>, GpuError>, previous: Option<&Self>) -> Result<Self, GpuError> {
        let mut rebuilt = Vec::new();
        let mut clock = web_time::Instant::now();
        let mut lap = |item: &'static str, reused: bool| {
            let now = web_time::Instant::now();
            rebuilt.push(RebuiltItem { item, ms: (now - clock).as_secs_f64() * 1e3, reused });
            clock = now;
        };
        let limits = ctx.device.limits();
        let mut frame = Frame::new(scene, limits.max_texture_dimension_2d)?;
        lap("world and optics tables", false);
        let light_field = light_field(&frame)?;
        lap("light field", false);
        frame.params.light_field = crate::gpu_types::LightField { depth_step_m: light_field.depth_step_m as f32, depth_count: light_field.depth_count as u32, groups: light_field.groups as u32, _pad0: 0 };
        let (w, h) = (scene.render.width, scene.render.height);
        let bytes = w as u64 * h as u64 * 16;
        if bytes > limits.max_buffer_size {
            return Err(GpuError::Unsupported { field: "render.width".into(), message: format!("{w}×{h} needs {} MiB for the image, more than this adapter's largest buffer ({} MiB)", bytes >> 20, limits.max_buffer_size >> 20) });
        }
        let surface: &OceanSettings = &scene.water.surface;
        let invalid = |e: undersea_validate::ValidationError| GpuError::Unsupported { field: format!("water.surface.{}", e.field()), message: e.to_string() };
        let ocean_settings = if surface.wind_mps > 0.0 { surface.clone() } else { OceanSettings { resolution: 16, cascades: 1, ..surface.clone() } };
        // The spectrum is synthesised on the CPU only when the ocean settings changed.
        let kept_ocean = previous.filter(|p| p.ocean_key == ocean_settings).map(|p| (p.ocean_pass.clone(), (p.disp_view.clone(), p.normal_view.clone(), p.slopes_view.clone()), p.patch_m, p.fine.clone()));
        ocean_settings.validate().map_err(invalid)?;
        let ocean = if kept_ocean.is_none() { Some(ocean_settings.ocean().map_err(invalid)?) } else { None };
        let (n, patch_m) = match (&ocean, &kept_ocean) {
            (Some(o), _) => (o.patches[0].n, o.patches[0].patch_m),
            (None, Some(k)) => (k.0.n, k.2),
            (None, None) => unreachable!(),
        };
        let (w, h) = (scene.render.width, scene.render.height);
        let ocean_key = ocean_settings;
        let mesh_key = (n as u32, w, h);
        let caustics_key = frame.caustics.as_ref().map(|c| c.shape());
        let old_ocean = kept_ocean.map(|(pass, views, _, fine)| (pass, views, fine));
        let (mut old_mesh, mut old_caustics) = (None, None);
        if let Some(p) = previous {
            if p.mesh_key == mesh_key {
                old_mesh = Some((p.mesh.clone(), p.gpos.clone(), p.gnrm.clone()));
            }
            if p.caustics.as_ref().map(|c| c.shape) == caustics_key && caustics_key.is_some() {
                old_caustics = p.caustics.clone();
            }
        }
        let reused = old_ocean.is_some();
        let (ocean_pass, (disp_view, normal_view, slopes_view), fine) = match old_ocean {
            Some(o) => o,
            None => {
                let patches = &ocean.as_ref().expect("the spectrum of changed ocean settings").patches;
                let patch = &patches[0];
                let mut ocean_pass = OceanFftPass::new(ctx, patch.n)?;
                ocean_pass.upload_spectrum(ctx, patch)?;
                let disp_view = ctx.create_view(&ocean_pass.textures.displacement, &Default::default());
                let normal_view = ctx.create_view(&ocean_pass.textures.normal, &Default::default());
                let slopes_view = ctx.create_view(&ocean_pass.textures.slopes, &Default::default());
                let fine = patches.get(1).map(|p| FineCascade::new(ctx, p)).transpose()?;
                (Arc::new(ocean_pass), (disp_view, normal_view, slopes_view), fine)
            }
        };
        lap("ocean spectrum and FFT", reused);
        let iops = buffer_with(ctx, "optics iops", bytemuck::cast_slice(&frame.world.tables.iops));
        let integrals = buffer_with(ctx, "optics integrals", bytemuck::cast_slice(&frame.world.tables.integrals));
        let phase = buffer_with(ctx, "optics phase", bytemuck::cast_slice(&frame.world.tables.phase));
        let band_consts = buffer_with(ctx, "band constants", bytemuck::cast_slice(&frame.band_consts));
        let lights = buffer_with(ctx, "lights", bytemuck::cast_slice(&frame.lights));
        lap("optics and light buffers", false);
        // The grid is uploaded once per file (the world's cache hands out the same grid for the same file and placement).
        let hm = frame.world.floor.heightmap.as_ref();
        let kept_heightmap = previous.filter(|p| match (&p.frame.world.floor.heightmap, hm) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        });
        let heightmap = match kept_heightmap {
            Some(p) => p.heightmap.clone(),
            None => upload_heightmap(ctx, hm.map(|h| h.as_ref())),
        };
        lap("heightmap", kept_heightmap.is_some());
        // The objects likewise: uploaded once per set of objects (the world's cache hands out the same Arc), bands, particles and water index (the materials' F0).
        let kept_objects = previous.filter(|p| Arc::ptr_eq(&p.frame.world.objects, &frame.world.objects) && p.frame.world.object_albedo == frame.world.object_albedo && p.frame.world.object_cube == frame.world.object_cube && p.frame.world.particle == frame.world.particle && p.frame.world.forward_share == frame.world.forward_share && p.frame.world.ior == frame.world.ior);
        let objects = match kept_objects {
            Some(p) => p.objects.clone(),
            None => buffer_with(ctx, "objects", bytemuck::cast_slice(&crate::objects::pack(&frame.world))),
        };
        lap("objects", kept_objects.is_some());
        let reused = old_mesh.is_some();
        let (mesh, gpos, gnrm) = match old_mesh {
            Some(m) => m,
            None => {
                let mesh = SurfaceMeshPass::new(ctx, n as u32, w, h)?;
                let gpos = ctx.create_view(&mesh.position, &Default::default());
                let gnrm = ctx.create_view(&mesh.normal, &Default::default());
                (Arc::new(mesh), gpos, gnrm)
            }
        };
        lap("surface mesh", reused);
        let reused = old_caustics.is_some();
        let caustics = match (&frame.caustics, old_caustics) {
            (Some(_), Some(c)) => Some(c),
            (Some(setup), None) => Some(Arc::new(CausticsPass::new(ctx, setup)?)),
            (None, _) => None,
        };
        lap("caustics", reused);
        let no_caustics = ctx.create_texture(&wgpu::TextureDescriptor {
            label: Some("no caustics"),
            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: crate::passes::caustics::MAP_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let (map, volume, near) = match &caustics {
            Some(c) => (&c.map, &c.volume, &c.near_map),
            None => (&no_caustics, &no_caustics, &no_caustics),
        };
        let caustics_views = [ctx.create_view(map, &Default::default()), ctx.create_view(volume, &wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() }), ctx.create_view(near, &Default::default())];
        let beam_view = BeamView { camera_m: scene.camera.position_m, pixel_angle_rad: 0.0 };
        let light_field_gpu = upload_light_field(ctx, &light_field);
        lap("light-field upload", false);
        let mut res = Self { frame, ocean_pass, fine, mesh, caustics, patch_m, clip: [[0.0; 4]; 4], iops, integrals, phase, band_consts, lights, disp_view, normal_view, slopes_view, gpos, gnrm, caustics_views, beam_view, light_field, light_field_gpu, heightmap, objects, ocean_key, mesh_key, rebuilt };
        res.set_view(ctx, scene);
        Ok(res)
    }

    /// Replaces the light-field table (a background solve finished).
    pub fn set_light_field(&mut self, ctx: &GpuContext, table: std::sync::Arc<crate::light_field::LightFieldTable>) {
        let gpu = upload_light_field(ctx, &table);
        self.frame.params.light_field = crate::gpu_types::LightField { depth_step_m: table.depth_step_m as f32, depth_count: table.depth_count as u32, groups: table.groups as u32, _pad0: 0 };
        self.light_field_gpu = gpu;
        self.light_field = table;
    }

    /// Uploads what depends on the camera and the time only.
    fn set_view(&mut self, ctx: &GpuContext, scene: &Scene) {
        self.frame.set_view(scene);
        ctx.queue.write_buffer(&self.lights, 0, bytemuck::cast_slice(&self.frame.lights));
        let surface = &scene.water.surface;
        self.ocean_pass.prepare(ctx, scene.render.time_s, surface.choppiness);
        if let Some(l) = &self.fine {
            l.pass.prepare(ctx, scene.render.time_s, surface.choppiness);
        }
        let cam = &scene.camera;
        let basis = undersea_world::camera_basis(cam.yaw_deg, cam.pitch_deg);
        let (w, h) = (scene.render.width, scene.render.height);
        let m = clip_from_world(cam.position_m, basis, cam.vfov_deg.to_radians(), w as f64 / h as f64, undersea_world::NEAR_M, 5000.0);
        let fine = self.fine.as_ref().map_or((0.0, 0), |f| (f.patch_m, f.pass.n as u32));
        self.mesh.prepare(ctx, m, [cam.position_m[0], cam.position_m[2]], self.patch_m, fine);
        self.clip = m;
        self.beam_view = BeamView { camera_m: cam.position_m, pixel_angle_rad: pixel_angle_rad(scene) };
        if let (Some(c), Some(setup)) = (&self.caustics, &self.frame.caustics) {
            c.prepare(ctx, setup, &self.beam_view);
        }
    }

    /// The fine cascade's displacement and normal views (the coarse cascade's when the sea has one).
    fn fine_views(&self) -> (&wgpu::TextureView, &wgpu::TextureView) {
        self.fine.as_ref().map_or((&self.disp_view, &self.normal_view), |f| (&f.displacement, &f.normal))
    }

    /// The cascades' textures the caustics trace the light through.
    fn sea_views(&self) -> crate::passes::caustics::SeaViews<'_> {
        let coarse = [&self.disp_view, &self.normal_view, &self.slopes_view];
        let fine = self.fine.as_ref().map_or(coarse, |f| [&f.displacement, &f.normal, &f.slopes]);
        crate::passes::caustics::SeaViews { fine, coarse, heightmap: &self.heightmap }
    }

    /// The water pass's inputs with the caustics maps `map` and `volume` (2-D array view).
    fn inputs(&self) -> WaterInputs<'_> {
        let (map, volume) = (&self.caustics_views[0], &self.caustics_views[1]);
        WaterInputs { iops: &self.iops, integrals: &self.integrals, phase: &self.phase, ocean_displacement: &self.disp_view, ocean_normal: &self.normal_view, fine_displacement: self.fine_views().0, fine_normal: self.fine_views().1, band_consts: &self.band_consts, lights: &self.lights, surface_position: &self.gpos, surface_normal: &self.gnrm, caustics_map: map, caustics_near: &self.caustics_views[2], caustics_volume: volume, light_field: &self.light_field_gpu.view, light_field_facets: &self.light_field_gpu.facets, light_field_sampler: &self.light_field_gpu.sampler, light_field_irradiance: &self.light_field_gpu.irradiance, heightmap: &self.heightmap, objects: &self.objects }
    }
}

/// A scene kept on the GPU across frames: the passes, the optics tables and
/// the temporal history. [`Self::set_scene`] with a new camera, time or
/// exposure keeps everything (the history is reprojected and clamped); any
/// other change rebuilds and starts a new history.
pub struct RenderSession {
    pub ctx: Arc<GpuContext>,
    scene: Scene,
    res: FrameResources,
    water: WaterPass,
    denoise: DenoisePass,
    temporal: TemporalPass,
    /// The forward-scatter blur and its constants (`render.forward_scatter_blur`).
    blur: Option<(ForwardBlurPass, BlurSetup)>,
    /// Frames in the history, and the camera of the last one.
    frames: u32,
    prev_clip: [[f32; 4]; 4],
    /// Solve the light field of a changed scene on another thread and keep
    /// drawing with the previous table until it is ready (the viewer); off: solve before the frame.
    background_solves: bool,
    pending: Option<crate::light_field::PendingSolve>,
    /// The pass timings' queries (made once; read after each frame).
    timer: GpuTimer,
}

/// The angle of the central pixel [rad] (2 tan(vfov/2) / height).
fn pixel_angle_rad(scene: &Scene) -> f64 {
    2.0 * (scene.camera.vfov_deg.to_radians() / 2.0).tan() / scene.render.height as f64
}

/// The forward-scatter blur's constants for `scene`.
fn blur_setup(scene: &Scene) -> Result<BlurSetup, GpuError> {
    let particle = scene.water.optics.particle_phase().map_err(|e| GpuError::Unsupported { field: format!("water.optics.{}", e.field()), message: e.to_string() })?;
    let theta2 = crate::passes::forward_blur::forward_mean_square_angle(&particle, scene.render.forward_scatter_deg.to_radians());
    Ok(BlurSetup { theta2_over_6: theta2 / 6.0, pixel_angle_rad: pixel_angle_rad(scene), max_radius_px: crate::passes::forward_blur::MAX_RADIUS_PX })
}

/// `scene` without what [`RenderSession::set_scene`] updates in place.
fn structure(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    // The camera moves in place, but its sensor's spectral response is in the band constants.
    s.camera = undersea_scene::scene::Camera { sensor: undersea_scene::devices::SensorSettings { response: scene.camera.sensor.response, ..Default::default() }, ..Default::default() };
    s.render.time_s = 0.0;
    s.render.exposure_ev = 0.0;
    s
}

impl RenderSession {
    /// The scene resolved on the CPU that this session draws (its floor, objects, optics).
    pub fn world(&self) -> &undersea_world::World {
        &self.res.frame.world
    }

    pub fn new(ctx: Arc<GpuContext>, scene: &Scene) -> Result<Self, GpuError> {
        let res = FrameResources::new(&ctx, scene)?;
        Self::with_resources(ctx, scene, res)
    }

    fn with_resources(ctx: Arc<GpuContext>, scene: &Scene, res: FrameResources) -> Result<Self, GpuError> {
        let (w, h) = (scene.render.width, scene.render.height);
        let water = WaterPass::new(&ctx, w, h)?;
        let denoise = DenoisePass::new(&ctx, w, h)?;
        let temporal = TemporalPass::new(&ctx, w, h)?;
        let blur = if scene.render.forward_scatter_blur { Some((ForwardBlurPass::new(&ctx, w, h)?, blur_setup(scene)?)) } else { None };
        let timer = GpuTimer::new(&ctx, 16);
        Ok(Self { ctx, scene: scene.clone(), res, water, denoise, temporal, blur, frames: 0, prev_clip: [[0.0; 4]; 4], background_solves: false, pending: None, timer })
    }

    /// Solve changed light fields in the background (the viewer) instead of before the next frame.
    pub fn set_background_solves(&mut self, on: bool) {
        self.background_solves = on;
    }

    /// Whether a light-field solve is running (the image uses the previous table meanwhile).
    pub fn solving(&self) -> bool {
        self.pending.is_some()
    }

    /// The light-field table in use.
    pub fn light_field(&self) -> &std::sync::Arc<crate::light_field::LightFieldTable> {
        &self.res.light_field
    }

    /// Swaps in a finished background solve (and restarts the history).
    fn poll_solve(&mut self) -> Result<(), GpuError> {
        let Some(p) = &mut self.pending else { return Ok(()) };
        let Some(result) = p.poll() else { return Ok(()) };
        let table = result?;
        let still_wanted = crate::light_field::key(&self.scene, &self.res.frame.world) == p.key;
        self.pending = None;
        if still_wanted {
            self.res.set_light_field(&self.ctx, table);
            self.frames = 0;
        }
        Ok(())
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The caustics pass (its maps), when caustics are on.
    pub fn caustics(&self) -> Option<&CausticsPass> {
        self.res.caustics.as_deref()
    }

    /// Applies `scene`: camera, time and exposure in place; anything else
    /// rebuilds the scene's resources, taking over every item whose own inputs
    /// did not change ([`Self::last_rebuild`]), and keeps the passes (their
    /// pipelines and images) while the image size is the same.
    pub fn set_scene(&mut self, scene: &Scene) -> Result<(), GpuError> {
        if structure(scene) != structure(&self.scene) {
            let background = self.background_solves;
            let current = self.res.light_field.clone();
            let mut pending = None;
            // (Put back if the build fails: the current scene's own solve goes on.)
            let mut previous = self.pending.take();
            let res = FrameResources::build(
                &self.ctx,
                scene,
                |frame| {
                    if !background {
                        return crate::light_field::table_for(scene, frame);
                    }
                    // The new scene with the cached table, or the current one while its own is solved.
                    let inputs = crate::light_field::LightFieldInputs::new(scene, frame);
                    let key = inputs.key();
                    if current.band_count != frame.world.bands.count() {
                        // The previous table cannot stand in for other bands: solve now.
                        return crate::light_field::table_for(scene, frame);
                    }
                    Ok(crate::light_field::cached(&key).unwrap_or_else(|| {
                        pending = Some(match previous.take() {
                            Some(p) if p.key == key => p,
                            _ => crate::light_field::PendingSolve::start(inputs),
                        });
                        current
                    }))
                },
                Some(&self.res),
            );
            let res = match res {
                Ok(r) => r,
                Err(e) => {
                    self.pending = pending.or(previous);
                    return Err(e);
                }
            };
            let same_size = (scene.render.width, scene.render.height) == (self.scene.render.width, self.scene.render.height);
            if same_size && scene.render.forward_scatter_blur == self.scene.render.forward_scatter_blur {
                let start = web_time::Instant::now();
                self.blur = match self.blur.take() {
                    Some((pass, _)) => Some((pass, blur_setup(scene)?)),
                    None => None,
                };
                self.res = res;
                self.res.rebuilt.push(RebuiltItem { item: "passes (pipelines, images)", ms: start.elapsed().as_secs_f64() * 1e3, reused: true });
                self.scene = scene.clone();
                self.pending = pending;
                self.frames = 0;
            } else {
                let start = web_time::Instant::now();
                let mut next = Self::with_resources(self.ctx.clone(), scene, res)?;
                next.res.rebuilt.push(RebuiltItem { item: "passes (pipelines, images)", ms: start.elapsed().as_secs_f64() * 1e3, reused: false });
                next.background_solves = background;
                next.pending = pending;
                *self = next;
            }
            return Ok(());
        }
        self.res.set_view(&self.ctx, scene);
        if let Some((_, s)) = &mut self.blur {
            s.pixel_angle_rad = pixel_angle_rad(scene);
        }
        self.scene = scene.clone();
        Ok(())
    }

    /// The items of the last scene (re)build: what was made and what was taken over, with their times.
    pub fn last_rebuild(&self) -> &[RebuiltItem] {
        &self.res.rebuilt
    }

    /// Forgets the history (the next frame starts a new accumulation).
    pub fn reset_history(&mut self) {
        self.frames = 0;
    }

    /// Frames in the history since the last reset.
    pub fn history_frames(&self) -> u32 {
        self.frames
    }

    /// The ocean and caustics passes only (for reading the maps).
    pub fn step_caustics(&mut self) -> Result<(), GpuError> {
        let ctx = self.ctx.clone();
        let res = &self.res;
        ctx.checked("caustics", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            res.ocean_pass.encode(&mut enc, None);
            if let Some(f) = &res.fine {
                f.pass.encode_as(&mut enc, None, "ocean_fft_fine");
            }
            if let Some(c) = &res.caustics {
                c.encode(&ctx, &mut enc, &res.sea_views(), None);
            }
            ctx.queue.submit([enc.finish()]);
        })?;
        ctx.wait()
    }

    /// The floor caustics map at mip `level` (row-major), `None` when caustics are off.
    pub fn read_caustics_map(&self, level: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.res.caustics.as_ref().map(|c| crate::readback::read_r_at(&self.ctx, &c.map, level, 0)).transpose()
    }

    /// The near map's level 0 (row-major), `None` when caustics or the near map are off.
    pub fn read_near_map(&self) -> Result<Option<Vec<f32>>, GpuError> {
        let near = self.res.frame.caustics.as_ref().is_some_and(|c| c.near.is_some());
        self.res.caustics.as_ref().filter(|_| near).map(|c| crate::readback::read_r_at(&self.ctx, &c.near_map, 0, 0)).transpose()
    }

    /// Volume slice `layer` (0-based), `None` when caustics are off.
    pub fn read_volume_slice(&self, layer: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.res.caustics.as_ref().map(|c| crate::readback::read_r_at(&self.ctx, &c.volume, 0, layer)).transpose()
    }

    /// Records and submits one frame with history length `history` (1 = none);
    /// does not wait for the GPU (its timings arrive through [`GpuTimer::collect`]).
    fn encode_frame(&mut self, history: u32) -> Result<(), GpuError> {
        let ctx = self.ctx.clone();
        let k = if history <= 1 { 0 } else { self.frames };
        let alpha = blend_weight(k, history);
        let fade = if history <= 1 { 1.0 } else { 0.0 };
        (self.res.frame.params.march.jitter, self.res.frame.params.march.scramble, self.res.frame.params.march.shaft_fade) = (march_offset(k) as f32, if k == 0 { 0.0 } else { 1.0 }, fade);
        let timer = &mut self.timer;
        let res = &self.res;
        self.water.prepare(&ctx, &res.frame);
        self.denoise.prepare(&ctx, &self.scene);
        self.temporal.prepare(&ctx, alpha, self.prev_clip);
        if let Some((b, s)) = &self.blur {
            b.prepare(&ctx, s);
        }
        ctx.checked("frame", || {
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            res.ocean_pass.encode(&mut enc, Some(&mut *timer));
            if let Some(f) = &res.fine {
                f.pass.encode_as(&mut enc, Some(&mut *timer), "ocean_fft_fine");
            }
            if let Some(c) = &res.caustics {
                c.encode(&ctx, &mut enc, &res.sea_views(), Some(&mut *timer));
            }
            res.mesh.encode(&ctx, &mut enc, (&res.disp_view, &res.normal_view), res.fine.as_ref().map(|f| (&f.displacement, &f.slopes)), Some(&mut *timer));
            self.water.encode(&ctx, &mut enc, &res.inputs(), Some(&mut *timer));
            self.denoise.encode(&ctx, &mut enc, &self.water, Some(&mut *timer));
            self.temporal.encode(&ctx, &mut enc, self.denoise.output(), &self.water.reproject, Some(&mut *timer));
            if let Some((b, _)) = &self.blur {
                b.encode(&ctx, &mut enc, self.temporal.output(), &self.water.formation, Some(&mut *timer));
            }
            timer.resolve(&mut enc);
            ctx.queue.submit([enc.finish()]);
        })?;
        timer.submitted();
        self.frames = self.frames.saturating_add(1);
        self.prev_clip = res.clip;
        Ok(())
    }

    /// One frame of a running view (history `render.temporal_frames`), left on
    /// the GPU in [`Self::output`] without waiting for it; returns the pass
    /// timings of the newest frame the GPU has finished (a frame or two earlier).
    pub fn advance(&mut self) -> Result<Vec<(&'static str, f64)>, GpuError> {
        self.poll_solve()?;
        self.encode_frame(self.scene.render.temporal_frames)?;
        self.timer.collect(&self.ctx)
    }

    /// The world point each pixel saw first in the last frame (w = 1) or its view direction (w = 0).
    pub fn read_world_points(&self) -> Result<Vec<[f32; 4]>, GpuError> {
        crate::readback::read_rgba32f_texture(&self.ctx, &self.water.reproject)
    }

    /// The image formation of the last frame's primary view segments, per pixel:
    /// [transmission per XYZ channel, backscatter XYZ, object radiance XYZ] (w unused).
    pub fn read_image_formation(&self) -> Result<Vec<[[f32; 4]; 3]>, GpuError> {
        let bytes = crate::readback::read_device_buffer(&self.ctx, &self.water.formation)?;
        let n = (self.scene.render.width * self.scene.render.height) as usize;
        Ok(bytemuck::cast_slice::<u8, [[f32; 4]; 3]>(&bytes)[..n].to_vec())
    }

    /// The newest accumulated XYZ image (`Rgba32Float`, render.width × render.height).
    pub fn output(&self) -> &wgpu::Texture {
        match &self.blur {
            Some((b, _)) => &b.output,
            None => self.temporal.output(),
        }
    }

    /// Frame `k` (from 0) of a still of `render.still_frames` frames, left on the GPU in
    /// [`Self::output`] without waiting (a browser cannot wait): frame 0 starts a new
    /// history; after the last one the output equals [`Self::render_still`]'s.
    pub fn advance_still(&mut self, k: u32) -> Result<Vec<(&'static str, f64)>, GpuError> {
        if k == 0 {
            self.poll_solve()?;
            self.reset_history();
        }
        self.encode_frame(self.scene.render.still_frames)?;
        self.timer.collect(&self.ctx)
    }

    /// The newest pass timings the GPU has answered, without waiting or drawing (a browser's finished still).
    pub fn collect_timings(&mut self) -> Result<Vec<(&'static str, f64)>, GpuError> {
        self.timer.collect(&self.ctx)
    }

    /// One frame of a running view (history `render.temporal_frames`) and its XYZ image.
    pub fn render(&mut self) -> Result<RenderOutput, GpuError> {
        self.encode_frame(self.scene.render.temporal_frames)?;
        self.read()
    }

    /// A still: a new history of `render.still_frames` frames at this camera and time.
    pub fn render_still(&mut self) -> Result<RenderOutput, GpuError> {
        self.reset_history();
        let n = self.scene.render.still_frames;
        for _ in 0..n {
            self.encode_frame(n)?;
        }
        self.read()
    }

    /// The output image once the GPU is done, with the last frame's timings.
    fn read(&mut self) -> Result<RenderOutput, GpuError> {
        let texels = crate::readback::read_rgba32f_texture(&self.ctx, self.output())?;
        let pass_ms = self.timer.collect(&self.ctx)?;
        let (w, h) = (self.scene.render.width, self.scene.render.height);
        let mut xyz: Vec<[f32; 3]> = texels.iter().map(|t| [t[0], t[1], t[2]]).collect();
        // The sensor's vignetting and noise (camera.sensor; nothing by default).
        undersea_world::sensor::apply(&self.scene, &self.res.frame.world.xyz_to_raw, &mut xyz);
        Ok(RenderOutput { width: w, height: h, xyz, pass_ms })
    }
}
