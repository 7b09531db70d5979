// Mesh objects: the world's BVH over every object's triangles in one storage
// buffer of vec4s (layout: crates/render/src/objects.rs), traversed per ray;
// their materials, base-colour textures and the texels' spectral uplift.
// The including shader binds `objects_data: array<vec4<f32>>` and sets
// `meshes` (FrameParams.meshes) before the first call. CPU twin:
// undersea_world::Objects::intersect (the same nodes, in f64).

var<private> meshes: Meshes;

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
    let p0 = objects_data[base].xyz;
    let e1 = objects_data[base + 1u].xyz - p0;
    let e2 = objects_data[base + 2u].xyz - p0;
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
        let a = objects_data[2u * k];
        let b = objects_data[2u * k + 1u];
        if (box_entry(o, inv, a.xyz, b.xyz, t_best) >= t_best) {
            continue;
        }
        let first = bitcast<u32>(a.w);
        let count = bitcast<u32>(b.w);
        if (count > 0u) {
            for (var i = first; i < first + count; i += 1u) {
                let h = hit_triangle(i, o, d);
                if (h.x < t_best) {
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
    let p0 = objects_data[base].xyz;
    var g = normalize(cross(objects_data[base + 1u].xyz - p0, objects_data[base + 2u].xyz - p0));
    if (dot(g, d) > 0.0) {
        g = -g;
    }
    let nn = objects_data[base + 3u];
    var n = normalize((1.0 - h.u - h.v) * oct_decode(bitcast<u32>(nn.x)) + h.u * oct_decode(bitcast<u32>(nn.y)) + h.v * oct_decode(bitcast<u32>(nn.z)));
    if (dot(n, g) < 0.0) {
        n = -n;
    }
    return n;
}

fn object_material(tri: u32) -> u32 {
    return bitcast<u32>(objects_data[meshes.triangle_offset + TRIANGLE_VEC4S * tri].w);
}

// Band b's albedo of material m (band_count bands per material).
fn object_albedo(m: u32, b: u32, band_count: u32) -> f32 {
    let i = m * band_count + b;
    return objects_data[meshes.albedo_offset + i / 4u][i % 4u];
}

// The texture coordinates at a hit (the corners' interpolated).
fn object_uv(h: ObjectHit) -> vec2<f32> {
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let q = objects_data[base + 4u];
    let uv2 = vec2<f32>(objects_data[base + 2u].w, objects_data[base + 3u].w);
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

// The sRGB transfer function and its inverse (IEC 61966-2-1), per channel.
fn srgb_decode3(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

fn srgb_encode3(c: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
}

// The linear colour of texel (x, y) of the level that starts at texel `first` and is w wide.
fn texel_linear(first: u32, w: u32, x: i32, y: i32) -> vec3<f32> {
    let i = first + u32(y) * w + u32(x);
    let p = bitcast<u32>(objects_data[meshes.texel_offset + i / 4u][i % 4u]);
    return srgb_decode3(vec3<f32>(f32(p & 0xffu), f32((p >> 8u) & 0xffu), f32((p >> 16u) & 0xffu)) / 255.0);
}

// Bilinear linear colour of texture `tex`'s mip level `level` at uv (texel
// centres at (i + 1/2) / size; CPU twin: Texture::bilinear).
fn texture_bilinear(tex: u32, level: u32, uv: vec2<f32>) -> vec3<f32> {
    let head = objects_data[meshes.texture_offset + 2u * tex];
    let wrap = bitcast<u32>(head.w);
    var first = bitcast<u32>(objects_data[meshes.texture_offset + 2u * tex + 1u].x);
    var w = bitcast<u32>(head.x);
    var h = bitcast<u32>(head.y);
    for (var k = 0u; k < level; k += 1u) {
        first += w * h;
        w = max(1u, w / 2u);
        h = max(1u, h / 2u);
    }
    let x = uv.x * f32(w) - 0.5;
    let y = uv.y * f32(h) - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    let f = vec2<f32>(x - x0, y - y0);
    let xa = wrap_texel(i32(x0), i32(w), wrap & 3u);
    let xb = wrap_texel(i32(x0) + 1, i32(w), wrap & 3u);
    let ya = wrap_texel(i32(y0), i32(h), wrap >> 2u);
    let yb = wrap_texel(i32(y0) + 1, i32(h), wrap >> 2u);
    let top = mix(texel_linear(first, w, xa, ya), texel_linear(first, w, xb, ya), f.x);
    let bottom = mix(texel_linear(first, w, xa, yb), texel_linear(first, w, xb, yb), f.x);
    return mix(top, bottom, f.y);
}

// The linear sRGB base colour at a hit: the material's factor times its
// texture, trilinear between the mip levels that a footprint of `footprint_m`
// [m] spans; x = -1 for a material without a texture.
fn object_base_colour(h: ObjectHit, footprint_m: f32) -> vec3<f32> {
    let rec = objects_data[meshes.material_offset + object_material(h.tri)];
    let tex_plus_one = bitcast<u32>(rec.x);
    if (tex_plus_one == 0u) {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let tex = tex_plus_one - 1u;
    let base = meshes.triangle_offset + TRIANGLE_VEC4S * h.tri;
    let p0 = objects_data[base].xyz;
    let q = objects_data[base + 4u];
    let e1 = q.zw - q.xy;
    let e2 = vec2<f32>(objects_data[base + 2u].w, objects_data[base + 3u].w) - q.xy;
    let area_m = length(cross(objects_data[base + 1u].xyz - p0, objects_data[base + 2u].xyz - p0));
    let area_uv = abs(e1.x * e2.y - e1.y * e2.x);
    let head = objects_data[meshes.texture_offset + 2u * tex];
    let levels = bitcast<u32>(head.z);
    // Level-0 texels per metre on this triangle, and the level whose texel is the footprint.
    let texels_per_m = sqrt(area_uv * f32(bitcast<u32>(head.x)) * f32(bitcast<u32>(head.y)) / max(area_m, 1e-12));
    let lod = clamp(log2(max(footprint_m * texels_per_m, 1e-6)), 0.0, f32(levels - 1u));
    let l0 = u32(floor(lod));
    let l1 = min(l0 + 1u, levels - 1u);
    let uv = object_uv(h);
    return rec.yzw * mix(texture_bilinear(tex, l0, uv), texture_bilinear(tex, l1, uv), lod - f32(l0));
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
        sum += w3.x * w3.y * w3.z * objects_data[meshes.cube_offset + i / 4u][i % 4u];
    }
    return sum;
}

// The bounding sphere (centre [m], radius [m]) of the object triangle `tri` belongs to.
fn object_sphere(tri: u32) -> vec4<f32> {
    let o = bitcast<u32>(objects_data[meshes.triangle_offset + TRIANGLE_VEC4S * tri + 1u].w);
    return objects_data[meshes.object_offset + o];
}

// The particle phase function's share beyond the forward cut within angle
// `alpha` (crate::objects::forward_lobe, linear between its angles).
fn forward_lobe(alpha: f32) -> f32 {
    let n = meshes.lobe_count;
    let x = sqrt(clamp(alpha / (0.5 * PI), 0.0, 1.0)) * f32(n - 1u);
    let i0 = min(u32(floor(x)), n - 2u);
    let a = objects_data[meshes.lobe_offset + i0 / 4u][i0 % 4u];
    let b = objects_data[meshes.lobe_offset + (i0 + 1u) / 4u][(i0 + 1u) % 4u];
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
