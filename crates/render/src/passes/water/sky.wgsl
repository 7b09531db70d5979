// The sky's radiance (Preetham/Perez or uniform) per band. Needs water/bindings.wgsl.

// ---- sky -----------------------------------------------------------------

fn perez(c0: vec4<f32>, c1: vec4<f32>, theta: f32, gamma: f32) -> f32 {
    let cos_t = max(cos(theta), 1e-3);
    return (1.0 + c0.x * exp(c0.y / cos_t)) * (1.0 + c0.z * exp(c0.w * gamma) + c1.x * cos(gamma) * cos(gamma));
}

// Sky (and sun disk) radiance of every band for a direction in air.
fn sky_spectrum(dir: vec3<f32>, with_sun: bool) -> array<f32, MAX_BANDS> {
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
    if (with_sun && dot(dir, frame.sun.dir) > frame.sun.cos_radius) {
        for (var b = 0u; b < nb; b += 1u) {
            l[b] += bands[b].sun_radiance;
        }
    }
    return l;
}

