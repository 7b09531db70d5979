//! Measured bathymetry: a grid of elevations read from a file (`terrain.heightmap`)
//! and interpolated bilinearly, the same f32 arithmetic as `shaders/lib/terrain.wgsl`'s
//! `heightmap_base`. docs/scenes.md says which files, axes and units.
//!
//! Samples lie on the nodes of the extent: column i at x = x₀ + i Δx with
//! Δx = extent_x / (n_x − 1), row j at z = z₀ + j Δz (row 0 at the smallest z).
//! Outside the extent the floor blends linearly, over a skirt of a quarter of the
//! extent's shorter side, from the edge's elevation to the procedural floor's
//! base depth, so there is no cliff at the border.
//!
//! No-data: a GeoTIFF's `GDAL_NODATA` value (tag 42113) and NaN cells in a
//! GeoTIFF are filled from their valid neighbours (repeated 4-neighbour means,
//! as GDAL's fill-nodata does by inverse distance); a NaN or infinity in a .npy,
//! which has no no-data convention, is an error naming the cell.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// Largest grid side: the GPU's 2-D texture limit (wgpu's default `max_texture_dimension_2d`).
pub const MAX_SIDE: usize = 8192;

/// Cells per side of a slope tile ([`Heightmap::tile_grad_bound`]).
pub const TILE_CELLS: usize = 8;

/// An elevation grid placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Heightmap {
    /// Samples along x (columns) and z (rows).
    pub nx: usize,
    pub nz: usize,
    /// Elevations y [m] (negative below the sea surface), row-major: `y[j * nx + i]`.
    pub y_m: Vec<f32>,
    pub origin_m: [f32; 2],
    /// Spacing of the samples along x and z [m].
    pub cell_m: [f32; 2],
    /// Lowest, highest and mean elevation [m].
    pub min_m: f32,
    pub max_m: f32,
    pub mean_m: f32,
    /// Largest slope of the bilinear surface |∇y| (from the steepest cell edges).
    pub grad_bound: f32,
    /// Tiles of [`TILE_CELLS`]² cells along x and z (the last of a row or column
    /// holds what remains, possibly fewer), and per tile the largest slope over it and its eight
    /// neighbours, row-major: a sphere trace that moves at most one tile's width
    /// from a point of an inner tile may step by this bound instead of the global
    /// one (`shaders/lib/terrain.wgsl`, `heightmap_slope`; level 1 of the texture).
    pub tiles: [usize; 2],
    pub tile_grad_bound: Vec<f32>,
    /// Cells that had no data and were filled.
    pub filled: usize,
}

/// Why a heightmap cannot be used (the message names the file).
pub type HeightmapError = String;

fn read_all(path: &Path) -> Result<Vec<u8>, HeightmapError> {
    crate::files::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// A 2-D float32 or float64 little-endian C-order .npy (NumPy's format 1.0–3.0).
fn read_npy(path: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), HeightmapError> {
    let bad = |m: &str| format!("{}: not a 2-D float .npy array: {m}", path.display());
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("no .npy magic"));
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
        v => return Err(bad(&format!("unknown format version {v}"))),
    };
    let header = bytes.get(start..start + header_len).and_then(|h| std::str::from_utf8(h).ok()).ok_or_else(|| bad("truncated header"))?;
    let field = |key: &str| -> Option<&str> {
        let at = header.find(&format!("'{key}'"))? + key.len() + 2;
        let rest = header[at..].trim_start().strip_prefix(':')?.trim_start();
        Some(rest)
    };
    let descr = field("descr").ok_or_else(|| bad("no descr"))?;
    let size = if descr.starts_with("'<f4'") {
        4
    } else if descr.starts_with("'<f8'") {
        8
    } else {
        return Err(bad(&format!("dtype {} (float32 or float64 little-endian needed)", descr.split(',').next().unwrap_or(""))));
    };
    if field("fortran_order").is_some_and(|v| v.starts_with("True")) {
        return Err(bad("Fortran order (save a C-order array: np.ascontiguousarray)"));
    }
    let shape = field("shape").ok_or_else(|| bad("no shape"))?;
    let shape = shape.strip_prefix('(').and_then(|s| s.split(')').next()).ok_or_else(|| bad("unreadable shape"))?;
    let dims: Vec<usize> = shape.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse::<usize>()).collect::<Result<_, _>>().map_err(|_| bad("unreadable shape"))?;
    if dims.len() != 2 {
        return Err(bad(&format!("shape {dims:?} has {} dimensions, 2 needed (rows = z, columns = x)", dims.len())));
    }
    let (nz, nx) = (dims[0], dims[1]);
    let data = &bytes[start + header_len..];
    if data.len() != nx * nz * size {
        return Err(bad(&format!("{} data bytes for shape ({nz}, {nx}) of {size}-byte floats", data.len())));
    }
    let v: Vec<f64> = if size == 4 {
        data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64).collect()
    } else {
        data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
    };
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("{}: cell (row {}, column {}) is {} (a .npy has no no-data value: fill it, or use a GeoTIFF with GDAL_NODATA)", path.display(), k / nx, k % nx, v[k]));
    }
    Ok((nx, nz, v))
}

/// A 16-bit greyscale PNG mapped linearly onto `range_m`.
fn read_png(path: &Path, bytes: &[u8], range_m: [f64; 2]) -> Result<(usize, usize, Vec<f64>), HeightmapError> {
    let bad = |m: String| format!("{}: {m}", path.display());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().map_err(|e| bad(format!("not a readable PNG: {e}")))?;
    let info = reader.info();
    if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Sixteen {
        return Err(bad(format!("a {:?} {:?}-bit PNG: a heightmap PNG must be 16-bit greyscale", info.color_type, info.bit_depth as u8)));
    }
    let (nx, nz) = (info.width as usize, info.height as usize);
    let mut buf = vec![0u8; reader.output_buffer_size().ok_or_else(|| bad("image too large".into()))?];
    reader.next_frame(&mut buf).map_err(|e| bad(format!("unreadable PNG data: {e}")))?;
    let scale = (range_m[1] - range_m[0]) / 65535.0;
    Ok((nx, nz, buf.chunks_exact(2).take(nx * nz).map(|c| range_m[0] + scale * u16::from_be_bytes([c[0], c[1]]) as f64).collect()))
}

/// A single-band GeoTIFF (any integer or float samples); no-data cells become NaN.
fn read_tiff(path: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), HeightmapError> {
    use tiff::decoder::{Decoder, DecodingResult};
    let bad = |m: String| format!("{}: {m}", path.display());
    let mut d = Decoder::new(std::io::Cursor::new(bytes)).map_err(|e| bad(format!("not a readable TIFF: {e}")))?;
    let (w, h) = d.dimensions().map_err(|e| bad(e.to_string()))?;
    let colour = d.colortype().map_err(|e| bad(e.to_string()))?;
    if !matches!(colour, tiff::ColorType::Gray(_)) {
        return Err(bad(format!("{colour:?} samples: a heightmap GeoTIFF has one band of elevations")));
    }
    let nodata = match d.find_tag(tiff::tags::Tag::GdalNodata).map_err(|e| bad(e.to_string()))? {
        Some(v) => {
            let s = v.into_string().map_err(|e| bad(format!("GDAL_NODATA: {e}")))?;
            let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(s.parse::<f64>().map_err(|_| bad(format!("GDAL_NODATA {s:?} is not a number")))?)
        }
        None => None,
    };
    let img = d.read_image().map_err(|e| bad(format!("unreadable TIFF data: {e}")))?;
    let v: Vec<f64> = match img {
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        _ => return Err(bad("unsupported sample type (64-bit integer or 16-bit float samples)".into())),
    };
    let v = v.into_iter().map(|x| if nodata.is_some_and(|n| x == n || (n.is_nan() && x.is_nan())) || !x.is_finite() { f64::NAN } else { x }).collect();
    Ok((w as usize, h as usize, v))
}

/// Fills NaN cells with the mean of their valid 4-neighbours, layer after
/// layer inward from the valid cells (each layer sees only the cells filled
/// before it, so the result does not depend on the scan order); returns how
/// many were filled, or None if every cell is NaN. Linear in the grid's size:
/// only the front of the hole is visited per layer.
fn fill_nodata(nx: usize, nz: usize, v: &mut [f64]) -> Option<usize> {
    let missing = v.iter().filter(|x| x.is_nan()).count();
    if missing == v.len() {
        return None;
    }
    let neighbours = move |k: usize| {
        let (i, j) = (k % nx, k / nx);
        [(i > 0).then(|| k - 1), (i + 1 < nx).then(|| k + 1), (j > 0).then(|| k - nx), (j + 1 < nz).then(|| k + nx)].into_iter().flatten()
    };
    let mut queued = vec![false; v.len()];
    let mut front: Vec<usize> = Vec::new();
    for k in 0..v.len() {
        if v[k].is_nan() && neighbours(k).any(|q| !v[q].is_nan()) {
            queued[k] = true;
            front.push(k);
        }
    }
    while !front.is_empty() {
        let values: Vec<f64> = front
            .iter()
            .map(|&k| {
                let (sum, n) = neighbours(k).map(|q| v[q]).filter(|x| !x.is_nan()).fold((0.0, 0), |(s, n), x| (s + x, n + 1));
                sum / n as f64
            })
            .collect();
        for (&k, &x) in front.iter().zip(&values) {
            v[k] = x;
        }
        let mut next = Vec::new();
        for &k in &front {
            for q in neighbours(k) {
                if v[q].is_nan() && !queued[q] {
                    queued[q] = true;
                    next.push(q);
                }
            }
        }
        front = next;
    }
    Some(missing)
}

impl Heightmap {
    /// Reads `path` (by its extension: .npy, .png, .tif/.tiff) and places it.
    pub fn load(path: &Path, origin_m: [f64; 2], extent_m: [f64; 2], range_m: [f64; 2]) -> Result<Self, HeightmapError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let bytes = read_all(path)?;
        let (nx, nz, mut v) = match ext.as_str() {
            "npy" => read_npy(path, &bytes)?,
            "png" => read_png(path, &bytes, range_m)?,
            "tif" | "tiff" => read_tiff(path, &bytes)?,
            _ => return Err(format!("{}: unknown heightmap format {ext:?} (.npy, .png or .tif)", path.display())),
        };
        if nx < 2 || nz < 2 || nx > MAX_SIDE || nz > MAX_SIDE {
            return Err(format!("{}: {nz} rows × {nx} columns; each side must hold 2 to {MAX_SIDE} samples", path.display()));
        }
        let filled = fill_nodata(nx, nz, &mut v).ok_or_else(|| format!("{}: every cell is no-data", path.display()))?;
        Self::from_grid(nx, nz, &v, origin_m, extent_m, filled)
            .map_err(|m| format!("{}: {m}", path.display()))
    }

    /// A heightmap from elevations `y_m` (row-major, rows along z).
    pub fn from_grid(nx: usize, nz: usize, y_m: &[f64], origin_m: [f64; 2], extent_m: [f64; 2], filled: usize) -> Result<Self, String> {
        assert_eq!(y_m.len(), nx * nz);
        if let Some(k) = y_m.iter().position(|y| !(-11_000.0..=1_000.0).contains(y)) {
            return Err(format!("elevation {} m at row {}, column {} is outside -11000 … 1000 m (metres, negative below the sea surface)", y_m[k], k / nx, k % nx));
        }
        let y: Vec<f32> = y_m.iter().map(|&y| y as f32).collect();
        let cell_m = [(extent_m[0] / (nx - 1) as f64) as f32, (extent_m[1] / (nz - 1) as f64) as f32];
        // Within a cell the bilinear surface's ∂y/∂x lies between its two x edges'
        // differences (and ∂y/∂z between its z edges'): |∇y| ≤ the steepest of each.
        let tiles = [(nx - 1).div_ceil(TILE_CELLS).max(1), (nz - 1).div_ceil(TILE_CELLS).max(1)];
        let mut raw = vec![0.0f32; tiles[0] * tiles[1]];
        let (mut gx, mut gz) = (0.0f32, 0.0f32);
        for j in 0..nz - 1 {
            for i in 0..nx - 1 {
                let at = |a: usize, b: usize| y[b * nx + a];
                let cx = (at(i + 1, j) - at(i, j)).abs().max((at(i + 1, j + 1) - at(i, j + 1)).abs()) / cell_m[0];
                let cz = (at(i, j + 1) - at(i, j)).abs().max((at(i + 1, j + 1) - at(i + 1, j)).abs()) / cell_m[1];
                gx = gx.max(cx);
                gz = gz.max(cz);
                let t = &mut raw[(j / TILE_CELLS) * tiles[0] + i / TILE_CELLS];
                *t = t.max((cx * cx + cz * cz).sqrt());
            }
        }
        let mut tile_grad_bound = vec![0.0f32; raw.len()];
        for b in 0..tiles[1] {
            for a in 0..tiles[0] {
                let mut g = 0.0f32;
                for bb in b.saturating_sub(1)..(b + 2).min(tiles[1]) {
                    for aa in a.saturating_sub(1)..(a + 2).min(tiles[0]) {
                        g = g.max(raw[bb * tiles[0] + aa]);
                    }
                }
                // Rounding: the shader's bilinear f32 differences may exceed these by an ulp.
                tile_grad_bound[b * tiles[0] + a] = g * (1.0 + 1e-5);
            }
        }
        let min_m = y.iter().copied().fold(f32::INFINITY, f32::min);
        let max_m = y.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let mean_m = (y_m.iter().sum::<f64>() / y_m.len() as f64) as f32;
        Ok(Self { nx, nz, y_m: y, origin_m: [origin_m[0] as f32, origin_m[1] as f32], cell_m, min_m, max_m, mean_m, grad_bound: (gx * gx + gz * gz).sqrt(), tiles, tile_grad_bound, filled })
    }

    /// Side of the skirt outside the extent over which the floor returns to the base depth [m].
    pub fn skirt_m(&self) -> f32 {
        0.25 * (self.cell_m[0] * (self.nx - 1) as f32).min(self.cell_m[1] * (self.nz - 1) as f32)
    }

    /// Bilinear elevation at (x, z), clamped to the extent [m] — the shader's `heightmap_base`
    /// before the skirt, in the same f32 operations.
    pub fn inside(&self, x: f32, z: f32) -> f32 {
        let u = ((x - self.origin_m[0]) / self.cell_m[0]).clamp(0.0, (self.nx - 1) as f32);
        let v = ((z - self.origin_m[1]) / self.cell_m[1]).clamp(0.0, (self.nz - 1) as f32);
        let (i0, j0) = ((u.floor() as usize).min(self.nx - 2), (v.floor() as usize).min(self.nz - 2));
        let (fu, fv) = (u - i0 as f32, v - j0 as f32);
        let at = |i: usize, j: usize| self.y_m[j * self.nx + i];
        let a = at(i0, j0) + (at(i0 + 1, j0) - at(i0, j0)) * fu;
        let b = at(i0, j0 + 1) + (at(i0 + 1, j0 + 1) - at(i0, j0 + 1)) * fu;
        a + (b - a) * fv
    }

    /// The elevation at (x, z) [m]: bilinear inside, blending to `base_m` across the skirt outside.
    pub fn height(&self, x: f32, z: f32, base_m: f32) -> f32 {
        let hi = [self.origin_m[0] + self.cell_m[0] * (self.nx - 1) as f32, self.origin_m[1] + self.cell_m[1] * (self.nz - 1) as f32];
        let dx = (self.origin_m[0] - x).max(x - hi[0]).max(0.0);
        let dz = (self.origin_m[1] - z).max(z - hi[1]).max(0.0);
        let w = ((dx * dx + dz * dz).sqrt() / self.skirt_m()).min(1.0);
        let h = self.inside(x, z);
        h + (base_m - h) * w
    }

    /// The slope bound a sphere trace may use at (x, z) while it moves at most
    /// `.1` metres horizontally: an inner tile's neighbourhood bound, or
    /// elsewhere (edge tiles, outside the extent: the skirt) the global bound
    /// with no limit. The shader's `heightmap_slope` in the same arithmetic.
    pub fn slope_bound_at(&self, x: f32, z: f32, base_m: f32) -> (f32, f32) {
        let u = (x - self.origin_m[0]) / self.cell_m[0];
        let v = (z - self.origin_m[1]) / self.cell_m[1];
        let global = (self.grad_bound_with_skirt(base_m), f32::INFINITY);
        if !(u >= 0.0 && v >= 0.0 && u <= (self.nx - 1) as f32 && v <= (self.nz - 1) as f32) {
            return global;
        }
        let a = ((u / TILE_CELLS as f32) as usize).min(self.tiles[0] - 1);
        let b = ((v / TILE_CELLS as f32) as usize).min(self.tiles[1] - 1);
        // Inner: a step of one tile's width from it stays within full tiles of the grid.
        let full = [(self.nx - 1) / TILE_CELLS, (self.nz - 1) / TILE_CELLS];
        if a == 0 || b == 0 || a + 2 > full[0] || b + 2 > full[1] {
            return global;
        }
        (self.tile_grad_bound[b * self.tiles[0] + a], TILE_CELLS as f32 * self.cell_m[0].min(self.cell_m[1]))
    }

    /// Slope bound of [`Self::height`] with the skirt's ramp toward `base_m`.
    pub fn grad_bound_with_skirt(&self, base_m: f32) -> f32 {
        self.grad_bound + (self.max_m - base_m).abs().max((self.min_m - base_m).abs()) / self.skirt_m()
    }
}

/// Heightmaps already read, by path and stamp (modification time and size, or
/// the registration in [`crate::files`]) and placement: a scene
/// change that keeps the file (a slider in the viewer) does not read it again.
type CacheKey = (PathBuf, crate::files::Stamp, [u64; 6]);

fn cache() -> &'static Mutex<HashMap<CacheKey, Arc<Heightmap>>> {
    static CACHE: OnceLock<Mutex<HashMap<CacheKey, Arc<Heightmap>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// [`Heightmap::load`] through a cache of the last few files.
pub fn load_cached(path: &Path, origin_m: [f64; 2], extent_m: [f64; 2], range_m: [f64; 2]) -> Result<Arc<Heightmap>, HeightmapError> {
    if path.is_dir() {
        return Err(format!("{}: is a folder, not a heightmap file", path.display()));
    }
    let stamp = crate::files::stamp(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let placement = [origin_m[0], origin_m[1], extent_m[0], extent_m[1], range_m[0], range_m[1]].map(f64::to_bits);
    let key = (path.to_path_buf(), stamp, placement);
    if let Some(h) = cache().lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(h.clone());
    }
    let h = Arc::new(Heightmap::load(path, origin_m, extent_m, range_m)?);
    let mut c = cache().lock().unwrap_or_else(|e| e.into_inner());
    if c.len() >= 4 {
        c.clear();
    }
    c.insert(key, h.clone());
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_slope_bounds_hold_within_a_tile_step_and_are_tighter_where_the_floor_is_gentle() {
        // A gentle plain (slope ≤ 0.05) with a steep ridge (slope up to ~3) along x = 20 m,
        // cells 0.5 × 0.7 m; ridges of tiles of every kind. For random points p and
        // points q at most the returned distance away horizontally, the bilinear
        // surface changes by at most bound · |q − p|.
        let (nx, nz) = (97, 81);
        let y: Vec<f64> = (0..nz)
            .flat_map(|j| (0..nx).map(move |i| (i as f64 * 0.5, j as f64 * 0.7)))
            .map(|(x, z)| -12.0 + 0.05 * (z * 0.9).sin() + 1.5 * (-(x - 20.0f64).powi(2) / 0.5).exp() * (1.0 + 0.3 * (z * 2.1).sin()))
            .collect();
        let h = Heightmap::from_grid(nx, nz, &y, [-3.0, 2.0], [48.0, 56.0], 0).unwrap();
        assert_eq!(h.tiles, [12, 10]);
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut inner, mut worst) = (0, 0.0f64);
        for _ in 0..20000 {
            let (x, z) = (-3.0 + 48.0 * rnd(), 2.0 + 56.0 * rnd());
            let (g, reach) = h.slope_bound_at(x as f32, z as f32, -12.0);
            let r = if reach.is_finite() { inner += 1; reach as f64 * rnd() } else { 3.0 * rnd() };
            let a = std::f64::consts::TAU * rnd();
            let (qx, qz) = (x + r * a.cos(), z + r * a.sin());
            let dy = (h.height(qx as f32, qz as f32, -12.0) - h.height(x as f32, z as f32, -12.0)).abs() as f64;
            worst = worst.max(dy / (g as f64 * r + 1e-6));
        }
        assert!(inner > 10000, "{inner} points in inner tiles");
        assert!(worst <= 1.0, "the surface rose {worst}× faster than its bound");
        // On the plain, far from the ridge, the bound is the plain's, not the ridge's.
        let (plain, _) = h.slope_bound_at(35.0, 30.0, -12.0);
        assert!(plain < 0.1 && h.grad_bound > 1.5, "plain {plain}, global {}", h.grad_bound);
        // Near the ridge the tile bound is the ridge's steepness.
        let (ridge, _) = h.slope_bound_at(19.0, 30.0, -12.0);
        assert!(ridge > 0.9 * h.grad_bound, "ridge {ridge}, global {}", h.grad_bound);
        // A grid whose sides are no multiple of 8 cells (99 and 84: a short last
        // tile) lying 21 m below the base depth the skirt ramps to: from no inner
        // tile may a step reach the skirt.
        let (nx, nz) = (100, 85);
        let y: Vec<f64> = (0..nz).flat_map(|j| (0..nx).map(move |i| -30.0 + 0.01 * (i as f64 * 0.3).sin() + 0.01 * j as f64 * 0.02)).collect();
        let h = Heightmap::from_grid(nx, nz, &y, [0.0, 0.0], [49.5, 42.0], 0).unwrap();
        assert_eq!(h.tiles, [13, 11]);
        let mut worst = 0.0f64;
        for _ in 0..20000 {
            let (x, z) = (49.5 * rnd(), 42.0 * rnd());
            let (g, reach) = h.slope_bound_at(x as f32, z as f32, -9.0);
            let r = if reach.is_finite() { reach as f64 * rnd() } else { 3.0 * rnd() };
            let a = std::f64::consts::TAU * rnd();
            let dy = (h.height((x + r * a.cos()) as f32, (z + r * a.sin()) as f32, -9.0) - h.height(x as f32, z as f32, -9.0)).abs() as f64;
            worst = worst.max(dy / (g as f64 * r + 1e-6));
        }
        assert!(worst <= 1.0, "short last tiles: the surface rose {worst}× faster than its bound");
    }

    #[test]
    fn bilinear_is_exact_on_a_plane_and_skirts_to_the_base() {
        let (nx, nz) = (5, 4);
        let y: Vec<f64> = (0..nz).flat_map(|j| (0..nx).map(move |i| -10.0 + 0.5 * i as f64 - 0.25 * j as f64)).collect();
        let h = Heightmap::from_grid(nx, nz, &y, [-2.0, 3.0], [8.0, 6.0], 0).unwrap();
        assert_eq!(h.cell_m, [2.0, 2.0]);
        for (x, z) in [(-2.0, 3.0), (1.3, 4.7), (6.0, 9.0), (0.01, 8.99)] {
            let want = -10.0 + 0.5 * (x + 2.0) / 2.0 - 0.25 * (z - 3.0) / 2.0;
            assert!((h.height(x, z, -20.0) - want).abs() < 1e-5, "plane at ({x}, {z})");
        }
        assert!((h.grad_bound - (0.25f32.powi(2) + 0.125f32.powi(2)).sqrt()).abs() < 1e-6);
        // Beyond the skirt (a quarter of the 6 m side) the base depth.
        assert_eq!(h.height(20.0, 5.0, -20.0), -20.0);
        let edge = h.inside(6.0, 5.0);
        let mid = h.height(6.75, 5.0, -20.0);
        assert!((mid - (edge + (-20.0 - edge) * 0.5)).abs() < 1e-5, "half way across the skirt");
    }

    #[test]
    fn nodata_is_filled_from_neighbours() {
        let mut v = vec![1.0, f64::NAN, 3.0, f64::NAN, f64::NAN, f64::NAN, 7.0, f64::NAN, 9.0];
        assert_eq!(fill_nodata(3, 3, &mut v), Some(5));
        assert_eq!(v[1], 2.0);
        assert!(v.iter().all(|x| x.is_finite()));
        assert!((v[4] - 5.0).abs() < 1e-12, "the centre from its four filled neighbours");
        assert_eq!(fill_nodata(2, 1, &mut [f64::NAN, f64::NAN]), None);
        // A hole of 900² cells in a 1000² tilted plane: every cell filled, and
        // (means of neighbours) within the valid cells' range.
        let n = 1000;
        let mut v: Vec<f64> = (0..n * n).map(|k| if (50..950).contains(&(k % n)) && (50..950).contains(&(k / n)) { f64::NAN } else { -10.0 + 0.001 * (k % n) as f64 + 0.002 * (k / n) as f64 }).collect();
        assert_eq!(fill_nodata(n, n, &mut v), Some(900 * 900));
        assert!(v.iter().all(|x| (-10.0..=-10.0 + 0.003 * n as f64).contains(x)));
    }
}
