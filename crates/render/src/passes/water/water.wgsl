// The water-scene pass: per pixel, a camera ray through the sea surface,
// the water volume (single scattering of the refracted sun with the phase
// function, the in-scattering of all other light from the light-field table
// of the radiative-transfer solve, Hillaire's energy-conserving step
// integration with exact optical depths from the tabulated tau(z)), the
// terrain (sphere-traced SDF, Lambertian, lit by the sun's beam and the light
// field's diffuse irradiance) and the sky. Spectral in band_count bands until
// the final XYZ. Equations: docs/rendering.md, docs/light_field.md.
#include "gen/types.wgsl"
#include "lib/complex.wgsl"
#include "lib/optics.wgsl"
#include "lib/terrain.wgsl"
#include "lib/ocean.wgsl"
#include "lib/caustics.wgsl"
#include "lib/housing.wgsl"
#include "lib/lights.wgsl"
#include "lib/light_field.wgsl"
#include "water/bindings.wgsl"
#include "lib/objects.wgsl"
#include "water/tables.wgsl"
#include "water/sky.wgsl"
#include "water/surface.wgsl"


// The sun's disk blurs a caustic pattern with depth: each point of the floor
// at depth z sees the refracted disk (angular radius a_w = a cos(theta_a) /
// (n cos(theta_w)), Snell's law differentiated) through a patch of surface of
// radius r = z a_w / cos^2(theta_w) on the horizontal. As a box filter of the
// same variance (a disk's r^2/4 = a box's w^2/12): w = sqrt(3) r [m].
fn sun_blur_m(depth_m: f32) -> f32 {
    let a_air = acos(frame.sun.cos_radius);
    let cos_w = frame.sun.cos_water;
    let a_w = a_air * max(frame.sun.dir.y, 0.0) / (frame.medium.ior * cos_w);
    return sqrt(3.0) * max(depth_m, 0.0) * a_w / (cos_w * cos_w);
}

// Fraction of the outer edge of the near map over which it hands over to the periodic map.
const NEAR_FADE: f32 = 0.15;

// The floor's caustic factor at xz, prefiltered over `footprint_m`: the
// camera-centred near map (every cascade) where it lies, handing over to the
// periodic map of the finest cascade over its outer NEAR_FADE.
fn floor_caustic(xz: vec2<f32>, footprint_m: f32) -> f32 {
    let far = caustic_factor_filtered(caustics_map, frame.caustics.map_origin_xz, frame.caustics.period_m, xz, footprint_m);
    if (frame.caustics.near_enabled == 0u) {
        return far;
    }
    let u = (xz - frame.caustics.near_origin_xz) / frame.caustics.near_size_m;
    let edge = min(min(u.x, 1.0 - u.x), min(u.y, 1.0 - u.y));
    let w = clamp(edge / NEAR_FADE, 0.0, 1.0);
    let near = caustic_factor_filtered(caustics_near, frame.caustics.near_origin_xz, frame.caustics.near_size_m, xz, footprint_m);
    return mix(far, near, w);
}

// Points per march step at which the sun beam's caustic factor is read (the
// spectral sources between them are smooth, the shafts are not), at most
// VOLUME_SUBSTEPS times as many in a frame that stands alone, and their
// spacing there [m] (the shafts are decimetres wide).
const SHAFT_POINTS: u32 = 3u;
const VOLUME_SUBSTEPS: u32 = 4u;
const VOLUME_SUBSTEP_M: f32 = 0.25;

// Beam irradiance at p relative to a flat surface: linear between the slices
// (1 at the surface, 1 below the deepest slice, where the beams have blurred).
fn volume_caustic(p: vec3<f32>) -> f32 {
    let slices = frame.caustics.slices;
    if (slices == 0u) {
        return 1.0;
    }
    let spacing = frame.caustics.slice_spacing_m;
    let k = max(-p.y, 0.0) / spacing;
    let k0 = u32(floor(k));
    let f = k - f32(k0);
    let c0 = volume_slice(p, k0);
    let c1 = volume_slice(p, k0 + 1u);
    return mix(c0, c1, f);
}

// Slice k (0 = the surface, where C = 1) where the beam through p crosses it:
// p moved along the refracted sun direction to the slice's depth, so shafts
// stay shafts between slices. The camera-centred window (every cascade) where
// it lies, handing over to the periodic slice of the finest cascade over its
// outer NEAR_FADE.
fn volume_slice(p: vec3<f32>, k: u32) -> f32 {
    let slices = frame.caustics.slices;
    if (k == 0u || k > slices) {
        return 1.0;
    }
    let spacing = frame.caustics.slice_spacing_m;
    let z_k = f32(k) * spacing;
    let cos_w = frame.sun.cos_water;
    let run = frame.sun.dir_water.xz * (z_k / cos_w);
    let q = p.xz + frame.sun.dir_water.xz * ((z_k - max(-p.y, 0.0)) / cos_w);
    var w = 0.0;
    var near = 0.0;
    if (frame.caustics.window_enabled != 0u) {
        let size = frame.caustics.window_size_m;
        let origin = frame.caustics.window_origin_xz + run;
        let u = (q - origin) / size;
        let edge = min(min(u.x, 1.0 - u.x), min(u.y, 1.0 - u.y));
        w = clamp(edge / NEAR_FADE, 0.0, 1.0);
        if (w > 0.0) {
            near = slice_bilinear(q, origin, size, i32(slices + k - 1u), false);
        }
    }
    if (w >= 1.0) {
        return near;
    }
    let far = slice_bilinear(q, frame.caustics.volume_origin_xz + run, frame.caustics.period_m, i32(k - 1u), true);
    return mix(far, near, w);
}

// The caustic factor on an object's facet at p: the beams' irradiance at p's
// own depth relative to a flat sea (the volume slices, which the beams cross
// whatever the facet's tilt), box-filtered over `footprint_m` by 2 × 2 taps in
// x, z. The floor map holds the pattern at the floor's depth, so it serves
// only below the deepest slice or with the volume off.
fn object_caustic(p: vec3<f32>, footprint_m: f32) -> f32 {
    let slices = frame.caustics.slices;
    if (slices == 0u || -p.y > f32(slices) * frame.caustics.slice_spacing_m) {
        return floor_caustic(p.xz, footprint_m);
    }
    // Taps at ±w/4: the 2 × 2 set's variance (w/4)² per axis, near a box's w²/12.
    let h = 0.25 * footprint_m;
    var sum = 0.0;
    for (var j = 0u; j < 4u; j += 1u) {
        let o = vec2<f32>(select(-h, h, (j & 1u) != 0u), select(-h, h, (j & 2u) != 0u));
        sum += volume_caustic(p + vec3<f32>(o.x, 0.0, o.y));
    }
    return 0.25 * sum;
}

// Layer `layer` of the volume slices at q, bilinear: a map of side `size_m`
// whose corner is `origin`, tiled (periodic) or clamped at its edges.
fn slice_bilinear(q: vec2<f32>, origin: vec2<f32>, size_m: f32, layer: i32, periodic: bool) -> f32 {
    let n = vec2<i32>(textureDimensions(caustics_volume));
    let uv = (q - origin) / size_m * vec2<f32>(n) - 0.5;
    let p0 = floor(uv);
    let fr = uv - p0;
    let i = vec2<i32>(p0);
    var t = array<vec2<i32>, 4>(i, i + vec2<i32>(1, 0), i + vec2<i32>(0, 1), i + vec2<i32>(1, 1));
    for (var j = 0; j < 4; j += 1) {
        t[j] = select(clamp(t[j], vec2<i32>(0), n - 1), (t[j] % n + n) % n, periodic);
    }
    let a = textureLoad(caustics_volume, t[0], layer, 0).x;
    let b = textureLoad(caustics_volume, t[1], layer, 0).x;
    let c = textureLoad(caustics_volume, t[2], layer, 0).x;
    let d = textureLoad(caustics_volume, t[3], layer, 0).x;
    return mix(mix(a, b, fr.x), mix(c, d, fr.x), fr.y);
}

// ---- the floor and the objects ------------------------------------------------

// The first solid along o + t d before tmax: the floor (tri = NO_TRIANGLE,
// t < INF) or an object (its hit); t = INF for neither.
fn first_solid(o: vec3<f32>, d: vec3<f32>, tmax: f32) -> ObjectHit {
    let tf = intersect_terrain(o, d, tmax);
    // (Called only when there are objects: on lavapipe the traversal's inlined
    // code costs even where it returns at once.)
    if (meshes.node_count > 0u) {
        let h = intersect_objects(o, d, min(tf, tmax));
        if (h.tri != NO_TRIANGLE) {
            return h;
        }
    }
    return ObjectHit(tf, NO_TRIANGLE, 0.0, 0.0);
}

// The distance to the first solid (floor or object) before tmax, INF for none.
fn intersect_solid(o: vec3<f32>, d: vec3<f32>, tmax: f32) -> f32 {
    return first_solid(o, d, tmax).t;
}

// The highest point of the floor and the objects [m].
fn solid_top() -> f32 {
    return max(select(terrain.top_m, -terrain.depth_m, terrain.kind == 0u), meshes.top_m);
}

// 1 if the refracted sun reaches p, 0 if the terrain or an object blocks it.
fn sun_visibility(p: vec3<f32>) -> f32 {
    if (terrain.kind == 0u && meshes.node_count == 0u) {
        return 1.0;
    }
    let l = -frame.sun.dir_water;
    let t_top = max(0.0, -p.y) / max(l.y, 1e-3);
    let t = intersect_solid(p + l * 0.05, l, min(t_top, 60.0));
    return select(1.0, 0.0, t < INF);
}

// The objects' shadow in the water: 0 where an object lies between p and the
// surface along the refracted sun (a traced ray, only below the objects' top,
// the only place one can), else 1. The floor's relief does not shadow the
// water here (the reference's does).
fn object_shadow(p: vec3<f32>) -> f32 {
    if (meshes.node_count == 0u || p.y >= meshes.top_m) {
        return 1.0;
    }
    let l = -frame.sun.dir_water;
    let t_top = (meshes.top_m - p.y) / max(l.y, 1e-3);
    return select(1.0, 0.0, intersect_objects(p, l, t_top).tri != NO_TRIANGLE);
}

// Directions per pixel in which the objects' occlusion of the diffuse light
// is traced (half cosine-distributed about the facet's normal, half in a cone
// about the refracted sun, where the diffuse light is brightest), the cone's
// half-angle, and how far [m].
const OCCLUSION_RAYS: u32 = 8u;
const OCCLUSION_CONE_COS: f32 = 0.8660254; // cos 30 deg
const OCCLUSION_RANGE_M: f32 = 30.0;

// The factor by which the objects change the diffuse irradiance E(n) on a
// facet at p (normal n, depth z), per band group: in the directions where an
// object lies, the facet sees the object's own diffuse light through the water
// between instead of the light field's. The light field's radiance arriving
// from w is the solve's L(z, -w), peaked around the refracted sun (an object
// toward the sun hides far more than its solid angle's share: 44-75% of E_d
// on the floor in a 2 m box's shadow, where a cosine-blurred E(w)/pi weighting
// gave 15-34%); an object's radiance is albedo/pi times the diffuse irradiance
// on its facet (its sun and the depth between are left out), and the water
// between scatters L(1 - T) toward p unless its middle is in the object's sun
// shadow (then it is taken as dark, as it is when the object lies toward the
// sun). The hidden part,
// the integral of (L - what is seen instead) cos over the blocked directions,
// is estimated from the two sample sets with the balance heuristic
// (sum f / (n_1 p_1 + n_2 p_2)) and subtracted from the solve's own E(n).
// The samples are turned and jittered per point (a hash of p) and per frame (u), so that
// a one-frame still has noise rather than one set of directions everywhere.
// 1 where no object is in reach.
fn diffuse_occlusion(p: vec3<f32>, n: vec3<f32>, z: f32, u: f32) -> array<vec4<f32>, 8> {
    var f: array<vec4<f32>, 8>;
    let groups = frame.light_field.groups;
    for (var g = 0u; g < groups; g += 1u) {
        f[g] = vec4<f32>(1.0);
    }
    if (meshes.node_count == 0u) {
        return f;
    }
    let nb = frame.image.band_count;
    // Two independent numbers per point and frame: the spiral's turn and the strata's jitter
    // (one number for both would put every frame's samples on one line through the strata).
    let turn = fract(u + pixel_hash(vec2<u32>(bitcast<u32>(p.x), bitcast<u32>(p.z) ^ bitcast<u32>(p.y))));
    let jitter = pixel_hash(vec2<u32>(bitcast<u32>(turn), bitcast<u32>(p.y) ^ 0x68bc21ebu));
    // Frames about the normal and about the direction toward the refracted sun.
    let l_sun = -frame.sun.dir_water;
    let t1 = normalize(select(vec3<f32>(n.z, 0.0, -n.x), vec3<f32>(0.0, -n.z, n.y), abs(n.x) < 0.7));
    let t2 = cross(n, t1);
    let s1 = normalize(select(vec3<f32>(l_sun.z, 0.0, -l_sun.x), vec3<f32>(0.0, -l_sun.z, l_sun.y), abs(l_sun.x) < 0.7));
    let s2 = cross(l_sun, s1);
    let half_n = OCCLUSION_RAYS / 2u;
    let cone_sr = 2.0 * PI * (1.0 - OCCLUSION_CONE_COS);
    let o = p + n * 0.01;
    let sm = depth_sample(z);
    var hidden: array<vec4<f32>, 8>;
    var any_hit = false;
    for (var i = 0u; i < OCCLUSION_RAYS; i += 1u) {
        let k = i % half_n;
        let phi = 2.3999632 * f32(k) + 2.0 * PI * turn;
        let q = (f32(k) + jitter) / f32(half_n);
        var w: vec3<f32>;
        if (i < half_n) {
            let r = sqrt(q);
            w = t1 * (r * cos(phi)) + t2 * (r * sin(phi)) + n * sqrt(max(0.0, 1.0 - r * r));
        } else {
            let c = 1.0 - q * (1.0 - OCCLUSION_CONE_COS);
            let sn = sqrt(max(0.0, 1.0 - c * c));
            w = s1 * (sn * cos(phi)) + s2 * (sn * sin(phi)) + l_sun * c;
        }
        w = normalize(w);
        let cos_n = dot(w, n);
        if (cos_n <= 0.0) {
            continue;
        }
        let hit = intersect_objects(o, w, OCCLUSION_RANGE_M);
        if (hit.tri == NO_TRIANGLE) {
            continue;
        }
        any_hit = true;
        // The two sets' densities at w [1/sr], n_1 p_1 + n_2 p_2.
        let in_cone = select(0.0, 1.0 / cone_sr, dot(w, l_sun) >= OCCLUSION_CONE_COS);
        let weight = cos_n / (f32(half_n) * (cos_n / PI + in_cone));
        let n_hit = object_normal(hit, w);
        let m = object_material(hit.tri);
        let uv = lf_direction(w);
        // The water between scatters the light field toward p where the sun reaches it
        // (its middle as the test): toward the sun it lies in the object's own shadow.
        let lit_between = object_shadow(o + w * (0.5 * hit.t));
        for (var g = 0u; g < groups; g += 1u) {
            let l = lf_radiance_group(uv, z, g);
            let e_hit = lf_facet_group(n_hit, z, g);
            var seen = vec4<f32>(0.0);
            for (var j = 0u; j < 4u; j += 1u) {
                let b = min(4u * g + j, nb - 1u);
                let tr = exp(-sigma_t_view(iop_s(sm, b)) * hit.t);
                seen[j] = object_albedo(m, b, nb) * e_hit[j] / PI * tr + l[j] * (1.0 - tr) * lit_between;
            }
            hidden[g] += weight * (l - seen);
        }
    }
    if (any_hit) {
        for (var g = 0u; g < groups; g += 1u) {
            let e = lf_facet_group(n, z, g);
            f[g] = max(vec4<f32>(0.0), vec4<f32>(1.0) - hidden[g] / max(e, vec4<f32>(1e-20)));
        }
    }
    return f;
}

// ---- artificial lights (docs/rendering.md, "artificial lights") ---------------

// Equiangular samples per light along a view segment.
const LIGHT_STEPS: u32 = 16u;

fn light_intensity(li: u32, b: u32) -> f32 {
    return lights[li].intensity[b / 4u][b % 4u];
}

// 1 if nothing of the terrain or the objects lies between x and the light at p (distance r).
fn light_visibility(x: vec3<f32>, p: vec3<f32>, r: f32) -> f32 {
    if ((terrain.kind == 0u && meshes.node_count == 0u) || r < 0.06) {
        return 1.0;
    }
    // Both ends above the highest solid (the top of the floor's band, Floor::band_m, and the objects'): nothing between them (no trace).
    let top = solid_top();
    if (x.y > top && p.y > top) {
        return 1.0;
    }
    let t = intersect_solid(x, (p - x) / r, r - 0.05);
    return select(1.0, 0.0, t < INF);
}

// Whether the light is in the water (a rig light carried above the surface lights nothing).
fn light_in_water(li: u32) -> bool {
    let p = lights[li].position_m;
    return p.y < surface_height(p.xz);
}

// Single scattering of light li along o + t d, t in [0, t_end], toward o:
// ∫ σ_s p(θ) I S(ω) V / r² e^{-τ(o→x) - τ(light→x)} dt over the part inside
// the cone, with the 1/r² taken exactly by the equiangular substitution and
// the attenuations those of the view (c − F b_p) from the tables.
fn light_scatter(o: vec3<f32>, d: vec3<f32>, t_end: f32, li: u32, u: f32) -> array<f32, MAX_BANDS> {
    var l: array<f32, MAX_BANDS>;
    let nb = frame.image.band_count;
    for (var b = 0u; b < nb; b += 1u) {
        l[b] = 0.0;
    }
    let light = lights[li];
    let p = light.position_m;
    if (!light_in_water(li)) {
        return l;
    }
    let span = cone_interval(o, d, t_end, p, light.axis, light.cos_outer);
    if (span.y <= span.x) {
        return l;
    }
    let eq = equiangular(o, d, p, span.x, span.y);
    let dth = (eq.w - eq.z) / f32(LIGHT_STEPS);
    let z_o = -o.y;
    let z_p = -p.y;
    var g_o: array<f32, MAX_BANDS>;
    var g_p: array<f32, MAX_BANDS>;
    for (var b = 0u; b < nb; b += 1u) {
        g_o[b] = integral_at(z_o, b).x;
        g_p[b] = integral_at(z_p, b).x;
    }
    let shift = fract(u + 0.5);
    for (var k = 0u; k < LIGHT_STEPS; k += 1u) {
        let t = eq.x + eq.y * tan(eq.z + (f32(k) + shift) * dth);
        let x = o + d * t;
        let r = length(x - p);
        let wl = (x - p) / max(r, 1e-6);
        let w = spot_profile(dot(wl, light.axis), light.cos_inner, light.cos_outer) * dth / eq.y;
        if (w <= 0.0) {
            continue;
        }
        let vis = light_visibility(x, p, r);
        if (vis <= 0.0) {
            continue;
        }
        let ph = phase_lookup(dot(wl, -d));
        let z_x = -x.y;
        // One depth look-up for every band.
        let sx = depth_sample(z_x);
        let inside = z_x <= frame.medium.max_depth_m;
        for (var b = 0u; b < nb; b += 1u) {
            let io = iop_s(sx, b);
            var g_x: f32;
            if (inside) {
                g_x = integral_s(sx, b).x;
            } else {
                g_x = integral_at(z_x, b).x;
            }
            let sig = sigma_t_view(io);
            let tau = step_optical_depth(g_o[b], g_x, sig, z_o, z_x, t) + step_optical_depth(g_p[b], g_x, sig, z_p, z_x, r);
            let phase = io.w * ph.y + (1.0 - io.w) * ph.x;
            l[b] += w * vis * io.y * phase * light_intensity(li, b) * exp(-tau);
        }
    }
    return l;
}

// Radiance reflected toward v by the solid at q (shading normal n, band base
// colours rho) from every light: f I S cos / r² e^{-τ} V, f the object's BRDF
// (`specular`) or the floor's rho / pi.
fn light_reflected(q: vec3<f32>, n: vec3<f32>, v: vec3<f32>, rho: array<f32, MAX_BANDS>, surf: ObjectSurface, specular: bool) -> array<f32, MAX_BANDS> {
    var e: array<f32, MAX_BANDS>;
    let nb = frame.image.band_count;
    for (var b = 0u; b < nb; b += 1u) {
        e[b] = 0.0;
    }
    for (var li = 0u; li < frame.image.light_count; li += 1u) {
        let light = lights[li];
        let p = light.position_m;
        let lv = p - q;
        let r = length(lv);
        let l = lv / max(r, 1e-6);
        let cos_n = dot(n, l);
        if (cos_n <= 0.0 || !light_in_water(li)) {
            continue;
        }
        let w = spot_profile(dot(-l, light.axis), light.cos_inner, light.cos_outer) * cos_n / max(r * r, 1e-6);
        if (w <= 0.0) {
            continue;
        }
        let vis = light_visibility(q + surf.g * 0.02, p, r);
        if (vis <= 0.0) {
            continue;
        }
        let terms = brdf_terms(surf, v, l);
        let z_q = -q.y;
        let z_p = -p.y;
        for (var b = 0u; b < nb; b += 1u) {
            let tau = step_optical_depth(integral_at(z_p, b).x, integral_at(z_q, b).x, sigma_t_view(iop_at(0.5 * (z_p + z_q), b)), z_p, z_q, r);
            let f = select(rho[b] / PI, brdf_eval(terms, rho[b], surf.metallic), specular);
            e[b] += f * w * vis * light_intensity(li, b) * exp(-tau);
        }
    }
    return e;
}

// Radiance reaching o along -d from the water between o and distance t_end
// (plus the lit floor at t_end when hit_floor), and the transmittance.
struct Segment {
    radiance: array<f32, MAX_BANDS>,
    transmittance: array<f32, MAX_BANDS>,
    // The floor's direct-sun term as seen at o without the caustic factor (XYZ),
    // the factor applied, the floor normal and the distance from the camera
    // (0: no floor) — what the screen-space caustics filter needs.
    floor_sun_xyz: vec3<f32>,
    floor_c: f32,
    floor_n: vec3<f32>,
    floor_t: f32,
    // The floor's radiance toward o before the segment's transmittance (0: no floor).
    floor_radiance: array<f32, MAX_BANDS>,
    // Length of the segment [m].
    length: f32,
    // The object triangle it ends on + 1 (0: the floor, or none).
    object_tri: u32,
}

// The angular radius [rad] of the disk of the pixel's footprint's solid angle
// in the water (set per pixel by render()).
var<private> footprint_rad: f32;

// The phase table toward the camera (cos_theta from the sun's propagation)
// averaged over the pixel's footprint, where the footprint reaches the forward
// peak: the sun's single-scattered aureole falls by orders of magnitude within a
// degree or two, and a pixel sees its mean over the footprint, not its value at
// the centre (a point sample on the sun's direction over-counts it, one beside
// it under-counts it). The footprint is a disk of the pixel's solid angle whose
// centre is theta from the forward direction; polar about that direction the
// mean is int p(t) t alpha(t) dt / int t alpha(t) dt, alpha(t) the arc of the
// circle of radius t inside the disk (as the table's own mean over the sun's
// disk, undersea_optics::gpu_tables::sun_disk_phase): for theta <= r over
// [0, theta + r] as (theta + r) s^3, beyond over [theta - r, theta + r] as
// theta - r cos(pi x). Beyond 8 radii the mean is p within about a^2/500 for
// p ~ theta^-a (0.5% for Petzold's a = 1.55) and the table is read as it is.
fn footprint_phase(cos_theta: f32) -> vec4<f32> {
    let r = footprint_rad;
    let theta = acos(clamp(cos_theta, -1.0, 1.0));
    if (r <= 0.0 || theta >= 8.0 * r) {
        return phase_lookup(cos_theta);
    }
    let n = 32u;
    var sum = vec4<f32>(0.0);
    var norm = 0.0;
    for (var i = 0u; i < n; i += 1u) {
        let x = (f32(i) + 0.5) / f32(n);
        var t: f32;
        var dt: f32;
        if (theta <= r) {
            t = (theta + r) * x * x * x;
            dt = 3.0 * (theta + r) * x * x / f32(n);
        } else {
            t = theta - r * cos(PI * x);
            dt = r * PI * sin(PI * x) / f32(n);
        }
        var arc = 0.0;
        if (t <= r - theta) {
            arc = 2.0 * PI;
        } else if (theta > 0.0 && t > 0.0) {
            arc = 2.0 * acos(clamp((t * t + theta * theta - r * r) / (2.0 * t * theta), -1.0, 1.0));
        }
        let w = t * arc * dt;
        sum += phase_lookup(cos(t)) * w;
        norm += w;
    }
    if (norm <= 0.0) {
        return phase_lookup(cos_theta);
    }
    return sum / norm;
}

// The two sources of the march at one point, per band: (x) the refracted
// sun's (delta-M) beam, beam-normal, single-scattered with the whole phase
// function (without the caustic factor), (y) everything else, scattered in
// from the light field. io: the IOPs there, g: the view's (tau, int K_d),
// deficit: the delta-M beam's, lf_value: the light-field table's value toward
// the camera, ph: the phase table toward the camera.
fn march_sources(io: vec4<f32>, g: vec2<f32>, deficit: f32, lf_value: f32, ph: vec4<f32>, b: u32) -> vec2<f32> {
    let cos_w = frame.sun.cos_water;
    let beam = bands[b].ed_sun_below / cos_w * exp(-(g.x - deficit) / cos_w);
    let p = io.w * ph.y + (1.0 - io.w) * ph.x;
    return vec2<f32>(io.y * p * beam, diffuse_source(lf_value, g.y, b));
}

// int_0^1 S(x) e^{-dtau x} dx for a source S exponential in x from s0 to s1
// (e = e^{-dtau}): s0 (1 - e s1/s0) / a with a = dtau - ln(s1/s0) (x), and a
// (y, the integrand's own rate over the piece). Exact for a source e^{-K z}
// with K constant over the piece, which the sun's beam and the solved light
// field nearly are (their tables are linear between depth samples); a source
// that is zero at one end is taken linear in x instead.
fn exp_piece(s0: f32, s1: f32, dtau: f32, e: f32) -> vec2<f32> {
    // (A ratio beyond 10^±6 over one step is no exponential of a layer, and
    // would overflow e·r: taken linear too.)
    if (s0 <= 1e-30 || s1 <= 1e-30 || s1 > 1e6 * s0 || s0 > 1e6 * s1) {
        // Linear source: s0 int (1 - x) e^{-dtau x} + s1 int x e^{-dtau x}
        // (series below 0.05, where the closed form cancels in f32).
        if (dtau < 0.05) {
            return vec2<f32>(s0 * (0.5 - dtau * (1.0 / 6.0 - dtau / 24.0)) + s1 * (0.5 - dtau * (1.0 / 3.0 - dtau / 8.0)), dtau);
        }
        let d2 = dtau * dtau;
        return vec2<f32>((s0 * (dtau - 1.0 + e) + s1 * (1.0 - e * (1.0 + dtau))) / d2, dtau);
    }
    let r = s1 / s0;
    let a = dtau - log(r);
    if (abs(a) < 0.01) {
        return vec2<f32>(s0 * (1.0 - a * (0.5 - a * (1.0 / 6.0 - a / 24.0))), a);
    }
    return vec2<f32>(s0 * (1.0 - e * r) / a, a);
}

// The sun beam's factor averaged over the march piece [t0, t0 + h] of the ray
// o + t d: the volume caustics (the refracted sun's beams focused by the
// waves) times the objects' shadow, at SHAFT_POINTS points (up to
// VOLUME_SUBSTEPS times as many, VOLUME_SUBSTEP_M apart, in a frame that
// stands alone: fewer aliased the decimetre shafts into per-pixel noise),
// weighted by e^{-rate t}, the sun source's shape along the piece. The points
// move with the steps' jitter, so under temporal accumulation (shaft_fade = 0)
// they resolve the shafts over frames. Where the points are further apart
// than the slice spacing they average over many shafts, whose mean is 1
// (energy conservation), so in a lone frame the caustics fade to 1 there
// instead of aliasing into bands.
fn shaft_factor(o: vec3<f32>, d: vec3<f32>, t0: f32, h: f32, rate: f32) -> f32 {
    let shafts = frame.caustics.slices > 0u;
    let shadows = meshes.node_count > 0u;
    if (!shafts && !shadows) {
        return 1.0;
    }
    var n = SHAFT_POINTS;
    if (frame.march.shaft_fade != 0.0) {
        n = clamp(u32(ceil(h / VOLUME_SUBSTEP_M)), SHAFT_POINTS, SHAFT_POINTS * VOLUME_SUBSTEPS);
    }
    let h_sub = h / f32(n);
    let q = exp(clamp(-rate * h, -10.0, 10.0) / f32(n));
    var w = 1.0;
    var sum_c = 0.0;
    var sum_s = 0.0;
    var sum_w = 0.0;
    var shadow = 1.0;
    for (var j = 0u; j < n; j += 1u) {
        let p = o + d * (t0 + h_sub * (f32(j) + 0.5));
        // The objects' shadow (a traced ray) at SHAFT_POINTS of the n points,
        // held between them: the shafts need the finer points, the shadow's
        // edges do not pay for them.
        if (shadows && (j * SHAFT_POINTS) % n < SHAFT_POINTS) {
            shadow = object_shadow(p);
        }
        var c = shadow;
        if (shafts) {
            c *= volume_caustic(p);
        }
        sum_c += w * c;
        sum_s += w * shadow;
        sum_w += w;
        w *= q;
    }
    var fade = 0.0;
    if (shafts) {
        fade = frame.march.shaft_fade * clamp((h_sub - frame.caustics.slice_spacing_m) / frame.caustics.slice_spacing_m, 0.0, 1.0);
    }
    return mix(sum_c, sum_s, fade) / sum_w;
}

// The march covers T = min(t_end, the opaque distance) in `steps` steps
// uniform in s = sqrt(t / T), ds = 1 / steps, whose boundaries are shifted by
// u·ds (u in [0, 1), per frame and pixel, for temporal accumulation): steps + 1
// pieces [0, u ds], [u ds, (1 + u) ds], … in s; u = 0 is the plain march.
fn water_segment(o: vec3<f32>, d: vec3<f32>, t_end: f32, hit_floor: bool, obj: ObjectHit, steps: u32, t_offset: f32, u: f32) -> Segment {
    var seg: Segment;
    seg.object_tri = 0u;
    seg.floor_sun_xyz = vec3<f32>(0.0);
    seg.floor_c = 1.0;
    seg.floor_n = vec3<f32>(0.0);
    seg.floor_t = 0.0;
    seg.length = t_end;
    let nb = frame.image.band_count;
    for (var b = 0u; b < nb; b += 1u) {
        seg.radiance[b] = 0.0;
        seg.transmittance[b] = 1.0;
        seg.floor_radiance[b] = 0.0;
    }
    // The march ends where every band is opaque (a floor beyond is invisible),
    // and its steps are uniform in s with t = T s²: short near the camera, where
    // the light that arrives comes from when the water is turbid.
    let t_march = min(t_end, frame.march.opaque_distance_m);
    let floor_seen = hit_floor && t_end <= frame.march.opaque_distance_m;
    let ds = 1.0 / f32(steps);
    let cos_w = frame.sun.cos_water;
    let ph = footprint_phase(dot(frame.sun.dir_water, -d));
    // The light field's direction toward the camera (the same all along the ray).
    let lf_uv = lf_direction(d);
    let groups = frame.light_field.groups;
    var lf: array<vec4<f32>, 8>;
    // At the start of the current piece, per band (carried along): tau and
    // int K_d (x, y) and the two sources (z: the sun beam's single scattering
    // without the caustic factor, w: the light field's in-scattering).
    var at_prev: array<vec4<f32>, MAX_BANDS>;
    let z_start = -o.y;
    let s_start = depth_sample(z_start);
    for (var g = 0u; g < groups; g += 1u) {
        lf[g] = lf_group(lf_uv, z_start, g);
    }
    let lfi_start = lf_index(z_start);
    for (var b = 0u; b < nb; b += 1u) {
        let g0 = integral_at(z_start, b);
        at_prev[b] = vec4<f32>(g0, march_sources(iop_s(s_start, b), g0, lf_deficit(lfi_start, b), lf[b / 4u][b % 4u], ph, b));
    }
    let zmax = frame.medium.max_depth_m;
    // The sun source's luminance-weighted exponential rate along the ray [1/m]
    // (from the previous piece): weights the shaft points within a piece.
    var shaft_rate = 0.0;
    for (var i = 0u; i <= steps; i += 1u) {
        let sa = max(ds * (f32(i) - 1.0 + u), 0.0);
        let sb = min(ds * (f32(i) + u), 1.0);
        if (sb <= sa) {
            continue;
        }
        let t0 = t_march * sa * sa;
        let t1 = t_march * sb * sb;
        let h = t1 - t0;
        let z0 = -(o.y + d.y * t0);
        let z1 = -(o.y + d.y * t1);
        let beam_c = shaft_factor(o, d, t0, h, shaft_rate);
        let s1 = depth_sample(z1);
        let inside = z1 <= zmax;
        for (var g = 0u; g < groups; g += 1u) {
            lf[g] = lf_group(lf_uv, z1, g);
        }
        let lfi = lf_index(z1);
        var rate_sum = 0.0;
        var weight_sum = 0.0;
        for (var b = 0u; b < nb; b += 1u) {
            let io = iop_s(s1, b);
            let a0 = at_prev[b];
            var g1: vec2<f32>;
            if (inside) {
                g1 = integral_s(s1, b);
            } else {
                g1 = integral_at(z1, b);
            }
            let a1 = vec4<f32>(g1, march_sources(io, g1, lf_deficit(lfi, b), lf[b / 4u][b % 4u], ph, b));
            at_prev[b] = a1;
            let dtau = step_optical_depth(a0.x, a1.x, sigma_t_view(io), z0, z1, h);
            let e = exp(-dtau);
            // Each source exponential in t over the piece (exact for the e^{-K z}
            // of the solve's light and the beam), times the exact transmittance.
            let sun = exp_piece(a0.z, a1.z, dtau, e);
            let diffuse = exp_piece(a0.w, a1.w, dtau, e);
            seg.radiance[b] += seg.transmittance[b] * h * (sun.x * beam_c + diffuse.x);
            let y = bands[b].xyz_y * seg.transmittance[b] * sun.x;
            rate_sum += y * sun.y;
            weight_sum += y;
            seg.transmittance[b] *= e;
        }
        // (Kept from the last piece long enough for the rate to be resolved in f32.)
        if (h > 1e-3 && weight_sum * h > 1e-30) {
            shaft_rate = rate_sum / (weight_sum * h);
        }
    }
    if (frame.image.light_count > 0u) {
        for (var li = 0u; li < frame.image.light_count; li += 1u) {
            let ls = light_scatter(o, d, t_end, li, u);
            for (var b = 0u; b < nb; b += 1u) {
                seg.radiance[b] += ls[b];
            }
        }
    }
    if (floor_seen) {
        let p = o + d * t_end;
        // Distance from the camera along the whole path (for the pixel footprint).
        let footprint_t = t_offset + t_end;
        // The floor, or an object (its normal and material; no rocks).
        let on_object = obj.tri != NO_TRIANGLE;
        var n: vec3<f32>;
        var rock = 0.0;
        var material = 0u;
        // The object's base colour there (x = -1: its material has no texture).
        var base_rgb = vec3<f32>(-1.0, 0.0, 0.0);
        if (on_object) {
            n = object_normal(obj, d);
            material = object_material(obj.tri);
            seg.object_tri = obj.tri + 1u;
        } else {
            n = terrain_normal(p);
            rock = terrain_sdf(p).y;
        }
        // Pixel footprint on the surface: distance × pixel angle / |cos| of the view incidence
        // (the caustics' filter and the texture's mip level).
        let pixel_m = footprint_t * 2.0 * frame.view.tan_half_vfov / f32(frame.image.height) / max(abs(dot(d, n)), 0.2);
        // The object's metallic, roughness and normal-texture normal (docs/rendering.md, "Object materials").
        var surf = ObjectSurface(n, n, 0.0, 1.0, 0.0);
        if (on_object) {
            base_rgb = object_base_colour(obj, pixel_m);
            surf = object_surface(obj, d, n, pixel_m);
            n = surf.n;
        }
        // Off the surface along the face's own normal: the shadow ray must not meet its own facet.
        let vis = sun_visibility(p + surf.g * select(0.0, 0.01, on_object));
        var c = 1.0;
        if (frame.caustics.enabled != 0u) {
            let footprint_m = sqrt(pixel_m * pixel_m + sun_blur_m(-p.y) * sun_blur_m(-p.y));
            if (on_object) {
                c = object_caustic(p, footprint_m);
            } else {
                c = floor_caustic(p.xz, footprint_m);
            }
        }
        seg.floor_c = c;
        seg.floor_n = n;
        seg.floor_t = footprint_t;
        let z = -p.y;
        let l_sun = -frame.sun.dir_water;
        // The diffuse light on this facet, by its orientation, and the objects' occlusion of it.
        var facet: array<vec4<f32>, 8>;
        var occlusion: array<vec4<f32>, 8>;
        for (var g = 0u; g < frame.light_field.groups; g += 1u) {
            facet[g] = lf_facet_group(n, z, g);
            occlusion[g] = vec4<f32>(1.0);
        }
        if (meshes.node_count > 0u) {
            occlusion = diffuse_occlusion(p, n, z, u);
            for (var g = 0u; g < frame.light_field.groups; g += 1u) {
                facet[g] *= occlusion[g];
            }
        }
        var rho_b: array<f32, MAX_BANDS>;
        for (var b = 0u; b < nb; b += 1u) {
            rho_b[b] = bands[b].albedo * mix(1.0, ROCK_ALBEDO_FACTOR, rock);
            if (on_object) {
                rho_b[b] = object_band_albedo(material, base_rgb, b, nb);
            }
        }
        // An object's specular lobe: the sun's by the BRDF, the diffuse light field's as
        // its radiance averaged over the lobe times the lobe's directional albedo
        // F0 A + B, the diffuse part weighted by what that leaves; the floor is Lambertian.
        let v = -d;
        var sun_terms = BrdfTerms(0.0, 0.0, 0.0, false);
        var ab = vec2<f32>(0.0);
        var mirror: array<vec4<f32>, 8>;
        if (on_object) {
            sun_terms = brdf_terms(surf, v, l_sun);
            ab = brdf_albedo(dot(n, v), surf.roughness);
            // The light field's radiance averaged over the lobe (it curves steeply
            // about the horizon, where the mirror direction alone is far from the
            // lobe's mean).
            var w_sum = 0.0;
            for (var k = 0u; k < LOBE_SAMPLES; k += 1u) {
                let s = lobe_sample(n, v, surf.roughness, k);
                // (Below the face's own plane the surface blocks the light: weighed, but dark.)
                if (s.w > 0.0 && dot(s.xyz, surf.g) > 0.0) {
                    let uvl = lf_direction(s.xyz);
                    for (var g = 0u; g < frame.light_field.groups; g += 1u) {
                        mirror[g] += s.w * lf_radiance_group(uvl, z, g);
                    }
                }
                w_sum += s.w;
            }
            if (w_sum <= 0.0) {
                let uvr = lf_direction(reflect(d, n));
                for (var g = 0u; g < frame.light_field.groups; g += 1u) {
                    mirror[g] = lf_radiance_group(uvr, z, g);
                }
                w_sum = 1.0;
            }
            for (var g = 0u; g < frame.light_field.groups; g += 1u) {
                mirror[g] *= occlusion[g] / w_sum;
            }
        }
        let spec_dielectric = surf.f0 * ab.x + ab.y;
        for (var b = 0u; b < nb; b += 1u) {
            let g = integral_at(z, b);
            let rho = rho_b[b];
            // The sun's beam on the facet, and the diffuse light field's irradiance on it
            // (E(n) of the solve's radiance over the facet's hemisphere: E_d facing up, E_u facing down).
            let deficit = lf_deficit(lf_index(z), b);
            let e_sun = bands[b].ed_sun_below / cos_w * exp(-(g.x - deficit) / cos_w) * max(0.0, dot(n, l_sun)) * vis;
            let e_norm = (bands[b].ed_sun_below + bands[b].ed_sky_below) * exp(-g.y);
            let e_sky = e_norm * facet[b / 4u][b % 4u];
            var f_sun = rho / PI;
            var diffuse = rho / PI * e_sky;
            if (on_object) {
                f_sun = brdf_eval(sun_terms, rho, surf.metallic);
                let m = surf.metallic;
                let spec = (1.0 - m) * spec_dielectric + m * (rho * ab.x + ab.y);
                diffuse = (1.0 - m) * (1.0 - spec_dielectric) * diffuse + spec * e_norm * mirror[b / 4u][b % 4u];
            }
            let l_sun_floor = seg.transmittance[b] * f_sun * e_sun;
            seg.floor_sun_xyz += l_sun_floor * vec3<f32>(bands[b].xyz_x, bands[b].xyz_y, bands[b].xyz_z);
            seg.floor_radiance[b] = f_sun * e_sun * c + diffuse;
            seg.radiance[b] += seg.transmittance[b] * seg.floor_radiance[b];
        }
        // The water just in front of an object: from the directions the object
        // hides, it receives the object's radiance instead of the light field's
        // (docs/rendering.md, "The water in front of an object"). Daylight only,
        // with multiple scattering: it is the object's light scattered once more.
        if (on_object && frame.medium.multiple_scattering != 0u) {
            let k = hidden_lobe_lengths(object_sphere(obj.tri), p, d, t_end);
            let uvd = lf_direction(d);
            let sz = depth_sample(z);
            for (var g = 0u; g < frame.light_field.groups; g += 1u) {
                let l = lf_radiance_group(uvd, z, g);
                for (var j = 0u; j < 4u; j += 1u) {
                    let b = 4u * g + j;
                    if (b < nb) {
                        let io = iop_s(sz, b);
                        let l_water = diffuse_source(l[j], integral_at(z, b).y, b);
                        // (The path's light at least 0: where L_w(d) is far brighter than the
                        // average the march's J holds, looking toward the sun, the first order overshoots.)
                        let tr = seg.transmittance[b];
                        let share = io.y * ((1.0 - io.w) * k.x + io.w * k.y);
                        seg.radiance[b] = max(seg.radiance[b] - tr * (l_water - seg.floor_radiance[b]) * share, tr * seg.floor_radiance[b]);
                    }
                }
            }
        }
        // Artificial lights on the floor (only when there are any: the arrays cost on software devices).
        if (frame.image.light_count > 0u) {
            let l_lights = light_reflected(p, n, v, rho_b, surf, on_object);
            for (var b = 0u; b < nb; b += 1u) {
                seg.floor_radiance[b] += l_lights[b];
                seg.radiance[b] += seg.transmittance[b] * l_lights[b];
            }
        }
    }
    return seg;
}

// A ray that stays in the water: to the floor, to `t_limit`, or until the water is opaque.
fn water_ray(o: vec3<f32>, d: vec3<f32>, steps: u32, t_limit: f32, t_offset: f32, u: f32) -> Segment {
    let tmax = min(frame.view.max_ray_m, t_limit);
    let hit = first_solid(o, d, tmax);
    let tg = hit.t;
    var t_end = tmax;
    if (tg >= INF && t_limit >= INF && d.y > 1e-3) {
        // An upward ray that misses the surface (grazing): stop at the mean surface.
        t_end = min(tmax, max(0.0, -o.y) / d.y);
    }
    return water_segment(o, d, min(tg, t_end), tg < INF, hit, steps, t_offset, u);
}

// The direction from the pinhole through the image point `px` (pixels from the
// image's top-left corner).
fn pinhole_dir(px: vec2<f32>) -> vec3<f32> {
    let w = f32(frame.image.width);
    let h = f32(frame.image.height);
    let ndc = vec2<f32>(px.x / w * 2.0 - 1.0, 1.0 - px.y / h * 2.0);
    let tan_half = frame.view.tan_half_vfov;
    return normalize(frame.view.forward + ndc.x * tan_half * (w / h) * frame.view.right + ndc.y * tan_half * frame.view.up);
}

// The camera ray through the image point `px` (pixels from the image's top-left
// corner). It starts on the lens (the near plane, NEAR_M ahead of the pinhole)
// and is above or below the water by where it starts there: a camera whose lens
// the waterline crosses sees the split per pixel. In a housing it leaves the
// pinhole in air and starts outside the port's glass (`ok` false where the glass
// reflects it totally).
fn camera_ray(px: vec2<f32>) -> PortRay {
    let d = pinhole_dir(px);
    let c = frame.view.position_m;
    let port = frame.housing.port;
    if (port == 0u) {
        return PortRay(c + d * (NEAR_M / dot(d, frame.view.forward)), d, true);
    }
    let n_out = select(1.0, frame.medium.ior, c.y < surface_height(c.xz));
    if (port == 1u) {
        return flat_port(c, d, frame.view.forward, frame.housing.distance_m, frame.housing.glass_thickness_m, frame.housing.glass_ior, n_out);
    }
    return dome_port(c, d, frame.housing.dome_centre_m, frame.housing.distance_m, frame.housing.glass_thickness_m, frame.housing.glass_ior, n_out);
}

// A uniform number in [0, 1) per pixel (integer hash, Jarzynski & Olano 2020 "pcg").
fn pixel_hash(p: vec2<u32>) -> f32 {
    var v = p.x * 1664525u + p.y * 1013904223u + 374761393u;
    v = v * 747796405u + 2891336453u;
    let w = ((v >> ((v >> 28u) + 4u)) ^ v) * 277803737u;
    return f32((w >> 22u) ^ w) / 4294967296.0;
}

fn to_xyz(l: array<f32, MAX_BANDS>) -> vec3<f32> {
    var xyz = vec3<f32>(0.0);
    for (var b = 0u; b < frame.image.band_count; b += 1u) {
        xyz += l[b] * vec3<f32>(bands[b].xyz_x, bands[b].xyz_y, bands[b].xyz_z);
    }
    return xyz;
}

@compute @workgroup_size(8, 8, 1)
fn render(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = frame.image.width;
    let h = frame.image.height;
    if (gid.x >= w || gid.y >= h) {
        return;
    }
    terrain = frame.terrain;
    meshes = frame.meshes;
    let nb = frame.image.band_count;
    let n_w = frame.medium.ior;
    // This frame's march offset, scrambled per pixel from the second frame on.
    let march_u = fract(frame.march.jitter + frame.march.scramble * pixel_hash(gid.xy));
    let port = frame.housing.port;
    let pix0 = vec2<i32>(i32(gid.x), i32(gid.y));
    let centre = vec2<f32>(f32(gid.x) + 0.5, f32(gid.y) + 0.5);
    let pr = camera_ray(centre);
    var o = pr.origin;
    var d = pr.dir;
    if (port != 0u) {
        if (!pr.ok) {
            // Totally reflected inside the glass: no light from outside reaches this pixel.
            let fi0 = (gid.y * w + gid.x) * 3u;
            out_formation[fi0] = vec4<f32>(0.0);
            out_formation[fi0 + 1u] = vec4<f32>(0.0);
            out_formation[fi0 + 2u] = vec4<f32>(0.0);
            textureStore(out_xyz, pix0, vec4<f32>(0.0, 0.0, 0.0, 1.0));
            textureStore(out_floor_sun, pix0, vec4<f32>(0.0, 0.0, 0.0, 1.0));
            textureStore(out_floor_geometry, pix0, vec4<f32>(0.0));
            textureStore(out_reproject, pix0, vec4<f32>(pinhole_dir(centre), 0.0));
            return;
        }
    }
    // The pixel's corners' rays (in order around it), for the sun disk's share of its footprint.
    var corner_d: array<vec3<f32>, 4>;
    let corner_px = array<vec2<f32>, 4>(vec2<f32>(-0.5, -0.5), vec2<f32>(0.5, -0.5), vec2<f32>(0.5, 0.5), vec2<f32>(-0.5, 0.5));
    for (var i = 0u; i < 4u; i += 1u) {
        let cr = camera_ray(centre + corner_px[i]);
        corner_d[i] = select(d, cr.dir, cr.ok);
    }
    // The same corners in air where the ray meets the sky (set with sky_dir below).
    var corner_sky = corner_d;
    footprint_rad = sqrt(length(corner_d[1] - corner_d[0]) * length(corner_d[3] - corner_d[0]) / PI);
    var radiance: array<f32, MAX_BANDS>;
    var under = o.y < surface_height(o.xz);
    // The primary ray meets the surface where the rasterised mesh says; where the
    // mesh left no fragment (beyond it, or a crack between levels of detail)
    // the height-field intersection takes over.
    let g = textureLoad(surface_position, vec2<i32>(i32(gid.x), i32(gid.y)), 0);
    var ts = INF;
    var mesh_normal = vec3<f32>(0.0);
    // (The mesh was rasterised from the pinhole: a port's rays do not use it.)
    if (frame.surface.patch_m > 0.0 && port == 0u && g.w > 0.5 && dot(g.xyz - o, d) > 0.0) {
        ts = dot(g.xyz - o, d);
        mesh_normal = textureLoad(surface_normal_tex, vec2<i32>(i32(gid.x), i32(gid.y)), 0).xyz;
        // Near the waterline the first surface crossing decides the side: a ray
        // that meets the surface moving along its (upward) normal is leaving the
        // water. (The height look-up above is approximate within millimetres of
        // the surface, which matters when the lens is on the waterline; far
        // away, interpolated normals at grazing angles would not be reliable.)
        if (ts < 0.5) {
            under = dot(d, mesh_normal) > 0.0;
        }
    } else {
        ts = intersect_surface(o, d);
    }

    // Up to two water rays ("jobs") per pixel, each traced by the one call of
    // water_ray below; the surface interaction only decides their origins,
    // directions and weights and adds the sky seen through or in the surface.
    var job_o: array<vec3<f32>, 2>;
    var job_d: array<vec3<f32>, 2>;
    var job_limit: array<f32, 2>;
    var job_weight: array<f32, 2>;
    var job_steps: array<u32, 2>;
    var job_offset: array<f32, 2>;
    var jobs = 0u;
    // Sky radiance entering the camera via the surface, and its scalar weight.
    var sky_dir = d;
    var sky_weight = 0.0;
    // Whether the second job is seen through the first job's transmittance.
    var chain = false;
    if (under) {
        job_o[0] = o;
        job_d[0] = d;
        job_limit[0] = ts;
        job_weight[0] = 1.0;
        job_steps[0] = frame.image.march_steps;
        jobs = 1u;
        if (ts < INF && intersect_solid(o, d, ts) >= INF) {
            let p = o + d * ts;
            var n = surface_normal(p.xz);
            if (dot(mesh_normal, mesh_normal) > 0.5) {
                n = normalize(mesh_normal);
            }
            var cos_i = dot(d, n);
            if (cos_i < 0.0) {
                n = -n;
                cos_i = -cos_i;
            }
            let r = fresnel(cos_i, n_w, 1.0);
            let refl = reflect(d, n);
            if (refl.y < 0.0) {
                job_o[1] = p + refl * 0.01;
                job_d[1] = refl;
                job_limit[1] = INF;
                job_weight[1] = r;
                job_steps[1] = max(frame.image.march_steps / 2u, 4u);
                job_offset[1] = ts;
                jobs = 2u;
            }
            chain = true;
            let k = 1.0 - n_w * n_w * (1.0 - cos_i * cos_i);
            if (k > 0.0) {
                sky_dir = normalize(n_w * d - (n_w * cos_i - sqrt(k)) * n);
                // Radiance / n^2 is invariant across the interface.
                sky_weight = (1.0 - r) * n_w * n_w;
                // The corners refracted at the same facet (at the window's edge, onto the horizon).
                for (var i = 0u; i < 4u; i += 1u) {
                    let ci = abs(dot(corner_d[i], n));
                    let kc = max(1.0 - n_w * n_w * (1.0 - ci * ci), 0.0);
                    corner_sky[i] = normalize(n_w * corner_d[i] - (n_w * ci - sqrt(kc)) * n);
                }
            }
        }
    } else if (ts >= INF) {
        sky_weight = 1.0;
    } else {
        let p = o + d * ts;
        var n = surface_normal(p.xz);
        if (dot(mesh_normal, mesh_normal) > 0.5) {
            n = normalize(mesh_normal);
        }
        var cos_i = -dot(d, n);
        if (cos_i < 0.0) {
            n = -n;
            cos_i = -cos_i;
        }
        let r = fresnel(cos_i, 1.0, n_w);
        // Refraction into the water narrows the footprint (by 1/n at normal incidence).
        footprint_rad /= n_w;
        let refl = reflect(d, n);
        sky_dir = vec3<f32>(refl.x, abs(refl.y), refl.z);
        sky_weight = r;
        for (var i = 0u; i < 4u; i += 1u) {
            let rc = reflect(corner_d[i], n);
            corner_sky[i] = vec3<f32>(rc.x, abs(rc.y), rc.z);
        }
        let eta = 1.0 / n_w;
        let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
        let into = normalize(eta * d + (eta * cos_i - sqrt(max(k, 0.0))) * n);
        job_o[0] = p + into * 0.01;
        job_d[0] = into;
        job_limit[0] = INF;
        job_weight[0] = (1.0 - r) / (n_w * n_w);
        job_steps[0] = frame.image.march_steps;
        job_offset[0] = ts;
        jobs = 1u;
    }
    var through: array<f32, MAX_BANDS>;
    for (var b = 0u; b < nb; b += 1u) {
        through[b] = 1.0;
    }
    var aux_sun = vec4<f32>(0.0, 0.0, 0.0, 1.0);
    // The object triangle the primary view ends on + 1 (0: none), for the instance AOVs.
    var seen_tri = 0u;
    var aux_geo = vec4<f32>(0.0);
    // Image formation of the primary segment (under water): T, B and J per band.
    var form_t: array<f32, MAX_BANDS>;
    var form_b: array<f32, MAX_BANDS>;
    var form_j: array<f32, MAX_BANDS>;
    // Forward-scattering optical depth F int b_p of the primary segment (for the forward-scatter blur).
    var form_fwd: array<f32, MAX_BANDS>;
    for (var b = 0u; b < nb; b += 1u) {
        form_fwd[b] = 0.0;
        form_t[b] = 1.0;
        form_b[b] = 0.0;
        form_j[b] = 0.0;
    }
    for (var j = 0u; j < jobs; j += 1u) {
        let seg = water_ray(job_o[j], job_d[j], job_steps[j], job_limit[j], job_offset[j], march_u);
        if (j == 0u) {
            aux_sun = vec4<f32>(job_weight[0] * seg.floor_sun_xyz, seg.floor_c);
            aux_geo = vec4<f32>(seg.floor_n, seg.floor_t);
            seen_tri = seg.object_tri;
            if (under) {
                let z0 = -job_o[0].y;
                let z1 = -(job_o[0].y + job_d[0].y * seg.length);
                for (var b = 0u; b < nb; b += 1u) {
                    let io_m = iop_at(0.5 * (z0 + z1), b);
                    form_fwd[b] = frame.medium.forward_share * step_optical_depth(particle_integral_at(z0, b), particle_integral_at(z1, b), io_m.y * (1.0 - io_m.w), z0, z1, seg.length);
                    form_t[b] = seg.transmittance[b];
                    form_b[b] = seg.radiance[b] - seg.transmittance[b] * seg.floor_radiance[b];
                    form_j[b] = seg.floor_radiance[b];
                }
            }
        } else if (under) {
            for (var b = 0u; b < nb; b += 1u) {
                form_j[b] += job_weight[j] * seg.radiance[b];
            }
        }
        for (var b = 0u; b < nb; b += 1u) {
            radiance[b] += job_weight[j] * through[b] * seg.radiance[b];
        }
        if (chain && j == 0u) {
            through = seg.transmittance;
        }
    }
    if (sky_weight > 0.0) {
        let sky = sky_spectrum(sky_dir);
        let sun_share = sun_coverage(sky_dir, corner_sky);
        for (var b = 0u; b < nb; b += 1u) {
            var sun = sun_share * bands[b].sun_radiance;
            // Seen through the water the sun's disk loses its small-angle forward
            // scattering too: the view's transmittance credits it back (the
            // scattered light of an extended source stays near its direction),
            // but for the disk that light is the aureole around it, which the
            // march's single scattering (the whole phase function) draws. (With
            // the forward-scatter blur on the disk keeps it and the blur spreads
            // it, while the march still draws its aureole: counted twice there.)
            if (under && frame.image.forward_blur == 0u) {
                sun *= exp(-form_fwd[b]);
            }
            radiance[b] += sky_weight * through[b] * (sky[b] + sun);
            if (under) {
                form_j[b] += sky_weight * (sky[b] + sun);
            }
        }
    }
    if (!under) {
        // In air the first object is the sea surface, seen through nothing.
        form_j = radiance;
    }
    let xyz = to_xyz(radiance);
    let pix = vec2<i32>(i32(gid.x), i32(gid.y));
    // T per channel weighted by the object's own spectrum (the revised model's
    // direct-signal attenuation depends on it), so that I = J T + B holds per
    // channel; a spectrally flat object's where J is 0.
    var tj = vec3<f32>(0.0);
    var j_xyz = vec3<f32>(0.0);
    var t_flat = vec3<f32>(0.0);
    var w_xyz = vec3<f32>(0.0);
    // The forward depth weighted by the direct signal's luminance J T.
    var fwd_sum = 0.0;
    var fwd_w = 0.0;
    for (var b = 0u; b < nb; b += 1u) {
        let jt = form_t[b] * form_j[b] * bands[b].cie_y;
        fwd_sum += form_fwd[b] * jt;
        fwd_w += jt;
        let wb = vec3<f32>(bands[b].xyz_x, bands[b].xyz_y, bands[b].xyz_z);
        tj += form_t[b] * form_j[b] * wb;
        j_xyz += form_j[b] * wb;
        t_flat += form_t[b] * wb;
        w_xyz += wb;
    }
    let t_xyz = select(t_flat / max(w_xyz, vec3<f32>(1e-30)), tj / max(j_xyz, vec3<f32>(1e-30)), j_xyz > vec3<f32>(1e-20));
    let fi = (gid.y * w + gid.x) * 3u;
    out_formation[fi] = vec4<f32>(t_xyz, select(0.0, fwd_sum / fwd_w, fwd_w > 0.0));
    out_formation[fi + 1u] = vec4<f32>(to_xyz(form_b), 0.0);
    out_formation[fi + 2u] = vec4<f32>(to_xyz(form_j), bitcast<f32>(seen_tri));
    textureStore(out_xyz, pix, vec4<f32>(xyz, 1.0));
    textureStore(out_floor_sun, pix, aux_sun);
    textureStore(out_floor_geometry, pix, aux_geo);
    var seen = vec4<f32>(d, 0.0);
    if (ts < INF) {
        seen = vec4<f32>(o + d * ts, 1.0);
    }
    if (under && aux_geo.w > 0.0 && aux_geo.w < ts) {
        seen = vec4<f32>(o + d * aux_geo.w, 1.0);
    }
    textureStore(out_reproject, pix, seen);
}
