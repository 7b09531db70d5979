//! `undersea evaluate`: writes the report with every case, its pictures and the
//! caustics comparison; bad input exits 2 naming the flag.

mod common;
use common::run;

#[test]
fn evaluate_writes_the_report_and_the_pictures() {
    let d = std::env::temp_dir().join(format!("undersea-evaluate-{}", std::process::id()));
    let report = d.join("EVALUATION.md");
    let (code, out, err) = run(&["evaluate", "--out-dir", d.join("pictures").to_str().unwrap(), "--report", report.to_str().unwrap(), "--width", "16", "--height", "10", "--spp", "16", "--photons", "512", "--grid", "ci", "--grid-width", "12", "--grid-height", "6", "--grid-spp", "16", "--grid-max-spp", "64"]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&report).unwrap();
    for case in ["water_chl_0.05", "water_chl_0.5", "water_chl_5", "snell_window", "floor_5m", "floor_10m", "floor_20m", "rig_light"] {
        assert!(text.contains(&format!("| {case} |")), "{case} missing from the report");
        assert_eq!(image::open(d.join("pictures").join(format!("{case}.png"))).unwrap().to_rgb8().dimensions(), (96, 20), "{case}: real-time | reference | ΔE at 2×");
        assert!(out.contains(case), "{out}");
    }
    assert!(text.contains("Headline") && text.contains("× the real-time frame"), "{text}");
    // The light-field grid's CI subset: four cases, each a row of its table.
    assert!(text.contains("## The light field over a grid") && text.contains("of 4 cases meet all three"), "{text}");
    assert_eq!(text.lines().filter(|l| l.starts_with("| -90 |") || l.starts_with("| -45 |") || l.starts_with("| +0 |") || l.starts_with("| +30 |")).count(), 4, "{text}");
    // Flux is conserved by the GPU maps and by the light tracer alike.
    let floor = out.lines().find(|l| l.starts_with("floor map")).expect("floor map line");
    let mean: Vec<f64> = floor.split("mean ").nth(1).unwrap().split(" vs ").map(|v| v.trim().parse().unwrap()).collect();
    assert!((mean[0] - 1.0).abs() < 0.01 && (mean[1] - 1.0).abs() < 0.01, "{floor}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_evaluate_arguments_exit_2_naming_the_flag() {
    for (args, needle) in [(vec!["evaluate", "--spp", "1"], "--spp"), (vec!["evaluate", "--width", "5000"], "--width"), (vec!["evaluate", "--photons", "2"], "--photons"), (vec!["evaluate", "--grid-spp", "1"], "--grid-spp"), (vec!["evaluate", "--grid-height", "2"], "--grid-height"), (vec!["evaluate", "--grid", "some"], "--grid")] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn the_real_time_water_colour_and_floor_meet_the_reference_bars() {
    // Issue 14's bars on the evaluation scenes at a small size (means converge
    // fast): water-column colour ΔE2000 ≤ 1.5 and floor luminance within 5%
    // (with the radiative-transfer light field; the isotropic term it replaced
    // needed ΔE 3.5 and 12%).
    let d = std::env::temp_dir().join(format!("undersea-evaluate-bars-{}", std::process::id()));
    let report = d.join("EVALUATION.md");
    let (code, out, err) = run(&["evaluate", "--out-dir", d.join("pictures").to_str().unwrap(), "--report", report.to_str().unwrap(), "--width", "48", "--height", "27", "--spp", "256", "--photons", "256", "--grid", "none"]);
    assert_eq!(code, 0, "{err}");
    let field = |line: &str, key: &str| -> f64 { line.split(key).nth(1).unwrap().split_whitespace().next().unwrap().trim_end_matches('%').parse().unwrap() };
    for line in out.lines().filter(|l| l.starts_with("water_") || l.starts_with("floor_")) {
        let (de, lum) = (field(line, "ΔE(mean colour)"), field(line, "luminance"));
        eprintln!("{line}");
        if line.starts_with("water_") {
            assert!(de <= 1.5, "water colour beyond ΔE 1.5: {line}");
        } else {
            assert!(lum.abs() <= 5.0, "floor luminance beyond 5%: {line}");
        }
    }
    std::fs::remove_dir_all(&d).ok();
}
