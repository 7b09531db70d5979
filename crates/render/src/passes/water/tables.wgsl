// The optics tables of the water pass: depth interpolation of the IOPs and
// their integrals, the phase table, and the exact optical depth of a step.
// Needs water/bindings.wgsl.

// ---- optics tables -------------------------------------------------------

struct DepthSample {
    i0: u32,
    i1: u32,
    f: f32,
}

fn depth_sample(depth_m: f32) -> DepthSample {
    let n = frame.medium.depth_count;
    let x = clamp(max(depth_m, 0.0) / frame.medium.depth_step_m, 0.0, f32(n - 1u));
    let i0 = min(u32(floor(x)), n - 2u);
    return DepthSample(i0, i0 + 1u, x - f32(i0));
}

fn iop_at(depth_m: f32, b: u32) -> vec4<f32> {
    return iop_s(depth_sample(depth_m), b);
}

fn iop_s(s: DepthSample, b: u32) -> vec4<f32> {
    let nb = frame.image.band_count;
    return mix(iops[s.i0 * nb + b], iops[s.i1 * nb + b], s.f);
}

// Particle scattering within render.forward_scatter_deg stays on the ray: every
// attenuation the march applies is by c − F b_p (F = frame.medium.forward_share), the
// optical depth τ − F ∫ b_p (docs/rendering.md, "forward scattering").
fn sigma_t_view(io: vec4<f32>) -> f32 {
    return io.z - frame.medium.forward_share * io.y * (1.0 - io.w);
}

fn view_integral(g: vec4<f32>) -> vec2<f32> {
    return vec2<f32>(g.x - frame.medium.forward_share * g.w, g.y);
}

// The view's optical depth (above) and int K_d at a precomputed depth sample (depth within the table).
fn integral_s(s: DepthSample, b: u32) -> vec2<f32> {
    let nb = frame.image.band_count;
    return mix(view_integral(integrals[s.i0 * nb + b]), view_integral(integrals[s.i1 * nb + b]), s.f);
}

// The tables' (tau, int K_d, K_d, int b_p) at depth z, continued linearly
// below the table with the deepest coefficients.
fn table_at(depth_m: f32, b: u32) -> vec4<f32> {
    let nb = frame.image.band_count;
    let n = frame.medium.depth_count;
    let zmax = frame.medium.max_depth_m;
    if (depth_m > zmax) {
        let last = integrals[(n - 1u) * nb + b];
        let io = iops[(n - 1u) * nb + b];
        return last + vec4<f32>(io.z, last.z, 0.0, io.y * (1.0 - io.w)) * (depth_m - zmax);
    }
    let s = depth_sample(depth_m);
    return mix(integrals[s.i0 * nb + b], integrals[s.i1 * nb + b], s.f);
}

// The view's tau(z) (x) and int_0^z K_d (y); linear continuation below the table.
fn integral_at(depth_m: f32, b: u32) -> vec2<f32> {
    return view_integral(table_at(depth_m, b));
}

// Particle scattering depth int_0^z b_p (the tables' w).
fn particle_integral_at(depth_m: f32, b: u32) -> f32 {
    return table_at(depth_m, b).w;
}

fn phase_lookup(cos_theta: f32) -> vec4<f32> {
    let n = frame.medium.phase_count;
    let theta = acos(clamp(cos_theta, -1.0, 1.0));
    let u = sqrt(theta / PI) * f32(n - 1u);
    let i0 = min(u32(floor(u)), n - 2u);
    let f = u - f32(i0);
    return mix(phase_table[i0], phase_table[i0 + 1u], f);
}


// ---- water volume --------------------------------------------------------------

// Optical depth of a straight step from depth z0 to z1 of length len (SPEC
// correction 6): |tau(z1) - tau(z0)| len / |z1 - z0|, or sigma_t len when level.
fn step_optical_depth(tau0: f32, tau1: f32, sigma_t_mid: f32, z0: f32, z1: f32, len: f32) -> f32 {
    if (abs(z1 - z0) > 1e-4 * len) {
        return abs(tau1 - tau0) * len / abs(z1 - z0);
    }
    return sigma_t_mid * len;
}

