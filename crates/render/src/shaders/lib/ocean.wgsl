// Bilinear, periodic sample of an ocean texture: texel i holds the FFT grid
// point at x = i L/N of a patch of side L = patch_m with N = n points.
fn ocean_bilinear(tex: texture_2d<f32>, xz: vec2<f32>, patch_m: f32, n: i32) -> vec4<f32> {
    let uv = xz / patch_m * f32(n);
    let p0 = floor(uv);
    let f = uv - p0;
    let i = vec2<i32>(p0);
    let a = textureLoad(tex, (i % n + n) % n, 0);
    let b = textureLoad(tex, ((i + vec2<i32>(1, 0)) % n + n) % n, 0);
    let c = textureLoad(tex, ((i + vec2<i32>(0, 1)) % n + n) % n, 0);
    let d = textureLoad(tex, ((i + vec2<i32>(1, 1)) % n + n) % n, 0);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// The sea's normal from the coarse and the fine cascade's normals (for the
// camera's view of the surface): their slopes add, ∂h/∂x = −n.x/n.y — exact
// for height fields; with choppy displacement the caustics use the exact
// `normal_from_fields` instead.
fn compose_normals(n0: vec3<f32>, n1: vec3<f32>) -> vec3<f32> {
    let s0 = n0.xz / max(n0.y, 0.05);
    let s1 = n1.xz / max(n1.y, 0.05);
    return normalize(vec3<f32>(s0.x + s1.x, 1.0, s0.y + s1.y));
}

// The exact normal of a displaced surface from its (summed) derivative
// fields: slopes = (∂h/∂x, ∂h/∂z, u ∂Dx/∂x, u ∂Dz/∂z), dxz = u ∂Dx/∂z (the
// FFT pass's slopes texture and the normal texture's w) — tz × tx, as
// undersea_ocean::patch::normal_and_jacobian.
fn normal_from_fields(slopes: vec4<f32>, dxz: f32) -> vec3<f32> {
    let tx = vec3<f32>(1.0 + slopes.z, slopes.x, dxz);
    let tz = vec3<f32>(dxz, slopes.y, 1.0 + slopes.w);
    let n = cross(tz, tx);
    let len = length(n);
    return select(vec3<f32>(0.0, 1.0, 0.0), n / len, len > 0.0);
}
