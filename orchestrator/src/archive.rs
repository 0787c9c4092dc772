//! Safe reading and extraction of zip archives (FMUs and SSPs).
//!
//! Entry names must stay inside the destination (`enclosed_name`, no absolute paths, no `..`),
//! symlink entries are refused, and the entry count and total uncompressed size are limited so
//! a hostile archive cannot fill the disk.

use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;

/// Limits applied while extracting.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub max_entries: usize,
    /// Total uncompressed bytes.
    pub max_total_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_entries: 10_000,
            max_total_bytes: 2 << 30,
        }
    }
}

fn open(path: &Path) -> Result<zip::ZipArchive<File>, String> {
    // Only regular files: a FIFO would block the open, a device never ends.
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot open: {e}"))?;
    if !meta.is_file() {
        return Err("cannot open: not a regular file".into());
    }
    let file = File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    zip::ZipArchive::new(file).map_err(|e| format!("not a valid zip archive: {e}"))
}

/// Names of all entries.
pub fn entry_names(path: &Path) -> Result<Vec<String>, String> {
    let archive = open(path)?;
    archive
        .file_names()
        .map(|n| {
            n.map(|c| c.into_owned())
                .map_err(|e| format!("unreadable entry name: {e}"))
        })
        .collect()
}

/// Reads one entry as UTF-8 text, or `None` if absent.
pub fn read_text_entry(path: &Path, name: &str, max_bytes: u64) -> Result<Option<String>, String> {
    let mut archive = open(path)?;
    let Ok(entry) = archive.by_name(name) else {
        return Ok(None);
    };
    if entry.size() > max_bytes {
        return Err(format!("entry {name} is larger than {max_bytes} bytes"));
    }
    let mut text = String::new();
    entry
        .take(max_bytes + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read entry {name}: {e}"))?;
    Ok(Some(text))
}

/// Extracts every entry of the archive at `path` into `dest` (an existing, empty folder).
pub fn extract(path: &Path, dest: &Path, limits: Limits) -> Result<(), String> {
    let mut archive = open(path)?;
    if archive.len() > limits.max_entries {
        return Err(format!(
            "has {} entries, more than the limit of {}",
            archive.len(),
            limits.max_entries
        ));
    }
    let mut total: u64 = 0;
    let mut buffer = vec![0u8; 64 * 1024];
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).map_err(|e| format!("entry {i}: {e}"))?;
        let raw_name = entry
            .name()
            .map(|c| c.into_owned())
            .map_err(|e| format!("entry {i}: unreadable name: {e}"))?;
        let Some(relative) = entry.enclosed_name() else {
            return Err(format!(
                "entry \"{raw_name}\" would be written outside the extraction folder (absolute path or '..')"
            ));
        };
        if entry.is_symlink() {
            return Err(format!(
                "entry \"{raw_name}\" is a symbolic link, which is not allowed"
            ));
        }
        let target = dest.join(&relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target)
                .map_err(|e| format!("cannot create {}: {e}", target.display()))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        }
        let mut out = File::create(&target)
            .map_err(|e| format!("cannot create {}: {e}", target.display()))?;
        loop {
            let n = entry
                .read(&mut buffer)
                .map_err(|e| format!("cannot read entry \"{raw_name}\": {e}"))?;
            if n == 0 {
                break;
            }
            total += n as u64;
            if total > limits.max_total_bytes {
                return Err(format!(
                    "uncompressed size exceeds the limit of {} bytes",
                    limits.max_total_bytes
                ));
            }
            out.write_all(&buffer[..n])
                .map_err(|e| format!("cannot write {}: {e}", target.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use zip::write::SimpleFileOptions;

    fn make_zip(path: &Path, entries: &[(&str, &[u8])]) {
        let mut w = zip::ZipWriter::new(File::create(path).unwrap());
        for (name, data) in entries {
            w.start_file(*name, SimpleFileOptions::default()).unwrap();
            w.write_all(data).unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn extracts_nested_entries() {
        let dir = tempfile::tempdir().unwrap();
        let zip_path = dir.path().join("a.zip");
        make_zip(
            &zip_path,
            &[
                ("modelDescription.xml", b"<x/>"),
                ("binaries/linux64/a.so", b"elf"),
            ],
        );
        let dest = dir.path().join("out");
        std::fs::create_dir(&dest).unwrap();
        extract(&zip_path, &dest, Limits::default()).unwrap();
        assert_eq!(
            std::fs::read(dest.join("binaries/linux64/a.so")).unwrap(),
            b"elf"
        );
        assert_eq!(
            read_text_entry(&zip_path, "modelDescription.xml", 100)
                .unwrap()
                .unwrap(),
            "<x/>"
        );
    }

    #[test]
    fn refuses_parent_directory_entries() {
        let dir = tempfile::tempdir().unwrap();
        let zip_path = dir.path().join("evil.zip");
        make_zip(&zip_path, &[("../escaped.txt", b"x")]);
        let dest = dir.path().join("out");
        std::fs::create_dir(&dest).unwrap();
        let err = extract(&zip_path, &dest, Limits::default()).unwrap_err();
        assert!(err.contains("outside the extraction folder"), "{err}");
        assert!(!dir.path().join("escaped.txt").exists());
    }

    #[test]
    fn refuses_absolute_entries() {
        let dir = tempfile::tempdir().unwrap();
        let zip_path = dir.path().join("abs.zip");
        make_zip(&zip_path, &[("/etc/evil", b"x")]);
        let dest = dir.path().join("out");
        std::fs::create_dir(&dest).unwrap();
        // zip 9 strips a leading '/' in enclosed_name; either it lands inside dest or is refused.
        match extract(&zip_path, &dest, Limits::default()) {
            Ok(()) => assert!(dest.join("etc/evil").exists()),
            Err(err) => assert!(err.contains("outside"), "{err}"),
        }
    }

    #[test]
    fn enforces_size_and_count_limits() {
        let dir = tempfile::tempdir().unwrap();
        let zip_path = dir.path().join("big.zip");
        let big = vec![0u8; 10_000];
        make_zip(&zip_path, &[("a", &big), ("b", &big)]);
        let dest = dir.path().join("out");
        std::fs::create_dir(&dest).unwrap();
        let err = extract(
            &zip_path,
            &dest,
            Limits {
                max_entries: 10,
                max_total_bytes: 15_000,
            },
        )
        .unwrap_err();
        assert!(err.contains("size exceeds"), "{err}");
        let err = extract(
            &zip_path,
            &dest,
            Limits {
                max_entries: 1,
                max_total_bytes: 1 << 20,
            },
        )
        .unwrap_err();
        assert!(err.contains("entries"), "{err}");
    }
}
