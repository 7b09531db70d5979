// Mesh objects: the world's BVH over every object's triangles in one storage
// buffer of vec4s (layout: crates/render/src/objects.rs), traversed per ray;
// their materials, base-colour textures and the texels' spectral uplift.
// The including shader binds `objects_bits: array<vec4<u32>>` and sets
// `meshes` (FrameParams.meshes) before the first call. CPU twin:
// undersea_world::Objects::intersect (the same nodes, in f64).

#include "lib/colour.wgsl"

var<private> meshes: Meshes;

// Vec4 i of the objects buffer as floats. The buffer is bound as u32s: its
// integers (indices, counts, packed normals and texels, some of whose bit
// patterns are NaNs or denormals as floats) are read as they are, and only the
// float parts pass through a bitcast, which keeps every bit.
fn obj(i: u32) -> vec4<f32> {
    return bitcast<vec4<f32>>(objects_bits[i]);
}

const NO_TRIANGLE: u32 = 0xffffffffu;

struct ObjectHit {
    t: f32,
    // The triangle (NO_TRIANGLE: none) and the barycentrics of its corners 1 and 2.
    tri: u32,
    u: f32,
    v: f32,
}

fn no_object_hit() -> ObjectHit {
    return ObjectHit(INF, NO_TRIANGLE, 0.0, 0.0);
}

// Entry distance of o + t d (inv = 1/d) into a box, INF when it misses it before t_best.
fn box_entry(o: vec3<f32>, inv: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>, t_best: f32) -> f32 {
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    let near = min(a, b);
    let far = max(a, b);
    let t0 = max(max(near.x, near.y), max(near.z, 0.0));
    let t1 = min(min(far.x, far.y), min(far.z, t_best));
    return select(INF, t0, t0 <= t1);
}

// Möller & Trumbore (1997): (t, u, v) of the hit with triangle i, t = INF for none.
fn hit_triangle(i: u32, o: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * i;
    let p0 = obj(base).xyz;
    let e1 = obj(base + 1u).xyz - p0;
    let e2 = obj(base + 2u).xyz - p0;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if (abs(det) < 1e-20) {
        return vec3<f32>(INF, 0.0, 0.0);
    }
    let inv = 1.0 / det;
    let s = o - p0;
    let u = dot(s, p) * inv;
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    let t = dot(e2, q) * inv;
    if (u < 0.0 || u > 1.0 || v < 0.0 || u + v > 1.0 || t <= 0.0) {
        return vec3<f32>(INF, 0.0, 0.0);
    }
    return vec3<f32>(t, u, v);
}

// The nearest object hit of o + t d with 0 < t < tmax.
fn intersect_objects(o: vec3<f32>, d: vec3<f32>, tmax: f32) -> ObjectHit {
    var hit = no_object_hit();
    if (meshes.node_count == 0u) {
        return hit;
    }
    let inv = 1.0 / select(d, vec3<f32>(1e-20), abs(d) < vec3<f32>(1e-20));
    var t_best = tmax;
    var stack: array<u32, BVH_STACK_DEPTH>;
    stack[0] = 0u;
    var sp = 1u;
    while (sp > 0u) {
        sp -= 1u;
        let k = stack[sp];
        let a = obj(2u * k);
        let b = obj(2u * k + 1u);
        if (box_entry(o, inv, a.xyz, b.xyz, t_best) >= t_best) {
            continue;
        }
        let first = objects_bits[2u * k].w;
        let count = objects_bits[2u * k + 1u].w;
        if (count > 0u) {
            for (var i = first; i < first + count; i += 1u) {
                let h = hit_triangle(i, o, d);
                if (h.x < t_best && object_present(i, h.y, h.z)) {
                    t_best = h.x;
                    hit = ObjectHit(h.x, i, h.y, h.z);
                }
            }
        } else if (sp + 2u <= BVH_STACK_DEPTH) {
            // The right child waits; the left (next in the array) goes first.
            stack[sp] = first;
            stack[sp + 1u] = k + 1u;
            sp += 2u;
        }
    }
    return hit;
}

// Whether the surface is there at barycentrics (u, v) of triangle i: not
// where a masked material's alpha (factor x its base-colour texture's level
// 0, bilinear) is below its cutoff (CPU twin: Objects::present).
fn object_present(i: u32, u: f32, v: f32) -> bool {
    let word = objects_bits[meshes.triangle_offset + TRIANGLE_VEC4S * i].w;
    if ((word & MASKED_BIT) == 0u) {
        return true;
    }
    let m = meshes.material_offset + MATERIAL_VEC4S * (word & ~MASKED_BIT);
    let rec = obj(m + 2u);
    let tex_plus_one = objects_bits[m].x;
    var alpha = rec.x;
    if (tex_plus_one != 0u) {
        alpha *= texture_alpha(tex_plus_one - 1u, object_uv(ObjectHit(0.0, i, u, v)));
    }
    return alpha >= rec.y;
}

// Level 0's alpha of texture `tex` at uv, bilinear (CPU twin: Texture::alpha).
fn texture_alpha(tex: u32, uv: vec2<f32>) -> f32 {
    let q = bilinear_taps(tex, 0u, uv);
    let top = mix(texel_alpha(q.first, q.w, q.x.x, q.y.x), texel_alpha(q.first, q.w, q.x.y, q.y.x), q.f.x);
    let bottom = mix(texel_alpha(q.first, q.w, q.x.x, q.y.y), texel_alpha(q.first, q.w, q.x.y, q.y.y), q.f.x);
    return mix(top, bottom, q.f.y);
}

fn texel_alpha(first: u32, w: u32, x: i32, y: i32) -> f32 {
    let i = first + u32(y) * w + u32(x);
    return f32(objects_bits[meshes.texel_offset + i / 4u][i % 4u] >> 24u) / 255.0;
}

// Octahedral decoding (crate::objects::oct_encode).
fn oct_decode(w: u32) -> vec3<f32> {
    let e = unpack2x16snorm(w);
    var n = vec3<f32>(e.x, e.y, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-n.z, 0.0);
    n.x += select(t, -t, n.x >= 0.0);
    n.y += select(t, -t, n.y >= 0.0);
    return normalize(n);
}

// The shading normal at a hit (vertex normals interpolated), on the side facing −d.
fn object_normal(h: ObjectHit, d: vec3<f32>) -> vec3<f32> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let p0 = obj(base).xyz;
    var g = normalize(cross(obj(base + 1u).xyz - p0, obj(base + 2u).xyz - p0));
    if (dot(g, d) > 0.0) {
        g = -g;
    }
    let nn = objects_bits[base + 3u];
    var n = normalize((1.0 - h.u - h.v) * oct_decode(nn.x) + h.u * oct_decode(nn.y) + h.v * oct_decode(nn.z));
    if (dot(n, g) < 0.0) {
        n = -n;
    }
    return n;
}

fn object_material(tri: u32) -> u32 {
    return objects_bits[meshes.triangle_offset + TRIANGLE_VEC4S * tri].w & ~MASKED_BIT;
}

// Band b's albedo of material m (band_count bands per material).
fn object_albedo(m: u32, b: u32, band_count: u32) -> f32 {
    let i = m * band_count + b;
    return obj(meshes.albedo_offset + i / 4u)[i % 4u];
}

// The texture coordinates at a hit (the corners' interpolated).
fn object_uv(h: ObjectHit) -> vec2<f32> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let q = obj(base + 4u);
    let uv2 = vec2<f32>(obj(base + 2u).w, obj(base + 3u).w);
    return (1.0 - h.u - h.v) * q.xy + h.u * q.zw + h.v * uv2;
}

// Texel index i of a row of n under a glTF wrap mode (0 repeat, 1 clamp to edge,
// 2 mirrored repeat; undersea_world::objects::texture::Wrap::index).
fn wrap_texel(i: i32, n: i32, mode: u32) -> i32 {
    if (mode == 1u) {
        return clamp(i, 0, n - 1);
    }
    if (mode == 2u) {
        let m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return select(m, 2 * n - 1 - m, m >= n);
    }
    return ((i % n) + n) % n;
}


// The linear colour (sRGB-decoded; a data texture's values as they are) of
// texel (x, y) of the level that starts at texel `first` and is w wide.
fn texel_linear(first: u32, w: u32, x: i32, y: i32, data: bool) -> vec3<f32> {
    let i = first + u32(y) * w + u32(x);
    let p = objects_bits[meshes.texel_offset + i / 4u][i % 4u];
    let c = vec3<f32>(f32(p & 0xffu), f32((p >> 8u) & 0xffu), f32((p >> 16u) & 0xffu)) / 255.0;
    return select(srgb_decode3(c), c, data);
}

// The 2 x 2 texels about uv of texture `tex`'s mip level `level` (texel
// centres at (i + 1/2) / size, wrapped by its sampler): the level's first
// texel and width, the columns and rows, the weights; and whether it is data.
struct BilinearTaps {
    first: u32,
    w: u32,
    x: vec2<i32>,
    y: vec2<i32>,
    f: vec2<f32>,
    data: bool,
}

fn bilinear_taps(tex: u32, level: u32, uv: vec2<f32>) -> BilinearTaps {
    let head = objects_bits[meshes.texture_offset + 2u * tex];
    let wrap = head.w;
    var first = objects_bits[meshes.texture_offset + 2u * tex + 1u].x;
    var w = head.x;
    var h = head.y;
    for (var k = 0u; k < level; k += 1u) {
        first += w * h;
        w = max(1u, w / 2u);
        h = max(1u, h / 2u);
    }
    let x = uv.x * f32(w) - 0.5;
    let y = uv.y * f32(h) - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    let xs = vec2<i32>(wrap_texel(i32(x0), i32(w), wrap & 3u), wrap_texel(i32(x0) + 1, i32(w), wrap & 3u));
    let ys = vec2<i32>(wrap_texel(i32(y0), i32(h), (wrap >> 2u) & 3u), wrap_texel(i32(y0) + 1, i32(h), (wrap >> 2u) & 3u));
    return BilinearTaps(first, w, xs, ys, vec2<f32>(x - x0, y - y0), (wrap & 16u) != 0u);
}

// Bilinear linear colour of texture `tex`'s mip level `level` at uv (CPU twin: Texture::bilinear).
fn texture_bilinear(tex: u32, level: u32, uv: vec2<f32>) -> vec3<f32> {
    let q = bilinear_taps(tex, level, uv);
    let top = mix(texel_linear(q.first, q.w, q.x.x, q.y.x, q.data), texel_linear(q.first, q.w, q.x.y, q.y.x, q.data), q.f.x);
    let bottom = mix(texel_linear(q.first, q.w, q.x.x, q.y.y, q.data), texel_linear(q.first, q.w, q.x.y, q.y.y, q.data), q.f.x);
    return mix(top, bottom, q.f.y);
}

// Texture `tex` at a hit, trilinear between the mip levels whose texel
// matches a footprint of `footprint_m` [m] on the triangle.
fn texture_at(h: ObjectHit, tex: u32, footprint_m: f32) -> vec3<f32> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let p0 = obj(base).xyz;
    let q = obj(base + 4u);
    let e1 = q.zw - q.xy;
    let e2 = vec2<f32>(obj(base + 2u).w, obj(base + 3u).w) - q.xy;
    let area_m = length(cross(obj(base + 1u).xyz - p0, obj(base + 2u).xyz - p0));
    let area_uv = abs(e1.x * e2.y - e1.y * e2.x);
    let head = objects_bits[meshes.texture_offset + 2u * tex];
    let levels = head.z;
    // Level-0 texels per metre on this triangle, and the level whose texel is the footprint.
    let texels_per_m = sqrt(area_uv * f32(head.x) * f32(head.y) / max(area_m, 1e-12));
    let lod = clamp(log2(max(footprint_m * texels_per_m, 1e-6)), 0.0, f32(levels - 1u));
    let l0 = u32(floor(lod));
    let l1 = min(l0 + 1u, levels - 1u);
    let uv = object_uv(h);
    return mix(texture_bilinear(tex, l0, uv), texture_bilinear(tex, l1, uv), lod - f32(l0));
}

// The linear sRGB base colour at a hit: the material's factor times its
// texture (texture_at); x = -1 for a material without a texture.
fn object_base_colour(h: ObjectHit, footprint_m: f32) -> vec3<f32> {
    let m = meshes.material_offset + MATERIAL_VEC4S * object_material(h.tri);
    let rec = obj(m);
    let tex_plus_one = objects_bits[m].x;
    if (tex_plus_one == 0u) {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    return rec.yzw * texture_at(h, tex_plus_one - 1u, footprint_m);
}

// An object's surface at a hit (CPU twin: Objects::surface).
struct ObjectSurface {
    // The shading normal (the normal texture's where there is one), facing the viewer.
    n: vec3<f32>,
    // The face's own normal, facing the viewer: light from below its plane is blocked by the surface itself.
    g: vec3<f32>,
    metallic: f32,
    roughness: f32,
    // The dielectric's Fresnel reflectance at normal incidence against the water (its material's).
    f0: f32,
}

// The tangent frame of triangle `tri` about the shading normal n: (tangent
// along increasing u, bitangent toward decreasing v); CPU twin: Objects::tangents.
fn object_tangents(tri: u32, n: vec3<f32>) -> array<vec3<f32>, 2> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * tri;
    let p0 = obj(base).xyz;
    let e1 = obj(base + 1u).xyz - p0;
    let e2 = obj(base + 2u).xyz - p0;
    let q = obj(base + 4u);
    let d1 = q.zw - q.xy;
    let d2 = vec2<f32>(obj(base + 2u).w, obj(base + 3u).w) - q.xy;
    let det = d1.x * d2.y - d2.x * d1.y;
    let a = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.x) < 0.7);
    let t_fallback = normalize(cross(a, n));
    if (abs(det) < 1e-20) {
        return array<vec3<f32>, 2>(t_fallback, cross(n, t_fallback));
    }
    let dpdu = (d2.y * e1 - d1.y * e2) / det;
    let dpdv = (d1.x * e2 - d2.x * e1) / det;
    let tu = dpdu - n * dot(n, dpdu);
    let len = length(tu);
    if (!(len > 0.0)) {
        return array<vec3<f32>, 2>(t_fallback, cross(n, t_fallback));
    }
    let t = tu / len;
    let b = cross(n, t);
    return array<vec3<f32>, 2>(t, select(b, -b, dot(b, dpdv) > 0.0));
}

// The surface at a hit seen along d whose interpolated normal is n: metallic
// and roughness (factors times the texture's blue and green) and the normal
// texture's normal, trilinear by the footprint as the base colour.
fn object_surface(h: ObjectHit, d: vec3<f32>, n: vec3<f32>, footprint_m: f32) -> ObjectSurface {
    let rec = obj(meshes.material_offset + MATERIAL_VEC4S * object_material(h.tri) + 1u);
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let p0 = obj(base).xyz;
    var g = normalize(cross(obj(base + 1u).xyz - p0, obj(base + 2u).xyz - p0));
    // Seen from behind its winding, the normal texture's x and y turn over with n (glTF's double-sided rule; Objects::surface).
    let back = dot(g, d) > 0.0;
    if (back) {
        g = -g;
    }
    var s = ObjectSurface(n, g, rec.x, rec.y, obj(meshes.material_offset + MATERIAL_VEC4S * object_material(h.tri) + 2u).z);
    let textures = objects_bits[meshes.material_offset + MATERIAL_VEC4S * object_material(h.tri) + 1u].z;
    let mr = textures & 0xffffu;
    if (mr != 0u) {
        let c = texture_at(h, mr - 1u, footprint_m);
        s.metallic *= c.z;
        s.roughness *= c.y;
    }
    let nt = textures >> 16u;
    if (nt != 0u) {
        let c = texture_at(h, nt - 1u, footprint_m);
        let tb = object_tangents(h.tri, n);
        let sc = select(rec.w, -rec.w, back);
        let p = normalize(tb[0] * ((2.0 * c.x - 1.0) * sc) + tb[1] * ((2.0 * c.y - 1.0) * sc) + n * (2.0 * c.z - 1.0));
        if (all(p == p) && dot(p, d) < 0.0) {
            s.n = p;
        }
    }
    return s;
}

// What the BRDF of a pair of directions needs besides the band's base colour
// (undersea_world::objects::brdf::Brdf::eval): D V, the Schlick weight
// (1 - v.h)^5 and the dielectric's F0; lit = false where either direction is below the surface.
struct BrdfTerms {
    dv: f32,
    schlick: f32,
    f0: f32,
    lit: bool,
}

fn brdf_terms(surf: ObjectSurface, v: vec3<f32>, l: vec3<f32>) -> BrdfTerms {
    let n = surf.n;
    let roughness = surf.roughness;
    let nl = dot(n, l);
    // (A view just beyond the shading normal's horizon, near a silhouette, as grazing: Brdf::eval.)
    let nv = max(dot(n, v), 1e-4);
    if (nl <= 0.0 || dot(surf.g, l) <= 0.0) {
        return BrdfTerms(0.0, 0.0, surf.f0, false);
    }
    let r = clamp(roughness, MIN_ROUGHNESS, 1.0);
    let a2 = r * r * r * r;
    let h = normalize(v + l);
    let nh = dot(n, h);
    let x = nh * nh * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * x * x);
    let vis = 0.5 / (nl * sqrt(nv * nv * (1.0 - a2) + a2) + nv * sqrt(nl * nl * (1.0 - a2) + a2));
    let s = pow(max(1.0 - abs(dot(v, h)), 0.0), 5.0);
    return BrdfTerms(d * vis, s, surf.f0, true);
}

// f(v, l) [1/sr] of a band whose base colour is rho.
fn brdf_eval(t: BrdfTerms, rho: f32, metallic: f32) -> f32 {
    if (!t.lit) {
        return 0.0;
    }
    let f0 = t.f0;
    let fd = f0 + (1.0 - f0) * t.schlick;
    let fm = rho + (1.0 - rho) * t.schlick;
    return (1.0 - metallic) * ((1.0 - fd) * rho / PI + fd * t.dv) + metallic * fm * t.dv;
}

// Directions at which the specular lobe's light is looked up (fixed points,
// so that a still image is smooth): the lobe's GGX half vectors at
// stratified u1 and golden-angle azimuths.
const LOBE_SAMPLES: u32 = 16u;

// Sample k of LOBE_SAMPLES: the direction l (xyz) drawn by the GGX half-vector
// density and its weight V (n.l) 4 (v.h) / (n.h) (w; 0 below the shading normal's plane),
// the BRDF's D V n.l over that density without Fresnel: the average over the
// samples, weighted, is the lobe-weighted mean of the light arriving.
fn lobe_sample(n: vec3<f32>, v: vec3<f32>, roughness: f32, k: u32) -> vec4<f32> {
    let r = clamp(roughness, MIN_ROUGHNESS, 1.0);
    let a2 = r * r * r * r;
    let t1 = normalize(select(vec3<f32>(n.z, 0.0, -n.x), vec3<f32>(0.0, -n.z, n.y), abs(n.x) < 0.7));
    let t2 = cross(n, t1);
    let u1 = (f32(k) + 0.5) / f32(LOBE_SAMPLES);
    let phi = 2.0 * PI * fract(f32(k) * 0.618034);
    let cos_h = sqrt((1.0 - u1) / (1.0 + u1 * (a2 - 1.0)));
    let sin_h = sqrt(max(0.0, 1.0 - cos_h * cos_h));
    let h = t1 * (sin_h * cos(phi)) + t2 * (sin_h * sin(phi)) + n * cos_h;
    let vh = dot(v, h);
    let l = normalize(2.0 * vh * h - v);
    let nl = dot(n, l);
    let nv = max(dot(n, v), 1e-4);
    if (vh <= 0.0 || nl <= 0.0) {
        return vec4<f32>(l, 0.0);
    }
    let vis = 0.5 / (nl * sqrt(nv * nv * (1.0 - a2) + a2) + nv * sqrt(nl * nl * (1.0 - a2) + a2));
    return vec4<f32>(l, vis * nl * 4.0 * vh / cos_h);
}

// The specular lobe's directional albedo split (A, B) at view cosine mu
// (bilinear in the table of brdf::albedo_table: cosines at cell centres,
// roughness 0 ... 1 at the nodes).
fn brdf_albedo(mu: f32, roughness: f32) -> vec2<f32> {
    let n = BRDF_TABLE_SIZE;
    let x = clamp(mu * f32(n) - 0.5, 0.0, f32(n - 1u));
    let y = clamp(roughness, 0.0, 1.0) * f32(n - 1u);
    let i0 = min(u32(floor(x)), n - 2u);
    let j0 = min(u32(floor(y)), n - 2u);
    let fx = x - f32(i0);
    let fy = y - f32(j0);
    var ab = vec2<f32>(0.0);
    for (var c = 0u; c < 4u; c += 1u) {
        let i = i0 + (c >> 1u);
        let j = j0 + (c & 1u);
        let w = select(1.0 - fx, fx, (c >> 1u) == 1u) * select(1.0 - fy, fy, (c & 1u) == 1u);
        let k = i * n + j;
        let v = obj(meshes.brdf_offset + k / 2u);
        ab += w * select(v.xy, v.zw, (k & 1u) == 1u);
    }
    return ab;
}

// Band b's albedo at a hit on material m whose base colour is `rgb`
// (object_base_colour): the material's own for an untextured one (rgb.x < 0),
// else the uplift cube's, trilinear in sRGB-encoded colour (CPU twin:
// undersea_world::objects::uplift::BandCube::at).
fn object_band_albedo(m: u32, rgb: vec3<f32>, b: u32, band_count: u32) -> f32 {
    if (rgb.x < 0.0) {
        return object_albedo(m, b, band_count);
    }
    let res = meshes.cube_res;
    let e = srgb_encode3(clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0))) * f32(res - 1u);
    let i0 = min(vec3<u32>(floor(e)), vec3<u32>(res - 2u));
    let f = e - vec3<f32>(i0);
    var sum = 0.0;
    for (var corner = 0u; corner < 8u; corner += 1u) {
        let o = vec3<u32>((corner >> 2u) & 1u, (corner >> 1u) & 1u, corner & 1u);
        let w3 = select(1.0 - f, f, o == vec3<u32>(1u));
        let node = ((i0.x + o.x) * res + i0.y + o.y) * res + i0.z + o.z;
        let i = node * band_count + b;
        sum += w3.x * w3.y * w3.z * obj(meshes.cube_offset + i / 4u)[i % 4u];
    }
    return sum;
}

// The bounding sphere (centre [m], radius [m]) of the object triangle `tri` belongs to.
fn object_sphere(tri: u32) -> vec4<f32> {
    let o = objects_bits[meshes.triangle_offset + TRIANGLE_VEC4S * tri + 1u].w;
    return obj(meshes.object_offset + o);
}

// The particle phase function's share beyond the forward cut within angle
// `alpha` (crate::objects::forward_lobe, linear between its angles).
fn forward_lobe(alpha: f32) -> f32 {
    let n = meshes.lobe_count;
    let x = sqrt(clamp(alpha / (0.5 * PI), 0.0, 1.0)) * f32(n - 1u);
    let i0 = min(u32(floor(x)), n - 2u);
    let a = obj(meshes.lobe_offset + i0 / 4u)[i0 % 4u];
    let b = obj(meshes.lobe_offset + (i0 + 1u) / 4u)[(i0 + 1u) % 4u];
    return mix(a, b, x - f32(i0));
}

// The water's (molecular) scattering share within angle alpha of the forward
// direction, for its phase function 1 + 0.835 cos^2 (Morel 1974).
fn water_lobe(cos_alpha: f32) -> f32 {
    return ((1.0 - cos_alpha) + 0.835 * (1.0 - cos_alpha * cos_alpha * cos_alpha) / 3.0) / (2.0 + 2.0 * 0.835 / 3.0);
}

// Quadrature points of hidden_lobe_lengths.
const HIDDEN_LOBE_POINTS: u32 = 12u;

// The lengths [m] over which the water in front of an object hides light
// from the view ray o + t d that ends on it at t_hit: (K_p, K_w) =
// int_0^t_hit (P_p(a(s)) - F, P_w(a(s))) ds over the points s before the hit,
// a(s) the widest cone about d from there that lies within the object's
// bounding sphere (its angular radius less the angle between d and its
// centre: the whole cone for a point on the line through the centre, none at
// the silhouette; docs/rendering.md, "The water in front of an object").
// Midpoints in u with s = t_hit u^2.
fn hidden_lobe_lengths(sphere: vec4<f32>, p_hit: vec3<f32>, d: vec3<f32>, t_hit: f32) -> vec2<f32> {
    var k = vec2<f32>(0.0);
    for (var i = 0u; i < HIDDEN_LOBE_POINTS; i += 1u) {
        let u = (f32(i) + 0.5) / f32(HIDDEN_LOBE_POINTS);
        let s = t_hit * u * u;
        let ds = 2.0 * t_hit * u / f32(HIDDEN_LOBE_POINTS);
        let w = sphere.xyz - (p_hit - d * s);
        let dist = length(w);
        let radius = asin(min(sphere.w / max(dist, 1e-6), 1.0));
        let off = acos(clamp(dot(w, d) / max(dist, 1e-6), -1.0, 1.0));
        let a = max(radius - off, 0.0);
        k += ds * vec2<f32>(forward_lobe(a), water_lobe(cos(a)));
    }
    return k;
}
