//! Where the world reads the files a scene names (models, their buffers and
//! materials, heightmaps): files a host registered in memory first, then the
//! file system. A web page has no file system: it fetches the files
//! ([`references`] says which a fetched file needs in turn) and registers them
//! under the paths the scene resolves to, so the loaders run the same code
//! natively and in the browser.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

/// A registered file: its registration's number and its bytes.
type Registered = (u64, Arc<Vec<u8>>);

/// Registered files by their lexically normalised path.
static MEMORY: Mutex<BTreeMap<PathBuf, Registered>> = Mutex::new(BTreeMap::new());
static REGISTRATIONS: Mutex<u64> = Mutex::new(0);

/// `path` without `.` components and with each `..` taking off the component before it
/// (lexically, as a URL resolves: the same key for `scenes/a/../b.glb` and `scenes/b.glb`).
pub fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if matches!(out.components().next_back(), Some(Component::Normal(_))) {
                    out.pop();
                } else {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Registers `bytes` as the file at `path` (replacing an earlier one).
pub fn register(path: &Path, bytes: Vec<u8>) {
    let n = {
        let mut r = REGISTRATIONS.lock().unwrap_or_else(|e| e.into_inner());
        *r += 1;
        *r
    };
    MEMORY.lock().unwrap_or_else(|e| e.into_inner()).insert(normalise(path), (n, Arc::new(bytes)));
}

/// Whether a file is registered at `path`.
pub fn is_registered(path: &Path) -> bool {
    MEMORY.lock().unwrap_or_else(|e| e.into_inner()).contains_key(&normalise(path))
}

fn registered(path: &Path) -> Option<Registered> {
    MEMORY.lock().unwrap_or_else(|e| e.into_inner()).get(&normalise(path)).cloned()
}

/// The bytes of the file at `path`: the registered one, else the file system's.
pub fn read(path: &Path) -> std::io::Result<Vec<u8>> {
    match registered(path) {
        Some((_, bytes)) => Ok(bytes.as_ref().clone()),
        None => std::fs::read(path),
    }
}

/// Whether `path` is a file (registered, or a file on the file system).
pub fn is_file(path: &Path) -> bool {
    registered(path).is_some() || path.is_file()
}

/// What identifies a version of the file at `path` for the loaders' caches:
/// (modification time, length, registration number; 0 on the file system).
pub type Stamp = (Option<SystemTime>, u64, u64);

/// The file's [`Stamp`]; an error (the file system's) where there is no such file.
pub fn stamp(path: &Path) -> std::io::Result<Stamp> {
    if let Some((n, bytes)) = registered(path) {
        return Ok((None, bytes.len() as u64, n));
    }
    let meta = std::fs::metadata(path)?;
    if meta.is_dir() {
        return Err(std::io::Error::other("is a folder, not a file"));
    }
    Ok((meta.modified().ok(), meta.len(), 0))
}

/// The file a glTF buffer's or image's URI names, resolved against the model's `folder`:
/// a relative reference (percent-escapes decoded) or a `file:` URI; None for a
/// `data:` URI (the bytes are in it); an error naming the scheme for any other
/// (a scene's files are local to it).
pub fn buffer_file(folder: &Path, uri: &str) -> Result<Option<PathBuf>, String> {
    if uri.starts_with("data:") {
        return Ok(None);
    }
    if let Some(rest) = uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        return Ok(Some(PathBuf::from(percent_decode(rest))));
    }
    let scheme = uri.split_once(':').map(|(s, _)| s).filter(|s| s.len() > 1 && s.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)));
    if let Some(s) = scheme {
        return Err(format!("the URI scheme {s:?} (a buffer or image must be in the file, a data: URI or a file beside it)"));
    }
    Ok(Some(normalise(&folder.join(percent_decode(uri)))))
}

/// The `mtllib` file names of an OBJ's text (the rest of each such line, as
/// the `tobj` crate reads it: a name may hold spaces).
pub fn obj_material_libraries(text: &str) -> Vec<&str> {
    text.lines().filter_map(|l| l.trim().strip_prefix("mtllib")).filter(|r| r.starts_with([' ', '\t'])).map(str::trim).filter(|n| !n.is_empty()).collect()
}

/// The `map_Kd` texture names of an MTL file's text (the rest of each such
/// line, as `tobj` reads it).
pub fn mtl_textures(text: &str) -> Vec<&str> {
    text.lines().filter_map(|l| l.trim().strip_prefix("map_Kd")).filter(|r| r.starts_with([' ', '\t'])).map(str::trim).filter(|n| !n.is_empty()).collect()
}

/// The files that the model file at `path` names in turn, resolved against its
/// folder: a .gltf's or .glb's external buffers and images (not `data:` URIs),
/// an .obj's `mtllib` files, an .mtl's `map_Kd` textures; none for other
/// files. Reads the file as [`read`] does.
pub fn references(path: &Path) -> std::io::Result<Vec<PathBuf>> {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let folder = path.parent().unwrap_or(Path::new(""));
    let invalid = |e: String| std::io::Error::new(std::io::ErrorKind::InvalidData, e);
    if lower.ends_with(".gltf") || lower.ends_with(".glb") {
        let bytes = read(path)?;
        let doc = gltf::Gltf::from_slice(&bytes).map_err(|e| invalid(e.to_string()))?;
        let mut files = Vec::new();
        for b in doc.buffers() {
            if let gltf::buffer::Source::Uri(uri) = b.source() {
                files.extend(buffer_file(folder, uri).map_err(invalid)?);
            }
        }
        for i in doc.images() {
            if let gltf::image::Source::Uri { uri, .. } = i.source() {
                files.extend(buffer_file(folder, uri).map_err(invalid)?);
            }
        }
        return Ok(files);
    }
    if lower.ends_with(".mtl") {
        let text = String::from_utf8_lossy(&read(path)?).into_owned();
        return Ok(mtl_textures(&text).into_iter().map(|n| normalise(&folder.join(n))).collect());
    }
    if lower.ends_with(".obj") {
        let text = String::from_utf8_lossy(&read(path)?).into_owned();
        return Ok(obj_material_libraries(&text).into_iter().map(|n| normalise(&folder.join(n))).collect());
    }
    Ok(Vec::new())
}

/// A URI's `%XX` escapes decoded (a glTF's relative buffer URI).
pub fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The bytes of standard base64 `text` (RFC 4648, `=` padding optional); None where it is not base64.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let body = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(body.len() * 3 / 4);
    for chunk in body.chunks(4) {
        if chunk.len() == 1 {
            return None;
        }
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let bytes = [(acc >> 16) as u8, (acc >> 8) as u8, acc as u8];
        out.extend_from_slice(&bytes[..chunk.len() - 1]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_the_rfc_4648_vectors_and_refuses_other_text() {
        for (plain, coded) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64_decode(coded).unwrap(), plain.as_bytes(), "{coded}");
            assert_eq!(base64_decode(coded.trim_end_matches('=')).unwrap(), plain.as_bytes(), "{coded} unpadded");
        }
        assert_eq!(base64_decode("+/8=").unwrap(), vec![0xfb, 0xff]);
        assert!(base64_decode("Zm9v!").is_none());
        assert!(base64_decode("Z").is_none());
    }

    #[test]
    fn percent_escapes_decode_and_paths_normalise_as_urls_resolve() {
        assert_eq!(percent_decode("hull%20a.bin"), "hull a.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("a%2"), "a%2");
        assert_eq!(normalise(Path::new("scenes/./objects/../wreck/a.glb")), PathBuf::from("scenes/wreck/a.glb"));
        assert_eq!(normalise(Path::new("../a/b")), PathBuf::from("../a/b"));
        assert_eq!(normalise(Path::new("/scenes/./x/../a.glb")), PathBuf::from("/scenes/a.glb"));
    }

    #[test]
    fn buffer_uris_and_material_libraries_name_the_files_the_loaders_read() {
        let f = Path::new("scenes/models");
        assert_eq!(buffer_file(f, "data:application/octet-stream;base64,AAAA").unwrap(), None);
        assert_eq!(buffer_file(f, "hull%20a.bin").unwrap(), Some(PathBuf::from("scenes/models/hull a.bin")));
        assert_eq!(buffer_file(f, "../shared/b.bin").unwrap(), Some(PathBuf::from("scenes/shared/b.bin")));
        assert_eq!(buffer_file(f, "file:///data/x%201.bin").unwrap(), Some(PathBuf::from("/data/x 1.bin")));
        let e = buffer_file(f, "https://example.org/b.bin").unwrap_err();
        assert!(e.contains("\"https\""), "{e}");
        // As tobj reads them: the rest of the line is one name (spaces allowed).
        assert_eq!(obj_material_libraries("v 0 0 0\nmtllib my boat.mtl\n  mtllib\tb.mtl \nmtllibx c.mtl\nmtllib\n"), vec!["my boat.mtl", "b.mtl"]);
    }

    #[test]
    fn a_registered_file_is_read_before_the_file_system_and_changes_its_stamp() {
        let path = Path::new("undersea-files-test/not/on/disk.gltf");
        assert!(!is_file(path));
        assert!(read(path).is_err());
        register(Path::new("undersea-files-test/not/./on/disk.gltf"), br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"hull%20a.bin"},{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}]}"#.to_vec());
        assert!(is_file(path));
        let s1 = stamp(path).unwrap();
        assert_eq!(references(path).unwrap(), vec![PathBuf::from("undersea-files-test/not/on/hull a.bin")]);
        register(path, b"{}".to_vec());
        let s2 = stamp(path).unwrap();
        assert_ne!(s1, s2);
        assert_eq!(read(path).unwrap(), b"{}");
    }
}
