//! `undersea render`, `undersea scene` and `undersea bench render` end to end:
//! outputs, and bad scenes failing with one line, exit 2, no output file.

mod common;
use common::run;

use std::path::PathBuf;
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("undersea-render-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn gpu_available(err: &str) -> bool {
    if err.contains("no GPU adapter") && std::env::var_os("CI").is_none() {
        eprintln!("skipping: {err}");
        return false;
    }
    true
}

#[test]
fn renders_png_and_xyz() {
    let d = dir();
    let (png, npy) = (d.join("frame.png"), d.join("frame.npy"));
    let (code, out, err) = run(&["render", "--width", "64", "--height", "36", "--out", png.to_str().unwrap(), "--xyz", npy.to_str().unwrap()]);
    if !gpu_available(&err) {
        return;
    }
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("rendered 64x36"));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (64, 36));
    // Sunlit water: blue dominates green dominates red on average, and the top (Snell's window) is brighter than the middle.
    let mean = |y0: u32, y1: u32| {
        let mut m = [0.0f64; 3];
        let mut n = 0.0;
        for y in y0..y1 {
            for x in 0..64 {
                let p = img.get_pixel(x, y).0;
                for c in 0..3 {
                    m[c] += p[c] as f64;
                }
                n += 1.0;
            }
        }
        m.map(|v| v / n)
    };
    let (top, mid) = (mean(0, 6), mean(15, 21));
    assert!(mid[2] > mid[1] && mid[1] > mid[0], "water colour {mid:?}");
    assert!(top.iter().sum::<f64>() > mid.iter().sum::<f64>(), "window {top:?} vs water {mid:?}");
    let (shape, data) = undersea::npy::read_f32(&std::fs::read(&npy).unwrap()).unwrap();
    assert_eq!(shape, vec![36, 64, 3]);
    assert!(data.iter().all(|v| v.is_finite() && *v >= 0.0));
}

#[test]
fn bad_scenes_fail_cleanly_without_output() {
    let d = dir();
    let png = d.join("never.png");
    let bad_file = d.join("bad.toml");
    std::fs::write(&bad_file, "[camera]\nfov_deg = 60\n").unwrap();
    let wrong_type = d.join("type.toml");
    std::fs::write(&wrong_type, "[sun]\nzenith_deg = \"noon\"\n").unwrap();
    let broken = d.join("broken.toml");
    std::fs::write(&broken, "[sun\nzenith_deg = 3").unwrap();
    let p = png.to_str().unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--scene".into(), bad_file.to_str().unwrap().into()], "fov_deg"),
        (vec!["--scene".into(), wrong_type.to_str().unwrap().into()], "zenith_deg"),
        (vec!["--scene".into(), broken.to_str().unwrap().into()], "broken.toml"),
        (vec!["--scene".into(), d.join("missing.toml").to_str().unwrap().into()], "missing.toml"),
        (vec!["--set".into(), "sun.zenith_deg=120".into()], "sun.zenith_deg"),
        (vec!["--set".into(), "water.optics.chl_mg_m3=-2".into()], "water.optics.chl_mg_m3"),
        (vec!["--set".into(), "water.surface.resolution=1000".into()], "water.surface.resolution"),
        (vec!["--set".into(), "water.surface.cascades=3".into()], "water.surface.cascades"),
        (vec!["--set".into(), "water.surface.resolution=64".into()], "water.surface.cascade_ratio"),
        (vec!["--set".into(), "caustics.near_map_m=-1".into()], "caustics.near_map_m"),
        (vec!["--set".into(), "camera.vfov_deg=nan".into()], "camera.vfov_deg"),
        (vec!["--set".into(), "terrain.albedo=mud".into()], "terrain.albedo"),
        (vec!["--set".into(), "just-a-word".into()], "KEY=VALUE"),
        (vec!["--width".into(), "0".into()], "render.width"),
        (vec!["--width".into(), "60000".into(), "--height".into(), "8".into()], "render.width"),
    ];
    for (args, needle) in cases {
        let mut a: Vec<&str> = vec!["render", "--out", p];
        a.extend(args.iter().map(String::as_str));
        let (code, _, err) = run(&a);
        if !gpu_available(&err) {
            return;
        }
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: '{err}' should name {needle}");
        assert!(!png.exists(), "{args:?} left an output file");
    }
}

#[test]
fn no_adapter_is_a_clear_error() {
    // wgpu is built without its GL backend, so asking for GL leaves no adapter.
    let d = dir();
    let png = d.join("noadapter.png");
    let out = Command::new(env!("CARGO_BIN_EXE_undersea"))
        .args(["render", "--width", "8", "--height", "8", "--out", png.to_str().unwrap()])
        .env("WGPU_BACKEND", "gl")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no GPU adapter") && err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!png.exists());
}

#[test]
fn print_default_is_a_loadable_commented_scene() {
    let (code, out, _) = run(&["scene", "--print-default"]);
    assert_eq!(code, 0);
    assert!(out.contains("# solar zenith angle") && out.contains("[water.optics]"));
    let path = dir().join("default.toml");
    std::fs::write(&path, &out).unwrap();
    let (code, again, err) = run(&["scene", "--scene", path.to_str().unwrap(), "--set", "sun.zenith_deg=20"]);
    assert_eq!(code, 0, "{err}");
    assert!(again.contains("zenith_deg = 20.0"));
}

#[test]
fn bench_render_reports_passes() {
    let (code, out, err) = run(&["bench", "render", "--width", "16", "--height", "16", "--frames", "2", "--json"]);
    if !gpu_available(&err) {
        return;
    }
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["frame_ms_median"].as_f64().unwrap() > 0.0);
    assert!(v["passes"]["water"].as_f64().is_some() || v["clock"] == "wall");
    assert!(v["adapter"].as_str().is_some());
}

/// The binary itself (not in-process: its environment and its real stderr).
fn binary() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_undersea"));
    // A server: no display, no runtime directory.
    c.env_remove("XDG_RUNTIME_DIR").env_remove("DISPLAY").env_remove("WAYLAND_DISPLAY");
    c
}

#[test]
fn a_headless_render_prints_one_line_and_nothing_on_stderr() {
    let d = dir();
    let png = d.join("quiet.png");
    let out = binary().args(["render", "--width", "64", "--height", "36", "--out", png.to_str().unwrap()]).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    if !gpu_available(&stderr) {
        return;
    }
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert_eq!(stdout.lines().count(), 1, "stdout: {stdout}");
    assert!(stdout.starts_with("rendered 64x36"), "{stdout}");
    assert!(stderr.is_empty(), "stderr of a successful headless render: {stderr}");
}

#[test]
fn output_path_errors_exit_2_before_any_gpu_work_and_write_nothing() {
    let d = dir().join("targets");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("a-file"), b"x").unwrap();
    let missing = d.join("no-such-folder");
    let (png, npy) = (missing.join("x.png").display().to_string(), missing.join("x.npy").display().to_string());
    let ok = d.join("ok.png").display().to_string();
    let under_file = d.join("a-file/aov").display().to_string();
    let sweep = d.join("sweep.toml");
    std::fs::write(&sweep, "[params]\n\"sun.zenith_deg\" = [10, 20]\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["render".into(), "--out".into(), png.clone()], "--out"),
        (vec!["render".into(), "--out".into(), ok.clone(), "--xyz".into(), npy.clone()], "--xyz"),
        (vec!["render".into(), "--out".into(), ok.clone(), "--aov".into(), "depth".into(), "--aov-dir".into(), under_file.clone()], "--aov-dir"),
        (vec!["render".into(), "--out".into(), d.display().to_string()], "--out"),
        (vec!["reference".into(), "--spp".into(), "4".into(), "--xyz".into(), npy.clone()], "--xyz"),
        (vec!["batch".into(), sweep.display().to_string(), "--out".into(), under_file.clone()], "--out"),
        (vec!["video".into(), "--out".into(), missing.join("v.mp4").display().to_string()], "--out"),
    ];
    for (args, flag) in cases {
        let t0 = std::time::Instant::now();
        // No Vulkan driver at all: a command that touched the GPU would fail differently.
        let out = binary().args(&args).env("VK_ICD_FILENAMES", "/nonexistent.json").env("VK_DRIVER_FILES", "/nonexistent.json").output().unwrap();
        let s = t0.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&out.stderr);
        eprintln!("{args:?}: exit {:?} in {s:.2} s: {}", out.status.code(), stderr.trim());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag) && !stderr.contains("GPU"), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(s < 5.0, "{args:?} took {s:.1} s");
    }
    assert!(!missing.exists() && !d.join("ok.png").exists(), "an output appeared");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2, "files left in {}", d.display());
}

#[test]
fn an_endless_or_binary_scene_file_is_refused_at_once() {
    let d = dir();
    let binary_file = d.join("binary.toml");
    std::fs::write(&binary_file, [0xff, 0xfe, 0x00, 0x80, b'\n', 0xc3]).unwrap();
    for (path, expect) in [("/dev/urandom", "larger than 16 MiB"), ("/dev/zero", "larger than 16 MiB"), (binary_file.to_str().unwrap(), "not UTF-8")] {
        for args in [vec!["render", "--scene", path, "--out", "x.png"], vec!["batch", path, "--out", d.join("b").to_str().unwrap()]] {
            let t0 = std::time::Instant::now();
            let out = binary().args(&args).output().unwrap();
            let s = t0.elapsed().as_secs_f64();
            let stderr = String::from_utf8_lossy(&out.stderr);
            eprintln!("{args:?}: exit {:?} in {s:.2} s: {}", out.status.code(), stderr.trim());
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(stderr.contains(expect), "{args:?}: {stderr}");
            assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
            assert!(s < 5.0, "{args:?} took {s:.1} s");
        }
    }
    assert!(!std::path::Path::new("x.png").exists());
}

#[test]
fn a_still_puts_a_pathed_camera_on_its_path_at_its_time() {
    // scenes/dive.toml keys the camera at 0, 2.5, 4 and 8 s; the scene a still
    // renders (what `undersea scene` prints) has it on the key at 4 s and held
    // at the last key after 8 s, like the video's frames.
    let dive = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/dive.toml");
    let position = |t: &str| -> Vec<f64> {
        let (code, out, err) = run(&["scene", "--scene", dive, "--time-s", t]);
        assert_eq!(code, 0, "{err}");
        let v: toml::Value = toml::from_str(&out).unwrap();
        v["camera"]["position_m"].as_array().unwrap().iter().map(|x| x.as_float().unwrap()).collect()
    };
    assert_eq!(position("4"), vec![0.0, -1.5, 0.0]);
    assert_eq!(position("20"), vec![6.0, -9.0, 1.0]);
    let (code, out, _) = run(&["scene", "--scene", dive, "--time-s", "20"]);
    assert_eq!(code, 0);
    assert!(out.contains("[[camera.path]]"), "the path stays in the scene");
}
