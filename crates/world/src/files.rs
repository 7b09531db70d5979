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

/// The files that the model file at `path` names in turn, resolved against its
/// folder: a .gltf's external buffers (not `data:` URIs), an .obj's `mtllib`
/// files; none for other files. Reads the file as [`read`] does.
pub fn references(path: &Path) -> std::io::Result<Vec<PathBuf>> {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let folder = path.parent().unwrap_or(Path::new(""));
    if lower.ends_with(".gltf") {
        let bytes = read(path)?;
        let doc = gltf::Gltf::from_slice(&bytes).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()))?;
        return Ok(doc
            .buffers()
            .filter_map(|b| match b.source() {
                gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => Some(normalise(&folder.join(percent_decode(uri)))),
                _ => None,
            })
            .collect());
    }
    if lower.ends_with(".obj") {
        let text = String::from_utf8_lossy(&read(path)?).into_owned();
        return Ok(text
            .lines()
            .filter_map(|l| l.trim().strip_prefix("mtllib "))
            .flat_map(|names| names.split_whitespace().map(|n| normalise(&folder.join(n))).collect::<Vec<_>>())
            .collect());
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
