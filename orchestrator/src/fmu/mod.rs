//! FMU import: inspection of the archive, safe extraction, modelDescription, library loading.

pub mod fmi2;
pub mod instance;
pub mod library;
pub mod logger;
pub mod model_description;
pub mod proxy;

pub use instance::FmuInstance;
pub use model_description::{Causality, ModelDescription, ScalarVariable, Variability};

use crate::archive;
use crate::error::{Location, Problem};
use library::Fmi2Library;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The platform folder under `binaries/` this build loads.
pub const PLATFORM: &str = "linux64";
const MAX_MODEL_DESCRIPTION_BYTES: u64 = 64 << 20;

/// Where a modelDescription inside an FMU is reported in messages.
fn md_label(fmu: &Path) -> PathBuf {
    fmu.join("modelDescription.xml")
}

fn binary_entry(model_identifier: &str) -> String {
    format!("binaries/{PLATFORM}/{model_identifier}.so")
}

/// Reads and checks an FMU without extracting it: modelDescription, FMI 2.0, Co-Simulation and a
/// binary for this platform. Used by `check` and before loading.
pub fn inspect(fmu: &Path) -> Result<ModelDescription, Vec<Problem>> {
    let here = || Some(Location::file(fmu));
    if !fmu.is_file() {
        return Err(vec![Problem::new(here(), "FMU file not found")]);
    }
    let text = archive::read_text_entry(fmu, "modelDescription.xml", MAX_MODEL_DESCRIPTION_BYTES)
        .map_err(|m| vec![Problem::new(here(), m)])?
        .ok_or_else(|| vec![Problem::new(here(), "the FMU has no modelDescription.xml")])?;
    let md = model_description::parse_model_description(&text, &md_label(fmu))?;
    let entries = archive::entry_names(fmu).map_err(|m| vec![Problem::new(here(), m)])?;
    check_capabilities(fmu, &md, |name| entries.iter().any(|e| e == name))?;
    Ok(md)
}

fn check_capabilities(
    fmu: &Path,
    md: &ModelDescription,
    has_entry: impl Fn(&str) -> bool,
) -> Result<(), Vec<Problem>> {
    let here = || Some(Location::file(fmu));
    let mut problems = Vec::new();
    if md.fmi_version != "2.0" {
        problems.push(Problem::new(
            here(),
            format!(
                "fmiVersion is \"{}\"; only FMI 2.0 is supported",
                md.fmi_version
            ),
        ));
    }
    match &md.co_simulation {
        None => problems.push(Problem::new(
            here(),
            "the FMU does not support Co-Simulation (no <CoSimulation> element)",
        )),
        Some(cs) => {
            let binary = binary_entry(&cs.model_identifier);
            if !has_entry(&binary) {
                problems.push(Problem::new(
                    here(),
                    format!("no binary for this platform: {binary} is missing"),
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// An FMU extracted to its own temporary folder with its library loaded. One `LoadedFmu` may
/// create several instances (one per SSP component using it).
pub struct LoadedFmu {
    pub path: PathBuf,
    pub model_description: ModelDescription,
    library: Rc<Fmi2Library>,
    resource_uri: String,
    // Last: removed after the library is unloaded.
    _folder: tempfile::TempDir,
}

impl LoadedFmu {
    pub fn load(fmu: &Path) -> Result<Self, Vec<Problem>> {
        let here = || Some(Location::file(fmu));
        let model_description = inspect(fmu)?;
        let folder = tempfile::Builder::new()
            .prefix("orchestrator-fmu-")
            .tempdir()
            .map_err(|e| {
                vec![Problem::new(
                    here(),
                    format!("cannot create a temporary folder: {e}"),
                )]
            })?;
        archive::extract(fmu, folder.path(), archive::Limits::default()).map_err(|m| {
            // A write error (a full or read-only temporary folder) is not the archive's fault.
            let message = if m.starts_with("cannot write") || m.starts_with("cannot create") {
                format!(
                    "cannot extract the FMU to the temporary folder {} (TMPDIR): {m}",
                    std::env::temp_dir().display()
                )
            } else {
                format!("unsafe or unreadable FMU archive: {m}")
            };
            vec![Problem::new(here(), message)]
        })?;
        let id = &model_description
            .co_simulation
            .as_ref()
            .expect("inspect checked CoSimulation")
            .model_identifier;
        let library_path = folder.path().join(binary_entry(id));
        let library =
            Fmi2Library::load(&library_path).map_err(|m| vec![Problem::new(here(), m)])?;
        let version = library.version();
        if version != "2.0" {
            return Err(vec![Problem::new(
                here(),
                format!("fmi2GetVersion returned \"{version}\", expected \"2.0\""),
            )]);
        }
        let resource_uri = file_uri(&folder.path().join("resources"));
        Ok(Self {
            path: fmu.to_path_buf(),
            model_description,
            library: Rc::new(library),
            resource_uri,
            _folder: folder,
        })
    }

    /// The extracted FMU's `resources/` folder (what fmuResourceLocation points to).
    pub fn resources_dir(&self) -> PathBuf {
        self._folder.path().join("resources")
    }

    pub fn instantiate(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<FmuInstance, String> {
        FmuInstance::instantiate(
            self.library.clone(),
            instance_name,
            &self.model_description.guid,
            &self.resource_uri,
            logging_on,
        )
    }
}

/// `file:///…` URI of an absolute path, percent-encoding everything but unreserved characters.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}
