// Step 6, temporal: the caustics maps accumulated over frames in map space.
// The maps are world-fixed (one period of the floor or of a slice), so the
// history needs no camera reprojection; every frame jitters the photon grid
// by a sub-cell offset, so a still view converges to the map of a finer grid.
// When the waves moved since the last frame the history is first clamped to
// the range of the current frame's 3×3 neighbourhood (periodic), which keeps
// moving caustics from smearing; then h ← h + α (c − h).
struct AccumulateParams {
    // α (1 on the first frame: the history is replaced), clamp (1) or not (0), unused ×2
    blend: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: AccumulateParams;
@group(0) @binding(1) var current: texture_2d_array<f32>;
@group(0) @binding(2) var history: texture_2d_array<f32>;
@group(0) @binding(3) var result: texture_storage_2d_array<r32float, write>;

@compute @workgroup_size(8, 8, 1)
fn accumulate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = vec2<i32>(textureDimensions(current));
    if (i32(gid.x) >= n.x || i32(gid.y) >= n.y) {
        return;
    }
    let p = vec2<i32>(gid.xy);
    let layer = i32(gid.z);
    let c = textureLoad(current, p, layer, 0).x;
    var h = textureLoad(history, p, layer, 0).x;
    if (params.blend.y > 0.5) {
        var lo = c;
        var hi = c;
        for (var dy = -1; dy <= 1; dy += 1) {
            for (var dx = -1; dx <= 1; dx += 1) {
                let v = textureLoad(current, ((p + vec2<i32>(dx, dy)) % n + n) % n, layer, 0).x;
                lo = min(lo, v);
                hi = max(hi, v);
            }
        }
        h = clamp(h, lo, hi);
    }
    textureStore(result, p, layer, vec4<f32>(h + params.blend.x * (c - h), 0.0, 0.0, 0.0));
}
