//! The GPU tone mapping of the viewer against its CPU reference (tonemap.rs).

mod common;
use common::context;
use undersea_render::passes::display::DisplayPass;

#[test]
fn gpu_tone_mapping_equals_the_cpu_reference() {
    let Some(ctx) = context() else { return };
    let (w, h) = (33u32, 17u32);
    // XYZ over five decades around the exposure's mid-grey, and negative/zero values.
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
    let pass = DisplayPass::new(&ctx, w, h).unwrap();
    for ev in [10.0, 12.5, 15.0] {
        pass.prepare(&ctx, ev);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        pass.encode(&ctx, &mut enc, &tex, None);
        ctx.queue.submit([enc.finish()]);
        let gpu = pass.read(&ctx).unwrap();
        let cpu = undersea_world::tonemap::xyz_to_srgb8(&xyz.iter().map(|p| [p[0], p[1], p[2]]).collect::<Vec<_>>(), ev);
        let worst = gpu.iter().zip(&cpu).flat_map(|(g, c)| (0..3).map(move |k| (g[k] as i32 - c[k] as i32).abs())).max().unwrap();
        eprintln!("EV {ev}: worst GPU–CPU difference {worst} of 255");
        assert!(worst <= 1, "EV {ev}: {worst}");
        assert!(gpu.iter().all(|p| p[3] == 255));
    }
}
