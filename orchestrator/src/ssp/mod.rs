//! SSP 1.0 input: locating the SSD (file, folder or `.ssp` zip) and reading it.

pub mod model;
pub mod ssd;
pub mod ssv;
pub mod xml;

pub use model::*;
pub use ssd::{ANNOTATION_TYPE, parse_ssd};

use crate::archive;
use crate::error::{Error, Location, Problem, Result};
use std::path::{Path, PathBuf};

/// The SSD file name inside a folder or `.ssp`.
pub const SSD_FILE_NAME: &str = "SystemStructure.ssd";

/// An opened SSP: the structure plus, for a `.ssp` zip, the folder it was extracted to.
pub struct OpenedSsp {
    pub structure: SystemStructure,
    /// Kept alive so the extracted files stay on disk while the run uses them.
    _extracted: Option<tempfile::TempDir>,
}

/// Where the SSD of `input` lives: `input` itself (an `.ssd`), `input/SystemStructure.ssd` (a
/// folder), or the zip's `SystemStructure.ssd` (an `.ssp`, extracted to a temporary folder).
pub fn open(input: &Path) -> Result<OpenedSsp> {
    if input.is_dir() {
        let ssd = input.join(SSD_FILE_NAME);
        return read_ssd_file(&ssd, &ssd, None);
    }
    if !input.exists() {
        return Err(Error::input(
            Some(Location::file(input)),
            "no such file or folder",
        ));
    }
    let is_ssp = input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"));
    if is_ssp {
        let dir = tempfile::Builder::new()
            .prefix("orchestrator-ssp-")
            .tempdir()
            .map_err(|e| {
                Error::input(
                    Some(Location::file(input)),
                    format!("cannot create a temporary folder: {e}"),
                )
            })?;
        archive::extract(input, dir.path(), archive::Limits::default())
            .map_err(|m| Error::input(Some(Location::file(input)), m))?;
        let ssd = dir.path().join(SSD_FILE_NAME);
        if !ssd.is_file() {
            return Err(Error::input(
                Some(Location::file(input)),
                format!("the archive has no {SSD_FILE_NAME} at its top level"),
            ));
        }
        // Messages name the SSD inside the archive, not the temporary folder (removed at exit).
        let shown = input.join(SSD_FILE_NAME);
        return read_ssd_file(&ssd, &shown, Some(dir));
    }
    read_ssd_file(input, input, None)
}

/// Reads the SSD at `ssd`; `shown` is its name in messages.
fn read_ssd_file(
    ssd: &Path,
    shown: &Path,
    extracted: Option<tempfile::TempDir>,
) -> Result<OpenedSsp> {
    let text = xml::read_regular_file(ssd, xml::MAX_XML_FILE_BYTES, "MAX_XML_FILE_BYTES").map_err(
        |e| {
            Error::input(
                Some(Location::file(shown)),
                format!("cannot read the SSD: {e}"),
            )
        },
    )?;
    let base_dir: PathBuf = ssd.parent().map(Path::to_path_buf).unwrap_or_default();
    let structure = parse_ssd(&text, shown, &base_dir).map_err(Error::Input)?;
    Ok(OpenedSsp {
        structure,
        _extracted: extracted,
    })
}

/// Problems as an error.
pub fn problems_to_error(problems: Vec<Problem>) -> Error {
    Error::Input(problems)
}
