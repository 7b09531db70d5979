// Forward-scatter blur (compute, "forward_blur"; `render.forward_scatter_blur`).
// Of the direct signal J T that reaches a pixel, the share 1 - e^{-tau_f} was
// scattered by small angles on the way (tau_f = F int b_p along the primary
// segment, F the particle phase function's share within
// render.forward_scatter_deg; the water pass writes tau_f into the image
// formation). That share arrives spread around its source direction: with
// scatterings uniform along the path, an angle theta at distance u from the
// object shows at theta u / r, so the per-axis variance of the apparent
// direction is sigma^2 = tau_f <theta^2>_F / (6 (1 - e^{-tau_f})) given at
// least one scattering (the Jaffe-McGlamery forward component, with the
// small-angle spread from the phase function instead of an empirical constant).
// Each source pixel's share is spread by a Gaussian normalised over the image
// (energy is kept, up to float rounding), gathered per output pixel.
// CPU reference: passes::forward_blur::reference.
#include "gen/types.wgsl"
// BlurParams comes from the generated prelude (its Rust definition in forward_blur/mod.rs).

@group(0) @binding(0) var<uniform> params: BlurParams;
@group(0) @binding(1) var image: texture_2d<f32>;
// Per pixel 3 entries: (T xyz, tau_f), (B xyz, -), (J xyz, -).
@group(0) @binding(2) var<storage, read> formation: array<vec4<f32>>;
// Per pixel 2 entries: (the spread share f xyz, sigma [px]; 0 = not spread), (1 / normaliser, radius [px], -, -).
@group(0) @binding(3) var<storage, read_write> sources: array<vec4<f32>>;
@group(0) @binding(4) var result: texture_storage_2d<rgba32float, write>;

fn kernel(dx: i32, dy: i32, sigma: f32) -> f32 {
    return exp(-f32(dx * dx + dy * dy) / (2.0 * sigma * sigma));
}

@compute @workgroup_size(8, 8, 1)
fn spread_sources(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = params.width;
    let h = params.height;
    if (gid.x >= w || gid.y >= h) {
        return;
    }
    let i = gid.y * w + gid.x;
    let t = formation[3u * i];
    let j = formation[3u * i + 2u].xyz;
    let tau = t.w;
    var f = vec3<f32>(0.0);
    var sigma = 0.0;
    if (tau > 1e-6) {
        let share = 1.0 - exp(-tau);
        sigma = sqrt(tau * params.theta2_over_6_rad2 / share) / params.pixel_angle_rad;
        f = j * t.xyz * share;
    }
    // Below half a pixel the spread stays in its pixel.
    if (sigma < 0.5) {
        sources[2u * i] = vec4<f32>(0.0);
        sources[2u * i + 1u] = vec4<f32>(0.0);
        return;
    }
    let r = i32(min(ceil(3.0 * sigma), f32(params.max_radius_px)));
    var norm = 0.0;
    for (var dy = -r; dy <= r; dy += 1) {
        for (var dx = -r; dx <= r; dx += 1) {
            let x = i32(gid.x) + dx;
            let y = i32(gid.y) + dy;
            if (x >= 0 && y >= 0 && x < i32(w) && y < i32(h)) {
                norm += kernel(dx, dy, sigma);
            }
        }
    }
    sources[2u * i] = vec4<f32>(f, sigma);
    sources[2u * i + 1u] = vec4<f32>(1.0 / norm, f32(r), 0.0, 0.0);
}

@compute @workgroup_size(8, 8, 1)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = params.width;
    let h = params.height;
    if (gid.x >= w || gid.y >= h) {
        return;
    }
    let p = vec2<i32>(i32(gid.x), i32(gid.y));
    let own = sources[2u * (gid.y * w + gid.x)];
    var acc = textureLoad(image, p, 0).xyz - own.xyz;
    let rmax = i32(params.max_radius_px);
    for (var dy = -rmax; dy <= rmax; dy += 1) {
        for (var dx = -rmax; dx <= rmax; dx += 1) {
            let q = p + vec2<i32>(dx, dy);
            if (q.x < 0 || q.y < 0 || q.x >= i32(w) || q.y >= i32(h)) {
                continue;
            }
            let k = u32(q.y) * w + u32(q.x);
            let s = sources[2u * k];
            if (s.w <= 0.0) {
                continue;
            }
            let n = sources[2u * k + 1u];
            let r = i32(n.y);
            if (abs(dx) > r || abs(dy) > r) {
                continue;
            }
            acc += s.xyz * kernel(dx, dy, s.w) * n.x;
        }
    }
    textureStore(result, p, vec4<f32>(acc, 1.0));
}
