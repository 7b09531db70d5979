// Volumetric caustics, step 5: the light beams between specular (surface) and
// caustic triangles, cut at one horizontal slice z = depth and splatted like
// the floor map (additive, periodic). The beams come from a coarse photon grid
// and each is tessellated adaptively: k² sub-beams per coarse triangle, k a
// power of two up to K, chosen from the beam's compression ratio at this
// slice (focused beams have non-linear interiors) and from its size on screen
// and in the slice map (no sub-beam smaller than ~2 pixels or one texel).
// Sub-beam corners are photons of the fine grid (coarse × K, photons.wgsl
// `beam_photons`), so neighbouring tessellations share their photons.
#include "lib/photon.wgsl"

struct VolumeParams {
    // toward the sun; w: Fresnel transmittance of a flat surface for the sun
    sun_dir: vec4<f32>,
    // photon origin x, z, period L [m], coarse grid G
    grid: vec4<f32>,
    // most tessellation K (power of two), max compression, slice depth [m], map texel [m]
    tess: vec4<f32>,
    // slice map origin x, z [m], pixel angle [rad], unused
    map: vec4<f32>,
    // camera position [m], unused
    camera: vec4<f32>,
}

struct Photon {
    surface: vec4<f32>,
    dir: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: VolumeParams;
// The fine beam grid, (G K + 1)² photons.
@group(0) @binding(1) var<storage, read> photons: array<Photon>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) factor: f32,
}

struct Crossing {
    // surface point, transmittance
    surface: vec4<f32>,
    // (x, z) where the beam edge crosses the slice, valid
    q: vec3<f32>,
}

fn crossing(fine: vec2<u32>) -> Crossing {
    let gf = u32(params.grid.w * params.tess.x);
    let ph = photons[fine.y * (gf + 1u) + fine.x];
    var c: Crossing;
    c.surface = ph.surface;
    c.q = vec3<f32>(0.0);
    if (ph.dir.y < -1e-4) {
        let t = (-params.tess.z - ph.surface.y) / ph.dir.y;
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

struct Beam {
    factor: f32,
    landed: f32,
    a_caustic: f32,
}

// Caustic factor of the beam triangle with corners a, b, c and grid area a_grid.
fn beam(a: Crossing, b: Crossing, c: Crossing, a_grid: f32) -> Beam {
    let s = params.sun_dir.xyz;
    let a_perp = abs(dot(cross(b.surface.xyz - a.surface.xyz, c.surface.xyz - a.surface.xyz), s)) * 0.5;
    let a_caustic = area2(a.q.xy, b.q.xy, c.q.xy);
    let t = (a.surface.w + b.surface.w + c.surface.w) / 3.0;
    return Beam(beam_factor(t, a_perp, a_grid, a_caustic, params.sun_dir.w, s.y, params.tess.y), a.q.z * b.q.z * c.q.z, a_caustic);
}

// Subdivisions per side of a coarse beam (a power of two ≤ K).
fn tessellation(coarse: Beam, centre: vec2<f32>) -> u32 {
    let kmax = u32(params.tess.x);
    let size_m = sqrt(2.0 * coarse.a_caustic);
    let p = vec3<f32>(centre.x, -params.tess.z, centre.y);
    let dist = max(distance(p, params.camera.xyz), 0.1);
    let size_px = size_m / (dist * params.map.z);
    let want = min(sqrt(max(coarse.factor, 1.0)), min(size_px * 0.5, size_m / params.tess.w));
    var k = 1u;
    while (k < kmax && f32(k) < want) {
        k *= 2u;
    }
    return k;
}

@vertex
fn vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VertexOut {
    let g = u32(params.grid.w);
    let kmax = u32(params.tess.x);
    let sub = vi / 3u;
    let corner = vi % 3u;
    let tri = sub / (kmax * kmax);
    let slot = sub % (kmax * kmax);
    let cell = tri / 2u;
    let upper = tri % 2u;
    // Coarse corners in fine-grid units: origin A and edge steps AB, AC.
    let cx = cell % g;
    let cz = cell / g;
    var a0 = vec2<i32>(i32(cx * kmax), i32(cz * kmax));
    var ab = vec2<i32>(0, i32(kmax));
    var ac = vec2<i32>(i32(kmax), 0);
    if (upper == 1u) {
        // (10, 01, 11): A = 11, AB = −x, AC = −z.
        a0 = a0 + vec2<i32>(i32(kmax), i32(kmax));
        ab = vec2<i32>(-i32(kmax), 0);
        ac = vec2<i32>(0, -i32(kmax));
    }
    let ca = crossing(vec2<u32>(a0));
    let cb = crossing(vec2<u32>(a0 + ab));
    let cc = crossing(vec2<u32>(a0 + ac));
    let cell_m = params.grid.z / f32(g);
    let coarse = beam(ca, cb, cc, 0.5 * cell_m * cell_m);
    let k = tessellation(coarse, (ca.q.xy + cb.q.xy + cc.q.xy) / 3.0);
    var out: VertexOut;
    out.clip = vec4<f32>(-2.0, -2.0, 0.0, 1.0);
    out.factor = 0.0;
    if (slot >= k * k || coarse.landed < 0.5) {
        return out;
    }
    // Slot → row r, position m in the row; even m: upward, odd m: downward sub-triangle.
    var r = 0u;
    while ((r + 1u) * (2u * k - r - 1u) <= slot) {
        r += 1u;
    }
    let m = slot - r * (2u * k - r);
    let c = m / 2u;
    var lat = array<vec2<u32>, 3>(vec2<u32>(c, r), vec2<u32>(c + 1u, r), vec2<u32>(c, r + 1u));
    if (m % 2u == 1u) {
        lat = array<vec2<u32>, 3>(vec2<u32>(c + 1u, r), vec2<u32>(c + 1u, r + 1u), vec2<u32>(c, r + 1u));
    }
    let step = i32(kmax / k);
    var cs: array<Crossing, 3>;
    for (var i = 0u; i < 3u; i += 1u) {
        let f = a0 + (ab * i32(lat[i].x) + ac * i32(lat[i].y)) / i32(kmax) * step;
        cs[i] = crossing(vec2<u32>(f));
    }
    let kk = f32(k * k);
    let b = beam(cs[0], cs[1], cs[2], 0.5 * cell_m * cell_m / kk);
    if (b.landed < 0.5) {
        return out;
    }
    out.factor = b.factor;
    let l = params.grid.z;
    let shift = period_shift(min(cs[0].q.xy, min(cs[1].q.xy, cs[2].q.xy)), params.map.xy, l) + wrap_offset(ii, l);
    let uv = (cs[corner].q.xy + shift - params.map.xy) / l;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    return out;
}

@fragment
fn fs(v: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(v.factor, 0.0, 0.0, 0.0);
}
