// The sea surface of the water pass: the FFT maps, heights, normals and the
// ray's intersection with the surface. Needs water/bindings.wgsl.

// ---- water surface ----------------------------------------------------------

fn ocean_texel(tex: texture_2d<f32>, xz: vec2<f32>) -> vec4<f32> {
    return ocean_bilinear(tex, xz, frame.surface.patch_m, i32(frame.surface.resolution));
}

fn fine_texel(tex: texture_2d<f32>, xz: vec2<f32>) -> vec4<f32> {
    return ocean_bilinear(tex, xz, frame.surface.fine_patch_m, i32(frame.surface.fine_resolution));
}

// Displacement (x, y, z) [m] of the sea (every cascade drawn) at the undisplaced (x, z).
fn sea_displacement(xz: vec2<f32>) -> vec3<f32> {
    var d = ocean_texel(ocean_disp, xz).xyz;
    if (frame.surface.fine_patch_m > 0.0) {
        d += fine_texel(fine_disp, xz).xyz;
    }
    return d;
}

// Surface height above world (x, z): one fixed-point step inverts the choppy displacement.
fn surface_height(xz: vec2<f32>) -> f32 {
    if (frame.surface.patch_m <= 0.0) {
        return 0.0;
    }
    let d0 = sea_displacement(xz);
    return sea_displacement(xz - d0.xz).y;
}

fn surface_normal(xz: vec2<f32>) -> vec3<f32> {
    if (frame.surface.patch_m <= 0.0) {
        return vec3<f32>(0.0, 1.0, 0.0);
    }
    let x0 = xz - sea_displacement(xz).xz;
    let n0 = normalize(ocean_texel(ocean_normal, x0).xyz);
    if (frame.surface.fine_patch_m <= 0.0) {
        return n0;
    }
    return compose_normals(n0, fine_texel(fine_normal, x0).xyz);
}

// Distance along the ray to the surface, or INF.
fn intersect_surface(o: vec3<f32>, d: vec3<f32>) -> f32 {
    if (frame.surface.patch_m <= 0.0) {
        if (abs(d.y) < 1e-6 || o.y * d.y >= 0.0) {
            return INF;
        }
        return -o.y / d.y;
    }
    let tmax = frame.view.max_ray_m;
    var t0 = 0.0;
    var f0 = o.y - surface_height(o.xz);
    var t = 0.0;
    for (var i = 0; i < 96; i += 1) {
        let step = clamp(abs(f0) / max(abs(d.y), 0.15) * 0.6, 0.05, 8.0);
        t = t0 + step;
        if (t > tmax) {
            return INF;
        }
        let p = o + d * t;
        let f = p.y - surface_height(p.xz);
        if (f * f0 <= 0.0) {
            var lo = t0;
            var hi = t;
            for (var k = 0; k < 10; k += 1) {
                let mid = 0.5 * (lo + hi);
                let pm = o + d * mid;
                let fm = pm.y - surface_height(pm.xz);
                if (fm * f0 <= 0.0) { hi = mid; } else { lo = mid; }
            }
            return 0.5 * (lo + hi);
        }
        t0 = t;
        f0 = f;
    }
    return INF;
}

