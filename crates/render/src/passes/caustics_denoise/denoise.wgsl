// Step 6, spatial: an edge-aware (cross-bilateral) filter of the floor's
// caustic factor on screen. Each floor pixel's factor C is replaced by the
// weighted mean of its neighbours' within `radius` pixels, with weights that
// fall off with pixel distance (Gaussian, sigma_px), with relative distance
// from the camera (|t_q - t_p| / (sigma_depth t_p)) and with the angle between
// the floor normals (max(0, n_p . n_q)^normal_power), so the filter never mixes
// a rock with the sand behind it. Only the caustic part changes:
// L' = L + L_sun_floor (C' - C), with L_sun_floor the floor's sun term without
// caustics (from the water pass).
#include "gen/types.wgsl"
// DenoiseParams comes from the generated prelude (its Rust definition in caustics_denoise/mod.rs).

@group(0) @binding(0) var<uniform> params: DenoiseParams;
@group(0) @binding(1) var image: texture_2d<f32>;
@group(0) @binding(2) var floor_sun: texture_2d<f32>;
@group(0) @binding(3) var floor_geometry: texture_2d<f32>;
@group(0) @binding(4) var result: texture_storage_2d<rgba32float, write>;

fn bilateral_weight(dx: i32, dy: i32, g_p: vec4<f32>, g_q: vec4<f32>) -> f32 {
    if (g_q.w <= 0.0) {
        return 0.0;
    }
    let s = params.sigma_px;
    let spatial = exp(-f32(dx * dx + dy * dy) / (2.0 * s * s));
    let depth = exp(-abs(g_q.w - g_p.w) / (params.sigma_depth * g_p.w));
    let normal = pow(max(dot(g_p.xyz, g_q.xyz), 0.0), params.normal_power);
    return spatial * depth * normal;
}

@compute @workgroup_size(8, 8, 1)
fn denoise(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<i32>(textureDimensions(image));
    let p = vec2<i32>(gid.xy);
    if (p.x >= size.x || p.y >= size.y) {
        return;
    }
    let l = textureLoad(image, p, 0);
    let sun_p = textureLoad(floor_sun, p, 0);
    let g_p = textureLoad(floor_geometry, p, 0);
    let r = i32(params.radius_px);
    if (g_p.w <= 0.0 || r == 0) {
        textureStore(result, p, l);
        return;
    }
    var sum = 0.0;
    var wsum = 0.0;
    for (var dy = -r; dy <= r; dy += 1) {
        for (var dx = -r; dx <= r; dx += 1) {
            let q = p + vec2<i32>(dx, dy);
            if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) {
                continue;
            }
            let w = bilateral_weight(dx, dy, g_p, textureLoad(floor_geometry, q, 0));
            sum += w * textureLoad(floor_sun, q, 0).w;
            wsum += w;
        }
    }
    let c = sum / wsum;
    textureStore(result, p, vec4<f32>(l.xyz + sun_p.xyz * (c - sun_p.w), l.w));
}
