//! Bind-group-layout entries shared by the passes (one definition each).

/// A uniform buffer at `binding`.
pub fn uniform(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

/// A storage buffer at `binding`.
pub fn storage(binding: u32, visibility: wgpu::ShaderStages, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

/// A float texture read with `textureLoad` (no filtering needed) at `binding`.
pub fn texture(binding: u32, visibility: wgpu::ShaderStages, view_dimension: wgpu::TextureViewDimension) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: false }, view_dimension, multisampled: false }, count: None }
}

/// A write-only `Rgba32Float` storage texture for compute at `binding`.
pub fn storage_texture_rgba32f(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_texture(binding, wgpu::TextureFormat::Rgba32Float, wgpu::TextureViewDimension::D2)
}

/// A write-only storage texture of `format` for compute at `binding`.
pub fn storage_texture(binding: u32, format: wgpu::TextureFormat, view_dimension: wgpu::TextureViewDimension) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension }, count: None }
}
