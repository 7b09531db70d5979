//! Textures of mesh objects (base colour; metallic-roughness and normal data): the decoded image (PNG or JPEG, the
//! two formats glTF 2.0 allows without extensions) as 8-bit sRGB, its mip
//! chain (box averages in linear light, 3 taps along an odd side), the glTF sampler's wrap modes,
//! and bilinear reads. The real-time renderer reads the same levels from the
//! objects buffer (`lib/objects.wgsl`, trilinear by the pixel's footprint); the
//! reference path tracer reads level 0 bilinearly (its samples over a pixel
//! do the filtering).

/// The largest level 0 kept [texels per side]: a larger image is halved
/// (as the mip levels are) until it fits, so that the objects buffer holds it.
pub const MAX_TEXTURE_SIZE: u32 = 2048;

/// A glTF sampler's wrap mode along one axis (`WRAP_S`, `WRAP_T`; OBJ: repeat).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    Repeat = 0,
    ClampToEdge = 1,
    MirroredRepeat = 2,
}

impl Wrap {
    /// Texel index `i` of a row of `n` under this mode.
    pub fn index(self, i: i64, n: i64) -> i64 {
        match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::ClampToEdge => i.clamp(0, n - 1),
            Wrap::MirroredRepeat => {
                let m = i.rem_euclid(2 * n);
                if m >= n {
                    2 * n - 1 - m
                } else {
                    m
                }
            }
        }
    }
}

/// One mip level: 8-bit sRGB texels, row-major from the top-left (glTF's UV
/// origin), and their 8-bit alpha (linear coverage; empty: opaque).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[u8; 3]>,
    pub alpha: Vec<u8>,
}

/// A texture with its mip chain down to 1 × 1: a base colour (sRGB-encoded
/// texels) or data (`linear`: a metallic-roughness or normal texture, each
/// texel's bytes the values × 255).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub wrap: [Wrap; 2],
    pub levels: Vec<Level>,
    pub linear: bool,
}

/// The sRGB decoding of an 8-bit value.
pub fn srgb_decode(v: u8) -> f64 {
    undersea_optics::colour::srgb_decode(v as f64 / 255.0)
}

fn encode(linear: f64) -> u8 {
    (undersea_optics::colour::srgb_encode(linear) * 255.0).round().clamp(0.0, 255.0) as u8
}

/// A texel byte's value: sRGB-decoded for a colour, v / 255 for data.
fn value(v: u8, linear: bool) -> f64 {
    if linear {
        v as f64 / 255.0
    } else {
        srgb_decode(v)
    }
}

/// The byte of a value (the inverse of [`value`], rounded).
fn byte(x: f64, linear: bool) -> u8 {
    if linear {
        (x * 255.0).round().clamp(0.0, 255.0) as u8
    } else {
        encode(x)
    }
}

/// The weights of the texels of a row of `n` that output texel `i` of the
/// next level (`max(1, n / 2)` wide) averages: 2 taps of ½ for even n, for odd
/// n the 3 taps (m − i, m, i + 1) / n with m = (n − 1) / 2, so that every texel
/// counts and each level keeps the mean of the one below (a box filter over
/// each output texel's footprint of n / (n / 2) input texels).
fn taps(n: u32, i: u32) -> Vec<(u32, f64)> {
    if n == 1 {
        vec![(0, 1.0)]
    } else if n % 2 == 0 {
        vec![(2 * i, 0.5), (2 * i + 1, 0.5)]
    } else {
        let (m, nf) = ((n - 1) / 2, n as f64);
        vec![(2 * i, (m - i) as f64 / nf), (2 * i + 1, m as f64 / nf), (2 * i + 2, (i + 1) as f64 / nf)]
    }
}

/// The next level: each texel the linear-light (for data: the plain)
/// weighted mean of the texels below it ([`taps`] along each axis).
fn halve(l: &Level, linear: bool) -> Level {
    let (w, h) = ((l.width / 2).max(1), (l.height / 2).max(1));
    let mut texels = Vec::with_capacity((w * h) as usize);
    let mut alpha = Vec::with_capacity(if l.alpha.is_empty() { 0 } else { (w * h) as usize });
    for y in 0..h {
        let ty = taps(l.height, y);
        for x in 0..w {
            let mut sum = [0.0; 3];
            let mut a = 0.0;
            for &(sy, wy) in &ty {
                for (sx, wx) in taps(l.width, x) {
                    let i = (sy * l.width + sx) as usize;
                    let t = l.texels[i];
                    for c in 0..3 {
                        sum[c] += wx * wy * value(t[c], linear);
                    }
                    if !l.alpha.is_empty() {
                        a += wx * wy * l.alpha[i] as f64;
                    }
                }
            }
            texels.push(sum.map(|v| byte(v, linear)));
            if !l.alpha.is_empty() {
                alpha.push(a.round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    Level { width: w, height: h, texels, alpha }
}

impl Texture {
    /// A texture of `width` × `height` sRGB texels (row-major), halved until
    /// it fits [`MAX_TEXTURE_SIZE`], with its mip chain.
    pub fn new(width: u32, height: u32, texels: Vec<[u8; 3]>, wrap: [Wrap; 2]) -> Texture {
        Texture::with_encoding(width, height, texels, wrap, false)
    }

    /// [`Texture::new`] for a colour (`linear` false) or data texture.
    pub fn with_encoding(width: u32, height: u32, texels: Vec<[u8; 3]>, wrap: [Wrap; 2], linear: bool) -> Texture {
        Texture::with_alpha(width, height, texels, Vec::new(), wrap, linear)
    }

    /// [`Texture::with_encoding`] with an alpha per texel (empty: opaque).
    pub fn with_alpha(width: u32, height: u32, texels: Vec<[u8; 3]>, alpha: Vec<u8>, wrap: [Wrap; 2], linear: bool) -> Texture {
        assert_eq!(texels.len(), (width * height) as usize);
        assert!(alpha.is_empty() || alpha.len() == texels.len());
        let mut top = Level { width, height, texels, alpha };
        while top.width > MAX_TEXTURE_SIZE || top.height > MAX_TEXTURE_SIZE {
            top = halve(&top, linear);
        }
        let mut levels = vec![top];
        while levels.last().is_some_and(|l| l.width > 1 || l.height > 1) {
            levels.push(halve(levels.last().unwrap(), linear));
        }
        Texture { wrap, levels, linear }
    }

    /// An encoded image (PNG or JPEG, by its content); a data texture when
    /// `linear`; its alpha kept when `keep_alpha` and the image has any below 255.
    pub fn decode(bytes: &[u8], wrap: [Wrap; 2], linear: bool, keep_alpha: bool) -> Result<Texture, String> {
        let img = image::load_from_memory(bytes).map_err(|e| format!("is not a readable PNG or JPEG image ({e})"))?.to_rgba8();
        let (w, h) = img.dimensions();
        let texels = img.pixels().map(|p| [p.0[0], p.0[1], p.0[2]]).collect();
        let mut alpha: Vec<u8> = if keep_alpha { img.pixels().map(|p| p.0[3]).collect() } else { Vec::new() };
        if alpha.iter().all(|&a| a == 255) {
            alpha.clear();
        }
        Ok(Texture::with_alpha(w, h, texels, alpha, wrap, linear))
    }

    /// Level 0's alpha at `uv`, bilinear (1 for an opaque texture).
    pub fn alpha(&self, uv: [f64; 2]) -> f64 {
        let l = &self.levels[0];
        if l.alpha.is_empty() {
            return 1.0;
        }
        let (x, y) = (uv[0] * l.width as f64 - 0.5, uv[1] * l.height as f64 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let a = |dx: i64, dy: i64| {
            let (i, j) = (self.wrap[0].index(x0 as i64 + dx, l.width as i64), self.wrap[1].index(y0 as i64 + dy, l.height as i64));
            l.alpha[(j * l.width as i64 + i) as usize] as f64 / 255.0
        };
        (a(0, 0) * (1.0 - fx) + a(1, 0) * fx) * (1.0 - fy) + (a(0, 1) * (1.0 - fx) + a(1, 1) * fx) * fy
    }

    /// The linear colour (or the data) of level `level` at texel `(x, y)` (wrapped).
    pub fn texel(&self, level: usize, x: i64, y: i64) -> [f64; 3] {
        let l = &self.levels[level];
        let (x, y) = (self.wrap[0].index(x, l.width as i64), self.wrap[1].index(y, l.height as i64));
        l.texels[(y * l.width as i64 + x) as usize].map(|v| value(v, self.linear))
    }

    /// Bilinear linear colour of level `level` at `uv` (texel centres at (i + ½) / size).
    pub fn bilinear(&self, level: usize, uv: [f64; 2]) -> [f64; 3] {
        let l = &self.levels[level];
        let (x, y) = (uv[0] * l.width as f64 - 0.5, uv[1] * l.height as f64 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (a, b, c, d) = (self.texel(level, x0, y0), self.texel(level, x0 + 1, y0), self.texel(level, x0, y0 + 1), self.texel(level, x0 + 1, y0 + 1));
        std::array::from_fn(|k| (a[k] * (1.0 - fx) + b[k] * fx) * (1.0 - fy) + (c[k] * (1.0 - fx) + d[k] * fx) * fy)
    }

    /// The mean linear colour of level 0.
    pub fn mean(&self) -> [f64; 3] {
        let l = &self.levels[0];
        let mut sum = [0.0; 3];
        for t in &l.texels {
            for c in 0..3 {
                sum[c] += value(t[c], self.linear);
            }
        }
        sum.map(|v| v / l.texels.len() as f64)
    }

    /// Texels of every level together.
    pub fn texel_count(&self) -> usize {
        self.levels.iter().map(|l| l.texels.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_modes_follow_the_gltf_sampler() {
        let n = 4;
        let repeat: Vec<i64> = (-5..9).map(|i| Wrap::Repeat.index(i, n)).collect();
        assert_eq!(repeat, [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
        let clamp: Vec<i64> = (-2..6).map(|i| Wrap::ClampToEdge.index(i, n)).collect();
        assert_eq!(clamp, [0, 0, 0, 1, 2, 3, 3, 3]);
        // Mirrored: 0 1 2 3 | 3 2 1 0 | 0 1 …, and left of 0 the mirror image.
        let mirror: Vec<i64> = (-3..10).map(|i| Wrap::MirroredRepeat.index(i, n)).collect();
        assert_eq!(mirror, [2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1]);
    }

    #[test]
    fn the_mip_chain_keeps_the_mean_in_linear_light() {
        // A 5 × 3 image (odd sides) of white and black texels, 8 of 15 white: its chain
        // ends at 1 × 1, every texel counts, and each level's linear mean stays the image's
        // (to the 8-bit rounding of the levels).
        let texels: Vec<[u8; 3]> = (0..15).map(|i| if i % 2 == 0 { [255; 3] } else { [0; 3] }).collect();
        let t = Texture::new(5, 3, texels, [Wrap::Repeat; 2]);
        let dims: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(dims, [(5, 3), (2, 1), (1, 1)]);
        assert!((t.mean()[0] - 8.0 / 15.0).abs() < 1e-12, "{:?}", t.mean());
        for (k, l) in t.levels.iter().enumerate() {
            let m: f64 = l.texels.iter().map(|p| srgb_decode(p[0])).sum::<f64>() / l.texels.len() as f64;
            assert!((m - 8.0 / 15.0).abs() < 0.004, "level {k}: mean {m}");
        }
        // The right column alone white: the 1 × 1 level sees it (a floor halving dropped it).
        let edge: Vec<[u8; 3]> = (0..9).map(|i| if i % 3 == 2 { [255; 3] } else { [0; 3] }).collect();
        let e = Texture::new(3, 3, edge, [Wrap::Repeat; 2]);
        assert!((srgb_decode(e.levels[1].texels[0][0]) - 1.0 / 3.0).abs() < 0.004, "{:?}", e.levels[1].texels);
        // A 2 × 2 checker averages to linear 0.5 (sRGB 188), not to encoded 0.5 (128).
        let c = Texture::new(2, 2, vec![[255; 3], [0; 3], [0; 3], [255; 3]], [Wrap::Repeat; 2]);
        assert_eq!(c.levels[1].texels[0], [188; 3]);
        assert!((c.mean()[0] - 0.5).abs() < 1e-12, "{:?}", c.mean());
    }

    #[test]
    fn bilinear_reads_hit_texel_centres_and_blend_between_them() {
        let t = Texture::new(2, 1, vec![[255, 0, 0], [0, 0, 255]], [Wrap::ClampToEdge; 2]);
        assert_eq!(t.bilinear(0, [0.25, 0.5]), [1.0, 0.0, 0.0]);
        assert_eq!(t.bilinear(0, [0.75, 0.5]), [0.0, 0.0, 1.0]);
        let mid = t.bilinear(0, [0.5, 0.5]);
        assert!((mid[0] - 0.5).abs() < 1e-12 && (mid[2] - 0.5).abs() < 1e-12, "{mid:?}");
        // Repeat wraps the left edge onto the right texel.
        let r = Texture::new(2, 1, vec![[255, 0, 0], [0, 0, 255]], [Wrap::Repeat; 2]);
        assert!((r.bilinear(0, [0.0, 0.5])[2] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn large_images_are_halved_to_the_limit() {
        let t = Texture::new(MAX_TEXTURE_SIZE * 2, 2, vec![[10, 20, 30]; (MAX_TEXTURE_SIZE * 4) as usize], [Wrap::Repeat; 2]);
        assert_eq!((t.levels[0].width, t.levels[0].height), (MAX_TEXTURE_SIZE, 1));
        assert_eq!(t.levels[0].texels[7], [10, 20, 30]);
    }
}
