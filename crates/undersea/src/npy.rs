//! NumPy `.npy` (format 1.0) for little-endian float32 (and uint32) arrays:
//! header `{'descr': '<f4', 'fortran_order': False, 'shape': (…), }` padded
//! with spaces and a newline to a multiple of 64 bytes, then the raw data in C order.

use std::io::Write;

/// Writes `data` (C order) with `shape`; `data.len()` must equal the product of `shape`.
pub fn write_f32(w: &mut dyn Write, shape: &[usize], data: &[f32]) -> std::io::Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "npy: shape does not match the data");
    write_raw(w, "<f4", shape, &data.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

/// Writes uint32 `data` (C order) with `shape` (the id channels).
pub fn write_u32(w: &mut dyn Write, shape: &[usize], data: &[u32]) -> std::io::Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "npy: shape does not match the data");
    write_raw(w, "<u4", shape, &data.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

fn write_raw(w: &mut dyn Write, descr: &str, shape: &[usize], bytes: &[u8]) -> std::io::Result<()> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_text}, }}");
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&(header.len() as u16).to_le_bytes())?;
    w.write_all(header.as_bytes())?;
    w.write_all(bytes)
}

/// Reads a file written by [`write_f32`] or [`write_u32`] (for tests and
/// tools): (shape, data), uint32 values as f32 (exact below 2²⁴).
pub fn read_f32(bytes: &[u8]) -> Result<(Vec<usize>, Vec<f32>), String> {
    if bytes.len() < 10 || &bytes[..8] != b"\x93NUMPY\x01\x00" {
        return Err("not an .npy 1.0 file".into());
    }
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(bytes.get(10..10 + hlen).ok_or("truncated header")?).map_err(|e| e.to_string())?;
    let unsigned = header.contains("'descr': '<u4'");
    if !(header.contains("'descr': '<f4'") || unsigned) || !header.contains("'fortran_order': False") {
        return Err(format!("unsupported header {header}"));
    }
    let s = header.split("'shape': (").nth(1).and_then(|r| r.split(')').next()).ok_or("no shape")?;
    let shape: Vec<usize> = s.split(',').map(str::trim).filter(|t| !t.is_empty()).map(|t| t.parse().map_err(|_| format!("bad dim {t}"))).collect::<Result<_, _>>()?;
    let body = &bytes[10 + hlen..];
    if body.len() != shape.iter().product::<usize>() * 4 {
        return Err("data length does not match the shape".into());
    }
    let word = |c: &[u8]| [c[0], c[1], c[2], c[3]];
    Ok((shape, body.chunks_exact(4).map(|c| if unsigned { u32::from_le_bytes(word(c)) as f32 } else { f32::from_le_bytes(word(c)) }).collect()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trip_and_alignment() {
        let data: Vec<f32> = (0..24).map(|i| i as f32 * 0.5).collect();
        let mut buf = Vec::new();
        super::write_f32(&mut buf, &[2, 3, 4], &data).unwrap();
        let hlen = u16::from_le_bytes([buf[8], buf[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let (shape, back) = super::read_f32(&buf).unwrap();
        assert_eq!(shape, vec![2, 3, 4]);
        assert_eq!(back, data);
        let ids: Vec<u32> = (0..6).collect();
        let mut buf = Vec::new();
        super::write_u32(&mut buf, &[2, 3], &ids).unwrap();
        assert!(std::str::from_utf8(&buf[10..74]).unwrap().contains("'descr': '<u4'"));
        let (shape, back) = super::read_f32(&buf).unwrap();
        assert_eq!((shape, back), (vec![2, 3], ids.iter().map(|&v| v as f32).collect()));
    }
}
