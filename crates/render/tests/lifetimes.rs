//! The three lifetimes of GPU objects (docs/architecture.md): a camera move
//! creates nothing on the GPU; a sun-angle or chlorophyll change rebuilds the
//! items that depend on it and takes over the rest, and the image is the same
//! as a fresh session's.

mod common;

use common::{context, fresh_context, scene};
use undersea_render::renderer::RenderSession;

fn sets(extra: &[&str]) -> Vec<String> {
    ["render.width=40", "render.height=24", "caustics.photon_grid=32", "caustics.map_resolution=64", "caustics.volume_slices=2", "caustics.volume_map_resolution=32", "caustics.volume_photon_grid=16", "render.still_frames=1"]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
}

fn load(extra: &[&str]) -> undersea_scene::Scene {
    let s = sets(extra);
    scene(&s.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn a_camera_move_creates_no_gpu_objects() {
    let Some(ctx) = fresh_context() else { return };
    let mut s = load(&[]);
    let mut session = RenderSession::new(ctx.clone(), &s).unwrap();
    // Two frames warm every cache (bind groups are made on first use).
    session.advance().unwrap();
    session.advance().unwrap();
    let before = ctx.created();
    for k in 0..3 {
        s.camera.yaw_deg += 7.0;
        s.camera.position_m[0] += 0.5;
        s.camera.pitch_deg -= 2.0;
        s.render.time_s += 0.1 * k as f64;
        session.set_scene(&s).unwrap();
        session.advance().unwrap();
    }
    let made = ctx.created().since(&before);
    assert_eq!(made.total(), 0, "a camera move and three frames created GPU objects: {made:?}");
}

#[test]
fn a_scene_change_rebuilds_only_what_depends_on_it_and_renders_as_a_fresh_session() {
    let Some(ctx) = fresh_context() else { return };
    let base = load(&[]);
    // (change, items that must be taken over)
    let cases: [(&[&str], &[&str]); 2] = [
        (&["sun.zenith_deg=50"], &["ocean spectrum and FFT", "heightmap", "objects", "surface mesh", "caustics", "passes (pipelines, images)"]),
        (&["water.optics.chl_mg_m3=2"], &["ocean spectrum and FFT", "heightmap", "objects", "surface mesh", "caustics", "passes (pipelines, images)"]),
    ];
    for (change, reused) in cases {
        let mut session = RenderSession::new(ctx.clone(), &base).unwrap();
        session.render_still().unwrap();
        let changed = load(change);
        let before = ctx.created();
        session.set_scene(&changed).unwrap();
        let made = ctx.created().since(&before);
        let report: Vec<String> = session.last_rebuild().iter().map(|r| format!("{} {} {:.1} ms", r.item, if r.reused { "kept" } else { "made" }, r.ms)).collect();
        eprintln!("{change:?}: {report:?}; created {made:?}");
        for item in reused {
            let r = session.last_rebuild().iter().find(|r| r.item == *item).unwrap_or_else(|| panic!("{item} missing from {report:?}"));
            assert!(r.reused, "{change:?}: {item} was rebuilt ({report:?})");
        }
        assert_eq!(made.pipelines, 0, "{change:?}: pipelines were rebuilt: {made:?}");
        let kept = session.render_still().unwrap();
        let fresh = RenderSession::new(ctx.clone(), &changed).unwrap().render_still().unwrap();
        assert!(kept.xyz.iter().zip(&fresh.xyz).all(|(a, b)| a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits())), "{change:?}: the reused session's image differs from a fresh one");
        // And the change changed the image.
        let old = RenderSession::new(ctx.clone(), &base).unwrap().render_still().unwrap();
        assert!(kept.xyz.iter().zip(&old.xyz).any(|(a, b)| a != b), "{change:?} changed nothing");
    }
}

#[test]
fn the_water_shader_compiles_once_per_device_not_once_per_session() {
    // A batch builds a session per item and `Renderer::render` one per call; the
    // water pipeline (seconds to compile on lavapipe) is the device's, made once.
    let Some(ctx) = fresh_context() else { return };
    let before = ctx.created();
    let first = RenderSession::new(ctx.clone(), &load(&[])).unwrap();
    let made_first = ctx.created().since(&before);
    let before = ctx.created();
    let mut second = RenderSession::new(ctx.clone(), &load(&["water.optics.chl_mg_m3=2", "render.width=48"])).unwrap();
    let made_second = ctx.created().since(&before);
    assert_eq!(made_second.pipelines, made_first.pipelines - 1, "the second session compiled the water pipeline again: first {made_first:?}, second {made_second:?}");
    // The shared pipeline renders the second scene as a session on a device of its own does.
    let shared = second.render_still().unwrap();
    let Some(own) = fresh_context() else { return };
    let alone = RenderSession::new(own, &load(&["water.optics.chl_mg_m3=2", "render.width=48"])).unwrap().render_still().unwrap();
    assert_eq!(shared.width, 48);
    assert!(shared.xyz.iter().zip(&alone.xyz).all(|(a, b)| a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits())), "the shared pipeline's image differs");
    drop(first);
}

#[test]
fn a_size_change_rebuilds_the_passes() {
    let Some(ctx) = context() else { return };
    let mut session = RenderSession::new(ctx.clone(), &load(&[])).unwrap();
    session.render_still().unwrap();
    let bigger = load(&["render.width=48"]);
    session.set_scene(&bigger).unwrap();
    let mesh = session.last_rebuild().iter().find(|r| r.item == "surface mesh").unwrap();
    let passes = session.last_rebuild().iter().find(|r| r.item == "passes (pipelines, images)").unwrap();
    assert!(!mesh.reused && !passes.reused);
    let out = session.render_still().unwrap();
    assert_eq!((out.width, out.height, out.xyz.len()), (48, 24, 48 * 24));
}

#[test]
fn frames_do_not_wait_for_their_timings_and_the_timings_arrive_later() {
    let Some(ctx) = context() else { return };
    let mut session = RenderSession::new(ctx.clone(), &load(&[])).unwrap();
    // A still waits for its image, so its own frame's timings are there.
    let still = session.render_still().unwrap();
    if !ctx.timestamps {
        assert!(still.pass_ms.is_empty());
        return;
    }
    let names: Vec<&str> = still.pass_ms.iter().map(|p| p.0).collect();
    assert!(names.contains(&"water") && names.contains(&"ocean_fft"), "scopes of a still: {names:?}");
    assert!(still.pass_ms.iter().all(|p| p.1.is_finite() && p.1 >= 0.0));
    // Running frames return whatever has finished; after a wait the newest
    // frame's timings are collected and no frame was left untimed for good.
    for _ in 0..6 {
        let t = session.advance().unwrap();
        assert!(t.iter().all(|p| p.1.is_finite() && p.1 >= 0.0));
    }
    ctx.wait().unwrap();
    let after = session.advance().unwrap();
    assert!(!after.is_empty(), "no timings after the device was idle");
}

#[test]
fn reading_a_missing_mip_level_is_an_error_not_a_panic() {
    let Some(ctx) = context() else { return };
    let mut session = RenderSession::new(ctx.clone(), &load(&[])).unwrap();
    session.step_caustics().unwrap();
    assert!(session.read_caustics_map(0).unwrap().is_some());
    let err = session.read_caustics_map(40).unwrap_err().to_string();
    assert!(err.contains("mip level 40") && err.contains("allowed"), "{err}");
}

#[test]
fn readbacks_from_several_threads_on_one_device_all_arrive() {
    // One device serves several threads (the test binaries share one; so can an
    // application's): a thread's wait can return while another thread's poll is
    // still running its mapping callback. Each read must still get its bytes.
    let Some(ctx) = fresh_context() else { return };
    let threads: Vec<_> = (0..4u32)
        .map(|t| {
            let ctx = ctx.clone();
            std::thread::spawn(move || {
                for i in 0..40u32 {
                    // 4 MiB through a copy on the GPU, so that the threads' waits overlap.
                    let data: Vec<u32> = (0..1u32 << 20).map(|k| t * 1_000_000 + i * 1000 + k).collect();
                    let size = 4u64 << 20;
                    let source = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("readback race source"), size, usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
                    let buffer = ctx.create_buffer(&wgpu::BufferDescriptor { label: Some("readback race"), size, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
                    ctx.queue.write_buffer(&source, 0, bytemuck::cast_slice(&data));
                    let mut enc = ctx.device.create_command_encoder(&Default::default());
                    enc.copy_buffer_to_buffer(&source, 0, &buffer, 0, size);
                    ctx.queue.submit([enc.finish()]);
                    let bytes = undersea_render::readback::read_buffer(&ctx, &buffer).unwrap_or_else(|e| panic!("thread {t}, read {i}: {e}"));
                    assert_eq!(bytemuck::cast_slice::<u8, u32>(&bytes), &data[..], "thread {t}, read {i}");
                }
            })
        })
        .collect();
    for t in threads {
        t.join().unwrap();
    }
}
