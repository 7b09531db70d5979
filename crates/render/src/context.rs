//! The device and queue, created headless.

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

/// One adapter, device and queue.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether timestamp queries (also inside passes) are enabled.
    pub timestamps: bool,
}

impl GpuContext {
    /// A device without a window. Requests timestamp queries when offered.
    pub fn new_headless() -> Result<Arc<Self>, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle().with_env());
        Self::from_instance(&instance, None)
    }

    /// A device that can present to `target` (a window), and the surface.
    pub fn with_surface(target: impl Into<wgpu::SurfaceTarget<'static>>) -> Result<(Arc<Self>, wgpu::Surface<'static>), GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle().with_env());
        let surface = instance.create_surface(target).map_err(|e| GpuError::NoAdapter(format!("cannot create a window surface: {e}")))?;
        let ctx = Self::from_instance(&instance, Some(&surface))?;
        Ok((ctx, surface))
    }

    fn from_instance(instance: &wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Arc<Self>, GpuError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES | wgpu::Features::FLOAT32_FILTERABLE;
        let features = adapter.features() & wanted;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("undersea"),
            required_features: features,
            required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoDevice { adapter: info.name.clone(), message: e.to_string() })?;
        Ok(Arc::new(Self { timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY), adapter, device, queue, info }))
    }

    /// Runs `f` inside a validation error scope; a validation error becomes [`GpuError::Validation`].
    pub fn checked<T>(&self, context: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        match pollster::block_on(scope.pop()) {
            None => Ok(out),
            Some(e) => Err(GpuError::Validation { context: context.to_string(), message: e.to_string() }),
        }
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely()).map(|_| ()).map_err(|e| GpuError::Readback(e.to_string()))
    }

    /// A short description: adapter name, backend and device type.
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?})", self.info.name, self.info.backend, self.info.device_type)
    }
}
