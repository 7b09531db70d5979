//! GPU timings of passes with timestamp queries (when the adapter has them).

use crate::context::{GpuContext, GpuError};

/// Up to `capacity` named scopes, each a pair of timestamps.
pub struct GpuTimer {
    set: Option<wgpu::QuerySet>,
    resolve: Option<wgpu::Buffer>,
    read: Option<wgpu::Buffer>,
    names: Vec<&'static str>,
    capacity: u32,
    period_ns: f64,
}

impl GpuTimer {
    pub fn new(ctx: &GpuContext, capacity: u32) -> Self {
        if !ctx.timestamps {
            return Self { set: None, resolve: None, read: None, names: Vec::new(), capacity, period_ns: 0.0 };
        }
        let count = 2 * capacity;
        let set = ctx.create_query_set(&wgpu::QuerySetDescriptor { label: Some("pass timings"), ty: wgpu::QueryType::Timestamp, count });
        let size = count as u64 * 8;
        let resolve = ctx.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = ctx.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp read"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self { set: Some(set), resolve: Some(resolve), read: Some(read), names: Vec::new(), capacity, period_ns: ctx.queue.get_timestamp_period() as f64 }
    }

    pub fn enabled(&self) -> bool {
        self.set.is_some()
    }

    pub fn query_set(&self) -> Option<&wgpu::QuerySet> {
        self.set.as_ref()
    }

    /// Timestamp writes for a compute pass named `name` (None when disabled or full).
    pub fn compute_scope(&mut self, name: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let (i, query_set) = self.reserve(name)?;
        Some(wgpu::ComputePassTimestampWrites { query_set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    /// Reserves a scope `name` that spans several passes: returns its pair
    /// index i (timestamps 2i and 2i + 1) and the query set.
    pub fn reserve(&mut self, name: &'static str) -> Option<(u32, &wgpu::QuerySet)> {
        let set = self.set.as_ref()?;
        if self.names.len() as u32 >= self.capacity {
            return None;
        }
        let i = self.names.len() as u32;
        self.names.push(name);
        Some((i, set))
    }

    /// Timestamp writes for a render pass named `name`.
    pub fn render_scope(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let (i, query_set) = self.reserve(name)?;
        Some(wgpu::RenderPassTimestampWrites { query_set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    /// Resolves the queries into the readback buffer (call before `finish`).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        if let (Some(set), Some(resolve), Some(read)) = (&self.set, &self.resolve, &self.read) {
            let n = self.names.len() as u32 * 2;
            if n > 0 {
                enc.resolve_query_set(set, 0..n, resolve, 0);
                enc.copy_buffer_to_buffer(resolve, 0, read, 0, n as u64 * 8);
            }
        }
    }

    /// (name, milliseconds) of every scope, after the work completed; clears the scopes.
    pub fn read(&mut self, ctx: &GpuContext) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let Some(read) = &self.read else { return Ok(Vec::new()) };
        if self.names.is_empty() {
            return Ok(Vec::new());
        }
        let bytes = crate::readback::read_buffer(ctx, read)?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        let out = self
            .names
            .iter()
            .enumerate()
            .map(|(i, n)| (*n, ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * self.period_ns * 1e-6))
            .collect();
        self.names.clear();
        Ok(out)
    }
}
