//! The GPU tone mapping of the viewer against its CPU reference (tonemap.rs).

mod common;
use common::context;
use undersea_render::passes::display::DisplayPass;
use undersea_scene::scene::Tonemap;
use undersea_world::tonemap::Display;

#[test]
fn gpu_tone_mapping_equals_the_cpu_reference() {
    let Some(ctx) = context() else { return };
    let (w, h) = (33u32, 17u32);
    // XYZ over five decades around the exposure's mid-grey (many outside the sRGB gamut), and zero.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let xyz: Vec<[f32; 4]> = (0..w * h)
        .map(|i| {
            if i == 0 {
                return [0.0, 0.0, 0.0, 1.0];
            }
            let y = 10f64.powf(-3.0 + 5.0 * next());
            [(y * (0.5 + next())) as f32, y as f32, (y * (0.3 + 1.5 * next())) as f32, 1.0]
        })
        .collect();
    let tex = undersea_render::passes::layout::upload_rgba32f(&ctx, "xyz", w, h, &xyz);
    let mut pass = DisplayPass::new(&ctx, w, h).unwrap();
    let plain: Vec<[f32; 3]> = xyz.iter().map(|p| [p[0], p[1], p[2]]).collect();
    for tonemap in Tonemap::ALL {
        // Manual exposures, then the meter (with a compensation).
        for (ev, auto) in [(10.0, false), (12.5, false), (15.0, false), (0.0, true)] {
            let mut render = undersea_scene::scene::Render { tonemap, exposure_ev: ev, auto_exposure: auto, ..Default::default() };
            if auto {
                render.exposure_compensation_ev = 1.5;
            }
            pass.prepare(&ctx, &render, None);
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            pass.encode(&ctx, &mut enc, &tex, None);
            ctx.queue.submit([enc.finish()]);
            let gpu = pass.read(&ctx).unwrap();
            let display = Display::for_image(&render, &plain);
            if auto {
                let gpu_ev = pass.read_exposure_ev(&ctx).unwrap();
                assert!((gpu_ev - display.exposure_ev).abs() < 1e-3, "metered EV: GPU {gpu_ev}, CPU {}", display.exposure_ev);
            }
            let cpu = undersea_world::tonemap::xyz_to_srgb8(&plain, &display);
            let worst = gpu.iter().zip(&cpu).flat_map(|(g, c)| (0..3).map(move |k| (g[k] as i32 - c[k] as i32).abs())).max().unwrap();
            eprintln!("{tonemap:?} EV {ev} auto {auto}: worst GPU–CPU difference {worst} of 255");
            assert!(worst <= 1, "{tonemap:?} EV {ev} auto {auto}: {worst}");
            assert!(gpu.iter().all(|p| p[3] == 255));
        }
    }
}

#[test]
fn the_gpu_exposure_adapts_like_the_cpu_reference() {
    let Some(ctx) = context() else { return };
    let (w, h) = (8u32, 4u32);
    // A uniform field, then one 16× (4 stops) brighter; frames 1/30 s apart, τ = 0.2 s.
    let field = |y: f32| undersea_render::passes::layout::upload_rgba32f(&ctx, "xyz", w, h, &vec![[y, y, y, 1.0]; (w * h) as usize]);
    let (dark, bright) = (field(1e-3), field(16e-3));
    let render = undersea_scene::scene::Render { auto_exposure: true, exposure_adaptation_s: 0.2, ..Default::default() };
    let mut pass = DisplayPass::new(&ctx, w, h).unwrap();
    let mut frame = |tex: &wgpu::Texture, dt: Option<f64>| {
        pass.prepare(&ctx, &render, dt);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        pass.encode(&ctx, &mut enc, tex, None);
        ctx.queue.submit([enc.finish()]);
        pass.read_exposure_ev(&ctx).unwrap()
    };
    let plain = |y: f32| vec![[y; 3]; (w * h) as usize];
    // Even with a dt, the first metered frame jumps (nothing to adapt from).
    let mut gpu = frame(&dark, Some(1.0 / 30.0));
    let mut cpu = Display::for_image(&render, &plain(1e-3)).exposure_ev;
    assert!((gpu - cpu).abs() < 1e-3, "first frame: GPU {gpu}, CPU {cpu}");
    let start = cpu;
    for k in 1..=12 {
        gpu = frame(&bright, Some(1.0 / 30.0));
        cpu = Display::for_frame(&render, &plain(16e-3), Some(cpu), 1.0 / 30.0).exposure_ev;
        assert!((gpu - cpu).abs() < 1e-3, "frame {k}: GPU {gpu}, CPU {cpu}");
    }
    // 12 frames = 0.4 s = 2τ: 1 − e^(−2) of the 4 stops.
    assert!(((gpu - start) / 4.0 - (1.0 - (-2.0f64).exp())).abs() < 1e-3, "{gpu} from {start}");
    // A still (no dt) meters at once.
    gpu = frame(&bright, None);
    assert!((gpu - start - 4.0).abs() < 1e-3, "{gpu}");
}

/// CIELAB (D65 white) of an 8-bit sRGB pixel.
fn lab(p: [u8; 3]) -> [f64; 3] {
    use undersea_optics::colour::{lab_from_xyz, mul3, xyz_from_linear_srgb_matrix};
    let decode = |c: u8| {
        let v = c as f64 / 255.0;
        if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
    };
    let m = xyz_from_linear_srgb_matrix();
    lab_from_xyz(mul3(&m, p.map(decode)), mul3(&m, [1.0; 3]))
}

#[test]
fn the_default_scene_highlights_go_toward_white_and_the_dim_water_keeps_its_hue() {
    let Some(ctx) = context() else { return };
    let sets = ["render.width=160", "render.height=90", "caustics.photon_grid=64", "caustics.map_resolution=128", "caustics.volume_slices=4", "caustics.volume_photon_grid=32", "caustics.volume_map_resolution=64"];
    let scene = common::scene(&sets);
    assert_eq!(scene.render.tonemap, Tonemap::Agx, "the default transform");
    let img = undersea_render::renderer::RenderSession::new(ctx, &scene).unwrap().render_still().unwrap();
    let (w, h) = (img.width as usize, img.height as usize);
    let shown = |t: Tonemap| -> Vec<[f64; 3]> {
        let render = undersea_scene::scene::Render { tonemap: t, ..scene.render.clone() };
        undersea_world::tonemap::to_srgb8(&img.xyz, &render).into_iter().map(lab).collect()
    };
    let chroma = |l: &[f64; 3]| l[1].hypot(l[2]);
    // The brightest 2% of pixels (by the scene's luminance): their mean chroma C*ab.
    let mut order: Vec<usize> = (0..w * h).collect();
    order.sort_by(|&a, &b| img.xyz[b][1].total_cmp(&img.xyz[a][1]));
    let top = &order[..(w * h) / 50];
    // The lower half (the dim water and floor): the hue of the mean (a*, b*).
    let lower_hue = |l: &[[f64; 3]]| {
        let (a, b) = l[w * h / 2..].iter().fold((0.0, 0.0), |s, p| (s.0 + p[1], s.1 + p[2]));
        b.atan2(a).to_degrees()
    };
    let old = shown(Tonemap::AcesFitted);
    let mut results = Vec::new();
    for t in Tonemap::ALL {
        let l = shown(t);
        let top_chroma = top.iter().map(|&i| chroma(&l[i])).sum::<f64>() / top.len() as f64;
        let dh = (lower_hue(&l) - lower_hue(&old) + 540.0) % 360.0 - 180.0;
        let lower_chroma = l[w * h / 2..].iter().map(chroma).sum::<f64>() / (w * h - w * h / 2) as f64;
        eprintln!("{t:?}: brightest 2% mean C*ab {top_chroma:.1}, lower half mean C*ab {lower_chroma:.1}, hue {:.1}° (aces-fitted {:.1}°, Δ {dh:.1}°)", lower_hue(&l), lower_hue(&old));
        results.push((t, top_chroma, dh));
    }
    // The default transform: highlights at C*ab 25 or less (a pale tint; the
    // per-channel curve's saturated cyan is about 50), the water's hue within 5°.
    let (_, c, dh) = results.iter().find(|r| r.0 == Tonemap::Agx).copied().unwrap();
    assert!(c < 25.0, "the window's highlights keep chroma {c:.1}");
    assert!(dh.abs() < 5.0, "the dim water's hue moved {dh:.1}°");
    let (_, c_old, _) = results.iter().find(|r| r.0 == Tonemap::AcesFitted).copied().unwrap();
    assert!(c_old > c + 10.0, "the old curve's highlights ({c_old:.1}) should be the saturated ones");
}

/// The present pass (the web page's canvas) shows the display pass's image texel for
/// texel in a Bgra8Unorm target (the canvas format a copy cannot reach) and in Rgba8Unorm.
#[test]
fn present_pass_copies_the_display_image_texel_for_texel() {
    use undersea_render::passes::present::{presentable, PresentPass};
    let Some(ctx) = context() else { return };
    let (w, h) = (37u32, 19u32);
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let xyz: Vec<[f32; 4]> = (0..w * h)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let y = 10f64.powf(-2.0 + 3.0 * ((state >> 11) as f64 / (1u64 << 53) as f64));
            [(0.9 * y) as f32, y as f32, (1.2 * y) as f32, 1.0]
        })
        .collect();
    let tex = undersea_render::passes::layout::upload_rgba32f(&ctx, "xyz", w, h, &xyz);
    let mut display = DisplayPass::new(&ctx, w, h).unwrap();
    display.prepare(&ctx, &undersea_scene::scene::Render { exposure_ev: 11.0, ..Default::default() }, None);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    display.encode(&ctx, &mut enc, &tex, None);
    ctx.queue.submit([enc.finish()]);
    let shown = display.read(&ctx).unwrap();
    assert!(shown.iter().any(|p| p[0] != shown[0][0]), "a varied image");
    assert!(!presentable(wgpu::TextureFormat::Bgra8UnormSrgb), "an sRGB target would encode twice");
    for (format, swap) in [(wgpu::TextureFormat::Bgra8Unorm, true), (wgpu::TextureFormat::Rgba8Unorm, false)] {
        let present = PresentPass::new(&ctx, format).unwrap();
        let target = ctx.create_texture(&wgpu::TextureDescriptor { label: Some("canvas"), size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 }, mip_level_count: 1, sample_count: 1, dimension: wgpu::TextureDimension::D2, format, usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC, view_formats: &[] });
        let view = ctx.create_view(&target, &Default::default());
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        present.encode(&ctx, &mut enc, display.output(), &view);
        ctx.queue.submit([enc.finish()]);
        let got = undersea_render::readback::read_rgba8_texture(&ctx, &target).unwrap();
        for (i, (g, s)) in got.iter().zip(&shown).enumerate() {
            let g = if swap { [g[2], g[1], g[0], g[3]] } else { *g };
            assert_eq!(g, *s, "{format:?}: texel {i} ({}, {})", i as u32 % w, i as u32 / w);
        }
    }
    // A preview (the image at half the target's size) fills the target, each texel 2 × 2.
    let present = PresentPass::new(&ctx, wgpu::TextureFormat::Rgba8Unorm).unwrap();
    let target = ctx.create_texture(&wgpu::TextureDescriptor { label: Some("canvas 2x"), size: wgpu::Extent3d { width: 2 * w, height: 2 * h, depth_or_array_layers: 1 }, mip_level_count: 1, sample_count: 1, dimension: wgpu::TextureDimension::D2, format: wgpu::TextureFormat::Rgba8Unorm, usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC, view_formats: &[] });
    let view = ctx.create_view(&target, &Default::default());
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    present.encode(&ctx, &mut enc, display.output(), &view);
    ctx.queue.submit([enc.finish()]);
    let got = undersea_render::readback::read_rgba8_texture(&ctx, &target).unwrap();
    for (i, g) in got.iter().enumerate() {
        let (x, y) = (i as u32 % (2 * w), i as u32 / (2 * w));
        assert_eq!(*g, shown[((y / 2) * w + x / 2) as usize], "2x: pixel ({x}, {y})");
    }
}
