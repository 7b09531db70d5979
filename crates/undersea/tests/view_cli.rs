//! `undersea view` in a real window: under Xvfb (CI installs it) 30 frames and
//! a screenshot that shows the scene with the GUI; without a display a clear
//! error, never a panic; argument errors exit 2.

mod common;
use std::process::Command;

fn xvfb_run() -> Option<&'static str> {
    let ok = Command::new("sh").args(["-c", "command -v xvfb-run"]).output().map(|o| o.status.success()).unwrap_or(false);
    if ok {
        Some("xvfb-run")
    } else if std::env::var_os("CI").is_some() {
        panic!("CI must provide xvfb-run (apt-get install xvfb xauth)");
    } else {
        eprintln!("skipping: no xvfb-run");
        None
    }
}

#[test]
fn thirty_frames_in_a_window_and_a_screenshot_with_the_gui() {
    let Some(xvfb) = xvfb_run() else { return };
    let dir = std::env::temp_dir().join(format!("undersea-view-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("shot.png");
    let out = Command::new(xvfb)
        .args(["-a", "-s", "-screen 0 1024x768x24", env!("CARGO_BIN_EXE_undersea"), "view", "--width", "640", "--height", "360", "--render-scale", "0.25", "--frames", "30", "--screenshot"])
        .arg(&shot)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("stdout: {stdout}\nstderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the viewer failed");
    assert!(stdout.contains("30 frames in the window"), "{stdout}");
    let img = image::open(&shot).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (640, 360), "the screenshot is the whole window");
    // The image area (between the panels) shows water: blue over red.
    let (mut r, mut b, mut n) = (0.0, 0.0, 0.0);
    for y in 100..260 {
        for x in 280..420 {
            let p = img.get_pixel(x, y);
            r += p[0] as f64;
            b += p[2] as f64;
            n += 1.0;
        }
    }
    eprintln!("scene area mean R {:.0}, B {:.0}", r / n, b / n);
    assert!(b > 1.5 * r && b / n > 60.0, "the scene area is not underwater blue");
    // The settings panel at the left: a dark background with light text.
    let mut light = 0usize;
    let mut dark = 0usize;
    for y in 0..360 {
        for x in 0..150 {
            let p = img.get_pixel(x, y);
            let l = (p[0] as u32 + p[1] as u32 + p[2] as u32) / 3;
            if l > 150 {
                light += 1;
            } else if l < 60 {
                dark += 1;
            }
        }
    }
    eprintln!("settings panel: {light} light and {dark} dark pixels of {}", 150 * 360);
    assert!(dark > 150 * 360 / 2 && light > 300, "no GUI text in the settings panel");
    // The scene file beside the screenshot loads as a scene.
    undersea_scene::load_scene(Some(&shot.with_extension("toml")), &[]).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn without_a_display_the_viewer_says_why_it_stops() {
    let out = Command::new(env!("CARGO_BIN_EXE_undersea"))
        .args(["view", "--frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    eprintln!("{err}");
    assert_eq!(out.status.code(), Some(1), "a missing display is a runtime error, not a panic (101)");
    assert!(err.contains("window") || err.contains("display"), "{err}");
}

#[test]
fn bad_viewer_arguments_exit_2_naming_the_flag() {
    for (args, flag) in [
        (vec!["view", "--screenshot", "a.png"], "--screenshot"),
        (vec!["view", "--frames", "3", "--screenshot", "a.jpg"], "--screenshot"),
        (vec!["view", "--frames", "0"], "--frames"),
        (vec!["view", "--render-scale", "3"], "--render-scale"),
    ] {
        let (code, _, err) = common::run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}

#[test]
fn a_still_view_stops_re_rendering_once_converged() {
    let Some(xvfb) = xvfb_run() else { return };
    // Waves paused, camera still: after render.temporal_frames frames the image
    // is converged and later frames only redraw the GUI.
    let out = Command::new(xvfb)
        .args(["-a", "-s", "-screen 0 1024x768x24", env!("CARGO_BIN_EXE_undersea"), "view", "--width", "480", "--height", "270", "--render-scale", "0.25", "--frames", "6", "--paused", "--set", "render.temporal_frames=2"])
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("converged: the image was not re-rendered"), "{stdout}");
}
