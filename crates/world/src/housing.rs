//! CPU mirror of `shaders/lib/housing.wgsl`: each pixel's ray through the
//! camera housing's port (flat or dome) into the outside medium, by Snell's
//! law at each glass face. The water pass does the same per pixel; tests
//! compare the two and check the flat port's paraxial focal length (n_out / n_air).

use undersea_scene::devices::PortKind;
use undersea_scene::Scene;

use crate::geometry::{camera_basis, rig_to_world};

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn add(a: V3, b: V3, s: f64) -> V3 {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}
fn normalize(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// Refraction of unit `d` at a face with unit normal `n` against it (d·n < 0),
/// eta = n_from / n_to (WGSL `refract`); None on total internal reflection.
pub fn refract(d: V3, n: V3, eta: f64) -> Option<V3> {
    let c = dot(n, d);
    let k = 1.0 - eta * eta * (1.0 - c * c);
    if k < 0.0 {
        return None;
    }
    let s = eta * c + k.sqrt();
    Some([eta * d[0] - s * n[0], eta * d[1] - s * n[1], eta * d[2] - s * n[2]])
}

fn sphere_exit(p: V3, d: V3, s: V3, r: f64) -> f64 {
    let w = [p[0] - s[0], p[1] - s[1], p[2] - s[2]];
    let b = dot(d, w);
    let cc = dot(w, w) - r * r;
    -b + (b * b - cc).max(0.0).sqrt()
}

/// A ray leaving the camera: origin [m] and unit direction (world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRay {
    pub origin_m: V3,
    pub dir: V3,
}

/// Through a flat port perpendicular to `axis` (distance `dist` from the pinhole `c`).
pub fn flat_port(c: V3, d: V3, axis: V3, dist: f64, thick: f64, n_glass: f64, n_out: f64) -> Option<CameraRay> {
    let neg = [-axis[0], -axis[1], -axis[2]];
    let p1 = add(c, d, dist / dot(d, axis));
    let d1 = refract(d, neg, 1.0 / n_glass)?;
    let p2 = add(p1, d1, thick / dot(d1, axis).max(1e-12));
    let d2 = refract(d1, neg, n_glass / n_out)?;
    Some(CameraRay { origin_m: p2, dir: normalize(d2) })
}

/// Through a dome (inner radius `r`, centre `s`) around the pinhole `c`.
pub fn dome_port(c: V3, d: V3, s: V3, r: f64, thick: f64, n_glass: f64, n_out: f64) -> Option<CameraRay> {
    let p1 = add(c, d, sphere_exit(c, d, s, r));
    let n1 = normalize([s[0] - p1[0], s[1] - p1[1], s[2] - p1[2]]);
    let d1 = refract(d, n1, 1.0 / n_glass)?;
    let p2 = add(p1, d1, sphere_exit(p1, d1, s, r + thick));
    let n2 = normalize([s[0] - p2[0], s[1] - p2[1], s[2] - p2[2]]);
    let d2 = refract(d1, n2, n_glass / n_out)?;
    Some(CameraRay { origin_m: p2, dir: normalize(d2) })
}

/// The pinhole direction of pixel (x, y) (centre of the pixel), as the water pass makes it.
pub fn pinhole_dir(scene: &Scene, x: f64, y: f64) -> V3 {
    pinhole_dir_at(scene, x + 0.5, y + 0.5)
}

/// The pinhole direction through image point (u, v) in pixels (0 … width, 0 … height from the top left).
pub fn pinhole_dir_at(scene: &Scene, u: f64, v: f64) -> V3 {
    let cam = &scene.camera;
    let (w, h) = (scene.render.width as f64, scene.render.height as f64);
    let [fwd, right, up] = camera_basis(cam.yaw_deg, cam.pitch_deg);
    let tan_half = (cam.vfov_deg.to_radians() / 2.0).tan();
    let ndc = [u / w * 2.0 - 1.0, 1.0 - v / h * 2.0];
    normalize(std::array::from_fn(|k| fwd[k] + ndc[0] * tan_half * (w / h) * right[k] + ndc[1] * tan_half * up[k]))
}

/// Pixel (x, y)'s ray into the scene through the housing, with the outside
/// medium's index `n_out` (the water's when the pinhole is under water, else
/// 1); None where the glass reflects it totally. Without a port: from the
/// pinhole along the pinhole direction.
pub fn camera_ray(scene: &Scene, x: f64, y: f64, n_out: f64) -> Option<CameraRay> {
    camera_ray_at(scene, x + 0.5, y + 0.5, n_out)
}

/// [`camera_ray`] through image point (u, v) in pixels (0 … width, 0 … height).
pub fn camera_ray_at(scene: &Scene, u: f64, v: f64, n_out: f64) -> Option<CameraRay> {
    let cam = &scene.camera;
    let hs = &cam.housing;
    let c = cam.position_m;
    let d = pinhole_dir_at(scene, u, v);
    let [fwd, _, _] = camera_basis(cam.yaw_deg, cam.pitch_deg);
    match hs.port {
        PortKind::None => Some(CameraRay { origin_m: c, dir: d }),
        PortKind::Flat => flat_port(c, d, fwd, hs.port_distance_m, hs.glass_thickness_m, hs.glass_ior, n_out),
        PortKind::Dome => {
            let o = rig_to_world(cam.yaw_deg, cam.pitch_deg, hs.dome_offset_m);
            let s = std::array::from_fn(|k| c[k] + o[k]);
            dome_port(c, d, s, hs.dome_radius_m, hs.glass_thickness_m, hs.glass_ior, n_out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_port_multiplies_the_paraxial_focal_length_by_the_index_ratio() {
        // Near the axis tan θ_out ≈ tan θ_air / n_out: an object at angle θ_out
        // images where a bare pinhole would image θ_air, i.e. at f n_out θ_out.
        let axis = [0.0, 0.0, 1.0];
        for n_out in [1.0, 1.34] {
            let a = 1e-3f64;
            let d = normalize([a.tan(), 0.0, 1.0]);
            let r = flat_port([0.0; 3], d, axis, 0.02, 0.01, 1.517, n_out).unwrap();
            let ratio = a.tan() / (r.dir[0] / r.dir[2]);
            assert!((ratio - n_out).abs() < 1e-5, "n_out {n_out}: {ratio}");
        }
    }

    #[test]
    fn straight_lines_stay_straight_only_in_air() {
        // A straight row of pixels off the centre, traced to a plane 5 m ahead:
        // in air the plate only shifts rays (collinear within the glass's
        // millimetres), in water the refraction bends the row (pincushion).
        let axis = [0.0, 0.0, 1.0];
        let bow = |n_out: f64| {
            let pts: Vec<[f64; 2]> = (0..=20)
                .map(|i| {
                    let x = -0.9 + 0.09 * i as f64;
                    let d = normalize([x, 0.6, 1.0]);
                    let r = flat_port([0.0; 3], d, axis, 0.02, 0.01, 1.517, n_out).unwrap();
                    let t = (5.0 - r.origin_m[2]) / r.dir[2];
                    [r.origin_m[0] + r.dir[0] * t, r.origin_m[1] + r.dir[1] * t]
                })
                .collect();
            let (a, b) = (pts[0], pts[20]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            pts.iter().map(|p| ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])).abs() / len).fold(0.0, f64::max) / len
        };
        let (air, water) = (bow(1.0), bow(1.34));
        assert!(air < 2e-4, "air {air}");
        assert!(water > 2e-2, "water {water}");
    }

    #[test]
    fn a_centred_dome_does_not_refract_and_a_decentred_one_does() {
        let d = normalize([0.3, -0.2, 1.0]);
        let r = dome_port([0.0; 3], d, [0.0; 3], 0.05, 0.008, 1.49, 1.34).unwrap();
        for k in 0..3 {
            assert!((r.dir[k] - d[k]).abs() < 1e-12, "{:?} vs {d:?}", r.dir);
        }
        assert!((dot(r.origin_m, r.origin_m).sqrt() - 0.058).abs() < 1e-12);
        let off = dome_port([0.0; 3], d, [0.0, 0.0, 0.01], 0.05, 0.008, 1.49, 1.34).unwrap();
        assert!((dot(off.dir, d) - 1.0).abs() > 1e-5);
        // Snell at each face, checked with the invariant n sin θ along the path.
        let refracted = refract(d, [0.0, 0.0, -1.0], 1.0 / 1.5).unwrap();
        let sin_in = (1.0 - d[2] * d[2]).sqrt();
        let sin_out = (1.0 - refracted[2] * refracted[2]).sqrt();
        assert!((sin_in - 1.5 * sin_out).abs() < 1e-12);
        assert!(refract(normalize([1.0, 0.0, 0.2]), [0.0, 0.0, -1.0], 1.5).is_none());
    }
}
