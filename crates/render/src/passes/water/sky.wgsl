// The sky's radiance (Preetham/Perez or uniform) per band. Needs water/bindings.wgsl.

// ---- sky -----------------------------------------------------------------

fn perez(c0: vec4<f32>, c1: vec4<f32>, theta: f32, gamma: f32) -> f32 {
    let cos_t = max(cos(theta), 1e-3);
    return (1.0 + c0.x * exp(c0.y / cos_t)) * (1.0 + c0.z * exp(c0.w * gamma) + c1.x * cos(gamma) * cos(gamma));
}

// Sky radiance of every band for a direction in air, without the sun's disk
// (its radiance is bands[b].sun_radiance over the share of a pixel's footprint
// that `sun_coverage` gives).
fn sky_spectrum(dir: vec3<f32>) -> array<f32, MAX_BANDS> {
    var l: array<f32, MAX_BANDS>;
    let nb = frame.image.band_count;
    if (frame.sky.uniform == 1u) {
        for (var b = 0u; b < nb; b += 1u) {
            l[b] = frame.sky.uniform_radiance * bands[b].basis0;
        }
    } else {
        let d = normalize(vec3<f32>(dir.x, max(dir.y, 1e-3), dir.z));
        let theta = acos(clamp(d.y, 0.0, 1.0));
        let gamma = acos(clamp(dot(d, frame.sun.dir), -1.0, 1.0));
        let lum = frame.sky.zenith.x * perez(frame.sky.perez_y[0], frame.sky.perez_y[1], theta, gamma) / frame.sky.f0_y;
        let x = frame.sky.zenith.y * perez(frame.sky.perez_x[0], frame.sky.perez_x[1], theta, gamma) / frame.sky.f0_x;
        let y = frame.sky.zenith.z * perez(frame.sky.perez_yc[0], frame.sky.perez_yc[1], theta, gamma) / frame.sky.f0_yc;
        let m = 0.0241 + 0.2562 * x - 0.7341 * y;
        let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / m;
        let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / m;
        var norm = 0.0;
        for (var b = 0u; b < nb; b += 1u) {
            l[b] = max(bands[b].basis0 + m1 * bands[b].basis1 + m2 * bands[b].basis2, 0.0);
            norm += l[b] * bands[b].cie_y;
        }
        let k = lum / max(683.0 * norm, 1e-20);
        for (var b = 0u; b < nb; b += 1u) {
            l[b] *= k;
        }
    }
    return l;
}

// ---- the sun disk over a pixel ------------------------------------------------
//
// A pixel sees the mean radiance over its footprint (the box filter of the
// reference's jittered samples), so the sun disk contributes its radiance times
// the share of the footprint it covers. The disk (0.53°) is smaller than a pixel
// at low resolutions (a point test at the pixel's centre then gives all or
// nothing: the sun's light lost or multiplied) and spans many pixels at high
// ones (the share antialiases its edge). The footprint is the quadrilateral of
// the pixel corners' directions in air; projected gnomonically onto the plane
// about the sun's direction the disk is a circle of radius tan r and the share
// is the exact area of the circle within the quadrilateral over its area.

fn cross2(u: vec2<f32>, v: vec2<f32>) -> f32 {
    return u.x * v.y - u.y * v.x;
}

// Signed area of the circle sector between the rays to u and v (radius r).
fn sector_area(u: vec2<f32>, v: vec2<f32>, r: f32) -> f32 {
    return 0.5 * r * r * atan2(cross2(u, v), dot(u, v));
}

// Signed area of the circle of radius r about the origin within the triangle (0, a, b).
fn circle_triangle_area(a: vec2<f32>, b: vec2<f32>, r: f32) -> f32 {
    let e = b - a;
    let qa = dot(e, e);
    let qb = dot(a, e);
    let qc = dot(a, a) - r * r;
    let disc = qb * qb - qa * qc;
    if (qa <= 0.0 || disc <= 0.0) {
        return sector_area(a, b, r);
    }
    let s = sqrt(disc);
    let t0 = clamp((-qb - s) / qa, 0.0, 1.0);
    let t1 = clamp((-qb + s) / qa, 0.0, 1.0);
    let p = a + t0 * e;
    let q = a + t1 * e;
    return sector_area(a, p, r) + 0.5 * cross2(p, q) + sector_area(q, b, r);
}

// The share of a pixel's footprint (its centre's and its corners' directions in
// air, the corners in order around the pixel) that the sun disk covers.
fn sun_coverage(centre: vec3<f32>, corners: array<vec3<f32>, 4>) -> f32 {
    let s = frame.sun.dir;
    let cos_r = frame.sun.cos_radius;
    // Reject unless the disk can reach the footprint (angles with a margin for acos near 1).
    var cos_fp = 1.0;
    for (var i = 0u; i < 4u; i += 1u) {
        cos_fp = min(cos_fp, dot(centre, corners[i]));
    }
    let reach = acos(clamp(cos_fp, -1.0, 1.0)) + acos(clamp(cos_r, -1.0, 1.0)) + 2e-3;
    if (acos(clamp(dot(centre, s), -1.0, 1.0)) > reach) {
        return 0.0;
    }
    let t1 = normalize(select(vec3<f32>(s.z, 0.0, -s.x), vec3<f32>(0.0, -s.z, s.y), abs(s.x) < 0.7));
    let t2 = cross(s, t1);
    var v: array<vec2<f32>, 4>;
    for (var i = 0u; i < 4u; i += 1u) {
        let k = dot(corners[i], s);
        if (k <= 1e-3) {
            // A footprint reaching 90° from the sun: the centre's point test.
            return select(0.0, 1.0, dot(centre, s) > cos_r);
        }
        v[i] = vec2<f32>(dot(corners[i], t1), dot(corners[i], t2)) / k;
    }
    let r = sqrt(max(1.0 - cos_r * cos_r, 0.0)) / cos_r;
    var area = 0.0;
    var inside = 0.0;
    for (var i = 0u; i < 4u; i += 1u) {
        let a = v[i];
        let b = v[(i + 1u) % 4u];
        area += 0.5 * cross2(a, b);
        inside += circle_triangle_area(a, b, r);
    }
    if (abs(area) < 1e-24) {
        return select(0.0, 1.0, dot(centre, s) > cos_r);
    }
    return clamp(inside / area, 0.0, 1.0);
}

