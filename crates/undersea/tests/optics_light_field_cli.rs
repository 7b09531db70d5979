//! `undersea optics --light-field` end to end through `cli::run`: the solved
//! light field's physics in the JSON, flag validation, and the figure.

mod common;
use common::run;

use serde_json::Value;
use std::sync::OnceLock;

fn json(args: &[&str]) -> Value {
    let mut a = vec!["optics", "--light-field", "--json"];
    a.extend_from_slice(args);
    let (code, out, err) = run(&a);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// The default water (uniform 0.15 mg/m³), sun 30°, deep water, at 0, 5, 10, 20, 40 m (solved once).
fn deep() -> &'static Value {
    static V: OnceLock<Value> = OnceLock::new();
    V.get_or_init(|| json(&["--sun-zenith-deg", "30"]))
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing or not a number: {v}"))
}

#[test]
fn irradiances_fall_with_depth_and_reflectance_is_oceanic() {
    let v = deep();
    let depths = v["depths"].as_array().unwrap();
    let z: Vec<f64> = depths.iter().map(|d| f(d, "depth_m")).collect();
    assert_eq!(z, [0.0, 5.0, 10.0, 20.0, 40.0]);
    assert_eq!(v["band_nm"].as_array().unwrap().len(), 16);
    for w in depths.windows(2) {
        assert!(f(&w[1], "ed") < f(&w[0], "ed"), "broadband E_d must fall: {} then {}", f(&w[0], "ed"), f(&w[1], "ed"));
        for (b, (p, q)) in w[0]["bands"].as_array().unwrap().iter().zip(w[1]["bands"].as_array().unwrap()).enumerate() {
            assert!(f(q, "ed") < f(p, "ed"), "band {b}: E_d must fall");
        }
    }
    assert!(depths[0]["kd_layer"].is_null());
    for d in depths {
        let (ed, eu, eo, r) = (f(d, "ed"), f(d, "eu"), f(d, "eo"), f(d, "r"));
        assert!(r > 0.001 && r < 0.2, "R = {r} at {} m", f(d, "depth_m"));
        assert!((r - eu / ed).abs() < 1e-12);
        // Scalar irradiance counts every direction with weight 1, planar with |cos|.
        assert!(eo > ed + eu, "E_o {eo} vs E_d + E_u {}", ed + eu);
        assert!(f(d, "ed_diffuse") < ed);
    }
}

#[test]
fn looking_down_is_dark_and_toward_the_sun_bright() {
    let v = deep();
    let d10 = &v["depths"][2];
    assert_eq!(f(d10, "depth_m"), 10.0);
    let ratio = f(d10, "nadir_zenith");
    assert!(ratio > 0.0 && ratio < 0.1, "nadir/zenith radiance at 10 m: {ratio}");
    let angles: Vec<f64> = v["view_zenith_deg"].as_array().unwrap().iter().map(|a| a.as_f64().unwrap()).collect();
    assert_eq!(angles.len(), 25);
    let plane: Vec<f64> = d10["sun_plane"].as_array().unwrap().iter().map(|a| a.as_f64().unwrap()).collect();
    let at = |deg: f64| plane[angles.iter().position(|a| *a == deg).unwrap()];
    assert_eq!(at(0.0), f(d10, "l_zenith"));
    assert_eq!(at(180.0), f(d10, "l_nadir"));
    // The refracted sun is 21.9° from the zenith: its side is brighter, the horizon dimmer, the nadir dimmest.
    assert!(f(v, "sun_zenith_water_deg") > 21.0 && f(v, "sun_zenith_water_deg") < 23.0);
    for deg in [15.0, 30.0, 45.0] {
        assert!(at(deg) > at(-deg), "toward the sun at {deg}°: {} vs away {}", at(deg), at(-deg));
    }
    assert!(at(15.0) > at(0.0) && at(0.0) > at(90.0) && at(90.0) > at(180.0));
}

#[test]
fn kd_at_depth_matches_the_optics_tables_within_ten_percent() {
    // Near the surface the solver's K_d is lower (the light is still collimated: 13% at 0 m in the
    // bluest band); from 10 m down it agrees with the tables' K_d model to a few %.
    let v = deep();
    for d in v["depths"].as_array().unwrap().iter().filter(|d| f(d, "depth_m") >= 10.0) {
        let z = f(d, "depth_m");
        let check = |what: &str, x: &Value| {
            let (kd, tab) = (f(x, "kd"), f(x, "kd_tables"));
            assert!((kd / tab - 1.0).abs() < 0.10, "{what} at {z} m: K_d {kd} vs tables {tab}");
        };
        check("broadband", d);
        for (b, x) in d["bands"].as_array().unwrap().iter().enumerate() {
            check(&format!("band {b}"), x);
        }
        // The layer's mean K_d lies between the local K_d at its ends (K_d grows with depth here).
        let lay = f(d, "kd_layer");
        assert!(lay > 0.0 && (lay / f(d, "kd") - 1.0).abs() < 0.15, "K_d over the layer above {z} m: {lay}");
    }
}

#[test]
fn over_a_floor_the_upwelling_is_lambertian_and_the_plot_is_written() {
    let dir = std::env::temp_dir().join(format!("undersea-light-field-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("lf.png");
    let v = json(&["--floor-depth-m", "12", "--depths-m", "12,0,6", "--plot", png.to_str().unwrap()]);
    assert_eq!(f(&v, "floor_depth_m"), 12.0);
    let depths = v["depths"].as_array().unwrap();
    assert_eq!(depths.iter().map(|d| f(d, "depth_m")).collect::<Vec<_>>(), [0.0, 6.0, 12.0], "sorted");
    // At the floor, the radiance looking down is the Lambertian floor's E_u/π.
    let floor = &depths[2];
    let (l, eu) = (f(floor, "l_nadir"), f(floor, "eu"));
    assert!((l * std::f64::consts::PI / eu - 1.0).abs() < 0.05, "L_nadir {l} vs E_u/pi {}", eu / std::f64::consts::PI);
    assert!(f(floor, "r") > f(&depths[0], "r"), "the floor brightens the up-welling");
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (1500, 760));
    // Not blank: some pixels in the curves' colours.
    assert!(img.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 10_000);

    // The table form names its columns and the plot.
    let (code, out, err) = run(&["optics", "--light-field", "--floor-depth-m", "12", "--depths-m", "0,12", "--plot", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for s in ["E_d", "E_u", "E_o", "K_d", "L_zenith", "L_nadir", "nadir/zen", "sun's plane", "per band at 12 m", "plot written to"] {
        assert!(out.contains(s), "{s} missing from\n{out}");
    }
}

#[test]
fn bad_depths_exit_2_naming_the_flag_and_range() {
    for (args, needle) in [
        (vec!["--depths-m", "0,500"], "0 to 200 m"),
        (vec!["--depths-m", "5,abc"], "not a number"),
        (vec!["--depths-m", ""], "empty"),
        (vec!["--depths-m", "-1"], "0 to 200 m"),
        (vec!["--floor-depth-m", "12", "--depths-m", "13"], "0 to 12 m"),
    ] {
        let mut a = vec!["optics", "--light-field"];
        a.extend_from_slice(&args);
        let (code, out, err) = run(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty());
        assert!(err.contains("--depths-m") && err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    // The light-field flags alone, and a sun the scene does not allow.
    for (args, flag) in [(vec!["optics", "--depths-m", "5"], "--depths-m"), (vec!["optics", "--floor-depth-m", "5"], "--floor-depth-m"), (vec!["optics", "--light-field", "--sun-zenith-deg", "90"], "--sun-zenith-deg"), (vec!["optics", "--light-field", "--floor-depth-m", "0"], "--floor-depth-m")] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}
