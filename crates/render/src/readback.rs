//! Copying GPU results back to the CPU (tests, CLI `--gpu`, screenshots).

use crate::context::{GpuContext, GpuError};

/// Maps `buffer` (MAP_READ) after all submitted work and returns its bytes
/// (natively: waits for the device; see [`read_buffer_async`]).
pub fn read_buffer(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let mapping = map_read(buffer);
    ctx.wait()?;
    #[cfg_attr(target_arch = "wasm32", allow(unused_mut))]
    let mut done = mapping.take();
    // On a device that several threads use, another thread's poll can collect
    // this mapping's callback and run it a moment after our wait returns: poll
    // again until it has (bounded; the device has finished our work already).
    #[cfg(not(target_arch = "wasm32"))]
    for _ in 0..10_000 {
        if done.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
        ctx.wait()?;
        done = mapping.take();
    }
    done.ok_or_else(|| GpuError::Readback("the mapping was not done after the device finished".into()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
    let bytes = buffer.slice(..).get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// [`read_buffer`] without blocking: the bytes once the GPU has mapped the
/// buffer (the device is polled without waiting each time the future is polled).
pub async fn read_buffer_async(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let mapping = map_read(buffer);
    let poll = PollingDevice { device: &ctx.device, inner: mapping };
    poll.await.map_err(|e| GpuError::Readback(e.to_string()))?;
    let bytes = buffer.slice(..).get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// The result of a buffer mapping, delivered by wgpu's callback.
struct Mapping {
    state: std::sync::Arc<std::sync::Mutex<(Option<Result<(), wgpu::BufferAsyncError>>, Option<std::task::Waker>)>>,
}

impl Mapping {
    /// The result if the callback has run.
    fn take(&self) -> Option<Result<(), wgpu::BufferAsyncError>> {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).0.take()
    }
}

impl std::future::Future for Mapping {
    type Output = Result<(), wgpu::BufferAsyncError>;
    fn poll(self: std::pin::Pin<&mut Self>, cx: &mut std::task::Context<'_>) -> std::task::Poll<Self::Output> {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        match s.0.take() {
            Some(r) => std::task::Poll::Ready(r),
            None => {
                s.1 = Some(cx.waker().clone());
                std::task::Poll::Pending
            }
        }
    }
}

fn map_read(buffer: &wgpu::Buffer) -> Mapping {
    let state = std::sync::Arc::new(std::sync::Mutex::new((None, None::<std::task::Waker>)));
    let s = state.clone();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let mut g = s.lock().unwrap_or_else(|e| e.into_inner());
        g.0 = Some(r);
        if let Some(w) = g.1.take() {
            w.wake();
        }
    });
    Mapping { state }
}

/// Polls the device (without waiting) whenever the inner future is polled, so
/// that native mappings make progress under any executor.
struct PollingDevice<'a, F> {
    device: &'a wgpu::Device,
    inner: F,
}

impl<F: std::future::Future + Unpin> std::future::Future for PollingDevice<'_, F> {
    type Output = F::Output;
    fn poll(mut self: std::pin::Pin<&mut Self>, cx: &mut std::task::Context<'_>) -> std::task::Poll<Self::Output> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        let r = std::pin::Pin::new(&mut self.inner).poll(cx);
        // Natively nothing else would wake us: ask to be polled again. In a browser the
        // mapping's callback wakes the task; waking ourselves would starve the page's
        // event loop, so that the callback never came.
        #[cfg(not(target_arch = "wasm32"))]
        if r.is_pending() {
            cx.waker().wake_by_ref();
        }
        r
    }
}

/// The bytes of a GPU-only (`COPY_SRC`) buffer, through a staging copy.
pub fn read_device_buffer(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let staging = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("readback staging"), size: buffer.size(), usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback copy") });
    enc.copy_buffer_to_buffer(buffer, 0, &staging, 0, buffer.size());
    ctx.queue.submit([enc.finish()]);
    read_buffer(ctx, &staging)
}

/// Reads a 2-D `Rgba32Float` texture as rows of texels.
pub fn read_rgba32f_texture(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<[f32; 4]>, GpuError> {
    let bytes = read_texel_rows(ctx, texture, 0, 0, 16)?;
    Ok(bytes.chunks_exact(16).map(|c| std::array::from_fn(|k| f32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]]))).collect())
}

/// Reads a 2-D `Rgba8Unorm`/`Bgra8Unorm`-sized (4-byte) texture as rows of texels.
pub fn read_rgba8_texture(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<[u8; 4]>, GpuError> {
    let bytes = read_texel_rows(ctx, texture, 0, 0, 4)?;
    Ok(bytes.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect())
}

/// IEEE 754 half → f32.
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = ((h >> 15) & 1) as u32;
    let exp = ((h >> 10) & 0x1f) as u32;
    let frac = (h & 0x3ff) as u32;
    let bits = match (exp, frac) {
        (0, 0) => sign << 31,
        (0, f) => {
            // subnormal: renormalise
            let mut e = 127 - 15 + 1;
            let mut f = f;
            while f & 0x400 == 0 {
                f <<= 1;
                e -= 1;
            }
            (sign << 31) | ((e as u32) << 23) | ((f & 0x3ff) << 13)
        }
        (31, f) => (sign << 31) | (0xff << 23) | (f << 13),
        (e, f) => (sign << 31) | ((e + 127 - 15) << 23) | (f << 13),
    };
    f32::from_bits(bits)
}

/// Reads a 2-D single-channel `R16Float` texture (the caustics map) as f32, row-major.
pub fn read_r16f_texture(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<f32>, GpuError> {
    read_r16f_level(ctx, texture, 0)
}

/// The same for mip level `level`.
pub fn read_r16f_level(ctx: &GpuContext, texture: &wgpu::Texture, level: u32) -> Result<Vec<f32>, GpuError> {
    read_r16f_at(ctx, texture, level, 0)
}

/// Mip level `level` of array layer `layer` of a single-channel `R16Float`
/// or `R32Float` texture as f32, row-major.
pub fn read_r_at(ctx: &GpuContext, texture: &wgpu::Texture, level: u32, layer: u32) -> Result<Vec<f32>, GpuError> {
    match texture.format() {
        wgpu::TextureFormat::R16Float => read_r16f_at(ctx, texture, level, layer),
        wgpu::TextureFormat::R32Float => {
            let bytes = read_texel_rows(ctx, texture, level, layer, 4)?;
            Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
        }
        f => Err(GpuError::Readback(format!("read_r_at: unsupported format {f:?}"))),
    }
}

/// The bytes of one mip level and layer, rows unpadded.
fn read_texel_rows(ctx: &GpuContext, texture: &wgpu::Texture, level: u32, layer: u32, texel_bytes: u64) -> Result<Vec<u8>, GpuError> {
    let staged = stage_texel_rows(ctx, texture, level, layer, texel_bytes)?;
    let bytes = read_buffer(ctx, &staged.buffer)?;
    Ok(staged.unpad(&bytes))
}

/// A level and layer of a texture copied into a mappable buffer, rows padded to wgpu's alignment.
struct Staged {
    buffer: wgpu::Buffer,
    unpadded: usize,
    padded: usize,
}

impl Staged {
    fn unpad(&self, bytes: &[u8]) -> Vec<u8> {
        bytes.chunks_exact(self.padded).flat_map(|row| row[..self.unpadded].iter().copied()).collect()
    }
}

/// Records and submits the copy of one mip level and layer into a new mappable buffer.
fn stage_texel_rows(ctx: &GpuContext, texture: &wgpu::Texture, level: u32, layer: u32, texel_bytes: u64) -> Result<Staged, GpuError> {
    if level >= texture.mip_level_count() || layer >= texture.depth_or_array_layers() {
        return Err(GpuError::Readback(format!(
            "mip level {level} / layer {layer} of a texture with {} levels and {} layers (allowed: level 0..={}, layer 0..={})",
            texture.mip_level_count(),
            texture.depth_or_array_layers(),
            texture.mip_level_count() - 1,
            texture.depth_or_array_layers() - 1
        )));
    }
    let (w, h) = ((texture.width() >> level).max(1), (texture.height() >> level).max(1));
    let unpadded = w as u64 * texel_bytes;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
    let padded = unpadded.div_ceil(align) * align;
    let buffer = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("texture readback"), size: padded * h as u64, usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo { texture, mip_level: level, origin: wgpu::Origin3d { x: 0, y: 0, z: layer }, aspect: wgpu::TextureAspect::All },
        wgpu::TexelCopyBufferInfo { buffer: &buffer, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded as u32), rows_per_image: Some(h) } },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
    ctx.queue.submit([enc.finish()]);
    Ok(Staged { buffer, unpadded: unpadded as usize, padded: padded as usize })
}

/// [`read_rgba8_texture`] without blocking (a browser page): the copy is
/// submitted now, the bytes (RGBA rows, 4 per texel) arrive when the GPU has mapped them.
pub fn read_rgba8_texture_async(ctx: &std::sync::Arc<GpuContext>, texture: &wgpu::Texture) -> Result<impl std::future::Future<Output = Result<Vec<u8>, GpuError>> + 'static, GpuError> {
    let staged = stage_texel_rows(ctx, texture, 0, 0, 4)?;
    let ctx = ctx.clone();
    Ok(async move {
        let bytes = read_buffer_async(&ctx, &staged.buffer).await?;
        Ok(staged.unpad(&bytes))
    })
}

/// The same for mip level `level` of array layer `layer`.
pub fn read_r16f_at(ctx: &GpuContext, texture: &wgpu::Texture, level: u32, layer: u32) -> Result<Vec<f32>, GpuError> {
    let bytes = read_texel_rows(ctx, texture, level, layer, 2)?;
    Ok(bytes.chunks_exact(2).map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect())
}

#[cfg(test)]
mod tests {
    #[test]
    fn half_floats_convert() {
        for (h, f) in [(0x3c00u16, 1.0f32), (0xc000, -2.0), (0x3555, 0.333_251_95), (0x0001, 5.960_464_5e-8), (0x7bff, 65504.0), (0, 0.0)] {
            assert_eq!(super::f16_to_f32(h), f, "{h:#x}");
        }
    }
}
