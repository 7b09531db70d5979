//! The device and queue, created headless.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Why the GPU path could not run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter found ({0}); on Debian/Ubuntu `apt-get install mesa-vulkan-drivers` provides the software Vulkan device (lavapipe)")]
    NoAdapter(String),
    #[error("the GPU adapter '{adapter}' refused a device: {message}")]
    NoDevice { adapter: String, message: String },
    #[error("GPU validation error in {context}: {message}")]
    Validation { context: String, message: String },
    #[error("GPU readback failed: {0}")]
    Readback(String),
    #[error("{field}: {message}")]
    Unsupported { field: String, message: String },
}

/// The output of `fut` if it is ready at its first poll (no executor: the
/// core never blocks on a future; the CLI and viewer `pollster::block_on` the
/// async constructors).
pub fn ready_now<F: std::future::Future>(fut: F) -> Option<F::Output> {
    let mut fut = std::pin::pin!(fut);
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    match fut.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(v) => Some(v),
        std::task::Poll::Pending => None,
    }
}

/// One adapter, device and queue.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether timestamp queries (also inside passes) are enabled.
    pub timestamps: bool,
    /// GPU objects created through this context so far ([`Self::created`]).
    counts: Counts,
    /// Compute pipelines by what they were compiled from ([`Self::compiled_compute`]).
    compiled: std::sync::Mutex<std::collections::HashMap<String, CompiledCompute>>,
}

/// A compute pipeline and the bind group layout it was made with (both shared handles).
#[derive(Debug, Clone)]
pub struct CompiledCompute {
    pub layout: wgpu::BindGroupLayout,
    pub pipeline: wgpu::ComputePipeline,
}

#[derive(Debug, Default)]
struct Counts {
    buffers: AtomicU64,
    textures: AtomicU64,
    views: AtomicU64,
    bind_groups: AtomicU64,
    samplers: AtomicU64,
    query_sets: AtomicU64,
    pipelines: AtomicU64,
}

/// How many GPU objects of each kind a context has created (all of the
/// renderer's creations go through [`GpuContext`]'s `create_*` methods).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Created {
    pub buffers: u64,
    pub textures: u64,
    pub views: u64,
    pub bind_groups: u64,
    pub samplers: u64,
    pub query_sets: u64,
    pub pipelines: u64,
}

impl Created {
    /// Objects of every kind created between `earlier` and `self`.
    pub fn since(&self, earlier: &Created) -> Created {
        Created {
            buffers: self.buffers - earlier.buffers,
            textures: self.textures - earlier.textures,
            views: self.views - earlier.views,
            bind_groups: self.bind_groups - earlier.bind_groups,
            samplers: self.samplers - earlier.samplers,
            query_sets: self.query_sets - earlier.query_sets,
            pipelines: self.pipelines - earlier.pipelines,
        }
    }

    pub fn total(&self) -> u64 {
        self.buffers + self.textures + self.views + self.bind_groups + self.samplers + self.query_sets + self.pipelines
    }
}

impl GpuContext {
    /// A device without a window. Requests timestamp queries when offered (async: the
    /// browser answers adapter and device requests later; natively `pollster::block_on` it).
    pub async fn new_headless() -> Result<Arc<Self>, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle().with_env());
        Self::from_instance(&instance, None).await
    }

    /// A device that can present to `target` (a window), and the surface.
    pub async fn with_surface(target: impl Into<wgpu::SurfaceTarget<'static>>) -> Result<(Arc<Self>, wgpu::Surface<'static>), GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle().with_env());
        let surface = instance.create_surface(target).map_err(|e| GpuError::NoAdapter(format!("cannot create a window surface: {e}")))?;
        let ctx = Self::from_instance(&instance, Some(&surface)).await?;
        Ok((ctx, surface))
    }

    async fn from_instance(instance: &wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Arc<Self>, GpuError> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES | wgpu::Features::FLOAT32_FILTERABLE;
        let features = adapter.features() & wanted;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("undersea"),
                required_features: features,
                required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::NoDevice { adapter: info.name.clone(), message: e.to_string() })?;
        Ok(Arc::new(Self { timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY), adapter, device, queue, info, counts: Counts::default(), compiled: Default::default() }))
    }

    /// Runs `f` inside a validation error scope; a validation error becomes [`GpuError::Validation`].
    /// Native wgpu answers the scope at once. A browser answers it later, and an
    /// error a scope caught would be lost: there no scope is pushed, and errors
    /// reach the device's uncaptured-error handler (the web page shows them).
    #[cfg(target_arch = "wasm32")]
    pub fn checked<T>(&self, _context: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        Ok(f())
    }

    /// Runs `f` inside a validation error scope; a validation error becomes [`GpuError::Validation`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn checked<T>(&self, context: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        match ready_now(scope.pop()) {
            Some(Some(e)) => Err(GpuError::Validation { context: context.to_string(), message: e.to_string() }),
            _ => Ok(out),
        }
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely()).map(|_| ()).map_err(|e| GpuError::Readback(e.to_string()))
    }

    /// The GPU objects created so far.
    pub fn created(&self) -> Created {
        let c = &self.counts;
        let r = |a: &AtomicU64| a.load(Ordering::Relaxed);
        Created { buffers: r(&c.buffers), textures: r(&c.textures), views: r(&c.views), bind_groups: r(&c.bind_groups), samplers: r(&c.samplers), query_sets: r(&c.query_sets), pipelines: r(&c.pipelines) }
    }

    /// The pipeline `build` compiles, compiled once per context: later calls with the
    /// same `key` get the same pipeline. `key` must name everything the pipeline is
    /// made of (its shader source, entry point and layout). A session is built per
    /// scene (every item of a batch, every `Renderer::render`), and the water
    /// shader alone takes 4 s to compile on lavapipe; this keeps it to once per device.
    pub fn compiled_compute(&self, key: &str, build: impl FnOnce() -> Result<CompiledCompute, GpuError>) -> Result<CompiledCompute, GpuError> {
        // Held while building: a second session asking for the same pipeline waits
        // for the first compile instead of compiling it again.
        let mut compiled = self.compiled.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(c) = compiled.get(key) {
            return Ok(c.clone());
        }
        let c = build()?;
        compiled.insert(key.to_string(), c.clone());
        Ok(c)
    }

    pub fn create_buffer(&self, desc: &wgpu::BufferDescriptor<'_>) -> wgpu::Buffer {
        self.counts.buffers.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer(desc)
    }

    pub fn create_texture(&self, desc: &wgpu::TextureDescriptor<'_>) -> wgpu::Texture {
        self.counts.textures.fetch_add(1, Ordering::Relaxed);
        self.device.create_texture(desc)
    }

    pub fn create_view(&self, texture: &wgpu::Texture, desc: &wgpu::TextureViewDescriptor<'_>) -> wgpu::TextureView {
        self.counts.views.fetch_add(1, Ordering::Relaxed);
        texture.create_view(desc)
    }

    pub fn create_bind_group(&self, desc: &wgpu::BindGroupDescriptor<'_>) -> wgpu::BindGroup {
        self.counts.bind_groups.fetch_add(1, Ordering::Relaxed);
        self.device.create_bind_group(desc)
    }

    pub fn create_sampler(&self, desc: &wgpu::SamplerDescriptor<'_>) -> wgpu::Sampler {
        self.counts.samplers.fetch_add(1, Ordering::Relaxed);
        self.device.create_sampler(desc)
    }

    pub fn create_query_set(&self, desc: &wgpu::QuerySetDescriptor<'_>) -> wgpu::QuerySet {
        self.counts.query_sets.fetch_add(1, Ordering::Relaxed);
        self.device.create_query_set(desc)
    }

    pub fn create_compute_pipeline(&self, desc: &wgpu::ComputePipelineDescriptor<'_>) -> wgpu::ComputePipeline {
        self.counts.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_compute_pipeline(desc)
    }

    pub fn create_render_pipeline(&self, desc: &wgpu::RenderPipelineDescriptor<'_>) -> wgpu::RenderPipeline {
        self.counts.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_render_pipeline(desc)
    }

    /// A short description: adapter name, backend and device type.
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?})", self.info.name, self.info.backend, self.info.device_type)
    }
}
