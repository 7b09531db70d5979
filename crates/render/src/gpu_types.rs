//! Every constant block that crosses to the GPU, defined once in Rust: each
//! [`gpu_struct!`] is a `#[repr(C)]`, `Pod` Rust struct *and* the WGSL
//! declaration of the same struct, generated from it. The shaders get them
//! (and the shared `const`s) from the prelude `#include "gen/types.wgsl"`
//! ([`prelude`]); a naga test checks every member's offset of every struct
//! against Rust's (`tests/render_physics.rs`). No value rides in a spare
//! component: padding is named `_pad*` and is zero.

use std::fmt::Write;

/// A Rust type's WGSL spelling.
pub trait WgslType {
    fn wgsl() -> String;
}

macro_rules! wgsl_scalar {
    ($($t:ty => $w:expr),* $(,)?) => { $(impl WgslType for $t { fn wgsl() -> String { $w.into() } })* };
}
wgsl_scalar!(f32 => "f32", u32 => "u32", i32 => "i32", [f32; 2] => "vec2<f32>", [f32; 3] => "vec3<f32>", [f32; 4] => "vec4<f32>", [u32; 2] => "vec2<u32>", [u32; 4] => "vec4<u32>");

impl<const N: usize> WgslType for [[f32; 4]; N] {
    fn wgsl() -> String {
        format!("array<vec4<f32>, {N}>")
    }
}

/// A column-major 4×4 matrix (WGSL `mat4x4<f32>`).
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Mat4(pub [[f32; 4]; 4]);

impl WgslType for Mat4 {
    fn wgsl() -> String {
        "mat4x4<f32>".into()
    }
}

/// A struct shared with the shaders: its WGSL declaration and its members' byte offsets.
pub trait GpuStruct: bytemuck::Pod {
    const NAME: &'static str;
    fn wgsl_declaration() -> String;
    /// (member, byte offset in the Rust struct).
    fn members() -> Vec<(&'static str, usize)>;
}

/// Declares a GPU struct once for Rust and WGSL (see the module doc).
#[macro_export]
macro_rules! gpu_struct {
    ($(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name { $($(#[$fm])* pub $field: $ty),* }
        impl $crate::gpu_types::GpuStruct for $name {
            const NAME: &'static str = stringify!($name);
            fn wgsl_declaration() -> String {
                let mut s = format!("struct {} {{\n", stringify!($name));
                $( s += &format!("    {}: {},\n", stringify!($field), <$ty as $crate::gpu_types::WgslType>::wgsl()); )*
                s += "}\n";
                s
            }
            fn members() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($field), std::mem::offset_of!($name, $field))),*]
            }
        }
        impl $crate::gpu_types::WgslType for $name {
            fn wgsl() -> String { stringify!($name).into() }
        }
    };
}

/// Most spectral bands the shaders carry.
pub const MAX_BANDS: usize = 32;

gpu_struct! {
    /// The camera (world space).
    pub struct View {
        /// The pinhole [m].
        pub position_m: [f32; 3],
        /// tan(vfov / 2).
        pub tan_half_vfov: f32,
        pub forward: [f32; 3],
        /// The longest ray the surface search follows [m].
        pub max_ray_m: f32,
        pub right: [f32; 3],
        pub _pad0: f32,
        pub up: [f32; 3],
        pub _pad1: f32,
    }
}

gpu_struct! {
    /// The image and what it draws.
    pub struct Image {
        pub width: u32,
        pub height: u32,
        pub band_count: u32,
        pub march_steps: u32,
        /// Artificial lights in the `lights` buffer.
        pub light_count: u32,
        /// The forward-scatter blur is on (1) or off (0). The water pass writes τ_f into the
        /// image formation either way (the sun's disk seen through the water uses it).
        pub forward_blur: u32,
        pub _pad0: u32,
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// The sun (above water) and its refraction.
    pub struct Sun {
        /// Unit vector toward the sun.
        pub dir: [f32; 3],
        /// Cosine of the sun's angular radius.
        pub cos_radius: f32,
        /// Propagation direction of the refracted sun in water (pointing down).
        pub dir_water: [f32; 3],
        /// cos θ_w of the refracted sun.
        pub cos_water: f32,
    }
}

gpu_struct! {
    /// The sky: Preetham's Perez coefficients A–E for Y, x, y ([A, B, C, D], [E, 0, 0, 0]), or a uniform sky.
    pub struct Sky {
        pub perez_y: [[f32; 4]; 2],
        pub perez_x: [[f32; 4]; 2],
        pub perez_yc: [[f32; 4]; 2],
        /// Zenith luminance Y [cd/m²] and chromaticity x, y.
        pub zenith: [f32; 3],
        /// F(0, θ_s) for Y, x, y (Perez at the zenith).
        pub f0_y: f32,
        pub f0_x: f32,
        pub f0_yc: f32,
        /// 1: the uniform sky (or none), 0: Preetham.
        pub uniform: u32,
        /// The uniform sky's radiance scale [W/(m²·sr·nm)].
        pub uniform_radiance: f32,
    }
}

gpu_struct! {
    /// The water column: the optics tables' sampling and the view's forward cut.
    pub struct Medium {
        pub depth_step_m: f32,
        pub max_depth_m: f32,
        pub depth_count: u32,
        pub phase_count: u32,
        /// Index of refraction of the water.
        pub ior: f32,
        /// F: the particle phase function's share within `render.forward_scatter_deg` (the view's attenuation is c − F b_p).
        pub forward_share: f32,
        /// 1 with multiple scattering (`render.multiple_scattering`), 0 for single scattering only.
        pub multiple_scattering: u32,
        pub _pad0: f32,
    }
}

gpu_struct! {
    /// The sea surface's textures.
    pub struct Surface {
        /// Period of the ocean patch [m] (0: a flat surface).
        pub patch_m: f32,
        /// Texels per side of the surface textures.
        pub resolution: u32,
        /// Period of the fine cascade [m] (the sea's second; 0: none).
        pub fine_patch_m: f32,
        /// Texels per side of the fine cascade's textures.
        pub fine_resolution: u32,
    }
}

gpu_struct! {
    /// The sea floor (`lib/terrain.wgsl`): flat, or base depth + fBM relief + rock mounds.
    pub struct Terrain {
        pub depth_m: f32,
        pub relief_m: f32,
        pub feature_m: f32,
        pub rock_density: f32,
        pub rock_radius_m: f32,
        /// The terrain's seed (as f32: the hash mixes it in float).
        pub seed: f32,
        /// 0 flat, 1 SDF reef, 2 heightmap (with the reef's relief and rocks on top).
        pub kind: u32,
        pub _pad0: u32,
        /// The heightmap (`terrain_heightmap`): its corner x, z [m], sample spacing [m], samples per side.
        pub hm_origin_xz: [f32; 2],
        pub hm_cell_m: [f32; 2],
        pub hm_size: [u32; 2],
        /// The skirt outside its extent over which the floor returns to depth_m [m].
        pub hm_skirt_m: f32,
        /// Slope bound of the heightmap with its skirt.
        pub hm_grad_bound: f32,
        /// The band [bottom, top] [m] the whole floor lies in.
        pub bottom_m: f32,
        pub top_m: f32,
        /// Slope tiles of the heightmap (its texture's level 1; `Heightmap::tiles`).
        pub hm_tiles: [u32; 2],
    }
}

gpu_struct! {
    /// The caustics maps: the floor map and the volume's slices.
    pub struct Caustics {
        /// Floor map origin x, z [m].
        pub map_origin_xz: [f32; 2],
        /// The map's period [m].
        pub period_m: f32,
        /// The floor map is on (1).
        pub enabled: u32,
        /// Photon-grid origin x, z [m] of the volume slices.
        pub volume_origin_xz: [f32; 2],
        pub slice_spacing_m: f32,
        /// Volume slices (0: off).
        pub slices: u32,
        /// The camera-centred floor map (every cascade): its corner x, z [m], side [m], on (1).
        pub near_origin_xz: [f32; 2],
        pub near_size_m: f32,
        pub near_enabled: u32,
        /// The camera-centred window of the volume slices (every cascade):
        /// its corner x, z [m] at the surface (slice k's lies the refracted
        /// sun's run to its depth further), side [m], on (1; its layers follow
        /// the periodic slices' in the volume texture).
        pub window_origin_xz: [f32; 2],
        pub window_size_m: f32,
        pub window_enabled: u32,
    }
}

gpu_struct! {
    /// The view march of this frame.
    pub struct March {
        /// Offset of the march in [0, 1).
        pub jitter: f32,
        /// Per-pixel scramble of the offset (0 or 1).
        pub scramble: f32,
        /// Shaft fade for steps longer than the slice spacing (1 without temporal accumulation, else 0).
        pub shaft_fade: f32,
        /// The distance beyond which every band is opaque (the view's optical depth exceeds `OPAQUE_TAU`) [m].
        pub opaque_distance_m: f32,
    }
}

gpu_struct! {
    /// The camera housing's port.
    pub struct Housing {
        /// 0 none, 1 flat, 2 dome.
        pub port: u32,
        /// Flat: pinhole-to-glass distance [m]; dome: its inner radius [m].
        pub distance_m: f32,
        pub glass_thickness_m: f32,
        pub glass_ior: f32,
        /// The dome's centre (world) [m].
        pub dome_centre_m: [f32; 3],
        pub _pad0: f32,
    }
}

gpu_struct! {
    /// The mesh objects (`lib/objects.wgsl`, packed by `crate::objects::pack`):
    /// where each part starts in the objects buffer (in vec4s).
    pub struct Meshes {
        /// BVH nodes (2 vec4s each, from 0); 0 = no objects.
        pub node_count: u32,
        /// Triangles (`TRIANGLE_VEC4S` vec4s each: the corners, the octahedral normals, the texture coordinates).
        pub triangle_offset: u32,
        /// Material band albedos (a float per [material * band_count + band], 4 per vec4).
        pub albedo_offset: u32,
        pub triangle_count: u32,
        /// The highest and lowest point of every object [m] (ends of a shadow ray above the top skip the trace).
        pub top_m: f32,
        pub bottom_m: f32,
        /// Per material 3 vec4s: (its base-colour texture + 1 as bits, 0 = none; the base colour
        /// factor, linear sRGB), (metallic, roughness, bits of (metallic-roughness texture + 1) |
        /// (normal texture + 1) << 16, the normal texture's scale), (alpha factor, alpha cutoff,
        /// the dielectric's F0 against this water (brdf::f0), 0).
        pub material_offset: u32,
        /// The texels' uplift (undersea_world's BandCube: a float per [node * band_count + band], 4 per vec4).
        pub cube_offset: u32,
        /// Per texture 2 vec4s of bits: (width, height, levels, wrap_s + 4 wrap_t + 16 for data (not sRGB)), (its first texel, 0, 0, 0).
        pub texture_offset: u32,
        /// The texels, a u32 each (8-bit sRGB and alpha: r | g << 8 | b << 16 | a << 24), 4 per vec4, each texture's levels in order.
        pub texel_offset: u32,
        /// Nodes per axis of the uplift cube.
        pub cube_res: u32,
        /// Per object a vec4: its bounding sphere (centre xyz [m], radius [m]).
        pub object_offset: u32,
        /// The particle phase function's share beyond the forward cut within each angle (`crate::objects::forward_lobe`, 4 per vec4).
        pub lobe_offset: u32,
        pub lobe_count: u32,
        /// The specular lobe's directional albedos (undersea_world::objects::brdf::albedo_table: (A, B) per [view cosine][roughness], 2 per vec4).
        pub brdf_offset: u32,
        pub _pad0: u32,
    }
}

gpu_struct! {
    /// The light-field table (`light_field.rs`).
    pub struct LightField {
        pub depth_step_m: f32,
        pub depth_count: u32,
        /// Band groups (4 bands per texel).
        pub groups: u32,
        pub _pad0: u32,
    }
}

gpu_struct! {
    /// The water pass's frame uniforms.
    pub struct FrameParams {
        pub view: View,
        pub image: Image,
        pub sun: Sun,
        pub sky: Sky,
        pub medium: Medium,
        pub surface: Surface,
        pub terrain: Terrain,
        pub caustics: Caustics,
        pub march: March,
        pub housing: Housing,
        pub light_field: LightField,
        pub meshes: Meshes,
    }
}

gpu_struct! {
    /// One artificial light (a storage buffer of at least one entry).
    pub struct LightGpu {
        /// World position [m].
        pub position_m: [f32; 3],
        /// Cosine of the outer cone half-angle (−1 for a point light).
        pub cos_outer: f32,
        /// World unit aim.
        pub axis: [f32; 3],
        /// Cosine of the inner cone half-angle.
        pub cos_inner: f32,
        /// Axial radiant intensity per band [W/(sr·nm)] (4 bands per vec4).
        pub intensity: [[f32; 4]; MAX_BANDS / 4],
    }
}

gpu_struct! {
    /// Per-band constants (a storage buffer indexed by band).
    pub struct BandConst {
        /// Beam-normal sun irradiance above the surface [W/(m²·nm)].
        pub sun_beam: f32,
        /// Sun radiance inside its disk [W/(m²·sr·nm)].
        pub sun_radiance: f32,
        /// Downwelling irradiance just below a flat surface from the sun and from the sky [W/(m²·nm)].
        pub ed_sun_below: f32,
        pub ed_sky_below: f32,
        /// The floor's albedo.
        pub albedo: f32,
        /// The sensor's band weights [nm].
        pub xyz_x: f32,
        pub xyz_y: f32,
        pub xyz_z: f32,
        /// Band-averaged CIE daylight basis S0, S1, S2; for the uniform sky S0 is its shape.
        pub basis0: f32,
        pub basis1: f32,
        pub basis2: f32,
        /// The CIE ȳ weight [nm] (the sky's luminance; xyz_* are the sensor's weights).
        pub cie_y: f32,
    }
}

/// The structs in the prelude, in declaration order, with their members' offsets (for the naga test).
pub fn layouts() -> Vec<(&'static str, usize, Vec<(&'static str, usize)>)> {
    fn one<T: GpuStruct>() -> (&'static str, usize, Vec<(&'static str, usize)>) {
        (T::NAME, std::mem::size_of::<T>(), T::members())
    }
    vec![
        one::<View>(),
        one::<Image>(),
        one::<Sun>(),
        one::<Sky>(),
        one::<Medium>(),
        one::<Surface>(),
        one::<Terrain>(),
        one::<Caustics>(),
        one::<March>(),
        one::<Housing>(),
        one::<Meshes>(),
        one::<LightField>(),
        one::<FrameParams>(),
        one::<LightGpu>(),
        one::<BandConst>(),
        one::<crate::passes::caustics::PhotonGrid>(),
        one::<crate::passes::caustics::PhotonParams>(),
        one::<crate::passes::display::DisplayParams>(),
        one::<crate::passes::forward_blur::BlurParams>(),
        one::<crate::passes::caustics::SplatParams>(),
        one::<crate::passes::caustics::SliceParams>(),
        one::<crate::passes::caustics::VolumeParams>(),
        one::<crate::passes::surface_mesh::MeshParams>(),
        one::<crate::passes::temporal::TemporalParams>(),
        one::<crate::passes::ocean_fft::OceanFftParams>(),
        one::<crate::passes::caustics_denoise::DenoiseParams>(),
    ]
}

/// The generated WGSL prelude: shared constants and every struct of [`layouts`].
pub fn prelude() -> &'static str {
    static PRELUDE: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    PRELUDE.get_or_init(|| {
        let mut s = String::from("// Generated from crates/render/src/gpu_types.rs: edit the Rust definitions, not this text.\n");
        let _ = writeln!(s, "const MAX_BANDS: u32 = {MAX_BANDS}u;");
        let _ = writeln!(s, "// vec4s per triangle and per material in the objects buffer, the masked material's bit (crate::objects).\nconst TRIANGLE_VEC4S: u32 = {}u;\nconst MATERIAL_VEC4S: u32 = {}u;\nconst MASKED_BIT: u32 = {}u;", crate::objects::TRIANGLE_VEC4S, crate::objects::MATERIAL_VEC4S, crate::objects::MASKED_BIT);
        let _ = writeln!(s, "// The camera's near plane [m] (undersea_world::NEAR_M).\nconst NEAR_M: f32 = {:?};", undersea_world::NEAR_M as f32);
        let _ = writeln!(s, "// A rock's albedo relative to the floor's (undersea_world::ROCK_ALBEDO_FACTOR).\nconst ROCK_ALBEDO_FACTOR: f32 = {:?};", undersea_world::ROCK_ALBEDO_FACTOR as f32);
        let _ = writeln!(s, "// Slope bounds of the floor's detail (undersea_world::terrain): the relief's per relief / feature size, a rock mound's.\nconst DETAIL_RELIEF_SLOPE: f32 = {:?};\nconst DETAIL_ROCK_SLOPE: f32 = {:?};", undersea_world::terrain::DETAIL_RELIEF_SLOPE, undersea_world::terrain::DETAIL_ROCK_SLOPE);
        let _ = writeln!(s, "// The BVH traversal's stack depth (undersea_world::objects::bvh::STACK_DEPTH).\nconst BVH_STACK_DEPTH: u32 = {}u;", undersea_world::objects::bvh::STACK_DEPTH);
        let _ = writeln!(s, "// The objects' BRDF (undersea_world::objects::brdf): the smallest roughness, the albedo table's side.\nconst MIN_ROUGHNESS: f32 = {:?};\nconst BRDF_TABLE_SIZE: u32 = {}u;", undersea_world::objects::brdf::MIN_ROUGHNESS as f32, undersea_world::objects::brdf::ALBEDO_TABLE_SIZE);
        let _ = writeln!(s, "// Cells per side of a heightmap slope tile (undersea_world::heightmap::TILE_CELLS).\nconst HM_TILE_CELLS: u32 = {}u;", undersea_world::heightmap::TILE_CELLS);
        for decl in [
            View::wgsl_declaration(),
            Image::wgsl_declaration(),
            Sun::wgsl_declaration(),
            Sky::wgsl_declaration(),
            Medium::wgsl_declaration(),
            Surface::wgsl_declaration(),
            Terrain::wgsl_declaration(),
            Caustics::wgsl_declaration(),
            March::wgsl_declaration(),
            Housing::wgsl_declaration(),
            Meshes::wgsl_declaration(),
            LightField::wgsl_declaration(),
            FrameParams::wgsl_declaration(),
            LightGpu::wgsl_declaration(),
            BandConst::wgsl_declaration(),
            crate::passes::caustics::PhotonGrid::wgsl_declaration(),
            crate::passes::caustics::PhotonParams::wgsl_declaration(),
            crate::passes::display::DisplayParams::wgsl_declaration(),
            crate::passes::forward_blur::BlurParams::wgsl_declaration(),
            crate::passes::caustics::SplatParams::wgsl_declaration(),
            crate::passes::caustics::SliceParams::wgsl_declaration(),
            crate::passes::caustics::VolumeParams::wgsl_declaration(),
            crate::passes::surface_mesh::MeshParams::wgsl_declaration(),
            crate::passes::temporal::TemporalParams::wgsl_declaration(),
            crate::passes::ocean_fft::OceanFftParams::wgsl_declaration(),
            crate::passes::caustics_denoise::DenoiseParams::wgsl_declaration(),
        ] {
            s += &decl;
        }
        s
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_struct_is_a_16_byte_multiple_without_hidden_padding() {
        for (name, size, members) in layouts() {
            assert_eq!(size % 16, 0, "{name}: {size} bytes");
            assert!(members.windows(2).all(|w| w[0].1 < w[1].1), "{name}: members out of order");
        }
        assert!(prelude().contains("struct FrameParams {\n    view: View,"));
    }

    #[test]
    fn no_struct_packs_unrelated_values_in_a_vec4() {
        // A 4-vector member is allowed only where its four lanes are one
        // quantity (a polynomial's coefficients); everything else is named.
        let allowed = ["agx_sigmoid_lo", "agx_sigmoid_hi"];
        for line in prelude().lines().filter(|l| l.ends_with(": vec4<f32>,") || l.ends_with(": vec4<u32>,")) {
            let name = line.trim().split(':').next().unwrap();
            assert!(allowed.contains(&name), "`{}` packs values in a vec4: give them names", line.trim());
        }
    }
}
