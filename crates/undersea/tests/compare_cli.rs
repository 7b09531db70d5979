//! `undersea compare`: two renders of the same scene agree exactly, a greener
//! water is measured as a colour difference, bad inputs exit 2 naming the file.

mod common;
use common::run;

/// A folder of this test's own (the tests run in parallel and each removes its folder).
fn dir(test: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("undersea-compare-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn renders_compare_and_the_diff_image_is_written() {
    let d = dir("renders");
    let render = |name: &str, chl: &str| {
        let xyz = d.join(format!("{name}.npy"));
        let png = d.join(format!("{name}.png"));
        let (code, _, err) = run(&["render", "--width", "24", "--height", "16", "--set", &format!("water.optics.chl_mg_m3={chl}"), "--set", "terrain.kind=flat", "--out", png.to_str().unwrap(), "--xyz", xyz.to_str().unwrap()]);
        if code != 0 && std::env::var_os("CI").is_none() && err.contains("adapter") {
            return None;
        }
        assert_eq!(code, 0, "{err}");
        Some(xyz)
    };
    let (Some(a), Some(a2), Some(g)) = (render("a", "0.05"), render("a2", "0.05"), render("g", "3")) else { return };
    let (code, out, err) = run(&["compare", a.to_str().unwrap(), a2.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let same: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(same["image"]["delta_e_mean"].as_f64().unwrap(), 0.0);
    let diff = d.join("diff.png");
    let (code, out, err) = run(&["compare", a.to_str().unwrap(), g.to_str().unwrap(), "--json", "--diff", diff.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let other: serde_json::Value = serde_json::from_str(&out).unwrap();
    let de = other["image"]["delta_e_mean"].as_f64().unwrap();
    eprintln!("chl 0.05 vs 3 mg/m³: mean ΔE2000 {de:.2}, luminance {:+.3}", other["image"]["luminance_rel_error"].as_f64().unwrap());
    assert!(de > 3.0, "clear blue and green coastal water must differ visibly: {de}");
    assert_eq!(other["regions"].as_array().unwrap().len(), 9);
    assert_eq!(image::open(&diff).unwrap().to_rgb8().dimensions(), (24, 16));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_inputs_exit_2_naming_the_file() {
    let d = dir("bad");
    let write = |name: &str, shape: &[usize], data: &[f32]| {
        let p = d.join(name);
        let mut buf = Vec::new();
        undersea::npy::write_f32(&mut buf, shape, data).unwrap();
        std::fs::write(&p, buf).unwrap();
        p
    };
    let a = write("a.npy", &[2, 2, 3], &[0.1; 12]);
    let small = write("small.npy", &[1, 2, 3], &[0.1; 6]);
    let mut bad = vec![0.1f32; 12];
    bad[5] = f32::NAN;
    let nan = write("nan.npy", &[2, 2, 3], &bad);
    let flat = write("flat.npy", &[12], &[0.1; 12]);
    std::fs::write(d.join("junk.npy"), b"not numpy").unwrap();
    for (other, needle) in [(small.clone(), "small.npy"), (nan, "nan.npy"), (flat, "flat.npy"), (d.join("junk.npy"), "junk.npy"), (d.join("missing.npy"), "missing.npy")] {
        let (code, _, err) = run(&["compare", a.to_str().unwrap(), other.to_str().unwrap()]);
        assert_eq!(code, 2, "{needle}: {err}");
        assert!(err.contains(needle), "{err}");
    }
    let (code, _, err) = run(&["compare", a.to_str().unwrap(), a.to_str().unwrap(), "--diff", "x.jpg"]);
    assert_eq!(code, 2);
    assert!(err.contains("--diff"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
