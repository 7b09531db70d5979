//! Output files are written whole or not at all: the bytes go to a
//! temporary file beside the target, which is renamed over it only after a
//! successful write and flush.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// Whether a file can be created in the existing folder `dir` (a probe file, removed at once).
fn accepts_files(dir: &Path) -> Result<(), String> {
    let probe = dir.join(format!(".undersea-probe-{}", std::process::id()));
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(format!("cannot write into the folder '{}': {e}", dir.display())),
    }
}

/// Checks, before any GPU work, that `path` (given by `flag`) can be written
/// as a file: its folder exists and accepts files, and it is not a folder.
pub fn check_file_target(flag: &str, path: &Path) -> Result<(), crate::cli::CliError> {
    check_file_target_in(flag, path, &[])
}

/// [`check_file_target`] where the command itself makes the folders `made`
/// first (`--aov-dir`, `--out-dir`, with their parents): a file in one of
/// them needs only that the folder can be made.
pub fn check_file_target_in(flag: &str, path: &Path, made: &[&Path]) -> Result<(), crate::cli::CliError> {
    let usage = |m: String| crate::cli::CliError::Usage(format!("{flag}: {m}"));
    if path.is_dir() {
        return Err(usage(format!("'{}' is a folder; give a file name", path.display())));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() && made.iter().any(|m| dir.starts_with(m) || m.starts_with(dir)) {
        return check_dir_target(flag, dir);
    }
    if !dir.is_dir() {
        return Err(usage(format!("the folder '{}' of '{}' does not exist (create it first)", dir.display(), path.display())));
    }
    accepts_files(dir).map_err(usage)
}

/// Checks, before any GPU work, that the folder `dir` (given by `flag`)
/// exists or can be created: its nearest existing ancestor is a writable folder.
pub fn check_dir_target(flag: &str, dir: &Path) -> Result<(), crate::cli::CliError> {
    let usage = |m: String| crate::cli::CliError::Usage(format!("{flag}: {m}"));
    let mut at = dir;
    loop {
        if at.exists() {
            if !at.is_dir() {
                return Err(usage(format!("'{}' is a file, so the folder '{}' cannot be made", at.display(), dir.display())));
            }
            return accepts_files(at).map_err(usage);
        }
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p,
            _ => return accepts_files(Path::new(".")).map_err(usage),
        }
    }
}

/// Writes `path` atomically with the bytes produced by `fill`.
pub fn write_atomically(path: &Path, fill: impl FnOnce(&mut dyn Write) -> anyhow::Result<()>) -> anyhow::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path.file_name().with_context(|| format!("{} has no file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error()).context("flush")?;
        file.sync_all().context("sync")?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot move the finished file to {}", path.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_targets_are_checked_before_any_work() {
        let dir = std::env::temp_dir().join(format!("undersea-targets-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(check_file_target("--out", &dir.join("a.png")).is_ok());
        let e = check_file_target("--out", &dir.join("missing/a.png")).unwrap_err().to_string();
        assert!(e.starts_with("--out: the folder") && e.contains("does not exist"), "{e}");
        assert!(check_file_target("--xyz", &dir).unwrap_err().to_string().contains("is a folder"));
        // A file in a folder the command makes first.
        assert!(check_file_target_in("--out", &dir.join("made/a.png"), &[&dir.join("made")]).is_ok());
        assert!(check_file_target_in("--out", &dir.join("other/a.png"), &[&dir.join("made")]).is_err());
        // A folder that does not exist yet can be made below an existing one, not below a file.
        assert!(check_dir_target("--aov-dir", &dir.join("new/deeper")).is_ok());
        std::fs::write(dir.join("file"), b"x").unwrap();
        assert!(check_dir_target("--out", &dir.join("file/sub")).unwrap_err().to_string().contains("is a file"));
        assert!(std::fs::read_dir(&dir).unwrap().count() == 1, "the checks left files behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_writes_leave_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("undersea-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.bin");
        let r = write_atomically(&target, |w| {
            w.write_all(b"half")?;
            anyhow::bail!("interrupted")
        });
        assert!(r.is_err());
        assert!(!target.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "no temporary file left");
        write_atomically(&target, |w| Ok(w.write_all(b"whole")?)).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// Writes an RGB image as a PNG, atomically.
pub fn write_png(path: &Path, img: &image::RgbImage) -> anyhow::Result<()> {
    write_atomically(path, |w| {
        let mut buf = std::io::Cursor::new(Vec::new());
        img.write_to(&mut buf, image::ImageFormat::Png).context("encode PNG")?;
        w.write_all(buf.get_ref()).context("write PNG")?;
        Ok(())
    })
}
