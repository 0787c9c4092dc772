//! Decoding the `fmuResourceLocation` URI of fmi2Instantiate into a directory path.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;
use std::path::PathBuf;

/// Accepts `file:///p`, `file://localhost/p`, `file:/p` (and `file:p` relative forms are
/// refused), with percent-encoding (`%20` = space) decoded. Any other scheme or host is an
/// error that names the URI.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .or_else(|| uri.strip_prefix("FILE:"))
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI"))?;
    let path = if let Some(after_slashes) = rest.strip_prefix("//") {
        // file://host/path: only an empty host or localhost name this machine.
        let (host, path) = match after_slashes.find('/') {
            Some(i) => after_slashes.split_at(i),
            None => (after_slashes, ""),
        };
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location '{uri}' names host '{host}'; only local files are supported"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "resource location '{uri}' is not an absolute file URI"
        ));
    }
    Ok(PathBuf::from(OsString::from_vec(percent_decode(
        path, uri,
    )?)))
}

fn percent_decode(text: &str, uri: &str) -> Result<Vec<u8>, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("resource location '{uri}' has a bad %-escape"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_three_file_uri_forms() {
        for uri in [
            "file:///opt/fmu a b/resources",
            "file:/opt/fmu%20a%20b/resources",
            "file://localhost/opt/fmu%20a%20b/resources",
        ] {
            assert_eq!(
                resource_dir_from_uri(uri).unwrap(),
                PathBuf::from("/opt/fmu a b/resources"),
                "{uri}"
            );
        }
    }

    #[test]
    fn decodes_utf8_percent_escapes() {
        assert_eq!(
            resource_dir_from_uri("file:///tmp/%C3%A9t%C3%A9").unwrap(),
            PathBuf::from("/tmp/été")
        );
    }

    #[test]
    fn refuses_other_schemes_hosts_and_bad_escapes() {
        assert!(resource_dir_from_uri("http://x/y").is_err());
        assert!(resource_dir_from_uri("file://server/share").is_err());
        assert!(resource_dir_from_uri("file:///tmp/%zz").is_err());
        assert!(resource_dir_from_uri("file:relative/path").is_err());
    }
}
