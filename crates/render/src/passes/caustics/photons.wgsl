// Caustics steps 1–2: a photon grid over one surface period, independent of
// the water mesh. Each photon starts at its displaced surface point, is
// refracted by the exact surface normal and traced through the water to the
// terrain (sphere tracing). Step 3 (compression ratios) and step 4
// (splatting) follow in splat.wgsl.
#include "lib/photon.wgsl"
#include "lib/terrain.wgsl"

// PhotonParams: the generated prelude (caustics/mod.rs).
@group(0) @binding(0) var<uniform> params: PhotonParams;
@group(0) @binding(1) var ocean_disp: texture_2d<f32>;
@group(0) @binding(2) var ocean_normal: texture_2d<f32>;
@group(0) @binding(3) var<storage, read_write> photons: array<Photon>;
// Where each photon lands on the floor: (x, z, valid, _).
@group(0) @binding(4) var<storage, read_write> targets: array<vec4<f32>>;
// The coarse cascade (added when params.with_coarse = 1) and both cascades' slope fields.
@group(0) @binding(5) var coarse_disp: texture_2d<f32>;
@group(0) @binding(6) var coarse_normal: texture_2d<f32>;
@group(0) @binding(7) var ocean_slopes: texture_2d<f32>;
@group(0) @binding(8) var coarse_slopes: texture_2d<f32>;

// The photon entering at the undisplaced point x0 of the sea: the fine
// cascade alone (periodic map) or with the coarse one (near map), the
// displacements and derivative fields summed and the exact normal formed
// from the sums (as undersea_ocean::cascade::OceanState::sample).
fn sea_photon(x0: vec2<f32>) -> SurfacePhoton {
    let lf = params.fine_patch_m;
    let nf = i32(params.ocean_n);
    var d = ocean_bilinear(ocean_disp, x0, lf, nf).xyz;
    var slopes = ocean_bilinear(ocean_slopes, x0, lf, nf);
    var dxz = ocean_bilinear(ocean_normal, x0, lf, nf).w;
    if (params.with_coarse != 0u) {
        let lc = params.coarse_patch_m;
        let nc = i32(params.coarse_n);
        d += ocean_bilinear(coarse_disp, x0, lc, nc).xyz;
        slopes += ocean_bilinear(coarse_slopes, x0, lc, nc);
        dxz += ocean_bilinear(coarse_normal, x0, lc, nc).w;
    }
    let p = vec3<f32>(x0.x + d.x, d.y, x0.y + d.z);
    return refracted_photon(p, normal_from_fields(slopes, dxz), params.toward_sun, params.ior_water);
}

@compute @workgroup_size(8, 8, 1)
fn trace_photons(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = params.grid.cells;
    if (gid.x > g || gid.y > g) {
        return;
    }
    terrain = params.terrain;
    let l = params.grid.period_m;
    let x0 = params.grid.origin_xz_m + vec2<f32>(gid.xy) * (l / f32(g));
    let ph = sea_photon(x0);
    let t = intersect_terrain(ph.p, ph.dir, 400.0);
    var out: Photon;
    out.surface = vec4<f32>(ph.p, ph.transmittance);
    out.dir = vec4<f32>(ph.dir, 0.0);
    let idx = gid.y * (g + 1u) + gid.x;
    photons[idx] = out;
    if (t < INF) {
        let q = ph.p + ph.dir * t;
        targets[idx] = vec4<f32>(q.x, q.z, 1.0, 0.0);
    } else {
        targets[idx] = vec4<f32>(0.0);
    }
}

// Volumetric caustics: the photons of a fine beam grid (coarse grid × most
// tessellation), at the surface only — their crossings of each depth slice
// are straight-line continuations computed where the beams are built
// (beams.wgsl). The periodic grid traces the finest cascade alone, the
// camera-centred window's every cascade (params.with_coarse); each writes
// from params.first_photon on.
@compute @workgroup_size(8, 8, 1)
fn beam_photons(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = params.grid.cells;
    if (gid.x > g || gid.y > g) {
        return;
    }
    let l = params.grid.period_m;
    let x0 = params.grid.origin_xz_m + vec2<f32>(gid.xy) * (l / f32(g));
    let ph = sea_photon(x0);
    var out: Photon;
    out.surface = vec4<f32>(ph.p, ph.transmittance);
    out.dir = vec4<f32>(ph.dir, 0.0);
    photons[params.first_photon + gid.y * (g + 1u) + gid.x] = out;
}
