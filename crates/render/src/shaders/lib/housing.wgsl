// Camera housings: the ray from the pinhole (in the housing's air) through a
// flat or dome port's glass into the outside medium, by Snell's law at each
// face. CPU mirror: undersea_render::housing (tested against each other and
// against the paraxial flat-port focal length, docs/robotics.md).

struct PortRay {
    // Where the ray leaves the glass, and its direction outside.
    origin: vec3<f32>,
    dir: vec3<f32>,
    // false where the ray is totally reflected inside the glass (no image).
    ok: bool,
}

// A plane-parallel port perpendicular to `axis` at `dist` from the pinhole `c`,
// glass `thick` of index n_glass, medium n_out outside.
fn flat_port(c: vec3<f32>, d: vec3<f32>, axis: vec3<f32>, dist: f32, thick: f32, n_glass: f32, n_out: f32) -> PortRay {
    let p1 = c + d * (dist / dot(d, axis));
    let d1 = refract(d, -axis, 1.0 / n_glass);
    let p2 = p1 + d1 * (thick / max(dot(d1, axis), 1e-6));
    let d2 = refract(d1, -axis, n_glass / n_out);
    let ok = dot(d2, d2) > 0.5;
    return PortRay(p2, select(d1, normalize(d2), ok), ok);
}

// Distance along unit d from a point inside a sphere (centre s, radius r) to its surface.
fn sphere_exit(p: vec3<f32>, d: vec3<f32>, s: vec3<f32>, r: f32) -> f32 {
    let w = p - s;
    let b = dot(d, w);
    let cc = dot(w, w) - r * r;
    return -b + sqrt(max(b * b - cc, 0.0));
}

// A spherical shell (inner radius r, centre s) around the pinhole c.
fn dome_port(c: vec3<f32>, d: vec3<f32>, s: vec3<f32>, r: f32, thick: f32, n_glass: f32, n_out: f32) -> PortRay {
    let p1 = c + d * sphere_exit(c, d, s, r);
    let d1 = refract(d, -normalize(p1 - s), 1.0 / n_glass);
    let p2 = p1 + d1 * sphere_exit(p1, d1, s, r + thick);
    let d2 = refract(d1, -normalize(p2 - s), n_glass / n_out);
    let ok = dot(d2, d2) > 0.5;
    return PortRay(p2, select(d1, normalize(d2), ok), ok);
}
