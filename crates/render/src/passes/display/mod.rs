//! Display (compute, "display"): the accumulated XYZ image through the
//! scene's exposure and display transform (`render.tonemap`) to an
//! `Rgba8Unorm` texture of sRGB-encoded values for the screen, the GPU twin
//! of [`undersea_world::tonemap`] (its CPU reference). With
//! `render.auto_exposure` a one-workgroup `meter` entry point first reads the
//! image's log-average luminance into the exposure buffer (nothing goes back
//! to the CPU). Input: an XYZ `Rgba32Float` texture and the render settings;
//! output: [`DisplayPass::output`].

use undersea_optics::colour::linear_srgb_from_xyz_matrix;
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;
use undersea_scene::scene::{Render, Tonemap, EXPOSURE_EV};
use undersea_world::tonemap as tm;

use crate::context::{GpuContext, GpuError};
use crate::gpu_struct;
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;
use crate::timing::GpuTimer;

gpu_struct! {
    /// The display transform's constants, all from undersea_world::tonemap.
    pub struct DisplayParams {
        /// Rows of the XYZ → linear sRGB matrix (w unused).
        pub xyz_to_rgb: [[f32; 4]; 3],
        /// AgX's inset and outset matrices (rows).
        pub agx_inset: [[f32; 4]; 3],
        pub agx_outset: [[f32; 4]; 3],
        /// AgX's sigmoid coefficients of x⁰…x³ and x⁴…x⁶ (last unused).
        pub agx_sigmoid_lo: [f32; 4],
        pub agx_sigmoid_hi: [f32; 4],
        pub agx_min_ev: f32,
        pub agx_max_ev: f32,
        pub neutral_start: f32,
        pub neutral_desaturation: f32,
        /// 0 agx, 1 pbr-neutral, 2 aces-fitted.
        pub tonemap: u32,
        /// Stops brighter than metered (auto exposure).
        pub compensation_ev: f32,
        /// The range the metered EV is clamped to.
        pub ev_min: f32,
        pub ev_max: f32,
        /// 683 lm/W.
        pub luminous_efficacy: f32,
        /// The meter's floor [cd/m²], its K [cd·s/m²] and ISO.
        pub meter_floor_cd_m2: f32,
        pub meter_k: f32,
        pub meter_iso: f32,
        /// The share of the way from the previous frame's EV to the metered one
        /// (undersea_world::tonemap::adaptation_weight; 1: at once).
        pub adaptation_weight: f32,
        pub _pad0: f32,
        pub _pad1: f32,
        pub _pad2: f32,
    }
}

pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

fn tonemap_id(t: Tonemap) -> u32 {
    match t {
        Tonemap::Agx => 0,
        Tonemap::PbrNeutral => 1,
        Tonemap::AcesFitted => 2,
    }
}

/// The constants for `render` (its transform and exposure compensation).
pub fn display_params(render: &Render) -> DisplayParams {
    let row = |r: [f64; 3]| [r[0] as f32, r[1] as f32, r[2] as f32, 0.0];
    let m = linear_srgb_from_xyz_matrix();
    let (inset, outset) = (tm::AGX_INSET, tm::agx_outset());
    let c = tm::AGX_SIGMOID.map(|v| v as f32);
    DisplayParams {
        xyz_to_rgb: [row(m[0]), row(m[1]), row(m[2])],
        agx_inset: [row(inset[0]), row(inset[1]), row(inset[2])],
        agx_outset: [row(outset[0]), row(outset[1]), row(outset[2])],
        agx_sigmoid_lo: [c[0], c[1], c[2], c[3]],
        agx_sigmoid_hi: [c[4], c[5], c[6], 0.0],
        agx_min_ev: tm::AGX_MIN_EV as f32,
        agx_max_ev: tm::AGX_MAX_EV as f32,
        neutral_start: tm::NEUTRAL_START as f32,
        neutral_desaturation: tm::NEUTRAL_DESATURATION as f32,
        tonemap: tonemap_id(render.tonemap),
        compensation_ev: render.exposure_compensation_ev as f32,
        ev_min: EXPOSURE_EV.min as f32,
        ev_max: EXPOSURE_EV.max as f32,
        luminous_efficacy: LUMINOUS_EFFICACY_LM_W as f32,
        meter_floor_cd_m2: tm::METER_FLOOR_CD_M2 as f32,
        meter_k: tm::METER_K as f32,
        meter_iso: tm::METER_ISO as f32,
        adaptation_weight: 1.0,
        _pad0: 0.0,
        _pad1: 0.0,
        _pad2: 0.0,
    }
}

pub struct DisplayPass {
    pipeline: wgpu::ComputePipeline,
    meter: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    /// [scale, EV, 0, 0]: written by `prepare` (manual) or by the meter (auto).
    exposure: wgpu::Buffer,
    auto: bool,
    /// Whether the exposure buffer holds a metered EV to adapt from.
    metered: bool,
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
                entries: &[layout::uniform(0, c), layout::texture(1, c, wgpu::TextureViewDimension::D2), layout::storage_texture(2, DISPLAY_FORMAT, wgpu::TextureViewDimension::D2), layout::storage(3, c, false)],
            });
            let pipeline = layout::compute_pipeline(ctx, "display", &module, "display", &layout);
            let meter = layout::compute_pipeline(ctx, "display meter", &module, "meter", &layout);
            let params = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("display params"), size: std::mem::size_of::<DisplayParams>() as u64, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
            let exposure = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("display exposure"), size: 16, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
            let output = layout::image_2d(ctx, "display", width, height, DISPLAY_FORMAT, layout::STORAGE_IMAGE);
            Self { pipeline, meter, layout, params, exposure, auto: false, metered: false, output, bind: BindCache::default() }
        })
    }

    /// The tone-mapped image (sRGB-encoded values in `Rgba8Unorm`).
    pub fn output(&self) -> &wgpu::Texture {
        &self.output
    }

    /// The transform and exposure of `render` for the next [`Self::encode`]
    /// (uniform writes only). With auto exposure, `dt_s` is the time since the
    /// previous frame this pass metered: the exposure adapts from it
    /// (`render.exposure_adaptation_s`); `None` (a still, a first frame) meters at once.
    pub fn prepare(&mut self, ctx: &GpuContext, render: &Render, dt_s: Option<f64>) {
        let mut p = display_params(render);
        if let (true, Some(dt)) = (self.metered && render.auto_exposure, dt_s) {
            p.adaptation_weight = tm::adaptation_weight(dt, render.exposure_adaptation_s) as f32;
        }
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        self.auto = render.auto_exposure;
        self.metered = self.auto;
        if !self.auto {
            let e = [tm::exposure_scale(render.exposure_ev) as f32, render.exposure_ev as f32, 0.0, 0.0];
            ctx.queue.write_buffer(&self.exposure, 0, bytemuck::cast_slice(&e));
        }
    }

    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, xyz: &wgpu::Texture, timer: Option<&mut GpuTimer>) {
        let bind = self.bind.get_or(vec![Bound::Texture(xyz.clone())], || {
            let a = ctx.create_view(xyz, &Default::default());
            let o = ctx.create_view(&self.output, &Default::default());
            layout::bind_in_order(ctx, "display", &self.layout, &[self.params.as_entire_binding(), wgpu::BindingResource::TextureView(&a), wgpu::BindingResource::TextureView(&o), self.exposure.as_entire_binding()])
        });
        let timestamp_writes = timer.and_then(|t| t.compute_scope("display"));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("display"), timestamp_writes });
        pass.set_bind_group(0, &bind, &[]);
        if self.auto {
            pass.set_pipeline(&self.meter);
            pass.dispatch_workgroups(1, 1, 1);
        }
        pass.set_pipeline(&self.pipeline);
        pass.dispatch_workgroups(self.output.width().div_ceil(8), self.output.height().div_ceil(8), 1);
    }

    /// Reads the output back as RGBA8 rows.
    pub fn read(&self, ctx: &GpuContext) -> Result<Vec<[u8; 4]>, GpuError> {
        crate::readback::read_rgba8_texture(ctx, &self.output)
    }

    /// The exposure the last frame used (EV100; metered with auto exposure).
    pub fn read_exposure_ev(&self, ctx: &GpuContext) -> Result<f64, GpuError> {
        let bytes = crate::readback::read_device_buffer(ctx, &self.exposure)?;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes)[1] as f64)
    }
}
