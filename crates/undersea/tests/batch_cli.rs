//! `undersea batch`: a 50-item sweep killed part-way and restarted ends with
//! exactly 50 complete items and a 50-line manifest; shards 1/3, 2/3, 3/3
//! together give the same items as one unsharded run, without overlap.

mod common;
use common::run;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// A light scene (flat sea, 3 bands, 4 steps, 16×9) so that an item renders in well under a second.
fn sweep(dir: &Path, count: u32) -> std::path::PathBuf {
    let p = dir.join("sweep.toml");
    std::fs::write(&p, format!("set = [\"render.width=16\", \"render.height=9\", \"water.surface.wind_mps=0\", \"terrain.kind=flat\", \"water.optics.band_count=3\", \"render.march_steps=4\"]\n[random]\ncount = {count}\nseed = 5\n\"sun.zenith_deg\" = {{ min = 10.0, max = 60.0 }}\n\"water.optics.chl_mg_m3\" = {{ min = 0.05, max = 5.0, log = true }}\n")).unwrap();
    p
}

fn manifest_ids(dir: &Path) -> Vec<String> {
    let mut ids = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if name.starts_with("manifest") && name.ends_with(".jsonl") {
            for line in std::fs::read_to_string(e.path()).unwrap().lines() {
                let v: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{name}: bad line {line:?}: {e}"));
                ids.push(v["id"].as_str().unwrap().to_string());
                for f in ["png", "xyz", "scene"] {
                    assert!(dir.join(v[f].as_str().unwrap()).is_file(), "{line}");
                }
                assert!(v["params"]["sun.zenith_deg"].is_f64(), "{line}");
            }
        }
    }
    ids
}

#[test]
fn an_interrupted_batch_resumes_to_exactly_the_sweep() {
    let d = std::env::temp_dir().join(format!("undersea-batch-resume-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let s = sweep(&d, 50);
    let out = d.join("out");
    // Start the binary and kill it once some items are done.
    let mut child = Command::new(env!("CARGO_BIN_EXE_undersea")).args(["batch", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).spawn().unwrap();
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_to_string(out.join("manifest.jsonl")).map(|t| t.lines().count()).unwrap_or(0);
        if n >= 8 || t0.elapsed().as_secs() > 300 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = manifest_ids(&out).len();
    assert!((8..50).contains(&before), "killed after {before} items");
    let (code, text, err) = run(&["batch", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains(&format!("({before} already done)")) || text.contains("already done"), "{text}");
    let ids = manifest_ids(&out);
    let unique: BTreeSet<_> = ids.iter().cloned().collect();
    assert_eq!(ids.len(), 50, "one manifest line per item");
    assert_eq!(unique, (0..50).map(|i| format!("item-{i:06}")).collect::<BTreeSet<_>>());
    for id in &unique {
        assert_eq!(image::open(out.join(format!("{id}.png"))).unwrap().to_rgb8().dimensions(), (16, 9), "{id}");
    }
    // Nothing half-written is left behind.
    assert!(std::fs::read_dir(&out).unwrap().flatten().all(|e| !e.file_name().to_string_lossy().contains(".tmp-")));
    // A third run has nothing to do.
    let (code, text, _) = run(&["batch", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(code == 0 && text.contains("all 50 items"), "{text}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn shards_together_are_the_unsharded_run() {
    let d = std::env::temp_dir().join(format!("undersea-batch-shards-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let s = sweep(&d, 10);
    let (whole, sharded) = (d.join("whole"), d.join("sharded"));
    assert_eq!(run(&["batch", s.to_str().unwrap(), "--out", whole.to_str().unwrap()]).0, 0);
    let mut per_shard = Vec::new();
    for i in 1..=3 {
        let (code, _, err) = run(&["batch", s.to_str().unwrap(), "--out", sharded.to_str().unwrap(), "--shard", &format!("{i}/3")]);
        assert_eq!(code, 0, "{err}");
        per_shard.push(std::fs::read_to_string(sharded.join(format!("manifest-{i}-of-3.jsonl"))).unwrap().lines().count());
    }
    assert_eq!(per_shard, vec![4, 3, 3], "item i goes to shard i mod 3 + 1");
    let (a, b) = (manifest_ids(&whole), manifest_ids(&sharded));
    assert_eq!(b.len(), 10, "no overlap");
    assert_eq!(a.iter().collect::<BTreeSet<_>>(), b.iter().collect::<BTreeSet<_>>());
    for id in &a {
        assert_eq!(std::fs::read(whole.join(format!("{id}.npy"))).unwrap(), std::fs::read(sharded.join(format!("{id}.npy"))).unwrap(), "{id}: same image");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_batch_input_exits_2_naming_the_problem() {
    let d = std::env::temp_dir().join(format!("undersea-batch-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let bad_key = d.join("bad_key.toml");
    std::fs::write(&bad_key, "[grid]\n\"water.optics.chl_mg_m3\" = [0.1, -1.0]\n").unwrap();
    let s = sweep(&d, 2);
    for (args, needle) in [
        (vec!["batch", s.to_str().unwrap(), "--out", d.join("o").to_str().unwrap(), "--shard", "4/3"], "--shard"),
        (vec!["batch", bad_key.to_str().unwrap(), "--out", d.join("o").to_str().unwrap()], "item-000001"),
        (vec!["batch", d.join("missing.toml").to_str().unwrap(), "--out", d.join("o").to_str().unwrap()], "missing.toml"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // Nothing rendered for a sweep with a bad item.
    assert!(!d.join("o").join("item-000000.png").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_sweep_can_ask_for_ground_truth_per_item() {
    let d = std::env::temp_dir().join(format!("undersea-batch-aov-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let s = d.join("sweep.toml");
    std::fs::write(&s, "aov = [\"depth\", \"segmentation\", \"clean\"]\nset = [\"render.width=16\", \"render.height=9\", \"water.surface.wind_mps=0\", \"terrain.kind=flat\", \"water.optics.band_count=3\"]\n[grid]\n\"camera.pitch_deg\" = [-30.0, 10.0]\n").unwrap();
    let out = d.join("out");
    let (code, _, err) = run(&["batch", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(out.join("manifest.jsonl")).unwrap();
    assert_eq!(text.lines().count(), 2);
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let dir = out.join(v["aov_dir"].as_str().expect("aov_dir in the manifest"));
        for f in ["depth.npy", "segmentation.npy", "clean.npy", "camera.json"] {
            assert!(dir.join(f).is_file(), "{line}: {f}");
        }
    }
    // The same sweep with OpenEXR channels: the same floats, in .exr files.
    let s_exr = d.join("sweep_exr.toml");
    std::fs::write(&s_exr, format!("aov_format = \"exr\"\n{}", std::fs::read_to_string(&s).unwrap())).unwrap();
    let out_exr = d.join("out_exr");
    let (code, _, err) = run(&["batch", s_exr.to_str().unwrap(), "--out", out_exr.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for line in std::fs::read_to_string(out_exr.join("manifest.jsonl")).unwrap().lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let a = v["aov_dir"].as_str().unwrap();
        for name in ["depth", "segmentation", "clean"] {
            let (_, exr, _) = undersea::exr_io::read_f32(&std::fs::read(out_exr.join(a).join(format!("{name}.exr"))).unwrap()).unwrap();
            let (_, npy) = undersea::npy::read_f32(&std::fs::read(out.join(a).join(format!("{name}.npy"))).unwrap()).unwrap();
            assert_eq!(exr, npy, "{a}/{name}");
        }
    }
    for (text, needles) in [("aov = [\"colour\"]\n", ["aov", "colour"]), ("aov = [\"depth\"]\naov_format = \"tif\"\n", ["aov_format", "exr"]), ("aov_format = \"exr\"\n", ["aov_format needs aov", "aov_format"])] {
        let bad = d.join("bad.toml");
        std::fs::write(&bad, text).unwrap();
        let (code, _, err) = run(&["batch", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(code == 2 && needles.iter().all(|n| err.contains(n)), "{text}: {err}");
    }
    std::fs::remove_dir_all(&d).ok();
}
