//! COCO-style instance annotations of a batch dataset (`undersea batch SWEEP
//! --out DIR --coco FILE.json`; Lin et al. 2014, the format of
//! cocodataset.org/#format-data): one image per manifest line, one annotation
//! per object visible in it (its `instance` mask as uncompressed RLE, its box,
//! its pixel count as the area), one category per distinct label over the
//! whole dataset. Read from what the batch wrote: the manifests, each item's
//! camera.json (the objects' labels, boxes and pixel counts) and its `instance`
//! channel, so that the file can be made again for a finished folder.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use crate::batch_cmd::ManifestLine;
use crate::cli::CliError;

#[derive(Serialize)]
struct Image {
    id: usize,
    file_name: String,
    width: u32,
    height: u32,
}

#[derive(Serialize)]
struct Rle {
    /// [height, width].
    size: [u32; 2],
    /// Run lengths over the mask in column-major order, starting with a run of zeros.
    counts: Vec<u32>,
}

#[derive(Serialize)]
struct Annotation {
    id: usize,
    image_id: usize,
    category_id: usize,
    segmentation: Rle,
    area: u64,
    /// [x, y, width, height] in pixels.
    bbox: [u32; 4],
    iscrowd: u8,
    /// The object's index + 1 in the item's scene (its `instance` id).
    instance: u32,
}

#[derive(Serialize)]
struct Category {
    id: usize,
    name: String,
}

#[derive(Serialize)]
struct Coco {
    info: serde_json::Value,
    images: Vec<Image>,
    annotations: Vec<Annotation>,
    categories: Vec<Category>,
}

/// COCO's uncompressed RLE of `mask` (row-major [h, w]): runs in column-major order, zeros first.
pub fn rle(mask: &[bool], w: usize, h: usize) -> Vec<u32> {
    let mut counts = Vec::new();
    let (mut current, mut run) = (false, 0u32);
    for x in 0..w {
        for y in 0..h {
            let v = mask[y * w + x];
            if v != current {
                counts.push(run);
                current = v;
                run = 0;
            }
            run += 1;
        }
    }
    counts.push(run);
    counts
}

fn usage(m: String) -> CliError {
    CliError::Usage(format!("--coco: {m}"))
}

/// Writes the annotations of every finished item in `dir` to `file` (atomically); the number of annotations.
pub fn write(dir: &Path, file: &Path) -> Result<usize, CliError> {
    let mut lines: Vec<ManifestLine> = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("read {}", dir.display()))? {
        let entry = entry.context("read the folder")?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("manifest") && name.ends_with(".jsonl") {
            let text = std::fs::read_to_string(entry.path()).with_context(|| format!("read {name}"))?;
            lines.extend(text.lines().filter_map(|l| serde_json::from_str::<ManifestLine>(l).ok()));
        }
    }
    lines.sort_by_key(|l| l.index);
    let mut categories: BTreeMap<String, usize> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    let (mut images, mut annotations) = (Vec::new(), Vec::new());
    for line in &lines {
        let Some(aov_dir) = &line.aov_dir else {
            return Err(usage(format!("{}: has no ground truth; the sweep needs aov = [\"instance\", …]", line.id)));
        };
        let aov = dir.join(aov_dir);
        let cam: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(aov.join("camera.json")).with_context(|| format!("read {aov_dir}/camera.json"))?).with_context(|| format!("parse {aov_dir}/camera.json"))?;
        let (w, h) = (cam["width"].as_u64().unwrap_or(0) as usize, cam["height"].as_u64().unwrap_or(0) as usize);
        let channel = cam["channels"].as_array().and_then(|c| c.iter().find(|c| c["name"] == "instance")).and_then(|c| c["file"].as_str()).ok_or_else(|| usage(format!("{}: no instance channel; the sweep needs aov = [\"instance\", …]", line.id)))?;
        let bytes = std::fs::read(aov.join(channel)).with_context(|| format!("read {aov_dir}/{channel}"))?;
        let (shape, ids) = if channel.ends_with(".exr") { crate::exr_io::read_f32(&bytes).map(|(s, d, _)| (s, d)) } else { crate::npy::read_f32(&bytes) }.map_err(|e| usage(format!("{aov_dir}/{channel}: {e}")))?;
        if shape != [h, w] {
            return Err(usage(format!("{aov_dir}/{channel}: shape {shape:?}, camera.json says [{h}, {w}]")));
        }
        let image_id = images.len() + 1;
        images.push(Image { id: image_id, file_name: line.png.clone(), width: w as u32, height: h as u32 });
        for o in cam["objects"].as_array().into_iter().flatten() {
            let (Some(instance), Some(label), Some(b)) = (o["instance"].as_u64(), o["label"].as_str(), o["bbox_px"].as_array()) else { continue };
            let b: Vec<u32> = b.iter().map(|v| v.as_u64().unwrap_or(0) as u32).collect();
            let category_id = *categories.entry(label.to_string()).or_insert_with(|| {
                order.push(label.to_string());
                order.len()
            });
            let mask: Vec<bool> = ids.iter().map(|&v| v == instance as f32).collect();
            annotations.push(Annotation {
                id: annotations.len() + 1,
                image_id,
                category_id,
                segmentation: Rle { size: [h as u32, w as u32], counts: rle(&mask, w, h) },
                area: mask.iter().filter(|&&m| m).count() as u64,
                bbox: [b[0], b[1], b[2] - b[0], b[3] - b[1]],
                iscrowd: 0,
                instance: instance as u32,
            });
        }
    }
    let coco = Coco {
        info: serde_json::json!({ "description": format!("undersea batch {}", dir.display()), "version": env!("CARGO_PKG_VERSION") }),
        images,
        categories: order.iter().enumerate().map(|(i, n)| Category { id: i + 1, name: n.clone() }).collect(),
        annotations,
    };
    let text = serde_json::to_string(&coco).context("COCO JSON")?;
    crate::output::write_atomically(file, |w| Ok(w.write_all(text.as_bytes())?))?;
    Ok(coco.annotations.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rle_runs_go_down_the_columns_and_start_with_zeros() {
        // 3 × 2 (h × w), row-major: [1 0 / 1 1 / 0 1] → columns (1,1,0), (0,1,1).
        let m = [true, false, true, true, false, true];
        assert_eq!(rle(&m, 2, 3), vec![0, 2, 2, 2]);
        assert_eq!(rle(&[false; 4], 2, 2), vec![4]);
    }
}
