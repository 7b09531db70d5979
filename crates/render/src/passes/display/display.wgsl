// XYZ [W/(m²·sr)] → 8-bit sRGB for the screen: the GPU twin of tonemap.rs
// (exposure L / (1.2 · 2^EV) with 683 lm/W, Narkowicz's ACES fit per
// linear-sRGB channel, the sRGB transfer). The output texture holds the
// sRGB-encoded values (egui draws in gamma space).
struct DisplayParams {
    // rows of the XYZ → linear sRGB matrix (w: unused)
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
    // luminance scale 683 / (1.2 · 2^EV), unused ×3
    exposure: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: DisplayParams;
@group(0) @binding(1) var xyz: texture_2d<f32>;
@group(0) @binding(2) var result: texture_storage_2d<rgba8unorm, write>;

fn aces(x: f32) -> f32 {
    let v = max(x, 0.0);
    return clamp((v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14), 0.0, 1.0);
}

fn srgb_encode(c: f32) -> f32 {
    if (c <= 0.0031308) {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

@compute @workgroup_size(8, 8, 1)
fn display(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(xyz);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let v = textureLoad(xyz, vec2<i32>(gid.xy), 0).xyz * params.exposure.x;
    let rgb = vec3<f32>(dot(params.m0.xyz, v), dot(params.m1.xyz, v), dot(params.m2.xyz, v));
    let out = vec3<f32>(srgb_encode(aces(rgb.x)), srgb_encode(aces(rgb.y)), srgb_encode(aces(rgb.z)));
    textureStore(result, vec2<i32>(gid.xy), vec4<f32>(out, 1.0));
}
