// The water pass's bindings (one table in Rust: water/mod.rs BINDINGS) and
// its shared constants; included by water.wgsl and probe.wgsl.

const PI: f32 = 3.141592653589793;

// FrameParams (and its parts View, Image, Sun, Sky, Medium, Surface, Terrain,
// Caustics, March, Housing, LightField), LightGpu and BandConst come from the
// generated prelude (gpu_types.rs), as do MAX_BANDS, NEAR_M and ROCK_ALBEDO_FACTOR.

@group(0) @binding(0) var<uniform> frame: FrameParams;
// (sigma_a, sigma_s, sigma_t, b_w/b) per [depth * band_count + band]
@group(0) @binding(1) var<storage, read> iops: array<vec4<f32>>;
// (tau, int K_d, K_d, int b_p) per [depth * band_count + band]
@group(0) @binding(2) var<storage, read> integrals: array<vec4<f32>>;
// (p_particle, p_water, the same averaged over the refracted sky's cone per unit
// of its planar irradiance) at theta = pi u^2 (the sky's: from straight down)
@group(0) @binding(3) var<storage, read> phase_table: array<vec4<f32>>;
@group(0) @binding(4) var ocean_disp: texture_2d<f32>;
@group(0) @binding(5) var ocean_normal: texture_2d<f32>;
// The sea's fine cascade (frame.surface.fine_patch_m; the coarse one's again when there is none).
@group(0) @binding(8) var fine_disp: texture_2d<f32>;
@group(0) @binding(9) var fine_normal: texture_2d<f32>;
@group(0) @binding(6) var out_xyz: texture_storage_2d<rgba32float, write>;
// For the caustics denoiser: the primary floor's sun term without caustics (XYZ)
// and the factor applied (w); the floor normal and its distance (w, 0 = none).
@group(0) @binding(14) var out_floor_sun: texture_storage_2d<rgba32float, write>;
@group(0) @binding(15) var out_floor_geometry: texture_storage_2d<rgba32float, write>;
// For the temporal pass: the world point seen first (w = 1) or the view direction (w = 0).
@group(0) @binding(16) var out_reproject: texture_storage_2d<rgba32float, write>;
// Per pixel (3 entries) the image formation of the primary view segment,
// I = J T + B (Akkaynak & Treibitz 2018): T per XYZ channel (the band
// transmittances weighted by J's spectrum and the bands' XYZ weights), B the backscatter (XYZ),
// J the radiance leaving the first object toward the camera (XYZ).
@group(0) @binding(17) var<storage, read_write> out_formation: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> bands: array<BandConst>;
@group(0) @binding(18) var<storage, read> lights: array<LightGpu>;
// The light field (light_field.rs): in-scattering J / (E0 e^{-int K_d}) per
// (azimuth, zenith, group * depth) for 4 bands, its sampler, and per
// [depth * band_count + band] (E_d, E_u, E_o of the diffuse light normalised
// the same way, the delta-M beam's optical-depth deficit).
@group(0) @binding(19) var light_field_tex: texture_3d<f32>;
@group(0) @binding(20) var light_field_sampler: sampler;
// The diffuse light's irradiance on facets of every orientation, normalised the same way
// (x = azimuth from facing the sun's side, y = zenith from facing up, z = group * depth).
@group(0) @binding(24) var light_field_facets: texture_3d<f32>;
@group(0) @binding(21) var<storage, read> light_field_irradiance: array<vec4<f32>>;
// G-buffer of the rasterised surface mesh: world position (w = 1 where hit) and normal.
@group(0) @binding(10) var surface_position: texture_2d<f32>;
@group(0) @binding(11) var surface_normal_tex: texture_2d<f32>;
// The surface caustics map (caustics pass): sun irradiance on the floor relative to a flat surface.
@group(0) @binding(12) var caustics_map: texture_2d<f32>;
// The camera-centred near map over every cascade (frame.caustics.near_*).
@group(0) @binding(22) var caustics_near: texture_2d<f32>;
// Volumetric caustics: the beams' cross-sections at depths k * spacing, k = 1 … slices.
@group(0) @binding(13) var caustics_volume: texture_2d_array<f32>;
// The mesh objects' BVH nodes, triangles and material albedos (lib/objects.wgsl; frame.meshes has the offsets).
@group(0) @binding(23) var<storage, read> objects_bits: array<vec4<u32>>;
