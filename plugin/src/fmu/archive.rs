//! Unpacking an FMU archive into a private temporary folder, refusing hostile entries.

use crate::FmuError;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};
use tempfile::TempDir;

/// Most entries an FMU archive may have.
pub const MAX_ENTRIES: usize = 10_000;

fn io_err(path: &Path, source: std::io::Error) -> FmuError {
    FmuError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The relative path an entry name stands for, or an error if it is absolute or climbs out.
pub fn safe_relative_path(name: &str) -> Result<PathBuf, FmuError> {
    let unsafe_path = || FmuError::UnsafePath(name.to_string());
    if name.starts_with('/') || name.starts_with('\\') || name.contains(':') || name.contains('\0')
    {
        return Err(unsafe_path());
    }
    let mut out = PathBuf::new();
    for part in name.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => return Err(unsafe_path()),
            p => out.push(p),
        }
    }
    for c in out.components() {
        if !matches!(c, Component::Normal(_)) {
            return Err(unsafe_path());
        }
    }
    Ok(out)
}

/// Unpacks `archive` into a new temporary folder under `root` (the system's if `None`), writing
/// at most `limit` bytes. Every entry is checked before anything of it is written.
pub fn unpack(archive: &Path, root: Option<&Path>, limit: u64) -> Result<TempDir, FmuError> {
    // A named pipe would block the open until a writer comes; a device never ends.
    let meta = std::fs::metadata(archive).map_err(|e| io_err(archive, e))?;
    if !meta.is_file() {
        return Err(io_err(
            archive,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    let file = File::open(archive).map_err(|e| io_err(archive, e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| FmuError::NotAZip(e.to_string()))?;
    if zip.len() > MAX_ENTRIES {
        return Err(FmuError::TooManyEntries(MAX_ENTRIES));
    }
    // Check every name first, so that a hostile entry anywhere writes nothing at all.
    let mut plan = Vec::with_capacity(zip.len());
    let mut declared = 0u64;
    for i in 0..zip.len() {
        let entry = zip
            .by_index_raw(i)
            .map_err(|e| FmuError::NotAZip(e.to_string()))?;
        let name = entry.name().to_string();
        let rel = safe_relative_path(&name)?;
        if entry.is_symlink() || entry.unix_mode().is_some_and(|m| m & 0o170000 == 0o120000) {
            return Err(FmuError::Symlink(name));
        }
        declared = declared.saturating_add(entry.size());
        if declared > limit {
            return Err(FmuError::TooLarge { limit, entry: name });
        }
        plan.push((i, name, rel, entry.is_dir()));
    }
    let dir = match root {
        Some(r) => tempfile::Builder::new().prefix("fmu-").tempdir_in(r),
        None => tempfile::Builder::new().prefix("fmu-").tempdir(),
    }
    .map_err(|e| io_err(root.unwrap_or(Path::new("temp dir")), e))?;
    let mut written = 0u64;
    for (i, name, rel, is_dir) in plan {
        let target = dir.path().join(&rel);
        if is_dir {
            std::fs::create_dir_all(&target).map_err(|e| io_err(&target, e))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io_err(parent, e))?;
        }
        let mut entry = zip
            .by_index(i)
            .map_err(|e| FmuError::NotAZip(e.to_string()))?;
        let mut out = File::create(&target).map_err(|e| io_err(&target, e))?;
        // Count what really comes out, not what the header claims.
        let mut buf = [0u8; 64 * 1024];
        loop {
            let n = entry.read(&mut buf).map_err(|e| io_err(&target, e))?;
            if n == 0 {
                break;
            }
            written += n as u64;
            if written > limit {
                return Err(FmuError::TooLarge {
                    limit,
                    entry: name.clone(),
                });
            }
            out.write_all(&buf[..n]).map_err(|e| io_err(&target, e))?;
        }
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::safe_relative_path;

    #[test]
    fn entry_names() {
        assert_eq!(
            safe_relative_path("binaries/linux64/a.so").unwrap(),
            std::path::PathBuf::from("binaries/linux64/a.so")
        );
        assert!(safe_relative_path("./modelDescription.xml").is_ok());
        for bad in [
            "../x",
            "a/../../x",
            "/etc/passwd",
            "\\\\server\\x",
            "C:\\x",
            "a/..",
            "a\0b",
        ] {
            assert!(safe_relative_path(bad).is_err(), "{bad:?} accepted");
        }
    }
}
