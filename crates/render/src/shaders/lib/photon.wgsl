// One photon of the caustics photon grid: the sun's light entering the water
// at the surface point above the undisplaced grid point x0 (steps 1–2 of
// thesis §6.2.1). Shared by the floor photons (photons.wgsl) and the
// tessellated beams of the volumetric caustics (volume.wgsl).
#include "lib/optics.wgsl"
#include "lib/ocean.wgsl"

// A photon as the photon buffers store it: displaced surface point and
// Fresnel transmittance (w); refracted direction in water.
struct Photon {
    surface: vec4<f32>,
    dir: vec4<f32>,
}

// A caustic triangle in its slice's period: corners (x, z) [m], caustic factor.
struct BeamTri {
    a: vec2<f32>,
    b: vec2<f32>,
    c: vec2<f32>,
    factor: f32,
    _pad: f32,
}

struct SurfacePhoton {
    // displaced surface point [m]
    p: vec3<f32>,
    // Fresnel transmittance of the sun at this point (0 when the sun is behind the facet)
    transmittance: f32,
    // refracted propagation direction in water (unit, downward)
    dir: vec3<f32>,
}

// `to_sun` is the unit vector toward the sun, `ior` the water's index; the
// ocean textures have n texels over period_m (a flat sea has no caustics:
// undersea_world::light_surface).
fn surface_photon(disp: texture_2d<f32>, nrm: texture_2d<f32>, x0: vec2<f32>, period_m: f32, n: i32, to_sun: vec3<f32>, ior: f32) -> SurfacePhoton {
    let d = ocean_bilinear(disp, x0, period_m, n);
    let p = vec3<f32>(x0.x + d.x, d.y, x0.y + d.z);
    return refracted_photon(p, normalize(ocean_bilinear(nrm, x0, period_m, n).xyz), to_sun, ior);
}

// The sun's light entering the water at surface point p with normal nn.
fn refracted_photon(p: vec3<f32>, nn: vec3<f32>, to_sun: vec3<f32>, ior: f32) -> SurfacePhoton {
    let cos_i = max(dot(to_sun, nn), 0.0);
    let eta = 1.0 / ior;
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    var out: SurfacePhoton;
    out.p = p;
    out.transmittance = select(1.0 - fresnel(cos_i, 1.0, ior), 0.0, cos_i <= 0.0);
    out.dir = normalize(-eta * to_sun + (eta * cos_i - sqrt(max(k, 0.0))) * nn);
    return out;
}

// Shift of a caustic triangle whose bounding box starts at q_min into the map
// period [origin, origin + period)²: after it, the triangle (smaller than a
// period) can only cross the +x and +z borders, so instances 0–3 of
// `wrap_offset` cover every wrapped copy.
fn period_shift(q_min: vec2<f32>, origin: vec2<f32>, period_m: f32) -> vec2<f32> {
    return -floor((q_min - origin) / period_m) * period_m;
}

// Instance ii (0–3) of a periodic splat: offsets 0, −L along x, z and both.
fn wrap_offset(ii: u32, period_m: f32) -> vec2<f32> {
    return -vec2<f32>(f32(ii & 1u), f32(ii >> 1u)) * period_m;
}

// Flux through one beam triangle relative to a flat surface (Fresnel
// transmittance t, projected specular area a_perp of a triangle of horizontal
// grid area a_grid; flat transmittance t_flat for the sun at cos_s), over its
// horizontal grid area: the caustic factor is this times a_grid / a_caustic.
fn beam_flux(t: f32, a_perp: f32, a_grid: f32, t_flat: f32, cos_s: f32) -> f32 {
    return t * a_perp / (t_flat * cos_s * a_grid);
}

// Whether a caustic triangle is snapped to one texel (`snap_corner`): smaller
// than a texel (`texel_m` per side) and focused (factor above 2). Rasterised as
// it is, such a sliver of a caustic line puts its high factor into 0, 1 or 2
// whole texels — right on average, far too contrasty (the floor map's contrast
// was 1.4× the light-traced reference's, docs/caustics.md). Unfocused sub-texel
// triangles tile the plane, and rasterising a tiling samples it without noise.
fn snapped(flux: f32, a_grid: f32, a_caustic: f32, texel_m: f32) -> bool {
    return a_caustic < texel_m * texel_m && flux * a_grid > 2.0 * a_caustic;
}

// Caustic factor of one beam triangle (step 3): its flux over its cross-section's
// horizontal area a_caustic — one texel when snapped — clamped.
fn beam_factor(flux: f32, a_grid: f32, a_caustic: f32, snap: bool, texel_m: f32, max_compression: f32) -> f32 {
    return min(flux * a_grid / max(select(a_caustic, texel_m * texel_m, snap), 1e-12), max_compression);
}

// Corner k (0–2) of the triangle that replaces a snapped caustic triangle
// with centroid `centroid`: it covers exactly the centre of the texel holding
// the centroid (map origin `origin`, texel `texel_m`) and no other, so the
// triangle's flux lands in that one texel.
fn snap_corner(centroid: vec2<f32>, k: u32, origin: vec2<f32>, texel_m: f32) -> vec2<f32> {
    let centre = origin + (floor((centroid - origin) / texel_m) + 0.5) * texel_m;
    var offsets = array<vec2<f32>, 3>(vec2<f32>(-0.4, -0.4), vec2<f32>(0.8, -0.4), vec2<f32>(-0.4, 0.8));
    return centre + offsets[k] * texel_m;
}
