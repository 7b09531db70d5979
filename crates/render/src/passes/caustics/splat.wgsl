// Caustics steps 3–4 on the floor: every photon-grid triangle carries the
// sun's flux through its specular (surface) triangle to its caustic (floor)
// triangle; the compression ratio A_specular / A_caustic, with the Fresnel
// transmittance and relative to a flat surface, is splatted over the caustic
// triangle by rasterisation with additive blending. A flat surface maps each
// grid triangle to a translated copy: C = 1 everywhere. Overlaps (folds) add up.
#include "gen/types.wgsl"
#include "lib/photon.wgsl"

// SplatParams comes from the generated prelude (its Rust definition in caustics/mod.rs).

@group(0) @binding(0) var<uniform> params: SplatParams;
@group(0) @binding(1) var<storage, read> photons: array<Photon>;
// (x, z, valid, _) per photon on the floor (photons.wgsl)
@group(0) @binding(2) var<storage, read> targets: array<vec4<f32>>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) factor: f32,
}

fn photon_index(cell: u32, corner: u32, g: u32) -> u32 {
    let cx = cell % g;
    let cz = cell / g;
    // Two triangles per cell: (00, 01, 10) and (10, 01, 11) in (x, z).
    let tri = array<vec2<u32>, 6>(vec2<u32>(0u, 0u), vec2<u32>(0u, 1u), vec2<u32>(1u, 0u), vec2<u32>(1u, 0u), vec2<u32>(0u, 1u), vec2<u32>(1u, 1u));
    let o = tri[corner];
    return (cz + o.y) * (g + 1u) + cx + o.x;
}

@vertex
fn vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VertexOut {
    let g = params.grid.cells;
    let cell = vi / 6u;
    let corner = vi % 6u;
    let first = corner - corner % 3u;
    let ia = photon_index(cell, first, g);
    let ib = photon_index(cell, first + 1u, g);
    let ic = photon_index(cell, first + 2u, g);
    let a = photons[ia];
    let b = photons[ib];
    let c = photons[ic];
    let qa = targets[ia];
    let qb = targets[ib];
    let qc = targets[ic];
    let me = targets[photon_index(cell, corner, g)];
    let l = params.grid.period_m;
    // Specular triangle projected on the plane perpendicular to the sun, and the
    // horizontal area of the grid triangle (what a flat surface would have).
    let s = params.toward_sun;
    let a_perp = abs(dot(cross(b.surface.xyz - a.surface.xyz, c.surface.xyz - a.surface.xyz), s)) * 0.5;
    let cell_m = l / f32(g);
    let a_grid = 0.5 * cell_m * cell_m;
    let e1 = qb.xy - qa.xy;
    let e2 = qc.xy - qa.xy;
    let a_caustic = abs(e1.x * e2.y - e1.y * e2.x) * 0.5;
    let t = (a.surface.w + b.surface.w + c.surface.w) / 3.0;
    let landed = qa.z * qb.z * qc.z;
    var out: VertexOut;
    let texel = params.map_texel_m;
    let flux = beam_flux(t, a_perp, a_grid, params.flat_transmittance, s.y);
    let snap = snapped(flux, a_grid, a_caustic, texel);
    out.factor = beam_factor(flux, a_grid, a_caustic, snap, texel, params.max_compression) * landed;
    // Periodic map: the triangle moved into the period, drawn at 4 offsets;
    // the near map is drawn once where it lands.
    let periodic = params.periodic != 0u;
    let shift = select(vec2<f32>(0.0), period_shift(min(qa.xy, min(qb.xy, qc.xy)), params.map_origin_xz_m, l), periodic);
    var pos = me.xy + shift;
    if (snap) {
        pos = snap_corner((qa.xy + qb.xy + qc.xy) / 3.0 + shift, corner % 3u, params.map_origin_xz_m, texel);
    }
    let offset = select(vec2<f32>(0.0), wrap_offset(ii, l), periodic);
    let uv = (pos + offset - params.map_origin_xz_m) / params.map_size_m;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    if (landed < 0.5) {
        out.clip = vec4<f32>(-2.0, -2.0, 0.0, 1.0);
    }
    return out;
}

@fragment
fn fs(v: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(v.factor, 0.0, 0.0, 0.0);
}
