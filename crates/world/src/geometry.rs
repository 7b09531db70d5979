//! Directions and camera frames (y up, depth = −y; azimuth 0 = +x, 90° = +z).

pub type V3 = [f64; 3];

pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn normalize(v: V3) -> V3 {
    let l = dot(v, v).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

pub fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Unit vector toward the sun: azimuth 0 = +x, 90 = +z.
pub fn sun_direction(zenith_deg: f64, azimuth_deg: f64) -> V3 {
    let (t, p) = (zenith_deg.to_radians(), azimuth_deg.to_radians());
    [t.sin() * p.cos(), t.cos(), t.sin() * p.sin()]
}

/// Camera basis (forward, right, up) from yaw/pitch: yaw 0 looks along +x, 90 along +z; pitch + up.
pub fn camera_basis(yaw_deg: f64, pitch_deg: f64) -> [V3; 3] {
    let (y, p) = (yaw_deg.to_radians(), pitch_deg.to_radians());
    let fwd = [p.cos() * y.cos(), p.sin(), p.cos() * y.sin()];
    let world_up = if p.cos().abs() < 1e-6 { [-y.cos(), 0.0, -y.sin()] } else { [0.0, 1.0, 0.0] };
    let right = normalize(cross(fwd, world_up));
    let up = cross(right, fwd);
    [fwd, right, up]
}

/// A camera-rig offset [right, up, forward] [m] as a world vector (the camera's basis).
pub fn rig_to_world(yaw_deg: f64, pitch_deg: f64, v: V3) -> V3 {
    let [fwd, right, up] = camera_basis(yaw_deg, pitch_deg);
    std::array::from_fn(|k| right[k] * v[0] + up[k] * v[1] + fwd[k] * v[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_basis_is_orthonormal_and_right_handed_everywhere() {
        for yaw in [0.0, 37.0, 90.0, 181.0, 300.0] {
            for pitch in [-90.0, -45.0, 0.0, 30.0, 90.0] {
                let [f, r, u] = camera_basis(yaw, pitch);
                for v in [f, r, u] {
                    assert!((dot(v, v) - 1.0).abs() < 1e-12);
                }
                assert!(dot(f, r).abs() < 1e-12 && dot(f, u).abs() < 1e-12 && dot(r, u).abs() < 1e-12);
                // right × up = −forward (looking along −z in a right-handed view frame).
                let c = cross(r, u);
                assert!((dot(c, f) + 1.0).abs() < 1e-12, "yaw {yaw} pitch {pitch}");
            }
        }
    }

    #[test]
    fn sun_direction_follows_the_conventions() {
        let s = sun_direction(0.0, 123.0);
        assert!((s[1] - 1.0).abs() < 1e-15);
        let s = sun_direction(90.0, 90.0);
        assert!(s[1].abs() < 1e-15 && (s[2] - 1.0).abs() < 1e-15);
    }
}
