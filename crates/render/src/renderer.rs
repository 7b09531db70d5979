//! The frame: one function that lists the passes in order, and the session
//! that keeps them (and the caustics history) from frame to frame.
//!
//! 1. `ocean_fft` — the surface at `render.time_s` (first cascade).
//! 2. `caustics` — photons traced to the floor and the beams' slices, splatted,
//!    accumulated over frames (temporal half of the denoiser).
//! 3. `surface_mesh` — the displaced surface rasterised into a G-buffer.
//! 4. `water` — camera rays through surface, water volume, terrain and sky → XYZ
//!    (and the floor's sun term, depth and normal for the next pass).
//! 5. `caustics_denoise` — edge-aware spatial filter of the floor caustics.
//!
//! Tone mapping to sRGB is done on the CPU after readback ([`crate::tonemap`]).

use std::sync::Arc;

use undersea_ocean::OceanSettings;
use undersea_scene::Scene;

use crate::context::{GpuContext, GpuError};
use crate::frame::Frame;
use crate::passes::caustics::{r2_offset, CausticsPass, CausticsSetup, FrameJitter};
use crate::passes::caustics_denoise::DenoisePass;
use crate::passes::ocean_fft::OceanFftPass;
use crate::passes::surface_mesh::{clip_from_world, SurfaceMeshPass};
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
    let b = ctx.device.create_buffer(&wgpu::BufferDescriptor {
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

    /// Renders `scene` as a still: the caustics accumulated over
    /// `caustics.temporal_frames` jittered frames, then one image.
    pub fn render(&self, scene: &Scene) -> Result<RenderOutput, GpuError> {
        RenderSession::new(self.ctx.clone(), scene)?.render_still()
    }

    /// Runs the ocean and caustics passes only (accumulated as for a still)
    /// and reads the caustics map back (row-major, `caustics.map_resolution`²);
    /// `None` when caustics are off.
    pub fn caustics_map(&self, scene: &Scene) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_map_level(scene, 0)
    }

    /// As [`Self::caustics_map`], for mip level `level` of the prefiltered map.
    pub fn caustics_map_level(&self, scene: &Scene, level: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_texture(scene, |ctx, c| crate::readback::read_r_at(ctx, c.map(), level, 0))
    }

    /// Slice `layer` (0-based, depth (layer + 1) · spacing) of the volumetric caustics.
    pub fn caustics_volume_slice(&self, scene: &Scene, layer: u32) -> Result<Option<Vec<f32>>, GpuError> {
        self.caustics_texture(scene, |ctx, c| crate::readback::read_r_at(ctx, c.volume(), 0, layer))
    }

    fn caustics_texture(&self, scene: &Scene, read: impl Fn(&GpuContext, &CausticsPass) -> Result<Vec<f32>, GpuError>) -> Result<Option<Vec<f32>>, GpuError> {
        let mut s = RenderSession::new(self.ctx.clone(), scene)?;
        if s.res.caustics.is_none() {
            return Ok(None);
        }
        for _ in 0..scene.caustics.temporal_frames {
            s.encode_frame(false)?;
        }
        s.ctx.wait()?;
        Ok(Some(read(&s.ctx, s.res.caustics.as_ref().expect("checked above"))?))
    }

    /// The water shader's table look-ups for `probes` (see [`WaterPass::probe`]).
    pub fn probe(&self, scene: &Scene, probes: &[Probe]) -> Result<(Vec<[f32; 4]>, Frame), GpuError> {
        let ctx = &*self.ctx;
        let res = FrameResources::new(ctx, scene)?;
        let water = WaterPass::new(ctx, 8, 8)?;
        let (map, volume) = res.caustics_views();
        let out = water.probe(ctx, &res.frame, &res.inputs(&map, &volume), probes)?;
        Ok((out, res.frame))
    }
}

/// What a scene uploads once: the frame constants, optics tables and passes.
pub struct FrameResources {
    pub frame: Frame,
    pub ocean_pass: OceanFftPass,
    pub mesh: SurfaceMeshPass,
    pub caustics: Option<CausticsPass>,
    patch_m: f64,
    iops: wgpu::Buffer,
    integrals: wgpu::Buffer,
    phase: wgpu::Buffer,
    band_consts: wgpu::Buffer,
    disp_view: wgpu::TextureView,
    normal_view: wgpu::TextureView,
    gpos: wgpu::TextureView,
    gnrm: wgpu::TextureView,
    /// A 1×1 map read by the water pass when caustics are off (its factor is not applied).
    no_caustics: wgpu::Texture,
}

impl FrameResources {
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        let limits = ctx.device.limits();
        let frame = Frame::new(scene, limits.max_texture_dimension_2d)?;
        let (w, h) = (scene.render.width, scene.render.height);
        let bytes = w as u64 * h as u64 * 16;
        if bytes > limits.max_buffer_size {
            return Err(GpuError::Unsupported { field: "render.width".into(), message: format!("{w}×{h} needs {} MiB for the image, more than this adapter's largest buffer ({} MiB)", bytes >> 20, limits.max_buffer_size >> 20) });
        }
        let surface: &OceanSettings = &scene.water.surface;
        let invalid = |e: undersea_validate::ValidationError| GpuError::Unsupported { field: format!("water.surface.{}", e.field()), message: e.to_string() };
        let ocean = if surface.wind_mps > 0.0 { surface.ocean().map_err(invalid)? } else { OceanSettings { resolution: 16, cascades: 1, ..surface.clone() }.ocean().map_err(invalid)? };
        let patch = &ocean.patches[0];
        let mut ocean_pass = OceanFftPass::new(ctx, patch.n)?;
        ocean_pass.upload_spectrum(ctx, patch)?;
        let iops = buffer_with(ctx, "optics iops", bytemuck::cast_slice(&frame.tables.iops));
        let integrals = buffer_with(ctx, "optics integrals", bytemuck::cast_slice(&frame.tables.integrals));
        let phase = buffer_with(ctx, "optics phase", bytemuck::cast_slice(&frame.tables.phase));
        let band_consts = buffer_with(ctx, "band constants", bytemuck::cast_slice(&frame.band_consts));
        let disp_view = ocean_pass.textures.displacement.create_view(&Default::default());
        let normal_view = ocean_pass.textures.normal.create_view(&Default::default());
        let mesh = SurfaceMeshPass::new(ctx, patch.n as u32, w, h)?;
        let gpos = mesh.position.create_view(&Default::default());
        let gnrm = mesh.normal.create_view(&Default::default());
        let caustics = match &frame.caustics {
            Some(setup) => Some(CausticsPass::new(ctx, setup)?),
            None => None,
        };
        let no_caustics = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("no caustics"),
            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: crate::passes::caustics::HISTORY_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let mut res = Self { frame, ocean_pass, mesh, caustics, patch_m: patch.patch_m, iops, integrals, phase, band_consts, disp_view, normal_view, gpos, gnrm, no_caustics };
        res.set_view(ctx, scene);
        Ok(res)
    }

    /// Uploads what depends on the camera and the time only.
    fn set_view(&mut self, ctx: &GpuContext, scene: &Scene) {
        self.frame.set_view(scene);
        let surface = &scene.water.surface;
        self.ocean_pass.prepare(ctx, scene.render.time_s, surface.choppiness);
        let cam = &scene.camera;
        let basis = crate::frame::camera_basis(cam.yaw_deg, cam.pitch_deg);
        let (w, h) = (scene.render.width, scene.render.height);
        let m = clip_from_world(cam.position_m, basis, cam.vfov_deg.to_radians(), w as f64 / h as f64, 0.05, 5000.0);
        self.mesh.prepare(ctx, m, [cam.position_m[0], cam.position_m[2]], self.patch_m);
    }

    /// The water pass's inputs with the caustics maps `map` and `volume` (2-D array view).
    fn inputs<'a>(&'a self, map: &'a wgpu::TextureView, volume: &'a wgpu::TextureView) -> WaterInputs<'a> {
        WaterInputs { iops: &self.iops, integrals: &self.integrals, phase: &self.phase, ocean_displacement: &self.disp_view, ocean_normal: &self.normal_view, band_consts: &self.band_consts, surface_position: &self.gpos, surface_normal: &self.gnrm, caustics_map: map, caustics_volume: volume }
    }

    /// Views of the current caustics maps (the 1×1 placeholder when off).
    fn caustics_views(&self) -> (wgpu::TextureView, wgpu::TextureView) {
        let (map, volume) = match &self.caustics {
            Some(c) => (c.map(), c.volume()),
            None => (&self.no_caustics, &self.no_caustics),
        };
        (map.create_view(&Default::default()), volume.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() }))
    }
}

/// A scene kept on the GPU across frames: the passes, the optics tables and
/// the caustics history. [`Self::set_scene`] with a new camera or time keeps
/// everything (the history too, unless the photon grid moved); any other
/// change rebuilds.
pub struct RenderSession {
    pub ctx: Arc<GpuContext>,
    scene: Scene,
    res: FrameResources,
    water: WaterPass,
    denoise: DenoisePass,
    /// Frames in the caustics history and the wave time and setup they belong to.
    history_frames: u32,
    history_time_s: f64,
    history_setup: Option<CausticsSetup>,
}

/// `scene` without what [`RenderSession::set_scene`] updates in place.
fn structure(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.camera = Default::default();
    s.render.time_s = 0.0;
    s.render.exposure_ev = 0.0;
    s
}

impl RenderSession {
    pub fn new(ctx: Arc<GpuContext>, scene: &Scene) -> Result<Self, GpuError> {
        let res = FrameResources::new(&ctx, scene)?;
        let (w, h) = (scene.render.width, scene.render.height);
        let water = WaterPass::new(&ctx, w, h)?;
        let denoise = DenoisePass::new(&ctx, w, h)?;
        Ok(Self { ctx, scene: scene.clone(), res, water, denoise, history_frames: 0, history_time_s: scene.render.time_s, history_setup: None })
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The caustics pass (its maps), when caustics are on.
    pub fn caustics(&self) -> Option<&CausticsPass> {
        self.res.caustics.as_ref()
    }

    /// Applies `scene`: camera, time and exposure in place, anything else by rebuilding.
    pub fn set_scene(&mut self, scene: &Scene) -> Result<(), GpuError> {
        if structure(scene) != structure(&self.scene) {
            *self = Self::new(self.ctx.clone(), scene)?;
            return Ok(());
        }
        self.res.set_view(&self.ctx, scene);
        self.scene = scene.clone();
        Ok(())
    }

    /// Forgets the caustics history (the next frame starts a new accumulation).
    pub fn reset_history(&mut self) {
        self.history_frames = 0;
    }

    /// This frame's jitter and blend, and the history bookkeeping.
    fn next_jitter(&mut self) -> FrameJitter {
        let cam = &self.scene.camera;
        let pixel_angle = 2.0 * (cam.vfov_deg.to_radians() / 2.0).tan() / self.scene.render.height as f64;
        let n = self.scene.caustics.temporal_frames;
        if self.res.frame.caustics != self.history_setup {
            self.history_frames = 0;
            self.history_setup = self.res.frame.caustics.clone();
        }
        let moved = self.scene.render.time_s != self.history_time_s;
        self.history_time_s = self.scene.render.time_s;
        if n <= 1 {
            return FrameJitter::single(cam.position_m, pixel_angle);
        }
        let k = self.history_frames;
        self.history_frames = self.history_frames.saturating_add(1);
        FrameJitter { offset: r2_offset(k), alpha: 1.0 / (k + 1).min(n) as f64, clamp: k > 0 && moved, camera_m: cam.position_m, pixel_angle_rad: pixel_angle }
    }

    /// Records and submits one frame: the caustics always, the image when `image`.
    fn encode_frame(&mut self, image: bool) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let jitter = self.next_jitter();
        let ctx = self.ctx.clone();
        let mut timer = GpuTimer::new(&ctx, 16);
        let res = &mut self.res;
        if let (Some(c), Some(setup)) = (&res.caustics, &res.frame.caustics) {
            c.prepare(&ctx, setup, &jitter);
        }
        if image {
            self.water.prepare(&ctx, &res.frame);
            self.denoise.prepare(&ctx, &self.scene);
        }
        ctx.checked("frame", || {
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            res.ocean_pass.encode(&mut enc, Some(&mut timer));
            if let Some(c) = &mut res.caustics {
                c.encode(&ctx, &mut enc, &res.disp_view, &res.normal_view, Some(&mut timer));
            }
            if image {
                res.mesh.encode(&ctx, &mut enc, &res.disp_view, &res.normal_view, Some(&mut timer));
                let (map, volume) = res.caustics_views();
                self.water.encode(&ctx, &mut enc, &res.inputs(&map, &volume), Some(&mut timer));
                self.denoise.encode(&ctx, &mut enc, &self.water, Some(&mut timer));
            }
            timer.resolve(&mut enc);
            ctx.queue.submit([enc.finish()]);
        })?;
        ctx.wait()?;
        timer.read(&ctx)
    }

    /// One frame (the caustics history advances) and its XYZ image.
    pub fn render(&mut self) -> Result<RenderOutput, GpuError> {
        let pass_ms = self.encode_frame(true)?;
        self.read(pass_ms)
    }

    /// A still: `caustics.temporal_frames` − 1 caustics-only frames at this
    /// time, then [`Self::render`]. Only the caustics passes repeat.
    pub fn render_still(&mut self) -> Result<RenderOutput, GpuError> {
        if self.res.caustics.is_some() {
            for _ in 1..self.scene.caustics.temporal_frames {
                self.encode_frame(false)?;
            }
        }
        self.render()
    }

    fn read(&self, pass_ms: Vec<(&'static str, f64)>) -> Result<RenderOutput, GpuError> {
        let texels = crate::readback::read_rgba32f_texture(&self.ctx, self.denoise.output())?;
        let (w, h) = (self.scene.render.width, self.scene.render.height);
        Ok(RenderOutput { width: w, height: h, xyz: texels.iter().map(|t| [t[0], t[1], t[2]]).collect(), pass_ms })
    }
}
