// XYZ [W/(m²·sr)] → 8-bit sRGB for the screen: the GPU twin of
// undersea_world::tonemap (exposure L / (1.2 · 2^EV) with 683 lm/W, manual or
// metered by `meter`; the display transform `render.tonemap`; the sRGB
// transfer). Every constant comes from Rust in DisplayParams. The output
// texture holds sRGB-encoded values (egui draws in gamma space).
#include "gen/types.wgsl"
#include "lib/colour.wgsl"

struct Exposure {
    // 683 / (1.2 · 2^EV)
    scale: f32,
    ev: f32,
    _pad0: f32,
    _pad1: f32,
}

@group(0) @binding(0) var<uniform> params: DisplayParams;
@group(0) @binding(1) var xyz: texture_2d<f32>;
@group(0) @binding(2) var result: texture_storage_2d<rgba8unorm, write>;
@group(0) @binding(3) var<storage, read_write> exposure: Exposure;

const METER_THREADS: u32 = 256u;
var<workgroup> log_sums: array<f32, METER_THREADS>;

// The log-average luminance of the image and the EV100 a reflected-light
// meter reads from it, less the compensation (one workgroup strides the image).
@compute @workgroup_size(256, 1, 1)
fn meter(@builtin(local_invocation_index) i: u32) {
    let size = textureDimensions(xyz);
    let n = size.x * size.y;
    var sum = 0.0;
    for (var k = i; k < n; k += METER_THREADS) {
        let y = textureLoad(xyz, vec2<i32>(i32(k % size.x), i32(k / size.x)), 0).y;
        sum += log(max(params.luminous_efficacy * y, params.meter_floor_cd_m2));
    }
    log_sums[i] = sum;
    workgroupBarrier();
    for (var stride = METER_THREADS / 2u; stride > 0u; stride /= 2u) {
        if (i < stride) {
            log_sums[i] += log_sums[i + stride];
        }
        workgroupBarrier();
    }
    if (i == 0u) {
        let l_avg = exp(log_sums[0] / f32(max(n, 1u)));
        let metered = clamp(log2(l_avg * params.meter_iso / params.meter_k) - params.compensation_ev, params.ev_min, params.ev_max);
        // Adapting (viewer): part of the way from the previous frame's EV.
        let ev = mix(exposure.ev, metered, params.adaptation_weight);
        exposure.ev = ev;
        exposure.scale = params.luminous_efficacy / (1.2 * exp2(ev));
    }
}

fn aces(x: f32) -> f32 {
    let v = max(x, 0.0);
    return clamp((v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14), 0.0, 1.0);
}

fn rows(m: array<vec4<f32>, 3>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m[0].xyz, v), dot(m[1].xyz, v), dot(m[2].xyz, v));
}

// Channels below the sRGB gamut (negative) at zero.
fn into_gamut(c: vec3<f32>) -> vec3<f32> {
    return max(c, vec3<f32>(0.0));
}

fn agx(c: vec3<f32>) -> vec3<f32> {
    let inset = rows(params.agx_inset, c);
    let x = (clamp(log2(max(inset, vec3<f32>(1e-10))), vec3<f32>(params.agx_min_ev), vec3<f32>(params.agx_max_ev)) - params.agx_min_ev) / (params.agx_max_ev - params.agx_min_ev);
    let lo = params.agx_sigmoid_lo;
    let hi = params.agx_sigmoid_hi;
    let s = lo.x + x * (lo.y + x * (lo.z + x * (lo.w + x * (hi.x + x * (hi.y + x * hi.z)))));
    return pow(clamp(rows(params.agx_outset, s), vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(2.2));
}

fn pbr_neutral(rgb: vec3<f32>) -> vec3<f32> {
    let x = min(rgb.x, min(rgb.y, rgb.z));
    var offset = 0.04;
    if (x < 0.08) {
        offset = x - 6.25 * x * x;
    }
    let c = rgb - vec3<f32>(offset);
    let peak = max(c.x, max(c.y, c.z));
    if (peak < params.neutral_start) {
        return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    }
    let d = 1.0 - params.neutral_start;
    let new_peak = 1.0 - d * d / (peak + d - params.neutral_start);
    let g = 1.0 - 1.0 / (params.neutral_desaturation * (peak - new_peak) + 1.0);
    return clamp(mix(c * (new_peak / peak), vec3<f32>(new_peak), g), vec3<f32>(0.0), vec3<f32>(1.0));
}

@compute @workgroup_size(8, 8, 1)
fn display(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(xyz);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let v = textureLoad(xyz, vec2<i32>(gid.xy), 0).xyz * exposure.scale;
    let rgb = rows(params.xyz_to_rgb, v);
    var lin: vec3<f32>;
    switch params.tonemap {
        case 0u: { lin = agx(into_gamut(rgb)); }
        case 1u: { lin = pbr_neutral(into_gamut(rgb)); }
        default: { lin = vec3<f32>(aces(rgb.x), aces(rgb.y), aces(rgb.z)); }
    }
    textureStore(result, vec2<i32>(gid.xy), vec4<f32>(srgb_encode3(clamp(lin, vec3<f32>(0.0), vec3<f32>(1.0))), 1.0));
}
