// Volumetric caustics, step 5 (compute): the light beams between specular
// (surface) and caustic triangles, cut at horizontal slices z = depth. The
// beams come from a coarse photon grid and each is tessellated adaptively:
// k² sub-beams per coarse triangle and slice, k a power of two up to K, chosen
// from the beam's compression ratio at that slice (focused beams have
// non-linear interiors) and from its size on screen and in the slice map (no
// sub-beam smaller than ~2 pixels or one texel). Sub-beam corners are photons
// of the fine grid (coarse × K, photons.wgsl `beam_photons`), so neighbouring
// tessellations share their photons.
//
// Output per slice: a base region with one record per coarse triangle (the
// untessellated beam, or an empty record when it was tessellated) and an
// extra region that tessellated beams allocate from. The extra region has room
// for every beam at the most subdivision (the host lowers that maximum to fit
// its memory budget), so allocation never fails and the result does not
// depend on the order of the atomics; should it fail, the beam stays
// untessellated and no flux is dropped. The records are splatted by volume.wgsl.
// The slices come in two sets with one record layout: the periodic slices of
// the finest cascade (records moved into the period, splatted in 4 wrapped
// copies) and the camera-centred window's through every cascade (records where
// they fall, one copy); each slice says its grid, first photon and first record.
#include "gen/types.wgsl"
#include "lib/photon.wgsl"

// VolumeParams comes from the generated prelude (its Rust definition in caustics/mod.rs).

struct DrawArgs {
    vertex_count: u32,
    instance_count: u32,
    first_vertex: u32,
    first_instance: u32,
}

@group(0) @binding(0) var<storage, read> slices: array<VolumeParams>;
// The fine beam grids, (G K + 1)² photons each (the periodic one, then the window's).
@group(0) @binding(1) var<storage, read> photons: array<Photon>;
@group(0) @binding(2) var<storage, read_write> tris: array<BeamTri>;
@group(0) @binding(3) var<storage, read_write> extra_used: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> draws: array<DrawArgs>;

struct Crossing {
    // surface point, transmittance
    surface: vec4<f32>,
    // (x, z) where the beam edge crosses the slice, valid
    q: vec3<f32>,
}

fn crossing(p: VolumeParams, fine: vec2<i32>, gf: u32) -> Crossing {
    let depth = p.depth_m;
    let ph = photons[p.first_photon + u32(fine.y) * (gf + 1u) + u32(fine.x)];
    var c: Crossing;
    c.surface = ph.surface;
    c.q = vec3<f32>(0.0);
    if (ph.dir.y < -1e-4) {
        let t = (-depth - ph.surface.y) / ph.dir.y;
        let x = ph.surface.xyz + ph.dir.xyz * t;
        c.q = vec3<f32>(x.x, x.z, 1.0);
    }
    return c;
}

fn area2(a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> f32 {
    let e1 = b - a;
    let e2 = c - a;
    return abs(e1.x * e2.y - e1.y * e2.x) * 0.5;
}

// The record of beam triangle (a, b, c) with horizontal grid area a_grid,
// moved into the period when the slice is periodic.
fn beam_tri(p: VolumeParams, a: Crossing, b: Crossing, c: Crossing, a_grid: f32) -> BeamTri {
    let s = p.toward_sun;
    let a_perp = abs(dot(cross(b.surface.xyz - a.surface.xyz, c.surface.xyz - a.surface.xyz), s)) * 0.5;
    let a_caustic = area2(a.q.xy, b.q.xy, c.q.xy);
    let t = (a.surface.w + b.surface.w + c.surface.w) / 3.0;
    let landed = a.q.z * b.q.z * c.q.z;
    let flux = beam_flux(t, a_perp, a_grid, p.flat_transmittance, s.y);
    let snap = snapped(flux, a_grid, a_caustic, p.texel_m);
    let factor = beam_factor(flux, a_grid, a_caustic, snap, p.texel_m, p.max_compression) * landed;
    var shift = vec2<f32>(0.0);
    if (p.periodic != 0u) {
        shift = period_shift(min(a.q.xy, min(b.q.xy, c.q.xy)), p.map_origin_xz_m, p.grid.period_m);
    }
    if (snap) {
        let centroid = (a.q.xy + b.q.xy + c.q.xy) / 3.0 + shift;
        return BeamTri(snap_corner(centroid, 0u, p.map_origin_xz_m, p.texel_m), snap_corner(centroid, 1u, p.map_origin_xz_m, p.texel_m), snap_corner(centroid, 2u, p.map_origin_xz_m, p.texel_m), factor, 0.0);
    }
    return BeamTri(a.q.xy + shift, b.q.xy + shift, c.q.xy + shift, factor, 0.0);
}

// Subdivisions per side of a coarse beam with caustic factor `factor` whose
// cross-section is centred at `centre` (a power of two ≤ K). A beam whose
// factor is far from 1 (focused, or spread by a fold between its corners) has
// an interior that its corners do not describe: it wants sqrt(max(f, 1/f))
// subdivisions, but never sub-beams narrower (unfocused width, one coarse
// cell) than ~2 pixels on screen or one texel of the slice map.
fn tessellation(p: VolumeParams, factor: f32, centre: vec2<f32>) -> u32 {
    let kmax = p.max_subdivisions;
    let width_m = p.grid.period_m / f32(p.grid.cells);
    let dist = max(distance(vec3<f32>(centre.x, -p.depth_m, centre.y), p.camera_m), 0.1);
    let width_px = width_m / (dist * p.pixel_angle_rad);
    let focus = sqrt(max(factor, 1.0 / max(factor, 1e-6)));
    let want = min(focus, min(width_px * 0.5, width_m / p.texel_m));
    var k = 1u;
    while (k < kmax && f32(k) < want) {
        k *= 2u;
    }
    return k;
}

@compute @workgroup_size(64, 1, 1)
fn build_beams(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = slices[gid.y];
    let g = p.grid.cells;
    let kmax = p.max_tessellation;
    let base_count = 2u * g * g;
    let tri = gid.x;
    if (tri >= base_count) {
        return;
    }
    let gf = g * kmax;
    let cap = p.extra_capacity;
    let slice_base = p.first_record;
    let cell = tri / 2u;
    // Coarse corners in fine-grid units: origin A and edge steps AB, AC.
    let k0 = i32(kmax);
    var a0 = vec2<i32>(i32(cell % g) * k0, i32(cell / g) * k0);
    var ab = vec2<i32>(0, k0);
    var ac = vec2<i32>(k0, 0);
    if (tri % 2u == 1u) {
        // (10, 01, 11): A = 11, AB = −x, AC = −z.
        a0 = a0 + vec2<i32>(k0, k0);
        ab = vec2<i32>(-k0, 0);
        ac = vec2<i32>(0, -k0);
    }
    let ca = crossing(p, a0, gf);
    let cb = crossing(p, a0 + ab, gf);
    let cc = crossing(p, a0 + ac, gf);
    let cell_m = p.grid.period_m / f32(g);
    let a_grid = 0.5 * cell_m * cell_m;
    let coarse = beam_tri(p, ca, cb, cc, a_grid);
    var k = 1u;
    if (coarse.factor > 0.0) {
        k = tessellation(p, coarse.factor, (ca.q.xy + cb.q.xy + cc.q.xy) / 3.0);
    }
    var start = cap;
    if (k > 1u) {
        start = atomicAdd(&extra_used[gid.y], k * k);
    }
    if (k == 1u || start + k * k > cap) {
        tris[slice_base + tri] = coarse;
        return;
    }
    tris[slice_base + tri] = BeamTri(vec2<f32>(0.0), vec2<f32>(0.0), vec2<f32>(0.0), 0.0, 0.0);
    let step = i32(kmax / k);
    let sub_grid = a_grid / f32(k * k);
    var slot = 0u;
    for (var r = 0u; r < k; r += 1u) {
        for (var m = 0u; m < 2u * (k - r) - 1u; m += 1u) {
            // Even m: upward sub-triangle, odd m: downward, in lattice units (i along AB, j along AC).
            let c = m / 2u;
            var lat = array<vec2<i32>, 3>(vec2<i32>(i32(c), i32(r)), vec2<i32>(i32(c) + 1, i32(r)), vec2<i32>(i32(c), i32(r) + 1));
            if (m % 2u == 1u) {
                lat = array<vec2<i32>, 3>(vec2<i32>(i32(c) + 1, i32(r)), vec2<i32>(i32(c) + 1, i32(r) + 1), vec2<i32>(i32(c), i32(r) + 1));
            }
            var cs: array<Crossing, 3>;
            for (var i = 0u; i < 3u; i += 1u) {
                let f = a0 + (ab * lat[i].x + ac * lat[i].y) / k0 * step;
                cs[i] = crossing(p, f, gf);
            }
            tris[slice_base + base_count + start + slot] = beam_tri(p, cs[0], cs[1], cs[2], sub_grid);
            slot += 1u;
        }
    }
}

// One draw per slice for the extra region: 3 vertices per allocated triangle,
// 4 wrapped copies of a periodic slice, 1 of the window's.
@compute @workgroup_size(64, 1, 1)
fn finish_beams(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= arrayLength(&draws)) {
        return;
    }
    let p = slices[gid.x];
    let g = p.grid.cells;
    let cap = p.extra_capacity;
    let used = min(atomicLoad(&extra_used[gid.x]), cap);
    draws[gid.x] = DrawArgs(3u * used, select(1u, 4u, p.periodic != 0u), 3u * (2u * g * g), 0u);
}
