// Geometry of artificial lights seen along a ray: the spot's profile, the part
// of a ray inside its cone, and the equiangular parametrisation that
// integrates the 1/r² of a point light exactly (Kulla & Fajardo 2012).
// CPU mirror: undersea_render::lights_cpu (tested against each other).

// Relative intensity at cos θ from the axis: 1 inside the inner cone, 0
// outside the outer, smoothstep in cos θ between (undersea_optics::lights::spot_profile).
fn spot_profile(cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    if (cos_inner <= cos_outer) {
        return select(0.0, 1.0, cos_theta >= cos_outer);
    }
    let t = clamp((cos_theta - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Whether o + t d lies inside the cone (apex p, unit axis a, cos of the half-angle).
fn in_cone(o: vec3<f32>, d: vec3<f32>, t: f32, p: vec3<f32>, a: vec3<f32>, cos_outer: f32) -> bool {
    let w = o + d * t - p;
    let along = dot(w, a);
    return along > 0.0 && along * along >= cos_outer * cos_outer * dot(w, w);
}

// The part [t0, t1] of the ray o + t d, t in [0, t_end], inside the cone
// (a convex set: one interval; t0 >= t1 when empty). A point light (cos_outer
// <= -1) covers the whole ray.
fn cone_interval(o: vec3<f32>, d: vec3<f32>, t_end: f32, p: vec3<f32>, a: vec3<f32>, cos_outer: f32) -> vec2<f32> {
    if (cos_outer <= -0.9999) {
        return vec2<f32>(0.0, t_end);
    }
    // Breakpoints: the ends, the roots of (w·a)² − cos² |w|² and of w·a.
    var pts: array<f32, 5>;
    var n = 0u;
    pts[0] = 0.0;
    pts[1] = t_end;
    n = 2u;
    let w = o - p;
    let da = dot(d, a);
    let wa = dot(w, a);
    let c2 = cos_outer * cos_outer;
    let qa = da * da - c2;
    let qb = 2.0 * (da * wa - c2 * dot(d, w));
    let qc = wa * wa - c2 * dot(w, w);
    if (abs(qa) > 1e-9) {
        let disc = qb * qb - 4.0 * qa * qc;
        if (disc >= 0.0) {
            let s = sqrt(disc);
            pts[n] = (-qb - s) / (2.0 * qa);
            pts[n + 1u] = (-qb + s) / (2.0 * qa);
            n += 2u;
        }
    } else if (abs(qb) > 1e-9) {
        pts[n] = -qc / qb;
        n += 1u;
    }
    if (abs(da) > 1e-9) {
        pts[n] = -wa / da;
        n += 1u;
    }
    // Sort the breakpoints clamped into [0, t_end].
    for (var i = 0u; i < n; i += 1u) {
        pts[i] = clamp(pts[i], 0.0, t_end);
    }
    for (var i = 1u; i < n; i += 1u) {
        var j = i;
        while (j > 0u && pts[j - 1u] > pts[j]) {
            let tmp = pts[j];
            pts[j] = pts[j - 1u];
            pts[j - 1u] = tmp;
            j -= 1u;
        }
    }
    var lo = t_end;
    var hi = 0.0;
    for (var i = 0u; i + 1u < n; i += 1u) {
        if (pts[i + 1u] > pts[i] && in_cone(o, d, 0.5 * (pts[i] + pts[i + 1u]), p, a, cos_outer)) {
            lo = min(lo, pts[i]);
            hi = max(hi, pts[i + 1u]);
        }
    }
    return vec2<f32>(lo, hi);
}

// The equiangular parametrisation of [t0, t1] about the light p: t = Δ + h tan θ,
// so that ∫ f(t) / r² dt = (1/h) ∫ f dθ. Returns (Δ, h, θ0, θ1).
fn equiangular(o: vec3<f32>, d: vec3<f32>, p: vec3<f32>, t0: f32, t1: f32) -> vec4<f32> {
    let delta = dot(p - o, d);
    let h = max(length(p - o - d * delta), 1e-3);
    return vec4<f32>(delta, h, atan((t0 - delta) / h), atan((t1 - delta) / h));
}
