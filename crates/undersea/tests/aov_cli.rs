//! `undersea render --aov … --aov-dir DIR`: metric depth and range exact on a
//! flat floor against an analytic ray–plane trace from the sidecar's camera;
//! segmentation and normals where the scene says; the OpenEXR channels hold
//! the .npy values bit for bit; bad channel names and formats exit 2.

mod common;
use common::run;
use std::path::Path;

fn npy(path: &Path) -> (Vec<usize>, Vec<f32>) {
    undersea::npy::read_f32(&std::fs::read(path).unwrap()).unwrap()
}

fn render(dir: &Path, sets: &[&str], size: (u32, u32)) -> serde_json::Value {
    let mut args = vec!["render".to_string(), "--width".into(), size.0.to_string(), "--height".into(), size.1.to_string(), "--out".into(), dir.join("image.png").to_str().unwrap().into(), "--xyz".into(), dir.join("image.npy").to_str().unwrap().into(), "--aov".into(), "depth,range,normal,segmentation,transmission,backscatter,clean".into(), "--aov-dir".into(), dir.to_str().unwrap().into()];
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let (code, _, err) = run(&refs);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&std::fs::read_to_string(dir.join("camera.json")).unwrap()).unwrap()
}

#[test]
fn depth_and_range_are_exact_on_a_flat_floor() {
    let d = std::env::temp_dir().join(format!("undersea-aov-flat-{}", std::process::id()));
    let cam = render(&d, &["terrain.kind=flat", "terrain.depth_m=9", "water.surface.wind_mps=0", "camera.position_m=[1,-2,3]", "camera.pitch_deg=-55", "camera.yaw_deg=30", "camera.vfov_deg=50"], (40, 24));
    let (shape, depth) = npy(&d.join("depth.npy"));
    let (_, range) = npy(&d.join("range.npy"));
    assert_eq!(shape, vec![24, 40]);
    let f = |k: &str| cam[k].as_f64().unwrap();
    let r = |i: usize, j: usize| cam["rotation_camera_to_world"][i][j].as_f64().unwrap();
    let c: Vec<f64> = (0..3).map(|k| cam["position_m"][k].as_f64().unwrap()).collect();
    let mut worst = 0.0f64;
    for y in 0..24 {
        for x in 0..40 {
            // The pixel's ray from the sidecar's intrinsics and extrinsics, to the plane y = −9.
            let v = [(x as f64 + 0.5 - f("cx_px")) / f("fx_px"), (y as f64 + 0.5 - f("cy_px")) / f("fy_px"), 1.0];
            let w: Vec<f64> = (0..3).map(|i| r(i, 0) * v[0] + r(i, 1) * v[1] + r(i, 2) * v[2]).collect();
            let t = (-9.0 - c[1]) / w[1];
            let (exp_depth, exp_range) = (t, t * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt());
            let i = y * 40 + x;
            worst = worst.max((depth[i] as f64 - exp_depth).abs()).max((range[i] as f64 - exp_range).abs());
        }
    }
    eprintln!("worst depth/range error {:.2e} m", worst);
    assert!(worst < 1e-3, "depth or range off by {worst} m");
    let (_, normal) = npy(&d.join("normal.npy"));
    assert!(normal.chunks(3).all(|n| (n[1] - 1.0).abs() < 1e-4 && n[0].abs() < 1e-4 && n[2].abs() < 1e-4));
    let (_, seg) = npy(&d.join("segmentation.npy"));
    assert!(seg.iter().all(|s| *s == 3.0), "all sand");
    assert_eq!(cam["scene"]["terrain"]["depth_m"].as_f64(), Some(9.0), "the full scene in the sidecar");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn segmentation_separates_surface_floor_rock_sky_and_open_water() {
    let d = std::env::temp_dir().join(format!("undersea-aov-seg-{}", std::process::id()));
    // Under water looking level: the surface above (mirror), open water at the horizon, the reef below.
    render(&d, &["camera.position_m=[0,-6,0]", "camera.pitch_deg=0", "camera.vfov_deg=70"], (48, 27));
    let (_, seg) = npy(&d.join("segmentation.npy"));
    let row = |y: usize| &seg[y * 48..(y + 1) * 48];
    assert!(row(0).iter().all(|s| *s == 2.0), "top row: the surface {:?}", row(0));
    assert!(row(26).iter().all(|s| *s == 3.0 || *s == 4.0), "bottom row: the floor {:?}", row(26));
    assert!(seg.contains(&0.0), "open water at the horizon");
    let (_, normal) = npy(&d.join("normal.npy"));
    for (i, s) in seg.iter().enumerate() {
        let n = &normal[3 * i..3 * i + 3];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if *s >= 2.0 {
            assert!((len - 1.0).abs() < 1e-3 && n[1] > 0.0, "pixel {i}: normal {n:?}");
        } else {
            assert_eq!(len, 0.0);
        }
    }
    // Above the water looking at the horizon: sky above, sea below.
    let d2 = d.join("above");
    render(&d2, &["camera.position_m=[0,3,0]", "camera.pitch_deg=0", "camera.vfov_deg=40"], (32, 18));
    let (_, seg) = npy(&d2.join("segmentation.npy"));
    assert!(seg[..32].iter().all(|s| *s == 1.0) && seg[17 * 32..].iter().all(|s| *s == 2.0), "{seg:?}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_aov_requests_exit_2_naming_the_flag() {
    for (args, needle) in [
        (vec!["render", "--out", "a.png", "--aov", "depth,colour", "--aov-dir", "x"], "colour"),
        (vec!["render", "--out", "a.png", "--aov", "depth"], "--aov-dir"),
        (vec!["render", "--out", "a.png", "--aov", "depth", "--aov-dir", "x", "--aov-format", "tif"], "--aov-format"),
        (vec!["render", "--out", "a.png", "--aov-format", "exr"], "--aov-format needs --aov"),
        (vec!["render", "--out", "a.png", "--xyz", "a.tif"], "--xyz: 'a.tif' must end in .npy or .exr"),
        (vec!["reference", "--spp", "1", "--xyz", "a.png"], "--xyz: 'a.png' must end in .npy or .exr"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn the_image_is_clean_times_transmission_plus_backscatter() {
    // Akkaynak & Treibitz (2018): I = J·T + B per channel, on scenes without
    // lights and caustics (flat sea): looking down at a floor, looking level
    // (floor, open water and the surface's mirror), looking up into the window.
    for (k, sets) in [
        vec!["terrain.kind=flat", "terrain.depth_m=12", "water.surface.wind_mps=0", "camera.position_m=[0,-3,0]", "camera.pitch_deg=-60"],
        vec!["terrain.kind=flat", "terrain.depth_m=12", "water.surface.wind_mps=0", "camera.position_m=[0,-6,0]", "camera.pitch_deg=0", "camera.vfov_deg=80"],
        vec!["terrain.kind=flat", "terrain.depth_m=30", "water.surface.wind_mps=0", "camera.position_m=[0,-5,0]", "camera.pitch_deg=70", "camera.vfov_deg=90"],
    ]
    .into_iter()
    .enumerate()
    {
        let d = std::env::temp_dir().join(format!("undersea-aov-formation-{}-{k}", std::process::id()));
        render(&d, &sets, (32, 18));
        let (_, img) = npy(&d.join("image.npy"));
        let (shape, t) = npy(&d.join("transmission.npy"));
        let (_, b) = npy(&d.join("backscatter.npy"));
        let (_, j) = npy(&d.join("clean.npy"));
        assert_eq!(shape, vec![18, 32, 3]);
        let (mut err, mut n) = (0.0f64, 0.0f64);
        for i in 0..img.len() {
            assert!((0.0..=1.0 + 1e-6).contains(&t[i]) && b[i] >= 0.0 && j[i] >= 0.0, "{k}: T {} B {} J {}", t[i], b[i], j[i]);
            let model = (j[i] * t[i] + b[i]) as f64;
            if img[i] > 0.0 {
                err += (model / img[i] as f64 - 1.0).abs();
                n += 1.0;
            }
        }
        let mean = err / n;
        eprintln!("view {k}: mean relative error of J·T + B against the image {mean:.2e}");
        // T is weighted by J's spectrum per channel, so the identity holds to rounding
        // (the bar: 3%); with a flat-spectrum T it was 13% looking down 9 m.
        assert!(mean < 0.03, "view {k}: {mean}");
        if k == 0 {
            // Farther floor, less transmission: the nearest and farthest quarters of the pixels.
            let (_, range) = npy(&d.join("range.npy"));
            let mut by_range: Vec<(f32, f32)> = range.iter().zip(t.chunks(3)).map(|(r, t)| (*r, t[1])).collect();
            by_range.sort_by(|a, b| a.0.total_cmp(&b.0));
            let q = by_range.len() / 4;
            let (near, far) = (by_range[..q].iter().map(|p| p.1).sum::<f32>() / q as f32, by_range[3 * q..].iter().map(|p| p.1).sum::<f32>() / (by_range.len() - 3 * q) as f32);
            assert!(far < near, "T_Y near {near} vs far {far}");
        }
        // The water does something: the floor seen through it is attenuated and veiled.
        assert!(t.iter().any(|v| *v < 0.9) && b.iter().any(|v| *v > 0.0), "view {k}");
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn exr_channels_and_image_hold_the_npy_values_bit_for_bit() {
    // The same scene (waves, a reef, looking down at the horizon's edge: every
    // segment) rendered twice, once with --aov-format exr and --xyz FILE.exr:
    // the EXR files carry the very floats of the .npy files, in the same rows,
    // under the channel names OpenEXR readers expect, and `compare` reads both.
    let root = std::env::temp_dir().join(format!("undersea-aov-exr-{}", std::process::id()));
    let all = "depth,range,normal,segmentation,transmission,backscatter,clean";
    let scene = ["--width", "24", "--height", "14", "--set", "camera.pitch_deg=-10", "--set", "terrain.kind=sdf", "--set", "water.surface.wind_mps=6"];
    let mut dirs = Vec::new();
    for fmt in ["npy", "exr"] {
        let d = root.join(fmt);
        let (png, xyz) = (d.join("image.png"), d.join(format!("image.{fmt}")));
        let mut args = vec!["render", "--out", png.to_str().unwrap(), "--xyz", xyz.to_str().unwrap(), "--aov", all, "--aov-dir", d.to_str().unwrap(), "--aov-format", fmt];
        args.extend_from_slice(&scene);
        let (code, _, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        dirs.push(d);
    }
    let cam: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dirs[1].join("camera.json")).unwrap()).unwrap();
    let mut segments = std::collections::BTreeSet::new();
    for ch in cam["channels"].as_array().unwrap() {
        let (name, file) = (ch["name"].as_str().unwrap(), ch["file"].as_str().unwrap());
        assert_eq!(file, format!("{name}.exr"), "camera.json names the files written");
        let bytes = std::fs::read(dirs[1].join(file)).unwrap();
        let (shape, data, meaning) = undersea::exr_io::read_f32(&bytes).unwrap();
        let (npy_shape, npy_data) = npy(&dirs[0].join(format!("{name}.npy")));
        assert_eq!(shape, npy_shape, "{name}");
        let json_shape: Vec<usize> = ch["shape"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
        assert_eq!(shape, json_shape, "{name}");
        assert_eq!(meaning, undersea::exr_io::Meaning::Data, "{name}: a data channel has no colour space");
        assert!(data.iter().zip(&npy_data).all(|(a, b)| a.to_bits() == b.to_bits()), "{name}: the EXR's samples differ from the .npy's");
        if name == "segmentation" {
            segments.extend(data.iter().map(|s| *s as i32));
        }
    }
    assert_eq!(cam["channels"].as_array().unwrap().len(), 7);
    assert!(segments.len() >= 3, "the test scene should show several segments, saw {segments:?}");
    // The linear image: R, G, B = X, Y, Z, marked with the XYZ primaries.
    let (shape, xyz, meaning) = undersea::exr_io::read_f32(&std::fs::read(dirs[1].join("image.exr")).unwrap()).unwrap();
    let (npy_shape, npy_xyz) = npy(&dirs[0].join("image.npy"));
    assert_eq!((shape, meaning), (npy_shape, undersea::exr_io::Meaning::CieXyz));
    assert!(xyz.iter().zip(&npy_xyz).all(|(a, b)| a.to_bits() == b.to_bits()), "the XYZ image differs");
    assert!(xyz.iter().any(|v| *v > 0.0));
    let (code, out, err) = run(&["compare", dirs[0].join("image.npy").to_str().unwrap(), dirs[1].join("image.exr").to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let same: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(same["image"]["delta_e_mean"].as_f64().unwrap(), 0.0);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn surface_points_and_normals_are_those_of_the_drawn_sea() {
    // Looking up at a 7 m/s sea from 4 m: the point each surface pixel sees
    // (from its range and the sidecar's ray) lies on the sea of both drawn
    // cascades, and its normal is that sea's — not the coarse cascade's alone.
    let d = std::env::temp_dir().join(format!("undersea-aov-waves-{}", std::process::id()));
    let cam = render(&d, &["terrain.kind=flat", "terrain.depth_m=30", "water.surface.wind_mps=7", "camera.position_m=[0,-4,0]", "camera.pitch_deg=60", "camera.vfov_deg=40", "render.time_s=3"], (32, 20));
    let scene: undersea_scene::Scene = serde_json::from_value(cam["scene"].clone()).unwrap();
    let ocean = scene.water.surface.ocean().unwrap();
    let (full, mut coarse) = (ocean.update(3.0), ocean.update(3.0));
    coarse.fields.truncate(1);
    let (_, range) = npy(&d.join("range.npy"));
    let (_, normal) = npy(&d.join("normal.npy"));
    let (_, seg) = npy(&d.join("segmentation.npy"));
    let f = |k: &str| cam[k].as_f64().unwrap();
    let r = |i: usize, j: usize| cam["rotation_camera_to_world"][i][j].as_f64().unwrap();
    let c: Vec<f64> = (0..3).map(|k| cam["position_m"][k].as_f64().unwrap()).collect();
    let (mut n, mut err_full, mut err_coarse, mut dn_full, mut dn_coarse) = (0, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for y in 0..20 {
        for x in 0..32 {
            let i = y * 32 + x;
            if seg[i] != 2.0 {
                continue;
            }
            let v = [(x as f64 + 0.5 - f("cx_px")) / f("fx_px"), (y as f64 + 0.5 - f("cy_px")) / f("fy_px"), 1.0];
            let w: Vec<f64> = (0..3).map(|k| r(k, 0) * v[0] + r(k, 1) * v[1] + r(k, 2) * v[2]).collect();
            let len = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let p: Vec<f64> = (0..3).map(|k| c[k] + w[k] / len * range[i] as f64).collect();
            let (sf, sc) = (full.sample_world(p[0], p[2]), coarse.sample_world(p[0], p[2]));
            err_full = err_full.max((p[1] - sf.displacement_m[1]).abs());
            err_coarse = err_coarse.max((p[1] - sc.displacement_m[1]).abs());
            let dot = |a: [f64; 3]| (0..3).map(|k| a[k] * normal[3 * i + k] as f64).sum::<f64>();
            dn_full = dn_full.max(1.0 - dot(sf.normal));
            dn_coarse = dn_coarse.max(1.0 - dot(sc.normal));
            n += 1;
        }
    }
    eprintln!("{n} surface pixels: height error {err_full:.4} m (coarse alone {err_coarse:.4} m), 1 − n·n' {dn_full:.2e} (coarse alone {dn_coarse:.2e})");
    assert!(n > 300, "most of the view is the surface: {n}");
    // The water pass inverts the choppy displacement with one fixed-point step
    // (surface.wgsl), the CPU iterates: centimetres apart on a 7 m/s sea.
    assert!(err_full < 0.03, "the seen point is off the drawn sea by {err_full} m");
    assert!(dn_full < 1e-4, "the normal is not the drawn sea's: 1 − cos = {dn_full}");
    std::fs::remove_dir_all(&d).ok();
}
