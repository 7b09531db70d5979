// Volumetric caustics, step 5 (raster): the beam records of one slice
// (beams.wgsl) splatted into that slice's map with additive blending, at the
// 4 periodic offsets (instance 0 alone, no offset, for the window's slices). Vertex v is corner v % 3 of record v / 3 of the slice.
#include "gen/types.wgsl"
#include "lib/photon.wgsl"

// SliceParams comes from the generated prelude (its Rust definition in caustics/mod.rs).

@group(0) @binding(0) var<uniform> params: SliceParams;
@group(0) @binding(1) var<storage, read> tris: array<BeamTri>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) factor: f32,
}

@vertex
fn vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VertexOut {
    let t = tris[params.first_record + vi / 3u];
    var corners = array<vec2<f32>, 3>(t.a, t.b, t.c);
    let l = params.period_m;
    let uv = (corners[vi % 3u] + wrap_offset(ii, l) - params.map_origin_xz_m) / l;
    var out: VertexOut;
    out.factor = t.factor;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    if (t.factor <= 0.0) {
        out.clip = vec4<f32>(-2.0, -2.0, 0.0, 1.0);
    }
    return out;
}

@fragment
fn fs(v: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(v.factor, 0.0, 0.0, 0.0);
}
