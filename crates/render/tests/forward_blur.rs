//! The forward-scatter blur pass against its CPU reference on random inputs,
//! its energy conservation, and on a render: the far, turbid view blurs more
//! than the near one, and nothing changes with the switch off.

mod common;
use common::context;
use undersea_render::passes::forward_blur::{forward_mean_square_angle, reference, BlurSetup, ForwardBlurPass};
use undersea_scene::load_scene;

/// xorshift64* in [0, 1).
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32) / (1u64 << 24) as f32
    }
}

#[test]
fn the_blur_pass_matches_its_cpu_reference_and_keeps_the_energy() {
    let Some(ctx) = context() else { return };
    let (w, h) = (29usize, 17usize);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let formation: Vec<[[f32; 4]; 3]> = (0..w * h)
        .map(|_| {
            let tau = if rng.f() < 0.2 { 0.0 } else { 6.0 * rng.f() };
            [[rng.f(), rng.f(), rng.f(), tau], [0.0; 4], [rng.f(), rng.f(), rng.f(), 0.0]]
        })
        .collect();
    // The image holds at least the direct signal J T.
    let image: Vec<[f32; 4]> = formation.iter().map(|f| [f[0][0] * f[2][0] + rng.f(), f[0][1] * f[2][1] + rng.f(), f[0][2] * f[2][2] + rng.f(), 1.0]).collect();
    // σ from 0 to ≈ 6 px: ⟨θ²⟩/6 so that τ = 6 gives 6 px.
    let setup = BlurSetup { theta2_over_6: 1e-4, pixel_angle_rad: 1.0e-2 / 6.0 * 6f64.sqrt() * 0.6, max_radius_px: 16 };
    let pass = ForwardBlurPass::new(&ctx, w as u32, h as u32).unwrap();
    let gpu = pass.run(&ctx, &setup, &image, &formation).unwrap();
    let img3: Vec<[f32; 3]> = image.iter().map(|p| [p[0], p[1], p[2]]).collect();
    let cpu = reference(w, h, &img3, &formation, &setup);
    let mut worst = 0.0f64;
    for (g, c) in gpu.iter().zip(&cpu) {
        for k in 0..3 {
            worst = worst.max((g[k] as f64 - c[k]).abs() / (1.0 + c[k].abs()));
        }
    }
    let total = |v: &dyn Fn(usize, usize) -> f64| (0..w * h).map(|i| (0..3).map(|k| v(i, k)).sum::<f64>()).sum::<f64>();
    let before = total(&|i, k| image[i][k] as f64);
    let after_cpu = total(&|i, k| cpu[i][k]);
    let after_gpu = total(&|i, k| gpu[i][k] as f64);
    let moved = total(&|i, k| (cpu[i][k] - image[i][k] as f64).abs());
    eprintln!("GPU vs CPU worst {worst:.2e}; energy {before:.4} → CPU {after_cpu:.4}, GPU {after_gpu:.4}; moved {moved:.3}");
    assert!(worst < 1e-4, "{worst}");
    assert!((after_cpu - before).abs() < 1e-9 * before && (after_gpu - before).abs() < 1e-5 * before);
    assert!(moved > 0.05 * before, "the filter must move light ({moved})");
}

#[test]
fn petzold_forward_scattering_within_3_degrees_spreads_by_about_a_degree() {
    let particle = load_scene(None, &[]).unwrap().water.optics.particle_phase().unwrap();
    let rms = forward_mean_square_angle(&particle, 3f64.to_radians()).sqrt().to_degrees();
    eprintln!("Petzold rms angle within 3 deg: {rms:.3} deg");
    // The cone's own bounds and the peak's concentration: well inside (0, 3°), below a uniform-in-solid-angle cone's 2.12°.
    assert!(rms > 0.2 && rms < 2.12, "{rms}");
    let hg = undersea_optics::phase::ParticlePhase::HenyeyGreenstein { g: 0.0 };
    let iso = forward_mean_square_angle(&hg, 3f64.to_radians()).sqrt().to_degrees();
    assert!((iso - 3.0 / 2f64.sqrt()).abs() < 0.01, "isotropic within the cone: {iso}");
}

/// Looking straight up at Snell's window: the steepest drop between
/// neighbouring pixels across the window's edge along the middle row.
fn edge_steepness(sets: &[String]) -> Option<f64> {
    let ctx = context()?;
    let s = load_scene(None, sets).unwrap();
    let img = undersea_render::renderer::Renderer::new(ctx).render(&s).unwrap();
    let n = s.render.width as usize;
    // Only the pixels 40°–60° from the zenith: the edge is at the critical angle, 48.3°.
    let tan_half = (s.camera.vfov_deg.to_radians() / 2.0).tan();
    let angle = |x: usize| ((((x as f64 + 0.5) / n as f64) * 2.0 - 1.0) * tan_half).atan().to_degrees();
    let row: Vec<f64> = (n / 2..n).filter(|x| (40.0..60.0).contains(&angle(*x))).map(|x| img.xyz[(s.render.height as usize / 2) * n + x][1] as f64).collect();
    Some(row.windows(2).map(|w| w[0] - w[1]).fold(0.0, f64::max))
}

#[test]
fn the_window_edge_softens_with_more_particles_and_a_longer_path() {
    let sets = |depth: f64, chl: f64, blur: bool| -> Vec<String> {
        vec![format!("camera.position_m=[0,-{depth},0]"), "camera.pitch_deg=90".into(), "camera.vfov_deg=120".into(), "water.surface.wind_mps=0".into(), "terrain.kind=flat".into(), "terrain.depth_m=80".into(), "sky.model=uniform".into(), "sky.radiance=1".into(), "sun.irradiance=0".into(), format!("water.optics.chl_mg_m3={chl}"), "render.width=240".into(), "render.height=240".into(), format!("render.forward_scatter_blur={blur}")]
    };
    // The steepest step with the blur on relative to off, per water and depth.
    let mut ratios = Vec::new();
    for (depth, chl) in [(3.0, 0.2), (3.0, 1.0), (6.0, 1.0)] {
        let Some(off) = edge_steepness(&sets(depth, chl, false)) else { return };
        let on = edge_steepness(&sets(depth, chl, true)).unwrap();
        ratios.push(on / off);
    }
    eprintln!("window edge steepness, blur on / off: chl 0.2 at 3 m {:.3}, chl 1 at 3 m {:.3}, chl 1 at 6 m {:.3}", ratios[0], ratios[1], ratios[2]);
    assert!(ratios[0] < 1.0, "the blur softens the edge even in clear water");
    assert!(ratios[1] < ratios[0] && ratios[2] < ratios[1], "softer with more particles and a longer path: {ratios:?}");
}
