// FFT ocean update on the GPU: evolution and packing, inverse FFT along rows
// and columns (radix-2, in workgroup memory), assembly of displacement,
// slopes, normal and Jacobian. Mirrors undersea_ocean::patch (its CPU
// reference); conventions and equations are documented there and in docs/ocean.md.
#include "gen/types.wgsl"
#include "lib/complex.wgsl"

// OceanFftParams comes from the generated prelude (its Rust definition in ocean_fft/mod.rs).

const TAU: f32 = 6.283185307179586;
const MAX_N: u32 = 2048u;
const WG_FFT: u32 = 256u;

@group(0) @binding(0) var<uniform> params: OceanFftParams;
// (Re a, Im a, Re b, Im b): a = h0(k), b = conj h0(-k), natural order z*N + x.
@group(0) @binding(1) var<storage, read> ab: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> omega: array<f32>;
// e^{+2 pi i j / N}, j < N/2.
@group(0) @binding(3) var<storage, read> twiddle: array<vec2<f32>>;
// Four packed complex fields, field-major: G1 = F[Dx] + i F[h], G2 = F[Dz] + i F[dh/dx],
// G3 = F[dh/dz] + i F[dDx/dx], G4 = F[dDz/dz] + i F[dDx/dz].
@group(0) @binding(4) var<storage, read_write> packed: array<vec2<f32>>;
@group(0) @binding(5) var displacement: texture_storage_2d<rgba32float, write>;
@group(0) @binding(6) var slopes: texture_storage_2d<rgba32float, write>;
@group(0) @binding(7) var normal_tex: texture_storage_2d<rgba32float, write>;

fn wavenumber(m: u32) -> f32 {
    let n = params.n;
    var s = f32(m);
    if (m >= n / 2u) {
        s = f32(m) - f32(n);
    }
    return TAU * s / params.patch_m;
}

@compute @workgroup_size(8, 8, 1)
fn evolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if (gid.x >= n || gid.y >= n) {
        return;
    }
    let i = gid.y * n + gid.x;
    let kx = wavenumber(gid.x);
    let kz = wavenumber(gid.y);
    let k2 = kx * kx + kz * kz;
    var inv_k = 0.0;
    if (k2 > 0.0) {
        inv_k = inverseSqrt(k2);
    }
    let phase_raw = omega[i] * params.time_s;
    let phase = phase_raw - round(phase_raw / TAU) * TAU;
    let s = sin(phase);
    let c = cos(phase);
    let e = ab[i];
    // h = a e^{-i phase} + b e^{i phase}
    let h = vec2<f32>((e.x + e.z) * c + (e.y - e.w) * s, (e.y + e.w) * c + (e.z - e.x) * s);
    let ih = cmul_i(h);
    let nn = n * n;
    packed[i] = ih * (1.0 + kx * inv_k);
    packed[nn + i] = ih * (kz * inv_k) - h * kx;
    packed[2u * nn + i] = ih * (kz - kx * kx * inv_k);
    packed[3u * nn + i] = -(h * (kz * kz * inv_k)) - ih * (kx * kz * inv_k);
}

var<workgroup> line_buf: array<vec2<f32>, MAX_N>;

// One inverse FFT of length N per workgroup: workgroup (line, field).
@compute @workgroup_size(256, 1, 1)
fn fft_lines(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let n = params.n;
    let log2_n = params.log2_n;
    let base = wid.y * n * n + wid.x * params.line_stride;
    for (var j = lid; j < n; j += WG_FFT) {
        let r = reverseBits(j) >> (32u - log2_n);
        line_buf[r] = packed[base + j * params.elem_stride];
    }
    workgroupBarrier();
    for (var s = 1u; s <= log2_n; s += 1u) {
        let m = 1u << s;
        let half_m = m >> 1u;
        let tw_step = n / m;
        for (var b = lid; b < n / 2u; b += WG_FFT) {
            let pos = b % half_m;
            let i0 = (b / half_m) * m + pos;
            let i1 = i0 + half_m;
            let t = cmul(twiddle[pos * tw_step], line_buf[i1]);
            let u = line_buf[i0];
            line_buf[i0] = u + t;
            line_buf[i1] = u - t;
        }
        workgroupBarrier();
    }
    for (var j = lid; j < n; j += WG_FFT) {
        packed[base + j * params.elem_stride] = line_buf[j];
    }
}

@compute @workgroup_size(8, 8, 1)
fn assemble(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if (gid.x >= n || gid.y >= n) {
        return;
    }
    let i = gid.y * n + gid.x;
    let nn = n * n;
    let u = params.choppiness;
    let g1 = packed[i];
    let g2 = packed[nn + i];
    let g3 = packed[2u * nn + i];
    let g4 = packed[3u * nn + i];
    let hx = g2.y;
    let hz = g3.x;
    let dxx = u * g3.y;
    let dzz = u * g4.x;
    let dxz = u * g4.y;
    // Exact tangents of p = (x + u Dx, h, z + u Dz) (SPEC correction 2); n = tz x tx.
    let tx = vec3<f32>(1.0 + dxx, hx, dxz);
    let tz = vec3<f32>(dxz, hz, 1.0 + dzz);
    let nrm_raw = cross(tz, tx);
    let len = length(nrm_raw);
    var nrm = vec3<f32>(0.0, 1.0, 0.0);
    if (len > 0.0) {
        nrm = nrm_raw / len;
    }
    let jac = (1.0 + dxx) * (1.0 + dzz) - dxz * dxz;
    let p = vec2<i32>(i32(gid.x), i32(gid.y));
    textureStore(displacement, p, vec4<f32>(u * g1.x, g1.y, u * g2.x, jac));
    textureStore(slopes, p, vec4<f32>(hx, hz, dxx, dzz));
    textureStore(normal_tex, p, vec4<f32>(nrm, dxz));
}
