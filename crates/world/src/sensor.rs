//! The sensor model applied to a rendered image (CPU, after read-back):
//! natural vignetting and shot + read noise, in the sensor's raw channels.
//!
//! * Vignetting: the image is multiplied by 1 − v (1 − cos⁴ θ), θ the pixel's
//!   field angle at the pinhole (the cos⁴ law of a thin lens's natural
//!   falloff; v = `camera.sensor.vignetting`).
//! * Noise: the exposed value e = 683 · raw / (1.2 · 2^EV) (1 = the exposure's
//!   white) is a mean of N = e · full_well electrons; the pixel gets a
//!   Poisson(N) draw (exact below 64 electrons, normal with variance N above)
//!   plus Gaussian read noise of σ_r electrons, per raw channel (the camera's
//!   RGB; for `cie-xyz`, linear sRGB), then back to XYZ. Each pixel's draws
//!   come from its own counter-based stream (SplitMix64 of seed, time, pixel,
//!   channel), so an image is the same for the same seed on any thread count,
//!   and video frames (other `render.time_s`) get fresh noise.
//!
//! The ground-truth channels (`--aov`) are scene radiance and carry neither.

use undersea_optics::colour::{invert3, linear_srgb_from_xyz_matrix, mul3};
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;
use undersea_scene::Scene;


/// SplitMix64 (Steele, Lea & Flood 2014): a good 64-bit mix of a counter.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform stream in (0, 1) for one pixel channel.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = splitmix64(self.0);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next(), self.next());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    /// Poisson(mean): Knuth's product method below 64, normal approximation above.
    fn poisson(&mut self, mean: f64) -> f64 {
        if mean <= 0.0 {
            return 0.0;
        }
        if mean < 64.0 {
            let limit = (-mean).exp();
            let (mut k, mut p) = (0.0, self.next());
            while p > limit {
                k += 1.0;
                p *= self.next();
            }
            return k;
        }
        (mean + mean.sqrt() * self.normal()).max(0.0)
    }
}

/// The cos⁴ vignetting factor of pixel (x, y): the pixel centre's field angle
/// at the pinhole has cos θ = 1 / |(1, ndc_x tan(fov/2) aspect, ndc_y tan(fov/2))|.
pub fn vignetting_factor(scene: &Scene, x: u32, y: u32) -> f64 {
    let v = scene.camera.sensor.vignetting;
    if v <= 0.0 {
        return 1.0;
    }
    let (w, h) = (scene.render.width as f64, scene.render.height as f64);
    let t = (scene.camera.vfov_deg.to_radians() / 2.0).tan();
    let (sx, sy) = (((x as f64 + 0.5) / w * 2.0 - 1.0) * t * w / h, (1.0 - (y as f64 + 0.5) / h * 2.0) * t);
    let cos2 = 1.0 / (1.0 + sx * sx + sy * sy);
    1.0 - v * (1.0 - cos2 * cos2)
}

/// Applies vignetting and noise to `xyz` (row-major, render.width × height);
/// `xyz_to_raw` is `Frame::xyz_to_raw` (identity for `cie-xyz`, whose noise is
/// drawn in linear sRGB).
pub fn apply(scene: &Scene, xyz_to_raw: &[[f64; 3]; 3], xyz: &mut [[f32; 3]]) {
    let s = &scene.camera.sensor;
    if s.vignetting <= 0.0 && !s.noise {
        return;
    }
    let w = scene.render.width;
    let colorimetric = scene.camera.sensor.response == undersea_optics::camera::Sensor::CieXyz;
    let to_raw = if colorimetric { linear_srgb_from_xyz_matrix() } else { *xyz_to_raw };
    let from_raw = invert3(&to_raw);
    let exposure = LUMINOUS_EFFICACY_LM_W / (1.2 * 2f64.powf(scene.render.exposure_ev));
    let frame_key = splitmix64(s.seed ^ splitmix64(scene.render.time_s.to_bits()));
    for (i, p) in xyz.iter_mut().enumerate() {
        let f = vignetting_factor(scene, i as u32 % w, i as u32 / w);
        let mut v = [p[0] as f64 * f, p[1] as f64 * f, p[2] as f64 * f];
        if s.noise {
            let raw = mul3(&to_raw, v);
            let noisy: [f64; 3] = std::array::from_fn(|c| {
                let mut st = Stream(splitmix64(frame_key ^ splitmix64((i as u64) * 4 + c as u64)));
                let electrons = (raw[c] * exposure * s.full_well_e).max(0.0);
                let n = st.poisson(electrons) + s.read_noise_e * st.normal();
                n / (exposure * s.full_well_e)
            });
            v = mul3(&from_raw, noisy);
        }
        *p = [v[0] as f32, v[1] as f32, v[2] as f32];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use undersea_scene::load_scene;

    fn scene(sets: &[&str]) -> Scene {
        load_scene(None, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn vignetting_follows_cos4_of_the_field_angle() {
        let s = scene(&["render.width=41", "render.height=41", "camera.vfov_deg=90", "camera.sensor.vignetting=1"]);
        let mut img = vec![[1.0f32, 1.0, 1.0]; 41 * 41];
        apply(&s, &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], &mut img);
        assert!((img[20 * 41 + 20][1] - 1.0).abs() < 1e-6, "the centre is not dimmed");
        // The corner pixel's field angle: tan θ = √2 · tan(45°) · (40/41) (pixel centre).
        let t = 2f64.sqrt() * (40.0 / 41.0);
        let want = (1.0 / (1.0 + t * t)).powi(2);
        assert!((img[0][1] as f64 - want).abs() < 1e-6, "{} vs {want}", img[0][1]);
        let half = scene(&["render.width=41", "render.height=41", "camera.vfov_deg=90", "camera.sensor.vignetting=0.5"]);
        let mut img2 = vec![[1.0f32; 3]; 41 * 41];
        apply(&half, &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], &mut img2);
        assert!((img2[0][1] as f64 - (1.0 - 0.5 * (1.0 - want))).abs() < 1e-6);
    }

    #[test]
    fn noise_has_shot_and_read_variance_and_is_seeded() {
        // A flat grey field at a quarter of the exposure's white.
        let ev = 0.0;
        let full_well = 2000.0;
        let read = 5.0;
        let sets = ["render.width=200", "render.height=200", "render.exposure_ev=0", "camera.sensor.noise=true", "camera.sensor.full_well_e=2000", "camera.sensor.read_noise_e=5"];
        let s = scene(&sets);
        let m = linear_srgb_from_xyz_matrix();
        let grey = 0.25 * 1.2 * 2f64.powf(ev) / LUMINOUS_EFFICACY_LM_W;
        // XYZ of linear sRGB (grey, grey, grey).
        let xyz = mul3(&invert3(&m), [grey; 3]);
        let flat = vec![[xyz[0] as f32, xyz[1] as f32, xyz[2] as f32]; 200 * 200];
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut a = flat.clone();
        apply(&s, &id, &mut a);
        // Back to raw (linear sRGB) electrons, green channel.
        let e: Vec<f64> = a.iter().map(|p| mul3(&m, [p[0] as f64, p[1] as f64, p[2] as f64])[1] / grey * 0.25 * full_well).collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let var = e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (e.len() - 1) as f64;
        let want_var = 500.0 + read * read;
        eprintln!("electrons: mean {mean:.2} (500), variance {var:.1} ({want_var})");
        assert!((mean - 500.0).abs() < 0.5, "{mean}");
        assert!((var - want_var).abs() < 0.05 * want_var, "{var} vs {want_var}");
        let mut b = flat.clone();
        apply(&s, &id, &mut b);
        assert_eq!(a, b, "the same seed gives the same noise");
        let mut c = flat.clone();
        apply(&scene(&[&sets[..], &["camera.sensor.seed=2"]].concat()), &id, &mut c);
        assert_ne!(a, c);
        // Low light: Poisson, not Gaussian — a dark field's electrons are whole numbers ≥ 0.
        let mut st = Stream(7);
        let draws: Vec<f64> = (0..20000).map(|_| st.poisson(3.0)).collect();
        let m3 = draws.iter().sum::<f64>() / draws.len() as f64;
        let zero = draws.iter().filter(|d| **d == 0.0).count() as f64 / draws.len() as f64;
        assert!((m3 - 3.0).abs() < 0.05 && (zero - (-3.0f64).exp()).abs() < 0.01, "mean {m3}, P(0) {zero}");
    }
}
