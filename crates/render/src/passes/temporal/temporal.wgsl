// Temporal accumulation of the image (step 6 of the caustics, and the view-ray
// march): every frame marches the water with a new sub-step offset, so the
// average over frames converges to the continuous integral (god rays that a
// coarse march would band). The history is reprojected to this frame's camera
// — through the pixel's world point when it has one (floor, surface), as a
// direction otherwise — then clamped to the range of this frame's 3×3
// neighbourhood, so moving caustics and disocclusions do not ghost or smear:
// h ← clamp(h) + α (c − clamp(h)).
#include "gen/types.wgsl"
// TemporalParams comes from the generated prelude (its Rust definition in temporal/mod.rs).

@group(0) @binding(0) var<uniform> params: TemporalParams;
@group(0) @binding(1) var current: texture_2d<f32>;
@group(0) @binding(2) var history: texture_2d<f32>;
// world point seen in the pixel (w = 1) or the view direction (w = 0)
@group(0) @binding(3) var reproject: texture_2d<f32>;
@group(0) @binding(4) var result: texture_storage_2d<rgba32float, write>;

// Catmull–Rom weights of the 4 taps around fractional position f.
fn catmull_rom(f: f32) -> vec4<f32> {
    let f2 = f * f;
    let f3 = f2 * f;
    return vec4<f32>(-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0, -1.5 * f3 + 2.0 * f2 + 0.5 * f, 0.5 * f3 - 0.5 * f2);
}

// The history at continuous pixel coordinates (texel centres at +0.5),
// bicubic Catmull–Rom (4×4 taps): bilinear resampling would blur the history
// a little on every camera move; the overshoot is removed by the clamp.
fn history_at(px: vec2<f32>, size: vec2<i32>) -> vec4<f32> {
    let uv = px - 0.5;
    let p0 = floor(uv);
    let wx = catmull_rom(uv.x - p0.x);
    let wy = catmull_rom(uv.y - p0.y);
    let i = vec2<i32>(p0) - vec2<i32>(1);
    let m = size - vec2<i32>(1);
    var sum = vec4<f32>(0.0);
    for (var y = 0; y < 4; y += 1) {
        var row = vec4<f32>(0.0);
        for (var x = 0; x < 4; x += 1) {
            row += wx[x] * textureLoad(history, clamp(i + vec2<i32>(x, y), vec2<i32>(0), m), 0);
        }
        sum += wy[y] * row;
    }
    return sum;
}

@compute @workgroup_size(8, 8, 1)
fn temporal(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<i32>(textureDimensions(current));
    let p = vec2<i32>(gid.xy);
    if (p.x >= size.x || p.y >= size.y) {
        return;
    }
    let c = textureLoad(current, p, 0);
    if (params.history_valid == 0u) {
        textureStore(result, p, c);
        return;
    }
    let w = textureLoad(reproject, p, 0);
    let clip = params.prev_clip_from_world * vec4<f32>(w.xyz, w.w);
    if (clip.w <= 1e-6) {
        textureStore(result, p, c);
        return;
    }
    let ndc = clip.xy / clip.w;
    let px = vec2<f32>((ndc.x + 1.0) * 0.5 * f32(size.x), (1.0 - ndc.y) * 0.5 * f32(size.y));
    if (px.x < 0.0 || px.y < 0.0 || px.x > f32(size.x) || px.y > f32(size.y)) {
        textureStore(result, p, c);
        return;
    }
    var lo = c;
    var hi = c;
    for (var dy = -1; dy <= 1; dy += 1) {
        for (var dx = -1; dx <= 1; dx += 1) {
            let v = textureLoad(current, clamp(p + vec2<i32>(dx, dy), vec2<i32>(0), size - vec2<i32>(1)), 0);
            lo = min(lo, v);
            hi = max(hi, v);
        }
    }
    let h = clamp(history_at(px, size), lo, hi);
    textureStore(result, p, h + params.alpha * (c - h));
}
