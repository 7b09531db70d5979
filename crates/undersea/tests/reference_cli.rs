//! `undersea reference`: writes the XYZ (and PNG) of the same scene flags as
//! `undersea render`, deterministically per seed; bad input exits 2.

mod common;
use common::run;

#[test]
fn reference_writes_the_image_and_repeats_with_its_seed() {
    let d = std::env::temp_dir().join(format!("undersea-reference-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let go = |name: &str, seed: &str| {
        let xyz = d.join(format!("{name}.npy"));
        let png = d.join(format!("{name}.png"));
        let (code, out, err) = run(&["reference", "--set", "terrain.kind=flat", "--set", "water.surface.wind_mps=0", "--width", "12", "--height", "8", "--spp", "32", "--seed", seed, "--xyz", xyz.to_str().unwrap(), "--out", png.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("reference 12x8 at 32 spp"), "{out}");
        assert_eq!(image::open(&png).unwrap().to_rgb8().dimensions(), (12, 8));
        std::fs::read(xyz).unwrap()
    };
    let (a, b, c) = (go("a", "7"), go("b", "7"), go("c", "8"));
    assert_eq!(a, b, "same seed, same file");
    assert_ne!(a, c);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_reference_arguments_exit_2_naming_the_field() {
    for (args, needle) in [
        (vec!["reference", "--spp", "0", "--xyz", "a.npy"], "--spp"),
        (vec!["reference", "--spp", "4", "--xyz", "a.png"], "--xyz"),
        (vec!["reference", "--spp", "4", "--xyz", "a.npy", "--set", "terrain.kind=reef"], "terrain.kind"),
        (vec!["reference", "--spp", "4", "--xyz", "a.npy", "--set", "water.ior=-1"], "water.ior"),
        (vec!["reference", "--spp", "4", "--xyz", "a.npy", "--max-events", "0"], "--max-events"),
        (vec!["reference", "--spp", "4", "--xyz", "a.npy", "--photons", "0"], "--photons"),
        (vec!["reference", "--spp", "4", "--xyz", "a.npy", "--light-trace", "some"], "--light-trace"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Under waves the sun is light-traced: the command says so, with the photon count it was given.
#[test]
fn under_waves_the_reference_light_traces_the_sun_and_says_so() {
    let d = std::env::temp_dir().join(format!("undersea-reference-lt-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let xyz = d.join("w.npy");
    for (mode, needle) in [("direct", "its direct beam light-traced with 20000 photons"), ("all", "light-traced with 20000 photons, every order")] {
        let (code, out, err) = run(&["reference", "--set", "terrain.kind=flat", "--set", "water.surface.wind_mps=5", "--width", "8", "--height", "6", "--spp", "4", "--photons", "20000", "--light-trace", mode, "--xyz", xyz.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(needle), "{mode}: {out}");
        assert!(xyz.exists());
    }
    let (code, out, err) = run(&["reference", "--set", "terrain.kind=flat", "--set", "water.surface.wind_mps=0", "--width", "8", "--height", "6", "--spp", "4", "--xyz", xyz.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("next-event estimation (flat sea)"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}
