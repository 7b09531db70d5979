use super::*;
use crate::geometry::dot;

/// A small LCG for the tests' random rays and triangles.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn the_hierarchy_finds_the_brute_force_nearest_hit() {
    let mut r = Lcg(7);
    let mut tris = Vec::new();
    for _ in 0..3000 {
        let c = [r.next() * 20.0 - 10.0, r.next() * 20.0 - 10.0, r.next() * 20.0 - 10.0];
        let t: [[f32; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|k| (c[k] + r.next() * 1.5 - 0.75) as f32));
        tris.push(t);
    }
    let mut objects = Objects { positions: tris.clone(), normals: vec![[[0.0, 1.0, 0.0]; 3]; tris.len()], material: vec![0; tris.len()], ..Default::default() };
    objects.build_bvh();
    let mut hits = 0;
    for _ in 0..4000 {
        let o = [r.next() * 30.0 - 15.0, r.next() * 30.0 - 15.0, r.next() * 30.0 - 15.0];
        let d = normalize([r.next() - 0.5, r.next() - 0.5, r.next() - 0.5]);
        let brute = objects.positions.iter().enumerate().filter_map(|(i, t)| intersect_triangle(t, o, d, 1e9).map(|h| (h.0, i as u32))).min_by(|a, b| a.0.total_cmp(&b.0));
        let got = objects.intersect(o, d, 1e9).map(|h| (h.t, h.triangle));
        assert_eq!(got, brute, "ray {o:?} {d:?}");
        hits += got.is_some() as usize;
    }
    assert!(hits > 500, "{hits} hits: the test's rays should mostly meet triangles");
    // Deep trees stay within the traversal stack, and every triangle is in exactly one leaf.
    let mut seen = vec![0; objects.positions.len()];
    for n in objects.bvh.nodes.iter().filter(|n| n.count > 0) {
        for i in n.first..n.first + n.count {
            seen[i as usize] += 1;
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
}

#[test]
fn rotations_follow_the_camera_conventions() {
    let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12);
    // yaw 0: the front (+z) looks along +x, up stays up, the asset's left (+x) lies at −z.
    let [x, y, z] = object_rotation([0.0, 0.0, 0.0]);
    assert!(close(z, [1.0, 0.0, 0.0]) && close(y, [0.0, 1.0, 0.0]) && close(x, [0.0, 0.0, -1.0]), "{x:?} {y:?} {z:?}");
    // yaw 90: the asset's own axes.
    let [x, y, z] = object_rotation([90.0, 0.0, 0.0]);
    assert!(close(x, [1.0, 0.0, 0.0]) && close(y, [0.0, 1.0, 0.0]) && close(z, [0.0, 0.0, 1.0]), "{x:?} {y:?} {z:?}");
    // pitch 30 raises the front; roll 90 turns the up toward the right (−x of the asset).
    let [_, _, z] = object_rotation([90.0, 30.0, 0.0]);
    assert!(close(z, [0.0, 0.5, 3f64.sqrt() / 2.0]));
    let [x, y, _] = object_rotation([90.0, 0.0, 90.0]);
    assert!(close(y, [-1.0, 0.0, 0.0]) && close(x, [0.0, 1.0, 0.0]), "{x:?} {y:?}");
    // Proper rotations everywhere.
    for rot in [[12.0, -40.0, 33.0], [250.0, 80.0, -170.0]] {
        let [x, y, z] = object_rotation(rot);
        assert!((dot(cross(x, y), z) - 1.0).abs() < 1e-12);
    }
}

/// A .gltf with one embedded buffer (a data URI) holding `positions` and `indices`,
/// its one node with `matrix` (column-major) and the base colour `rgb`; `extra`
/// is spliced into the top-level JSON.
pub(crate) fn gltf_text(positions: &[[f32; 3]], indices: &[u32], mode: u32, matrix: Option<[f32; 16]>, rgb: [f32; 3], extra: &str) -> String {
    let mut bytes: Vec<u8> = positions.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let pos_len = bytes.len();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let matrix = matrix.map_or(String::new(), |m| format!(",\"matrix\":{:?}", m));
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0{matrix}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"mode":{mode},"material":0}}]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[{},{},{},1.0],"metallicFactor":0.0}}}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}},{{"buffer":0,"byteOffset":{pos_len},"byteLength":{}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":{:?},"max":{:?}}},{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}]{extra}}}"#,
        rgb[0],
        rgb[1],
        rgb[2],
        bytes.len(),
        base64(&bytes),
        indices.len() * 4,
        positions.len(),
        lo,
        hi,
        indices.len()
    )
}

fn base64(b: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The unit cube [−½, ½]³ (8 corners, 12 triangles).
pub(crate) fn cube() -> (Vec<[f32; 3]>, Vec<u32>) {
    let p: Vec<[f32; 3]> = (0..8).map(|i| [(i & 1) as f32 - 0.5, ((i >> 1) & 1) as f32 - 0.5, ((i >> 2) & 1) as f32 - 0.5]).collect();
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let idx = faces.iter().flat_map(|f| [f[0], f[1], f[2], f[0], f[2], f[3]]).collect();
    (p, idx)
}

/// The cube of [`cube`] as an OBJ using material `red` of `cube.mtl` (its quads
/// as OBJ faces, 1-based).
fn cube_obj(p: &[[f32; 3]], idx: &[u32]) -> String {
    let mut obj = String::from("mtllib cube.mtl\nusemtl red\n");
    for v in p {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for q in idx.chunks(6) {
        obj += &format!("f {} {} {} {}\n", q[0] + 1, q[1] + 1, q[2] + 1, q[5] + 1);
    }
    obj
}

/// The placed triangles to 0.1 mm, sorted (the same set whatever the file's order).
fn placed_triangles(o: &Objects) -> Vec<Vec<i64>> {
    let mut t: Vec<Vec<i64>> = o.positions.iter().map(|t| t.iter().flatten().map(|v| (v * 1e4).round() as i64).collect()).collect();
    t.sort();
    t
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn a_placed_cube_lies_where_the_scene_and_its_node_put_it() {
    let dir = std::env::temp_dir().join(format!("undersea-objects-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p, idx) = cube();
    // The node scales x by 2 and moves it 1 m up; the scene turns it (yaw 0: the asset's +z to +x) and moves it.
    let m = [2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
    let file = write(&dir, "cube.gltf", &gltf_text(&p, &idx, 4, Some(m), [0.8, 0.1, 0.1], ""));
    let o = Object { file, position_m: [10.0, -20.0, 5.0], rotation_deg: [0.0, 0.0, 0.0], scale: 1.5, label: String::new() };
    let objects = Objects::load(std::slice::from_ref(&o)).unwrap();
    assert_eq!(objects.positions.len(), 12);
    let info = &objects.info[0];
    assert_eq!((info.label.as_str(), info.semantic), ("cube", 1));
    // Asset x ∈ [−1, 1] → world −z, y ∈ [½, 1½], z ∈ [−½, ½] → world x; × 1.5, then moved.
    let want_min = [10.0 - 0.75, -20.0 + 0.75, 5.0 - 1.5];
    let want_max = [10.0 + 0.75, -20.0 + 2.25, 5.0 + 1.5];
    for k in 0..3 {
        assert!((info.min_m[k] - want_min[k]).abs() < 1e-5 && (info.max_m[k] - want_max[k]).abs() < 1e-5, "{info:?}");
    }
    // A ray down onto the top face: t and the normal.
    let h = objects.intersect([10.2, 0.0, 5.3], [0.0, -1.0, 0.0], 1e3).unwrap();
    assert!((h.t - (20.0 - 2.25)).abs() < 1e-5, "{h:?}");
    let n = objects.normal(&h, [0.0, -1.0, 0.0]);
    assert!((n[1] - 1.0).abs() < 1e-9, "{n:?}");
    // The red base colour becomes a red spectrum.
    let bands = undersea_optics::colour::SpectralBands::uniform(6).unwrap();
    let a = objects.band_albedos(&bands);
    assert!(a[5] > 0.5 && a[2] < 0.15, "{a:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_files_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("undersea-objects-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p, idx) = cube();
    let err = |file: String| {
        let o = Object { file, ..Default::default() };
        Objects::load(&[o]).unwrap_err()
    };
    let e = err(dir.join("missing.gltf").display().to_string());
    assert!(e.field == "objects[0].file" && e.message.contains("no such file"), "{e}");
    let e = err(write(&dir, "junk.gltf", "{ not json"));
    assert!(e.message.contains("not a readable glTF"), "{e}");
    let e = err(write(&dir, "junk.obj", "not an obj\n"));
    assert!(e.message.contains("has no faces"), "{e}");
    let e = err(write(&dir, "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n"));
    assert!(e.message.contains("OBJ") || e.message.contains("index"), "{e}");
    let e = err(write(&dir, "lines.gltf", &gltf_text(&p, &idx, 1, None, [1.0; 3], "")));
    assert!(e.message.contains("no triangles"), "{e}");
    let e = err(write(&dir, "ext.gltf", &gltf_text(&p, &idx, 4, None, [1.0; 3], r#","extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]"#)));
    assert!(e.message.contains("KHR_draco_mesh_compression"), "{e}");
    let mut bad = p.clone();
    bad[3][1] = f32::NAN;
    let text = gltf_text(&bad, &idx, 4, None, [1.0; 3], "").replace("NaN", "0.0");
    let e = err(write(&dir, "nan.gltf", &text));
    assert!(e.message.contains("non-finite"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_obj_with_its_mtl_loads_the_same_cube_as_gltf() {
    let dir = std::env::temp_dir().join(format!("undersea-objects-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p, idx) = cube();
    let obj = cube_obj(&p, &idx);
    write(&dir, "cube.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
    let obj_file = write(&dir, "cube.obj", &obj);
    let gltf_file = write(&dir, "cube.gltf", &gltf_text(&p, &idx, 4, None, [0.8, 0.1, 0.1], ""));
    let place = |file: String| Object { file, position_m: [1.0, -3.0, 2.0], rotation_deg: [10.0, 20.0, 30.0], scale: 2.0, label: String::new() };
    let a = Objects::load(&[place(obj_file)]).unwrap();
    let b = Objects::load(&[place(gltf_file)]).unwrap();
    assert_eq!(a.positions.len(), 12);
    let key = placed_triangles;
    assert_eq!(key(&a), key(&b), "the same placed triangles");
    assert_eq!(a.materials[0].base_colour, [0.800000011920929, 0.10000000149011612, 0.10000000149011612]);
    assert_eq!(a.info[0].label, "cube");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn binary_and_ascii_stl_load_the_same_cube_as_gltf() {
    let dir = std::env::temp_dir().join(format!("undersea-objects-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p, idx) = cube();
    let tris: Vec<[[f32; 3]; 3]> = idx.chunks(3).map(|t| [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]]).collect();
    // Binary: 80-byte header (beginning "solid", as some writers do), count, 50 bytes per facet (a zero normal: not read).
    let mut bin = b"solid written by a careless exporter".to_vec();
    bin.resize(80, b' ');
    bin.extend((tris.len() as u32).to_le_bytes());
    for t in &tris {
        bin.extend([0u8; 12]);
        for v in t.iter().flatten() {
            bin.extend(v.to_le_bytes());
        }
        bin.extend([0u8; 2]);
    }
    let bin_file = dir.join("cube.stl");
    std::fs::write(&bin_file, &bin).unwrap();
    let mut text = String::from("solid cube\n");
    for t in &tris {
        text += "  facet normal 0 0 0\n    outer loop\n";
        for v in t {
            text += &format!("      vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]);
        }
        text += "    endloop\n  endfacet\n";
    }
    text += "endsolid cube\n";
    let ascii_file = write(&dir, "cube_ascii.STL", &text);
    let gltf_file = write(&dir, "cube.gltf", &gltf_text(&p, &idx, 4, None, [1.0; 3], ""));
    let place = |file: String| Object { file, position_m: [1.0, -3.0, 2.0], rotation_deg: [10.0, 20.0, 30.0], scale: 2.0, label: String::new() };
    let key = placed_triangles;
    let g = Objects::load(&[place(gltf_file)]).unwrap();
    for file in [bin_file.display().to_string(), ascii_file] {
        let s = Objects::load(&[place(file.clone())]).unwrap();
        assert_eq!(key(&s), key(&g), "{file}: the same placed triangles");
        assert_eq!(s.materials.len(), 1);
        assert_eq!(s.materials[0].base_colour, [1.0; 3], "STL has no colour: glTF's default white");
        // Face normals (the file's zero normals are not read): outward, as the glTF cube's.
        for (t, n) in s.positions.iter().zip(&s.normals) {
            let f = face_normal(t);
            assert!(n.iter().all(|v| dot(v.map(f64::from), f.map(f64::from)) > 0.999), "{file}: a face normal");
        }
    }
    let err = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).unwrap();
        Objects::load(&[Object { file: dir.join(name).display().to_string(), ..Default::default() }]).unwrap_err().message
    };
    assert!(err("short.stl", &bin[..bin.len() - 7]).contains("neither a binary STL"), "a truncated binary file");
    assert!(err("empty.stl", b"solid nothing\nendsolid nothing\n").contains("no facets"));
    assert!(err("bad.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n").contains("line 4"));
    assert!(err("nan.stl", b"solid x\nouter loop\nvertex 0 0 0\nvertex 1 0 NaN\nvertex 0 1 0\nendloop\n").contains("non-finite"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn files_registered_in_memory_load_as_files_on_disk_do() {
    // As the web page hands them over: paths that are not on the file system, a .gltf whose
    // buffer is a separate (percent-escaped) file, and an OBJ with its MTL beside it.
    let (p, idx) = cube();
    let embedded = gltf_text(&p, &idx, 4, None, [0.8, 0.1, 0.1], "");
    let uri = embedded.split("base64,").nth(1).unwrap().split('"').next().unwrap();
    let bin = crate::files::base64_decode(uri).unwrap();
    let external = embedded.replace(&format!("data:application/octet-stream;base64,{uri}"), "cube%20data.bin");
    let folder = std::path::Path::new("undersea-memory-test/scenes/models");
    crate::files::register(&folder.join("cube.gltf"), external.into_bytes());
    let place = |file: &str| Object { file: file.into(), position_m: [1.0, -3.0, 2.0], rotation_deg: [10.0, 20.0, 30.0], scale: 2.0, label: String::new() };
    let missing = Objects::load(&[place("undersea-memory-test/scenes/models/cube.gltf")]).unwrap_err();
    assert!(missing.message.contains("cube data.bin") && missing.message.contains("cannot be read"), "{missing}");
    assert_eq!(crate::files::references(&folder.join("cube.gltf")).unwrap(), vec![folder.join("cube data.bin")]);
    crate::files::register(&folder.join("cube data.bin"), bin);
    let obj = cube_obj(&p, &idx);
    crate::files::register(&folder.join("cube.obj"), obj.into_bytes());
    crate::files::register(&folder.join("cube.mtl"), b"newmtl red\nKd 0.8 0.1 0.1\n".to_vec());
    assert_eq!(crate::files::references(&folder.join("cube.obj")).unwrap(), vec![folder.join("cube.mtl")]);
    let dir = std::env::temp_dir().join(format!("undersea-objects-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let on_disk = Objects::load(&[place(&write(&dir, "cube.gltf", &embedded))]).unwrap();
    let key = placed_triangles;
    // (The path through a folder and back names the same registered file.)
    for file in ["undersea-memory-test/scenes/models/cube.gltf", "undersea-memory-test/scenes/x/../models/cube.obj"] {
        let o = Objects::load(&[place(file)]).unwrap();
        assert_eq!(key(&o), key(&on_disk), "{file}: the same placed triangles");
        assert!((o.materials[0].base_colour[0] - 0.8).abs() < 1e-6 && (o.materials[0].base_colour[1] - 0.1).abs() < 1e-6, "{file}: {:?}", o.materials[0].base_colour);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// scenes/objects/panel.gltf's texture (make_objects.py), its cell colours as the PNG holds them.
const PANEL_CELLS: [[[u8; 3]; 2]; 2] = [[[200, 30, 30], [40, 170, 60]], [[40, 60, 200], [220, 200, 40]]];

fn panel_asset(name: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/objects").join(name).display().to_string()
}

/// The base colour seen by rays onto the front of the panel `placed` (its asset +z), per cell.
fn panel_colours(o: &Objects, placed: &Object) -> [[[f64; 3]; 2]; 2] {
    let front = object_rotation(placed.rotation_deg)[2];
    std::array::from_fn(|row| {
        std::array::from_fn(|col| {
            // Cell centres at ±0.25 (asset units); +x is u = 1 (the image's right seen from the front), +y is v = 0 (its top).
            let p = place(placed, [if col == 0 { -0.25 } else { 0.25 }, if row == 0 { 0.25 } else { -0.25 }, 0.0]);
            let h = o.intersect(std::array::from_fn(|k| p[k] + 5.0 * front[k]), front.map(|v| -v), 1e3).unwrap();
            o.texture_rgb(&h).unwrap()
        })
    })
}

#[test]
fn a_base_colour_texture_maps_by_its_coordinates_in_gltf_and_obj_alike() {
    let placed = Object { file: panel_asset("panel.gltf"), position_m: [1.0, -7.0, 2.0], rotation_deg: [40.0, -10.0, 5.0], scale: 2.0, ..Default::default() };
    let o = Objects::load(std::slice::from_ref(&placed)).unwrap();
    assert_eq!(o.textures.len(), 1);
    let t = &o.textures[0];
    assert_eq!((t.levels[0].width, t.levels[0].height, t.levels.len()), (64, 64, 7));
    assert_eq!(t.wrap, [texture::Wrap::ClampToEdge; 2]);
    let seen = panel_colours(&o, &placed);
    for (row, cells) in PANEL_CELLS.iter().enumerate() {
        for (col, want) in cells.iter().enumerate() {
            let want = want.map(texture::srgb_decode);
            for k in 0..3 {
                assert!((seen[row][col][k] - want[k]).abs() < 1e-9, "cell ({row}, {col}): {:?} against {want:?}", seen[row][col]);
            }
        }
    }
    // The material's own spectrum is the texture's mean colour's (what averages such as occlusion rays read).
    let mean = t.mean();
    let own = o.materials[0].spectrum.linear_srgb();
    assert!((0..3).all(|k| (own[k] - mean[k]).abs() < 1e-3), "{own:?} {mean:?}");
    // The same quad as OBJ with map_Kd and a Kd that halves it: OBJ's v runs up from the image's bottom.
    let dir = std::env::temp_dir().join(format!("undersea-objects-texture-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(panel_asset("panel.png"), dir.join("chart.png")).unwrap();
    write(&dir, "panel.mtl", "newmtl chart\nKd 0.5 0.5 0.5\nmap_Kd chart.png\n");
    let obj = write(&dir, "panel.obj", "mtllib panel.mtl\nv -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl chart\nf 1/1 2/2 3/3 4/4\n");
    let placed_obj = Object { file: obj.clone(), ..placed.clone() };
    let from_obj = Objects::load(std::slice::from_ref(&placed_obj)).unwrap();
    let seen_obj = panel_colours(&from_obj, &placed_obj);
    for row in 0..2 {
        for col in 0..2 {
            for k in 0..3 {
                assert!((seen_obj[row][col][k] - 0.5 * seen[row][col][k]).abs() < 1e-9, "OBJ cell ({row}, {col}): {:?}", seen_obj[row][col]);
            }
        }
    }
    // An MTL in a subfolder names its texture relative to itself.
    std::fs::create_dir_all(dir.join("mats")).unwrap();
    std::fs::copy(panel_asset("panel.png"), dir.join("mats/chart.png")).unwrap();
    write(&dir, "mats/sub.mtl", "newmtl chart\nKd 1 1 1\nmap_Kd chart.png\n");
    let sub = write(&dir, "sub.obj", &std::fs::read_to_string(&obj).unwrap().replace("mtllib panel.mtl", "mtllib mats/sub.mtl"));
    let from_sub = Objects::load(&[Object { file: sub, ..placed.clone() }]).unwrap();
    assert_eq!(from_sub.textures.len(), 1, "the MTL's folder's chart.png");
    assert_eq!(crate::files::references(&dir.join("mats/sub.mtl")).unwrap(), [crate::files::normalise(&dir.join("mats/chart.png"))]);
    // Non-finite texture coordinates are an error in OBJ as in glTF.
    let e = Objects::load(&[Object { file: write(&dir, "nan.obj", &std::fs::read_to_string(&obj).unwrap().replace("vt 1 1", "vt nan 1")), ..Default::default() }]).unwrap_err();
    assert!(e.message.contains("non-finite texture coordinates"), "{e}");
    // What a web page must fetch: the glTF's image, the MTL's texture.
    assert_eq!(crate::files::references(std::path::Path::new(&panel_asset("panel.gltf"))).unwrap(), [crate::files::normalise(&std::path::Path::new(&panel_asset("panel.png")))]);
    assert_eq!(crate::files::references(&dir.join("panel.mtl")).unwrap(), [crate::files::normalise(&dir.join("chart.png"))]);
    // A glTF whose image is missing is an error naming the texture and the image; an OBJ's map_Kd only a note.
    let gltf = std::fs::read_to_string(panel_asset("panel.gltf")).unwrap().replace("panel.png", "gone.png");
    let e = Objects::load(&[Object { file: write(&dir, "gone.gltf", &gltf), ..Default::default() }]).unwrap_err();
    assert!(e.field == "objects[0].file" && e.message.contains("texture 0: image 0") && e.message.contains("gone.png") && e.message.contains("cannot be read"), "{e}");
    std::fs::remove_file(dir.join("chart.png")).unwrap();
    let untextured = Objects::load(&[Object { file: obj, ..Default::default() }]).unwrap();
    assert!(untextured.textures.is_empty() && untextured.materials[0].base_colour == [0.5; 3]);
    // Not an image at all.
    std::fs::write(dir.join("panel.png"), b"not a png").unwrap();
    let e = Objects::load(&[Object { file: write(&dir, "junk.gltf", &std::fs::read_to_string(panel_asset("panel.gltf")).unwrap()), ..Default::default() }]).unwrap_err();
    assert!(e.message.contains("texture 0 (image 0) is not a readable PNG or JPEG image"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn normal_and_metallic_roughness_textures_turn_and_describe_the_surface_where_their_texels_say() {
    // scenes/objects/plate.gltf (make_objects.py): its top half (v < ½, the asset's +y side)
    // tilts the normal 25° toward +v (the asset's −y), its bottom half toward −v; its left
    // half (the asset's −x, u < ½) is metal of roughness 0.45, its right a dielectric of 0.7.
    let placed = Object { file: panel_asset("plate.gltf"), position_m: [0.5, -6.0, -1.0], rotation_deg: [30.0, 50.0, -20.0], scale: 1.5, ..Default::default() };
    let o = Objects::load(std::slice::from_ref(&placed)).unwrap();
    let rot = object_rotation(placed.rotation_deg);
    let front = rot[2];
    let (s, c) = 25f64.to_radians().sin_cos();
    for (x, y) in [(-0.25, 0.25), (0.25, 0.25), (-0.25, -0.25), (0.25, -0.25)] {
        let p = place(&placed, [x, y, 0.0]);
        // Seen obliquely (the normal must not depend on the view, as long as it faces it).
        let d = normalize(std::array::from_fn(|k| -front[k] + 0.3 * rot[0][k]));
        let h = o.intersect(std::array::from_fn(|k| p[k] - 5.0 * d[k]), d, 1e3).unwrap();
        let sp = o.surface(&h, d);
        let local = if y > 0.0 { [0.0, -s, c] } else { [0.0, s, c] };
        let want: [f64; 3] = std::array::from_fn(|k| rot[0][k] * local[0] + rot[1][k] * local[1] + rot[2][k] * local[2]);
        let angle = dot(sp.normal, want).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(angle < 0.6, "cell ({x}, {y}): normal {:?} vs {want:?}, {angle:.2}°", sp.normal);
        let (metallic, roughness) = if x < 0.0 { (1.0, 0.45) } else { (0.0, 0.7) };
        assert!((sp.metallic - metallic).abs() < 1e-9 && (sp.roughness - roughness).abs() < 0.003, "cell ({x}, {y}): {sp:?}");
    }
    // A mirrored layout (u decreasing along +x): the tangent follows u, the bitangent still
    // points to decreasing v, so a texel's tilt lands where the texture's own sense puts it.
    let mut m = Objects { positions: vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]], normals: vec![[[0.0, 0.0, 1.0]; 3]], material: vec![0], ..Default::default() };
    for (uvs, tangent) in [([[0.0, 1.0], [1.0, 1.0], [0.0, 0.0]], [1.0, 0.0, 0.0]), ([[1.0, 1.0], [0.0, 1.0], [1.0, 0.0]], [-1.0, 0.0, 0.0])] {
        m.uvs = vec![uvs];
        let (t, b) = m.tangents(0, [0.0, 0.0, 1.0]);
        assert!(dot(t, tangent) > 0.999 && b[1] > 0.999, "uvs {uvs:?}: t {t:?} b {b:?}");
    }
    // The plain panel (no normal texture, glTF's default factors: metallic 1, roughness 1 unless given): its own.
    let panel = Objects::load(&[Object { file: panel_asset("panel.gltf"), ..Default::default() }]).unwrap();
    assert_eq!((panel.materials[0].metallic, panel.materials[0].roughness, panel.materials[0].normal_texture), (0.0, 1.0, None));
}

#[test]
fn an_alpha_mask_removes_the_surface_where_its_texture_is_transparent() {
    // scenes/objects/grate.gltf: a 4 × 4 checker in the texture's alpha, the top-left cell
    // (u, v < ¼: the asset's −x, +y corner) solid; rays through each cell's centre.
    let placed = Object { file: panel_asset("grate.gltf"), position_m: [2.0, -5.0, 1.0], rotation_deg: [10.0, 30.0, 0.0], scale: 2.0, ..Default::default() };
    let o = Objects::load(std::slice::from_ref(&placed)).unwrap();
    assert_eq!(o.materials[0].alpha_cutoff, Some(0.5));
    let front = object_rotation(placed.rotation_deg)[2];
    for row in 0..4 {
        for col in 0..4 {
            let p = place(&placed, [-0.375 + 0.25 * col as f64, 0.375 - 0.25 * row as f64, 0.0]);
            let hit = o.intersect(std::array::from_fn(|k| p[k] + 3.0 * front[k]), front.map(|v| -v), 1e3);
            assert_eq!(hit.is_some(), (row + col) % 2 == 0, "cell row {row} column {col}");
        }
    }
    // The same file with BLEND is drawn opaque: it keeps no alpha, and every cell is there.
    let text = std::fs::read_to_string(panel_asset("grate.gltf")).unwrap();
    assert!(text.contains(r#""alphaMode":"MASK""#));
    let text = text.replace(r#""alphaMode":"MASK""#, r#""alphaMode":"BLEND""#);
    let dir = std::env::temp_dir().join(format!("undersea-grate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(panel_asset("grate.png"), dir.join("grate.png")).unwrap();
    let file = write(&dir, "blend.gltf", &text);
    let blend = Objects::load(&[Object { file, ..placed.clone() }]).unwrap();
    assert!(blend.materials[0].alpha_cutoff.is_none() && blend.textures[0].levels[0].alpha.is_empty());
    let p = place(&placed, [-0.125, 0.375, 0.0]);
    assert!(blend.intersect(std::array::from_fn(|k| p[k] + 3.0 * front[k]), front.map(|v| -v), 1e3).is_some());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_materials_index_of_refraction_sets_its_fresnel_against_the_water() {
    // panel.gltf with KHR_materials_ior: 1.34 is read (a material of the water's own index
    // has no Fresnel reflection under water); 0 (the extension's "infinite") and 7 fall
    // back to glTF's 1.5; without the extension, 1.5.
    let dir = std::env::temp_dir().join(format!("undersea-ior-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(panel_asset("panel.png"), dir.join("panel.png")).unwrap();
    let text = std::fs::read_to_string(panel_asset("panel.gltf")).unwrap();
    assert!(text.contains(r#""roughnessFactor":1.0}"#) && text.starts_with(r#"{"asset""#));
    for (ior, want) in [(Some(1.34), 1.34), (Some(0.0), 1.5), (Some(7.0), 1.5), (None, 1.5)] {
        let t = match ior {
            Some(n) => text.replacen(r#"{"asset""#, r#"{"extensionsUsed":["KHR_materials_ior"],"asset""#, 1).replace(r#""roughnessFactor":1.0}"#, &format!(r#""roughnessFactor":1.0}},"extensions":{{"KHR_materials_ior":{{"ior":{n:?}}}}}"#)),
            None => text.clone(),
        };
        let file = write(&dir, "ior.gltf", &t);
        let o = Objects::load(&[Object { file, ..Default::default() }]).unwrap();
        assert!((o.materials[0].ior - want).abs() < 1e-6, "ior {ior:?}: {}", o.materials[0].ior);
    }
    assert_eq!(brdf::f0(1.34, 1.34), 0.0);
    std::fs::remove_dir_all(&dir).ok();
}
