//! `terrain.kind = "heightmap"`: measured bathymetry from a .npy or a GeoTIFF.
//! The same analytic surface written both ways gives the same floor, and the
//! depth AOV (the GPU's first hit) matches a ray traced to the analytic surface
//! itself within 1 cm at 100 random pixels; no-data cells are filled; bad
//! files exit 2 naming the file and the problem, with no output written.

mod common;
use common::run;
use std::path::{Path, PathBuf};

/// The test surface y(x, z) [m]: a 1.2 m undulation around 8 m depth.
fn surface(x: f64, z: f64) -> f64 {
    -8.0 + 1.2 * (x / 3.0).sin() * (z / 4.0).cos()
}

const N: usize = 161;
const SIDE_M: f64 = 40.0;
const ORIGIN_M: f64 = -20.0;

fn grid() -> Vec<f32> {
    let cell = SIDE_M / (N - 1) as f64;
    (0..N).flat_map(|j| (0..N).map(move |i| surface(ORIGIN_M + i as f64 * cell, ORIGIN_M + j as f64 * cell) as f32)).collect()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("undersea-heightmap-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_npy(path: &Path, shape: &[usize], data: &[f32]) {
    let mut f = std::fs::File::create(path).unwrap();
    undersea::npy::write_f32(&mut f, shape, data).unwrap();
}

fn write_tiff(path: &Path, width: usize, height: usize, data: &[f32], nodata: Option<&str>) {
    let f = std::fs::File::create(path).unwrap();
    let mut enc = tiff::encoder::TiffEncoder::new(f).unwrap();
    let mut img = enc.new_image::<tiff::encoder::colortype::Gray32Float>(width as u32, height as u32).unwrap();
    if let Some(n) = nodata {
        img.encoder().write_tag(tiff::tags::Tag::GdalNodata, n).unwrap();
    }
    img.write_data(data).unwrap();
}

const VIEW: [&str; 10] = [
    "water.surface.wind_mps=0",
    "terrain.relief_m=0",
    "terrain.rock_density=0",
    "terrain.depth_m=8",
    "terrain.heightmap_extent_m=[40,40]",
    "terrain.heightmap_origin_m=[-20,-20]",
    "camera.position_m=[1,-3,-6]",
    "camera.yaw_deg=80",
    "camera.pitch_deg=-50",
    "camera.vfov_deg=60",
];

fn render_depth(dir: &Path, file: &Path) -> (Vec<f32>, serde_json::Value) {
    let hm = format!("terrain.heightmap=\"{}\"", file.display());
    let mut args: Vec<String> = ["render", "--width", "64", "--height", "36", "--aov", "depth", "--aov-dir"].map(String::from).to_vec();
    args.push(dir.to_str().unwrap().into());
    args.extend(["--out".into(), dir.join("image.png").to_str().unwrap().into()]);
    for s in VIEW.iter().map(|s| s.to_string()).chain(["terrain.kind=heightmap".into(), hm]) {
        args.extend(["--set".into(), s]);
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run(&refs);
    assert_eq!(code, 0, "{err}");
    let (shape, depth) = undersea::npy::read_f32(&std::fs::read(dir.join("depth.npy")).unwrap()).unwrap();
    assert_eq!(shape, vec![36, 64]);
    (depth, serde_json::from_str(&std::fs::read_to_string(dir.join("camera.json")).unwrap()).unwrap())
}

#[test]
fn npy_and_geotiff_give_the_same_floor_and_the_depth_matches_the_analytic_surface() {
    let d = temp("analytic");
    let g = grid();
    write_npy(&d.join("floor.npy"), &[N, N], &g);
    write_tiff(&d.join("floor.tif"), N, N, &g, Some("-9999"));
    let (a, cam) = render_depth(&d.join("npy"), &d.join("floor.npy"));
    let (b, _) = render_depth(&d.join("tif"), &d.join("floor.tif"));
    assert_eq!(a, b, "the .npy and the GeoTIFF of one surface are one floor");
    let f = |k: &str| cam[k].as_f64().unwrap();
    let r = |i: usize, j: usize| cam["rotation_camera_to_world"][i][j].as_f64().unwrap();
    let c: Vec<f64> = (0..3).map(|k| cam["position_m"][k].as_f64().unwrap()).collect();
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let (mut worst, mut checked) = (0.0f64, 0);
    while checked < 100 {
        let (x, y) = (next() % 64, next() % 36);
        // The pixel's ray from the sidecar; march to the analytic surface and bisect to 1 µm.
        let v = [(x as f64 + 0.5 - f("cx_px")) / f("fx_px"), (y as f64 + 0.5 - f("cy_px")) / f("fy_px"), 1.0];
        let w: Vec<f64> = (0..3).map(|i| r(i, 0) * v[0] + r(i, 1) * v[1] + r(i, 2) * v[2]).collect();
        let gap = |t: f64| c[1] + w[1] * t - surface(c[0] + w[0] * t, c[2] + w[2] * t);
        let (mut lo, mut hi) = (0.0, 0.0);
        let mut t = 0.0;
        while t < 200.0 {
            if gap(t + 0.01) < 0.0 {
                (lo, hi) = (t, t + 0.01);
                break;
            }
            t += 0.01;
        }
        assert!(hi > 0.0, "pixel ({x}, {y}) sees the floor");
        for _ in 0..40 {
            let m = 0.5 * (lo + hi);
            if gap(m) > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        // The depth AOV is the distance along the optical axis: t with the unnormalised ray (z = 1).
        let err = (a[y * 64 + x] as f64 - lo).abs();
        worst = worst.max(err);
        checked += 1;
    }
    eprintln!("heightmap depth: worst error {:.2} mm at 100 random pixels", worst * 1e3);
    assert!(worst < 0.01, "depth off by {worst} m");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn geotiff_nodata_cells_are_filled_from_their_neighbours() {
    let d = temp("nodata");
    let mut g = grid();
    // A hole of no-data cells under the middle of the view: filled, the floor stays whole.
    let cell = SIDE_M / (N - 1) as f64;
    let centre = ((0.0 - ORIGIN_M) / cell) as usize;
    for j in centre..centre + 3 {
        for i in centre + 8..centre + 12 {
            g[j * N + i] = -9999.0;
        }
    }
    write_tiff(&d.join("holes.tif"), N, N, &g, Some("-9999"));
    let (a, _) = render_depth(&d.join("out"), &d.join("holes.tif"));
    assert!(a.iter().all(|v| v.is_finite() && *v > 0.0), "every pixel sees a floor");
    assert!(a.iter().all(|v| *v < 30.0), "no pixel falls through a hole toward -9999 m");
    std::fs::remove_dir_all(&d).ok();
}

fn expect_refused(dir: &Path, sets: &[String], words: &[&str]) {
    let out = dir.join("refused.png");
    let mut args: Vec<String> = vec!["render".into(), "--width".into(), "8".into(), "--height".into(), "6".into(), "--out".into(), out.to_str().unwrap().into()];
    for s in sets {
        args.extend(["--set".into(), s.clone()]);
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run(&refs);
    assert_eq!(code, 2, "{sets:?} must exit 2: {err}");
    for w in words {
        assert!(err.contains(w), "{sets:?}: the message names {w:?}: {err}");
    }
    assert!(!out.exists(), "no image written for {sets:?}");
}

#[test]
fn bad_heightmaps_exit_2_naming_the_file_and_the_problem() {
    let d = temp("bad");
    let hm = |p: &Path| vec!["terrain.kind=heightmap".to_string(), format!("terrain.heightmap=\"{}\"", p.display())];
    let missing = d.join("missing.npy");
    expect_refused(&d, &hm(&missing), &["terrain.heightmap", "missing.npy"]);
    let mut nan = vec![-5.0f32; 12];
    nan[6] = f32::NAN;
    write_npy(&d.join("nan.npy"), &[3, 4], &nan);
    expect_refused(&d, &hm(&d.join("nan.npy")), &["nan.npy", "row 1, column 2", "NaN"]);
    write_npy(&d.join("thin.npy"), &[1, 5], &[-5.0; 5]);
    expect_refused(&d, &hm(&d.join("thin.npy")), &["thin.npy", "2 to 8192"]);
    write_npy(&d.join("cube.npy"), &[2, 2, 2], &[-5.0; 8]);
    expect_refused(&d, &hm(&d.join("cube.npy")), &["cube.npy", "2 needed"]);
    write_npy(&d.join("feet.npy"), &[2, 2], &[-5.0, -5.0, -5.0, -20000.0]);
    expect_refused(&d, &hm(&d.join("feet.npy")), &["feet.npy", "-11000"]);
    std::fs::write(d.join("map.png"), b"not a png").unwrap();
    expect_refused(&d, &hm(&d.join("map.png")), &["terrain.heightmap_range_m"]);
    let mut with_range = hm(&d.join("map.png"));
    with_range.push("terrain.heightmap_range_m=[-30,0]".into());
    expect_refused(&d, &with_range, &["map.png", "PNG"]);
    std::fs::write(d.join("map.xyz"), b"1 2 3").unwrap();
    expect_refused(&d, &hm(&d.join("map.xyz")), &["map.xyz", ".npy, .png or .tif"]);
    expect_refused(&d, &["terrain.kind=heightmap".into()], &["terrain.heightmap", "needs a file"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn grazing_rays_over_the_shipped_bathymetry_neither_leak_nor_stop_early() {
    // scenes/bathymetry.toml (boulders, dunes, slope bound 2.6) seen as shipped,
    // its floor band running to the horizon. Before the hit was decided on the
    // vertical gap, rays passing a few cm over a crest stopped there (bright
    // floor specks at a tenth of the range) and rays that used up their steps
    // went through the floor (8 / 24 / 81 leaks / early / late).
    first_hits_are_the_cpu_floors(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/bathymetry.toml"), 8000);
}

#[test]
fn the_default_reef_has_no_leaks() {
    // The SDF reef of scenes/default.toml (relief 4 m, rocks), its own sphere
    // trace before it shared the heightmap's: 80 rays within 100 m went through
    // the floor at 320×180 (they used up 128 steps; the relief's slope bound
    // was also 2.5× too small).
    first_hits_are_the_cpu_floors(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/default.toml"), 3000);
}

/// Every pixel's first hit (range AOV, the water pass, 160×90, a flat sea)
/// against the CPU floor's own ray trace (undersea_world, f64).
fn first_hits_are_the_cpu_floors(scene_file: &str, min_floor_pixels: usize) {
    let d = temp(&format!("grazing-{}", Path::new(scene_file).file_stem().unwrap().to_str().unwrap()));
    let (code, _, err) = run(&["render", "--scene", scene_file, "--width", "160", "--height", "90", "--set", "water.surface.wind_mps=0", "--set", "caustics.surface=false", "--set", "caustics.volume=false", "--out", d.join("i.png").to_str().unwrap(), "--aov", "range", "--aov-dir", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (_, range) = undersea::npy::read_f32(&std::fs::read(d.join("range.npy")).unwrap()).unwrap();
    let cam: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("camera.json")).unwrap()).unwrap();
    let scene: undersea_scene::Scene = serde_json::from_value(cam["scene"].clone()).unwrap();
    let floor = undersea_world::Floor::new(&scene.terrain).unwrap();
    let f = |k: &str| cam[k].as_f64().unwrap();
    let r = |i: usize, j: usize| cam["rotation_camera_to_world"][i][j].as_f64().unwrap();
    let c: Vec<f64> = (0..3).map(|k| cam["position_m"][k].as_f64().unwrap()).collect();
    let (mut compared, mut leaks, mut early, mut late) = (0, 0, 0, 0);
    for y in 0..90 {
        for x in 0..160 {
            let v = [(x as f64 + 0.5 - f("cx_px")) / f("fx_px"), (y as f64 + 0.5 - f("cy_px")) / f("fy_px"), 1.0];
            let w: Vec<f64> = (0..3).map(|k| r(k, 0) * v[0] + r(k, 1) * v[1] + r(k, 2) * v[2]).collect();
            let len = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let dir = [w[0] / len, w[1] / len, w[2] / len];
            // Within 100 m (the water pass ends rays in opaque water farther out).
            let Some(t) = floor.intersect([c[0], c[1], c[2]], dir, 100.0) else { continue };
            let g = range[y * 160 + x] as f64;
            compared += 1;
            if g == 0.0 {
                leaks += 1;
            } else if g < t - 0.02 * t - 0.05 {
                // A stop above the floor counts where the ray is farther from it than the
                // pixel is wide there (nearer, a neighbouring ray of the pixel meets it: the
                // grazing stop is within the pixel's own footprint).
                let p = [c[0] + dir[0] * g, c[1] + dir[1] * g, c[2] + dir[2] * g];
                let gap = p[1] - floor.surface(p[0], p[2]).0;
                if gap > (g / f("fy_px")).max(0.05) {
                    early += 1;
                    eprintln!("early: pixel ({x}, {y}) GPU {g:.2} m, CPU {t:.2} m, {gap:.3} m above the floor, ray slope {:.3}", dir[1]);
                }
            } else if g > t + 0.02 * t + 0.05 {
                late += 1;
            }
        }
    }
    eprintln!("{compared} floor pixels within 100 m: {leaks} leaks, {early} stops above the floor by more than a pixel, {late} hits beyond 2% + 5 cm of the CPU's");
    assert!(compared > min_floor_pixels, "{compared}");
    assert_eq!(leaks + early, 0, "{leaks} rays went through the floor, {early} stopped above it");
    assert!(late * 1000 <= compared, "{late} hits beyond the CPU's (a crest the GPU passed)");
    std::fs::remove_dir_all(&d).ok();
}
