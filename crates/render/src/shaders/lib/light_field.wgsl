// The light field of the radiative-transfer solve (light_field.rs,
// docs/light_field.md), as the water pass reads it: the in-scattering of all
// light but the sun's beam toward a direction, and the diffuse irradiances,
// both stored divided by E0 e^{-int K_d} (E0 = E_d just below the surface).
// Needs the water pass's `frame`, `bands`, `light_field_tex`,
// `light_field_facets`, `light_field_sampler` and `light_field_irradiance`.

const LF_THETA_COUNT: f32 = 48.0;
const LF_PHI_COUNT: f32 = 17.0;
const LF_FACET_THETA_COUNT: f32 = 13.0;
const LF_FACET_PHI_COUNT: f32 = 9.0;

// Texture (u, v) of the light propagating toward the camera along -d: v from the
// zenith angle of propagation (0 = straight down, d.y = 1), u from its azimuth
// relative to the refracted sun's (symmetric: 0 … pi).
fn lf_direction(d: vec3<f32>) -> vec2<f32> {
    let theta = acos(clamp(d.y, -1.0, 1.0));
    let h = -d.xz;
    let s = frame.sun.dir_water.xz;
    let hs = length(h) * length(s);
    var phi = 0.0;
    if (hs > 1e-8) {
        phi = acos(clamp(dot(h, s) / hs, -1.0, 1.0));
    }
    return vec2<f32>((phi / PI * (LF_PHI_COUNT - 1.0) + 0.5) / LF_PHI_COUNT, (theta / PI * (LF_THETA_COUNT - 1.0) + 0.5) / LF_THETA_COUNT);
}

// The normalised in-scattering of the 4 bands of group g at depth z (linear in
// depth, angle and azimuth by the sampler; clamped to the table's depths).
fn lf_group(uv: vec2<f32>, z: f32, g: u32) -> vec4<f32> {
    return lf_block(uv, z, g);
}

// The normalised diffuse radiance L of the 4 bands of group g at depth z,
// propagating along the direction `uv` stands for (the texture's second half).
fn lf_radiance_group(uv: vec2<f32>, z: f32, g: u32) -> vec4<f32> {
    return lf_block(uv, z, frame.light_field.groups + g);
}

// Block k of the texture (k < groups: J of group k; then L), linear in depth within the block.
fn lf_block(uv: vec2<f32>, z: f32, k: u32) -> vec4<f32> {
    let nz = f32(frame.light_field.depth_count);
    let t = clamp(z / frame.light_field.depth_step_m, 0.0, nz - 1.0);
    let w = (f32(k) * nz + t + 0.5) / (nz * f32(2u * frame.light_field.groups));
    return textureSampleLevel(light_field_tex, light_field_sampler, vec3<f32>(uv, w), 0.0);
}

// The normalised diffuse irradiance E(n) on a facet of unit normal n of the 4
// bands of group g at depth z (FacetKernel: zenith from facing up, azimuth
// from facing the sun's side; linear by the sampler). Facing straight up or
// down it is the solve's E_d or E_u.
fn lf_facet_group(n: vec3<f32>, z: f32, g: u32) -> vec4<f32> {
    let theta = acos(clamp(n.y, -1.0, 1.0));
    let s = -frame.sun.dir_water.xz;
    let hs = length(n.xz) * length(s);
    var phi = 0.0;
    if (hs > 1e-8) {
        phi = acos(clamp(dot(n.xz, s) / hs, -1.0, 1.0));
    }
    let uv = vec2<f32>((phi / PI * (LF_FACET_PHI_COUNT - 1.0) + 0.5) / LF_FACET_PHI_COUNT, (theta / PI * (LF_FACET_THETA_COUNT - 1.0) + 0.5) / LF_FACET_THETA_COUNT);
    let nz = f32(frame.light_field.depth_count);
    let t = clamp(z / frame.light_field.depth_step_m, 0.0, nz - 1.0);
    let w = (f32(g) * nz + t + 0.5) / (nz * f32(frame.light_field.groups));
    return textureSampleLevel(light_field_facets, light_field_sampler, vec3<f32>(uv, w), 0.0);
}

// J [W/(m^3 sr nm)] of band b from its normalised table value `v` and the
// view's int K_d at that depth.
fn diffuse_source(v: f32, kd_integral: f32, b: u32) -> f32 {
    return v * (bands[b].ed_sun_below + bands[b].ed_sky_below) * exp(-kd_integral);
}

// Depth interpolation of the irradiance table: the lower sample and the weight.
struct LfIndex {
    i0: u32,
    f: f32,
}

fn lf_index(z: f32) -> LfIndex {
    let nz = frame.light_field.depth_count;
    let x = clamp(z / frame.light_field.depth_step_m, 0.0, f32(nz - 1u));
    let i0 = min(u32(floor(x)), nz - 2u);
    return LfIndex(i0, x - f32(i0));
}

// int_0^z f b' dz': the delta-M beam is e^{-(tau' - this)/mu0}.
fn lf_deficit(s: LfIndex, b: u32) -> f32 {
    let nb = frame.image.band_count;
    return mix(light_field_irradiance[s.i0 * nb + b].w, light_field_irradiance[(s.i0 + 1u) * nb + b].w, s.f);
}
