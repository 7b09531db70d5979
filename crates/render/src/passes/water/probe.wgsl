// The water pass's table look-ups for tests against the CPU reference
// (OpticsTables): the same bindings and the same table functions as water.wgsl.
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
#include "water/tables.wgsl"

struct Probe {
    depth_a_m: f32,
    depth_b_m: f32,
    length_m: f32,
    band: u32,
}

@group(0) @binding(8) var<storage, read> probe_in: array<Probe>;
@group(0) @binding(9) var<storage, read_write> probe_out: array<vec4<f32>>;

// (the view's tau(a), int K_d(a), the view's sigma_t(a), transmittance of the segment a -> b)
@compute @workgroup_size(64, 1, 1)
fn probe(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&probe_in)) {
        return;
    }
    let q = probe_in[i];
    let ga = integral_at(q.depth_a_m, q.band);
    let gb = integral_at(q.depth_b_m, q.band);
    let io_a = iop_at(q.depth_a_m, q.band);
    let io_m = iop_at(0.5 * (q.depth_a_m + q.depth_b_m), q.band);
    let tau = step_optical_depth(ga.x, gb.x, sigma_t_view(io_m), q.depth_a_m, q.depth_b_m, q.length_m);
    probe_out[i] = vec4<f32>(ga.x, ga.y, sigma_t_view(io_a), exp(-tau));
}


// The light field as the water pass samples it, for tests against the CPU table
// (LightFieldTable::values): per probe (z = depth_a_m, propagation zenith from
// straight down = depth_b_m [rad], azimuth from the refracted sun's propagation
// = length_m [rad], band): (J, L) of that band, normalised as stored.
@compute @workgroup_size(64, 1, 1)
fn probe_light_field(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&probe_in)) {
        return;
    }
    let q = probe_in[i];
    let s = normalize(frame.sun.dir_water.xz);
    let s_perp = vec2<f32>(-s.y, s.x);
    // The propagation's horizontal part; the view direction d is the opposite of the propagation.
    let h = sin(q.depth_b_m) * (s * cos(q.length_m) + s_perp * sin(q.length_m));
    let d = vec3<f32>(-h.x, cos(q.depth_b_m), -h.y);
    let uv = lf_direction(d);
    let g = q.band / 4u;
    let k = q.band % 4u;
    probe_out[i] = vec4<f32>(lf_group(uv, q.depth_a_m, g)[k], lf_radiance_group(uv, q.depth_a_m, g)[k], 0.0, 0.0);
}
