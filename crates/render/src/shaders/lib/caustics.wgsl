// The surface caustics map: the caustic factor C (floor sun irradiance
// relative to a flat surface) over one period [origin, origin + size)² of the
// floor's xz, bilinear and periodic.
fn caustic_factor(map: texture_2d<f32>, origin_xz: vec2<f32>, size_m: f32, xz: vec2<f32>) -> f32 {
    return caustic_factor_level(map, origin_xz, size_m, xz, 0u);
}

// The same on mip level `level` (the 2×2 box-filtered map).
fn caustic_factor_level(map: texture_2d<f32>, origin_xz: vec2<f32>, size_m: f32, xz: vec2<f32>, level: u32) -> f32 {
    let n = vec2<i32>(textureDimensions(map, level));
    let uv = (xz - origin_xz) / size_m * vec2<f32>(n) - 0.5;
    let p0 = floor(uv);
    let f = uv - p0;
    let i = vec2<i32>(p0);
    let a = textureLoad(map, (i % n + n) % n, level).x;
    let b = textureLoad(map, ((i + vec2<i32>(1, 0)) % n + n) % n, level).x;
    let c = textureLoad(map, ((i + vec2<i32>(0, 1)) % n + n) % n, level).x;
    let d = textureLoad(map, ((i + vec2<i32>(1, 1)) % n + n) % n, level).x;
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Prefiltered: trilinear between the two mip levels whose filter matches a
// box of the pixel's footprint `footprint_m` on the floor (spatial filtering
// of the caustics). A texel of level L is a box of side t_L and the bilinear
// look-up adds a tent of the same side: variance t_L²/12 + t_L²/6 = t_L²/4,
// which equals the footprint box's w²/12 at t_L = w/√3 (choosing t_L = w
// blurred the pattern to about 3× the footprint's variance: the floor
// caustics' contrast 30% low against the light-traced reference).
// The levels are visited in a loop whose level is the same in every
// invocation: a mip level that differs between neighbouring invocations of one
// textureLoad made Mesa's software Vulkan read wrong texels along the level
// boundaries (rings on the floor around the camera).
fn caustic_factor_filtered(map: texture_2d<f32>, origin_xz: vec2<f32>, size_m: f32, xz: vec2<f32>, footprint_m: f32) -> f32 {
    let levels = textureNumLevels(map);
    let texel_m = size_m / f32(textureDimensions(map, 0u).x);
    let lod = clamp(log2(max(footprint_m / (sqrt(3.0) * texel_m), 1.0)), 0.0, f32(levels - 1u));
    var c = 0.0;
    for (var level = 0u; level < levels; level += 1u) {
        let w = 1.0 - abs(lod - f32(level));
        if (w > 0.0) {
            c += w * caustic_factor_level(map, origin_xz, size_m, xz, level);
        }
    }
    return c;
}
