//! Reading a user's file: regular files only (a FIFO would block for ever, a device such as
//! `/dev/zero` never ends), opened without blocking, and never more than a named byte limit, so
//! a bad path gives a message and not a hang or an exhausted memory. The whole-file readers are
//! rigid-body's (`rigid_body::user_file`, which the FMUs use too); streaming readers here.

use std::io::Read;
use std::path::Path;

pub use rigid_body::user_file::{open_regular, read_regular_file};

/// A reader of a regular file that fails (an I/O error naming `limit_name`) once more than
/// `limit` bytes have been read: for streaming readers (CSV) of files that may be large.
pub fn open_bounded(path: &Path, limit: u64, limit_name: &'static str) -> Result<Bounded, String> {
    let file = open_regular(path)?;
    Ok(Bounded {
        file,
        left: limit,
        limit,
        limit_name,
    })
}

pub struct Bounded {
    file: std::fs::File,
    left: u64,
    limit: u64,
    limit_name: &'static str,
}

impl Read for Bounded {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            // One byte more than allowed means the file is larger than the limit.
            let mut probe = [0u8; 1];
            return match self.file.read(&mut probe)? {
                0 => Ok(0),
                _ => Err(std::io::Error::other(format!(
                    "the file is larger than {} = {} bytes",
                    self.limit_name, self.limit
                ))),
            };
        }
        let n = buf
            .len()
            .min(usize::try_from(self.left).unwrap_or(usize::MAX));
        let got = self.file.read(&mut buf[..n])?;
        self.left -= got as u64;
        Ok(got)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_streamed_file_fails_beyond_its_limit_and_devices_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        assert!(open_bounded(Path::new("/dev/zero"), 1 << 20, "L").is_err());
        let f = dir.path().join("f");
        std::fs::write(&f, "0123456789").unwrap();
        let mut text = String::new();
        let e = open_bounded(&f, 9, "LIMIT")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap_err();
        assert!(e.to_string().contains("larger than LIMIT = 9"), "{e}");
        let mut text = String::new();
        open_bounded(&f, 10, "LIMIT")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert_eq!(text, "0123456789");
    }
}
