//! `undersea evaluate`: writes the report with every case, its pictures and the
//! caustics comparison; bad input exits 2 naming the flag.

mod common;
use common::run;

#[test]
fn evaluate_writes_the_report_and_the_pictures() {
    let d = std::env::temp_dir().join(format!("undersea-evaluate-{}", std::process::id()));
    let report = d.join("EVALUATION.md");
    let (code, out, err) = run(&["evaluate", "--out-dir", d.join("pictures").to_str().unwrap(), "--report", report.to_str().unwrap(), "--width", "16", "--height", "10", "--spp", "16", "--photons", "512"]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&report).unwrap();
    for case in ["water_chl_0.05", "water_chl_0.5", "water_chl_5", "snell_window", "floor_5m", "floor_10m", "floor_20m"] {
        assert!(text.contains(&format!("| {case} |")), "{case} missing from the report");
        assert_eq!(image::open(d.join("pictures").join(format!("{case}.png"))).unwrap().to_rgb8().dimensions(), (96, 20), "{case}: real-time | reference | ΔE at 2×");
        assert!(out.contains(case), "{out}");
    }
    assert!(text.contains("Headline") && text.contains("× the real-time frame"), "{text}");
    // Flux is conserved by the GPU maps and by the light tracer alike.
    let floor = out.lines().find(|l| l.starts_with("floor map")).expect("floor map line");
    let mean: Vec<f64> = floor.split("mean ").nth(1).unwrap().split(" vs ").map(|v| v.trim().parse().unwrap()).collect();
    assert!((mean[0] - 1.0).abs() < 0.01 && (mean[1] - 1.0).abs() < 0.01, "{floor}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_evaluate_arguments_exit_2_naming_the_flag() {
    for (args, needle) in [(vec!["evaluate", "--spp", "1"], "--spp"), (vec!["evaluate", "--width", "5000"], "--width"), (vec!["evaluate", "--photons", "2"], "--photons")] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
