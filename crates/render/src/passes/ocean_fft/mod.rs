//! The FFT ocean update as a compute pass: inputs the patch spectrum
//! (h̃₀, ω) from `undersea_ocean::Patch`, settings (time, choppiness);
//! outputs three N×N `Rgba32Float` textures the renderer samples:
//!
//! * `displacement` = (u·D_x, h, u·D_z, J) [m, m, m, –]
//! * `slopes` = (∂h/∂x, ∂h/∂z, u·∂D_x/∂x, u·∂D_z/∂z)
//! * `normal` = (n_x, n_y, n_z, u·∂D_x/∂z)
//!
//! Four dispatches in one compute pass (one GPU timing scope): evolve
//! (N²/64 workgroups), inverse FFT of the N rows of the 4 packed fields,
//! then of the N columns (radix-2 in 16 KiB of workgroup memory, N ≤ 2048),
//! assemble. The CPU reference is `undersea_ocean::Patch::update`.

use undersea_ocean::patch::PatchFields;
use undersea_ocean::Patch;

use crate::context::{GpuContext, GpuError};
use crate::passes::layout;
use crate::timing::GpuTimer;

crate::gpu_struct! {
    /// Uniforms of the pass (WGSL `OceanFftParams`; layout checked against naga in tests).
    pub struct OceanFftParams {
        pub n: u32,
        pub log2_n: u32,
        /// Element (line, j) of a field lives at line * line_stride + j * elem_stride.
        pub line_stride: u32,
        pub elem_stride: u32,
        pub patch_m: f32,
        pub choppiness: f32,
        pub time_s: f32,
        pub _pad: f32,
    }
}

/// The WGSL source after include expansion.
pub fn shader_source() -> Result<String, String> {
    crate::shader::compose(include_str!("ocean_fft.wgsl"))
}

/// The textures the pass writes.
pub struct OceanTextures {
    pub displacement: wgpu::Texture,
    pub slopes: wgpu::Texture,
    pub normal: wgpu::Texture,
}

/// Largest N: one line of complex f32 must fit 16 KiB of workgroup memory.
pub const MAX_RESOLUTION: usize = 2048;

pub struct OceanFftPass {
    pub(crate) n: usize,
    evolve: wgpu::ComputePipeline,
    fft: wgpu::ComputePipeline,
    assemble: wgpu::ComputePipeline,
    params_rows: wgpu::Buffer,
    params_cols: wgpu::Buffer,
    ab: wgpu::Buffer,
    omega: wgpu::Buffer,
    bind_rows: wgpu::BindGroup,
    bind_cols: wgpu::BindGroup,
    pub textures: OceanTextures,
    patch_m: f32,
}

impl OceanFftPass {
    /// Creates the pipelines and resources for an N×N patch (N a power of two, 16 to 2048).
    pub fn new(ctx: &GpuContext, n: usize) -> Result<Self, GpuError> {
        if !(16..=MAX_RESOLUTION).contains(&n) || !n.is_power_of_two() {
            return Err(GpuError::Unsupported { field: "resolution".into(), message: format!("{n} is outside the allowed range 16 to {MAX_RESOLUTION} (a power of two)") });
        }
        let d = &ctx.device;
        let src = crate::shader::compose_for(include_str!("ocean_fft.wgsl"), "ocean_fft.wgsl")?;
        ctx.checked("ocean_fft pipelines", || {
            let module = crate::shader::create_module(d, "ocean_fft.wgsl", src);
            let c = wgpu::ShaderStages::COMPUTE;
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("ocean_fft"),
                entries: &[
                    layout::uniform(0, c),
                    layout::storage(1, c, true),
                    layout::storage(2, c, true),
                    layout::storage(3, c, true),
                    layout::storage(4, c, false),
                    layout::storage_texture_rgba32f(5),
                    layout::storage_texture_rgba32f(6),
                    layout::storage_texture_rgba32f(7),
                ],
            });
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("ocean_fft"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
            let pipe = |entry: &str| {
                ctx.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let (evolve, fft, assemble) = (pipe("evolve"), pipe("fft_lines"), pipe("assemble"));
            let nn = (n * n) as u64;
            let buf = |label: &str, size: u64, usage: wgpu::BufferUsages| ctx.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
            let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
            let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
            let params_rows = buf("ocean params (rows)", std::mem::size_of::<OceanFftParams>() as u64, uniform);
            let params_cols = buf("ocean params (columns)", std::mem::size_of::<OceanFftParams>() as u64, uniform);
            let ab = buf("ocean h0", nn * 16, storage);
            let omega = buf("ocean omega", nn * 4, storage);
            let twiddle = buf("ocean twiddles", (n as u64 / 2) * 8, storage);
            let packed = buf("ocean packed spectra", 4 * nn * 8, wgpu::BufferUsages::STORAGE);
            let tw: Vec<[f32; 2]> = (0..n / 2)
                .map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / n as f64;
                    [a.cos() as f32, a.sin() as f32]
                })
                .collect();
            ctx.queue.write_buffer(&twiddle, 0, bytemuck::cast_slice(&tw));
            let tex = |label: &str| layout::image_2d(ctx, label, n as u32, n as u32, wgpu::TextureFormat::Rgba32Float, layout::STORAGE_IMAGE);
            let textures = OceanTextures { displacement: tex("ocean displacement"), slopes: tex("ocean slopes"), normal: tex("ocean normal") };
            let views: Vec<wgpu::TextureView> = [&textures.displacement, &textures.slopes, &textures.normal].iter().map(|t| ctx.create_view(&t, &Default::default())).collect();
            let bind = |params: &wgpu::Buffer, label: &str| {
                ctx.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout: &layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: ab.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 2, resource: omega.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 3, resource: twiddle.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 4, resource: packed.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&views[0]) },
                        wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&views[1]) },
                        wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&views[2]) },
                    ],
                })
            };
            let (bind_rows, bind_cols) = (bind(&params_rows, "ocean_fft rows"), bind(&params_cols, "ocean_fft columns"));
            Self { n, evolve, fft, assemble, params_rows, params_cols, ab, omega, bind_rows, bind_cols, textures, patch_m: 1.0 }
        })
    }

    pub fn resolution(&self) -> usize {
        self.n
    }

    /// Uploads h̃₀ and ω of `patch` (once per sea, not per frame).
    pub fn upload_spectrum(&mut self, ctx: &GpuContext, patch: &Patch) -> Result<(), GpuError> {
        if patch.n != self.n {
            return Err(GpuError::Unsupported { field: "resolution".into(), message: format!("patch has N = {}, the pass was built for {}", patch.n, self.n) });
        }
        let ab: Vec<[f32; 4]> = patch.h0.iter().zip(&patch.h0_minus_conj).map(|(a, b)| [a.re, a.im, b.re, b.im]).collect();
        ctx.queue.write_buffer(&self.ab, 0, bytemuck::cast_slice(&ab));
        ctx.queue.write_buffer(&self.omega, 0, bytemuck::cast_slice(&patch.omega));
        self.patch_m = patch.patch_m as f32;
        Ok(())
    }

    /// Writes the per-frame uniforms.
    pub fn prepare(&self, ctx: &GpuContext, time_s: f64, choppiness: f64) {
        let n = self.n as u32;
        let base = OceanFftParams { n, log2_n: n.trailing_zeros(), line_stride: n, elem_stride: 1, patch_m: self.patch_m, choppiness: choppiness as f32, time_s: time_s as f32, _pad: 0.0 };
        ctx.queue.write_buffer(&self.params_rows, 0, bytemuck::bytes_of(&base));
        ctx.queue.write_buffer(&self.params_cols, 0, bytemuck::bytes_of(&OceanFftParams { line_stride: 1, elem_stride: n, ..base }));
    }

    /// Records the update into `enc` (one compute pass, timed as "ocean_fft").
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder, timer: Option<&mut GpuTimer>) {
        self.encode_as(enc, timer, "ocean_fft");
    }

    /// [`Self::encode`] timed as `scope`.
    pub fn encode_as(&self, enc: &mut wgpu::CommandEncoder, timer: Option<&mut GpuTimer>, scope: &'static str) {
        let timestamp_writes = timer.and_then(|t| t.compute_scope(scope));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(scope), timestamp_writes });
        let n = self.n as u32;
        let groups = n.div_ceil(8);
        pass.set_pipeline(&self.evolve);
        pass.set_bind_group(0, &self.bind_rows, &[]);
        pass.dispatch_workgroups(groups, groups, 1);
        pass.set_pipeline(&self.fft);
        pass.dispatch_workgroups(n, 4, 1);
        pass.set_bind_group(0, &self.bind_cols, &[]);
        pass.dispatch_workgroups(n, 4, 1);
        pass.set_pipeline(&self.assemble);
        pass.dispatch_workgroups(groups, groups, 1);
    }

    /// Runs one update and waits (convenience for tools and tests).
    pub fn run(&self, ctx: &GpuContext, time_s: f64, choppiness: f64) -> Result<(), GpuError> {
        ctx.checked("ocean_fft update", || {
            self.prepare(ctx, time_s, choppiness);
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("ocean_fft") });
            self.encode(&mut enc, None);
            ctx.queue.submit([enc.finish()]);
        })?;
        ctx.wait()
    }

    /// Reads the three textures back into the CPU layout (for tests and `undersea ocean --gpu`).
    pub fn read_fields(&self, ctx: &GpuContext, choppiness: f64) -> Result<PatchFields, GpuError> {
        let disp = crate::readback::read_rgba32f_texture(ctx, &self.textures.displacement)?;
        let slopes = crate::readback::read_rgba32f_texture(ctx, &self.textures.slopes)?;
        let normal = crate::readback::read_rgba32f_texture(ctx, &self.textures.normal)?;
        let col = |v: &[[f32; 4]], c: usize| v.iter().map(|t| t[c]).collect::<Vec<f32>>();
        Ok(PatchFields {
            n: self.n,
            patch_m: self.patch_m as f64,
            choppiness,
            disp_x_m: col(&disp, 0),
            height_m: col(&disp, 1),
            disp_z_m: col(&disp, 2),
            jacobian: col(&disp, 3),
            dh_dx: col(&slopes, 0),
            dh_dz: col(&slopes, 1),
            ddx_dx: col(&slopes, 2),
            ddz_dz: col(&slopes, 3),
            ddx_dz: col(&normal, 3),
            normal: normal.iter().map(|t| [t[0], t[1], t[2]]).collect(),
        })
    }
}
