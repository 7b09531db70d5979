//! `undersea batch SWEEP.toml --out DIR [--shard I/N]`: renders a parameter
//! sweep into a dataset — one PNG, one linear XYZ .npy and the effective scene
//! per item, and a manifest of JSON lines (every parameter and output path).
//!
//! The sweep file (docs/robotics.md):
//! ```toml
//! scene = "../scenes/default.toml"   # optional base scene, relative to this file
//! set = ["render.width=160", "render.height=90"]   # fixed overrides
//! aov = ["depth", "segmentation", "clean"]  # optional ground truth per item (DIR/item-…-aov/)
//! aov_format = "exr"                  # the channels' files: "npy" (default) or "exr"
//! [grid]                              # the Cartesian product of these values
//! "water.optics.chl_mg_m3" = [0.1, 1.0]
//! "camera.position_m" = [[0.0, -5.0, 0.0], [0.0, -12.0, 0.0]]
//! [random]                            # then `count` seeded samples, uniform or log-uniform
//! count = 10
//! seed = 7
//! "sun.zenith_deg" = { min = 10.0, max = 60.0 }
//! "water.optics.chl_mg_m3" = { min = 0.05, max = 5.0, log = true }
//! ```
//! Items: the grid's product (one item if no grid), then the random samples;
//! item i is `item-00000i`. Every item's scene is built and validated before
//! anything renders (a bad key or value fails at once, naming the item and key).
//!
//! Robustness: each output is written atomically, and the manifest line is
//! appended (and synced) after the item's files, so an interrupted run leaves
//! complete items only; a rerun skips every item whose manifest line and files
//! exist. `--shard I/N` renders the items i with i mod N = I − 1 and writes
//! `manifest-I-of-N.jsonl`: the shards partition the sweep exactly and can run
//! on separate machines into one shared folder (a Slurm array or a Kubernetes
//! indexed job, docs/robotics.md).

use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use serde::{Deserialize, Serialize};
use undersea_ocean::rng::Rng;
use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;
use undersea_scene::{load_scene, Scene};

use crate::cli::CliError;
use crate::render_cmd::{gpu_error, write_png};

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// The sweep (TOML).
    pub sweep: PathBuf,
    /// Output folder (created; shared by all shards).
    #[arg(long)]
    pub out: PathBuf,
    /// Render only shard I of N (1-based): the items i with i mod N = I − 1.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Afterwards, write COCO instance annotations (RLE masks, boxes) of every finished item in the folder (the sweep needs aov = ["instance", …]).
    #[arg(long, value_name = "FILE.json")]
    pub coco: Option<PathBuf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scene: Option<PathBuf>,
    #[serde(default)]
    set: Vec<String>,
    /// Ground-truth channels per item (`undersea render --aov` names).
    #[serde(default)]
    aov: Vec<String>,
    /// Their file format (`undersea render --aov-format`).
    aov_format: Option<crate::aov::AovFormat>,
    #[serde(default)]
    grid: BTreeMap<String, Vec<toml::Value>>,
    random: Option<RandomSection>,
}

#[derive(Debug, Deserialize)]
struct RandomSection {
    count: u32,
    seed: u64,
    #[serde(flatten)]
    ranges: BTreeMap<String, Range>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Range {
    min: f64,
    max: f64,
    #[serde(default)]
    log: bool,
}

/// One item of the sweep: its index and the --set values that make it.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub index: usize,
    pub params: BTreeMap<String, toml::Value>,
}

impl Item {
    pub fn id(&self) -> String {
        format!("item-{:06}", self.index)
    }
}

/// The manifest line of a finished item.
#[derive(Debug, Serialize, Deserialize)]
pub struct ManifestLine {
    pub id: String,
    pub index: usize,
    pub params: BTreeMap<String, serde_json::Value>,
    pub png: String,
    pub xyz: String,
    pub scene: String,
    /// The item's ground-truth folder (channels + camera.json), when the sweep asks for them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aov_dir: Option<String>,
    pub render_ms: f64,
}

/// Most items one sweep may have.
pub const MAX_ITEMS: usize = 1_000_000;

fn usage(msg: String) -> CliError {
    CliError::Usage(msg)
}

/// Parses `I/N` (1 ≤ I ≤ N ≤ 100000).
pub fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || usage(format!("--shard: '{s}' is not I/N with 1 ≤ I ≤ N ≤ 100000 (e.g. 2/8)"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if i == 0 || n == 0 || i > n || n > 100_000 {
        return Err(bad());
    }
    Ok((i, n))
}

/// The items of a sweep (grid product, then random samples), validated in shape.
pub fn items(sweep_text: &str, origin: &str) -> Result<(Vec<Item>, Option<PathBuf>, Vec<String>), CliError> {
    let sweep = parse(sweep_text, origin)?;
    Ok((expand(&sweep, origin)?, sweep.scene, sweep.set))
}

fn parse(sweep_text: &str, origin: &str) -> Result<SweepFile, CliError> {
    toml::from_str(sweep_text).map_err(|e| usage(format!("{origin}: {}", e.to_string().replace('\n', " "))))
}

fn expand(sweep: &SweepFile, origin: &str) -> Result<Vec<Item>, CliError> {
    let mut items: Vec<BTreeMap<String, toml::Value>> = vec![BTreeMap::new()];
    for (key, values) in &sweep.grid {
        if values.is_empty() {
            return Err(usage(format!("{origin}: grid.\"{key}\" has no values (give at least one)")));
        }
        items = items.into_iter().flat_map(|base| values.iter().map(move |v| {
            let mut m = base.clone();
            m.insert(key.clone(), v.clone());
            m
        })).collect();
        if items.len() > MAX_ITEMS {
            return Err(usage(format!("{origin}: the grid has more than {MAX_ITEMS} items")));
        }
    }
    if sweep.grid.is_empty() && sweep.random.is_some() {
        items.clear();
    }
    if let Some(r) = &sweep.random {
        if r.count as usize + items.len() > MAX_ITEMS {
            return Err(usage(format!("{origin}: random.count {} makes more than {MAX_ITEMS} items", r.count)));
        }
        for (key, range) in &r.ranges {
            if !(range.min.is_finite() && range.max.is_finite() && range.min <= range.max) || (range.log && range.min <= 0.0) {
                return Err(usage(format!("{origin}: random.\"{key}\" needs finite min ≤ max{}, got {} to {}", if range.log { " and min > 0 (log)" } else { "" }, range.min, range.max)));
            }
        }
        let mut rng = Rng::new(r.seed);
        for _ in 0..r.count {
            let mut m = BTreeMap::new();
            for (key, range) in &r.ranges {
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                let v = if range.log { (range.min.ln() + u * (range.max.ln() - range.min.ln())).exp() } else { range.min + u * (range.max - range.min) };
                m.insert(key.clone(), toml::Value::Float(v));
            }
            items.push(m);
        }
    }
    Ok(items.into_iter().enumerate().map(|(index, params)| Item { index, params }).collect())
}

/// The `KEY=VALUE` of one parameter (TOML syntax for the value).
fn set_string(key: &str, v: &toml::Value) -> String {
    format!("{key}={v}")
}

fn json(v: &toml::Value) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

/// After an interruption: drops a manifest line cut short (so the next one
/// does not glue onto it) and this shard's temporary files of unfinished
/// writes (one process per shard at a time).
fn repair(dir: &Path, manifest_name: &str, shard: usize, count: usize) -> Result<(), CliError> {
    let path = dir.join(manifest_name);
    if let Ok(bytes) = std::fs::read(&path) {
        if !bytes.is_empty() && bytes.last() != Some(&b'\n') {
            let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            crate::output::write_atomically(&path, |w| Ok(w.write_all(&bytes[..keep])?))?;
        }
    }
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            // Only this shard's items: other shards may be writing into the same folder.
            let index = name.strip_prefix(".item-").and_then(|r| r.get(..6)).and_then(|d| d.parse::<usize>().ok());
            if let (Some(i), true) = (index, name.contains(".tmp-")) {
                if i % count == shard - 1 {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
    Ok(())
}

/// The ids already finished in `dir` (manifest lines whose files exist).
fn finished(dir: &Path) -> Result<HashSet<String>, CliError> {
    let mut done = HashSet::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(done) };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if !(name.starts_with("manifest") && name.ends_with(".jsonl")) {
            continue;
        }
        let text = std::fs::read_to_string(e.path()).with_context(|| format!("read {}", e.path().display()))?;
        for line in text.lines() {
            // A line cut by an interruption does not parse: its item renders again.
            if let Ok(m) = serde_json::from_str::<ManifestLine>(line) {
                let aov_done = m.aov_dir.as_ref().is_none_or(|a| dir.join(a).join("camera.json").is_file());
                if aov_done && [&m.png, &m.xyz, &m.scene].iter().all(|f| dir.join(f).is_file()) {
                    done.insert(m.id);
                }
            }
        }
    }
    Ok(done)
}

pub fn run(args: &BatchArgs, out: &mut dyn Write) -> Result<(), CliError> {
    run_until(args, out, &|| false)
}

/// [`run`], stopping before the next item once `stop()` says so (the Python
/// package's Ctrl-C): the items done so far stay complete, and a rerun resumes.
pub fn run_until(args: &BatchArgs, out: &mut dyn Write, stop: &dyn Fn() -> bool) -> Result<(), CliError> {
    if let Some(c) = &args.coco {
        // The file may go into the output folder, which the batch makes.
        crate::output::check_file_target_in("--coco", c, &[args.out.as_path()])?;
    }
    render_items(args, out, stop)?;
    if let Some(c) = &args.coco {
        let n = crate::coco::write(&args.out, c)?;
        writeln!(out, "batch: {n} instance annotations -> {}", c.display()).context("write")?;
    }
    Ok(())
}

fn render_items(args: &BatchArgs, out: &mut dyn Write, stop: &dyn Fn() -> bool) -> Result<(), CliError> {
    let (shard, count) = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (1, 1),
    };
    crate::output::check_dir_target("--out", &args.out)?;
    let text = undersea_scene::read_text_file(&args.sweep).map_err(|e| usage(e.to_string()))?;
    let origin = args.sweep.display().to_string();
    let sweep = parse(&text, &origin)?;
    let all = expand(&sweep, &origin)?;
    let (base, fixed) = (sweep.scene.clone(), sweep.set.clone());
    let aovs = if sweep.aov.is_empty() { Vec::new() } else { crate::aov::Aov::parse_list(&sweep.aov.join(",")).map_err(|e| usage(format!("{origin}: aov: {e}")))? };
    if args.coco.is_some() && !aovs.contains(&crate::aov::Aov::Instance) {
        return Err(usage(format!("--coco: {origin} must ask for the instance channel: aov = [\"instance\", …]")));
    }
    if sweep.aov_format.is_some() && aovs.is_empty() {
        return Err(usage(format!("{origin}: aov_format needs aov = [...] (it is the format of those channels)")));
    }
    let aov_format = sweep.aov_format.unwrap_or_default();
    let base = base.map(|p| args.sweep.parent().unwrap_or(Path::new(".")).join(p));
    // Build and validate every item's scene first.
    let mut scenes: Vec<(Item, Scene)> = Vec::new();
    for item in all.into_iter().filter(|it| it.index % count == shard - 1) {
        let mut sets = fixed.clone();
        sets.extend(item.params.iter().map(|(k, v)| set_string(k, v)));
        let scene = load_scene(base.as_deref(), &sets).map_err(|e| usage(format!("{} {}: {e}", args.sweep.display(), item.id())))?;
        scenes.push((item, scene));
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    let manifest_name = if count == 1 { "manifest.jsonl".to_string() } else { format!("manifest-{shard}-of-{count}.jsonl") };
    repair(&args.out, &manifest_name, shard, count)?;
    let done = finished(&args.out)?;
    let todo: Vec<&(Item, Scene)> = scenes.iter().filter(|(it, _)| !done.contains(&it.id())).collect();
    let skipped = scenes.len() - todo.len();
    if todo.is_empty() {
        writeln!(out, "batch: all {} items of this shard are done in {}", scenes.len(), args.out.display()).context("write")?;
        return Ok(());
    }
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    let renderer = Renderer::new(ctx.clone());
    let mut manifest = std::fs::OpenOptions::new().create(true).append(true).open(args.out.join(&manifest_name)).with_context(|| format!("open {manifest_name}"))?;
    let bar = indicatif::ProgressBar::new(todo.len() as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} items, {elapsed} elapsed, ETA {eta}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
    for (item, scene) in todo {
        if stop() {
            bar.finish_and_clear();
            return Err(CliError::Runtime(anyhow::anyhow!("batch: interrupted; the finished items are complete, and a rerun resumes")));
        }
        let t0 = std::time::Instant::now();
        let id = item.id();
        let aov_dir = (!aovs.is_empty()).then(|| format!("{id}-aov"));
        let img = match &aov_dir {
            None => renderer.render(scene).map_err(gpu_error)?,
            Some(d) => crate::aov::render_with(ctx.clone(), scene, &args.out.join(d), &aovs, aov_format)?,
        };
        let render_ms = t0.elapsed().as_secs_f64() * 1e3;
        let (png, xyz, toml_name) = (format!("{id}.png"), format!("{id}.npy"), format!("{id}.toml"));
        write_png(&args.out.join(&png), &img, &scene.render)?;
        crate::exr_io::write_xyz(&args.out.join(&xyz), img.width, img.height, &img.xyz)?;
        crate::output::write_atomically(&args.out.join(&toml_name), |w| Ok(w.write_all(scene.to_toml().as_bytes())?))?;
        let line = ManifestLine { id, index: item.index, params: item.params.iter().map(|(k, v)| (k.clone(), json(v))).collect(), png, xyz, scene: toml_name, aov_dir, render_ms };
        let mut text = serde_json::to_string(&line).context("manifest line")?;
        text.push('\n');
        manifest.write_all(text.as_bytes()).context("append to the manifest")?;
        manifest.sync_data().context("sync the manifest")?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    writeln!(out, "batch: rendered {} items ({} already done) of shard {shard}/{count} into {} ({manifest_name})", scenes.len() - skipped, skipped, args.out.display()).context("write")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SWEEP: &str = r#"
set = ["render.width=8"]
[grid]
"water.optics.chl_mg_m3" = [0.1, 1.0, 3.0]
"camera.position_m" = [[0.0, -5.0, 0.0], [0.0, -12.0, 0.0]]
[random]
count = 4
seed = 9
"sun.zenith_deg" = { min = 10.0, max = 60.0 }
"#;

    #[test]
    fn a_grid_is_its_product_then_the_random_samples_follow() {
        let (items, _, set) = items(SWEEP, "t").unwrap();
        assert_eq!(set, vec!["render.width=8".to_string()]);
        assert_eq!(items.len(), 3 * 2 + 4);
        assert!(items[..6].iter().all(|i| i.params.len() == 2));
        let z: Vec<f64> = items[6..].iter().map(|i| i.params["sun.zenith_deg"].as_float().unwrap()).collect();
        assert!(z.iter().all(|v| (10.0..=60.0).contains(v)));
        // Seeded: the same file gives the same samples.
        assert_eq!(items, super::items(SWEEP, "t").unwrap().0);
        assert_eq!(set_string("camera.position_m", &items[0].params["camera.position_m"]), "camera.position_m=[0.0, -5.0, 0.0]");
    }

    #[test]
    fn shards_partition_the_items() {
        let (items, _, _) = items(SWEEP, "t").unwrap();
        let mut seen = vec![0; items.len()];
        for i in 1..=3 {
            for it in items.iter().filter(|it| it.index % 3 == i - 1) {
                seen[it.index] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "1/200000"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_sweeps_name_the_problem() {
        for (text, needle) in [
            ("[grid]\n\"sun.zenith_deg\" = []", "no values"),
            ("[random]\ncount = 2\nseed = 1\n\"x\" = { min = 2.0, max = 1.0 }", "min ≤ max"),
            ("[random]\ncount = 2\nseed = 1\n\"x\" = { min = 0.0, max = 1.0, log = true }", "min > 0"),
            ("colour = 3", "colour"),
        ] {
            let e = items(text, "sweep.toml").unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("sweep.toml"), "{text}: {e}");
        }
    }
}
