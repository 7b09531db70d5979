//! OpenEXR (Kainz, Bogart & Stanczyk, "Technical Introduction to OpenEXR",
//! ILM/ASWF) for the float images the CLI writes beside its PNGs: the ground-
//! truth channels (`--aov-format exr`) and the linear image (`--xyz FILE.exr`).
//!
//! One single-part scan-line file per image, 32-bit float samples (values are
//! those of the .npy, bit for bit), ZIP compression per 16 lines (lossless),
//! rows top to bottom as in the PNG. Channel names are the ones OpenEXR
//! readers (OpenCV's `imread(..., IMREAD_UNCHANGED)`, OpenImageIO, Nuke,
//! Blender) map without configuration:
//! - a scalar channel [H, W] (depth, range, segmentation): `Y`;
//! - a 3-vector channel [H, W, 3] (normal, transmission, backscatter, clean):
//!   `R`, `G`, `B` holding components 0, 1, 2 (x, y, z of the world normal; X, Y, Z);
//! - the linear CIE XYZ image: `R`, `G`, `B` holding X, Y, Z with the
//!   `chromaticities` attribute of the XYZ primaries (red (1, 0), green (0, 1),
//!   blue (0, 0), white (⅓, ⅓)), which is how OpenEXR marks an XYZ image, so a
//!   colour-managed reader converts it to its display correctly.

use std::io::{Cursor, Write};

use exr::prelude::*;
use std::result::Result;

/// What the samples of a 3-component image are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Meaning {
    /// Components of a vector or per-channel values (no colour space).
    Data,
    /// Linear CIE 1931 XYZ (chromaticities of the XYZ primaries are written).
    CieXyz,
}

/// The bytes of an EXR file holding `data` (C order) of `shape` [H, W] or [H, W, 3].
pub fn encode_f32(shape: &[usize], data: &[f32], meaning: Meaning) -> anyhow::Result<Vec<u8>> {
    let (h, w, c) = match *shape {
        [h, w] => (h, w, 1),
        [h, w, 3] => (h, w, 3),
        _ => anyhow::bail!("exr: shape {shape:?} is neither [H, W] nor [H, W, 3]"),
    };
    anyhow::ensure!(h * w * c == data.len(), "exr: shape {shape:?} does not match {} samples", data.len());
    anyhow::ensure!(h > 0 && w > 0, "exr: empty image {shape:?}");
    let names: &[&str] = if c == 1 { &["Y"] } else { &["R", "G", "B"] };
    let channels: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(k, name)| AnyChannel::new(*name, FlatSamples::F32(data.iter().skip(k).step_by(c).copied().collect())))
        .collect();
    let layer = Layer::new((w, h), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels.into()));
    let mut image = Image::from_layer(layer);
    if meaning == Meaning::CieXyz {
        anyhow::ensure!(c == 3, "exr: an XYZ image needs three components");
        image.attributes.chromaticities = Some(attribute::Chromaticities {
            red: Vec2(1.0, 0.0),
            green: Vec2(0.0, 1.0),
            blue: Vec2(0.0, 0.0),
            white: Vec2(1.0 / 3.0, 1.0 / 3.0),
        });
    }
    let mut bytes = Cursor::new(Vec::new());
    image.write().to_buffered(&mut bytes).map_err(|e| anyhow::anyhow!("exr: {e}"))?;
    Ok(bytes.into_inner())
}

/// An EXR file of one uint32 `Y` channel of shape [H, W] (the id channels).
pub fn encode_u32(shape: &[usize], data: &[u32]) -> anyhow::Result<Vec<u8>> {
    let [h, w] = *shape else { anyhow::bail!("exr: an id channel is [H, W], not {shape:?}") };
    anyhow::ensure!(h * w == data.len() && h > 0 && w > 0, "exr: shape {shape:?} does not match {} samples", data.len());
    let channels: Vec<AnyChannel<FlatSamples>> = vec![AnyChannel::new("Y", FlatSamples::U32(data.to_vec()))];
    let layer = Layer::new((w, h), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels.into()));
    let mut bytes = Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut bytes).map_err(|e| anyhow::anyhow!("exr: {e}"))?;
    Ok(bytes.into_inner())
}

/// Writes an EXR file of `data` (see [`encode_f32`]) to `w`.
pub fn write_f32(w: &mut dyn Write, shape: &[usize], data: &[f32], meaning: Meaning) -> anyhow::Result<()> {
    w.write_all(&encode_f32(shape, data, meaning)?)?;
    Ok(())
}

/// Reads an EXR file written by [`write_f32`] (tests, tools, `compare`): the
/// shape ([H, W] for a `Y` channel, [H, W, 3] for `R`, `G`, `B`), the samples
/// in C order and whether it carries the XYZ chromaticities.
pub fn read_f32(bytes: &[u8]) -> Result<(Vec<usize>, Vec<f32>, Meaning), String> {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| format!("exr: {e}"))?;
    let meaning = match image.attributes.chromaticities {
        Some(c) if c.red == Vec2(1.0, 0.0) && c.green == Vec2(0.0, 1.0) && c.blue == Vec2(0.0, 0.0) => Meaning::CieXyz,
        _ => Meaning::Data,
    };
    let layer = &image.layer_data;
    let Vec2(w, h) = layer.size;
    let get = |name: &str| layer.channel_data.list.iter().find(|ch| ch.name.to_string() == name).map(|ch| ch.sample_data.values_as_f32().collect::<Vec<f32>>());
    let names: Vec<String> = layer.channel_data.list.iter().map(|ch| ch.name.to_string()).collect();
    if names == ["Y"] {
        return Ok((vec![h, w], get("Y").unwrap_or_default(), meaning));
    }
    let (Some(r), Some(g), Some(b)) = (get("R"), get("G"), get("B")) else {
        return Err(format!("exr: channels {names:?}; expected Y or R, G, B"));
    };
    let data = (0..w * h).flat_map(|i| [r[i], g[i], b[i]]).collect();
    Ok((vec![h, w, 3], data, meaning))
}

/// Whether `path` names a linear XYZ image file the CLI writes and reads:
/// `.npy` or `.exr` (any case); the error names `flag`.
pub fn check_xyz_name(flag: &str, path: &std::path::Path) -> Result<(), crate::cli::CliError> {
    match path.extension().map(|e| e.to_ascii_lowercase()) {
        Some(e) if e == "npy" || e == "exr" => Ok(()),
        _ => Err(crate::cli::CliError::Usage(format!("{flag}: '{}' must end in .npy or .exr (the linear XYZ image's format)", path.display()))),
    }
}

fn is_exr(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"))
}

/// Writes the linear XYZ image [H, W, 3] atomically as .npy or, for a `.exr`
/// name, as OpenEXR marked with the XYZ chromaticities.
pub fn write_xyz(path: &std::path::Path, width: u32, height: u32, xyz: &[[f32; 3]]) -> anyhow::Result<()> {
    let flat: Vec<f32> = xyz.iter().flatten().copied().collect();
    let shape = [height as usize, width as usize, 3];
    if is_exr(path) {
        let bytes = encode_f32(&shape, &flat, Meaning::CieXyz)?;
        crate::output::write_atomically(path, |w| Ok(w.write_all(&bytes)?))
    } else {
        crate::output::write_atomically(path, |w| Ok(crate::npy::write_f32(w, &shape, &flat)?))
    }
}

/// Reads an XYZ image written by [`write_xyz`]: (shape, samples). A 3-channel
/// EXR without the XYZ chromaticities (an RGB image) is refused, not taken for XYZ.
pub fn read_xyz(path: &std::path::Path, bytes: &[u8]) -> Result<(Vec<usize>, Vec<f32>), String> {
    if is_exr(path) {
        let (shape, data, meaning) = read_f32(bytes)?;
        if shape.len() == 3 && meaning != Meaning::CieXyz {
            return Err("an RGB OpenEXR, not CIE XYZ (its header lacks the XYZ chromaticities that --xyz FILE.exr writes)".into());
        }
        Ok((shape, data))
    } else {
        crate::npy::read_f32(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uint_id_channels_round_trip() {
        let ids: Vec<u32> = (0..12).map(|i| (i * 7) % 5).collect();
        let bytes = encode_u32(&[3, 4], &ids).unwrap();
        let (shape, back, _) = read_f32(&bytes).unwrap();
        assert_eq!(shape, vec![3, 4]);
        assert_eq!(back, ids.iter().map(|&v| v as f32).collect::<Vec<f32>>());
        assert!(encode_u32(&[3, 4, 3], &ids).is_err());
    }

    #[test]
    fn round_trip_is_exact_for_scalar_vector_and_xyz_images() {
        let (h, w) = (5, 7);
        let scalar: Vec<f32> = (0..h * w).map(|i| (i as f32 * 0.37).sin() * 1e3 + f32::EPSILON * i as f32).collect();
        let bytes = encode_f32(&[h, w], &scalar, Meaning::Data).unwrap();
        assert_eq!(read_f32(&bytes).unwrap(), (vec![h, w], scalar, Meaning::Data));
        let vector: Vec<f32> = (0..h * w * 3).map(|i| 1.0 / (1.0 + i as f32)).collect();
        for m in [Meaning::Data, Meaning::CieXyz] {
            let bytes = encode_f32(&[h, w, 3], &vector, m).unwrap();
            assert_eq!(read_f32(&bytes).unwrap(), (vec![h, w, 3], vector.clone(), m));
        }
    }

    #[test]
    fn an_rgb_exr_is_not_read_as_xyz() {
        let v = vec![0.5f32; 2 * 2 * 3];
        let path = std::path::Path::new("image.exr");
        let rgb = encode_f32(&[2, 2, 3], &v, Meaning::Data).unwrap();
        assert!(read_xyz(path, &rgb).unwrap_err().contains("not CIE XYZ"));
        let xyz = encode_f32(&[2, 2, 3], &v, Meaning::CieXyz).unwrap();
        assert_eq!(read_xyz(path, &xyz).unwrap(), (vec![2, 2, 3], v));
    }

    #[test]
    fn bad_shapes_are_errors() {
        assert!(encode_f32(&[2, 3, 4], &[0.0; 24], Meaning::Data).is_err());
        assert!(encode_f32(&[2, 3], &[0.0; 5], Meaning::Data).is_err());
        assert!(encode_f32(&[2, 3], &[0.0; 6], Meaning::CieXyz).is_err());
    }
}
