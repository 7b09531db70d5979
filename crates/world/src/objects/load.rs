//! Reading one glTF 2.0 or OBJ file into triangles in the asset's frame (what
//! mod.rs lists as supported, ignored and refused).

use super::texture::{Texture, Wrap};
use gltf::mesh::Mode;
use std::path::Path;

/// One file's triangles in its own frame (metres, y up), after the node transforms.
pub(super) struct Mesh {
    pub positions: Vec<[[f64; 3]; 3]>,
    /// Unit vertex normals where the file has them.
    pub normals: Vec<[Option<[f64; 3]>; 3]>,
    /// Texture coordinates of the corners (glTF's convention: origin top-left; 0 where the file has none).
    pub uvs: Vec<[[f32; 2]; 3]>,
    /// Per triangle an index into `materials`.
    pub material: Vec<u32>,
    /// One per distinct material used (the default material white).
    pub materials: Vec<MeshMaterial>,
    /// The base-colour textures the materials name.
    pub textures: Vec<Texture>,
}

/// A material as read: glTF's base colour factor (linear sRGB; OBJ's Kd) and
/// its texture, the metallic and roughness factors and their texture (blue:
/// metallic, green: roughness), the normal texture and its scale (indices into
/// [`Mesh::textures`]).
pub(super) struct MeshMaterial {
    pub base_colour: [f64; 3],
    pub texture: Option<usize>,
    pub metallic: f64,
    pub roughness: f64,
    pub metal_rough_texture: Option<usize>,
    pub normal_texture: Option<usize>,
    pub normal_scale: f64,
    /// glTF's `alphaMode` MASK: the cutoff below which the surface is not there
    /// (the base colour factor's alpha times its texture's); None: opaque.
    pub alpha_cutoff: Option<f64>,
    pub alpha_factor: f64,
    /// `KHR_materials_ior`'s index (glTF's default 1.5 without it).
    pub ior: f64,
}

impl MeshMaterial {
    /// A Lambertian material (what OBJ and STL give): glTF's metallic 0 and roughness 1.
    pub fn matte(base_colour: [f64; 3], texture: Option<usize>) -> MeshMaterial {
        MeshMaterial { base_colour, texture, metallic: 0.0, roughness: 1.0, metal_rough_texture: None, normal_texture: None, normal_scale: 1.0, alpha_cutoff: None, alpha_factor: 1.0, ior: super::brdf::DIELECTRIC_IOR }
    }
}

impl Mesh {
    fn empty() -> Mesh {
        Mesh { positions: Vec::new(), normals: Vec::new(), uvs: Vec::new(), material: Vec::new(), materials: Vec::new(), textures: Vec::new() }
    }
}

/// A material's `KHR_materials_ior` index: glTF's 1.5 without one; outside
/// 1 … 5 (0, which the extension allows for "infinite", included) also 1.5, with a note.
fn ior_of(mat: &gltf::Material, note: &mut impl FnMut(&str)) -> f64 {
    match mat.ior() {
        None => super::brdf::DIELECTRIC_IOR,
        Some(n) if (1.0..=5.0).contains(&n) => n as f64,
        Some(n) => {
            note(&format!("KHR_materials_ior {n} (outside 1 to 5: taken as 1.5)"));
            super::brdf::DIELECTRIC_IOR
        }
    }
}

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    }
}

/// The encoded bytes of a glTF image: a buffer view, a `data:` URI or a file beside the asset.
fn image_bytes(image: &gltf::Image, folder: &Path, buffers: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    let name = format!("image {}", image.index());
    match image.source() {
        gltf::image::Source::View { view, .. } => {
            let data = buffers.get(view.buffer().index()).ok_or_else(|| format!("{name}: its buffer view names a missing buffer"))?;
            data.get(view.offset()..view.offset() + view.length()).map(|b| b.to_vec()).ok_or_else(|| format!("{name}: its buffer view lies beyond its buffer"))
        }
        gltf::image::Source::Uri { uri, .. } => match crate::files::buffer_file(folder, uri).map_err(|e| format!("{name}: {e}"))? {
            Some(file) => crate::files::read(&file).map_err(|e| format!("{name} ({}) cannot be read ({e})", file.display())),
            None => data_uri(uri).map_err(|e| format!("{name}: {e}")),
        },
    }
}

/// The bytes of a base64 `data:` URI.
fn data_uri(uri: &str) -> Result<Vec<u8>, String> {
    let (head, body) = uri.split_once(',').ok_or("a data URI without a comma")?;
    if !head.ends_with(";base64") {
        return Err("a data URI that is not base64".into());
    }
    crate::files::base64_decode(body).ok_or_else(|| "its data URI is not valid base64".into())
}

type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    // Column-major: (a b)[c][r] = Σ_k a[k][r] b[c][k].
    std::array::from_fn(|c| std::array::from_fn(|r| (0..4).map(|k| a[k][r] * b[c][k]).sum()))
}

fn apply(m: &M4, p: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r])
}

/// The normal matrix's action: the cofactor matrix of the upper 3 × 3 (det · M⁻ᵀ), signed by det.
fn apply_normal(m: &M4, n: [f64; 3]) -> [f64; 3] {
    let a = |r: usize, c: usize| m[c][r];
    let cof = [
        [a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1), a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2), a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0)],
        [a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2), a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0), a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1)],
        [a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1), a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2), a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)],
    ];
    let det = a(0, 0) * cof[0][0] + a(0, 1) * cof[0][1] + a(0, 2) * cof[0][2];
    let s = det.signum();
    let v: [f64; 3] = std::array::from_fn(|r| s * (cof[r][0] * n[0] + cof[r][1] * n[1] + cof[r][2] * n[2]));
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

/// Triangles of the corner list of one primitive in its mode (None: no surface).
fn triangles(mode: Mode, idx: &[u32]) -> Option<Vec<[u32; 3]>> {
    Some(match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        Mode::TriangleStrip => (2..idx.len()).map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] }).collect(),
        Mode::TriangleFan => (2..idx.len()).map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => return None,
    })
}

/// The buffers of a glTF document: the .glb's binary chunk, `data:` URIs
/// (base64), `file:` URIs and files relative to `folder` (read through
/// [`crate::files`], so that a web page's registered files serve), each at
/// least its `byteLength`.
fn gltf_buffers(doc: &gltf::Document, folder: &Path, mut blob: Option<Vec<u8>>) -> Result<Vec<Vec<u8>>, String> {
    doc.buffers()
        .map(|b| {
            let mut data = match b.source() {
                gltf::buffer::Source::Bin => blob.take().ok_or_else(|| format!("buffer {} is the binary chunk, which the file lacks", b.index()))?,
                gltf::buffer::Source::Uri(uri) => match crate::files::buffer_file(folder, uri).map_err(|e| format!("buffer {}: {e}", b.index()))? {
                    Some(file) => crate::files::read(&file).map_err(|e| format!("buffer {} ({}) cannot be read ({e})", b.index(), file.display()))?,
                    None => data_uri(uri).map_err(|e| format!("buffer {}: {e}", b.index()))?,
                },
            };
            if data.len() < b.length() {
                return Err(format!("buffer {} holds {} bytes, fewer than its byteLength {}", b.index(), data.len(), b.length()));
            }
            while data.len() % 4 != 0 {
                data.push(0);
            }
            Ok(data)
        })
        .collect()
}

pub(super) fn load(path: &str) -> Result<Mesh, String> {
    if !crate::files::is_file(Path::new(path)) {
        return Err("no such file".into());
    }
    let lower = path.to_ascii_lowercase();
    if lower.ends_with(".obj") {
        return load_obj(path);
    }
    if lower.ends_with(".stl") {
        let bytes = crate::files::read(Path::new(path)).map_err(|e| format!("cannot be read ({e})"))?;
        return stl(&bytes);
    }
    let unreadable = |e: gltf::Error| format!("not a readable glTF 2.0 file ({e})");
    let bytes = crate::files::read(Path::new(path)).map_err(|e| format!("cannot be read ({e})"))?;
    let gltf::Gltf { document: doc, blob } = gltf::Gltf::from_slice(&bytes).map_err(unreadable)?;
    let folder = Path::new(path).parent().unwrap_or_else(|| Path::new(""));
    let buffers = gltf_buffers(&doc, folder, blob)?;
    let required: Vec<&str> = doc.extensions_required().filter(|&e| e != "KHR_materials_ior").collect();
    if !required.is_empty() {
        return Err(format!("requires the glTF extension(s) {} (of the required extensions only KHR_materials_ior is supported)", required.join(", ")));
    }
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or("has no scene")?;
    let mut mesh = Mesh::empty();
    // glTF material index (None = the default material) → index into mesh.materials; texture index → mesh.textures.
    let mut materials: Vec<(Option<usize>, u32)> = Vec::new();
    let mut textures: Vec<(usize, bool, bool, usize)> = Vec::new();
    let mut ignored: Vec<String> = Vec::new();
    for e in doc.extensions_used() {
        if e == "KHR_texture_transform" || (e.starts_with("KHR_materials_") && e != "KHR_materials_ior") {
            ignored.push(e.to_string());
        }
    }
    let identity: M4 = std::array::from_fn(|c| std::array::from_fn(|r| if r == c { 1.0 } else { 0.0 }));
    let mut stack: Vec<(gltf::Node, M4)> = scene.nodes().map(|n| (n, identity)).collect();
    let mut note = |s: &str| {
        if !ignored.iter().any(|x| x == s) {
            ignored.push(s.to_string());
        }
    };
    while let Some((node, parent)) = stack.pop() {
        let local: M4 = node.transform().matrix().map(|c| c.map(|v| v as f64));
        let m = mul(&parent, &local);
        for child in node.children() {
            stack.push((child, m));
        }
        if node.skin().is_some() {
            note("skins");
        }
        if node.camera().is_some() {
            note("cameras");
        }
        let Some(gmesh) = node.mesh() else { continue };
        for prim in gmesh.primitives() {
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
            let Some(positions) = reader.read_positions() else {
                return Err(format!("mesh {} has a primitive without POSITION", gmesh.index()));
            };
            let positions: Vec<[f64; 3]> = positions.map(|p| apply(&m, p.map(|v| v as f64))).collect();
            if positions.iter().flatten().any(|v| !v.is_finite()) {
                return Err(format!("mesh {} has non-finite positions", gmesh.index()));
            }
            let normals: Option<Vec<[f64; 3]>> = reader.read_normals().map(|it| it.map(|n| apply_normal(&m, n.map(|v| v as f64))).collect());
            let idx: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if let Some(&bad) = idx.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(format!("mesh {} has index {bad} beyond its {} vertices", gmesh.index(), positions.len()));
            }
            let Some(tris) = triangles(prim.mode(), &idx) else {
                note("points and lines");
                continue;
            };
            if prim.morph_targets().next().is_some() {
                note("morph targets");
            }
            let mat = prim.material();
            let pbr = mat.pbr_metallic_roughness();
            let base_texture = pbr.base_color_texture();
            let mr_texture = pbr.metallic_roughness_texture();
            let normal_texture = mat.normal_texture();
            // One set of texture coordinates per corner: the base colour's, else the others'.
            let sets: Vec<(&str, u32)> = [base_texture.as_ref().map(|t| ("base-colour", t.tex_coord())), mr_texture.as_ref().map(|t| ("metallic-roughness", t.tex_coord())), normal_texture.as_ref().map(|t| ("normal", t.tex_coord()))].into_iter().flatten().collect();
            let uvs: Option<Vec<[f32; 2]>> = match sets.first() {
                None => None,
                Some(&(kind, set)) => {
                    if sets.iter().any(|&(_, s)| s != set) {
                        note(&format!("a material's textures on different TEXCOORD sets (all read TEXCOORD_{set})"));
                    }
                    let uvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(set).map(|c| c.into_f32().collect());
                    if uvs.as_ref().is_none_or(|u| u.len() < positions.len()) {
                        return Err(format!("mesh {} has a {kind} texture but no TEXCOORD_{set} for every vertex", gmesh.index()));
                    }
                    uvs
                }
            };
            if uvs.as_ref().is_some_and(|u| u.iter().flatten().any(|v| !v.is_finite())) {
                return Err(format!("mesh {} has non-finite texture coordinates", gmesh.index()));
            }
            let masked = mat.alpha_mode() == gltf::material::AlphaMode::Mask;
            if mat.alpha_mode() == gltf::material::AlphaMode::Blend {
                note("alpha blending (BLEND surfaces are drawn opaque)");
            }
            if mat.occlusion_texture().is_some() {
                note("occlusion textures");
            }
            if mat.emissive_texture().is_some() || mat.emissive_factor().iter().any(|&e| e > 0.0) {
                note("emission");
            }
            if normal_texture.is_some() && reader.read_tangents().is_some() {
                note("TANGENT (tangents follow each triangle's texture coordinates)");
            }
            if pbr.roughness_factor() < super::brdf::MIN_ROUGHNESS as f32 && pbr.metallic_roughness_texture().is_none() {
                note(&format!("roughness below {} (taken as {})", super::brdf::MIN_ROUGHNESS, super::brdf::MIN_ROUGHNESS));
            }
            let key = mat.index();
            let local_index = match materials.iter().find(|(k, _)| *k == key) {
                Some(&(_, i)) => i,
                None => {
                    // A glTF texture read once per encoding (colour or data), shared by the materials that name it.
                    // (A masked material's base colour keeps its alpha.)
                    let mut load_texture = |t: gltf::Texture, linear: bool, alpha: bool| -> Result<usize, String> {
                        if let Some(&(_, _, _, i)) = textures.iter().find(|&&(k, l, a, _)| k == t.index() && l == linear && a == alpha) {
                            return Ok(i);
                        }
                        let sampler = t.sampler();
                        let bytes = image_bytes(&t.source(), folder, &buffers).map_err(|e| format!("texture {}: {e}", t.index()))?;
                        let tex = Texture::decode(&bytes, [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())], linear, alpha).map_err(|e| format!("texture {} (image {}) {e}", t.index(), t.source().index()))?;
                        mesh.textures.push(tex);
                        textures.push((t.index(), linear, alpha, mesh.textures.len() - 1));
                        Ok(mesh.textures.len() - 1)
                    };
                    let c = pbr.base_color_factor();
                    let texture = base_texture.as_ref().map(|i| load_texture(i.texture(), false, masked)).transpose()?;
                    let metal_rough_texture = mr_texture.as_ref().map(|i| load_texture(i.texture(), true, false)).transpose()?;
                    let normal = normal_texture.as_ref().map(|i| load_texture(i.texture(), true, false)).transpose()?;
                    mesh.materials.push(MeshMaterial {
                        base_colour: [c[0] as f64, c[1] as f64, c[2] as f64],
                        texture,
                        metallic: pbr.metallic_factor() as f64,
                        roughness: pbr.roughness_factor() as f64,
                        metal_rough_texture,
                        normal_texture: normal,
                        normal_scale: normal_texture.as_ref().map_or(1.0, |n| n.scale() as f64),
                        alpha_cutoff: masked.then(|| mat.alpha_cutoff().unwrap_or(0.5) as f64),
                        alpha_factor: c[3] as f64,
                        ior: ior_of(&mat, &mut note),
                    });
                    let i = mesh.materials.len() as u32 - 1;
                    materials.push((key, i));
                    i
                }
            };
            for t in tris {
                mesh.positions.push(t.map(|i| positions[i as usize]));
                mesh.normals.push(t.map(|i| normals.as_ref().map(|n| n[i as usize])));
                mesh.uvs.push(t.map(|i| uvs.as_ref().map_or([0.0; 2], |u| u[i as usize])));
                mesh.material.push(local_index);
            }
        }
    }
    if doc.animations().next().is_some() {
        note("animations");
    }
    if mesh.positions.is_empty() {
        return Err("has no triangles in its scene".into());
    }
    if !ignored.is_empty() {
        eprintln!("note: {path}: ignored {}", ignored.join(", "));
    }
    Ok(mesh)
}

/// A Wavefront OBJ file (the `tobj` crate): its polygons as triangle fans, its
/// normals, each material's diffuse colour Kd from its MTL file (white where
/// there is none or the MTL cannot be read, with a note).
fn load_obj(path: &str) -> Result<Mesh, String> {
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true, ..Default::default() };
    // Through crate::files (a web page's registered files), the MTL files relative to the OBJ's folder.
    let bytes = crate::files::read(Path::new(path)).map_err(|e| format!("cannot be read ({e})"))?;
    let folder = Path::new(path).parent().unwrap_or_else(|| Path::new("")).to_path_buf();
    // A map_Kd names its image relative to its MTL file (which lies relative to the OBJ).
    let texture_folders: Vec<std::path::PathBuf> = crate::files::obj_material_libraries(&String::from_utf8_lossy(&bytes)).iter().filter_map(|m| folder.join(m).parent().map(Path::to_path_buf)).collect();
    let mtl = |name: &Path| match crate::files::read(&folder.join(name)) {
        Ok(b) => tobj::load_mtl_buf(&mut std::io::BufReader::new(&b[..])),
        Err(_) => Err(tobj::LoadError::OpenFileFailed),
    };
    let (models, materials) = tobj::load_obj_buf(&mut std::io::BufReader::new(&bytes[..]), &options, mtl).map_err(|e| format!("not a readable OBJ file ({e})"))?;
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            eprintln!("note: {path}: its materials cannot be read ({e}); every face is white");
            Vec::new()
        }
    };
    let mut mesh = Mesh::empty();
    // OBJ material index (None: the default white) → index into mesh.materials.
    let mut used: Vec<(Option<usize>, u32)> = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let p: Vec<[f64; 3]> = m.positions.chunks_exact(3).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]).collect();
        if p.iter().flatten().any(|v| !v.is_finite()) {
            return Err(format!("object {:?} has non-finite positions", model.name));
        }
        let n: Vec<[f64; 3]> = m.normals.chunks_exact(3).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]).collect();
        let uv: Vec<[f32; 2]> = m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        if uv.iter().flatten().any(|v| !v.is_finite()) {
            return Err(format!("object {:?} has non-finite texture coordinates", model.name));
        }
        if !uv.is_empty() && uv.len() < p.len() {
            return Err(format!("object {:?} has texture coordinates for {} of its {} vertices", model.name, uv.len(), p.len()));
        }
        if let Some(&bad) = m.indices.iter().find(|&&i| i as usize >= p.len()) {
            return Err(format!("object {:?} has index {bad} beyond its {} vertices", model.name, p.len()));
        }
        let key = m.material_id.filter(|&i| i < materials.len());
        let local = match used.iter().find(|(k, _)| *k == key) {
            Some(&(_, i)) => i,
            None => {
                let kd = key.and_then(|i| materials[i].diffuse).unwrap_or([1.0; 3]);
                // map_Kd (modulated by Kd, as glTF's factor): a texture that cannot be read leaves Kd alone, with a note, as a missing MTL does.
                let texture = match key.and_then(|i| materials[i].diffuse_texture.as_deref()) {
                    None => None,
                    Some(name) => match texture_folders.iter().map(|f| f.join(name)).find(|f| crate::files::is_file(f)).ok_or_else(|| "no such file beside its MTL".to_string()).and_then(|f| crate::files::read(&f).map_err(|e| e.to_string())).and_then(|b| Texture::decode(&b, [Wrap::Repeat; 2], false, false)) {
                        Ok(t) => {
                            mesh.textures.push(t);
                            Some(mesh.textures.len() - 1)
                        }
                        Err(e) => {
                            eprintln!("note: {path}: its map_Kd {name} is not used ({e})");
                            None
                        }
                    },
                };
                mesh.materials.push(MeshMaterial::matte([kd[0] as f64, kd[1] as f64, kd[2] as f64], texture));
                used.push((key, mesh.materials.len() as u32 - 1));
                mesh.materials.len() as u32 - 1
            }
        };
        if uv.is_empty() && mesh.materials[local as usize].texture.is_some() {
            eprintln!("note: {path}: object {:?} has a textured material but no vt (its faces read the texture's corner texel)", model.name);
        }
        for t in m.indices.chunks_exact(3) {
            let t = [t[0] as usize, t[1] as usize, t[2] as usize];
            mesh.positions.push(t.map(|i| p[i]));
            // OBJ's v runs up from the image's bottom; glTF's (ours) down from its top.
            mesh.uvs.push(t.map(|i| uv.get(i).map_or([0.0; 2], |c| [c[0], 1.0 - c[1]])));
            mesh.normals.push(t.map(|i| n.get(i).map(|v| {
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                v.map(|x| x / l)
            })));
            mesh.material.push(local);
        }
    }
    if mesh.positions.is_empty() {
        return Err("has no faces".into());
    }
    Ok(mesh)
}

/// An STL file, binary or ASCII: its triangles, one white material (STL has
/// no colour), face normals (the files' stored normals are often missing or
/// wrong, so they are not read). Binary when its length is 84 + 50 × the
/// count in its header (an ASCII file's text could begin like a binary
/// header, "solid …", but not with that length).
pub(super) fn stl(bytes: &[u8]) -> Result<Mesh, String> {
    let mut positions = Vec::new();
    let count = bytes.get(80..84).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as usize);
    match count {
        Some(n) if bytes.len() == 84 + 50 * n => {
            for f in bytes[84..].chunks_exact(50) {
                let v = |k: usize| f64::from(f32::from_le_bytes([f[12 + 4 * k], f[13 + 4 * k], f[14 + 4 * k], f[15 + 4 * k]]));
                positions.push([[v(0), v(1), v(2)], [v(3), v(4), v(5)], [v(6), v(7), v(8)]]);
            }
        }
        _ => {
            let text = std::str::from_utf8(bytes).map_err(|_| "is neither a binary STL (its length does not match its triangle count) nor an ASCII one (not text)".to_string())?;
            if !text.trim_start().starts_with("solid") {
                return Err("is neither a binary STL (its length does not match its triangle count) nor an ASCII one (no 'solid' line)".into());
            }
            let mut corners: Vec<[f64; 3]> = Vec::new();
            for (line_no, line) in text.lines().enumerate() {
                let mut words = line.split_whitespace();
                match words.next() {
                    Some("vertex") => {
                        let v: Vec<f64> = words.map(str::parse).collect::<Result<_, _>>().map_err(|_| format!("line {}: a vertex needs three numbers", line_no + 1))?;
                        if v.len() != 3 {
                            return Err(format!("line {}: a vertex needs three numbers", line_no + 1));
                        }
                        corners.push([v[0], v[1], v[2]]);
                    }
                    Some("endloop") => {
                        // Polygons of more than three corners as fans.
                        if corners.len() < 3 {
                            return Err(format!("line {}: a facet needs at least three vertices", line_no + 1));
                        }
                        for i in 2..corners.len() {
                            positions.push([corners[0], corners[i - 1], corners[i]]);
                        }
                        corners.clear();
                    }
                    _ => {}
                }
            }
        }
    }
    if positions.iter().flatten().flatten().any(|v| !v.is_finite()) {
        return Err("has non-finite vertex positions".into());
    }
    if positions.is_empty() {
        return Err("has no facets".into());
    }
    let n = positions.len();
    Ok(Mesh { positions, normals: vec![[None; 3]; n], uvs: vec![[[0.0; 2]; 3]; n], material: vec![0; n], materials: vec![MeshMaterial::matte([1.0; 3], None)], textures: Vec::new() })
}
