//! Step 6 of the caustics (denoising) and the adaptive beam tessellation:
//! the GPU filter against its CPU reference, edges kept, temporal accumulation
//! converging toward a dense photon grid without blurring the filaments,
//! moving waves not smeared, tessellated beams closer to a fine grid at the
//! same flux.

mod common;
use common::{context, renderer};
use undersea_render::passes::caustics_denoise::{reference, DenoiseParams, DenoisePass};
use undersea_render::renderer::RenderSession;
use undersea_scene::{load_scene, Scene};

fn scene(sets: &[String]) -> Scene {
    load_scene(None, sets).unwrap()
}

fn owned(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// xorshift64*: test inputs only.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn gpu_filter_equals_the_cpu_reference_on_random_inputs() {
    let Some(ctx) = context() else { return };
    let (w, h) = (37usize, 23usize);
    let pass = DenoisePass::new(&ctx, w as u32, h as u32).unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for radius in [1u32, 2, 4] {
        let n = w * h;
        let image: Vec<[f32; 4]> = (0..n).map(|_| [rng.next(), rng.next(), rng.next(), 1.0]).collect();
        let sun: Vec<[f32; 4]> = (0..n).map(|_| [rng.next() * 0.5, rng.next() * 0.5, rng.next() * 0.5, rng.next() * 3.0]).collect();
        let geometry: Vec<[f32; 4]> = (0..n)
            .map(|_| {
                // Unit normals near +y, distances 2–12 m; a fifth of the pixels are not floor.
                let (a, b) = (rng.next() - 0.5, rng.next() - 0.5);
                let l = (a * a + 1.0 + b * b).sqrt();
                let t = if rng.next() < 0.2 { 0.0 } else { 2.0 + 10.0 * rng.next() };
                [a / l, 1.0 / l, b / l, t]
            })
            .collect();
        let params = DenoiseParams::new(radius);
        let gpu = pass.filter(&ctx, &params, [&image, &sun, &geometry]).unwrap();
        let cpu = reference(&params, w, h, &image, &sun, &geometry);
        let worst = gpu.iter().zip(&cpu).flat_map(|(g, c)| (0..4).map(move |k| ((g[k] - c[k]).abs() / c[k].abs().max(1e-3)) as f64)).fold(0.0, f64::max);
        eprintln!("radius {radius}: worst relative GPU–CPU difference {worst:.2e}");
        // f32 exp/pow on the GPU against f64 on the CPU.
        assert!(worst < 1e-3, "radius {radius}: {worst}");
    }
}

#[test]
fn the_filter_smooths_within_a_surface_and_keeps_edges() {
    let Some(ctx) = context() else { return };
    let (w, h) = (32usize, 32usize);
    let pass = DenoisePass::new(&ctx, w as u32, h as u32).unwrap();
    let mut rng = Rng(7);
    // Left half: sand at 10 m facing up, C = 1 ± 0.3 noise; right half: a rock
    // face at 6 m facing +x with C = 3. Radiance = sun term × C.
    let n = w * h;
    let mut image = vec![[0.0f32; 4]; n];
    let mut sun = vec![[0.0f32; 4]; n];
    let mut geometry = vec![[0.0f32; 4]; n];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let rock = x >= w / 2;
            let c = if rock { 3.0 } else { 1.0 + 0.6 * (rng.next() - 0.5) };
            sun[i] = [0.2, 0.3, 0.4, c];
            image[i] = [0.2 * c, 0.3 * c, 0.4 * c, 1.0];
            geometry[i] = if rock { [1.0, 0.0, 0.0, 6.0] } else { [0.0, 1.0, 0.0, 10.0] };
        }
    }
    let out = pass.filter(&ctx, &DenoiseParams::new(3), [&image, &sun, &geometry]).unwrap();
    let c_of = |img: &[[f32; 4]], i: usize| (img[i][1] / 0.3) as f64;
    let sand: Vec<usize> = (0..n).filter(|i| i % w < w / 2 - 1).collect();
    let std = |img: &[[f32; 4]]| {
        let v: Vec<f64> = sand.iter().map(|&i| c_of(img, i)).collect();
        let m = mean(&v);
        (v.iter().map(|c| (c - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (before, after) = (std(&image), std(&out));
    // Next to the edge on both sides the value stays its own surface's.
    let edge_rock = (0..h).map(|y| c_of(&out, y * w + w / 2)).fold(0.0f64, |a, c| a.max((c - 3.0).abs()));
    let edge_sand = (0..h).map(|y| c_of(&out, y * w + w / 2 - 1)).fold(0.0f64, f64::max);
    eprintln!("sand noise std {before:.3} → {after:.3}; rock edge worst |C − 3| {edge_rock:.2e}, sand next to the rock max C {edge_sand:.3}");
    assert!(after < 0.5 * before, "the filter must smooth within a surface");
    assert!(edge_rock < 1e-3, "rock pixels took sand values across the edge");
    assert!(edge_sand < 1.5, "sand pixels took rock values across the edge");
}

/// Looking straight down at a white floor 4 m below a 6 m/s sea (as the noise
/// bar of the issue: a still frame against a high-photon reference); the
/// default sea (120 m and 8 m cascades), so the floor in view is the near map's.
fn floor_view(extra: &[&str]) -> Vec<String> {
    let mut s = owned(&[
        "terrain.kind=flat", "terrain.depth_m=5", "water.surface.wind_mps=6", "sun.zenith_deg=20",
        "camera.position_m=[3,-1,2]", "camera.pitch_deg=-90", "camera.vfov_deg=60", "render.width=96", "render.height=96", "terrain.albedo=white",
        "caustics.volume=false", "caustics.map_resolution=512",
    ]);
    s.extend(owned(extra));
    s
}

fn luminance(r: &undersea_render::renderer::Renderer, sets: &[String]) -> Vec<f64> {
    r.render(&scene(sets)).unwrap().xyz.iter().map(|p| p[1] as f64).collect()
}

#[test]
fn floor_caustics_after_accumulation_are_within_the_noise_bound_of_a_dense_reference() {
    let Some(r) = renderer() else { return };
    // The dense reference: 4× the photons on a 4× finer map (texel 0.04 m, below the
    // pixels' 0.05 m). On the 512² map a 1024² grid's focused triangles are
    // sub-texel and snap to texels (docs/caustics.md), which is no reference.
    let reference = luminance(&r, &floor_view(&["caustics.photon_grid=1024", "caustics.denoise_radius_px=0", "caustics.map_resolution=2048"]));
    let mr = mean(&reference);
    let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max) / mean(v);
    let compare = |label: &str, img: &[f64]| {
        let rms = (img.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / img.len() as f64).sqrt() / mr;
        let contrast = peak(img) / peak(&reference);
        eprintln!("{label}: mean ratio {:.4}, pixel rms vs G=1024 {rms:.4} of the mean, peak/mean ratio to the reference {contrast:.3}", mean(img) / mr);
        assert!((mean(img) / mr - 1.0).abs() < 0.01, "{label}: the mean must not change");
        assert!((contrast - 1.0).abs() < 0.2, "{label}: filaments blurred or sharpened: {contrast}");
        rms
    };
    let raw = compare("G=256, 1 frame, no filter", &luminance(&r, &floor_view(&["caustics.photon_grid=256", "caustics.denoise_radius_px=0"])));
    let accumulated = compare("G=256, 8 frames", &luminance(&r, &floor_view(&["caustics.photon_grid=256", "render.still_frames=8", "caustics.denoise_radius_px=0"])));
    let denoised = compare("G=256, 8 frames + spatial r=1", &luminance(&r, &floor_view(&["caustics.photon_grid=256", "render.still_frames=8", "caustics.denoise_radius_px=1"])));
    // Stated bound 10% per pixel (measured 9.2% raw, 8.0% with the r = 1 filter: the
    // 512² map's 0.08 m texels cannot hold the net's finest filaments that the 2048²
    // reference resolves at 0.05 m pixels). The earlier 6% bound was measured against
    // a 1024² grid on the same 512² map, which shared the map's sub-texel aliasing;
    // the flux-level check against CPU light tracing is in crates/reference/tests/caustics.rs.
    assert!(raw < 0.10 && accumulated < 0.10 && denoised < 0.10, "{raw}, {accumulated}, {denoised}");
}

/// Looking up toward the sun through god rays from 8 m under a 6 m/s sea
/// (elevations 10°–50°; Snell's window starts at 41°).
fn god_ray_view(extra: &[&str]) -> Vec<String> {
    let mut s = owned(&[
        "terrain.kind=flat", "terrain.depth_m=60", "water.surface.wind_mps=6", "sun.zenith_deg=30",
        "camera.position_m=[0,-8,0]", "camera.pitch_deg=30", "camera.yaw_deg=0", "camera.vfov_deg=40", "render.width=64", "render.height=36",
        "caustics.volume_depth_m=32", "caustics.volume_slices=32",
    ]);
    s.extend(owned(extra));
    s
}

fn rms(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| ((x[1] - y[1]) as f64).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn accumulating_jittered_marches_converges_to_the_fine_march() {
    let Some(r) = renderer() else { return };
    let reference = r.render(&scene(&god_ray_view(&["render.march_steps=256"]))).unwrap().xyz;
    let no_shafts = r.render(&scene(&god_ray_view(&["render.march_steps=256", "caustics.volume=false"]))).unwrap().xyz;
    let single = r.render(&scene(&god_ray_view(&["render.march_steps=12"]))).unwrap().xyz;
    let accumulated = r.render(&scene(&god_ray_view(&["render.march_steps=12", "render.still_frames=16"]))).unwrap().xyz;
    // Errors relative to the god rays' own signal (volume caustics on − off).
    let signal = rms(&reference, &no_shafts);
    let (e1, e16) = (rms(&single, &reference) / signal, rms(&accumulated, &reference) / signal);
    eprintln!("12-step march vs 256 steps, rms relative to the shafts' rms signal {signal:.3e}: 1 frame {e1:.3}, 16 jittered frames {e16:.3}");
    // Measured 2026-12-21: 1 frame 0.666 (1.192 before a lone frame averaged the
    // shafts over sub-steps), 16 frames 0.349 (accumulation has no sub-steps);
    // with the camera-centred window's broader shafts (every cascade) 0.403 and
    // 0.264 against a signal of 0.221. Accumulation must beat a lone frame
    // even with its sub-steps, and come within 30% of the shafts' signal.
    assert!(e16 < 0.75 * e1 && e16 < 0.3, "accumulation must approach the fine march: {e16} vs {e1}");
}

#[test]
fn a_turning_camera_reprojects_its_history() {
    let Some(ctx) = context() else { return };
    // 8 frames at yaw 0° (toward the sun), then turned by 4°: the accumulated frame must be
    // the turned view (as rendered afresh), not a ghost of the old one.
    let view = |yaw: f64| scene(&god_ray_view(&[&format!("camera.yaw_deg={yaw}"), "render.temporal_frames=8"]));
    let mut session = RenderSession::new(ctx.clone(), &view(0.0)).unwrap();
    let mut old = Vec::new();
    for _ in 0..8 {
        old = session.render().unwrap().xyz;
    }
    session.set_scene(&view(4.0)).unwrap();
    let turned = session.render().unwrap().xyz;
    assert_eq!(session.history_frames(), 9, "a camera move must keep the history");
    // The turned view accumulated afresh over 9 frames.
    let mut fresh_session = RenderSession::new(ctx.clone(), &view(4.0)).unwrap();
    let mut fresh = Vec::new();
    for _ in 0..9 {
        fresh = fresh_session.render().unwrap().xyz;
    }
    // The central half of the columns: seen in both views (the turn uncovers ~4 columns at one side).
    let centre = |img: &[[f32; 3]]| -> Vec<[f32; 3]> { img.iter().enumerate().filter(|(i, _)| (16..48).contains(&(i % 64))).map(|(_, p)| *p).collect() };
    let (e_turned, e_old) = (rms(&centre(&turned), &centre(&fresh)), rms(&centre(&old), &centre(&fresh)));
    eprintln!("after turning 4°: rms to the fresh view {e_turned:.3e} (the unturned image differs by {e_old:.3e}); whole image {:.3e} vs {:.3e}", rms(&turned, &fresh), rms(&old, &fresh));
    // Resampling an aliased 64×36 history by a non-integer shift costs some of it;
    // the exact shift is tested on synthetic input below.
    assert!(e_turned < 0.5 * e_old, "history not reprojected: {e_turned} vs {e_old}");
}

#[test]
fn moving_caustics_are_not_smeared_by_the_history() {
    let Some(ctx) = context() else { return };
    // 12 frames at 30 fps of a floor under moving waves with 8 frames of
    // history: the accumulated frame must stay closer to the current frame
    // (rendered afresh) than the plain average of the last 8 frames is — what
    // accumulation without the neighbourhood clamp converges to.
    let at = |t: f64, history: u32| scene(&floor_view(&[&format!("render.time_s={t}"), &format!("render.temporal_frames={history}")]));
    let mut session = RenderSession::new(ctx.clone(), &at(0.0, 8)).unwrap();
    let mut singles = Vec::new();
    let mut accumulated = Vec::new();
    for i in 0..12 {
        let t = i as f64 / 30.0;
        session.set_scene(&at(t, 8)).unwrap();
        accumulated = session.render().unwrap().xyz;
        singles.push(RenderSession::new(ctx.clone(), &at(t, 1)).unwrap().render().unwrap().xyz);
    }
    let current = singles.last().unwrap();
    let last8 = &singles[singles.len() - 8..];
    let plain: Vec<[f32; 3]> = (0..current.len()).map(|i| std::array::from_fn(|k| last8.iter().map(|img| img[i][k]).sum::<f32>() / 8.0)).collect();
    let (e_hist, e_plain) = (rms(&accumulated, current), rms(&plain, current));
    eprintln!("moving caustics: rms to the current frame, clamped history {e_hist:.4}, plain 8-frame average {e_plain:.4}");
    // Through the 120 m cascade the clamped history was 0.47 of the plain
    // average (docs/caustics.md); through the 8 m light patch (waves down to
    // 6 cm, a pattern that decorrelates within a few frames) 0.70; through
    // the near map of the whole sea with the sharper footprint prefilter
    // 0.83 (8.42 vs 10.16): still closer to the current frame than averaging,
    // but the 3×3 min/max clamp lets more of the old pattern through as the
    // pattern sharpens — a regression kept in view (issue 15; variance
    // clipping at 1.25 σ gave 0.78 but blurred the filaments of still frames
    // and broke the exact reprojection) and bounded here.
    assert!(e_hist < 0.9 * e_plain, "the history smears moving caustics: {e_hist} vs {e_plain}");
}

#[test]
fn tessellated_beams_approach_a_fine_grid_and_keep_the_flux() {
    let Some(r) = renderer() else { return };
    // The slice at 12 m (near the focal depth of a 6 m/s sea) from a coarse
    // 64² beam grid without and with tessellation, against a 256² grid (the
    // periodic slices alone: no camera-centred window).
    let slice = |grid: u32, tess: u32| {
        let mut s = owned(&[
            "terrain.kind=flat", "terrain.depth_m=40", "water.surface.wind_mps=6", "water.surface.patch_m=40", "water.surface.resolution=128", "sun.zenith_deg=20",
            "caustics.volume_slices=8", "caustics.volume_depth_m=16", "caustics.volume_map_resolution=512", "caustics.volume_window_m=0",
            "camera.position_m=[20,-12,20]", "render.width=1280", "render.height=720",
        ]);
        s.push(format!("caustics.volume_photon_grid={grid}"));
        s.push(format!("caustics.volume_tessellation={tess}"));
        r.caustics_volume_slice(&scene(&s), 5).unwrap().unwrap()
    };
    let fine = slice(256, 1);
    let coarse = slice(64, 1);
    let tess = slice(64, 4);
    // Compared on 8×8-texel blocks (0.6 m, a coarse beam's width): the focal
    // peaks of single texels would otherwise dominate the difference.
    let blocks = |a: &[f32]| -> Vec<f64> {
        let (n, b) = (512usize, 8usize);
        (0..(n / b) * (n / b)).map(|k| { let (bx, bz) = (k % (n / b), k / (n / b)); (0..b * b).map(|j| a[(bz * b + j / b) * n + bx * b + j % b] as f64).sum::<f64>() / (b * b) as f64 }).collect()
    };
    let fine_blocks = blocks(&fine);
    let rms = |a: &[f32]| { let v = blocks(a); (v.iter().zip(&fine_blocks).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / v.len() as f64).sqrt() };
    let m = |a: &[f32]| a.iter().map(|v| *v as f64).sum::<f64>() / a.len() as f64;
    eprintln!("slice at 12 m: mean C fine {:.4}, coarse {:.4}, tessellated {:.4}; rms to fine: coarse {:.4}, tessellated {:.4}", m(&fine), m(&coarse), m(&tess), rms(&coarse), rms(&tess));
    for v in [&fine, &coarse, &tess] {
        assert!((m(v) - 1.0).abs() < 0.02, "flux per slice must be conserved: mean {}", m(v));
    }
    assert!(rms(&tess) < 0.7 * rms(&coarse), "tessellation must bring the coarse beams toward the fine grid");
}

#[test]
fn the_history_follows_a_moving_camera_exactly() {
    let Some(ctx) = context() else { return };
    use undersea_world::camera_basis;
    use undersea_render::passes::surface_mesh::clip_from_world;
    use undersea_render::passes::temporal::TemporalPass;
    // A wall of texture 10 m ahead; the camera moves sideways by exactly 3
    // pixel widths at that distance, so the history must be shifted by 3 pixels.
    let (w, h) = (48usize, 32usize);
    let vfov = 40f64.to_radians();
    let basis = camera_basis(0.0, 0.0); // looking along +x, right = +z
    let pixel_m = 10.0 * 2.0 * (vfov / 2.0).tan() / h as f64;
    let prev_pos = [0.0, -5.0, 0.0];
    let pos = [0.0, -5.0, 3.0 * pixel_m];
    let aspect = w as f64 / h as f64;
    let prev_clip = clip_from_world(prev_pos, basis, vfov, aspect, 0.05, 5000.0);
    let texture = |x: i64, y: i64| -> f32 { (((x * 7919 + y * 104_729) % 97) as f32) / 97.0 + 0.5 };
    let mut rng = Rng(3);
    let (mut history, mut current, mut points) = (Vec::new(), Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            // The wall point seen by pixel (x, y) now, and its value; the
            // previous camera saw it 3 pixels further right.
            let ndc = [((x as f64 + 0.5) / w as f64) * 2.0 - 1.0, 1.0 - ((y as f64 + 0.5) / h as f64) * 2.0];
            let t = (vfov / 2.0).tan();
            let p = [pos[0] + 10.0, pos[1] + ndc[1] * t * 10.0, pos[2] + ndc[0] * t * aspect * 10.0];
            points.push([p[0] as f32, p[1] as f32, p[2] as f32, 1.0]);
            let v = texture(x as i64, y as i64);
            current.push([v + 0.2 * (rng.next() - 0.5), v, v, 1.0]);
            history.push([texture(x as i64 - 3, y as i64), 0.0, 0.0, 1.0]);
        }
    }
    let mut pass = TemporalPass::new(&ctx, w as u32, h as u32).unwrap();
    let out = pass.run(&ctx, 0.125, prev_clip, &history, &current, &points).unwrap();
    // Away from the 3 uncovered columns at the right: out = h + (c − h)/8 with h the true
    // value clamped to the 3×3 range of the current frame (CPU reference).
    let mut worst = 0.0f32;
    for y in 0..h {
        for x in 0..w - 4 {
            let i = y * w + x;
            let (mut lo, mut hi) = (f32::MAX, f32::MIN);
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (qx, qy) = ((x as i64 + dx).clamp(0, w as i64 - 1) as usize, (y as i64 + dy).clamp(0, h as i64 - 1) as usize);
                    lo = lo.min(current[qy * w + qx][0]);
                    hi = hi.max(current[qy * w + qx][0]);
                }
            }
            let v = texture(x as i64, y as i64).clamp(lo, hi);
            let expect = v + 0.125 * (current[i][0] - v);
            worst = worst.max((out[i][0] - expect).abs());
        }
    }
    eprintln!("camera moved 3 px: worst |out − expected| {worst:.2e}");
    assert!(worst < 1e-3, "the history was not reprojected by 3 pixels: {worst}");
}
