//! The FPS camera: position and Euler angles (yaw about +y, 0 = +x,
//! 90 = +z; pitch up positive, as `camera.*` in the scene and the thesis),
//! moved by WASD / Space / C (Shift for speed) and turned by mouse look. It
//! moves freely through the water surface.

use crate::camera_basis;
use undersea_scene::scene::Camera;

/// Which movement keys are held.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MoveKeys {
    pub forward: bool,
    pub back: bool,
    pub left: bool,
    pub right: bool,
    pub up: bool,
    pub down: bool,
    pub fast: bool,
}

/// Base speed [m/s] and the Shift multiplier.
pub const SPEED_M_S: f64 = 3.0;
pub const FAST_FACTOR: f64 = 5.0;
/// Degrees of turn per pixel of mouse motion.
pub const LOOK_DEG_PER_PX: f64 = 0.15;
/// Pitch stays inside ±89.9° (the scene allows ±90; the basis is defined there too).
pub const PITCH_LIMIT_DEG: f64 = 89.9;

/// Moves `cam` for `dt_s` seconds with `keys` held: forward/back along the
/// view direction projected on the horizontal, left/right along the camera's
/// right, up/down along world y.
pub fn fly(cam: &mut Camera, keys: &MoveKeys, dt_s: f64) {
    let [fwd, right, _] = camera_basis(cam.yaw_deg, 0.0);
    let axis = |a: bool, b: bool| (a as i32 - b as i32) as f64;
    let (f, r, u) = (axis(keys.forward, keys.back), axis(keys.right, keys.left), axis(keys.up, keys.down));
    let len = (f * f + r * r + u * u).sqrt();
    if len == 0.0 || !(dt_s > 0.0) {
        return;
    }
    let speed = SPEED_M_S * if keys.fast { FAST_FACTOR } else { 1.0 } * dt_s / len;
    for k in 0..3 {
        cam.position_m[k] += speed * (f * fwd[k] + r * right[k]);
    }
    cam.position_m[1] += speed * u;
}

/// Turns `cam` by a mouse motion of (dx, dy) pixels (right and down positive).
pub fn look(cam: &mut Camera, dx: f64, dy: f64) {
    cam.yaw_deg = (cam.yaw_deg + dx * LOOK_DEG_PER_PX).rem_euclid(360.0);
    cam.pitch_deg = (cam.pitch_deg - dy * LOOK_DEG_PER_PX).clamp(-PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(yaw: f64, pitch: f64) -> Camera {
        Camera { position_m: [0.0, -5.0, 0.0], yaw_deg: yaw, pitch_deg: pitch, vfov_deg: 60.0, ..Camera::default() }
    }

    #[test]
    fn forward_follows_the_yaw_on_the_horizontal_and_shift_is_faster() {
        let mut c = cam(90.0, 45.0);
        fly(&mut c, &MoveKeys { forward: true, ..Default::default() }, 1.0);
        // Yaw 90 looks along +z; pitch does not lift the walk.
        assert!((c.position_m[2] - SPEED_M_S).abs() < 1e-9 && c.position_m[0].abs() < 1e-9 && (c.position_m[1] + 5.0).abs() < 1e-12, "{:?}", c.position_m);
        let mut d = cam(0.0, 0.0);
        fly(&mut d, &MoveKeys { forward: true, fast: true, ..Default::default() }, 0.5);
        assert!((d.position_m[0] - SPEED_M_S * FAST_FACTOR * 0.5).abs() < 1e-9);
    }

    #[test]
    fn strafing_diagonals_and_vertical_keep_the_speed() {
        let mut c = cam(0.0, 0.0);
        fly(&mut c, &MoveKeys { forward: true, right: true, ..Default::default() }, 1.0);
        let moved = (c.position_m[0].powi(2) + c.position_m[2].powi(2)).sqrt();
        assert!((moved - SPEED_M_S).abs() < 1e-9, "diagonals are not faster: {moved}");
        // Right of yaw 0 (+x) is +z.
        assert!(c.position_m[2] > 0.0);
        let mut u = cam(0.0, 0.0);
        fly(&mut u, &MoveKeys { up: true, ..Default::default() }, 2.0);
        assert!((u.position_m[1] - (-5.0 + 2.0 * SPEED_M_S)).abs() < 1e-9, "the camera flies up through the surface");
        let mut n = cam(0.0, 0.0);
        fly(&mut n, &MoveKeys { forward: true, back: true, ..Default::default() }, 1.0);
        assert_eq!(n.position_m, [0.0, -5.0, 0.0]);
    }

    #[test]
    fn mouse_look_wraps_yaw_and_clamps_pitch() {
        let mut c = cam(350.0, 80.0);
        look(&mut c, 100.0, -1000.0);
        assert!((c.yaw_deg - (350.0 + 15.0 - 360.0)).abs() < 1e-9);
        assert_eq!(c.pitch_deg, PITCH_LIMIT_DEG);
        look(&mut c, 0.0, 1e6);
        assert_eq!(c.pitch_deg, -PITCH_LIMIT_DEG);
    }
}
