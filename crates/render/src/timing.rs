//! GPU timings of passes with timestamp queries (when the adapter has them),
//! collected when the GPU has finished: a frame reads the newest timings that
//! are ready instead of waiting for its own (a ring of read-back buffers, so
//! the viewer's timings arrive a frame or two late and nothing blocks).

use std::sync::{Arc, Mutex};

use crate::context::{GpuContext, GpuError};

/// Read-back buffers in flight at once; a frame whose buffer would still be
/// busy goes untimed.
const SLOTS: usize = 3;

#[derive(Debug)]
enum SlotState {
    /// Free for the next frame's timestamps.
    Free,
    /// Written by a recorded frame, not yet submitted.
    Recorded,
    /// Submitted and mapping; the callback sets the result.
    Mapping,
    Mapped(Result<(), wgpu::BufferAsyncError>),
}

struct Slot {
    read: wgpu::Buffer,
    names: Vec<&'static str>,
    /// Which frame wrote it (newest wins).
    frame: u64,
    state: Arc<Mutex<SlotState>>,
}

struct Queries {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    slots: Vec<Slot>,
}

/// Up to `capacity` named scopes, each a pair of timestamps.
pub struct GpuTimer {
    queries: Option<Queries>,
    names: Vec<&'static str>,
    capacity: u32,
    period_ns: f64,
    frame: u64,
    newest: (u64, Vec<(&'static str, f64)>),
}

impl GpuTimer {
    pub fn new(ctx: &GpuContext, capacity: u32) -> Self {
        let period_ns = ctx.queue.get_timestamp_period() as f64;
        let empty = |queries| Self { queries, names: Vec::new(), capacity, period_ns, frame: 0, newest: (0, Vec::new()) };
        if !ctx.timestamps {
            return empty(None);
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
        let slots = (0..SLOTS)
            .map(|_| Slot {
                read: ctx.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamp read"),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
                names: Vec::new(),
                frame: 0,
                state: Arc::new(Mutex::new(SlotState::Free)),
            })
            .collect();
        empty(Some(Queries { set, resolve, slots }))
    }

    pub fn enabled(&self) -> bool {
        self.queries.is_some()
    }

    pub fn query_set(&self) -> Option<&wgpu::QuerySet> {
        self.queries.as_ref().map(|q| &q.set)
    }

    /// Timestamp writes for a compute pass named `name` (None when disabled or full).
    pub fn compute_scope(&mut self, name: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let (i, query_set) = self.reserve(name)?;
        Some(wgpu::ComputePassTimestampWrites { query_set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    /// Reserves a scope `name` that spans several passes: returns its pair
    /// index i (timestamps 2i and 2i + 1) and the query set.
    pub fn reserve(&mut self, name: &'static str) -> Option<(u32, &wgpu::QuerySet)> {
        let q = self.queries.as_ref()?;
        if self.names.len() as u32 >= self.capacity {
            return None;
        }
        let i = self.names.len() as u32;
        self.names.push(name);
        Some((i, &q.set))
    }

    /// Timestamp writes for a render pass named `name`.
    pub fn render_scope(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let (i, query_set) = self.reserve(name)?;
        Some(wgpu::RenderPassTimestampWrites { query_set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    /// Resolves this frame's queries into a free read-back buffer (call before
    /// `finish`, then [`Self::submitted`] after the submit). With none free the
    /// frame goes untimed.
    pub fn resolve(&mut self, enc: &mut wgpu::CommandEncoder) {
        let names = std::mem::take(&mut self.names);
        let Some(q) = &mut self.queries else { return };
        if names.is_empty() {
            return;
        }
        let Some(slot) = q.slots.iter_mut().find(|s| matches!(*lock(&s.state), SlotState::Free)) else { return };
        let n = names.len() as u32 * 2;
        enc.resolve_query_set(&q.set, 0..n, &q.resolve, 0);
        enc.copy_buffer_to_buffer(&q.resolve, 0, &slot.read, 0, n as u64 * 8);
        self.frame += 1;
        (slot.names, slot.frame) = (names, self.frame);
        *lock(&slot.state) = SlotState::Recorded;
    }

    /// Starts reading back the timestamps of the frame just submitted.
    pub fn submitted(&mut self) {
        let Some(q) = &self.queries else { return };
        for slot in &q.slots {
            let mut state = lock(&slot.state);
            if matches!(*state, SlotState::Recorded) {
                *state = SlotState::Mapping;
                drop(state);
                let s = slot.state.clone();
                slot.read.slice(..).map_async(wgpu::MapMode::Read, move |r| *lock(&s) = SlotState::Mapped(r));
            }
        }
    }

    /// (name, milliseconds) of every scope of the newest frame the GPU has
    /// finished (empty before the first); polls the device without waiting.
    pub fn collect(&mut self, ctx: &GpuContext) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let Some(q) = &mut self.queries else { return Ok(Vec::new()) };
        let _ = ctx.device.poll(wgpu::PollType::Poll);
        for slot in &mut q.slots {
            let mapped = match &*lock(&slot.state) {
                SlotState::Mapped(r) => Some(r.clone()),
                _ => None,
            };
            let Some(result) = mapped else { continue };
            result.map_err(|e| GpuError::Readback(format!("timestamps: {e}")))?;
            let ticks: Vec<u64> = {
                let range = slot.read.slice(..).get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?;
                bytemuck::cast_slice(&range).to_vec()
            };
            slot.read.unmap();
            *lock(&slot.state) = SlotState::Free;
            if slot.frame > self.newest.0 {
                let ms = slot.names.iter().enumerate().map(|(i, n)| (*n, ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * self.period_ns * 1e-6)).collect();
                self.newest = (slot.frame, ms);
            }
        }
        Ok(self.newest.1.clone())
    }

    /// The timings of everything submitted so far (waits for the device).
    pub fn read(&mut self, ctx: &GpuContext) -> Result<Vec<(&'static str, f64)>, GpuError> {
        ctx.wait()?;
        self.collect(ctx)
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
