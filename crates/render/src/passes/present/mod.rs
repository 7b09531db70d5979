//! Present (render, "present"): the display pass's tone-mapped image into a
//! render target of any non-sRGB 8-bit colour format, texel for texel (a web
//! canvas offers `Bgra8Unorm`, which a texture copy from the display pass's
//! `Rgba8Unorm` cannot reach). Input: an `Rgba8Unorm` texture; output: the
//! target view, of the same size (a smaller image, a preview, is scaled up to the nearest texel).

use crate::context::{GpuContext, GpuError};
use crate::passes::bind_cache::{BindCache, Bound};
use crate::passes::layout;

pub struct PresentPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    bind: BindCache,
}

/// Whether `format` can take the display pass's sRGB-encoded values as they are (8-bit, not an sRGB view).
pub fn presentable(format: wgpu::TextureFormat) -> bool {
    matches!(format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm)
}

impl PresentPass {
    /// A pass that draws into targets of `format` ([`presentable`]).
    pub fn new(ctx: &GpuContext, format: wgpu::TextureFormat) -> Result<Self, GpuError> {
        if !presentable(format) {
            return Err(GpuError::Unsupported { field: "surface format".into(), message: format!("{format:?}: the display's sRGB-encoded image needs Bgra8Unorm or Rgba8Unorm") });
        }
        let d = &ctx.device;
        ctx.checked("present pipeline", || {
            let module = crate::shader::create_module(d, "present.wgsl", include_str!("present.wgsl").to_string());
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("present"), entries: &[layout::texture(0, wgpu::ShaderStages::FRAGMENT, wgpu::TextureViewDimension::D2)] });
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("present"), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
            let pipeline = ctx.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("present"),
                layout: Some(&pl),
                vertex: wgpu::VertexState { module: &module, entry_point: Some("vs"), compilation_options: Default::default(), buffers: &[] },
                fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs"), compilation_options: Default::default(), targets: &[Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })] }),
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                multiview_mask: None,
                cache: None,
            });
            Self { pipeline, layout, bind: BindCache::default() }
        })
    }

    /// Draws `image` into all of `target` (texel for texel at the same size).
    pub fn encode(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, image: &wgpu::Texture, target: &wgpu::TextureView) {
        let bind = self.bind.get_or(vec![Bound::Texture(image.clone())], || {
            let v = ctx.create_view(image, &Default::default());
            layout::bind_in_order(ctx, "present", &self.layout, &[wgpu::BindingResource::TextureView(&v)])
        });
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("present"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment { view: target, depth_slice: None, resolve_target: None, ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store } })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}
