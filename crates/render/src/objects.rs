//! The scene's mesh objects on the GPU: the world's BVH nodes, triangles and
//! material albedos packed into one storage buffer of vec4s (one binding:
//! the water pass holds the default limit of eight storage buffers), read by
//! `lib/objects.wgsl`. Layout ([`crate::gpu_types::Meshes`] gives the offsets):
//! - node k: `[2k]` = (min.xyz, first), `[2k + 1]` = (max.xyz, count), the
//!   integers as bit patterns (count > 0: a leaf of triangles first …
//!   first + count; 0: an inner node, its left child k + 1, its right `first`);
//! - triangle i at `triangle_offset + 4i`: the corners (xyz) with the
//!   material (w of the first) and the object (w of the second), then the three
//!   vertex normals octahedrally encoded, two snorm16 each ([`oct_encode`]);
//! - material m, band b: float `m * band_count + b` from `albedo_offset`.

use crate::gpu_types::Meshes;
use undersea_world::Objects;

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

/// Where the parts of the buffer start, and the objects' vertical extent.
pub fn meshes(objects: &Objects) -> Meshes {
    let node_count = objects.bvh.nodes.len() as u32;
    let triangle_count = objects.positions.len() as u32;
    let top = objects.info.iter().map(|i| i.max_m[1]).fold(-1e9, f64::max) as f32;
    let bottom = objects.info.iter().map(|i| i.min_m[1]).fold(1e9, f64::min) as f32;
    Meshes { node_count, triangle_offset: 2 * node_count, albedo_offset: 2 * node_count + 4 * triangle_count, triangle_count, top_m: top, bottom_m: bottom, _pad0: 0, _pad1: 0 }
}

/// The buffer's contents (at least one vec4) in the layout of [`meshes`].
pub fn pack(objects: &Objects, albedo: &[f64]) -> Vec<[f32; 4]> {
    let bits = f32::from_bits;
    let mut data: Vec<[f32; 4]> = Vec::with_capacity(2 * objects.bvh.nodes.len() + 4 * objects.positions.len() + albedo.len() / 4 + 2);
    for n in &objects.bvh.nodes {
        data.push([n.min[0], n.min[1], n.min[2], bits(n.first)]);
        data.push([n.max[0], n.max[1], n.max[2], bits(n.count)]);
    }
    for (i, t) in objects.positions.iter().enumerate() {
        let m = objects.material[i];
        let o = objects.object_of(i as u32);
        data.push([t[0][0], t[0][1], t[0][2], bits(m)]);
        data.push([t[1][0], t[1][1], t[1][2], bits(o)]);
        data.push([t[2][0], t[2][1], t[2][2], 0.0]);
        let n = objects.normals[i];
        data.push([bits(oct_encode(n[0])), bits(oct_encode(n[1])), bits(oct_encode(n[2])), 0.0]);
    }
    debug_assert_eq!(data.len() as u32, meshes(objects).albedo_offset);
    for c in albedo.chunks(4) {
        data.push(std::array::from_fn(|k| c.get(k).copied().unwrap_or(0.0) as f32));
    }
    if data.is_empty() {
        data.push([0.0; 4]);
    }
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
