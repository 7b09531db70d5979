// The sea surface as a displaced mesh: every FFT grid point moved to
// (x + u Dx, h, z + u Dz), tiled periodically around the camera, rasterised
// into a G-buffer of world position and normal that the water pass reads.

#include "gen/types.wgsl"
#include "lib/ocean.wgsl"
// MeshParams comes from the generated prelude (its Rust definition in surface_mesh/mod.rs).

@group(0) @binding(0) var<uniform> mesh: MeshParams;
@group(0) @binding(1) var ocean_disp: texture_2d<f32>;
@group(0) @binding(2) var ocean_normal: texture_2d<f32>;
// The sea's fine cascade (mesh.fine_cascade_m; 0: none): its displacement
// moves the vertices; its height gradient (finer than the mesh), as a mip
// chain (slope_mips.wgsl), is added per fragment filtered over the fragment's
// footprint.
@group(0) @binding(3) var fine_disp: texture_2d<f32>;
@group(0) @binding(4) var fine_slopes: texture_2d<f32>;
@group(0) @binding(5) var slope_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VertexOut {
    let n = mesh.grid_n;
    let stride = mesh.vertex_stride;
    let per_side = n / stride + 1u;
    let ix = (vi % per_side) * stride;
    let iz = (vi / per_side) * stride;
    let k = mesh.tiles_per_side;
    let tile = ii;
    let tx = f32(mesh.first_tile_x) + f32(tile % k);
    let tz = f32(mesh.first_tile_z) + f32(tile / k);
    let l = mesh.patch_m;
    let texel = vec2<i32>(i32(ix % n), i32(iz % n));
    var d = textureLoad(ocean_disp, texel, 0).xyz;
    let nrm = textureLoad(ocean_normal, texel, 0);
    let x0 = vec2<f32>(tx * l + f32(ix) * l / f32(n), tz * l + f32(iz) * l / f32(n));
    if (mesh.fine_cascade_m > 0.0) {
        d += ocean_bilinear(fine_disp, x0, mesh.fine_cascade_m, i32(mesh.fine_cascade_n)).xyz;
    }
    var out: VertexOut;
    out.world = vec3<f32>(x0.x + d.x, d.y, x0.y + d.z);
    out.normal = nrm.xyz;
    out.clip = mesh.clip_from_world * vec4<f32>(out.world, 1.0);
    return out;
}

struct GBuffer {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
}

@fragment
fn fs(v: VertexOut) -> GBuffer {
    var g: GBuffer;
    g.position = vec4<f32>(v.world, 1.0);
    var nrm = normalize(v.normal);
    if (mesh.fine_cascade_m > 0.0) {
        // At the fragment's world point (the fine cascade's own horizontal
        // displacement, centimetres, is not inverted); texel i holds x = i L/N,
        // the sampler's texel centres are at (i + 0.5)/N. The slopes add:
        // n ∝ (−∂h/∂x, 1, −∂h/∂z) of the sum (the fine cascade's chop is left out).
        let uv = v.world.xz / mesh.fine_cascade_m + 0.5 / f32(mesh.fine_cascade_n);
        let g = textureSample(fine_slopes, slope_sampler, uv).xy;
        let s0 = nrm.xz / max(nrm.y, 0.05);
        nrm = normalize(vec3<f32>(s0.x - g.x, 1.0, s0.y - g.y));
    }
    g.normal = vec4<f32>(nrm, 0.0);
    return g;
}
