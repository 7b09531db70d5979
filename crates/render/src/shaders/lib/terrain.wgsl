// The sea floor: flat, or a base (the depth, or a heightmap) + fBM relief +
// smooth rock mounds, as a signed-distance bound for sphere tracing. Shared by
// every pass that meets the floor; each entry point fills `terrain` (the
// generated `Terrain`) from its uniforms first, and every pass that includes
// this file binds the heightmap at binding 30, `terrain_heightmap` (a 1×1 texture
// when the floor has none). CPU twin: undersea_world::terrain, ::heightmap.

#include "gen/types.wgsl"

var<private> terrain: Terrain;

// Elevations y [m] per (column = x, row = z), read with textureLoad (r32float);
// level 1 holds the slope tiles in its corner (`heightmap_slope`).
@group(0) @binding(30) var terrain_heightmap: texture_2d<f32>;

// Bilinear elevation of the heightmap at xz, clamped to its extent, blending
// to the base depth across the skirt outside it (undersea_world::heightmap::Heightmap::height).
fn heightmap_base(xz: vec2<f32>) -> f32 {
    let n = terrain.hm_size;
    let last = vec2<f32>(f32(n.x - 1u), f32(n.y - 1u));
    let uv = clamp((xz - terrain.hm_origin_xz) / terrain.hm_cell_m, vec2<f32>(0.0), last);
    let i0 = min(vec2<u32>(floor(uv)), n - 2u);
    let f = uv - vec2<f32>(i0);
    let y00 = textureLoad(terrain_heightmap, vec2<i32>(i0), 0).x;
    let y10 = textureLoad(terrain_heightmap, vec2<i32>(i0 + vec2<u32>(1u, 0u)), 0).x;
    let y01 = textureLoad(terrain_heightmap, vec2<i32>(i0 + vec2<u32>(0u, 1u)), 0).x;
    let y11 = textureLoad(terrain_heightmap, vec2<i32>(i0 + vec2<u32>(1u, 1u)), 0).x;
    let a = y00 + (y10 - y00) * f.x;
    let b = y01 + (y11 - y01) * f.x;
    let h = a + (b - a) * f.y;
    let hi = terrain.hm_origin_xz + terrain.hm_cell_m * last;
    let out = max(max(terrain.hm_origin_xz - xz, xz - hi), vec2<f32>(0.0));
    let w = min(length(out) / terrain.hm_skirt_m, 1.0);
    return h + (-terrain.depth_m - h) * w;
}

// A miss.
const INF: f32 = 1e30;

// The heightmap's slope bound at xz and how far [m, horizontally] a step may
// go under it: an inner tile's bound over itself and its eight neighbours
// within one tile's width, else the global bound with no limit. A tile is inner
// when it and the full tiles on either side lie in the grid (a step from it
// cannot reach the edge: a short last tile and the skirt's ramp lie beyond).
// CPU twin: Heightmap::slope_bound_at.
fn heightmap_slope(xz: vec2<f32>) -> vec2<f32> {
    let uv = (xz - terrain.hm_origin_xz) / terrain.hm_cell_m;
    let last = vec2<f32>(f32(terrain.hm_size.x - 1u), f32(terrain.hm_size.y - 1u));
    if (terrain.kind != 2u || !(all(uv >= vec2<f32>(0.0)) && all(uv <= last))) {
        return vec2<f32>(terrain.hm_grad_bound, INF);
    }
    let tile = min(vec2<u32>(uv / f32(HM_TILE_CELLS)), terrain.hm_tiles - 1u);
    let full = (terrain.hm_size - 1u) / HM_TILE_CELLS;
    if (any(tile == vec2<u32>(0u)) || any(tile + 2u > full)) {
        return vec2<f32>(terrain.hm_grad_bound, INF);
    }
    let g = textureLoad(terrain_heightmap, vec2<i32>(tile), 1).x;
    return vec2<f32>(g, f32(HM_TILE_CELLS) * min(terrain.hm_cell_m.x, terrain.hm_cell_m.y));
}

fn hash2(p: vec2<f32>) -> f32 {
    let q = fract(p * vec2<f32>(0.1031, 0.1030) + terrain.seed * 0.0137);
    let r = q + dot(q, q.yx + 33.33);
    return fract((r.x + r.y) * r.x);
}

fn value_noise(p: vec2<f32>) -> f32 {
    let i = floor(p);
    let f = p - i;
    let u = f * f * (3.0 - 2.0 * f);
    let a = hash2(i);
    let b = hash2(i + vec2<f32>(1.0, 0.0));
    let c = hash2(i + vec2<f32>(0.0, 1.0));
    let e = hash2(i + vec2<f32>(1.0, 1.0));
    return mix(mix(a, b, u.x), mix(c, e, u.x), u.y);
}

// Floor height y(x, z) [m] (negative): base depth plus fBM relief in [-relief, relief].
fn floor_height(xz: vec2<f32>) -> f32 {
    if (terrain.kind == 0u) {
        return -terrain.depth_m;
    }
    var base = -terrain.depth_m;
    if (terrain.kind == 2u) {
        base = heightmap_base(xz);
        if (terrain.relief_m == 0.0) {
            return base;
        }
    }
    var p = xz / terrain.feature_m;
    var amp = 0.5;
    var h = 0.0;
    for (var o = 0; o < 4; o += 1) {
        h += amp * (2.0 * value_noise(p) - 1.0);
        p = p * 2.03 + vec2<f32>(17.1, 3.7);
        amp *= 0.5;
    }
    return base + terrain.relief_m * h / 0.9375;
}

// Rocks: at most one per grid cell of 4 r, a smooth mound
// h = H (1 - (rho/R)^2)^2 with H = 0.8 R, R = r (0.6 ... 1.3) kept inside its
// cell (jitter ±0.15 cell), so only the point's own cell is evaluated.
// Returns (mound height [m], rock weight 0..1).
fn rock_mound(xz: vec2<f32>) -> vec2<f32> {
    if (terrain.rock_density <= 0.0) {
        return vec2<f32>(0.0);
    }
    let r = terrain.rock_radius_m;
    let cell = 4.0 * r;
    let c = floor(xz / cell);
    if (hash2(c * 1.7 + 0.3) >= terrain.rock_density) {
        return vec2<f32>(0.0);
    }
    let jitter = vec2<f32>(hash2(c + 11.0), hash2(c + 23.0)) - 0.5;
    let centre = (c + 0.5 + 0.3 * jitter) * cell;
    let radius = r * (0.6 + 0.7 * hash2(c + 5.0));
    let s = length(xz - centre) / radius;
    if (s >= 1.0) {
        return vec2<f32>(0.0);
    }
    let k = 1.0 - s * s;
    return vec2<f32>(0.8 * radius * k * k, smoothstep(0.0, 0.35, k));
}

// (signed distance bound, rock weight 0..1) of the terrain y = floor + mound.
fn terrain_sdf(p: vec3<f32>) -> vec2<f32> {
    var rock = vec2<f32>(0.0);
    if (terrain.kind != 0u) {
        rock = rock_mound(p.xz);
    }
    let d = (p.y - floor_height(p.xz) - rock.x) * terrain_distance_scale();
    return vec2<f32>(d, rock.y);
}

// Slope bound of what lies on top of the base: the fBM relief's, the mounds'.
fn terrain_detail_slope() -> f32 {
    var g = terrain.relief_m * DETAIL_RELIEF_SLOPE / terrain.feature_m;
    if (terrain.kind != 0u && terrain.rock_density > 0.0) {
        g += DETAIL_ROCK_SLOPE;
    }
    return g;
}

// 1 / sqrt(1 + G²) for the Lipschitz bound G of the whole height field (the
// detail's and the heightmap's steepest cell edge and skirt ramp). The vertical
// gap times this is a distance bound.
fn terrain_distance_scale() -> f32 {
    let g = terrain_detail_slope() + terrain.hm_grad_bound;
    return inverseSqrt(1.0 + g * g);
}

fn intersect_terrain(o: vec3<f32>, d: vec3<f32>, tmax: f32) -> f32 {
    if (terrain.kind == 0u) {
        let y = -terrain.depth_m;
        if (d.y >= 0.0 || o.y <= y) {
            return INF;
        }
        let t = (y - o.y) / d.y;
        return select(INF, t, t <= tmax);
    }
    // Trace only the part of the ray inside the floor's band (a heightmap's can be tall).
    var t = 0.0;
    var t_end = tmax;
    if (abs(d.y) > 1e-6) {
        let ta = (terrain.bottom_m - 1e-3 - o.y) / d.y;
        let tb = (terrain.top_m + 1e-3 - o.y) / d.y;
        t = max(min(ta, tb), 0.0);
        t_end = min(tmax, max(ta, tb));
    } else if (o.y > terrain.top_m || o.y < terrain.bottom_m) {
        return INF;
    }
    if (t > t_end) {
        return INF;
    }
    return trace_floor(o, d, t, t_end);
}

// The first hit of the relief floor (SDF reef or heightmap) in [t0, t_end]:
// sphere tracing on a bound of how fast the vertical gap falls along this ray
// (the local slope tile's, the relief's and the rocks' slope bounds), a hit
// decided on the vertical gap (within 1 mm per metre of range), so that a
// grazing ray passing just over a crest goes on instead of stopping above it;
// a ray that uses up its steps ends with a fixed march of the gap's sign and
// bisection (no leak through the floor). Secant steps make the hit exact.
// CPU twin: undersea_world::Floor::intersect.
fn trace_floor(o: vec3<f32>, d: vec3<f32>, t0: f32, t_end: f32) -> f32 {
    let extra = terrain_detail_slope();
    let horizontal = max(length(d.xz), 1e-6);
    var t = t0;
    for (var i = 0; i < 256; i += 1) {
        let p = o + d * t;
        let gap = terrain_gap(p);
        if (gap < 1e-3 * (1.0 + t)) {
            return refine_terrain_hit(o, d, t);
        }
        // Along the ray the gap falls at most at −d.y + g |d.xz| per metre while
        // the ray stays within the slope's reach.
        let slope = heightmap_slope(p.xz);
        let fall = -d.y + (slope.x + extra) * horizontal;
        let reach = slope.y / horizontal;
        t += select(reach, min(gap / fall, reach), fall > 0.0);
        if (t > t_end) {
            return INF;
        }
    }
    let n = 96;
    let dt = (t_end - t) / f32(n);
    var ta = t;
    for (var k = 1; k <= n; k += 1) {
        let tb = t + dt * f32(k);
        if (terrain_gap(o + d * tb) <= 0.0) {
            var lo = ta;
            var hi = tb;
            for (var b = 0; b < 20; b += 1) {
                let mid = 0.5 * (lo + hi);
                if (terrain_gap(o + d * mid) > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return lo;
        }
        ta = tb;
    }
    return INF;
}

// The vertical gap p.y − floor(p.xz) [m] (the rocks included).
fn terrain_gap(p: vec3<f32>) -> f32 {
    var y = floor_height(p.xz);
    if (terrain.rock_density > 0.0) {
        y += rock_mound(p.xz).x;
    }
    return p.y - y;
}

// Secant steps on the vertical gap from a sphere-tracing stop t (just above the
// floor, within 1e-3 (1 + t) of it): a heightmap's depth is then exact to well under 1 cm.
fn refine_terrain_hit(o: vec3<f32>, d: vec3<f32>, t0: f32) -> f32 {
    var t = t0;
    var g0 = terrain_gap(o + d * t);
    let dt = 0.01;
    for (var k = 0; k < 3; k += 1) {
        let slope = (terrain_gap(o + d * (t + dt)) - g0) / dt;
        if (slope >= -1e-4) {
            break;
        }
        // A grazing ray's secant can jump past a crest onto a floor that drops
        // away: take a step only where it brings the ray closer to the floor.
        let t1 = max(t - g0 / slope, 0.0);
        let g1 = terrain_gap(o + d * t1);
        if (abs(g1) >= abs(g0)) {
            break;
        }
        t = t1;
        g0 = g1;
    }
    return t;
}

fn terrain_normal(p: vec3<f32>) -> vec3<f32> {
    let e = 0.02;
    return normalize(vec3<f32>(
        terrain_sdf(p + vec3<f32>(e, 0.0, 0.0)).x - terrain_sdf(p - vec3<f32>(e, 0.0, 0.0)).x,
        terrain_sdf(p + vec3<f32>(0.0, e, 0.0)).x - terrain_sdf(p - vec3<f32>(0.0, e, 0.0)).x,
        terrain_sdf(p + vec3<f32>(0.0, 0.0, e)).x - terrain_sdf(p - vec3<f32>(0.0, 0.0, e)).x));
}

