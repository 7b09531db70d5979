//! The scene's mesh objects on the GPU: the world's BVH nodes, triangles and
//! material albedos packed into one storage buffer of vec4s (one binding:
//! the water pass holds the default limit of eight storage buffers), read by
//! `lib/objects.wgsl`. Layout ([`crate::gpu_types::Meshes`] gives the offsets):
//! - node k: `[2k]` = (min.xyz, first), `[2k + 1]` = (max.xyz, count), the
//!   integers as bit patterns (count > 0: a leaf of triangles first …
//!   first + count; 0: an inner node, its left child k + 1, its right `first`);
//! - triangle i at `triangle_offset + 5i`: the corners (xyz) with the
//!   material (w of the first), the object (w of the second) and u₂ (w of the
//!   third), then the three vertex normals octahedrally encoded, two snorm16
//!   each ([`oct_encode`]), with v₂, then (u₀, v₀, u₁, v₁);
//! - material m, band b: float `m * band_count + b` from `albedo_offset`;
//! - material m at `material_offset + 3m`: (texture + 1, base colour factor),
//!   (metallic, roughness, the metallic-roughness and normal textures + 1, normal scale),
//!   (alpha factor, alpha cutoff, the dielectric's F0 against the water, 0); a masked material's triangles carry
//!   [`MASKED_BIT`] in their material word;
//! - the uplift cube's band albedos from `cube_offset`, the textures' headers
//!   from `texture_offset` and their texels from `texel_offset`;
//! - per object its bounding sphere from `object_offset`, and the particle
//!   phase function's share between the forward cut and each angle from
//!   `lobe_offset` ([`forward_lobe`]; the near-object correction of the water
//!   pass), and the specular lobe's directional albedos from `brdf_offset`.
//!   [`crate::gpu_types::Meshes`] says what each part holds.
//!
//! The buffer is u32s (`array<vec4<u32>>` in the shader): integers as they
//! are, floats as their bits, read back by `bitcast` (which keeps every bit).
//! Some integers (the octahedral normals, an exactly upward one packs to
//! 0x7fff0000; the texels) are NaN or denormal patterns as floats, which a
//! float-typed binding would expose to a backend that canonicalises NaNs or
//! flushes denormals on a load; a u32 binding never does.

use crate::gpu_types::Meshes;
use undersea_world::objects::brdf::{albedo_table, f0};
use undersea_world::objects::uplift::CUBE_RES;
use undersea_world::World;

/// vec4s per triangle.
pub const TRIANGLE_VEC4S: u32 = 5;

/// vec4s per material.
pub const MATERIAL_VEC4S: u32 = 3;

/// The bit of a triangle's material word that marks an alpha-masked material.
pub const MASKED_BIT: u32 = 1 << 31;

/// Octahedral encoding of a unit vector (Cigolle et al. 2014, JCGT 3(2)) as two snorm16 in a u32 (WGSL `pack2x16snorm`).
pub fn oct_encode(n: [f32; 3]) -> u32 {
    let l = n[0].abs() + n[1].abs() + n[2].abs();
    let (mut x, mut y) = (n[0] / l, n[1] / l);
    if n[2] < 0.0 {
        let (ox, oy) = (x, y);
        x = (1.0 - oy.abs()) * if ox >= 0.0 { 1.0 } else { -1.0 };
        y = (1.0 - ox.abs()) * if oy >= 0.0 { 1.0 } else { -1.0 };
    }
    let q = |v: f32| ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32;
    q(x) | (q(y) << 16)
}

/// The inverse of [`oct_encode`] (WGSL `oct_decode` in lib/objects.wgsl).
pub fn oct_decode(w: u32) -> [f32; 3] {
    let s = |v: u32| ((v & 0xffff) as u16 as i16 as f32 / 32767.0).max(-1.0);
    let (x, y) = (s(w), s(w >> 16));
    let z = 1.0 - x.abs() - y.abs();
    let t = (-z).max(0.0);
    let n = [x + if x >= 0.0 { -t } else { t }, y + if y >= 0.0 { -t } else { t }, z];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    n.map(|v| v / l)
}

/// Angles of the [`forward_lobe`] table: θ_k = (π/2) (k / (n − 1))², finer toward the forward peak.
pub const LOBE_ANGLES: usize = 64;

/// The particle phase function's share of scattering between the view's
/// forward cut and each angle θ_k of [`LOBE_ANGLES`] (the cumulative
/// distribution P(θ) less the cut's share F, at least 0): what the water in
/// front of an object receives from the directions the object hides.
pub fn forward_lobe(world: &World) -> Vec<f32> {
    (0..LOBE_ANGLES)
        .map(|k| {
            let u = k as f64 / (LOBE_ANGLES - 1) as f64;
            (world.particle.cdf_angle(std::f64::consts::FRAC_PI_2 * u * u) - world.forward_share).max(0.0) as f32
        })
        .collect()
}

/// Where the parts of the buffer start, and the objects' vertical extent.
pub fn meshes(world: &World) -> Meshes {
    let objects = &world.objects;
    let node_count = objects.bvh.nodes.len() as u32;
    let triangle_count = objects.positions.len() as u32;
    let top = objects.info.iter().map(|i| i.max_m[1]).fold(-1e9, f64::max) as f32;
    let bottom = objects.info.iter().map(|i| i.min_m[1]).fold(1e9, f64::min) as f32;
    let cube_floats = world.object_cube.as_ref().map_or(0, |c| c.table.len());
    let triangle_offset = 2 * node_count;
    let albedo_offset = triangle_offset + TRIANGLE_VEC4S * triangle_count;
    let material_offset = albedo_offset + world.object_albedo.len().div_ceil(4) as u32;
    let cube_offset = material_offset + MATERIAL_VEC4S * objects.materials.len() as u32;
    let texture_offset = cube_offset + cube_floats.div_ceil(4) as u32;
    let texel_offset = texture_offset + 2 * objects.textures.len() as u32;
    let texels: usize = objects.textures.iter().map(|t| t.texel_count()).sum();
    let object_offset = texel_offset + texels.div_ceil(4) as u32;
    let lobe_offset = object_offset + objects.info.len() as u32;
    let brdf_offset = lobe_offset + LOBE_ANGLES.div_ceil(4) as u32;
    Meshes {
        node_count,
        triangle_offset,
        albedo_offset,
        triangle_count,
        top_m: top,
        bottom_m: bottom,
        material_offset,
        cube_offset,
        texture_offset,
        texel_offset,
        cube_res: CUBE_RES as u32,
        object_offset,
        lobe_offset,
        lobe_count: LOBE_ANGLES as u32,
        brdf_offset,
        _pad0: 0,
    }
}

/// Floats as vec4s of their bits, the last one padded with zeros.
fn push_floats(data: &mut Vec<[u32; 4]>, v: impl Iterator<Item = f32>) {
    let v: Vec<u32> = v.map(f32::to_bits).collect();
    for c in v.chunks(4) {
        data.push(std::array::from_fn(|k| c.get(k).copied().unwrap_or(0)));
    }
}

/// The buffer's contents (at least one vec4) in the layout of [`meshes`], as
/// u32s: the integers as they are, the floats as their bits.
pub fn pack(world: &World) -> Vec<[u32; 4]> {
    let objects = &world.objects;
    let f = f32::to_bits;
    let layout = meshes(world);
    let mut data: Vec<[u32; 4]> = Vec::with_capacity(layout.brdf_offset as usize + 2 * 32 * 32 / 4 + 1);
    for n in &objects.bvh.nodes {
        data.push([f(n.min[0]), f(n.min[1]), f(n.min[2]), n.first]);
        data.push([f(n.max[0]), f(n.max[1]), f(n.max[2]), n.count]);
    }
    for (i, t) in objects.positions.iter().enumerate() {
        let m = objects.material[i];
        let o = objects.object_of(i as u32);
        let uv = objects.uvs[i];
        let masked = if objects.materials[m as usize].alpha_cutoff.is_some() { MASKED_BIT } else { 0 };
        data.push([f(t[0][0]), f(t[0][1]), f(t[0][2]), m | masked]);
        data.push([f(t[1][0]), f(t[1][1]), f(t[1][2]), o]);
        data.push([f(t[2][0]), f(t[2][1]), f(t[2][2]), f(uv[2][0])]);
        let n = objects.normals[i];
        data.push([oct_encode(n[0]), oct_encode(n[1]), oct_encode(n[2]), f(uv[2][1])]);
        data.push([f(uv[0][0]), f(uv[0][1]), f(uv[1][0]), f(uv[1][1])]);
    }
    debug_assert_eq!(data.len() as u32, layout.albedo_offset);
    push_floats(&mut data, world.object_albedo.iter().map(|&a| a as f32));
    debug_assert_eq!(data.len() as u32, layout.material_offset);
    for m in &objects.materials {
        let c = m.base_colour.map(|v| f(v as f32));
        data.push([m.texture.map_or(0, |t| t + 1), c[0], c[1], c[2]]);
        let textures = m.metal_rough_texture.map_or(0, |t| t + 1) | m.normal_texture.map_or(0, |t| t + 1) << 16;
        data.push([f(m.metallic as f32), f(m.roughness as f32), textures, f(m.normal_scale as f32)]);
        data.push([f(m.alpha_factor as f32), f(m.alpha_cutoff.unwrap_or(0.0) as f32), f(f0(m.ior, world.ior) as f32), 0]);
    }
    debug_assert_eq!(data.len() as u32, layout.cube_offset);
    if let Some(c) = &world.object_cube {
        push_floats(&mut data, c.table.iter().copied());
    }
    debug_assert_eq!(data.len() as u32, layout.texture_offset);
    let mut first = 0u32;
    for t in &objects.textures {
        let l = &t.levels[0];
        data.push([l.width, l.height, t.levels.len() as u32, t.wrap[0] as u32 + 4 * t.wrap[1] as u32 + if t.linear { 16 } else { 0 }]);
        data.push([first, 0, 0, 0]);
        first += t.texel_count() as u32;
    }
    debug_assert_eq!(data.len() as u32, layout.texel_offset);
    let packed: Vec<u32> = objects
        .textures
        .iter()
        .flat_map(|t| t.levels.iter().flat_map(|l| l.texels.iter().enumerate().map(|(i, p)| p[0] as u32 | (p[1] as u32) << 8 | (p[2] as u32) << 16 | (l.alpha.get(i).copied().unwrap_or(255) as u32) << 24)))
        .collect();
    for c in packed.chunks(4) {
        data.push(std::array::from_fn(|k| c.get(k).copied().unwrap_or(0)));
    }
    debug_assert_eq!(data.len() as u32, layout.object_offset);
    // Each object's bounding sphere: about its box's centre, out to its farthest corner.
    let centres: Vec<[f64; 3]> = objects.info.iter().map(|o| std::array::from_fn(|k| 0.5 * (o.min_m[k] + o.max_m[k]))).collect();
    let mut radii = vec![0.0f64; objects.info.len()];
    for (i, t) in objects.positions.iter().enumerate() {
        let o = objects.object_of(i as u32) as usize;
        for p in t {
            radii[o] = radii[o].max((0..3).map(|k| (p[k] as f64 - centres[o][k]).powi(2)).sum::<f64>().sqrt());
        }
    }
    for (c, r) in centres.iter().zip(&radii) {
        data.push([f(c[0] as f32), f(c[1] as f32), f(c[2] as f32), f(*r as f32)]);
    }
    debug_assert_eq!(data.len() as u32, layout.lobe_offset);
    push_floats(&mut data, forward_lobe(world).into_iter());
    debug_assert_eq!(data.len() as u32, layout.brdf_offset);
    push_floats(&mut data, albedo_table().iter().flat_map(|ab| ab.iter().copied()));
    data
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octahedral_normals_round_trip_within_a_hundredth_of_a_degree() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            // A spiral over the sphere, both poles and the seams included.
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 2000.0;
            let a = i as f64 * 2.399963;
            let r = (1.0 - z * z).sqrt();
            for n in [[r * a.cos(), r * a.sin(), z], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]] {
                let n32 = n.map(|v| v as f32);
                let m = oct_decode(oct_encode(n32));
                // The angle by atan2(|n × m|, n · m): acos of a dot product near 1 cannot resolve f32 normals.
                let m: Vec<f64> = m.iter().map(|&v| v as f64).collect();
                let c: f64 = (0..3).map(|k| n[k] * m[k]).sum();
                let x = [n[1] * m[2] - n[2] * m[1], n[2] * m[0] - n[0] * m[2], n[0] * m[1] - n[1] * m[0]];
                let s = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
                worst = worst.max(s.atan2(c).to_degrees());
            }
        }
        assert!(worst < 0.01, "worst {worst} deg");
    }
}
