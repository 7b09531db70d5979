// Mesh objects: the world's BVH over every object's triangles in one storage
// buffer of vec4s (layout: crates/render/src/objects.rs), traversed per ray.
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
    let base = meshes.triangle_offset + 4u * i;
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
    let base = meshes.triangle_offset + 4u * h.tri;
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
    return bitcast<u32>(objects_data[meshes.triangle_offset + 4u * tri].w);
}

// Band b's albedo of material m (band_count bands per material).
fn object_albedo(m: u32, b: u32, band_count: u32) -> f32 {
    let i = m * band_count + b;
    return objects_data[meshes.albedo_offset + i / 4u][i % 4u];
}
