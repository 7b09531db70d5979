//! A bind group kept across frames while its resources stay the same.
//!
//! The key is the bound resources themselves (wgpu handles compare by
//! identity), so a pass that is handed the same views and buffers next frame
//! reuses its bind group, and one handed a new table (a finished light-field
//! solve, a rebuilt caustics map) makes a new one. A frame at an unchanged
//! scene therefore creates no GPU objects.

use std::sync::Mutex;

/// One resource of a bind group (the cache key).
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    View(wgpu::TextureView),
    Buffer(wgpu::Buffer),
    Sampler(wgpu::Sampler),
    /// A texture whose views the bind group holds (a key only: `resource` panics).
    Texture(wgpu::Texture),
}

impl Bound {
    pub fn resource(&self) -> wgpu::BindingResource<'_> {
        match self {
            Self::View(v) => wgpu::BindingResource::TextureView(v),
            Self::Buffer(b) => b.as_entire_binding(),
            Self::Sampler(s) => wgpu::BindingResource::Sampler(s),
            Self::Texture(_) => unreachable!("a texture is bound through its view"),
        }
    }
}

/// The last value made from a set of resources, kept while they stay the same.
#[derive(Debug)]
pub struct KeyedCache<T: Clone> {
    slot: Mutex<Option<(Vec<Bound>, T)>>,
}

impl<T: Clone> Default for KeyedCache<T> {
    fn default() -> Self {
        Self { slot: Mutex::new(None) }
    }
}

impl<T: Clone> KeyedCache<T> {
    /// The value for `key`: the cached one when `key` is unchanged, else `make()` (then cached).
    pub fn get_or(&self, key: Vec<Bound>, make: impl FnOnce() -> T) -> T {
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((k, v)) = slot.as_ref() {
            if *k == key {
                return v.clone();
            }
        }
        let v = make();
        *slot = Some((key, v.clone()));
        v
    }
}

/// A bind group kept while its resources stay the same.
#[derive(Debug, Default)]
pub struct BindCache {
    cache: KeyedCache<wgpu::BindGroup>,
}

impl BindCache {
    /// The bind group of `layout` with `entries` (binding, resource), from the cache when they are unchanged.
    pub fn get(&self, ctx: &crate::GpuContext, label: &str, layout: &wgpu::BindGroupLayout, entries: Vec<(u32, Bound)>) -> wgpu::BindGroup {
        let key: Vec<Bound> = entries.iter().map(|(_, r)| r.clone()).collect();
        self.cache.get_or(key, || {
            let wgpu_entries: Vec<wgpu::BindGroupEntry> = entries.iter().map(|(binding, r)| wgpu::BindGroupEntry { binding: *binding, resource: r.resource() }).collect();
            ctx.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &wgpu_entries })
        })
    }

    /// [`Self::get`] with the resources at bindings 0, 1, 2, …
    pub fn in_order(&self, ctx: &crate::GpuContext, label: &str, layout: &wgpu::BindGroupLayout, resources: Vec<Bound>) -> wgpu::BindGroup {
        self.get(ctx, label, layout, resources.into_iter().enumerate().map(|(i, r)| (i as u32, r)).collect())
    }

    /// A bind group made by `make` (which may create views of the textures in `key`), kept while `key` is unchanged.
    pub fn get_or(&self, key: Vec<Bound>, make: impl FnOnce() -> wgpu::BindGroup) -> wgpu::BindGroup {
        self.cache.get_or(key, make)
    }
}
