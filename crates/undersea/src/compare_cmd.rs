//! `undersea compare A.npy B.npy`: how far image B is from the reference A,
//! both linear CIE XYZ (H × W × 3 float32, as `undersea render --xyz` writes).
//!
//! Exposure normalisation (stated, the same for both images): colours are
//! taken relative to a white of luminance Y_w = mean Y(A) / 0.18 with the D65
//! chromaticity — the reference's mean maps to 18% grey; B is not rescaled, so
//! a brightness error shows as one.
//!
//! Figures: mean and 95th-percentile CIEDE2000; the relative error of the mean
//! luminance, (Ȳ_B − Ȳ_A)/Ȳ_A; the RMSE of Y over 8×8 blocks (block means
//! compared, relative to Ȳ_A: noise below the block size does not count) as
//! mean and worst block; the same per region of a 3 × 3 grid; with `--mask
//! FILE.npy` (an [H, W] id image: the `instance`, `semantic` or
//! `segmentation` AOV) ΔE2000 and the luminance error per id, over its pixels.
//! `--diff FILE.png`
//! writes the per-pixel ΔE2000 in false colour (black 0, blue 1, green 3,
//! yellow 6, red ≥ 10).

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use serde::Serialize;
use undersea_optics::colour::{d65_white_xyz, delta_e_2000, lab_from_xyz};

use crate::cli::CliError;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The reference image (XYZ, .npy or .exr).
    pub reference: PathBuf,
    /// The image to judge (XYZ, .npy or .exr, same size).
    pub image: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the per-pixel ΔE2000 as a false-colour PNG.
    #[arg(long, value_name = "FILE.png")]
    pub diff: Option<PathBuf>,
    /// An [H, W] id image (.npy, e.g. the `instance` AOV): the figures per id too.
    #[arg(long, value_name = "FILE.npy")]
    pub mask: Option<PathBuf>,
}

/// The figures over the pixels of one id of a mask.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MaskStats {
    pub id: f32,
    pub pixels: usize,
    pub delta_e_mean: f64,
    pub delta_e_p95: f64,
    pub luminance_rel_error: f64,
    /// ΔE2000 between the two images' mean colours over the id's pixels (per-pixel noise averages out).
    pub mean_colour_delta_e: f64,
}

/// Per distinct id of `mask` (ascending): ΔE2000 and the mean-luminance error over its pixels.
pub fn masked(a: &XyzImage, b: &XyzImage, de: &[f64], mask: &[f32], white_y: f64) -> Vec<MaskStats> {
    let d65 = d65_white_xyz();
    let white = [d65[0] / d65[1] * white_y, white_y, d65[2] / d65[1] * white_y];
    let mut ids: Vec<f32> = mask.to_vec();
    ids.sort_by(f32::total_cmp);
    ids.dedup();
    ids.iter()
        .map(|&id| {
            let px: Vec<usize> = (0..mask.len()).filter(|&i| mask[i] == id).collect();
            let ya: f64 = px.iter().map(|&i| a.xyz[i][1]).sum();
            let yb: f64 = px.iter().map(|&i| b.xyz[i][1]).sum();
            let des: Vec<f64> = px.iter().map(|&i| de[i]).collect();
            let mean = |im: &XyzImage| -> [f64; 3] { std::array::from_fn(|c| px.iter().map(|&i| im.xyz[i][c]).sum::<f64>() / px.len().max(1) as f64) };
            MaskStats {
                id,
                pixels: px.len(),
                delta_e_mean: des.iter().sum::<f64>() / px.len().max(1) as f64,
                delta_e_p95: percentile(des, 0.95),
                luminance_rel_error: if ya > 0.0 { (yb - ya) / ya } else { 0.0 },
                mean_colour_delta_e: delta_e_2000(lab_from_xyz(mean(a), white), lab_from_xyz(mean(b), white)),
            }
        })
        .collect()
}

/// Statistics of one region.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RegionStats {
    /// x0, y0, x1, y1 (pixels, exclusive end).
    pub rect: [usize; 4],
    pub delta_e_mean: f64,
    pub delta_e_p95: f64,
    pub luminance_rel_error: f64,
    pub block_rmse_mean: f64,
    pub block_rmse_max: f64,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CompareReport {
    pub width: usize,
    pub height: usize,
    /// Y of the normalisation white (mean Y of the reference / 0.18).
    pub white_luminance: f64,
    pub image: RegionStats,
    /// 3 × 3 grid, row-major from the top left.
    pub regions: Vec<RegionStats>,
    /// Per id of `--mask` (empty without one).
    pub masks: Vec<MaskStats>,
}

/// An XYZ image: row-major pixels.
pub struct XyzImage {
    pub width: usize,
    pub height: usize,
    pub xyz: Vec<[f64; 3]>,
}

/// Reads an XYZ image (.npy, or .exr as `--xyz FILE.exr` writes it) with shape (H, W, 3); errors name the file.
pub fn read_xyz(path: &std::path::Path) -> Result<XyzImage, CliError> {
    if !path.is_file() {
        return Err(CliError::Usage(format!("{}: not a regular file (an XYZ image, .npy or .exr, is expected)", path.display())));
    }
    let bytes = std::fs::read(path).map_err(|e| CliError::Usage(format!("{}: cannot read: {e}", path.display())))?;
    let (shape, data) = crate::exr_io::read_xyz(path, &bytes).map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    if shape.len() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(CliError::Usage(format!("{}: shape {shape:?} is not (height, width, 3) XYZ", path.display())));
    }
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(CliError::Usage(format!("{}: value {} at index {i} is not finite", path.display(), data[i])));
    }
    Ok(XyzImage { width: shape[1], height: shape[0], xyz: data.chunks_exact(3).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]).collect() })
}

fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Per-pixel ΔE2000 of `b` against `a` relative to the white of luminance `white_y`.
pub fn delta_e_map(a: &XyzImage, b: &XyzImage, white_y: f64) -> Vec<f64> {
    let d65 = d65_white_xyz();
    let white = [d65[0] / d65[1] * white_y, white_y, d65[2] / d65[1] * white_y];
    a.xyz.iter().zip(&b.xyz).map(|(p, q)| delta_e_2000(lab_from_xyz(*p, white), lab_from_xyz(*q, white))).collect()
}

fn region(a: &XyzImage, b: &XyzImage, de: &[f64], rect: [usize; 4], mean_y_ref: f64) -> RegionStats {
    let [x0, y0, x1, y1] = rect;
    let idx = |x: usize, y: usize| y * a.width + x;
    let (mut ya, mut yb, mut des) = (0.0, 0.0, Vec::new());
    for y in y0..y1 {
        for x in x0..x1 {
            ya += a.xyz[idx(x, y)][1];
            yb += b.xyz[idx(x, y)][1];
            des.push(de[idx(x, y)]);
        }
    }
    let n = des.len().max(1) as f64;
    let mut blocks = Vec::new();
    for by in (y0..y1).step_by(8) {
        for bx in (x0..x1).step_by(8) {
            let (mut sq, mut m) = (0.0, 0.0);
            for y in by..(by + 8).min(y1) {
                for x in bx..(bx + 8).min(x1) {
                    let (p, q) = (a.xyz[idx(x, y)][1], b.xyz[idx(x, y)][1]);
                    sq += (p - q).powi(2);
                    m += 1.0;
                }
            }
            blocks.push((sq / m).sqrt() / mean_y_ref);
        }
    }
    RegionStats {
        rect,
        delta_e_mean: des.iter().sum::<f64>() / n,
        delta_e_p95: percentile(des, 0.95),
        luminance_rel_error: if ya > 0.0 { (yb - ya) / ya } else { 0.0 },
        block_rmse_mean: blocks.iter().sum::<f64>() / blocks.len().max(1) as f64,
        block_rmse_max: blocks.iter().copied().fold(0.0, f64::max),
    }
}

/// The report of `b` against the reference `a` (same size), and the ΔE map.
pub fn compare(a: &XyzImage, b: &XyzImage) -> (CompareReport, Vec<f64>) {
    let n = a.xyz.len() as f64;
    let mean_y = a.xyz.iter().map(|p| p[1]).sum::<f64>() / n;
    let white_y = (mean_y / 0.18).max(1e-30);
    let de = delta_e_map(a, b, white_y);
    let (w, h) = (a.width, a.height);
    let whole = region(a, b, &de, [0, 0, w, h], mean_y);
    let mut regions = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            regions.push(region(a, b, &de, [i * w / 3, j * h / 3, (i + 1) * w / 3, (j + 1) * h / 3], mean_y));
        }
    }
    (CompareReport { width: w, height: h, white_luminance: white_y, image: whole, regions, masks: Vec::new() }, de)
}

/// False colour of a ΔE2000 value: black 0, blue 1, green 3, yellow 6, red ≥ 10.
pub fn false_colour(de: f64) -> [u8; 3] {
    const STOPS: [(f64, [f64; 3]); 5] = [(0.0, [0.0, 0.0, 0.0]), (1.0, [0.0, 0.3, 1.0]), (3.0, [0.0, 0.9, 0.2]), (6.0, [1.0, 0.9, 0.0]), (10.0, [1.0, 0.0, 0.0])];
    let d = de.clamp(0.0, 10.0);
    let k = STOPS.windows(2).position(|s| d <= s[1].0).unwrap_or(3);
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let t = (d - a.0) / (b.0 - a.0);
    std::array::from_fn(|c| ((a.1[c] + t * (b.1[c] - a.1[c])) * 255.0).round() as u8)
}

pub fn run(args: &CompareArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(p) = &args.diff {
        if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
            return Err(CliError::Usage(format!("--diff: '{}' must end in .png", p.display())));
        }
        crate::output::check_file_target("--diff", p)?;
    }
    let (a, b) = (read_xyz(&args.reference)?, read_xyz(&args.image)?);
    if (a.width, a.height) != (b.width, b.height) {
        return Err(CliError::Usage(format!("{}: {}×{} differs from the reference's {}×{}", args.image.display(), b.width, b.height, a.width, a.height)));
    }
    let (mut report, de) = compare(&a, &b);
    if let Some(p) = &args.mask {
        let bytes = std::fs::read(p).map_err(|e| CliError::Usage(format!("--mask: {}: cannot read: {e}", p.display())))?;
        let (shape, ids) = crate::npy::read_f32(&bytes).map_err(|e| CliError::Usage(format!("--mask: {}: {e}", p.display())))?;
        if shape != [a.height, a.width] {
            return Err(CliError::Usage(format!("--mask: {}: shape {shape:?} is not the images' [{}, {}]", p.display(), a.height, a.width)));
        }
        report.masks = masked(&a, &b, &de, &ids, report.white_luminance);
    }
    if let Some(p) = &args.diff {
        let mut img = image::RgbImage::new(a.width as u32, a.height as u32);
        for (i, d) in de.iter().enumerate() {
            img.put_pixel((i % a.width) as u32, (i / a.width) as u32, image::Rgb(false_colour(*d)));
        }
        crate::output::write_png(p, &img)?;
    }
    if args.json {
        serde_json::to_writer(&mut *out, &report).context("write JSON")?;
        writeln!(out).context("write")?;
    } else {
        let s = &report.image;
        writeln!(out, "{}×{}: ΔE2000 mean {:.2}, p95 {:.2}; luminance {:+.1}%; 8×8 block RMSE mean {:.3}, max {:.3} (of the reference's mean Y)", report.width, report.height, s.delta_e_mean, s.delta_e_p95, 100.0 * s.luminance_rel_error, s.block_rmse_mean, s.block_rmse_max).context("write")?;
        for (k, r) in report.regions.iter().enumerate() {
            writeln!(out, "  region {} (row {}, column {}): ΔE {:.2}, luminance {:+.1}%, block RMSE {:.3}", k, k / 3, k % 3, r.delta_e_mean, 100.0 * r.luminance_rel_error, r.block_rmse_mean).context("write")?;
        }
        for m in &report.masks {
            writeln!(out, "  mask id {} ({} px): ΔE {:.2}, p95 {:.2}, of the mean colours {:.2}; luminance {:+.1}%", m.id, m.pixels, m.delta_e_mean, m.delta_e_p95, m.mean_colour_delta_e, 100.0 * m.luminance_rel_error).context("write")?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: usize, h: usize, f: impl Fn(usize, usize) -> [f64; 3]) -> XyzImage {
        XyzImage { width: w, height: h, xyz: (0..w * h).map(|i| f(i % w, i / w)).collect() }
    }

    #[test]
    fn identical_images_agree_and_a_brighter_one_is_measured() {
        let a = image(24, 16, |x, y| [0.2 + 0.01 * x as f64, 0.25 + 0.005 * y as f64, 0.4]);
        let (r, _) = compare(&a, &a);
        assert_eq!(r.image.delta_e_mean, 0.0);
        assert_eq!(r.image.luminance_rel_error, 0.0);
        let b = XyzImage { xyz: a.xyz.iter().map(|p| p.map(|c| c * 1.1)).collect(), ..image(24, 16, |_, _| [0.0; 3]) };
        let (r, _) = compare(&a, &b);
        assert!((r.image.luminance_rel_error - 0.1).abs() < 1e-12);
        assert!(r.regions.iter().all(|g| (g.luminance_rel_error - 0.1).abs() < 1e-12));
        assert!(r.image.delta_e_mean > 1.0, "a 10% brighter image is visibly different: {}", r.image.delta_e_mean);
    }

    #[test]
    fn delta_e_is_the_ciede2000_of_the_pixels_against_the_stated_white() {
        // Uniform grey reference at Y = 0.18 · Y_w and a uniformly bluish image.
        let a = image(8, 8, |_, _| { let d = d65_white_xyz(); [d[0] / d[1] * 0.18, 0.18, d[2] / d[1] * 0.18] });
        let b = image(8, 8, |_, _| [0.15, 0.18, 0.30]);
        let (r, de) = compare(&a, &b);
        assert!((r.white_luminance - 1.0).abs() < 1e-12);
        let d = d65_white_xyz();
        let white = [d[0] / d[1], 1.0, d[2] / d[1]];
        let expected = delta_e_2000(lab_from_xyz(a.xyz[0], white), lab_from_xyz(b.xyz[0], white));
        assert!(de.iter().all(|v| (v - expected).abs() < 1e-12));
        assert!((r.image.delta_e_mean - expected).abs() < 1e-12 && (r.image.delta_e_p95 - expected).abs() < 1e-12);
    }

    #[test]
    fn block_rmse_sees_one_bad_block_and_regions_locate_it() {
        let a = image(48, 48, |_, _| [0.3, 0.3, 0.3]);
        let b = image(48, 48, |x, y| if x < 8 && y < 8 { [0.6, 0.6, 0.6] } else { [0.3, 0.3, 0.3] });
        let (r, _) = compare(&a, &b);
        assert!((r.image.block_rmse_max - 1.0).abs() < 1e-12, "{}", r.image.block_rmse_max);
        assert!((r.image.block_rmse_mean - 1.0 / 36.0).abs() < 1e-12);
        assert!(r.regions[0].delta_e_mean > 0.0 && r.regions[1..].iter().all(|g| g.delta_e_mean == 0.0));
    }

    #[test]
    fn mask_figures_are_over_each_ids_pixels() {
        let a = image(10, 4, |_, _| [0.3, 0.3, 0.3]);
        // The right half (id 2) 20% brighter, the left (id 0) the same.
        let b = image(10, 4, |x, _| if x >= 5 { [0.36, 0.36, 0.36] } else { [0.3, 0.3, 0.3] });
        let mask: Vec<f32> = (0..40).map(|i| if i % 10 >= 5 { 2.0 } else { 0.0 }).collect();
        let (r, de) = compare(&a, &b);
        let m = masked(&a, &b, &de, &mask, r.white_luminance);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].id, m[0].pixels, m[0].delta_e_mean, m[0].luminance_rel_error), (0.0, 20, 0.0, 0.0));
        assert_eq!((m[1].id, m[1].pixels), (2.0, 20));
        assert!((m[1].luminance_rel_error - 0.2).abs() < 1e-12 && m[1].delta_e_mean > 1.0);
        assert!((m[1].mean_colour_delta_e - m[1].delta_e_mean).abs() < 1e-12 && m[0].mean_colour_delta_e == 0.0);
    }

    #[test]
    fn the_false_colour_ramp_hits_its_stops() {
        assert_eq!(false_colour(0.0), [0, 0, 0]);
        assert_eq!(false_colour(1.0), [0, 77, 255]);
        assert_eq!(false_colour(10.0), [255, 0, 0]);
        assert_eq!(false_colour(1e9), [255, 0, 0]);
    }
}
