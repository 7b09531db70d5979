//! Mesh objects (`[[objects]]`): glTF 2.0 (or OBJ) files placed in the world, their
//! triangles in world coordinates in the leaf order of one bounding-volume
//! hierarchy ([`bvh`]), their materials as spectral albedos ([`uplift`]).
//! Both renderers trace these same triangles: the reference through
//! [`Objects::intersect`] in f64, the real-time renderer through the packed
//! nodes and triangles (`undersea-render`'s objects buffer, `lib/objects.wgsl`).
//!
//! Supported and not (docs/scenes.md): triangles, triangle strips and fans of
//! every mesh of the file's default scene (or its first), through the node
//! hierarchy's transforms; vertex normals (computed from the faces where the
//! file has none); the metallic-roughness material ([`brdf`]): its base
//! colour factor and texture ([`texture`]: PNG or JPEG from a buffer view, a
//! data URI or a file; its TEXCOORD set; the sampler's wrap modes), the
//! texels uplifted to spectra through [`uplift::BandCube`]; its metallic and
//! roughness factors and texture; its normal texture (tangents per triangle);
//! alpha MASK ([`Objects::present`]).
//! OBJ (`tobj`): polygons as fans, normals, texture coordinates, the MTL's
//! diffuse colour Kd and its map_Kd texture (dielectric, roughness 1).
//! STL, binary or ASCII (read here): its facets, white, face normals (its
//! stored normals are not read); like OBJ, its numbers are taken as metres, y up.
//! Ignored, with a note in the log: points and lines (no surface), alpha
//! blending (BLEND is opaque), occlusion textures, emission, TANGENT,
//! KHR_texture_transform and KHR_materials_*, skins, morph targets,
//! animations, cameras and lights. Errors: a file that cannot be read or
//! parsed, a required extension, a mesh without positions, no triangles at
//! all, non-finite positions or texture coordinates, a texture whose image
//! cannot be read or decoded or whose mesh lacks its TEXCOORD set, more than
//! [`MAX_TRIANGLES`] or more than [`MAX_OBJECT_BYTES`] on the GPU.

pub mod brdf;
pub mod bvh;
mod load;
pub mod texture;
pub mod uplift;

use crate::geometry::{camera_basis, cross, dot, normalize, V3};
use crate::WorldError;
use undersea_optics::colour::SpectralBands;
use undersea_scene::Object;

pub use bvh::Bvh;
pub use texture::Texture;

/// Most triangles of all objects together (what one GPU storage binding of 128 MiB holds with the nodes and a texture or two).
pub const MAX_TRIANGLES: usize = 1_200_000;

/// Most bytes the objects' nodes, triangles and textures take on the GPU
/// together (the renderer's objects buffer is one storage binding: wgpu's
/// default limit, 128 MiB).
pub const MAX_OBJECT_BYTES: usize = 128 << 20;

/// Bytes per triangle on the GPU (5 vec4s: corners, normals, texture coordinates; `undersea-render`'s objects.rs).
pub const GPU_TRIANGLE_BYTES: usize = 80;

/// The BVH's share per triangle on the GPU in the per-object estimate (about 2/3 of a
/// 32-byte node per triangle with leaves of up to 4; the total is checked exactly, [`Objects::gpu_bytes`]).
pub const GPU_NODE_BYTES_PER_TRIANGLE: usize = 24;

/// A material: the base colour as a smooth spectrum, glTF's metallic and
/// roughness (the specular lobe of [`brdf`]) and its normal texture.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// glTF's base colour factor (linear sRGB).
    pub base_colour: [f64; 3],
    /// The base-colour texture (index into [`Objects::textures`]), multiplied by the factor.
    pub texture: Option<u32>,
    /// glTF's metallic and roughness factors (0 and 1 for OBJ and STL: Lambertian but for the dielectric's weak Fresnel).
    pub metallic: f64,
    pub roughness: f64,
    /// Their texture (blue: metallic, green: roughness; multiplied by the factors).
    pub metal_rough_texture: Option<u32>,
    /// The tangent-space normal texture and its scale (glTF's `normalTexture`).
    pub normal_texture: Option<u32>,
    pub normal_scale: f64,
    /// glTF's alpha MASK: where the base colour's alpha (factor × texture) is
    /// below this cutoff the surface is not there, for every ray; None: opaque.
    pub alpha_cutoff: Option<f64>,
    pub alpha_factor: f64,
    /// The dielectric's index (`KHR_materials_ior`; glTF's default 1.5): its F₀ against the water ([`brdf::f0`]).
    pub ior: f64,
    /// The spectrum of the factor (times the texture's mean colour when it has one:
    /// what the renderer's occlusion rays and other averages read).
    pub spectrum: uplift::Uplifted,
    /// The object it belongs to (index into the scene's objects).
    pub object: u32,
}

/// What the scene file placed, as loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectInfo {
    /// The label (the file's stem where the scene gives none).
    pub label: String,
    /// The semantic id of the label (1, 2, … in order of first appearance; 0 = nothing).
    pub semantic: u32,
    pub triangles: usize,
    /// World bounds [m].
    pub min_m: [f64; 3],
    pub max_m: [f64; 3],
}

/// Every object's triangles in BVH leaf order.
#[derive(Debug, Clone, Default)]
pub struct Objects {
    pub info: Vec<ObjectInfo>,
    pub materials: Vec<Material>,
    /// Per triangle: its corners [m] (world), unit vertex normals, texture coordinates, material index.
    pub positions: Vec<[[f32; 3]; 3]>,
    pub normals: Vec<[[f32; 3]; 3]>,
    pub uvs: Vec<[[f32; 2]; 3]>,
    pub material: Vec<u32>,
    /// The base-colour textures of every object.
    pub textures: Vec<Texture>,
    /// The hierarchy; its leaves index the arrays above directly (order = identity).
    pub bvh: Bvh,
}

/// An object's surface at a hit ([`Objects::surface`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The shading normal, facing the viewer.
    pub normal: [f64; 3],
    /// The face's own normal, facing the viewer.
    pub geometric: [f64; 3],
    pub metallic: f64,
    pub roughness: f64,
    /// The dielectric's index (its material's).
    pub ior: f64,
}

/// A ray's nearest object hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectHit {
    pub t: f64,
    pub triangle: u32,
    /// Barycentric coordinates of corners 1 and 2.
    pub u: f64,
    pub v: f64,
}

/// The rotation of `[yaw, pitch, roll]` (docs/scenes.md): the columns are the
/// world directions of the asset's +x (its left), +y (up) and +z (front).
pub fn object_rotation(rotation_deg: [f64; 3]) -> [V3; 3] {
    let [fwd, right, up] = camera_basis(rotation_deg[0], rotation_deg[1]);
    let (s, c) = rotation_deg[2].to_radians().sin_cos();
    let up_r: V3 = std::array::from_fn(|k| up[k] * c + right[k] * s);
    let right_r: V3 = std::array::from_fn(|k| right[k] * c - up[k] * s);
    [right_r.map(|v| -v), up_r, fwd]
}

/// An asset point (its own frame, metres) in the world.
pub fn place(o: &Object, p: [f64; 3]) -> [f64; 3] {
    let r = object_rotation(o.rotation_deg);
    std::array::from_fn(|k| o.position_m[k] + o.scale * (r[0][k] * p[0] + r[1][k] * p[1] + r[2][k] * p[2]))
}

/// Objects already loaded, by their settings and each model file's stamp
/// (modification time and size, or its registration in [`crate::files`]; the
/// files it names in turn are not stamped): a scene change that keeps them (a slider in the viewer) neither
/// reads the files again nor makes the renderer upload them again.
type CacheKey = (String, Vec<crate::files::Stamp>);

fn cache() -> &'static std::sync::Mutex<Vec<(CacheKey, std::sync::Arc<Objects>)>> {
    static CACHE: std::sync::OnceLock<std::sync::Mutex<Vec<(CacheKey, std::sync::Arc<Objects>)>>> = std::sync::OnceLock::new();
    CACHE.get_or_init(|| std::sync::Mutex::new(Vec::new()))
}

impl Objects {
    /// [`Objects::load`] through a cache of the last two sets (the same `Arc` for the same objects).
    pub fn load_cached(objects: &[Object]) -> Result<std::sync::Arc<Objects>, WorldError> {
        let stamps = objects.iter().map(|o| crate::files::stamp(std::path::Path::new(&o.file)).unwrap_or((None, 0, 0))).collect();
        let key = (format!("{objects:?}"), stamps);
        if let Some((_, o)) = cache().lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, _)| *k == key) {
            return Ok(o.clone());
        }
        let loaded = std::sync::Arc::new(Objects::load(objects)?);
        let mut c = cache().lock().unwrap_or_else(|e| e.into_inner());
        if c.len() >= 2 {
            c.remove(0);
        }
        c.push((key, loaded.clone()));
        Ok(loaded)
    }

    /// Loads and places every object of the scene.
    pub fn load(objects: &[Object]) -> Result<Objects, WorldError> {
        let mut out = Objects::default();
        let mut labels: Vec<String> = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            let field = format!("objects[{i}].file");
            let mesh = load::load(&o.file).map_err(|message| WorldError { field: field.clone(), message: format!("{}: {message}", o.file) })?;
            if out.positions.len() + mesh.positions.len() > MAX_TRIANGLES {
                return Err(WorldError { field, message: format!("{}: {} triangles bring the scene's objects to {}, more than the {MAX_TRIANGLES} the renderer carries", o.file, mesh.positions.len(), out.positions.len() + mesh.positions.len()) });
            }
            let label = if o.label.trim().is_empty() {
                std::path::Path::new(&o.file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
            } else {
                o.label.clone()
            };
            let semantic = match labels.iter().position(|l| *l == label) {
                Some(k) => k as u32 + 1,
                None => {
                    labels.push(label.clone());
                    labels.len() as u32
                }
            };
            let rot = object_rotation(o.rotation_deg);
            let first_material = out.materials.len() as u32;
            let first_texture = out.textures.len() as u32;
            for m in &mesh.materials {
                let mean = m.texture.map_or([1.0; 3], |t| mesh.textures[t].mean());
                let rgb: [f64; 3] = std::array::from_fn(|k| m.base_colour[k] * mean[k]);
                let index = |t: Option<usize>| t.map(|t| first_texture + t as u32);
                out.materials.push(Material {
                    base_colour: m.base_colour,
                    texture: index(m.texture),
                    metallic: m.metallic,
                    roughness: m.roughness,
                    metal_rough_texture: index(m.metal_rough_texture),
                    normal_texture: index(m.normal_texture),
                    normal_scale: m.normal_scale,
                    alpha_cutoff: m.alpha_cutoff,
                    alpha_factor: m.alpha_factor,
                    ior: m.ior,
                    spectrum: uplift::uplift(rgb),
                    object: i as u32,
                });
            }
            out.textures.extend(mesh.textures);
            // (The renderer packs two texture indices + 1 into 16 bits each.)
            if out.textures.len() >= u16::MAX as usize {
                return Err(WorldError { field, message: format!("{}: its textures bring the scene's objects to {}, more than the {} the renderer indexes", o.file, out.textures.len(), u16::MAX - 1) });
            }
            let bytes = (out.positions.len() + mesh.positions.len()) * (GPU_TRIANGLE_BYTES + GPU_NODE_BYTES_PER_TRIANGLE) + 4 * out.textures.iter().map(|t| t.texel_count()).sum::<usize>();
            if bytes > MAX_OBJECT_BYTES {
                return Err(WorldError { field, message: format!("{}: its triangles and textures bring the scene's objects to about {} MiB on the GPU, more than the {} MiB the renderer carries (fewer triangles or smaller textures)", o.file, bytes >> 20, MAX_OBJECT_BYTES >> 20) });
            }
            let mut min_m = [f64::INFINITY; 3];
            let mut max_m = [f64::NEG_INFINITY; 3];
            for (t, tri) in mesh.positions.iter().enumerate() {
                let w: [[f32; 3]; 3] = std::array::from_fn(|c| place(o, tri[c]).map(|v| v as f32));
                for c in w.iter() {
                    for k in 0..3 {
                        min_m[k] = min_m[k].min(c[k] as f64);
                        max_m[k] = max_m[k].max(c[k] as f64);
                    }
                }
                let geometric = face_normal(&w);
                let n: [[f32; 3]; 3] = std::array::from_fn(|c| match mesh.normals[t][c] {
                    Some(a) => {
                        let v: V3 = std::array::from_fn(|k| rot[0][k] * a[0] + rot[1][k] * a[1] + rot[2][k] * a[2]);
                        let v = normalize(v);
                        if v.iter().all(|x| x.is_finite()) {
                            v.map(|x| x as f32)
                        } else {
                            geometric
                        }
                    }
                    None => geometric,
                });
                out.positions.push(w);
                out.normals.push(n);
                out.uvs.push(mesh.uvs[t]);
                out.material.push(first_material + mesh.material[t]);
            }
            out.info.push(ObjectInfo { label, semantic, triangles: mesh.positions.len(), min_m, max_m });
        }
        out.build_bvh();
        // The exact size once the hierarchy is built (the estimate above names the object that overflows first).
        let bytes = out.gpu_bytes();
        if bytes > MAX_OBJECT_BYTES {
            return Err(WorldError { field: "objects".into(), message: format!("the objects' triangles, hierarchy and textures take {} MiB on the GPU, more than the {} MiB the renderer carries (fewer triangles or smaller textures)", bytes >> 20, MAX_OBJECT_BYTES >> 20) });
        }
        Ok(out)
    }

    /// Builds the hierarchy and puts the triangles in its leaf order.
    fn build_bvh(&mut self) {
        let bvh = Bvh::build(&self.positions);
        self.uvs.resize(self.positions.len(), [[0.0; 2]; 3]);
        let take = |v: &Vec<[[f32; 3]; 3]>| bvh.order.iter().map(|&i| v[i as usize]).collect::<Vec<_>>();
        self.positions = take(&self.positions);
        self.normals = take(&self.normals);
        self.uvs = bvh.order.iter().map(|&i| self.uvs[i as usize]).collect();
        self.material = bvh.order.iter().map(|&i| self.material[i as usize]).collect();
        self.bvh = Bvh { nodes: bvh.nodes, order: (0..self.positions.len() as u32).collect() };
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Bytes of the renderer's objects buffer, at most (`undersea-render`'s
    /// objects.rs): 32 per node, [`GPU_TRIANGLE_BYTES`] per triangle, 4 per
    /// texel, the uplift cube at the most bands (4 MiB), 48 per material and 16
    /// per object and their band albedos, the lobe and BRDF tables.
    pub fn gpu_bytes(&self) -> usize {
        let texels: usize = self.textures.iter().map(|t| t.texel_count()).sum();
        let cube = if self.textures.is_empty() { 0 } else { 4 * uplift::CUBE_RES.pow(3) * 32 };
        32 * self.bvh.nodes.len() + GPU_TRIANGLE_BYTES * self.positions.len() + 4 * texels + cube + (48 + 4 * 32) * self.materials.len() + 16 * self.info.len() + 256 + 8 * brdf::ALBEDO_TABLE_SIZE.pow(2) + 32
    }

    /// The object (index into the scene's objects) triangle `tri` belongs to.
    pub fn object_of(&self, tri: u32) -> u32 {
        self.materials[self.material[tri as usize] as usize].object
    }

    /// The nearest triangle hit of o + t d with 0 < t < t_max.
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<ObjectHit> {
        // The traversal accepts only nearer hits, so the last one accepted is the nearest.
        let mut best_uv = (0.0, 0.0);
        let (t, triangle) = self.bvh.traverse(o, d, t_max, |tri, t_best| {
            let (t, u, v) = intersect_triangle(&self.positions[tri as usize], o, d, t_best)?;
            if !self.present(&ObjectHit { t, triangle: tri, u, v }) {
                return None;
            }
            best_uv = (u, v);
            Some(t)
        })?;
        Some(ObjectHit { t, triangle, u: best_uv.0, v: best_uv.1 })
    }

    /// The shading normal at a hit (the vertex normals interpolated), turned to face −d.
    pub fn normal(&self, h: &ObjectHit, d: [f64; 3]) -> [f64; 3] {
        let n = self.normals[h.triangle as usize];
        let w = [1.0 - h.u - h.v, h.u, h.v];
        let s: V3 = normalize(std::array::from_fn(|k| (0..3).map(|c| w[c] * n[c][k] as f64).sum()));
        // Facing the viewer by the face; the shading normal on the same side.
        let g = self.geometric_normal(h.triangle, d);
        if dot(s, g) < 0.0 {
            s.map(|v| -v)
        } else {
            s
        }
    }

    /// The shading normal of triangle `tri` at the point p on it (its
    /// barycentrics from p), facing −d.
    pub fn normal_at_point(&self, tri: u32, p: [f64; 3], d: [f64; 3]) -> [f64; 3] {
        let t = &self.positions[tri as usize];
        let a: V3 = t[0].map(|v| v as f64);
        let e1: V3 = std::array::from_fn(|k| t[1][k] as f64 - a[k]);
        let e2: V3 = std::array::from_fn(|k| t[2][k] as f64 - a[k]);
        let q: V3 = std::array::from_fn(|k| p[k] - a[k]);
        let (d11, d12, d22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
        let (q1, q2) = (dot(q, e1), dot(q, e2));
        let det = d11 * d22 - d12 * d12;
        let (u, v) = if det.abs() > 0.0 { ((d22 * q1 - d12 * q2) / det, (d11 * q2 - d12 * q1) / det) } else { (0.0, 0.0) };
        self.normal(&ObjectHit { t: 0.0, triangle: tri, u: u.clamp(0.0, 1.0), v: v.clamp(0.0, 1.0) }, d)
    }

    /// The linear sRGB base colour at a hit on a textured material (the factor
    /// times the texture's level 0, bilinear), None for an untextured one.
    pub fn texture_rgb(&self, h: &ObjectHit) -> Option<[f64; 3]> {
        let m = &self.materials[self.material[h.triangle as usize] as usize];
        let t = &self.textures[m.texture? as usize];
        let c = self.uvs[h.triangle as usize];
        let w = [1.0 - h.u - h.v, h.u, h.v];
        let uv: [f64; 2] = std::array::from_fn(|k| (0..3).map(|i| w[i] * c[i][k] as f64).sum());
        let rgb = t.bilinear(0, uv);
        Some(std::array::from_fn(|k| m.base_colour[k] * rgb[k]))
    }

    /// Whether the surface is there at a hit: not where a masked material's
    /// alpha (factor × its base-colour texture's level 0, bilinear) is below
    /// its cutoff (CPU twin of `object_present`, lib/objects.wgsl).
    pub fn present(&self, h: &ObjectHit) -> bool {
        // (Bare triangles without materials, as some tests build, are there.)
        let Some(m) = self.material.get(h.triangle as usize).and_then(|&m| self.materials.get(m as usize)) else { return true };
        match m.alpha_cutoff {
            None => true,
            Some(cutoff) => m.alpha_factor * m.texture.map_or(1.0, |t| self.textures[t as usize].alpha(self.uv_at(h))) >= cutoff,
        }
    }

    /// The texture coordinates at a hit.
    pub fn uv_at(&self, h: &ObjectHit) -> [f64; 2] {
        let c = self.uvs[h.triangle as usize];
        let w = [1.0 - h.u - h.v, h.u, h.v];
        std::array::from_fn(|k| (0..3).map(|i| w[i] * c[i][k] as f64).sum())
    }

    /// The surface at a hit seen along d: its shading normal (the normal
    /// texture's where the material has one, facing −d), metallic and roughness
    /// (factors times the texture's blue and green, level 0 bilinear).
    pub fn surface(&self, h: &ObjectHit, d: [f64; 3]) -> SurfacePoint {
        let m = &self.materials[self.material[h.triangle as usize] as usize];
        let mut n = self.normal(h, d);
        let (mut metallic, mut roughness) = (m.metallic, m.roughness);
        if let Some(t) = m.metal_rough_texture {
            let c = self.textures[t as usize].bilinear(0, self.uv_at(h));
            metallic *= c[2];
            roughness *= c[1];
        }
        if let Some(t) = m.normal_texture {
            let c = self.textures[t as usize].bilinear(0, self.uv_at(h));
            let (tangent, bitangent) = self.tangents(h.triangle, n);
            // Seen from behind its winding, the whole frame turns over (glTF's double-sided
            // rule): with n already turned, the texture's x and y turn too.
            let back = dot(face_normal(&self.positions[h.triangle as usize]).map(|v| v as f64), d) > 0.0;
            let s = if back { -m.normal_scale } else { m.normal_scale };
            let x = (2.0 * c[0] - 1.0) * s;
            let y = (2.0 * c[1] - 1.0) * s;
            let z = 2.0 * c[2] - 1.0;
            let p: V3 = normalize(std::array::from_fn(|k| tangent[k] * x + bitangent[k] * y + n[k] * z));
            // (Kept only facing the viewer: a normal tilted past the view would see nothing.)
            if p.iter().all(|v| v.is_finite()) && dot(p, d) < 0.0 {
                n = p;
            }
        }
        SurfacePoint { normal: n, geometric: self.geometric_normal(h.triangle, d), metallic, roughness, ior: m.ior }
    }

    /// The face normal of triangle `tri`, turned to face −d.
    pub fn geometric_normal(&self, tri: u32, d: [f64; 3]) -> [f64; 3] {
        let g = face_normal(&self.positions[tri as usize]).map(|v| v as f64);
        if dot(g, d) > 0.0 {
            g.map(|v| -v)
        } else {
            g
        }
    }

    /// The tangent frame of triangle `tri` about the shading normal n: the
    /// tangent along increasing u (Gram–Schmidt against n) and the bitangent
    /// n × t, turned toward decreasing v (glTF's normal textures have +y up in
    /// the image, and v runs down it), so a mirrored layout keeps its sense.
    /// Per triangle, from its corners and texture coordinates (a file's
    /// TANGENT is not read). CPU twin of `object_tangents` (lib/objects.wgsl).
    pub fn tangents(&self, tri: u32, n: V3) -> (V3, V3) {
        let p = self.positions[tri as usize];
        let q = self.uvs[tri as usize];
        let e1: V3 = std::array::from_fn(|k| (p[1][k] - p[0][k]) as f64);
        let e2: V3 = std::array::from_fn(|k| (p[2][k] - p[0][k]) as f64);
        let (du1, dv1) = ((q[1][0] - q[0][0]) as f64, (q[1][1] - q[0][1]) as f64);
        let (du2, dv2) = ((q[2][0] - q[0][0]) as f64, (q[2][1] - q[0][1]) as f64);
        let det = du1 * dv2 - du2 * dv1;
        let fallback = || {
            let a = if n[0].abs() < 0.7 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
            let t = normalize(cross(a, n));
            (t, cross(n, t))
        };
        if det.abs() < 1e-20 {
            return fallback();
        }
        // dP/du and dP/dv.
        let dpdu: V3 = std::array::from_fn(|k| (dv2 * e1[k] - dv1 * e2[k]) / det);
        let dpdv: V3 = std::array::from_fn(|k| (du1 * e2[k] - du2 * e1[k]) / det);
        let t: V3 = std::array::from_fn(|k| dpdu[k] - n[k] * dot(n, dpdu));
        let t = normalize(t);
        if !t.iter().all(|v| v.is_finite()) {
            return fallback();
        }
        let b = cross(n, t);
        let sign = if dot(b, dpdv) > 0.0 { -1.0 } else { 1.0 };
        (t, b.map(|v| v * sign))
    }

    /// Whether any material has a texture (the renderers then need a [`uplift::BandCube`]).
    pub fn has_textures(&self) -> bool {
        self.materials.iter().any(|m| m.texture.is_some())
    }

    /// Each material's band albedos (band averages of its spectrum), row-major [material][band].
    pub fn band_albedos(&self, bands: &SpectralBands) -> Vec<f64> {
        self.materials.iter().flat_map(|m| (0..bands.count()).map(move |b| bands.band_average(b, |l| m.spectrum.at(l)))).collect()
    }
}

/// The unit normal of a triangle by its winding (+y for a degenerate one).
fn face_normal(t: &[[f32; 3]; 3]) -> [f32; 3] {
    let a: V3 = std::array::from_fn(|k| (t[1][k] - t[0][k]) as f64);
    let b: V3 = std::array::from_fn(|k| (t[2][k] - t[0][k]) as f64);
    let n = cross(a, b);
    let l = dot(n, n).sqrt();
    if l > 0.0 && l.is_finite() {
        n.map(|v| (v / l) as f32)
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Möller & Trumbore (1997): t, u, v of the ray's hit with the triangle, 0 < t < t_max.
pub fn intersect_triangle(tri: &[[f32; 3]; 3], o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, f64, f64)> {
    let p0: V3 = tri[0].map(|v| v as f64);
    let e1: V3 = std::array::from_fn(|k| tri[1][k] as f64 - p0[k]);
    let e2: V3 = std::array::from_fn(|k| tri[2][k] as f64 - p0[k]);
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det.abs() < 1e-18 {
        return None;
    }
    let inv = 1.0 / det;
    let s: V3 = std::array::from_fn(|k| o[k] - p0[k]);
    let u = dot(s, p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = dot(e2, q) * inv;
    (t > 0.0 && t < t_max).then_some((t, u, v))
}

#[cfg(test)]
mod tests;
