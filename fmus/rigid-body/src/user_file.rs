//! Reading a user's file (a URDF, a mesh, a waypoint file, a sweep file): regular files only
//! (a FIFO would block for ever, a device such as `/dev/zero` never ends), opened without
//! blocking, and never more than a named byte limit. Shared by the FMUs and the orchestrator.

use std::io::Read;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

/// Opens `path` for reading if it is a regular file (symbolic links followed): refused without
/// a blocking open for a FIFO, device, socket or folder.
pub fn open_regular(path: &Path) -> Result<std::fs::File, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err(format!(
            "not a regular file ({})",
            if meta.is_dir() {
                "a folder"
            } else {
                "a device, FIFO or socket"
            }
        ));
    }
    // O_NONBLOCK: had the path been swapped for a FIFO since, the open does not wait.
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| e.to_string())?;
    if !file.metadata().map_err(|e| e.to_string())?.is_file() {
        return Err("not a regular file".into());
    }
    Ok(file)
}

/// The bytes of a regular file of at most `limit` bytes; a longer file is refused naming
/// `limit_name`, and the read itself is capped so a file that grows cannot run away.
pub fn read_regular_bytes(path: &Path, limit: u64, limit_name: &str) -> Result<Vec<u8>, String> {
    let file = open_regular(path)?;
    let size = file.metadata().map_err(|e| e.to_string())?.len();
    if size > limit {
        return Err(format!(
            "the file has {size} bytes, more than {limit_name} = {limit}"
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(format!("the file grew beyond {limit_name} = {limit} bytes"));
    }
    Ok(bytes)
}

/// [`read_regular_bytes`] as UTF-8 text.
pub fn read_regular_file(path: &Path, limit: u64, limit_name: &str) -> Result<String, String> {
    String::from_utf8(read_regular_bytes(path, limit, limit_name)?)
        .map_err(|e| format!("not UTF-8 text: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_and_folders_are_refused_and_limits_hold() {
        let dir = tempfile::tempdir().unwrap();
        for p in ["/dev/zero", "/dev/null"] {
            let e = read_regular_file(Path::new(p), 1 << 20, "L").unwrap_err();
            assert!(e.contains("a device, FIFO or socket"), "{p}: {e}");
        }
        let fifo = dir.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo on a path in our temporary folder.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        assert!(
            read_regular_file(&fifo, 10, "L")
                .unwrap_err()
                .contains("FIFO")
        );
        let link = dir.path().join("zero");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        assert!(
            read_regular_file(&link, 10, "L")
                .unwrap_err()
                .contains("device")
        );
        assert!(
            read_regular_file(dir.path(), 10, "L")
                .unwrap_err()
                .contains("a folder")
        );
        let f = dir.path().join("f");
        std::fs::write(&f, "0123456789").unwrap();
        assert_eq!(read_regular_file(&f, 10, "L").unwrap(), "0123456789");
        assert!(
            read_regular_file(&f, 9, "LIMIT")
                .unwrap_err()
                .contains("more than LIMIT = 9")
        );
    }
}
