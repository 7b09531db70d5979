//! Artificial lights and camera housings on the software Vulkan device:
//! a light's 1/r² · e^(−τ) on a flat floor against the analytic irradiance,
//! backscatter growing with turbidity and with light–camera proximity, a
//! spot's cone on the floor at its stated angle, and every pixel's ray through
//! flat and dome ports against the CPU ray trace (undersea_render::housing).

mod common;
use common::{context, scene};
use undersea_render::frame::Frame;
use undersea_world::housing::camera_ray;
use undersea_render::renderer::RenderSession;
use undersea_scene::Scene;

/// The world points seen first (w = 1 where a point was seen) and the image
/// formation [T, B, J] per pixel of one still.
/// World points and image formation of one still.
type Still = (Vec<[f32; 4]>, Vec<[[f32; 4]; 3]>);

fn render(s: &Scene) -> Option<Still> {
    let ctx = context()?;
    let mut session = RenderSession::new(ctx, s).unwrap();
    session.render_still().unwrap();
    Some((session.read_world_points().unwrap(), session.read_image_formation().unwrap()))
}

const DARK_FLAT: [&str; 6] = ["sky.model=none", "water.surface.wind_mps=0", "terrain.kind=flat", "caustics.surface=false", "caustics.volume=false", "terrain.albedo=0.5"];

fn with(base: &[&str], more: &[&str]) -> Scene {
    scene(&base.iter().chain(more).copied().collect::<Vec<_>>())
}

#[test]
fn a_light_falls_off_as_inverse_square_times_transmittance_on_a_flat_floor() {
    let s = with(&DARK_FLAT, &[
        "terrain.depth_m=10", "camera.position_m=[0,-2,0]", "camera.pitch_deg=-90", "camera.vfov_deg=100",
        "water.optics.chl_mg_m3=0.5", "render.width=24", "render.height=24",
        "lights=[{kind=\"point\", mount=\"world\", position_m=[1.5,-5,0.5], luminous_flux_lm=2000, spectrum=\"blackbody\", temperature_k=4000}]",
    ]);
    let Some((points, formation)) = render(&s) else { return };
    let frame = Frame::new(&s, 8192).unwrap();
    let light = frame.lights[0];
    let p = [light.position_m[0] as f64, light.position_m[1] as f64, light.position_m[2] as f64];
    let forward = frame.world.forward_share;
    let nb = frame.world.bands.count();
    let (mut worst, mut sum, mut n, mut r_range) = (0.0f64, 0.0, 0, (f64::MAX, 0.0f64));
    for (pt, f) in points.iter().zip(&formation) {
        assert_eq!(pt[3], 1.0, "every pixel sees the floor");
        let q = [pt[0] as f64, pt[1] as f64, pt[2] as f64];
        assert!((q[1] + 10.0).abs() < 1e-3);
        let v = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let cos = v[1] / r;
        r_range = (r_range.0.min(r), r_range.1.max(r));
        // Homogeneous water: the light's path attenuates by e^{−(c − F b_p) r}.
        let mut y = 0.0;
        for b in 0..nb {
            let io = frame.world.tables.iop_at(b, 7.5);
            let sigma = io.sigma_t_per_m as f64 - forward * io.sigma_s_per_m as f64 * (1.0 - io.water_scattering_fraction as f64);
            let i_b = light.intensity[b / 4][b % 4] as f64;
            let e = i_b * cos / (r * r) * (-sigma * r).exp();
            y += frame.band_consts[b].albedo as f64 / std::f64::consts::PI * e * frame.band_consts[b].xyz_y as f64;
        }
        let got = f[2][1] as f64;
        let rel = (got - y).abs() / y;
        worst = worst.max(rel);
        sum += rel;
        n += 1;
    }
    eprintln!("floor radiance vs I cos/r^2 e^-tau rho/pi over r = {:.2}..{:.2} m: mean {:.2e}, worst {:.2e}", r_range.0, r_range.1, sum / n as f64, worst);
    assert!(r_range.1 > 2.0 * r_range.0, "the test spans distances");
    let mean = sum / n as f64;
    assert!(mean < 0.01 && worst < 0.05, "mean {mean} worst {worst}");
}

fn mean_backscatter_y(extra: &[&str]) -> Option<f64> {
    let s = with(&DARK_FLAT, &[&["terrain.depth_m=60", "camera.position_m=[0,-10,0]", "camera.pitch_deg=0", "camera.vfov_deg=60", "render.width=24", "render.height=16"], extra].concat());
    let (_, formation) = render(&s)?;
    Some(formation.iter().map(|f| f[1][1] as f64).sum::<f64>() / formation.len() as f64)
}

#[test]
fn backscatter_grows_with_turbidity_and_with_light_camera_proximity() {
    let spot = |x: f64| format!("lights=[{{kind=\"spot\", mount=\"rig\", position_m=[{x},0,0], inner_cone_deg=20, outer_cone_deg=30, luminous_flux_lm=3000, spectrum=\"led-b3\"}}]");
    let Some(none) = mean_backscatter_y(&["water.optics.chl_mg_m3=0.5", "lights=[]"]) else { return };
    assert_eq!(none, 0.0, "without daylight and lights the water is black");
    let by_chl: Vec<f64> = [0.05, 0.5, 3.0].iter().map(|c| mean_backscatter_y(&[&format!("water.optics.chl_mg_m3={c}"), &spot(0.3)]).unwrap()).collect();
    let by_offset: Vec<f64> = [0.1, 0.5, 1.5].iter().map(|x| mean_backscatter_y(&["water.optics.chl_mg_m3=0.5", &spot(*x)]).unwrap()).collect();
    eprintln!("backscatter Y by chl 0.05/0.5/3: {by_chl:?}; by light offset 0.1/0.5/1.5 m: {by_offset:?}");
    assert!(by_chl[0] > 0.0 && by_chl.windows(2).all(|w| w[1] > 1.3 * w[0]), "{by_chl:?}");
    assert!(by_offset.windows(2).all(|w| w[1] < 0.9 * w[0]), "{by_offset:?}");
}

#[test]
fn a_spot_lights_the_floor_within_its_cone() {
    // Straight down from 3.5 m above the floor, a hard-edged spot (19.5°–20.5°).
    let s = with(&DARK_FLAT, &[
        "terrain.depth_m=6", "camera.position_m=[0,-2,0]", "camera.pitch_deg=-90", "camera.vfov_deg=70",
        "water.optics.chl_mg_m3=0.2", "render.width=64", "render.height=64",
        "lights=[{kind=\"spot\", mount=\"world\", position_m=[0.3,-2.5,0.2], pitch_deg=-90, inner_cone_deg=19.5, outer_cone_deg=20.5, luminous_flux_lm=2000}]",
    ]);
    let Some((points, formation)) = render(&s) else { return };
    let p = [0.3f64, -2.5, 0.2];
    let (mut lit_max, mut dark_min) = (0.0f64, 90.0f64);
    let peak = formation.iter().map(|f| f[2][1]).fold(0.0f32, f32::max);
    for (pt, f) in points.iter().zip(&formation) {
        let v = [pt[0] as f64 - p[0], pt[1] as f64 - p[1], pt[2] as f64 - p[2]];
        let angle = (-v[1] / (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).acos().to_degrees();
        if f[2][1] > 1e-4 * peak {
            lit_max = lit_max.max(angle);
        } else {
            dark_min = dark_min.min(angle);
        }
    }
    eprintln!("floor lit up to {lit_max:.2} deg from the axis, dark from {dark_min:.2} deg (outer cone 20.5)");
    assert!(lit_max <= 20.5 + 0.05 && lit_max > 19.5, "{lit_max}");
    assert!((20.5 - 0.6..22.0).contains(&dark_min), "{dark_min}");
}

fn port_points_match_the_cpu_ray_trace(housing: &[&str], label: &str) {
    let base = ["sky.model=uniform", "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=8", "camera.position_m=[0.2,-3,0.1]", "camera.pitch_deg=-70", "camera.yaw_deg=30", "camera.vfov_deg=80", "render.width=20", "render.height=14"];
    let s = with(&base, housing);
    let Some((points, _)) = render(&s) else { return };
    let bare = with(&base, &[]);
    let (w, h) = (s.render.width, s.render.height);
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            let got = points[(y * w + x) as usize];
            let ray = camera_ray(&s, x as f64, y as f64, s.water.ior).expect("no total reflection here");
            let t = (-8.0 - ray.origin_m[1]) / ray.dir[1];
            let want: [f64; 3] = std::array::from_fn(|k| ray.origin_m[k] + ray.dir[k] * t);
            let pin = camera_ray(&bare, x as f64, y as f64, 1.0).unwrap();
            let tp = (-8.0 - pin.origin_m[1]) / pin.dir[1];
            let err = (0..3).map(|k| (got[k] as f64 - want[k]).powi(2)).sum::<f64>().sqrt();
            let shift = (0..3).map(|k| (pin.origin_m[k] + pin.dir[k] * tp - want[k]).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(err);
            moved = moved.max(shift);
        }
    }
    eprintln!("{label}: GPU floor points vs the CPU trace through the port: worst {worst:.2e} m; the port moves them up to {moved:.2} m from the bare pinhole's");
    assert!(worst < 1e-3, "{label}: {worst}");
    assert!(moved > 0.1, "{label}: the port must change the view ({moved})");
}

#[test]
fn flat_and_dome_ports_refract_as_the_cpu_ray_trace() {
    port_points_match_the_cpu_ray_trace(&["camera.housing.port=\"flat\"", "camera.housing.port_distance_m=0.03", "camera.housing.glass_thickness_m=0.012"], "flat port");
    port_points_match_the_cpu_ray_trace(&["camera.housing.port=\"dome\"", "camera.housing.dome_radius_m=0.06", "camera.housing.glass_thickness_m=0.008", "camera.housing.dome_offset_m=[0.01,0,0.02]"], "decentred dome");
}

#[test]
fn light_scattering_along_a_ray_matches_brute_force_quadrature() {
    // The equiangular 16-sample integral of the water pass against a
    // 400 000-step midpoint rule of the same single-scattering integral, with
    // the optics crate's phase functions (not the GPU's table), in homogeneous
    // water without daylight. A point light beside the camera and a spot that
    // the view rays enter and leave.
    use undersea_optics::phase::einstein_smoluchowski;
    let lights = [
        "lights=[{kind=\"point\", mount=\"rig\", position_m=[0.4,0.1,0.3], luminous_flux_lm=1000, spectrum=\"led-b2\"}]",
        "lights=[{kind=\"spot\", mount=\"rig\", position_m=[-0.5,0.2,0], yaw_deg=25, pitch_deg=-5, inner_cone_deg=10, outer_cone_deg=15, luminous_flux_lm=1000, spectrum=\"led-b5\"}]",
    ];
    for light in lights {
        let s = with(&DARK_FLAT, &["terrain.depth_m=60", "camera.position_m=[0,-10,0]", "camera.pitch_deg=0", "camera.vfov_deg=60", "water.optics.chl_mg_m3=1", "render.width=16", "render.height=9", light]);
        let Some((_, formation)) = render(&s) else { return };
        let frame = Frame::new(&s, 8192).unwrap();
        let lg = frame.lights[0];
        let p = [lg.position_m[0] as f64, lg.position_m[1] as f64, lg.position_m[2] as f64];
        let axis = [lg.axis[0] as f64, lg.axis[1] as f64, lg.axis[2] as f64];
        let (cos_inner, cos_outer) = (lg.cos_inner as f64, lg.cos_outer as f64);
        let particle = s.water.optics.particle_phase().unwrap();
        let forward = frame.world.forward_share;
        let nb = frame.world.bands.count();
        let [fwd, _, _] = undersea_world::camera_basis(0.0, 0.0);
        let mut worst = 0.0f64;
        for (x, y) in [(1u32, 4u32), (5, 2), (8, 4), (11, 6), (14, 4)] {
            let d = undersea_world::housing::pinhole_dir(&s, x as f64, y as f64);
            let lens = 0.05 / (d[0] * fwd[0] + d[1] * fwd[1] + d[2] * fwd[2]);
            let o: [f64; 3] = std::array::from_fn(|k| s.camera.position_m[k] + d[k] * lens);
            let io: Vec<_> = (0..nb).map(|b| frame.world.tables.iop_at(b, 10.0)).collect();
            let (n, t_max) = (400_000usize, 400.0f64);
            let h = t_max / n as f64;
            let mut y_sum = 0.0;
            for i in 0..n {
                let t = (i as f64 + 0.5) * h;
                let xw: [f64; 3] = std::array::from_fn(|k| o[k] + d[k] * t);
                let v: [f64; 3] = std::array::from_fn(|k| xw[k] - p[k]);
                let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let wl = v.map(|c| c / r);
                let prof = undersea_optics::lights::spot_profile(wl[0] * axis[0] + wl[1] * axis[1] + wl[2] * axis[2], cos_inner, cos_outer);
                if prof <= 0.0 {
                    continue;
                }
                let mu = -(wl[0] * d[0] + wl[1] * d[1] + wl[2] * d[2]);
                let (pp, pw) = (particle.eval(mu), einstein_smoluchowski(mu));
                for b in 0..nb {
                    let (sa, ss, wf) = (io[b].sigma_a_per_m as f64, io[b].sigma_s_per_m as f64, io[b].water_scattering_fraction as f64);
                    let sigma = sa + ss - forward * ss * (1.0 - wf);
                    let phase = wf * pw + (1.0 - wf) * pp;
                    let i_b = lg.intensity[b / 4][b % 4] as f64;
                    y_sum += h * ss * phase * i_b * prof / (r * r) * (-sigma * (t + r)).exp() * frame.band_consts[b].xyz_y as f64;
                }
            }
            let got = formation[(y * s.render.width + x) as usize][1][1] as f64;
            let rel = (got - y_sum).abs() / y_sum.max(1e-30);
            eprintln!("pixel ({x},{y}): GPU {got:.4e}, quadrature {y_sum:.4e}, {:+.2}%", 100.0 * (got - y_sum) / y_sum);
            worst = worst.max(rel);
        }
        assert!(worst < 0.03, "{light}: worst {worst}");
    }
}

#[test]
fn a_spot_beam_is_visible_in_the_water_exactly_where_the_view_rays_cross_its_cone() {
    // Seen from the side: a horizontal 15° spot. A pixel's backscatter is
    // nonzero iff its ray crosses the cone (single scattering from the beam
    // only), so the lit wedge in the image has the cone's angle.
    let s = with(&DARK_FLAT, &[
        "terrain.depth_m=60", "camera.position_m=[5,-10,-12]", "camera.yaw_deg=90", "camera.pitch_deg=0", "camera.vfov_deg=60",
        "water.optics.chl_mg_m3=0.5", "render.width=64", "render.height=36",
        "lights=[{kind=\"spot\", mount=\"world\", position_m=[0,-10,0], yaw_deg=0, pitch_deg=0, inner_cone_deg=14, outer_cone_deg=15, luminous_flux_lm=5000}]",
    ]);
    let Some((_, formation)) = render(&s) else { return };
    let (p, axis, cos_outer) = ([0.0f64, -10.0, 0.0], [1.0f64, 0.0, 0.0], 15f64.to_radians().cos());
    let [fwd, _, _] = undersea_world::camera_basis(90.0, 0.0);
    let (mut lit_in, mut dark_out, mut wrong) = (0, 0, Vec::new());
    for y in 0..36u32 {
        for x in 0..64u32 {
            let d = undersea_world::housing::pinhole_dir(&s, x as f64, y as f64);
            let lens = 0.05 / (d[0] * fwd[0] + d[1] * fwd[1] + d[2] * fwd[2]);
            let o: [f64; 3] = std::array::from_fn(|k| s.camera.position_m[k] + d[k] * lens);
            let t_end = if d[1] < 0.0 { (-60.0 - o[1]) / d[1] } else { 400.0 }.min(400.0);
            // The ray's chord inside the cone (near: within 40 m of the light; anywhere).
            let (mut near, mut any) = (0.0, false);
            let h = 0.005;
            let mut t = 0.0;
            while t < t_end {
                let w: [f64; 3] = std::array::from_fn(|k| o[k] + d[k] * t - p[k]);
                let along = w[0] * axis[0] + w[1] * axis[1] + w[2] * axis[2];
                let r2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
                if along > 0.0 && along * along >= cos_outer * cos_outer * r2 {
                    any = true;
                    if r2 < 1600.0 {
                        near += h;
                    }
                }
                t += if r2 < 3600.0 { h } else { 0.1 };
            }
            let b = formation[(y * 64 + x) as usize][1][1];
            if near > 0.05 {
                lit_in += 1;
                if b <= 0.0 {
                    wrong.push((x, y, "dark inside"));
                }
            } else if !any {
                dark_out += 1;
                if b != 0.0 {
                    wrong.push((x, y, "lit outside"));
                }
            }
        }
    }
    eprintln!("pixels crossing the cone: {lit_in}, missing it: {dark_out}, disagreeing: {wrong:?}");
    assert!(lit_in > 100 && dark_out > 100, "both kinds of pixel in view");
    assert!(wrong.is_empty(), "{wrong:?}");
}

#[test]
fn with_lights_the_image_is_still_clean_times_transmission_plus_backscatter() {
    // The ground-truth channels stay consistent when the light is artificial:
    // the lit floor is J, the lights' in-scattering is part of B.
    let s = with(&DARK_FLAT, &[
        "terrain.depth_m=14", "camera.position_m=[0,-10,0]", "camera.pitch_deg=-50", "camera.vfov_deg=60", "water.optics.chl_mg_m3=0.5", "render.width=24", "render.height=16",
        "lights=[{kind=\"spot\", mount=\"rig\", position_m=[0.5,0.2,0], inner_cone_deg=20, outer_cone_deg=30, luminous_flux_lm=3000}, {kind=\"point\", mount=\"world\", position_m=[2,-12,3], luminous_flux_lm=500, spectrum=\"blackbody\", temperature_k=3000}]",
    ]);
    let Some(ctx) = context() else { return };
    let mut session = RenderSession::new(ctx, &s).unwrap();
    let img = session.render_still().unwrap();
    let formation = session.read_image_formation().unwrap();
    let (mut worst, mut lit) = (0.0f64, 0);
    for (p, f) in img.xyz.iter().zip(&formation) {
        for c in 0..3 {
            let model = f[2][c] as f64 * f[0][c] as f64 + f[1][c] as f64;
            worst = worst.max((p[c] as f64 - model).abs() / (p[c] as f64).max(1e-12));
        }
        lit += (f[2][1] > 0.0 && f[1][1] > 0.0) as usize;
    }
    eprintln!("I = J T + B with two lights: worst relative error {worst:.2e}; {lit} pixels with both a lit object and backscatter");
    assert!(lit > 100);
    assert!(worst < 1e-4, "{worst}");
}
